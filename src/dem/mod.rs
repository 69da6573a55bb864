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
//! Data are struct-of-arrays (one array per quantity). Pair forces are computed in
//! parallel, one slot per pair, then gathered per grain in a fixed order, so the
//! result is bit-identical for any thread count.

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
const MIN_LEN: usize = 2048;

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
    pairs: PairList,
    hist: Vec<[f64; 3]>,
    /// Wall histories: plate, then x = 0, x = L, y = 0, y = L.
    wall_hist: Vec<[[f64; 3]; 5]>,
    x_at_build: Vec<[f64; 3]>,
    pair_f: Vec<[f64; 3]>,
    pair_t: Vec<[f64; 3]>,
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
            pairs: PairList::default(),
            hist: Vec::new(),
            wall_hist: vec![[[0.0; 3]; 5]; n],
            x_at_build: Vec::new(),
            pair_f: Vec::new(),
            pair_t: Vec::new(),
        };
        s.rebuild();
        let geo = s.params.geometry();
        for p in 0..s.pairs.len() {
            let (i, j) = (s.pairs.first[p] as usize, s.pairs.second[p] as usize);
            let d = geo.separation(s.x[i], s.x[j]);
            let overlap = s.r[i] + s.r[j] - dot(d, d).sqrt();
            if overlap > 0.05 {
                return Err(DemError::Overlap(i, j, overlap));
            }
        }
        s.compute_forces();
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

    fn rebuild(&mut self) {
        let geo = self.params.geometry();
        let new = PairList::build(&geo, &self.x, &self.r, self.params.skin);
        self.hist = new.carry(&self.pairs, &self.hist);
        self.pairs = new;
        self.pair_f = vec![[0.0; 3]; self.pairs.len()];
        self.pair_t = vec![[0.0; 3]; self.pairs.len()];
        self.x_at_build = self.x.clone();
    }

    /// Advance one step of velocity Verlet (three parallel sweeps: kick and drift,
    /// pair forces, gather and kick).
    ///
    /// The list is rebuilt when a grain may have moved by more than skin/2 relative to
    /// the common motion since the last build: pairs only care about relative
    /// displacements, so a shift c common to all grains (the midrange of the
    /// displacements) is subtracted, and |Δᵢ − c| ≤ ½|range| bounds every grain. A layer
    /// thrown up by the plate does not force rebuilds. The forces never depend on when
    /// the list is rebuilt, only the cost does.
    pub fn step(&mut self) -> Result<(), DemError> {
        let dt = self.params.dt;
        let geo = self.params.geometry();
        let (lx, ly, periodic) = (geo.lx, geo.ly, geo.periodic);
        let empty = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let (lo, hi) = self
            .x
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(self.v.par_iter_mut().zip(self.w.par_iter_mut()))
            .zip(self.f.par_iter().zip(&self.tq))
            .zip(self.m.par_iter().zip(&self.r).zip(&self.x_at_build))
            .map(|(((xi, (vi, wi)), (fi, ti)), ((&mi, &ri), x0))| {
                let a = 0.5 * dt / mi;
                let b = 0.5 * dt / (0.4 * mi * ri * ri);
                for c in 0..3 {
                    vi[c] += a * fi[c];
                    wi[c] += b * ti[c];
                    xi[c] += dt * vi[c];
                }
                if periodic {
                    // A grain moves far less than a box side per step: one wrap.
                    xi[0] = wrap_into(xi[0], lx);
                    xi[1] = wrap_into(xi[1], ly);
                }
                let d = geo.separation(*xi, *x0);
                (d, d)
            })
            .reduce(
                || empty,
                |(l1, h1), (l2, h2)| {
                    (
                        [l1[0].min(l2[0]), l1[1].min(l2[1]), l1[2].min(l2[2])],
                        [h1[0].max(h2[0]), h1[1].max(h2[1]), h1[2].max(h2[2])],
                    )
                },
            );
        self.time += dt;
        self.steps += 1;
        let range2: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum();
        if 0.25 * range2 > 0.25 * self.params.skin * self.params.skin || !range2.is_finite() {
            let vmax = self
                .v
                .iter()
                .map(|v| dot(*v, *v))
                .fold(0.0, f64::max)
                .sqrt();
            let limit = 1e3 * (self.params.grain.kn).sqrt().max(1.0);
            if !(vmax.is_finite() && vmax < limit) {
                return Err(DemError::Unstable(self.time, limit));
            }
            self.rebuild();
        }
        self.pair_forces();
        self.gather(true);
        Ok(())
    }

    /// Forces and torques at the current positions and velocities.
    fn compute_forces(&mut self) {
        self.pair_forces();
        self.gather(false);
    }

    /// Pair forces into one slot per pair (updates the tangential histories).
    fn pair_forces(&mut self) {
        let geo = self.params.geometry();
        let dt = self.params.dt;
        let law = self.params.grain;
        let hertz = self.params.hertz;
        let (x, v, w, r, m) = (&self.x, &self.v, &self.w, &self.r, &self.m);
        let pairs = &self.pairs;
        self.hist
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(self.pair_f.par_iter_mut().zip(self.pair_t.par_iter_mut()))
            .enumerate()
            .for_each(|(p, (xi, (pf, pt)))| {
                let (i, j) = (pairs.first[p] as usize, pairs.second[p] as usize);
                let d = geo.separation(x[i], x[j]);
                let rsq = dot(d, d);
                let rs = r[i] + r[j];
                if rsq >= rs * rs {
                    *xi = [0.0; 3];
                    *pf = [0.0; 3];
                    *pt = [0.0; 3];
                    return;
                }
                let dist = rsq.sqrt();
                let n = [d[0] / dist, d[1] / dist, d[2] / dist];
                let wsum = [
                    r[i] * w[i][0] + r[j] * w[j][0],
                    r[i] * w[i][1] + r[j] * w[j][1],
                    r[i] * w[i][2] + r[j] * w[j][2],
                ];
                let nw = cross(n, wsum);
                let vrel = [
                    v[i][0] - v[j][0] + nw[0],
                    v[i][1] - v[j][1] + nw[1],
                    v[i][2] - v[j][2] + nw[2],
                ];
                let meff = m[i] * m[j] / (m[i] + m[j]);
                let delta = rs - dist;
                let scale = if hertz {
                    (delta * r[i] * r[j] / rs).sqrt()
                } else {
                    1.0
                };
                let touch = contact::Touch {
                    n,
                    delta,
                    vrel,
                    meff,
                    scale,
                };
                let (f, ft) = contact::force(&law, &touch, xi, dt);
                *pf = f;
                // Torque on i per unit radius: −n × F_t.
                let t = cross(n, ft);
                *pt = [-t[0], -t[1], -t[2]];
            });
    }

    /// Sum the forces on each grain in a fixed order (its pairs as first member, then
    /// as second, then the walls and gravity); with `kick`, finish the step with the
    /// second half kick.
    fn gather(&mut self, kick: bool) {
        let dt = self.params.dt;
        let hertz = self.params.hertz;
        let law = self.params.grain;
        let (x, r, m) = (&self.x, &self.r, &self.m);
        let pairs = &self.pairs;
        let (zp, vp) = (self.plate_z(), self.plate_v());
        let plate = Law {
            mu: self.plate_mu,
            ..self.params.plate
        };
        let side = Law {
            mu: law.mu,
            ..self.params.plate
        };
        let walls = self.params.sides == Sides::Walls;
        let (lx, ly, grav) = (self.params.lx, self.params.ly, self.params.gravity);
        let (pf, pt) = (&self.pair_f, &self.pair_t);
        self.f
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(self.tq.par_iter_mut())
            .zip(self.wall_hist.par_iter_mut())
            .zip(self.v.par_iter_mut().zip(self.w.par_iter_mut()))
            .enumerate()
            .for_each(|(i, (((fi, ti), wh), (vi, wi)))| {
                let (vv, ww) = (*vi, *wi);
                let mut f = [0.0, 0.0, -grav * m[i]];
                let mut t = [0.0; 3];
                for p in pairs.start[i]..pairs.start[i + 1] {
                    for c in 0..3 {
                        f[c] += pf[p][c];
                        t[c] += r[i] * pt[p][c];
                    }
                }
                for &p in &pairs.rpairs[pairs.rstart[i]..pairs.rstart[i + 1]] {
                    let p = p as usize;
                    for c in 0..3 {
                        f[c] -= pf[p][c];
                        t[c] += r[i] * pt[p][c];
                    }
                }
                // Flat walls: plate below, and the four sides if walled.
                let mut wall = |k: usize, n: [f64; 3], gap: f64, vw: [f64; 3], law: &Law| {
                    let delta = r[i] - gap;
                    if delta <= 0.0 {
                        wh[k] = [0.0; 3];
                        return;
                    }
                    let nw = cross(n, [r[i] * ww[0], r[i] * ww[1], r[i] * ww[2]]);
                    let vrel = [
                        vv[0] - vw[0] + nw[0],
                        vv[1] - vw[1] + nw[1],
                        vv[2] - vw[2] + nw[2],
                    ];
                    let scale = if hertz { (delta * r[i]).sqrt() } else { 1.0 };
                    let touch = contact::Touch {
                        n,
                        delta,
                        vrel,
                        meff: m[i],
                        scale,
                    };
                    let (fw, ft) = contact::force(law, &touch, &mut wh[k], dt);
                    let tw = cross(n, ft);
                    for c in 0..3 {
                        f[c] += fw[c];
                        t[c] -= r[i] * tw[c];
                    }
                };
                wall(0, [0.0, 0.0, 1.0], x[i][2] - zp, [0.0, 0.0, vp], &plate);
                if walls {
                    wall(1, [1.0, 0.0, 0.0], x[i][0], [0.0; 3], &side);
                    wall(2, [-1.0, 0.0, 0.0], lx - x[i][0], [0.0; 3], &side);
                    wall(3, [0.0, 1.0, 0.0], x[i][1], [0.0; 3], &side);
                    wall(4, [0.0, -1.0, 0.0], ly - x[i][1], [0.0; 3], &side);
                }
                *fi = f;
                *ti = t;
                if kick {
                    let a = 0.5 * dt / m[i];
                    let b = 0.5 * dt / (0.4 * m[i] * r[i] * r[i]);
                    for c in 0..3 {
                        vi[c] += a * f[c];
                        wi[c] += b * t[c];
                    }
                }
            });
    }

    /// Switch the drive on at the plate's lowest point: t = −T/4, where z_p = −A and
    /// the plate is at rest, so the drive starts without a jolt (t = 0 is the first
    /// upward zero crossing).
    pub fn start_drive(&mut self) {
        self.driven = true;
        self.time = -0.5 * PI / self.params.omega;
        self.compute_forces();
    }

    /// Hold the plate at rest at its lowest point z = −A (settling).
    pub fn stop_drive(&mut self) {
        self.driven = false;
        self.compute_forces();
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
        let geo = self.params.geometry();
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
        for p in 0..self.pairs.len() {
            let (i, j) = (self.pairs.first[p] as usize, self.pairs.second[p] as usize);
            let d = geo.separation(self.x[i], self.x[j]);
            let delta = self.r[i] + self.r[j] - dot(d, d).sqrt();
            if delta > 0.0 {
                t.elastic += 0.5 * self.params.grain.kn * delta * delta;
            }
        }
        t
    }
}
