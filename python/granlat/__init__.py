"""granlat: the square pattern of a vibrated granular layer as a crystal of harmonically
coupled peaks (Goldman et al., PRL 90, 104302, 2003), from Python.

Every call runs the Rust library's own job — the same numbers as the ``granlat``
command line for the same input — with numpy arrays in and out and no files needed:

>>> import granlat
>>> scene = granlat.Scene(lattice={"size": 8, "boundary": "periodic"},
...                       coupling={"f_bz_hz": 1.8, "next_nearest_ratio": 0.1})
>>> d = granlat.dispersion(scene)
>>> float(d["branch_11T"]["frequency_hz"][-1])  # the zone edge: f_BZ
1.8

Units: lengths in lattice constants a, wavevectors in 1/a, time in s, frequencies in
Hz, rates in 1/s. A scene's keys, units and ranges: ``granlat template`` (the command
line) or the scene template in the repository. Bad input raises ``ValueError`` with the
command line's one-line message in Python's words — the keywords for its flags
(``depth_max``, ``overwrite=True``) — and a wrong array type ``TypeError``.

Every call releases the GIL while it works (other Python threads run). Ctrl-C stops
``simulate`` and ``dem_run`` at their next sample or event with ``KeyboardInterrupt``;
the other calls (``dispersion``, ``bloch``, ``excite``, ``fit``, ``track``, seconds at
most on the bundled scenes) cannot stop midway: Ctrl-C raises ``KeyboardInterrupt`` as
soon as they return, their result discarded. Nothing is left half-written: the only
calls that write (``Trajectory.write``, ``dem_run``) write every file atomically.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _granlat
from ._granlat import Scene, Trajectory, __version__

__all__ = [
    "Scene",
    "Trajectory",
    "dispersion",
    "bloch",
    "excite",
    "simulate",
    "fit",
    "track",
    "read_frames",
    "lammps_frames",
    "import_particles",
    "import_lammps",
    "dem_run",
    "dem_read",
    "dem_tables",
    "__version__",
]

SceneLike = Union[Scene, dict, str, os.PathLike]


def _scene(scene: SceneLike) -> Scene:
    """A Scene from a Scene, a dict of tables, or a TOML file's path."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return Scene(scene)
    if isinstance(scene, (str, os.PathLike)):
        return Scene.read(os.fspath(scene))
    raise TypeError(
        f"scene: a {type(scene).__name__}; give a granlat.Scene, a dict of its tables "
        "or the path of a scene file"
    )


def _one(scene: Scene, runs: list):
    """One record for a scene without a sweep, the list of every variant's with one."""
    return runs if scene.variants else runs[0]


def _float64(name: str, a: Any, ndim: int) -> np.ndarray:
    """`a` as a C-contiguous float64 array of `ndim` dimensions (no copy when it is one)."""
    arr = np.asarray(a)
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{name}: dtype {arr.dtype} is not a real number type: give float64")
    if arr.ndim != ndim:
        raise ValueError(f"{name} of shape {arr.shape}: give {ndim} dimensions")
    return np.ascontiguousarray(arr, dtype=np.float64)


def dispersion(scene: SceneLike, points: int = 120):
    """Normal modes and dispersion curves of a scene's lattice (``granlat dispersion``).

    Returns a dict (a list of them, one per variant, for a scene with a ``[sweep]``):
    ``summary`` (dispersion.json: f_BZ, the X and M frequencies in Hz, mode counts),
    ``modes`` (every normal mode's ``frequency_hz``, ascending), ``branch_11T``
    (periodic lattices: ``k_index`` j, ``k`` in 1/a, ``frequency_hz``), ``dispersion``
    (both Bloch branches along Γ–X–M–Γ: ``path_position`` and ``kx``, ``ky`` in 1/a,
    ``branch`` "L"/"T", ``frequency_hz``), ``warnings``. Tables are dicts of numpy
    columns. ``points``: samples on Γ–X.
    """
    s = _scene(scene)
    return _one(s, _granlat.dispersion(s, points))


def bloch(scene: SceneLike, q) -> dict:
    """Both Bloch branches of the scene's bulk lattice at wavevectors ``q`` in 1/a: any
    array whose last axis is (qx, qy) — a list (M, 2) or a grid (..., 2).

    Returns ``frequency_hz`` (..., 2) (lower, upper branch, Hz), ``polarization``
    (..., 2, 2) (unit vectors), ``longitudinal`` (...) (the index of the branch more
    nearly parallel to q).
    """
    arr = np.asarray(q)
    if arr.ndim < 1 or arr.shape[-1] != 2:
        raise ValueError(f"q of shape {arr.shape}: give wavevectors (qx, qy) on the last axis")
    lead = arr.shape[:-1]
    out = _granlat.bloch(_scene(scene), _float64("q", arr.reshape(-1, 2), 2))
    return {
        "frequency_hz": out["frequency_hz"].reshape(lead + (2,)),
        "polarization": out["polarization"].reshape(lead + (2, 2)),
        "longitudinal": out["longitudinal"].reshape(lead),
    }


def excite(scene: SceneLike, chart: Union[bool, dict, None] = None):
    """Floquet analysis of the scene's forcing (``granlat excite``): each mode a damped
    Mathieu oscillator.

    Returns a dict (a list for a sweep): ``summary`` (the dominant mode — wavevector
    ``dominant_wavevector`` in 1/a, polarization, branch, growth rate in 1/s, response
    frequency in Hz — the dominant (1,1)_T mode beside it, ``threshold_depth``,
    ``predicted_melting_time`` in s), ``growth`` (every mode's ``frequency_hz``,
    ``multiplier``, ``growth_rate`` in 1/s, ``response_frequency_hz``, ``unstable``,
    ``qx``, ``qy``, ``px``, ``py``, ``branch``), ``warnings``; with ``chart=True`` (200 x
    200) or ``chart=dict(rate_min=, rate_max=, rate_steps=, depth_max=, depth_steps=)``
    the stability chart: ``chart["rate_hz"]`` (R,), ``["depth"]`` (D,),
    ``["max_growth_rate"]`` (D, R) in 1/s, ``["dominant_frequency_hz"]`` (D, R),
    ``["unstable_undamped"]`` (D, R).
    """
    s = _scene(scene)
    return _one(s, _granlat.excite(s, chart))


def simulate(
    scene: SceneLike,
    progress: Optional[Callable[[str, int, int], Any]] = None,
    tier: Optional[str] = None,
):
    """Run the scene's ``[run]`` (``granlat simulate``).

    ``progress(label, sample, samples)`` is called about 100 times a run (an exception
    raised in it stops the run and propagates); Ctrl-C stops it with
    ``KeyboardInterrupt``. ``tier``: "modal" or "lattice" to force the planner's choice.
    Returns a dict (a list for a sweep): ``trajectory`` (:class:`Trajectory`, (T, N, 2)
    views without a copy), ``observables`` (``time`` s, ``lindemann`` γ_M, ``energy``,
    ``kinetic``, ``potential``, ``power_11T_j``), ``structure`` (``time``, ``xi`` in a,
    ``xi_box_limited``, ``psi4``), ``summary`` (summary.json), ``warnings``.
    """
    s = _scene(scene)
    return _one(s, _granlat.simulate(s, progress, tier))


def fit(
    trajectory: Optional[Trajectory] = None,
    *,
    displacements=None,
    sample_hz: Optional[float] = None,
    boundary: Optional[str] = None,
    sites=None,
    spacing: Optional[float] = None,
) -> dict:
    """Fit a trajectory (``granlat fit``): f_BZ and the damping from the (1,1)_T branch,
    k1/m and k2/m from every mode, each with its standard error.

    Give a :class:`Trajectory`, or its arrays (not both): ``displacements`` (T, N, 2) in
    units of a, ``sample_hz`` (Hz), ``boundary`` (default "periodic"), ``sites`` (N, 2;
    default the square lattice), ``spacing`` (default 1). Returns ``summary`` (fit.json:
    ``f_bz_hz``, ``f_bz_stderr_hz``, ``damping_rate``, ``damping_rate_stderr`` (1/s),
    ``k1_over_m``, ``k2_over_m`` (1/s²) with their ``_stderr``, the equipartition
    estimate, ``translation_rms_a`` (the pattern's drift, removed before the fit) and
    ``units``), ``points`` (one row per fitted (1,1)_T wavenumber), ``modes`` (every mode
    of the joint fit), ``caveats``.
    """
    arrays = {
        "displacements": displacements,
        "sample_hz": sample_hz,
        "boundary": boundary,
        "sites": sites,
        "spacing": spacing,
    }
    given = [k for k, v in arrays.items() if v is not None]
    if trajectory is None:
        if displacements is None or sample_hz is None:
            raise ValueError("fit: give a Trajectory, or displacements and sample_hz")
        trajectory = Trajectory(
            _float64("displacements", displacements, 3),
            sample_hz=sample_hz,
            boundary="periodic" if boundary is None else boundary,
            sites=None if sites is None else _float64("sites", sites, 2),
            spacing=1.0 if spacing is None else spacing,
        )
    elif not isinstance(trajectory, Trajectory):
        raise TypeError(
            f"fit: a {type(trajectory).__name__}; give a granlat.Trajectory or displacements="
        )
    elif given:
        raise ValueError(
            f"fit: a Trajectory and {', '.join(g + '=' for g in given)} contradict each "
            "other: give the Trajectory alone, or its arrays alone"
        )
    return _granlat.fit(trajectory)


def track(frames, sample_hz: float, boundary: str = "free", structure_points: int = 200) -> dict:
    """Track a stack of frames (``granlat track``): sub-pixel peaks, the square lattice of
    the first frame, every frame linked to its sites.

    ``frames``: (T, H, W) of any real dtype — unsigned and signed integers are scaled by
    their type's maximum (as an 8/16-bit PNG is read), floats and bools taken as they
    are. ``sample_hz``: the strobe rate (Hz). ``boundary``: "free" (a camera's window) or
    "periodic" (frames of a torus). Returns ``trajectory`` (units of a), ``peaks``,
    ``structure`` (ξ, Ψ₄ from the images), ``spacing_px``, ``missing``, ``spurious``.
    """
    arr = np.asarray(frames)
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"frames: dtype {arr.dtype} is not a real number type")
    if arr.ndim != 3:
        raise ValueError(f"frames of shape {arr.shape}: give (T, H, W)")
    if arr.dtype.kind in "iu":
        if arr.dtype.kind == "i" and arr.size and arr.min() < 0:
            raise ValueError("frames: negative intensities in a signed integer stack")
        scaled = arr.astype(np.float64) / float(np.iinfo(arr.dtype).max)
    else:
        scaled = np.ascontiguousarray(arr, dtype=np.float64)
    return _granlat.track(scaled, float(sample_hz), boundary, structure_points)


def read_frames(path: Union[str, os.PathLike]) -> np.ndarray:
    """A folder of 8/16-bit PNG or TIFF frames as (T, H, W) float64 intensities in [0, 1]."""
    return _granlat.read_frames(os.fspath(path))


def lammps_frames(
    dump: Union[str, os.PathLike],
    pixels_per_diameter: float = 2.0,
    full_scale: float = 12.0,
    height: str = "column",
    radius_column: str = "radius",
) -> np.ndarray:
    """Height maps (T, H, W) of a LAMMPS text dump's frames (``track --lammps-dump``):
    ``pixels_per_diameter`` px per grain diameter, white at ``full_scale`` diameters,
    ``height`` "column" or "top", the radii in the dump column ``radius_column`` (e.g.
    "v_rad")."""
    return _granlat.lammps_frames(
        os.fspath(dump), pixels_per_diameter, full_scale, height, radius_column
    )


def import_particles(
    table: Any = None,
    *,
    sample_hz: float,
    boundary: str = "free",
    frame: Any = None,
    particle: Any = None,
    x: Any = None,
    y: Any = None,
) -> dict:
    """Particle tracks to a lattice trajectory (``granlat import particles``).

    ``table``: a pandas DataFrame (trackpy's linked tracks) or any mapping with the
    columns ``frame``, ``particle``, ``x``, ``y`` — or give the four as arrays by keyword.
    ``sample_hz`` the frames' rate, ``boundary`` "free" (a window cut out of a larger
    pattern), "fixed" or "periodic" (unwrapped tracks of a torus). Returns a dict:
    ``trajectory``, ``spacing`` (a in the tracks' unit), ``particles``, ``merged``,
    ``missing_site_frames`` and ``translation_rms_a``.

    >>> r = granlat.import_particles(linked_df, sample_hz=30.0)  # doctest: +SKIP
    >>> granlat.fit(r["trajectory"])  # doctest: +SKIP
    """
    columns = {"frame": frame, "particle": particle, "x": x, "y": y}
    given = [k for k, v in columns.items() if v is not None]
    if table is not None and given:
        raise ValueError(
            f"import_particles: a table and the columns {given} by keyword: give one or the other"
        )
    if table is not None:
        missing = [k for k in columns if k not in table]
        if missing:
            raise ValueError(
                f"import_particles: the table has no column(s) {missing}: give frame, particle, x, y "
                "(trackpy's link() names them so)"
            )
        columns = {k: table[k] for k in columns}
    elif len(given) < 4:
        raise ValueError(
            "import_particles: give a table (DataFrame) or all of frame, particle, x, y"
        )
    arrays = [np.ascontiguousarray(np.asarray(columns[k], dtype=np.float64)).ravel() for k in columns]
    return _granlat.import_particles(*arrays, float(sample_hz), boundary)


def import_lammps(
    dump: Union[str, os.PathLike],
    *,
    sample_hz: Optional[float] = None,
    timestep: Optional[float] = None,
    columns: Optional[dict] = None,
    boundary: Optional[str] = None,
) -> dict:
    """A LAMMPS text dump of lattice atoms to a lattice trajectory (``granlat import
    lammps``): ``id xu yu`` (or ``x y`` with ``ix iy``; ``vx vy`` where present), the
    rate as ``sample_hz`` or the run's ``timestep`` (rate 1/(stride · dt)), ``columns``
    a dict role → dump column for other names (roles id, x, y, ix, iy, vx, vy, e.g.
    ``{"x": "v_ux", "y": "v_uy"}``), ``boundary`` else the dump header's. Returns the
    ``import_particles`` dict and ``stride``, ``unwrapped_by``, ``box``."""
    return _granlat.import_lammps(
        os.fspath(dump),
        None if sample_hz is None else float(sample_hz),
        None if timestep is None else float(timestep),
        None if columns is None else {str(k): str(v) for k, v in columns.items()},
        boundary,
    )


def dem_run(
    scene: Union[str, os.PathLike],
    out: Union[str, os.PathLike, None] = None,
    *,
    resume: bool = False,
    extend: Optional[float] = None,
    start_from: Union[str, os.PathLike, None] = None,
    overwrite: bool = False,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> dict:
    """Run a DEM scene file into its folder as ``granlat dem`` does (default
    ``results/NAME``): ``resume`` continues its checkpoint, ``extend`` adds drive periods
    to its finished run, ``start_from`` starts from another run's state.bin.
    ``progress(steps, total)``; Ctrl-C stops with ``KeyboardInterrupt`` (no finished-run
    output written; ``resume=True`` continues from the last checkpoint). Returns
    summary.json's record; :func:`dem_read` reads the rest."""
    return _granlat.dem_run(
        os.fspath(scene),
        None if out is None else os.fspath(out),
        resume=resume,
        extend=extend,
        start_from=None if start_from is None else os.fspath(start_from),
        overwrite=overwrite,
        progress=progress,
    )


def dem_read(out: Union[str, os.PathLike]) -> dict:
    """A finished DEM run's folder: ``summary``, ``trace`` (plate and centre of mass, mm,
    s), ``melting`` (γ_M, ξ in a, Ψ₄ per strobe), ``trajectory`` (the tracked lattice) and
    ``frames`` (the strobes' folder: :func:`read_frames`)."""
    return _granlat.dem_read(os.fspath(out))


def dem_tables(
    models: Union[str, os.PathLike, None] = None,
    results: Union[str, os.PathLike, None] = None,
    *,
    overwrite: bool = False,
) -> None:
    """Rewrite the tables and figures over the DEM runs in ``results`` (default
    ``results``) from the scenes of ``models`` (default ``models``), as ``granlat
    reproduce --tables`` does: dem_status.md, dem_wavelength.*, the convergence and
    LAMMPS-agreement studies, the Fig. 5 and imprint groups (runs not made yet are listed
    as such). ``overwrite`` replaces tables another command wrote."""
    _granlat.dem_tables(
        None if models is None else os.fspath(models),
        None if results is None else os.fspath(results),
        overwrite=overwrite,
    )
