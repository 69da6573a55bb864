//! The forces of one step: every pair's force into its own slot (a parallel sweep
//! over pairs), then each grain's sum of its slots in the order of its partners' ids,
//! plus gravity, the plate and the side walls (a parallel sweep over grains).

use super::contact::{self, cross, dot, History, Law};
use super::neighbor::{Geometry, PairList};
use super::Sides;
use super::{task_len, Bed, Params};
use rayon::prelude::*;
use std::time::Instant;

/// What the per-grain sum of sweep 2 reads, borrowed for one sweep: the parameters,
/// the plate now, the pair list and its slots, the radii and masses.
pub(super) struct Gather<'a> {
    p: Params,
    zp: f64,
    vp: f64,
    walls: bool,
    plate: Law,
    side: Law,
    r: &'a [f64],
    m: &'a [f64],
    pairs: &'a PairList,
    slots: &'a [[f64; 6]],
    touching: &'a [bool],
}

impl<'a> Gather<'a> {
    /// The context for plate height `zp` and speed `vp` (from the system's own arrays,
    /// borrowed field by field so that the sweep may write the others).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        p: Params,
        plate_mu: f64,
        zp: f64,
        vp: f64,
        r: &'a [f64],
        m: &'a [f64],
        pairs: &'a PairList,
        slots: &'a [[f64; 6]],
        touching: &'a [bool],
    ) -> Gather<'a> {
        Gather {
            p,
            zp,
            vp,
            walls: p.sides == Sides::Walls,
            plate: Law {
                mu: plate_mu,
                ..p.plate
            },
            side: Law {
                mu: p.grain.mu,
                ..p.plate
            },
            r,
            m,
            pairs,
            slots,
            touching,
        }
    }

    /// The force on grain i (position `xi`, velocity `vi`, spin `wi`) and its torque:
    /// from gravity on, the slots of its row (partners of larger id, by id), minus
    /// those of its pairs with partners of smaller id (by id), then the plate and the
    /// side walls; the torque per unit radius times r_i.
    #[inline(always)]
    pub(super) fn force(
        &self,
        i: usize,
        xi: [f64; 3],
        vi: [f64; 3],
        wi: [f64; 3],
        ph: &mut History,
        sh: &mut [History; 4],
    ) -> ([f64; 3], [f64; 3]) {
        let (p, pairs, slots, touching) = (self.p, self.pairs, self.slots, self.touching);
        let (ri, mi) = (self.r[i], self.m[i]);
        let mut fi = [0.0, 0.0, -p.gravity * mi];
        // Torque per unit radius: every contact's torque is −r_i n × F_t. A pair apart
        // adds nothing, and its slot (not written this step) is not read: the sums
        // never hold −0.0, so leaving out a +0.0 term changes no bit.
        let mut ti = [0.0; 3];
        let row = pairs.start[i]..pairs.start[i + 1];
        for (s, _) in slots[row.clone()]
            .iter()
            .zip(&touching[row])
            .filter(|t| *t.1)
        {
            for c in 0..3 {
                fi[c] += s[c];
                ti[c] += s[3 + c];
            }
        }
        for &pj in pairs.reverse(i) {
            if !touching[pj as usize] {
                continue;
            }
            let s = &slots[pj as usize];
            for c in 0..3 {
                fi[c] -= s[c];
                ti[c] += s[3 + c];
            }
        }
        let mut wall = |h: &mut History, normal, gap, vw, law: &Law| {
            if gap >= ri {
                // No contact: a cleared history stays untouched (no store).
                if *h != [0.0; 4] {
                    *h = [0.0; 4];
                }
                return;
            }
            if let Some((fc, tc)) = wall_force(law, p, ri, mi, vi, wi, h, normal, gap, vw) {
                for c in 0..3 {
                    fi[c] += fc[c];
                    ti[c] += tc[c];
                }
            }
        };
        wall(ph, [0.0, 0.0, 1.0], xi[2] - self.zp, self.vp, &self.plate);
        if self.walls {
            let side = self.side;
            wall(&mut sh[0], [1.0, 0.0, 0.0], xi[0], 0.0, &side);
            wall(&mut sh[1], [-1.0, 0.0, 0.0], p.lx - xi[0], 0.0, &side);
            wall(&mut sh[2], [0.0, 1.0, 0.0], xi[1], 0.0, &side);
            wall(&mut sh[3], [0.0, -1.0, 0.0], p.ly - xi[1], 0.0, &side);
        }
        (fi, [ri * ti[0], ri * ti[1], ri * ti[2]])
    }
}

impl Bed {
    /// Sweep 1: every pair's force into its slot.
    pub(super) fn pair_forces(&mut self) {
        let started = Instant::now();
        let p = self.params;
        let geo = p.geometry();
        let Bed {
            x,
            v,
            w,
            r,
            m,
            pairs,
            hist,
            slots,
            touching,
            ..
        } = self;
        let (x, v, w, r, m, pairs) = (&*x, &*v, &*w, &*r, &*m, &*pairs);
        // Flat over pairs (short rows would cost a mispredicted loop exit each).
        let plen = task_len(pairs.len());
        hist.par_chunks_mut(plen)
            .zip(
                slots
                    .par_chunks_mut(plen)
                    .zip(touching.par_chunks_mut(plen)),
            )
            .enumerate()
            .for_each(|(k, (hs, (ss, ts)))| {
                let o = k * plen;
                for (q, ((h, slot), t)) in hs.iter_mut().zip(ss.iter_mut()).zip(ts).enumerate() {
                    let (i, j) = (pairs.first[o + q] as usize, pairs.second[o + q] as usize);
                    // A pair apart writes only its flag (most listed pairs are apart); its
                    // history is read only when it touched at the last sweep (else it is
                    // already clear).
                    *t = match pair_force(p, &geo, [x, v, w], r, m, i, j, h, *t) {
                        Some((fc, tc)) => {
                            *slot = [fc[0], fc[1], fc[2], tc[0], tc[1], tc[2]];
                            true
                        }
                        None => false,
                    };
                }
            });
        self.cost.pair_forces += started.elapsed().as_secs_f64();
    }

    /// Forces and torques on every grain (sweeps 1 and 2); with `kick`, the second
    /// half kick.
    pub(super) fn forces(&mut self, kick: bool) {
        self.pair_forces();
        let t = Instant::now();
        self.finish_forces(kick);
        self.cost.grain_sweeps += t.elapsed().as_secs_f64();
    }

    /// Sweep 2: each grain's force and torque stored, and with `kick` the half kick.
    pub(super) fn finish_forces(&mut self, kick: bool) {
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
        let (x, half) = (&self.x, &self.kick);
        self.f
            .par_chunks_mut(len)
            .zip(self.tq.par_chunks_mut(len))
            .zip(
                self.plate_hist
                    .par_chunks_mut(len)
                    .zip(self.side_hist.par_chunks_mut(len)),
            )
            .zip(self.v.par_chunks_mut(len).zip(self.w.par_chunks_mut(len)))
            .enumerate()
            .for_each(|(k, (((fs, ts), (phs, shs)), (vs, ws)))| {
                for q in 0..fs.len() {
                    let i = k * len + q;
                    let (fi, ti) = g.force(i, x[i], vs[q], ws[q], &mut phs[q], &mut shs[q]);
                    fs[q] = fi;
                    ts[q] = ti;
                    if kick {
                        let [a, b] = half[i];
                        for c in 0..3 {
                            vs[q][c] += a * fi[c];
                            ws[q][c] += b * ti[c];
                        }
                    }
                }
            });
    }
}

/// The force on grain i from grain j and the torque on i per unit radius (−n × F_t),
/// or `None` when they do not touch (the history `h` is then cleared; `touched`: the pair
/// touched at the last sweep, or may have — a pair that did not has a clear history).
///
/// The force on j is exactly minus this one (Newton's third law), and the torque on j
/// per unit radius is the same.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_force(
    p: Params,
    geo: &Geometry,
    [x, v, w]: [&[[f64; 3]]; 3],
    r: &[f64],
    m: &[f64],
    i: usize,
    j: usize,
    h: &mut History,
    touched: bool,
) -> Option<([f64; 3], [f64; 3])> {
    let d = geo.separation(x[i], x[j]);
    let rsq = dot(d, d);
    let (ri, rj) = (r[i], r[j]);
    let rs = ri + rj;
    if rsq >= rs * rs {
        // Most listed pairs do not touch: the history of a pair that did not touch at
        // the last sweep is clear already (it is neither read nor stored); that of one
        // that did is cleared.
        if touched {
            *h = [0.0; 4];
        }
        return None;
    }
    let dist = rsq.sqrt();
    let inv = 1.0 / dist;
    let n = [d[0] * inv, d[1] * inv, d[2] * inv];
    let (wi, wj) = (w[i], w[j]);
    let wsum = [
        ri * wi[0] + rj * wj[0],
        ri * wi[1] + rj * wj[1],
        ri * wi[2] + rj * wj[2],
    ];
    let nw = cross(n, wsum);
    let (vi, vj) = (v[i], v[j]);
    let vrel = [
        vi[0] - vj[0] + nw[0],
        vi[1] - vj[1] + nw[1],
        vi[2] - vj[2] + nw[2],
    ];
    let (mi, mj) = (m[i], m[j]);
    let delta = rs - dist;
    let touch = contact::Touch {
        n,
        delta,
        vrel,
        meff: mi * mj / (mi + mj),
        scale: p.contact.scale(delta * (ri * rj) / rs),
    };
    let (f, ft) = contact::force(&p.grain, &touch, h, p.dt);
    let t = cross(n, ft);
    Some((f, [-t[0], -t[1], -t[2]]))
}

/// The force of a flat wall on a grain (radius r, mass m, velocity v, spin w) and its
/// torque per unit radius, or `None` without contact (history cleared). `normal`
/// points into the box, `gap` is the distance of the centre from the wall, `vw` the
/// wall's speed along its normal.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn wall_force(
    law: &Law,
    p: Params,
    r: f64,
    m: f64,
    v: [f64; 3],
    w: [f64; 3],
    h: &mut History,
    normal: [f64; 3],
    gap: f64,
    vw: f64,
) -> Option<([f64; 3], [f64; 3])> {
    let delta = r - gap;
    if delta <= 0.0 {
        *h = [0.0; 4];
        return None;
    }
    let nw = cross(normal, [r * w[0], r * w[1], r * w[2]]);
    let vrel = [
        v[0] - vw * normal[0] + nw[0],
        v[1] - vw * normal[1] + nw[1],
        v[2] - vw * normal[2] + nw[2],
    ];
    let touch = contact::Touch {
        n: normal,
        delta,
        vrel,
        meff: m,
        scale: p.contact.scale(delta * r),
    };
    let (f, ft) = contact::force(law, &touch, h, p.dt);
    let t = cross(normal, ft);
    Some((f, [-t[0], -t[1], -t[2]]))
}
