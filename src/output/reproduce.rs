//! The record of `granlat reproduce`: which scene files of a models folder it runs, in
//! which order ([`scene_files`]), what a DEM scene is estimated to cost
//! ([`dem_estimate_seconds`]), and reproduce.md ([`reproduce_md`]: every scene's outcome
//! and the planner's estimates against the wall times).

use super::OutputError;
use crate::dem::scene::DemScene;
use crate::io::claim::ClaimError;
use crate::jobs::JobReport;
use std::path::{Path, PathBuf};

/// One scene's outcome: a row of reproduce.md.
#[derive(Debug, Clone)]
pub struct SceneOutcome {
    /// The scene file.
    pub file: String,
    /// The scene's name (its results folder).
    pub name: String,
    /// What ran, in words.
    pub ran: String,
    /// Wall time (s).
    pub seconds: f64,
    /// Why it failed, if it did.
    pub error: Option<String>,
    /// The planner's estimate against the wall time, per job that ran.
    pub jobs: Vec<JobReport>,
}

impl SceneOutcome {
    /// The outcome of scene file `file` named `name` that ran: what ran and the jobs'
    /// reports, in `seconds`.
    pub fn ran(
        file: &Path,
        name: String,
        ran: String,
        jobs: Vec<JobReport>,
        seconds: f64,
    ) -> SceneOutcome {
        SceneOutcome {
            file: file.display().to_string(),
            name,
            ran,
            seconds,
            error: None,
            jobs,
        }
    }

    /// The outcome of scene file `file` named `name` that failed after `seconds`, with
    /// the front end's one-line `error`.
    pub fn failed(file: &Path, name: String, error: String, seconds: f64) -> SceneOutcome {
        SceneOutcome {
            error: Some(error),
            ..SceneOutcome::ran(file, name, String::new(), Vec::new(), seconds)
        }
    }
}

/// How the `ran` of a DEM scene left out for the budget begins ([`dem_skipped`]).
pub const DEM_SKIPPED: &str = "DEM skipped";

/// Why reproduce skips DEM scene `scene` (file `file`) at `budget` seconds, or None
/// when it runs it: its estimated cost ([`dem_estimate_seconds`]) over the budget.
pub fn dem_skipped(scene: &DemScene, file: &Path, budget: Option<f64>) -> Option<String> {
    let estimate = dem_estimate_seconds(scene);
    let b = budget.filter(|&b| estimate > b)?;
    Some(format!(
        "{DEM_SKIPPED}: estimated {estimate:.0} s > budget {b:.0} s (`granlat dem {}` or `granlat reproduce --all`; results/{}/ keeps the last run)",
        file.display(),
        scene.name
    ))
}

/// Largest factor between a job's planned and measured wall time that `plan` promises.
pub const PLAN_FACTOR: f64 = 3.0;

/// The scene files (`*.toml`) of `models` in the order reproduce runs them: by name,
/// the runs that continue another run's state (`dem.run.start_from`) last, so that
/// `--all` runs the state's source first. Refused when there is none, or when two scenes
/// share a name (both would write one folder).
pub fn scene_files(models: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let input = OutputError::Input;
    let mut files: Vec<PathBuf> = std::fs::read_dir(models)
        .map_err(|e| input(format!("cannot list scenes in {}: {e}", models.display())))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    // Runs that continue another run's state (dem.run.start_from) go after the others,
    // so that `--all` runs the state's source first.
    let continues = |f: &PathBuf| {
        std::fs::read_to_string(f).is_ok_and(|t| {
            toml::from_str::<toml::Table>(&t).is_ok_and(|t| {
                t.get("dem")
                    .and_then(|d| d.get("run"))
                    .and_then(|r| r.get("start_from"))
                    .is_some()
            })
        })
    };
    files.sort_by_key(|f| continues(f));
    if files.is_empty() {
        return Err(input(format!(
            "no scene files (*.toml) in {}: give the folder of the scene files",
            models.display()
        )));
    }
    // Two scenes of one name would write into one folder: refuse before any work.
    let mut names: std::collections::BTreeMap<String, &PathBuf> = Default::default();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap_or_default();
        let name = toml::from_str::<toml::Table>(&text)
            .ok()
            .and_then(|t| t.get("name").and_then(|n| n.as_str()).map(String::from));
        if let Some(name) = name {
            if let Some(first) = names.insert(name.clone(), file) {
                return Err(input(format!(
                    "scenes {} and {} share the name {name:?} (both would write results/{name}/): rename one",
                    first.display(),
                    file.display()
                )));
            }
        }
    }
    Ok(files)
}

pub use crate::plan::DEM_NS_ESTIMATE;

/// The estimated wall time (s) of a DEM scene's run on this machine
/// ([`crate::plan::dem_plan`]).
pub fn dem_estimate_seconds(scene: &DemScene) -> f64 {
    crate::plan::dem_plan(scene).estimated_seconds
}

/// reproduce.md: a row per scene, then the planner's estimates against the wall times.
pub fn reproduce_md(outcomes: &[SceneOutcome]) -> String {
    let mut md = String::from(
        "# Results written by `granlat reproduce`\n\n\
         Regenerate with `cargo run --release -- reproduce` (wall times are from the last run). \
         Trajectories are not kept here (they are megabytes); `granlat simulate models/NAME.toml` \
         writes one with the rest.\n\n\
         | scene file | results | ran | wall time (s) | status |\n|---|---|---|---|---|\n",
    );
    for o in outcomes {
        md += &format!(
            "| `{}` | `{}/` | {} | {:.2} | {} |\n",
            o.file,
            o.name,
            o.ran,
            o.seconds,
            o.error
                .as_deref()
                .map_or("ok".to_string(), |e| format!("FAILED: {e}"))
        );
    }
    md += &plan_table(outcomes);
    md
}

/// `plan`'s estimates against the wall times of this run, job by job.
fn plan_table(outcomes: &[SceneOutcome]) -> String {
    let mut md = format!(
        "\n## Plan estimates against wall time\n\n\
         `granlat plan` promises each job's wall time within a factor {PLAN_FACTOR} (jobs under 0.1 s \
         on both sides are process noise and count as within it).\n\n\
         | scene | job | tier | estimated (s) | wall (s) | wall / estimate | within {PLAN_FACTOR}x |\n|---|---|---|---|---|---|---|\n"
    );
    let (mut within, mut total) = (0, 0);
    for o in outcomes {
        for j in &o.jobs {
            let Some(wall) = j.wall_seconds else { continue };
            let ratio = wall / j.estimated_seconds.max(1e-9);
            let ok = (wall < 0.1 && j.estimated_seconds < 0.1)
                || (1.0 / PLAN_FACTOR..=PLAN_FACTOR).contains(&ratio);
            total += 1;
            within += usize::from(ok);
            md += &format!(
                "| `{}` | {} | {} | {:.3} | {wall:.3} | {ratio:.2} | {} |\n",
                o.name,
                j.job,
                j.tier,
                j.estimated_seconds,
                if ok { "yes" } else { "**no**" }
            );
        }
    }
    md += &format!("\n{within} of {total} jobs within {PLAN_FACTOR}x.\n");
    md
}

/// reproduce.md, in the results folder.
pub const REPRODUCE_MD: &str = "reproduce.md";

/// Claim what `granlat reproduce` writes over the results folder `results` from the
/// scenes of `models` (reproduce.md and the tables of [`dem_tables`]; `overwrite`
/// replaces what another command or input wrote).
pub fn claim_tables(models: &Path, results: &Path, overwrite: bool) -> Result<(), ClaimError> {
    use super::{dem_agreement, dem_convergence, dem_groups};
    let take = |dir: &Path, files: &[&str]| {
        crate::io::claim::claim(dir, files, "reproduce", models, overwrite)
    };
    let mut tables = dem_groups::TABLES.to_vec();
    tables.push(REPRODUCE_MD);
    take(results, &tables)?;
    take(&results.join(dem_convergence::DIR), dem_convergence::FILES)?;
    take(&results.join(dem_agreement::DIR), dem_agreement::FILES)?;
    for (dir, files) in dem_groups::group_files() {
        let files: Vec<&str> = files.iter().map(String::as_str).collect();
        take(&results.join(dir), &files)?;
    }
    Ok(())
}

/// Rewrite the tables and figures over the DEM runs in `results` from the scenes of
/// `models` (dem_status.md, dem_wavelength.*, the convergence and LAMMPS-agreement
/// studies, the Fig. 5 and imprint groups), after [`claim_tables`].
pub fn dem_tables(models: &Path, results: &Path) -> Result<(), OutputError> {
    use super::{dem_agreement, dem_convergence, dem_groups, dem_tables};
    dem_tables::wavelength_table(models, results)?;
    dem_convergence::convergence_table(models, results)?;
    dem_agreement::agreement_table(models, results)?;
    let checked = dem_groups::group_figures(models, results)?;
    dem_tables::status_table(models, results, &checked)
}
