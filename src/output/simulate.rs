//! A lattice scene's `[run]` simulated into a folder, as `granlat simulate` does it:
//! per run `observables.csv` (`time,lindemann,energy,kinetic,potential,power_11T_j...`),
//! `structure.csv` (ξ, Ψ₄), `summary.json` ([`SimSummary`]) and `trajectory/`; a scene
//! with a `[sweep]` runs every variant into its own sub-folder; `lindemann.png` and
//! `structure.png` draw all runs.

use super::OutputError;
use crate::io::{self, num, Csv};
use crate::jobs::simulate::{SimRun, SimulateHooks};
use crate::plan::Tier;
use crate::plot::lindemann::Curve;
use crate::scene::Scene;
use crate::structure::StructurePoint;
use crate::trajectory::Trajectory;
use std::path::{Path, PathBuf};

pub use crate::jobs::simulate::SimSummary;

/// What the caller sees of the runs written: the job's hooks (an observer per run,
/// warnings) and a line per finished run.
pub trait WriteHooks: SimulateHooks {
    /// Run `label` finished and was written; `line` says what it did.
    fn finished(&mut self, _line: &str) {}
}

impl WriteHooks for () {}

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

/// Simulate `scene` into `out` ([`crate::jobs::simulate()`] run by run, each written
/// as it finishes); every simulation is built (and so checked) before the first one
/// runs. `trajectory` = false skips writing trajectory/; `tier` forces the planner's
/// choice (see [`crate::plan`]).
///
/// A run's trajectory/ is written while its observables are measured
/// ([`crate::jobs::Simulated::run_hooked_beside`]), its other files on a second thread
/// while the next run goes (the last run's while the figures are drawn); `hooks.finished`
/// hears of each run, in order, once its files are written. At most two finished runs are
/// held at a time.
pub fn simulate_scene(
    scene: &Scene,
    out: &Path,
    trajectory: bool,
    tier: Option<Tier>,
    hooks: &mut dyn WriteHooks,
) -> Result<Vec<RunReport>, OutputError> {
    let input = |e: crate::jobs::JobError| OutputError::Input(e.to_string());
    let runs = crate::jobs::simulations(scene, tier).map_err(input)?;
    std::thread::scope(|scope| {
        let mut reports: Vec<RunReport> = Vec::new();
        let mut writing = None;
        let written = |handle: std::thread::ScopedJoinHandle<'_, _>,
                       report: RunReport,
                       hooks: &mut dyn WriteHooks|
         -> Result<RunReport, OutputError> {
            joined(handle)?;
            hooks.finished(&report.line);
            Ok(report)
        };
        for r in &runs {
            let dir = r.slug.as_ref().map_or(out.to_path_buf(), |s| out.join(s));
            // trajectory/ is written (or an old one removed) while the observables are
            // measured; the run's other files after.
            let traj_dir = dir.join("trajectory");
            let traj_files = |traj: &Trajectory| {
                if trajectory {
                    traj.write(&traj_dir)
                } else {
                    Trajectory::remove_written(&traj_dir)
                }
            };
            let finished = r.run_hooked_beside(hooks, traj_files).map_err(input);
            let run = match finished.and_then(|(run, traj)| traj.map(|()| run).map_err(Into::into))
            {
                Ok(run) => run,
                Err(e) => {
                    // The runs before it are written and reported before the error.
                    if let Some((handle, report)) = writing.take() {
                        written(handle, report, hooks)?;
                    }
                    return Err(e);
                }
            };
            if let Some((handle, report)) = writing.take() {
                reports.push(written(handle, report, hooks)?);
            }
            let report = report(&run, &dir);
            let handle = scope.spawn(move || write_files(&run, &dir, None));
            writing = Some((handle, report));
        }
        let mut figures_of = reports.clone();
        figures_of.extend(writing.as_ref().map(|(_, report)| report.clone()));
        let figures = write_figures(scene, out, &figures_of);
        if let Some((handle, report)) = writing.take() {
            reports.push(written(handle, report, hooks)?);
        }
        figures.map(|()| reports)
    })
}

/// The result of a writer thread (its panic, if any, carried on).
fn joined<T>(handle: std::thread::ScopedJoinHandle<'_, T>) -> T {
    handle
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// Write finished runs of `scene` ([`crate::jobs::simulate()`]) into `out`: each run's
/// files into its folder ([`write_run`]), the figures over all of them into `out` (drawn
/// while the files are written).
pub fn write_runs(
    scene: &Scene,
    runs: &[SimRun],
    out: &Path,
    trajectory: bool,
) -> Result<Vec<RunReport>, OutputError> {
    let dirs: Vec<PathBuf> = runs
        .iter()
        .map(|r| r.slug.as_ref().map_or(out.to_path_buf(), |s| out.join(s)))
        .collect();
    let reports: Vec<RunReport> = runs.iter().zip(&dirs).map(|(r, d)| report(r, d)).collect();
    let (files, figures) = rayon::join(
        || {
            runs.iter()
                .zip(&dirs)
                .try_for_each(|(r, d)| write_files(r, d, Some(trajectory)))
        },
        || write_figures(scene, out, &reports),
    );
    files?;
    figures?;
    Ok(reports)
}

/// lindemann.png and structure.png over every run of `scene`.
fn write_figures(scene: &Scene, out: &Path, reports: &[RunReport]) -> Result<(), OutputError> {
    let curves: Vec<Curve> = reports.iter().map(|r| r.curve.clone()).collect();
    let structures: Vec<(String, Vec<StructurePoint>)> = reports
        .iter()
        .map(|r| (r.label.clone(), r.structure.clone()))
        .collect();
    let drive = scene.experiment.as_ref().and_then(|e| e.drive_hz);
    super::write_melting_figures(out, &scene.name, "", &curves, &structures, drive)
}

/// Write one finished run's files into `dir`: observables.csv, structure.csv,
/// summary.json and (with `trajectory`) trajectory/.
pub fn write_run(run: &SimRun, dir: &Path, trajectory: bool) -> Result<RunReport, OutputError> {
    write_files(run, dir, Some(trajectory))?;
    Ok(report(run, dir))
}

/// [`write_run`]'s files; `trajectory` None: trajectory/ is done already (written, or
/// an old one removed), else whether to write it (false: remove an old one).
fn write_files(run: &SimRun, dir: &Path, trajectory: Option<bool>) -> Result<(), OutputError> {
    let traj = &run.outcome.trajectory;
    let [(_, csv), (_, sc)] = tables(run);
    io::ensure_dir(dir)?;
    sc.write(&dir.join("structure.csv"))?;
    match trajectory {
        Some(true) => traj.write(&dir.join("trajectory"))?,
        Some(false) => Trajectory::remove_written(&dir.join("trajectory"))?,
        None => {}
    }
    csv.write(&dir.join("observables.csv"))?;
    io::write_json_record(&dir.join("summary.json"), &run.summary, &["wall_seconds"])?;
    Ok(())
}

/// What [`write_run`] reports of a run written into `dir`.
fn report(run: &SimRun, dir: &Path) -> RunReport {
    let traj = &run.outcome.trajectory;
    let o = &run.observables;
    let (s, label) = (&run.summary, &run.label);
    let line = format!(
        "{label}: {} with {} steps, {} force evaluations in {:.2} s; gamma_M {:.3e} -> {:.3e}{} -> {}",
        s.integrator,
        s.steps,
        s.rhs_evaluations,
        s.wall_seconds,
        o.lindemann.first().unwrap_or(&0.0),
        o.lindemann.last().unwrap_or(&0.0),
        s.melting_time_s.map_or(String::new(), |t| format!(", crosses 0.1 at t = {t:.2} s")),
        dir.display()
    );
    RunReport {
        label: label.clone(),
        dir: dir.to_path_buf(),
        summary: run.summary.clone(),
        structure: run.structure.clone(),
        curve: Curve {
            label: label.clone(),
            points: (0..traj.samples())
                .map(|k| (traj.time(k), o.lindemann[k]))
                .collect(),
        },
        line,
    }
}

/// A run's tables, each with its file name: observables.csv (γ_M, the energies, the
/// (1,1)_T mode powers per sample) and structure.csv (ξ, Ψ₄). What [`write_run`]
/// writes, and what the Python package returns as arrays.
pub fn tables(run: &SimRun) -> [(&'static str, Csv); 2] {
    let traj = &run.outcome.trajectory;
    let o = &run.observables;
    let mut columns = vec![
        "time".to_string(),
        "lindemann".into(),
        "energy".into(),
        "kinetic".into(),
        "potential".into(),
    ];
    columns.extend((0..o.modes).map(|j| format!("power_11T_{j}")));
    let names: Vec<&str> = columns.iter().map(String::as_str).collect();
    let mut csv = Csv::new(&names);
    for (k, gm) in o.lindemann.iter().enumerate() {
        let mut cells: Vec<String> = vec![num(traj.time(k)), num(*gm)];
        cells.extend(
            o.energy
                .get(k)
                .map_or([f64::NAN; 3], |e| *e)
                .iter()
                .map(|&x| num(x)),
        );
        let power = &o.power_11t[k * o.modes..(k + 1) * o.modes];
        cells.extend(power.iter().map(|&p| num(p)));
        let refs: Vec<&dyn std::fmt::Display> =
            cells.iter().map(|c| c as &dyn std::fmt::Display).collect();
        csv.row(&refs);
    }
    [
        ("observables.csv", csv),
        ("structure.csv", super::structure_table(&run.structure)),
    ]
}
