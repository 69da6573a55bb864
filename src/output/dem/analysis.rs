//! The analysis of a DEM run's frames into its folder ([`analyse`]): pattern.png,
//! structure_factor.png and, with a lattice, trajectory/ (the sites measured as
//! `[dem.camera] peaks` says), the other measurement beside it, melting.csv, the Fig. 5
//! figures and the fit of trajectory/; [`reanalyse`] redoes it for a finished run.

use super::{DemRunError, DemSummary, GRAINS, UNITS};
use crate::dem::analysis::{analyse_frames, DemAnalysis, FrameAnalysis};
use crate::dem::driver::Driver;
use crate::dem::grain_peaks::{self, StrobeGrains};
use crate::dem::scene::{DemScene, PeakSource};
use crate::imaging::{self, CameraMeta, Frame};
use crate::io::{self, num, Csv};
use crate::output::OutputError;
use crate::trajectory::Trajectory;
use std::path::Path;

/// File name of strobe `k`'s elevated grains.
pub(super) fn strobe_grains_name(k: usize) -> String {
    format!("strobe_{k:05}.bin")
}

/// What the grain path of the run in `out` can read for its first `frames` strobes: the
/// elevated grains kept in grains/ and, where some are not (a fresh checkout; runs of
/// older versions kept none), the grain path measured by the run's earlier analysis
/// (trajectory/ or trajectory_grains/, whichever was measured on the grains). None
/// unless together they cover every strobe.
fn read_strobe_grains(out: &Path, frames: usize) -> Option<StrobeGrains> {
    let dir = out.join(GRAINS);
    let strobes: Vec<Option<Vec<[f64; 3]>>> = (0..frames)
        .map(|k| {
            let bytes = std::fs::read(dir.join(strobe_grains_name(k))).ok()?;
            grain_peaks::decode(&bytes).ok()
        })
        .collect();
    let earlier = strobes.iter().any(Option::is_none).then(|| {
        ["trajectory", "trajectory_grains"].iter().find_map(|d| {
            let t = Trajectory::read(&out.join(d)).ok()?;
            (t.extra.get("peaks_from").and_then(|v| v.as_str()) == Some("grains")).then_some(t)
        })
    });
    let grains = StrobeGrains {
        strobes,
        earlier: earlier.flatten(),
    };
    grains.covers(frames).then_some(grains)
}

/// Refused when the finished run in `out` measured its trajectory on the grains and the
/// grains of its strobes are neither there nor measured in its trajectory/ (grains/ is
/// git-ignored; a committed record carries the grain path it measured), so that a new
/// analysis cannot silently fall back to the camera's peaks.
pub(super) fn grains_kept(out: &Path) -> Result<(), DemRunError> {
    let Some(summary) = DemSummary::read(out) else {
        return Ok(());
    };
    if summary.analysis.peaks_from.as_deref() == Some("grains")
        && read_strobe_grains(out, summary.frames as usize).is_none()
    {
        return Err(DemRunError::NoGrains {
            path: out.join(GRAINS),
        });
    }
    Ok(())
}

/// Redo the analysis of the finished run in `out` (its frames/) and rewrite its
/// summary.json; returns the new summary.
pub fn reanalyse(scene: &DemScene, out: &Path) -> Result<Option<DemSummary>, DemRunError> {
    let Some(mut summary) = DemSummary::read(out) else {
        return Ok(None);
    };
    grains_kept(out)?;
    // A continuation resumed from its checkpoint once lost its source: the scene names it.
    if summary.start_from.is_none() {
        summary.start_from = scene.dem.run.start_from.clone();
    }
    // A summary from before `steps_before` counted the source run's steps too: take
    // them off, from the source run's own summary beside its state file.
    if let (Some(src), None) = (&summary.start_from, summary.steps_before) {
        let source = Path::new(src)
            .parent()
            .and_then(DemSummary::read)
            .filter(|s| s.steps <= summary.steps);
        if let Some(source) = source {
            let own = summary.steps - source.steps;
            summary.ns_per_particle_step *= summary.steps as f64 / own.max(1) as f64;
            summary.steps = own;
            summary.steps_before = Some(source.steps);
        }
    }
    let d = Driver::new(&scene.timetable(scene.step()));
    let origin_s = summary.origin_s;
    summary.analysis = analyse(
        scene,
        out,
        d.strobe_time(0) * scene.time_unit_s() + origin_s,
        origin_s,
    )?;
    summary.units = UNITS.into();
    io::write_json(&out.join("summary.json"), &summary)?;
    Ok(Some(summary))
}

/// Analyse the strobed frames of the run in `out` (`out/frames/`) and write what the
/// analysis makes: pattern.png, structure_factor.png and, when a lattice is tracked,
/// trajectory/, melting.csv, lindemann.png, structure.png and the fit's files.
/// `first_strobe_s` and `origin_s`: see [`analyse_frames`].
pub fn analyse(
    scene: &DemScene,
    out: &Path,
    first_strobe_s: f64,
    origin_s: f64,
) -> Result<DemAnalysis, OutputError> {
    let Ok(frames) = imaging::read_stack(&out.join("frames")) else {
        return Ok(DemAnalysis::no_frames());
    };
    let FrameAnalysis {
        mut analysis,
        structure_factor,
        tracked,
    } = analyse_frames(
        scene,
        &frames,
        first_strobe_s,
        origin_s,
        read_strobe_grains(out, frames.len()).as_ref(),
    );
    let lambda = analysis.wavelength_d.unwrap_or(f64::NAN);
    write_images(out, &frames, &structure_factor, scene, lambda)?;
    let Some(t) = tracked else {
        return Ok(analysis);
    };
    t.trajectory.write(&out.join("trajectory"))?;
    // The other measurement of the same sites beside it; a folder of the other kind
    // left by an earlier analysis no longer belongs to the run.
    let (other, stale) = match t.peaks_from {
        PeakSource::Grains => ("trajectory_camera", "trajectory_grains"),
        PeakSource::Camera => ("trajectory_grains", "trajectory_camera"),
    };
    Trajectory::remove_written(&out.join(stale))?;
    match &t.alternate {
        Some(alt) => alt.write(&out.join(other))?,
        None => Trajectory::remove_written(&out.join(other))?,
    }
    let mut csv = Csv::new(&[
        "time_s",
        "lindemann",
        "xi_a",
        "psi4",
        "missing_fraction",
        "xi_box_limited",
    ]);
    for (k, p) in t.structure.iter().enumerate() {
        // Times since the drive started (the plate's first upward zero crossing); ξ
        // box-limited as 1 (within the perfect block's cap) or 0.
        csv.row(&[
            &num(p.time),
            &num(t.lindemann.get(k).copied().unwrap_or(f64::NAN)),
            &num(p.xi),
            &num(p.psi4),
            &num(t.missing_fraction[k]),
            &(p.box_limited as u8),
        ]);
    }
    csv.write(&out.join("melting.csv"))?;
    // The paper's Fig. 5 for the DEM: γ_M(t) with the melting line, ξ(t), Ψ₄(t).
    let curve = crate::plot::lindemann::Curve {
        label: format!("{} tracked sites", t.trajectory.sites_count()),
        points: t
            .times
            .iter()
            .zip(&t.lindemann)
            .map(|(&t, &g)| (t, g))
            .collect(),
    };
    let when = scene.dem.schedule.as_ref().map_or(String::new(), |s| {
        format!(
            " (μ_plate {} → {} at t = {:.3} s)",
            scene.dem.plate.friction,
            s.plate_friction_after,
            origin_s + s.switch_period / scene.dem.plate.drive_hz
        )
    });
    crate::output::write_melting_figures(
        out,
        &scene.name,
        &when,
        &[curve],
        &[("DEM".to_string(), t.structure.clone())],
        Some(scene.dem.plate.drive_hz),
    )?;
    // Close the loop: f_BZ and the damping of the tracked lattice (fit.json,
    // dispersion_points.csv, fit.png), when the record allows a fit.
    if let Ok(r) = &t.fit {
        let caveats = crate::fit::caveats::caveats(&t.trajectory, Some(r), t.springs.as_ref().ok());
        if let Err(err) = crate::output::fit::write(
            &t.trajectory,
            r,
            &t.springs,
            &caveats,
            t.translation,
            t.fluctuations.as_deref().ok(),
            out,
        ) {
            analysis.fit = Some(format!("no fit: {err}"));
            (
                analysis.f_bz_hz,
                analysis.f_bz_stderr_hz,
                analysis.damping_rate,
            ) = (None, None, None);
        }
    }
    Ok(analysis)
}

/// pattern.png (the last height map, axes in mm) and structure_factor.png (log S(k)
/// within three pattern wavenumbers, axes in rad/mm).
fn write_images(
    out: &Path,
    frames: &[Frame],
    s: &[f64],
    scene: &DemScene,
    lambda: f64,
) -> Result<(), OutputError> {
    let Some(last) = frames.last() else {
        return Ok(());
    };
    let side = scene.box_side();
    let mm = scene.dem.grains.diameter_mm;
    let title = format!(
        "{}: height map, strobe {} (Γ = {}, f_d = {} Hz)",
        scene.name,
        frames.len() - 1,
        scene.dem.plate.acceleration,
        scene.dem.plate.drive_hz
    );
    // What the frames on disk measure (frames of older versions: the top surface).
    let column = CameraMeta::read(&out.join("frames"))
        .and_then(|c| c.height)
        .is_some_and(|h| h == "column");
    let what = if column {
        "column solid thickness (mm)"
    } else {
        "top surface above the plate (mm)"
    };
    let bar = crate::plot::pattern::ColourBar {
        label: what,
        scale: scene.full_scale() * mm,
    };
    let fig = crate::plot::pattern::render_map(
        last,
        side * mm,
        ("x (mm)", "y (mm)"),
        &title,
        false,
        &bar,
    )?;
    io::write_atomic(&out.join("pattern.png"), &fig)?;
    // Show |k| up to 3 pattern wavenumbers: the window of ±3 L/λ pixels about k = 0.
    let (w, h) = (last.width, last.height);
    let half = ((3.0 * side / lambda).ceil() as usize).clamp(2, (w.min(h) / 2).max(3) - 1);
    let (cx, cy) = (w / 2, h / 2);
    let size = 2 * half + 1;
    let mut crop = Vec::with_capacity(size * size);
    for r in cy.saturating_sub(half)..(cy + half + 1).min(h) {
        let (c0, c1) = (cx.saturating_sub(half), (cx + half + 1).min(w));
        crop.extend_from_slice(&s[r * w + c0..r * w + c1]);
    }
    let side_px = (crop.len() as f64).sqrt() as usize;
    let sf = Frame {
        width: side_px,
        height: crop.len() / side_px.max(1),
        pixels: crop,
    };
    let dk = 2.0 * std::f64::consts::PI / side / mm;
    let kmax = 0.5 * side_px as f64 * dk;
    let title = format!(
        "structure factor, {} frames; ring at λ = {:.2} mm",
        frames.len(),
        lambda * mm
    );
    let fig = crate::plot::pattern::render_map(
        &sf,
        2.0 * kmax,
        ("k_x (rad/mm)", "k_y (rad/mm)"),
        &title,
        true,
        &crate::plot::pattern::ColourBar {
            label: "log₁₀ S/S_max",
            scale: 1.0,
        },
    )?;
    io::write_atomic(&out.join("structure_factor.png"), &fig)?;
    Ok(())
}
