//! Verlet neighbour lists with a skin, built from a cell list.
//!
//! Grains live in memory in any order (the system sorts them by cell every few list
//! builds so that neighbours in space are neighbours in memory); each carries its id.
//! Pairs are oriented by id: a pair (i, j) — memory indices — has id(i) < id(j), so
//! its force, its history and the order in which a grain sums its pairs depend on the
//! ids only, never on where the grains sit in memory. Half lists: rows by the first
//! member's memory index, each sorted by the second member's id (CSR), with the reverse
//! incidence (the pairs in which a grain is the second member, ordered by the first
//! member's id). Tangential histories are carried from the old list to the new one by a
//! merge of rows sorted by id.

use rayon::prelude::*;

/// Periodic (or walled) box geometry used by the list.
#[derive(Debug, Clone, Copy)]
pub struct Geometry {
    /// Box side in x.
    pub lx: f64,
    /// Box side in y.
    pub ly: f64,
    /// Periodic in x and y.
    pub periodic: bool,
}

impl Geometry {
    /// Minimum-image separation a − b.
    #[inline(always)]
    pub fn separation(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let mut d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        if self.periodic {
            // Both points lie in [0, L): one wrap suffices (and is cheaper than round).
            d[0] = wrap(d[0], self.lx);
            d[1] = wrap(d[1], self.ly);
        }
        d
    }
}

/// The nearest image of a separation `d` ∈ (−L, L): in [−L/2, L/2].
#[inline(always)]
fn wrap(d: f64, l: f64) -> f64 {
    if d > 0.5 * l {
        d - l
    } else if d < -0.5 * l {
        d + l
    } else {
        d
    }
}

/// The cell grid of one list build: cells at least as wide and tall as the cutoff,
/// numbered with x fastest, key = (c_y n_z + c_z) n_x + c_x, so that the three cells
/// (c_x − 1, c_x, c_x + 1) of a row are one run of keys (nine runs per grain). Heights
/// are counted from the lowest grain and clamped: a stray grain far above the layer
/// lands in the top cell instead of stretching the grid.
#[derive(Debug, Clone, Copy, Default)]
struct Grid {
    lo: [f64; 3],
    width: [f64; 3],
    n: [usize; 3],
}

impl Grid {
    fn new(geo: &Geometry, x: &[[f64; 3]], cut: f64) -> Grid {
        let (zmin, zmax) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[2]), hi.max(p[2]))
            });
        let (xmin, xmax, ymin, ymax) = if geo.periodic {
            (0.0, geo.lx, 0.0, geo.ly)
        } else {
            x.iter()
                .fold((0.0f64, geo.lx, 0.0f64, geo.ly), |(a, b, c, d), p| {
                    (a.min(p[0]), b.max(p[0]), c.min(p[1]), d.max(p[1]))
                })
        };
        let nc = |extent: f64| ((extent / cut).floor() as usize).clamp(1, 1 << 15);
        let (ncx, ncy) = (nc(xmax - xmin), nc(ymax - ymin));
        // At most about four cells per grain: the heights beyond go to the top cell.
        let ncz_max = (4 * x.len() / (ncx * ncy)).max(4);
        let ncz = (((zmax - zmin) / cut).ceil() as usize).clamp(1, ncz_max);
        Grid {
            lo: [xmin, ymin, zmin],
            width: [(xmax - xmin) / ncx as f64, (ymax - ymin) / ncy as f64, cut],
            n: [ncx, ncy, ncz],
        }
    }

    fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    #[inline(always)]
    fn key(&self, p: &[f64; 3]) -> u32 {
        let c = |k: usize| {
            (((p[k] - self.lo[k]) / self.width[k]).floor().max(0.0) as usize).min(self.n[k] - 1)
        };
        ((c(1) * self.n[2] + c(2)) * self.n[0] + c(0)) as u32
    }
}

/// The grains grouped by cell for one list build.
#[derive(Debug, Clone, Default)]
pub struct Cells {
    grid: Grid,
    skin: f64,
    /// Cell of each grain (memory order).
    key: Vec<u32>,
    /// Cell k holds `members[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    /// Memory indices grouped by cell, by increasing id within a cell.
    members: Vec<u32>,
}

impl Cells {
    /// Group the grains at `x` (radii `r`, memory order) into cells for a list with
    /// cutoff r_i + r_j + skin; `pos[id]` is the memory index of grain `id`.
    pub fn new(geo: &Geometry, x: &[[f64; 3]], r: &[f64], skin: f64, pos: &[u32]) -> Cells {
        let rmax = r.iter().cloned().fold(0.0, f64::max);
        let grid = Grid::new(geo, x, 2.0 * rmax + skin);
        let key: Vec<u32> = x.par_iter().map(|p| grid.key(p)).collect();
        // A counting sort over the grains in id order: stable by id within a cell, so
        // the grouping depends on positions and ids only.
        let nk = grid.len();
        let mut start = vec![0u32; nk + 1];
        for &k in &key {
            start[k as usize + 1] += 1;
        }
        for k in 0..nk {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; key.len()];
        for &i in pos {
            let k = key[i as usize] as usize;
            members[fill[k] as usize] = i;
            fill[k] += 1;
        }
        Cells {
            grid,
            skin,
            key,
            start,
            members,
        }
    }

    /// The memory indices in cell order: the permutation that sorts the grains by cell
    /// (new memory index k holds the grain at old index `order()[k]`).
    pub fn order(&self) -> &[u32] {
        &self.members
    }

    /// Visit every grain (memory index) of the 27 cells around point `p` (or fewer, at
    /// the walls and in boxes of fewer than three cells along an axis; each cell once).
    /// A grain of the build within a cell width (per axis) of `p` is visited.
    pub fn around(&self, geo: &Geometry, p: [f64; 3], mut visit: impl FnMut(u32)) {
        let mut q = p;
        if geo.periodic {
            q[0] = q[0].rem_euclid(geo.lx);
            q[1] = q[1].rem_euclid(geo.ly);
        }
        let [ncx, ncy, ncz] = self.grid.n;
        let c = self.grid.key(&q) as usize;
        let (cx, rest) = (c % ncx, c / ncx);
        let (cz, cy) = (rest % ncz, rest / ncz);
        for ky in axis_neighbours(ncy, geo.periodic, cy) {
            for kz in axis_neighbours(ncz, false, cz) {
                for kx in axis_neighbours(ncx, geo.periodic, cx) {
                    let k = (ky * ncz + kz) * ncx + kx;
                    for &m in &self.members[self.start[k] as usize..self.start[k + 1] as usize] {
                        visit(m);
                    }
                }
            }
        }
    }

    /// The same grouping after the grains were moved into [`Cells::order`].
    pub fn sorted(mut self) -> Cells {
        self.key = self
            .members
            .par_iter()
            .map(|&i| self.key[i as usize])
            .collect();
        self.members = (0..self.key.len() as u32).collect();
        self
    }
}

/// `data` grouped as `starts[k]..starts[k + 1]` (k < starts.len() − 1) cut into runs of
/// `groups` consecutive groups for parallel tasks: (first group, offset of the run in
/// `data`, the run).
fn group_runs<'a, T>(
    data: &'a mut [T],
    starts: &[usize],
    groups: usize,
) -> Vec<(usize, usize, &'a mut [T])> {
    let n = starts.len().saturating_sub(1);
    let mut runs = Vec::with_capacity(n.div_ceil(groups.max(1)));
    let mut rest = data;
    for k0 in (0..n).step_by(groups.max(1)) {
        let (base, end) = (starts[k0], starts[(k0 + groups).min(n)]);
        let (run, tail) = std::mem::take(&mut rest).split_at_mut(end - base);
        runs.push((k0, base, run));
        rest = tail;
    }
    runs
}

/// The pair list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairList {
    /// Row starts: the pairs (i, j) with id(j) > id(i) of grain i (memory index) are
    /// `start[i]..start[i+1]`.
    pub start: Vec<usize>,
    /// First member of each pair (memory index).
    pub first: Vec<u32>,
    /// Second member of each pair (memory index).
    pub second: Vec<u32>,
    /// Id of the second member (increasing within a row).
    pub second_id: Vec<u32>,
    /// Reverse row starts: the pairs in which grain j is second are
    /// `rpairs[rstart[j]..rstart[j+1]]`.
    pub rstart: Vec<usize>,
    /// Pair indices, grouped by second member, by increasing id of the first member.
    pub rpairs: Vec<u32>,
}

impl PairList {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.second.len()
    }

    /// No pairs.
    pub fn is_empty(&self) -> bool {
        self.second.is_empty()
    }

    /// The partners j of grain i (memory indices) with id(j) > id(i), by id.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.second[self.start[i]..self.start[i + 1]]
    }

    /// Whether grains i and j (memory indices, ids `idi`, `idj`) are a listed pair.
    pub fn lists(&self, i: usize, idi: u32, j: usize, idj: u32) -> bool {
        let (a, b) = if idi < idj { (i, idj) } else { (j, idi) };
        self.second_id[self.start[a]..self.start[a + 1]]
            .binary_search(&b)
            .is_ok()
    }

    /// The pairs (k, j) in which grain j is second, as pair indices, by id of k.
    pub fn reverse(&self, j: usize) -> &[u32] {
        &self.rpairs[self.rstart[j]..self.rstart[j + 1]]
    }

    /// The list for grains at `x` with radii `r` whose ids are their indices (the
    /// layout of a system that is never sorted), cutoff r_i + r_j + skin.
    pub fn build(geo: &Geometry, x: &[[f64; 3]], r: &[f64], skin: f64) -> PairList {
        let id: Vec<u32> = (0..x.len() as u32).collect();
        let cells = Cells::new(geo, x, r, skin, &id);
        PairList::build_in(geo, &cells, x, r, &id)
    }

    /// The list for grains at `x` (memory order) with radii `r` and ids `id`, grouped
    /// into `cells` (built from the same positions).
    pub fn build_in(
        geo: &Geometry,
        cells: &Cells,
        x: &[[f64; 3]],
        r: &[f64],
        id: &[u32],
    ) -> PairList {
        let n = x.len();
        if n == 0 {
            return PairList {
                start: vec![0],
                rstart: vec![0],
                ..Default::default()
            };
        }
        let skin = cells.skin;
        let [ncx, ncy, ncz] = cells.grid.n;
        // The candidates, packed in cell order: position and radius, id.
        let xr: Vec<[f64; 4]> = cells
            .members
            .par_iter()
            .map(|&j| {
                let (p, rj) = (x[j as usize], r[j as usize]);
                [p[0], p[1], p[2], rj]
            })
            .collect();
        let idm: Vec<u32> = cells.members.par_iter().map(|&j| id[j as usize]).collect();
        // With at least three cells along each periodic axis, every neighbouring cell
        // is one image, shifted by a whole box side where the stencil wraps: the
        // separation needs no minimum-image test per candidate.
        let (lx, ly) = (geo.lx, geo.ly);
        let shifted = !geo.periodic || (ncx >= 3 && ncy >= 3);
        let image = |k: usize, c: usize, l: f64| match (k + 1 < c, k > c + 1) {
            (true, _) => l,
            (_, true) => -l,
            _ => 0.0,
        };
        // Along x: runs of consecutive cells [a, b] with their image shift.
        let xruns: Vec<Vec<(usize, usize, f64)>> = (0..ncx)
            .map(|cx| {
                let mut runs: Vec<(usize, usize, f64)> = Vec::with_capacity(3);
                for k in axis_neighbours(ncx, geo.periodic, cx) {
                    let sx = if geo.periodic { image(k, cx, lx) } else { 0.0 };
                    match runs.last_mut() {
                        Some(r) if r.1 + 1 == k && r.2 == sx => r.1 = k,
                        _ => runs.push((k, k, sx)),
                    }
                }
                runs
            })
            .collect();
        let nby: Vec<Vec<(usize, f64)>> = (0..ncy)
            .map(|cy| {
                axis_neighbours(ncy, geo.periodic, cy)
                    .into_iter()
                    .map(|k| (k, if geo.periodic { image(k, cy, ly) } else { 0.0 }))
                    .collect()
            })
            .collect();
        let nbz: Vec<Vec<usize>> = (0..ncz).map(|c| axis_neighbours(ncz, false, c)).collect();
        // Rows of consecutive grains in parallel tasks; each task returns its row
        // lengths, second members and their ids, concatenated below in memory order.
        let chunk = super::task_len(n);
        // Per task: row lengths, and id << 32 | memory index of every second member (one
        // integer: the rows sort by id as integers, cheaper than pairs).
        type Rows = (Vec<u32>, Vec<u64>);
        let parts: Vec<Rows> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|k| {
                let mut lens = Vec::with_capacity(chunk);
                let mut seconds: Vec<u64> = Vec::with_capacity(4 * chunk);
                let mut runs: Vec<(usize, usize, [f64; 2])> = Vec::with_capacity(27);
                for i in k * chunk..((k + 1) * chunk).min(n) {
                    let c = cells.key[i] as usize;
                    let (cx, rest) = (c % ncx, c / ncx);
                    let (cz, cy) = (rest % ncz, rest / ncz);
                    let (xi, ri, idi) = (x[i], r[i], id[i]);
                    runs.clear();
                    for &(ky, sy) in &nby[cy] {
                        for &kz in &nbz[cz] {
                            let row = (ky * ncz + kz) * ncx;
                            for &(a, b, sx) in &xruns[cx] {
                                let (s, e) = (cells.start[row + a], cells.start[row + b + 1]);
                                runs.push((s as usize, e as usize, [sx, sy]));
                            }
                        }
                    }
                    let begin = seconds.len();
                    let room: usize = runs.iter().map(|r| r.1 - r.0).sum();
                    seconds.resize(begin + room, 0);
                    let out = &mut seconds[begin..];
                    let mut end = 0;
                    for &(s, e, shift) in &runs {
                        end = if shifted {
                            scan_shifted(
                                xi,
                                ri + skin,
                                idi,
                                shift,
                                &xr[s..e],
                                &idm[s..e],
                                &cells.members[s..e],
                                out,
                                end,
                            )
                        } else {
                            scan_wrapped(
                                geo,
                                xi,
                                ri + skin,
                                idi,
                                &xr[s..e],
                                &idm[s..e],
                                &cells.members[s..e],
                                out,
                                end,
                            )
                        };
                    }
                    seconds.truncate(begin + end);
                    seconds[begin..].sort_unstable();
                    lens.push(end as u32);
                }
                (lens, seconds)
            })
            .collect();
        let total: usize = parts.iter().map(|p| p.1.len()).sum();
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        let mut first = Vec::with_capacity(total);
        let mut second = Vec::with_capacity(total);
        let mut second_id = Vec::with_capacity(total);
        for (lens, seconds) in &parts {
            second.extend(seconds.iter().map(|&s| s as u32));
            second_id.extend(seconds.iter().map(|&s| (s >> 32) as u32));
            for &l in lens {
                first.extend(std::iter::repeat_n((start.len() - 1) as u32, l as usize));
                start.push(first.len());
            }
        }
        // The reverse incidence: a counting sort by second member over the pairs in
        // memory order (neighbours in memory are neighbours in space: the scatter stays
        // local), then each group sorted by the id of its first member, in parallel.
        let mut rstart = vec![0usize; n + 1];
        for &j in &second {
            rstart[j as usize + 1] += 1;
        }
        for j in 0..n {
            rstart[j + 1] += rstart[j];
        }
        let mut fill = rstart.clone();
        let mut rpairs = vec![0u32; second.len()];
        for (p, &j) in second.iter().enumerate() {
            rpairs[fill[j as usize]] = p as u32;
            fill[j as usize] += 1;
        }
        let first_id = |p: &u32| id[first[*p as usize] as usize];
        group_runs(&mut rpairs, &rstart, chunk)
            .into_par_iter()
            .for_each(|(j0, base, run)| {
                for j in j0..(j0 + chunk).min(n) {
                    run[rstart[j] - base..rstart[j + 1] - base].sort_unstable_by_key(first_id);
                }
            });
        PairList {
            start,
            first,
            second,
            second_id,
            rstart,
            rpairs,
        }
    }

    /// Histories of `self`'s pairs taken from `old` (zero for new pairs): a merge of
    /// each grain's rows sorted by id, grains in parallel tasks. `old_of[i]` is the
    /// memory index in `old` of the grain now at i (`None`: the same index).
    pub fn carry<H: Copy + Default + Send + Sync>(
        &self,
        old: &PairList,
        old_hist: &[H],
        old_of: Option<&[u32]>,
    ) -> Vec<H> {
        let mut hist = vec![H::default(); self.len()];
        let n = self.start.len().saturating_sub(1);
        let old_rows = old.start.len().saturating_sub(1);
        let chunk = super::task_len(n);
        // Each task fills the pairs of `chunk` consecutive grains: one contiguous run.
        group_runs(&mut hist, &self.start, chunk)
            .into_par_iter()
            .for_each(|(i0, base, run)| {
                for i in i0..(i0 + chunk).min(n) {
                    let o = old_of.map_or(i, |m| m[i] as usize);
                    if o >= old_rows {
                        continue;
                    }
                    let (mut a, ae) = (old.start[o], old.start[o + 1]);
                    let row = self.start[i]..self.start[i + 1];
                    let out = &mut run[row.start - base..row.end - base];
                    for (h, &j) in out.iter_mut().zip(&self.second_id[row]) {
                        while a < ae && old.second_id[a] < j {
                            a += 1;
                        }
                        if a < ae && old.second_id[a] == j {
                            *h = old_hist[a];
                        }
                    }
                }
            });
        hist
    }
}

/// Scan one run of candidates (packed (x, y, z, r), ids, memory indices) of one image
/// (`shift` added to x and y) for partners of grain i (position `xi`, radius + skin
/// `reach`, id `idi`): every candidate is written to `out[end]` (id << 32 | index), and `end` advances only
/// for a partner of larger id within r_i + r_j + skin (branch-free). Returns `end`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan_shifted(
    xi: [f64; 3],
    reach: f64,
    idi: u32,
    shift: [f64; 2],
    xr: &[[f64; 4]],
    ids: &[u32],
    mem: &[u32],
    out: &mut [u64],
    mut end: usize,
) -> usize {
    let (ax, ay) = (xi[0] - shift[0], xi[1] - shift[1]);
    for ((c, &idj), &j) in xr.iter().zip(ids).zip(mem) {
        let (dx, dy, dz) = (ax - c[0], ay - c[1], xi[2] - c[2]);
        let rc = reach + c[3];
        let near = dx * dx + dy * dy + dz * dz < rc * rc;
        out[end] = (idj as u64) << 32 | j as u64;
        end += ((idj > idi) & near) as usize;
    }
    end
}

/// [`scan_shifted`] with the minimum image per candidate (periodic boxes of fewer than
/// three cells along an axis, where one cell may be its own neighbour twice over).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan_wrapped(
    geo: &Geometry,
    xi: [f64; 3],
    reach: f64,
    idi: u32,
    xr: &[[f64; 4]],
    ids: &[u32],
    mem: &[u32],
    out: &mut [u64],
    mut end: usize,
) -> usize {
    for ((c, &idj), &j) in xr.iter().zip(ids).zip(mem) {
        let d = geo.separation(xi, [c[0], c[1], c[2]]);
        let rc = reach + c[3];
        let near = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc;
        out[end] = (idj as u64) << 32 | j as u64;
        end += ((idj > idi) & near) as usize;
    }
    end
}

/// The distinct neighbours of cell `c` along an axis of `nc` cells (itself and the
/// cells on either side, wrapped when periodic), in increasing order.
fn axis_neighbours(nc: usize, wrap: bool, c: usize) -> Vec<usize> {
    let c = c as i64;
    let mut v: Vec<usize> = (c - 1..=c + 1)
        .filter_map(|k| {
            if wrap {
                Some(k.rem_euclid(nc as i64) as usize)
            } else {
                (0..nc as i64).contains(&k).then_some(k as usize)
            }
        })
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}
