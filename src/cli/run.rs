//! `granlat run SCENE`: every job of the scene's `[ask]` through the planner, and
//! `granlat plan SCENE`: what that would do, why, and what it would cost.

use granlat::jobs;
use granlat::plan::Tier;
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
    let text = std::fs::read_to_string(&args.scene).unwrap_or_default();
    if granlat::dem::scene::is_dem_text(&text) {
        let scene = granlat::dem::scene::DemScene::load(&args.scene).map_err(|e| e.to_string())?;
        print!("{}", granlat::plan::dem_plan(&scene));
        return Ok(());
    }
    let scene = super::load_scene(&args.scene)?;
    let plans = granlat::jobs::plan(&scene, args.tier)
        .map_err(|e| format!("scene {}: {e}", args.scene.display()))?;
    for p in plans {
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

/// Plan and run every job of `scene` into `out` ([`granlat::jobs::run`]; each job's files
/// written as soon as it is computed, every output folder claimed before any work);
/// returns what each job did.
pub fn run_scene(
    scene: &Scene,
    file: &Path,
    out: &Path,
    opts: Options,
) -> Result<Vec<jobs::JobReport>, String> {
    let tag = |e: String| format!("scene {}: {e}", file.display());
    let plans = jobs::plan(scene, opts.tier).map_err(|e| tag(e.to_string()))?;
    for p in &plans {
        granlat::output::run::claim(scene, p.job, file, out, super::overwrite())
            .map_err(|e| tag(super::said(&e)))?;
    }
    let options = jobs::RunOptions {
        simulate_tier: opts.tier,
        budget: opts.budget,
        ..jobs::RunOptions::default()
    };
    // `run` prints each job's plan (with its estimate) as it starts.
    let mut hooks = super::simulate::Bars::new(opts.progress);
    hooks.announce = false;
    jobs::run(scene, &options, &mut hooks, |_, outcome| {
        let said = granlat::output::run::write(scene, out, &outcome, opts.trajectory)
            .map_err(|e| Failed(e.to_string()))?;
        super::say(&said);
        Ok::<(), Failed>(())
    })
    .map_err(|Failed(e)| tag(e))
}

/// A job's failure or its files', in one line.
struct Failed(String);

impl From<jobs::JobError> for Failed {
    fn from(e: jobs::JobError) -> Failed {
        Failed(super::said(&e))
    }
}
