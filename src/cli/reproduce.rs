//! `granlat reproduce`: every fast scene in models/ into results/NAME/.

use granlat::io;
use granlat::output::reproduce::{self, SceneOutcome};
use granlat::remedy::{Remedied, Remedy, Words};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `granlat reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder of scene files.
    #[arg(long, default_value = "models")]
    pub models: PathBuf,
    /// Folder the results go to (one sub-folder per scene name).
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Also run scenes estimated to take longer than --budget seconds.
    #[arg(long)]
    pub all: bool,
    /// Seconds a scene may be estimated to take and still count as fast (a number >= 0).
    #[arg(long, default_value_t = 120.0, value_parser = super::non_negative)]
    pub budget: f64,
    /// Run nothing: only rewrite the tables and figures over the DEM runs already in
    /// the results folder (dem_status.md, dem_wavelength.*, the Fig. 5 and imprint
    /// figures), e.g. after `granlat dem` finished a long scene.
    #[arg(long, conflicts_with_all = ["all", "budget"])]
    pub tables: bool,
}

/// The tables and figures over the DEM runs in the results folder.
fn dem_tables(args: &Args) -> Result<(), String> {
    reproduce::dem_tables(&args.models, &args.results).map_err(|e| super::said(&e))
}

/// Claim the tables and figures reproduce writes over the results folder (whose flag is
/// --results, not --out).
fn claim_tables(args: &Args) -> Result<(), String> {
    fn words(r: &Remedy) -> String {
        match r {
            Remedy::NewOutputOrOverwrite => {
                "give --results a new folder, or --overwrite to replace it".into()
            }
            Remedy::OwnOutput => "give --results a folder of its own".into(),
            other => (super::WORDS.remedy)(other),
        }
    }
    let reproduce_words = Words {
        remedy: words,
        ..super::WORDS
    };
    reproduce::claim_tables(&args.models, &args.results, super::overwrite())
        .map_err(|e| e.said(&reproduce_words))
}

/// Run every scene; a failing scene is reported and the others still run.
pub fn run(args: &Args) -> Result<(), String> {
    if args.results.exists() && !args.results.is_dir() {
        return Err(format!(
            "--results {} is not a folder: give the folder the results go to",
            args.results.display()
        ));
    }
    claim_tables(args)?;
    if args.tables {
        dem_tables(args)?;
        println!(
            "rewrote the DEM tables in {} from its runs",
            args.results.display()
        );
        return Ok(());
    }
    let files = reproduce::scene_files(&args.models).map_err(|e| e.to_string())?;
    let budget = (!args.all).then_some(args.budget);
    let outcomes: Vec<SceneOutcome> = files
        .iter()
        .map(|file| {
            let start = Instant::now();
            let is_dem =
                std::fs::read_to_string(file).is_ok_and(|t| granlat::dem::scene::is_dem_text(&t));
            let (name, result) = if is_dem {
                dem_scene(file, &args.results, budget)
            } else {
                lattice_scene(file, &args.results, budget)
            };
            let seconds = start.elapsed().as_secs_f64();
            let o = match result {
                Ok((ran, jobs)) => SceneOutcome::ran(file, name, ran, jobs, seconds),
                Err(e) => SceneOutcome::failed(file, name, e, seconds),
            };
            if let Some(e) = &o.error {
                eprintln!("granlat: error: {e}");
            }
            o
        })
        .collect();
    let md = reproduce::reproduce_md(&outcomes);
    dem_tables(args)?;
    io::write_atomic(&args.results.join(reproduce::REPRODUCE_MD), md.as_bytes())
        .map_err(|e| e.to_string())?;
    let failed = outcomes.iter().filter(|o| o.error.is_some()).count();
    if failed > 0 {
        return Err(format!(
            "{failed} of {} scenes failed (see above)",
            outcomes.len()
        ));
    }
    // What ran, in full or in part, and what the budget left out.
    let whole = outcomes
        .iter()
        .filter(|o| o.ran.starts_with(reproduce::DEM_SKIPPED))
        .count();
    let part = outcomes
        .iter()
        .filter(|o| o.jobs.iter().any(|j| j.wall_seconds.is_none()))
        .count();
    let ran = outcomes.len() - whole;
    let budget_words = budget.map_or(String::new(), |b| format!(" over the budget of {b} s"));
    println!(
        "ran {ran} of {} scenes into {}{}{}",
        outcomes.len(),
        args.results.display(),
        if part > 0 {
            format!(", {part} of them in part (their jobs{budget_words} skipped)")
        } else {
            String::new()
        },
        if whole > 0 {
            format!("; skipped {whole}{budget_words} (`reproduce --all` runs them; their last results stay)")
        } else {
            String::new()
        }
    );
    Ok(())
}

/// What a scene's run did (its name, and what ran with the jobs' reports, or why not).
type Ran = (
    String,
    Result<(String, Vec<granlat::jobs::JobReport>), String>,
);

/// Run a lattice scene's `[ask]` into the results folder.
fn lattice_scene(file: &std::path::Path, results: &std::path::Path, budget: Option<f64>) -> Ran {
    let scene = match super::load_scene(file) {
        Ok(s) => s,
        Err(e) => return (String::new(), Err(e)),
    };
    let opts = super::run::Options {
        tier: None,
        progress: false,
        trajectory: false,
        budget,
    };
    let done = super::run::run_scene(&scene, file, &results.join(&scene.name), opts);
    let ran = |d: &[granlat::jobs::JobReport]| {
        d.iter()
            .map(|j| j.line.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    };
    (scene.name.clone(), done.map(|d| (ran(&d), d)))
}

/// Run a DEM scene unless its estimated cost exceeds the budget.
fn dem_scene(file: &std::path::Path, results: &std::path::Path, budget: Option<f64>) -> Ran {
    let scene = match granlat::dem::scene::DemScene::load(file) {
        Ok(s) => s,
        Err(e) => return (String::new(), Err(e.to_string())),
    };
    let name = scene.name.clone();
    if let Some(skipped) = reproduce::dem_skipped(&scene, file, budget) {
        return (name, Ok((skipped, Vec::new())));
    }
    let run = || -> Result<String, String> {
        let mut sys =
            granlat::output::dem::pour(&scene).map_err(|e| e.message(file, &super::WORDS))?;
        let start = match &scene.dem.run.start_from {
            Some(f) => granlat::output::dem::Start::From(f.into()),
            None => granlat::output::dem::Start::Poured,
        };
        super::dem::run_scene(
            &scene,
            file,
            &results.join(&scene.name),
            &mut sys,
            &start,
            false,
        )
    };
    (name, run().map(|line| (format!("DEM: {line}"), Vec::new())))
}
