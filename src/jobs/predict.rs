//! The prediction job: from a fitted lattice (the spring/mass ratios and the damping of
//! any record's fit, with their standard errors) and a frequency-modulated drive, the
//! lattice model predicts which mode grows, at which response frequency, how fast, from
//! which modulation depth, and — given the record's fluctuation level — when γ_M would
//! cross the melting line; each with the band the fit's errors give (`granlat predict`).
//!
//! **The band.** The fit's errors are propagated by sampling: k1/m, k2/m and γ drawn as
//! independent normals of the fitted means and standard errors (fit.json records no
//! covariance between them; the joint fit's k1–k2 correlation is left out, which widens
//! or narrows the band by at most the correlation's share), each sample's lattice analysed
//! as the excite job does. Reported: the prediction at the fitted values, the 16th and
//! 84th percentiles over the samples (a 1σ band) and the 2.5th and 97.5th (2σ), and how
//! often the predicted mode is the dominant one.
//!
//! **The one free link.** A DEM or experiment modulates the drive frequency, f_d ± f_ms;
//! the lattice model modulates its springs, 1 + h cos Ω t. With the pattern's stiffness
//! following f_BZ² and S = d ln f_BZ / d ln f_d, h = 2 S f_ms / f_d (as a scene's
//! `[forcing]` with drive_hz, span_hz and sensitivity). S is the model's one free number:
//! measured from quiescent records at two or more f_d where they exist, else an assumption
//! the prediction states. Which mode grows and its response frequency f_mr/2 do not
//! depend on it beyond the threshold; the growth rate and the melting time do.

use super::JobError;
use crate::excite::{self, Drive, ModeBranch, SceneAnalysis, MELTING_LINDEMANN};
use crate::lattice::{Boundary, Lattice, Springs};
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

/// A value and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// Its standard error (0: taken as exact).
    pub stderr: f64,
}

/// The fitted lattice a prediction starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedLattice {
    /// Sites per side.
    pub size: usize,
    /// Its boundary.
    pub boundary: Boundary,
    /// k1/m (s⁻²).
    pub k1_over_m: Measured,
    /// k2/m (s⁻²).
    pub k2_over_m: Measured,
    /// The damping rate γ (s⁻¹).
    pub damping: Measured,
}

/// How deep the springs are modulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Depth {
    /// The lattice model's h directly.
    Given(f64),
    /// From the drive's span: h = 2 S f_ms / f_d.
    Span {
        /// f_ms (Hz).
        span_hz: f64,
        /// S = d ln f_BZ / d ln f_d (measured, or an assumption).
        sensitivity: f64,
    },
}

/// The frequency-modulated drive to predict for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FmDrive {
    /// f_d (Hz).
    pub drive_hz: f64,
    /// f_mr (Hz).
    pub rate_hz: f64,
    /// The depth.
    pub depth: Depth,
}

impl FmDrive {
    /// The springs' modulation depth h (|h|; a negative S shifts the phase only).
    pub fn h(&self) -> f64 {
        match self.depth {
            Depth::Given(h) => h,
            Depth::Span {
                span_hz,
                sensitivity,
            } => (2.0 * sensitivity * span_hz / self.drive_hz).abs(),
        }
    }
}

/// What to predict with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictOptions {
    /// Lattices drawn from the fit's errors.
    pub samples: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// The record's measured γ_M before the drive (its fluctuation level): sets the
    /// thermal level k_BT the growth starts from (None: no melting time).
    pub lindemann: Option<f64>,
}

impl Default for PredictOptions {
    /// 64 draws, seed 1, no fluctuation level.
    fn default() -> PredictOptions {
        PredictOptions {
            samples: 64,
            seed: 1,
            lindemann: None,
        }
    }
}

/// A quantity predicted at the fitted values, with its 1σ band over the draws.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Band {
    /// At the fitted values.
    pub value: f64,
    /// 16th percentile over the draws.
    pub low: f64,
    /// 84th percentile over the draws.
    pub high: f64,
    /// 2.5th percentile over the draws (the 2σ band).
    pub low_2sigma: f64,
    /// 97.5th percentile over the draws.
    pub high_2sigma: f64,
}

/// The mode predicted to grow fastest.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PredictedMode {
    /// `11T`, `L`, `T` or `normal` (see [`ModeBranch`]).
    pub branch: String,
    /// (1,1)_T index j, when it is one.
    #[serde(rename = "k_index_11T")]
    pub k_index_11t: Option<usize>,
    /// Wavevector (qx, qy) in the first zone, 1/a (periodic lattices).
    pub wavevector: Option<[f64; 2]>,
    /// Unit polarization (periodic lattices).
    pub polarization: Option<[f64; 2]>,
    /// Fraction of the draws in which this mode (branch and |q| components) dominates.
    pub share: f64,
}

/// prediction.json. Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Prediction {
    /// What the prediction assumes, in words (the link h ↔ f_ms, the independent draws).
    pub assumptions: Vec<String>,
    /// The modulation depth h of the springs.
    pub depth: f64,
    /// The dominant mode at the fitted values.
    pub dominant: PredictedMode,
    /// Its frequency (Hz).
    pub frequency_hz: Band,
    /// Its growth rate (s⁻¹).
    pub growth_rate: Band,
    /// Predicted time until ⟨γ_M⟩ reaches 0.1 (s), with its band over the draws that
    /// melt; null without a fluctuation level or when it never does.
    pub melting_time_s: Option<Band>,
    /// Fraction of the draws with a melting time.
    pub melting_share: f64,
    /// f_mr (Hz).
    pub rate_hz: f64,
    /// The frequency it responds at (Hz): f_mr/2 in the principal tongue.
    pub response_frequency_hz: Band,
    /// Draws.
    pub samples: usize,
    /// The thermal level k_BT the growth starts from (m a² s⁻²), from the measured γ_M.
    pub temperature: Option<f64>,
    /// Smallest depth h at which a mode grows at this f_mr and damping (null: none ≤ 1).
    pub threshold_depth: Option<Band>,
    /// The same in drive span f_ms (Hz), with the sensitivity S given.
    pub threshold_span_hz: Option<Band>,
    /// Units.
    pub units: String,
}

/// A prediction: its record and the analysis at the fitted values (every mode's growth,
/// for the figure).
#[derive(Debug, Clone)]
pub struct PredictionJob {
    /// prediction.json.
    pub record: Prediction,
    /// The forcing analysis of the fitted lattice itself.
    pub analysis: SceneAnalysis,
}

/// The numbers of a fit a prediction reads (fit.json's keys; any of them null or absent
/// in an older or partial record).
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize)]
pub struct FitNumbers {
    /// f_BZ from the (1,1)_T fit (Hz).
    pub f_bz_hz: Option<f64>,
    /// Its standard error.
    pub f_bz_stderr_hz: Option<f64>,
    /// k1/m from the joint fit (s⁻²).
    pub k1_over_m: Option<f64>,
    /// Its standard error.
    pub k1_over_m_stderr: Option<f64>,
    /// k2/m (s⁻²).
    pub k2_over_m: Option<f64>,
    /// Its standard error.
    pub k2_over_m_stderr: Option<f64>,
    /// γ (s⁻¹).
    pub damping_rate: Option<f64>,
    /// Its standard error.
    pub damping_rate_stderr: Option<f64>,
    /// Where the record came from.
    #[serde(default)]
    pub source: String,
    /// n of the fitted n x n lattice (absent in records written before it was kept).
    #[serde(default)]
    pub size: Option<usize>,
    /// Its boundary (likewise).
    #[serde(default)]
    pub boundary: Option<String>,
}

impl From<&super::fit::FitRecord> for FitNumbers {
    fn from(r: &super::fit::FitRecord) -> FitNumbers {
        let finite = |x: f64| x.is_finite().then_some(x);
        FitNumbers {
            f_bz_hz: finite(r.f_bz_hz),
            f_bz_stderr_hz: finite(r.f_bz_stderr_hz),
            k1_over_m: r.k1_over_m,
            k1_over_m_stderr: r.k1_over_m_stderr,
            k2_over_m: r.k2_over_m,
            k2_over_m_stderr: r.k2_over_m_stderr,
            damping_rate: finite(r.damping_rate),
            damping_rate_stderr: finite(r.damping_rate_stderr),
            source: r.source.clone(),
            size: r.size,
            boundary: r.boundary.clone(),
        }
    }
}

impl FittedLattice {
    /// The lattice of fit `r` of a record of `size` x `size` sites with `boundary`: k1/m
    /// from the joint fit (else from f_BZ, k1/m = (π f_BZ)², σ = 2π² f_BZ σ_f), k2/m from
    /// the joint fit, γ from the (1,1)_T fit; refused without them.
    pub fn from_fit(
        r: &FitNumbers,
        size: usize,
        boundary: Boundary,
    ) -> Result<FittedLattice, JobError> {
        let nan = f64::NAN;
        let k1 = match (r.k1_over_m, r.k1_over_m_stderr) {
            (Some(v), Some(e)) => Measured {
                value: v,
                stderr: e,
            },
            _ => {
                let (f, e) = (r.f_bz_hz.unwrap_or(nan), r.f_bz_stderr_hz.unwrap_or(nan));
                Measured {
                    value: (PI * f).powi(2),
                    stderr: 2.0 * PI * PI * f * e,
                }
            }
        };
        let k2 = Measured {
            value: r.k2_over_m.unwrap_or(nan),
            stderr: r.k2_over_m_stderr.unwrap_or(0.0),
        };
        let damping = Measured {
            value: r.damping_rate.unwrap_or(nan),
            stderr: r.damping_rate_stderr.unwrap_or(0.0),
        };
        let finite = |m: &Measured| m.value.is_finite() && m.stderr.is_finite();
        if !(finite(&k1) && finite(&k2) && finite(&damping)) || size < 2 {
            return Err(JobError::UnusableFit {
                k1_over_m: k1.value,
                k2_over_m: k2.value,
                damping: damping.value,
            });
        }
        Ok(FittedLattice {
            size,
            boundary,
            k1_over_m: k1,
            k2_over_m: k2,
            damping,
        })
    }
}

/// One draw's analysis, reduced.
struct Draw {
    mode: (ModeBranch, [i64; 2]),
    frequency: f64,
    response: f64,
    growth: f64,
    threshold: Option<f64>,
    melting: Option<f64>,
}

/// The lattice (m = 1, a = 1) and drive of one draw.
fn analyse(
    fit: &FittedLattice,
    k1: f64,
    k2: f64,
    gamma: f64,
    drive: &FmDrive,
    lindemann: Option<f64>,
) -> Result<(SceneAnalysis, Option<f64>), JobError> {
    let lattice = Lattice {
        size: fit.size,
        spacing: 1.0,
        mass: 1.0,
        boundary: fit.boundary,
        springs: Springs {
            k1,
            k2,
            quartic: 0.0,
        },
    };
    let d = Drive {
        forcing: crate::dynamics::Forcing {
            depth: drive.h(),
            omega: 2.0 * PI * drive.rate_hz,
            phase: 0.0,
        },
        gamma,
    };
    // The thermal level whose ⟨γ_M⟩ = Σ_k G_k k_BT/(m ω_k²) is the measured one.
    let modes = excite::mode_set(&lattice, None)?;
    let temperature = match lindemann {
        Some(g) => {
            let w2_max = modes.iter().map(|m| m.omega * m.omega).fold(0.0, f64::max);
            let per_kt: f64 = modes
                .iter()
                .filter(|m| m.omega * m.omega > 1e-9 * w2_max)
                .map(|m| m.weight / (m.omega * m.omega))
                .sum();
            (per_kt > 0.0).then(|| g / per_kt)
        }
        None => None,
    };
    // A record's fluctuations are sustained as a bath's (the fit's own model).
    let bath = temperature.is_some();
    let a = excite::analyse_modes(lattice, d, modes, temperature.unwrap_or(0.0), bath)?;
    Ok((a, temperature))
}

fn reduce(a: &SceneAnalysis) -> Draw {
    let (m, r) = (&a.modes[a.dominant], &a.results[a.dominant]);
    // A mode by its branch and its |q| on a grid of 1e-9 (q and −q, and the symmetric
    // images, are one standing wave).
    let key = m.q.map_or([0, 0], |q| {
        let mut k = q.map(|x| (x.abs() * 1e9).round() as i64);
        k.sort_unstable();
        k
    });
    Draw {
        mode: (m.branch(), key),
        frequency: m.omega / (2.0 * PI),
        response: r.response_hz,
        growth: r.growth_rate,
        threshold: a.threshold,
        melting: a.melting,
    }
}

/// The 16th and 84th percentiles of `values` around `central` (NaN band when empty).
fn band(central: f64, mut values: Vec<f64>) -> Band {
    values.sort_by(f64::total_cmp);
    let at = |p: f64| {
        if values.is_empty() {
            f64::NAN
        } else {
            values[((p * (values.len() - 1) as f64).round() as usize).min(values.len() - 1)]
        }
    };
    Band {
        value: central,
        low: at(0.16),
        high: at(0.84),
        low_2sigma: at(0.025),
        high_2sigma: at(0.975),
    }
}

/// Predict the response of `fit`'s lattice to `drive`, with the band of `options.samples`
/// lattices drawn from the fit's errors.
pub fn predict(
    fit: &FittedLattice,
    drive: &FmDrive,
    options: &PredictOptions,
) -> Result<PredictionJob, JobError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(fit.k1_over_m.value) && fit.k2_over_m.value >= 0.0 && fit.damping.value >= 0.0) {
        return Err(JobError::UnusableFit {
            k1_over_m: fit.k1_over_m.value,
            k2_over_m: fit.k2_over_m.value,
            damping: fit.damping.value,
        });
    }
    let h = drive.h();
    if !(positive(drive.rate_hz) && positive(drive.drive_hz) && (0.0..=1.0).contains(&h)) {
        return Err(JobError::UnusableDrive {
            drive_hz: drive.drive_hz,
            rate_hz: drive.rate_hz,
            depth: h,
        });
    }
    let (central, temperature) = analyse(
        fit,
        fit.k1_over_m.value,
        fit.k2_over_m.value,
        fit.damping.value,
        drive,
        options.lindemann,
    )?;
    let c = reduce(&central);
    let mut rng = crate::rng::rng(options.seed);
    let normal = |m: Measured| Normal::new(m.value, m.stderr.max(0.0)).ok();
    let (n1, n2, ng) = (
        normal(fit.k1_over_m),
        normal(fit.k2_over_m),
        normal(fit.damping),
    );
    let mut draws = Vec::with_capacity(options.samples);
    for _ in 0..options.samples {
        let mut draw = |n: Option<Normal<f64>>, m: Measured, floor: f64| {
            n.map_or(m.value, |n| n.sample(&mut rng)).max(floor)
        };
        let k1 = draw(n1, fit.k1_over_m, 1e-12 * fit.k1_over_m.value);
        let k2 = draw(n2, fit.k2_over_m, 0.0);
        let g = draw(ng, fit.damping, 0.0);
        let (a, _) = analyse(fit, k1, k2, g, drive, options.lindemann)?;
        draws.push(reduce(&a));
    }
    let of = |f: fn(&Draw) -> f64| draws.iter().map(f).collect::<Vec<f64>>();
    let share =
        draws.iter().filter(|d| d.mode == c.mode).count() as f64 / draws.len().max(1) as f64;
    let dm = &central.modes[central.dominant];
    let thresholds: Vec<f64> = draws.iter().filter_map(|d| d.threshold).collect();
    let threshold_depth = central.threshold.map(|t| band(t, thresholds.clone()));
    let threshold_span_hz = match drive.depth {
        Depth::Span { sensitivity, .. } if sensitivity != 0.0 => {
            let to_span = |h: f64| h * drive.drive_hz / (2.0 * sensitivity.abs());
            threshold_depth.map(|b| Band {
                value: to_span(b.value),
                low: to_span(b.low),
                high: to_span(b.high),
                low_2sigma: to_span(b.low_2sigma),
                high_2sigma: to_span(b.high_2sigma),
            })
        }
        _ => None,
    };
    let meltings: Vec<f64> = draws.iter().filter_map(|d| d.melting).collect();
    let melting_share = meltings.len() as f64 / draws.len().max(1) as f64;
    let mut assumptions = vec![format!(
        "the fit's k1/m, k2/m and γ drawn as independent normals ({} draws, seed {}): fit.json records no covariance between them",
        options.samples, options.seed
    )];
    match drive.depth {
        Depth::Span { sensitivity, span_hz } => assumptions.push(format!(
            "h = 2 S f_ms / f_d = 2 × {} × {} / {} = {}: S = d ln f_BZ / d ln f_d is the model's one free link (which mode grows and at which frequency do not depend on it; the growth rate and the melting time do)",
            crate::io::num(sensitivity),
            crate::io::num(span_hz),
            crate::io::num(drive.drive_hz),
            crate::io::sig(h, 4)
        )),
        Depth::Given(_) => assumptions.push(format!(
            "the springs' modulation depth h = {} given directly",
            crate::io::num(h)
        )),
    }
    if options.lindemann.is_none() {
        assumptions.push("no fluctuation level γ_M given: no melting time".into());
    }
    let record = Prediction {
        assumptions,
        depth: h,
        dominant: PredictedMode {
            branch: dm.branch().label().to_string(),
            k_index_11t: dm.k_index,
            wavevector: dm.q,
            polarization: dm.polarization,
            share,
        },
        frequency_hz: band(c.frequency, of(|d| d.frequency)),
        growth_rate: band(c.growth, of(|d| d.growth)),
        melting_time_s: central.melting.map(|t| band(t, meltings)),
        melting_share,
        rate_hz: drive.rate_hz,
        response_frequency_hz: band(c.response, of(|d| d.response)),
        samples: options.samples,
        temperature,
        threshold_depth,
        threshold_span_hz,
        units: format!("frequency_hz, response_frequency_hz, rate_hz, threshold_span_hz in Hz; growth_rate in 1/s; melting_time_s in s; wavevector in 1/a; temperature in m a^2 s^-2; depth, share dimensionless; melting at gamma_M = {MELTING_LINDEMANN}"),
    };
    Ok(PredictionJob {
        record,
        analysis: central,
    })
}

/// The sensitivity S = d ln f_BZ / d ln f_d — the link between a drive's span and the
/// springs' depth — measured from quiescent records at two or more drive frequencies:
/// `points` are (f_d in Hz, the record's fitted f_BZ with its standard error). Weighted
/// least squares of ln f_BZ = S ln f_d + c with σ(ln f_BZ) = σ_f / f_BZ; S's standard
/// error from the fit's covariance (scaled by √(χ²/dof) when that exceeds 1 and there
/// are more than two points). Refused with fewer than two distinct f_d or an unresolved
/// f_BZ.
pub fn sensitivity(points: &[(f64, Measured)]) -> Result<Measured, JobError> {
    let usable: Vec<(f64, f64, f64)> = points
        .iter()
        .filter(|(fd, f)| {
            fd.is_finite() && *fd > 0.0 && f.value > 0.0 && f.stderr > 0.0 && f.stderr.is_finite()
        })
        .map(|(fd, f)| (fd.ln(), f.value.ln(), f.stderr / f.value))
        .collect();
    let refuse = || JobError::Sensitivity {
        records: points.len(),
    };
    let (mut s0, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, s) in &usable {
        let w = 1.0 / (s * s);
        s0 += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let det = s0 * sxx - sx * sx;
    if usable.len() < 2 || det.is_nan() || det <= 1e-12 * s0 * sxx {
        return Err(refuse());
    }
    let slope = (s0 * sxy - sx * sy) / det;
    let intercept = (sy - slope * sx) / s0;
    let mut variance = s0 / det;
    if usable.len() > 2 {
        let chi2: f64 = usable
            .iter()
            .map(|&(x, y, s)| ((y - slope * x - intercept) / s).powi(2))
            .sum::<f64>()
            / (usable.len() - 2) as f64;
        variance *= chi2.max(1.0);
    }
    Ok(Measured {
        value: slope,
        stderr: variance.sqrt(),
    })
}
