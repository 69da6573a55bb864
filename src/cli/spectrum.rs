//! `granlat spectrum PATH`: spatio-temporal spectra of a trajectory or a frame folder —
//! image power maps at chosen frequencies (Bragg peaks and sidebands) and the (k, f)
//! power of the (1,1)_T modes with the fitted dispersion.

use crate::imaging::{self, render::Camera, Frame};
use crate::io::{self, num, Csv};
use crate::spectral::{diagonal_amplitudes, fft3, Diagonal};
use crate::trajectory::Trajectory;
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;
use std::path::{Path, PathBuf};

/// Arguments of `granlat spectrum`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A trajectory directory, or a folder of frames.
    pub path: PathBuf,
    /// Output directory [default: spectrum/ next to PATH].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frequencies (Hz) of the power maps, comma-separated [default: 0.5 and 0.95 f_BZ].
    #[arg(long, value_delimiter = ',')]
    pub frequencies: Vec<f64>,
    /// Frames used for the 3D transform (from the start).
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(8..=8192))]
    pub max_frames: u32,
    /// Frame size when a trajectory is drawn for the power maps.
    #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(16..=1024))]
    pub pixels: u32,
    /// Strobe rate of the frames in Hz (frame folders without a render camera file).
    #[arg(long)]
    pub sample_hz: Option<f64>,
    /// Data taper of the (k, f) spectra.
    #[arg(long, value_enum, default_value = "multitaper")]
    pub taper: crate::fit::Taper,
}

/// Run.
pub fn run(args: &Args) -> Result<(), String> {
    let (traj, frames, a_px) = if args.path.join("meta.json").exists() {
        let traj = Trajectory::read(&args.path).map_err(|e| e.to_string())?;
        let cam = Camera {
            pixels: args.pixels as usize,
            noise: 0.0,
            ..Camera::default()
        };
        let count = (args.max_frames as usize).min(traj.samples());
        let frames: Vec<Frame> = {
            use rayon::prelude::*;
            (0..count)
                .into_par_iter()
                .map(|k| imaging::render::render_frame(&traj, k, &cam))
                .collect()
        };
        let a_px = cam.pixels as f64 / traj.size as f64;
        (traj, frames, a_px)
    } else {
        let camera: Option<serde_json::Value> =
            std::fs::read_to_string(args.path.join(super::camera::CAMERA_FILE))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
        let sample_hz = args
            .sample_hz
            .or(camera.as_ref().and_then(|c| c["sample_hz"].as_f64()))
            .ok_or_else(|| {
                format!(
                    "{}: give the strobe rate with --sample-hz",
                    args.path.display()
                )
            })?;
        let mut frames = imaging::read_stack(&args.path).map_err(|e| e.to_string())?;
        let boundary = match camera.as_ref().and_then(|c| c["boundary"].as_str()) {
            Some("periodic") => crate::scene::Boundary::Periodic,
            _ => crate::scene::Boundary::Free,
        };
        let tracked =
            imaging::track::track(&frames, None, boundary, sample_hz).map_err(|e| e.to_string())?;
        let a_px = tracked.lattice.spacing_px();
        frames.truncate(args.max_frames as usize);
        (tracked.trajectory, frames, a_px)
    };
    let out = args.out.clone().unwrap_or_else(|| {
        args.path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or(PathBuf::from("."), Path::to_path_buf)
            .join("spectrum")
    });
    write(&traj, &frames, a_px, &args.frequencies, args.taper, &out)
        .map_err(|e| format!("{}: {e}", args.path.display()))
}

fn write(
    traj: &Trajectory,
    frames: &[Frame],
    a_px: f64,
    freqs: &[f64],
    taper: crate::fit::Taper,
    out: &Path,
) -> Result<(), String> {
    let fs = traj.sample_hz;
    let n = traj.size;
    // (k, f) power of the (1,1)_T modes: both diagonal families, ±f folded.
    let t = traj.samples();
    if t < 8 {
        return Err(format!("{t} samples: a spectrum needs at least 8"));
    }
    let fit = crate::fit::fit(traj).ok();
    let f_bz = fit
        .as_ref()
        .map(|r| r.f_bz.value)
        .or_else(|| traj.extra.get("f_bz_hz").and_then(|v| v.as_f64()));
    let plus = diagonal_amplitudes(traj, Diagonal::Plus);
    let minus = diagonal_amplitudes(traj, Diagonal::Minus);
    let half = t / 2;
    let fgrid: Vec<f64> = (0..=half).map(|m| m as f64 * fs / t as f64).collect();
    let power: Vec<Vec<f64>> = (0..=n / 2)
        .map(|j| {
            let p: Vec<Vec<f64>> = [&plus[j], &minus[j]]
                .iter()
                .map(|s| crate::fit::tapered_periodogram(s, 1.0 / fs, taper))
                .collect();
            (0..=half)
                .map(|m| {
                    p.iter()
                        .map(|q| q[m] + if m == 0 || 2 * m == t { 0.0 } else { q[t - m] })
                        .sum()
                })
                .collect()
        })
        .collect();
    let e = |e: io::WriteError| e.to_string();
    io::ensure_dir(out).map_err(e)?;
    let mut csv = Csv::new(&["k_index", "k", "frequency_hz", "power"]);
    for (j, row) in power.iter().enumerate() {
        let k = crate::modes::path::k_11t(j, n, traj.spacing);
        for (m, p) in row.iter().enumerate() {
            csv.row(&[&j, &num(k), &num(fgrid[m]), &num(*p)]);
        }
    }
    csv.write(&out.join("kf_power.csv")).map_err(e)?;
    let title = format!("(1,1)_T power ({taper:?} taper), {t} samples at {fs} Hz");
    let fig = crate::plot::render(
        "kf_power.png",
        crate::plot::spectrum::KF_SIZE,
        |r| crate::plot::spectrum::draw_kf(r, n, &fgrid, &power, f_bz, &title),
        |r| crate::plot::spectrum::draw_kf(r, n, &fgrid, &power, f_bz, &title),
    )
    .map_err(|e| e.to_string())?;
    io::write_atomic(&out.join("kf_power.png"), &fig.png).map_err(e)?;

    // Image power maps |Ĩ(k_x, k_y, f)| from the 3D transform of the frames.
    let (tt, h, w) = (frames.len(), frames[0].height, frames[0].width);
    let mean = frames.iter().flat_map(|f| f.pixels.iter()).sum::<f64>() / (tt * h * w) as f64;
    let mut cube: Vec<Complex64> = frames
        .iter()
        .flat_map(|f| f.pixels.iter().map(|&v| Complex64::new(v - mean, 0.0)))
        .collect();
    fft3(&mut cube, tt, h, w, FftDirection::Forward);
    let targets: Vec<f64> = if freqs.is_empty() {
        f_bz.map_or(vec![0.25 * fs], |f| vec![0.5 * f, 0.95 * f])
    } else {
        freqs.to_vec()
    };
    let kmax = 1.6 / a_px; // cycles/px shown
    let cols: Vec<usize> = (0..w).filter(|&c| freq(c, w).abs() <= kmax).collect();
    let rows: Vec<usize> = (0..h).filter(|&r| freq(r, h).abs() <= kmax).collect();
    let mut sorted_cols = cols.clone();
    sorted_cols.sort_by(|&a, &b| freq(a, w).total_cmp(&freq(b, w)));
    let mut sorted_rows = rows.clone();
    sorted_rows.sort_by(|&a, &b| freq(a, h).total_cmp(&freq(b, h)));
    let kx: Vec<f64> = sorted_cols.iter().map(|&c| freq(c, w) * a_px).collect();
    let ky: Vec<f64> = sorted_rows.iter().map(|&r| freq(r, h) * a_px).collect();
    let bragg = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)];
    let mut written = Vec::new();
    for &f in &targets {
        let m = ((f / fs * tt as f64).round() as usize).min(tt / 2);
        let values: Vec<Vec<f64>> = sorted_rows
            .iter()
            .map(|&r| {
                sorted_cols
                    .iter()
                    .map(|&c| {
                        let a = cube[(m * h + r) * w + c].norm();
                        let b = if m == 0 {
                            0.0
                        } else {
                            cube[(((tt - m) % tt) * h + r) * w + c].norm()
                        };
                        a + b
                    })
                    .collect()
            })
            .collect();
        let f_bin = m as f64 * fs / tt as f64;
        let title = format!("|Ĩ(k_x, k_y, f_L)| at f_L = {f_bin:.3} Hz ({tt} frames)");
        let fig = crate::plot::render(
            "power map",
            crate::plot::spectrum::MAP_SIZE,
            |r| crate::plot::spectrum::draw_map(r, &kx, &ky, &values, &bragg, &title),
            |r| crate::plot::spectrum::draw_map(r, &kx, &ky, &values, &bragg, &title),
        )
        .map_err(|e| e.to_string())?;
        let name = format!("power_map_{f_bin:.3}Hz.png");
        io::write_atomic(&out.join(&name), &fig.png).map_err(e)?;
        written.push(name);
    }
    println!(
        "spectrum: kf_power.csv, kf_power.png, {} -> {}",
        written.join(", "),
        out.display()
    );
    Ok(())
}

/// Frequency of FFT bin i of n in cycles per sample (−½..½).
fn freq(i: usize, n: usize) -> f64 {
    if i <= n / 2 {
        i as f64 / n as f64
    } else {
        i as f64 / n as f64 - 1.0
    }
}
