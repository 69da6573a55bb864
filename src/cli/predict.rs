//! `granlat predict FIT`: a fitted lattice's response to a frequency-modulated drive.

use granlat::jobs::{self, Depth, FmDrive, PredictOptions};
use std::path::PathBuf;

/// Arguments of `granlat predict`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A fit.json (or the folder holding it) of any record: DEM, LAMMPS, lattice.
    pub fit: PathBuf,
    /// Drive frequency f_d, Hz.
    #[arg(long, value_parser = super::positive)]
    pub drive_hz: f64,
    /// Modulation rate f_mr, Hz.
    #[arg(long, value_parser = super::positive)]
    pub rate_hz: f64,
    /// The springs' modulation depth h in (0, 1] (or give --span-hz and --sensitivity).
    #[arg(long, value_parser = super::depth, conflicts_with_all = ["span_hz", "sensitivity"], required_unless_present = "span_hz")]
    pub depth: Option<f64>,
    /// The drive's modulation span f_ms, Hz: h = 2 S f_ms / f_d.
    #[arg(long, value_parser = super::non_negative, requires = "sensitivity")]
    pub span_hz: Option<f64>,
    /// S = d ln f_BZ / d ln f_d, measured or assumed (the model's one free link).
    #[arg(long, allow_negative_numbers = true, requires = "span_hz")]
    pub sensitivity: Option<f64>,
    /// The record's measured γ_M before the drive: the fluctuation level the growth starts
    /// from (gives the melting time).
    #[arg(long, value_parser = super::positive)]
    pub lindemann: Option<f64>,
    /// Lattices drawn from the fit's errors.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub samples: u32,
    /// Seed of the draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the DEM scene that checks the prediction: this scene with the modulation.
    #[arg(long, value_name = "DEM_SCENE", requires = "span_hz")]
    pub dem_scene: Option<PathBuf>,
    /// The drive period the scene's modulation switches on at.
    #[arg(long, default_value_t = 0.0, value_parser = super::non_negative)]
    pub start_period: f64,
    /// Output directory [default: prediction/ next to the fit].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `granlat predict`.
pub fn run(args: &Args) -> Result<(), String> {
    use granlat::output::predict;
    let (file, record, fit) = predict::read_fit(&args.fit).map_err(|e| e.to_string())?;
    let depth = match (args.depth, args.span_hz, args.sensitivity) {
        (Some(h), ..) => Depth::Given(h),
        (None, Some(span_hz), Some(sensitivity)) => Depth::Span {
            span_hz,
            sensitivity,
        },
        _ => return Err("give --depth, or --span-hz and --sensitivity".into()),
    };
    let drive = FmDrive {
        drive_hz: args.drive_hz,
        rate_hz: args.rate_hz,
        depth,
    };
    let options = PredictOptions {
        samples: args.samples as usize,
        seed: args.seed,
        lindemann: args.lindemann,
    };
    let scene = match &args.dem_scene {
        Some(p) => Some(
            predict::checking_scene(p, &drive, args.start_period).map_err(|e| super::said(&e))?,
        ),
        None => None,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| predict::folder(&file).join("prediction"));
    super::claim(&out, predict::FILES, "predict", &file)?;
    let job =
        jobs::predict(&fit, &drive, &options).map_err(|e| format!("{}: {e}", file.display()))?;
    let line =
        predict::write(&record.source, &job, scene.as_deref(), &out).map_err(|e| e.to_string())?;
    println!("{line}");
    Ok(())
}
