//! A DEM run's strobed height maps analysed: the structure factor and the pattern
//! wavelength, and — when the frames show a lattice — the tracked lattice trajectory,
//! its Lindemann ratio γ_M(t), correlation length ξ(t), square order Ψ₄(t) and the fit
//! of f_BZ and the damping. Pure computation ([`analyse_frames`]); `output::dem`
//! writes the files.

use crate::dem::camera;
use crate::dem::grain_peaks::StrobeGrains;
use crate::dem::scene::{wavelength_over_depth, DemScene, PeakSource, Sides};
use crate::fit::{FitError, FitReport};
use crate::imaging::Frame;
use crate::lattice::Boundary;
use crate::structure::StructurePoint;
use crate::trajectory::Trajectory;

/// The `analysis` record of a DEM run's summary.json. Every field but `note` is absent
/// when the analysis did not get that far (no frames, no lattice, no fit). Fields are
/// in alphabetical order, the order of the file.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct DemAnalysis {
    /// Fitted damping rate (s⁻¹) of the tracked lattice.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_rate: Option<f64>,
    /// Fitted f_BZ (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f_bz_hz: Option<f64>,
    /// Its standard error (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f_bz_stderr_hz: Option<f64>,
    /// Why the tracked lattice could not be fitted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit: Option<String>,
    /// The lattice measured on the grains against the camera's (when the run kept its
    /// strobes' grains).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grain_path: Option<GrainPathRecord>,
    /// Strobed frames analysed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<u64>,
    /// Angle between the tracked lattice's two vectors (degrees; 90 for a square).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lattice_angle_deg: Option<f64>,
    /// Lengths of the tracked lattice's two vectors (grain diameters).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lattice_sides_d: Option<[f64; 2]>,
    /// Site-frames without a camera peak.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_site_frames: Option<u64>,
    /// One line saying what the analysis found.
    pub note: String,
    /// What trajectory/ (and melting.csv's γ_M, the fit) is measured on: "grains" or
    /// "camera" (absent in runs analysed before the choice existed: the camera).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peaks_from: Option<String>,
    /// Time of the friction switch (s since the drive started).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switch_time_s: Option<f64>,
    /// Sites of the tracked lattice.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracked_sites: Option<u64>,
    /// Lattice constant of the tracked lattice (grain diameters).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracked_spacing_d: Option<f64>,
    /// Why no lattice was tracked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<String>,
    /// Measured pattern wavelength (grain diameters).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavelength_d: Option<f64>,
    /// The same in mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavelength_mm: Option<f64>,
    /// Predicted wavelength H (1 + 1.1 f*^−1.32) (grain diameters).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavelength_predicted_d: Option<f64>,
    /// Measured / predicted − 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavelength_rel_diff: Option<f64>,
    /// The measured wavelength is the box's lowest Fourier mode (|k| < 1.5 · 2π/L: the
    /// structure factor's peak ring is the first one the box has), so the box, not the
    /// pattern, sets it: a larger box would resolve the pattern's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavelength_box_limited: Option<bool>,
}

/// The grain path against the camera path on the same run (`analysis.grain_path`).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GrainPathRecord {
    /// f_BZ fitted to the camera trajectory (Hz), null without a fit.
    pub f_bz_camera_hz: Option<f64>,
    /// Its standard error (Hz).
    pub f_bz_camera_stderr_hz: Option<f64>,
    /// f_BZ fitted to the grain trajectory (Hz), null without a fit.
    pub f_bz_grains_hz: Option<f64>,
    /// Its standard error (Hz).
    pub f_bz_grains_stderr_hz: Option<f64>,
    /// Fraction of site-frames the camera missed.
    pub missing_fraction_camera: f64,
    /// Fraction of site-frames with too few elevated grains.
    pub missing_fraction_grains: f64,
    /// rms length of the difference of the two paths' displacement vectors (a) over all
    /// site-frames (missing site-frames hold their last values in both).
    pub rms_difference_a: f64,
}

impl DemAnalysis {
    /// The record of a run without strobed frames.
    pub fn no_frames() -> DemAnalysis {
        DemAnalysis {
            note: "no strobed frames (run longer than dem.run.strobe_start)".into(),
            ..DemAnalysis::default()
        }
    }
}

/// The tracked lattice of a run, on the run's clock (s since the drive started).
#[derive(Debug, Clone)]
pub struct TrackedLattice {
    /// The lattice trajectory (units of a), measured as `peaks_from` says.
    pub trajectory: Trajectory,
    /// Where its positions come from.
    pub peaks_from: PeakSource,
    /// Strobe times (s since the drive started).
    pub times: Vec<f64>,
    /// γ_M per frame.
    pub lindemann: Vec<f64>,
    /// ξ and Ψ₄ per frame, at `times`.
    pub structure: Vec<StructurePoint>,
    /// Fraction of the sites missing in `trajectory`, per frame.
    pub missing_fraction: Vec<f64>,
    /// The fit of the trajectory, or why there is none.
    pub fit: Result<FitReport, FitError>,
    /// The fit of both spring ratios, or why there is none.
    pub springs: Result<crate::fit::SpringFit, FitError>,
    /// The springs from the equal-time fluctuations (scaled by the fit's f_BZ), or why
    /// there are none.
    pub fluctuations: Result<Box<crate::fit::fluctuations::FluctuationFit>, FitError>,
    /// The record's uniform translation (the bed's slide), removed before both fits.
    pub translation: crate::fit::reference::Translation,
    /// The same sites measured the other way (the camera's when `trajectory` is the
    /// grains', the grains' when the strobes' grains were given and the camera's peaks
    /// were chosen).
    pub alternate: Option<Trajectory>,
}

/// One measurement of the tracked sites: the trajectory, each frame's missing sites and
/// its f_BZ fit.
struct SitePath {
    trajectory: Trajectory,
    missing: Vec<usize>,
    fit: Result<FitReport, FitError>,
    translation: crate::fit::reference::Translation,
}

impl SitePath {
    fn new(trajectory: Trajectory, missing: Vec<usize>) -> SitePath {
        let (record, translation) = crate::fit::reference::without_translation(&trajectory);
        let fit = crate::fit::fit(&record);
        SitePath {
            trajectory,
            missing,
            fit,
            translation,
        }
    }

    /// Fraction of all site-frames missing.
    fn missing_fraction(&self) -> f64 {
        let site_frames = self.trajectory.sites_count() * self.missing.len();
        self.missing.iter().sum::<usize>() as f64 / site_frames.max(1) as f64
    }
}

/// What [`analyse_frames`] finds.
#[derive(Debug, Clone)]
pub struct FrameAnalysis {
    /// The summary record.
    pub analysis: DemAnalysis,
    /// Azimuthally unaveraged structure factor S(k) of the stack (row-major, k = 0 at
    /// the centre pixel), the size of a frame.
    pub structure_factor: Vec<f64>,
    /// The tracked lattice, when the frames show one.
    pub tracked: Option<TrackedLattice>,
}

/// The lattice boundary a DEM box's sides give the tracker.
pub fn boundary(scene: &DemScene) -> Boundary {
    if scene.dem.layer.sides == Sides::Periodic {
        Boundary::Periodic
    } else {
        Boundary::Free
    }
}

/// Analyse a run's strobed frames (at least one). `first_strobe_s` is the time of the
/// first frame and `origin_s` the run's origin, both in s since the drive started;
/// `strobes`, each frame's elevated grains ([`crate::dem::grain_peaks::elevated`]) or
/// its earlier grain-path measurement, adds the grain path and its comparison with the
/// camera's (when they cover every frame).
pub fn analyse_frames(
    scene: &DemScene,
    frames: &[Frame],
    first_strobe_s: f64,
    origin_s: f64,
    strobes: Option<&StrobeGrains>,
) -> FrameAnalysis {
    let side = scene.box_side();
    let s = camera::structure_factor(frames);
    let (w, h) = (frames[0].width, frames[0].height);
    let (lambda, _) = camera::wavelength(&s, w, h, side, side);
    let predicted = scene.dem.layer.thickness * wavelength_over_depth(scene.f_star());
    let mut a = DemAnalysis {
        frames: Some(frames.len() as u64),
        wavelength_d: Some(lambda),
        wavelength_mm: Some(lambda * scene.dem.grains.diameter_mm),
        wavelength_predicted_d: Some(predicted),
        wavelength_rel_diff: Some(lambda / predicted - 1.0),
        wavelength_box_limited: Some(1.5 * lambda > side),
        ..DemAnalysis::default()
    };
    let sample_hz = scene.dem.plate.drive_hz / 2.0;
    let lead = if 1.5 * lambda > side {
        format!("λ = {lambda:.2} d is the box's lowest Fourier mode (box {side:.1} d): the box sets it, not the pattern (predicted {predicted:.2} d; a larger box resolves it)")
    } else {
        format!("λ = {lambda:.2} d (predicted {predicted:.2} d)")
    };
    // A periodic box whose pattern is not an n x n block of it (rotated, or not a whole
    // number of wavelengths across) is tracked as an open block of the sites it shows.
    let (tracked, incommensurate) = {
        use crate::imaging::track::{track, TrackError};
        match track(frames, None, boundary(scene), sample_hz) {
            Err(TrackError::Incommensurate(why)) => {
                (track(frames, None, Boundary::Free, sample_hz), Some(why))
            }
            other => (other, None),
        }
    };
    // Pixels per d of the frames (a periodic box's camera fits a whole number of pixels
    // to the box side, so this is the scene's `pixels_per_diameter` only nearly).
    let ppd = w as f64 / side;
    let tracked = match tracked {
        Ok(t) => {
            let a_px = t.lattice.spacing_px();
            let mut per_frame: Vec<Vec<[f64; 2]>> = vec![Vec::new(); frames.len()];
            let mut linked = vec![0usize; frames.len()];
            // Ψ₄ of every peak of the pattern (a site the tracker lost still has its
            // neighbours' bonds), in the periodic box.
            for tp in &t.peaks {
                per_frame[tp.frame].push([tp.peak.x, tp.peak.y]);
                linked[tp.frame] += tp.site.is_some() as usize;
            }
            let sites = t.trajectory.sites_count();
            let st = crate::structure::frames_series(
                frames,
                &per_frame,
                a_px,
                sample_hz,
                frames.len(),
                // A periodic box's frames are periodic images (square: one side).
                (scene.dem.layer.sides == Sides::Periodic && w == h).then_some(w as f64),
            );
            let times: Vec<f64> = st.iter().map(|p| first_strobe_s + p.time).collect();
            let structure = st
                .iter()
                .zip(&times)
                .map(|(p, &time)| StructurePoint { time, ..*p })
                .collect();
            let camera_missing: Vec<usize> = (0..st.len())
                .map(|k| sites.saturating_sub(linked.get(k).copied().unwrap_or(0)))
                .collect();
            a.tracked_sites = Some(sites as u64);
            a.switch_time_s = scene
                .dem
                .schedule
                .as_ref()
                .map(|sw| origin_s + sw.switch_period / scene.dem.plate.drive_hz);
            a.tracked_spacing_d = Some(a_px / ppd);
            let (v1, v2) = (t.lattice.a1, t.lattice.a2);
            let (l1, l2) = (v1[0].hypot(v1[1]), v2[0].hypot(v2[1]));
            a.lattice_sides_d = Some([l1 / ppd, l2 / ppd]);
            a.lattice_angle_deg = Some(
                ((v1[0] * v2[0] + v1[1] * v2[1]) / (l1 * l2))
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees(),
            );
            a.missing_site_frames = Some(t.missing as u64);
            let camera = SitePath::new(t.trajectory, camera_missing);
            let grains = strobes.and_then(|g| {
                let view = crate::dem::grain_peaks::GrainView {
                    lx: side,
                    ly: side,
                    periodic: scene.dem.layer.sides == Sides::Periodic,
                    ppd,
                };
                let (gt, gmiss) = crate::dem::grain_peaks::grain_trajectory(
                    &camera.trajectory,
                    &t.lattice,
                    &t.peaks,
                    g,
                    &view,
                )?;
                Some(SitePath::new(gt, gmiss))
            });
            if let Some(g) = &grains {
                a.grain_path = Some(GrainPathRecord {
                    f_bz_camera_hz: camera.fit.as_ref().ok().map(|r| r.f_bz.value),
                    f_bz_camera_stderr_hz: camera.fit.as_ref().ok().map(|r| r.f_bz.stderr),
                    f_bz_grains_hz: g.fit.as_ref().ok().map(|r| r.f_bz.value),
                    f_bz_grains_stderr_hz: g.fit.as_ref().ok().map(|r| r.f_bz.stderr),
                    missing_fraction_camera: camera.missing_fraction(),
                    missing_fraction_grains: g.missing_fraction(),
                    rms_difference_a: rms_difference(&camera.trajectory, &g.trajectory),
                });
            }
            // The scene's choice for trajectory/; the camera's when the grains were not kept.
            let wanted = scene.dem.camera.peaks;
            let (main, alternate, peaks_from) = match (wanted, grains) {
                (PeakSource::Grains, Some(g)) => (g, Some(camera), PeakSource::Grains),
                (_, g) => (camera, g, PeakSource::Camera),
            };
            a.peaks_from = Some(peaks_from.name().to_string());
            let lindemann = crate::observe::lindemann_series(&main.trajectory);
            let record = crate::fit::reference::without_translation(&main.trajectory).0;
            let springs = crate::fit::fit_springs(&record);
            // The springs from the equal-time fluctuations, the scale from the f_BZ fit
            // (strobed grains carry no velocities), as `granlat fit` gives them.
            let fluctuations = main.fit.as_ref().map_err(Clone::clone).and_then(|r| {
                crate::fit::fluctuations::fluctuation_fit(
                    &record,
                    Some((r.f_bz.value, r.f_bz.stderr)),
                )
                .map(Box::new)
            });
            match &main.fit {
                Ok(r) => {
                    a.f_bz_hz = Some(r.f_bz.value);
                    a.f_bz_stderr_hz = Some(r.f_bz.stderr);
                    a.damping_rate = Some(r.damping.value);
                }
                Err(err) => a.fit = Some(format!("no fit: {err}")),
            }
            let missing_fraction = main
                .missing
                .iter()
                .map(|&m| m as f64 / sites.max(1) as f64)
                .collect();
            let from = if peaks_from == wanted {
                format!("peaks from the {}", peaks_from.name())
            } else {
                match strobes {
                    None => "peaks from the camera: the run kept no grains/".to_string(),
                    Some(_) => "peaks from the camera: the grains of some strobes are neither in grains/ nor measured in trajectory/ on this image lattice".to_string(),
                }
            };
            let block =
                incommensurate.map_or(String::new(), |why| format!(", an open block: {why}"));
            a.note =
                format!("{lead}; tracked {sites} sites ({from}{block}) → trajectory/, melting.csv");
            Some(TrackedLattice {
                trajectory: main.trajectory,
                peaks_from,
                times,
                lindemann,
                structure,
                missing_fraction,
                fit: main.fit,
                springs,
                fluctuations,
                translation: main.translation,
                alternate: alternate.map(|p| p.trajectory),
            })
        }
        Err(err) => {
            a.note = format!("{lead}; no lattice tracked ({err})");
            a.tracking = Some(err.to_string());
            None
        }
    };
    FrameAnalysis {
        analysis: a,
        structure_factor: s,
        tracked,
    }
}

/// rms length of the difference of the displacement vectors of two trajectories of the
/// same sites over their common samples (a): √(Σ |u_a − u_b|² / (sites · samples)).
pub fn rms_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    let (n, t) = (a.sites_count(), a.samples().min(b.samples()));
    if n == 0 || t == 0 {
        return f64::NAN;
    }
    let mut sum = 0.0;
    for k in 0..t {
        let (ua, ub) = (a.sample(k), b.sample(k));
        sum += ua
            .iter()
            .zip(ub)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>();
    }
    (sum / (n * t) as f64).sqrt()
}
