//! A scene's time evolution end to end: the [`System`], its initial state, the choice
//! of method and step, the run, and the resulting [`Trajectory`].
//!
//! `auto` (run.integrator) chooses:
//! - the exact `modal` tier whenever it applies (linear springs, no bath under forcing,
//!   periodic or n ≤ 64) — see [`crate::modal`];
//! - with a bath: `verlet` (BAOAB — the only method here that integrates the noise);
//! - a conservative lattice (no damping, no forcing): of the symplectic `verlet` and
//!   `yoshida4`, whose energy error stays bounded, the cheaper at the step
//!   [`analysis::step_for_tolerance`] predicts keeps the fastest mode's error within
//!   run.tolerance;
//! - otherwise the cheapest in predicted seconds of `verlet`, `yoshida4`, `rk4` at
//!   that step (halved until it does not resonate with the forcing) and `dopri5`,
//!   `dop853` at the rtol their pilot on the fastest mode needs
//!   ([`analysis::adaptive_pilot`]); seconds = evaluations × [`evaluation_seconds`].
//!
//! A fixed step without `run.step` comes from the same prediction for the chosen method.

use crate::dynamics::initial::InitialError;
use crate::dynamics::integrate::{
    self, analysis, dormand_prince, DynamicsError, Method, Observer, ObserverStop, Recorder,
    RunStats, Settings,
};
use crate::dynamics::State;
use crate::dynamics::System;
use crate::io::sig;
use crate::scene::{IntegratorChoice, Scene};
use crate::trajectory::Trajectory;

mod settings;

use settings::{
    big, forced_step, pair_evals, pilot_amplitude, state_amplitude, taken, COARSE_TOLERANCE,
    MODULATION_STEPS,
};
pub use settings::{choose_settings, evaluation_seconds, EVALUATION_OVERHEAD};

/// Why a scene cannot be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// The scene has no `[run]`.
    #[error("the scene has no [run] section: add run.duration (s) and run.sample_hz (Hz) — `granlat template` shows them")]
    NoRun,
    /// The modal tier was asked for but cannot run this scene.
    #[error("run.integrator = \"modal\": {0}")]
    Modal(#[from] crate::modal::ModalError),
    /// Fewer than one sample interval.
    #[error(
        "run.duration = {} s is shorter than one sample interval 1/run.sample_hz = {} s",
        crate::io::num(*duration),
        crate::io::num(*dt)
    )]
    TooShort {
        /// Duration.
        duration: f64,
        /// Sample interval.
        dt: f64,
    },
    /// No step meets the tolerance within reason.
    #[error("no step of {method} meets run.tolerance = {} over {} s: loosen run.tolerance or use integrator = \"dop853\"", crate::io::num(*tolerance), crate::io::num(*duration))]
    NoStep {
        /// Method name.
        method: &'static str,
        /// Tolerance.
        tolerance: f64,
        /// Duration.
        duration: f64,
    },
    /// The modal propagation failed (a non-finite state).
    #[error(transparent)]
    ModalRun(crate::modal::ModalStop),
    /// The fixed step resonates with the spring modulation.
    #[error("run.step = {} s of {method}{} resonates with the forcing: excess growth {} s⁻¹ over the exact Floquet rate, a factor {} in amplitude over the run: use run.step = {} s or less", sig(*given, 4), taken(*given, *step), sig(*excess, 3), big(*factor), sig(*suggest, 4))]
    ForcedResonance {
        /// Method name.
        method: &'static str,
        /// The step given (or chosen from the tolerance).
        given: f64,
        /// The step taken: the sampling interval in whole steps of at most `given`.
        step: f64,
        /// Numerical minus exact growth rate of the worst mode (s⁻¹).
        excess: f64,
        /// e^{excess · duration}.
        factor: f64,
        /// A step that does not resonate.
        suggest: f64,
    },
    /// The fixed step does not resolve the spring modulation's period.
    #[error("run.step = {} s of {method}{} does not resolve the forcing's period {} s (at least {} steps per period are needed, or the step aliases the modulation): use run.step = {} s or less", sig(*given, 4), taken(*given, *step), sig(*period, 4), MODULATION_STEPS, sig(*suggest, 4))]
    ForcingUnresolved {
        /// Method name.
        method: &'static str,
        /// The step given (or chosen from the tolerance).
        given: f64,
        /// The step taken.
        step: f64,
        /// The modulation period 1/f_mr (s).
        period: f64,
        /// A step that resolves it and does not resonate.
        suggest: f64,
    },
    /// The trajectory would not fit in memory.
    #[error("the trajectory would hold {samples} samples of {dof} values ({gib:.1} GiB): lower run.sample_hz or run.duration")]
    TooBig {
        /// Samples.
        samples: usize,
        /// Degrees of freedom.
        dof: usize,
        /// Size in GiB (displacements + velocities).
        gib: f64,
    },
    /// The initial state.
    #[error(transparent)]
    Initial(#[from] InitialError),
    /// The run itself.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

/// Largest trajectory (displacements + velocities) kept in memory, in bytes.
pub const MAX_TRAJECTORY_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// A scene ready to run.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The equations of motion.
    pub system: System,
    /// The initial state.
    pub initial: State,
    /// Method, step, sampling (the method is unused by the modal tier).
    pub settings: Settings,
    /// Exact modal propagation instead of an integrator.
    pub modal: bool,
    /// ω_max including the modulation peak (s⁻¹), the fastest mode.
    pub omega_max: f64,
    /// The scene's name.
    pub name: String,
    /// run.tolerance, the error the run is held to (an `auto` pair runs at the rtol
    /// its pilot found for it, `settings.tolerance`).
    pub tolerance: f64,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The recorded trajectory.
    pub trajectory: Trajectory,
    /// Work done.
    pub stats: RunStats,
}

impl Simulation {
    /// Build everything a scene's `[run]` asks for, checking it before any work.
    pub fn from_scene(scene: &Scene) -> Result<Simulation, SimulationError> {
        Simulation::for_tier(scene, true)
    }

    /// [`Simulation::from_scene`], with the integrator's settings (and the adaptive
    /// pilot that picks them) only when `integrator` asks for them or the modal tier does
    /// not apply: a run the modal tier takes needs its sampling, no step.
    pub fn for_tier(scene: &Scene, integrator: bool) -> Result<Simulation, SimulationError> {
        let run = scene.run.as_ref().ok_or(SimulationError::NoRun)?;
        let system = System::from_scene(scene);
        let initial = scene.initial_state(&system)?;
        // The fastest frequency the run will see: harmonic ω_max, raised by the forcing's
        // peak stiffness and by the quartic term at the initial amplitude.
        let omega_max = system.omega_max_at(&initial);
        let modal = match run.integrator {
            IntegratorChoice::Modal => {
                crate::modal::applicable(&system)?;
                true
            }
            IntegratorChoice::Auto => crate::modal::applicable(&system).is_ok(),
            _ => false,
        };
        // Integrator settings as `auto` would choose them without the modal tier, so a
        // forced higher tier (the lattice tier forced by the caller) has them ready.
        let mut run = run.clone();
        if run.integrator == IntegratorChoice::Modal {
            run.integrator = IntegratorChoice::Auto;
        }
        // The modal tier takes no steps: its settings carry the sampling (the method is
        // a placeholder it never runs).
        let sampling = || Settings {
            method: Method::Dop853,
            step: 1.0 / run.sample_hz,
            tolerance: run.tolerance,
            sample_hz: run.sample_hz,
            samples: (run.duration * run.sample_hz * (1.0 + 1e-12)).floor() as usize,
        };
        let settings = if modal && !integrator {
            let s = sampling();
            if s.samples == 0 {
                return Err(SimulationError::TooShort {
                    duration: run.duration,
                    dt: s.step,
                });
            }
            s
        } else {
            match choose_settings(&system, &run, &initial, omega_max) {
                Ok(s) => s,
                // An integrator that cannot meet the tolerance only matters if a higher
                // tier is forced later (then it is reported there).
                Err(SimulationError::NoStep { .. }) if modal => sampling(),
                Err(e) => return Err(e),
            }
        };
        let mut settings = settings;
        if let Some(f) = system.forcing {
            if settings.method.is_fixed_step() && !modal {
                forced_step(&system, f, &mut settings, run.step.is_some(), run.duration)?;
            }
        }
        let dof = system.dof();
        let bytes = 16.0 * dof as f64 * (settings.samples + 1) as f64;
        if bytes > MAX_TRAJECTORY_BYTES {
            return Err(SimulationError::TooBig {
                samples: settings.samples + 1,
                dof,
                gib: bytes / (1u64 << 30) as f64,
            });
        }
        Ok(Simulation {
            system,
            initial,
            settings,
            modal,
            omega_max,
            name: scene.name.clone(),
            tolerance: run.tolerance,
        })
    }

    /// Name of the method that runs: "modal" or the integrator's.
    pub fn method_name(&self) -> &'static str {
        if self.modal {
            "modal"
        } else {
            self.settings.method.name()
        }
    }

    /// A warning when an adaptive pair's tolerance, absolute below unit size (rtol =
    /// atol, in a and a·ω_max), exceeds 1 % of the state's amplitude A (largest |u|, or
    /// |u̇|/ω_max, in a): the error is then of order the tolerance itself, a large part
    /// of A, not the tolerance relative to A. None for other methods and at rest.
    pub fn coarse_tolerance_warning(&self) -> Option<String> {
        if self.modal || self.settings.method.pair().is_none() {
            return None;
        }
        let a = state_amplitude(&self.initial, self.omega_max);
        let tol = self.settings.tolerance;
        (a > 0.0 && tol > COARSE_TOLERANCE * a).then(|| {
            format!(
                "run.tolerance = {} of {} is absolute below 1 a and more than 1 % of the initial amplitude {} a: the answer may be off by about the tolerance; give run.tolerance <= {}",
                crate::io::num(tol),
                self.settings.method.name(),
                crate::io::sig(a, 3),
                crate::io::sig(1e-6 * a, 2)
            )
        })
    }

    /// Why the initial state is no crystal, if it is not: a site displaced by more than
    /// a/2 (it starts nearer a neighbour's site than its own) or γ_M(0) past the melting
    /// criterion 0.1 (a large `initial.mode_amplitude`, or a thermal draw at a high
    /// temperature). The run goes on; the harmonic springs then describe no lattice.
    pub fn initial_state_warning(&self) -> Option<String> {
        let l = &self.system.lattice;
        let a = l.spacing;
        let largest = self.initial.u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let gamma =
            crate::observe::lindemann(&self.initial.u, &crate::observe::nearest_pairs(l), a);
        (largest > 0.5 * a || gamma > 0.1).then(|| {
            format!(
                "the lattice starts melted: γ_M(0) = {} (melting at 0.1), the largest displacement {} a (a site beyond a/2 is nearer a neighbour's site than its own); give a smaller initial.mode_amplitude or temperature for a crystal",
                crate::io::sig(gamma, 3),
                crate::io::sig(largest / a, 3)
            )
        })
    }

    /// Why the scene's `[bath]` does nothing, if it does not: the Langevin force
    /// √(2 m γ k_B T) vanishes without damping.
    pub fn idle_bath_warning(&self) -> Option<String> {
        let b = self.system.bath.as_ref()?;
        (b.temperature > 0.0 && self.system.damping == 0.0).then(|| {
            format!(
                "bath.temperature = {} with damping.rate = 0: the bath's force √(2 m γ k_B T) is zero, so it does nothing; give damping.rate > 0 (initial.thermal = true starts the lattice thermal with or without one)",
                crate::io::num(b.temperature)
            )
        })
    }

    /// Wall-time estimate in seconds: the modal tier from its transforms; an integrator
    /// as its evaluations (fixed step: per step × steps; a pair: the pilot of
    /// [`analysis::pilot_run`] at its rtol) × [`evaluation_seconds`].
    pub fn estimated_seconds(&self) -> f64 {
        let s = &self.settings;
        if self.modal {
            // Two FFTs per sample and a 2 x 2 map per mode, ~4 ns per dof·log2(dof)
            // (0.25 s for 2401 samples of 34 x 34 periodic, measured); under
            // forcing a Magnus propagator (~10 µs) per distinct frequency per interval
            // of a phase cycle (every interval when the sampling is incommensurate).
            // Dense basis (fixed, free): one product with the eigenvectors per block of
            // samples, ~1.5e-10 s per dof² per sample (1.6 s for 2049 samples of 34 x 34
            // fixed with a bath, measured on 2 cores).
            let dof = self.system.dof() as f64;
            let transforms = if self.system.lattice.boundary == crate::lattice::Boundary::Periodic {
                4e-9 * s.samples as f64 * dof * dof.log2().max(1.0)
            } else {
                1.5e-10 * s.samples as f64 * dof * dof
            };
            let forced = self.system.forcing.map_or(0.0, |f| {
                let period = 2.0 * std::f64::consts::PI / f.omega;
                let intervals = crate::modal::commensurate(s.sample_dt(), period, s.samples)
                    .unwrap_or(s.samples)
                    .min(s.samples);
                // Distinct frequencies: the square's symmetry leaves about an eighth of
                // the Bloch modes distinct; dense modes are all distinct.
                let periodic = self.system.lattice.boundary == crate::lattice::Boundary::Periodic;
                let distinct = if periodic { dof / 8.0 } else { dof };
                1e-5 * intervals as f64 * distinct
            });
            return transforms + forced;
        }
        let duration = s.samples as f64 * s.sample_dt();
        let evals = match s.method.evals_per_step() {
            Some(e) => e as f64 * s.steps_per_sample() as f64 * s.samples as f64,
            None => {
                let pair = s.method.pair().unwrap_or(dormand_prince::Pair::Dop853);
                let amplitude = pilot_amplitude(&self.initial, self.omega_max);
                analysis::pilot_run(pair, self.omega_max, amplitude, duration, s.tolerance)
                    .map_or(12.0 * s.samples as f64, |(_, n)| {
                        pair_evals(pair, n, s.samples)
                    })
            }
        };
        evals * evaluation_seconds(&self.system, s.method)
    }

    /// Wall-time estimate (s) of the analysis `simulate` writes beside the trajectory:
    /// ξ(t) and Ψ₄(t) at up to [`crate::structure::SERIES_POINTS`] samples, each the
    /// transforms of a frame of (8n)² px by the site route (~14 ns per pixel on 2 cores,
    /// `bench observables` on 34 x 34; `run.structure = "image"` costs about 8x that), and
    /// the per-sample observables (~20 ns per degree of freedom per sample).
    pub fn analysis_seconds(&self) -> f64 {
        let n = self.system.lattice.size;
        let px = crate::structure::series_px_per_a(n) * n;
        let points = (self.settings.samples + 1).min(crate::structure::SERIES_POINTS) as f64;
        let samples = (self.settings.samples + 1) as f64;
        1.4e-8 * points * (px * px) as f64 + 2e-8 * samples * self.system.dof() as f64
    }

    /// Run, feeding every sample to `observer` as well as to the recorded trajectory.
    pub fn run(&self, observer: &mut dyn Observer) -> Result<Outcome, SimulationError> {
        struct Both<'a> {
            recorder: Recorder,
            other: &'a mut dyn Observer,
        }
        impl Observer for Both<'_> {
            fn observe_sample(&mut self, k: usize, s: &State) -> Result<(), ObserverStop> {
                self.recorder.observe_sample(k, s)?;
                self.other.observe_sample(k, s)
            }
        }
        let mut both = Both {
            recorder: Recorder::default(),
            other: observer,
        };
        let mut state = self.initial.clone();
        let stats = if self.modal {
            let m = crate::modal::Modal::new(&self.system)?;
            m.run(
                &state,
                self.settings.sample_dt(),
                self.settings.samples,
                |k, s| both.observe_sample(k, s),
            )
            .map_err(|e| match e {
                crate::modal::ModalStop::Observer(o) => {
                    SimulationError::Dynamics(DynamicsError::Observer(o))
                }
                stop => SimulationError::ModalRun(stop),
            })?;
            RunStats::default()
        } else {
            integrate::run(
                &self.system,
                self.omega_max,
                &self.settings,
                &mut state,
                &mut both,
            )?
        };
        let l = &self.system.lattice;
        let mut extra = serde_json::Map::new();
        extra.insert("scene".into(), self.name.clone().into());
        extra.insert("mass".into(), l.mass.into());
        extra.insert("f_bz_hz".into(), l.f_bz_hz().into());
        extra.insert("k1".into(), l.springs.k1.into());
        extra.insert("k2".into(), l.springs.k2.into());
        extra.insert("quartic".into(), l.springs.quartic.into());
        extra.insert("damping_rate".into(), self.system.damping.into());
        Ok(Outcome {
            trajectory: Trajectory {
                size: l.size,
                spacing: l.spacing,
                boundary: l.boundary,
                sample_hz: self.settings.sample_hz,
                source: format!("lattice:{}", self.method_name()),
                sites: l.sites(),
                displacements: both.recorder.displacements,
                velocities: Some(both.recorder.velocities),
                extra,
            },
            stats,
        })
    }
}
