//! `granlat fit TRAJECTORY_DIR`: f_BZ and the damping from a trajectory.

use crate::io::{self, num, Csv};
use crate::trajectory::Trajectory;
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
    write(&traj, &out).map_err(fail)
}

/// Fit `traj` and write the files into `out`.
pub fn write(traj: &Trajectory, out: &Path) -> Result<(), String> {
    let r = crate::fit::fit(traj).map_err(|e| e.to_string())?;
    let title = format!(
        "{}: fitted (1,1)_T dispersion, {} samples at {} Hz",
        traj.extra
            .get("scene")
            .and_then(|v| v.as_str())
            .unwrap_or("trajectory"),
        traj.samples(),
        traj.sample_hz
    );
    let fig = crate::plot::render(
        "fit.png",
        crate::plot::fit::SIZE,
        |d| crate::plot::fit::draw(d, &r, traj.size, &title),
        |d| crate::plot::fit::draw(d, &r, traj.size, &title),
    )
    .map_err(|e| e.to_string())?;
    let e = |e: io::WriteError| e.to_string();
    io::ensure_dir(out).map_err(e)?;
    let mut csv = Csv::new(&[
        "k_index",
        "k",
        "frequency_hz",
        "frequency_stderr_hz",
        "damping_rate",
        "damping_stderr",
        "method",
    ]);
    for p in &r.points {
        let method = match p.method {
            crate::fit::Method::Whittle => "whittle",
            crate::fit::Method::Pencil => "pencil",
        };
        csv.row(&[
            &p.k_index,
            &num(p.k),
            &num(p.frequency_hz),
            &num(p.frequency_stderr_hz),
            &num(p.damping_rate),
            &num(p.damping_stderr),
            &method,
        ]);
    }
    csv.write(&out.join("dispersion_points.csv")).map_err(e)?;
    let truth = |k: &str| {
        traj.extra
            .get(k)
            .cloned()
            .unwrap_or(serde_json::Value::Null)
    };
    let json = serde_json::json!({
        "f_bz_hz": r.f_bz.value,
        "f_bz_stderr_hz": r.f_bz.stderr,
        "f_bz_chi2_dof": r.f_bz.chi2_dof,
        "damping_rate": r.damping.value,
        "damping_rate_stderr": r.damping.stderr,
        "damping_chi2_dof": r.damping.chi2_dof,
        "f_bz_equipartition_hz": r.f_bz_equipartition.value,
        "f_bz_equipartition_stderr_hz": r.f_bz_equipartition.stderr,
        "estimators_disagree": r.disagree,
        "points": r.points.len(),
        "samples": traj.samples(),
        "sample_hz": traj.sample_hz,
        "record_seconds": traj.samples() as f64 / traj.sample_hz,
        "source": traj.source,
        "model_truth": { "f_bz_hz": truth("f_bz_hz"), "damping_rate": truth("damping_rate") },
        "method": "de-biased Whittle fit per k (band of ±10 line widths), f_BZ by weighted least squares; equipartition as an independent check; matrix pencil for modes with fewer than 8 periods in the record",
    });
    io::write_json(&out.join("fit.json"), &json).map_err(e)?;
    io::write_atomic(&out.join("fit.png"), &fig.png).map_err(e)?;
    io::write_atomic(&out.join("fit.svg"), fig.svg.as_bytes()).map_err(e)?;
    println!(
        "f_BZ = {:.5} ± {:.5} Hz (equipartition {:.5} ± {:.5}{}), damping {:.4} ± {:.4} 1/s from {} wavenumbers -> {}",
        r.f_bz.value,
        r.f_bz.stderr,
        r.f_bz_equipartition.value,
        r.f_bz_equipartition.stderr,
        if r.disagree { ", DISAGREE: the fluctuations may not be thermal" } else { "" },
        r.damping.value,
        r.damping.stderr,
        r.points.len(),
        out.display()
    );
    Ok(())
}
