//! `granlat fit TRAJECTORY_DIR`: f_BZ and the damping from a trajectory.

use granlat::trajectory::Trajectory;
use std::path::{Path, PathBuf};

/// Arguments of `granlat fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A trajectory directory (meta.json, sites.npy, displacements.npy).
    pub trajectory: PathBuf,
    /// Output directory [default: the trajectory directory's parent].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Fit and write fit.json, dispersion_points.csv and fit.png.
pub fn run(args: &Args) -> Result<(), String> {
    let traj = Trajectory::read(&args.trajectory).map_err(|e| e.to_string())?;
    let out = args.out.clone().unwrap_or_else(|| {
        args.trajectory
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or(PathBuf::from("."), Path::to_path_buf)
    });
    let fail = |e: String| format!("trajectory {}: {e}", args.trajectory.display());
    super::claim(&out, granlat::output::fit::FILES, "fit", &args.trajectory)?;
    write(&traj, &out).map_err(fail)
}

/// Fit `traj`, write the files into `out` and print the result lines and caveats.
pub fn write(traj: &Trajectory, out: &Path) -> Result<(), String> {
    let job = granlat::jobs::fit(traj).map_err(|e| e.to_string())?;
    granlat::output::fit::write_job(traj, &job, out).map_err(|e| e.to_string())?;
    let said = granlat::output::fit::lines(traj, &job, out);
    for line in &said.lines {
        println!("{line}");
    }
    for c in &said.caveats {
        super::warn(c);
    }
    Ok(())
}
