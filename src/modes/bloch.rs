//! Analytic Bloch solution of the periodic lattice: a 2 x 2 problem per wavevector.
//!
//! For Bloch wavevector q the dynamical matrix is
//!
//! ```text
//! D(q) = (2/m) Σ_{half bonds b} k_b (1 - cos q·R_b) e_b e_bᵀ
//!      = (4/m) Σ_{half bonds b} k_b sin²(q·R_b / 2) e_b e_bᵀ
//! ```
//!
//! (the sin² form avoids cancellation as q → 0), summed over R_b = (a,0), (0,a) with k1
//! and (a,a), (a,-a) with k2. Its eigenvalues are ω²(q) of the two branches, found in
//! closed form; no eigensolver is involved. Closed forms this reproduces exactly:
//! - (1,1)_T, q = κ(1,1)/√2: ω² = (4 k1/m) sin²(κa/(2√2)) — k2 drops out;
//! - (1,0)_T, q = (q,0): ω² = (2 k2/m)(1 - cos qa) = (4 k2/m) sin²(qa/2);
//! - X = (π/a, 0): ω² = 4(k1+k2)/m and 4 k2/m; M = (π/a, π/a): ω² = 4 k1/m twice.

use crate::lattice::{Lattice, HALF_BONDS};
use std::f64::consts::PI;

/// The two Bloch branches at one wavevector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlochModes {
    /// ω² of the lower and upper branch, in s⁻² (lower ≤ upper).
    pub omega_sq: [f64; 2],
    /// Unit polarization of the lower and upper branch.
    pub polarization: [[f64; 2]; 2],
}

impl BlochModes {
    /// Frequencies f = ω/(2π) in Hz of the lower and upper branch (negative rounding
    /// noise in ω² is clamped to 0).
    pub fn frequencies_hz(&self) -> [f64; 2] {
        self.omega_sq.map(omega_sq_to_hz)
    }

    /// Index (0 lower, 1 upper) of the more longitudinal branch: the one whose
    /// polarization is more nearly parallel to q. At q = 0 this is branch 1.
    pub fn longitudinal(&self, q: [f64; 2]) -> usize {
        let along = |p: [f64; 2]| (p[0] * q[0] + p[1] * q[1]).abs();
        usize::from(along(self.polarization[1]) >= along(self.polarization[0]))
    }
}

/// f = √max(ω², 0)/(2π).
pub fn omega_sq_to_hz(omega_sq: f64) -> f64 {
    omega_sq.max(0.0).sqrt() / (2.0 * PI)
}

/// The 2 x 2 dynamical matrix D(q) as [dxx, dxy, dyy], in s⁻².
pub fn dynamical_matrix(lattice: &Lattice, q: [f64; 2]) -> [f64; 3] {
    let a = lattice.spacing;
    let mut d = [0.0; 3];
    for (r, kind) in HALF_BONDS {
        let k = lattice.springs.of(kind);
        let r = [r[0] as f64 * a, r[1] as f64 * a];
        let len2 = r[0] * r[0] + r[1] * r[1];
        let s = (0.5 * (q[0] * r[0] + q[1] * r[1])).sin();
        let w = 4.0 * k * s * s / (lattice.mass * len2);
        d[0] += w * r[0] * r[0];
        d[1] += w * r[0] * r[1];
        d[2] += w * r[1] * r[1];
    }
    d
}

/// Both branches at wavevector q (inverse length units).
pub fn modes_at(lattice: &Lattice, q: [f64; 2]) -> BlochModes {
    let [dxx, dxy, dyy] = dynamical_matrix(lattice, q);
    let omega_sq = eigenvalues([dxx, dxy, dyy]);
    // Eigenvector of the upper branch: angle θ with tan 2θ = 2 dxy / (dxx - dyy).
    let theta = 0.5 * (2.0 * dxy).atan2(dxx - dyy);
    let upper = [theta.cos(), theta.sin()];
    let lower = [-upper[1], upper[0]];
    BlochModes {
        omega_sq,
        polarization: [lower, upper],
    }
}

/// The two eigenvalues (ascending) of the symmetric 2 x 2 matrix [dxx, dxy, dyy]:
/// (dxx + dyy)/2 ∓ √(((dxx − dyy)/2)² + dxy²).
pub fn eigenvalues([dxx, dxy, dyy]: [f64; 3]) -> [f64; 2] {
    let mean = 0.5 * (dxx + dyy);
    let half_gap = (0.5 * (dxx - dyy)).hypot(dxy);
    [mean - half_gap, mean + half_gap]
}

/// All 2 n² normal-mode frequencies (Hz, ascending) of the periodic n x n lattice:
/// both branches at every allowed q = 2π (jx, jy)/(n a), jx, jy = 0..n-1.
pub fn periodic_frequencies_hz(lattice: &Lattice) -> Vec<f64> {
    let mut f = periodic_omega_sq(lattice)
        .into_iter()
        .map(omega_sq_to_hz)
        .collect::<Vec<_>>();
    f.sort_by(f64::total_cmp);
    f
}

/// The wavevectors a periodic n x n lattice allows, q = 2π (jx, jy)/(n a), with their
/// indices, in (jx, jy) order (jx outer) — the order of every per-q table: site index
/// `jx n + jy` of a 2D FFT over the sites.
pub fn allowed_wavevectors(lattice: &Lattice) -> impl Iterator<Item = ([usize; 2], [f64; 2])> {
    let n = lattice.size;
    let dq = 2.0 * PI / (n as f64 * lattice.spacing);
    (0..n).flat_map(move |jx| (0..n).map(move |jy| ([jx, jy], [jx as f64 * dq, jy as f64 * dq])))
}

/// ω² of every normal mode of the periodic lattice, in (jx, jy, branch) order.
pub fn periodic_omega_sq(lattice: &Lattice) -> Vec<f64> {
    allowed_wavevectors(lattice)
        .flat_map(|(_, q)| modes_at(lattice, q).omega_sq)
        .collect()
}

/// The (1,1)_T frequency at wavenumber k along (1,1): the lower-polarized branch with
/// p = (1,-1)/√2, ω² = pᵀ D(q) p evaluated directly (q = k (1,1)/√2).
pub fn branch_11t_hz(lattice: &Lattice, k: f64) -> f64 {
    let q = k / std::f64::consts::SQRT_2;
    let [dxx, dxy, dyy] = dynamical_matrix(lattice, [q, q]);
    omega_sq_to_hz(0.5 * (dxx + dyy) - dxy)
}
