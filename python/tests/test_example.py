"""The worked example runs: a numpy-made thermal lattice fitted by granlat, its
dispersion drawn with matplotlib beside granlat's curve. The law: the fit recovers the
truth it was made with, within five of its own standard errors."""

import runpy
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "thermal_dispersion.py"


def test_the_worked_example_fits_its_thermal_lattice(tmp_path):
    ns = runpy.run_path(str(EXAMPLE), run_name="example")
    out = tmp_path / "thermal_dispersion.png"
    s = ns["main"](str(out))
    assert out.stat().st_size > 10_000
    assert abs(s["f_bz_hz"] - ns["F_BZ"]) < 5 * s["f_bz_stderr_hz"]
    assert abs(s["damping_rate"] - ns["GAMMA"]) < 5 * s["damping_rate_stderr"]
    assert abs(s["next_nearest_ratio"] - ns["RATIO"]) < 5 * s["next_nearest_ratio_stderr"]
