//! The command-line interface: argument parsing and the thin layer that turns library
//! results into files. Every command validates all of its input before it creates a
//! directory or writes a file, and writes every file atomically.

pub mod camera;
pub mod dem;
mod dispersion;
pub mod excite;
pub mod fit;
mod import;
mod predict;
mod reproduce;
pub mod run;
pub mod simulate;
pub mod spectrum;

use clap::{Parser, Subcommand};
use granlat::remedy::{Remedied, Remedy, Words};
use granlat::scene::Scene;
pub use granlat::schema::numbers::*;
use std::path::{Path, PathBuf};

/// granlat — the square pattern of a vibrated granular layer as a crystal of harmonically
/// coupled peaks (Goldman et al., PRL 90, 104302, 2003).
#[derive(Debug, Parser)]
#[command(
    name = "granlat",
    version,
    about,
    long_about = None,
    propagate_version = true
)]
pub struct Cli {
    /// Replace outputs that another command, another input or you wrote (by default a
    /// command replaces only what it wrote itself from the same input, and refuses the rest).
    #[arg(long, global = true)]
    pub overwrite: bool,
    /// Scale the type of every figure (and the room its labels take), 0.25 ..= 8: e.g. 2.5
    /// for a figure printed one journal column wide.
    #[arg(long, global = true, default_value_t = 1.0, value_parser = font_scale)]
    pub font_scale: f64,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Normal modes and dispersion of a scene's lattice: modes.csv, branch_11T.csv,
    /// dispersion.csv, dispersion.json, dispersion.png and dispersion.svg.
    Dispersion(dispersion::Args),
    /// Floquet analysis of every mode under the scene's `[forcing]`: growth.csv and
    /// summary.json (dominant mode, response, threshold depth, predicted melting time);
    /// with --chart the stability chart tongues.csv/png.
    Excite(excite::Args),
    /// Integrate the lattice ODEs of a scene's `[run]`: trajectory/, observables.csv,
    /// summary.json and the Lindemann plot lindemann.png/svg.
    Simulate(simulate::Args),
    /// Fit f_BZ and the damping to a trajectory: fit.json, dispersion_points.csv, fit.png.
    Fit(fit::Args),
    /// Draw a trajectory as camera frames (blobs with noise): frames/frame_00000.png, ...
    Render(camera::RenderArgs),
    /// Frames to a trajectory: find and localize peaks, identify the lattice, link.
    Track(camera::TrackArgs),
    /// The data researchers bring, to a trajectory/ folder: particle tracks (frame,
    /// particle, x, y) as trackpy writes them.
    Import(import::Args),
    /// Spatio-temporal spectra of a trajectory or frames: power maps at chosen
    /// frequencies (Bragg peaks, sidebands) and the (k, f) power with the fitted curve.
    Spectrum(spectrum::Args),
    /// Run a DEM scene (models/dem_*.toml): the vibrated layer, checkpointed
    /// (--resume), with trace.csv, strobed height-map frames/, pattern.png,
    /// structure_factor.png, summary.json and, when a lattice shows, trajectory/ and
    /// melting.csv; --export-lammps DIR writes an equivalent LAMMPS deck instead.
    Dem(dem::Args),
    /// A fitted lattice's response to a frequency-modulated drive, with the fit's error
    /// band: prediction.json, prediction.png (and the DEM scene that checks it).
    Predict(predict::Args),
    /// Every job of the scene's `[ask]` section through the tier planner.
    Run(run::Args),
    /// Which tier answers each job of a scene, why, and the estimated cost.
    Plan(run::PlanArgs),
    /// Print an annotated scene file with every key, its unit and its range.
    Template(TemplateArgs),
    /// Run every fast scene in models/ into results/NAME/ and write results/reproduce.md.
    Reproduce(reproduce::Args),
    /// Benchmarks measured side by side on this machine, written to results/performance.md.
    Bench(crate::bench::Args),
}

/// Arguments of `granlat template`.
#[derive(Debug, clap::Args)]
pub struct TemplateArgs {
    /// Print a DEM scene (for `granlat dem`) instead of a lattice scene.
    #[arg(long)]
    pub dem: bool,
}

/// Parse the process's command line. Every subcommand takes negative numbers as values
/// (`--rate-min -1` reaches the range check, not clap's "unexpected argument").
pub fn parse() -> Result<Cli, clap::Error> {
    use clap::{CommandFactory, FromArgMatches};
    let command = Cli::command().mut_subcommands(|c| {
        c.allow_negative_numbers(true)
            .mut_subcommands(|c| c.allow_negative_numbers(true))
    });
    Cli::from_arg_matches(&command.try_get_matches_from(joined_negatives(std::env::args_os()))?)
}

/// `--opt -1e-3` as `--opt=-1e-3`: clap takes a negative number as a value only without
/// a signed exponent, so a value that reads as a float is joined to its option.
fn joined_negatives(args: impl Iterator<Item = std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    for arg in args {
        let negative = arg
            .to_str()
            .is_some_and(|a| a.starts_with('-') && a.parse::<f64>().is_ok());
        let joinable = out
            .last()
            .and_then(|o| o.to_str())
            .is_some_and(|o| o.starts_with("--") && o.len() > 2 && !o.contains('='));
        match out.last_mut() {
            Some(last) if negative && joinable => {
                last.push("=");
                last.push(&arg);
            }
            _ => out.push(arg),
        }
    }
    out
}

/// A command line clap cannot take: help and version as clap prints them, anything
/// else as one line (`granlat: error: ...; see --help`) with exit status 2.
pub fn refuse_arguments(e: clap::Error) -> std::process::ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit()
    }
    eprintln!("granlat: {}", one_paragraph(&e.render().to_string()));
    std::process::ExitCode::from(2)
}

/// The first paragraph of clap's message on one line, pointing to --help.
fn one_paragraph(message: &str) -> String {
    let first = message.trim().split("\n\n").next().unwrap_or_default();
    let words: Vec<&str> = first
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    format!("{}; see --help", words.join(" "))
}

/// `--overwrite` of this process's command line.
static OVERWRITE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Claim `outputs` (names or `*` patterns) of the folder `dir` for `job` run on `input`:
/// refused in one line if one of them exists and was written by anything else, unless
/// `--overwrite` was given (see [`granlat::io::claim`]).
pub(crate) fn claim(dir: &Path, outputs: &[&str], job: &str, input: &Path) -> Result<(), String> {
    let overwrite = OVERWRITE.load(std::sync::atomic::Ordering::Relaxed);
    granlat::io::claim::claim(dir, outputs, job, input, overwrite).map_err(|e| said(&e))
}

/// An error with its remedy and options in the command line's words ([`WORDS`]).
pub(crate) fn said(e: &impl Remedied) -> String {
    e.said(&WORDS)
}

/// The command line's words for the library's remedies and options: flags.
pub(crate) const WORDS: Words = Words {
    remedy: remedy_words,
    option: option_words,
};

/// An option as the command line spells it: `pixels_per_diameter` → `--pixels-per-diameter`.
fn option_words(option: &str) -> String {
    format!("--{}", option.replace('_', "-"))
}

/// A library remedy ([`granlat::remedy`]) in the command line's words: its flags.
fn remedy_words(r: &Remedy) -> String {
    match r {
        Remedy::NewOutputOrOverwrite => "give --out a new folder, or --overwrite to replace it".into(),
        Remedy::OwnOutput => "give --out a folder of its own".into(),
        Remedy::OutputFolder => "give --out a folder".into(),
        Remedy::ContinueEndOrRestart => "give --resume to continue it, --finish to end it there, or --overwrite to start again".into(),
        Remedy::Continue => "continue it from its last checkpoint with --resume".into(),
        Remedy::StartAfresh => "there is no interrupted run here to continue or end (--resume, --finish): run without them to start".into(),
        Remedy::DeleteAndStartAfresh => "delete it and run without --resume".into(),
        Remedy::FreeBoundary => "track these frames with --boundary free (the largest block of sites the frames show)".into(),
        Remedy::MapColumn(role) => format!("map the column by --column {role}=NAME"),
        Remedy::RadiusColumn => "name the dump's radius column: --radius-column NAME".into(),
    }
}

/// Whether `--overwrite` was given.
pub(crate) fn overwrite() -> bool {
    OVERWRITE.load(std::sync::atomic::Ordering::Relaxed)
}

/// Run a parsed command line; the error is one line for the user.
pub fn run(cli: Cli) -> Result<(), String> {
    OVERWRITE.store(cli.overwrite, std::sync::atomic::Ordering::Relaxed);
    granlat::plot::set_font_scale(cli.font_scale);
    if !matches!(cli.command, Command::Bench(_) | Command::Template(_)) {
        // Every command writes only the outputs it claimed.
        granlat::io::claim::enforce();
    }
    match cli.command {
        Command::Dispersion(a) => dispersion::run(&a).map(|_| ()),
        Command::Simulate(a) => simulate::run(&a),
        Command::Excite(a) => excite::run(&a),
        Command::Run(a) => run::run(&a),
        Command::Dem(a) => dem::run(&a),
        Command::Fit(a) => fit::run(&a),
        Command::Predict(a) => predict::run(&a),
        Command::Render(a) => camera::render(&a),
        Command::Spectrum(a) => spectrum::run(&a),
        Command::Track(a) => camera::track(&a),
        Command::Import(a) => import::run(&a),
        Command::Plan(a) => run::plan_command(&a),
        Command::Template(a) => {
            if a.dem {
                print!("{}", granlat::dem::scene::TEMPLATE);
            } else {
                print!("{}", granlat::scene::TEMPLATE);
            }
            Ok(())
        }
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Bench(a) => crate::bench::run(&a),
    }
}

/// Load a scene, mapping its error to the one-line message.
pub(crate) fn load_scene(path: &Path) -> Result<Scene, String> {
    Scene::load(path).map_err(|e| e.to_string())
}

/// The output directory: `--out` if given, else `results/NAME/`.
pub(crate) fn out_dir(out: &Option<PathBuf>, scene: &Scene) -> PathBuf {
    out.clone()
        .unwrap_or_else(|| Path::new("results").join(&scene.name))
}

/// Print what a written job says: its warnings and notes on stderr, its result lines on
/// stdout.
pub(crate) fn say(said: &granlat::output::Said) {
    for w in &said.warnings {
        warn(w);
    }
    for n in &said.notes {
        eprintln!("{n}");
    }
    for l in &said.lines {
        println!("{l}");
    }
}

/// A progress bar on stderr (hidden unless `visible`) counting `unit` for `name`.
pub(crate) fn progress_bar(
    name: &str,
    unit: &str,
    len: Option<u64>,
    visible: bool,
) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    let target = if visible {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(len, target);
    let template =
        format!("{name}: {{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ~{{eta}} left");
    bar.set_style(
        ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Print a warning line on stderr.
pub(crate) fn warn(message: &str) {
    eprintln!("granlat: warning: {message}");
}
