//! Ψ₄, the square bond-orientational order of a set of points: each point's 4 nearest
//! neighbours found through a grid of square cells.

use rustfft::num_complex::Complex64;

/// Ψ₄ = |⟨ψ₄⟩| of a set of points (any length unit); `period` wraps distances for a
/// periodic box of that side (None: open).
///
/// Each point's bonds are its 4 nearest among the points in the 5 x 5 cells of side
/// `spacing` around its own (cell indices wrapped in a periodic box of round(side /
/// spacing) cells; a point with fewer than 4 there adds nothing, but counts in the mean),
/// e^{4iθ} = (z/|z|)⁴ of each bond z = Δx + iΔy (minimum image when periodic). Points
/// beyond 2⁴⁰ cells from the origin (a run that blew up) have no neighbours.
pub fn psi4(points: &[[f64; 2]], spacing: f64, period: Option<f64>) -> f64 {
    psi4_with(points, spacing, period, Layout::Auto)
}

/// Which cell layout [`psi4`] searches (both give the same bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// [`Padded`] where it applies, else [`CellGrid`].
    Auto,
    /// [`CellGrid`] always (the general layout; the twin of the padded one).
    #[cfg_attr(not(test), allow(dead_code))]
    General,
}

fn psi4_with(points: &[[f64; 2]], spacing: f64, period: Option<f64>, layout: Layout) -> f64 {
    if points.len() < 5 {
        return 0.0;
    }
    let cell = spacing.max(f64::MIN_POSITIVE);
    let wrap = period.map(|l| ((l / cell).round() as i64).max(1));
    let keys = cell_keys(points, cell, wrap);
    let padded = match layout {
        Layout::Auto => Padded::new(&keys, points, wrap),
        Layout::General => None,
    };
    let total = match padded {
        Some(padded) => bond_sum(points, period, &padded),
        None => bond_sum(points, period, &CellGrid::new(points, keys, wrap)),
    };
    (total / points.len() as f64).norm()
}

/// Where a point's candidate neighbours lie: the members of the 5 x 5 cells around its
/// own, as runs of positions in the order dx = −2 ..= 2, then dy = −2 ..= 2, then the
/// members in the order of the points.
trait Neighbourhood {
    /// Visit point `i`'s runs; false if it has no cell (nothing visited).
    fn visit(&self, i: usize, run: impl FnMut(&[[f64; 2]])) -> bool;
}

/// Σ over the points of ¼ Σ_{4 nearest} (z/|z|)⁴, the candidates from `cells`.
fn bond_sum(points: &[[f64; 2]], period: Option<f64>, cells: &impl Neighbourhood) -> Complex64 {
    // Points spread over many boxes (a run that blew up, wrapped into the cells) meet
    // far images at random: there every difference takes the division, not a branch
    // that fails half the time (the same bits either way, below).
    let scattered = period.is_some_and(|l| {
        points
            .iter()
            .any(|p| !(-l..2.0 * l).contains(&p[0]) || !(-l..2.0 * l).contains(&p[1]))
    });
    if scattered {
        bond_sum_in::<true, _>(crate::simd::level(), points, period, cells)
    } else {
        bond_sum_in::<false, _>(crate::simd::level(), points, period, cells)
    }
}

crate::simd::kernel! {
    /// [`bond_sum`], every periodic difference by the division when `DIVIDE`, on the
    /// widest vector unit up to `level` (the same bits: the wide build does the portable
    /// one's operations lane by lane).
    fn bond_sum_in[const DIVIDE: bool, N: Neighbourhood](
        level,
        points: &[[f64; 2]],
        period: Option<f64>,
        cells: &N,
    ) -> Complex64 = bond_sum_portable[DIVIDE, N] on ["avx2"]
}

/// Per point: its candidates gathered into one run; their differences and squared
/// distances in one elementwise pass (vectorized); then the 4 nearest, ties kept in the
/// order they are met. No closure does arithmetic here (a closure is not compiled with
/// the wide build's target features).
#[inline(always)]
fn bond_sum_portable<const DIVIDE: bool, N: Neighbourhood>(
    points: &[[f64; 2]],
    period: Option<f64>,
    cells: &N,
) -> Complex64 {
    let (periodic, l) = (period.is_some(), period.unwrap_or(0.0));
    let mut near: Vec<[f64; 2]> = Vec::with_capacity(64);
    let (mut ex, mut ey, mut d2): (Vec<f64>, Vec<f64>, Vec<f64>) = Default::default();
    let mut total = Complex64::new(0.0, 0.0);
    for (i, &p) in points.iter().enumerate() {
        near.clear();
        if !cells.visit(i, |run| near.extend_from_slice(run)) {
            continue;
        }
        let m = near.len();
        ex.resize(m, 0.0);
        ey.resize(m, 0.0);
        d2.resize(m, 0.0);
        for (j, q) in near.iter().enumerate() {
            let (x, y) = (
                min_image::<DIVIDE>(q[0] - p[0], periodic, l),
                min_image::<DIVIDE>(q[1] - p[1], periodic, l),
            );
            (ex[j], ey[j], d2[j]) = (x, y, x * x + y * y);
        }
        // The 4 nearest: their d² and which candidates.
        let (mut nearest, mut which) = ([f64::INFINITY; 4], [0usize; 4]);
        let mut found = 0;
        for (j, &r) in d2.iter().enumerate() {
            if r > 0.0 && r < nearest[3] {
                let mut k = 3;
                while k > 0 && nearest[k - 1] > r {
                    (nearest[k], which[k]) = (nearest[k - 1], which[k - 1]);
                    k -= 1;
                }
                (nearest[k], which[k]) = (r, j);
                found += 1;
            }
        }
        if found >= 4 {
            for (&r, &j) in nearest.iter().zip(&which) {
                // (z/|z|)⁴ from z² = (Δx² − Δy²) + 2iΔxΔy.
                let (x, y) = (ex[j], ey[j]);
                let (c, s) = (x * x - y * y, 2.0 * x * y);
                total += Complex64::new(c * c - s * s, 2.0 * c * s) * (0.25 / (r * r));
            }
        }
    }
    total
}

/// The minimum image d − l round(d / l) of a difference d in a periodic box of side l
/// (d itself when open). Within 0.49 l no image is nearer (d / l rounds to ±0): unless
/// `DIVIDE`, no division then, and d − l · (±0) is d + 0 (−0 becomes +0) — the same bits.
#[inline(always)]
fn min_image<const DIVIDE: bool>(d: f64, periodic: bool, l: f64) -> f64 {
    if !periodic {
        d
    } else if !DIVIDE && d.abs() < 0.49 * l {
        d + 0.0
    } else {
        d - l * round_half_away(d / l)
    }
}

/// Each point's cell (floor(x / cell), floor(y / cell)), wrapped into 0 .. c when the
/// box is periodic of c cells; None for a point beyond 2⁴⁰ cells from the origin (or not
/// a number).
fn cell_keys(points: &[[f64; 2]], cell: f64, wrap: Option<i64>) -> Vec<Option<(i64, i64)>> {
    const REACH: f64 = (1u64 << 40) as f64;
    points
        .iter()
        .map(|p| {
            let (x, y) = ((p[0] / cell).floor(), (p[1] / cell).floor());
            (x.abs() < REACH && y.abs() < REACH).then(|| {
                let k = (x as i64, y as i64);
                wrap.map_or(k, |c| (k.0.rem_euclid(c), k.1.rem_euclid(c)))
            })
        })
        .collect()
}

/// A lattice's points (ordered or melted) in a dense grid of cells with a ring of 2
/// cells around the box — copies of the wrapped cells when periodic, empty when open —
/// their positions in the order of the padded cells (column by column), each cell's
/// members in the order of the points, as in [`CellGrid`]. The 5 cells dy = −2 ..= 2 of
/// one column of a point's block are then one contiguous run of positions: a block is 5
/// runs found by 10 offsets, with no table lookups and no wrapping.
struct Padded {
    /// Padded cells per column (the box's ny + 4).
    column: usize,
    /// Where each padded cell's members start in `members` (and where the last ends).
    start: Vec<u32>,
    members: Vec<[f64; 2]>,
    /// Each point's block: its first padded cell (usize::MAX: the point has no cell).
    block: Vec<usize>,
}

impl Padded {
    /// The padded grid of `points` in the cells `keys`, if it applies: a periodic box of at
    /// least 5 cells a side (fewer meet a cell twice) or an open one whose cells' bounding
    /// rectangle is not much larger than the points.
    fn new(keys: &[Option<(i64, i64)>], points: &[[f64; 2]], wrap: Option<i64>) -> Option<Padded> {
        let ((x0, y0), (nx, ny)) = match wrap {
            Some(c) if c >= 5 => ((0, 0), (c, c)),
            Some(_) => return None,
            None => {
                let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
                for &(kx, ky) in keys.iter().flatten() {
                    lo = (lo.0.min(kx), lo.1.min(ky));
                    hi = (hi.0.max(kx), hi.1.max(ky));
                }
                (
                    lo,
                    (hi.0.checked_sub(lo.0)? + 1, hi.1.checked_sub(lo.1)? + 1),
                )
            }
        };
        let area = nx.checked_add(4)?.checked_mul(ny.checked_add(4)?)?;
        if area > 16 * points.len() as i64 + 1024 || 2 * points.len() > u32::MAX as usize {
            return None;
        }
        let (nx, ny) = (nx as usize, ny as usize);
        let column = ny + 4;
        // Box cell (ix, iy) is padded cell (ix + 2, iy + 2); its block starts at (ix, iy).
        let corner = |&(kx, ky): &(i64, i64)| (kx - x0) as usize * column + (ky - y0) as usize;
        let cell_of = |k: &(i64, i64)| corner(k) + 2 * column + 2;
        // A ring cell's source in the box (periodic), itself otherwise.
        let source = |c: usize| {
            let (i, j) = (c / column, c % column);
            let inside = |i: usize, n: usize| (2..n + 2).contains(&i);
            match wrap {
                Some(_) if !(inside(i, nx) && inside(j, ny)) => {
                    ((i + nx - 2) % nx + 2) * column + (j + ny - 2) % ny + 2
                }
                _ => c,
            }
        };
        let cells = (nx + 4) * column;
        let mut count = vec![0u32; cells];
        for k in keys.iter().flatten() {
            count[cell_of(k)] += 1;
        }
        let mut start = Vec::with_capacity(cells + 1);
        let mut total = 0u32;
        for c in 0..cells {
            start.push(total);
            total += count[source(c)];
        }
        start.push(total);
        let mut members = vec![[0.0; 2]; total as usize];
        let mut next = start.clone();
        let block = keys
            .iter()
            .zip(points)
            .map(|(k, &p)| {
                k.as_ref().map_or(usize::MAX, |k| {
                    let c = cell_of(k);
                    members[next[c] as usize] = p;
                    next[c] += 1;
                    corner(k)
                })
            })
            .collect();
        if wrap.is_some() {
            for c in 0..cells {
                let from = source(c);
                if from != c {
                    let (s, e) = (start[from] as usize, start[from + 1] as usize);
                    members.copy_within(s..e, start[c] as usize);
                }
            }
        }
        Some(Padded {
            column,
            start,
            members,
            block,
        })
    }
}

impl Neighbourhood for Padded {
    fn visit(&self, i: usize, mut run: impl FnMut(&[[f64; 2]])) -> bool {
        let first = self.block[i];
        if first == usize::MAX {
            return false;
        }
        for dx in 0..5 {
            let c = first + dx * self.column;
            run(&self.members[self.start[c] as usize..self.start[c + 5] as usize]);
        }
        true
    }
}

/// `q.round()` (halves away from zero, the same bits) without the library call that
/// `f64::round` is on x86-64 without SSE4.1, and without a branch (a scattered lattice's
/// fractions are random; the wide build takes four at a time): below 2⁵², |q| + 2⁵² − 2⁵²
/// is the nearest whole number, one less where that exceeds |q| is trunc |q|, one added
/// where the fraction is at least ½, q's sign (all exact); from 2⁵² on q is whole already
/// (or not finite) and is its own rounding.
#[inline(always)]
fn round_half_away(q: f64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let a = q.abs();
    let nearest = (a + TWO_52) - TWO_52;
    let t = if nearest > a { nearest - 1.0 } else { nearest };
    let rounded = (t + if a - t >= 0.5 { 1.0 } else { 0.0 }).copysign(q);
    if a < TWO_52 {
        rounded
    } else {
        q
    }
}

/// `k.rem_euclid(c)` for a cell index at most 2 cells outside 0 .. c (one correction
/// when c ≥ 2: no integer division).
fn wrap_cell(k: i64, c: i64) -> i64 {
    if c < 2 {
        k.rem_euclid(c)
    } else if k < 0 {
        k + c
    } else if k >= c {
        k - c
    } else {
        k
    }
}

/// A cell (kx, ky) and its members' span `start..end` of [`CellGrid`]'s order.
type Slot = ((i64, i64), usize, usize);

/// Points binned in square cells (members in cell order), the occupied cells found
/// through an open-addressing table: the general layout of [`psi4`]'s neighbour search,
/// for what [`Padded`] leaves (points scattered far, periodic boxes under 5 cells).
struct CellGrid {
    /// Each point's cell (None: beyond the table's reach).
    keys: Vec<Option<(i64, i64)>>,
    /// Cells per side of a periodic box.
    wrap: Option<i64>,
    /// The occupied cells, each at its hash or after it.
    slots: Vec<Option<Slot>>,
    /// The binned points' positions in cell order (a cell's members side by side).
    members: Vec<[f64; 2]>,
}

impl CellGrid {
    fn new(points: &[[f64; 2]], keys: Vec<Option<(i64, i64)>>, wrap: Option<i64>) -> CellGrid {
        let mut order: Vec<usize> = (0..points.len()).filter(|&i| keys[i].is_some()).collect();
        order.sort_by_key(|&i| keys[i]);
        // The occupied cells in order, each with its members' span.
        let mut cells = Vec::new();
        let mut start = 0;
        while start < order.len() {
            let k = keys[order[start]].unwrap_or_default();
            let mut end = start + 1;
            while end < order.len() && keys[order[end]] == Some(k) {
                end += 1;
            }
            cells.push((k, start, end));
            start = end;
        }
        let mut slots = vec![None; (2 * order.len()).next_power_of_two().max(4)];
        for &(k, start, end) in &cells {
            let mut at = Self::hash(k, slots.len());
            while slots[at].is_some() {
                at = (at + 1) & (slots.len() - 1);
            }
            slots[at] = Some((k, start, end));
        }
        CellGrid {
            keys,
            wrap,
            slots,
            members: order.iter().map(|&i| points[i]).collect(),
        }
    }

    /// A slot for cell `k` in a table of `len` (a power of two) slots.
    fn hash(k: (i64, i64), len: usize) -> usize {
        let h = (k.0 as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
            ^ (k.1 as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f);
        (h ^ (h >> 29)) as usize & (len - 1)
    }

    /// The members' span of cell `k`, if occupied.
    fn find(&self, k: (i64, i64)) -> Option<(usize, usize)> {
        let mut at = Self::hash(k, self.slots.len());
        while let Some((key, start, end)) = self.slots[at] {
            if key == k {
                return Some((start, end));
            }
            at = (at + 1) & (self.slots.len() - 1);
        }
        None
    }

    /// The distinct occupied cells of the 5 x 5 block around `home`, in the order
    /// dx = −2 ..= 2, then dy = −2 ..= 2, as spans of the cell order in `out`; how many.
    fn around(&self, home: (i64, i64), out: &mut [(usize, usize); 25]) -> usize {
        let mut found = 0;
        for dx in -2..=2 {
            for dy in -2..=2 {
                let (mut kx, mut ky) = (home.0 + dx, home.1 + dy);
                if let Some(c) = self.wrap {
                    (kx, ky) = (wrap_cell(kx, c), wrap_cell(ky, c));
                }
                if let Some(span) = self.find((kx, ky)) {
                    // Only a periodic box of fewer than 5 cells a side meets a cell twice.
                    if self.wrap.is_none_or(|c| c >= 5) || !out[..found].contains(&span) {
                        out[found] = span;
                        found += 1;
                    }
                }
            }
        }
        found
    }

    /// The positions of a span's points.
    fn members(&self, (start, end): (usize, usize)) -> &[[f64; 2]] {
        &self.members[start..end]
    }
}

impl Neighbourhood for CellGrid {
    fn visit(&self, i: usize, mut run: impl FnMut(&[[f64; 2]])) -> bool {
        let Some(home) = self.keys[i] else {
            return false;
        };
        // At most 25 cells: on the stack.
        let mut cells = [(0, 0); 25];
        let found = self.around(home, &mut cells);
        for &c in &cells[..found] {
            run(self.members(c));
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// n x n sites at integers (on the cells' edges) shaken by a deterministic jitter of
    /// amplitude `rms`, then `spread` boxes of side `box_side` added site by site.
    fn points(n: usize, rms: f64, spread: f64, box_side: f64) -> Vec<[f64; 2]> {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64 ^ n as u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..n * n)
            .map(|i| {
                let far = (spread * next()).round() * box_side;
                let (x, y) = ((i / n) as f64, (i % n) as f64);
                [x + rms * next() + far, y + rms * next() - 0.5 * far]
            })
            .collect()
    }

    #[test]
    fn the_padded_layout_meets_the_general_layouts_candidates_in_its_order() {
        // Law: the 4 nearest of a point among the members of its 5 x 5 cells do not
        // depend on how the members are stored, nor the ties on anything but the order
        // they are met in, which both layouts keep: Ψ₄ the same to the bit. Ordered
        // (every site on a cell edge: 0 to 3 per cell), melted, a liquid, sites many
        // boxes out (the scattered route's divisions), periodic and open, the smallest
        // periodic box the padded layout takes (5 cells) and one it leaves (4).
        let mut cases = Vec::new();
        for (n, periodic) in [(34, true), (17, false), (5, true), (4, true), (9, false)] {
            let side = n as f64;
            for (rms, spread) in [(0.0, 0.0), (0.01, 0.0), (0.3, 0.0), (3.0, 0.0), (0.3, 1e4)] {
                let spread = if periodic { spread } else { 0.0 };
                cases.push((
                    points(n, rms, spread, side),
                    periodic.then_some(side),
                    n >= 5,
                ));
            }
        }
        // Pixel units, and a periodic box whose points lie past the cells' reach.
        let px: Vec<[f64; 2]> = points(12, 0.2, 0.0, 1.0)
            .iter()
            .map(|p| [9.5 * p[0] + 3.0, 9.5 * p[1] + 3.0])
            .collect();
        cases.push((px.clone(), None, true));
        let mut beyond = points(20, 0.3, 1e12, 20.0);
        beyond[7] = [f64::NAN, 3.0];
        cases.push((beyond, Some(20.0), true));
        for (pts, period, padded) in &cases {
            let spacing = if pts == &px { 9.5 } else { 1.0 };
            let wrap = period.map(|l| ((l / spacing).round() as i64).max(1));
            let keys = cell_keys(pts, spacing, wrap);
            assert_eq!(
                Padded::new(&keys, pts, wrap).is_some(),
                *padded,
                "{} points",
                pts.len()
            );
            let (fast, general) = (
                psi4_with(pts, spacing, *period, Layout::Auto),
                psi4_with(pts, spacing, *period, Layout::General),
            );
            assert_eq!(
                fast.to_bits(),
                general.to_bits(),
                "{} points: {fast} against {general}",
                pts.len()
            );
            // The division on every difference against the shortcut within half a box.
            let grid = CellGrid::new(pts, keys, wrap);
            let bits = |z: Complex64| (z.re.to_bits(), z.im.to_bits());
            let shortcut = bits(bond_sum_portable::<false, _>(pts, *period, &grid));
            assert_eq!(
                bits(bond_sum_portable::<true, _>(pts, *period, &grid)),
                shortcut
            );
            // Every wide build this CPU has against the portable one.
            for level in crate::simd::testable() {
                for wide in [
                    bond_sum_in::<true, _>(level, pts, *period, &grid),
                    bond_sum_in::<false, _>(level, pts, *period, &grid),
                ] {
                    assert_eq!(bits(wide), shortcut, "{}", level.name());
                }
            }
        }
    }

    #[test]
    fn rounding_without_the_library_call_is_f64_round() {
        // Halves away from zero, the largest double below ½ (whose q + ½ rounds to 1),
        // values past the fast range, signed zeros and non-finite values.
        let below_half = 0.5 - f64::EPSILON / 4.0;
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            below_half,
            -below_half,
            1.0e15 + 0.5,
            -1.0e15 - 0.5,
            3.999_999_999_999_999e15 + 0.5,
            -3.999_999_999_999_999e15 - 0.5,
            4.0e15,
            4.0e15 + 1.0,
            1.0e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        cases.extend((0..2000).map(|i| (i as f64 - 1000.0) * 0.0137 + 1e-3));
        for q in cases {
            assert_eq!(round_half_away(q).to_bits(), q.round().to_bits(), "{q}");
        }
        assert!(round_half_away(f64::NAN).is_nan());
    }
}
