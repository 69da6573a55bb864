//! `granlat spectrum PATH`: spatio-temporal spectra of a trajectory or a frame folder —
//! image power maps at chosen frequencies (Bragg peaks and sidebands) and the (k, f)
//! power of the (1,1)_T modes with the fitted dispersion.

use granlat::imaging::{self, render::Camera, Frame};
use granlat::trajectory::Trajectory;
use std::path::{Path, PathBuf};

/// Arguments of `granlat spectrum`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A trajectory directory, or a folder of frames.
    pub path: PathBuf,
    /// Output directory [default: spectrum/ next to PATH].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frequencies (Hz) of the power maps, comma-separated, each in 0 ..= the Nyquist
    /// frequency [default: 0.5 and 0.95 f_BZ].
    #[arg(long, value_delimiter = ',', value_parser = super::non_negative)]
    pub frequencies: Vec<f64>,
    /// Frames used for the 3D transform (from the start).
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(8..=8192))]
    pub max_frames: u32,
    /// Frame size when a trajectory is drawn for the power maps.
    #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(16..=1024))]
    pub pixels: u32,
    /// Strobe rate of the frames in Hz, 1e-6 ..= 1e6 (frame folders without a render camera
    /// file).
    #[arg(long, value_parser = super::strobe_hz)]
    pub sample_hz: Option<f64>,
    /// Data taper of the (k, f) spectra.
    #[arg(long, value_enum, default_value = "multitaper")]
    pub taper: granlat::spectral::Taper,
}

/// Run: the output folder checked first, then the trajectory read (or the frames
/// tracked) and the spectra written.
pub fn run(args: &Args) -> Result<(), String> {
    let out = args.out.clone().unwrap_or_else(|| {
        args.path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or(PathBuf::from("."), Path::to_path_buf)
            .join("spectrum")
    });
    super::claim(
        &out,
        granlat::output::spectrum::FILES,
        "spectrum",
        &args.path,
    )?;
    let (traj, frames, a_px) = if args.path.join("meta.json").exists() {
        let traj = Trajectory::read(&args.path).map_err(|e| e.to_string())?;
        let cam = Camera {
            pixels: args.pixels as usize,
            noise: 0.0,
            ..Camera::default()
        };
        let frames = imaging::render::render_frames(&traj, args.max_frames as usize, &cam);
        let a_px = cam.pixels as f64 / traj.size as f64;
        (traj, frames, a_px)
    } else {
        let camera = granlat::imaging::CameraMeta::read(&args.path);
        let sample_hz = args
            .sample_hz
            .or(camera.as_ref().map(|c| c.sample_hz))
            .ok_or_else(|| {
                format!(
                    "{}: give the strobe rate with --sample-hz",
                    args.path.display()
                )
            })?;
        let mut frames = imaging::read_stack(&args.path).map_err(|e| e.to_string())?;
        let boundary = match camera.as_ref().and_then(|c| c.boundary.as_deref()) {
            Some("periodic") => granlat::scene::Boundary::Periodic,
            _ => granlat::scene::Boundary::Free,
        };
        let tracked =
            imaging::track::track(&frames, None, boundary, sample_hz).map_err(|e| e.to_string())?;
        let a_px = tracked.lattice.spacing_px();
        frames.truncate(args.max_frames as usize);
        (tracked.trajectory, frames, a_px)
    };
    write(&traj, &frames, a_px, &args.frequencies, args.taper, &out)
        .map_err(|e| format!("{}: {e}", args.path.display()))
}

fn write(
    traj: &Trajectory,
    frames: &[Frame],
    a_px: f64,
    freqs: &[f64],
    taper: granlat::spectral::Taper,
    out: &Path,
) -> Result<(), String> {
    let written = granlat::output::spectrum::write(traj, frames, a_px, freqs, taper, out)
        .map_err(|e| super::said(&e))?;
    println!(
        "spectrum: kf_power.csv, kf_power.png, {} -> {}",
        written.join(", "),
        out.display()
    );
    Ok(())
}
