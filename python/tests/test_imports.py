"""The importers against the command line for the same input (`granlat import
particles|lammps`): the same trajectory folder, array by array and meta key by key.

The law: one source of truth — the package calls the library's own importers, so the
record it returns equals, to the bit, the one the CLI writes; a pandas DataFrame (the
form trackpy's linked tracks take) is read as its four columns.
"""

import json

import numpy as np
import pytest

import granlat
from conftest import BATH, write


def same_record(t, folder):
    """A Trajectory equals the trajectory/ folder the CLI wrote, to the bit."""
    assert np.array_equal(t.displacements, np.load(folder / "displacements.npy"))
    assert np.array_equal(t.sites, np.load(folder / "sites.npy"))
    meta = json.loads((folder / "meta.json").read_text())
    assert (t.size, t.boundary, t.sample_hz) == (meta["size"], meta["boundary"], meta["sample_hz"])
    if (folder / "velocities.npy").exists():
        assert np.array_equal(t.velocities, np.load(folder / "velocities.npy"))


def record(tmp_path):
    """A thermal 8 x 8 periodic record (displacements, velocities) and its rate."""
    t = granlat.simulate(granlat.Scene.from_toml(BATH))["trajectory"]
    return t, t.sample_hz


def test_particle_tracks_import_as_the_cli_imports_them(cli, tmp_path):
    t, hz = record(tmp_path)
    n = t.size
    frames, ids, xs, ys = [], [], [], []
    for k in range(len(t.displacements)):
        for i in range(n * n):
            if k > 0 and (k * 7 + i * 3) % 53 == 0:
                continue  # a site missing from a frame
            frames.append(k)
            ids.append(100 + i)
            xs.append(float(8.0 * (i // n + t.displacements[k, i, 0]) + 3.0))
            ys.append(float(8.0 * (i % n + t.displacements[k, i, 1]) - 1.0))
    table = write(
        tmp_path / "tracks.csv",
        "frame,particle,x,y\n"
        + "".join(f"{f},{p},{x!r},{y!r}\n" for f, p, x, y in zip(frames, ids, xs, ys)),
    )
    cli("import", "particles", table, "--sample-hz", hz, "--boundary", "periodic")
    columns = {"frame": np.array(frames), "particle": np.array(ids), "x": np.array(xs), "y": np.array(ys)}
    got = granlat.import_particles(columns, sample_hz=hz, boundary="periodic")
    same_record(got["trajectory"], tmp_path / "trajectory")
    assert got["missing_site_frames"] > 0 and got["particles"] == n * n
    by_keyword = granlat.import_particles(sample_hz=hz, boundary="periodic", **columns)
    assert np.array_equal(by_keyword["trajectory"].displacements, got["trajectory"].displacements)
    pd = pytest.importorskip("pandas")
    df = pd.DataFrame({"mass": 1.0, **columns})
    from_df = granlat.import_particles(df, sample_hz=hz, boundary="periodic")
    same_record(from_df["trajectory"], tmp_path / "trajectory")
    with pytest.raises(ValueError, match="no column"):
        granlat.import_particles(df.drop(columns="x"), sample_hz=hz)
    with pytest.raises(ValueError, match="one or the other"):
        granlat.import_particles(df, sample_hz=hz, x=columns["x"])


def test_a_lammps_atom_dump_imports_as_the_cli_imports_it(cli, tmp_path):
    t, hz = record(tmp_path)
    n = t.size
    side = 1.5 * n
    v = t.velocities
    lines = []
    for k in range(len(t.displacements)):
        lines += [
            "ITEM: TIMESTEP", str(20 * k), "ITEM: NUMBER OF ATOMS", str(n * n),
            "ITEM: BOX BOUNDS pp pp pp", f"0 {side}", f"0 {side}", "-0.5 0.5",
            "ITEM: ATOMS id x v_y vx vy ix",
        ]
        for i in range(n * n):
            x = float(1.5 * (i // n + t.displacements[k, i, 0]))
            y = float(1.5 * (i % n + t.displacements[k, i, 1]))
            image = float(np.floor(x / side))
            lines.append(
                f"{i + 1} {x - image * side!r} {y!r} {float(1.5 * v[k, i, 0])!r} {float(1.5 * v[k, i, 1])!r} {int(image)}"
            )
    dump = write(tmp_path / "atoms.dump", "\n".join(lines) + "\n")
    dt = 1.0 / (20 * hz)
    cli("import", "lammps", dump, "--timestep", repr(dt), "--column", "y=v_y")
    got = granlat.import_lammps(dump, timestep=dt, columns={"y": "v_y"})
    same_record(got["trajectory"], tmp_path / "trajectory")
    assert got["stride"] == 20 and got["unwrapped_by"] == "image flags"
    assert got["trajectory"].velocities is not None
    with pytest.raises(ValueError, match="give one"):
        granlat.import_lammps(dump)
    with pytest.raises(ValueError, match="not one of"):
        granlat.import_lammps(dump, sample_hz=hz, columns={"z": "v_z"})
    with pytest.raises(FileNotFoundError):
        granlat.import_lammps(tmp_path / "none.dump", sample_hz=hz)
