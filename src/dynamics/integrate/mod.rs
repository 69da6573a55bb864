//! Time integration of a [`Model`] (the lattice [`System`], or a single oscillator for
//! the step analysis), sampled at fixed times t_k = t₀ + k/f_s.
//!
//! | method | kind | order | force evaluations | bath |
//! |---|---|---|---|---|
//! | `verlet` | Strang splitting, exact damping (BAOAB with a bath) | 2 | 1 per step | yes |
//! | `yoshida4` | Yoshida composition of the Strang step | 4 | 3 per step | no |
//! | `rk4` | classical Runge–Kutta | 4 | 4 per step | no |
//! | `dopri5` | adaptive Dormand–Prince 5(4), in place | 5 | adaptive | no |
//! | `dop853` | adaptive Dormand–Prince 8(5,3), in place | 8 | adaptive | no |
//! | `dop853_nystrom` | the same pair in Nyström form, damping transformed away per step | 8 | adaptive | no |
//! | `ode_solvers_dopri5`, `ode_solvers_dop853` | the same pairs from ode_solvers (reference) | 5, 8 | adaptive | no |
//!
//! Fixed steps are h = (1/f_s)/m with m an integer, so samples fall on steps. Before a
//! fixed-step run, the step is checked against the method's stability limit for the
//! fastest mode (√(1+h_mod) ω_max), found from the method's exact one-step matrix on
//! ẍ = −ω² x − γ ẋ (see [`analysis`]); an unstable step is an error that names a
//! stable one. `auto` picks the method and step of least cost whose predicted phase
//! error of the fastest mode over the run is within `run.tolerance`.

pub mod adaptive;
pub mod analysis;
pub mod dormand_prince;
pub mod first_order;
pub mod nystrom;
pub mod rk4;
pub mod splitting;
mod stage_sums;
pub mod tableau;

use super::State;
use super::System;
use serde::Deserialize;

/// Time integrator named by `run.integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorChoice {
    /// Let the planner choose one that meets `run.tolerance`.
    Auto,
    /// Strang splitting (velocity Verlet with exact damping; BAOAB with a bath).
    Verlet,
    /// Fourth-order Yoshida composition of the Verlet step.
    Yoshida4,
    /// Classical fixed-step Runge–Kutta.
    Rk4,
    /// Adaptive Dormand–Prince 5(4), in place.
    Dopri5,
    /// Adaptive Dormand–Prince 8(5,3), in place.
    Dop853,
    /// Dormand–Prince 8(5,3) in Nyström form, the damping transformed away per step.
    #[serde(rename = "dop853_nystrom")]
    Dop853Nystrom,
    /// Dormand–Prince 5(4) of the ode_solvers crate (the reference).
    #[serde(rename = "ode_solvers_dopri5")]
    OdeSolversDopri5,
    /// Dormand–Prince 8(5,3) of the ode_solvers crate (the reference).
    #[serde(rename = "ode_solvers_dop853")]
    OdeSolversDop853,
    /// Exact mode-by-mode propagation of a linear lattice.
    Modal,
}

/// What an integrator needs to know about the equations of motion
/// `ü = a(u, t) − γ u̇ + √(2γ k_B T/m) ξ`.
pub trait Model: Sync {
    /// Spring accelerations a(u, t) into `out`.
    fn accelerations(&self, u: &[f64], t: f64, out: &mut [f64]);
    /// `out = factor · a(u, t) + diag · u` (the accelerations of the Nyström form's
    /// transformed system); by default a second pass after [`Model::accelerations`].
    fn accelerations_affine(&self, u: &[f64], t: f64, factor: f64, diag: f64, out: &mut [f64]) {
        self.accelerations(u, t, out);
        for (o, ui) in out.iter_mut().zip(u) {
            *o = factor * *o + diag * ui;
        }
    }
    /// γ in s⁻¹.
    fn damping(&self) -> f64;
    /// k_B T (0 without a bath).
    fn temperature(&self) -> f64;
    /// Site mass m.
    fn mass(&self) -> f64;
    /// Seed of the bath noise stream.
    fn noise_seed(&self) -> u64 {
        0
    }
}

impl Model for System {
    fn accelerations(&self, u: &[f64], t: f64, out: &mut [f64]) {
        System::accelerations(self, u, t, out)
    }
    fn accelerations_affine(&self, u: &[f64], t: f64, factor: f64, diag: f64, out: &mut [f64]) {
        System::accelerations_affine(self, u, t, factor, diag, out)
    }
    fn damping(&self) -> f64 {
        self.damping
    }
    fn temperature(&self) -> f64 {
        self.bath.map_or(0.0, |b| b.temperature)
    }
    fn mass(&self) -> f64 {
        self.lattice.mass
    }
    fn noise_seed(&self) -> u64 {
        self.bath.map_or(0, |b| b.seed)
    }
}

/// A fixed-step method.
pub trait Stepper<M: Model> {
    /// Prepare for stepping from `s` (e.g. evaluate the first force).
    fn init(&mut self, model: &M, s: &State);
    /// Advance `s` by `h`.
    fn step(&mut self, model: &M, s: &mut State, h: f64);
    /// Force evaluations per step.
    fn evals_per_step(&self) -> u64;
    /// Order of accuracy.
    fn order(&self) -> u32;
}

/// A concrete integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Strang / BAOAB.
    Verlet,
    /// Yoshida 4.
    Yoshida4,
    /// Runge–Kutta 4.
    Rk4,
    /// Dormand–Prince 5(4).
    Dopri5,
    /// Dormand–Prince 8(5,3).
    Dop853,
    /// Dormand–Prince 8(5,3) in Nyström form on the damping-free transform.
    Dop853Nystrom,
    /// Dormand–Prince 5(4) from ode_solvers (reference).
    OdeSolversDopri5,
    /// Dormand–Prince 8(5,3) from ode_solvers (reference).
    OdeSolversDop853,
}

impl Method {
    /// All methods.
    pub const ALL: [Method; 8] = [
        Method::Verlet,
        Method::Yoshida4,
        Method::Rk4,
        Method::Dopri5,
        Method::Dop853,
        Method::Dop853Nystrom,
        Method::OdeSolversDopri5,
        Method::OdeSolversDop853,
    ];

    /// Name as in scenes and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Method::Verlet => "verlet",
            Method::Yoshida4 => "yoshida4",
            Method::Rk4 => "rk4",
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
            Method::Dop853Nystrom => "dop853_nystrom",
            Method::OdeSolversDopri5 => "ode_solvers_dopri5",
            Method::OdeSolversDop853 => "ode_solvers_dop853",
        }
    }

    /// Whether the method takes fixed steps.
    pub fn is_fixed_step(self) -> bool {
        matches!(self, Method::Verlet | Method::Yoshida4 | Method::Rk4)
    }

    /// Force evaluations per step of a fixed-step method (None for adaptive ones).
    pub fn evals_per_step(self) -> Option<u64> {
        match self {
            Method::Verlet => Some(1),
            Method::Yoshida4 => Some(3),
            Method::Rk4 => Some(4),
            _ => None,
        }
    }

    /// The Dormand–Prince pair of an adaptive method (None for fixed-step ones).
    pub fn pair(self) -> Option<dormand_prince::Pair> {
        match self {
            Method::Dopri5 | Method::OdeSolversDopri5 => Some(dormand_prince::Pair::Dopri5),
            Method::Dop853 | Method::Dop853Nystrom | Method::OdeSolversDop853 => {
                Some(dormand_prince::Pair::Dop853)
            }
            _ => None,
        }
    }

    /// Order of accuracy.
    pub fn order(self) -> u32 {
        match self {
            Method::Verlet => 2,
            Method::Yoshida4 | Method::Rk4 => 4,
            Method::Dopri5 | Method::OdeSolversDopri5 => 5,
            Method::Dop853 | Method::Dop853Nystrom | Method::OdeSolversDop853 => 8,
        }
    }

    /// The method a scene names (None for `auto` and `modal`).
    pub fn from_choice(c: IntegratorChoice) -> Option<Method> {
        match c {
            IntegratorChoice::Verlet => Some(Method::Verlet),
            IntegratorChoice::Yoshida4 => Some(Method::Yoshida4),
            IntegratorChoice::Rk4 => Some(Method::Rk4),
            IntegratorChoice::Dopri5 => Some(Method::Dopri5),
            IntegratorChoice::Dop853 => Some(Method::Dop853),
            IntegratorChoice::Dop853Nystrom => Some(Method::Dop853Nystrom),
            IntegratorChoice::OdeSolversDopri5 => Some(Method::OdeSolversDopri5),
            IntegratorChoice::OdeSolversDop853 => Some(Method::OdeSolversDop853),
            IntegratorChoice::Auto | IntegratorChoice::Modal => None,
        }
    }
}

/// How to integrate: method, step or tolerance, sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The method.
    pub method: Method,
    /// Fixed step in s (fixed-step methods).
    pub step: f64,
    /// rtol = atol for adaptive methods.
    pub tolerance: f64,
    /// Sampling rate f_s in Hz.
    pub sample_hz: f64,
    /// Number of sample intervals after the initial sample.
    pub samples: usize,
}

impl Settings {
    /// Sampling interval 1/f_s in s.
    pub fn sample_dt(&self) -> f64 {
        1.0 / self.sample_hz
    }
    /// Steps per sample interval of a fixed-step method.
    pub fn steps_per_sample(&self) -> u64 {
        (self.sample_dt() / self.step * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as u64
    }
    /// The step actually taken: (1/f_s)/m.
    pub fn effective_step(&self) -> f64 {
        self.sample_dt() / self.steps_per_sample() as f64
    }
}

/// Work done by a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods).
    pub rejected_steps: u64,
    /// Force (right-hand side) evaluations.
    pub rhs_evaluations: u64,
}

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// The fixed step is beyond the method's stability limit.
    #[error("{method} with step {step:.4e} s is unstable for the fastest mode (ω = {omega:.4} s⁻¹, γ = {} s⁻¹): its stability limit is {limit:.4e} s; set run.step = {suggest:.3e} or less, or use integrator = \"dop853\"", crate::io::num(*gamma))]
    Unstable {
        /// Method name.
        method: &'static str,
        /// The step asked for.
        step: f64,
        /// Fastest angular frequency.
        omega: f64,
        /// Damping rate.
        gamma: f64,
        /// Largest stable step.
        limit: f64,
        /// A step that works.
        suggest: f64,
    },
    /// The state stopped being finite during the run.
    #[error("the state became non-finite between t = {last_good:.6} s and t = {t:.6} s ({method}, step {step:.3e} s): {cause}; try run.step = {suggest:.3e}, or integrator = \"dop853\"")]
    NonFinite {
        /// Method name.
        method: &'static str,
        /// Time of the first bad sample.
        t: f64,
        /// Time of the last finite sample.
        last_good: f64,
        /// Step in use (for adaptive methods the tolerance is named instead).
        step: f64,
        /// Likely cause.
        cause: String,
        /// A step that would likely work.
        suggest: f64,
    },
    /// The 4th-order composition cannot follow damping faster than its step.
    #[error("yoshida4 with step {step:.3e} s and damping γ = {} s⁻¹ (γh = {gh:.2}) is not accurate: its middle substep (weight w₀ = −1.70) runs the exact damping backwards, so for γh > 1 the 4th-order error terms grow like e^(1.7 γh); use integrator = \"verlet\" (exact damping, correct at any γh) or run.step <= {suggest:.3e}", crate::io::num(*gamma))]
    StiffDamping {
        /// Step.
        step: f64,
        /// γ.
        gamma: f64,
        /// γh.
        gh: f64,
        /// 1/γ.
        suggest: f64,
    },
    /// This method cannot integrate a Langevin bath.
    #[error("integrator = \"{0}\" cannot integrate the Langevin bath of [bath]: use integrator = \"verlet\" (BAOAB) or \"auto\"")]
    NoBath(&'static str),
    /// The adaptive solver gave up.
    #[error("{method} stopped: {message}; for stiff (heavily damped) scenes use integrator = \"verlet\"")]
    Adaptive {
        /// Method name.
        method: &'static str,
        /// ode_solvers' message.
        message: String,
    },
    /// Too much work requested.
    #[error("the run needs {steps:.2e} steps of {step:.3e} s: shorten run.duration or loosen run.tolerance")]
    TooLong {
        /// Steps needed.
        steps: f64,
        /// Step size.
        step: f64,
    },
    /// An observer stopped the run (e.g. the user interrupted).
    #[error(transparent)]
    Observer(#[from] ObserverStop),
}

/// Why an observer stopped a run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ObserverStop {
    /// The caller asked the run to stop (e.g. Ctrl-C in a notebook).
    #[error("interrupted")]
    Interrupted,
    /// The observer failed, for this reason (one line).
    #[error("{0}")]
    Failed(String),
}

/// Called with every sample of a run (k = 0 is the initial state).
pub trait Observer {
    /// A new sample; returning an error stops the run.
    fn observe_sample(&mut self, k: usize, state: &State) -> Result<(), ObserverStop>;
}

/// Collects every sample in memory.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// Times t_k.
    pub times: Vec<f64>,
    /// Displacements, sample-major (T x 2N).
    pub displacements: Vec<f64>,
    /// Velocities, sample-major (T x 2N).
    pub velocities: Vec<f64>,
}

impl Observer for Recorder {
    fn observe_sample(&mut self, _k: usize, s: &State) -> Result<(), ObserverStop> {
        self.times.push(s.t);
        self.displacements.extend_from_slice(&s.u);
        self.velocities.extend_from_slice(&s.v);
        Ok(())
    }
}

/// Largest γ/(2 ω_max) `dop853_nystrom` takes: beyond it the e^(γτ/2) growth of its
/// transform within a step, not the oscillations, sets the step (γ h/2 of order 1 where
/// the oscillations would allow ω_max h ~ 1), at least 10 times more steps than an
/// undamped run; the first-order pairs' stiffness test refuses such runs too.
pub const NYSTROM_STIFF: f64 = 10.0;

/// Whether `dop853_nystrom` takes a lattice of damping γ and fastest mode ω_max
/// (γ/2 ≤ [`NYSTROM_STIFF`] ω_max).
pub fn nystrom_applies(gamma: f64, omega_max: f64) -> bool {
    0.5 * gamma <= NYSTROM_STIFF * omega_max
}

/// Integrate `system` from `state` (which is advanced in place), calling `observer`
/// at every sample, including the initial one.
pub fn run<M: Model>(
    model: &M,
    omega_max: f64,
    settings: &Settings,
    state: &mut State,
    observer: &mut dyn Observer,
) -> Result<RunStats, DynamicsError> {
    let method = settings.method;
    if model.temperature() > 0.0 && method != Method::Verlet {
        return Err(DynamicsError::NoBath(method.name()));
    }
    let dof = state.u.len();
    let t0 = state.t;
    let dt = settings.sample_dt();
    check_finite(method, state, t0, t0, settings, omega_max, model.damping())?;
    observer
        .observe_sample(0, state)
        .map_err(DynamicsError::Observer)?;
    if method == Method::Dop853Nystrom && !nystrom_applies(model.damping(), omega_max) {
        return Err(DynamicsError::Adaptive {
            method: method.name(),
            message: format!(
                "the damping rate γ = {} s⁻¹ is over {} times the fastest mode's ω_max = {} s⁻¹: the damping-free transform grows like e^(γt/2) within a step, so the steps would be held by the damping time 2/γ, not by the oscillations (the scene is stiff)",
                crate::io::num(model.damping()),
                2.0 * NYSTROM_STIFF,
                crate::io::sig(omega_max, 4)
            ),
        });
    }
    if !method.is_fixed_step() {
        let pair = method.pair().unwrap_or(adaptive::Pair::Dop853);
        /// Why a sample stopped an adaptive run.
        enum SampleStop {
            /// The state is no longer finite.
            NonFinite,
            /// The observer stopped the run.
            Observer(ObserverStop),
        }
        let mut last = t0;
        let each = |k: usize, s: &State| {
            if !s.is_finite() {
                return Err(SampleStop::NonFinite);
            }
            last = s.t;
            observer.observe_sample(k, s).map_err(SampleStop::Observer)
        };
        let (tol, samples) = (settings.tolerance, settings.samples);
        let form = match method {
            Method::Dop853Nystrom => Some(adaptive::Form::Nystrom),
            Method::Dopri5 | Method::Dop853 => Some(adaptive::Form::FirstOrder),
            _ => None,
        };
        let result = match form {
            Some(form) => adaptive::run(model, pair, form, tol, state, dt, samples, each),
            None => adaptive::run_ode_solvers(model, pair, tol, state, dt, samples, each),
        };
        return result.map_err(|stop| match stop {
            adaptive::AdaptiveStop::Sample(SampleStop::NonFinite) => DynamicsError::NonFinite {
                method: method.name(),
                t: last + dt,
                last_good: last,
                step: 0.0,
                cause: format!(
                    "the adaptive solver at tolerance {} lost control of the solution",
                    settings.tolerance
                ),
                suggest: 0.1 / omega_max,
            },
            adaptive::AdaptiveStop::Sample(SampleStop::Observer(why)) => {
                DynamicsError::Observer(why)
            }
            adaptive::AdaptiveStop::Solver(message) => DynamicsError::Adaptive {
                method: method.name(),
                message,
            },
        });
    }
    let h = settings.effective_step();
    let m = settings.steps_per_sample();
    let total = m as f64 * settings.samples as f64;
    if total > 1e11 {
        return Err(DynamicsError::TooLong {
            steps: total,
            step: h,
        });
    }
    let limit = analysis::stability_limit(
        method,
        omega_max,
        model.damping(),
        model.temperature() > 0.0,
    );
    if h > limit {
        return Err(DynamicsError::Unstable {
            method: method.name(),
            step: h,
            omega: omega_max,
            gamma: model.damping(),
            limit,
            suggest: 0.9 * limit,
        });
    }
    if method == Method::Yoshida4 && model.damping() * h > 1.0 {
        return Err(DynamicsError::StiffDamping {
            step: h,
            gamma: model.damping(),
            gh: model.damping() * h,
            suggest: 1.0 / model.damping(),
        });
    }
    let mut stepper: Box<dyn Stepper<M>> = match method {
        Method::Verlet => Box::new(splitting::Verlet::new(dof, model.noise_seed())),
        Method::Yoshida4 => Box::new(splitting::Yoshida4::new(dof)),
        _ => Box::new(rk4::Rk4::new(dof)),
    };
    stepper.init(model, state);
    let mut stats = RunStats::default();
    for k in 1..=settings.samples {
        let start = t0 + (k - 1) as f64 * dt;
        for s in 0..m {
            state.t = start + s as f64 * h;
            stepper.step(model, state, h);
        }
        state.t = t0 + k as f64 * dt;
        stats.steps += m;
        check_finite(
            method,
            state,
            start,
            state.t,
            settings,
            omega_max,
            model.damping(),
        )?;
        observer
            .observe_sample(k, state)
            .map_err(DynamicsError::Observer)?;
    }
    stats.rhs_evaluations = stats.steps * stepper.evals_per_step() + 1;
    Ok(stats)
}

fn check_finite(
    method: Method,
    state: &State,
    last_good: f64,
    t: f64,
    settings: &Settings,
    omega_max: f64,
    gamma: f64,
) -> Result<(), DynamicsError> {
    let thermal = false;
    if state.is_finite() {
        return Ok(());
    }
    let h = if method.is_fixed_step() {
        settings.effective_step()
    } else {
        0.0
    };
    Err(DynamicsError::NonFinite {
        method: method.name(),
        t,
        last_good,
        step: h,
        cause: if t == last_good {
            "the initial state is not finite".into()
        } else {
            format!(
                "the amplitude grew until the springs' effective frequency exceeded the step's stability limit (harmonic limit {:.3e} s)",
                analysis::stability_limit(method, omega_max, gamma, thermal)
            )
        },
        suggest: if h > 0.0 { h / 4.0 } else { 0.1 / omega_max },
    })
}
