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
//!                         &Start::Poured, &mut go_on, None).unwrap(); // None: no fault injected
//! println!("{} ns per grain-step", summary.ns_per_particle_step);
//! ```

use super::OutputError;
use crate::dem::analysis::DemAnalysis;
use crate::dem::driver::Driver;
use crate::dem::scene::DemScene;
use crate::dem::{camera, checkpoint, grain_peaks, Bed};
use crate::imaging::{self, CameraMeta, CAMERA_FILE};
use crate::io::{self, num, Csv};
use crate::jobs::dem::Ended;
use std::path::Path;

mod analysis;
mod from_lammps;
mod start;

pub use analysis::{analyse, reanalyse};
use analysis::{grains_kept, strobe_grains_name};
pub use from_lammps::from_lammps;
pub use start::{claim_run, DemRunError, Start};
use start::{fingerprint, start_driver};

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
/// ([`DemRunError::Stopped`]; the checkpoint written last stays to resume from);
/// `fail_at_step` (tests of what a failed run leaves; None otherwise) makes the run fail
/// as unstable at that step. The loop is [`crate::jobs::dem::run`]'s; this is its
/// observer, writing the folder. Nothing is written before the start is known to be
/// good; the checkpoint is removed once the run's outputs are all written.
pub fn run_scene(
    scene: &DemScene,
    scene_text: &str,
    out: &Path,
    sys: &mut Bed,
    start: &Start,
    progress: &mut dyn FnMut(u64, u64) -> std::ops::ControlFlow<()>,
    fail_at_step: Option<u64>,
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
    let mut folder = Folder {
        scene,
        out,
        ckpt: &ckpt,
        fp: &fp,
        frame: (ppd, full),
        progress,
        fail_at_step,
    };
    let wall = match crate::jobs::dem::run(sys, &mut driver, &mut folder)? {
        Ended::Done { wall_s } => wall_s,
        Ended::Stopped { step } => return Err(DemRunError::Stopped { path: ckpt, step }),
    };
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
    let state = serde_json::to_vec(&driver).unwrap_or_default();
    io::write_atomic(&out.join(STATE), &checkpoint::to_bytes(sys, &fp, &state))?;
    io::write_json_record(&out.join("summary.json"), &summary, TIMINGS)?;
    // The run is complete and its outputs are written: the checkpoint has nothing left
    // to resume (state.bin holds the end).
    let _ = std::fs::remove_file(&ckpt);
    Ok(summary)
}

/// The observer of a run into its folder ([`run_scene`]): strobes into frames/ and
/// grains/, checkpoints into checkpoint.bin, a failure's checkpoint kept aside.
struct Folder<'a> {
    scene: &'a DemScene,
    out: &'a Path,
    ckpt: &'a Path,
    fp: &'a str,
    /// The camera's pixels per diameter and full scale.
    frame: (f64, f64),
    progress: &'a mut dyn FnMut(u64, u64) -> std::ops::ControlFlow<()>,
    fail_at_step: Option<u64>,
}

impl crate::jobs::dem::Observer for Folder<'_> {
    type Error = DemRunError;

    fn strobe(&mut self, k: usize, bed: &Bed) -> Result<(), DemRunError> {
        let (ppd, full) = self.frame;
        let map = camera::map(bed, self.scene.dem.camera.height, ppd, full);
        write_strobe(self.out, k, &map, &grain_peaks::elevated(bed))
    }

    fn checkpoint(&mut self, bed: &Bed, driver: &Driver) -> Result<(), DemRunError> {
        let state = serde_json::to_vec(driver).unwrap_or_default();
        io::write_atomic(self.ckpt, &checkpoint::to_bytes(bed, self.fp, &state))?;
        Ok(())
    }

    fn progress(&mut self, steps: u64, total: u64) -> std::ops::ControlFlow<()> {
        (self.progress)(steps, total)
    }

    fn failed(&mut self) {
        // The integration is deterministic: resuming the checkpoint would fail the same
        // way. It is kept for inspection, under a name a resumed run does not read.
        let _ = std::fs::rename(self.ckpt, self.out.join(FAILED_CHECKPOINT));
    }

    fn fail_at_step(&self) -> Option<u64> {
        self.fail_at_step
    }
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
