//! A DEM scene run into a folder, as `granlat dem` does it: checkpoints every
//! `checkpoint_periods` (an observer over the driver's events; resumable bit for bit),
//! the strobed height maps `frames/` with each strobe's grains above the bed `grains/`
//! (raw, git-ignored), `trace.csv`, `summary.json` ([`DemSummary`]), the final
//! `state.bin` another run may start from, and the analysis of the frames ([`analyse`]:
//! pattern.png, structure_factor.png and, with a lattice, trajectory/ (the sites measured
//! as `[dem.camera] peaks` says: by default on the grains), the other measurement beside
//! it (trajectory_camera/ or trajectory_grains/), melting.csv, the Fig. 5 figures and the
//! fit of trajectory/).
//!
//! ```no_run
//! use granlat::dem::scene::DemScene;
//! use granlat::output::dem::{pour, run_scene, Start};
//! use std::path::Path;
//!
//! let file = Path::new("models/dem_wavelength_fd40.toml");
//! let scene = DemScene::load(file).unwrap();
//! let mut sys = pour(&scene).unwrap();
//! let out = Path::new("results/dem_wavelength_fd40");
//! // The progress callback goes on (`Continue`) or stops the run (`Break`).
//! let mut go_on = |_, _| std::ops::ControlFlow::Continue(());
//! let summary = run_scene(&scene, &std::fs::read_to_string(file).unwrap(), out, &mut sys,
//!                         &Start::Poured, &mut go_on).unwrap();
//! println!("{} ns per grain-step", summary.ns_per_particle_step);
//! ```

use super::OutputError;
use crate::dem::analysis::DemAnalysis;
use crate::dem::driver::{Driver, Event};
use crate::dem::scene::DemScene;
use crate::dem::{camera, checkpoint, grain_peaks, Bed};
use crate::imaging::{self, CameraMeta, CAMERA_FILE};
use crate::io::{self, num, Csv};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod analysis;
mod from_lammps;

pub use analysis::{analyse, reanalyse};
use analysis::{grains_kept, strobe_grains_name};
pub use from_lammps::from_lammps;

/// Name of the final state a finished run leaves (another run may start from it).
pub const STATE: &str = "state.bin";

/// Name of the checkpoint file in the output directory.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// Where a failed run's last checkpoint is kept (not read by a resume).
pub const FAILED_CHECKPOINT: &str = "checkpoint.failed.bin";

/// Folder of the strobes' elevated grains (one `strobe_NNNNN.bin` per frame; raw data,
/// kept out of version control).
pub const GRAINS: &str = "grains";

/// summary.json's `units`.
pub const UNITS: &str = "box_d and wavelength_d in grain diameters d; contact_time and step in sqrt(d/g) (time_unit_s seconds); origin_s, switch_time_s, wall_s in s; ns_per_particle_step in ns; f_bz_hz in Hz, damping_rate in 1/s; trace.csv: time_s in s, plate_z_mm and com_z_mm in mm, kinetic_per_grain_mgd and the horizontal, vertical (about the centre of mass) and rotational _ke_per_grain_mgd in m g d, plate_load_per_weight (the plate's normal force over the layer's weight) dimensionless, max_overlap_d and max_plate_overlap_d in d, drive_hz (a modulated drive's instantaneous frequency) in Hz; bulk: kinetic energies in m g d, phases in degrees, com_apex_d and overlaps in d; melting.csv: time_s in s, lindemann, psi4 and missing_fraction dimensionless, xi_a in lattice constants a, xi_box_limited 1 where ξ is within the tracked block's cap (a perfect lattice's ξ) and says nothing of the order";

/// Everything a DEM run (and its analysis) writes into its folder.
pub fn files() -> Vec<&'static str> {
    let mut f = vec![
        "frames",
        GRAINS,
        CHECKPOINT,
        FAILED_CHECKPOINT,
        STATE,
        "trace.csv",
        "summary.json",
        "trajectory",
        "trajectory_camera",
        "trajectory_grains",
        "melting.csv",
        "pattern.png",
        "structure_factor.png",
    ];
    f.extend(super::simulate::FIGURES);
    f.extend(super::fit::FILES);
    f
}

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
    #[error("{}: the run was stopped at step {step}; continue it from its last checkpoint with --resume (none is written before the first checkpoint period)", path.display())]
    Stopped {
        /// The run's checkpoint path.
        path: PathBuf,
        /// The step at which it stopped.
        step: u64,
    },
    /// The integration failed (a blow-up).
    #[error("{0}")]
    Step(#[from] crate::dem::DemError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl DemRunError {
    /// The one-line message of a failed run of scene file `file`, with the command line's
    /// hint.
    pub fn message(&self, file: &Path) -> String {
        match self {
            DemRunError::NoCheckpoint { .. } => format!(
                "{self}: there is no interrupted run here to continue or end (--resume, --finish): run without them to start"
            ),
            DemRunError::BadCheckpoint { .. } => {
                format!("{self}: delete it and run without --resume")
            }
            DemRunError::Imprint(_) | DemRunError::Step(_) => {
                format!("{}: {self}", file.display())
            }
            _ => self.to_string(),
        }
    }
}

impl From<io::WriteError> for DemRunError {
    fn from(e: io::WriteError) -> Self {
        DemRunError::Output(e.into())
    }
}

/// What [`write_lammps`] writes into its folder.
pub const LAMMPS_FILES: &[&str] = &["grains.data", "in.granlat"];

/// Write a LAMMPS deck ([`crate::dem::lammps::deck`]) into `dir`: `in.granlat` and the
/// `grains.data` it reads.
pub fn write_lammps(deck: &crate::dem::lammps::Deck, dir: &Path) -> Result<(), OutputError> {
    io::write_atomic(&dir.join("grains.data"), deck.data.as_bytes())?;
    io::write_atomic(&dir.join("in.granlat"), deck.input.as_bytes())?;
    Ok(())
}

/// The imprint a run was poured with (summary.json's `imprint`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImprintRecord {
    /// Relative depth modulation a.
    pub amplitude: f64,
    /// Imprinted wavelength (grain diameters).
    pub wavelength_d: Option<f64>,
}

/// A DEM run's summary.json. Fields in alphabetical order, the order of the file;
/// fields a summary of an older version lacks read as their defaults.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct DemSummary {
    /// The analysis of the strobed frames.
    pub analysis: DemAnalysis,
    /// Box side (grain diameters).
    pub box_d: f64,
    /// The layer's bulk behaviour from the trace, averaged over the periods after the
    /// transient ([`crate::dem::bulk`]; absent for a modulated drive and in older runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<crate::dem::bulk::BulkSummary>,
    /// Contact duration t_c (√(d/g)).
    pub contact_time: f64,
    /// f* = f_d √(H/g).
    pub f_star: f64,
    /// The engine that ran the record when it is not granlat's own ("lammps": a deck
    /// exported by `--export-lammps`, read back by `--from-lammps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<String>,
    /// Drive periods added to the scene's by `granlat dem --extend`.
    pub extended_periods: f64,
    /// Strobed frames written.
    pub frames: u64,
    /// Grains.
    pub grains: u64,
    /// The imprint of the poured bed, if any.
    pub imprint: Option<ImprintRecord>,
    /// Wall time per grain and step (ns).
    pub ns_per_particle_step: f64,
    /// Start of this run's schedule (s on the state's clock; 0 for a poured bed).
    pub origin_s: f64,
    /// The scene's name.
    pub scene: String,
    /// The state the run started from, if another run's.
    pub start_from: Option<String>,
    /// Time step (√(d/g)).
    pub step: f64,
    /// Steps this run took (settling included; not those of the state it started from).
    pub steps: u64,
    /// The step count of the state it started from (absent for a poured bed, and in
    /// summaries written before this field, whose `steps` counted from the source's
    /// start; `--reanalyse` corrects those from the source run's summary).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_before: Option<u64>,
    /// Worker threads.
    pub threads: u64,
    /// √(d/g) in s.
    pub time_unit_s: f64,
    /// Units of this record and of trace.csv and melting.csv.
    #[serde(default)]
    pub units: String,
    /// Wall time (s), over all resumed parts.
    pub wall_s: f64,
}

impl DemSummary {
    /// The summary.json of the run in `dir`, None when there is none or it does not parse.
    pub fn read(dir: &Path) -> Option<DemSummary> {
        let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// The one-line report of the run.
    pub fn line(&self) -> String {
        format!(
            "{}: {} grains, {} steps in {:.1} s ({:.0} ns per grain-step, {} threads); {}",
            self.scene,
            self.grains,
            self.steps,
            self.wall_s,
            self.ns_per_particle_step,
            self.threads,
            self.analysis.note
        )
    }
}

/// The wavelength the imprint's `wavelength_from` names (a finished run's
/// `analysis.wavelength_d`), None without one.
pub fn measured_wavelength(scene: &DemScene) -> Result<Option<f64>, DemRunError> {
    let Some(from) = scene
        .dem
        .imprint
        .as_ref()
        .and_then(|i| i.wavelength_from.as_ref())
    else {
        return Ok(None);
    };
    std::fs::read_to_string(from)
        .ok()
        .and_then(|t| serde_json::from_str::<DemSummary>(&t).ok())
        .and_then(|s| s.analysis.wavelength_d)
        .filter(|l| l.is_finite() && *l >= 3.0)
        .map(Some)
        .ok_or_else(|| {
            DemRunError::Imprint(format!(
                "dem.imprint.wavelength_from {from}: no measured wavelength (analysis.wavelength_d of at least 3 d) there: run that scene first, or give dem.imprint.wavelength"
            ))
        })
}

/// The scene's poured bed (with its imprint, if any).
pub fn pour(scene: &DemScene) -> Result<Bed, DemRunError> {
    let measured = measured_wavelength(scene)?;
    scene
        .pour_with(measured)
        .map_err(|e| DemRunError::Imprint(e.to_string()))
}

/// What a checkpoint is tied to: the version and the scene's text.
fn fingerprint(scene_text: &str) -> String {
    format!("{}:{}", env!("CARGO_PKG_VERSION"), scene_text)
}

/// The driver for `start`, with `sys` restored from the checkpoint or the state it
/// names; nothing is written.
fn start_driver(
    scene: &DemScene,
    sys: &mut Bed,
    start: &Start,
    fp: &str,
    ckpt: &Path,
) -> Result<Driver, DemRunError> {
    match start {
        Start::Poured => Ok(Driver::new(scene, sys.params.dt)),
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
            let mut d = Driver::continued(scene, sys.params.dt, sys.time);
            d.steps_before = sys.steps;
            Ok(d)
        }
    }
}

/// The step count at which every DEM run fails as unstable (0: never); see
/// [`fail_at_step`].
static FAIL_AT_STEP: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Make every DEM run of [`run_scene`] fail as unstable once its bed has taken `step`
/// steps (None: never) — fault injection for the command line's tests of what a failed
/// run leaves behind (the binary sets it from `GRANLAT_TEST_DEM_FAIL_AT_STEP`).
pub fn fail_at_step(step: Option<u64>) {
    FAIL_AT_STEP.store(step.unwrap_or(0), std::sync::atomic::Ordering::Relaxed);
}

fn test_failure_step() -> Option<u64> {
    Some(FAIL_AT_STEP.load(std::sync::atomic::Ordering::Relaxed)).filter(|&s| s > 0)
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

/// Strobe `k` of the run in `out`: its height map `frame` into frames/ and the grains
/// above the bed (`elevated`, for the grain path of the analysis) into grains/.
fn write_strobe(
    out: &Path,
    k: usize,
    frame: &imaging::Frame,
    elevated: &[[f64; 3]],
) -> Result<(), DemRunError> {
    io::write_atomic(
        &out.join("frames").join(format!("frame_{k:05}.png")),
        &imaging::encode_png(frame, true),
    )?;
    io::write_atomic(
        &out.join(GRAINS).join(strobe_grains_name(k)),
        &grain_peaks::encode(elevated),
    )?;
    Ok(())
}

/// The DEM camera's frames/camera.json for `scene` (frames written by `source`).
fn camera_meta(scene: &DemScene, source: &str) -> CameraMeta {
    let mm = scene.dem.grains.diameter_mm;
    let ppd = scene.dem.camera.pixels_per_diameter;
    CameraMeta {
        full_scale_mm: Some(scene.full_scale() * mm),
        height: Some(
            match scene.dem.camera.height {
                crate::dem::camera::HeightEstimate::Column => "column",
                crate::dem::camera::HeightEstimate::Top => "top",
            }
            .into(),
        ),
        mm_per_px: Some(mm / ppd),
        sample_hz: scene.dem.plate.drive_hz / 2.0,
        scene: Some(scene.name.clone()),
        source: Some(source.into()),
        ..CameraMeta::default()
    }
}

/// Run DEM scene `scene` (whose file text is `scene_text`, which checkpoints are tied
/// to) on the poured bed `sys` into `out`, starting as `start` says; `progress(steps,
/// total)` is called after every event, and a `Break` from it stops the run
/// ([`DemRunError::Stopped`]; the checkpoint written last stays for `--resume`).
/// Nothing is written before the start is known to be good; the checkpoint is removed
/// once the run's outputs are all written.
pub fn run_scene(
    scene: &DemScene,
    scene_text: &str,
    out: &Path,
    sys: &mut Bed,
    start: &Start,
    progress: &mut dyn FnMut(u64, u64) -> std::ops::ControlFlow<()>,
) -> Result<DemSummary, DemRunError> {
    let fp = fingerprint(scene_text);
    let frames_dir = out.join("frames");
    if matches!(start, Start::Extend(_)) {
        // The whole record is analysed again at the end: a grain-path record needs the
        // grains of every strobe so far.
        grains_kept(out)?;
    }
    let ckpt = out.join(CHECKPOINT);
    let mut driver = start_driver(scene, sys, start, &fp, &ckpt)?;
    // A modulation switches on at its period of this run: a continued state's run counts
    // its periods from the driver's origin.
    if let (Some(m), Some(base)) = (&mut sys.params.modulation, scene.params().modulation) {
        m.start = base.start + driver.origin;
    }
    let grains_dir = out.join(GRAINS);
    if matches!(start, Start::Poured | Start::From(_)) {
        // A new run: no frame of an earlier run of this folder may join its record.
        for dir in [&frames_dir, &grains_dir] {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
    io::ensure_dir(&frames_dir)?;
    io::ensure_dir(&grains_dir)?;
    let tu = scene.time_unit_s();
    let ppd = scene.dem.camera.pixels_per_diameter;
    let full = scene.full_scale();
    io::write_json(
        &frames_dir.join(CAMERA_FILE),
        &camera_meta(scene, "granlat dem"),
    )?;
    let total = sys.steps + driver.steps_left(sys.params.dt, sys.time);
    let clock = Instant::now();
    let fail_at = test_failure_step();
    loop {
        let advanced = match fail_at {
            Some(n) if sys.steps >= n => {
                Err(crate::dem::DemError::Unstable(sys.time, f64::INFINITY))
            }
            _ => driver.advance(sys),
        };
        let ev = match advanced {
            Ok(ev) => ev,
            Err(e) => {
                // The integration is deterministic: resuming the checkpoint would fail
                // the same way. It is kept for inspection, under a name --resume does
                // not read.
                let _ = std::fs::rename(&ckpt, out.join(FAILED_CHECKPOINT));
                return Err(e.into());
            }
        };
        let go_on = progress(sys.steps, total);
        match ev {
            Event::Strobe(k) => write_strobe(
                out,
                k,
                &camera::map(sys, scene.dem.camera.height, ppd, full),
                &grain_peaks::elevated(sys),
            )?,
            Event::Checkpoint | Event::DriveStarts => {
                let mut d = driver.clone();
                d.wall_before += clock.elapsed().as_secs_f64();
                let state = serde_json::to_vec(&d).unwrap_or_default();
                io::write_atomic(&ckpt, &checkpoint::to_bytes(sys, &fp, &state))?;
            }
            Event::Done => break,
            Event::Trace | Event::Switch(_) | Event::Settling => {}
        }
        if go_on.is_break() {
            return Err(DemRunError::Stopped {
                path: ckpt,
                step: sys.steps,
            });
        }
    }
    let wall = driver.wall_before + clock.elapsed().as_secs_f64();
    write_trace(out, &driver.trace, &sys.params, scene)?;
    let origin_s = driver.origin * tu;
    let imprinted = scene.imprint_wavelength(measured_wavelength(scene)?);
    let analysis = analyse(scene, out, driver.strobe_time(0) * tu, origin_s)?;
    let steps = sys.steps - driver.steps_before.min(sys.steps);
    // The bulk summary over the periods after the transient (the first strobed period
    // on, counted from this run's origin).
    let period = 2.0 * std::f64::consts::PI / sys.params.omega;
    let skip = (driver.origin / period).round() as usize + scene.dem.run.strobe_start as usize;
    let bulk = sys
        .params
        .modulation
        .is_none()
        .then(|| crate::dem::bulk::summarize(&driver.trace, sys.params.omega, skip))
        .flatten();
    let summary = DemSummary {
        analysis,
        box_d: sys.params.lx,
        bulk,
        contact_time: scene.contact_time(),
        engine: None,
        extended_periods: driver.extended_periods,
        f_star: scene.f_star(),
        frames: driver.strobe_count() as u64,
        grains: sys.len() as u64,
        imprint: scene.dem.imprint.as_ref().map(|im| ImprintRecord {
            amplitude: im.amplitude,
            wavelength_d: imprinted,
        }),
        ns_per_particle_step: wall * 1e9 / (steps as f64 * sys.len() as f64),
        origin_s,
        scene: scene.name.clone(),
        // A resumed continuation still started from its source: the scene names it.
        start_from: match start {
            Start::From(src) => Some(src.display().to_string()),
            _ => scene.dem.run.start_from.clone(),
        },
        step: sys.params.dt,
        steps,
        // None for a poured bed, and for a continuation resumed from a checkpoint that
        // predates this count (its 0 is a default; `--reanalyse` corrects it).
        steps_before: (driver.steps_before > 0).then_some(driver.steps_before),
        threads: rayon::current_num_threads() as u64,
        time_unit_s: tu,
        units: UNITS.into(),
        wall_s: wall,
    };
    // The final state, for runs that continue this one (`dem.run.start_from`) and for
    // extending this one (`--extend`), with the wall time of the whole record.
    let mut done = driver.clone();
    done.wall_before = wall;
    let state = serde_json::to_vec(&done).unwrap_or_default();
    io::write_atomic(&out.join(STATE), &checkpoint::to_bytes(sys, &fp, &state))?;
    io::write_json_record(&out.join("summary.json"), &summary, TIMINGS)?;
    // The run is complete and its outputs are written: the checkpoint has nothing left
    // to resume (state.bin holds the end).
    let _ = std::fs::remove_file(&ckpt);
    Ok(summary)
}

/// trace.csv of `trace` (module docs; [`UNITS`]): times in s, heights in mm, the drive's
/// instantaneous frequency when modulated, then the agitation columns (empty in rows of a
/// record's earlier part that predates them).
pub(super) fn write_trace(
    out: &Path,
    trace: &[crate::dem::driver::TraceRow],
    params: &crate::dem::Params,
    scene: &DemScene,
) -> Result<(), DemRunError> {
    let (tu, mm) = (scene.time_unit_s(), scene.dem.grains.diameter_mm);
    // A frequency-modulated drive adds its instantaneous frequency.
    let fm = params.modulation.is_some();
    let mut columns = vec!["time_s", "plate_z_mm", "com_z_mm", "kinetic_per_grain_mgd"];
    if fm {
        columns.push("drive_hz");
    }
    // The layer's agitation ([`crate::dem::Agitation`]; empty in rows of a record's
    // earlier part that predates it).
    columns.extend(AGITATION_COLUMNS);
    let mut csv = Csv::new(&columns);
    for r in trace {
        let mut cells = vec![
            num(r.time * tu),
            num(r.plate_z * mm),
            num(r.com_z * mm),
            num(r.kinetic_per_grain),
        ];
        if fm {
            let omega = r.drive_omega.unwrap_or(params.omega);
            cells.push(num(omega / (2.0 * std::f64::consts::PI * tu)));
        }
        match r.agitation {
            Some(a) => cells.extend([
                num(a.horizontal),
                num(a.vertical),
                num(a.rotational),
                num(a.plate_load),
                num(a.max_overlap),
                num(a.max_plate_overlap),
            ]),
            None => cells.extend(std::iter::repeat_n(String::new(), AGITATION_COLUMNS.len())),
        }
        let refs: Vec<&dyn std::fmt::Display> =
            cells.iter().map(|c| c as &dyn std::fmt::Display).collect();
        csv.row(&refs);
    }
    csv.write(&out.join("trace.csv"))?;
    Ok(())
}

/// trace.csv's columns of the layer's agitation ([`crate::dem::Agitation`]).
const AGITATION_COLUMNS: [&str; 6] = [
    "horizontal_ke_per_grain_mgd",
    "vertical_ke_per_grain_mgd",
    "rotational_ke_per_grain_mgd",
    "plate_load_per_weight",
    "max_overlap_d",
    "max_plate_overlap_d",
];

/// The keys of summary.json that time a run rather than describe it: a re-run whose
/// summary differs only in them leaves the file as it was ([`io::write_json_record`]).
const TIMINGS: &[&str] = &["wall_s", "ns_per_particle_step", "threads"];
