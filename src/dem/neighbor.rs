//! Verlet pair lists with a skin, built from a cell list.
//!
//! Pairs (i, j), i < j, with |x_i − x_j| < r_i + r_j + skin are stored grouped by i
//! and sorted by j (CSR), together with the reverse incidence (the pairs in which a
//! grain is the second member), so forces can be gathered per grain in a fixed order:
//! the result does not depend on the thread count. Tangential histories are carried
//! from the old list to the new one by a merge of the sorted rows.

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
    /// Row starts: pairs of grain i are `start[i]..start[i+1]`.
    pub start: Vec<usize>,
    /// First member of each pair.
    pub first: Vec<u32>,
    /// Second member of each pair (sorted within a row).
    pub second: Vec<u32>,
    /// Reverse row starts: pairs in which grain j is second are
    /// `rpairs[rstart[j]..rstart[j+1]]`.
    pub rstart: Vec<usize>,
    /// Pair indices, grouped by second member.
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
        let mut count = vec![0usize; ncell + 1];
        let cells: Vec<[usize; 3]> = x.iter().map(cell_of).collect();
        for c in &cells {
            count[flat(*c) + 1] += 1;
        }
        for k in 0..ncell {
            count[k + 1] += count[k];
        }
        let mut fill = count.clone();
        let mut members = vec![0u32; n];
        for (i, c) in cells.iter().enumerate() {
            let f = flat(*c);
            members[fill[f]] = i as u32;
            fill[f] += 1;
        }
        let neighbours = |c: usize, nc: usize, wrap: bool| -> Vec<usize> {
            let mut v: Vec<usize> = Vec::with_capacity(3);
            for d in [-1i64, 0, 1] {
                let k = c as i64 + d;
                let k = if wrap {
                    k.rem_euclid(nc as i64)
                } else if k < 0 || k >= nc as i64 {
                    continue;
                } else {
                    k
                };
                let k = k as usize;
                if !v.contains(&k) {
                    v.push(k);
                }
            }
            v
        };
        let rows: Vec<Vec<u32>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let c = cells[i];
                let mut row = Vec::new();
                for &cz in &neighbours(c[2], ncz, false) {
                    for &cy in &neighbours(c[1], ncy, geo.periodic) {
                        for &cx in &neighbours(c[0], ncx, geo.periodic) {
                            let f = flat([cx, cy, cz]);
                            for &j in &members[count[f]..count[f + 1]] {
                                let j = j as usize;
                                if j <= i {
                                    continue;
                                }
                                let d = geo.separation(x[i], x[j]);
                                let rc = r[i] + r[j] + skin;
                                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc {
                                    row.push(j as u32);
                                }
                            }
                        }
                    }
                }
                row.sort_unstable();
                row
            })
            .collect();
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        let total: usize = rows.iter().map(Vec::len).sum();
        let mut first = Vec::with_capacity(total);
        let mut second = Vec::with_capacity(total);
        for (i, row) in rows.iter().enumerate() {
            first.extend(std::iter::repeat_n(i as u32, row.len()));
            second.extend_from_slice(row);
            start.push(second.len());
        }
        let mut rstart = vec![0usize; n + 1];
        for &j in &second {
            rstart[j as usize + 1] += 1;
        }
        for k in 0..n {
            rstart[k + 1] += rstart[k];
        }
        let mut rfill = rstart.clone();
        let mut rpairs = vec![0u32; total];
        for (p, &j) in second.iter().enumerate() {
            rpairs[rfill[j as usize]] = p as u32;
            rfill[j as usize] += 1;
        }
        PairList {
            start,
            first,
            second,
            rstart,
            rpairs,
        }
    }

    /// Histories of `self`'s pairs taken from `old` (zero for new pairs).
    pub fn carry(&self, old: &PairList, old_hist: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut hist = vec![[0.0; 3]; self.len()];
        let rows = self.start.len().saturating_sub(1);
        for i in 0..rows.min(old.start.len().saturating_sub(1)) {
            let (mut a, ae) = (old.start[i], old.start[i + 1]);
            let row = self.start[i]..self.start[i + 1];
            for (h, &j) in hist[row.clone()].iter_mut().zip(&self.second[row]) {
                while a < ae && old.second[a] < j {
                    a += 1;
                }
                if a < ae && old.second[a] == j {
                    *h = old_hist[a];
                }
            }
        }
        hist
    }
}
