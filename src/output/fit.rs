//! The files of a fit: `fit.json` ([`FitRecord`]: f_BZ and γ from the (1,1)_T branch,
//! k1/m, k2/m and k2/k1 from every resolved mode), `dispersion_points.csv` (one row per
//! fitted (1,1)_T wavenumber), `modes_fitted.csv` (every mode of the joint fit) and
//! `fit.png`/`fit.svg` (the (1,1)_T dispersion beside both branches along Γ–X–M–Γ).

use super::OutputError;
use crate::fit::reference::Translation;
use crate::fit::{Estimator, FitError, FitReport, SpringFit};
use crate::io::{self, num, Csv};
use crate::jobs::FitJob;
use crate::trajectory::Trajectory;
use std::path::Path;

/// The columns of dispersion_points.csv.
const DISPERSION_COLUMNS: [&str; 7] = [
    "k_index",
    "k",
    "frequency_hz",
    "frequency_stderr_hz",
    "damping_rate",
    "damping_stderr",
    "method",
];

/// The files a fit writes ([`write()`], [`write_bounded`]).
pub const FILES: &[&str] = &[
    "fit.json",
    "fit.png",
    "fit.svg",
    "dispersion_points.csv",
    "modes_fitted.csv",
];

pub use crate::jobs::fit::{FitRecord, ModelTruth, METHOD};

/// Write fit `r` and springs fit `springs` of `traj` (its uniform translation
/// `translation`, its equal-time fluctuations' springs `fluctuations` when formed) into
/// `out`: fit.json, dispersion_points.csv, modes_fitted.csv (every mode of the joint fit),
/// fit.png/svg.
pub fn write(
    traj: &Trajectory,
    r: &FitReport,
    springs: &Result<SpringFit, FitError>,
    caveats: &[String],
    translation: Translation,
    fluctuations: Option<&crate::fit::fluctuations::FluctuationFit>,
    out: &Path,
) -> Result<(), OutputError> {
    let title = format!(
        "{}: fitted (1,1)_T dispersion, {} samples at {} Hz",
        traj.extra
            .get("scene")
            .and_then(|v| v.as_str())
            .unwrap_or("trajectory"),
        traj.samples(),
        traj.sample_hz
    );
    let csv = points_table(r);
    // The figure first: a figure that cannot be drawn leaves no half set of files.
    let geometry = (traj.size, traj.spacing);
    let fig = match springs {
        Ok(s) => crate::plot::render(
            "fit.png",
            crate::plot::fit::SIZE_BOTH,
            |d| crate::plot::fit::draw_both(d, r, s, fluctuations, geometry, &title),
            |d| crate::plot::fit::draw_both(d, r, s, fluctuations, geometry, &title),
        )?,
        Err(_) => crate::plot::render(
            "fit.png",
            crate::plot::fit::SIZE,
            |d| crate::plot::fit::draw(d, r, traj.size, &title),
            |d| crate::plot::fit::draw(d, r, traj.size, &title),
        )?,
    };
    io::ensure_dir(out)?;
    csv.write(&out.join("dispersion_points.csv"))?;
    if let Ok(s) = springs {
        modes_table(s).write(&out.join("modes_fitted.csv"))?;
    }
    io::write_json(
        &out.join("fit.json"),
        &FitRecord {
            fluctuations: fluctuations.map(crate::jobs::fit::FluctuationRecord::of),
            ..FitRecord::new(traj, r, springs, caveats)
        }
        .with_translation(translation),
    )?;
    io::write_atomic(&out.join("fit.png"), &fig.png)?;
    io::write_atomic(&out.join("fit.svg"), fig.svg.as_bytes())?;
    Ok(())
}

/// dispersion_points.csv: one row per fitted (1,1)_T wavenumber (what [`write()`]
/// writes).
pub fn points_table(r: &FitReport) -> Csv {
    let mut csv = Csv::new(&DISPERSION_COLUMNS);
    for p in &r.points {
        let method = match p.method {
            Estimator::Whittle => "whittle",
            Estimator::Pencil => "pencil",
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
    csv
}

/// modes_fitted.csv: every mode of the joint fit (`line` is `mode` and `mode` its index
/// for a fixed or free lattice, whose modes have no q; q and p are then empty).
pub fn modes_table(s: &SpringFit) -> Csv {
    let mut modes = Csv::new(&[
        "line",
        "qx",
        "qy",
        "px",
        "py",
        "alpha",
        "beta",
        "frequency_hz",
        "frequency_stderr_hz",
        "equipartition_hz",
        "mode",
    ]);
    for p in &s.points {
        let line = p.line.name();
        let bloch = |x: f64| {
            if p.mode.is_some() {
                String::new()
            } else {
                num(x)
            }
        };
        modes.row(&[
            &line,
            &bloch(p.q[0]),
            &bloch(p.q[1]),
            &bloch(p.polarization[0]),
            &bloch(p.polarization[1]),
            &num(p.alpha),
            &num(p.beta),
            &num(p.frequency_hz),
            &num(p.frequency_stderr_hz),
            &p.equipartition_hz.map_or(String::new(), |e| num(e.0)),
            &p.mode.map_or(String::new(), |m| m.to_string()),
        ]);
    }
    modes
}

/// Write the fit of a fixed or free record `traj` (no (1,1)_T Bloch branch: both
/// ratios from its normal modes) into `out`: fit.json (f_BZ = √(k1/m)/π and its error,
/// the damping keys null), modes_fitted.csv and fit.png/svg (every mode against the
/// fitted model), and dispersion_points.csv with its header only (a bounded lattice has
/// no (1,1)_T Bloch points; the file keeps the interface and replaces a stale one).
pub fn write_bounded(
    traj: &Trajectory,
    s: &SpringFit,
    caveats: &[String],
    translation: Translation,
    out: &Path,
) -> Result<(), OutputError> {
    let title = format!(
        "{}: normal modes of the {} lattice, {} samples at {} Hz",
        traj.extra
            .get("scene")
            .and_then(|v| v.as_str())
            .unwrap_or("trajectory"),
        traj.boundary,
        traj.samples(),
        traj.sample_hz
    );
    let fig = crate::plot::render(
        "fit.png",
        crate::plot::fit::SIZE,
        |d| crate::plot::fit::draw_normal_modes(d, s, &title),
        |d| crate::plot::fit::draw_normal_modes(d, s, &title),
    )?;
    io::ensure_dir(out)?;
    modes_table(s).write(&out.join("modes_fitted.csv"))?;
    io::write_json(
        &out.join("fit.json"),
        &FitRecord::bounded(traj, s, caveats).with_translation(translation),
    )?;
    io::write_atomic(&out.join("fit.png"), &fig.png)?;
    io::write_atomic(&out.join("fit.svg"), fig.svg.as_bytes())?;
    Csv::new(&DISPERSION_COLUMNS).write(&out.join("dispersion_points.csv"))?;
    Ok(())
}

/// Write a fit job's files ([`crate::jobs::fit()`] of `traj`) into `out`: [`write()`]
/// for a periodic record, [`write_bounded`] for a fixed or free one.
pub fn write_job(traj: &Trajectory, job: &FitJob, out: &Path) -> Result<(), OutputError> {
    match job {
        FitJob::Periodic {
            fit,
            springs,
            caveats,
            translation,
            fluctuations,
        } => write(
            traj,
            fit,
            springs,
            caveats,
            *translation,
            fluctuations.as_deref().ok(),
            out,
        ),
        FitJob::Bounded {
            springs,
            caveats,
            translation,
        } => write_bounded(traj, springs, caveats, *translation, out),
    }
}

/// What a fit says, for the user.
#[derive(Debug, Clone, PartialEq)]
pub struct FitLines {
    /// The result: f_BZ (and the damping), both ratios or why k2 is not given, the modes
    /// set aside.
    pub lines: Vec<String>,
    /// What the fit should be read with, one sentence each.
    pub caveats: Vec<String>,
}

/// The lines of fit `job` of `traj`, written into `out`.
pub fn lines(traj: &Trajectory, job: &FitJob, out: &Path) -> FitLines {
    let mut lines = Vec::new();
    let caveats = match job {
        FitJob::Bounded {
            springs: s,
            caveats,
            ..
        } => {
            let (f_bz, f_err) = s.f_bz_hz();
            lines.push(format!(
                "{} lattice: f_BZ = √(k1/m)/π = {f_bz:.5} ± {f_err:.5} Hz from its normal modes (modes taken at k2/k1 = {:.4}) -> {}",
                traj.boundary,
                s.trial_ratio.unwrap_or(f64::NAN),
                out.display()
            ));
            springs_lines(Ok(s), &mut lines);
            caveats
        }
        FitJob::Periodic {
            fit: r,
            springs,
            caveats,
            fluctuations,
            ..
        } => {
            lines.push(format!(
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
            ));
            springs_lines(springs.as_ref(), &mut lines);
            if let Ok(f) = fluctuations.as_deref() {
                lines.push(fluctuation_line(f));
            }
            caveats
        }
    };
    let t = job.translation();
    let rms_u = (traj.displacements.iter().map(|x| x * x).sum::<f64>()
        / (traj.displacements.len() / 2).max(1) as f64)
        .sqrt();
    // Said when the drift is a visible part of the motion (a tenth of the sites' rms).
    if t.rms_a > 0.1 * rms_u {
        lines.push(format!(
            "the pattern's uniform translation (drift), rms {} a, {} (fit.json: translation_rms_a)",
            io::sig(t.rms_a, 3),
            if t.removed {
                "was removed before the fit: a zero mode of this lattice"
            } else {
                "was kept: against fixed walls it is part of the modes"
            }
        ));
    }
    FitLines {
        lines,
        caveats: caveats.clone(),
    }
}

/// The equal-time fluctuations' springs in one line.
fn fluctuation_line(f: &crate::fit::fluctuations::FluctuationFit) -> String {
    use crate::fit::fluctuations::Temperature;
    format!(
        "from equal-time fluctuations (D(q) = k_B T G(q)^-1 at {} wavevectors): k1/m = {:.4} ± {:.4} s^-2, k2/m = {:.4} ± {:.4} s^-2, k2/k1 = {:.4} ± {:.4}, {}",
        f.wavevectors,
        f.k1_over_m.value,
        f.k1_over_m.stderr,
        f.k2_over_m.value,
        f.k2_over_m.stderr,
        f.ratio.value,
        f.ratio.stderr,
        match f.temperature {
            Temperature::Velocities(kt) => format!(
                "k_B T/m = {} ± {} a^2 s^-2 from the velocities",
                io::sig(kt.value, 4),
                io::sig(kt.stderr, 2)
            ),
            Temperature::ScaledTo { .. } =>
                "no velocities: the shape scaled to the spectral f_BZ (k2/k1 does not depend on it)"
                    .to_string(),
        }
    )
}

/// The joint fit's lines: both ratios (or why k2 is not given) and the modes set aside.
fn springs_lines(springs: Result<&SpringFit, &FitError>, lines: &mut Vec<String>) {
    match springs {
        Ok(s) => match (&s.ratio, &s.k2_reason) {
            (Some(q), _) => lines.push(format!(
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
            )),
            (None, reason) => lines.push(format!(
                "{} from {} modes; k2 not given: {}",
                if s.k1_over_m.value.is_finite() && s.k1_over_m.stderr.is_finite() {
                    format!("k1/m = {:.4} ± {:.4} s^-2", s.k1_over_m.value, s.k1_over_m.stderr)
                } else {
                    "k1/m not resolved".to_string()
                },
                s.points.len() - s.set_aside.len(),
                reason.as_deref().unwrap_or("not resolved")
            )),
        },
        Err(e) => lines.push(format!("k1/m, k2/m: no joint fit ({e})")),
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
            lines.push(format!(
                "  set aside: {which}, {:.4} Hz, {z:.0} standard errors off the fit",
                p.frequency_hz
            ));
        }
    }
}
