//! Where a DEM run starts and the rules for starting it, for every front end: the
//! [`Start`] asked for, the folder's claim and the interrupted run it must not discard
//! unasked ([`claim_run`]), the driver restored from a checkpoint or a saved state, and
//! why a run could not start or finish ([`DemRunError`], with its
//! [`Remedy`](crate::remedy::Remedy)).

use super::{CHECKPOINT, STATE};
use crate::dem::driver::Driver;
use crate::dem::scene::DemScene;
use crate::dem::{checkpoint, Bed};
use crate::io;
use crate::output::OutputError;
use crate::remedy::{Remedied, Remedy, Words};
use std::path::{Path, PathBuf};

/// Where a run starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// From the scene's poured bed (settling first).
    Poured,
    /// From the output directory's checkpoint.
    Resume,
    /// From the output directory's checkpoint, ending there: the outputs of a finished
    /// run that stopped at the checkpoint (its summary records the periods run). For a
    /// run that would not finish in time: what it strobed so far is analysed as a whole.
    Finish,
    /// From another run's saved state, with this scene's schedule after it.
    From(PathBuf),
    /// From the output directory's finished run (its state.bin), that many drive periods
    /// more: the record grows as if the run had been that much longer.
    Extend(f64),
}

impl Start {
    /// The start a run asks for — `extend` N periods, `finish` or `resume` the folder's
    /// checkpoint, `start_from` another run's state (callers give at most one) — or else
    /// the scene's `dem.run.start_from`, or else its poured bed.
    pub fn asked(
        scene: &DemScene,
        extend: Option<f64>,
        finish: bool,
        resume: bool,
        start_from: Option<PathBuf>,
    ) -> Start {
        if let Some(n) = extend {
            Start::Extend(n)
        } else if finish {
            Start::Finish
        } else if resume {
            Start::Resume
        } else if let Some(f) =
            start_from.or_else(|| scene.dem.run.start_from.clone().map(PathBuf::from))
        {
            Start::From(f)
        } else {
            Start::Poured
        }
    }

    /// Whether this start would run over the interrupted run whose checkpoint is in `out`
    /// (it neither resumes nor finishes it).
    pub fn discards_checkpoint(&self, out: &Path) -> bool {
        out.join(CHECKPOINT).exists()
            && matches!(self, Start::Poured | Start::From(_) | Start::Extend(_))
    }
}

/// Why a DEM run could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum DemRunError {
    /// There is no finished run to extend.
    #[error("{}: no finished run of this scene here to extend ({source}): run the scene first, or check out the results that hold its state.bin", path.display())]
    NoState {
        /// The state's path.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// There is no checkpoint to resume from.
    #[error("{}: {source}", path.display())]
    NoCheckpoint {
        /// The checkpoint's path.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The checkpoint belongs to another scene or is damaged.
    #[error("{}: {reason}", path.display())]
    BadCheckpoint {
        /// The checkpoint's path.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The checkpoint's own data is fine but the run's schedule in it cannot be read.
    #[error("{}: damaged runner state ({reason})", path.display())]
    DamagedRunner {
        /// The checkpoint's (or state's) path.
        path: PathBuf,
        /// The decoder's reason.
        reason: String,
    },
    /// The state to start from cannot be read.
    #[error("start from {}: {source}: run the source scene first (a finished run leaves {STATE}) or point at a checkpoint.bin", path.display())]
    NoSource {
        /// The state's path.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The state to start from is of another box, grain set or contact law, or damaged.
    #[error("start from {}: {reason}: start from a run of the same box, grains and contact laws", path.display())]
    Mismatch {
        /// The state's path.
        path: PathBuf,
        /// What does not match.
        reason: String,
    },
    /// The scene's imprint names a run without a measured wavelength.
    #[error("{0}")]
    Imprint(String),
    /// A reanalysis would lose the grain path: the run's grains/ are not here.
    #[error("{}: not in this folder and the run's grain-path trajectory/ does not cover the strobes missing there (each strobe's grains are git-ignored), so a new analysis would replace the grain-path trajectory/ with the camera's: restore trajectory/ from the repository, rerun the scene, or reanalyse or extend it where it ran", path.display())]
    NoGrains {
        /// The missing folder.
        path: PathBuf,
    },
    /// The caller stopped the run (its progress callback said so): the outputs of a
    /// finished run are not written; the last periodic checkpoint, if any, continues it.
    #[error("{}: the run was stopped at step {step} (no checkpoint is written before the first checkpoint period)", path.display())]
    Stopped {
        /// The run's checkpoint path.
        path: PathBuf,
        /// The step at which it stopped.
        step: u64,
    },
    /// The folder holds an interrupted run that this start would run over.
    #[error("{}: an interrupted run of this folder can be continued", path.display())]
    Interrupted {
        /// Its checkpoint.
        path: PathBuf,
    },
    /// The run's outputs cannot be claimed.
    #[error(transparent)]
    Claim(#[from] io::claim::ClaimError),
    /// The integration failed (a blow-up).
    #[error("{0}")]
    Step(#[from] crate::dem::DemError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl DemRunError {
    /// The one-line message of a failed run of scene file `file`, with its remedy in the
    /// words `words` gives (the command line's flags, the Python keywords).
    pub fn message(&self, file: &Path, words: &Words) -> String {
        match self {
            DemRunError::Imprint(_) | DemRunError::Step(_) => {
                format!("{}: {}", file.display(), self.said(words))
            }
            _ => self.said(words),
        }
    }
}

impl Remedied for DemRunError {
    fn remedy(&self) -> Option<Remedy> {
        match self {
            DemRunError::NoCheckpoint { .. } => Some(Remedy::StartAfresh),
            DemRunError::BadCheckpoint { .. } => Some(Remedy::DeleteAndStartAfresh),
            DemRunError::Interrupted { .. } => Some(Remedy::ContinueEndOrRestart),
            DemRunError::Stopped { .. } => Some(Remedy::Continue),
            DemRunError::Claim(e) => e.remedy(),
            DemRunError::Output(e) => e.remedy(),
            _ => None,
        }
    }

    fn options(&self) -> Vec<&'static str> {
        match self {
            DemRunError::Output(e) => e.options(),
            _ => Vec::new(),
        }
    }
}

/// The start rules of a run of the scene file `file` into `out`, the same for every
/// front end: an interrupted run's checkpoint there is not run over unless `overwrite`
/// ([`DemRunError::Interrupted`]), then the run's outputs are claimed
/// ([`io::claim::claim`]). Nothing is written.
pub fn claim_run(
    file: &Path,
    out: &Path,
    start: &Start,
    overwrite: bool,
) -> Result<(), DemRunError> {
    if start.discards_checkpoint(out) && !overwrite {
        return Err(DemRunError::Interrupted {
            path: out.join(CHECKPOINT),
        });
    }
    Ok(io::claim::claim(
        out,
        &super::files(),
        "dem",
        file,
        overwrite,
    )?)
}

impl From<io::WriteError> for DemRunError {
    fn from(e: io::WriteError) -> Self {
        DemRunError::Output(e.into())
    }
}

/// What a checkpoint is tied to: the version and the scene's text.
pub(super) fn fingerprint(scene_text: &str) -> String {
    format!("{}:{}", env!("CARGO_PKG_VERSION"), scene_text)
}

/// The driver for `start`, with `sys` restored from the checkpoint or the state it
/// names; nothing is written.
pub(super) fn start_driver(
    scene: &DemScene,
    sys: &mut Bed,
    start: &Start,
    fp: &str,
    ckpt: &Path,
) -> Result<Driver, DemRunError> {
    match start {
        Start::Poured => Ok(Driver::new(&scene.timetable(sys.params.dt))),
        Start::Extend(periods) => {
            let path = ckpt.with_file_name(STATE);
            let bytes = std::fs::read(&path).map_err(|source| DemRunError::NoState {
                path: path.clone(),
                source,
            })?;
            let mut d = restored(sys, &bytes, fp, &path)?;
            d.extend(*periods);
            Ok(d)
        }
        Start::Resume | Start::Finish => {
            let bytes = std::fs::read(ckpt).map_err(|source| DemRunError::NoCheckpoint {
                path: ckpt.into(),
                source,
            })?;
            let mut d = restored(sys, &bytes, fp, ckpt)?;
            if *start == Start::Finish {
                // Half a step on: the strobe count is then robust to rounding when a
                // strobe falls on the checkpoint (taken already).
                d.end = d.end.min(sys.time + 0.5 * sys.params.dt);
            }
            Ok(d)
        }
        Start::From(src) => {
            let bytes = std::fs::read(src).map_err(|source| DemRunError::NoSource {
                path: src.clone(),
                source,
            })?;
            checkpoint::continue_from(sys, &bytes).map_err(|e| DemRunError::Mismatch {
                path: src.clone(),
                reason: e.to_string(),
            })?;
            let mut d = Driver::continued(&scene.timetable(sys.params.dt), sys.params.dt, sys.time);
            d.steps_before = sys.steps;
            Ok(d)
        }
    }
}

/// The bed and the schedule of a saved state or checkpoint (`bytes`, read from `path`)
/// of the scene whose fingerprint is `fp`, restored into `sys`.
fn restored(sys: &mut Bed, bytes: &[u8], fp: &str, path: &Path) -> Result<Driver, DemRunError> {
    let state = checkpoint::restore(sys, bytes, fp).map_err(|e| DemRunError::BadCheckpoint {
        path: path.into(),
        reason: e.to_string(),
    })?;
    serde_json::from_slice(&state).map_err(|e| DemRunError::DamagedRunner {
        path: path.into(),
        reason: e.to_string(),
    })
}
