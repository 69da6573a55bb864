//! The DEM of the vibrated layer: run a scene into its folder (`granlat dem`) and read a
//! run's results back as arrays.

use crate::convert::{detached, json, table, value_error};
use crate::trajectory::Trajectory;
use granlat::dem::scene::DemScene;
use granlat::output::dem::{DemRunError, Start};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

/// Run a DEM scene file into its folder, as ``granlat dem SCENE`` does (the same files:
/// frames/, trace.csv, summary.json, the analysis and figures, state.bin; checkpoints as
/// it goes). ``out`` defaults to ``results/NAME``; ``resume`` continues the folder's
/// checkpoint.bin, ``extend`` (drive periods) extends its finished run from state.bin,
/// ``start_from`` starts from another run's state; ``overwrite`` replaces outputs another
/// command wrote (the CLI's --overwrite). ``progress(steps, total)`` is called about a
/// thousand times. Ctrl-C stops the run with ``KeyboardInterrupt``: no output of a
/// finished run is written, and ``resume=True`` continues from the last checkpoint.
/// Returns summary.json's record.
#[pyfunction]
#[pyo3(signature = (scene, out = None, *, resume = false, extend = None, start_from = None, overwrite = false, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn dem_run<'py>(
    py: Python<'py>,
    scene: PathBuf,
    out: Option<PathBuf>,
    resume: bool,
    extend: Option<f64>,
    start_from: Option<PathBuf>,
    overwrite: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    crate::convert::existing(&scene)?;
    let s = DemScene::load(&scene).map_err(value_error)?;
    let text = std::fs::read_to_string(&scene)
        .map_err(|e| value_error(format!("{}: {e}", scene.display())))?;
    let out = out.unwrap_or_else(|| Path::new("results").join(&s.name));
    if let Some(n) = extend.filter(|n| !(n.is_finite() && *n > 0.0)) {
        return Err(value_error(format!(
            "extend = {n}: give a number of drive periods > 0"
        )));
    }
    let asked = [extend.is_some(), resume, start_from.is_some()];
    if asked.iter().filter(|&&a| a).count() > 1 {
        return Err(value_error(
            "give at most one of resume, extend and start_from",
        ));
    }
    let start = Start::asked(&s, extend, false, resume, start_from);
    granlat::output::dem::claim_run(&scene, &out, &start, overwrite)
        .map_err(|e| value_error(e.message(&scene, &crate::convert::WORDS)))?;
    let done = detached(py, |stop| {
        let mut bed = granlat::output::dem::pour(&s)?;
        let (mut last, mut seen) = (0u64, 0u64);
        let mut show = |steps: u64, total: u64| {
            seen = steps;
            if stop.load(Ordering::Relaxed) {
                return ControlFlow::Break(());
            }
            if let Some(cb) = &progress {
                if steps >= last + total / 1000 || steps == total {
                    last = steps;
                    let called = Python::attach(|py| cb.call1(py, (steps, total)).map(drop));
                    if called.is_err() {
                        stop.store(true, Ordering::Relaxed);
                        return ControlFlow::Break(());
                    }
                }
            }
            ControlFlow::Continue(())
        };
        let run =
            granlat::output::dem::run_scene(&s, &text, &out, &mut bed, &start, &mut show, None);
        // The total is an estimate until the end: the last call says the run is done.
        if let (Ok(_), Some(cb)) = (&run, &progress) {
            let _ = Python::attach(|py| cb.call1(py, (seen, seen)).map(drop));
        }
        run
    })?;
    match done {
        Ok(summary) => crate::convert::record(py, &summary),
        Err(DemRunError::Stopped { path, step }) => Err(PyKeyboardInterrupt::new_err(format!(
            "{}: the DEM run was stopped at step {step}; resume=True continues it from its last checkpoint (none is written before the first checkpoint period)",
            path.display()
        ))),
        Err(e) => Err(value_error(e.message(&scene, &crate::convert::WORDS))),
    }
}

/// A finished DEM run's results from its folder: ``summary`` (summary.json), ``trace``
/// (trace.csv: ``time_s``, ``plate_z_mm``, ``com_z_mm``, ``kinetic_per_grain_mgd``[,
/// ``drive_hz``]), ``melting`` (melting.csv: ``time_s``, ``lindemann``, ``xi_a``,
/// ``psi4``, ``missing_fraction``; None without a tracked lattice), ``trajectory`` (the
/// tracked lattice's :class:`Trajectory`, or None) and ``frames`` (the strobes'
/// folder, for :func:`read_frames`).
#[pyfunction]
pub fn dem_read<'py>(py: Python<'py>, out: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    crate::convert::existing(&out)?;
    let summary_text = std::fs::read_to_string(out.join("summary.json")).map_err(|e| {
        value_error(format!(
            "{}: {e}: no finished DEM run here (run the scene first)",
            out.join("summary.json").display()
        ))
    })?;
    let summary: serde_json::Value = serde_json::from_str(&summary_text)
        .map_err(|e| value_error(format!("{}: {e}", out.join("summary.json").display())))?;
    let d = PyDict::new(py);
    d.set_item("summary", json(py, &summary)?)?;
    for name in ["trace", "melting"] {
        let path = out.join(format!("{name}.csv"));
        match std::fs::read_to_string(&path) {
            Ok(text) => d.set_item(name, table(py, &granlat::io::Csv::from_text(&text))?)?,
            Err(_) => d.set_item(name, py.None())?,
        }
    }
    let traj = out.join("trajectory");
    if traj.join("meta.json").exists() {
        let t = py
            .detach(|| granlat::trajectory::Trajectory::read(&traj))
            .map_err(value_error)?;
        d.set_item("trajectory", Trajectory::wrap(t))?;
    } else {
        d.set_item("trajectory", py.None())?;
    }
    d.set_item("frames", out.join("frames"))?;
    Ok(d)
}

/// Rewrite the tables and figures over the DEM runs in ``results`` from the scenes of
/// ``models``, as ``granlat reproduce --tables`` does (dem_status.md, dem_wavelength.*,
/// the convergence and LAMMPS-agreement studies, the Fig. 5 and imprint groups; runs not
/// made yet are listed as such). ``overwrite`` replaces tables another command wrote.
#[pyfunction]
#[pyo3(signature = (models = None, results = None, *, overwrite = false))]
pub fn dem_tables(
    py: Python<'_>,
    models: Option<PathBuf>,
    results: Option<PathBuf>,
    overwrite: bool,
) -> PyResult<()> {
    let models = models.unwrap_or_else(|| PathBuf::from("models"));
    let results = results.unwrap_or_else(|| PathBuf::from("results"));
    crate::convert::existing(&models)?;
    granlat::output::reproduce::claim_tables(&models, &results, overwrite)
        .map_err(crate::convert::remedied)?;
    py.detach(|| granlat::output::reproduce::dem_tables(&models, &results))
        .map_err(crate::convert::remedied)
}
