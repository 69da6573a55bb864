//! The files of a fit: `fit.json` ([`FitRecord`]), `dispersion_points.csv` (one row per
//! fitted wavenumber) and `fit.png`/`fit.svg` (the fitted (1,1)_T dispersion).

use super::OutputError;
use crate::fit::{Estimator, FitReport};
use crate::io::{self, num, Csv};
use crate::trajectory::Trajectory;
use serde_json::Value;
use std::path::Path;

/// What the fit was, in words (fit.json's `method`).
pub const METHOD: &str = "de-biased Whittle fit per k (band of ±10 line widths), f_BZ by weighted least squares; equipartition as an independent check; matrix pencil for modes with fewer than 8 periods in the record";

/// The model's true values a trajectory of a simulated lattice carries in its meta.json
/// (null for data).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelTruth {
    /// True damping rate (s⁻¹).
    pub damping_rate: Value,
    /// True f_BZ (Hz).
    pub f_bz_hz: Value,
}

/// fit.json. Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitRecord {
    /// χ² per degree of freedom of the damping fit.
    pub damping_chi2_dof: f64,
    /// Fitted damping rate γ (s⁻¹).
    pub damping_rate: f64,
    /// Its standard error (s⁻¹).
    pub damping_rate_stderr: f64,
    /// The Whittle and equipartition estimates of f_BZ differ by more than 3 σ combined.
    pub estimators_disagree: bool,
    /// χ² per degree of freedom of the f_BZ fit.
    pub f_bz_chi2_dof: f64,
    /// f_BZ from equipartition of the mode powers (Hz).
    pub f_bz_equipartition_hz: f64,
    /// Its standard error (Hz).
    pub f_bz_equipartition_stderr_hz: f64,
    /// f_BZ from the dispersion fit (Hz); k1/m = (π f_BZ)².
    pub f_bz_hz: f64,
    /// Its standard error (Hz).
    pub f_bz_stderr_hz: f64,
    /// The method, in words ([`METHOD`]).
    pub method: String,
    /// The model's true values, when the trajectory has them.
    pub model_truth: ModelTruth,
    /// Wavenumbers fitted.
    pub points: usize,
    /// Record length (s).
    pub record_seconds: f64,
    /// Sampling rate (Hz).
    pub sample_hz: f64,
    /// Samples in the record.
    pub samples: usize,
    /// Where the trajectory came from.
    pub source: String,
}

impl FitRecord {
    /// The record of fit `r` of trajectory `traj`.
    pub fn new(traj: &Trajectory, r: &FitReport) -> FitRecord {
        let truth = |k: &str| traj.extra.get(k).cloned().unwrap_or(Value::Null);
        FitRecord {
            damping_chi2_dof: r.damping.chi2_dof,
            damping_rate: r.damping.value,
            damping_rate_stderr: r.damping.stderr,
            estimators_disagree: r.disagree,
            f_bz_chi2_dof: r.f_bz.chi2_dof,
            f_bz_equipartition_hz: r.f_bz_equipartition.value,
            f_bz_equipartition_stderr_hz: r.f_bz_equipartition.stderr,
            f_bz_hz: r.f_bz.value,
            f_bz_stderr_hz: r.f_bz.stderr,
            method: METHOD.into(),
            model_truth: ModelTruth {
                damping_rate: truth("damping_rate"),
                f_bz_hz: truth("f_bz_hz"),
            },
            points: r.points.len(),
            record_seconds: traj.samples() as f64 / traj.sample_hz,
            sample_hz: traj.sample_hz,
            samples: traj.samples(),
            source: traj.source.clone(),
        }
    }
}

/// Write fit `r` of `traj` into `out`: fit.json, dispersion_points.csv, fit.png/svg.
pub fn write(traj: &Trajectory, r: &FitReport, out: &Path) -> Result<(), OutputError> {
    let title = format!(
        "{}: fitted (1,1)_T dispersion, {} samples at {} Hz",
        traj.extra
            .get("scene")
            .and_then(|v| v.as_str())
            .unwrap_or("trajectory"),
        traj.samples(),
        traj.sample_hz
    );
    let mut csv = Csv::new(&[
        "k_index",
        "k",
        "frequency_hz",
        "frequency_stderr_hz",
        "damping_rate",
        "damping_stderr",
        "method",
    ]);
    for p in &r.points {
        let method = match p.method {
            Estimator::Whittle => "whittle",
            Estimator::Pencil => "pencil",
        };
        csv.row(&[
            &p.k_index,
            &num(p.k),
            &num(p.frequency_hz),
            &num(p.frequency_stderr_hz),
            &num(p.damping_rate),
            &num(p.damping_stderr),
            &method,
        ]);
    }
    // The figure first: a figure that cannot be drawn leaves no half set of files.
    let fig = crate::plot::render(
        "fit.png",
        crate::plot::fit::SIZE,
        |d| crate::plot::fit::draw(d, r, traj.size, &title),
        |d| crate::plot::fit::draw(d, r, traj.size, &title),
    )?;
    io::ensure_dir(out)?;
    csv.write(&out.join("dispersion_points.csv"))?;
    io::write_json(&out.join("fit.json"), &FitRecord::new(traj, r))?;
    io::write_atomic(&out.join("fit.png"), &fig.png)?;
    io::write_atomic(&out.join("fit.svg"), fig.svg.as_bytes())?;
    Ok(())
}
