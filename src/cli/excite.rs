//! `granlat excite SCENE [--chart]`: Floquet analysis of every normal mode under the
//! scene's parametric forcing, the dominant mode and the predicted melting time; with
//! `--chart`, the stability chart (Arnold tongues) over f_mr and depth.

use granlat::jobs::{self, ChartRequest};
use granlat::scene::Scene;
use std::path::{Path, PathBuf};

/// Arguments of `granlat excite`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file with a `[forcing]` section.
    pub scene: PathBuf,
    /// Output directory [default: results/SCENE_NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also compute the stability chart: tongues.csv and tongues.png.
    #[arg(long)]
    pub chart: bool,
    /// Chart: lowest modulation rate f_mr in Hz [default: 0.05 × 2 f_max].
    #[arg(long, value_parser = super::positive, requires = "chart")]
    pub rate_min: Option<f64>,
    /// Chart: highest modulation rate f_mr in Hz [default: 1.2 × 2 f_max].
    #[arg(long, value_parser = super::positive, requires = "chart")]
    pub rate_max: Option<f64>,
    /// Chart: number of f_mr columns.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=4000), requires = "chart")]
    pub rate_steps: u32,
    /// Chart: largest depth h, in (0, 1] (the smallest is 0).
    #[arg(long, default_value_t = 1.0, value_parser = super::depth, requires = "chart")]
    pub depth_max: f64,
    /// Chart: number of depth rows.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=4000), requires = "chart")]
    pub depth_steps: u32,
}

/// Run the analysis and write its files.
pub fn run(args: &Args) -> Result<(), String> {
    let scene = super::load_scene(&args.scene)?;
    let out = super::out_dir(&args.out, &scene);
    let fail = |e: String| format!("scene {}: {e}", args.scene.display());
    write_all(&scene, &out, args).map_err(fail)
}

/// Analyse `scene` (a sweep: every variant into its own folder) into `out` with the
/// chart options of `args` (its scene file owns the outputs; its out is not used).
pub(crate) fn write_all(scene: &Scene, out: &Path, args: &Args) -> Result<(), String> {
    let dirs = granlat::output::run::folders(scene, out);
    for dir in &dirs {
        super::claim(dir, granlat::output::excite::FILES, "excite", &args.scene)?;
    }
    let request = args.chart.then_some(ChartRequest {
        rate_min: args.rate_min,
        rate_max: args.rate_max,
        rate_steps: args.rate_steps as usize,
        depth_max: args.depth_max,
        depth_steps: args.depth_steps as usize,
    });
    let runs = jobs::excite(scene, request.as_ref()).map_err(|e| super::said(&e))?;
    for ((e, dir), run) in jobs::each(scene).iter().zip(&dirs).zip(&runs) {
        let said = granlat::output::excite::write(&e.scene.name, run, dir);
        super::say(&said.map_err(|e| e.to_string())?);
    }
    Ok(())
}
