//! `granlat dispersion SCENE`.

use granlat::jobs::{self, Job, JobOutcome};
use granlat::scene::Scene;
use std::path::{Path, PathBuf};

/// Arguments of `granlat dispersion`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (TOML; `granlat template` prints every key), e.g. models/dispersion_fd25.toml.
    pub scene: PathBuf,
    /// Output directory [default: results/SCENE_NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Samples of the Bloch bands on the Γ–X edge of the path (X–M gets as many, M–Γ √2
    /// times as many).
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub points: u32,
}

/// Compute and write (a sweep: every variant into its own folder); returns the output
/// directory.
pub fn run(args: &Args) -> Result<PathBuf, String> {
    let scene = super::load_scene(&args.scene)?;
    let out = super::out_dir(&args.out, &scene);
    write(&scene, &args.scene, &out, args.points as usize)
        .map_err(|e| format!("scene {}: {e}", args.scene.display()))?;
    Ok(out)
}

/// Compute the dispersion of `scene` (read from `file`; with a `[sweep]`, of each
/// variant into `out/SLUG/`), write every file into `out` and print one line per lattice.
pub fn write(scene: &Scene, file: &Path, out: &Path, points: usize) -> Result<(), String> {
    let claim = granlat::output::run::claim(scene, Job::Dispersion, file, out, super::overwrite());
    claim.map_err(|e| super::said(&e))?;
    let runs = jobs::dispersion(scene, points).map_err(|e| e.to_string())?;
    let said = granlat::output::run::write(scene, out, &JobOutcome::Dispersion(runs), false);
    super::say(&said.map_err(|e| e.to_string())?);
    Ok(())
}
