//! `granlat run SCENE`: every job of the scene's `[ask]` through the planner, and
//! `granlat plan SCENE`: what that would do, why, and what it would cost.

use granlat::plan::{self, Job, Tier};
use granlat::scene::Scene;
use std::path::{Path, PathBuf};

/// Arguments of `granlat run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file; its `[ask]` section lists the jobs (default: dispersion, excite with a
    /// `[forcing]`, simulate with a `[run]`).
    pub scene: PathBuf,
    /// Output directory [default: results/SCENE_NAME/]; excite goes to its excite/.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Force the tier of the simulate job: modal or lattice.
    #[arg(long, value_enum)]
    pub tier: Option<Tier>,
}

/// Arguments of `granlat plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Plan as if this tier were forced.
    #[arg(long, value_enum)]
    pub tier: Option<Tier>,
}

/// How `run_scene` runs.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Forced tier for simulate.
    pub tier: Option<Tier>,
    /// Progress bar.
    pub progress: bool,
    /// Write trajectory/.
    pub trajectory: bool,
    /// Skip a simulate job estimated to take longer (s).
    pub budget: Option<f64>,
}

/// `granlat plan`.
pub fn plan_command(args: &PlanArgs) -> Result<(), String> {
    let scene = super::load_scene(&args.scene)?;
    for job in plan::jobs(&scene) {
        let force = if job == Job::Simulate {
            args.tier
        } else {
            None
        };
        let p = plan::plan(&scene, job, force)
            .map_err(|e| format!("scene {}: {e}", args.scene.display()))?;
        print!("{p}");
    }
    Ok(())
}

/// `granlat run`.
pub fn run(args: &Args) -> Result<(), String> {
    let scene = super::load_scene(&args.scene)?;
    let out = super::out_dir(&args.out, &scene);
    let opts = Options {
        tier: args.tier,
        progress: true,
        trajectory: true,
        budget: None,
    };
    run_scene(&scene, &args.scene, &out, opts).map(|_| ())
}

/// What one job of [`run_scene`] did.
#[derive(Debug, Clone)]
pub struct JobReport {
    /// The job.
    pub job: Job,
    /// The tier the planner chose.
    pub tier: Tier,
    /// The planner's estimate (s).
    pub estimated_seconds: f64,
    /// Measured wall time (s); None when the job was skipped.
    pub wall_seconds: Option<f64>,
    /// One line for the user.
    pub line: String,
}

/// Plan and run every job of `scene` into `out`; returns what each job did.
pub fn run_scene(
    scene: &Scene,
    file: &Path,
    out: &Path,
    opts: Options,
) -> Result<Vec<JobReport>, String> {
    let tag = |e: String| format!("scene {}: {e}", file.display());
    let jobs = plan::jobs(scene);
    // Plan everything first: a job that cannot run is reported before any work.
    let plans = jobs
        .iter()
        .map(|&job| {
            plan::plan(
                scene,
                job,
                if job == Job::Simulate {
                    opts.tier
                } else {
                    None
                },
            )
        })
        .collect::<Result<Vec<_>, String>>()
        .map_err(tag)?;
    let mut done = Vec::new();
    for p in &plans {
        eprint!("{p}");
        let start = std::time::Instant::now();
        let report = |line: String, wall_seconds: Option<f64>| JobReport {
            job: p.job,
            tier: p.tier,
            estimated_seconds: p.estimated_seconds,
            wall_seconds,
            line,
        };
        let skipped = |why: String| report(why, None);
        match p.job {
            Job::Dispersion => super::dispersion::write(scene, file, out, 120).map_err(tag)?,
            Job::Excite if jobs.contains(&Job::Chart) => continue, // the chart job writes both
            Job::Excite | Job::Chart => {
                let a = super::excite::Args::defaults(file.to_path_buf(), p.job == Job::Chart);
                for (scene, dir) in super::variants(scene, out) {
                    super::excite::write_all(scene, &dir.join("excite"), &a).map_err(tag)?;
                }
            }
            Job::Camera => {
                if let Some(budget) = opts.budget {
                    if p.estimated_seconds > budget {
                        done.push(skipped(format!(
                            "camera skipped (estimated {:.0} s > budget {budget:.0} s; use --all)",
                            p.estimated_seconds
                        )));
                        continue;
                    }
                }
                let camera = out.join("camera");
                super::claim(&camera, granlat::output::roundtrip::FILES, "run", file)
                    .map_err(tag)?;
                let rt = granlat::roundtrip::roundtrip(scene).map_err(tag)?;
                let line = granlat::output::roundtrip::write(&scene.name, &rt, &camera)
                    .map_err(|e| tag(e.to_string()))?;
                eprintln!("{line}");
            }
            Job::Simulate => {
                if let Some(budget) = opts.budget {
                    if p.estimated_seconds > budget {
                        done.push(skipped(format!("simulate skipped (estimated {:.0} s > budget {budget:.0} s; use --all)", p.estimated_seconds)));
                        continue;
                    }
                }
                super::simulate::simulate_scene(
                    scene,
                    file,
                    out,
                    opts.progress,
                    opts.trajectory,
                    opts.tier,
                )
                .map_err(tag)?
            }
        }
        done.push(report(
            format!("{} by {}", p.job, p.tier),
            Some(start.elapsed().as_secs_f64()),
        ));
    }
    Ok(done)
}
