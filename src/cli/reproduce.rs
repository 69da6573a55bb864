//! `granlat reproduce`: every fast scene in models/ into results/NAME/.

use granlat::io;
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

/// The summary of a reproduce run, in the results folder.
const REPRODUCE_MD: &str = "reproduce.md";

/// The tables and figures over the DEM runs in the results folder.
fn dem_tables(args: &Args) -> Result<(), String> {
    use granlat::output::dem_tables;
    let e = |e: granlat::output::OutputError| e.to_string();
    dem_tables::wavelength_table(&args.models, &args.results).map_err(e)?;
    dem_tables::status_table(&args.models, &args.results).map_err(e)?;
    dem_tables::group_figures(&args.models, &args.results).map_err(e)
}

/// Claim the tables and figures reproduce writes over the results folder.
fn claim_tables(args: &Args) -> Result<(), String> {
    use granlat::output::dem_tables;
    let mut tables = dem_tables::TABLES.to_vec();
    tables.push(REPRODUCE_MD);
    super::claim(&args.results, &tables, "reproduce", &args.models)?;
    for (dir, files) in dem_tables::group_files() {
        let files: Vec<&str> = files.iter().map(String::as_str).collect();
        super::claim(&args.results.join(dir), &files, "reproduce", &args.models)?;
    }
    Ok(())
}

/// One scene's outcome.
struct Outcome {
    file: String,
    name: String,
    ran: String,
    seconds: f64,
    error: Option<String>,
    /// The planner's estimate against the wall time, per job that ran.
    jobs: Vec<super::run::JobReport>,
}

/// Largest factor between a job's planned and measured wall time that `plan` promises.
const PLAN_FACTOR: f64 = 3.0;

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
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.models)
        .map_err(|e| format!("cannot list scenes in {}: {e}", args.models.display()))?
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
        return Err(format!(
            "no scene files (*.toml) in {}: give --models DIR",
            args.models.display()
        ));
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
                return Err(format!(
                    "scenes {} and {} share the name {name:?} (both would write results/{name}/): rename one",
                    first.display(),
                    file.display()
                ));
            }
        }
    }
    let mut outcomes = Vec::new();
    for file in &files {
        let start = Instant::now();
        let mut o = Outcome {
            file: file.display().to_string(),
            name: String::new(),
            ran: String::new(),
            seconds: 0.0,
            error: None,
            jobs: Vec::new(),
        };
        let is_dem = std::fs::read_to_string(file)
            .map(|t| granlat::dem::scene::is_dem_text(&t))
            .unwrap_or(false);
        if is_dem {
            match dem_scene(file, &args.results, (!args.all).then_some(args.budget)) {
                Ok((name, ran)) => {
                    o.name = name;
                    o.ran = ran;
                }
                Err(e) => o.error = Some(e),
            }
            o.seconds = start.elapsed().as_secs_f64();
            if let Some(e) = &o.error {
                eprintln!("granlat: error: {e}");
            }
            outcomes.push(o);
            continue;
        }
        match super::load_scene(file) {
            Ok(scene) => {
                o.name = scene.name.clone();
                let out = args.results.join(&scene.name);
                let opts = super::run::Options {
                    tier: None,
                    progress: false,
                    trajectory: false,
                    budget: (!args.all).then_some(args.budget),
                };
                match super::run::run_scene(&scene, file, &out, opts) {
                    Ok(done) => {
                        o.ran = done
                            .iter()
                            .map(|j| j.line.as_str())
                            .collect::<Vec<_>>()
                            .join("; ");
                        o.jobs = done;
                    }
                    Err(e) => o.error = Some(e),
                }
            }
            Err(e) => o.error = Some(e),
        }
        o.seconds = start.elapsed().as_secs_f64();
        if let Some(e) = &o.error {
            eprintln!("granlat: error: {e}");
        }
        outcomes.push(o);
    }
    let mut md = String::from(
        "# Results written by `granlat reproduce`\n\n\
         Regenerate with `cargo run --release -- reproduce` (wall times are from the last run). \
         Trajectories are not kept here (they are megabytes); `granlat simulate models/NAME.toml` \
         writes one with the rest.\n\n\
         | scene file | results | ran | wall time (s) | status |\n|---|---|---|---|---|\n",
    );
    for o in &outcomes {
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
    md += &plan_table(&outcomes);
    dem_tables(args)?;
    io::write_atomic(&args.results.join(REPRODUCE_MD), md.as_bytes()).map_err(|e| e.to_string())?;
    let failed = outcomes.iter().filter(|o| o.error.is_some()).count();
    if failed > 0 {
        return Err(format!(
            "{failed} of {} scenes failed (see above)",
            outcomes.len()
        ));
    }
    println!(
        "reproduced {} scenes into {}",
        outcomes.len(),
        args.results.display()
    );
    Ok(())
}

/// `plan`'s estimates against the wall times of this run, job by job.
fn plan_table(outcomes: &[Outcome]) -> String {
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

/// Nanoseconds per grain-step assumed when estimating a DEM scene's cost: what
/// `bench dem` measured on 2 threads over 8 drive periods at 7 000 – 63 000 grains
/// (57 – 61 ns, results/performance.md, section DEM), rounded up; the 35 000-grain imprint
/// scenes took 72 – 76 ns with other work on the machine.
const DEM_NS_ESTIMATE: f64 = 65.0;

/// Run a DEM scene unless its estimated cost exceeds the budget.
fn dem_scene(
    file: &std::path::Path,
    results: &std::path::Path,
    budget: Option<f64>,
) -> Result<(String, String), String> {
    let scene = granlat::dem::scene::DemScene::load(file).map_err(|e| e.to_string())?;
    let d = granlat::dem::driver::Driver::new(&scene, scene.step());
    // A run that continues another run's state neither settles nor starts at −T/4.
    let steps = match &scene.dem.run.start_from {
        Some(_) => d.total_steps(scene.step(), 0, 0.0),
        None => d.steps_left(scene.step(), 0.0),
    };
    let estimate = DEM_NS_ESTIMATE * 1e-9 * steps as f64 * scene.grain_count() as f64;
    if let Some(b) = budget.filter(|&b| estimate > b) {
        return Ok((
            scene.name.clone(),
            format!(
                "DEM skipped: estimated {estimate:.0} s > budget {b:.0} s (`granlat dem {}` or `reproduce --all`; results/{}/ keeps the last run)",
                file.display(),
                scene.name
            ),
        ));
    }
    let mut sys = granlat::output::dem::pour(&scene).map_err(|e| super::dem::message(&e, file))?;
    let out = results.join(&scene.name);
    let start = match &scene.dem.run.start_from {
        Some(f) => granlat::output::dem::Start::From(f.into()),
        None => granlat::output::dem::Start::Poured,
    };
    let line = super::dem::run_scene(&scene, file, &out, &mut sys, &start, false)?;
    Ok((scene.name.clone(), format!("DEM: {line}")))
}
