//! The tier planner: "model only what a scene requires".
//!
//! Tiers, cheapest first:
//! 0. analytic — periodic uniform linear lattice: Bloch modes, closed-form dispersion,
//!    per-mode Floquet analysis, exact thermal γ_M. No eigensolver, no time stepping.
//! 1. modal — linear lattice, any boundary: eigenmodes (Fourier or dense faer), each
//!    propagated exactly ([`crate::modal`]); cost independent of the run's length.
//! 2. chain — the 1D (1,1)-row model ([`crate::modes::chain`]): used for its closed-form
//!    modes; not a source of trajectories (the modal tier already propagates pure (1,1)_T
//!    motion exactly), so the planner never picks it for a run.
//! 3. lattice ODE — the full equations of motion with an integrator (anharmonic springs,
//!    a bath under forcing, large lattices with fixed or free walls).
//! 4. DEM — grains ([`crate::dem`], `granlat dem` on a DEM scene): a lattice scene never
//!    needs it, so the planner does not choose it.
//!
//! [`plan`] says which tier answers one job of a scene, why each cheaper tier cannot,
//! and the estimated cost; a forced tier is honoured when it can answer, else refused.

use crate::lattice::Boundary;
use crate::modes;
use crate::scene::Scene;
use crate::simulation::Simulation;
use std::fmt;

/// A modelling tier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Tier {
    /// 0: closed forms on the periodic lattice.
    Analytic,
    /// 1: exact mode-by-mode propagation.
    Modal,
    /// 2: the 1D (1,1)-row chain.
    Chain,
    /// 3: the lattice ODEs with an integrator.
    Lattice,
    /// 4: the granular DEM.
    Dem,
}

impl fmt::Display for Tier {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (n, name) = match self {
            Tier::Analytic => (0, "analytic"),
            Tier::Modal => (1, "modal"),
            Tier::Chain => (2, "chain"),
            Tier::Lattice => (3, "lattice ODE"),
            Tier::Dem => (4, "DEM"),
        };
        write!(f, "tier {n} ({name})")
    }
}

/// A job a scene can ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Job {
    /// Normal modes and dispersion.
    Dispersion,
    /// Floquet analysis of the forcing.
    Excite,
    /// Stability chart.
    Chart,
    /// Time evolution.
    Simulate,
    /// The camera round trip (simulate, render, track, fit).
    Camera,
}

impl fmt::Display for Job {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Job::Dispersion => "dispersion",
            Job::Excite => "excite",
            Job::Chart => "chart",
            Job::Simulate => "simulate",
            Job::Camera => "camera round trip",
        })
    }
}

/// The planner's answer for one job.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The job.
    pub job: Job,
    /// The tier that answers it.
    pub tier: Tier,
    /// Why each cheaper tier cannot (tier, reason).
    pub ruled_out: Vec<(Tier, String)>,
    /// What the chosen tier does.
    pub how: String,
    /// Estimated wall time in s.
    pub estimated_seconds: f64,
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} — {} (estimated {})",
            self.job,
            self.tier,
            self.how,
            seconds(self.estimated_seconds)
        )?;
        for (t, why) in &self.ruled_out {
            writeln!(f, "    not {t}: {why}")?;
        }
        Ok(())
    }
}

/// A duration for people: "< 1 ms", "270 ms", "12.3 s", and from two minutes on the
/// seconds with minutes, hours or days beside them ("45017.0 s, 12.5 h").
pub fn seconds(s: f64) -> String {
    if s < 1e-3 {
        "< 1 ms".into()
    } else if s < 1.0 {
        format!("{:.0} ms", 1e3 * s)
    } else if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{s:.1} s, {:.1} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{s:.1} s, {:.1} h", s / 3600.0)
    } else {
        format!("{s:.1} s, {:.1} days", s / 86_400.0)
    }
}

/// What every job costs besides its numerics: start-up, reading the scene, writing the
/// tables and figures (0.065 s measured for the analytic dispersion jobs, whose
/// numerics take under a millisecond).
const BASE_SECONDS: f64 = 0.06;

/// Cost of dense modes of n x n (mirror blocks, measured 0.05 s at n = 34).
fn dense_seconds(n: usize) -> f64 {
    0.05 * ((n * n) as f64 / 1156.0).powi(3)
}

/// Why a job cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A fixed or free lattice too large for its dense modes.
    #[error("lattice.size = {size} with boundary = {boundary}: the dense modes are limited to n <= {max}")]
    DenseTooLarge {
        /// Sites per side.
        size: usize,
        /// Its boundary.
        boundary: Boundary,
        /// The largest n the dense modes take.
        max: usize,
    },
    /// The scene's run cannot be built.
    #[error(transparent)]
    Simulation(#[from] crate::simulation::SimulationError),
    /// The modal tier was forced on a scene it cannot propagate.
    #[error(transparent)]
    Modal(#[from] crate::modal::ModalError),
    /// A forced tier that does not answer this job.
    #[error("tier {forced} cannot answer {job} for this scene: it is answered by {tier}{why}")]
    WrongTier {
        /// The tier asked for.
        forced: Tier,
        /// The job.
        job: Job,
        /// The tier that answers it.
        tier: Tier,
        /// Why the forced one cannot (" (…)"), or empty.
        why: String,
    },
}

/// Plan `job` for `scene`; `force` picks a tier (refused when it cannot answer).
pub fn plan(scene: &Scene, job: Job, force: Option<Tier>) -> Result<Plan, PlanError> {
    plan_with(scene, job, force).map(|(p, _)| p)
}

/// Plan the simulate job of `scene` (one run: a sweep's variant) and keep the simulation
/// the planner built to decide it, its tier set (`modal`), so that a run is built once.
pub fn plan_simulation(
    scene: &Scene,
    force: Option<Tier>,
) -> Result<(Plan, Simulation), PlanError> {
    let (plan, sim) = plan_with(scene, Job::Simulate, force)?;
    // The simulate arm always keeps its simulation; the build is only a fallback.
    let mut sim = sim.map_or_else(|| Simulation::from_scene(scene), Ok)?;
    sim.modal = plan.tier == Tier::Modal;
    Ok((plan, sim))
}

/// [`plan`], with the simulation the simulate job's planning built.
fn plan_with(
    scene: &Scene,
    job: Job,
    force: Option<Tier>,
) -> Result<(Plan, Option<Simulation>), PlanError> {
    let n = scene.lattice.size;
    let periodic = scene.lattice.boundary == Boundary::Periodic;
    let mut ruled_out = Vec::new();
    let mut kept = None;
    let (tier, how, cost) = match job {
        Job::Dispersion | Job::Excite | Job::Chart => {
            let per_mode = match job {
                Job::Dispersion => 1e-7,
                // Floquet analysis of each mode: 0.14–0.29 s for 2312 modes (measured).
                Job::Excite => 8e-5,
                // 200 x 200 points, ~1/8 of the modes distinct, ~0.065 µs per trace
                // batched in lanes on 2 cores (tongues_fd32: 0.37 s measured, AMD EPYC;
                // 2.2 µs each before the batch).
                _ => 40_000.0 * 0.065e-6 / 8.0 / 2.0,
            };
            if periodic {
                (
                    Tier::Analytic,
                    "Bloch modes (2 x 2 per wavevector)".to_string(),
                    per_mode * (2 * n * n) as f64,
                )
            } else {
                ruled_out.push((
                    Tier::Analytic,
                    format!(
                        "boundary = \"{}\": the modes are not Bloch waves",
                        scene.lattice.boundary
                    ),
                ));
                if n > modes::MAX_DENSE_SIZE {
                    return Err(PlanError::DenseTooLarge {
                        size: n,
                        boundary: scene.lattice.boundary,
                        max: modes::MAX_DENSE_SIZE,
                    });
                }
                (
                    Tier::Modal,
                    "dense eigenmodes (four mirror blocks, faer)".to_string(),
                    dense_seconds(n) + per_mode * (2 * n * n) as f64,
                )
            }
        }
        Job::Camera => {
            let sim = Simulation::from_scene(scene)?;
            let frames = sim.settings.samples as f64 + 1.0;
            let pixels = scene.camera.as_ref().map_or(256, |c| c.pixels) as f64;
            // The fits: the (1,1)_T fit of every record length, camera and true
            // trajectory, and the spring fit of both full records, ~1.7e-7 s per degree
            // of freedom per frame fitted (4.6 s of camera_roundtrip's 24 s, measured).
            let full = sim.settings.samples + 1;
            let given = scene.camera.as_ref().map_or(&[][..], |c| &c.records[..]);
            let records: usize = crate::roundtrip::record_lengths(given, full).iter().sum();
            let fitted = (2 * (records + full)) as f64 * sim.system.dof() as f64;
            // Render, track and the spectra ≈ 150 ns per pixel per frame on 2 cores
            // (calibrated on camera_roundtrip: 256 px, 2001 frames).
            let cost =
                sim.estimated_seconds() + 150e-9 * pixels * pixels * frames + 1.7e-7 * fitted;
            let tier = if sim.modal {
                Tier::Modal
            } else {
                Tier::Lattice
            };
            (
                tier,
                "simulate, draw every sample (synthetic camera), track, fit".into(),
                cost,
            )
        }
        Job::Simulate => {
            ruled_out.push((Tier::Analytic, "a trajectory is asked for: closed forms give spectra and averages, not a time series".into()));
            // The integrator's settings only for a run that will use them.
            let integrator = matches!(force, Some(t) if t != Tier::Modal);
            let mut sim = Simulation::for_tier(scene, integrator)?;
            let modal_ok = crate::modal::applicable(&sim.system);
            let use_modal = match force {
                Some(Tier::Modal) => modal_ok.clone().map(|_| true)?,
                Some(_) => false,
                None => sim.modal,
            };
            if use_modal {
                let setup = if periodic { 1e-3 } else { dense_seconds(n) };
                let basis = if periodic { "Fourier" } else { "dense" };
                let cost = setup + sim.estimated_seconds() + sim.analysis_seconds();
                kept = Some(sim);
                (
                    Tier::Modal,
                    format!("exact per-mode propagation ({basis} basis)"),
                    cost,
                )
            } else {
                let why = match (modal_ok, force) {
                    (Err(e), _) => e.to_string(),
                    (Ok(()), Some(f)) => format!("the forced tier is {f}"),
                    (Ok(()), None) => format!(
                        "run.integrator = \"{}\" names an integrator",
                        sim.settings.method.name()
                    ),
                };
                ruled_out.push((Tier::Modal, why));
                ruled_out.push((Tier::Chain, "the chain is not a trajectory source: the modal tier propagates pure (1,1)_T row motion exactly".into()));
                sim.modal = false;
                let m = sim.settings.method;
                let how = if m.is_fixed_step() {
                    format!(
                        "{} with step {:.3e} s",
                        m.name(),
                        sim.settings.effective_step()
                    )
                } else {
                    let rtol = crate::io::num(sim.settings.tolerance);
                    if sim.settings.tolerance == sim.tolerance {
                        format!("{} at rtol = atol = {rtol}", m.name())
                    } else {
                        format!(
                            "{} at rtol = atol = {rtol} (auto: what its fastest mode needs for run.tolerance = {})",
                            m.name(),
                            crate::io::num(sim.tolerance)
                        )
                    }
                };
                let cost = sim.estimated_seconds() + sim.analysis_seconds();
                kept = Some(sim);
                (Tier::Lattice, how, cost)
            }
        }
    };
    if let Some(f) = force {
        if f != tier {
            return Err(PlanError::WrongTier {
                forced: f,
                job,
                tier,
                why: ruled_out
                    .iter()
                    .find(|(t, _)| *t == f)
                    .map_or(String::new(), |(_, w)| format!(" ({w})")),
            });
        }
    }
    let runs = if job == Job::Simulate {
        scene.variants.len().max(1)
    } else {
        1
    };
    let plan = Plan {
        job,
        tier,
        ruled_out,
        how,
        estimated_seconds: cost * runs as f64 + BASE_SECONDS,
    };
    Ok((plan, kept))
}

/// The jobs a scene asks for, in the order `run` does them.
pub fn jobs(scene: &Scene) -> Vec<Job> {
    let j = scene.jobs();
    [
        (j.dispersion, Job::Dispersion),
        (j.excite, Job::Excite),
        (j.chart, Job::Chart),
        (j.simulate, Job::Simulate),
        (j.camera, Job::Camera),
    ]
    .into_iter()
    .filter_map(|(on, job)| on.then_some(job))
    .collect()
}

/// Nanoseconds per grain-step assumed when estimating a DEM scene's cost: what
/// `bench dem` measured on 2 threads over 8 drive periods at 7 000 – 63 000 grains
/// (57 – 61 ns, results/performance.md, section DEM), rounded up; the 35 000-grain imprint
/// scenes took 72 – 76 ns with other work on the machine.
pub const DEM_NS_ESTIMATE: f64 = 65.0;

/// The planner's answer for a DEM scene (tier 4): how many grains, how many steps of
/// which step, and the estimated wall time on this machine.
#[derive(Debug, Clone, PartialEq)]
pub struct DemPlan {
    /// Grains of the bed.
    pub grains: usize,
    /// Steps the run takes (settling included; a run that continues another run's state
    /// neither settles nor starts at −T/4).
    pub steps: u64,
    /// The step in √(d/g).
    pub step: f64,
    /// Steps per contact time t_c.
    pub steps_per_contact: f64,
    /// The step in s.
    pub step_s: f64,
    /// Drive periods after settling.
    pub periods: f64,
    /// The drive period in √(d/g).
    pub period: f64,
    /// Estimated wall time (s): steps × grains × [`DEM_NS_ESTIMATE`].
    pub estimated_seconds: f64,
}

/// Plan a DEM scene ([`DemPlan`]).
pub fn dem_plan(scene: &crate::dem::scene::DemScene) -> DemPlan {
    let dt = scene.step();
    let d = crate::dem::driver::Driver::new(&scene.timetable(dt));
    let steps = match &scene.dem.run.start_from {
        Some(_) => d.total_steps(dt, 0, 0.0),
        None => d.steps_left(dt, 0.0),
    };
    let grains = scene.grain_count();
    DemPlan {
        grains,
        steps,
        step: dt,
        steps_per_contact: scene.contact_time() / dt,
        step_s: dt * scene.time_unit_s(),
        periods: scene.dem.run.periods,
        period: 2.0 * std::f64::consts::PI / scene.params().omega,
        estimated_seconds: DEM_NS_ESTIMATE * 1e-9 * steps as f64 * grains as f64,
    }
}

impl DemPlan {
    /// The plan of extending a finished run of the scene by `periods` drive periods (no
    /// settling).
    pub fn extended(&self, periods: f64) -> DemPlan {
        let steps = (periods * self.period / self.step).ceil() as u64;
        DemPlan {
            steps,
            periods,
            estimated_seconds: DEM_NS_ESTIMATE * 1e-9 * steps as f64 * self.grains as f64,
            ..self.clone()
        }
    }
}

impl fmt::Display for DemPlan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "dem: {} — {} grains, {} steps of {} √(d/g) = t_c/{} ({} s), {} drive periods (estimated {} at {} ns per grain-step on two threads; `granlat dem` runs it, LAMMPS through `granlat dem --export-lammps`)",
            Tier::Dem,
            self.grains,
            self.steps,
            crate::io::sig(self.step, 4),
            crate::io::sig(self.steps_per_contact, 3),
            crate::io::sig(self.step_s, 3),
            self.periods,
            seconds(self.estimated_seconds),
            DEM_NS_ESTIMATE
        )
    }
}
