//! A lattice scene's `[run]` simulated into a folder, as `granlat simulate` does it:
//! per run `observables.csv` (`time,lindemann,energy,kinetic,potential,power_11T_j...`),
//! `structure.csv` (ξ, Ψ₄), `summary.json` ([`SimSummary`]) and `trajectory/`; a scene
//! with a `[sweep]` runs every variant into its own sub-folder; `lindemann.png` and
//! `structure.png` draw all runs.

use super::OutputError;
use crate::dynamics::integrate::{analysis, Observer};
use crate::excite::MELTING_LINDEMANN;
use crate::io::{self, num, Csv};
use crate::observe;
use crate::plan::{self, Job, Tier};
use crate::plot::lindemann::Curve;
use crate::scene::Scene;
use crate::simulation::{Outcome, Simulation};
use crate::structure::StructurePoint;
use crate::trajectory::Trajectory;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the caller sees of the runs: an observer per run (progress), a line per
/// finished run. `()` sees nothing.
pub trait SimulateHooks {
    /// The observer of run `label` of `samples` samples.
    fn observer(&mut self, _label: &str, _samples: usize) -> Box<dyn Observer> {
        Box::new(Silent)
    }
    /// Run `label` finished; `line` says what it did.
    fn finished(&mut self, _line: &str) {}
    /// Something about a run the user must know (e.g. a conservative run whose energy
    /// drifted beyond the tolerance).
    fn warning(&mut self, _message: &str) {}
}

impl SimulateHooks for () {}

struct Silent;

impl Observer for Silent {
    fn observe_sample(&mut self, _: usize, _: &crate::dynamics::State) -> Result<(), String> {
        Ok(())
    }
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

/// One finished run.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Its label.
    pub label: String,
    /// Its folder.
    pub dir: PathBuf,
    /// Its summary.
    pub summary: SimSummary,
    /// γ_M(t).
    pub curve: Curve,
    /// ξ(t), Ψ₄(t).
    pub structure: Vec<StructurePoint>,
    /// What it did, in one line.
    pub line: String,
}

/// The files of one run [`simulate_scene`] writes (into its folder, or each variant's).
pub const RUN_FILES: &[&str] = &[
    "trajectory",
    "structure.csv",
    "observables.csv",
    "summary.json",
];

/// The figures [`simulate_scene`] writes into its folder (a sweep: over every variant).
pub const FIGURES: &[&str] = &[
    "lindemann.png",
    "lindemann.svg",
    "structure.png",
    "structure.svg",
];

/// Simulate `scene` into `out`; every simulation is built (and so checked) before the
/// first one runs. `trajectory` = false skips writing trajectory/; `tier` forces the
/// planner's choice (see [`crate::plan`]).
pub fn simulate_scene(
    scene: &Scene,
    out: &Path,
    trajectory: bool,
    tier: Option<Tier>,
    hooks: &mut dyn SimulateHooks,
) -> Result<Vec<RunReport>, OutputError> {
    let build = |s: &Scene| -> Result<Simulation, OutputError> {
        let plan = plan::plan(s, Job::Simulate, tier).map_err(OutputError::Input)?;
        let mut sim = Simulation::from_scene(s).map_err(|e| OutputError::Input(e.to_string()))?;
        sim.modal = plan.tier == Tier::Modal;
        Ok(sim)
    };
    let runs: Vec<(String, PathBuf, Simulation)> = if scene.variants.is_empty() {
        vec![(scene.name.clone(), out.to_path_buf(), build(scene)?)]
    } else {
        scene
            .variants
            .iter()
            .map(|v| Ok((v.label.clone(), out.join(&v.slug), build(&v.scene)?)))
            .collect::<Result<_, OutputError>>()?
    };
    let mut reports = Vec::new();
    for (label, dir, sim) in &runs {
        let mut observer = hooks.observer(label, sim.settings.samples);
        let start = Instant::now();
        if let Some(w) = sim.coarse_tolerance_warning() {
            hooks.warning(&format!("{label}: {w}"));
        }
        let outcome = sim
            .run(observer.as_mut())
            .map_err(|e| OutputError::Input(e.to_string()))?;
        let wall = start.elapsed().as_secs_f64();
        drop(observer);
        let report = write_run(sim, &outcome, label, dir, wall, trajectory)?;
        if let Some(d) = report.summary.energy_relative_drift {
            let tol = sim.tolerance;
            if d > tol && !sim.modal {
                hooks.warning(&format!(
                    "{label}: the energy of this conservative run drifted by {} (relative), more than run.tolerance = {}: tighten run.tolerance or give a smaller run.step",
                    crate::io::sig(d, 3),
                    crate::io::num(tol)
                ));
            }
        }
        hooks.finished(&report.line);
        reports.push(report);
    }
    let curves: Vec<Curve> = reports.iter().map(|r| r.curve.clone()).collect();
    let structures: Vec<(String, Vec<StructurePoint>)> = reports
        .iter()
        .map(|r| (r.label.clone(), r.structure.clone()))
        .collect();
    let drive = scene.experiment.as_ref().and_then(|e| e.drive_hz);
    super::write_melting_figures(out, &scene.name, "", &curves, &structures, drive)?;
    Ok(reports)
}

/// No damping, bath or forcing: the energy is a constant of the motion.
fn conservative(sim: &Simulation) -> bool {
    let s = &sim.system;
    s.damping == 0.0 && s.bath.is_none() && s.forcing.is_none()
}

fn write_run(
    sim: &Simulation,
    o: &Outcome,
    label: &str,
    dir: &Path,
    wall: f64,
    trajectory: bool,
) -> Result<RunReport, OutputError> {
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
    let projector = observe::Power11t::new(lattice);
    for (k, gm) in lindemann.iter().enumerate() {
        let power = projector.powers(traj.sample(k));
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
        .position(|&g| g >= MELTING_LINDEMANN)
        .map(|k| traj.time(k));
    let dominant = last_power
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(j, _)| j);
    let s = &sim.settings;
    let fixed = s.method.is_fixed_step() && !sim.modal;
    let summary = SimSummary {
        dominant_11t_k_index: dominant,
        duration_s: traj.time(traj.samples().saturating_sub(1)),
        energy_final: energy.last().map(|e| e[0]),
        energy_initial: energy.first().map(|e| e[0]),
        energy_relative_drift: conservative(sim)
            .then(|| energy.first().zip(energy.last()))
            .flatten()
            .filter(|(a, _)| a[0] > 0.0)
            .map(|(a, b)| (b[0] - a[0]).abs() / a[0]),
        integrator: sim.method_name().to_string(),
        label: label.into(),
        lindemann_definition: observe::LINDEMANN_DEFINITION.into(),
        lindemann_final: lindemann.last().copied(),
        lindemann_initial: lindemann.first().copied(),
        lindemann_max: lindemann.iter().copied().fold(0.0, f64::max),
        melting_time_s: crossing,
        omega_max: sim.omega_max,
        rejected_steps: o.stats.rejected_steps,
        rhs_evaluations: o.stats.rhs_evaluations,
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
        steps: o.stats.steps,
        tolerance: s.tolerance,
        units: "time in s; lindemann (γ_M) and psi4 dimensionless; lengths and xi in a; energy, kinetic, potential in m a^2 s^-2; power_11T_j in a^2".into(),
        wall_seconds: wall,
    };
    let structure = crate::structure::trajectory_series(traj, crate::structure::SERIES_POINTS);
    let mut sc = Csv::new(&["time", "xi", "xi_box_limited", "psi4"]);
    for p in &structure {
        sc.row(&[&num(p.time), &num(p.xi), &p.box_limited, &num(p.psi4)]);
    }
    io::ensure_dir(dir)?;
    sc.write(&dir.join("structure.csv"))?;
    if trajectory {
        traj.write(&dir.join("trajectory"))?;
    } else {
        Trajectory::remove_written(&dir.join("trajectory"))?;
    }
    csv.write(&dir.join("observables.csv"))?;
    io::write_json(&dir.join("summary.json"), &summary)?;
    let line = format!(
        "{label}: {} with {} steps, {} force evaluations in {wall:.2} s; gamma_M {:.3e} -> {:.3e}{} -> {}",
        sim.method_name(),
        o.stats.steps,
        o.stats.rhs_evaluations,
        lindemann.first().unwrap_or(&0.0),
        lindemann.last().unwrap_or(&0.0),
        crossing.map_or(String::new(), |t| format!(", crosses 0.1 at t = {t:.2} s")),
        dir.display()
    );
    Ok(RunReport {
        label: label.to_string(),
        dir: dir.to_path_buf(),
        summary,
        structure,
        curve: Curve {
            label: label.to_string(),
            points: (0..traj.samples())
                .map(|k| (traj.time(k), lindemann[k]))
                .collect(),
        },
        line,
    })
}
