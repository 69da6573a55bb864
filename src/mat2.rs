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
