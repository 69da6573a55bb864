//! Soft-sphere DEM of a vertically vibrated granular layer (tier 4).
//!
//! Internal units: the mean grain diameter d, gravity g, time √(d/g); the mass unit is
//! the mass m of a grain of diameter d, so a grain of diameter dᵢ has mass (dᵢ/d)³ and
//! moment of inertia I = m dᵢ²/10. The plate is the plane z = z_p(t) = A sin(ω t) with
//! Γ = A ω²; the sides are periodic or flat walls. Contacts follow [`contact`]
//! (spring-dashpot with Cundall–Strack friction, LAMMPS's `gran/hooke/history`, with a
//! constant or Bizon's velocity-dependent restitution), pairs come from [`neighbor`]'s
//! Verlet lists with a skin, and the integrator is velocity Verlet for translation and
//! rotation (LAMMPS's `fix nve/sphere`): half kick, drift, forces at the half-step
//! velocities, half kick.
//!
//! Data are struct-of-arrays (one array per quantity) in a memory order of their own:
//! at every list build the grains are sorted by cell (cells of the cutoff size, x fastest),
//! as LAMMPS's `atom_modify sort` does, so that grains near in space stay near in
//! memory however the bed mixes. Every grain keeps its id (its index at creation), and
//! everything a user sees is in id order: [`Bed::positions`] and the other
//! accessors, totals, checkpoints, exports. Forces take two parallel sweeps: every
//! pair's force into its own slot, then each grain sums the slots of its pairs in the
//! order of its partners' ids. Pairs are oriented by id, so the result is bit-identical
//! for any thread count and any memory order (sorted or not).
//!
//! ```
//! use granlat::dem::scene::DemScene;
//! // A tiny bed: 1 mm grains, 2 d deep in a 6 d periodic box, on a plate at Γ = 2.5.
//! let scene = DemScene::from_toml_str(
//!     "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 1\n",
//!     "t.toml",
//! ).unwrap();
//! let mut sys = scene.pour().unwrap();
//! let n = sys.len();
//! for _ in 0..100 {
//!     sys.step().unwrap();
//! }
//! assert_eq!(sys.positions().len(), n); // id order, whatever the memory order
//! ```
//!
//! A whole scene with checkpoints, frames and the analysis: [`crate::output::dem`].

pub mod analysis;
pub mod bulk;
pub mod camera;
pub mod checkpoint;
pub mod contact;
mod diagnostics;
pub mod driver;
pub mod engine;
mod forces;
pub mod grain_peaks;
pub mod lammps;
pub mod neighbor;
pub mod scene;
mod step;
pub mod verdict;

pub use diagnostics::{Agitation, Totals};

use contact::{History, Law};
use neighbor::{Cells, Geometry, PairList};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use serde::Deserialize;
use std::f64::consts::PI;

/// Side boundary of the box (`[dem.layer] sides`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sides {
    /// Periodic in x and y.
    #[default]
    Periodic,
    /// Flat walls at x = 0, L and y = 0, L.
    Walls,
}

/// Smallest number of grains (or pairs) a parallel task takes: below it loops run on
/// one thread (the split would cost more than it saves).
const MIN_LEN: usize = 512;

/// Items per parallel task for `n` items: about four tasks per thread (balanced on
/// any thread count), never fewer than [`MIN_LEN`]. The split only decides who
/// computes what; every result is the same for any split.
pub(crate) fn task_len(n: usize) -> usize {
    n.div_ceil(4 * rayon::current_num_threads()).max(MIN_LEN)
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
    /// The normal contact model of both laws (Hertz scales them by √(δ r_eff)).
    pub contact: contact::ContactModel,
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
    /// Frequency modulation of the drive (None: the plate runs at ω throughout).
    pub modulation: Option<Modulation>,
}

/// Frequency modulation of the plate (the paper's Fig. 4a): from drive time t₀ on, the
/// plate's phase φ(t) = ω t + (Ω_s/Ω_r)(1 − cos Ω_r (t − t₀)), so its instantaneous
/// angular frequency dφ/dt = ω + Ω_s sin Ω_r (t − t₀) swings by ±Ω_s = 2π f_ms at the
/// rate Ω_r = 2π f_mr, continuous in phase and in frequency at t₀ (no jolt). This is the
/// paper's signal y = A sin(2π f_d t + (f_ms/f_mr) sin 2π f_mr t) shifted by a quarter
/// modulation period. The plate keeps its amplitude A (the paper's signal) or, with
/// `hold_gamma`, its peak acceleration Γ: A(t) = A (ω/φ̇)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modulation {
    /// Ω_r = 2π f_mr (1/√(d/g)).
    pub rate: f64,
    /// Ω_s = 2π f_ms (1/√(d/g)), below ω.
    pub swing: f64,
    /// Drive time t₀ it switches on (√(d/g)).
    pub start: f64,
    /// Hold Γ (A ∝ 1/φ̇²) instead of A.
    pub hold_gamma: bool,
}

impl Params {
    /// The plate's phase φ, its rate φ̇ and φ̈ at drive time t: (ω t, ω, 0) without
    /// modulation or before it starts.
    pub fn plate_phase(&self, t: f64) -> (f64, f64, f64) {
        match self.modulation {
            Some(m) if t > m.start => {
                let x = m.rate * (t - m.start);
                (
                    self.omega * t + m.swing / m.rate * (1.0 - x.cos()),
                    self.omega + m.swing * x.sin(),
                    m.swing * m.rate * x.cos(),
                )
            }
            _ => (self.omega * t, self.omega, 0.0),
        }
    }

    /// The plate's amplitude and its rate of change at phase rate φ̇ and φ̈: A, or with Γ
    /// held A (ω/φ̇)².
    fn plate_amplitude(&self, dphi: f64, ddphi: f64) -> (f64, f64) {
        match self.modulation {
            Some(m) if m.hold_gamma => {
                let r = self.omega / dphi;
                let a = self.amplitude * r * r;
                (a, -2.0 * a * ddphi / dphi)
            }
            _ => (self.amplitude, 0.0),
        }
    }

    /// Plate height z_p(t) = A sin(ω t) (modulated: A(t) sin φ(t)).
    pub fn plate_z(&self, t: f64) -> f64 {
        match self.modulation {
            Some(m) if t > m.start => {
                let (phi, dphi, ddphi) = self.plate_phase(t);
                self.plate_amplitude(dphi, ddphi).0 * phi.sin()
            }
            _ => self.amplitude * (self.omega * t).sin(),
        }
    }

    /// Plate velocity (modulated: Ȧ sin φ + A φ̇ cos φ).
    pub fn plate_v(&self, t: f64) -> f64 {
        match self.modulation {
            Some(m) if t > m.start => {
                let (phi, dphi, ddphi) = self.plate_phase(t);
                let (a, da) = self.plate_amplitude(dphi, ddphi);
                da * phi.sin() + a * dphi * phi.cos()
            }
            _ => self.amplitude * self.omega * (self.omega * t).cos(),
        }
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

/// Where the grains sit in memory. Physics and every output are the same for both;
/// only the cost differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// Sorted by cell at list builds (every few: the default, cost flat as the bed
    /// mixes).
    #[default]
    SortedByCell,
    /// Kept in id order (the slow twin of the tests and of `bench dem`).
    IdOrder,
}

/// The granular bed: the state of every grain and of the plate (struct of arrays in
/// memory order; see the module docs).
#[derive(Debug, Clone)]
pub struct Bed {
    /// Parameters.
    pub params: Params,
    /// Time since the drive started (negative while settling is not used: t only grows).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Plate friction now (the schedule changes it).
    pub plate_mu: f64,
    /// Drive on (false while settling: plate at rest at z = −A).
    pub driven: bool,
    layout: Layout,
    /// Grain id of each memory slot, and the memory slot of each id.
    id: Vec<u32>,
    pos: Vec<u32>,
    /// Positions (d); x, y in [0, L) for periodic sides.
    x: Vec<[f64; 3]>,
    /// Velocities (√(gd)).
    v: Vec<[f64; 3]>,
    /// Angular velocities (1/√(d/g)).
    w: Vec<[f64; 3]>,
    /// Radii (d).
    r: Vec<f64>,
    /// Masses (m).
    m: Vec<f64>,
    f: Vec<[f64; 3]>,
    tq: Vec<[f64; 3]>,
    /// Half-step kick factors per grain: ½Δt/m and ½Δt/I (derived from m, r, Δt).
    kick: Vec<[f64; 2]>,
    pairs: PairList,
    /// The cells of the last list build (its positions, current memory order): the check
    /// of a list the displacements may have outgrown looks grains up in them.
    cells: Cells,
    hist: Vec<History>,
    /// History of each grain's plate contact.
    plate_hist: Vec<History>,
    /// Side-wall histories (x = 0, x = L, y = 0, y = L); zero with periodic sides.
    side_hist: Vec<[History; 4]>,
    x_at_build: Vec<[f64; 3]>,
    /// Common displacement since the last build (midrange of the last step's
    /// displacements; derived from x and x_at_build).
    shift: [f64; 3],
    /// Per pair: the force on the first grain and its torque per unit radius
    /// (overwritten every step before it is read).
    slots: Vec<[f64; 6]>,
    /// Per pair: whether it touched at the last pair sweep (its slot is read only then).
    touching: Vec<bool>,
    /// Where the wall time went (a cost diagnostic; not part of the state).
    cost: StepCost,
    /// List builds since the grains were last sorted by cell (cost only).
    unsorted_builds: u32,
    /// The velocities already carry the next step's first half kick (a bed read from a
    /// snapshot, whose forces are not kept): that step skips it.
    pre_kicked: bool,
}

/// Wall time spent in each part of [`Bed::step`] since the system was made, and
/// the number of Verlet-list builds (each with the sort of the grains by cell under
/// [`Layout::SortedByCell`]). A diagnostic for benchmarks: not part of the state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepCost {
    /// Seconds in the sweeps over grains: per-grain force sums with the plate and the
    /// walls, half kicks, drift and the displacement check.
    pub grain_sweeps: f64,
    /// Seconds in the pair forces (the sweep over pairs).
    pub pair_forces: f64,
    /// Seconds in list builds (sort, cells, pairs, history carry).
    pub list_build: f64,
    /// Verlet-list builds.
    pub builds: u64,
    /// Steps at which the displacements could have outgrown the list and the hot grains
    /// were checked instead of a rebuild (the list held).
    pub checks: u64,
}

impl StepCost {
    /// What was spent between `earlier` (a reading of the same bed's cost) and this one.
    pub fn since(&self, earlier: &StepCost) -> StepCost {
        StepCost {
            grain_sweeps: self.grain_sweeps - earlier.grain_sweeps,
            pair_forces: self.pair_forces - earlier.pair_forces,
            list_build: self.list_build - earlier.list_build,
            builds: self.builds - earlier.builds,
            checks: self.checks - earlier.checks,
        }
    }
}

impl PartialEq for Bed {
    /// The same physical state: parameters, clock, and every grain's and contact's
    /// state compared by grain id, whatever the memory order and whenever the pair list
    /// was last built (the list's bookkeeping — positions at the build, pairs listed but
    /// apart — is not state).
    fn eq(&self, o: &Bed) -> bool {
        self.params == o.params
            && self.time == o.time
            && self.steps == o.steps
            && self.plate_mu == o.plate_mu
            && self.driven == o.driven
            && self.pre_kicked == o.pre_kicked
            && self.positions() == o.positions()
            && self.velocities() == o.velocities()
            && self.spins() == o.spins()
            && self.radii() == o.radii()
            && self.masses() == o.masses()
            && self.by_id(&self.f) == o.by_id(&o.f)
            && self.by_id(&self.tq) == o.by_id(&o.tq)
            && self.by_id(&self.plate_hist) == o.by_id(&o.plate_hist)
            && self.by_id(&self.side_hist) == o.by_id(&o.side_hist)
            && self.touching_histories() == o.touching_histories()
    }
}

impl Bed {
    /// A system from positions, velocities and radii (grain ids 0, 1, ... in the order
    /// given); checks the input. Grains are sorted by cell in memory.
    pub fn new(
        params: Params,
        x: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        r: Vec<f64>,
    ) -> Result<Bed, DemError> {
        Bed::with_layout(params, x, v, r, Layout::default())
    }

    /// [`Bed::new`] with a chosen memory layout.
    pub fn with_layout(
        params: Params,
        x: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        r: Vec<f64>,
        layout: Layout,
    ) -> Result<Bed, DemError> {
        let n = x.len();
        if v.len() != n || r.len() != n {
            return Err(DemError::Invalid(format!(
                "{n} positions but {} velocities and {} radii: give one of each per grain",
                v.len(),
                r.len()
            )));
        }
        if n > u32::MAX as usize / 2 {
            return Err(DemError::Invalid(format!(
                "{n} grains: at most {} fit the pair list's indices",
                u32::MAX / 2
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
        if !(p.grain.kt > 0.0 && p.plate.kt > 0.0) {
            return Err(DemError::Invalid(format!(
                "tangential stiffness k_t = {} (grains), {} (plate) must be > 0",
                p.grain.kt, p.plate.kt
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
        let ids: Vec<u32> = (0..n as u32).collect();
        let mut s = Bed {
            params,
            time: 0.0,
            steps: 0,
            plate_mu: params.plate.mu,
            driven: true,
            layout,
            id: ids.clone(),
            pos: ids,
            w: vec![[0.0; 3]; n],
            m: r.iter().map(|&ri| (2.0 * ri).powi(3)).collect(),
            x_at_build: x.clone(),
            x,
            v,
            r,
            f: vec![[0.0; 3]; n],
            tq: vec![[0.0; 3]; n],
            kick: Vec::new(),
            pairs: PairList::default(),
            cells: Cells::default(),
            hist: Vec::new(),
            plate_hist: vec![[0.0; 4]; n],
            side_hist: vec![[[0.0; 4]; 4]; n],
            shift: [0.0; 3],
            slots: Vec::new(),
            touching: Vec::new(),
            cost: StepCost::default(),
            unsorted_builds: 0,
            pre_kicked: false,
        };
        s.set_kick();
        s.sort_at_next_build();
        s.rebuild();
        if let Some((i, j, overlap)) = s.contacts().find(|c| c.2 > 0.05) {
            return Err(DemError::Overlap(i, j, overlap));
        }
        s.forces(false);
        Ok(s)
    }

    /// Grains on a jittered grid above the plate, falling from rest: `n` grains of
    /// diameters uniform in (1 ± poly), seeded; every column of the grid holds the same
    /// number of grains (± 1).
    pub fn poured(params: Params, n: usize, poly: f64, seed: u64) -> Result<Bed, DemError> {
        Bed::poured_weighted(params, n, poly, seed, |_, _| 1.0)
    }

    /// [`Bed::poured`] with a square modulation of the bed's height: column (x, y)
    /// holds a share of the grains ∝ 1 + a (cos k x + cos k y)/2 (relative amplitude
    /// `a` ≤ 1, wavenumber `k` in 1/d; peaks on the lattice of spacing 2π/k from the
    /// origin), so the settled bed carries the square pattern's height field.
    pub fn poured_imprinted(
        params: Params,
        n: usize,
        poly: f64,
        seed: u64,
        amplitude: f64,
        k: f64,
    ) -> Result<Bed, DemError> {
        Bed::poured_weighted(params, n, poly, seed, |x, y| {
            1.0 + 0.5 * amplitude * ((k * x).cos() + (k * y).cos())
        })
    }

    /// Pour `n` grains into the columns of a jittered grid, column (x, y) taking a
    /// share ∝ `weight(x, y)` (largest remainders, ties to the lower column).
    fn poured_weighted(
        params: Params,
        n: usize,
        poly: f64,
        seed: u64,
        weight: impl Fn(f64, f64) -> f64,
    ) -> Result<Bed, DemError> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let dmax = 1.0 + poly;
        let pitch = dmax * 1.08;
        let nx = ((params.lx / pitch).floor() as usize).max(1);
        let ny = ((params.ly / pitch).floor() as usize).max(1);
        let (px, py) = (params.lx / nx as f64, params.ly / ny as f64);
        let jitter = 0.5 * (px.min(py) - dmax).max(0.0);
        let centre = |c: usize| ((c % nx) as f64 + 0.5) * px;
        let middle = |c: usize| ((c / nx) as f64 + 0.5) * py;
        let w: Vec<f64> = (0..nx * ny)
            .map(|c| weight(centre(c), middle(c)).max(0.0))
            .collect();
        let total: f64 = w.iter().sum();
        if !(total.is_finite() && total > 0.0) {
            return Err(DemError::Invalid(
                "the imprint leaves no column to pour into: lower its amplitude".into(),
            ));
        }
        let share: Vec<f64> = w.iter().map(|&wc| n as f64 * wc / total).collect();
        let mut count: Vec<usize> = share.iter().map(|s| s.floor() as usize).collect();
        let mut rest: Vec<usize> = (0..count.len()).collect();
        rest.sort_by(|&a, &b| {
            (share[b] - count[b] as f64).total_cmp(&(share[a] - count[a] as f64))
        });
        let missing = n - count.iter().sum::<usize>();
        for &c in rest.iter().take(missing) {
            count[c] += 1;
        }
        let mut x = Vec::with_capacity(n);
        let mut r = Vec::with_capacity(n);
        let z0 = -params.amplitude + 0.5 * dmax + 0.05;
        // Grains of one column have consecutive ids.
        for (cell, &layers) in count.iter().enumerate() {
            for layer in 0..layers {
                let mut jit = || (rng.random::<f64>() - 0.5) * 2.0 * jitter;
                let p = [
                    centre(cell) + jit(),
                    middle(cell) + jit(),
                    z0 + layer as f64 * pitch,
                ];
                x.push(p);
                r.push(0.5 * (1.0 + poly * (2.0 * rng.random::<f64>() - 1.0)));
            }
        }
        let v = (0..n)
            .map(|_| {
                let mut g = || (rng.random::<f64>() - 0.5) * 0.2;
                [g(), g(), g()]
            })
            .collect();
        Bed::new(params, x, v, r)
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

    /// Where the wall time of the steps went so far.
    pub fn cost(&self) -> StepCost {
        self.cost
    }

    /// The memory layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Change the memory layout: [`Layout::IdOrder`] moves the grains back into id
    /// order at once; [`Layout::SortedByCell`] sorts them from the next list build on.
    /// The physics does not change.
    pub fn set_layout(&mut self, layout: Layout) {
        self.layout = layout;
        self.sort_at_next_build();
        if layout == Layout::IdOrder && self.id.iter().enumerate().any(|(k, &i)| i as usize != k) {
            let order = self.pos.clone();
            self.reorder(&order, true);
            self.relist(Some(&order));
        }
    }

    /// A per-grain array of memory order in id order.
    fn by_id<T: Copy>(&self, a: &[T]) -> Vec<T> {
        self.pos.iter().map(|&i| a[i as usize]).collect()
    }

    /// Positions by grain id (d).
    pub fn positions(&self) -> Vec<[f64; 3]> {
        self.by_id(&self.x)
    }

    /// Velocities by grain id (√(gd)).
    pub fn velocities(&self) -> Vec<[f64; 3]> {
        self.by_id(&self.v)
    }

    /// Angular velocities by grain id (1/√(d/g)).
    pub fn spins(&self) -> Vec<[f64; 3]> {
        self.by_id(&self.w)
    }

    /// Radii by grain id (d).
    pub fn radii(&self) -> Vec<f64> {
        self.by_id(&self.r)
    }

    /// Masses by grain id (m).
    pub fn masses(&self) -> Vec<f64> {
        self.by_id(&self.m)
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
}
