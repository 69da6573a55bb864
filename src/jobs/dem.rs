//! The DEM's jobs without their files: a scene's bed poured ([`DemScene::pour`]),
//! driven event by event ([`Driver::advance`]: trace rows, strobes, the friction switch,
//! checkpoints, the end) or to its end by [`run`], which tells an [`Observer`] each
//! strobe and checkpoint; its strobe frames analysed ([`analyse_frames`]) and judged
//! ([`judge`]). The observer that writes a run's folder — frames, checkpoints,
//! snapshots, figures — is `crate::output::dem::run_scene`'s (feature `plot`).
//!
//! ```
//! use granlat::jobs::dem::{DemScene, Driver, Event};
//!
//! // 2 d of 1 mm grains in a 5 d box on a plate at Γ = 2.5, f_d = 20 Hz, one period.
//! let scene = DemScene::from_toml_str(
//!     "name = \"tiny\"\n\
//!      [dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.3\n\
//!      [dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.3\n\
//!      [dem.layer]\ndepth = 2.0\nbox = 5.0\n\
//!      [dem.run]\nperiods = 1\nsettle = 1.0\nstrobe_start = 0\n",
//!     "tiny.toml",
//! )?;
//! let mut bed = scene.pour()?;
//! let mut driver = Driver::new(&scene.timetable(bed.params.dt));
//! let mut strobes = 0;
//! loop {
//!     match driver.advance(&mut bed)? {
//!         Event::Strobe(_) => strobes += 1,
//!         Event::Done => break,
//!         _ => {}
//!     }
//! }
//! // One strobe every two drive periods, the first at period 0; the trace samples the
//! // period at both ends.
//! assert_eq!(strobes, 1);
//! assert_eq!(driver.trace.len(), scene.dem.run.trace_per_period + 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use crate::dem::analysis::{analyse_frames, DemAnalysis, FrameAnalysis};
pub use crate::dem::driver::{Driver, Event, TraceRow};
pub use crate::dem::engine::Engine;
pub use crate::dem::scene::DemScene;
pub use crate::dem::verdict::{judge, Series, Status};
pub use crate::dem::{Bed, DemError};
use std::ops::ControlFlow;
use std::time::Instant;

/// What a DEM run ([`run`]) tells its caller as it goes. The folder writer of `granlat
/// dem` is one; an error it returns ends the run with that error.
pub trait Observer<E: Engine = Bed> {
    /// Its error: a write that failed, or the integration's ([`DemError`]).
    type Error: From<DemError>;

    /// Strobe `k` fires: `bed` is the state the camera sees.
    fn strobe(&mut self, k: usize, bed: &E) -> Result<(), Self::Error>;

    /// A checkpoint is due: `bed` and the schedule `driver` (whose `wall_before` holds
    /// the wall time of the whole record so far) continue the run.
    fn checkpoint(&mut self, bed: &E, driver: &Driver) -> Result<(), Self::Error>;

    /// After each event: the steps the bed has taken and the run's total;
    /// `ControlFlow::Break` stops the run ([`Ended::Stopped`]).
    fn progress(&mut self, _steps: u64, _total: u64) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    /// The integration failed; called before the error is returned.
    fn failed(&mut self) {}

    /// Fault injection for tests of what a failed run leaves: the bed's step count at
    /// which the run fails as unstable (None: never).
    fn fail_at_step(&self) -> Option<u64> {
        None
    }
}

/// How a [`run`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ended {
    /// The schedule's end: the wall time of the whole record (s, the driver's
    /// `wall_before` and this run's).
    Done {
        /// Wall time (s).
        wall_s: f64,
    },
    /// The observer stopped it at this step of the bed.
    Stopped {
        /// The bed's step count.
        step: u64,
    },
}

/// Drive `bed` (any [`Engine`]) by `driver` to the schedule's end, telling `observer` every strobe and
/// checkpoint (the drive's start is checkpointed too) and the progress after each event.
/// Does no I/O itself: what is kept is the observer's.
pub fn run<E: Engine, O: Observer<E>>(
    bed: &mut E,
    driver: &mut Driver,
    observer: &mut O,
) -> Result<Ended, O::Error> {
    let total = bed.steps() + driver.steps_left(bed.params().dt, bed.time());
    let clock = Instant::now();
    let fail_at = observer.fail_at_step();
    loop {
        let advanced = match fail_at {
            Some(n) if bed.steps() >= n => Err(DemError::Unstable(bed.time(), f64::INFINITY)),
            _ => driver.advance(bed),
        };
        let ev = match advanced {
            Ok(ev) => ev,
            Err(e) => {
                observer.failed();
                return Err(e.into());
            }
        };
        let go_on = observer.progress(bed.steps(), total);
        match ev {
            Event::Strobe(k) => observer.strobe(k, bed)?,
            Event::Checkpoint | Event::DriveStarts => {
                let mut d = driver.clone();
                d.wall_before += clock.elapsed().as_secs_f64();
                observer.checkpoint(bed, &d)?;
            }
            Event::Done => break,
            Event::Trace | Event::Switch(_) | Event::Settling => {}
        }
        if go_on.is_break() {
            return Ok(Ended::Stopped { step: bed.steps() });
        }
    }
    driver.wall_before += clock.elapsed().as_secs_f64();
    Ok(Ended::Done {
        wall_s: driver.wall_before,
    })
}
