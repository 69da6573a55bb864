//! `granlat render TRAJECTORY_DIR` (a synthetic camera) and `granlat track FRAMES_DIR`
//! (frames to a trajectory).

use granlat::imaging::{self, peaks::PeakParams, render::Camera};
use granlat::io::{self, num, Csv};
use granlat::lattice::Boundary;
use granlat::trajectory::Trajectory;
use std::path::{Path, PathBuf};

/// Name of the hidden file render leaves in the frame folder (sampling rate, camera).
pub use granlat::imaging::CAMERA_FILE;

/// What `granlat render` writes into its frame folder.
const RENDER_FILES: &[&str] = &["frame_*.png", "frame_*.tif", CAMERA_FILE];

/// What `granlat track` writes into its output folder.
const TRACK_FILES: &[&str] = &["trajectory", "peaks.csv", "structure.csv"];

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
    /// Blob width σ in lattice constants, 0 < σ < 2.
    #[arg(long, default_value_t = 0.2, value_parser = super::blob)]
    pub blob: f64,
    /// Read noise, rms, as a fraction of full scale, 0 ..< 0.5.
    #[arg(long, default_value_t = 0.01, value_parser = super::noise)]
    pub noise: f64,
    /// Bits per pixel: 8 or 16.
    #[arg(long, default_value = "16", value_parser = ["8", "16"])]
    pub bits: String,
    /// Noise seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Render at most this many samples (from the start), at least 1.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub frames: Option<u64>,
}

/// Arguments of `granlat track`.
#[derive(Debug, clap::Args)]
pub struct TrackArgs {
    /// Folder of 8/16-bit grayscale PNG or TIFF frames, read in the order of the frame
    /// number in their names (frame_2.png before frame_10.png; names that do not give one
    /// order are refused).
    #[arg(required_unless_present = "lammps_dump")]
    pub frames: Option<PathBuf>,
    /// Read a LAMMPS text dump (columns id type x y z radius, lengths in grain diameters)
    /// instead: each dump frame becomes a height map in FRAMES (default: frames/ next to
    /// the dump), then the frames are tracked as usual.
    #[arg(long, value_name = "FILE")]
    pub lammps_dump: Option<PathBuf>,
    /// Height-map pixels per grain diameter (with --lammps-dump).
    #[arg(long, default_value_t = 2.0, value_parser = super::positive)]
    pub pixels_per_diameter: f64,
    /// Height of full scale above the lowest grain, in diameters (with --lammps-dump).
    #[arg(long, default_value_t = 12.0, value_parser = super::positive)]
    pub full_scale: f64,
    /// What a height-map pixel measures (with --lammps-dump): the column's solid
    /// thickness or the top surface, as the DEM's `[dem.camera] height`.
    #[arg(long, value_enum, default_value = "column")]
    pub height: granlat::dem::camera::HeightEstimate,
    /// Output directory [default: the frame folder's parent].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Strobe rate of the frames in Hz, 1e-6 ..= 1e6 [default: from a render's camera file;
    /// else required].
    #[arg(long, value_parser = super::strobe_hz)]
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
    let cam = Camera {
        pixels: args.pixels as usize,
        blob: args.blob,
        noise: args.noise,
        seed: args.seed,
        ..Camera::default()
    };
    let bits16 = args.bits != "8";
    let count = args
        .frames
        .map_or(usize::MAX, |f| usize::try_from(f).unwrap_or(usize::MAX))
        .min(traj.samples());
    let meta = granlat::imaging::CameraMeta {
        bits: Some(if bits16 { 16 } else { 8 }),
        blob_a: Some(cam.blob),
        boundary: Some(traj.boundary.to_string()),
        noise: Some(cam.noise),
        pixels: Some(cam.pixels),
        sample_hz: traj.sample_hz,
        size: Some(traj.size),
        spacing_px: Some(cam.pixels as f64 / traj.size as f64),
        ..Default::default()
    };
    // Frames (and a camera file) that this render did not write are refused, never
    // replaced: a folder of camera frames is a user's data.
    super::claim(&out, RENDER_FILES, "render", &args.trajectory)?;
    // The frame folder is replaced as a set: no frame of an earlier render stays.
    let owned = |n: &str| n.starts_with("frame_") || n.starts_with('.');
    io::replace_dir(&out, owned, |dir| -> Result<(), io::WriteError> {
        let frames: Vec<Vec<u8>> = {
            use rayon::prelude::*;
            (0..count)
                .into_par_iter()
                .map(|k| {
                    imaging::encode_png(&imaging::render::render_frame(&traj, k, &cam), bits16)
                })
                .collect()
        };
        for (k, png) in frames.iter().enumerate() {
            io::write_atomic(&dir.join(format!("frame_{k:05}.png")), png)?;
        }
        io::write_json(&dir.join(CAMERA_FILE), &meta)
    })
    .map_err(|e| e.to_string())?;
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
    let frames_dir = match (&args.lammps_dump, &args.frames) {
        (Some(dump), dir) => {
            let dir = dir.clone().unwrap_or_else(|| parent(dump).join("frames"));
            frames_from_lammps(dump, &dir, args)?;
            dir
        }
        (None, Some(dir)) => dir.clone(),
        (None, None) => return Err("give a frame folder or --lammps-dump FILE".into()),
    };
    let args = &TrackArgs {
        frames: Some(frames_dir.clone()),
        lammps_dump: None,
        out: args.out.clone(),
        sample_hz: args.sample_hz,
        boundary: args.boundary.clone(),
        pixels_per_diameter: args.pixels_per_diameter,
        full_scale: args.full_scale,
        height: args.height,
    };
    let frames_path = frames_dir;
    let camera = granlat::imaging::CameraMeta::read(&frames_path);
    let sample_hz = match (args.sample_hz, camera.map(|c| c.sample_hz)) {
        (Some(f), _) | (None, Some(f)) => f,
        (None, None) => {
            return Err(format!(
                "{}: give the strobe rate with --sample-hz (e.g. f_d/2)",
                frames_path.display()
            ))
        }
    };
    let boundary = match args.boundary.as_str() {
        "periodic" => Boundary::Periodic,
        "fixed" => Boundary::Fixed,
        _ => Boundary::Free,
    };
    let out = args.out.clone().unwrap_or_else(|| parent(&frames_path));
    let frames = imaging::read_stack(&frames_path).map_err(|e| e.to_string())?;
    let tracked = imaging::track::track(&frames, None::<PeakParams>, boundary, sample_hz)
        .map_err(|e| format!("{}: {e}", frames_path.display()))?;
    super::claim(&out, TRACK_FILES, "track", &frames_path)?;
    let e = |e: io::WriteError| e.to_string();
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
    for tp in &tracked.peaks {
        let (p, site) = (
            &tp.peak,
            tp.site.map_or("-1".to_string(), |s| s.to_string()),
        );
        csv.row(&[
            &tp.frame,
            &num(p.x),
            &num(p.y),
            &num(p.amplitude),
            &num(p.sigma),
            &num(p.error),
            &site,
        ]);
    }
    csv.write(&out.join("peaks.csv")).map_err(e)?;
    // ξ(t) and Ψ₄(t) straight from the images.
    let mut per_frame: Vec<Vec<[f64; 2]>> = vec![Vec::new(); frames.len()];
    for tp in &tracked.peaks {
        per_frame[tp.frame].push([tp.peak.x, tp.peak.y]);
    }
    let series = granlat::structure::frames_series(
        &frames,
        &per_frame,
        tracked.lattice.spacing_px(),
        sample_hz,
        200,
        // A camera's frames are open boxes (only the DEM knows its images are periodic).
        None,
    );
    let mut sc = Csv::new(&["time", "xi", "xi_box_limited", "psi4"]);
    for p in &series {
        sc.row(&[&num(p.time), &num(p.xi), &p.box_limited, &num(p.psi4)]);
    }
    sc.write(&out.join("structure.csv")).map_err(e)?;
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

/// Height maps of a LAMMPS dump's frames, written as 16-bit PNG into `dir`.
fn frames_from_lammps(dump: &Path, dir: &Path, args: &TrackArgs) -> Result<(), String> {
    let ppd = args.pixels_per_diameter;
    if !(ppd.is_finite() && (0.5..=16.0).contains(&ppd)) {
        return Err(format!("--pixels-per-diameter {ppd} must be 0.5 to 16"));
    }
    if !(args.full_scale.is_finite() && args.full_scale > 0.0) {
        return Err(format!("--full-scale {} must be > 0", args.full_scale));
    }
    let text = std::fs::read_to_string(dump)
        .map_err(|e| format!("cannot read the LAMMPS dump {}: {e}", dump.display()))?;
    let frames = granlat::dem::lammps::height_maps(&text, ppd, args.full_scale, args.height)
        .map_err(|e| format!("LAMMPS dump {}: {e}", dump.display()))?;
    super::claim(dir, &["frame_*.png"], "track", dump)?;
    let e = |e: io::WriteError| e.to_string();
    for (k, f) in frames.iter().enumerate() {
        io::write_atomic(
            &dir.join(format!("frame_{k:05}.png")),
            &imaging::encode_png(f, true),
        )
        .map_err(e)?;
    }
    println!(
        "{} LAMMPS dump frames -> height maps in {}",
        frames.len(),
        dir.display()
    );
    Ok(())
}
