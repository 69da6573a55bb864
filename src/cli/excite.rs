//! `granlat excite SCENE [--chart]`: Floquet analysis of every normal mode under the
//! scene's parametric forcing, the dominant mode and the predicted melting time; with
//! `--chart`, the stability chart (Arnold tongues) over f_mr and depth.

use granlat::excite::{self, Axis, ChartGrid};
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
    #[arg(long, value_parser = super::positive)]
    pub rate_min: Option<f64>,
    /// Chart: highest modulation rate f_mr in Hz [default: 1.2 × 2 f_max].
    #[arg(long, value_parser = super::positive)]
    pub rate_max: Option<f64>,
    /// Chart: number of f_mr columns.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=4000))]
    pub rate_steps: u32,
    /// Chart: largest depth h, in (0, 1] (the smallest is 0).
    #[arg(long, default_value_t = 1.0, value_parser = super::depth)]
    pub depth_max: f64,
    /// Chart: number of depth rows.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=4000))]
    pub depth_steps: u32,
}

impl Args {
    /// The defaults of the command line for `scene`, with or without the chart.
    pub fn defaults(scene: PathBuf, chart: bool) -> Args {
        Args {
            scene,
            out: None,
            chart,
            rate_min: None,
            rate_max: None,
            rate_steps: 200,
            depth_max: 1.0,
            depth_steps: 200,
        }
    }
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
    let runs = super::variants(scene, out);
    for (_, dir) in &runs {
        super::claim(dir, granlat::output::excite::FILES, "excite", &args.scene)?;
    }
    for (scene, dir) in &runs {
        write(scene, dir, args)?;
    }
    Ok(())
}

/// Analyse one scene into `out`.
fn write(scene: &Scene, out: &Path, args: &Args) -> Result<(), String> {
    if scene.coupling.quartic != 0.0 {
        super::warn("coupling.quartic is ignored: the Floquet analysis is the linear stability of the lattice");
    }
    let a = excite::analyse_scene(scene)?;
    let chart = if args.chart {
        let f_max = a.f_max();
        let grid = ChartGrid {
            rate: Axis {
                lo: args.rate_min.unwrap_or(0.1 * f_max),
                hi: args.rate_max.unwrap_or(2.4 * f_max),
                steps: args.rate_steps as usize,
            },
            depth: Axis {
                lo: 0.0,
                hi: args.depth_max,
                steps: args.depth_steps as usize,
            },
        };
        if !(grid.rate.lo > 0.0 && grid.rate.hi > grid.rate.lo && grid.rate.hi.is_finite()) {
            return Err(format!(
                "--rate-min {} and --rate-max {} must satisfy 0 < min < max",
                granlat::io::num(grid.rate.lo),
                granlat::io::num(grid.rate.hi)
            ));
        }
        if f_max / grid.rate.lo > excite::MAX_PERIOD_RATIO {
            return Err(format!(
                "--rate-min {} Hz is too slow: the highest mode ({f_max:.4} Hz) would be more than {} times faster (the chart's cost grows with that ratio): give --rate-min above {:.3e} Hz",
                granlat::io::num(grid.rate.lo),
                excite::MAX_PERIOD_RATIO,
                f_max / excite::MAX_PERIOD_RATIO
            ));
        }
        let start = std::time::Instant::now();
        let points = excite::chart(&a.modes, a.drive.gamma, &grid);
        eprintln!(
            "chart: {} x {} points in {:.2} s",
            grid.rate.steps,
            grid.depth.steps,
            start.elapsed().as_secs_f64()
        );
        Some((grid, points))
    } else {
        None
    };
    let s = granlat::output::excite::write(
        &scene.name,
        &a,
        chart.as_ref().map(|(g, p)| (g, p.as_slice())),
        out,
    )
    .map_err(|e| e.to_string())?;
    println!(
        "{}: dominant mode {:.4} Hz grows at {:.4} 1/s, responds at {:.4} Hz; threshold depth {}; predicted melting time {} -> {}",
        scene.name,
        s.dominant_frequency_hz,
        s.growth_rate,
        s.response_frequency_hz,
        s.threshold_depth.map_or("none below 1".into(), |h| format!("{h:.4}")),
        match (s.predicted_melting_time, &s.predicted_melting_note) {
            (Some(t), _) => format!("{t:.2} s"),
            (None, Some(why)) => format!("none ({why})"),
            (None, None) => "none".into(),
        },
        out.display()
    );
    Ok(())
}
