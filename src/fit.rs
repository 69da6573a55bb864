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
//! white floor B. θ = (ln ω₀, ln γ, ln σ², ln B), Nelder–Mead, standard errors from the
//! inverse of the numerical Hessian (observed Fisher information). This accounts for the
//! finite record (leakage) exactly; a bare argmax is never used.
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

use crate::spectral::{diagonal_amplitudes, Diagonal};
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// A mode with fewer periods than this in the record is fitted by the matrix pencil.
pub const SHORT_PERIODS: f64 = 8.0;

/// How a dispersion point was estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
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
    pub method: Method,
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
    /// The two f_BZ differ by more than 3 combined standard errors, the equipartition one
    /// cannot be formed, or the spectral points misfit the sine law (χ²/dof > 3).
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
    /// Not periodic.
    #[error("boundary = {0}: the (1,1)_T wavenumbers k_j are Fourier modes of a periodic lattice; fit needs a periodic trajectory")]
    NotPeriodic(String),
    /// Nothing fitted.
    #[error("no wavenumber could be fitted (all modes flat or below the noise)")]
    Nothing,
}

/// Fit a trajectory (see the module docs).
pub fn fit(traj: &Trajectory) -> Result<FitReport, FitError> {
    let t = traj.samples();
    if t < 16 {
        return Err(FitError::TooShort(t));
    }
    if let Some(k) = (0..t).find(|&k| traj.frame(k).iter().any(|x| !x.is_finite())) {
        return Err(FitError::NotFinite(k));
    }
    if traj.boundary != crate::scene::Boundary::Periodic {
        return Err(FitError::NotPeriodic(traj.boundary.to_string()));
    }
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
    let per_k: Vec<(Option<EquipartitionPoint>, Option<DispersionPoint>)> = (1..=n / 2)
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
            let est = if short {
                pencil_mode(&series, dt, j == n / 2)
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
                    Method::Pencil
                } else {
                    Method::Whittle
                },
            });
            (eq_point, point)
        })
        .collect();
    let equipartition: Vec<EquipartitionPoint> = per_k.iter().filter_map(|p| p.0).collect();
    let points: Vec<DispersionPoint> = per_k.iter().filter_map(|p| p.1).collect();
    if points.is_empty() {
        return Err(FitError::Nothing);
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
    let disagree = !(f_bz_equipartition.value.is_finite() && f_bz.value.is_finite())
        || (f_bz.value - f_bz_equipartition.value).abs()
            > 3.0 * f_bz.stderr.hypot(f_bz_equipartition.stderr)
        || f_bz.chi2_dof > 3.0;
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

/// Two-sided periodogram (Δ/T)|X_m|², FFT order.
pub fn periodogram(x: &[Complex64], dt: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    FftPlanner::<f64>::new()
        .plan_fft_forward(y.len())
        .process(&mut y);
    let s = dt / x.len() as f64;
    y.iter().map(|c| c.norm_sqr() * s).collect()
}

/// Data tapers for displayed spectra (the fit itself needs none: it models the
/// rectangular window's leakage exactly).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Taper {
    /// No taper (the raw periodogram).
    Rect,
    /// Hann window, normalized to unit power.
    Hann,
    /// Five sine tapers averaged (Riedel & Sidorenko 1995): lower variance, less leakage.
    Multitaper,
}

/// Two-sided tapered spectrum estimate in the units of [`periodogram`], FFT order.
pub fn tapered_periodogram(x: &[Complex64], dt: f64, taper: Taper) -> Vec<f64> {
    let t = x.len();
    let apply = |w: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let norm = (0..t).map(|k| w(k) * w(k)).sum::<f64>() / t as f64;
        let y: Vec<Complex64> = x
            .iter()
            .enumerate()
            .map(|(k, v)| v * (w(k) / norm.sqrt()))
            .collect();
        periodogram(&y, dt)
    };
    match taper {
        Taper::Rect => periodogram(x, dt),
        Taper::Hann => apply(&|k| (PI * (k as f64 + 0.5) / t as f64).sin().powi(2)),
        Taper::Multitaper => {
            let mut sum = vec![0.0; t];
            for m in 1..=5 {
                let p = apply(&|k| (PI * m as f64 * (k + 1) as f64 / (t + 1) as f64).sin());
                sum.iter_mut().zip(p).for_each(|(s, v)| *s += v / 5.0);
            }
            sum
        }
    }
}

/// Autocovariance at lag τΔ of a thermal damped oscillator of variance σ².
fn autocovariance(omega: f64, gamma: f64, var: f64, lag: f64) -> f64 {
    let h = 0.5 * gamma;
    let d2 = omega * omega - h * h;
    let decay = (-h * lag).exp();
    if d2 > 0.0 {
        let wd = d2.sqrt();
        var * decay * ((wd * lag).cos() + h / wd * (wd * lag).sin())
    } else if d2 < 0.0 {
        let wd = (-d2).sqrt();
        var * decay * ((wd * lag).cosh() + h / wd * (wd * lag).sinh())
    } else {
        var * decay * (1.0 + h * lag)
    }
}

/// Expected periodogram of the model (plus floor), for m = 0..=T/2.
fn expected(theta: &[f64; 4], t: usize, dt: f64, planner: &mut FftPlanner<f64>) -> Vec<f64> {
    // θ = (ln ω₀, ln γ, ln(σ²/γ), ln B): σ²/γ sets the line's peak height, which decouples
    // it from the width (σ² and γ alone are strongly correlated in the likelihood).
    let (omega, gamma, floor) = (theta[0].exp(), theta[1].exp(), theta[3].exp());
    let var = (theta[2] + theta[1]).exp();
    let c0 = autocovariance(omega, gamma, var, 0.0);
    let mut g: Vec<Complex64> = (0..t)
        .map(|tau| {
            Complex64::new(
                (1.0 - tau as f64 / t as f64) * autocovariance(omega, gamma, var, tau as f64 * dt),
                0.0,
            )
        })
        .collect();
    planner.plan_fft_forward(t).process(&mut g);
    (0..=t / 2)
        .map(|m| (dt * (2.0 * g[m].re - c0)).max(1e-300) + floor)
        .collect()
}

/// Negative de-biased Whittle log-likelihood for averaged periodogram values `ibar`
/// with `looks[m]` independent looks.
fn whittle(
    theta: &[f64; 4],
    ibar: &[f64],
    looks: &[f64],
    band: std::ops::Range<usize>,
    t: usize,
    dt: f64,
    planner: &mut FftPlanner<f64>,
) -> f64 {
    let e = expected(theta, t, dt, planner);
    band.map(|m| looks[m] * (e[m].ln() + ibar[m] / e[m])).sum()
}

/// Whittle fit of one wavenumber: (ω₀, σ_ω, γ, σ_γ).
fn whittle_mode(
    series: &[&Vec<Complex64>; 2],
    dt: f64,
    edge: bool,
) -> Option<(f64, f64, f64, f64)> {
    let t = series[0].len();
    let pg: Vec<Vec<f64>> = series.iter().map(|s| periodogram(s, dt)).collect();
    let half = t / 2;
    let mut ibar = vec![0.0; half + 1];
    let mut looks = vec![0.0; half + 1];
    for p in &pg {
        for m in 0..=half {
            let neg = (t - m) % t;
            let (sum, count) = if neg == m {
                (p[m], 1.0)
            } else {
                (p[m] + p[neg], 2.0)
            };
            ibar[m] += sum;
            looks[m] += count;
        }
    }
    if edge {
        // At j = n/2 only the cos mode exists: one real oscillator per family.
        looks.iter_mut().for_each(|k| *k *= 0.5);
    }
    for m in 0..=half {
        ibar[m] /= looks[m] * if edge { 2.0 } else { 1.0 };
    }
    let total: f64 = ibar.iter().sum();
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    // Start: peak of the folded periodogram (m ≥ 1), width ~ a few bins, variance from
    // Parseval, floor from the lowest decile.
    let df = 1.0 / (t as f64 * dt);
    let m_peak = (1..=half).max_by(|&a, &b| ibar[a].total_cmp(&ibar[b]))?;
    let omega0 = 2.0 * PI * (m_peak as f64 * df);
    let var0 = 2.0 * total * df;
    let mut sorted = ibar.clone();
    sorted.sort_by(f64::total_cmp);
    let floor0 = sorted[sorted.len() / 10].max(1e-12 * ibar[m_peak]);
    let mut planner = FftPlanner::<f64>::new();
    // Band-limited: the line and its flanks carry the information on ω₀ and γ; the far
    // tail (aliasing, leakage, measurement noise, other physics) only adds model risk.
    // Pass 1 on a band set by the first guess, pass 2 on ±10 fitted line widths.
    let band_of = |centre: f64, half_width_bins: f64| {
        let c = centre / (2.0 * PI * df);
        let w = half_width_bins.max(24.0);
        ((c - w).floor().max(1.0) as usize)..((c + w).ceil() as usize + 1).min(half + 1)
    };
    let mut band = band_of(omega0, 0.25 * omega0 / (2.0 * PI * df));
    let mut x = [0.0; 4];
    for pass in 0..2 {
        let mut f = |th: &[f64; 4]| whittle(th, &ibar, &looks, band.clone(), t, dt, &mut planner);
        let mut best: Option<([f64; 4], f64)> = None;
        let starts: Vec<[f64; 4]> = if pass == 0 {
            [2.0, 8.0, 32.0]
                .iter()
                .map(|w| {
                    let g0 = 2.0 * PI * w * df;
                    [omega0.ln(), g0.ln(), (var0 / g0).ln(), floor0.ln()]
                })
                .collect()
        } else {
            vec![x]
        };
        for start in starts {
            let (y, v) = nelder_mead(&mut f, start, 0.3, 4000);
            if best.is_none_or(|b| v < b.1) {
                best = Some((y, v));
            }
        }
        // Restarts from the best point (Nelder–Mead can stall in a curved valley).
        let (mut bx, mut bf) = best?;
        for step in [0.1, 0.03, 0.01, 0.003] {
            let (y, fy) = nelder_mead(&mut f, bx, step, 4000);
            if fy < bf {
                (bx, bf) = (y, fy);
            }
        }
        x = bx;
        if pass == 0 {
            band = band_of(x[0].exp(), 10.0 * x[1].exp() / (2.0 * PI * df));
        }
    }
    let cov = fisher_covariance(&x, &looks, band, t, dt, &mut planner)?;
    let (omega, gamma) = (x[0].exp(), x[1].exp());
    // Delta method: σ(e^x) = e^x σ(x).
    Some((
        omega,
        omega * cov[0][0].sqrt(),
        gamma,
        gamma * cov[1][1].sqrt(),
    ))
}

/// Nelder–Mead minimization in 4 dimensions from `x0` with initial step `step`.
fn nelder_mead(
    f: &mut impl FnMut(&[f64; 4]) -> f64,
    x0: [f64; 4],
    step: f64,
    max_iter: usize,
) -> ([f64; 4], f64) {
    let mut simplex: Vec<([f64; 4], f64)> = (0..5)
        .map(|i| {
            let mut x = x0;
            if i > 0 {
                x[i - 1] += step;
            }
            let v = f(&x);
            (x, v)
        })
        .collect();
    for _ in 0..max_iter {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (simplex[4].1 - simplex[0].1).abs() <= 1e-12 * simplex[0].1.abs().max(1e-300) {
            break;
        }
        let c: [f64; 4] =
            std::array::from_fn(|d| simplex[..4].iter().map(|p| p.0[d]).sum::<f64>() / 4.0);
        let worst = simplex[4].0;
        let at = |t: f64| -> [f64; 4] { std::array::from_fn(|d| c[d] + t * (worst[d] - c[d])) };
        let xr = at(-1.0);
        let fr = f(&xr);
        if fr < simplex[0].1 {
            let xe = at(-2.0);
            let fe = f(&xe);
            simplex[4] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[3].1 {
            simplex[4] = (xr, fr);
        } else {
            let xc = if fr < simplex[4].1 { at(-0.5) } else { at(0.5) };
            let fc = f(&xc);
            if fc < simplex[4].1.min(fr) {
                simplex[4] = (xc, fc);
            } else {
                let best = simplex[0].0;
                for p in simplex.iter_mut().skip(1) {
                    p.0 = std::array::from_fn(|d| best[d] + 0.5 * (p.0[d] - best[d]));
                    p.1 = f(&p.0);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0]
}

/// Inverse of the expected (Whittle) Fisher information at θ,
/// `F_ij = Σ_band K_m ∂_i ln E_m ∂_j ln E_m` (derivatives by central differences):
/// the asymptotic covariance of the estimate, positive definite by construction (unlike
/// a numerical Hessian of the observed likelihood, which a not-quite-converged simplex
/// can spoil). None if singular.
fn fisher_covariance(
    theta: &[f64; 4],
    looks: &[f64],
    band: std::ops::Range<usize>,
    t: usize,
    dt: f64,
    planner: &mut FftPlanner<f64>,
) -> Option<[[f64; 4]; 4]> {
    let h = 1e-4;
    let grads: Vec<Vec<f64>> = (0..4)
        .map(|i| {
            let (mut a, mut b) = (*theta, *theta);
            a[i] += h;
            b[i] -= h;
            let (ea, eb) = (expected(&a, t, dt, planner), expected(&b, t, dt, planner));
            band.clone()
                .map(|m| (ea[m].ln() - eb[m].ln()) / (2.0 * h))
                .collect()
        })
        .collect();
    let weights: Vec<f64> = band.clone().map(|m| looks[m]).collect();
    let fisher = nalgebra::Matrix4::from_fn(|i, j| {
        grads[i]
            .iter()
            .zip(&grads[j])
            .zip(&weights)
            .map(|((a, b), w)| w * a * b)
            .sum::<f64>()
    });
    let inv = fisher.try_inverse()?;
    let out: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|j| inv[(i, j)]));
    (out[0][0] > 0.0 && out[1][1] > 0.0).then_some(out)
}

/// Equipartition with velocities: ω² = Σ|Ȧ|²/Σ|A|² over both families; jackknife error.
fn equipartition_velocity(
    a: &[&Vec<Complex64>; 2],
    v: &[&Vec<Complex64>; 2],
) -> Option<(f64, f64)> {
    jackknife(
        a[0].len(),
        |range| {
            let num: f64 = v
                .iter()
                .map(|s| s[range.clone()].iter().map(|c| c.norm_sqr()).sum::<f64>())
                .sum();
            let den: f64 = a
                .iter()
                .map(|s| s[range.clone()].iter().map(|c| c.norm_sqr()).sum::<f64>())
                .sum();
            (num, den)
        },
        |num, den| (den > 0.0).then(|| (num / den).sqrt()),
    )
}

/// Without velocities: the sampled thermal oscillator's autocovariance obeys, for lags
/// k ≥ 1, c(k+1) = a₁ c(k) + a₂ c(k−1) with a₁ = 2e^{−γΔ/2} cos ω_dΔ, a₂ = −e^{−γΔ}
/// (every c(τ ≥ 0) is a combination of e^{(−γ/2 ± iω_d)τ}). The two equations of lags
/// 1..4 give a₁, a₂ linearly, then ω₀² = ω_d² + γ²/4 — the finite-sampling-exact form of
/// ω² = ⟨|u̇|²⟩/⟨|u|²⟩, needing no temperature, and blind to white measurement noise
/// (which only adds to c(0)). Errors by the jackknife.
fn equipartition_differences(a: &[&Vec<Complex64>; 2], dt: f64) -> Option<(f64, f64)> {
    let t = a[0].len();
    let lag_sums = |range: std::ops::Range<usize>| -> [f64; 4] {
        // c[i] = autocovariance at lag i + 1.
        let mut c = [0.0; 4];
        for s in a {
            for k in range.clone() {
                for (i, ck) in c.iter_mut().enumerate() {
                    if k + i + 1 < t {
                        *ck += (s[k + i + 1] * s[k].conj()).re;
                    }
                }
            }
        }
        c
    };
    let estimate = |c: [f64; 4]| -> Option<f64> {
        // Lags 1..4: [c2 c1; c3 c2] [a1; a2] = [c3; c4].
        let (c1, c2, c3, c4) = (c[0], c[1], c[2], c[3]);
        let det = c2 * c2 - c1 * c3;
        if det.abs() < 1e-300 {
            return None;
        }
        let a1 = (c3 * c2 - c1 * c4) / det;
        let a2 = (c2 * c4 - c3 * c3) / det;
        if a2 >= 0.0 {
            return None;
        }
        let r = (-a2).sqrt(); // e^{−γΔ/2}
        let cos = (a1 / (2.0 * r)).clamp(-1.0, 1.0);
        let wd = cos.acos() / dt;
        let h = -r.ln() / dt;
        Some((wd * wd + h * h).sqrt())
    };
    let blocks = 10usize;
    let parts: Vec<[f64; 4]> = (0..blocks)
        .map(|b| lag_sums(b * t / blocks..(b + 1) * t / blocks))
        .collect();
    let total = parts
        .iter()
        .fold([0.0; 4], |acc, p| std::array::from_fn(|i| acc[i] + p[i]));
    let full = estimate(total)?;
    let leave: Vec<f64> = parts
        .iter()
        .filter_map(|p| estimate(std::array::from_fn(|i| total[i] - p[i])))
        .collect();
    if leave.len() < blocks {
        return None;
    }
    let mean = leave.iter().sum::<f64>() / blocks as f64;
    let var =
        (blocks - 1) as f64 / blocks as f64 * leave.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    Some((full, var.sqrt()))
}

/// Estimate from accumulated (num, den) over 10 blocks with a delete-one jackknife error.
fn jackknife(
    t: usize,
    sums: impl Fn(std::ops::Range<usize>) -> (f64, f64),
    estimate: impl Fn(f64, f64) -> Option<f64>,
) -> Option<(f64, f64)> {
    let blocks = 10usize;
    let parts: Vec<(f64, f64)> = (0..blocks)
        .map(|b| sums(b * t / blocks..(b + 1) * t / blocks))
        .collect();
    let (n, d) = parts
        .iter()
        .fold((0.0, 0.0), |acc, p| (acc.0 + p.0, acc.1 + p.1));
    let full = estimate(n, d)?;
    let leave: Vec<f64> = parts
        .iter()
        .filter_map(|p| estimate(n - p.0, d - p.1))
        .collect();
    if leave.len() < blocks {
        return None;
    }
    let mean = leave.iter().sum::<f64>() / blocks as f64;
    let var =
        (blocks - 1) as f64 / blocks as f64 * leave.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    Some((full, var.sqrt()))
}

/// Matrix pencil on the four real series of one wavenumber: (ω₀, σ, γ, σ_γ).
fn pencil_mode(series: &[&Vec<Complex64>; 2], dt: f64, edge: bool) -> Option<(f64, f64, f64, f64)> {
    let mut ests = Vec::new();
    for s in series {
        let parts: [Vec<f64>; 2] = [
            s.iter().map(|c| c.re).collect(),
            s.iter().map(|c| c.im).collect(),
        ];
        for p in &parts {
            if edge && p.iter().all(|x| x.abs() < 1e-300) {
                continue;
            }
            if let Some(e) = pencil(p, dt) {
                ests.push(e);
            }
        }
    }
    if ests.len() < 2 {
        return None;
    }
    let k = ests.len() as f64;
    let mw = ests.iter().map(|e| e.0).sum::<f64>() / k;
    let mg = ests.iter().map(|e| e.1).sum::<f64>() / k;
    let sw = (ests.iter().map(|e| (e.0 - mw).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
    let sg = (ests.iter().map(|e| (e.1 - mg).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
    Some((mw, sw, mg, sg))
}

/// Matrix pencil of order 2 on a real series: the conjugate pair z = e^{(−γ/2 ± iω_d)Δ};
/// returns (ω₀ = |ln z|/Δ, γ = −2 ln|z|/Δ).
pub fn pencil(y: &[f64], dt: f64) -> Option<(f64, f64)> {
    let t = y.len();
    let l = (t / 3).max(2);
    let rows = t - l;
    if rows < 3 {
        return None;
    }
    let hankel = faer::Mat::<f64>::from_fn(rows, l + 1, |i, j| y[i + j]);
    let svd = hankel.thin_svd().ok()?;
    let v = svd.V();
    // Signal subspace: the first 2 right singular vectors; V1 drops the last row, V2 the first.
    let v1 = faer::Mat::<f64>::from_fn(l, 2, |i, j| v[(i, j)]);
    let v2 = faer::Mat::<f64>::from_fn(l, 2, |i, j| v[(i + 1, j)]);
    // Least squares V1 X = V2 (2 x 2 X), eigenvalues of X are z.
    let g = v1.transpose() * &v1;
    let r = v1.transpose() * &v2;
    let det = g[(0, 0)] * g[(1, 1)] - g[(0, 1)] * g[(1, 0)];
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = [
        [g[(1, 1)] / det, -g[(0, 1)] / det],
        [-g[(1, 0)] / det, g[(0, 0)] / det],
    ];
    let x = [
        [
            inv[0][0] * r[(0, 0)] + inv[0][1] * r[(1, 0)],
            inv[0][0] * r[(0, 1)] + inv[0][1] * r[(1, 1)],
        ],
        [
            inv[1][0] * r[(0, 0)] + inv[1][1] * r[(1, 0)],
            inv[1][0] * r[(0, 1)] + inv[1][1] * r[(1, 1)],
        ],
    ];
    let tr = x[0][0] + x[1][1];
    let dt2 = x[0][0] * x[1][1] - x[0][1] * x[1][0];
    let disc = 0.25 * tr * tr - dt2;
    if disc >= 0.0 || dt2 <= 0.0 {
        return None; // not an oscillating pair
    }
    let z = Complex64::new(0.5 * tr, (-disc).sqrt());
    let lnz = z.ln();
    let gamma = -2.0 * lnz.re / dt;
    let wd = lnz.im.abs() / dt;
    Some(((wd * wd + 0.25 * gamma * gamma).sqrt(), gamma))
}
