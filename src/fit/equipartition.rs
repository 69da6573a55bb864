//! The equipartition estimate of ω per wavenumber (with velocities, or from the
//! sampled autocovariance at lags 1..4), with jackknife errors.

use rustfft::num_complex::Complex64;

/// Equipartition with velocities: ω² = Σ|Ȧ|²/Σ|A|² over both families; jackknife error.
pub(super) fn equipartition_velocity(
    a: &[&Vec<Complex64>],
    v: &[&Vec<Complex64>],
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
pub(super) fn equipartition_differences(a: &[&Vec<Complex64>], dt: f64) -> Option<(f64, f64)> {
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
pub(super) fn jackknife(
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
