//! The stability chart's kernel: tr M of one mode at [`LANES`] depths at once, the
//! same Magnus-4 half-period product as [`Hill::trace`], batched.
//!
//! For one mode (ω, γ) at one modulation rate Ω every depth h takes the same steps at
//! the same times, so the cosines cos Ω t at the Gauss points are computed once per step
//! count ([`GaussCosines`], exactly as `Hill::trace` computes them) and the depths run
//! side by side in vector lanes. Each step's propagator exp(Ω₄) of the traceless Ω₄ =
//! [[c, Δ], [−Δ p̄, −c]] (c = √3/12 Δ² (p₂ − p₁), p̄ = (p₁ + p₂)/2) is
//! C(x) I + S(x) Ω₄ with x = c² − Δ² p̄ = −det Ω₄ and
//!
//! ```text
//! C(x) = Σ_k x^k / (2k)!  = cos √−x  (cosh √x for x > 0),
//! S(x) = Σ_k x^k / (2k+1)! = sin √−x / √−x  (sinh √x / √x),
//! ```
//!
//! summed to the first K terms with x_max^K/(2K)! < 1e-17 for the batch's bound x_max
//! on |x| (K ≤ 13, x_max ≤ 1: far below the rounding of one step), with no square root
//! or trigonometric call. Where some step
//! could have |x| > 1 (a very stiff or very deep mode: the bound Δ²(ω²(1 + |h|) +
//! γ²/4) + c² is checked first), or where e^{γT/2} would overflow, the caller falls back
//! to `Hill::trace`. The two differ only by the rounding of the exponential (≲ 1e-15
//! relative per step): the tests hold the batch to `Hill::trace` within 1e-12.

use crate::floquet::{Hill, MAX_DAMPING_EXPONENT};

/// Depths evaluated side by side: two 512-bit vectors (four 256-bit ones) per quantity,
/// so that the independent lanes hide the latency of the series and the product (16
/// lanes ran the chart 1.8x faster than 8 on this machine).
pub const LANES: usize = 16;

/// Most terms of the C and S series (k = 0 ..= TERMS − 1), enough for |x| ≤ 1.
const TERMS: usize = 13;

/// Series terms for |x| ≤ `x_max` (≤ 1): the fewest K with x_max^K/(2K)! < 1e-17
/// (a tenth of the rounding of the sum's leading term, 1).
fn terms_for(x_max: f64) -> usize {
    let mut power = 1.0;
    for k in 1..=TERMS {
        power *= x_max;
        if power * INVERSE_FACTORIALS[2 * k] < 1e-17 {
            return k;
        }
    }
    TERMS
}

/// cos Ω t at the two Gauss points t + (½ ∓ √3/6) Δ of each step of a half period,
/// for `steps` steps per full period (as [`Hill::trace`] takes them).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussCosines {
    /// Ω (s⁻¹).
    pub drive: f64,
    /// Steps per full period.
    pub steps: usize,
    /// Step Δ (s).
    pub dt: f64,
    /// (cos Ω t₁, cos Ω t₂) of each step.
    pub cos: Vec<[f64; 2]>,
}

impl GaussCosines {
    /// The cosines of the half period's steps for `steps` steps per period of Ω.
    pub fn new(drive: f64, steps: usize) -> GaussCosines {
        let half = (steps / 2).max(1);
        let period = 2.0 * std::f64::consts::PI / drive;
        let dt = 0.5 * period / half as f64;
        let r = 3f64.sqrt() / 6.0;
        let cos = (0..half)
            .map(|k| {
                let t = k as f64 * dt;
                [
                    (drive * (t + (0.5 - r) * dt)).cos(),
                    (drive * (t + (0.5 + r) * dt)).cos(),
                ]
            })
            .collect();
        GaussCosines {
            drive,
            steps,
            dt,
            cos,
        }
    }
}

/// 1/n! for n = 0 ..= 2 TERMS (each the correctly rounded quotient of the previous
/// by n, as a loop at run time would give).
const INVERSE_FACTORIALS: [f64; 2 * TERMS + 1] = {
    let mut f = [1.0; 2 * TERMS + 1];
    let mut n = 1;
    while n <= 2 * TERMS {
        f[n] = f[n - 1] / n as f64;
        n += 1;
    }
    f
};

/// tr M of the mode (ω, γ) at the depths `depths`, with the steps of `cos`; None when
/// the series route does not apply (then [`Hill::trace`] per depth).
pub fn traces(
    omega: f64,
    gamma: f64,
    cos: &GaussCosines,
    depths: &[f64; LANES],
) -> Option<[f64; LANES]> {
    let period = 2.0 * std::f64::consts::PI / cos.drive;
    let dt = cos.dt;
    let shift = 0.25 * gamma * gamma;
    let w = 3f64.sqrt() / 12.0 * dt * dt;
    let h_max = depths.iter().fold(0.0f64, |m, h| m.max(h.abs()));
    let p_max = omega * omega * (1.0 + h_max) + shift;
    let c_max = w * 2.0 * omega * omega * h_max;
    let x_max = dt * dt * p_max + c_max * c_max;
    if 0.5 * gamma * period > MAX_DAMPING_EXPONENT || x_max > 1.0 {
        return None;
    }
    let terms = terms_for(x_max);
    let p = product_in(crate::simd::level(), omega, shift, w, terms, cos, depths);
    Some(finish(p, gamma, period))
}

/// tr M = e^{−γT/2} 2 (y₁ẏ₂ + ẏ₁y₂) from the half-period propagators (as
/// [`Hill::trace`]).
fn finish(p: [[f64; LANES]; 4], gamma: f64, period: f64) -> [f64; LANES] {
    let decay = (-0.5 * gamma * period).exp();
    std::array::from_fn(|l| {
        let (y1, v1, y2, v2) = (p[0][l], p[2][l], p[1][l], p[3][l]);
        decay * 2.0 * (y1 * v2 + v1 * y2)
    })
}

crate::simd::kernel! {
    /// [`product`] on the widest vector unit up to `level` (the same bits).
    fn product_in[](
        level,
        omega: f64,
        shift: f64,
        w: f64,
        terms: usize,
        cos: &GaussCosines,
        depths: &[f64; LANES],
    ) -> [[f64; LANES]; 4] = product[] on ["avx512f", "avx2"]
}

/// The half-period product of the steps' propagators, lane by lane: entries
/// [P₀₀, P₀₁, P₁₀, P₁₁]. Plain lane loops (no fused multiply–add: every build gives
/// the same bits).
#[inline(always)]
fn product(
    omega: f64,
    shift: f64,
    w: f64,
    terms: usize,
    cos: &GaussCosines,
    depths: &[f64; LANES],
) -> [[f64; LANES]; 4] {
    let inv = &INVERSE_FACTORIALS;
    let dt = cos.dt;
    let w2 = omega * omega;
    let mut p = [[1.0; LANES], [0.0; LANES], [0.0; LANES], [1.0; LANES]];
    // With p_i = ω²(1 + h cos Ω t_i) − γ²/4: c = w ω² h (cos Ω t₂ − cos Ω t₁) and
    // −Δ p̄ = −Δ(ω² − γ²/4) − Δ ω² h (cos Ω t₁ + cos Ω t₂)/2, lane constants times the
    // step's two cosine combinations.
    let k_c: [f64; LANES] = std::array::from_fn(|l| w * w2 * depths[l]);
    let k_0 = -dt * (w2 - shift);
    let k_1: [f64; LANES] = std::array::from_fn(|l| -dt * w2 * depths[l]);
    for &[c1, c2] in &cos.cos {
        let (diff, mean) = (c2 - c1, 0.5 * (c1 + c2));
        let mut cc = [0.0; LANES];
        let mut lower = [0.0; LANES];
        let mut x = [0.0; LANES];
        for l in 0..LANES {
            cc[l] = k_c[l] * diff;
            lower[l] = k_0 + k_1[l] * mean;
            x[l] = cc[l] * cc[l] + dt * lower[l];
        }
        let mut big_c = [inv[2 * (terms - 1)]; LANES];
        let mut big_s = [inv[2 * terms - 1]; LANES];
        for k in (0..terms - 1).rev() {
            for l in 0..LANES {
                big_c[l] = big_c[l] * x[l] + inv[2 * k];
                big_s[l] = big_s[l] * x[l] + inv[2 * k + 1];
            }
        }
        for l in 0..LANES {
            // The step [[C + S c, S Δ], [S lower, C − S c]] times P.
            let (a, b) = (big_c[l] + big_s[l] * cc[l], big_s[l] * dt);
            let (c, d) = (big_s[l] * lower[l], big_c[l] - big_s[l] * cc[l]);
            let (p00, p01, p10, p11) = (p[0][l], p[1][l], p[2][l], p[3][l]);
            p[0][l] = a * p00 + b * p10;
            p[1][l] = a * p01 + b * p11;
            p[2][l] = c * p00 + d * p10;
            p[3][l] = c * p01 + d * p11;
        }
    }
    p
}

/// [`traces()`], or [`Hill::trace`] per depth where the series does not apply.
pub fn traces_or_direct(
    omega: f64,
    gamma: f64,
    cos: &GaussCosines,
    depths: &[f64; LANES],
) -> [f64; LANES] {
    traces(omega, gamma, cos, depths).unwrap_or_else(|| {
        std::array::from_fn(|l| {
            Hill {
                omega,
                gamma,
                depth: depths[l],
                drive: cos.drive,
            }
            .trace(cos.steps)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The propagator product of every vector build this CPU has is the portable
    /// build's to the bit (same operations in the same order per lane), at depths of
    /// both signs, light and heavy damping, and several step counts.
    #[test]
    fn every_build_of_the_product_has_the_portable_bits() {
        let depths: [f64; LANES] = std::array::from_fn(|l| 0.9 * (l as f64 - 7.5) / 7.5);
        for (omega, gamma, steps) in [(3.1, 0.02, 16), (7.3, 1.4, 40), (0.4, 0.0, 9)] {
            let cos = GaussCosines::new(2.0 * std::f64::consts::PI * 1.7, steps);
            let (shift, w) = (0.25 * gamma * gamma, 3f64.sqrt() / 12.0 * cos.dt * cos.dt);
            let portable = product(omega, shift, w, 12, &cos, &depths);
            for level in crate::simd::testable() {
                let wide = product_in(level, omega, shift, w, 12, &cos, &depths);
                assert_eq!(
                    wide.map(|r| r.map(f64::to_bits)),
                    portable.map(|r| r.map(f64::to_bits)),
                    "{}",
                    level.name()
                );
            }
        }
    }
}
