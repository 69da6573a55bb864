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

/// Fit `traj`, write the files into `out` and print the result line.
pub fn write(traj: &Trajectory, out: &Path) -> Result<(), String> {
    if traj.boundary != granlat::scene::Boundary::Periodic {
        // No (1,1)_T Bloch branch: both ratios from the normal modes.
        let s = granlat::fit::fit_springs(traj).map_err(|e| e.to_string())?;
        let caveats = granlat::fit::caveats::caveats(traj, None, Some(&s));
        granlat::output::fit::write_bounded(traj, &s, &caveats, out).map_err(|e| e.to_string())?;
        let (f_bz, f_err) = s.f_bz_hz();
        println!(
            "{} lattice: f_BZ = √(k1/m)/π = {f_bz:.5} ± {f_err:.5} Hz from its normal modes (modes taken at k2/k1 = {:.4}) -> {}",
            traj.boundary,
            s.trial_ratio.unwrap_or(f64::NAN),
            out.display()
        );
        springs_lines(&Ok(s));
        caveat_lines(&caveats);
        return Ok(());
    }
    let r = granlat::fit::fit(traj).map_err(|e| e.to_string())?;
    let springs = granlat::fit::fit_springs(traj).map_err(|e| e.to_string());
    let caveats = granlat::fit::caveats::caveats(traj, Some(&r), springs.as_ref().ok());
    granlat::output::fit::write(traj, &r, &springs, &caveats, out).map_err(|e| e.to_string())?;
    println!(
        "f_BZ = {:.5} ± {:.5} Hz ({}), damping {} from {} wavenumbers -> {}",
        r.f_bz.value,
        r.f_bz.stderr,
        if r.f_bz_equipartition.value.is_finite() {
            format!(
                "equipartition {:.5} ± {:.5}",
                r.f_bz_equipartition.value, r.f_bz_equipartition.stderr
            )
        } else {
            "no equipartition estimate".to_string()
        },
        if r.damping.value.is_finite() {
            format!("{:.4} ± {:.4} 1/s", r.damping.value, r.damping.stderr)
        } else {
            "not resolved".to_string()
        },
        r.points.len(),
        out.display()
    );
    springs_lines(&springs);
    caveat_lines(&caveats);
    Ok(())
}

/// Print the caveats of a fit, one warning line each.
fn caveat_lines(caveats: &[String]) {
    for c in caveats {
        super::warn(c);
    }
}

/// Print the joint fit's lines: both ratios (or why k2 is not given) and the modes set
/// aside.
fn springs_lines(springs: &Result<granlat::fit::SpringFit, String>) {
    match springs {
        Ok(s) => match (&s.ratio, &s.k2_reason) {
            (Some(q), _) => println!(
                "k1/m = {:.4} ± {:.4} s^-2, k2/m = {:.4} ± {:.4} s^-2, k2/k1 = {:.4} ± {:.4} from {} {}{}",
                s.k1_over_m.value,
                s.k1_over_m.stderr,
                s.k2_over_m.map_or(f64::NAN, |e| e.value),
                s.k2_over_m.map_or(f64::NAN, |e| e.stderr),
                q.value,
                q.stderr,
                s.points.len() - s.set_aside.len(),
                if s.trial_ratio.is_some() { "normal modes" } else { "modes on the symmetry lines" },
                if s.disagree { " (equipartition disagrees)" } else { "" }
            ),
            (None, reason) => println!(
                "{} from {} modes; k2 not given: {}",
                if s.k1_over_m.value.is_finite() && s.k1_over_m.stderr.is_finite() {
                    format!("k1/m = {:.4} ± {:.4} s^-2", s.k1_over_m.value, s.k1_over_m.stderr)
                } else {
                    "k1/m not resolved".to_string()
                },
                s.points.len() - s.set_aside.len(),
                reason.as_deref().unwrap_or("not resolved")
            ),
        },
        Err(e) => println!("k1/m, k2/m: no joint fit ({e})"),
    }
    if let Ok(s) = springs {
        for (p, z) in &s.set_aside {
            let which = match p.mode {
                Some(k) => format!("normal mode {k}"),
                None => format!(
                    "{} mode at q = ({:.3}, {:.3}) 1/a, polarization ({:.2}, {:.2})",
                    p.line.name(),
                    p.q[0],
                    p.q[1],
                    p.polarization[0],
                    p.polarization[1]
                ),
            };
            println!(
                "  set aside: {which}, {:.4} Hz, {z:.0} standard errors off the fit",
                p.frequency_hz
            );
        }
    }
}
