//! Wavevectors: the Brillouin-zone path Γ–X–M–Γ and the paper's (1,1)_T wavenumbers.
//!
//! Square lattice of constant a: Γ = (0, 0), X = (π/a, 0), M = (π/a, π/a). The (1,1)
//! direction reaches the zone edge at M, |q| = k_BZ = 2π/(√2 a) (the paper's dashed
//! line in Fig. 2(a)). A periodic n x n lattice has n (1,1) rows and its (1,1)_T
//! wavenumbers are k_j = j · 4π/(√2 a n), j = 0..n/2 — the paper's unit with N = n.

use std::f64::consts::{PI, SQRT_2};

pub use crate::lattice::{k_11t, k_bz_11, k_unit_11};

/// A named point of the Brillouin zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetryPoint {
    /// Label as printed on plots ("Γ", "X", "M").
    pub label: &'static str,
    /// Wavevector (qx, qy) in inverse length units.
    pub q: [f64; 2],
}

/// The corners of the path Γ–X–M–Γ for lattice constant a.
pub fn symmetry_points(spacing: f64) -> [SymmetryPoint; 4] {
    let e = PI / spacing;
    [
        SymmetryPoint {
            label: "Γ",
            q: [0.0, 0.0],
        },
        SymmetryPoint {
            label: "X",
            q: [e, 0.0],
        },
        SymmetryPoint {
            label: "M",
            q: [e, e],
        },
        SymmetryPoint {
            label: "Γ",
            q: [0.0, 0.0],
        },
    ]
}

/// One sample of the path: its arc length from Γ and its wavevector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Cumulative |Δq| along the path from the first Γ, inverse length units.
    pub position: f64,
    /// Wavevector (qx, qy).
    pub q: [f64; 2],
}

/// Sample Γ–X–M–Γ with about `points_per_edge` points on Γ–X (X–M gets as many,
/// M–Γ √2 times as many, so the spacing is uniform). Corners are included once.
pub fn gamma_x_m_gamma(spacing: f64, points_per_edge: usize) -> Vec<PathPoint> {
    let corners = symmetry_points(spacing);
    let step = (PI / spacing) / points_per_edge.max(1) as f64;
    let mut out = vec![PathPoint {
        position: 0.0,
        q: corners[0].q,
    }];
    let mut position = 0.0;
    for w in corners.windows(2) {
        let (p, r) = (w[0].q, w[1].q);
        let len = (r[0] - p[0]).hypot(r[1] - p[1]);
        let m = (len / step).round().max(1.0) as usize;
        for s in 1..=m {
            let t = s as f64 / m as f64;
            out.push(PathPoint {
                position: position + t * len,
                q: [p[0] + t * (r[0] - p[0]), p[1] + t * (r[1] - p[1])],
            });
        }
        position += len;
    }
    out
}

/// Arc-length positions of the corners Γ, X, M, Γ along [`gamma_x_m_gamma`].
pub fn corner_positions(spacing: f64) -> [f64; 4] {
    let e = PI / spacing;
    [0.0, e, 2.0 * e, (2.0 + SQRT_2) * e]
}
