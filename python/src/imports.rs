//! The data researchers bring, as calls: particle tracks (numpy columns; the package's
//! ``import_particles`` takes a pandas DataFrame) and LAMMPS dumps of lattice atoms, each
//! to a ``Trajectory`` by the library's importers (`granlat::import`), as
//! ``granlat import particles|lammps`` makes it.

use crate::convert::{detached, existing, value_error};
use crate::trajectory::{boundary, Trajectory};
use granlat::import::{atoms, particles};
use numpy::{PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::path::PathBuf;

/// The import's account as a dict: ``trajectory`` and its counts.
fn report<'py>(py: Python<'py>, imp: particles::ParticleImport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("spacing", imp.spacing)?;
    d.set_item("particles", imp.particles)?;
    d.set_item("merged", imp.merged)?;
    d.set_item("missing_site_frames", imp.missing_site_frames)?;
    d.set_item("translation_rms_a", imp.translation_rms_a)?;
    d.set_item("trajectory", Trajectory::wrap(imp.trajectory))?;
    Ok(d)
}

/// Particle tracks to a lattice trajectory (``granlat import particles``): the columns
/// ``frame``, ``particle`` (whole numbers), ``x``, ``y`` (any one length unit) as 1-D
/// float64 arrays of one length, ``sample_hz`` the frames' rate, ``boundary`` "free",
/// "fixed" or "periodic". Returns a dict: ``trajectory``, ``spacing`` (a in the tracks'
/// unit), ``particles``, ``merged`` (tracks lost and born again), ``missing_site_frames``
/// (held at their last position) and ``translation_rms_a`` (the removed drift).
#[pyfunction]
#[pyo3(signature = (frame, particle, x, y, sample_hz, boundary = "free"))]
pub fn import_particles<'py>(
    py: Python<'py>,
    frame: PyReadonlyArray1<'py, f64>,
    particle: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    sample_hz: f64,
    boundary: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let b = self::boundary(boundary)?;
    if !(sample_hz.is_finite() && (1e-6..=1e6).contains(&sample_hz)) {
        return Err(value_error(format!(
            "sample_hz = {sample_hz}: give the frames' rate, 1e-6 ..= 1e6 Hz"
        )));
    }
    let n = frame.len();
    if [particle.len(), x.len(), y.len()] != [n; 3] || n == 0 {
        return Err(value_error(format!(
            "frame, particle, x, y have {}, {}, {}, {} rows: give four columns of one length",
            n,
            particle.len(),
            x.len(),
            y.len()
        )));
    }
    let (f, p, x, y) = (
        frame.as_array(),
        particle.as_array(),
        x.as_array(),
        y.as_array(),
    );
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        let whole = |v: f64, name: &str| {
            particles::whole_number(v).ok_or_else(|| {
                value_error(format!("row {k}: {name} = {v}: it must be a whole number"))
            })
        };
        if !(x[k].is_finite() && y[k].is_finite()) {
            return Err(value_error(format!(
                "row {k}: x = {}, y = {}: positions must be finite (drop the row)",
                x[k], y[k]
            )));
        }
        rows.push(particles::ParticleRow {
            frame: whole(f[k], "frame")?,
            particle: whole(p[k], "particle")?,
            x: x[k],
            y: y[k],
            velocity: None,
        });
    }
    let imp = detached(py, |_| particles::from_rows(&rows, sample_hz, b))?.map_err(value_error)?;
    report(py, imp)
}

/// A LAMMPS text dump of lattice atoms to a lattice trajectory (``granlat import
/// lammps``): ``dump`` the file (``id xu yu``, or ``x y`` with ``ix iy``; ``vx vy``
/// read where present); ``sample_hz`` the snapshots' rate or ``timestep`` the run's dt
/// (rate 1/(stride · dt)); ``columns`` a dict role → dump column for names other than
/// LAMMPS's own (roles id, x, y, ix, iy, vx, vy; e.g. ``{"x": "v_ux"}``); ``boundary``
/// the lattice's, else the dump header's. Returns the ``import_particles`` dict and
/// ``stride`` (steps between snapshots), ``unwrapped_by``, ``box`` (x, y sides).
#[pyfunction]
#[pyo3(signature = (dump, sample_hz = None, timestep = None, columns = None, boundary = None))]
pub fn import_lammps<'py>(
    py: Python<'py>,
    dump: PathBuf,
    sample_hz: Option<f64>,
    timestep: Option<f64>,
    columns: Option<HashMap<String, String>>,
    boundary: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let rate = match (sample_hz, timestep) {
        (Some(f), None) if f.is_finite() && (1e-6..=1e6).contains(&f) => atoms::Rate::SampleHz(f),
        (None, Some(dt)) if dt.is_finite() && dt > 0.0 => atoms::Rate::Timestep(dt),
        _ => {
            return Err(value_error(format!(
                "sample_hz = {sample_hz:?}, timestep = {timestep:?}: give one, sample_hz in 1e-6 ..= 1e6 Hz or the run's timestep > 0"
            )))
        }
    };
    let mut map = atoms::Columns::default();
    let mut given: Vec<_> = columns.unwrap_or_default().into_iter().collect();
    given.sort();
    for (role, name) in given {
        map.set(&role, &name)
            .map_err(|e| value_error(format!("columns: {e}")))?;
    }
    let b = boundary.map(self::boundary).transpose()?;
    existing(&dump)?;
    let text = std::fs::read_to_string(&dump)
        .map_err(|e| value_error(format!("{}: {e}", dump.display())))?;
    let imp = detached(py, |_| atoms::from_dump(&text, &map, rate, b))?.map_err(|e| {
        value_error(format!(
            "{}: {}",
            dump.display(),
            granlat::remedy::Remedied::said(&e, &crate::convert::WORDS)
        ))
    })?;
    let (stride, by, side) = (imp.stride, imp.unwrapped_by, imp.box_side);
    let d = report(py, imp.import)?;
    d.set_item("stride", stride)?;
    d.set_item("unwrapped_by", by)?;
    d.set_item("box", side.to_vec())?;
    Ok(d)
}
