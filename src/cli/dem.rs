//! `granlat dem SCENE`: run the bundled DEM of a vibrated layer, with a progress bar,
//! periodic checkpoints (`--resume` continues after a kill), the plate and
//! centre-of-mass trace, strobed height-map frames (the DEM's camera), the pattern's
//! structure factor and wavelength, and — when the frames show a lattice — the tracked
//! trajectory with γ_M(t) and ξ(t). `--export-lammps DIR` writes an equivalent LAMMPS
//! deck instead of running.

use granlat::dem::{lammps, scene::DemScene};
use granlat::output::dem::{DemRunError, Start};
use std::path::{Path, PathBuf};

/// Arguments of `granlat dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A DEM scene file (models/dem_*.toml).
    pub scene: PathBuf,
    /// Output directory [default: results/NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue from the output directory's checkpoint.bin.
    #[arg(long)]
    pub resume: bool,
    /// End the run at its checkpoint.bin: write the outputs of a finished run of the
    /// periods it has run (the analysis of the frames strobed so far), for a run that
    /// cannot finish in the time there is.
    #[arg(long, conflicts_with_all = ["resume", "reanalyse", "export_lammps", "start_from"])]
    pub finish: bool,
    /// Write an equivalent LAMMPS deck (in.granlat, grains.data) into DIR and stop.
    #[arg(long, value_name = "DIR")]
    pub export_lammps: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Redo only the analysis (structure factor, tracking, fit, melting.csv) of a
    /// finished run's frames in the output directory, without running the DEM.
    #[arg(long, conflicts_with_all = ["resume", "export_lammps"])]
    pub reanalyse: bool,
    /// Extend the finished run in the output directory (its state.bin) by N more drive
    /// periods: frames, trace, trajectory and analysis then cover the whole record, as an
    /// uninterrupted run that much longer (a long record built a session at a time).
    #[arg(long, value_name = "N", value_parser = super::positive, conflicts_with_all = ["resume", "finish", "reanalyse", "export_lammps", "start_from"])]
    pub extend: Option<f64>,
    /// Read a LAMMPS run of this scene's exported deck back as a DEM result: DIR holds
    /// the deck (`--export-lammps DIR`) after `lmp -in in.granlat` ran there; its
    /// dump.strobe goes through the DEM's camera and analysis into the output directory
    /// (summary.json with engine "lammps") [default: results/NAME_lammps/, which
    /// `reproduce --tables` lists beside the native run].
    #[arg(long, value_name = "DIR", conflicts_with_all = ["resume", "finish", "reanalyse", "export_lammps", "extend", "start_from"])]
    pub from_lammps: Option<PathBuf>,
    /// Start from another run's saved state (its state.bin, or a checkpoint.bin): its
    /// grains, velocities, contacts and drive phase, then this scene's schedule
    /// [default: the scene's dem.run.start_from].
    #[arg(long, value_name = "FILE", conflicts_with_all = ["resume", "reanalyse"])]
    pub start_from: Option<PathBuf>,
}

/// `granlat dem`.
pub fn run(args: &Args) -> Result<(), String> {
    let scene = DemScene::load(&args.scene).map_err(|e| e.to_string())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&scene.name));
    if let Some(deck) = &args.from_lammps {
        let out = args.out.clone().unwrap_or_else(|| {
            granlat::output::dem_tables::lammps_dir(Path::new("results"), &scene.name)
        });
        super::claim(&out, &granlat::output::dem::files(), "dem", &args.scene)?;
        let s = granlat::output::dem::from_lammps(&scene, deck, &out)
            .map_err(|e| e.message(&args.scene, &super::WORDS))?;
        println!(
            "{}: LAMMPS run of {} read back ({} strobes, {} ranks, {} s) -> {}: {}",
            scene.name,
            deck.display(),
            s.frames,
            s.threads,
            granlat::io::sig(s.wall_s, 4),
            out.display(),
            s.analysis.note
        );
        return Ok(());
    }
    if args.reanalyse {
        super::claim(&out, &granlat::output::dem::files(), "dem", &args.scene)?;
        let fail = |e: DemRunError| e.message(&args.scene, &super::WORDS);
        return match granlat::output::dem::reanalyse(&scene, &out).map_err(fail)? {
            Some(s) => {
                println!("{}: {}", scene.name, s.analysis.note);
                Ok(())
            }
            None => Err(format!(
                "{}: no finished run to reanalyse (run `granlat dem` first)",
                out.join("summary.json").display()
            )),
        };
    }
    // Every output folder is checked before the grains are poured (seconds for a large
    // bed).
    if let Some(dir) = &args.export_lammps {
        super::claim(dir, granlat::output::dem::LAMMPS_FILES, "dem", &args.scene)?;
        let sys = granlat::output::dem::pour(&scene)
            .map_err(|e| e.message(&args.scene, &super::WORDS))?;
        let deck = lammps::deck(&scene, &sys);
        for n in &deck.notes {
            eprintln!("warning: {n}");
        }
        granlat::output::dem::write_lammps(&deck, dir).map_err(|e| e.to_string())?;
        println!(
            "wrote {}/in.granlat and grains.data ({} grains): run `lmp -in in.granlat` there (mpirun -np N lmp ... on a cluster)",
            dir.display(),
            sys.len()
        );
        return Ok(());
    }
    let start = Start::asked(
        &scene,
        args.extend,
        args.finish,
        args.resume,
        args.start_from.clone(),
    );
    check_start(&args.scene, &out, &start)?;
    let mut sys =
        granlat::output::dem::pour(&scene).map_err(|e| e.message(&args.scene, &super::WORDS))?;
    let line = run_scene(&scene, &args.scene, &out, &mut sys, &start, !args.quiet)?;
    println!("{line}");
    Ok(())
}

/// The start rules of a run of the scene file `file` into `out`
/// ([`granlat::output::dem::claim_run`]), in the command line's words.
fn check_start(file: &Path, out: &Path, start: &Start) -> Result<(), String> {
    granlat::output::dem::claim_run(file, out, start, super::overwrite())
        .map_err(|e| e.message(file, &super::WORDS))
}

/// Run a DEM scene file into `out` with a progress bar (unless `progress` is false);
/// returns the one-line report. Used by `granlat dem` and `granlat reproduce`.
pub fn run_scene(
    scene: &DemScene,
    file: &Path,
    out: &Path,
    sys: &mut granlat::dem::Bed,
    start: &Start,
    progress: bool,
) -> Result<String, String> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
    check_start(file, out, start)?;
    // A long run's cost, said before it starts (a resumed run's bar shows what is left).
    let plan = match start {
        Start::Poured | Start::From(_) => Some(granlat::plan::dem_plan(scene)),
        Start::Extend(n) => Some(granlat::plan::dem_plan(scene).extended(*n)),
        Start::Resume | Start::Finish => None,
    };
    if let Some(plan) =
        plan.filter(|p| progress && p.estimated_seconds > super::simulate::SAY_ESTIMATE)
    {
        eprint!("{}: {plan}", scene.name);
    }
    let bar = super::progress_bar(&scene.name, "steps", None, progress);
    let mut show = |steps: u64, total: u64| {
        bar.set_length(total);
        bar.set_position(steps);
        std::ops::ControlFlow::Continue(())
    };
    // The tests' fault injection: a run that fails as unstable at this step.
    let fail_at = std::env::var("GRANLAT_TEST_DEM_FAIL_AT_STEP")
        .ok()
        .and_then(|v| v.parse::<u64>().ok());
    let summary =
        granlat::output::dem::run_scene(scene, &text, out, sys, start, &mut show, fail_at)
            .map_err(|e| e.message(file, &super::WORDS))?;
    bar.finish_and_clear();
    Ok(summary.line())
}
