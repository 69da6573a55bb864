//! Method and step for a run: the choice `auto` makes (module docs of
//! [`crate::simulation`]), the step a fixed-step method needs under forcing, and the
//! predicted cost per right-hand-side evaluation.

use super::SimulationError;
use crate::dynamics::integrate::{self, analysis, dormand_prince, Method, Settings};
use crate::dynamics::{State, System};
use crate::io::sig;
use crate::scene::{IntegratorChoice, RunSection};

/// Method and step for a run section from `initial` (see the module docs for `auto`).
pub fn choose_settings(
    system: &System,
    run: &RunSection,
    initial: &State,
    omega_max: f64,
) -> Result<Settings, SimulationError> {
    let dt = 1.0 / run.sample_hz;
    let samples = (run.duration * run.sample_hz * (1.0 + 1e-12)).floor() as usize;
    if samples == 0 {
        return Err(SimulationError::TooShort {
            duration: run.duration,
            dt,
        });
    }
    let thermal = system.bath.is_some();
    let gamma = system.damping;
    let step_for = |m: Method| {
        analysis::step_for_tolerance(
            m,
            omega_max,
            gamma,
            thermal,
            run.duration,
            run.tolerance,
            dt,
        )
        .ok_or(SimulationError::NoStep {
            method: m.name(),
            tolerance: run.tolerance,
            duration: run.duration,
        })
    };
    let (mut chosen_step, mut rtol_used) = (None, run.tolerance);
    let method = match run.integrator {
        IntegratorChoice::Modal => Method::Dop853, // not reached: from_scene maps it to auto
        IntegratorChoice::Auto if thermal => Method::Verlet,
        IntegratorChoice::Auto => {
            // Fewest predicted seconds at equal predicted fastest-mode error: the
            // fixed-step methods at the step the tolerance (and the forcing) allow, the
            // in-place pairs at the rtol their pilot needs.
            let mut best: Option<(f64, Method, f64)> = None;
            let mut consider = |cost: f64, m: Method, setting: f64| {
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, m, setting));
                }
            };
            // A conservative lattice gets a symplectic splitting: its energy error stays
            // bounded over any duration, where rk4's and the pairs' drifts secularly
            // (and an anharmonic lattice's faster than the harmonic pilot predicts).
            let conservative = gamma == 0.0 && system.forcing.is_none();
            let fixed: &[Method] = if conservative {
                &[Method::Verlet, Method::Yoshida4]
            } else {
                &[Method::Verlet, Method::Yoshida4, Method::Rk4]
            };
            for &m in fixed {
                let Ok(mut h) = step_for(m) else { continue };
                if m == Method::Yoshida4 && gamma > 0.0 {
                    h = h.min(1.0 / gamma);
                }
                let mut trial = Settings {
                    method: m,
                    step: h,
                    tolerance: run.tolerance,
                    sample_hz: run.sample_hz,
                    samples,
                };
                if let Some(f) = system.forcing {
                    if forced_step(system, f, &mut trial, false, run.duration).is_err() {
                        continue;
                    }
                }
                let evals = m.evals_per_step().unwrap_or(1) as f64
                    * trial.steps_per_sample() as f64
                    * samples as f64;
                consider(evals * evaluation_seconds(system, m), m, trial.step);
            }
            // A given run.step asks for a fixed-step method.
            let pairs = if run.step.is_some() || conservative {
                &[][..]
            } else {
                &PAIRS[..]
            };
            let amplitude = pilot_amplitude(initial, omega_max);
            for &m in pairs {
                let Some(pair) = m.pair() else { continue };
                if m == Method::Dop853Nystrom && !integrate::nystrom_applies(gamma, omega_max) {
                    continue;
                }
                if let Some(p) = analysis::adaptive_pilot(
                    pair,
                    omega_max,
                    amplitude,
                    run.duration,
                    run.tolerance,
                ) {
                    let evals = pair_evals(pair, p.evaluations, samples);
                    consider(evals * evaluation_seconds(system, m), m, p.rtol);
                }
            }
            match best {
                Some((_, m, setting)) if m.is_fixed_step() => {
                    chosen_step = Some(setting);
                    m
                }
                Some((_, m, rtol)) => {
                    rtol_used = rtol;
                    m
                }
                None => Method::Dop853,
            }
        }
        c => Method::from_choice(c).unwrap_or(Method::Dop853),
    };
    let step = match (method.is_fixed_step(), run.step, chosen_step) {
        (true, Some(h), _) => h,
        (true, None, Some(h)) => h,
        (true, None, None) => step_for(method)?,
        (false, _, _) => dt,
    };
    Ok(Settings {
        method,
        step,
        tolerance: rtol_used,
        sample_hz: run.sample_hz,
        samples,
    })
}

/// The amplitude of a pair's pilot: the state's largest displacement or velocity/ω_max
/// (1 for a state at rest, which the springs alone never leave).
pub(super) fn pilot_amplitude(s: &State, omega_max: f64) -> f64 {
    let a = state_amplitude(s, omega_max);
    if a > 0.0 && a.is_finite() {
        a
    } else {
        1.0
    }
}

/// The largest |u| or |u̇|/ω_max of a state (a; 0 at rest).
pub(super) fn state_amplitude(s: &State, omega_max: f64) -> f64 {
    s.u.iter()
        .map(|x| x.abs())
        .chain(s.v.iter().map(|v| v.abs() / omega_max))
        .fold(0.0, f64::max)
}

/// Largest ratio of an adaptive pair's tolerance to the state's amplitude without a
/// warning.
pub(super) const COARSE_TOLERANCE: f64 = 0.01;

/// The in-place pairs `auto` considers (the Nyström form of DOP853 takes DOP853's steps
/// at a lower cost per evaluation, so it replaces it wherever it applies).
pub(super) const PAIRS: [Method; 3] = [Method::Dopri5, Method::Dop853, Method::Dop853Nystrom];

/// Evaluations of a run of `pair` whose steps take `stepping` evaluations and hold
/// `samples` samples: DOP853's dense output costs 3 more in every step that holds one
/// (DOPRI5's none); a step takes 6 (DOPRI5) or 12 (DOP853) with FSAL.
pub(super) fn pair_evals(pair: dormand_prince::Pair, stepping: f64, samples: usize) -> f64 {
    match pair {
        dormand_prince::Pair::Dopri5 => stepping,
        dormand_prince::Pair::Dop853 => stepping + 3.0 * (stepping / 12.0).min(samples as f64),
    }
}

/// Seconds of one right-hand side evaluation of `method` on `system`, stage work
/// included: a fixed [`EVALUATION_OVERHEAD`] plus (method overhead + force law + the
/// bath's draws) × degrees of freedom, in ns per degree of freedom measured by
/// `granlat bench tradeoff` on the 34 x 34 lattice (one thread):
/// forces 1.3 (harmonic stencil), 7.1 (geometric stencil), 5.2 and 12 (the bond-table
/// gather of fixed and free lattices); the step's own work 0.8 (the splittings), 2.3
/// (rk4, dopri5), 2.2 (dop853), 1.4 (dop853_nystrom: one sum of displacement-sized vectors per stage),
/// 14 (ode_solvers, which allocates every stage).
pub fn evaluation_seconds(system: &System, method: Method) -> f64 {
    let periodic = system.lattice.boundary == crate::lattice::Boundary::Periodic;
    let forces = match (system.forces.is_linear(), periodic) {
        (true, true) => 1.3,
        (false, true) => 7.1,
        (true, false) => 5.2,
        (false, false) => 12.0,
    };
    let stage = match method {
        Method::Verlet | Method::Yoshida4 => 0.8,
        Method::Rk4 | Method::Dopri5 => 2.3,
        Method::Dop853 => 2.2,
        Method::Dop853Nystrom => 1.4,
        Method::OdeSolversDopri5 | Method::OdeSolversDop853 => 14.0,
    };
    // A Langevin bath draws one Gaussian per velocity per step (BAOAB; ~5.5 ns each).
    let bath = if system.bath.is_some() { 5.5 } else { 0.0 };
    EVALUATION_OVERHEAD + 1e-9 * (forces + stage + bath) * system.dof() as f64
}

/// Fixed cost (s) of one evaluation besides its per-dof work: the step's bookkeeping and
/// the stencil's row set-up (measured on 6 x 6 to 64 x 64 verlet runs on this machine:
/// 0.8 µs per step at 72 dof, 28 µs at 8 192).
pub const EVALUATION_OVERHEAD: f64 = 0.4e-6;

/// Fewest steps per modulation period of a fixed-step run under forcing.
pub(super) const MODULATION_STEPS: f64 = 20.0;

/// ", taken as T s (the sampling interval in k steps)" when the step taken differs from
/// the one given, for the messages.
pub(super) fn taken(given: f64, step: f64) -> String {
    if (given - step).abs() <= 1e-12 * given.abs() {
        String::new()
    } else {
        format!(
            " (taken as {} s: whole steps fill each sampling interval)",
            sig(step, 4)
        )
    }
}

/// A factor for the messages: its value, or "more than 1e300" beyond a double.
pub(super) fn big(x: f64) -> String {
    if x.is_finite() {
        sig(x, 3)
    } else {
        "more than 1e308".into()
    }
}

/// Largest relative amplitude error the numerical parametric resonance of a fixed step
/// may add over a run (e^{Δσ T} − 1).
pub(super) const FORCED_AMPLITUDE_ERROR: f64 = 0.1;

/// The worst excess growth rate (s⁻¹) of `method` at step `h` over the exact Floquet
/// rate, on 16 mode frequencies spanning the lattice's spectrum under `forcing`.
pub(super) fn forced_excess(
    system: &System,
    f: crate::dynamics::Forcing,
    method: Method,
    h: f64,
) -> f64 {
    let w_max = system.omega_max();
    (1..=16)
        .filter_map(|i| {
            let w = w_max * i as f64 / 16.0;
            let num = crate::dynamics::integrate::analysis::forced_growth_rate(
                method,
                w,
                system.damping,
                f,
                h,
            )?;
            let exact = crate::floquet::Hill {
                omega: w,
                gamma: system.damping,
                depth: f.depth,
                drive: f.omega,
            }
            .analyse()
            .growth_rate;
            Some(num - exact)
        })
        .fold(0.0, f64::max)
}

/// A fixed step under forcing must not resonate with the modulation (the discrete map
/// of a modulated oscillator has its own Floquet tongues, inside the bare stability
/// limit): it must resolve the modulation ([`MODULATION_STEPS`] per period), and its
/// growth over the run may exceed the exact one by at most [`FORCED_AMPLITUDE_ERROR`]. A chosen step is refused with one that works; an `auto`
/// step is halved until it holds.
pub(super) fn forced_step(
    system: &System,
    f: crate::dynamics::Forcing,
    settings: &mut Settings,
    explicit: bool,
    duration: f64,
) -> Result<(), SimulationError> {
    let allowed = (1.0 + FORCED_AMPLITUDE_ERROR).ln() / duration;
    let method = settings.method;
    let mut h = settings.effective_step();
    // The modulation itself must be resolved: a step near its period aliases it.
    let resolved = |h: f64| h * f.omega / (2.0 * std::f64::consts::PI) <= 1.0 / MODULATION_STEPS;
    let excess = |h: f64| {
        if resolved(h) {
            forced_excess(system, f, method, h)
        } else {
            f64::INFINITY
        }
    };
    let first = excess(h);
    if first <= allowed {
        return Ok(());
    }
    let refusal = |suggest: f64| {
        let (given, step) = (settings.step, settings.effective_step());
        if first.is_finite() {
            SimulationError::ForcedResonance {
                method: method.name(),
                given,
                step,
                excess: first,
                factor: (first * duration).exp(),
                suggest,
            }
        } else {
            SimulationError::ForcingUnresolved {
                method: method.name(),
                given,
                step,
                period: 2.0 * std::f64::consts::PI / f.omega,
                suggest,
            }
        }
    };
    for _ in 0..16 {
        h *= 0.5;
        if excess(h) <= allowed {
            if explicit {
                return Err(refusal(h));
            }
            settings.step = h;
            return Ok(());
        }
    }
    Err(refusal(h))
}
