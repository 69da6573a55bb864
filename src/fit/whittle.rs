//! The de-biased Whittle fit of one wavenumber: the expected periodogram of a thermal
//! damped oscillator with a white floor, fitted to the averaged looks.

use super::optimise::{fisher_covariance, nelder_mead, newton};
use crate::spectral::periodogram;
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
    band: &Band,
    t: usize,
    dt: f64,
    planner: &mut FftPlanner<f64>,
) -> f64 {
    band.range
        .clone()
        .zip(expected_band(theta, band, t, dt, planner))
        .map(|(m, e)| looks[m] * (e.ln() + ibar[m] / e))
        .sum()
}

/// [`expected`] on the bins of `band`: in closed form where [`ClosedLine`] holds, else
/// from the FFT.
fn expected_band(
    theta: &[f64; 4],
    band: &Band,
    t: usize,
    dt: f64,
    planner: &mut FftPlanner<f64>,
) -> Vec<f64> {
    if let Some(line) = ClosedLine::new(theta, t, dt) {
        if let Some(e) = band.rot.iter().map(|&rot| line.bin(rot)).collect() {
            return e;
        }
    }
    let e = expected(theta, t, dt, planner);
    band.range.clone().map(|m| e[m]).collect()
}

/// The fallback where Newton's method fails: Nelder–Mead from `start`, then restarts
/// from its best point (a simplex can stall in a curved valley).
fn simplex(f: &mut impl FnMut(&[f64; 4]) -> f64, start: [f64; 4]) -> Option<([f64; 4], f64)> {
    let (mut bx, mut bf) = nelder_mead(f, start, 0.3, 4000);
    for step in [0.1, 0.03, 0.01, 0.003] {
        let (y, fy) = nelder_mead(f, bx, step, 4000);
        if fy < bf {
            (bx, bf) = (y, fy);
        }
    }
    bf.is_finite().then_some((bx, bf))
}

/// The periodogram bins a fit uses, with each bin's rotation e^{−2πim/T} tabulated once
/// per band (the optimiser evaluates the likelihood thousands of times on one band).
pub(super) struct Band {
    pub range: std::ops::Range<usize>,
    rot: Vec<Complex64>,
}

impl Band {
    pub fn new(range: std::ops::Range<usize>, t: usize) -> Band {
        let rot = range
            .clone()
            .map(|m| Complex64::from_polar(1.0, -2.0 * PI * m as f64 / t as f64))
            .collect();
        Band { range, rot }
    }
}

/// [`expected`] bin by bin in closed form (O(1) per bin instead of an FFT of the record
/// per evaluation): with c(τ) = (σ²/2)[(1 − iκ) z^τ + c.c.], z = e^{(−γ/2 + iω_d)Δ},
/// κ = γ/(2ω_d), each bin is a pair of sums
/// S(w) = Σ_{τ<T} (1 − τ/T) w^τ = (1 − q)/(1 − w) − (w − Tq + (T − 1)qw)/(T(1 − w)²),
/// w = z e^{−2πim/T}, q = w^T = z^T. Not available ([`ClosedLine::new`] None) when
/// overdamped; a bin is None (use the FFT) where |1 − w| < 1e-4, where the closed form
/// would lose digits to cancellation.
struct ClosedLine {
    z: Complex64,
    zt: Complex64,
    kappa: f64,
    var: f64,
    floor: f64,
    tf: f64,
    dt: f64,
}

impl ClosedLine {
    fn new(theta: &[f64; 4], t: usize, dt: f64) -> Option<ClosedLine> {
        let (omega, gamma, floor) = (theta[0].exp(), theta[1].exp(), theta[3].exp());
        let var = (theta[2] + theta[1]).exp();
        let h = 0.5 * gamma;
        let d2 = omega * omega - h * h;
        if d2 <= 0.0 {
            return None;
        }
        let wd = d2.sqrt();
        let tf = t as f64;
        Some(ClosedLine {
            z: Complex64::from_polar((-h * dt).exp(), wd * dt),
            zt: Complex64::from_polar((-h * dt * tf).exp(), wd * dt * tf),
            kappa: h / wd,
            var,
            floor,
            tf,
            dt,
        })
    }

    /// The expected periodogram at the bin of rotation `rot` = e^{−2πim/T}.
    fn bin(&self, rot: Complex64) -> Option<f64> {
        let one = Complex64::new(1.0, 0.0);
        let tf = self.tf;
        let sum = |w: Complex64, q: Complex64| -> Option<Complex64> {
            let d = one - w;
            // |1 − w| < 1e-4, compared squared (no hypot in the optimiser's inner loop).
            if d.norm_sqr() < 1e-8 {
                return None;
            }
            Some((one - q) / d - (w - q * tf + q * w * (tf - 1.0)) / (d * d * tf))
        };
        let g = 0.5
            * self.var
            * (Complex64::new(1.0, -self.kappa) * sum(self.z * rot, self.zt)?
                + Complex64::new(1.0, self.kappa) * sum(self.z.conj() * rot, self.zt.conj())?);
        Some((self.dt * (2.0 * g.re - self.var)).max(1e-300) + self.floor)
    }
}

/// [`expected`] at the bins of `band` only, by [`ClosedLine`]; None where it is not
/// available.
#[cfg(test)]
fn expected_closed(theta: &[f64; 4], band: &Band, t: usize, dt: f64) -> Option<Vec<f64>> {
    let line = ClosedLine::new(theta, t, dt)?;
    band.rot.iter().map(|&rot| line.bin(rot)).collect()
}

/// Smallest detection statistic of a line that is used: twice the log-likelihood
/// ratio over a flat spectrum. Lines fitted to white noise alone reach ~23 (see the
/// test `a_line_on_white_noise_is_not_detected`); their signal-to-floor ratio does not
/// tell them apart (a broad "line" on a vanishing floor has a large one).
pub const MIN_DETECTION: f64 = 40.0;

/// Whittle fit of one wavenumber: (ω₀, σ_ω, γ, σ_γ); None unless the line is detected
/// above the noise ([`MIN_DETECTION`]).
pub(super) fn whittle_mode(
    series: &[&Vec<Complex64>],
    dt: f64,
    edge: bool,
) -> Option<(f64, f64, f64, f64)> {
    whittle_fit(series, dt, edge)
        .filter(ModeFit::detected)
        .map(|m| (m.omega, m.omega_stderr, m.gamma, m.gamma_stderr))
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
    /// 2(ℓ_flat − ℓ_line): twice the log-likelihood ratio of the fitted line against a
    /// flat spectrum (measurement noise alone) on the fit's band.
    pub detection: f64,
}

impl ModeFit {
    /// Whether the line is detected above measurement noise: its
    /// [`detection`](Self::detection) exceeds [`MIN_DETECTION`].
    pub fn detected(&self) -> bool {
        self.detection > MIN_DETECTION
    }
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
    let (mut x, mut fx) = ([0.0; 4], f64::NAN);
    for pass in 0..2 {
        let bins = Band::new(band.clone(), t);
        let (ib, lk): (Vec<f64>, Vec<f64>) = band.clone().map(|m| (ibar[m], looks[m])).unzip();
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
        let mut best: Option<([f64; 4], f64)> = None;
        for start in starts {
            let mut e = |th: &[f64; 4]| expected_band(th, &bins, t, dt, &mut planner);
            let y = newton(&mut e, &ib, &lk, start).or_else(|| {
                let mut f = |th: &[f64; 4]| whittle(th, &ibar, &looks, &bins, t, dt, &mut planner);
                simplex(&mut f, start)
            })?;
            if best.is_none_or(|b| y.1 < b.1) {
                best = Some(y);
            }
        }
        (x, fx) = best?;
        if pass == 0 {
            band = band_of(x[0].exp(), 10.0 * x[1].exp() / (2.0 * PI * df));
        }
    }
    // The likelihood ratio against a flat spectrum on the same band (the floor alone,
    // at its maximum-likelihood level B̂ = Σ K Ī / Σ K, where ℓ = Σ K (ln B̂ + 1)).
    let (kk, ki) = band.clone().fold((0.0, 0.0), |(k, i), m| {
        (k + looks[m], i + looks[m] * ibar[m])
    });
    let flat = kk * ((ki / kk).ln() + 1.0);
    let cov = fisher_covariance(&x, &looks, band, &mut |th| {
        expected(th, t, dt, &mut planner)
    })?;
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
        detection: 2.0 * (flat - fx),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::optimise::FLOOR_DECREMENT;

    /// The closed-form bins are the FFT's (the same sums), to 1e-9 relative, over every
    /// bin of a 2048-sample record for light, moderate and strong damping.
    #[test]
    fn closed_form_expected_periodogram_equals_the_fft() {
        let mut planner = FftPlanner::<f64>::new();
        let (t, dt) = (2048, 1.0 / 16.0);
        for (omega, gamma) in [(12.6f64, 0.3f64), (3.0, 0.05), (20.0, 4.0), (1.0, 1.5)] {
            let theta = [omega.ln(), gamma.ln(), (0.01f64).ln(), (1e-6f64).ln()];
            let fft = expected(&theta, t, dt, &mut planner);
            let Some(closed) = expected_closed(&theta, &Band::new(1..t / 2 + 1, t), t, dt) else {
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

    /// Newton's method (the fast path) reaches the simplex's optimum (the slow, plain
    /// twin): on averaged periodograms drawn from the model (Ī_m = E_m × Gamma(K, 1/K),
    /// K = 2 looks), over light to strong damping, a floor near and far below the line,
    /// and starts off by factors of 2–4 in γ, both give the same θ within 1e-2 of its
    /// standard errors (the simplex's own spread of ℓ, 3e-9, allows ~1e-4), and Newton's
    /// likelihood is no worse than the simplex's by more than 10 FLOOR_DECREMENT: what a
    /// floor running off to zero may leave is of that order (it is not quadratic, so
    /// the decrement only estimates it; 9e-5 seen), while a wrong basin costs O(1)
    /// (1.09 seen, from a start with the floor far below the data).
    #[test]
    fn newton_reaches_the_simplex_optimum() {
        use rand_distr::{Distribution, Gamma};
        let (t, dt) = (2048, 1.0 / 16.0);
        let mut planner = FftPlanner::<f64>::new();
        let mut rng = crate::rng::rng(7);
        let looks_per_bin = 2.0;
        let gamma_draw = Gamma::new(looks_per_bin, 1.0 / looks_per_bin).unwrap();
        let mut compared = 0;
        for (omega, gamma, floor) in [
            (12.6f64, 0.3f64, 1e-6f64),
            (12.6, 0.3, 1e-12),
            (3.0, 0.05, 1e-5),
            (20.0, 4.0, 1e-7),
            (7.0, 1.0, 1e-4),
        ] {
            let truth = [omega.ln(), gamma.ln(), (0.01f64 / gamma).ln(), floor.ln()];
            let df = 1.0 / (t as f64 * dt);
            let centre = omega / (2.0 * PI * df);
            let width = (10.0 * gamma / (2.0 * PI * df)).max(24.0);
            let range = ((centre - width).floor().max(1.0) as usize)
                ..((centre + width).ceil() as usize + 1).min(t / 2 + 1);
            let band = Band::new(range.clone(), t);
            let e = expected(&truth, t, dt, &mut planner);
            let mut ibar = vec![0.0; t / 2 + 1];
            for m in range.clone() {
                ibar[m] = e[m] * gamma_draw.sample(&mut rng);
            }
            let looks = vec![looks_per_bin; t / 2 + 1];
            let (ib, lk): (Vec<f64>, Vec<f64>) = range.clone().map(|m| (ibar[m], looks[m])).unzip();
            let cov = fisher_covariance(&truth, &looks, range.clone(), &mut |th| {
                expected(th, t, dt, &mut planner)
            })
            .expect("the model's information is regular");
            // The floor starts where whittle_fit's does: the lowest decile of the data.
            let mut sorted = ib.clone();
            sorted.sort_by(f64::total_cmp);
            let floor0 = sorted[sorted.len() / 10];
            for off in [0.5f64, 2.0, 4.0] {
                let start = [
                    truth[0],
                    truth[1] + off.ln(),
                    truth[2] - off.ln(),
                    floor0.ln(),
                ];
                let mut ex = |th: &[f64; 4]| expected_band(th, &band, t, dt, &mut planner);
                let (xn, fnew) = newton(&mut ex, &ib, &lk, start).expect("Newton converges");
                let mut f = |th: &[f64; 4]| whittle(th, &ibar, &looks, &band, t, dt, &mut planner);
                let (xs, fs) = simplex(&mut f, start).expect("the simplex converges");
                assert!(
                    fnew <= fs + 10.0 * FLOOR_DECREMENT,
                    "ω {omega} γ {gamma} B {floor} off {off}: ℓ {fnew} > {fs}"
                );
                for i in 0..3 {
                    let z = (xn[i] - xs[i]) / cov[i][i].sqrt();
                    assert!(
                        z.abs() < 1e-2,
                        "ω {omega} γ {gamma} B {floor} off {off}: θ{i} differs by {z:e} σ"
                    );
                }
                compared += 1;
            }
        }
        assert_eq!(compared, 15);
    }

    /// A line fitted to measurement noise alone (white, two complex looks, as the
    /// diagonal families of one (1,1)_T wavenumber) has 2Δℓ below MIN_DETECTION: over
    /// 100 records at each of 40, 256 and 2048 samples the largest seen is ~23 (the
    /// χ²-like tail of a three-parameter line placed at the record's highest noise
    /// peak), and the threshold is 40. The same records with a damped oscillation of
    /// ten times the noise's variance added are detected every time (a line of the
    /// noise's own variance in 40 samples gives 2Δℓ ≈ 40–60: the limit of detection).
    #[test]
    fn a_line_on_white_noise_is_not_detected() {
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = crate::rng::rng(11);
        let dt = 0.0625;
        for t in [40usize, 256, 2048] {
            let (mut worst_noise, mut weakest_line) = (0.0f64, f64::INFINITY);
            for _ in 0..100 {
                let mut white = || -> Vec<Complex64> {
                    (0..t)
                        .map(|_| {
                            Complex64::new(
                                StandardNormal.sample(&mut rng),
                                StandardNormal.sample(&mut rng),
                            )
                        })
                        .collect()
                };
                let (a, b) = (white(), white());
                if let Some(m) = whittle_fit(&[&a, &b], dt, false) {
                    worst_noise = worst_noise.max(m.detection);
                }
                // A line of ten times the noise's variance (2 per complex sample) at
                // 3 Hz, γ = 0.5 s⁻¹, added as a rotating amplitude with its own phase.
                let line = |s: &[Complex64], phase: f64| -> Vec<Complex64> {
                    s.iter()
                        .enumerate()
                        .map(|(i, z)| {
                            let tau = i as f64 * dt;
                            z + Complex64::from_polar(
                                (20.0f64).sqrt() * (-0.25 * tau).exp(),
                                2.0 * PI * 3.0 * tau + phase,
                            )
                        })
                        .collect()
                };
                let (la, lb) = (line(&a, 0.3), line(&b, 1.9));
                let detected = whittle_fit(&[&la, &lb], dt, false).map_or(0.0, |m| m.detection);
                weakest_line = weakest_line.min(detected);
            }
            assert!(
                worst_noise < MIN_DETECTION,
                "{t} samples: a line on noise alone reached 2Δℓ = {worst_noise:.1}"
            );
            println!("{t} samples: noise up to {worst_noise:.1}, lines from {weakest_line:.1}");
            assert!(
                weakest_line > MIN_DETECTION,
                "{t} samples: a line of ten times the noise's variance gave only {weakest_line:.1}"
            );
        }
    }
}
