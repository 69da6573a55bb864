//! `granlat render TRAJECTORY_DIR` (a synthetic camera) and `granlat track FRAMES_DIR`
//! (frames to a trajectory).

use granlat::imaging::{self, render::Camera};
use granlat::lattice::Boundary;
use granlat::trajectory::Trajectory;
use std::path::{Path, PathBuf};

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
    #[arg(long, default_value_t = 2.0, value_parser = super::pixels_per_diameter)]
    pub pixels_per_diameter: f64,
    /// Height of full scale above the lowest grain, in diameters (with --lammps-dump).
    #[arg(long, default_value_t = 12.0, value_parser = super::positive)]
    pub full_scale: f64,
    /// What a height-map pixel measures (with --lammps-dump): the column's solid
    /// thickness or the top surface, as the DEM's `[dem.camera] height`.
    #[arg(long, value_enum, default_value = "column")]
    pub height: granlat::dem::camera::HeightEstimate,
    /// The dump's radius column (with --lammps-dump), e.g. v_rad for a radius dumped
    /// through a variable.
    #[arg(long, default_value = "radius", value_name = "NAME")]
    pub radius_column: String,
    /// Output directory [default: the frame folder's parent].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Strobe rate of the frames in Hz, 1e-6 ..= 1e6 [default: from a render's camera file;
    /// else required].
    #[arg(long, value_parser = super::strobe_hz)]
    pub sample_hz: Option<f64>,
    /// Boundary of the pattern: periodic (the frames show a torus, a whole n x n lattice:
    /// every site tracked across the edges), fixed or free (the largest block of sites).
    #[arg(long, default_value = "free", value_parser = clap::value_parser!(Boundary))]
    pub boundary: Boundary,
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
    // Frames (and a camera file) that this render did not write are refused, never
    // replaced: a folder of camera frames is a user's data.
    super::claim(
        &out,
        granlat::output::frames::RENDER_FILES,
        "render",
        &args.trajectory,
    )?;
    granlat::output::frames::render(&traj, &cam, count, bits16, &out).map_err(|e| e.to_string())?;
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

/// `granlat track`. Every output folder is checked before any work: the frame folder a
/// LAMMPS dump's height maps go to (it must hold frames only: the tracker reads every
/// file there) and the folder of trajectory/ and peaks.csv.
pub fn track(args: &TrackArgs) -> Result<(), String> {
    let frames_path = match (&args.lammps_dump, &args.frames) {
        (Some(dump), dir) => dir.clone().unwrap_or_else(|| parent(dump).join("frames")),
        (None, Some(dir)) => dir.clone(),
        (None, None) => return Err("give a frame folder or --lammps-dump FILE".into()),
    };
    let camera = match &args.lammps_dump {
        None => granlat::imaging::CameraMeta::read(&frames_path),
        Some(_) => None,
    };
    let sample_hz = match (args.sample_hz, camera.map(|c| c.sample_hz)) {
        (Some(f), _) | (None, Some(f)) => f,
        (None, None) => {
            return Err(format!(
                "{}: give the strobe rate with --sample-hz (e.g. f_d/2)",
                args.lammps_dump.as_ref().unwrap_or(&frames_path).display()
            ))
        }
    };
    let out = args.out.clone().unwrap_or_else(|| parent(&frames_path));
    if let Some(dump) = &args.lammps_dump {
        frames_folder_is_free(&frames_path)?;
        super::claim(&frames_path, &["frame_*.png"], "track", dump)?;
    }
    super::claim(&out, granlat::output::track::FILES, "track", &frames_path)?;
    let frames = match &args.lammps_dump {
        Some(dump) => frames_from_lammps(dump, &frames_path, args)?,
        None => imaging::read_stack(&frames_path).map_err(|e| e.to_string())?,
    };
    let options = granlat::jobs::TrackOptions {
        boundary: args.boundary,
        ..granlat::jobs::TrackOptions::new(sample_hz)
    };
    let job = granlat::jobs::track(&frames, &options)
        .map_err(|e| format!("{}: {}", frames_path.display(), super::said(&e)))?;
    granlat::output::track::write(&job, &out).map_err(|e| e.to_string())?;
    let tracked = &job.tracked;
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

/// Refuse a frame folder for a dump's height maps that holds anything but frames (the
/// tracker reads every file of it as a frame; the user's files stay where they are).
fn frames_folder_is_free(dir: &Path) -> Result<(), String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let other = entries.flatten().find(|e| {
        let name = e.file_name().to_string_lossy().into_owned();
        !(name.starts_with('.') || name.starts_with("frame_") && name.ends_with(".png"))
    });
    match other {
        Some(e) => Err(format!(
            "{} holds {}, which is not one of the dump's frames: give the height maps a folder of their own (the FRAMES argument)",
            dir.display(),
            e.file_name().to_string_lossy()
        )),
        None => Ok(()),
    }
}

/// Height maps of a LAMMPS dump's frames, written as 16-bit PNG into `dir` (claimed by
/// the caller) and returned.
fn frames_from_lammps(
    dump: &Path,
    dir: &Path,
    args: &TrackArgs,
) -> Result<Vec<imaging::Frame>, String> {
    let (ppd, full) = (args.pixels_per_diameter, args.full_scale);
    let frames = granlat::output::frames::read_lammps_dump(
        dump,
        ppd,
        full,
        args.height,
        &args.radius_column,
    )
    .map_err(|e| super::said(&e))?;
    granlat::output::frames::write_height_maps(&frames, dir).map_err(|e| e.to_string())?;
    println!(
        "{} LAMMPS dump frames -> height maps in {}",
        frames.len(),
        dir.display()
    );
    Ok(frames)
}
