"""Bad input raises one clear line — the command line's own message for a scene — and
never crashes the interpreter: wrong dtype, wrong shape, NaN, negative sizes."""

import math

import numpy as np
import pytest

import granlat
from conftest import BATH, write


def cli_message(cli, tmp_path, text):
    """What `granlat dispersion` says of scene text (its one line, without the prefix)."""
    f = write(tmp_path / "bad.toml", text)
    p = cli("dispersion", f, "--out", tmp_path / "out", check=False)
    assert p.returncode == 1, p.stderr
    return p.stderr.strip().removeprefix("granlat: error: ").removeprefix("granlat: ")


@pytest.mark.parametrize(
    "bad, key",
    [
        (BATH.replace("size = 8", "size = -4"), "size"),
        (BATH.replace("f_bz_hz = 1.8", "f_bz_hz = nan"), "f_bz_hz"),
        (BATH.replace('boundary = "periodic"', 'boundary = "torus"'), "boundary"),
        (BATH.replace("rate = 0.3", "rate = 0.3\nrat = 1"), "rat"),
    ],
)
def test_a_bad_scene_raises_the_clis_line(cli, tmp_path, bad, key):
    with pytest.raises(ValueError) as e:
        granlat.Scene.from_toml(bad)
    said = str(e.value)
    assert "\n" not in said and key in said
    # The same message as the command line's, but for the file's name.
    from_cli = cli_message(cli, tmp_path, bad)
    assert said.replace("<toml>", "") == from_cli.replace(str(tmp_path / "bad.toml"), ""), (
        said,
        from_cli,
    )


def test_keyword_scenes_are_validated():
    with pytest.raises(ValueError, match="size"):
        granlat.Scene(lattice={"size": -4}, coupling={"f_bz_hz": 1.0, "next_nearest_ratio": 0.1})
    with pytest.raises(ValueError, match="finite"):
        granlat.Scene(lattice={"size": 8}, coupling={"f_bz_hz": math.nan, "next_nearest_ratio": 0.1})
    with pytest.raises(ValueError, match="next_nearest_ratio: missing"):
        granlat.Scene(lattice={"size": 8}, coupling={"f_bz_hz": 1.0})
    with pytest.raises(ValueError, match="no TOML form"):
        granlat.Scene(lattice={"size": object()})


def test_trajectory_arrays_are_checked():
    u = np.zeros((4, 16, 2))
    assert len(granlat.Trajectory(u, sample_hz=4.0)) == 4
    # float32 and integers are read as float64; complex and strings are refused.
    f32 = granlat.Trajectory  # (the class is strict; the function converts)
    with pytest.raises(ValueError, match="displacements|record|samples"):
        granlat.fit(displacements=u.astype(np.float32), sample_hz=4.0)  # converted, then too short to fit
    with pytest.raises(TypeError, match="dtype"):
        granlat.fit(displacements=u.astype(complex), sample_hz=4.0)
    with pytest.raises(ValueError, match="3 dimensions"):
        granlat.fit(displacements=u[0], sample_hz=4.0)
    with pytest.raises(ValueError, match=r"\(T, N, 2\)"):
        granlat.Trajectory(np.zeros((4, 16, 3)), sample_hz=4.0)
    with pytest.raises(ValueError, match="N = n²"):
        granlat.Trajectory(np.zeros((4, 15, 2)), sample_hz=4.0)
    bad = u.copy()
    bad[2, 5, 1] = np.nan
    with pytest.raises(ValueError, match=r"non-finite value \(sample 2, site 5\)"):
        granlat.Trajectory(bad, sample_hz=4.0)
    with pytest.raises(ValueError, match="sample_hz"):
        granlat.Trajectory(u, sample_hz=-1.0)
    with pytest.raises(ValueError, match="sites of shape"):
        granlat.Trajectory(u, sample_hz=4.0, sites=np.zeros((15, 2)))
    with pytest.raises(ValueError, match="spacing"):
        granlat.Trajectory(u, sample_hz=4.0, sites=3.0 * np.stack(np.meshgrid(range(4), range(4), indexing="ij"), -1).reshape(16, 2))
    with pytest.raises(ValueError, match="boundary"):
        granlat.Trajectory(u, sample_hz=4.0, boundary="torus")
    with pytest.raises(TypeError):
        granlat.Trajectory(u.astype(np.float32), sample_hz=4.0)  # the class itself is strict


def test_job_arguments_are_checked(tmp_path):
    s = granlat.Scene.from_toml(BATH)
    with pytest.raises(ValueError, match="points"):
        granlat.dispersion(s, points=-3)
    with pytest.raises(ValueError, match="last axis"):
        granlat.bloch(s, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="not finite"):
        granlat.bloch(s, np.array([[0.0, np.inf]]))
    with pytest.raises(ValueError, match="forcing"):
        granlat.excite(s)  # no [forcing]
    with pytest.raises(ValueError, match="tier"):
        granlat.simulate(s, tier="fast")
    frames = np.zeros((2, 16, 16))
    with pytest.raises(ValueError, match="strobe rate"):
        granlat.track(frames, sample_hz=-8.0)
    with pytest.raises(ValueError, match="non-finite intensity"):
        granlat.track(np.full((2, 16, 16), np.nan), sample_hz=8.0)
    with pytest.raises(ValueError, match=r"\(T, H, W\)"):
        granlat.track(np.zeros((16, 16)), sample_hz=8.0)
    with pytest.raises(ValueError, match="negative"):
        granlat.track(-np.ones((2, 16, 16), dtype=np.int16), sample_hz=8.0)
    with pytest.raises(TypeError, match="dtype"):
        granlat.track(np.zeros((2, 16, 16), dtype=complex), sample_hz=8.0)
    with pytest.raises(ValueError, match="no square lattice|2 x 2"):
        granlat.track(frames, sample_hz=8.0)  # blank frames
    with pytest.raises(FileNotFoundError, match="missing"):
        granlat.Trajectory.read(tmp_path / "missing")
    with pytest.raises(ValueError, match="summary.json"):
        granlat.dem_read(tmp_path)


def test_a_chart_request_is_checked(tmp_path):
    forced = BATH.replace("[bath]", "[forcing]\nrate_hz = 3.6\ndepth = 0.3\n[bath]")
    s = granlat.Scene.from_toml(forced)
    with pytest.raises(ValueError, match="depth_max"):
        granlat.excite(s, chart=dict(depth_max=2.0, rate_steps=4, depth_steps=4))
    with pytest.raises(ValueError, match="unknown key"):
        granlat.excite(s, chart=dict(depths=4))
    with pytest.raises(ValueError, match="at least 2"):
        granlat.excite(s, chart=dict(rate_steps=1, depth_steps=4))


@pytest.mark.parametrize(
    "value",
    [np.int64(8), np.int32(8), np.uint16(8), np.array(8)],
)
def test_numpy_scalars_are_the_values_they_hold(value):
    """A numpy integer is an integer key's value (issue 43: np.int64(8) became 8.0 and was
    refused); a numpy float and bool are a float's and a bool's, and an error of a scene
    built from values names the key without a line of TOML the user never saw."""
    s = granlat.Scene(
        lattice={"size": value, "boundary": "periodic"},
        coupling={"f_bz_hz": np.float32(1.5), "next_nearest_ratio": np.float64(0.1)},
        initial={"thermal": np.bool_(False)},
    )
    assert s.size == 8
    # An array is the list it holds.
    s = granlat.Scene(
        lattice={"size": 8, "boundary": "periodic"},
        coupling={"f_bz_hz": 1.5, "next_nearest_ratio": 0.1},
        sweep={"key": "damping.rate", "values": np.array([0.1, 0.3])},
    )
    assert len(s.variants) == 2
    with pytest.raises(ValueError) as e:
        granlat.Scene(lattice={"size": np.float64(8.5)}, coupling={"f_bz_hz": 1.0, "next_nearest_ratio": 0.1})
    assert "lattice.size" in str(e.value) and "line" not in str(e.value), str(e.value)


def test_contradictory_inputs_are_refused(tmp_path):
    """fit takes a Trajectory or its arrays: both at once is an error, not a silent pick."""
    u = np.zeros((32, 16, 2))
    t = granlat.Trajectory(u, sample_hz=4.0)
    for extra in [dict(displacements=u), dict(sample_hz=8.0), dict(boundary="free"), dict(spacing=2.0)]:
        with pytest.raises(ValueError, match="contradict"):
            granlat.fit(t, **extra)


def test_missing_files_raise_pythons_own_classes(tmp_path):
    """A path that is not there raises FileNotFoundError (with the path), as open() does."""
    missing = tmp_path / "missing"
    calls = [
        lambda: granlat.Scene.read(str(missing) + ".toml"),
        lambda: granlat.Trajectory.read(str(missing)),
        lambda: granlat.read_frames(str(missing)),
        lambda: granlat.lammps_frames(str(missing) + ".dump"),
        lambda: granlat.dem_read(str(missing)),
        lambda: granlat.dem_run(str(missing) + ".toml"),
    ]
    for call in calls:
        with pytest.raises(FileNotFoundError) as e:
            call()
        assert str(missing) in str(e.value)
