//! The optimisers and the error model of the Whittle fit in four dimensions: Newton's
//! method with Fisher scoring (`newton`, the fast path), a Nelder–Mead simplex (the
//! fallback, and the slow twin the tests compare Newton with), and the covariance from the
//! Fisher information.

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
/// `F_ij = Σ_band K_m ∂_i ln E_m ∂_j ln E_m` (derivatives by central differences;
/// `expected` gives the model's E_m for m = 0..=T/2):
/// the asymptotic covariance of the estimate, positive definite by construction (unlike
/// a numerical Hessian of the observed likelihood, which a not-quite-converged simplex
/// can spoil). None if singular.
pub(super) fn fisher_covariance(
    theta: &[f64; 4],
    looks: &[f64],
    band: std::ops::Range<usize>,
    expected: &mut impl FnMut(&[f64; 4]) -> Vec<f64>,
) -> Option<[[f64; 4]; 4]> {
    let h = 1e-4;
    let grads: Vec<Vec<f64>> = (0..4)
        .map(|i| {
            let (mut a, mut b) = (*theta, *theta);
            a[i] += h;
            b[i] -= h;
            let (ea, eb) = (expected(&a), expected(&b));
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

/// Most iterations before [`newton`] gives up (it converges in 3–8 from a start inside
/// the line's basin).
const MAX_NEWTON_ITERATIONS: usize = 60;

/// Converged when the Newton decrement sᵀAs (A the matrix of the step s = −A⁻¹g) is
/// below this: twice the likelihood's predicted gain, and the square of θ's distance
/// from the optimum in standard errors, so θ is within 1e-4 σ (a simplex stopped at a
/// 3e-9 spread of ℓ, the same). A floor far below the line runs to ln B → −∞ at a
/// vanishing gain without this decrement falling: there the line's own parameters
/// are settled once each step is within 1e-4 of their standard errors.
const NEWTON_DECREMENT: f64 = 1e-8;

/// With the line's parameters settled, the decrement (twice the gain) a floor running
/// off to ln B → −∞ may leave: ℓ within 5e-5 of its supremum.
pub(super) const FLOOR_DECREMENT: f64 = 1e-4;

/// Largest step of one iteration in any log-parameter (a factor e²), so a step from a
/// poor start cannot overflow the model's exponentials.
const NEWTON_MAX_STEP: f64 = 2.0;

/// Minimize the Whittle likelihood ℓ(θ) = Σ_m K_m (L_m + Ī_m e^{−L_m}), L_m = ln E_m,
/// over a band by Newton's method: θ ← θ − α H⁻¹g with the gradient
/// g_i = Σ K_m (1 − Ī_m/E_m) ∂_i L_m and the observed Hessian
/// H_ij = Σ K_m [(Ī_m/E_m) ∂_i L_m ∂_j L_m + (1 − Ī_m/E_m) ∂_i∂_j L_m] (derivatives of L
/// by finite differences, h = 1e-4) with its eigenvalues λ replaced by
/// max(|λ|, 1e-9 λ_max), or the expected information F_ij = Σ K_m ∂_i L_m ∂_j L_m
/// (Fisher scoring, positive definite) where H has no positive curvature at all; α
/// halved until ℓ decreases. Scoring alone converges only
/// linearly where the line fits the data loosely (a third per iteration was seen);
/// Newton, quadratically near the optimum. `expected` gives E_m on the band; `ibar` and
/// `looks` are on the band too. Returns (θ, ℓ) at convergence, None when both
/// matrices are singular or it does not converge (the caller falls back to
/// [`nelder_mead`]). An iteration costs 15 evaluations of E, against the thousands a
/// simplex takes to the same precision.
pub(super) fn newton(
    expected: &mut impl FnMut(&[f64; 4]) -> Vec<f64>,
    ibar: &[f64],
    looks: &[f64],
    x0: [f64; 4],
) -> Option<([f64; 4], f64)> {
    use nalgebra::{Matrix4, Vector4};
    let value = |e: &[f64]| -> f64 {
        e.iter()
            .zip(ibar)
            .zip(looks)
            .map(|((e, i), k)| k * (e.ln() + i / e))
            .sum()
    };
    let logs = |e: Vec<f64>| -> Vec<f64> { e.into_iter().map(f64::ln).collect() };
    let h = 1e-4;
    let n = ibar.len();
    let mut x = x0;
    let mut e = expected(&x);
    let mut fx = value(&e);
    if !fx.is_finite() {
        return None;
    }
    let shifted = |x: &[f64; 4], steps: &[(usize, f64)]| -> [f64; 4] {
        let mut y = *x;
        for &(i, s) in steps {
            y[i] += s;
        }
        y
    };
    for _ in 0..MAX_NEWTON_ITERATIONS {
        let l0: Vec<f64> = e.iter().map(|v| v.ln()).collect();
        let lp: [Vec<f64>; 4] = std::array::from_fn(|i| logs(expected(&shifted(&x, &[(i, h)]))));
        let lm: [Vec<f64>; 4] = std::array::from_fn(|i| logs(expected(&shifted(&x, &[(i, -h)]))));
        let d: [Vec<f64>; 4] =
            std::array::from_fn(|i| (0..n).map(|m| (lp[i][m] - lm[i][m]) / (2.0 * h)).collect());
        // ∂_i∂_j L (i ≥ j): central on the diagonal, forward off it.
        let mut dd: [[Vec<f64>; 4]; 4] = Default::default();
        for i in 0..4 {
            dd[i][i] = (0..n)
                .map(|m| (lp[i][m] - 2.0 * l0[m] + lm[i][m]) / (h * h))
                .collect();
            for j in 0..i {
                let lpp = logs(expected(&shifted(&x, &[(i, h), (j, h)])));
                dd[i][j] = (0..n)
                    .map(|m| (lpp[m] - lp[i][m] - lp[j][m] + l0[m]) / (h * h))
                    .collect();
            }
        }
        let ratio: Vec<f64> = (0..n).map(|m| ibar[m] / e[m]).collect();
        let g = Vector4::from_fn(|i, _| {
            (0..n)
                .map(|m| looks[m] * (1.0 - ratio[m]) * d[i][m])
                .sum::<f64>()
        });
        let fisher =
            Matrix4::from_fn(|i, j| (0..n).map(|m| looks[m] * d[i][m] * d[j][m]).sum::<f64>());
        let hessian = Matrix4::from_fn(|i, j| {
            let l2 = if i >= j { &dd[i][j] } else { &dd[j][i] };
            (0..n)
                .map(|m| looks[m] * (ratio[m] * d[i][m] * d[j][m] + (1.0 - ratio[m]) * l2[m]))
                .sum::<f64>()
        });
        // The Newton matrix: H with each eigenvalue λ replaced by max(|λ|, 1e-9 λ_max).
        // A floor far below the line leaves ln B undetermined (its curvature → 0, below
        // the finite differences' rounding, so H is indefinite there); the floor keeps
        // that direction's step finite and leaves the others as Newton's. Scoring (F,
        // with the same relative ridge) if H has no positive curvature at all.
        let eig = hessian.symmetric_eigen();
        let top = eig.eigenvalues.max();
        let newton_matrix = (top > 0.0 && top.is_finite()).then(|| {
            let lambda = eig.eigenvalues.map(|l| l.abs().max(1e-9 * top));
            eig.eigenvectors * Matrix4::from_diagonal(&lambda) * eig.eigenvectors.transpose()
        });
        let ridge = Matrix4::identity() * (1e-9 * fisher.trace() / 4.0);
        let solver = newton_matrix
            .and_then(|a| a.cholesky())
            .or_else(|| (fisher + ridge).cholesky())?;
        let step = -solver.solve(&g);
        let decrement = -g.dot(&step);
        if !decrement.is_finite() {
            return None;
        }
        // Converged: the whole step is negligible, or (a floor running off to −∞) the
        // step of the line's own parameters (ω₀, γ, σ²/γ) is, in their standard errors,
        // and what the floor has left to gain is below FLOOR_DECREMENT.
        let line_settled = (fisher + ridge).try_inverse().is_some_and(|cov| {
            (0..3).all(|i| step[i] * step[i] < NEWTON_DECREMENT * cov[(i, i)].abs())
        });
        if decrement < NEWTON_DECREMENT || (line_settled && decrement < FLOOR_DECREMENT) {
            return Some((x, fx));
        }
        let longest = step.amax();
        let mut alpha = if longest > NEWTON_MAX_STEP {
            NEWTON_MAX_STEP / longest
        } else {
            1.0
        };
        let mut accepted = false;
        for _ in 0..40 {
            let trial: [f64; 4] = std::array::from_fn(|i| x[i] + alpha * step[i]);
            let et = expected(&trial);
            let ft = value(&et);
            if ft.is_finite() && ft <= fx {
                (x, e, fx) = (trial, et, ft);
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            // No decrease along the step: at the optimum to rounding if the predicted
            // gain is already negligible, else a failure.
            return (decrement < 1e-6).then_some((x, fx));
        }
    }
    None
}
