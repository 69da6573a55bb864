//! The files of a fit: `fit.json` ([`FitRecord`]: f_BZ and γ from the (1,1)_T branch,
//! k1/m, k2/m and k2/k1 from every resolved mode), `dispersion_points.csv` (one row per
//! fitted (1,1)_T wavenumber), `modes_fitted.csv` (every mode of the joint fit) and
//! `fit.png`/`fit.svg` (the (1,1)_T dispersion beside both branches along Γ–X–M–Γ).

use super::OutputError;
use crate::fit::{Estimator, FitReport, SpringFit};
use crate::io::{self, num, Csv};
use crate::trajectory::Trajectory;
use serde_json::Value;
use std::path::Path;

/// The columns of dispersion_points.csv.
const DISPERSION_COLUMNS: [&str; 7] = [
    "k_index",
    "k",
    "frequency_hz",
    "frequency_stderr_hz",
    "damping_rate",
    "damping_stderr",
    "method",
];

/// The files a fit writes ([`write()`], [`write_bounded`]).
pub const FILES: &[&str] = &[
    "fit.json",
    "fit.png",
    "fit.svg",
    "dispersion_points.csv",
    "modes_fitted.csv",
];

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
    /// True k2/k1.
    pub next_nearest_ratio: Value,
}

/// fit.json. Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitRecord {
    /// What the fit should be read with ([`crate::fit::caveats::caveats`]), one sentence
    /// each; empty when every check of the record passed.
    pub caveats: Vec<String>,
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
    /// k1/m (s⁻²) from every resolved mode (null when the joint fit could not run).
    pub k1_over_m: Option<f64>,
    /// Its standard error.
    pub k1_over_m_stderr: Option<f64>,
    /// k2/m (s⁻²), null when the record does not support it (`k2_reason`).
    pub k2_over_m: Option<f64>,
    /// Its standard error.
    pub k2_over_m_stderr: Option<f64>,
    /// Why k2 is not given (null when it is).
    pub k2_reason: Option<String>,
    /// The method, in words ([`METHOD`]).
    pub method: String,
    /// The model's true values, when the trajectory has them.
    pub model_truth: ModelTruth,
    /// k2/k1 (the scene key `coupling.next_nearest_ratio`), null without support.
    pub next_nearest_ratio: Option<f64>,
    /// Its standard error.
    pub next_nearest_ratio_stderr: Option<f64>,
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
    /// The unit of every quantity (a key's `_stderr` has its key's unit).
    pub units: std::collections::BTreeMap<String, String>,
}

/// fit.json's `units`.
fn units() -> std::collections::BTreeMap<String, String> {
    [
        ("damping_rate", "1/s"),
        ("f_bz_hz", "Hz"),
        ("f_bz_equipartition_hz", "Hz"),
        ("k1_over_m", "1/s^2"),
        ("k2_over_m", "1/s^2"),
        ("next_nearest_ratio", "1 (k2/k1)"),
        ("record_seconds", "s"),
        ("sample_hz", "Hz"),
        ("chi2_dof", "1"),
    ]
    .into_iter()
    .map(|(k, u)| (k.to_string(), u.to_string()))
    .collect()
}

impl FitRecord {
    /// The record of a fixed or free lattice's fit of both ratios: f_BZ = √(k1/m)/π
    /// (σ_f = σ_k1 / (2π² f_BZ)), the damping and the (1,1)_T keys null.
    pub fn bounded(traj: &Trajectory, s: &SpringFit, caveats: &[String]) -> FitRecord {
        let (f_bz, f_err) = s.f_bz_hz();
        let (f_eq, f_eq_err) = s
            .equipartition
            .map_or((f64::NAN, f64::NAN), |(e1, _)| crate::fit::f_bz_of(e1));
        FitRecord {
            estimators_disagree: s.disagree,
            f_bz_chi2_dof: s.k1_over_m.chi2_dof,
            f_bz_equipartition_hz: f_eq,
            f_bz_equipartition_stderr_hz: f_eq_err,
            f_bz_hz: f_bz,
            f_bz_stderr_hz: f_err,
            points: s.points.len(),
            caveats: caveats.to_vec(),
            ..FitRecord::from_springs(traj, Ok(s))
        }
    }

    /// The springs part of a record, the (1,1)_T and damping keys NaN (null in JSON).
    fn from_springs(traj: &Trajectory, springs: Result<&SpringFit, &String>) -> FitRecord {
        let sp = springs.ok();
        let truth = |k: &str| traj.extra.get(k).cloned().unwrap_or(Value::Null);
        FitRecord {
            caveats: Vec::new(),
            damping_chi2_dof: f64::NAN,
            damping_rate: f64::NAN,
            damping_rate_stderr: f64::NAN,
            estimators_disagree: false,
            f_bz_chi2_dof: f64::NAN,
            f_bz_equipartition_hz: f64::NAN,
            f_bz_equipartition_stderr_hz: f64::NAN,
            f_bz_hz: f64::NAN,
            f_bz_stderr_hz: f64::NAN,
            k1_over_m: sp.map(|s| s.k1_over_m.value),
            k1_over_m_stderr: sp.map(|s| s.k1_over_m.stderr),
            k2_over_m: sp.and_then(|s| s.k2_over_m.map(|e| e.value)),
            k2_over_m_stderr: sp.and_then(|s| s.k2_over_m.map(|e| e.stderr)),
            k2_reason: match springs {
                Ok(s) => s.k2_reason.clone(),
                Err(e) => Some(format!("no joint fit: {e}")),
            },
            method: METHOD.into(),
            model_truth: ModelTruth {
                damping_rate: truth("damping_rate"),
                f_bz_hz: truth("f_bz_hz"),
                next_nearest_ratio: truth("next_nearest_ratio"),
            },
            next_nearest_ratio: sp.and_then(|s| s.ratio.map(|e| e.value)),
            next_nearest_ratio_stderr: sp.and_then(|s| s.ratio.map(|e| e.stderr)),
            points: 0,
            record_seconds: traj.samples() as f64 / traj.sample_hz,
            sample_hz: traj.sample_hz,
            samples: traj.samples(),
            source: traj.source.clone(),
            units: units(),
        }
    }

    /// The record of fit `r` (and of the springs fit `springs`, or why it failed) of
    /// trajectory `traj`.
    pub fn new(
        traj: &Trajectory,
        r: &FitReport,
        springs: &Result<SpringFit, String>,
        caveats: &[String],
    ) -> FitRecord {
        FitRecord {
            caveats: caveats.to_vec(),
            damping_chi2_dof: r.damping.chi2_dof,
            damping_rate: r.damping.value,
            damping_rate_stderr: r.damping.stderr,
            estimators_disagree: r.disagree,
            f_bz_chi2_dof: r.f_bz.chi2_dof,
            f_bz_equipartition_hz: r.f_bz_equipartition.value,
            f_bz_equipartition_stderr_hz: r.f_bz_equipartition.stderr,
            f_bz_hz: r.f_bz.value,
            f_bz_stderr_hz: r.f_bz.stderr,
            points: r.points.len(),
            ..FitRecord::from_springs(traj, springs.as_ref())
        }
    }
}

/// Write fit `r` and springs fit `springs` of `traj` into `out`: fit.json,
/// dispersion_points.csv, modes_fitted.csv (every mode of the joint fit), fit.png/svg.
pub fn write(
    traj: &Trajectory,
    r: &FitReport,
    springs: &Result<SpringFit, String>,
    caveats: &[String],
    out: &Path,
) -> Result<(), OutputError> {
    let title = format!(
        "{}: fitted (1,1)_T dispersion, {} samples at {} Hz",
        traj.extra
            .get("scene")
            .and_then(|v| v.as_str())
            .unwrap_or("trajectory"),
        traj.samples(),
        traj.sample_hz
    );
    let mut csv = Csv::new(&DISPERSION_COLUMNS);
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
    let geometry = (traj.size, traj.spacing);
    let fig = match springs {
        Ok(s) => crate::plot::render(
            "fit.png",
            crate::plot::fit::SIZE_BOTH,
            |d| crate::plot::fit::draw_both(d, r, s, geometry, &title),
            |d| crate::plot::fit::draw_both(d, r, s, geometry, &title),
        )?,
        Err(_) => crate::plot::render(
            "fit.png",
            crate::plot::fit::SIZE,
            |d| crate::plot::fit::draw(d, r, traj.size, &title),
            |d| crate::plot::fit::draw(d, r, traj.size, &title),
        )?,
    };
    io::ensure_dir(out)?;
    csv.write(&out.join("dispersion_points.csv"))?;
    if let Ok(s) = springs {
        modes_csv(s).write(&out.join("modes_fitted.csv"))?;
    }
    io::write_json(
        &out.join("fit.json"),
        &FitRecord::new(traj, r, springs, caveats),
    )?;
    io::write_atomic(&out.join("fit.png"), &fig.png)?;
    io::write_atomic(&out.join("fit.svg"), fig.svg.as_bytes())?;
    Ok(())
}

/// modes_fitted.csv: every mode of the joint fit (`line` is `mode` and `mode` its index
/// for a fixed or free lattice, whose modes have no q; q and p are then empty).
fn modes_csv(s: &SpringFit) -> Csv {
    let mut modes = Csv::new(&[
        "line",
        "qx",
        "qy",
        "px",
        "py",
        "alpha",
        "beta",
        "frequency_hz",
        "frequency_stderr_hz",
        "equipartition_hz",
        "mode",
    ]);
    for p in &s.points {
        let line = p.line.name();
        let bloch = |x: f64| {
            if p.mode.is_some() {
                String::new()
            } else {
                num(x)
            }
        };
        modes.row(&[
            &line,
            &bloch(p.q[0]),
            &bloch(p.q[1]),
            &bloch(p.polarization[0]),
            &bloch(p.polarization[1]),
            &num(p.alpha),
            &num(p.beta),
            &num(p.frequency_hz),
            &num(p.frequency_stderr_hz),
            &p.equipartition_hz.map_or(String::new(), |e| num(e.0)),
            &p.mode.map_or(String::new(), |m| m.to_string()),
        ]);
    }
    modes
}

/// Write the fit of a fixed or free record `traj` (no (1,1)_T Bloch branch: both
/// ratios from its normal modes) into `out`: fit.json (f_BZ = √(k1/m)/π and its error,
/// the damping keys null), modes_fitted.csv and fit.png/svg (every mode against the
/// fitted model), and dispersion_points.csv with its header only (a bounded lattice has
/// no (1,1)_T Bloch points; the file keeps the interface and replaces a stale one).
pub fn write_bounded(
    traj: &Trajectory,
    s: &SpringFit,
    caveats: &[String],
    out: &Path,
) -> Result<(), OutputError> {
    let title = format!(
        "{}: normal modes of the {} lattice, {} samples at {} Hz",
        traj.extra
            .get("scene")
            .and_then(|v| v.as_str())
            .unwrap_or("trajectory"),
        traj.boundary,
        traj.samples(),
        traj.sample_hz
    );
    let fig = crate::plot::render(
        "fit.png",
        crate::plot::fit::SIZE,
        |d| crate::plot::fit::draw_normal_modes(d, s, &title),
        |d| crate::plot::fit::draw_normal_modes(d, s, &title),
    )?;
    io::ensure_dir(out)?;
    modes_csv(s).write(&out.join("modes_fitted.csv"))?;
    io::write_json(&out.join("fit.json"), &FitRecord::bounded(traj, s, caveats))?;
    io::write_atomic(&out.join("fit.png"), &fig.png)?;
    io::write_atomic(&out.join("fit.svg"), fig.svg.as_bytes())?;
    Csv::new(&DISPERSION_COLUMNS).write(&out.join("dispersion_points.csv"))?;
    Ok(())
}
