//! The fit job: f_BZ, the damping, k1/m and k2/m of a trajectory, each with its
//! standard error, and what the fit should be read with (`granlat fit`).

use super::JobError;
use crate::fit::fluctuations::{FluctuationFit, Temperature};
use crate::fit::reference::Translation;
use crate::fit::{FitError, FitReport, SpringFit};
use crate::lattice::Boundary;
use crate::trajectory::Trajectory;
use serde_json::Value;

/// A trajectory's fit.
#[derive(Debug, Clone)]
pub enum FitJob {
    /// A periodic record: f_BZ and γ from the (1,1)_T branch ([`crate::fit::fit`]),
    /// k1/m and k2/m from every mode on the symmetry lines (or why that joint fit could
    /// not run).
    Periodic {
        /// The (1,1)_T fit.
        fit: FitReport,
        /// The joint spring fit, or why there is none.
        springs: Result<SpringFit, FitError>,
        /// What the fit should be read with, one sentence each.
        caveats: Vec<String>,
        /// The record's uniform translation, removed before the fit.
        translation: Translation,
        /// The springs from the equal-time fluctuations ([`crate::fit::fluctuations`]),
        /// an estimate independent of the spectra (scaled by this fit's f_BZ when the
        /// record has no velocities), or why there is none.
        fluctuations: Result<Box<FluctuationFit>, FitError>,
    },
    /// A fixed or free record (no (1,1)_T Bloch branch): both ratios from its normal
    /// modes, f_BZ = √(k1/m)/π.
    Bounded {
        /// The normal-mode fit of both ratios.
        springs: SpringFit,
        /// What the fit should be read with, one sentence each.
        caveats: Vec<String>,
        /// The record's uniform translation (removed for a free lattice, kept for a
        /// fixed one: [`crate::fit::reference`]).
        translation: Translation,
    },
}

impl FitJob {
    /// fit.json's record of this fit of `traj`.
    pub fn record(&self, traj: &Trajectory) -> FitRecord {
        let record = match self {
            FitJob::Periodic {
                fit,
                springs,
                caveats,
                fluctuations,
                ..
            } => FitRecord {
                fluctuations: fluctuations.as_deref().ok().map(FluctuationRecord::of),
                ..FitRecord::new(traj, fit, springs, caveats)
            },
            FitJob::Bounded {
                springs, caveats, ..
            } => FitRecord::bounded(traj, springs, caveats),
        };
        record.with_translation(self.translation())
    }

    /// The record's uniform translation.
    pub fn translation(&self) -> Translation {
        match self {
            FitJob::Periodic { translation, .. } | FitJob::Bounded { translation, .. } => {
                *translation
            }
        }
    }
}

/// Fit `traj`: a periodic record by its (1,1)_T branch and the joint spring fit, a
/// fixed or free one by its normal modes; the caveats of [`crate::fit::caveats`]. The
/// record's uniform translation (drift) is removed first where it is a zero mode
/// ([`crate::fit::reference`]), and every mode's phase is taken on the lattice index,
/// so neither a drifting pattern nor tracked (non-ideal) sites change the fit.
///
/// ```
/// use granlat::jobs::{self, FitJob};
/// use granlat::scene::Scene;
///
/// // A thermal 8 x 8 periodic lattice in a Langevin bath, 200 s at 8 Hz.
/// let scene = Scene::from_toml_str(
///     "name = \"bath\"\n\
///      [lattice]\nsize = 8\nboundary = \"periodic\"\n\
///      [coupling]\nf_bz_hz = 1.8\nnext_nearest_ratio = 0.1\n\
///      [damping]\nrate = 0.3\n[bath]\ntemperature = 1e-4\nseed = 3\n\
///      [initial]\nthermal = true\n\
///      [run]\nduration = 200.0\nsample_hz = 8.0\n",
///     "bath.toml",
/// )?;
/// let run = jobs::simulate(&scene, None, &mut ())?.remove(0);
/// let traj = &run.outcome.trajectory;
/// let FitJob::Periodic { fit, .. } = jobs::fit(traj)? else { unreachable!() };
/// // The truth within five standard errors.
/// assert!((fit.f_bz.value - 1.8).abs() < 5.0 * fit.f_bz.stderr, "{:?}", fit.f_bz);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit(traj: &Trajectory) -> Result<FitJob, JobError> {
    let (record, translation) = crate::fit::reference::without_translation(traj);
    let traj = record.as_ref();
    if traj.boundary != Boundary::Periodic {
        let springs = crate::fit::fit_springs(traj)?;
        let caveats = crate::fit::caveats::caveats(traj, None, Some(&springs));
        return Ok(FitJob::Bounded {
            springs,
            caveats,
            translation,
        });
    }
    let fit = crate::fit::fit(traj)?;
    let springs = crate::fit::fit_springs(traj);
    let caveats = crate::fit::caveats::caveats(traj, Some(&fit), springs.as_ref().ok());
    let fluctuations =
        crate::fit::fluctuations::fluctuation_fit(traj, Some((fit.f_bz.value, fit.f_bz.stderr)))
            .map(Box::new);
    Ok(FitJob::Periodic {
        fit,
        springs,
        caveats,
        translation,
        fluctuations,
    })
}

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
    /// The fitted lattice's boundary ("periodic", "fixed", "free").
    #[serde(default)]
    pub boundary: Option<String>,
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
    /// The springs from the equal-time fluctuations, an estimate independent of the
    /// spectra (absent for fixed and free records and in older fits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluctuations: Option<FluctuationRecord>,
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
    /// n of the fitted n x n lattice (with `boundary`: what `granlat predict` needs of
    /// the record, so a fit written away from its trajectory/ still predicts).
    #[serde(default)]
    pub size: Option<usize>,
    /// Where the trajectory came from.
    pub source: String,
    /// √⟨|ū|²⟩ of the record's uniform translation ū(t), the mean displacement of all
    /// sites (units of a): the pattern's drift ([`crate::fit::reference`]).
    #[serde(default)]
    pub translation_rms_a: f64,
    /// Whether that translation was removed before the fit (a zero mode: periodic and
    /// free lattices), rather than kept as motion against fixed walls.
    #[serde(default)]
    pub translation_removed: bool,
    /// The unit of every quantity (a key's `_stderr` has its key's unit).
    pub units: std::collections::BTreeMap<String, String>,
}

/// fit.json's `fluctuations`: k1/m, k2/m (s⁻²) and k2/k1 from D(q) = (k_B T/m) G(q)⁻¹
/// ([`crate::fit::fluctuations`]), each with its jackknife standard error. Fields in
/// alphabetical order.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FluctuationRecord {
    /// k1/m (s⁻²).
    pub k1_over_m: f64,
    /// Its standard error.
    pub k1_over_m_stderr: f64,
    /// k2/m (s⁻²).
    pub k2_over_m: f64,
    /// Its standard error.
    pub k2_over_m_stderr: f64,
    /// k_B T/m (a² s⁻², a the record's length unit) from the velocities; null when the
    /// record has none.
    pub kt_over_m: Option<f64>,
    /// Its standard error.
    pub kt_over_m_stderr: Option<f64>,
    /// k2/k1, independent of the temperature.
    pub next_nearest_ratio: f64,
    /// Its standard error.
    pub next_nearest_ratio_stderr: f64,
    /// Where k_B T/m came from: "velocities", or "shape scaled to f_bz_hz" (k1/m set to
    /// (π f_BZ)² of the spectral fit, whose error it carries).
    pub temperature_from: String,
    /// Wavevectors used (every q ≠ 0 of the periodic lattice).
    pub wavevectors: usize,
}

impl FluctuationRecord {
    /// The record of a fluctuation fit.
    pub fn of(f: &FluctuationFit) -> FluctuationRecord {
        let (kt, kt_err, from) = match f.temperature {
            Temperature::Velocities(e) => (Some(e.value), Some(e.stderr), "velocities"),
            Temperature::ScaledTo { .. } => (None, None, "shape scaled to f_bz_hz"),
        };
        FluctuationRecord {
            k1_over_m: f.k1_over_m.value,
            k1_over_m_stderr: f.k1_over_m.stderr,
            k2_over_m: f.k2_over_m.value,
            k2_over_m_stderr: f.k2_over_m.stderr,
            kt_over_m: kt,
            kt_over_m_stderr: kt_err,
            next_nearest_ratio: f.ratio.value,
            next_nearest_ratio_stderr: f.ratio.stderr,
            temperature_from: from.to_string(),
            wavevectors: f.wavevectors,
        }
    }
}

/// fit.json's `units`.
fn units() -> std::collections::BTreeMap<String, String> {
    [
        ("damping_rate", "1/s"),
        ("f_bz_hz", "Hz"),
        ("f_bz_equipartition_hz", "Hz"),
        ("fluctuations.k1_over_m, .k2_over_m", "1/s^2"),
        ("fluctuations.kt_over_m", "a^2/s^2"),
        ("k1_over_m", "1/s^2"),
        ("k2_over_m", "1/s^2"),
        ("next_nearest_ratio", "1 (k2/k1)"),
        ("record_seconds", "s"),
        ("sample_hz", "Hz"),
        ("translation_rms_a", "a"),
        ("chi2_dof", "1"),
    ]
    .into_iter()
    .map(|(k, u)| (k.to_string(), u.to_string()))
    .collect()
}

impl FitRecord {
    /// The record with the fitted trajectory's uniform translation.
    pub fn with_translation(self, t: Translation) -> FitRecord {
        FitRecord {
            translation_rms_a: t.rms_a,
            translation_removed: t.removed,
            ..self
        }
    }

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
    fn from_springs(traj: &Trajectory, springs: Result<&SpringFit, &FitError>) -> FitRecord {
        let sp = springs.ok();
        let truth = |k: &str| traj.extra.get(k).cloned().unwrap_or(Value::Null);
        FitRecord {
            boundary: Some(traj.boundary.to_string()),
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
            fluctuations: None,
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
            size: Some(traj.size),
            source: traj.source.clone(),
            translation_rms_a: 0.0,
            translation_removed: false,
            units: units(),
        }
    }

    /// The record of fit `r` (and of the springs fit `springs`, or why it failed) of
    /// trajectory `traj`.
    pub fn new(
        traj: &Trajectory,
        r: &FitReport,
        springs: &Result<SpringFit, FitError>,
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
