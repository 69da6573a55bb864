//! `granlat excite SCENE [--chart]`: Floquet analysis of every normal mode under the
//! scene's parametric forcing, the dominant mode and the predicted melting time; with
//! `--chart`, the stability chart (Arnold tongues) over f_mr and depth.

use crate::excite::{self, ChartGrid, Drive};
use crate::io::{self, num, Csv};
use crate::lattice::{DisplacementField, Lattice};
use crate::scene::{Boundary, Scene};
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
    #[arg(long)]
    pub rate_min: Option<f64>,
    /// Chart: highest modulation rate f_mr in Hz [default: 1.2 × 2 f_max].
    #[arg(long)]
    pub rate_max: Option<f64>,
    /// Chart: number of f_mr columns.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=4000))]
    pub rate_steps: u32,
    /// Chart: largest depth h (the smallest is 0).
    #[arg(long, default_value_t = 1.0)]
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
    if scene.variants.is_empty() {
        return write(&scene, &out, args).map_err(fail);
    }
    // A sweep: every variant into its own folder.
    for v in &scene.variants {
        write(&v.scene, &out.join(&v.slug), args).map_err(fail)?;
    }
    Ok(())
}

/// The drive of a scene's `[forcing]` and `[damping]`.
pub fn drive_of(scene: &Scene) -> Result<Drive, String> {
    let f = scene.forcing.as_ref().ok_or(
        "excite needs a [forcing] section (rate_hz and depth): `granlat template` shows it",
    )?;
    let (depth, _) = f.depth_and_phase();
    Ok(Drive {
        depth,
        omega: 2.0 * std::f64::consts::PI * f.rate_hz,
        gamma: scene.damping.rate,
    })
}

/// Analyse `scene` into `out` with the chart options of `args` (its scene and out are
/// not used).
pub(crate) fn write(scene: &Scene, out: &Path, args: &Args) -> Result<(), String> {
    let drive = drive_of(scene)?;
    let lattice = Lattice::from_scene(scene);
    if scene.coupling.quartic != 0.0 {
        super::warn("coupling.quartic is ignored: the Floquet analysis is the linear stability of the lattice");
    }
    let u0 = scene
        .initial
        .as_ref()
        .and_then(|i| match (i.mode_k_index, i.mode_amplitude) {
            (Some(j), Some(a)) => Some(DisplacementField::mode_11t(&lattice, j, a).u),
            _ => None,
        });
    let modes = excite::mode_set(&lattice, u0.as_deref()).map_err(|e| e.to_string())?;
    let results = excite::growth(&modes, &drive);
    let threshold = excite::threshold_depth(&modes, &drive);
    // The thermal level the growth starts from: the initial draw's, else the bath's.
    let temperature = match scene.initial_temperature() {
        t if t > 0.0 => t,
        _ => scene.bath.as_ref().map_or(0.0, |b| b.temperature),
    };
    let melting = excite::melting_time(
        &modes,
        &results,
        &drive,
        temperature,
        scene.bath.is_some(),
        lattice.mass,
    );
    // Rigid motions (zero modes) neither oscillate nor grow: they are not candidates.
    let max_omega = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
    let dominant = (0..modes.len())
        .filter(|&k| modes[k].omega > 1e-6 * max_omega)
        .max_by(|&a, &b| {
            results[a]
                .growth_rate
                .total_cmp(&results[b].growth_rate)
                .then(b.cmp(&a))
        })
        .ok_or("the lattice has no oscillating modes")?;
    let chart = if args.chart {
        let f_max =
            modes.iter().map(|m| m.omega).fold(0.0, f64::max) / (2.0 * std::f64::consts::PI);
        let grid = ChartGrid {
            rate: (
                args.rate_min.unwrap_or(0.1 * f_max),
                args.rate_max.unwrap_or(2.4 * f_max),
                args.rate_steps as usize,
            ),
            depth: (0.0, args.depth_max, args.depth_steps as usize),
        };
        if !(grid.rate.0 > 0.0 && grid.rate.1 > grid.rate.0 && grid.rate.1.is_finite()) {
            return Err(format!(
                "--rate-min {} and --rate-max {} must satisfy 0 < min < max",
                grid.rate.0, grid.rate.1
            ));
        }
        if !(args.depth_max > 0.0 && args.depth_max <= 1.0) {
            return Err(format!("--depth-max {} must be in (0, 1]", args.depth_max));
        }
        let start = std::time::Instant::now();
        let points = excite::chart(&modes, drive.gamma, &grid);
        eprintln!(
            "chart: {} x {} points in {:.2} s",
            grid.rate.2,
            grid.depth.2,
            start.elapsed().as_secs_f64()
        );
        Some((grid, points))
    } else {
        None
    };

    let e = |e: io::WriteError| e.to_string();
    io::ensure_dir(out).map_err(e)?;
    let mut order: Vec<usize> = (0..modes.len()).collect();
    order.sort_by(|&a, &b| modes[a].omega.total_cmp(&modes[b].omega).then(a.cmp(&b)));
    let mut csv = Csv::new(&[
        "mode",
        "frequency_hz",
        "multiplier",
        "growth_rate",
        "response_frequency_hz",
        "unstable",
        "lindemann_weight",
        "k_index",
    ]);
    for (rank, &k) in order.iter().enumerate() {
        let (m, r) = (&modes[k], &results[k]);
        let j = m.k_index.map_or(String::new(), |j| j.to_string());
        csv.row(&[
            &rank,
            &num(m.omega / (2.0 * std::f64::consts::PI)),
            &num(r.multiplier),
            &num(r.growth_rate),
            &num(r.response_hz),
            &r.unstable,
            &num(m.weight),
            &j,
        ]);
    }
    csv.write(&out.join("growth.csv")).map_err(e)?;
    let (dm, dr) = (&modes[dominant], &results[dominant]);
    let k_index = (lattice.boundary == Boundary::Periodic)
        .then(|| excite::nearest_11t_index(&lattice, dm.omega));
    let summary = serde_json::json!({
        "scene": scene.name,
        "rate_hz": drive.omega / (2.0 * std::f64::consts::PI),
        "depth": drive.depth,
        "damping_rate": drive.gamma,
        "dominant_frequency_hz": dm.omega / (2.0 * std::f64::consts::PI),
        "response_frequency_hz": dr.response_hz,
        "growth_rate": dr.growth_rate,
        "multiplier": dr.multiplier,
        "dominant_11T_k_index": k_index,
        "unstable_modes": results.iter().filter(|r| r.unstable).count(),
        "threshold_depth": threshold,
        "predicted_melting_time": melting,
        "melting_lindemann": excite::MELTING_LINDEMANN,
        "temperature": temperature,
        "lindemann_definition": crate::observe::LINDEMANN_DEFINITION,
        "notes": "linear stability of the lattice (quartic ignored); growth_rate = ln(multiplier) f_mr; predicted_melting_time from the exact per-mode moments (see the excite module docs)",
    });
    io::write_json(&out.join("excite.json"), &summary).map_err(e)?;
    io::write_json(&out.join("summary.json"), &summary).map_err(e)?;
    if let Some((grid, points)) = &chart {
        let mut t = Csv::new(&[
            "rate_hz",
            "depth",
            "max_growth_rate",
            "dominant_k_index",
            "unstable_undamped",
        ]);
        for p in points {
            let j = if p.dominant_omega > 0.0 && lattice.boundary == Boundary::Periodic {
                excite::nearest_11t_index(&lattice, p.dominant_omega).to_string()
            } else {
                String::new()
            };
            // Six significant digits: the chart's own accuracy (tr M to ~1e-5), and a
            // table a third the size of full precision.
            let (r, d, g) = (
                format!("{:.6}", p.rate_hz),
                format!("{:.5}", p.depth),
                format!("{:.5e}", p.max_growth_rate),
            );
            t.row(&[&r, &d, &g, &j, &p.unstable_undamped]);
        }
        t.write(&out.join("tongues.csv")).map_err(e)?;
        let title = format!(
            "{}: growth rate of the fastest mode (γ = {} s⁻¹)",
            scene.name, drive.gamma
        );
        let here = (drive.omega / (2.0 * std::f64::consts::PI), drive.depth);
        let fig = crate::plot::render(
            "tongues.png",
            crate::plot::tongues::SIZE,
            |r| crate::plot::tongues::draw(r, points, grid, &title, here),
            |r| crate::plot::tongues::draw(r, points, grid, &title, here),
        )
        .map_err(|e| e.to_string())?;
        // PNG only: as SVG the 40 000 cells of the heat map would be megabytes.
        io::write_atomic(&out.join("tongues.png"), &fig.png).map_err(e)?;
    }
    println!(
        "{}: dominant mode {:.4} Hz grows at {:.4} 1/s, responds at {:.4} Hz; threshold depth {}; predicted melting time {} -> {}",
        scene.name,
        dm.omega / (2.0 * std::f64::consts::PI),
        dr.growth_rate,
        dr.response_hz,
        threshold.map_or("none below 1".into(), |h| format!("{h:.4}")),
        melting.map_or("never".into(), |t| format!("{t:.2} s")),
        out.display()
    );
    Ok(())
}
