//! `granlat simulate SCENE`: integrate the lattice ODEs and write the trajectory, the
//! observables, a summary and the γ_M(t) plot. A scene with `[sweep]` runs every
//! variant into its own sub-folder and draws all of them in one plot.

use crate::dynamics::initial::State;
use crate::dynamics::integrate::{analysis, Observer};
use crate::io::{self, num, Csv};
use crate::observe;
use crate::plot::lindemann::Curve;
use crate::scene::Scene;
use crate::simulation::{Outcome, Simulation};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `granlat simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file with a [run] section.
    pub scene: PathBuf,
    /// Output directory [default: results/SCENE_NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw a progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Do not write trajectory/ (observables, summary and plot only).
    #[arg(long)]
    pub no_trajectory: bool,
    /// Force a tier: modal (exact, linear scenes) or lattice (an integrator).
    #[arg(long, value_enum)]
    pub tier: Option<crate::plan::Tier>,
}

/// What one run reports.
pub struct Report {
    /// Label (sweep) or scene name.
    pub label: String,
    /// γ_M curve.
    pub curve: Curve,
    /// ξ(t), Ψ₄(t).
    pub structure: Vec<crate::structure::StructurePoint>,
    /// summary.json contents.
    pub summary: serde_json::Value,
}

/// Run a scene (or each variant of its sweep).
pub fn run(args: &Args) -> Result<(), String> {
    let scene = super::load_scene(&args.scene)?;
    let out = super::out_dir(&args.out, &scene);
    let fail = |e: String| format!("scene {}: {e}", args.scene.display());
    simulate_scene(&scene, &out, !args.quiet, !args.no_trajectory, args.tier).map_err(fail)
}

/// Simulate `scene` into `out`; every simulation is built (and so checked) before the
/// first one runs. `trajectory` = false skips writing trajectory/; `tier` forces the
/// planner's choice (see [`crate::plan`]).
pub fn simulate_scene(
    scene: &Scene,
    out: &Path,
    progress: bool,
    trajectory: bool,
    tier: Option<crate::plan::Tier>,
) -> Result<(), String> {
    let build = |s: &Scene| -> Result<Simulation, String> {
        let plan = crate::plan::plan(s, crate::plan::Job::Simulate, tier)?;
        let mut sim = Simulation::from_scene(s).map_err(|e| e.to_string())?;
        sim.modal = plan.tier == crate::plan::Tier::Modal;
        Ok(sim)
    };
    let runs: Vec<(String, PathBuf, Simulation)> = if scene.variants.is_empty() {
        vec![(scene.name.clone(), out.to_path_buf(), build(scene)?)]
    } else {
        scene
            .variants
            .iter()
            .map(|v| Ok((v.label.clone(), out.join(&v.slug), build(&v.scene)?)))
            .collect::<Result<_, String>>()?
    };
    let mut curves = Vec::new();
    let mut structures = Vec::new();
    for (label, dir, sim) in &runs {
        let report = run_one(sim, label, dir, progress, trajectory)?;
        curves.push(report.curve);
        structures.push((report.label, report.structure));
    }
    let drive = scene.experiment.as_ref().and_then(|e| e.drive_hz);
    super::write_melting_figures(out, &scene.name, "", &curves, &structures, drive)
}

/// Progress on stderr, drawn only once a run has taken more than a second.
struct Progress {
    bar: indicatif::ProgressBar,
    start: Instant,
    shown: bool,
    enabled: bool,
}

impl Observer for Progress {
    fn observe_sample(&mut self, k: usize, _s: &State) -> Result<(), String> {
        if self.enabled && !self.shown && self.start.elapsed().as_secs_f64() > 1.0 {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(k as u64);
        Ok(())
    }
}

fn run_one(
    sim: &Simulation,
    label: &str,
    dir: &Path,
    progress: bool,
    trajectory: bool,
) -> Result<Report, String> {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(sim.settings.samples as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{label}: {{bar:40}} {{pos}}/{{len}} samples, {{elapsed}} elapsed, ~{{eta}} left"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut p = Progress {
        bar,
        start: Instant::now(),
        shown: false,
        enabled: progress,
    };
    let start = Instant::now();
    let outcome = sim.run(&mut p).map_err(|e| e.to_string())?;
    let wall = start.elapsed().as_secs_f64();
    p.bar.finish_and_clear();
    write_run(sim, &outcome, label, dir, wall, trajectory)
}

fn write_run(
    sim: &Simulation,
    o: &Outcome,
    label: &str,
    dir: &Path,
    wall: f64,
    trajectory: bool,
) -> Result<Report, String> {
    let traj = &o.trajectory;
    let lindemann = observe::lindemann_series(traj);
    let energy = observe::energy_series(traj, &sim.system).unwrap_or_default();
    let lattice = &sim.system.lattice;
    let n = lattice.size;
    let mut columns = vec![
        "time".to_string(),
        "lindemann".into(),
        "energy".into(),
        "kinetic".into(),
        "potential".into(),
    ];
    columns.extend((0..=n / 2).map(|j| format!("power_11T_{j}")));
    let names: Vec<&str> = columns.iter().map(String::as_str).collect();
    let mut csv = Csv::new(&names);
    let mut last_power = Vec::new();
    for (k, gm) in lindemann.iter().enumerate() {
        let power = observe::mode_power_11t(traj.frame(k), lattice);
        let mut cells: Vec<String> = vec![num(traj.time(k)), num(*gm)];
        cells.extend(
            energy
                .get(k)
                .map_or([f64::NAN; 3], |e| *e)
                .iter()
                .map(|&x| num(x)),
        );
        cells.extend(power.iter().map(|&p| num(p)));
        let refs: Vec<&dyn std::fmt::Display> =
            cells.iter().map(|c| c as &dyn std::fmt::Display).collect();
        csv.row(&refs);
        last_power = power;
    }
    let crossing = lindemann
        .iter()
        .position(|&g| g >= 0.1)
        .map(|k| traj.time(k));
    let dominant = last_power
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(j, _)| j);
    let s = &sim.settings;
    let fixed = s.method.is_fixed_step();
    let summary = serde_json::json!({
        "scene": sim.name,
        "label": label,
        "integrator": sim.method_name(),
        "step_s": if fixed && !sim.modal { Some(s.effective_step()) } else { None },
        "tolerance": s.tolerance,
        "steps": o.stats.steps,
        "rejected_steps": o.stats.rejected_steps,
        "rhs_evaluations": o.stats.rhs_evaluations,
        "wall_seconds": wall,
        "samples": traj.samples(),
        "sample_hz": s.sample_hz,
        "duration_s": traj.time(traj.samples().saturating_sub(1)),
        "omega_max": sim.omega_max,
        "stability_limit_s": if fixed && !sim.modal { Some(analysis::stability_limit(s.method, sim.omega_max, sim.system.damping, sim.system.bath.is_some())) } else { None },
        "lindemann_definition": observe::LINDEMANN_DEFINITION,
        "lindemann_initial": lindemann.first(),
        "lindemann_max": lindemann.iter().copied().fold(0.0, f64::max),
        "lindemann_final": lindemann.last(),
        "melting_time_s": crossing,
        "energy_initial": energy.first().map(|e| e[0]),
        "energy_final": energy.last().map(|e| e[0]),
        "dominant_11T_k_index": dominant,
        "units": "time s, lengths a, energies m a^2 s^-2, power_11T_j in a^2",
    });
    let structure = crate::structure::trajectory_series(traj, 200);
    let mut sc = Csv::new(&["time", "xi", "xi_box_limited", "psi4"]);
    for p in &structure {
        sc.row(&[&num(p.time), &num(p.xi), &p.box_limited, &num(p.psi4)]);
    }
    let e = |e: io::WriteError| e.to_string();
    io::ensure_dir(dir).map_err(e)?;
    sc.write(&dir.join("structure.csv")).map_err(e)?;
    if trajectory {
        traj.write(&dir.join("trajectory")).map_err(e)?;
    }
    csv.write(&dir.join("observables.csv")).map_err(e)?;
    io::write_json(&dir.join("summary.json"), &summary).map_err(e)?;
    println!(
        "{label}: {} with {} steps, {} force evaluations in {wall:.2} s; gamma_M {:.3e} -> {:.3e}{} -> {}",
        sim.method_name(),
        o.stats.steps,
        o.stats.rhs_evaluations,
        lindemann.first().unwrap_or(&0.0),
        lindemann.last().unwrap_or(&0.0),
        crossing.map_or(String::new(), |t| format!(", crosses 0.1 at t = {t:.2} s")),
        dir.display()
    );
    Ok(Report {
        structure,
        label: label.to_string(),
        curve: Curve {
            label: label.to_string(),
            points: (0..traj.samples())
                .map(|k| (traj.time(k), lindemann[k]))
                .collect(),
        },
        summary,
    })
}
