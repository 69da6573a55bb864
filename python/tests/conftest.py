"""Shared fixtures: the `granlat` command line the package is checked against (the
repository's release build, built here if it is missing), and small scenes."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Run the repository's `granlat` binary (GRANLAT_BIN, else target/release/granlat,
    built here with cargo if it is missing, saying so); returns the completed process."""
    exe = Path(os.environ.get("GRANLAT_BIN", ROOT / "target" / "release" / "granlat"))
    if not exe.exists():
        if "GRANLAT_BIN" in os.environ:
            raise FileNotFoundError(f"GRANLAT_BIN={exe}: no such program")
        print(
            f"granlat tests: {exe} is missing: building it (cargo build --release, minutes "
            "from nothing; set GRANLAT_BIN to use another build)",
            file=sys.__stderr__,
            flush=True,
        )
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "granlat"], cwd=ROOT, check=True
        )

    def run(*args, check=True, cwd=None):
        p = subprocess.run(
            [str(exe), *map(str, args)], capture_output=True, text=True, cwd=cwd
        )
        if check and p.returncode != 0:
            raise AssertionError(f"granlat {' '.join(map(str, args))}: {p.stderr}")
        return p

    return run


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# A thermal 8 x 8 periodic lattice in a Langevin bath: a record with a known f_BZ.
BATH = """name = "bath"
[lattice]
size = 8
boundary = "periodic"
[coupling]
f_bz_hz = 1.8
next_nearest_ratio = 0.1
[damping]
rate = 0.3
[bath]
temperature = 1e-4
seed = 3
[initial]
thermal = true
[run]
duration = 200.0
sample_hz = 8.0
"""

# A forced, damped 8 x 8 lattice near its principal tongue.
FORCED = """name = "forced"
[lattice]
size = 8
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.1
[damping]
rate = 0.2
[forcing]
rate_hz = 3.6
depth = 0.3
[bath]
temperature = 1e-6
seed = 1
[initial]
thermal = true
[run]
duration = 20.0
sample_hz = 8.0
"""

# A tiny DEM bed: 2 d of 1 mm grains in a 5 d box, two drive periods (a second or so).
TINY_DEM = """name = "tiny"
[dem.grains]
diameter_mm = 1.0
restitution = 0.3
[dem.plate]
gamma = 2.5
drive_hz = 20.0
restitution = 0.3
[dem.layer]
depth = 2.0
box = 5.0
[dem.run]
periods = 2
settle = 1.0
strobe_start = 0
"""
