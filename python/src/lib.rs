//! granlat for Python: the library's jobs as calls, numpy in and numpy out (the
//! `granlat` package's native module; `python/granlat/__init__.py` re-exports it).
//!
//! One source of truth: every call runs the library's own job (`granlat::jobs`, the
//! tables of `granlat::output`), none of the physics is written again here. Long calls
//! release the GIL and stop on Ctrl-C ([`convert::detached`]).

mod convert;
mod dem;
mod imports;
mod jobs;
mod scene;
mod trajectory;

use pyo3::prelude::*;

#[pymodule]
fn _granlat(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // An unknown GRANLAT_SIMD refuses the import, as it refuses the command line.
    granlat::simd::requested()
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<trajectory::Trajectory>()?;
    m.add_function(wrap_pyfunction!(jobs::dispersion, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::bloch, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::excite, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::fit, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::track, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::_fit_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::read_frames, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::lammps_frames, m)?)?;
    m.add_function(wrap_pyfunction!(imports::import_particles, m)?)?;
    m.add_function(wrap_pyfunction!(imports::import_lammps, m)?)?;
    m.add_function(wrap_pyfunction!(dem::dem_run, m)?)?;
    m.add_function(wrap_pyfunction!(dem::dem_read, m)?)?;
    m.add_function(wrap_pyfunction!(dem::dem_tables, m)?)?;
    Ok(())
}
