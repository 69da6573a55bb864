//! The matrix pencil method (Hua & Sarkar 1990) for modes with few periods in the
//! record.

use rustfft::num_complex::Complex64;

/// The matrix pencil's estimates of one wavenumber: the means over its independent
/// real series and their sample scatter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PencilEstimate {
    /// Mean ω₀ (rad/s).
    pub omega: f64,
    /// Sample standard deviation of the ω₀ estimates (rad/s).
    pub omega_scatter: f64,
    /// Mean γ (s⁻¹).
    pub gamma: f64,
    /// Sample standard deviation of the γ estimates (s⁻¹).
    pub gamma_scatter: f64,
    /// Independent estimates averaged (at least 2).
    pub count: usize,
}

/// Fewest degrees of freedom of the pooled scatter for pencil points to be given.
pub const MIN_POOLED_DOF: usize = 3;

/// Most draws of white noise behind [`white_noise_fraction`].
const NOISE_DRAWS: usize = 200;

/// Fewest draws, for long records (the draws' work is capped at [`NOISE_WORK`]).
const MIN_NOISE_DRAWS: usize = 20;

/// Cap on the draws' work, in units of rows x columns² of the Hankel matrix (~1 s).
const NOISE_WORK: f64 = 4e9;

/// The signal fraction of white noise: the largest, over [`NOISE_DRAWS`] Gaussian white
/// series of length `t` (fewer for long records, at least [`MIN_NOISE_DRAWS`]; a fixed
/// seed, so the same `t` always gives the same number, cached per `t`), of the share
/// of the pencil's Hankel energy in its two leading singular values
/// ([`signal_fraction`]). A damped oscillation puts nearly all of it there (rank 2); a
/// series of measurement noise alone spreads it over all of them (about 2 ln c / c for
/// c columns), and a pencil point taken on one is a frequency of the noise. A series
/// must exceed this to be used — about one white series in [`NOISE_DRAWS`] would pass
/// by chance.
pub(super) fn white_noise_fraction(t: usize) -> f64 {
    use rand_distr::{Distribution, StandardNormal};
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static CACHE: OnceLock<Mutex<HashMap<usize, f64>>> = OnceLock::new();
    // Computed under the lock: the modes of one record ask in parallel, and one of
    // them draws while the others wait for its answer.
    let mut cache = CACHE
        .get_or_init(|| Mutex::new(HashMap::new()))
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    *cache.entry(t).or_insert_with(|| {
        let l = (t / 3).max(2) as f64;
        let work = (t as f64 - l).max(1.0) * (l + 1.0).powi(2);
        let draws = ((NOISE_WORK / work) as usize).clamp(MIN_NOISE_DRAWS, NOISE_DRAWS);
        let mut rng = crate::rng::rng(0x9e37_79b9_7f4a_7c15 ^ t as u64);
        (0..draws)
            .filter_map(|_| {
                let y: Vec<f64> = (0..t).map(|_| StandardNormal.sample(&mut rng)).collect();
                signal_fraction(&y)
            })
            .fold(0.0, f64::max)
    })
}

/// The pencil's Hankel matrix of `y`: (t − L) x (L + 1), L = max(t/3, 2); None when
/// the series is too short for a pencil.
fn hankel(y: &[f64]) -> Option<faer::Mat<f64>> {
    let t = y.len();
    let l = (t / 3).max(2);
    let rows = t.checked_sub(l)?;
    (rows >= 3).then(|| faer::Mat::<f64>::from_fn(rows, l + 1, |i, j| y[i + j]))
}

/// (σ₁² + σ₂²)/Σσᵢ² of the pencil's Hankel matrix of `y`: how much of the series is one
/// oscillating pair.
pub(super) fn signal_fraction(y: &[f64]) -> Option<f64> {
    let s = hankel(y)?.singular_values().ok()?;
    let total: f64 = s.iter().map(|x| x * x).sum();
    (total > 0.0).then(|| s.iter().take(2).map(|x| x * x).sum::<f64>() / total)
}

/// Matrix pencil on the four real series of one wavenumber; a series whose
/// [`signal_fraction`] is not above `noise_fraction` (that of white noise of its length,
/// [`white_noise_fraction`]) gives no estimate.
pub(super) fn pencil_mode(
    series: &[&Vec<Complex64>],
    dt: f64,
    edge: bool,
    noise_fraction: f64,
) -> Option<PencilEstimate> {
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
            if signal_fraction(p).is_none_or(|f| f <= noise_fraction) {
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
    let sw = (ests.iter().map(|e| (e.0 - mw).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    let sg = (ests.iter().map(|e| (e.1 - mg).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    Some(PencilEstimate {
        omega: mw,
        omega_scatter: sw,
        gamma: mg,
        gamma_scatter: sg,
        count: ests.len(),
    })
}

/// Standard errors of the pencil points of one record, (σ_ω, σ_γ) each, or None when
/// the record has too few independent estimates to say how good they are.
///
/// A point's scatter rests on 2–4 estimates, and by chance it can come out far too
/// small (two of them agreeing to 10⁻⁴ gave an f_BZ of 0.0003 Hz error from 21
/// frames). So the scatter is pooled over the record's pencil points — the relative
/// scatter of ω₀, s²_pool = Σ (k_j − 1) s_j²/ω_j² / Σ (k_j − 1), and the absolute one
/// of γ — and each point's standard error is max(s_j, pooled)/√k_j. Without
/// [`MIN_POOLED_DOF`] degrees of freedom in the pool there are no pencil errors.
pub(super) fn pooled_errors(points: &[PencilEstimate]) -> Option<Vec<(f64, f64)>> {
    let dof: usize = points.iter().map(|p| p.count - 1).sum();
    if dof < MIN_POOLED_DOF {
        return None;
    }
    let weight = |p: &PencilEstimate| (p.count - 1) as f64;
    let rel = points
        .iter()
        .map(|p| weight(p) * (p.omega_scatter / p.omega).powi(2))
        .sum::<f64>()
        / dof as f64;
    let gam = points
        .iter()
        .map(|p| weight(p) * p.gamma_scatter.powi(2))
        .sum::<f64>()
        / dof as f64;
    Some(
        points
            .iter()
            .map(|p| {
                let k = (p.count as f64).sqrt();
                (
                    p.omega_scatter.max(p.omega * rel.sqrt()) / k,
                    p.gamma_scatter.max(gam.sqrt()) / k,
                )
            })
            .collect(),
    )
}

/// Matrix pencil of order 2 on a real series: the conjugate pair z = e^{(−γ/2 ± iω_d)Δ};
/// returns (ω₀ = |ln z|/Δ, γ = −2 ln|z|/Δ).
pub fn pencil(y: &[f64], dt: f64) -> Option<(f64, f64)> {
    let hankel = hankel(y)?;
    let l = hankel.ncols() - 1;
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
