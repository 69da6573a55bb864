//! The optimiser and the error model of the Whittle fit: Nelder–Mead in four
//! dimensions and the covariance from the observed Fisher information (numerical
//! Hessian).

use super::whittle::expected;
use rustfft::FftPlanner;

/// Nelder–Mead minimization in 4 dimensions from `x0` with initial step `step`.
pub(super) fn nelder_mead(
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
pub(super) fn fisher_covariance(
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
