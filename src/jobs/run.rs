//! The run job: every job of a scene's `[ask]` through the planner (`granlat run`).

use super::{
    dispersion, excite, plan, simulate, ChartRequest, DispersionRun, ExciteRun, JobError, SimRun,
    SimulateHooks,
};
use crate::plan::{Job, Plan, Tier};
use crate::roundtrip::Roundtrip;
use crate::scene::Scene;
use std::time::Instant;

/// How [`run()`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// The tier forced on the simulate job (None: the planner's choice).
    pub simulate_tier: Option<Tier>,
    /// Skip a simulate or camera job estimated to take longer than this (s).
    pub budget: Option<f64>,
    /// Samples on the Γ–X edge of the dispersion's path.
    pub dispersion_points: usize,
    /// The grid of the chart job.
    pub chart: ChartRequest,
}

impl Default for RunOptions {
    /// The command line's: the planner's tiers, no budget, 120 path samples per edge,
    /// the default chart.
    fn default() -> RunOptions {
        RunOptions {
            simulate_tier: None,
            budget: None,
            dispersion_points: 120,
            chart: ChartRequest::default(),
        }
    }
}

/// What one job of [`run()`] computed.
#[derive(Debug, Clone)]
pub enum JobOutcome {
    /// The dispersion of each lattice.
    Dispersion(Vec<DispersionRun>),
    /// The forcing analysis of each lattice (with the chart, for the chart job).
    Excite(Vec<ExciteRun>),
    /// The camera round trip.
    Camera(Box<Roundtrip>),
    /// Every run of the `[run]`.
    Simulate(Vec<SimRun>),
    /// Not run: the planner's estimate is over the budget (why, in one line).
    Skipped(String),
}

/// What one job of [`run()`] did, for the user and for the planner's own check.
#[derive(Debug, Clone)]
pub struct JobReport {
    /// The job.
    pub job: Job,
    /// The tier the planner chose.
    pub tier: Tier,
    /// The planner's estimate (s).
    pub estimated_seconds: f64,
    /// Measured wall time (s), the caller's handling of the outcome included; None
    /// when the job was skipped.
    pub wall_seconds: Option<f64>,
    /// One line for the user.
    pub line: String,
}

/// What a caller sees of [`run()`] while it goes: each job as it starts, and the
/// simulate job's runs ([`SimulateHooks`]). `()` sees nothing.
pub trait RunHooks: SimulateHooks {
    /// Job `plan` starts now.
    fn starting(&mut self, _plan: &Plan) {}
}

impl RunHooks for () {}

/// Plan every job of `scene`'s `[ask]` first (a job that cannot run is the error
/// before any work), then run them in order, handing each job's outcome to `done` as
/// soon as it is computed (the command line writes its files there); `hooks` sees each
/// job start and the simulate job's runs. The excite job is folded into the chart job when
/// both are asked for (the chart's outcome carries both).
///
/// ```
/// use granlat::jobs::{self, JobError, JobOutcome, RunOptions};
/// use granlat::scene::Scene;
///
/// let scene = Scene::from_toml_str(
///     "name = \"r\"\n[lattice]\nsize = 8\nboundary = \"periodic\"\n\
///      [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.3\n\
///      [forcing]\nrate_hz = 3.0\ndepth = 0.1\n",
///     "r.toml",
/// )?;
/// let mut seen = Vec::new();
/// let reports = jobs::run(&scene, &RunOptions::default(), &mut (), |plan, outcome| {
///     seen.push((plan.job, matches!(outcome, JobOutcome::Excite(_))));
///     Ok::<(), JobError>(())
/// })?;
/// // No [run]: the dispersion, then the forcing analysis.
/// assert_eq!(seen.len(), 2);
/// assert!(seen[1].1);
/// assert!(reports.iter().all(|r| r.wall_seconds.is_some()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run<E: From<JobError>>(
    scene: &Scene,
    options: &RunOptions,
    hooks: &mut dyn RunHooks,
    mut done: impl FnMut(&Plan, JobOutcome) -> Result<(), E>,
) -> Result<Vec<JobReport>, E> {
    let plans = plan(scene, options.simulate_tier)?;
    let chart_asked = plans.iter().any(|p| p.job == Job::Chart);
    let mut reports = Vec::new();
    for p in &plans {
        hooks.starting(p);
        let start = Instant::now();
        let over_budget = options.budget.filter(|&b| p.estimated_seconds > b);
        let outcome = match p.job {
            Job::Excite if chart_asked => continue,
            Job::Camera | Job::Simulate if over_budget.is_some() => JobOutcome::Skipped(format!(
                "{} skipped (estimated {:.0} s > budget {:.0} s; `granlat reproduce --all` runs it)",
                if p.job == Job::Camera {
                    "camera"
                } else {
                    "simulate"
                },
                p.estimated_seconds,
                over_budget.unwrap_or(0.0)
            )),
            Job::Dispersion => {
                JobOutcome::Dispersion(dispersion(scene, options.dispersion_points)?)
            }
            Job::Excite => JobOutcome::Excite(excite(scene, None)?),
            Job::Chart => JobOutcome::Excite(excite(scene, Some(&options.chart))?),
            Job::Camera => JobOutcome::Camera(Box::new(
                crate::roundtrip::roundtrip(scene).map_err(JobError::from)?,
            )),
            Job::Simulate => JobOutcome::Simulate(simulate(scene, options.simulate_tier, hooks)?),
        };
        let skipped = match &outcome {
            JobOutcome::Skipped(why) => Some(why.clone()),
            _ => None,
        };
        done(p, outcome)?;
        reports.push(JobReport {
            job: p.job,
            tier: p.tier,
            estimated_seconds: p.estimated_seconds,
            wall_seconds: skipped.is_none().then(|| start.elapsed().as_secs_f64()),
            line: skipped.unwrap_or_else(|| format!("{} by {}", p.job, p.tier)),
        });
    }
    Ok(reports)
}
