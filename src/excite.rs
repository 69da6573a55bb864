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
//! let a = granlat::excite::analyse_scene(&scene).unwrap();
//! // The principal tongue: f_mr is twice the (1,1)_T mode j = 4 of the 8 x 8 lattice,
//! // f_4 = f_BZ sin(4π/16) = √2 Hz, and that is the mode pumped hardest.
//! let f = a.modes[a.dominant].omega / (2.0 * std::f64::consts::PI);
//! assert!((f - 2f64.sqrt()).abs() < 1e-6, "{f}");
//! assert!(a.results[a.dominant].growth_rate > 0.0);
//! ```

use crate::dynamics::Forcing;
use crate::floquet::{FloquetResult, Hill, ACCURATE_STEPS};
use crate::lattice::Boundary;
use crate::lattice::Lattice;
use crate::mat2::{expm, mul, Mat2, IDENTITY};
use crate::modes::{self, bloch, path, ModesError};
use crate::observe;
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::PI;

/// The melting value of γ_M.
pub const MELTING_LINDEMANN: f64 = 0.1;

/// One normal mode as the excitation analysis needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeInfo {
    /// ω in s⁻¹.
    pub omega: f64,
    /// G_k: γ_M per unit x_k² (a⁻² per length²).
    pub weight: f64,
    /// Deterministic initial amplitude x_k(0) (ẋ_k(0) = 0).
    pub x0: f64,
    /// j if this is the (1,1)_T mode k_j = j 4π/(√2 a n) of a periodic lattice.
    pub k_index: Option<usize>,
}

/// The normal modes of `lattice` with their γ_M weights and the projection of the
/// initial displacement `u0` (if any). Periodic: Bloch modes (any n); otherwise the
/// dense eigenmodes (n ≤ 64).
pub fn mode_set(lattice: &Lattice, u0: Option<&[f64]>) -> Result<Vec<ModeInfo>, ModesError> {
    let n = lattice.size;
    let a = lattice.spacing;
    if lattice.boundary == Boundary::Periodic {
        let sites = (n * n) as f64;
        let gamma_m0 = u0.map(|u| observe::lindemann(u, &observe::nearest_pairs(lattice), a));
        let mut out = Vec::with_capacity(2 * n * n);
        for ([jx, jy], q) in bloch::allowed_wavevectors(lattice) {
            let g = (1.0 - (q[0] * a).cos()) + (1.0 - (q[1] * a).cos());
            let m = bloch::modes_at(lattice, q);
            let diagonal = jx == jy && jx <= n / 2;
            for (s, w2) in m.omega_sq.iter().enumerate() {
                let p = m.polarization[s];
                let transverse = diagonal && (p[0] + p[1]).abs() < 1e-9;
                let weight = g / (sites * a * a);
                // A (1,1)_T standing wave is one real mode of the periodic lattice.
                let x0 = match (gamma_m0, transverse) {
                    (Some(g0), true) if weight > 0.0 && g0 > 0.0 => (g0 / weight).sqrt(),
                    _ => 0.0,
                };
                out.push(ModeInfo {
                    omega: w2.max(0.0).sqrt(),
                    weight,
                    x0: if transverse { x0 } else { 0.0 },
                    k_index: transverse.then_some(jx),
                });
            }
        }
        // Only the standing wave's own k carries amplitude (its γ_M is all of u0's).
        if let Some(u) = u0 {
            let power = observe::mode_power_11t(u, lattice);
            for m in &mut out {
                if let Some(j) = m.k_index {
                    if power[j] <= 1e-30 {
                        m.x0 = 0.0;
                    }
                }
            }
        }
        return Ok(out);
    }
    let nm = modes::finite_modes(lattice, true)?;
    // `finite_modes` was asked for vectors, so they are present.
    let v = nm.vectors.as_ref().expect("eigenvectors were requested");
    let pairs = observe::nearest_pairs(lattice);
    let dof = lattice.dof();
    Ok(nm
        .omega_sq
        .iter()
        .enumerate()
        .map(|(k, w2)| {
            let weight = pairs
                .iter()
                .map(|&(p, q)| {
                    (v[(2 * p, k)] - v[(2 * q, k)]).powi(2)
                        + (v[(2 * p + 1, k)] - v[(2 * q + 1, k)]).powi(2)
                })
                .sum::<f64>()
                / (pairs.len().max(1) as f64 * a * a);
            let x0 = u0.map_or(0.0, |u| (0..dof).map(|p| u[p] * v[(p, k)]).sum());
            ModeInfo {
                omega: w2.max(0.0).sqrt(),
                weight,
                x0,
                k_index: None,
            }
        })
        .collect())
}

/// The parametric forcing (the lattice ODE's own [`Forcing`]; its phase does not change
/// a Floquet multiplier) and the damping the analysis applies to every mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The spring modulation 1 + h cos(Ω t + ϕ).
    pub forcing: Forcing,
    /// γ in s⁻¹.
    pub gamma: f64,
}

impl Drive {
    fn hill(&self, omega: f64) -> Hill {
        Hill {
            omega,
            gamma: self.gamma,
            depth: self.forcing.depth,
            drive: self.forcing.omega,
        }
    }

    /// The drive of a scene's `[forcing]` (rate and depth) and `[damping]`.
    pub fn from_scene(scene: &crate::scene::Scene) -> Result<Drive, String> {
        let f = scene.forcing.as_ref().ok_or(
            "excite needs a [forcing] section (rate_hz and depth): `granlat template` shows it",
        )?;
        let (depth, phase) = f.depth_and_phase();
        Ok(Drive {
            forcing: Forcing {
                depth,
                omega: 2.0 * PI * f.rate_hz,
                phase,
            },
            gamma: scene.damping.rate,
        })
    }
}

/// Largest ratio of the highest mode frequency to the modulation rate that the Floquet
/// analysis takes on (its cost grows with it).
pub const MAX_PERIOD_RATIO: f64 = 1000.0;

/// A scene's forcing analysed: every mode's Floquet result, the dominant mode, the
/// threshold depth and the predicted melting time ([`analyse_scene`]).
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
    /// Why there is no melting time, in words (None when there is one).
    pub melting_note: Option<String>,
    /// Index into `modes` of the fastest-growing oscillating mode.
    pub dominant: usize,
}

impl SceneAnalysis {
    /// Highest mode frequency (Hz).
    pub fn f_max(&self) -> f64 {
        self.modes.iter().map(|m| m.omega).fold(0.0, f64::max) / (2.0 * PI)
    }
}

/// Analyse the forcing of `scene` (linear stability: the quartic term is ignored).
pub fn analyse_scene(scene: &crate::scene::Scene) -> Result<SceneAnalysis, String> {
    let drive = Drive::from_scene(scene)?;
    let lattice = Lattice::from_scene(scene);
    // One modulation period is integrated in steps of the fastest mode: the cost grows
    // as f_max / f_mr, so a slow modulation is refused before it runs for hours.
    let f_max = crate::dynamics::max_bloch_omega(&lattice) / (2.0 * PI);
    let f_mr = drive.forcing.omega / (2.0 * PI);
    if f_max / f_mr > MAX_PERIOD_RATIO {
        return Err(format!(
            "forcing.rate_hz = {} is too slow for the Floquet analysis: the highest mode ({} Hz) is {:.0} times faster, above {MAX_PERIOD_RATIO} (the cost grows with that ratio; the modulation is then adiabatic): raise forcing.rate_hz above {} Hz",
            crate::io::num(f_mr),
            crate::io::sig(f_max, 4),
            f_max / f_mr,
            crate::io::sig(f_max / MAX_PERIOD_RATIO, 3)
        ));
    }
    let u0 = scene
        .initial
        .as_ref()
        .and_then(|i| match (i.mode_k_index, i.mode_amplitude) {
            (Some(j), Some(a)) => {
                Some(crate::lattice::DisplacementField::mode_11t(&lattice, j, a).u)
            }
            _ => None,
        });
    let modes = mode_set(&lattice, u0.as_deref()).map_err(|e| e.to_string())?;
    let results = growth(&modes, &drive);
    let threshold = threshold_depth(&modes, &drive);
    let temperature = match scene.initial_temperature() {
        t if t > 0.0 => t,
        _ => scene.bath.as_ref().map_or(0.0, |b| b.temperature),
    };
    let melting = melting_time(
        &modes,
        &results,
        &drive,
        temperature,
        scene.bath.is_some(),
        lattice.mass,
    );
    let melting_note = melting.is_none().then(|| {
        let growing = modes
            .iter()
            .zip(&results)
            .filter(|(m, r)| r.unstable && m.weight != 0.0);
        let seeded = growing.clone().any(|(m, _)| m.x0 != 0.0);
        if growing.count() == 0 {
            "no mode grows at this forcing: γ_M stays at its initial level".to_string()
        } else if temperature == 0.0 && !seeded {
            "a mode grows, but from nothing: the scene has no temperature and no initial mode amplitude; give [bath] temperature (or [initial] thermal = true with a bath) or [initial] mode_k_index and mode_amplitude".to_string()
        } else {
            format!("γ_M does not reach {MELTING_LINDEMANN} within 2^40 forcing periods")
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
        .ok_or("the lattice has no oscillating modes")?;
    Ok(SceneAnalysis {
        lattice,
        drive,
        modes,
        results,
        threshold,
        temperature,
        melting,
        melting_note,
        dominant,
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
            if m.omega * m.omega <= modes::ZERO_TOL * max_w2 {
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

/// Phases per period at which γ_M is evaluated.
const PHASES: usize = 32;

/// Propagators Φ(τ_j) and injected covariances Q(τ_j) at τ_j = jT/PHASES, j = 1..=PHASES,
/// for noise intensity `noise` = 2γk_BT/m.
fn phase_maps(hill: &Hill, noise: f64) -> Vec<(Mat2, Mat2)> {
    let per_phase = (hill.steps(ACCURATE_STEPS) / PHASES).max(4);
    let dt = hill.period() / (PHASES * per_phase) as f64;
    let (r, w) = (3f64.sqrt() / 6.0, 3f64.sqrt() / 12.0 * dt * dt);
    let stiff = |t: f64| hill.omega * hill.omega * (1.0 + hill.depth * (hill.drive * t).cos());
    let mut phi = IDENTITY;
    let mut q = [[0.0; 2]; 2];
    let mut out = Vec::with_capacity(PHASES);
    for j in 0..PHASES {
        for s in 0..per_phase {
            let t = (j * per_phase + s) as f64 * dt;
            let (p1, p2) = (stiff(t + (0.5 - r) * dt), stiff(t + (0.5 + r) * dt));
            let a1 = [[0.0, 1.0], [-p1, -hill.gamma]];
            let a2 = [[0.0, 1.0], [-p2, -hill.gamma]];
            let (x, y) = (mul(&a2, &a1), mul(&a1, &a2));
            let mut m = [[0.0; 2]; 2];
            let mut mh = [[0.0; 2]; 2];
            for i in 0..2 {
                for k in 0..2 {
                    m[i][k] = 0.5 * dt * (a1[i][k] + a2[i][k]) + w * (x[i][k] - y[i][k]);
                    mh[i][k] = 0.5 * m[i][k];
                }
            }
            let e = expm(&m);
            // Noise over the step, midpoint rule: E_½ diag(0, noise Δ) E_½ᵀ.
            let eh = expm(&mh);
            let d = [
                [eh[0][1] * eh[0][1], eh[0][1] * eh[1][1]],
                [eh[1][1] * eh[0][1], eh[1][1] * eh[1][1]],
            ];
            q = add(&sandwich(&e, &q), &scale(&d, noise * dt));
            phi = mul(&e, &phi);
        }
        out.push((phi, q));
    }
    out
}

fn add(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [a[0][0] + b[0][0], a[0][1] + b[0][1]],
        [a[1][0] + b[1][0], a[1][1] + b[1][1]],
    ]
}
fn scale(a: &Mat2, s: f64) -> Mat2 {
    [[a[0][0] * s, a[0][1] * s], [a[1][0] * s, a[1][1] * s]]
}
/// e S eᵀ.
fn sandwich(e: &Mat2, s: &Mat2) -> Mat2 {
    let et = [[e[0][0], e[1][0]], [e[0][1], e[1][1]]];
    mul(&mul(e, s), &et)
}

/// Per unstable mode: its weight, the period map and the initial moments.
struct Grower {
    weight: f64,
    phases: Vec<(Mat2, Mat2)>,
    sigma0: Mat2,
}

impl Grower {
    /// Moments after `n` whole periods: (M, Q)ⁿ applied to Σ₀ by binary powering.
    fn after(&self, n: u64) -> Mat2 {
        let (m, q) = self.phases[PHASES - 1];
        let (mut pm, mut pq) = (IDENTITY, [[0.0; 2]; 2]); // accumulated map for the bits so far
        let (mut bm, mut bq) = (m, q); // map of 2^k periods
        let mut k = n;
        while k > 0 {
            if k & 1 == 1 {
                // Apply the accumulated map, then 2^k more periods.
                pq = add(&sandwich(&bm, &pq), &bq);
                pm = mul(&bm, &pm);
            }
            bq = add(&sandwich(&bm, &bq), &bq);
            bm = mul(&bm, &bm);
            k >>= 1;
        }
        add(&sandwich(&pm, &self.sigma0), &pq)
    }

    /// γ_M contribution at phase j (1..=PHASES) of the period after moments `s`.
    fn at(&self, s: &Mat2, j: usize) -> f64 {
        let (phi, q) = self.phases[j - 1];
        self.weight * add(&sandwich(&phi, s), &q)[0][0]
    }
}

/// Predicted time (s) at which ⟨γ_M⟩ first reaches [`MELTING_LINDEMANN`], or None.
/// `temperature` is k_BT of the initial thermal level; `bath` whether the bath keeps
/// injecting noise; `mass` the site mass.
pub fn melting_time(
    modes: &[ModeInfo],
    results: &[FloquetResult],
    drive: &Drive,
    temperature: f64,
    bath: bool,
    mass: f64,
) -> Option<f64> {
    let max_w2 = modes.iter().fold(0.0f64, |m, k| m.max(k.omega * k.omega));
    let zero = |m: &ModeInfo| m.omega * m.omega <= modes::ZERO_TOL * max_w2;
    let noise = if bath {
        2.0 * drive.gamma * temperature / mass
    } else {
        0.0
    };
    let thermal = |m: &ModeInfo| temperature / (mass * m.omega * m.omega);
    let mut background = 0.0;
    let mut stable_initial = 0.0;
    let mut growers = Vec::new();
    for (m, r) in modes.iter().zip(results) {
        if zero(m) || m.weight == 0.0 {
            continue;
        }
        if r.unstable {
            let sigma0 = [[m.x0 * m.x0 + thermal(m), 0.0], [0.0, temperature / mass]];
            growers.push(Grower {
                weight: m.weight,
                phases: Vec::new(),
                sigma0,
            });
        } else {
            background += m.weight * thermal(m);
            stable_initial += m.weight * m.x0 * m.x0;
        }
    }
    // Phase maps only for the distinct unstable frequencies.
    let mut cache: HashMap<u64, Vec<(Mat2, Mat2)>> = HashMap::new();
    for (g, (m, _)) in growers.iter_mut().zip(
        modes
            .iter()
            .zip(results)
            .filter(|(m, r)| !zero(m) && m.weight != 0.0 && r.unstable),
    ) {
        g.phases = cache
            .entry(m.omega.to_bits())
            .or_insert_with(|| phase_maps(&drive.hill(m.omega), noise))
            .clone();
    }
    let period = 2.0 * PI / drive.forcing.omega;
    let level = |n: u64, j: usize| -> f64 {
        background + growers.iter().map(|g| g.at(&g.after(n), j)).sum::<f64>()
    };
    let initial: f64 = background
        + stable_initial
        + growers
            .iter()
            .map(|g| g.weight * g.sigma0[0][0])
            .sum::<f64>();
    if initial >= MELTING_LINDEMANN {
        return Some(0.0);
    }
    if growers.is_empty() {
        return None;
    }
    let peak = |n: u64| (1..=PHASES).map(|j| level(n, j)).fold(0.0, f64::max);
    // Doubling to a period whose peak exceeds the value, then bisection on whole periods.
    let mut hi = 1u64;
    while peak(hi) < MELTING_LINDEMANN {
        if hi >= 1 << 40 {
            return None;
        }
        hi *= 2;
    }
    let mut lo = 0u64;
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if peak(mid) >= MELTING_LINDEMANN {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // The crossing lies within the period ending at phase PHASES of `lo` … of `hi`:
    // scan the phases of period `lo` (moments after `lo` periods), interpolate linearly.
    let n = if peak(lo) >= MELTING_LINDEMANN {
        lo
    } else {
        hi
    };
    let start = if n == 0 {
        initial
    } else {
        level(n - 1, PHASES)
    };
    let mut prev = (0.0, start);
    for j in 1..=PHASES {
        let value = level(n, j);
        let tau = j as f64 / PHASES as f64;
        if value >= MELTING_LINDEMANN {
            let f = (MELTING_LINDEMANN - prev.1) / (value - prev.1);
            return Some((n as f64 + prev.0 + f * (tau - prev.0)) * period);
        }
        prev = (tau, value);
    }
    Some((n as f64 + 1.0) * period)
}

/// The (1,1)_T index of the wavenumber nearest a mode with ω (periodic lattices), for
/// reporting: the j of f_BZ |sin(π j/n)| closest to ω/2π.
pub fn nearest_11t_index(lattice: &Lattice, omega: f64) -> usize {
    let n = lattice.size;
    (0..=n / 2)
        .min_by(|&a, &b| {
            let f = |j: usize| {
                (bloch::branch_11t_hz(lattice, path::k_11t(j, n, lattice.spacing))
                    - omega / (2.0 * PI))
                    .abs()
            };
            f(a).total_cmp(&f(b))
        })
        .unwrap_or(0)
}

/// The distinct non-zero ω of the modes, ascending; values within 1e-12 relative (the
/// rounding of symmetry-equivalent Bloch vectors) count once.
pub fn distinct_frequencies(modes: &[ModeInfo]) -> Vec<f64> {
    let mut omegas: Vec<f64> = modes.iter().map(|m| m.omega).filter(|&w| w > 0.0).collect();
    omegas.sort_by(f64::total_cmp);
    omegas.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
    omegas
}

/// One point of the stability chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartPoint {
    /// f_mr in Hz.
    pub rate_hz: f64,
    /// Depth h.
    pub depth: f64,
    /// Largest growth rate over the modes (s⁻¹).
    pub max_growth_rate: f64,
    /// ω of the mode with that rate.
    pub dominant_omega: f64,
    /// Whether some mode is unstable without damping (γ = 0).
    pub unstable_undamped: bool,
}

/// The grid of a stability chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartGrid {
    /// f_mr (Hz): the columns.
    pub rate: Axis,
    /// Depth h: the rows.
    pub depth: Axis,
}

/// One axis of the chart: `steps` evenly spaced values from `lo` to `hi` inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values (at least 2).
    pub steps: usize,
}

/// Evaluate the chart: for every (f_mr, h) the largest Floquet growth rate over the
/// distinct mode frequencies (damping γ), and the γ = 0 stability, with
/// [`crate::floquet::CHART_STEPS`] (tr M to ≲ 1e-6). Rows in parallel; points in row-major
/// order (depth outer, rate inner), independent of the thread count.
pub fn chart(modes: &[ModeInfo], gamma: f64, grid: &ChartGrid) -> Vec<ChartPoint> {
    let omegas = distinct_frequencies(modes);
    let Axis {
        lo: r0,
        hi: r1,
        steps: nr,
    } = grid.rate;
    let Axis {
        lo: d0,
        hi: d1,
        steps: nd,
    } = grid.depth;
    let at = |lo: f64, hi: f64, n: usize, i: usize| {
        if n <= 1 {
            lo
        } else {
            lo + (hi - lo) * i as f64 / (n - 1) as f64
        }
    };
    (0..nd)
        .into_par_iter()
        .flat_map_iter(|row| {
            let depth = at(d0, d1, nd, row);
            let omegas = &omegas;
            (0..nr).map(move |col| {
                let rate_hz = at(r0, r1, nr, col);
                let drive = 2.0 * PI * rate_hz;
                let mut best = (-0.5 * gamma, 0.0);
                let mut undamped = false;
                for &omega in omegas {
                    let h = Hill {
                        omega,
                        gamma,
                        depth,
                        drive,
                    };
                    use crate::floquet::{grows, CHART_STEPS};
                    let steps = h.steps(CHART_STEPS);
                    let r = h.analyse_with(steps);
                    if r.growth_rate > best.0 {
                        best = (r.growth_rate, omega);
                    }
                    // Damping only shrinks the tongues: damped-unstable implies undamped-unstable.
                    if !undamped {
                        undamped = r.unstable
                            || (depth != 0.0 && grows(Hill { gamma: 0.0, ..h }.trace(steps), 1.0));
                    }
                }
                ChartPoint {
                    rate_hz,
                    depth,
                    max_growth_rate: best.0,
                    dominant_omega: best.1,
                    unstable_undamped: undamped,
                }
            })
        })
        .collect()
}
