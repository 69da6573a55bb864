//! The DEM's jobs without their files: a scene's bed poured ([`DemScene::pour`]),
//! driven event by event ([`Driver::advance`]: trace rows, strobes, the friction switch,
//! checkpoints, the end), its strobe frames analysed ([`analyse_frames`]) and judged
//! ([`judge`]). The checkpointed run into a folder, with its snapshots and figures, is
//! `crate::output::dem::run_scene` (feature `plot`).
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
//! let mut driver = Driver::new(&scene, bed.params.dt);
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
pub use crate::dem::scene::DemScene;
pub use crate::dem::verdict::{judge, Series, Status};
pub use crate::dem::{Bed, DemError};
