//! Spring forces of a periodic n x n lattice as a stencil over contiguous rows.
//!
//! Site (ix, iy) has index ix·n + iy, so a lattice row ix is one contiguous run of n
//! sites and every neighbour of the sites of row ix lies in rows ix − 1, ix, ix + 1 at
//! column offsets −1, 0, +1. The displacements are first split into x and y arrays
//! (structure of arrays); then, for each row, one pass per bond direction walks the
//! n − 2 interior columns with two shifted slices (no index tables, no gathers, one
//! lane per site: loops the compiler vectorizes), and the two wrapped columns are done
//! apart.
//!
//! Per site it does exactly the arithmetic of the table gather of
//! [`ForceModel`](super::forces::ForceModel) — the same 8 directions in the same order,
//! the same operations on the same operands — so the two are equal to the last bit
//! (tested), and the choice between them never changes an answer.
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
pub(crate) enum Law {
    /// Linearized: k e eᵀ as [xx, xy, yy].
    Linear([[f64; 3]; 8]),
    /// Geometric: rest vector, rest length, k; and β/a².
    Geometric([([f64; 2], f64, f64); 8], f64),
}

impl Law {
    pub(crate) fn new(directions: &[Direction; 8], beta_a2: f64) -> Law {
        if beta_a2 == 0.0 {
            Law::Linear(directions.map(|d| d.stiffness))
        } else {
            Law::Geometric(directions.map(|d| (d.rest, d.rest_len, d.k)), beta_a2)
        }
    }
}

/// The 8 neighbours' displacements of one site, in direction order.
type Neighbours = [[f64; 2]; 8];

#[inline(always)]
fn linear_site(k: &[[f64; 3]; 8], ui: [f64; 2], nb: &Neighbours, scale: f64) -> [f64; 2] {
    let (mut fx, mut fy) = (0.0, 0.0);
    for (c, uj) in k.iter().zip(nb) {
        let (dux, duy) = (uj[0] - ui[0], uj[1] - ui[1]);
        fx += c[0] * dux + c[1] * duy;
        fy += c[1] * dux + c[2] * duy;
    }
    [scale * fx, scale * fy]
}

#[inline(always)]
fn geometric_site(
    dirs: &[([f64; 2], f64, f64); 8],
    beta_a2: f64,
    ui: [f64; 2],
    nb: &Neighbours,
    scale: f64,
) -> [f64; 2] {
    let (mut fx, mut fy) = (0.0, 0.0);
    for ((rest, rest_len, k), v) in dirs.iter().zip(nb) {
        let (dx, dy) = (rest[0] + v[0] - ui[0], rest[1] + v[1] - ui[1]);
        let len = (dx * dx + dy * dy).sqrt();
        let stretch = len - rest_len;
        let g = k * stretch * (1.0 + beta_a2 * stretch * stretch) / len;
        fx += g * dx;
        fy += g * dy;
    }
    [scale * fx, scale * fy]
}

#[inline(always)]
fn site(law: &Law, ui: [f64; 2], nb: &Neighbours, scale: f64) -> [f64; 2] {
    match law {
        Law::Linear(k) => linear_site(k, ui, nb, scale),
        Law::Geometric(d, b) => geometric_site(d, *b, ui, nb, scale),
    }
}

/// Components of the whole lattice, split (structure of arrays): x of every site, then
/// y of every site.
pub(crate) fn split(u: &[[f64; 2]], soa: &mut [f64]) {
    let (x, y) = soa.split_at_mut(u.len());
    for ((p, xi), yi) in u.iter().zip(x).zip(y) {
        *xi = p[0];
        *yi = p[1];
    }
}

/// Forces on the rows `row0..row0 + out.len()/n` of the periodic n x n lattice whose
/// displacements are `soa` (from [`split`]). `row` is scratch of 2n.
#[inline(always)]
fn rows_generic(
    law: &Law,
    n: usize,
    soa: &[f64],
    scale: f64,
    row0: usize,
    out: &mut [[f64; 2]],
    row: &mut [f64],
) {
    let (ux, uy) = soa.split_at(n * n);
    fn line(c: &[f64], n: usize, r: usize) -> &[f64] {
        &c[r * n..(r + 1) * n]
    }
    let (fx, fy) = row.split_at_mut(n);
    for (local, o) in out.chunks_exact_mut(n).enumerate() {
        let r = row0 + local;
        let pick = |dr: isize| match dr {
            1 => (r + 1) % n,
            0 => r,
            _ => (r + n - 1) % n,
        };
        let rx = OFFSETS.map(|(dr, _)| line(ux, n, pick(dr)));
        let ry = OFFSETS.map(|(dr, _)| line(uy, n, pick(dr)));
        let (mx, my) = (line(ux, n, r), line(uy, n, r));
        // One site by modular indexing (the wrapped columns, and every one when n < 3).
        let wrapped = |c: usize| -> [f64; 2] {
            let nb: Neighbours = std::array::from_fn(|d| {
                let cc = (c as isize + OFFSETS[d].1).rem_euclid(n as isize) as usize;
                [rx[d][cc], ry[d][cc]]
            });
            site(law, [mx[c], my[c]], &nb, scale)
        };
        if n < 3 {
            for (c, oc) in o.iter_mut().enumerate() {
                *oc = wrapped(c);
            }
            continue;
        }
        // Interior columns 1..n−1, one pass per direction (each a plain vector loop),
        // accumulating per site in direction order as `site` does.
        let m = n - 2;
        let (cx, cy) = (&mx[1..][..m], &my[1..][..m]);
        let (ax, ay) = (&mut fx[..m], &mut fy[..m]);
        ax.fill(0.0);
        ay.fill(0.0);
        for d in 0..8 {
            let off = (1 + OFFSETS[d].1) as usize;
            let (vx, vy) = (&rx[d][off..][..m], &ry[d][off..][..m]);
            match law {
                Law::Linear(k) => {
                    let c = k[d];
                    for i in 0..m {
                        let (dux, duy) = (vx[i] - cx[i], vy[i] - cy[i]);
                        ax[i] += c[0] * dux + c[1] * duy;
                        ay[i] += c[1] * dux + c[2] * duy;
                    }
                }
                Law::Geometric(dirs, beta_a2) => {
                    let (rest, rest_len, k) = dirs[d];
                    for i in 0..m {
                        let (dx, dy) = (rest[0] + vx[i] - cx[i], rest[1] + vy[i] - cy[i]);
                        let len = (dx * dx + dy * dy).sqrt();
                        let stretch = len - rest_len;
                        let g = k * stretch * (1.0 + beta_a2 * stretch * stretch) / len;
                        ax[i] += g * dx;
                        ay[i] += g * dy;
                    }
                }
            }
        }
        o[0] = wrapped(0);
        o[n - 1] = wrapped(n - 1);
        for ((oc, a), b) in o[1..][..m].iter_mut().zip(ax.iter()).zip(ay.iter()) {
            *oc = [scale * a, scale * b];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn rows_avx512(law: &Law, n: usize, soa: &[f64], scale: f64, row0: usize, out: &mut [[f64; 2]], row: &mut [f64]) {
    rows_generic(law, n, soa, scale, row0, out, row)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rows_avx2(law: &Law, n: usize, soa: &[f64], scale: f64, row0: usize, out: &mut [[f64; 2]], row: &mut [f64]) {
    rows_generic(law, n, soa, scale, row0, out, row)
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

/// Forces `out` (sites of rows `row0..`) of the periodic n x n lattice with split
/// displacements `soa`, on the widest vector unit the CPU has; `force_baseline` selects
/// the portable build (for tests).
#[allow(clippy::too_many_arguments)]
pub(crate) fn rows(
    law: &Law,
    n: usize,
    soa: &[f64],
    scale: f64,
    row0: usize,
    out: &mut [[f64; 2]],
    row: &mut [f64],
    force_baseline: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if !force_baseline {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (checked just above).
            return unsafe { rows_avx512(law, n, soa, scale, row0, out, row) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { rows_avx2(law, n, soa, scale, row0, out, row) };
        }
    }
    let _ = force_baseline;
    rows_generic(law, n, soa, scale, row0, out, row)
}
