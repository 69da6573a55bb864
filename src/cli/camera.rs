//! `granlat render TRAJECTORY_DIR` (a synthetic camera) and `granlat track FRAMES_DIR`
//! (frames to a trajectory).

use crate::imaging::{self, peaks::PeakParams, render::Camera};
use crate::io::{self, num, Csv};
use crate::scene::Boundary;
use crate::trajectory::Trajectory;
use std::path::{Path, PathBuf};

/// Name of the hidden file render leaves in the frame folder (sampling rate, camera).
pub const CAMERA_FILE: &str = ".granlat-camera.json";

/// Arguments of `granlat render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// A trajectory directory.
    pub trajectory: PathBuf,
    /// Folder for the frames [default: frames/ next to the trajectory].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frame size in px (square).
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(8..=8192))]
    pub pixels: u32,
    /// Blob width σ in lattice constants.
    #[arg(long, default_value_t = 0.2)]
    pub blob: f64,
    /// Read noise, rms, as a fraction of full scale.
    #[arg(long, default_value_t = 0.01)]
    pub noise: f64,
    /// Bits per pixel: 8 or 16.
    #[arg(long, default_value = "16", value_parser = ["8", "16"])]
    pub bits: String,
    /// Noise seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Render at most this many samples (from the start).
    #[arg(long)]
    pub frames: Option<usize>,
}

/// Arguments of `granlat track`.
#[derive(Debug, clap::Args)]
pub struct TrackArgs {
    /// Folder of 8/16-bit grayscale PNG or TIFF frames, sorted by name.
    pub frames: PathBuf,
    /// Output directory [default: the frame folder's parent].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Strobe rate of the frames in Hz [default: from a render's camera file; else required].
    #[arg(long)]
    pub sample_hz: Option<f64>,
    /// Boundary of the pattern for later analyses (periodic: the frames show a torus).
    #[arg(long, default_value = "free", value_parser = ["periodic", "fixed", "free"])]
    pub boundary: String,
}

/// `granlat render`.
pub fn render(args: &RenderArgs) -> Result<(), String> {
    let traj = Trajectory::read(&args.trajectory).map_err(|e| e.to_string())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| parent(&args.trajectory).join("frames"));
    if !(args.blob > 0.0 && args.blob < 2.0 && (0.0..0.5).contains(&args.noise)) {
        return Err(format!(
            "--blob {} must be in (0, 2) and --noise {} in [0, 0.5)",
            args.blob, args.noise
        ));
    }
    let cam = Camera {
        pixels: args.pixels as usize,
        blob: args.blob,
        noise: args.noise,
        seed: args.seed,
        ..Camera::default()
    };
    let bits16 = args.bits != "8";
    let count = args.frames.unwrap_or(usize::MAX).min(traj.samples());
    io::ensure_dir(&out).map_err(|e| e.to_string())?;
    let frames: Vec<Vec<u8>> = {
        use rayon::prelude::*;
        (0..count)
            .into_par_iter()
            .map(|k| imaging::encode_png(&imaging::render::render_frame(&traj, k, &cam), bits16))
            .collect()
    };
    for (k, png) in frames.iter().enumerate() {
        io::write_atomic(&out.join(format!("frame_{k:05}.png")), png).map_err(|e| e.to_string())?;
    }
    let meta = serde_json::json!({
        "sample_hz": traj.sample_hz, "size": traj.size, "boundary": traj.boundary.to_string(),
        "pixels": cam.pixels, "blob_a": cam.blob, "noise": cam.noise, "bits": if bits16 { 16 } else { 8 },
        "spacing_px": cam.pixels as f64 / traj.size as f64,
    });
    io::write_json(&out.join(CAMERA_FILE), &meta).map_err(|e| e.to_string())?;
    println!(
        "rendered {count} frames of {0} x {0} px -> {1}",
        cam.pixels,
        out.display()
    );
    Ok(())
}

fn parent(p: &Path) -> PathBuf {
    p.parent()
        .filter(|q| !q.as_os_str().is_empty())
        .map_or(PathBuf::from("."), Path::to_path_buf)
}

/// `granlat track`.
pub fn track(args: &TrackArgs) -> Result<(), String> {
    let camera: Option<serde_json::Value> = std::fs::read_to_string(args.frames.join(CAMERA_FILE))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let sample_hz = match (
        args.sample_hz,
        camera.as_ref().and_then(|c| c["sample_hz"].as_f64()),
    ) {
        (Some(f), _) | (None, Some(f)) => f,
        (None, None) => {
            return Err(format!(
                "{}: give the strobe rate with --sample-hz (e.g. f_d/2)",
                args.frames.display()
            ))
        }
    };
    if !(sample_hz > 0.0 && sample_hz.is_finite()) {
        return Err(format!("--sample-hz {sample_hz} must be a positive number"));
    }
    let boundary = match args.boundary.as_str() {
        "periodic" => Boundary::Periodic,
        "fixed" => Boundary::Fixed,
        _ => Boundary::Free,
    };
    let frames = imaging::read_stack(&args.frames).map_err(|e| e.to_string())?;
    let tracked = imaging::track::track(&frames, None::<PeakParams>, boundary, sample_hz)
        .map_err(|e| format!("{}: {e}", args.frames.display()))?;
    let out = args.out.clone().unwrap_or_else(|| parent(&args.frames));
    let e = |e: io::WriteError| e.to_string();
    io::ensure_dir(&out).map_err(e)?;
    tracked
        .trajectory
        .write(&out.join("trajectory"))
        .map_err(e)?;
    let mut csv = Csv::new(&[
        "frame",
        "x_px",
        "y_px",
        "amplitude",
        "sigma_px",
        "error_px",
        "site",
    ]);
    for (k, p, s) in &tracked.peaks {
        let site = s.map_or("-1".to_string(), |s| s.to_string());
        csv.row(&[
            k,
            &num(p.x),
            &num(p.y),
            &num(p.amplitude),
            &num(p.sigma),
            &num(p.error),
            &site,
        ]);
    }
    csv.write(&out.join("peaks.csv")).map_err(e)?;
    let l = tracked.lattice;
    println!(
        "tracked {} frames: {n} x {n} sites, a = {:.3} px, {} peaks ({} missing site-frames, {} spurious peaks) -> {}",
        frames.len(),
        l.spacing_px(),
        tracked.peaks.len(),
        tracked.missing,
        tracked.spurious,
        out.display(),
        n = tracked.trajectory.size
    );
    Ok(())
}
