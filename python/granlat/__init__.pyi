"""Type stubs of the granlat package (see the docstrings for units and returns)."""

import os
from typing import Any, Callable, Optional, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike[str]]
Table = dict[str, Union[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.bool_], list[str]]]

class Scene:
    """A lattice scene, validated as the command line validates a file."""

    def __init__(self, tables: Optional[dict[str, Any]] = None, /, **kwargs: Any) -> None: ...
    @staticmethod
    def from_toml(text: str) -> Scene: ...
    @staticmethod
    def read(path: PathLike) -> Scene: ...
    @property
    def name(self) -> str: ...
    @property
    def toml(self) -> str: ...
    @property
    def size(self) -> int: ...
    @property
    def boundary(self) -> str: ...
    @property
    def variants(self) -> list[str]: ...

class Trajectory:
    """Strobed displacements of an n x n lattice (units of a, time in s)."""

    def __init__(
        self,
        displacements: npt.NDArray[np.float64],
        *,
        sample_hz: float,
        boundary: str = "periodic",
        sites: Optional[npt.NDArray[np.float64]] = None,
        spacing: float = 1.0,
        velocities: Optional[npt.NDArray[np.float64]] = None,
        source: str = "python",
    ) -> None: ...
    @staticmethod
    def read(path: PathLike) -> Trajectory: ...
    def write(self, path: PathLike, *, overwrite: bool = False) -> None: ...
    @property
    def displacements(self) -> npt.NDArray[np.float64]:
        """(T, N, 2) in units of a: a read-only view, no copy."""
    @property
    def velocities(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def sites(self) -> npt.NDArray[np.float64]: ...
    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def sample_hz(self) -> float: ...
    @property
    def size(self) -> int: ...
    @property
    def spacing(self) -> float: ...
    @property
    def boundary(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def meta(self) -> dict[str, Any]: ...
    def __len__(self) -> int: ...

SceneLike = Union[Scene, dict[str, Any], PathLike]

def dispersion(scene: SceneLike, points: int = 120) -> Union[dict[str, Any], list[dict[str, Any]]]:
    """Normal modes and dispersion curves: summary, modes, branch_11T, dispersion (Hz, 1/a)."""

def bloch(scene: SceneLike, q: npt.ArrayLike) -> dict[str, npt.NDArray[Any]]:
    """Both Bloch branches at wavevectors q (..., 2) in 1/a: frequency_hz (..., 2), polarization (..., 2, 2), longitudinal (...)."""

def excite(
    scene: SceneLike, chart: Union[bool, dict[str, Union[int, float]], None] = None
) -> Union[dict[str, Any], list[dict[str, Any]]]:
    """Floquet analysis: summary, growth (every mode, growth_rate in 1/s), chart arrays (D, R)."""

def simulate(
    scene: SceneLike,
    progress: Optional[Callable[[str, int, int], Any]] = None,
    tier: Optional[str] = None,
) -> Union[dict[str, Any], list[dict[str, Any]]]:
    """Run the scene's [run]: trajectory (Trajectory), observables, structure, summary, warnings."""

def fit(
    trajectory: Optional[Trajectory] = None,
    *,
    displacements: Optional[npt.ArrayLike] = None,
    sample_hz: Optional[float] = None,
    boundary: Optional[str] = None,
    sites: Optional[npt.ArrayLike] = None,
    spacing: Optional[float] = None,
) -> dict[str, Any]:
    """f_BZ (Hz), γ (1/s), k1/m and k2/m (1/s²) with standard errors: summary, points, modes, caveats.
    A Trajectory or its arrays, not both (ValueError)."""

def track(
    frames: npt.ArrayLike, sample_hz: float, boundary: str = "free", structure_points: int = 200
) -> dict[str, Any]:
    """Frames (T, H, W) of any real dtype to a trajectory: trajectory, peaks, structure, spacing_px."""

def read_frames(path: PathLike) -> npt.NDArray[np.float64]:
    """A folder of PNG/TIFF frames as (T, H, W) float64 in [0, 1]."""

def lammps_frames(
    dump: PathLike,
    pixels_per_diameter: float = 2.0,
    full_scale: float = 12.0,
    height: str = "column",
    radius_column: str = "radius",
) -> npt.NDArray[np.float64]:
    """Height maps (T, H, W) of a LAMMPS text dump's frames."""

def import_particles(
    table: Any = None,
    *,
    sample_hz: float,
    boundary: str = "free",
    frame: Any = None,
    particle: Any = None,
    x: Any = None,
    y: Any = None,
) -> dict[str, Any]:
    """Particle tracks (a DataFrame or four columns) to a lattice trajectory."""

def import_lammps(
    dump: PathLike,
    *,
    sample_hz: Optional[float] = None,
    timestep: Optional[float] = None,
    columns: Optional[dict[str, str]] = None,
    boundary: Optional[str] = None,
) -> dict[str, Any]:
    """A LAMMPS text dump of lattice atoms to a lattice trajectory."""

def dem_run(
    scene: PathLike,
    out: Optional[PathLike] = None,
    *,
    resume: bool = False,
    extend: Optional[float] = None,
    start_from: Optional[PathLike] = None,
    overwrite: bool = False,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> dict[str, Any]:
    """Run a DEM scene into its folder as `granlat dem` does; returns summary.json's record."""

def dem_read(out: PathLike) -> dict[str, Any]:
    """A finished DEM run: summary, trace, melting, trajectory, frames."""

def dem_tables(
    models: Optional[PathLike] = None,
    results: Optional[PathLike] = None,
    *,
    overwrite: bool = False,
) -> None:
    """The tables and figures over the DEM runs in results (`granlat reproduce --tables`)."""
