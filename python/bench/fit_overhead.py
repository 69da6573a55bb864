"""The package's overhead over the Rust job: `granlat.fit` on a 34 x 34 x 2048 thermal
record (the worked example's), against the library's fit job alone in the same process
(`_granlat._fit_seconds`: the job's wall time inside Rust, no conversion), alternated,
medians of REPEATS. Writes its section of results/performance.md.

    pip install ./python && python3 python/bench/fit_overhead.py [REPEATS, default 9]

Run it on quiet cores (nothing else heavy running): both sides are timed in turn.
"""

import platform
import re
import runpy
import statistics
import sys
import time
from pathlib import Path

import granlat
from granlat import _granlat

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "python" / "examples" / "thermal_dispersion.py"


def main(repeats=5):
    ex = runpy.run_path(str(EXAMPLE), run_name="bench")
    _, u = ex["thermal_record"]()
    t = granlat.Trajectory(u, sample_hz=ex["FS"], boundary="periodic")
    granlat.fit(t)  # warm-up
    py_s, rust_s = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        granlat.fit(t)
        py_s.append(time.perf_counter() - start)
        rust_s.append(_granlat._fit_seconds(t))
    p, r = statistics.median(py_s), statistics.median(rust_s)
    # Each Python call against the Rust job timed right after it: the pair's difference
    # is the overhead, free of the drift between pairs.
    over = statistics.median(a - b for a, b in zip(py_s, rust_s)) / r
    section = f"""<!-- bench:python_fit -->
## The Python package's overhead over the Rust job (fit of a 34 x 34 x 2048 record)

Command: `pip install ./python && python3 python/bench/fit_overhead.py {repeats}`  
Machine: {platform.machine()}, Python {platform.python_version()}, granlat {granlat.__version__}

`granlat.fit(trajectory)` from Python — argument checks, the GIL released, the job on a
worker thread with Ctrl-C checked every 20 ms, the fit.json record and both tables turned
into dicts of numpy arrays — against the library's fit job alone in the same process
(`jobs::fit` and its record, timed inside Rust), alternated, medians of {repeats}. The
record: the worked example's numpy-made thermal lattice (f_BZ = 1.8 Hz, 2048 strobes at
8 Hz), given as a `Trajectory` (its arrays copied once when it is made, not per call).

| call | median (s) | min (s) | max (s) |
|---|---|---|---|
| `granlat.fit` (Python) | {p:.4f} | {min(py_s):.4f} | {max(py_s):.4f} |
| `jobs::fit` (Rust, same process) | {r:.4f} | {min(rust_s):.4f} | {max(rust_s):.4f} |

Overhead: {100 * over:+.2f} % of the job (the median of the {repeats} pairs' differences
over the job's median; target: below 5 %).
<!-- /bench:python_fit -->
"""
    perf = ROOT / "results" / "performance.md"
    text = perf.read_text() if perf.exists() else "# Performance\n"
    pattern = re.compile(r"<!-- bench:python_fit -->.*?<!-- /bench:python_fit -->\n", re.S)
    text = pattern.sub(lambda _: section, text) if pattern.search(text) else text.rstrip() + "\n\n" + section
    tmp = perf.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(perf)
    print(f"granlat.fit {p:.4f} s, jobs::fit {r:.4f} s: overhead {100 * over:+.2f} % -> {perf}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 9)
