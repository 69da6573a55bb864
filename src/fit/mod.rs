//! Reading f_BZ and the damping out of a trajectory.
//!
//! **Per wavenumber.** For each k_j = j 4π/(√2 a n) the transverse amplitudes of both
//! diagonal families, A_j^±(t) ([`crate::spectral::diagonal_amplitudes`]), carry four
//! independent thermal oscillators (real and imaginary parts of each). Their
//! periodograms I(f) = (Δ/T)|Σ_k A_k e^{−2πi f kΔ}|² at ±f are averaged (K = 4 looks; 2
//! at j = n/2) and fitted by the de-biased Whittle likelihood (Sykulski et al. 2019):
//! minimize `K Σ_m [ln E_m(θ) + Ī_m/E_m(θ)]` where E_m is the *expected* periodogram of
//! the model, `E_m = Δ [c(0) + 2 Σ_{τ≥1} (1 − τ/T) c(τ) cos(2π mτ/T)] + B`, from the
//! exact autocovariance of a thermal damped oscillator
//! `c(τ) = σ² e^{−γτΔ/2} (cos ω_d τΔ + γ/(2ω_d) sin ω_d τΔ)`, ω_d² = ω₀² − γ²/4, and a
//! white floor B, over the band of ±10 line widths about the line (re-centred once after a
//! first fit). θ = (ln ω₀, ln γ, ln(σ²/γ), ln B) — σ²/γ sets the line's peak height, which
//! decouples it from the width — minimized from the periodogram's peak by Newton's method
//! on ℓ's numerical gradient and Hessian (Fisher scoring where the Hessian has no positive
//! curvature), a Nelder–Mead simplex where Newton does not converge;
//! standard errors from the inverse of the expected Fisher information of the Whittle
//! likelihood, `F_ij = Σ_m K_m ∂ln E_m/∂θ_i ∂ln E_m/∂θ_j` (central differences). This
//! accounts for the finite record (leakage) exactly; a bare argmax is never used.
//!
//! **f_BZ.** Weighted least squares of ω₀_j/2π = f_BZ |sin(k_j a/(2√2))| (linear in
//! f_BZ) with weights 1/σ_j²; its error is scaled by √(χ²/dof) when χ²/dof > 1.
//! The damping is the weighted mean of the ln γ_j (the model damps every mode alike).
//!
//! **Equipartition (independent, no temperature).** ω_j² = ⟨|Ȧ_j|²⟩/⟨|A_j|²⟩ with the
//! trajectory's velocities; without them, the exact sampled form: the autocovariance at
//! lags 1..4 of the thermal oscillator fixes e^{−γΔ} and cos ω_dΔ linearly (see
//! `equipartition_differences`), so no narrow-band or small-Δ approximation enters and
//! white measurement noise (lag 0 only) does not bias it.
//! Errors by a 10-block jackknife. The two f_BZ are flagged when they differ by more than 3
//! combined standard errors — a sign the fluctuations are not thermal.
//!
//! **Short records** (fewer than [`SHORT_PERIODS`] periods of a mode): the matrix
//! pencil method (Hua & Sarkar 1990) on each of the four real series, order 2, pencil
//! parameter T/3; ω₀ and γ from the mean of the four, error = their standard deviation /
//! √4 — the spread of independent estimates, not a model-based guess.
//!
//! ```no_run
//! // f_BZ and the damping of a recorded trajectory (e.g. `granlat simulate` output).
//! let traj = granlat::trajectory::Trajectory::read("results/fm_prediction/trajectory".as_ref()).unwrap();
//! let r = granlat::fit::fit(&traj).unwrap();
//! println!("f_BZ = {} ± {} Hz, γ = {} ± {} 1/s", r.f_bz.value, r.f_bz.stderr, r.damping.value, r.damping.stderr);
//! ```

pub mod caveats;
mod equipartition;
pub mod finite;
pub mod fluctuations;
mod mode_point;
mod optimise;
mod pencil;
pub mod reference;
mod springs;
mod whittle;

use equipartition::{equipartition_differences, equipartition_velocity};
pub use pencil::pencil;
use pencil::{pencil_mode, pooled_errors, PencilEstimate};
pub use springs::{
    f_bz_of, fit_springs, Line, ModePoint, SpringFit, CLIP_Z, MAX_CHI2_DOF, MIN_K2_MODES,
    MIN_RELATIVE_VARIANCE, MIN_SNR,
};
use whittle::whittle_mode;
pub use whittle::MIN_DETECTION;

use crate::spectral::{diagonal_amplitudes, periodogram, Diagonal};
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// A mode with fewer periods than this in the record is fitted by the matrix pencil.
pub const SHORT_PERIODS: f64 = 8.0;

/// How a dispersion point was estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimator {
    /// De-biased Whittle fit of the periodogram.
    Whittle,
    /// Matrix pencil on the time series.
    Pencil,
}

/// One dispersion point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DispersionPoint {
    /// j.
    pub k_index: usize,
    /// k_j in inverse length units.
    pub k: f64,
    /// ω₀/2π in Hz.
    pub frequency_hz: f64,
    /// Its standard error.
    pub frequency_stderr_hz: f64,
    /// γ in s⁻¹.
    pub damping_rate: f64,
    /// Its standard error.
    pub damping_stderr: f64,
    /// The estimator used.
    pub method: Estimator,
}

/// The equipartition estimate of one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquipartitionPoint {
    /// j.
    pub k_index: usize,
    /// ω/2π in Hz.
    pub frequency_hz: f64,
    /// Its standard error.
    pub frequency_stderr_hz: f64,
}

/// A fitted f_BZ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Value.
    pub value: f64,
    /// Standard error.
    pub stderr: f64,
    /// χ² per degree of freedom of the fit.
    pub chi2_dof: f64,
}

/// Everything `granlat fit` reports.
#[derive(Debug, Clone)]
pub struct FitReport {
    /// Spectral dispersion points.
    pub points: Vec<DispersionPoint>,
    /// f_BZ from them.
    pub f_bz: Estimate,
    /// γ from their line widths (weighted mean).
    pub damping: Estimate,
    /// Equipartition points.
    pub equipartition: Vec<EquipartitionPoint>,
    /// f_BZ from them.
    pub f_bz_equipartition: Estimate,
    /// The two f_BZ differ by more than 3 combined standard errors (false when the
    /// equipartition one cannot be formed; [`caveats::caveats`] says what else to doubt).
    pub disagree: bool,
}

/// Why a trajectory cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too short.
    #[error("the trajectory has {0} samples: a fit needs at least 16 (better hundreds)")]
    TooShort(usize),
    /// NaN or infinity in the data.
    #[error(
        "the trajectory holds non-finite displacements (first at sample {0}): clean the data first"
    )]
    NotFinite(usize),
    /// A displacement beyond half the lattice.
    #[error("displacements.npy holds u = {} a at sample {sample}, site {site}, more than half the lattice ({half} a): the coordinates look wrapped into a periodic box (give unwrapped ones, e.g. a LAMMPS dump's xu yu) or are not displacements from the sites", crate::io::sig(*value, 4))]
    BeyondLattice {
        /// Sample index.
        sample: usize,
        /// Site index.
        site: usize,
        /// The displacement component (units of a).
        value: f64,
        /// n/2 (units of a).
        half: f64,
    },
    /// Not periodic.
    #[error("boundary = {0}: the (1,1)_T wavenumbers k_j are Fourier modes of a periodic lattice; fit needs a periodic trajectory")]
    NotPeriodic(String),
    /// Nothing fitted.
    #[error("no wavenumber could be fitted (all modes flat or below the noise)")]
    Nothing,
    /// Only short-record (pencil) points, too few estimates to give their errors.
    #[error("every mode has fewer than {periods} periods in the {} s record and their {estimates} matrix-pencil estimates are too few to give an error: record longer (at least {periods} periods of the slowest mode) or a larger lattice", crate::io::sig(*record_s, 3))]
    TooFewEstimates {
        /// Periods below which a mode goes to the pencil.
        periods: f64,
        /// Record length (s).
        record_s: f64,
        /// Independent pencil estimates in the record.
        estimates: usize,
    },
    /// The normal modes of a fixed or free record could not be formed.
    #[error("the normal modes of this lattice: {0}")]
    Modes(String),
}

/// What every fit needs of a record: 16 samples or more, finite values.
pub(crate) fn check_samples(traj: &Trajectory) -> Result<(), FitError> {
    let t = traj.samples();
    if t < 16 {
        return Err(FitError::TooShort(t));
    }
    if let Some(k) = (0..t).find(|&k| traj.sample(k).iter().any(|x| !x.is_finite())) {
        return Err(FitError::NotFinite(k));
    }
    // A site displaced by more than half the lattice is nearer another site (or, in a
    // periodic box, its own image): such a record holds wrapped coordinates or
    // displacements not measured from the sites.
    let half = 0.5 * traj.size as f64;
    if let Some(i) = traj.displacements.iter().position(|x| x.abs() > half) {
        let w = 2 * traj.sites_count();
        return Err(FitError::BeyondLattice {
            sample: i / w,
            site: (i % w) / 2,
            value: traj.displacements[i],
            half,
        });
    }
    Ok(())
}

/// What the (1,1)_T fit needs of a record: [`check_samples`] and a periodic lattice (the
/// modes are its Fourier modes).
pub(crate) fn check_record(traj: &Trajectory) -> Result<(), FitError> {
    check_samples(traj)?;
    if traj.boundary != crate::lattice::Boundary::Periodic {
        return Err(FitError::NotPeriodic(traj.boundary.to_string()));
    }
    Ok(())
}

/// Fit a trajectory (see the module docs).
pub fn fit(traj: &Trajectory) -> Result<FitReport, FitError> {
    check_record(traj)?;
    let t = traj.samples();
    let dt = 1.0 / traj.sample_hz;
    let n = traj.size;
    let plus = diagonal_amplitudes(traj, Diagonal::Plus);
    let minus = diagonal_amplitudes(traj, Diagonal::Minus);
    let velocities = traj.velocities.as_ref().map(|v| {
        let vt = Trajectory {
            displacements: v.clone(),
            velocities: None,
            ..traj.clone()
        };
        (
            diagonal_amplitudes(&vt, Diagonal::Plus),
            diagonal_amplitudes(&vt, Diagonal::Minus),
        )
    });
    let record = t as f64 * dt;
    // Every wavenumber independently, in parallel (results in j order).
    type PerK = (
        Option<EquipartitionPoint>,
        Option<DispersionPoint>,
        Option<PencilEstimate>,
    );
    let per_k: Vec<PerK> = (1..=n / 2)
        .into_par_iter()
        .map(|j| {
            let k = crate::modes::path::k_11t(j, n, traj.spacing);
            let series = [&plus[j], &minus[j]];
            let eq = match &velocities {
                Some((vp, vm)) => equipartition_velocity(&series, &[&vp[j], &vm[j]]),
                None => equipartition_differences(&series, dt),
            };
            let eq_point = eq.map(|(w, se)| EquipartitionPoint {
                k_index: j,
                frequency_hz: w / (2.0 * PI),
                frequency_stderr_hz: se / (2.0 * PI),
            });
            // The periodogram's peak decides the estimator (robust to measurement noise,
            // unlike the equipartition value).
            let guess = peak_omega(&series, dt);
            let short = guess > 0.0 && record * guess / (2.0 * PI) < SHORT_PERIODS;
            let pencil = if short {
                pencil_mode(&series, dt, j == n / 2, pencil::white_noise_fraction(t))
            } else {
                None
            };
            let est = if short {
                pencil.map(|p| (p.omega, 0.0, p.gamma, 0.0))
            } else {
                whittle_mode(&series, dt, j == n / 2)
            };
            let point = est.map(|(w, sw, g, sg)| DispersionPoint {
                k_index: j,
                k,
                frequency_hz: w / (2.0 * PI),
                frequency_stderr_hz: sw / (2.0 * PI),
                damping_rate: g,
                damping_stderr: sg,
                method: if short {
                    Estimator::Pencil
                } else {
                    Estimator::Whittle
                },
            });
            (eq_point, point, pencil)
        })
        .collect();
    let equipartition: Vec<EquipartitionPoint> = per_k.iter().filter_map(|p| p.0).collect();
    // The pencil points' errors, pooled over the record (none without enough estimates).
    let pencils: Vec<PencilEstimate> = per_k.iter().filter_map(|p| p.2).collect();
    let mut pencil_errors = pooled_errors(&pencils).unwrap_or_default().into_iter();
    let points: Vec<DispersionPoint> = per_k
        .iter()
        .filter_map(|p| match (p.1, p.2) {
            (Some(point), Some(_)) => pencil_errors.next().map(|(sw, sg)| DispersionPoint {
                frequency_stderr_hz: sw / (2.0 * PI),
                damping_stderr: sg,
                ..point
            }),
            (point, _) => point,
        })
        .collect();
    if points.is_empty() {
        return Err(if pencils.is_empty() {
            FitError::Nothing
        } else {
            FitError::TooFewEstimates {
                periods: SHORT_PERIODS,
                record_s: record,
                estimates: pencils.iter().map(|p| p.count).sum(),
            }
        });
    }
    let sines = |j: usize| (PI * j as f64 / n as f64).sin();
    let f_bz = weighted_slope(
        points
            .iter()
            .map(|p| (sines(p.k_index), p.frequency_hz, p.frequency_stderr_hz)),
    );
    // γ is combined in ln γ, the fit's own parameter: a line narrower than the record
    // resolves (γ ≲ 2π/T) has a flat likelihood in ln γ and so almost no weight, where a
    // weight 1/σ_γ² = 1/(γ σ_lnγ)² would let it dominate and drag the mean to zero.
    let log_mean = weighted_mean(
        points
            .iter()
            .filter(|p| p.damping_rate > 0.0)
            .map(|p| (p.damping_rate.ln(), p.damping_stderr / p.damping_rate)),
    );
    let damping = Estimate {
        value: log_mean.value.exp(),
        stderr: log_mean.value.exp() * log_mean.stderr,
        chi2_dof: log_mean.chi2_dof,
    };
    let f_bz_equipartition = weighted_slope(
        equipartition
            .iter()
            .map(|p| (sines(p.k_index), p.frequency_hz, p.frequency_stderr_hz)),
    );
    // Flagged when the two differ beyond 3 combined errors, or when the second cannot be
    // formed at all (no damped oscillator fits the lags: not thermal fluctuations).
    // Also when the thermal-oscillator model itself fails: the spectral frequencies
    // scatter about the sine law by more than χ²/dof = 3 (p < 1e-4 for 16 points).
    let disagree = f_bz_equipartition.value.is_finite()
        && f_bz.value.is_finite()
        && (f_bz.value - f_bz_equipartition.value).abs()
            > 3.0 * f_bz.stderr.hypot(f_bz_equipartition.stderr);
    Ok(FitReport {
        points,
        f_bz,
        damping,
        equipartition,
        f_bz_equipartition,
        disagree,
    })
}

/// ω at the peak of the folded periodogram of both families (0 if flat).
fn peak_omega(series: &[&Vec<Complex64>; 2], dt: f64) -> f64 {
    let t = series[0].len();
    let pg: Vec<Vec<f64>> = series.iter().map(|s| periodogram(s, dt)).collect();
    let folded = |m: usize| pg.iter().map(|p| p[m] + p[(t - m) % t]).sum::<f64>();
    (1..=t / 2)
        .max_by(|&a, &b| folded(a).total_cmp(&folded(b)))
        .map_or(0.0, |m| 2.0 * PI * m as f64 / (t as f64 * dt))
}

/// Weighted least squares y = b x through the origin; (x, y, σ_y).
fn weighted_slope(data: impl Iterator<Item = (f64, f64, f64)>) -> Estimate {
    let d: Vec<(f64, f64, f64)> = data.filter(|p| p.2 > 0.0 && p.2.is_finite()).collect();
    let sxx: f64 = d.iter().map(|(x, _, s)| x * x / (s * s)).sum();
    let sxy: f64 = d.iter().map(|(x, y, s)| x * y / (s * s)).sum();
    if sxx <= 0.0 {
        return Estimate {
            value: f64::NAN,
            stderr: f64::NAN,
            chi2_dof: f64::NAN,
        };
    }
    let b = sxy / sxx;
    let dof = d.len().saturating_sub(1).max(1) as f64;
    let chi2 = d
        .iter()
        .map(|(x, y, s)| ((y - b * x) / s).powi(2))
        .sum::<f64>()
        / dof;
    Estimate {
        value: b,
        stderr: (1.0 / sxx).sqrt() * chi2.max(1.0).sqrt(),
        chi2_dof: chi2,
    }
}

/// Inverse-variance weighted mean; (value, σ).
fn weighted_mean(data: impl Iterator<Item = (f64, f64)>) -> Estimate {
    let d: Vec<(f64, f64)> = data.filter(|p| p.1 > 0.0 && p.1.is_finite()).collect();
    let w: f64 = d.iter().map(|(_, s)| 1.0 / (s * s)).sum();
    if w <= 0.0 {
        return Estimate {
            value: f64::NAN,
            stderr: f64::NAN,
            chi2_dof: f64::NAN,
        };
    }
    let m = d.iter().map(|(v, s)| v / (s * s)).sum::<f64>() / w;
    let dof = d.len().saturating_sub(1).max(1) as f64;
    let chi2 = d.iter().map(|(v, s)| ((v - m) / s).powi(2)).sum::<f64>() / dof;
    Estimate {
        value: m,
        stderr: (1.0 / w).sqrt() * chi2.max(1.0).sqrt(),
        chi2_dof: chi2,
    }
}
