"""Each job of the package against the command line's output for the same input.

The law: one source of truth. The package calls the library's own jobs and tables, so
for the same scene (and seed) every number it returns equals the one the `granlat`
command writes — to the bit where the CLI writes the shortest round-trip digits (every
table but tongues.csv, which keeps six significant digits by design).
"""

import csv
import json
import math

import numpy as np
import pytest

import granlat
from conftest import BATH, FORCED, TINY_DEM, write


def read_csv(path):
    """A CSV file as {column: list of str}."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


def same_column(py_col, cli_col, name):
    """The package's column equals the file's, cell by cell, to the bit."""
    assert len(py_col) == len(cli_col), name
    for k, (a, b) in enumerate(zip(list(py_col), cli_col)):
        if b == "":
            assert isinstance(a, float) and math.isnan(a), (name, k, a)
        elif b in ("true", "false"):
            assert bool(a) == (b == "true"), (name, k)
        else:
            try:
                want = float(b)
            except ValueError:
                assert str(a) == b, (name, k, a, b)
                continue
            assert float(a) == want, (name, k, a, b)


def same_table(table, path):
    cli = read_csv(path)
    assert list(table) == list(cli), f"columns of {path.name}"
    for name in cli:
        same_column(table[name], cli[name], f"{path.name}:{name}")


def test_dispersion_matches_the_cli(cli, tmp_path):
    scene_file = write(tmp_path / "bath.toml", BATH)
    cli("dispersion", scene_file, "--out", tmp_path / "cli")
    d = granlat.dispersion(scene_file)
    for stem in ["modes", "branch_11T", "dispersion"]:
        same_table(d[stem], tmp_path / "cli" / f"{stem}.csv")
    assert d["summary"] == json.loads((tmp_path / "cli" / "dispersion.json").read_text())


def test_a_scene_from_keywords_is_the_scene_of_its_file(tmp_path):
    """Scene(**tables) validates and builds the same lattice as the TOML file."""
    from_file = granlat.dispersion(write(tmp_path / "bath.toml", BATH))
    tables = dict(
        name="bath",
        lattice={"size": 8, "boundary": "periodic"},
        coupling={"f_bz_hz": 1.8, "next_nearest_ratio": 0.1},
        damping={"rate": 0.3},
    )
    from_kw = granlat.dispersion(granlat.Scene(**tables))
    from_dict = granlat.dispersion(tables)
    for d in (from_kw, from_dict):
        assert np.array_equal(d["modes"]["frequency_hz"], from_file["modes"]["frequency_hz"])


def test_bloch_at_the_path_points_gives_the_path_bands(tmp_path):
    """The Bloch frequencies at any q are the dispersion's along Γ–X–M–Γ (same law)."""
    d = granlat.dispersion(write(tmp_path / "bath.toml", BATH), points=20)
    path = d["dispersion"]
    q = np.stack([path["kx"], path["ky"]], axis=1)
    b = granlat.bloch(granlat.Scene.from_toml(BATH), q)
    assert b["frequency_hz"].shape == (len(q), 2)
    for k in range(len(q)):
        assert np.min(np.abs(b["frequency_hz"][k] - path["frequency_hz"][k])) < 1e-12
    # On a grid (..., 2): the same numbers, shaped as the grid.
    grid = granlat.bloch(granlat.Scene.from_toml(BATH), q.reshape(-1, 1, 2))
    assert grid["frequency_hz"].shape == (len(q), 1, 2)
    assert np.array_equal(grid["frequency_hz"][:, 0], b["frequency_hz"])
    # Unit polarizations, one branch longitudinal.
    assert np.allclose(np.linalg.norm(b["polarization"], axis=2), 1.0)
    assert set(np.unique(b["longitudinal"])) <= {0, 1}


def test_excite_and_its_chart_match_the_cli(cli, tmp_path):
    scene_file = write(tmp_path / "forced.toml", FORCED)
    out = tmp_path / "cli"
    cli("excite", scene_file, "--out", out, "--chart", "--rate-steps", "12", "--depth-steps", "9")
    chart = dict(rate_steps=12, depth_steps=9)
    e = granlat.excite(scene_file, chart=chart)
    same_table(e["growth"], out / "growth.csv")
    assert e["summary"] == json.loads((out / "summary.json").read_text())
    c, t = e["chart"], read_csv(out / "tongues.csv")
    assert c["max_growth_rate"].shape == (9, 12)
    # tongues.csv rounds (rates to 1e-6 Hz, depths to 1e-5, growth to 6 significant
    # digits): the arrays hold the full values, within half the last printed digit.
    g = np.array(t["max_growth_rate"], dtype=float).reshape(9, 12)
    assert np.all(np.abs(c["max_growth_rate"] - g) <= 0.5e-5 * np.abs(g) * (1 + 1e-9))
    rates = np.array(t["rate_hz"], dtype=float)[:12]
    assert np.all(np.abs(c["rate_hz"] - rates) <= 0.5e-6 * (1 + 1e-9))
    depths = np.array(t["depth"], dtype=float)[::12]
    assert np.all(np.abs(c["depth"] - depths) <= 0.5e-5 * (1 + 1e-9))
    # Every mode named fully: wavevector and polarization on every periodic mode.
    assert not np.any(np.isnan(e["growth"]["qx"]))
    assert set(e["growth"]["branch"]) <= {"L", "T", "11T", "rigid"}


def test_simulate_matches_the_cli_to_the_bit(cli, tmp_path):
    scene_file = write(tmp_path / "forced.toml", FORCED)
    out = tmp_path / "cli"
    cli("simulate", scene_file, "--out", out)
    seen = []
    r = granlat.simulate(scene_file, progress=lambda label, k, n: seen.append((k, n)))
    same_table(r["observables"], out / "observables.csv")
    same_table(r["structure"], out / "structure.csv")
    u = np.load(out / "trajectory" / "displacements.npy")
    assert np.array_equal(r["trajectory"].displacements, u)
    summary = json.loads((out / "summary.json").read_text())
    for key in ["wall_seconds"]:
        summary.pop(key), r["summary"].pop(key)
    assert r["summary"] == summary
    # Progress: increasing, ending at the last sample.
    assert seen and seen[-1][0] == seen[-1][1] == len(r["trajectory"])
    assert all(a[0] < b[0] for a, b in zip(seen, seen[1:]))


def test_fit_matches_the_cli_from_a_folder_and_from_arrays(cli, tmp_path):
    scene_file = write(tmp_path / "bath.toml", BATH)
    run = tmp_path / "run"
    cli("simulate", scene_file, "--out", run)
    cli("fit", run / "trajectory", "--out", tmp_path / "fit")
    want = json.loads((tmp_path / "fit" / "fit.json").read_text())
    t = granlat.Trajectory.read(run / "trajectory")
    f = granlat.fit(t)
    assert f["summary"] == want
    same_table(f["points"], tmp_path / "fit" / "dispersion_points.csv")
    same_table(f["modes"], tmp_path / "fit" / "modes_fitted.csv")
    # The same record given as plain arrays: the same fit, but for what only a folder
    # carries (its meta: the model's true values, the source's name).
    g = granlat.fit(
        displacements=np.load(run / "trajectory" / "displacements.npy"),
        sites=np.load(run / "trajectory" / "sites.npy"),
        sample_hz=t.sample_hz,
        boundary="periodic",
    )
    for key in ["f_bz_hz", "f_bz_stderr_hz", "damping_rate", "k1_over_m", "k2_over_m"]:
        assert g["summary"][key] == want[key], key
    # The truth (1.8 Hz) within five standard errors: the fit is honest.
    assert abs(f["summary"]["f_bz_hz"] - 1.8) < 5 * f["summary"]["f_bz_stderr_hz"]


def test_track_matches_the_cli_for_any_dtype(cli, tmp_path):
    scene_file = write(tmp_path / "forced.toml", FORCED)
    run = tmp_path / "run"
    cli("simulate", scene_file, "--out", run)
    frames_dir = tmp_path / "frames"
    cli("render", run / "trajectory", "--out", frames_dir, "--pixels", "96", "--frames", "12")
    cli("track", frames_dir, "--sample-hz", "8", "--out", tmp_path / "tracked")
    frames = granlat.read_frames(frames_dir)
    assert frames.shape == (12, 96, 96) and frames.dtype == np.float64
    want = np.load(tmp_path / "tracked" / "trajectory" / "displacements.npy")
    # The 16-bit PNGs' own integers read as the CLI reads them (v / 65535): the same
    # trajectory to the bit.
    as_u16 = np.round(frames * 65535).astype(np.uint16)
    for stack in (frames, as_u16):
        got = granlat.track(stack, sample_hz=8.0)
        assert np.array_equal(got["trajectory"].displacements, want), stack.dtype
    # Another integer type is scaled by its own maximum: peak finding and localization
    # do not depend on the intensity scale, so the same sites within rounding.
    got = granlat.track(as_u16.astype(np.int32), sample_hz=8.0)
    assert np.allclose(got["trajectory"].displacements, want, rtol=0, atol=1e-10)
    got = granlat.track(frames, sample_hz=8.0)
    same_table(got["peaks"], tmp_path / "tracked" / "peaks.csv")
    same_table(got["structure"], tmp_path / "tracked" / "structure.csv")


def test_a_trajectory_written_by_python_is_read_by_the_cli(cli, tmp_path):
    r = granlat.simulate(granlat.Scene.from_toml(BATH))
    t = r["trajectory"]
    t.write(tmp_path / "traj")
    back = granlat.Trajectory.read(tmp_path / "traj")
    assert np.array_equal(back.displacements, t.displacements)
    assert np.array_equal(back.sites, t.sites)
    assert (back.sample_hz, back.size, back.boundary) == (t.sample_hz, t.size, t.boundary)
    cli("fit", tmp_path / "traj", "--out", tmp_path / "fit")
    want = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert granlat.fit(back)["summary"] == want
    with pytest.raises(FileExistsError):
        t.write(tmp_path / "traj")
    t.write(tmp_path / "traj", overwrite=True)




def test_the_dem_run_matches_the_cli(cli, tmp_path):
    scene_file = write(tmp_path / "tiny.toml", TINY_DEM)
    cli("dem", scene_file, "--out", tmp_path / "cli", "--quiet")
    calls = []
    s = granlat.dem_run(scene_file, tmp_path / "py", progress=lambda a, b: calls.append((a, b)))
    want = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for key in ["wall_s", "ns_per_particle_step", "threads"]:
        want.pop(key), s.pop(key)
    assert s == want
    r = granlat.dem_read(tmp_path / "py")
    same_table(r["trace"], tmp_path / "cli" / "trace.csv")
    assert calls and calls[-1][0] == calls[-1][1]
    # The same folder again is a re-run of the same input; a folder with a checkpoint
    # is refused without resume/overwrite.
    granlat.dem_run(scene_file, tmp_path / "py")


def test_the_dem_tables_are_the_clis(cli, tmp_path):
    # One finished wavelength run in a results folder: the tables over it, by both.
    models, results = tmp_path / "models", tmp_path / "results"
    models.mkdir()
    scene = TINY_DEM.replace('name = "tiny"', 'name = "dem_wavelength_tiny"')
    scene_file = write(models / "dem_wavelength_tiny.toml", scene)
    cli("dem", scene_file, "--out", results / "dem_wavelength_tiny", "--quiet")
    cli("reproduce", "--tables", "--models", models, "--results", results)
    tables = ("dem_status.md", "dem_wavelength.csv", "dem_wavelength.md")
    want = {t: (results / t).read_text() for t in tables}
    for t in tables:
        (results / t).unlink()
    granlat.dem_tables(models, results)
    assert {t: (results / t).read_text() for t in tables} == want
    # A table another command wrote is refused in Python's words.
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "dem_status.md").write_text("my notes")
    with pytest.raises(ValueError, match="overwrite=True"):
        granlat.dem_tables(models, tmp_path / "mine")


def test_lammps_dump_frames_are_the_clis_height_maps(cli, tmp_path):
    lines = []
    for step in (0, 100):
        atoms = [(i * 6 + j + 1, 0.5 + 1.0 * i, 0.5 + 1.0 * j, 0.5 + 0.1 * ((i + j + step) % 3))
                 for i in range(6) for j in range(6)]
        lines += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(atoms)),
                  "ITEM: BOX BOUNDS pp pp mm", "0 6", "0 6", "0 9",
                  "ITEM: ATOMS id type x y z radius"]
        lines += [f"{a} 1 {x} {y} {z} 0.5" for a, x, y, z in atoms]
    dump = write(tmp_path / "grains.dump", "\n".join(lines) + "\n")
    maps = granlat.lammps_frames(dump, pixels_per_diameter=4, full_scale=3)
    assert maps.shape == (2, 24, 24)
    # The CLI writes the same maps as 16-bit PNG (then fails to find a lattice in 36
    # grains, which is fine here): equal within the PNG's quantization.
    cli("track", tmp_path / "frames", "--lammps-dump", dump,
        "--pixels-per-diameter", "4", "--full-scale", "3", "--sample-hz", "10", check=False)
    png = granlat.read_frames(tmp_path / "frames")
    assert np.max(np.abs(png - maps)) <= 0.5 / 65535 + 1e-12
