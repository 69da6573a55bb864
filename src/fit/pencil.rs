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

/// Matrix pencil on the four real series of one wavenumber.
pub(super) fn pencil_mode(
    series: &[&Vec<Complex64>],
    dt: f64,
    edge: bool,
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
