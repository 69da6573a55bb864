//! One step of velocity Verlet and the Verlet-list builds it triggers, with the sort
//! of the grains by cell that keeps the memory order local.

use super::contact::dot;
use super::forces::Gather;
use super::neighbor::{Cells, PairList};
use super::DemError;
use super::Sides;
use super::{task_len, Bed, Layout};
use rayon::prelude::*;
use std::time::Instant;

/// x brought into [0, L) when it is within one box side of it (cheaper than fmod).
#[inline(always)]
fn wrap_into(x: f64, l: f64) -> f64 {
    if x >= l {
        x - l
    } else if x < 0.0 {
        let y = x + l;
        // x = −tiny rounds to y = L: keep the interval half-open.
        if y >= l {
            0.0
        } else {
            y
        }
    } else {
        x
    }
}

/// Displacements since the last list build, summarized: their bounding box, the two
/// largest squared distances from a common shift c, and their sum (not finite after
/// a blow-up). Merging is exact and order-independent.
#[derive(Debug, Clone, Copy)]
struct Reach {
    lo: [f64; 3],
    hi: [f64; 3],
    top: [f64; 2],
    sum: f64,
}

impl Reach {
    const EMPTY: Reach = Reach {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
        top: [0.0; 2],
        sum: 0.0,
    };

    /// Add one displacement d, measured against the shift c; returns |d − c|².
    #[inline(always)]
    fn add(&mut self, d: [f64; 3], c: [f64; 3]) -> f64 {
        for ((lo, hi), &dk) in self.lo.iter_mut().zip(&mut self.hi).zip(&d) {
            if dk < *lo {
                *lo = dk;
            }
            if dk > *hi {
                *hi = dk;
            }
        }
        let e = [d[0] - c[0], d[1] - c[1], d[2] - c[2]];
        let e2 = dot(e, e);
        self.sum += e2;
        if e2 > self.top[1] {
            if e2 > self.top[0] {
                self.top = [e2, self.top[0]];
            } else {
                self.top[1] = e2;
            }
        }
        e2
    }

    fn merge(self, b: &Reach) -> Reach {
        let mut lo = self.lo;
        let mut hi = self.hi;
        for k in 0..3 {
            lo[k] = lo[k].min(b.lo[k]);
            hi[k] = hi[k].max(b.hi[k]);
        }
        let (x, y) = if self.top[0] >= b.top[0] {
            (self.top, b.top)
        } else {
            (b.top, self.top)
        };
        Reach {
            lo,
            hi,
            top: [x[0], x[1].max(y[0])],
            sum: self.sum + b.sum,
        }
    }
}

/// The centre of a box (zero for an empty or non-finite one).
fn midrange(lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
    let c = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    if c.iter().all(|v| v.is_finite()) {
        c
    } else {
        [0.0; 3]
    }
}

/// Under [`Layout::SortedByCell`] the grains are sorted by cell at every SORT_EVERY-th
/// list build: between two builds a grain moves by at most the skin, so the order of
/// the last sort stays local for a few builds, and each sort moves every per-grain
/// array (about a tenth of a build's cost).
pub(super) const SORT_EVERY: u32 = 2;

/// Relative margin on the skin and the contact distance in the check of a list the
/// displacements may have outgrown (rounding aside, the bounds are exact).
const HOT_MARGIN: f64 = 1e-9;

/// The list is rebuilt without a check once more than one grain in HOT_SHARE is hot (the
/// check's cost grows with them).
const HOT_SHARE: usize = 16;

impl Bed {
    /// Advance one step of velocity Verlet: half kick and drift, pair forces, the
    /// per-grain sums and the second half kick.
    ///
    /// The list may lack a pair once two grains may have approached by more than the
    /// skin since the last build. Pairs only care about relative displacements, so for
    /// any common shift c, |Δᵢ − Δⱼ| ≤ |Δᵢ − c| + |Δⱼ − c| ≤ D₁ + D₂, the two largest
    /// |Δᵢ − c|; c is the midrange of the previous step's displacements, so a layer
    /// thrown up by the plate does not count. Once D₁ + D₂ reaches the skin, the few
    /// grains with D ≥ skin/2 (every possibly missing pair has one) are checked against
    /// the grains near them (`Bed::lacks_pair`): the list is rebuilt only when a pair
    /// touches that it does not hold, when D₁ reaches the skin, or when more than one
    /// grain in `HOT_SHARE` (16) is hot. In steady flight the hottest grains set D₁ + D₂, and
    /// this keeps a list about twice as long. The forces never depend on when the list
    /// is rebuilt, only the cost does.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.run(|_| false)
    }

    /// Take steps while `more(t)` holds after a step (drive time t; at least one step).
    /// Equal to calling [`Bed::step`] as often, to the last bit: between two steps
    /// the grain sweep that ends one step (sums, second half kick) also begins the next
    /// (first half kick, drift), so the forces need not be stored and every grain is
    /// read once per step fewer.
    pub fn run(&mut self, mut more: impl FnMut(f64) -> bool) -> Result<(), DemError> {
        self.sweep::<false>()?;
        loop {
            self.pair_forces();
            if more(self.time) {
                self.sweep::<true>()?;
            } else {
                let t = Instant::now();
                self.finish_forces(true);
                self.cost.grain_sweeps += t.elapsed().as_secs_f64();
                return Ok(());
            }
        }
    }

    /// One sweep over the grains: with `GATHER`, the per-grain force sums of the pair
    /// slots and walls and the second half kick of the step they end; then the first
    /// half kick of the next step (from the stored forces without `GATHER`), the drift
    /// and the displacement check; the clock advances, and the list is rebuilt when
    /// the check asks.
    fn sweep<const GATHER: bool>(&mut self) -> Result<(), DemError> {
        let started = Instant::now();
        let dt = self.params.dt;
        let geo = self.params.geometry();
        let (lx, ly, periodic) = (geo.lx, geo.ly, geo.periodic);
        let c = self.shift;
        let len = task_len(self.len());
        let (zp, vp) = (self.plate_z(), self.plate_v());
        let g = Gather::new(
            self.params,
            self.plate_mu,
            zp,
            vp,
            &self.r,
            &self.m,
            &self.pairs,
            &self.slots,
            &self.touching,
        );
        let (f, tq, kick, x0) = (&self.f, &self.tq, &self.kick, &self.x_at_build);
        // A bed read from a snapshot carries the first half kick in its velocities.
        let skip_kick = !GATHER && self.pre_kicked;
        // Grains displaced by half the skin or more from the common motion: every pair
        // the list may lack has one of them (D_i + D_j ≥ skin).
        let hot2 = (0.5 * self.params.skin * (1.0 - HOT_MARGIN)).powi(2);
        // Plain loops over chunks keep the accumulators in registers.
        let parts: Vec<(Reach, Vec<u32>)> = self
            .x
            .par_chunks_mut(len)
            .zip(self.v.par_chunks_mut(len).zip(self.w.par_chunks_mut(len)))
            .zip(
                self.plate_hist
                    .par_chunks_mut(len)
                    .zip(self.side_hist.par_chunks_mut(len)),
            )
            .enumerate()
            .map(|(k, ((xs, (vs, ws)), (phs, shs)))| {
                let o = k * len;
                let mut acc = Reach::EMPTY;
                let mut hot = Vec::new();
                for q in 0..xs.len() {
                    let (i, [a, b]) = (o + q, kick[o + q]);
                    let (xi, vi, wi) = (&mut xs[q], &mut vs[q], &mut ws[q]);
                    let (fi, ti) = if GATHER {
                        let (fi, ti) = g.force(i, *xi, *vi, *wi, &mut phs[q], &mut shs[q]);
                        for k in 0..3 {
                            vi[k] += a * fi[k];
                            wi[k] += b * ti[k];
                        }
                        (fi, ti)
                    } else {
                        (f[i], tq[i])
                    };
                    if !skip_kick {
                        for k in 0..3 {
                            vi[k] += a * fi[k];
                            wi[k] += b * ti[k];
                        }
                    }
                    for k in 0..3 {
                        xi[k] += dt * vi[k];
                    }
                    if periodic {
                        // A grain moves far less than a box side per step: one wrap.
                        xi[0] = wrap_into(xi[0], lx);
                        xi[1] = wrap_into(xi[1], ly);
                    }
                    if acc.add(geo.separation(*xi, x0[i]), c) >= hot2 {
                        hot.push(i as u32);
                    }
                }
                (acc, hot)
            })
            .collect();
        let Reach { lo, hi, top, sum } = parts.iter().fold(Reach::EMPTY, |a, b| a.merge(&b.0));
        self.pre_kicked = false;
        self.time += dt;
        self.steps += 1;
        self.shift = midrange(lo, hi);
        let reach = top[0].sqrt() + top[1].sqrt();
        let t = Instant::now();
        self.cost.grain_sweeps += (t - started).as_secs_f64();
        // A non-finite displacement (a blow-up) also rebuilds, and the check below
        // reports it. D₁ + D₂ ≥ skin says a pair may be missing; whether one is, is
        // checked on the hot grains while few are hot and none has moved a skin.
        let (skin, few) = (self.params.skin, self.len() / HOT_SHARE);
        let hot: Vec<u32> = parts.into_iter().flat_map(|p| p.1).collect();
        let must = !sum.is_finite() || top[0].sqrt() >= skin || hot.len() > few;
        if reach >= skin && !must {
            self.cost.checks += 1;
        }
        let rebuild = must || (reach >= skin && self.lacks_pair(&hot, c));
        self.cost.list_build += t.elapsed().as_secs_f64();
        let t = Instant::now();
        if rebuild {
            let vmax = self
                .v
                .par_iter()
                .with_min_len(len)
                .map(|v| {
                    let s = dot(*v, *v);
                    // NaN counts as infinitely fast (max would skip it).
                    if s.is_nan() {
                        f64::INFINITY
                    } else {
                        s
                    }
                })
                .reduce(|| 0.0, f64::max)
                .sqrt();
            let limit = 1e3 * (self.params.grain.kn).sqrt().max(1.0);
            if !(vmax.is_finite() && vmax < limit) {
                return Err(DemError::Unstable(self.time, limit));
            }
            self.rebuild();
            self.cost.list_build += t.elapsed().as_secs_f64();
        }
        Ok(())
    }

    /// Whether a pair of grains touches now that the list does not hold: checked on the
    /// hot grains `hot` (memory indices; every grain displaced by at least half the skin
    /// from the common motion c since the build), each against the grains of the build's
    /// cells around x_i − c (while every displacement D = |Δ − c| is below the skin, a
    /// touching grain j lies within a cell width of it there: |x_i − c − x_j⁰| ≤ |x_i −
    /// x_j| + D_j < r_i + r_j + skin). A pair with D_i + D_j below the skin that touches
    /// is listed (its separation at the build was below r_i + r_j + skin), so only the
    /// others are looked up.
    fn lacks_pair(&self, hot: &[u32], c: [f64; 3]) -> bool {
        let geo = self.params.geometry();
        let skin = self.params.skin;
        let disp = |k: usize| {
            let d = geo.separation(self.x[k], self.x_at_build[k]);
            let e = [d[0] - c[0], d[1] - c[1], d[2] - c[2]];
            dot(e, e).sqrt()
        };
        hot.par_iter().any(|&i| {
            let i = i as usize;
            let (xi, ri, idi, di) = (self.x[i], self.r[i], self.id[i], disp(i));
            let q = [xi[0] - c[0], xi[1] - c[1], xi[2] - c[2]];
            let mut lacks = false;
            self.cells.around(&geo, q, |j| {
                let j = j as usize;
                if lacks || j == i {
                    return;
                }
                let d = geo.separation(xi, self.x[j]);
                let rs = ri + self.r[j] + HOT_MARGIN;
                if dot(d, d) >= rs * rs || di + disp(j) < skin * (1.0 - HOT_MARGIN) {
                    return;
                }
                lacks = !self.pairs.lists(i, idi, j, self.id[j]);
            });
            lacks
        })
    }

    /// Build the Verlet list from the current positions (sorting the grains by cell
    /// first when the layout asks for it: every [`SORT_EVERY`]-th build) and carry the
    /// contact histories over.
    pub(super) fn rebuild(&mut self) {
        let geo = self.params.geometry();
        let cells = Cells::new(&geo, &self.x, &self.r, self.params.skin, &self.pos);
        let sort = self.layout == Layout::SortedByCell && self.unsorted_builds + 1 >= SORT_EVERY;
        let (cells, moved) = if sort {
            let order = cells.order().to_vec();
            // The positions of the last build are replaced below.
            self.reorder(&order, false);
            self.unsorted_builds = 0;
            (cells.sorted(), Some(order))
        } else {
            self.unsorted_builds += 1;
            (cells, None)
        };
        let new = PairList::build_in(&geo, &cells, &self.x, &self.r, &self.id);
        self.cells = cells;
        self.hist = new.carry(&self.pairs, &self.hist, moved.as_deref());
        self.pairs = new;
        self.slots.resize(self.pairs.len(), [0.0; 6]);
        self.fresh_flags();
        self.x_at_build.clone_from(&self.x);
        self.shift = [0.0; 3];
        self.cost.builds += 1;
    }

    /// Sort the grains by cell at the next list build (under [`Layout::SortedByCell`]),
    /// whatever the count since the last sort: a bed just made, read or re-laid out.
    pub(super) fn sort_at_next_build(&mut self) {
        self.unsorted_builds = SORT_EVERY;
    }

    /// Move every per-grain array into `order`: new memory index k holds the grain at
    /// old index `order[k]`; the positions of the last build only `with_build` (they
    /// are about to be replaced otherwise). The pair list is stale afterwards (memory
    /// indices).
    pub(super) fn reorder(&mut self, order: &[u32], with_build: bool) {
        fn apply<T: Copy + Send + Sync>(a: &mut Vec<T>, order: &[u32]) {
            let mut out = Vec::new();
            order
                .par_iter()
                .with_min_len(task_len(order.len()))
                .map(|&i| a[i as usize])
                .collect_into_vec(&mut out);
            *a = out;
        }
        apply(&mut self.id, order);
        apply(&mut self.x, order);
        apply(&mut self.v, order);
        apply(&mut self.w, order);
        apply(&mut self.r, order);
        apply(&mut self.m, order);
        apply(&mut self.f, order);
        apply(&mut self.tq, order);
        apply(&mut self.kick, order);
        apply(&mut self.plate_hist, order);
        // With periodic sides the side-wall histories are all zero: any order is theirs.
        if self.params.sides == Sides::Walls {
            apply(&mut self.side_hist, order);
        }
        if with_build {
            apply(&mut self.x_at_build, order);
        }
        for (k, &i) in self.id.iter().enumerate() {
            self.pos[i as usize] = k as u32;
        }
    }

    /// Rebuild the pair list at the positions of the last build after a [`reorder`]
    /// by `order` (`None`: the memory order did not change), histories carried.
    ///
    /// [`reorder`]: Bed::reorder
    pub(super) fn relist(&mut self, order: Option<&[u32]>) {
        let geo = self.params.geometry();
        let cells = Cells::new(&geo, &self.x_at_build, &self.r, self.params.skin, &self.pos);
        let new = PairList::build_in(&geo, &cells, &self.x_at_build, &self.r, &self.id);
        self.cells = cells;
        self.hist = new.carry(&self.pairs, &self.hist, order);
        self.pairs = new;
        self.slots.resize(self.pairs.len(), [0.0; 6]);
        self.fresh_flags();
    }

    /// The touching flags of a new list: all set (a pair's history is then read at the
    /// next pair sweep, which writes every flag before any is read for a force sum).
    fn fresh_flags(&mut self) {
        self.touching.clear();
        self.touching.resize(self.pairs.len(), true);
    }
}
