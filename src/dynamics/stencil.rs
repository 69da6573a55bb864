//! Spring forces of a periodic n x n lattice as a stencil over contiguous rows.
//!
//! Site (ix, iy) has index ix·n + iy, so a lattice row ix is one contiguous run of n
//! sites and every neighbour of the sites of row ix lies in rows ix − 1, ix, ix + 1 at
//! column offsets −1, 0, +1. The displacements are first split into x and y arrays
//! (structure of arrays) on a grid with a ghost ring (copies of the wrapped rows and
//! columns), so that every neighbour sits at a fixed offset; then one loop per row walks
//! its n sites with 8 shifted slices (no index tables, no gathers, no wrapping, one
//! vector lane per site).
//!
//! Per site the geometric law does exactly the arithmetic of the table gather of
//! [`ForceModel`](super::forces::ForceModel) — the same 8 directions in the same order,
//! the same operations on the same operands — so the two are equal to the last bit
//! (tested). The linear law instead sums each bond line's second difference
//! u₊ + u₋ − 2u once, with the square lattice's structure (axis bonds on one component,
//! diagonals on x ± y): a third of the gather's operations, equal to it within the
//! rounding of the two orderings (tested). Periodic lattices always take the stencil,
//! so the answer of a scene never depends on the choice.
//!
//! On x86-64 the same kernel is also compiled for AVX-512 and AVX2 and picked at run
//! time. Rust never contracts a·b + c into a fused multiply-add nor reorders sums, so
//! the wider vectors compute the same bits as the SSE2 build.

use super::forces::Direction;

/// The 8 directions as (row offset, column offset), in the order of
/// [`crate::lattice::HALF_BONDS`] followed by their reverses.
const OFFSETS: [(isize, isize); 8] = [
    (1, 0),
    (0, 1),
    (1, 1),
    (1, -1),
    (-1, 0),
    (0, -1),
    (-1, -1),
    (-1, 1),
];

/// The constants of one force law, per direction.
#[derive(Debug, Clone, Copy)]
// One per force model, passed by reference: the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Law {
    /// Linearized with the square lattice's structure: the axis bonds stiff along their
    /// axis only (k₁ on xx of (1, 0) and on yy of (0, 1)), the diagonals c = k₂/2 on
    /// every entry, with the sign of e_x e_y: [k₁, c].
    Square(f64, f64),
    /// Geometric: rest vector, rest length, k; and β/a².
    Geometric([([f64; 2], f64, f64); 8], f64),
}

impl Law {
    pub(crate) fn new(directions: &[Direction; 8], beta_a2: f64) -> Law {
        if beta_a2 == 0.0 {
            // k e eᵀ of a square lattice's bonds has this structure exactly (e along an
            // axis has a zero component; a diagonal's |e_x| = |e_y|, tested).
            let k = directions.map(|d| d.stiffness);
            debug_assert!(
                square_structure(&k).is_some(),
                "not a square lattice's bonds"
            );
            Law::Square(k[0][0], k[2][0])
        } else {
            Law::Geometric(directions.map(|d| (d.rest, d.rest_len, d.k)), beta_a2)
        }
    }
}

/// Components of the whole lattice, split (structure of arrays) onto a grid with a ghost
/// ring: (n + 2)² x values then (n + 2)² y values, padded cell (R, C) holding site
/// ((R − 1) mod n, (C − 1) mod n). Every neighbour of every site is then at a fixed
/// offset, with no wrapping in the loops.
pub(crate) fn split_padded(n: usize, u: &[[f64; 2]], pad: &mut [f64]) {
    let w = n + 2;
    let (px, py) = pad.split_at_mut(w * w);
    for r in 0..w {
        let src = &u[((r + n - 1) % n) * n..][..n];
        let (rx, ry) = (&mut px[r * w..][..w], &mut py[r * w..][..w]);
        for ((x, y), p) in rx[1..=n].iter_mut().zip(&mut ry[1..=n]).zip(src) {
            *x = p[0];
            *y = p[1];
        }
        // Ghost columns: C = 0 holds column n − 1, C = n + 1 holds column 0.
        (rx[0], ry[0]) = (src[n - 1][0], src[n - 1][1]);
        (rx[n + 1], ry[n + 1]) = (src[0][0], src[0][1]);
    }
}

/// (k₁, c) when the 8 directions' k e eᵀ, as [xx, xy, yy], are those of a square
/// lattice: each direction's equal to its reverse's, [k₁, 0, 0] and [0, 0, k₁] on the
/// axes, [c, c, c] and [c, −c, c] on the diagonals.
fn square_structure(k: &[[f64; 3]; 8]) -> Option<(f64, f64)> {
    let (k1, c) = (k[0][0], k[2][0]);
    let ok = (0..4).all(|d| k[d] == k[d + 4])
        && k[0] == [k1, 0.0, 0.0]
        && k[1] == [0.0, 0.0, k1]
        && k[2] == [c, c, c]
        && k[3] == [c, -c, c];
    ok.then_some((k1, c))
}

/// Forces on the rows `row0..row0 + out.len()/n` of the periodic n x n lattice whose
/// padded split displacements are `pad` (from [`split_padded`]): per row one loop over
/// its n sites, the 8 directions in order per site (the gather's arithmetic).
#[inline(always)]
fn rows_generic(law: &Law, n: usize, pad: &[f64], scale: f64, row0: usize, out: &mut [[f64; 2]]) {
    let w = n + 2;
    let (px, py) = pad.split_at(w * w);
    let offsets = OFFSETS.map(|(dr, dc)| dr * w as isize + dc);
    for (local, o) in out.chunks_exact_mut(n).enumerate() {
        let base = (row0 + local + 1) * w + 1;
        let (cx, cy) = (&px[base..][..n], &py[base..][..n]);
        let nx = offsets.map(|off| &px[(base as isize + off) as usize..][..n]);
        let ny = offsets.map(|off| &py[(base as isize + off) as usize..][..n]);
        match law {
            Law::Square(k1, c) => {
                // Second differences along the 4 bond lines (offsets d and d + 4): the
                // axis ones enter one component, the diagonals both, as x ± y.
                let second = |p: &[&[f64]; 8], centre: &[f64], d: usize, i: usize| {
                    (p[d][i] + p[d + 4][i]) - (centre[i] + centre[i])
                };
                for (i, oi) in o.iter_mut().enumerate() {
                    let (sxx, syy) = (second(&nx, cx, 0, i), second(&ny, cy, 1, i));
                    let t = second(&nx, cx, 2, i) + second(&ny, cy, 2, i);
                    let t_ = second(&nx, cx, 3, i) - second(&ny, cy, 3, i);
                    let fx = k1 * sxx + c * (t + t_);
                    let fy = k1 * syy + c * (t - t_);
                    *oi = [scale * fx, scale * fy];
                }
            }
            Law::Geometric(dirs, beta_a2) => {
                for c in 0..n {
                    let (ux, uy) = (cx[c], cy[c]);
                    let (mut fx, mut fy) = (0.0, 0.0);
                    for d in 0..8 {
                        let (rest, rest_len, k) = dirs[d];
                        let (dx, dy) = (rest[0] + nx[d][c] - ux, rest[1] + ny[d][c] - uy);
                        let len = (dx * dx + dy * dy).sqrt();
                        let stretch = len - rest_len;
                        let g = k * stretch * (1.0 + beta_a2 * stretch * stretch) / len;
                        fx += g * dx;
                        fy += g * dy;
                    }
                    o[c] = [scale * fx, scale * fy];
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn rows_avx512(law: &Law, n: usize, pad: &[f64], scale: f64, row0: usize, out: &mut [[f64; 2]]) {
    rows_generic(law, n, pad, scale, row0, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rows_avx2(law: &Law, n: usize, pad: &[f64], scale: f64, row0: usize, out: &mut [[f64; 2]]) {
    rows_generic(law, n, pad, scale, row0, out)
}

/// Vector width the kernel runs at on this machine (for reports).
pub fn instruction_set() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return "avx512f";
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return "avx2";
        }
    }
    "baseline"
}

/// Forces `out` (sites of rows `row0..`) of the periodic n x n lattice with padded
/// split displacements `pad`, on the widest vector unit the CPU has; `force_baseline`
/// selects the portable build (for tests).
pub(crate) fn rows(
    law: &Law,
    n: usize,
    pad: &[f64],
    scale: f64,
    row0: usize,
    out: &mut [[f64; 2]],
    force_baseline: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if !force_baseline {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (checked just above).
            return unsafe { rows_avx512(law, n, pad, scale, row0, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { rows_avx2(law, n, pad, scale, row0, out) };
        }
    }
    let _ = force_baseline;
    rows_generic(law, n, pad, scale, row0, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{Lattice, Springs};

    /// A square lattice's bonds have the structure the linear kernel assumes (the one
    /// the benches and every harmonic periodic run use), whatever its spacing and springs.
    #[test]
    fn a_square_lattice_takes_the_structured_linear_kernel() {
        for (a, k1, k2) in [(1.0, 39.48, 14.6), (1.3, 7.1, 0.0), (0.2, 1e3, 2e3)] {
            let l = Lattice {
                size: 5,
                spacing: a,
                mass: 1.0,
                boundary: crate::scene::Boundary::Periodic,
                springs: Springs {
                    k1,
                    k2,
                    quartic: 0.0,
                },
            };
            let f = super::super::forces::ForceModel::new(&l);
            assert!(square_structure(&f.directions.map(|d| d.stiffness)).is_some());
        }
    }
}
