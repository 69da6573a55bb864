//! Real 2 x 2 matrices: the propagators of one oscillator (a mode's (x, ẋ) over a
//! step, a period, a modulation cycle) in the Floquet analysis, the modal tier and the
//! stability analysis of the integrators.

/// A real 2 x 2 matrix, row-major.
pub type Mat2 = [[f64; 2]; 2];

/// 2 x 2 product a·b.
pub fn mul(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// The identity.
pub const IDENTITY: Mat2 = [[1.0, 0.0], [0.0, 1.0]];

/// exp(M) of a real 2 x 2 matrix in closed form: with M = (tr/2) I + N, N traceless,
/// N² = s² I, exp(M) = e^{tr/2} (cosh s I + sinh(s)/s N) (cos/sin for s² < 0).
pub fn expm(m: &Mat2) -> Mat2 {
    let half = 0.5 * (m[0][0] + m[1][1]);
    let n = [[m[0][0] - half, m[0][1]], [m[1][0], m[1][1] - half]];
    let s2 = n[0][0] * n[0][0] + n[0][1] * n[1][0];
    if s2 > 1.0 {
        // s from |N₀₀| √(1 + N₀₁N₁₀/N₀₀²) where N₀₀² alone would overflow.
        let q = n[0][1] * n[1][0];
        let s = if s2.is_finite() {
            s2.sqrt()
        } else {
            n[0][0].abs() * (1.0 + q / n[0][0] / n[0][0]).sqrt()
        };
        // Real eigenvalues tr/2 ± s far apart (an overdamped mode: γΔ ≫ 1): e^{tr/2}
        // cosh s would be 0 · ∞. Take e^{λ±} directly, the eigenvalue nearer zero from
        // λ₊ λ₋ = det M (no cancellation): e^{tr/2} cosh s = (e^{λ₊} + e^{λ₋})/2,
        // e^{tr/2} sinh s / s = (e^{λ₊} − e^{λ₋})/(2s).
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let (hi, lo) = if half < 0.0 {
            (det / (half - s), half - s)
        } else {
            (half + s, det / (half + s))
        };
        let (eh, el) = (hi.exp(), lo.exp());
        let (c, sh) = (0.5 * (eh + el), 0.5 * (eh - el) / s);
        return [
            [c + sh * n[0][0], sh * n[0][1]],
            [sh * n[1][0], c + sh * n[1][1]],
        ];
    }
    let (c, sinc) = if s2 > 0.0 {
        let s = s2.sqrt();
        (
            s.cosh(),
            if s > 1e-8 {
                s.sinh() / s
            } else {
                1.0 + s2 / 6.0
            },
        )
    } else {
        let s = (-s2).sqrt();
        (
            s.cos(),
            if s > 1e-8 {
                s.sin() / s
            } else {
                1.0 + s2 / 6.0
            },
        )
    };
    let e = half.exp();
    [
        [e * (c + sinc * n[0][0]), e * sinc * n[0][1]],
        [e * sinc * n[1][0], e * (c + sinc * n[1][1])],
    ]
}

/// Spectral radius of a real 2 x 2 matrix.
pub fn spectral_radius(m: Mat2) -> f64 {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc < 0.0 {
        det.abs().sqrt()
    } else {
        let r = disc.sqrt();
        (0.5 * tr + r).abs().max((0.5 * tr - r).abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Law: ẍ + γẋ + ω²x = 0 with γ ≫ ω creeps as x(t) ≈ x₀ e^{−ω²t/γ} once the fast
    /// root −γ has died away; the closed form must give that, not 0 · ∞.
    #[test]
    fn an_overdamped_mode_creeps() {
        let (w2, dt) = (158.0, 0.0625);
        for gamma in [1e3, 1e6, 1e12, 1e300] {
            let e = expm(&[[0.0, dt], [-w2 * dt, -gamma * dt]]);
            // Roots −ω²/γ (1 + ω²/γ² + …) and ≈ −γ: [0][0] = e^{λ_slow dt} to O(ω²/γ²).
            let slow = (-w2 / gamma * (1.0 + w2 / (gamma * gamma)) * dt).exp();
            assert!(
                e.iter().flatten().all(|x| x.is_finite()),
                "γ = {gamma:e}: {e:?}"
            );
            assert!(
                (e[0][0] - slow).abs() < 1e-12 + 2.0 * w2 / (gamma * gamma),
                "γ = {gamma:e}: {e:?}"
            );
        }
    }

    /// The large-s branch and the cosh form agree where both are exact (s just above 1).
    #[test]
    fn both_forms_meet() {
        let m = [[0.3, 1.2], [0.9, -0.4]];
        let e = expm(&m);
        // Taylor series to convergence.
        let (mut term, mut sum) = (IDENTITY, IDENTITY);
        for k in 1..40 {
            term = mul(&term, &m);
            term = term.map(|r| r.map(|x| x / k as f64));
            sum = [
                [sum[0][0] + term[0][0], sum[0][1] + term[0][1]],
                [sum[1][0] + term[1][0], sum[1][1] + term[1][1]],
            ];
        }
        for (a, b) in e.iter().flatten().zip(sum.iter().flatten()) {
            assert!((a - b).abs() < 1e-14 * (1.0 + b.abs()), "{e:?} {sum:?}");
        }
    }
}
