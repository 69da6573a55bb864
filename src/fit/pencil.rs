//! The matrix pencil method (Hua & Sarkar 1990) for modes with few periods in the
//! record.

use rustfft::num_complex::Complex64;

/// Matrix pencil on the four real series of one wavenumber: (ω₀, σ, γ, σ_γ).
pub(super) fn pencil_mode(
    series: &[&Vec<Complex64>],
    dt: f64,
    edge: bool,
) -> Option<(f64, f64, f64, f64)> {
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
