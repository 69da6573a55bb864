//! The simulate job: a scene's `[run]` integrated (or propagated mode by mode), with the
//! observables of the paper's Fig. 5 — γ_M(t), the energies, the (1,1)_T mode powers,
//! ξ(t) and Ψ₄(t) — and the run's summary (`granlat simulate`).
//!
//! The tier is chosen once per run by the planner ([`crate::plan`]); every run of a
//! sweep is built, and so checked, before the first one starts ([`simulations`]).

use super::{each, JobError};
use crate::dynamics::integrate::{analysis, Observer, ObserverStop};
use crate::excite::MELTING_LINDEMANN;
use crate::observe;
use crate::plan::{self, Tier};
use crate::scene::Scene;
use crate::simulation::{Outcome, Simulation};
use crate::structure::{SeriesProbe, StructurePoint, SERIES_POINTS};
use crate::trajectory::Trajectory;
use std::time::Instant;

/// What a caller sees of the runs while they go: an observer per run (progress, a
/// stop) and the warnings a run raises before it starts. `()` sees nothing.
pub trait SimulateHooks {
    /// Run `label` is about to start, as [`RunStart`] describes it (before any work of its
    /// own: a front end says what a long run will cost before it begins).
    fn run_starting(&mut self, _label: &str, _start: &RunStart) {}
    /// The observer of run `label` of `samples` samples.
    fn observer(&mut self, _label: &str, _samples: usize) -> Box<dyn Observer> {
        Box::new(Silent)
    }
    /// Something about a run the user must know (e.g. a conservative run whose energy
    /// drifted beyond the tolerance).
    fn warning(&mut self, _message: &str) {}
}

impl SimulateHooks for () {}

struct Silent;

impl Observer for Silent {
    fn observe_sample(&mut self, _: usize, _: &crate::dynamics::State) -> Result<(), ObserverStop> {
        Ok(())
    }
}

/// What a run is about to do: its method, step and the planner's estimate of its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStart {
    /// The method ("modal" or the integrator's name).
    pub method: &'static str,
    /// The integrator's step (s), None for the modal tier and the adaptive pairs.
    pub step_s: Option<f64>,
    /// Steps of that step over the run (None as `step_s`).
    pub steps: Option<f64>,
    /// Samples of the recorded trajectory.
    pub samples: usize,
    /// The planner's estimate of the run's wall time (s), the measurements after it
    /// included ([`crate::simulation::Simulation::estimated_seconds`]).
    pub estimated_seconds: f64,
}

/// One run of a scene, built and checked, ready to go.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The run's label (the scene's name, or the sweep variant's label).
    pub label: String,
    /// The variant's folder name (None: the scene itself).
    pub slug: Option<String>,
    /// The equations, initial state, method and sampling, the tier decided.
    pub simulation: Simulation,
    /// How ξ(t) is measured (`run.structure`).
    pub structure: crate::structure::Route,
}

/// Every run of `scene` (with a `[sweep]`, one per variant), each planned with `tier`
/// forced if given and built: a run that cannot go is the error before any work.
pub fn simulations(scene: &Scene, tier: Option<Tier>) -> Result<Vec<Simulated>, JobError> {
    each(scene)
        .into_iter()
        .map(|e| {
            let (_, simulation) = plan::plan_simulation(e.scene, tier)?;
            Ok(Simulated {
                label: e.label.to_string(),
                slug: e.slug.map(str::to_string),
                simulation,
                structure: e
                    .scene
                    .run
                    .as_ref()
                    .map(|r| r.structure)
                    .unwrap_or_default(),
            })
        })
        .collect()
}

/// The observables of a run, one row per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Observables {
    /// γ_M per sample ([`observe::LINDEMANN_DEFINITION`]).
    pub lindemann: Vec<f64>,
    /// [total, kinetic, potential] energy per sample (m a² s⁻²); empty where the
    /// trajectory has no velocities.
    pub energy: Vec<[f64; 3]>,
    /// Power in the (1,1)_T modes j = 0 ..= n/2 per sample (a²), row-major: sample k's
    /// row is `power_11t[k * modes .. (k + 1) * modes]`.
    pub power_11t: Vec<f64>,
    /// Columns of `power_11t`: n/2 + 1.
    pub modes: usize,
}

/// One finished run.
#[derive(Debug, Clone)]
pub struct SimRun {
    /// The run's label.
    pub label: String,
    /// The variant's folder name (None: the scene itself).
    pub slug: Option<String>,
    /// The trajectory and the work done.
    pub outcome: Outcome,
    /// γ_M, energies and (1,1)_T powers per sample.
    pub observables: Observables,
    /// ξ(t), Ψ₄(t) at up to [`crate::structure::SERIES_POINTS`] times.
    pub structure: Vec<StructurePoint>,
    /// The run's record (summary.json).
    pub summary: SimSummary,
    /// What the user must be told about the finished run.
    pub warnings: Vec<String>,
}

/// A simulation's summary.json. Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimSummary {
    /// Index j of the (1,1)_T mode with the most power at the end (j ≥ 1).
    #[serde(rename = "dominant_11T_k_index")]
    pub dominant_11t_k_index: Option<usize>,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Total energy at the end (m a² s⁻²).
    pub energy_final: Option<f64>,
    /// Total energy at the start.
    pub energy_initial: Option<f64>,
    /// |E_end − E_0| / E_0 of a conservative run (no damping, bath or forcing); null
    /// otherwise. Past the tolerance it is also a warning.
    pub energy_relative_drift: Option<f64>,
    /// The integrator.
    pub integrator: String,
    /// The run's label (the scene's name, or the sweep variant's).
    pub label: String,
    /// What γ_M means ([`observe::LINDEMANN_DEFINITION`]).
    pub lindemann_definition: String,
    /// γ_M at the end.
    pub lindemann_final: Option<f64>,
    /// γ_M at the start.
    pub lindemann_initial: Option<f64>,
    /// Largest γ_M.
    pub lindemann_max: f64,
    /// First time γ_M reached the melting line (s).
    pub melting_time_s: Option<f64>,
    /// Largest mode angular frequency (s⁻¹).
    pub omega_max: f64,
    /// Steps rejected by the error control.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Sampling rate (Hz).
    pub sample_hz: f64,
    /// Samples.
    pub samples: usize,
    /// The scene's name.
    pub scene: String,
    /// Bare stability limit of a fixed step (s), null for adaptive and modal runs.
    pub stability_limit_s: Option<f64>,
    /// The fixed step (s), null for adaptive and modal runs.
    pub step_s: Option<f64>,
    /// Steps taken.
    pub steps: u64,
    /// Tolerance of an adaptive method.
    pub tolerance: f64,
    /// Units of the files.
    pub units: String,
    /// Wall time (s).
    pub wall_seconds: f64,
}

/// summary.json's `units`.
pub const UNITS: &str = "time in s; lindemann (γ_M) and psi4 dimensionless; lengths and xi in a; energy, kinetic, potential in m a^2 s^-2; power_11T_j in a^2";

impl Simulated {
    /// Run it, `observer` seeing every sample, and measure what the paper's Fig. 5
    /// shows; the wall time counts the integration only.
    ///
    /// ξ(t) and Ψ₄(t) are measured while the run goes: the samples of the series are
    /// copied to a second thread as the integration makes them (a few at a time), and
    /// what that thread has not reached when the run ends is measured after it, in parallel
    /// (`StructureStream`). Each point depends on its sample alone, so the series is the
    /// same to the bit as [`crate::structure::trajectory_series`] of the finished
    /// trajectory, whoever measured which point.
    pub fn run(&self, observer: &mut dyn Observer) -> Result<SimRun, JobError> {
        self.run_beside(observer, |_| ()).map(|(run, ())| run)
    }

    /// [`Simulated::run`], with `beside` given the finished trajectory on a thread of its
    /// own while the observables are measured (writing it to disk, say); returns the run
    /// and what `beside` returned.
    pub fn run_beside<R: Send>(
        &self,
        observer: &mut dyn Observer,
        beside: impl FnOnce(&Trajectory) -> R + Send,
    ) -> Result<(SimRun, R), JobError> {
        let sim = &self.simulation;
        let l = &sim.system.lattice;
        let probe = SeriesProbe::new(l.size, l.spacing, l.boundary, l.sites(), self.structure);
        let planned = crate::structure::stride(sim.settings.samples + 1, SERIES_POINTS);
        let ((outcome, wall), streamed) =
            StructureStream::run(&probe, &planned, sim.settings.sample_hz, observer, |o| {
                let start = Instant::now();
                let outcome = sim.run(o);
                (outcome, start.elapsed().as_secs_f64())
            });
        let outcome = outcome?;
        let (measured, beside) = std::thread::scope(|scope| {
            let traj = &outcome.trajectory;
            let side = scope.spawn(move || beside(traj));
            let measured = self.measure(&outcome, wall, &probe, streamed);
            let beside = side
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (measured, beside)
        });
        let (observables, structure, summary, warnings) = measured;
        Ok((
            SimRun {
                label: self.label.clone(),
                slug: self.slug.clone(),
                observables,
                structure,
                summary,
                warnings,
                outcome,
            },
            beside,
        ))
    }

    /// The observables, the structure series (the points `streamed` measured beside the
    /// integration, the rest now), the summary and the warnings of a finished run.
    fn measure(
        &self,
        outcome: &Outcome,
        wall: f64,
        probe: &SeriesProbe,
        streamed: Vec<(usize, StructurePoint)>,
    ) -> (Observables, Vec<StructurePoint>, SimSummary, Vec<String>) {
        let sim = &self.simulation;
        let traj = &outcome.trajectory;
        let observe::SampleSeries {
            lindemann,
            energy,
            power_11t,
        } = observe::sample_series(traj, &sim.system);
        let modes = sim.system.lattice.size / 2 + 1;
        let last_power = power_11t.len().checked_sub(modes).map(|i| &power_11t[i..]);
        let dominant = last_power.and_then(|p| {
            p.iter()
                .enumerate()
                .skip(1)
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(j, _)| j)
        });
        let crossing = lindemann
            .iter()
            .position(|&g| g >= MELTING_LINDEMANN)
            .map(|k| traj.time(k));
        let s = &sim.settings;
        let fixed = s.method.is_fixed_step() && !sim.modal;
        let drift = conservative(sim)
            .then(|| energy.first().zip(energy.last()))
            .flatten()
            .filter(|(a, _)| a[0] > 0.0)
            .map(|(a, b)| (b[0] - a[0]).abs() / a[0]);
        let summary = SimSummary {
            dominant_11t_k_index: dominant,
            duration_s: traj.time(traj.samples().saturating_sub(1)),
            energy_final: energy.last().map(|e| e[0]),
            energy_initial: energy.first().map(|e| e[0]),
            energy_relative_drift: drift,
            integrator: sim.method_name().to_string(),
            label: self.label.clone(),
            lindemann_definition: observe::LINDEMANN_DEFINITION.into(),
            lindemann_final: lindemann.last().copied(),
            lindemann_initial: lindemann.first().copied(),
            lindemann_max: lindemann.iter().copied().fold(0.0, f64::max),
            melting_time_s: crossing,
            omega_max: sim.omega_max,
            rejected_steps: outcome.stats.rejected_steps,
            rhs_evaluations: outcome.stats.rhs_evaluations,
            sample_hz: s.sample_hz,
            samples: traj.samples(),
            scene: sim.name.clone(),
            stability_limit_s: fixed.then(|| {
                analysis::stability_limit(
                    s.method,
                    sim.omega_max,
                    sim.system.damping,
                    sim.system.bath.is_some(),
                )
            }),
            step_s: fixed.then(|| s.effective_step()),
            steps: outcome.stats.steps,
            tolerance: s.tolerance,
            units: UNITS.into(),
            wall_seconds: wall,
        };
        let mut warnings = Vec::new();
        for w in [sim.initial_state_warning(), sim.idle_bath_warning()]
            .into_iter()
            .flatten()
        {
            warnings.push(format!("{}: {w}", self.label));
        }
        if let Some(d) = drift {
            let tol = sim.tolerance;
            if d > tol && !sim.modal {
                warnings.push(format!(
                    "{}: the energy of this conservative run drifted by {} (relative), more than run.tolerance = {}: tighten run.tolerance or give a smaller run.step",
                    self.label,
                    crate::io::sig(d, 3),
                    crate::io::num(tol)
                ));
            }
        }
        let structure = StructureStream::finish(probe, traj, streamed);
        let observables = Observables {
            lindemann,
            energy,
            power_11t,
            modes,
        };
        (observables, structure, summary, warnings)
    }
}

impl Simulated {
    /// [`Simulated::run`] seen through `hooks`: the tolerance warning before, the
    /// observer `hooks` gives, the run's own warnings after.
    pub fn run_hooked(&self, hooks: &mut dyn SimulateHooks) -> Result<SimRun, JobError> {
        self.run_hooked_beside(hooks, |_| ()).map(|(run, ())| run)
    }

    /// What this run is about to do ([`RunStart`]).
    pub fn start(&self) -> RunStart {
        let sim = &self.simulation;
        let s = &sim.settings;
        let fixed = !sim.modal && s.method.is_fixed_step();
        let duration = s.samples as f64 / s.sample_hz;
        RunStart {
            method: sim.method_name(),
            step_s: fixed.then_some(s.step),
            steps: fixed.then(|| (duration / s.step).ceil()),
            samples: s.samples + 1,
            estimated_seconds: sim.estimated_seconds() + sim.analysis_seconds(),
        }
    }

    /// [`Simulated::run_beside`] seen through `hooks`, as [`Simulated::run_hooked`].
    pub fn run_hooked_beside<R: Send>(
        &self,
        hooks: &mut dyn SimulateHooks,
        beside: impl FnOnce(&Trajectory) -> R + Send,
    ) -> Result<(SimRun, R), JobError> {
        if let Some(w) = self.simulation.coarse_tolerance_warning() {
            hooks.warning(&format!("{}: {w}", self.label));
        }
        hooks.run_starting(&self.label, &self.start());
        let mut observer = hooks.observer(&self.label, self.simulation.settings.samples);
        let (run, beside) = self.run_beside(observer.as_mut(), beside)?;
        drop(observer);
        for w in &run.warnings {
            hooks.warning(w);
        }
        Ok((run, beside))
    }
}

/// The structure series measured beside a run: an observer that copies the samples the
/// series wants to a worker thread, which measures them while the integration goes on.
struct StructureStream<'a> {
    other: &'a mut dyn Observer,
    planned: &'a [usize],
    /// Samples seen so far (the index the trajectory gives the next one).
    seen: usize,
    /// Index into `planned` of the next sample wanted.
    next: usize,
    to_worker: std::sync::mpsc::Sender<(usize, Vec<f64>)>,
    /// Samples sent and not yet measured: past [`STREAM_QUEUE`] a sample is left to the
    /// end (the copies held stay a few samples, whatever the worker's pace).
    queued: &'a std::sync::atomic::AtomicUsize,
}

/// Samples [`StructureStream`] holds for its worker at most.
const STREAM_QUEUE: usize = 8;

impl Observer for StructureStream<'_> {
    fn observe_sample(&mut self, k: usize, s: &crate::dynamics::State) -> Result<(), ObserverStop> {
        use std::sync::atomic::Ordering;
        if self.planned.get(self.next) == Some(&self.seen) {
            self.next += 1;
            if self.queued.load(Ordering::Relaxed) < STREAM_QUEUE {
                self.queued.fetch_add(1, Ordering::Relaxed);
                // The worker gone (it stops only when told) would leave the point to the end.
                let _ = self.to_worker.send((self.seen, s.u.clone()));
            }
        }
        self.seen += 1;
        self.other.observe_sample(k, s)
    }
}

impl StructureStream<'_> {
    /// Run `integrate` with an observer that passes every sample to `observer` and the
    /// samples `planned` (indices) to a worker measuring them with `probe` (sample k at
    /// k / `sample_hz` s); the worker stops at the point it is on when `integrate`
    /// returns. Returns what `integrate` returned and the points measured.
    fn run<T>(
        probe: &SeriesProbe,
        planned: &[usize],
        sample_hz: f64,
        observer: &mut dyn Observer,
        integrate: impl FnOnce(&mut dyn Observer) -> T,
    ) -> (T, Vec<(usize, StructurePoint)>) {
        use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
        let done = AtomicBool::new(false);
        let queued = AtomicUsize::new(0);
        std::thread::scope(|scope| {
            let (to_worker, samples) = std::sync::mpsc::channel::<(usize, Vec<f64>)>();
            let worker = scope.spawn(|| {
                let mut points = Vec::new();
                for (k, u) in samples {
                    if done.load(Ordering::Relaxed) {
                        break;
                    }
                    points.push((k, probe.point(k, k as f64 / sample_hz, &u)));
                    queued.fetch_sub(1, Ordering::Relaxed);
                }
                points
            });
            let mut tee = StructureStream {
                other: observer,
                planned,
                seen: 0,
                next: 0,
                to_worker,
                queued: &queued,
            };
            let out = integrate(&mut tee);
            done.store(true, Ordering::Relaxed);
            drop(tee);
            let points = worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (out, points)
        })
    }

    /// The series of the finished `traj` ([`crate::structure::stride`] of its samples):
    /// the points `streamed` measured, the rest measured now, in parallel.
    fn finish(
        probe: &SeriesProbe,
        traj: &crate::trajectory::Trajectory,
        streamed: Vec<(usize, StructurePoint)>,
    ) -> Vec<StructurePoint> {
        use rayon::prelude::*;
        let known: std::collections::HashMap<usize, StructurePoint> =
            streamed.into_iter().collect();
        crate::structure::stride(traj.samples(), SERIES_POINTS)
            .into_par_iter()
            .map(|k| {
                known
                    .get(&k)
                    .cloned()
                    .unwrap_or_else(|| probe.point(k, traj.time(k), traj.sample(k)))
            })
            .collect()
    }
}

/// No damping, bath or forcing: the energy is a constant of the motion.
fn conservative(sim: &Simulation) -> bool {
    let s = &sim.system;
    s.damping == 0.0 && s.bath.is_none() && s.forcing.is_none()
}

/// The simulate job: every run of `scene` (with a `[sweep]`, each variant), built and
/// checked first, then run in turn with the observers and warnings of `hooks`.
///
/// ```
/// use granlat::jobs;
/// use granlat::scene::Scene;
///
/// // A 6 x 6 periodic lattice started in its (1,1)_T mode j = 3 (the zone edge's
/// // f_BZ sin(3π/6) = f_BZ), undamped: the energy is a constant of the motion.
/// let scene = Scene::from_toml_str(
///     "name = \"ring\"\n\
///      [lattice]\nsize = 6\nboundary = \"periodic\"\n\
///      [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.1\n\
///      [initial]\nmode_k_index = 3\nmode_amplitude = 0.05\n\
///      [run]\nduration = 5.0\nsample_hz = 40.0\n",
///     "ring.toml",
/// )?;
/// let run = jobs::simulate(&scene, None, &mut ())?.remove(0);
/// assert_eq!(run.outcome.trajectory.samples(), run.summary.samples);
/// assert_eq!(run.summary.dominant_11t_k_index, Some(3));
/// assert!(run.summary.energy_relative_drift.unwrap() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    scene: &Scene,
    tier: Option<Tier>,
    hooks: &mut dyn SimulateHooks,
) -> Result<Vec<SimRun>, JobError> {
    simulations(scene, tier)?
        .iter()
        .map(|r| r.run_hooked(hooks))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::State;

    #[test]
    fn the_stream_measures_the_samples_it_is_given_under_their_own_index() {
        // The worker's points are those of the planned samples, each with the index
        // the trajectory gives it (samples counted as they come, whatever k the
        // integrator passes): an integration that waits after each sample lets the
        // worker reach them, and every streamed point is the probe's of that sample.
        let n = 6;
        let lattice = crate::lattice::Lattice::geometry(n, 1.0, crate::lattice::Boundary::Periodic);
        let probe = SeriesProbe::new(
            n,
            lattice.spacing,
            lattice.boundary,
            lattice.sites(),
            crate::structure::Route::Sites,
        );
        let field = |k: usize| -> Vec<f64> {
            (0..2 * n * n)
                .map(|i| 0.01 * ((i * 7 + k * 13) % 11) as f64)
                .collect()
        };
        let planned = [0, 2, 3, 5];
        let hz = 4.0;
        let (_, streamed) = StructureStream::run(&probe, &planned, hz, &mut Silent, |o| {
            for k in 0..6 {
                let s = State {
                    t: k as f64 / hz,
                    u: field(k),
                    v: vec![0.0; 2 * n * n],
                };
                // A k the recorder ignores: the stream counts samples itself.
                o.observe_sample(99, &s).unwrap();
                std::thread::sleep(std::time::Duration::from_millis(40));
            }
        });
        assert!(
            !streamed.is_empty(),
            "the worker measured nothing in 240 ms"
        );
        for (k, p) in &streamed {
            assert!(planned.contains(k), "sample {k} was not planned");
            assert_eq!(*p, probe.point(*k, *k as f64 / hz, &field(*k)));
        }
    }
}
