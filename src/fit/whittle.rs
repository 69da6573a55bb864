//! The de-biased Whittle fit of one wavenumber: the expected periodogram of a thermal
//! damped oscillator with a white floor, fitted to the averaged looks.

use super::optimise::{fisher_covariance, nelder_mead};
use super::periodogram;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Autocovariance at lag τΔ of a thermal damped oscillator of variance σ².
pub(super) fn autocovariance(omega: f64, gamma: f64, var: f64, lag: f64) -> f64 {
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

/// Lags between exact anchors of [`autocovariance_series`]'s recurrence.
const ANCHOR: usize = 32;

/// [`autocovariance`] at lags τΔ, τ = 0..t. Underdamped (the fitted case), by the
/// rotation z_τ = z_{τ−1} e^{(−γ/2 + iω_d)Δ}, re-anchored with exact exp and sin/cos every
/// [`ANCHOR`] lags, so the rounding stays within ~ANCHOR ε of the direct formula; the
/// Whittle fit evaluates this series at every step of its optimiser, where sin and cos
/// of every lag were most of the cost.
pub(super) fn autocovariance_series(
    omega: f64,
    gamma: f64,
    var: f64,
    dt: f64,
    t: usize,
) -> Vec<f64> {
    let h = 0.5 * gamma;
    let d2 = omega * omega - h * h;
    if d2 <= 0.0 {
        return (0..t)
            .map(|tau| autocovariance(omega, gamma, var, tau as f64 * dt))
            .collect();
    }
    let wd = d2.sqrt();
    let step = Complex64::from_polar((-h * dt).exp(), wd * dt);
    let mut z = Complex64::new(1.0, 0.0);
    (0..t)
        .map(|tau| {
            if tau % ANCHOR == 0 {
                let lag = tau as f64 * dt;
                z = Complex64::from_polar((-h * lag).exp(), wd * lag);
            } else {
                z *= step;
            }
            var * (z.re + h / wd * z.im)
        })
        .collect()
}

/// Expected periodogram of the model (plus floor), for m = 0..=T/2.
pub(super) fn expected(
    theta: &[f64; 4],
    t: usize,
    dt: f64,
    planner: &mut FftPlanner<f64>,
) -> Vec<f64> {
    // θ = (ln ω₀, ln γ, ln(σ²/γ), ln B): σ²/γ sets the line's peak height, which decouples
    // it from the width (σ² and γ alone are strongly correlated in the likelihood).
    let (omega, gamma, floor) = (theta[0].exp(), theta[1].exp(), theta[3].exp());
    let var = (theta[2] + theta[1]).exp();
    let c0 = autocovariance(omega, gamma, var, 0.0);
    let mut g: Vec<Complex64> = autocovariance_series(omega, gamma, var, dt, t)
        .into_iter()
        .enumerate()
        .map(|(tau, c)| Complex64::new((1.0 - tau as f64 / t as f64) * c, 0.0))
        .collect();
    planner.plan_fft_forward(t).process(&mut g);
    (0..=t / 2)
        .map(|m| (dt * (2.0 * g[m].re - c0)).max(1e-300) + floor)
        .collect()
}

/// Negative de-biased Whittle log-likelihood for averaged periodogram values `ibar`
/// with `looks[m]` independent looks.
pub(super) fn whittle(
    theta: &[f64; 4],
    ibar: &[f64],
    looks: &[f64],
    band: std::ops::Range<usize>,
    t: usize,
    dt: f64,
    planner: &mut FftPlanner<f64>,
) -> f64 {
    let term = |m: usize, e: f64| looks[m] * (e.ln() + ibar[m] / e);
    match expected_closed(theta, band.clone(), t, dt) {
        Some(e) => band.zip(e).map(|(m, e)| term(m, e)).sum(),
        None => {
            let e = expected(theta, t, dt, planner);
            band.map(|m| term(m, e[m])).sum()
        }
    }
}

/// [`expected`] at the bins of `band` only, in closed form (O(1) per bin instead of an
/// FFT of the record per evaluation): with c(τ) = (σ²/2)[(1 − iκ) z^τ + c.c.],
/// z = e^{(−γ/2 + iω_d)Δ}, κ = γ/(2ω_d), each bin is a pair of sums
/// S(w) = Σ_{τ<T} (1 − τ/T) w^τ = (1 − q)/(1 − w) − (w − Tq + (T − 1)qw)/(T(1 − w)²),
/// w = z e^{−2πim/T}, q = w^T = z^T. None (use the FFT) when overdamped or when a bin's
/// |1 − w| < 1e-4, where the closed form would lose digits to cancellation.
fn expected_closed(
    theta: &[f64; 4],
    band: std::ops::Range<usize>,
    t: usize,
    dt: f64,
) -> Option<Vec<f64>> {
    let (omega, gamma, floor) = (theta[0].exp(), theta[1].exp(), theta[3].exp());
    let var = (theta[2] + theta[1]).exp();
    let h = 0.5 * gamma;
    let d2 = omega * omega - h * h;
    if d2 <= 0.0 {
        return None;
    }
    let wd = d2.sqrt();
    let kappa = h / wd;
    let tf = t as f64;
    let z = Complex64::from_polar((-h * dt).exp(), wd * dt);
    let zt = Complex64::from_polar((-h * dt * tf).exp(), wd * dt * tf);
    let one = Complex64::new(1.0, 0.0);
    let sum = |w: Complex64, q: Complex64| -> Option<Complex64> {
        let d = one - w;
        if d.norm() < 1e-4 {
            return None;
        }
        Some((one - q) / d - (w - q * tf + q * w * (tf - 1.0)) / (d * d * tf))
    };
    band.map(|m| {
        let rot = Complex64::from_polar(1.0, -2.0 * PI * m as f64 / tf);
        let g = 0.5
            * var
            * (Complex64::new(1.0, -kappa) * sum(z * rot, zt)?
                + Complex64::new(1.0, kappa) * sum(z.conj() * rot, zt.conj())?);
        Some((dt * (2.0 * g.re - var)).max(1e-300) + floor)
    })
    .collect()
}

/// Whittle fit of one wavenumber: (ω₀, σ_ω, γ, σ_γ).
pub(super) fn whittle_mode(
    series: &[&Vec<Complex64>],
    dt: f64,
    edge: bool,
) -> Option<(f64, f64, f64, f64)> {
    whittle_fit(series, dt, edge).map(|m| (m.omega, m.omega_stderr, m.gamma, m.gamma_stderr))
}

/// One mode's Whittle fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModeFit {
    /// ω₀ (s⁻¹) and its standard error.
    pub omega: f64,
    pub omega_stderr: f64,
    /// γ (s⁻¹) and its standard error.
    pub gamma: f64,
    pub gamma_stderr: f64,
    /// The line's variance over the floor's power within one line width,
    /// σ² / (B γ/2π): how far the mode stands above the noise.
    pub snr: f64,
    /// The line's variance σ² (units of the series squared).
    pub variance: f64,
}

/// Whittle fit of the looks `series` of one mode (complex amplitudes, each two real
/// oscillators; `edge`: real-valued modes, one oscillator per series).
pub(crate) fn whittle_fit(series: &[&Vec<Complex64>], dt: f64, edge: bool) -> Option<ModeFit> {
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
    let (var, floor) = ((x[2] + x[1]).exp(), x[3].exp());
    // Delta method: σ(e^x) = e^x σ(x).
    Some(ModeFit {
        omega,
        omega_stderr: omega * cov[0][0].sqrt(),
        gamma,
        gamma_stderr: gamma * cov[1][1].sqrt(),
        snr: var / (floor * gamma / (2.0 * PI)),
        variance: var,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form bins are the FFT's (the same sums), to 1e-9 relative, over every
    /// bin of a 2048-sample record for light, moderate and strong damping.
    #[test]
    fn closed_form_expected_periodogram_equals_the_fft() {
        let mut planner = FftPlanner::<f64>::new();
        let (t, dt) = (2048, 1.0 / 16.0);
        for (omega, gamma) in [(12.6f64, 0.3f64), (3.0, 0.05), (20.0, 4.0), (1.0, 1.5)] {
            let theta = [omega.ln(), gamma.ln(), (0.01f64).ln(), (1e-6f64).ln()];
            let fft = expected(&theta, t, dt, &mut planner);
            let Some(closed) = expected_closed(&theta, 1..t / 2 + 1, t, dt) else {
                panic!("ω {omega}, γ {gamma}: no closed form");
            };
            let worst = closed
                .iter()
                .zip(&fft[1..])
                .map(|(a, b)| ((a - b) / b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-9, "ω {omega}, γ {gamma}: {worst:e}");
        }
    }

    /// The recurrence is the direct formula up to rounding: over 5000 lags of an
    /// underdamped, a critically damped and an overdamped oscillator the two agree to
    /// 1e-13 of the variance (the recurrence's error grows by ~ε per lag between anchors).
    #[test]
    fn autocovariance_series_equals_the_direct_formula() {
        for (omega, gamma) in [(12.6, 0.3), (3.0, 0.01), (2.0, 4.0), (1.0, 5.0)] {
            let (var, dt, t) = (0.7, 1.0 / 16.0, 5000);
            let series = autocovariance_series(omega, gamma, var, dt, t);
            let worst = series
                .iter()
                .enumerate()
                .map(|(tau, c)| (c - autocovariance(omega, gamma, var, tau as f64 * dt)).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-13 * var, "ω {omega}, γ {gamma}: {worst:e}");
        }
    }
}
