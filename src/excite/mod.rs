//! Mode excitation, analytically: which normal mode a parametric forcing pumps, how
//! fast, from what depth, and when the Lindemann ratio reaches the melting value 0.1.
//!
//! **Modes.** Every normal mode k of the linear lattice (Bloch modes for periodic
//! lattices, the dense eigenmodes otherwise) is a damped Mathieu oscillator; its
//! Floquet analysis is [`crate::floquet`].
//!
//! **γ_M of one mode, exactly.** With u = Σ_k x_k φ_k (φ_k orthonormal over the 2N
//! components), a single mode contributes γ_M = G_k x_k², with
//! `G_k = (1/(P a²)) Σ_{pairs (m,n)} |φ_k(m) − φ_k(n)|²` over the P nearest-neighbour
//! pairs. For a periodic lattice, with the real modes cos/sin(q·R) p √(2/N),
//! G = g(q)/(N a²), g(q) = ⟨2(1 − cos q·δ)⟩_δ over δ = (a,0), (0,a) — the kernel of the
//! Bloch sum of the lattice Lindemann ratio. Modes are uncorrelated in the thermal state, so
//! ⟨γ_M⟩ = Σ_k G_k ⟨x_k²⟩.
//!
//! **Prediction.** Each unstable mode's second moments Σ_k = ⟨(x, ẋ)(x, ẋ)ᵀ⟩ evolve
//! exactly by its Floquet propagators, Σ(nT + τ) = Φ(τ) Σ(nT) Φ(τ)ᵀ + Q(τ), with
//! Σ((n+1)T) = M Σ(nT) Mᵀ + Q(T) and Q the covariance the bath injects (dΣ/dt =
//! AΣ + ΣAᵀ + diag(0, 2γk_BT/m), accumulated step by step with the Magnus propagators).
//! The start is the scene's initial state: the thermal level k_BT/(mω²), k_BT/m of the
//! bath (or of initial.thermal) plus the deterministic amplitude of initial.mode_k_index.
//! Stable modes add their thermal level Σ G_k k_BT/(mω_k²) as a constant background
//! (their modulated steady state differs from it at O(h)); zero modes are left out.
//! The crossing is searched at 32 phases per period, the period found by doubling and
//! bisection (the moments of unstable modes grow monotonically from period to period).
//!
//! ```
//! use granlat::scene::Scene;
//! let scene = Scene::from_toml_str(
//!     "name = \"e\"\n[lattice]\nsize = 8\nboundary = \"periodic\"\n[coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n[damping]\nrate = 0.05\n[forcing]\nrate_hz = 2.8284271247\ndepth = 0.2\n",
//!     "e.toml",
//! ).unwrap();
//! let a = granlat::jobs::excite(&scene, None).unwrap().remove(0).analysis;
//! // The principal tongue: f_mr is twice the (1,1)_T mode j = 4 of the 8 x 8 lattice,
//! // f_4 = f_BZ sin(4π/16) = √2 Hz, and that is the mode pumped hardest.
//! let f = a.modes[a.dominant].omega / (2.0 * std::f64::consts::PI);
//! assert!((f - 2f64.sqrt()).abs() < 1e-6, "{f}");
//! assert!(a.results[a.dominant].growth_rate > 0.0);
//! ```

mod chart;
mod melting;
mod modes;
pub mod traces;

pub use chart::{chart, chart_point_direct, Axis, ChartGrid, ChartPoint};
pub use melting::{melting_time, MELTING_LINDEMANN};
pub use modes::{distinct_frequencies, mode_set, nearest_11t_index, Drive, ModeBranch, ModeInfo};

use crate::floquet::FloquetResult;
use crate::lattice::Lattice;
use crate::modes::ModesError;
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::PI;

/// Largest ratio of the highest mode frequency to the modulation rate that the Floquet
/// analysis takes on (its cost grows with it).
pub const MAX_PERIOD_RATIO: f64 = 1000.0;

/// A scene's forcing analysed: every mode's Floquet result, the dominant mode, the
/// threshold depth and the predicted melting time ([`analyse`]).
#[derive(Debug, Clone)]
pub struct SceneAnalysis {
    /// The lattice.
    pub lattice: Lattice,
    /// The forcing and damping.
    pub drive: Drive,
    /// The modes (with the initial field's weights, if the scene has one).
    pub modes: Vec<ModeInfo>,
    /// Floquet result of each mode.
    pub results: Vec<FloquetResult>,
    /// Smallest depth at which a mode grows, None below 1.
    pub threshold: Option<f64>,
    /// The thermal level the growth starts from (the initial draw's, else the bath's).
    pub temperature: f64,
    /// Predicted time (s) at which ⟨γ_M⟩ reaches [`MELTING_LINDEMANN`], None if never.
    pub melting: Option<f64>,
    /// Why there is no melting time (None when there is one).
    pub no_melting: Option<NoMelting>,
    /// Index into `modes` of the fastest-growing oscillating mode, on whatever branch
    /// and wavevector it lies.
    pub dominant: usize,
    /// Index into `modes` of the fastest-growing (1,1)_T mode (periodic lattices; j ≥ 1),
    /// reported beside the dominant one: the mode the paper's Fig. 4 follows.
    pub dominant_11t: Option<usize>,
}

impl SceneAnalysis {
    /// Highest mode frequency (Hz).
    pub fn f_max(&self) -> f64 {
        self.modes.iter().map(|m| m.omega).fold(0.0, f64::max) / (2.0 * PI)
    }
}

/// Why an analysis predicts no melting time ([`SceneAnalysis::melting`] is None).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoMelting {
    /// No mode with a Lindemann weight grows: γ_M stays at its initial level.
    NoModeGrows,
    /// A mode grows, but from nothing: no temperature and no initial mode amplitude.
    NothingToGrow,
    /// γ_M does not reach the melting line within 2⁴⁰ forcing periods.
    BeyondHorizon,
}

/// Why a forcing analysis cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExciteError {
    /// The normal modes could not be computed.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// Every mode is a rigid motion.
    #[error("the lattice has no oscillating modes")]
    NoOscillatingModes,
}

/// The forcing `drive` of `lattice` analysed (linear stability): every mode's Floquet
/// result, the dominant mode, the threshold depth and the melting time from the thermal
/// level `temperature` (k_BT, m a² s⁻²; a bath keeps injecting it when `bath`) plus the
/// deterministic initial field `u0`, if any.
pub fn analyse(
    lattice: Lattice,
    drive: Drive,
    u0: Option<&[f64]>,
    temperature: f64,
    bath: bool,
) -> Result<SceneAnalysis, ExciteError> {
    let modes = mode_set(&lattice, u0)?;
    analyse_modes(lattice, drive, modes, temperature, bath)
}

/// [`analyse`] of the modes of `lattice` already computed ([`mode_set`]).
pub fn analyse_modes(
    lattice: Lattice,
    drive: Drive,
    modes: Vec<ModeInfo>,
    temperature: f64,
    bath: bool,
) -> Result<SceneAnalysis, ExciteError> {
    let results = growth(&modes, &drive);
    let threshold = threshold_depth(&modes, &drive);
    let melting = melting_time(&modes, &results, &drive, temperature, bath, lattice.mass);
    let no_melting = melting.is_none().then(|| {
        let growing = modes
            .iter()
            .zip(&results)
            .filter(|(m, r)| r.unstable && m.weight != 0.0);
        let seeded = growing.clone().any(|(m, _)| m.x0 != 0.0);
        if growing.count() == 0 {
            NoMelting::NoModeGrows
        } else if temperature == 0.0 && !seeded {
            NoMelting::NothingToGrow
        } else {
            NoMelting::BeyondHorizon
        }
    });
    // Rigid motions (zero modes) neither oscillate nor grow: they are not candidates.
    let max_omega = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
    let dominant = (0..modes.len())
        .filter(|&k| modes[k].omega > 1e-6 * max_omega)
        .max_by(|&a, &b| {
            results[a]
                .growth_rate
                .total_cmp(&results[b].growth_rate)
                .then(b.cmp(&a))
        })
        .ok_or(ExciteError::NoOscillatingModes)?;
    let fastest = |a: &usize, b: &usize| {
        results[*a]
            .growth_rate
            .total_cmp(&results[*b].growth_rate)
            .then(b.cmp(a))
    };
    let dominant_11t = (0..modes.len())
        .filter(|&k| modes[k].k_index.is_some() && modes[k].omega > 1e-6 * max_omega)
        .max_by(fastest);
    Ok(SceneAnalysis {
        lattice,
        drive,
        modes,
        results,
        threshold,
        temperature,
        melting,
        no_melting,
        dominant,
        dominant_11t,
    })
}

/// Floquet results of every mode (computed once per distinct frequency, in parallel;
/// the result does not depend on the thread count).
pub fn growth(modes: &[ModeInfo], drive: &Drive) -> Vec<FloquetResult> {
    let mut distinct: Vec<u64> = modes.iter().map(|m| m.omega.to_bits()).collect();
    distinct.sort_unstable();
    distinct.dedup();
    let results: Vec<FloquetResult> = distinct
        .par_iter()
        .map(|&b| drive.hill(f64::from_bits(b)).analyse())
        .collect();
    let table: HashMap<u64, FloquetResult> = distinct.into_iter().zip(results).collect();
    let max_w2 = modes.iter().fold(0.0f64, |a, m| a.max(m.omega * m.omega));
    modes
        .iter()
        .map(|m| {
            let r = table[&m.omega.to_bits()];
            if m.omega * m.omega <= crate::modes::ZERO_TOL * max_w2 {
                // A rigid motion (zero mode): nothing restores it, so nothing pumps it.
                FloquetResult {
                    unstable: false,
                    growth_rate: r.growth_rate.min(0.0),
                    ..r
                }
            } else {
                r
            }
        })
        .collect()
}

/// The smallest depth h ≤ 1 at which any mode is unstable at this f_mr and damping.
pub fn threshold_depth(modes: &[ModeInfo], drive: &Drive) -> Option<f64> {
    let mut distinct: Vec<u64> = modes
        .iter()
        .filter(|m| m.omega > 0.0)
        .map(|m| m.omega.to_bits())
        .collect();
    distinct.sort_unstable();
    distinct.dedup();
    distinct
        .par_iter()
        .filter_map(|&b| drive.hill(f64::from_bits(b)).threshold_depth(1.0, 64))
        .collect::<Vec<f64>>()
        .into_iter()
        .reduce(f64::min)
}
