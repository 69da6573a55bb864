//! The files of the camera round trip ([`crate::roundtrip`]): roundtrip.csv (one row
//! per record length and source), roundtrip.png (errors against record length), fit.png
//! (the whole camera record), frame_00000.png and roundtrip.json ([`RoundtripRecord`]).

use super::OutputError;
use crate::io::{self, num, Csv};
use crate::roundtrip::Roundtrip;
use std::path::Path;

/// The true values of the simulated lattice.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Truth {
    /// True damping rate (s⁻¹).
    pub damping_rate: f64,
    /// True f_BZ (Hz).
    pub f_bz_hz: f64,
    /// True k2/k1.
    pub next_nearest_ratio: f64,
}

/// The camera that drew the frames.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraRecord {
    /// Blob radius (a).
    pub blob_a: f64,
    /// Noise level.
    pub noise: f64,
    /// Frame side (px).
    pub pixels: usize,
    /// Lattice constant the tracker found (px).
    pub spacing_px: f64,
}

/// roundtrip.json; the fit of the whole camera record (null when it failed). Fields in
/// alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoundtripRecord {
    /// The camera.
    pub camera: CameraRecord,
    /// Fitted damping rate (s⁻¹).
    pub damping_rate: Option<f64>,
    /// Its standard error.
    pub damping_rate_stderr: Option<f64>,
    /// Fitted f_BZ (Hz).
    pub f_bz_hz: Option<f64>,
    /// Its standard error.
    pub f_bz_stderr_hz: Option<f64>,
    /// Frames of the whole record.
    pub frames: usize,
    /// k1/m (s⁻²) from every resolved mode of the whole camera record.
    pub k1_over_m: Option<f64>,
    /// Its standard error.
    pub k1_over_m_stderr: Option<f64>,
    /// Site-frames without a peak.
    pub missing_site_frames: usize,
    /// k2/k1 from the whole camera record, null without support.
    pub next_nearest_ratio: Option<f64>,
    /// k2/k1 from the true trajectory (no camera), null without support.
    pub next_nearest_ratio_direct: Option<f64>,
    /// Its standard error.
    pub next_nearest_ratio_direct_stderr: Option<f64>,
    /// Its standard error.
    pub next_nearest_ratio_stderr: Option<f64>,
    /// The scene.
    pub scene: String,
    /// Peaks linked to no site.
    pub spurious_peaks: usize,
    /// The truth.
    pub truth: Truth,
}

/// The files [`write()`] writes.
pub const FILES: &[&str] = &[
    "roundtrip.csv",
    "roundtrip.png",
    "roundtrip.json",
    "frame_00000.png",
    "fit.png",
];

/// Write round trip `rt` of scene `name` into `out`; returns the one-line report.
pub fn write(name: &str, rt: &Roundtrip, out: &Path) -> Result<String, OutputError> {
    let (truth_f, truth_g) = (rt.truth_f, rt.truth_g);
    let mut csv = Csv::new(&[
        "frames",
        "record_s",
        "source",
        "f_bz_hz",
        "f_bz_stderr_hz",
        "f_bz_rel_error",
        "damping_rate",
        "damping_stderr",
        "damping_rel_error",
        "f_bz_equipartition_hz",
        "estimators_disagree",
    ]);
    for row in &rt.rows {
        for (source, r) in [("camera", &row.camera), ("direct", &row.direct)] {
            if let Ok(r) = r {
                csv.row(&[
                    &row.frames,
                    &num(row.frames as f64 / rt.sample_hz),
                    &source,
                    &num(r.f_bz.value),
                    &num(r.f_bz.stderr),
                    &num((r.f_bz.value - truth_f) / truth_f),
                    &num(r.damping.value),
                    &num(r.damping.stderr),
                    &num((r.damping.value - truth_g) / truth_g),
                    &num(r.f_bz_equipartition.value),
                    &r.disagree,
                ]);
            }
        }
    }
    io::ensure_dir(out)?;
    csv.write(&out.join("roundtrip.csv"))?;
    let title = format!("{name}: camera round trip (truth f_BZ = {truth_f} Hz, γ = {truth_g} 1/s)");
    let rows = &rt.rows;
    let fig = crate::plot::render(
        "roundtrip.png",
        crate::plot::roundtrip::SIZE,
        |r| crate::plot::roundtrip::draw(r, rows, truth_f, truth_g, rt.sample_hz, &title),
        |r| crate::plot::roundtrip::draw(r, rows, truth_f, truth_g, rt.sample_hz, &title),
    )?;
    io::write_atomic(&out.join("roundtrip.png"), &fig.png)?;
    io::write_atomic(
        &out.join("frame_00000.png"),
        &crate::imaging::encode_png(&rt.first_frame, true),
    )?;
    let full_fit = rows.last().map(|r| r.camera.as_ref());
    let full = full_fit.and_then(|r| r.ok());
    if let Some(full) = full {
        let t = format!("{name}: fitted from {} camera frames", rt.samples);
        let fig = crate::plot::render(
            "fit.png",
            crate::plot::fit::SIZE,
            |d| crate::plot::fit::draw(d, full, rt.size, &t),
            |d| crate::plot::fit::draw(d, full, rt.size, &t),
        )?;
        io::write_atomic(&out.join("fit.png"), &fig.png)?;
    }
    let record = RoundtripRecord {
        camera: CameraRecord {
            blob_a: rt.camera.blob,
            noise: rt.camera.noise,
            pixels: rt.camera.pixels,
            spacing_px: rt.spacing_px,
        },
        damping_rate: full.map(|r| r.damping.value),
        damping_rate_stderr: full.map(|r| r.damping.stderr),
        f_bz_hz: full.map(|r| r.f_bz.value),
        f_bz_stderr_hz: full.map(|r| r.f_bz.stderr),
        frames: rt.samples,
        missing_site_frames: rt.missing,
        scene: name.into(),
        spurious_peaks: rt.spurious,
        k1_over_m: rt.springs_camera.as_ref().ok().map(|s| s.k1_over_m.value),
        k1_over_m_stderr: rt.springs_camera.as_ref().ok().map(|s| s.k1_over_m.stderr),
        next_nearest_ratio: ratio(&rt.springs_camera).map(|e| e.value),
        next_nearest_ratio_stderr: ratio(&rt.springs_camera).map(|e| e.stderr),
        next_nearest_ratio_direct: ratio(&rt.springs_direct).map(|e| e.value),
        next_nearest_ratio_direct_stderr: ratio(&rt.springs_direct).map(|e| e.stderr),
        truth: Truth {
            damping_rate: truth_g,
            f_bz_hz: truth_f,
            next_nearest_ratio: rt.truth_ratio,
        },
    };
    io::write_json(&out.join("roundtrip.json"), &record)?;
    let springs = match ratio(&rt.springs_camera) {
        Some(e) => format!(
            "; k2/k1 {:.4} ± {:.4} (truth {})",
            e.value, e.stderr, rt.truth_ratio
        ),
        None => "; k2/k1 not resolved".into(),
    };
    Ok(match full_fit {
        Some(Ok(r)) => format!(
            "camera round trip: f_BZ {:.4} ± {:.4} Hz (truth {truth_f}), γ {:.4} ± {:.4} 1/s (truth {truth_g}) from {} frames{springs}",
            r.f_bz.value, r.f_bz.stderr, r.damping.value, r.damping.stderr, rt.samples
        ),
        Some(Err(why)) => format!("camera round trip: the full record of {} camera frames could not be fitted: {why}", rt.samples),
        None => "camera round trip: no record was fitted".into(),
    })
}

/// The k2/k1 estimate of a springs fit, if it gave one.
fn ratio(s: &Result<crate::fit::SpringFit, crate::fit::FitError>) -> Option<crate::fit::Estimate> {
    s.as_ref().ok().and_then(|s| s.ratio)
}
