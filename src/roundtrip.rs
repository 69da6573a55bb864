//! The camera round trip with known truth: a thermal lattice simulated, every sample
//! drawn as a camera frame (blobs with noise), the frames tracked back into a lattice
//! trajectory and fitted, at several record lengths, against the true f_BZ and damping
//! (`models/camera_roundtrip.toml`). Pure computation; `output::roundtrip` writes
//! roundtrip.csv, roundtrip.png, fit.png, frame_00000.png and roundtrip.json.

use crate::imaging::{render::Camera, Frame};
use crate::lattice::Boundary;
use crate::scene::Scene;
use crate::trajectory::Trajectory;

/// One record length of the round trip.
#[derive(Debug, Clone)]
pub struct RoundtripRow {
    /// Frames used.
    pub frames: usize,
    /// Fit of the tracked (camera) trajectory, or why not.
    pub camera: Result<crate::fit::FitReport, crate::fit::FitError>,
    /// Fit of the true trajectory (no camera), or why not.
    pub direct: Result<crate::fit::FitReport, crate::fit::FitError>,
}

/// What the round trip found.
#[derive(Debug, Clone)]
pub struct Roundtrip {
    /// True f_BZ (Hz).
    pub truth_f: f64,
    /// True damping rate (s⁻¹).
    pub truth_g: f64,
    /// Lattice sites per side.
    pub size: usize,
    /// Sampling (frame) rate, Hz.
    pub sample_hz: f64,
    /// Frames of the whole record.
    pub samples: usize,
    /// The camera that drew the frames.
    pub camera: Camera,
    /// Lattice constant the tracker found (px).
    pub spacing_px: f64,
    /// Site-frames without a peak.
    pub missing: usize,
    /// Peaks linked to no site.
    pub spurious: usize,
    /// The first frame.
    pub first_frame: Frame,
    /// One row per record length, shortest first; the last is the whole record.
    pub rows: Vec<RoundtripRow>,
    /// True k2/k1.
    pub truth_ratio: f64,
    /// Both spring ratios from the whole camera record, or why not.
    pub springs_camera: Result<crate::fit::SpringFit, crate::fit::FitError>,
    /// The same from the true trajectory.
    pub springs_direct: Result<crate::fit::SpringFit, crate::fit::FitError>,
}

/// Record lengths (frames) fitted when the scene's `[camera] records` is empty.
pub const DEFAULT_RECORDS: [usize; 4] = [125, 250, 500, 1000];

/// The record lengths a round trip of `frames` frames fits: `records` (or
/// [`DEFAULT_RECORDS`] when empty) up to `frames`, and the whole record; ascending,
/// each once.
pub fn record_lengths(records: &[usize], frames: usize) -> Vec<usize> {
    let mut lengths: Vec<usize> = if records.is_empty() {
        DEFAULT_RECORDS.to_vec()
    } else {
        records.to_vec()
    };
    lengths.push(frames);
    lengths.retain(|&r| r <= frames);
    lengths.sort_unstable();
    lengths.dedup();
    lengths
}

/// Why a round trip could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoundtripError {
    /// The scene's run cannot be built or run.
    #[error(transparent)]
    Simulation(#[from] crate::simulation::SimulationError),
    /// No lattice in the drawn frames.
    #[error(transparent)]
    Track(#[from] crate::imaging::track::TrackError),
    /// The tracker found another block of sites than the scene's.
    #[error("tracking found a {found} x {found} block, the scene has {size} x {size}")]
    Block {
        /// Sites per side tracked.
        found: usize,
        /// Sites per side of the scene.
        size: usize,
    },
}

/// The camera round trip of a scene: simulate, draw every sample as a frame, track,
/// fit — at several record lengths (the scene's `[camera] records`, default 125, 250,
/// 500 and 1000 frames, and the whole record) — against the known truth.
pub fn roundtrip(scene: &Scene) -> Result<Roundtrip, RoundtripError> {
    let sim = crate::simulation::Simulation::from_scene(scene)?;
    let truth_f = sim.system.lattice.f_bz_hz();
    let truth_g = sim.system.damping;
    let traj = sim
        .run(&mut crate::dynamics::integrate::Recorder::default())?
        .trajectory;
    let c = scene.camera.clone().unwrap_or_default();
    let cam = Camera {
        pixels: c.pixels,
        blob: c.blob,
        noise: c.noise,
        seed: 11,
        ..Camera::default()
    };
    let mut frames = crate::imaging::render::render_frames(&traj, traj.samples(), &cam);

    let tracked = crate::imaging::track::track(&frames, None, Boundary::Periodic, traj.sample_hz)?;
    if tracked.trajectory.size != traj.size {
        return Err(RoundtripError::Block {
            found: tracked.trajectory.size,
            size: traj.size,
        });
    }
    let records = record_lengths(&c.records, traj.samples());
    let rows: Vec<RoundtripRow> = records
        .iter()
        .map(|&r| RoundtripRow {
            frames: r,
            camera: crate::fit::fit(&tracked.trajectory.head(r)),
            direct: crate::fit::fit(&Trajectory {
                velocities: None,
                ..traj.head(r)
            }),
        })
        .collect();
    let springs_camera = crate::fit::fit_springs(&tracked.trajectory);
    let springs_direct = crate::fit::fit_springs(&Trajectory {
        velocities: None,
        ..traj.clone()
    });
    Ok(Roundtrip {
        truth_ratio: scene.coupling.next_nearest_ratio,
        springs_camera,
        springs_direct,
        truth_f,
        truth_g,
        size: traj.size,
        sample_hz: traj.sample_hz,
        samples: traj.samples(),
        camera: cam,
        spacing_px: tracked.lattice.spacing_px(),
        missing: tracked.missing,
        spurious: tracked.spurious,
        first_frame: frames.swap_remove(0),
        rows,
    })
}
