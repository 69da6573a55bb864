//! The files of `granlat spectrum`: kf_power.csv (`k_index,k,frequency_hz,power`) and
//! kf_power.png (the (1,1)_T (k, f) power with the fitted dispersion), and one
//! power_map_F.FFFHz.png per frequency (|Ĩ(k_x, k_y, f)| with the Bragg positions).

use super::OutputError;
use crate::imaging::Frame;
use crate::io::{self, num, Csv};
use crate::spectral::Taper;
use crate::spectral::{image_power_maps, kf_power_11t};
use crate::trajectory::Trajectory;
use std::path::Path;

/// The files [`write()`] writes.
pub const FILES: &[&str] = &["kf_power.csv", "kf_power.png", "power_map_*.png"];

/// Write the spectra of `traj` and of `frames` (lattice constant `a_px` pixels) into
/// `out`, power maps at `freqs` (Hz; default 0.5 and 0.95 f_BZ of the fit, else f_s/4);
/// returns the power maps' file names (earlier power maps at other frequencies are
/// removed).
pub fn write(
    traj: &Trajectory,
    frames: &[Frame],
    a_px: f64,
    freqs: &[f64],
    taper: Taper,
    out: &Path,
) -> Result<Vec<String>, OutputError> {
    let (fs, n, t) = (traj.sample_hz, traj.size, traj.samples());
    if let Some(f) = freqs.iter().find(|f| !(0.0..=0.5 * fs).contains(*f)) {
        return Err(OutputError::Options {
            message: format!(
                "frequencies {} Hz is outside 0 ..= {} Hz, the Nyquist frequency of {} Hz sampling: give power-map frequencies in that range",
                num(*f),
                num(0.5 * fs),
                num(fs)
            ),
            options: vec!["frequencies"],
        });
    }
    let kf = kf_power_11t(traj, taper).map_err(|e| OutputError::Input(e.to_string()))?;
    if kf.power.iter().flatten().all(|p| *p == 0.0) {
        return Err(OutputError::Input(
            "the trajectory holds no motion (every (1,1)_T power is 0): there is no spectrum to draw; record a moving lattice (an initial mode, a bath or forcing)".into(),
        ));
    }
    // The curve over the power: the fit's f_BZ, else the one the record was made with,
    // labelled as such.
    let f_bz = crate::fit::fit(traj)
        .ok()
        .map(|r| (r.f_bz.value, "fitted"))
        .or_else(|| {
            let f = traj.extra.get("f_bz_hz").and_then(|v| v.as_f64())?;
            Some((f, "the scene's"))
        });
    io::ensure_dir(out)?;
    let mut csv = Csv::new(&["k_index", "k", "frequency_hz", "power"]);
    for (j, row) in kf.power.iter().enumerate() {
        let k = crate::modes::path::k_11t(j, n, traj.spacing);
        for (m, p) in row.iter().enumerate() {
            csv.row(&[&j, &num(k), &num(kf.frequencies_hz[m]), &num(*p)]);
        }
    }
    csv.write(&out.join("kf_power.csv"))?;
    let title = format!("(1,1)_T power ({}), {t} samples at {fs} Hz", taper.name());
    let (fgrid, power) = (&kf.frequencies_hz, &kf.power);
    let fig = crate::plot::render(
        "kf_power.png",
        crate::plot::spectrum::KF_SIZE,
        |r| crate::plot::spectrum::draw_kf(r, n, fgrid, power, f_bz, &title),
        |r| crate::plot::spectrum::draw_kf(r, n, fgrid, power, f_bz, &title),
    )?;
    io::write_atomic(&out.join("kf_power.png"), &fig.png)?;
    let targets: Vec<f64> = if freqs.is_empty() {
        f_bz.map_or(vec![0.25 * fs], |(f, _)| vec![0.5 * f, 0.95 * f])
    } else {
        freqs.to_vec()
    };
    let bragg = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)];
    let mut written = Vec::new();
    for map in image_power_maps(frames, a_px, fs, &targets) {
        let title = format!(
            "|Ĩ(k_x, k_y, f_L)| at f_L = {:.3} Hz ({} frames)",
            map.frequency_hz,
            frames.len()
        );
        let fig = crate::plot::render(
            "power map",
            crate::plot::spectrum::MAP_SIZE,
            |r| crate::plot::spectrum::draw_map(r, &map.kx, &map.ky, &map.values, &bragg, &title),
            |r| crate::plot::spectrum::draw_map(r, &map.kx, &map.ky, &map.values, &bragg, &title),
        )?;
        let name = map_name(map.frequency_hz);
        if written.contains(&name) {
            continue; // two targets on one frequency bin
        }
        io::write_atomic(&out.join(&name), &fig.png)?;
        written.push(name);
    }
    // Power maps of an earlier run at other frequencies (this command's: its claim said
    // so) are not this spectrum's: removed once the new set is written.
    if let Ok(entries) = std::fs::read_dir(out) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("power_map_") && name.ends_with(".png") && !written.contains(&name)
            {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(written)
}

/// `power_map_F.FFFHz.png` (three decimals from 1e-3 Hz to below 1e6 Hz, else
/// `power_map_F.FFFeEHz.png`).
fn map_name(f: f64) -> String {
    if f == 0.0 || (1e-3..1e6).contains(&f) {
        format!("power_map_{f:.3}Hz.png")
    } else {
        format!("power_map_{f:.3e}Hz.png")
    }
}
