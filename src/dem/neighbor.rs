//! Verlet neighbour lists with a skin, built from a cell list.
//!
//! Half lists: pairs (i, j), i < j, with |x_i − x_j| < r_i + r_j + skin, stored in
//! rows by i and sorted by j (CSR), together with the reverse incidence (the pairs in
//! which a grain is the second member), so forces can be summed per grain in a fixed
//! order: the result does not depend on the thread count. Tangential histories are
//! carried from the old list to the new one by a merge of the sorted rows.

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

/// The pair list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairList {
    /// Row starts: the pairs (i, j > i) of grain i are `start[i]..start[i+1]`.
    pub start: Vec<usize>,
    /// First member of each pair.
    pub first: Vec<u32>,
    /// Second member of each pair (sorted within a row).
    pub second: Vec<u32>,
    /// Reverse row starts: the pairs in which grain j is second are
    /// `rpairs[rstart[j]..rstart[j+1]]`.
    pub rstart: Vec<usize>,
    /// Pair indices, grouped by second member (increasing within a group).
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

    /// The partners j > i of grain i.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.second[self.start[i]..self.start[i + 1]]
    }

    /// The pairs (k < j, j) of grain j, as pair indices.
    pub fn reverse(&self, j: usize) -> &[u32] {
        &self.rpairs[self.rstart[j]..self.rstart[j + 1]]
    }

    /// Build the list for positions `x`, radii `r`, cutoff r_i + r_j + skin.
    pub fn build(geo: &Geometry, x: &[[f64; 3]], r: &[f64], skin: f64) -> PairList {
        let n = x.len();
        if n == 0 {
            return PairList {
                start: vec![0],
                rstart: vec![0],
                ..Default::default()
            };
        }
        let rmax = r.iter().cloned().fold(0.0, f64::max);
        let cut = 2.0 * rmax + skin;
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
        let ncx = (((xmax - xmin) / cut).floor() as usize).max(1);
        let ncy = (((ymax - ymin) / cut).floor() as usize).max(1);
        // Cap the z cells so a stray grain far up cannot make the grid huge; larger
        // cells stay correct.
        let ncz_max = (4 * n / (ncx * ncy)).max(4);
        let ncz = ((((zmax - zmin) / cut).floor() as usize).max(1)).min(ncz_max);
        let (wx, wy, wz) = (
            (xmax - xmin) / ncx as f64,
            (ymax - ymin) / ncy as f64,
            ((zmax - zmin) / ncz as f64).max(cut),
        );
        let cell_of = |p: &[f64; 3]| -> [usize; 3] {
            let cx = (((p[0] - xmin) / wx).floor().max(0.0) as usize).min(ncx - 1);
            let cy = (((p[1] - ymin) / wy).floor().max(0.0) as usize).min(ncy - 1);
            let cz = (((p[2] - zmin) / wz).floor().max(0.0) as usize).min(ncz - 1);
            [cx, cy, cz]
        };
        let flat = |c: [usize; 3]| (c[2] * ncy + c[1]) * ncx + c[0];
        let ncell = ncx * ncy * ncz;
        // Counting sort of the grains by cell: cell k holds members[count[k]..count[k+1]],
        // in increasing grain order.
        let cells: Vec<u32> = x.par_iter().map(|p| flat(cell_of(p)) as u32).collect();
        let (count, members) = group_by_key(&cells, ncell);
        let (nbx, nby, nbz) = (
            axis_neighbours(ncx, geo.periodic),
            axis_neighbours(ncy, geo.periodic),
            axis_neighbours(ncz, false),
        );
        // Rows of consecutive grains in parallel tasks; each task returns its row
        // lengths and second members, concatenated below in grain order.
        let chunk = super::task_len(n);
        let parts: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|k| {
                let mut lens = Vec::with_capacity(chunk);
                let mut seconds = Vec::with_capacity(6 * chunk);
                for i in k * chunk..((k + 1) * chunk).min(n) {
                    let c = cells[i] as usize;
                    let (cx, cy, cz) = (c % ncx, (c / ncx) % ncy, c / (ncx * ncy));
                    let begin = seconds.len();
                    for &kz in nbz[cz].iter() {
                        for &ky in nby[cy].iter() {
                            for &kx in nbx[cx].iter() {
                                let f = flat([kx, ky, kz]);
                                for &j in &members[count[f]..count[f + 1]] {
                                    let j = j as usize;
                                    if j <= i {
                                        continue;
                                    }
                                    let d = geo.separation(x[i], x[j]);
                                    let rc = r[i] + r[j] + skin;
                                    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc {
                                        seconds.push(j as u32);
                                    }
                                }
                            }
                        }
                    }
                    seconds[begin..].sort_unstable();
                    lens.push((seconds.len() - begin) as u32);
                }
                (lens, seconds)
            })
            .collect();
        let total: usize = parts.iter().map(|p| p.1.len()).sum();
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        let mut first = Vec::with_capacity(total);
        let mut second = Vec::with_capacity(total);
        for (lens, seconds) in &parts {
            second.extend_from_slice(seconds);
            for &l in lens {
                first.extend(std::iter::repeat_n((start.len() - 1) as u32, l as usize));
                start.push(first.len());
            }
        }
        let (rstart, rpairs) = group_by_key(&second, n);
        PairList {
            start,
            first,
            second,
            rstart,
            rpairs,
        }
    }

    /// Histories of `self`'s pairs taken from `old` (zero for new pairs): a merge of
    /// each grain's sorted rows, grains in parallel tasks.
    pub fn carry(&self, old: &PairList, old_hist: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut hist = vec![[0.0; 3]; self.len()];
        let n = self.start.len().saturating_sub(1);
        let rows = n.min(old.start.len().saturating_sub(1));
        let chunk = super::task_len(n);
        // Task k fills the pairs of grains k·chunk .. (k+1)·chunk: one contiguous run.
        let mut runs = Vec::with_capacity(n.div_ceil(chunk));
        let mut rest: &mut [[f64; 3]] = &mut hist;
        for k in 0..n.div_ceil(chunk) {
            let size = self.start[((k + 1) * chunk).min(n)] - self.start[k * chunk];
            let (run, tail) = std::mem::take(&mut rest).split_at_mut(size);
            runs.push(run);
            rest = tail;
        }
        runs.into_par_iter().enumerate().for_each(|(k, run)| {
            let base = self.start[k * chunk];
            for i in k * chunk..((k + 1) * chunk).min(rows) {
                let (mut a, ae) = (old.start[i], old.start[i + 1]);
                let row = self.start[i]..self.start[i + 1];
                let out = &mut run[row.start - base..row.end - base];
                for (h, &j) in out.iter_mut().zip(&self.second[row]) {
                    while a < ae && old.second[a] < j {
                        a += 1;
                    }
                    if a < ae && old.second[a] == j {
                        *h = old_hist[a];
                    }
                }
            }
        });
        hist
    }
}

/// A counting sort: the indices of `keys` (each < `nkeys`) grouped by key, in
/// increasing order within a group; group k is `members[starts[k]..starts[k+1]]`.
fn group_by_key(keys: &[u32], nkeys: usize) -> (Vec<usize>, Vec<u32>) {
    let mut starts = vec![0usize; nkeys + 1];
    for &k in keys {
        starts[k as usize + 1] += 1;
    }
    for k in 0..nkeys {
        starts[k + 1] += starts[k];
    }
    let mut fill = starts.clone();
    let mut members = vec![0u32; keys.len()];
    for (i, &k) in keys.iter().enumerate() {
        members[fill[k as usize]] = i as u32;
        fill[k as usize] += 1;
    }
    (starts, members)
}

/// For each cell index along an axis of `nc` cells, its distinct neighbours (itself
/// and the cells on either side; wrapped when periodic).
fn axis_neighbours(nc: usize, wrap: bool) -> Vec<Vec<usize>> {
    (0..nc as i64)
        .map(|c| {
            let mut v = Vec::with_capacity(3);
            for k in [c - 1, c, c + 1] {
                let k = if wrap {
                    k.rem_euclid(nc as i64)
                } else if k < 0 || k >= nc as i64 {
                    continue;
                } else {
                    k
                };
                if !v.contains(&(k as usize)) {
                    v.push(k as usize);
                }
            }
            v
        })
        .collect()
}
