//! The lattice jobs as calls: dispersion, Bloch frequencies at any wavevector, excite,
//! simulate, fit, track, frames in. Each returns plain Python values and numpy arrays;
//! the tables are the CLI's (the same numbers as its CSV files).

use crate::convert::{detached, record, table, tables_into, value_error};
use crate::scene::Scene;
use crate::trajectory::{boundary, Trajectory};
use granlat::dynamics::integrate::{Observer, ObserverStop};
use granlat::dynamics::State;
use granlat::jobs::{self, ChartRequest, FitJob, SimulateHooks, TrackOptions};
use granlat::plan::Tier;
use numpy::ndarray::Array3;
use numpy::{
    PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The error of a job as Python's `ValueError` (its input, named, with the fix).
fn job_error(e: jobs::JobError) -> PyErr {
    crate::convert::remedied(e)
}

/// Normal modes and the dispersion of a scene's lattice (`granlat dispersion`).
///
/// Returns one dict per lattice (a list: one entry, or one per variant of a
/// ``[sweep]``), each with ``label``, ``summary`` (dispersion.json's record),
/// ``modes`` (every normal mode: ``mode``, ``frequency_hz`` in Hz, ascending),
/// ``branch_11T`` (periodic lattices: ``k_index`` j, ``k`` in 1/a, ``frequency_hz``)
/// and ``dispersion`` (both Bloch branches along Γ–X–M–Γ: ``path_position`` in 1/a,
/// ``kx``, ``ky`` in 1/a, ``branch`` "L"/"T", ``frequency_hz``), each a dict of numpy
/// columns. ``points`` is the number of samples on Γ–X (the CLI's ``--points``).
#[pyfunction]
#[pyo3(signature = (scene, points = 120))]
pub fn dispersion<'py>(
    py: Python<'py>,
    scene: &Scene,
    points: i64,
) -> PyResult<Bound<'py, PyList>> {
    if !(2..=100_000).contains(&points) {
        return Err(value_error(format!(
            "points = {points}: give 2 ..= 100000 samples on the Γ–X edge (the CLI's --points)"
        )));
    }
    let points = points as usize;
    let s = &scene.inner;
    let runs = detached(py, |_| jobs::dispersion(s, points))?.map_err(job_error)?;
    let out = PyList::empty(py);
    for run in &runs {
        let d = PyDict::new(py);
        d.set_item("label", &run.label)?;
        d.set_item("summary", record(py, &run.summary)?)?;
        tables_into(&d, granlat::output::dispersion::tables(run))?;
        d.set_item("warnings", run.dispersion.warnings.clone())?;
        out.append(d)?;
    }
    Ok(out)
}

/// Both Bloch branches of a scene's (bulk) lattice at any wavevectors.
///
/// ``q``: (M, 2) wavevectors in units of 1/a. Returns a dict: ``frequency_hz`` (M, 2),
/// the lower and upper branch in Hz; ``polarization`` (M, 2, 2), each branch's unit
/// polarization; ``longitudinal`` (M,), the index (0 or 1) of the branch more nearly
/// parallel to q.
#[pyfunction]
pub fn bloch<'py>(
    py: Python<'py>,
    scene: &Scene,
    q: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let shape = q.shape().to_vec();
    if shape[1] != 2 {
        return Err(value_error(format!(
            "q of shape {shape:?}: give (M, 2) wavevectors (qx, qy) in 1/a"
        )));
    }
    let qs: Vec<[f64; 2]> = q
        .as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1]])
        .collect();
    if let Some(i) = qs
        .iter()
        .position(|v| !(v[0].is_finite() && v[1].is_finite()))
    {
        return Err(value_error(format!(
            "q[{i}] is not finite: give finite wavevectors"
        )));
    }
    let lattice = granlat::lattice::Lattice::from_scene(&scene.inner);
    let modes: Vec<_> = qs
        .iter()
        .map(|&v| granlat::modes::bloch::modes_at(&lattice, v))
        .collect();
    let m = qs.len();
    let f: Vec<f64> = modes.iter().flat_map(|b| b.frequencies_hz()).collect();
    let p: Vec<f64> = modes
        .iter()
        .flat_map(|b| b.polarization.into_iter().flatten())
        .collect();
    let l: Vec<i64> = modes
        .iter()
        .zip(&qs)
        .map(|(b, &v)| b.longitudinal(v) as i64)
        .collect();
    let d = PyDict::new(py);
    d.set_item("frequency_hz", PyArray1::from_vec(py, f).reshape([m, 2])?)?;
    d.set_item(
        "polarization",
        PyArray1::from_vec(py, p).reshape([m, 2, 2])?,
    )?;
    d.set_item("longitudinal", PyArray1::from_vec(py, l))?;
    Ok(d)
}

/// The chart request of a dict (the CLI's --rate-min, --rate-max, --rate-steps,
/// --depth-max, --depth-steps), or the default 200 x 200 for `True`.
fn chart_request(chart: &Bound<'_, PyAny>) -> PyResult<Option<ChartRequest>> {
    if chart.is_none() {
        return Ok(None);
    }
    if let Ok(b) = chart.extract::<bool>() {
        return Ok(b.then(ChartRequest::default));
    }
    let d = chart.cast::<PyDict>().map_err(|_| {
        value_error("chart: give True (200 x 200) or a dict of rate_min, rate_max, rate_steps, depth_max, depth_steps")
    })?;
    let mut r = ChartRequest::default();
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "rate_min" => r.rate_min = Some(v.extract()?),
            "rate_max" => r.rate_max = Some(v.extract()?),
            "rate_steps" => r.rate_steps = v.extract()?,
            "depth_max" => r.depth_max = v.extract()?,
            "depth_steps" => r.depth_steps = v.extract()?,
            other => {
                return Err(value_error(format!(
                    "chart: unknown key {other:?}: give rate_min, rate_max, rate_steps, depth_max or depth_steps"
                )))
            }
        }
    }
    Ok(Some(r))
}

/// The Floquet analysis of a scene's forcing (`granlat excite`): every mode a damped
/// Mathieu oscillator.
///
/// Returns one dict per lattice (a list, as ``dispersion``): ``summary`` (summary.json:
/// the dominant mode with its wavevector, polarization and branch, the dominant (1,1)_T
/// mode beside it, the threshold depth, the predicted melting time in s), ``growth``
/// (growth.csv as numpy columns: every mode's ``frequency_hz``, Floquet
/// ``multiplier``, ``growth_rate`` in 1/s, ``response_frequency_hz``, ``unstable``,
/// ``qx``, ``qy`` in 1/a, ``px``, ``py``, ``branch``), ``warnings``, and with
/// ``chart`` (True for 200 x 200, or a dict of ``rate_min``, ``rate_max`` in Hz,
/// ``rate_steps``, ``depth_max``, ``depth_steps``) the stability chart as arrays:
/// ``rate_hz`` (R,), ``depth`` (D,), ``max_growth_rate`` (D, R) in 1/s,
/// ``dominant_frequency_hz`` (D, R), ``unstable_undamped`` (D, R), ``seconds``.
#[pyfunction]
#[pyo3(signature = (scene, chart = None))]
pub fn excite<'py>(
    py: Python<'py>,
    scene: &Scene,
    chart: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let request = match chart {
        Some(c) => chart_request(c)?,
        None => None,
    };
    let s = &scene.inner;
    let runs = detached(py, |_| jobs::excite(s, request.as_ref()))?.map_err(job_error)?;
    let out = PyList::empty(py);
    for run in &runs {
        let d = PyDict::new(py);
        d.set_item("label", &run.label)?;
        d.set_item("summary", record(py, &run.summary)?)?;
        d.set_item(
            "growth",
            table(py, &granlat::output::excite::growth_table(run))?,
        )?;
        d.set_item("warnings", run.warnings.clone())?;
        if let Some(c) = &run.chart {
            let (r, dp) = (c.grid.rate.steps, c.grid.depth.steps);
            let col = |v: Vec<f64>| PyArray1::from_vec(py, v).reshape([dp, r]);
            let cd = PyDict::new(py);
            cd.set_item(
                "rate_hz",
                PyArray1::from_iter(py, c.points[..r].iter().map(|p| p.rate_hz)),
            )?;
            cd.set_item(
                "depth",
                PyArray1::from_iter(py, c.points.iter().step_by(r).map(|p| p.depth)),
            )?;
            cd.set_item(
                "max_growth_rate",
                col(c.points.iter().map(|p| p.max_growth_rate).collect())?,
            )?;
            cd.set_item(
                "dominant_frequency_hz",
                col(c
                    .points
                    .iter()
                    .map(|p| p.dominant_omega / (2.0 * std::f64::consts::PI))
                    .collect())?,
            )?;
            let unstable: Vec<bool> = c.points.iter().map(|p| p.unstable_undamped).collect();
            cd.set_item(
                "unstable_undamped",
                PyArray1::from_vec(py, unstable).reshape([dp, r])?,
            )?;
            cd.set_item("seconds", c.seconds)?;
            d.set_item("chart", cd)?;
        }
        out.append(d)?;
    }
    Ok(out)
}

/// What a simulate call sees of its runs: the Python progress callback (at most ~100
/// calls a run), the stop flag of Ctrl-C, the warnings, and the first error the callback
/// raised.
struct Hooks {
    progress: Option<Py<PyAny>>,
    stop: Arc<AtomicBool>,
    warnings: Vec<String>,
    raised: Arc<Mutex<Option<PyErr>>>,
}

struct Watch {
    label: String,
    samples: usize,
    every: usize,
    progress: Option<Py<PyAny>>,
    stop: Arc<AtomicBool>,
    raised: Arc<Mutex<Option<PyErr>>>,
}

impl Observer for Watch {
    fn observe_sample(&mut self, k: usize, _: &State) -> Result<(), ObserverStop> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(ObserverStop::Interrupted);
        }
        let Some(cb) = &self.progress else {
            return Ok(());
        };
        if !k.is_multiple_of(self.every) && k + 1 != self.samples {
            return Ok(());
        }
        Python::attach(
            |py| match cb.call1(py, (&self.label, k + 1, self.samples)) {
                Ok(_) => Ok(()),
                Err(e) => {
                    let why = e.to_string();
                    *self.raised.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                    Err(ObserverStop::Failed(why))
                }
            },
        )
    }
}

impl SimulateHooks for Hooks {
    fn observer(&mut self, label: &str, samples: usize) -> Box<dyn Observer> {
        // Samples k = 0 ..= `samples` (t = 0 is the first): the trajectory's length.
        let samples = samples + 1;
        Box::new(Watch {
            label: label.to_string(),
            samples,
            every: (samples / 100).max(1),
            progress: self
                .progress
                .as_ref()
                .map(|p| Python::attach(|py| p.clone_ref(py))),
            stop: self.stop.clone(),
            raised: self.raised.clone(),
        })
    }
    fn warning(&mut self, message: &str) {
        self.warnings.push(message.to_string());
    }
}

/// The tier a name forces ("modal", "lattice"), as the CLI's --tier.
fn tier(name: Option<&str>) -> PyResult<Option<Tier>> {
    match name {
        None => Ok(None),
        Some("modal") => Ok(Some(Tier::Modal)),
        Some("lattice") => Ok(Some(Tier::Lattice)),
        Some(other) => Err(value_error(format!(
            "tier = {other:?}: give \"modal\" (exact, linear scenes), \"lattice\" (an integrator) or None (the planner's choice)"
        ))),
    }
}

/// Run a scene's ``[run]`` (`granlat simulate`): the lattice integrated, or propagated
/// mode by mode in the exact modal tier when the planner finds it linear.
///
/// ``progress(label, sample, samples)`` is called about a hundred times a run (raise in
/// it to stop the run; the exception propagates); Ctrl-C stops the run at its next
/// sample with ``KeyboardInterrupt``. ``tier`` forces "modal" or "lattice". Returns one
/// dict per run (a list, one per variant of a ``[sweep]``): ``trajectory`` (a
/// :class:`Trajectory`, its arrays views without a copy), ``observables``
/// (observables.csv as numpy columns: ``time`` in s, ``lindemann`` γ_M, ``energy``,
/// ``kinetic``, ``potential``, ``power_11T_j``), ``structure`` (``time``, ``xi`` in a,
/// ``xi_box_limited``, ``psi4``), ``summary`` (summary.json) and ``warnings``.
#[pyfunction]
#[pyo3(signature = (scene, progress = None, tier = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scene: &Scene,
    progress: Option<Py<PyAny>>,
    tier: Option<&str>,
) -> PyResult<Bound<'py, PyList>> {
    let forced = self::tier(tier)?;
    let s = &scene.inner;
    let raised = Arc::new(Mutex::new(None));
    let r2 = raised.clone();
    let result = detached(py, move |stop| {
        let mut hooks = Hooks {
            progress,
            stop,
            warnings: Vec::new(),
            raised: r2,
        };
        let runs = jobs::simulate(s, forced, &mut hooks);
        (runs, hooks.warnings)
    })?;
    if let Some(e) = raised.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(e);
    }
    let (runs, warnings) = result;
    let runs = runs.map_err(job_error)?;
    let out = PyList::empty(py);
    for run in runs {
        let d = PyDict::new(py);
        d.set_item("label", &run.label)?;
        d.set_item("summary", record(py, &run.summary)?)?;
        tables_into(&d, granlat::output::simulate::tables(&run))?;
        let mut w = warnings.clone();
        w.extend(run.warnings.iter().cloned());
        d.set_item("warnings", w)?;
        d.set_item("trajectory", Trajectory::wrap(run.outcome.trajectory))?;
        out.append(d)?;
    }
    Ok(out)
}

/// Fit a trajectory (`granlat fit`): f_BZ and the damping γ from the (1,1)_T branch,
/// k1/m and k2/m from every mode (a periodic record), or both ratios from the normal
/// modes (fixed or free).
///
/// Returns a dict: ``summary`` (fit.json's record: ``f_bz_hz``, ``f_bz_stderr_hz``,
/// ``damping_rate`` and ``damping_rate_stderr`` in 1/s, ``k1_over_m``, ``k2_over_m`` in
/// 1/s² with their ``_stderr``, the equipartition check, ``units``), ``points``
/// (dispersion_points.csv: one row per fitted (1,1)_T wavenumber), ``modes``
/// (modes_fitted.csv: every mode of the joint fit) and ``caveats``.
#[pyfunction]
pub fn fit<'py>(py: Python<'py>, trajectory: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let t = trajectory.inner.clone();
    let (job, rec) = detached(py, |_| {
        jobs::fit(&t).map(|j| {
            let r = j.record(&t);
            (j, r)
        })
    })?
    .map_err(|e| value_error(format!("trajectory: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("summary", record(py, &rec)?)?;
    let (points, springs, caveats) = match &job {
        FitJob::Periodic {
            fit,
            springs,
            caveats,
            ..
        } => (
            Some(granlat::output::fit::points_table(fit)),
            springs.as_ref().ok(),
            caveats,
        ),
        FitJob::Bounded {
            springs, caveats, ..
        } => (None, Some(springs), caveats),
    };
    let none = granlat::io::Csv::new(&[]);
    d.set_item("points", table(py, points.as_ref().unwrap_or(&none))?)?;
    match springs {
        Some(s) => d.set_item("modes", table(py, &granlat::output::fit::modes_table(s))?)?,
        None => d.set_item("modes", py.None())?,
    }
    d.set_item("caveats", caveats.clone())?;
    Ok(d)
}

/// The wall time (s) of the library's fit job alone on `trajectory` (no conversion to
/// Python values): the reference of the bench of the package's overhead
/// (python/bench/fit_overhead.py).
#[pyfunction]
pub fn _fit_seconds(py: Python<'_>, trajectory: &Trajectory) -> PyResult<f64> {
    let t = trajectory.inner.clone();
    py.detach(|| {
        let start = std::time::Instant::now();
        let job = jobs::fit(&t).map(|j| j.record(&t));
        let took = start.elapsed().as_secs_f64();
        job.map(|_| took)
    })
    .map_err(job_error)
}

/// Track a stack of frames (`granlat track`): peaks found and localized to sub-pixel
/// precision, the square lattice identified in the first frame, every frame linked to
/// its sites.
///
/// ``frames``: (T, H, W) intensities as float64 (the package's ``granlat.track``
/// takes any numeric dtype and scales integers by their type's maximum, as a PNG/TIFF
/// is read); ``sample_hz`` the strobe rate (Hz); ``boundary`` "free" (a camera's
/// window, the default) or "periodic" (frames of a torus). Returns a dict:
/// ``trajectory`` (units of a), ``peaks`` (peaks.csv: ``frame``, ``x_px``, ``y_px``,
/// ``amplitude``, ``sigma_px``, ``error_px``, ``site``), ``structure`` (ξ, Ψ₄ from the
/// images), ``spacing_px``, ``missing`` and ``spurious``.
#[pyfunction]
#[pyo3(signature = (frames, sample_hz, boundary = "free", structure_points = 200))]
pub fn track<'py>(
    py: Python<'py>,
    frames: PyReadonlyArray3<'py, f64>,
    sample_hz: f64,
    boundary: &str,
    structure_points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let b = self::boundary(boundary)?;
    if !(sample_hz.is_finite() && sample_hz > 0.0) {
        return Err(job_error(jobs::JobError::StrobeRate(sample_hz)));
    }
    let a = frames.as_array();
    let (t, h, w) = a.dim();
    if t == 0 || h < 2 || w < 2 {
        return Err(value_error(format!(
            "frames of shape {:?}: give (T, H, W) with T >= 1 frames of at least 2 x 2 px",
            [t, h, w]
        )));
    }
    if let Some(i) = a.iter().position(|x| !x.is_finite()) {
        return Err(value_error(format!(
            "frames hold a non-finite intensity (frame {}, row {}, column {}): clean the frames first",
            i / (h * w),
            (i / w) % h,
            i % w
        )));
    }
    let stack: Vec<granlat::imaging::Frame> = (0..t)
        .map(|k| granlat::imaging::Frame {
            width: w,
            height: h,
            pixels: a
                .index_axis(numpy::ndarray::Axis(0), k)
                .iter()
                .copied()
                .collect(),
        })
        .collect();
    let options = TrackOptions {
        boundary: b,
        structure_points,
        ..TrackOptions::new(sample_hz)
    };
    let job = detached(py, |_| jobs::track(&stack, &options))?
        .map_err(|e| value_error(format!("frames: {e}")))?;
    let d = PyDict::new(py);
    d.set_item(
        "peaks",
        table(py, &granlat::output::track::peaks_table(&job))?,
    )?;
    d.set_item(
        "structure",
        table(py, &granlat::output::structure_table(&job.structure))?,
    )?;
    d.set_item("spacing_px", job.tracked.lattice.spacing_px())?;
    d.set_item("missing", job.tracked.missing)?;
    d.set_item("spurious", job.tracked.spurious)?;
    d.set_item("trajectory", Trajectory::wrap(job.tracked.trajectory))?;
    Ok(d)
}

/// A (T, H, W) float64 array of frames, from the library's frames.
fn stack<'py>(
    py: Python<'py>,
    frames: Vec<granlat::imaging::Frame>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let (h, w) = frames.first().map_or((0, 0), |f| (f.height, f.width));
    let t = frames.len();
    let flat: Vec<f64> = frames.into_iter().flat_map(|f| f.pixels).collect();
    let a = Array3::from_shape_vec((t, h, w), flat).map_err(value_error)?;
    Ok(PyArray3::from_owned_array(py, a))
}

/// Read a folder of frames (8/16-bit PNG or TIFF, in time order by their names) as a
/// (T, H, W) float64 array of intensities in [0, 1], as ``granlat track`` reads them.
#[pyfunction]
pub fn read_frames<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyArray3<f64>>> {
    crate::convert::existing(&path)?;
    let frames = detached(py, |_| granlat::imaging::read_stack(&path))?.map_err(value_error)?;
    stack(py, frames)
}

/// The height maps of a LAMMPS text dump's frames (``granlat track --lammps-dump``):
/// (T, H, W) float64, ``pixels_per_diameter`` px per grain diameter (0.5 to 16), white
/// at ``full_scale`` diameters above the lowest grain, ``height`` "column" (the solid
/// thickness above each pixel) or "top" (the highest grain surface); the radii in the
/// dump column ``radius_column``.
#[pyfunction]
#[pyo3(signature = (dump, pixels_per_diameter = 2.0, full_scale = 12.0, height = "column", radius_column = "radius"))]
pub fn lammps_frames<'py>(
    py: Python<'py>,
    dump: PathBuf,
    pixels_per_diameter: f64,
    full_scale: f64,
    height: &str,
    radius_column: &str,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    use granlat::dem::camera::HeightEstimate;
    crate::convert::existing(&dump)?;
    let h = match height {
        "column" => HeightEstimate::Column,
        "top" => HeightEstimate::Top,
        other => {
            return Err(value_error(format!(
                "height = {other:?}: give \"column\" or \"top\""
            )))
        }
    };
    let frames = detached(py, |_| {
        granlat::output::frames::read_lammps_dump(
            &dump,
            pixels_per_diameter,
            full_scale,
            h,
            radius_column,
        )
    })?
    .map_err(crate::convert::remedied)?;
    stack(py, frames)
}
