//! Spring forces of a periodic n x n lattice as a stencil over contiguous rows.
//!
//! Site (ix, iy) has index ix·n + iy, so a lattice row ix is one contiguous run of n
//! sites and every neighbour of the sites of row ix lies in rows ix − 1, ix, ix + 1 at
//! column offsets −1, 0, +1. The displacements are first copied onto a grid with a
//! ghost ring (copies of the wrapped rows and columns), so that every neighbour sits at
//! a fixed offset; then one loop per row walks its n sites with 8 shifted slices (no
//! index tables, no gathers, no wrapping). The geometric law reads the grid split into
//! x and y arrays (one vector lane per site); the linear law reads it interleaved, as
//! the state is stored (a lane per component, the partner component one lane over).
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
//! On x86-64 the geometric kernel is also compiled for AVX-512 and AVX2, and the linear
//! one written in AVX registers, picked at run time. Rust never contracts a·b + c into a
//! fused multiply-add nor reorders sums (and the AVX kernel uses none), so the wider
//! vectors compute the same bits as the SSE2 build (tested).

/// One of the 8 bond directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Direction {
    /// Rest vector R_j − R_i (length units).
    pub rest: [f64; 2],
    /// Rest length L₀.
    pub rest_len: f64,
    /// Spring constant k.
    pub k: f64,
    /// k e eᵀ as [xx, xy, yy].
    pub stiffness: [f64; 3],
    /// Whether this is one of the 4 half-bond directions (each bond between two block
    /// sites is counted once, from its half-bond end).
    pub half: bool,
}

/// What multiplies the spring forces F(u) of a kernel: `out = factor · F(u) + diag · u`
/// (the diagonal term only when diag ≠ 0, so that without it the bits are those of
/// factor · F alone).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scale {
    /// The factor of the forces (φ(t)/m for accelerations).
    pub factor: f64,
    /// The coefficient of u.
    pub diag: f64,
}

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

/// Components of the whole lattice on a grid with a ghost ring, as the kernel of `law`
/// reads them: interleaved (x, y) per cell for the linear law ([`pad_interleaved`]),
/// split x and y arrays for the geometric one ([`split_padded`]). Either holds
/// 2 (n + 2)² values.
pub(crate) fn pad(law: &Law, n: usize, u: &[[f64; 2]], pad: &mut [f64]) {
    match law {
        Law::Square(..) => pad_interleaved(n, u, pad),
        Law::Geometric(..) => split_padded(n, u, pad),
    }
}

/// The displacements on a grid with a ghost ring, interleaved: padded cell (R, C) holds
/// site ((R − 1) mod n, (C − 1) mod n)'s (x, y) at 2 ((n + 2) R + C). A row's interior
/// is one copy of the site row.
pub(crate) fn pad_interleaved(n: usize, u: &[[f64; 2]], pad: &mut [f64]) {
    let w = n + 2;
    for (r, row) in pad.chunks_exact_mut(2 * w).take(w).enumerate() {
        let src = &u[((r + n - 1) % n) * n..][..n];
        row[2..2 * n + 2].copy_from_slice(src.as_flattened());
        row[..2].copy_from_slice(&src[n - 1]);
        row[2 * n + 2..].copy_from_slice(&src[0]);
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
/// padded displacements are `pad` (from [`pad`]): the linear law by [`rows_square`], the
/// geometric one per row in one loop over its n sites, the 8 directions in order per
/// site (the gather's arithmetic).
#[inline(always)]
fn rows_generic(law: &Law, n: usize, pad: &[f64], scale: Scale, row0: usize, out: &mut [[f64; 2]]) {
    if let Law::Square(k1, c) = *law {
        let kcs = [k1, c, scale.factor, scale.diag];
        return match scale.diag != 0.0 {
            true => rows_square::<true>(n, pad, kcs, row0, out),
            false => rows_square::<false>(n, pad, kcs, row0, out),
        };
    }
    let Scale {
        factor: scale,
        diag,
    } = scale;
    let w = n + 2;
    let (px, py) = pad.split_at(w * w);
    let offsets = OFFSETS.map(|(dr, dc)| dr * w as isize + dc);
    for (local, o) in out.chunks_exact_mut(n).enumerate() {
        let base = (row0 + local + 1) * w + 1;
        let (cx, cy) = (&px[base..][..n], &py[base..][..n]);
        let nx = offsets.map(|off| &px[(base as isize + off) as usize..][..n]);
        let ny = offsets.map(|off| &py[(base as isize + off) as usize..][..n]);
        match law {
            Law::Square(..) => unreachable!("the linear law has its own kernel"),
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
                // The restoring term in a pass of its own (a branch in the loop above
                // would keep it from vectorizing).
                if diag != 0.0 {
                    for (c, oc) in o.iter_mut().enumerate() {
                        *oc = [oc[0] + diag * cx[c], oc[1] + diag * cy[c]];
                    }
                }
            }
        }
    }
}

/// The linear law's forces on rows `row0..` from the interleaved padded displacements
/// of [`pad_interleaved`], `kcs` = [k₁, c, scale, diag] (diag · u added when `A`): per
/// site the second differences u₊ + u₋ − 2u of both components along the 4 bond lines,
/// then the axis bonds' k₁ on their own component and the diagonals' c on x ± y,
///
/// ```text
/// f_x = k₁ Δ₁₀x + c ((Δ₁₁x + Δ₁₁y) + (Δ₁₋₁x − Δ₁₋₁y)),
/// f_y = k₁ Δ₀₁y + c ((Δ₁₁x + Δ₁₁y) − (Δ₁₋₁x − Δ₁₋₁y)),
/// ```
///
/// in lanes of 4 values (2 sites): x and y lanes side by side, the partner component
/// one lane over (so no shuffles between the x and y arrays), which gives both f_y
/// terms exactly (a + b = b + a, a + (−b) = a − b).
#[inline(always)]
fn rows_square<const A: bool>(
    n: usize,
    pad: &[f64],
    kcs: [f64; 4],
    row0: usize,
    out: &mut [[f64; 2]],
) {
    let offsets = interleaved_offsets(n);
    for (local, o) in out.chunks_exact_mut(n).enumerate() {
        let (centre, nb) = interleaved_row(n, pad, &offsets, row0 + local);
        let o = o.as_flattened_mut();
        let full = 2 * n / 4 * 4;
        for i in (0..full).step_by(4) {
            square_lanes::<4, A>(&nb, centre, kcs, i, &mut o[i..i + 4]);
        }
        if full < 2 * n {
            square_lanes::<2, A>(&nb, centre, kcs, full, &mut o[full..]);
        }
    }
}

/// The 8 directions' offsets in the interleaved padded grid (2 values per cell).
#[inline(always)]
fn interleaved_offsets(n: usize) -> [isize; 8] {
    let w = 2 * (n + 2);
    OFFSETS.map(|(dr, dc)| dr * w as isize + 2 * dc)
}

/// Lattice row `row`'s 2n values in the interleaved padded grid and those of its
/// neighbours in the 8 directions (`offsets` from [`interleaved_offsets`]).
#[inline(always)]
fn interleaved_row<'a>(
    n: usize,
    pad: &'a [f64],
    offsets: &[isize; 8],
    row: usize,
) -> (&'a [f64], [&'a [f64]; 8]) {
    let base = (row + 1) * 2 * (n + 2) + 2;
    let nb = offsets.map(|off| &pad[(base as isize + off) as usize..][..2 * n]);
    (&pad[base..][..2 * n], nb)
}

/// [`rows_square`] on the L values (L/2 sites) from `i`.
#[inline(always)]
fn square_lanes<const L: usize, const A: bool>(
    nb: &[&[f64]; 8],
    centre: &[f64],
    kcs: [f64; 4],
    i: usize,
    o: &mut [f64],
) {
    let [k1, c, scale, diag] = kcs;
    let lanes = |x: &[f64]| -> [f64; L] { std::array::from_fn(|l| x[l]) };
    let u = lanes(&centre[i..i + L]);
    let mut second = [[0.0; L]; 4];
    for (d, sd) in second.iter_mut().enumerate() {
        let (a, b) = (lanes(&nb[d][i..i + L]), lanes(&nb[d + 4][i..i + L]));
        for l in 0..L {
            sd[l] = (a[l] + b[l]) - (u[l] + u[l]);
        }
    }
    // The partner lane of each (x ↔ y of the same site), and the axis bonds' term.
    let swap = |a: &[f64; L]| -> [f64; L] { std::array::from_fn(|l| a[l ^ 1]) };
    let axis: [f64; L] = std::array::from_fn(|l| second[l % 2][l]);
    let (s2, s3) = (swap(&second[2]), swap(&second[3]));
    let mut f = [0.0; L];
    for l in 0..L {
        let t = second[2][l] + s2[l];
        let t_ = second[3][l] - s3[l];
        f[l] = scale * (k1 * axis[l] + c * (t + t_));
        if A {
            f[l] += diag * u[l];
        }
    }
    o[..L].copy_from_slice(&f);
}

/// [`rows_square`] in AVX registers of 4 values (2 sites): the same operations in the
/// same order per value (IEEE additions, subtractions and products, no fused
/// multiply-add), so the same bits as the portable kernel; the x ↔ y partner by an
/// in-lane permute, the axis term by a blend.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn rows_square_avx<const A: bool>(
    n: usize,
    pad: &[f64],
    kcs: [f64; 4],
    row0: usize,
    out: &mut [[f64; 2]],
) {
    use std::arch::x86_64::*;
    let offsets = interleaved_offsets(n);
    let [k1, c, scale, diag] = kcs.map(|v| _mm256_set1_pd(v));
    for (local, o) in out.chunks_exact_mut(n).enumerate() {
        let (centre, nb) = interleaved_row(n, pad, &offsets, row0 + local);
        let o = o.as_flattened_mut();
        let full = 2 * n / 4 * 4;
        for i in (0..full).step_by(4) {
            // SAFETY: i + 4 <= 2n, the length of `centre`, of every `nb` slice and of `o`.
            unsafe {
                let load = |x: &[f64]| _mm256_loadu_pd(x.as_ptr().add(i));
                let u = load(centre);
                let uu = _mm256_add_pd(u, u);
                let second =
                    |d: usize| _mm256_sub_pd(_mm256_add_pd(load(nb[d]), load(nb[d + 4])), uu);
                let (s0, s1, s2, s3) = (second(0), second(1), second(2), second(3));
                let axis = _mm256_blend_pd::<0b1010>(s0, s1);
                let t = _mm256_add_pd(s2, _mm256_permute_pd::<0b0101>(s2));
                let t_ = _mm256_sub_pd(s3, _mm256_permute_pd::<0b0101>(s3));
                let f = _mm256_add_pd(
                    _mm256_mul_pd(k1, axis),
                    _mm256_mul_pd(c, _mm256_add_pd(t, t_)),
                );
                let mut f = _mm256_mul_pd(scale, f);
                if A {
                    f = _mm256_add_pd(f, _mm256_mul_pd(diag, u));
                }
                _mm256_storeu_pd(o.as_mut_ptr().add(i), f);
            }
        }
        if full < 2 * n {
            square_lanes::<2, A>(&nb, centre, kcs, full, &mut o[full..]);
        }
    }
}

crate::simd::kernel! {
    /// [`rows_generic`] on the widest vector unit up to `level` (the same bits).
    fn rows_in[](
        level,
        law: &Law,
        n: usize,
        pad: &[f64],
        scale: Scale,
        row0: usize,
        out: &mut [[f64; 2]],
    ) = rows_generic[] on ["avx512f", "avx2"]
}

/// Potential energy V(u) of the periodic n x n lattice whose displacements, split onto
/// the ghost-ring grid, are `pad` ([`split_padded`]), in m a² s⁻²: every bond once,
/// from its half-bond end (the first 4 directions), k s² (½ + ¼ β/a² s²) with s the
/// stretch — e·Δu for the linear law (`beta_a2` = 0), |R + Δu| − L₀ otherwise. The
/// gather's terms in another order — a row's sites in 4 lanes, each lane's terms in row
/// order, the lanes added at the end — so equal to it within rounding (tested); on the
/// widest vector unit the CPU has, the same bits as the portable build
/// (`force_baseline`, for tests).
pub(crate) fn energy(
    dirs: &[Direction; 8],
    beta_a2: f64,
    n: usize,
    pad: &[f64],
    force_baseline: bool,
) -> f64 {
    match force_baseline {
        true => energy_generic(dirs, beta_a2, n, pad),
        false => energy_in(crate::simd::level(), dirs, beta_a2, n, pad),
    }
}

crate::simd::kernel! {
    /// [`energy_generic`] on the widest vector unit up to `level` (the same bits).
    fn energy_in[](level, dirs: &[Direction; 8], beta_a2: f64, n: usize, pad: &[f64]) -> f64
        = energy_generic[] on ["avx2"]
}

#[inline(always)]
fn energy_generic(dirs: &[Direction; 8], beta_a2: f64, n: usize, pad: &[f64]) -> f64 {
    if beta_a2 == 0.0 {
        energy_law::<true>(dirs, 0.0, n, pad)
    } else {
        energy_law::<false>(dirs, beta_a2, n, pad)
    }
}

/// The bond energy k s² (½ + ¼ β/a² s²) of direction `d` stretched by Δu (s = e·Δu when
/// `LINEAR`, |R + Δu| − L₀ otherwise): the stencil's and the gather's.
#[inline(always)]
pub(crate) fn bond_energy<const LINEAR: bool>(
    d: &Direction,
    beta_a2: f64,
    dux: f64,
    duy: f64,
) -> f64 {
    let s = if LINEAR {
        (d.rest[0] * dux + d.rest[1] * duy) / d.rest_len
    } else {
        ((d.rest[0] + dux).powi(2) + (d.rest[1] + duy).powi(2)).sqrt() - d.rest_len
    };
    d.k * s * s * (0.5 + 0.25 * beta_a2 * s * s)
}

// No closures below: a closure is not compiled with its caller's target features, so it
// would stay a call per bond in the wide build.
#[inline(always)]
fn energy_law<const LINEAR: bool>(
    dirs: &[Direction; 8],
    beta_a2: f64,
    n: usize,
    pad: &[f64],
) -> f64 {
    let w = n + 2;
    let (px, py) = pad.split_at(w * w);
    let mut lanes = [0.0; 4];
    let mut terms = vec![0.0; n];
    for row in 0..n {
        let base = (row + 1) * w + 1;
        let (cx, cy) = (&px[base..][..n], &py[base..][..n]);
        let mut nx: [&[f64]; 4] = [&[]; 4];
        let mut ny: [&[f64]; 4] = [&[]; 4];
        for d in 0..4 {
            let at = (base as isize + OFFSETS[d].0 * w as isize + OFFSETS[d].1) as usize;
            nx[d] = &px[at..][..n];
            ny[d] = &py[at..][..n];
        }
        // The row's site energies in one elementwise pass (vectorized), then into the
        // lanes: sites c and c + 4 share a lane; the last n mod 4 take the first lanes.
        for (c, t) in terms.iter_mut().enumerate() {
            let mut v = 0.0;
            for d in 0..4 {
                v += bond_energy::<LINEAR>(&dirs[d], beta_a2, nx[d][c] - cx[c], ny[d][c] - cy[c]);
            }
            *t = v;
        }
        let (quads, rest) = terms.as_chunks::<4>();
        for q in quads {
            for l in 0..4 {
                lanes[l] += q[l];
            }
        }
        for (lane, t) in lanes.iter_mut().zip(rest) {
            *lane += t;
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}

/// Vector level the kernels run at in this process (for reports).
pub fn instruction_set() -> &'static str {
    crate::simd::level().name()
}

/// Forces `out` (sites of rows `row0..`) of the periodic n x n lattice with the padded
/// displacements `pad` of [`pad`], on the widest vector unit the CPU has;
/// `force_baseline` selects the portable build (for tests).
pub(crate) fn rows(
    law: &Law,
    n: usize,
    pad: &[f64],
    scale: Scale,
    row0: usize,
    out: &mut [[f64; 2]],
    force_baseline: bool,
) {
    if force_baseline {
        return rows_generic(law, n, pad, scale, row0, out);
    }
    rows_at(crate::simd::level(), law, n, pad, scale, row0, out)
}

/// [`rows`] at `level`: the square law in hand-written AVX from [`Level::Avx`] up, any
/// other law compiled for the widest unit up to `level` (where the CPU has them).
///
/// [`Level::Avx`]: crate::simd::Level::Avx
fn rows_at(
    level: crate::simd::Level,
    law: &Law,
    n: usize,
    pad: &[f64],
    scale: Scale,
    row0: usize,
    out: &mut [[f64; 2]],
) {
    #[cfg(target_arch = "x86_64")]
    if let (Law::Square(k1, c), true) = (*law, level.supported() >= crate::simd::Level::Avx) {
        let kcs = [k1, c, scale.factor, scale.diag];
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe {
            match scale.diag != 0.0 {
                true => rows_square_avx::<true>(n, pad, kcs, row0, out),
                false => rows_square_avx::<false>(n, pad, kcs, row0, out),
            }
        };
    }
    rows_in(level, law, n, pad, scale, row0, out)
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
                boundary: crate::lattice::Boundary::Periodic,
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

    /// Every build of the row forces and the energy this CPU has (the hand-written AVX
    /// square law, the compiled-for geometric law) gives the portable bits: linear and
    /// quartic springs, with and without the diagonal term, several sides.
    #[test]
    fn every_build_of_the_stencil_has_the_portable_bits() {
        for (n, quartic) in [(5, 0.0), (8, 0.0), (7, 0.4), (12, 1.3)] {
            let l = Lattice {
                size: n,
                spacing: 1.1,
                mass: 1.0,
                boundary: crate::lattice::Boundary::Periodic,
                springs: Springs {
                    k1: 39.48,
                    k2: 14.6,
                    quartic,
                },
            };
            let dirs = super::super::forces::ForceModel::new(&l).directions;
            let beta_a2 = quartic / (1.1 * 1.1);
            let law = Law::new(&dirs, beta_a2);
            let u: Vec<[f64; 2]> = (0..n * n)
                .map(|i| [0.1 * (i as f64 * 0.7).sin(), 0.13 * (i as f64 * 1.9).cos()])
                .collect();
            let (mut pad_law, mut pad_split) = (
                vec![0.0; 2 * (n + 2) * (n + 2)],
                vec![0.0; 2 * (n + 2) * (n + 2)],
            );
            pad(&law, n, &u, &mut pad_law);
            split_padded(n, &u, &mut pad_split);
            let bits = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            for diag in [0.0, -2.5] {
                let scale = Scale { factor: 0.9, diag };
                let mut portable = vec![[0.0; 2]; n * n];
                rows_generic(&law, n, &pad_law, scale, 0, &mut portable);
                for level in crate::simd::testable() {
                    let mut wide = vec![[f64::NAN; 2]; n * n];
                    rows_at(level, &law, n, &pad_law, scale, 0, &mut wide);
                    assert_eq!(bits(&wide), bits(&portable), "n {n}, {}", level.name());
                }
            }
            let portable = energy_generic(&dirs, beta_a2, n, &pad_split);
            for level in crate::simd::testable() {
                let wide = energy_in(level, &dirs, beta_a2, n, &pad_split);
                assert_eq!(
                    wide.to_bits(),
                    portable.to_bits(),
                    "n {n}, {}",
                    level.name()
                );
            }
        }
    }
}
