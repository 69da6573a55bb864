//! Mirror-symmetry reduction of the finite-lattice eigenproblem (the fast path).
//!
//! A uniform n x n block with any of the three boundaries is invariant under the two
//! mirrors P_x: (ix, iy) → (n−1−ix, iy), which flips u_x, and P_y: (ix, iy) → (ix,
//! n−1−iy), which flips u_y. D commutes with both, so in the basis of their common
//! eigenvectors (characters s_x, s_y = ±1) it splits into four blocks of about N/2
//! each. Diagonalizing four blocks of dimension 2N/4 costs 4 (1/4)³ = 1/16 of the full
//! problem. The basis vector of sector (s_x, s_y) built on site r and component c is
//! the normalized projection
//!
//! ```text
//! v = Σ_{g ∈ {1, P_x, P_y, P_x P_y}} χ_s(g) g e_{r,c},   g e_{r,c} = σ_g(c) e_{g(r),c}
//! ```
//!
//! (σ = −1 for the component a mirror flips). Orbits are disjoint, so these vectors are
//! orthonormal, and every degree of freedom belongs to exactly one of them per sector.

use super::dense::{stiffness_entries, symmetric_eigen};
use super::ModesError;
use crate::lattice::Lattice;
use faer::{Mat, Par};
use rayon::prelude::*;

/// The four mirror sectors (s_x, s_y).
pub const SECTORS: [(i8, i8); 4] = [(1, 1), (1, -1), (-1, 1), (-1, -1)];

/// The symmetry-adapted basis of one sector: for every degree of freedom, the basis
/// vector it belongs to and its coefficient there (None when it is in none).
#[derive(Debug, Clone)]
pub struct SectorBasis {
    /// Characters (s_x, s_y).
    pub sector: (i8, i8),
    /// Number of basis vectors (block dimension).
    pub dim: usize,
    /// Per degree of freedom p = 2 i + c: (basis index, coefficient).
    pub member: Vec<Option<(usize, f64)>>,
}

/// Build the basis of sector `(sx, sy)` for an n x n lattice.
pub fn sector_basis(n: usize, (sx, sy): (i8, i8)) -> SectorBasis {
    let mut member = vec![None; 2 * n * n];
    let mut dim = 0;
    let mirror = |i: usize| n - 1 - i;
    for ix in 0..n.div_ceil(2) {
        for iy in 0..n.div_ceil(2) {
            for c in 0..2usize {
                // σ_x(c) = −1 for u_x, σ_y(c) = −1 for u_y.
                let flip_x = f64::from(sx) * if c == 0 { -1.0 } else { 1.0 };
                let flip_y = f64::from(sy) * if c == 1 { -1.0 } else { 1.0 };
                let images = [
                    ((ix, iy), 1.0),
                    ((mirror(ix), iy), flip_x),
                    ((ix, mirror(iy)), flip_y),
                    ((mirror(ix), mirror(iy)), flip_x * flip_y),
                ];
                let mut coef: Vec<((usize, usize), f64)> = Vec::with_capacity(4);
                for (site, w) in images {
                    match coef.iter_mut().find(|(s, _)| *s == site) {
                        Some(entry) => entry.1 += w,
                        None => coef.push((site, w)),
                    }
                }
                coef.retain(|(_, w)| *w != 0.0);
                if coef.is_empty() {
                    continue;
                }
                let norm = coef.iter().map(|(_, w)| w * w).sum::<f64>().sqrt();
                for ((x, y), w) in coef {
                    member[2 * (x * n + y) + c] = Some((dim, w / norm));
                }
                dim += 1;
            }
        }
    }
    SectorBasis {
        sector: (sx, sy),
        dim,
        member,
    }
}

/// The block Vᵀ D V of one sector.
fn sector_block(basis: &SectorBasis, entries: &[super::dense::Entry], inv_m: f64) -> Mat<f64> {
    let mut b = Mat::<f64>::zeros(basis.dim, basis.dim);
    for &(p, q, w) in entries {
        if let (Some((a, ca)), Some((c, cc))) = (basis.member[p], basis.member[q]) {
            b[(a, c)] += ca * cc * w * inv_m;
        }
    }
    b
}

/// ω² (ascending) and, if asked, eigenvectors (full-space columns) of the lattice by
/// the four mirror blocks, diagonalized in parallel (one faer call per block, each
/// sequential, so the result does not depend on the thread count).
pub fn reduced_modes(
    lattice: &Lattice,
    vectors: bool,
) -> Result<(Vec<f64>, Option<Mat<f64>>), ModesError> {
    let n = lattice.size;
    let entries = stiffness_entries(lattice);
    let inv_m = 1.0 / lattice.mass;
    let solved: Vec<_> = SECTORS
        .par_iter()
        .map(|&s| {
            let basis = sector_basis(n, s);
            let block = sector_block(&basis, &entries, inv_m);
            symmetric_eigen(block.as_ref(), vectors, Par::Seq).map(|(w, u)| (basis, w, u))
        })
        .collect::<Result<_, _>>()?;
    let mut order: Vec<(f64, usize, usize)> = solved
        .iter()
        .enumerate()
        .flat_map(|(s, (_, w, _))| w.iter().enumerate().map(move |(k, &x)| (x, s, k)))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let omega_sq = order.iter().map(|o| o.0).collect();
    let full = vectors.then(|| {
        let dof = lattice.dof();
        let mut u = Mat::<f64>::zeros(dof, dof);
        for (col, &(_, s, k)) in order.iter().enumerate() {
            let (basis, _, y) = &solved[s];
            // `y` is Some because `vectors` was passed to every block solve.
            let y = y.as_ref().expect("block eigenvectors were requested");
            for (p, m) in basis.member.iter().enumerate() {
                if let Some((a, c)) = *m {
                    u[(p, col)] = c * y[(a, k)];
                }
            }
        }
        u
    });
    Ok((omega_sq, full))
}
