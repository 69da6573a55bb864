//! The track job: a stack of camera frames (or height maps) to a trajectory of lattice
//! sites, with ξ(t) and Ψ₄(t) straight from the images (`granlat track`).

use super::JobError;
use crate::imaging::peaks::PeakParams;
use crate::imaging::track::Tracked;
use crate::imaging::Frame;
use crate::lattice::Boundary;
use crate::structure::StructurePoint;

/// How to track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOptions {
    /// Strobe rate of the frames (Hz), the trajectory's sample rate.
    pub sample_hz: f64,
    /// Boundary of the pattern for later analyses (periodic: the frames show a torus).
    pub boundary: Boundary,
    /// Peak finding; None: chosen from the first frame.
    pub peaks: Option<PeakParams>,
    /// At most this many frames get ξ and Ψ₄ (evenly spaced).
    pub structure_points: usize,
}

impl TrackOptions {
    /// The command line's defaults at strobe rate `sample_hz` (Hz): a free boundary,
    /// peak finding from the first frame, ξ and Ψ₄ at up to 200 frames.
    pub fn new(sample_hz: f64) -> TrackOptions {
        TrackOptions {
            sample_hz,
            boundary: Boundary::Free,
            peaks: None,
            structure_points: 200,
        }
    }
}

/// What tracking found, and the structure of the frames.
#[derive(Debug, Clone)]
pub struct TrackJob {
    /// The trajectory (units of a), every peak with its site, the image lattice.
    pub tracked: Tracked,
    /// ξ(t) and Ψ₄(t) from the images and their peaks.
    pub structure: Vec<StructurePoint>,
}

/// Track `frames` (in time order): find and localize the peaks, identify the square
/// lattice in the first frame, link every frame's peaks to its sites.
///
/// ```
/// use granlat::imaging::render::{render_frames, Camera};
/// use granlat::jobs::{self, TrackOptions};
/// use granlat::scene::{Boundary, Scene};
///
/// // An 8 x 8 lattice in its (1,1)_T mode j = 2, drawn by the synthetic camera.
/// let scene = Scene::from_toml_str(
///     "name = \"t\"\n[lattice]\nsize = 8\nboundary = \"periodic\"\n\
///      [coupling]\nf_bz_hz = 1.0\nnext_nearest_ratio = 0.2\n\
///      [initial]\nmode_k_index = 2\nmode_amplitude = 0.1\n\
///      [run]\nduration = 2.0\nsample_hz = 8.0\n",
///     "t.toml",
/// )?;
/// let truth = jobs::simulate(&scene, None, &mut ())?.remove(0).outcome.trajectory;
/// let camera = Camera { pixels: 128, noise: 0.0, ..Camera::default() };
/// let frames = render_frames(&truth, truth.samples(), &camera);
/// let options = TrackOptions { boundary: Boundary::Periodic, ..TrackOptions::new(8.0) };
/// let job = jobs::track(&frames, &options)?;
/// let tracked = &job.tracked.trajectory;
/// assert_eq!((tracked.size, tracked.samples()), (8, truth.samples()));
/// // Every site found in every frame.
/// assert_eq!(job.tracked.missing, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn track(frames: &[Frame], options: &TrackOptions) -> Result<TrackJob, JobError> {
    if !(options.sample_hz.is_finite() && options.sample_hz > 0.0) {
        return Err(JobError::StrobeRate(options.sample_hz));
    }
    let tracked =
        crate::imaging::track::track(frames, options.peaks, options.boundary, options.sample_hz)?;
    let mut per_frame: Vec<Vec<[f64; 2]>> = vec![Vec::new(); frames.len()];
    for tp in &tracked.peaks {
        per_frame[tp.frame].push([tp.peak.x, tp.peak.y]);
    }
    let structure = crate::structure::frames_series(
        frames,
        &per_frame,
        tracked.lattice.spacing_px(),
        options.sample_hz,
        options.structure_points,
        // A camera's frames are open boxes (only the DEM knows its images are periodic).
        None,
    );
    Ok(TrackJob { tracked, structure })
}
