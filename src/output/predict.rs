//! The files of `granlat predict`: prediction.json ([`Prediction`]), prediction.png/svg
//! (every mode's growth under the drive, the dominant one's band) and, given a DEM scene,
//! the scene that checks the prediction (the base scene with the drive's modulation keys).

use super::OutputError;
use crate::io;
use crate::jobs::predict::FitNumbers;
use crate::jobs::{Depth, FittedLattice, FmDrive, Prediction, PredictionJob};
use std::path::{Path, PathBuf};

/// The files [`write()`] writes (prediction_scene.toml with a DEM scene given).
pub const FILES: &[&str] = &[
    "prediction.json",
    "prediction.png",
    "prediction.svg",
    "prediction_scene.toml",
];

/// The folder a fit.json is in.
pub fn folder(file: &Path) -> PathBuf {
    file.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map_or(PathBuf::from("."), Path::to_path_buf)
}

/// Read the fit at `path` (a fit.json, or the folder holding it) and the lattice it is of
/// (from the fitted record's trajectory/ beside it): the file, its record, the lattice.
pub fn read_fit(path: &Path) -> Result<(PathBuf, FitNumbers, FittedLattice), OutputError> {
    let file = if path.is_dir() {
        path.join("fit.json")
    } else {
        path.to_path_buf()
    };
    let fail = |e: String| OutputError::Input(format!("{}: {e}", file.display()));
    let text = std::fs::read_to_string(&file).map_err(|e| fail(e.to_string()))?;
    let record: FitNumbers = serde_json::from_str(&text)
        .map_err(|e| fail(format!("not a fit.json of `granlat fit` ({e})")))?;
    // The lattice: fit.json's own record of it, else (older fits) the trajectory/
    // beside it.
    let given = record.size.zip(
        record
            .boundary
            .as_deref()
            .and_then(|b| b.parse::<crate::lattice::Boundary>().ok()),
    );
    let (size, boundary) = match given {
        Some(l) => l,
        None => {
            let traj = crate::trajectory::Trajectory::read(&folder(&file).join("trajectory"))
                .map_err(|e| {
                    fail(format!(
                        "the fitted record's trajectory/ gives its lattice (this fit.json names none): {e}"
                    ))
                })?;
            (traj.size, traj.boundary)
        }
    };
    let fit = FittedLattice::from_fit(&record, size, boundary).map_err(|e| fail(e.to_string()))?;
    Ok((file, record, fit))
}

/// Write prediction `job` of `name` (and the DEM scene that checks it, if given) into
/// `out`; returns the line that says what it predicts.
pub fn write(
    name: &str,
    job: &PredictionJob,
    scene: Option<&str>,
    out: &Path,
) -> Result<String, OutputError> {
    let p: &Prediction = &job.record;
    let title = format!(
        "{name}: the fitted lattice under f_mr = {} Hz, h = {}",
        io::num(p.rate_hz),
        io::sig(p.depth, 3)
    );
    super::write_figure(
        out,
        "prediction",
        crate::plot::prediction::SIZE,
        |r| crate::plot::prediction::draw(r, &job.analysis, p, &title),
        |r| crate::plot::prediction::draw(r, &job.analysis, p, &title),
    )?;
    io::write_json(&out.join("prediction.json"), p)?;
    if let Some(s) = scene {
        io::write_atomic(&out.join("prediction_scene.toml"), s.as_bytes())?;
    }
    let (f, g) = (p.frequency_hz, p.growth_rate);
    Ok(format!(
        "predicted: the {} mode at {:.4} Hz (1σ {:.4} … {:.4}) responds at {:.4} Hz and grows at {:.4} (1σ {:.4} … {:.4}) 1/s; threshold depth {}; melting {} -> {}",
        p.dominant.branch,
        f.value,
        f.low,
        f.high,
        p.response_frequency_hz.value,
        g.value,
        g.low,
        g.high,
        p.threshold_depth
            .map_or("none below 1".into(), |b| format!("{:.4}", b.value)),
        p.melting_time_s.map_or("not predicted".into(), |b| format!(
            "at {:.1} s (1σ {:.1} … {:.1})",
            b.value, b.low, b.high
        )),
        out.display()
    ))
}

/// The DEM scene that checks the prediction: the scene in `base_file` (e.g. an
/// annealed quiescent run's) with `[dem.plate]`'s modulation keys set to `drive`'s rate and
/// span, switched on at `start_period`; refused when the drive has no span (a depth given
/// directly has no DEM equivalent without the sensitivity S).
pub fn checking_scene(
    base_file: &Path,
    drive: &FmDrive,
    start_period: f64,
) -> Result<String, OutputError> {
    let base = std::fs::read_to_string(base_file)
        .map_err(|e| OutputError::Input(format!("{}: {e}", base_file.display())))?;
    let Depth::Span { span_hz, .. } = drive.depth else {
        return Err(OutputError::Options {
            message:
                "a DEM scene needs the drive's span f_ms: give span_hz and sensitivity, not depth"
                    .into(),
            options: vec!["span_hz", "sensitivity", "depth"],
        });
    };
    let mut table: toml::Table = toml::from_str(&base).map_err(|e| {
        OutputError::Input(format!("the DEM scene does not parse: {}", e.message()))
    })?;
    let plate = table
        .get_mut("dem")
        .and_then(|d| d.get_mut("plate"))
        .and_then(|p| p.as_table_mut())
        .ok_or_else(|| OutputError::Input("the DEM scene has no [dem.plate] table".into()))?;
    plate.insert(
        "modulation_rate_hz".into(),
        toml::Value::Float(drive.rate_hz),
    );
    plate.insert("modulation_span_hz".into(), toml::Value::Float(span_hz));
    plate.insert(
        "modulation_start_period".into(),
        toml::Value::Float(start_period),
    );
    let text = toml::to_string(&table).map_err(|e| OutputError::Input(e.to_string()))?;
    crate::dem::scene::DemScene::from_toml_str(&text, "prediction_scene.toml")
        .map_err(|e| OutputError::Input(e.to_string()))?;
    Ok(format!(
        "# The DEM scene that checks a prediction of `granlat predict` (prediction.json):\n# the base scene with its drive modulated at f_mr = {} Hz, f_ms = {} Hz from period {}.\n{text}",
        io::num(drive.rate_hz),
        io::num(span_hz),
        io::num(start_period)
    ))
}
