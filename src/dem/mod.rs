//! Soft-sphere DEM of a vertically vibrated granular layer (tier 4).
//!
//! Internal units: the mean grain diameter d, gravity g, time √(d/g); the mass unit is
//! the mass m of a grain of diameter d, so a grain of diameter dᵢ has mass (dᵢ/d)³ and
//! moment of inertia I = m dᵢ²/10. The plate is the plane z = z_p(t) = A sin(ω t) with
//! Γ = A ω²; the sides are periodic or flat walls. Contacts follow [`contact`]
//! (spring-dashpot with Cundall–Strack friction, LAMMPS's `gran/hooke/history`), pairs
//! come from [`neighbor`]'s Verlet lists with a skin, and the integrator is velocity
//! Verlet for translation and rotation (LAMMPS's `fix nve/sphere`): half kick, drift,
//! forces at the half-step velocities, half kick.
//!
//! Data are struct-of-arrays (one array per quantity). Forces take two parallel
//! sweeps: every pair's force into its own slot, then each grain sums the slots of its
//! pairs in a fixed order. The result is bit-identical for any thread count.

pub mod camera;
pub mod checkpoint;
pub mod contact;
pub mod driver;
pub mod lammps;
pub mod neighbor;
pub mod scene;

use contact::{cross, dot, Law};
use neighbor::{Geometry, PairList};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use scene::Sides;
use std::f64::consts::PI;

/// Smallest number of grains (or pairs) a parallel task takes: below it loops run on
/// one thread (the split would cost more than it saves).
const MIN_LEN: usize = 512;

/// Items per parallel task for `n` items: about four tasks per thread (balanced on
/// any thread count), never fewer than [`MIN_LEN`]. The split only decides who
/// computes what; every result is the same for any split.
pub(crate) fn task_len(n: usize) -> usize {
    n.div_ceil(4 * rayon::current_num_threads()).max(MIN_LEN)
}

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

    /// Add one displacement d, measured against the shift c.
    #[inline(always)]
    fn add(&mut self, d: [f64; 3], c: [f64; 3]) {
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

/// Parameters of a run, in internal units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Box side in x (d).
    pub lx: f64,
    /// Box side in y (d).
    pub ly: f64,
    /// Periodic sides or walls.
    pub sides: Sides,
    /// Grain–grain law (γ_n set at m_eff = 1/2).
    pub grain: Law,
    /// Grain–plate law (γ_n set at m_eff = 1); side walls use it with the grain μ.
    pub plate: Law,
    /// Hertzian scaling of the contact laws.
    pub hertz: bool,
    /// Plate amplitude A (d).
    pub amplitude: f64,
    /// Plate angular frequency ω (1/√(d/g)).
    pub omega: f64,
    /// Gravity (1 in these units; 0 for a gas without weight).
    pub gravity: f64,
    /// Time step.
    pub dt: f64,
    /// Verlet-list skin (d).
    pub skin: f64,
}

impl Params {
    /// Plate height z_p(t) = A sin(ω t).
    pub fn plate_z(&self, t: f64) -> f64 {
        self.amplitude * (self.omega * t).sin()
    }
    /// Plate velocity.
    pub fn plate_v(&self, t: f64) -> f64 {
        self.amplitude * self.omega * (self.omega * t).cos()
    }
    fn geometry(&self) -> Geometry {
        Geometry {
            lx: self.lx,
            ly: self.ly,
            periodic: self.sides == Sides::Periodic,
        }
    }
}

/// Why a DEM state cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// Two grains overlap by more than the tolerated fraction at the start.
    #[error("grains {0} and {1} overlap by {2:.3} d at the start: separate them (overlap must stay below 0.05 d)")]
    Overlap(usize, usize, f64),
    /// A grain is outside the box or below the plate.
    #[error("grain {0} at ({1:.3}, {2:.3}, {3:.3}) d is outside the box [0, {4}) x [0, {5}) above the plate: move it inside")]
    OutOfBox(usize, f64, f64, f64, f64, f64),
    /// A value is not finite or not positive.
    #[error("{0}")]
    Invalid(String),
    /// The integration blew up.
    #[error("the DEM became unstable at t = {0:.4} √(d/g) (grain speeds above {1:.1e} √(gd)): lower dem.run.step or dem.grains.stiffness")]
    Unstable(f64, f64),
}

/// The state of the grains (struct of arrays).
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// Parameters.
    pub params: Params,
    /// Time since the drive started (negative while settling is not used: t only grows).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Positions (d); x, y in [0, L) for periodic sides.
    pub x: Vec<[f64; 3]>,
    /// Velocities (√(gd)).
    pub v: Vec<[f64; 3]>,
    /// Angular velocities (1/√(d/g)).
    pub w: Vec<[f64; 3]>,
    /// Radii (d).
    pub r: Vec<f64>,
    /// Masses (m).
    pub m: Vec<f64>,
    /// Plate friction now (the schedule changes it).
    pub plate_mu: f64,
    /// Drive on (false while settling: plate at rest at z = −A).
    pub driven: bool,
    f: Vec<[f64; 3]>,
    tq: Vec<[f64; 3]>,
    /// Half-step kick factors per grain: ½Δt/m and ½Δt/I (derived from m, r, Δt).
    kick: Vec<[f64; 2]>,
    pairs: PairList,
    hist: Vec<[f64; 3]>,
    /// Tangential history of each grain's plate contact.
    plate_hist: Vec<[f64; 3]>,
    /// Side-wall histories (x = 0, x = L, y = 0, y = L); zero with periodic sides.
    side_hist: Vec<[[f64; 3]; 4]>,
    x_at_build: Vec<[f64; 3]>,
    /// Common displacement since the last build (midrange of the last step's
    /// displacements; derived from x and x_at_build).
    shift: [f64; 3],
    /// Per pair: the force on the first grain and its torque per unit radius
    /// (overwritten every step before it is read).
    slots: Vec<[f64; 6]>,
}

/// Kinetic energies and momentum of the grains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Totals {
    /// Translational kinetic energy (m g d).
    pub kinetic: f64,
    /// Rotational kinetic energy.
    pub rotational: f64,
    /// Elastic energy in the normal springs (Hooke) of grain pairs.
    pub elastic: f64,
    /// Total momentum.
    pub momentum: [f64; 3],
    /// Centre-of-mass height (d).
    pub com_z: f64,
}

impl System {
    /// A system from positions, velocities and radii; checks the input.
    pub fn new(
        params: Params,
        x: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        r: Vec<f64>,
    ) -> Result<System, DemError> {
        let n = x.len();
        if v.len() != n || r.len() != n {
            return Err(DemError::Invalid(format!(
                "{n} positions but {} velocities and {} radii: give one of each per grain",
                v.len(),
                r.len()
            )));
        }
        let p = &params;
        for (name, val) in [
            ("box lx", p.lx),
            ("box ly", p.ly),
            ("stiffness", p.grain.kn),
            ("step", p.dt),
        ] {
            if !(val.is_finite() && val > 0.0) {
                return Err(DemError::Invalid(format!(
                    "{name} = {val} must be a finite number > 0"
                )));
            }
        }
        if !(p.grain.mu >= 0.0 && p.plate.mu >= 0.0) {
            return Err(DemError::Invalid(format!(
                "friction μ = {} (grains), {} (plate) must be >= 0",
                p.grain.mu, p.plate.mu
            )));
        }
        let mut x = x;
        for (i, (xi, &ri)) in x.iter_mut().zip(&r).enumerate() {
            if !(ri.is_finite() && ri > 0.0) || xi.iter().chain(&v[i]).any(|c| !c.is_finite()) {
                return Err(DemError::Invalid(format!(
                    "grain {i}: radius {ri}, position {xi:?}, velocity {:?} must be finite (radius > 0)",
                    v[i]
                )));
            }
            let inside = |c: f64, l: f64| (0.0..l).contains(&c);
            if p.sides == Sides::Periodic {
                xi[0] = xi[0].rem_euclid(p.lx);
                xi[1] = xi[1].rem_euclid(p.ly);
            }
            if !inside(xi[0], p.lx) || !inside(xi[1], p.ly) || xi[2] < -p.amplitude {
                return Err(DemError::OutOfBox(i, xi[0], xi[1], xi[2], p.lx, p.ly));
            }
        }
        let mut s = System {
            params,
            time: 0.0,
            steps: 0,
            w: vec![[0.0; 3]; n],
            m: r.iter().map(|&ri| (2.0 * ri).powi(3)).collect(),
            x,
            v,
            r,
            plate_mu: params.plate.mu,
            driven: true,
            f: vec![[0.0; 3]; n],
            tq: vec![[0.0; 3]; n],
            kick: Vec::new(),
            pairs: PairList::default(),
            hist: Vec::new(),
            plate_hist: vec![[0.0; 3]; n],
            side_hist: vec![[[0.0; 3]; 4]; n],
            x_at_build: Vec::new(),
            shift: [0.0; 3],
            slots: Vec::new(),
        };
        s.set_kick();
        s.rebuild();
        if let Some((i, j, overlap)) = s.contacts().find(|c| c.2 > 0.05) {
            return Err(DemError::Overlap(i, j, overlap));
        }
        s.forces(false);
        Ok(s)
    }

    /// Grains on a jittered grid above the plate, falling from rest: `n` grains of
    /// diameters uniform in (1 ± poly), seeded.
    pub fn poured(params: Params, n: usize, poly: f64, seed: u64) -> Result<System, DemError> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let dmax = 1.0 + poly;
        let pitch = dmax * 1.08;
        let nx = ((params.lx / pitch).floor() as usize).max(1);
        let ny = ((params.ly / pitch).floor() as usize).max(1);
        let (px, py) = (params.lx / nx as f64, params.ly / ny as f64);
        let jitter = 0.5 * (px.min(py) - dmax).max(0.0);
        let mut x = Vec::with_capacity(n);
        let mut r = Vec::with_capacity(n);
        let z0 = -params.amplitude + 0.5 * dmax + 0.05;
        // Grains of one column are consecutive in memory (neighbours stay close in cache).
        let mut slots: Vec<(usize, usize)> =
            (0..n).map(|k| (k % (nx * ny), k / (nx * ny))).collect();
        slots.sort_unstable();
        for &(cell, layer) in &slots {
            let (ix, iy) = (cell % nx, cell / nx);
            let mut jit = || (rng.random::<f64>() - 0.5) * 2.0 * jitter;
            let p = [
                (ix as f64 + 0.5) * px + jit(),
                (iy as f64 + 0.5) * py + jit(),
                z0 + layer as f64 * pitch,
            ];
            x.push(p);
            r.push(0.5 * (1.0 + poly * (2.0 * rng.random::<f64>() - 1.0)));
        }
        let v = (0..n)
            .map(|_| {
                let mut g = || (rng.random::<f64>() - 0.5) * 0.2;
                [g(), g(), g()]
            })
            .collect();
        System::new(params, x, v, r)
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// No grains.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Number of pairs in the Verlet list.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// The plate height now (−A while settling).
    pub fn plate_z(&self) -> f64 {
        if self.driven {
            self.params.plate_z(self.time)
        } else {
            -self.params.amplitude
        }
    }

    fn plate_v(&self) -> f64 {
        if self.driven {
            self.params.plate_v(self.time)
        } else {
            0.0
        }
    }

    /// The half-kick factors ½Δt/m and ½Δt/I, I = 2/5 m r².
    fn set_kick(&mut self) {
        let h = 0.5 * self.params.dt;
        self.kick = self
            .m
            .iter()
            .zip(&self.r)
            .map(|(&m, &r)| [h / m, h / (0.4 * m * r * r)])
            .collect();
    }

    fn rebuild(&mut self) {
        let geo = self.params.geometry();
        let new = PairList::build(&geo, &self.x, &self.r, self.params.skin);
        self.hist = new.carry(&self.pairs, &self.hist);
        self.pairs = new;
        self.slots.resize(self.pairs.len(), [0.0; 6]);
        self.x_at_build.clone_from(&self.x);
        self.shift = [0.0; 3];
    }

    /// Restore the derived state after the stored arrays were replaced: the kick
    /// factors, the pair list of `x_at_build` and the common displacement.
    fn restore_derived(&mut self) {
        self.set_kick();
        let geo = self.params.geometry();
        self.pairs = PairList::build(&geo, &self.x_at_build, &self.r, self.params.skin);
        self.slots = vec![[0.0; 6]; self.pairs.len()];
        let mut acc = Reach::EMPTY;
        for (a, b) in self.x.iter().zip(&self.x_at_build) {
            acc.add(geo.separation(*a, *b), [0.0; 3]);
        }
        self.shift = midrange(acc.lo, acc.hi);
    }

    /// Advance one step of velocity Verlet (three parallel sweeps: kick and drift,
    /// pair forces, gather and kick).
    ///
    /// The list is rebuilt when two grains may have approached by more than the skin
    /// since the last build. Pairs only care about relative displacements, so for any
    /// common shift c, |Δᵢ − Δⱼ| ≤ |Δᵢ − c| + |Δⱼ − c| ≤ D₁ + D₂, the two largest
    /// |Δᵢ − c|; the list is rebuilt when D₁ + D₂ reaches the skin. c is the midrange
    /// of the previous step's displacements, so a layer thrown up by the plate does not
    /// force rebuilds. The forces never depend on when the list is rebuilt, only the
    /// cost does.
    pub fn step(&mut self) -> Result<(), DemError> {
        let dt = self.params.dt;
        let geo = self.params.geometry();
        let (lx, ly, periodic) = (geo.lx, geo.ly, geo.periodic);
        let c = self.shift;
        let len = task_len(self.len());
        let (f, tq, kick, x0) = (&self.f, &self.tq, &self.kick, &self.x_at_build);
        // Plain loops over chunks keep the accumulators in registers.
        let parts: Vec<Reach> = self
            .x
            .par_chunks_mut(len)
            .zip(self.v.par_chunks_mut(len).zip(self.w.par_chunks_mut(len)))
            .enumerate()
            .map(|(k, (xs, (vs, ws)))| {
                let o = k * len;
                let mut acc = Reach::EMPTY;
                for (q, (xi, (vi, wi))) in xs.iter_mut().zip(vs.iter_mut().zip(ws)).enumerate() {
                    let (fi, ti, [a, b], x0) = (f[o + q], tq[o + q], kick[o + q], x0[o + q]);
                    for k in 0..3 {
                        vi[k] += a * fi[k];
                        wi[k] += b * ti[k];
                        xi[k] += dt * vi[k];
                    }
                    if periodic {
                        // A grain moves far less than a box side per step: one wrap.
                        xi[0] = wrap_into(xi[0], lx);
                        xi[1] = wrap_into(xi[1], ly);
                    }
                    acc.add(geo.separation(*xi, x0), c);
                }
                acc
            })
            .collect();
        let Reach { lo, hi, top, sum } = parts.iter().fold(Reach::EMPTY, |a, b| a.merge(b));
        self.time += dt;
        self.steps += 1;
        self.shift = midrange(lo, hi);
        let reach = top[0].sqrt() + top[1].sqrt();
        // A non-finite displacement (a blow-up) also rebuilds, and the check below
        // reports it.
        if reach >= self.params.skin || !sum.is_finite() {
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
        }
        self.forces(true);
        Ok(())
    }

    /// Forces and torques on every grain; with `kick`, the second half kick.
    ///
    /// Sweep 1: every pair's force into its slot. Sweep 2: each grain sums, from
    /// gravity on, the slots of its row (partners j > i), subtracts those of its pairs
    /// with partners k < i (in pair order), then adds the plate and side walls.
    fn forces(&mut self, kick: bool) {
        let (zp, vp) = (self.plate_z(), self.plate_v());
        let p = self.params;
        let geo = p.geometry();
        let System {
            x,
            v,
            w,
            r,
            m,
            pairs,
            hist,
            slots,
            ..
        } = self;
        let (x, v, w, r, m, pairs) = (&*x, &*v, &*w, &*r, &*m, &*pairs);
        // Flat over pairs (short rows would cost a mispredicted loop exit each).
        let plen = task_len(pairs.len());
        hist.par_chunks_mut(plen)
            .zip(slots.par_chunks_mut(plen))
            .enumerate()
            .for_each(|(k, (hs, ss))| {
                let o = k * plen;
                for (q, (h, slot)) in hs.iter_mut().zip(ss.iter_mut()).enumerate() {
                    let (i, j) = (pairs.first[o + q] as usize, pairs.second[o + q] as usize);
                    *slot = match pair_force(p, &geo, [x, v, w], r, m, i, j, h) {
                        Some((fc, tc)) => [fc[0], fc[1], fc[2], tc[0], tc[1], tc[2]],
                        None => [0.0; 6],
                    };
                }
            });
        self.finish_forces(zp, vp, kick);
    }

    /// Sweep 2 of [`System::forces`]: each grain's slots, the walls, the torque's
    /// radius, and with `kick` the half kick.
    fn finish_forces(&mut self, zp: f64, vp: f64, kick: bool) {
        let len = task_len(self.len());
        let p = self.params;
        let walls = p.sides == Sides::Walls;
        let plate = Law {
            mu: self.plate_mu,
            ..p.plate
        };
        let side = Law {
            mu: p.grain.mu,
            ..p.plate
        };
        let (x, r, m, half) = (&self.x, &self.r, &self.m, &self.kick);
        let (pairs, slots) = (&self.pairs, &self.slots);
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
                    let mut fi = [0.0, 0.0, -p.gravity * m[i]];
                    // Torque per unit radius: every contact's torque is −r_i n × F_t.
                    let mut ti = [0.0; 3];
                    for s in &slots[pairs.start[i]..pairs.start[i + 1]] {
                        for c in 0..3 {
                            fi[c] += s[c];
                            ti[c] += s[3 + c];
                        }
                    }
                    for &pj in pairs.reverse(i) {
                        let s = &slots[pj as usize];
                        for c in 0..3 {
                            fi[c] -= s[c];
                            ti[c] += s[3 + c];
                        }
                    }
                    let (xi, vi, wi) = (x[i], vs[q], ws[q]);
                    let mut wall =
                        |h: &mut [f64; 3], normal: [f64; 3], gap: f64, vw: f64, law: &Law| {
                            if let Some((fc, tc)) =
                                wall_force(law, p, r[i], m[i], vi, wi, h, normal, gap, vw)
                            {
                                for c in 0..3 {
                                    fi[c] += fc[c];
                                    ti[c] += tc[c];
                                }
                            }
                        };
                    wall(&mut phs[q], [0.0, 0.0, 1.0], xi[2] - zp, vp, &plate);
                    if walls {
                        let sh = &mut shs[q];
                        wall(&mut sh[0], [1.0, 0.0, 0.0], xi[0], 0.0, &side);
                        wall(&mut sh[1], [-1.0, 0.0, 0.0], p.lx - xi[0], 0.0, &side);
                        wall(&mut sh[2], [0.0, 1.0, 0.0], xi[1], 0.0, &side);
                        wall(&mut sh[3], [0.0, -1.0, 0.0], p.ly - xi[1], 0.0, &side);
                    }
                    let ti = [r[i] * ti[0], r[i] * ti[1], r[i] * ti[2]];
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

    /// Grain pairs in contact (i < j) with their overlaps.
    fn contacts(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let geo = self.params.geometry();
        (0..self.len()).flat_map(move |i| {
            self.pairs.row(i).iter().filter_map(move |&j| {
                let j = j as usize;
                let d = geo.separation(self.x[i], self.x[j]);
                let delta = self.r[i] + self.r[j] - dot(d, d).sqrt();
                (delta > 0.0).then_some((i, j, delta))
            })
        })
    }

    /// Switch the drive on at the plate's lowest point: t = −T/4, where z_p = −A and
    /// the plate is at rest, so the drive starts without a jolt (t = 0 is the first
    /// upward zero crossing).
    pub fn start_drive(&mut self) {
        self.driven = true;
        self.time = -0.5 * PI / self.params.omega;
        self.forces(false);
    }

    /// Hold the plate at rest at its lowest point z = −A (settling).
    pub fn stop_drive(&mut self) {
        self.driven = false;
        self.forces(false);
    }

    /// Change the plate friction (the schedule).
    pub fn set_plate_friction(&mut self, mu: f64) {
        self.plate_mu = mu;
    }

    /// Grains touching the plate now.
    pub fn plate_contacts(&self) -> usize {
        let zp = self.plate_z();
        self.x
            .iter()
            .zip(&self.r)
            .filter(|(x, &r)| x[2] - zp < r)
            .count()
    }

    /// Elastic energy of the plate contacts, ½ k_n δ² summed (Hooke).
    pub fn plate_elastic(&self) -> f64 {
        let zp = self.plate_z();
        self.x
            .iter()
            .zip(&self.r)
            .map(|(x, &r)| (r - (x[2] - zp)).max(0.0))
            .map(|d| 0.5 * self.params.plate.kn * d * d)
            .sum()
    }

    /// Energies, momentum and centre-of-mass height.
    pub fn totals(&self) -> Totals {
        let mut t = Totals {
            kinetic: 0.0,
            rotational: 0.0,
            elastic: 0.0,
            momentum: [0.0; 3],
            com_z: 0.0,
        };
        let mut mass = 0.0;
        for i in 0..self.len() {
            let (m, v, w, r) = (self.m[i], self.v[i], self.w[i], self.r[i]);
            t.kinetic += 0.5 * m * dot(v, v);
            t.rotational += 0.5 * 0.4 * m * r * r * dot(w, w);
            for (pc, vc) in t.momentum.iter_mut().zip(v) {
                *pc += m * vc;
            }
            t.com_z += m * self.x[i][2];
            mass += m;
        }
        t.com_z /= mass.max(f64::MIN_POSITIVE);
        t.elastic = self
            .contacts()
            .map(|(_, _, delta)| 0.5 * self.params.grain.kn * delta * delta)
            .sum();
        t
    }
}

/// The force on grain i from grain j and the torque on i per unit radius (−n × F_t),
/// or `None` when they do not touch (the history `h` is then cleared).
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
    h: &mut [f64; 3],
) -> Option<([f64; 3], [f64; 3])> {
    let d = geo.separation(x[i], x[j]);
    let rsq = dot(d, d);
    let (ri, rj) = (r[i], r[j]);
    let rs = ri + rj;
    if rsq >= rs * rs {
        *h = [0.0; 3];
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
        scale: if p.hertz {
            (delta * (ri * rj) / rs).sqrt()
        } else {
            1.0
        },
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
    h: &mut [f64; 3],
    normal: [f64; 3],
    gap: f64,
    vw: f64,
) -> Option<([f64; 3], [f64; 3])> {
    let delta = r - gap;
    if delta <= 0.0 {
        *h = [0.0; 3];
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
        scale: if p.hertz { (delta * r).sqrt() } else { 1.0 },
    };
    let (f, ft) = contact::force(law, &touch, h, p.dt);
    let t = cross(normal, ft);
    Some((f, [-t[0], -t[1], -t[2]]))
}
