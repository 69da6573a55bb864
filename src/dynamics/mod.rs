//! The pattern as a finite set of ODEs: every peak a site of mass m,
//!
//! ```text
//! m ü_i = φ(t) F_i(u) − m γ u̇_i + √(2 m γ k_B T) ξ_i(t),   φ(t) = 1 + h cos(Ω t + ϕ),
//! ```
//!
//! with F the spring forces of [`forces`] (linearized harmonic, or full geometric with
//! the quartic term), γ the plate-friction damping rate (s⁻¹), φ(t) the parametric
//! modulation standing in for frequency modulation of the drive (Ω = 2π f_mr) and ξ
//! unit white noise (the Langevin bath, ⟨ξ_i(t) ξ_j(t')⟩ = δ_ij δ(t − t')).
//!
//! [`System`] holds all of it; [`integrate`] advances it; [`initial`] builds the
//! initial state. Time in s; displacements in the length unit of the lattice constant.

pub mod forces;
pub mod initial;
pub mod integrate;
pub mod state;
pub mod stencil;

pub use state::State;

use crate::lattice as forces_partner;
use crate::lattice::Lattice;
use crate::modes::bloch;
use forces::ForceModel;

/// Parametric modulation of every spring: φ(t) = 1 + h cos(Ω t + ϕ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forcing {
    /// Depth h (0 ≤ h ≤ 1).
    pub depth: f64,
    /// Ω = 2π f_mr in s⁻¹.
    pub omega: f64,
    /// Phase ϕ in radians.
    pub phase: f64,
}

impl Forcing {
    /// φ(t).
    pub fn factor(&self, t: f64) -> f64 {
        1.0 + self.depth * (self.omega * t + self.phase).cos()
    }
    /// f_mr in Hz.
    pub fn rate_hz(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }
}

/// Langevin bath.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bath {
    /// k_B T in m a² s⁻².
    pub temperature: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

/// Everything the equations of motion need.
#[derive(Debug, Clone)]
pub struct System {
    /// The lattice (geometry, mass, springs, boundary).
    pub lattice: Lattice,
    /// Its spring forces.
    pub forces: ForceModel,
    /// Damping rate γ in s⁻¹.
    pub damping: f64,
    /// Parametric forcing, if any.
    pub forcing: Option<Forcing>,
    /// Langevin bath, if any (temperature > 0).
    pub bath: Option<Bath>,
}

impl System {
    /// Assemble a system.
    pub fn new(
        lattice: Lattice,
        damping: f64,
        forcing: Option<Forcing>,
        bath: Option<Bath>,
    ) -> System {
        System {
            forces: ForceModel::new(&lattice),
            lattice,
            damping,
            forcing: forcing.filter(|f| f.depth != 0.0),
            bath: bath.filter(|b| b.temperature > 0.0),
        }
    }

    /// Number of degrees of freedom 2N.
    pub fn dof(&self) -> usize {
        self.lattice.dof()
    }

    /// φ(t): the factor every spring carries at time t (1 without forcing).
    pub fn stiffness_factor(&self, t: f64) -> f64 {
        self.forcing.map_or(1.0, |f| f.factor(t))
    }

    /// Spring accelerations `out = φ(t) F(u)/m` (damping and noise excluded).
    pub fn accelerations(&self, u: &[f64], t: f64, out: &mut [f64]) {
        self.forces
            .forces(u, self.stiffness_factor(t) / self.lattice.mass, out);
    }

    /// `out = factor · φ(t) F(u)/m + diag · u`, in the force kernel's own pass.
    pub fn accelerations_affine(&self, u: &[f64], t: f64, factor: f64, diag: f64, out: &mut [f64]) {
        let scale = factor * self.stiffness_factor(t) / self.lattice.mass;
        self.forces.forces_affine(u, scale, diag, out);
    }

    /// Kinetic ½ m Σ v² and potential φ(t) V(u) energy at time t.
    pub fn energies(&self, u: &[f64], v: &[f64], t: f64) -> (f64, f64) {
        let kinetic = 0.5 * self.lattice.mass * v.iter().map(|x| x * x).sum::<f64>();
        (
            kinetic,
            self.forces.potential_energy(u, self.stiffness_factor(t)),
        )
    }

    /// Largest angular frequency of the unmodulated harmonic lattice, ω_max (s⁻¹):
    /// the maximum of the upper Bloch branch over the zone. It bounds every boundary's
    /// spectrum (fixed: Cauchy interlacing with a larger periodic lattice; free: fewer
    /// springs than fixed).
    pub fn omega_max(&self) -> f64 {
        max_bloch_omega(&self.lattice)
    }

    /// ω_max including the modulation's peak stiffness, √(1 + h) ω_max.
    pub fn omega_max_forced(&self) -> f64 {
        self.with_peak_forcing(self.omega_max())
    }

    /// √(1 + h) ω: a frequency at the modulation's peak stiffness.
    fn with_peak_forcing(&self, omega: f64) -> f64 {
        omega * (1.0 + self.forcing.map_or(0.0, |f| f.depth)).sqrt()
    }

    /// [`System::omega_max_forced`] including the stiffening of the quartic term at the
    /// amplitude of `state`: a bond stretched by s has stiffness dF/ds = k (1 + 3β s²/a²),
    /// so ω_max grows by √(1 + 3β s²/a²) at the peak of the stretch. The stretch is
    /// estimated as the largest of the state's |Δu| + |Δu̇|/ω_max over the bonds, and
    /// never above the bound of the total energy E, s² ≤ 2E/k_min. An
    /// estimate, not a bound: a conservative run's energy drift is still checked.
    pub fn omega_max_at(&self, state: &State) -> f64 {
        // ω_max from its zone search once; the forced value is √(1 + h) times it.
        let w0 = self.omega_max();
        let w = self.with_peak_forcing(w0);
        let beta = self.lattice.springs.quartic;
        if beta == 0.0 || state.u.is_empty() {
            return w;
        }
        let a = self.lattice.spacing;
        let w0 = w0.max(f64::MIN_POSITIVE);
        let at = |x: &[f64], j: forces_partner::Partner, i: usize| match j {
            forces_partner::Partner::Site(j) => [x[2 * j] - x[2 * i], x[2 * j + 1] - x[2 * i + 1]],
            forces_partner::Partner::Anchor => [-x[2 * i], -x[2 * i + 1]],
        };
        let mut largest = 0.0f64;
        for b in self.lattice.bonds() {
            let du = at(&state.u, b.partner, b.i);
            let dv = at(&state.v, b.partner, b.i);
            largest = largest.max(du[0].hypot(du[1]) + dv[0].hypot(dv[1]) / w0);
        }
        let (kinetic, potential) = self.energies(&state.u, &state.v, state.t);
        let springs = &self.lattice.springs;
        let k_min = [springs.k1, springs.k2]
            .into_iter()
            .filter(|k| *k > 0.0)
            .fold(f64::INFINITY, f64::min);
        let s2 = largest
            .powi(2)
            .min(2.0 * (kinetic + potential).max(0.0) / k_min);
        w * (1.0 + 3.0 * beta.abs() * s2 / (a * a)).sqrt()
    }
}

/// Maximum of the upper Bloch branch: a grid over the irreducible wedge (spacing
/// π/(128 a)) plus the corners X and M, then a 16x finer grid around the best point.
pub fn max_bloch_omega(lattice: &Lattice) -> f64 {
    let e = std::f64::consts::PI / lattice.spacing;
    let omega = |qx: f64, qy: f64| {
        bloch::modes_at(lattice, [qx, qy]).omega_sq[1]
            .max(0.0)
            .sqrt()
    };
    let mut best = (omega(e, 0.0), e, 0.0).max_of((omega(e, e), e, e));
    let m = 128;
    for i in 0..=m {
        for j in 0..=i {
            let (qx, qy) = (e * i as f64 / m as f64, e * j as f64 / m as f64);
            best = best.max_of((omega(qx, qy), qx, qy));
        }
    }
    // Polish: a fine grid of ±1 coarse cell around the best point.
    let cell = e / m as f64;
    let (_, cx, cy) = best;
    for i in -16..=16 {
        for j in -16..=16 {
            let (qx, qy) = (cx + cell * i as f64 / 16.0, cy + cell * j as f64 / 16.0);
            best = best.max_of((omega(qx, qy), qx, qy));
        }
    }
    best.0
}

trait MaxOf {
    fn max_of(self, other: Self) -> Self;
}
impl MaxOf for (f64, f64, f64) {
    fn max_of(self, other: Self) -> Self {
        if other.0 > self.0 {
            other
        } else {
            self
        }
    }
}
