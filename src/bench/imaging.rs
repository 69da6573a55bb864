//! `granlat bench fft3` (3D FFT against numpy.fft.fftn) and `granlat bench peaks` (peak
//! finding + localization against trackpy.locate), side by side on the same data.

use super::{machine, median_seconds, update_section, Scratch};
use granlat::imaging::{self, peaks, render};
use granlat::lattice::Boundary;
use granlat::lattice::Lattice;
use granlat::trajectory::Trajectory;
use rustfft::num_complex::Complex64;
use std::path::PathBuf;
use std::process::Command;

/// Arguments shared by both benchmarks.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Repetitions (median reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
    pub repeats: u32,
    /// Python interpreter with numpy (fft3) or trackpy (peaks).
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

fn python(
    args: &Args,
    script: &str,
    argv: &[String],
    install: &str,
) -> Result<serde_json::Value, String> {
    let out = Command::new(&args.python)
        .arg("-c")
        .arg(script)
        .args(argv)
        .output()
        .map_err(|e| format!("cannot run {}: {e} ({install})", args.python))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "the Python side failed: {} ({install})",
            err.lines().last().unwrap_or("")
        ));
    }
    serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("unreadable output from the Python side: {e}"))
}

/// 3D FFT of a 512 x 256 x 256 stack against numpy.
pub fn fft3(args: &Args) -> Result<(), String> {
    let (t, h, w) = (512usize, 256usize, 256usize);
    let mut s: u64 = 12345;
    let data: Vec<f64> = (0..t * h * w)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect();
    let scratch = Scratch::new("bench-fft3")?;
    let npy = scratch.0.join("stack.npy");
    granlat::io::write_npy(&npy, &[t, h, w], &data).map_err(|e| e.to_string())?;
    let probe: Vec<f64> = vec![
        0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 100.0, 17.0, 250.0, 511.0, 255.0, 1.0,
    ];
    let probe_path = scratch.0.join("probe.npy");
    granlat::io::write_npy(&probe_path, &[4, 3], &probe).map_err(|e| e.to_string())?;
    let repeats = args.repeats as usize;
    eprintln!("bench fft3: granlat ...");
    let mut result = Vec::new();
    let ours = median_seconds(repeats, || {
        let mut c: Vec<Complex64> = data.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        granlat::fft::fft3(&mut c, t, h, w, rustfft::FftDirection::Forward);
        result = c;
    });
    eprintln!("bench fft3: numpy ...");
    let py = python(
        args,
        include_str!("numpy_fftn.py"),
        &[
            npy.display().to_string(),
            repeats.to_string(),
            probe_path.display().to_string(),
        ],
        "pip install numpy",
    )?;
    let theirs = py["seconds"].as_f64().ok_or("numpy side gave no time")?;
    let mut dev = 0.0f64;
    for (i, p) in probe.chunks(3).enumerate() {
        let idx = ((p[0] as usize) * h + p[1] as usize) * w + p[2] as usize;
        let v = &py["values"][i];
        let z = Complex64::new(
            v[0].as_f64().unwrap_or(f64::NAN),
            v[1].as_f64().unwrap_or(f64::NAN),
        );
        dev = dev.max((z - result[idx]).norm() / result[0].norm());
    }
    let body = format!(
        "## 3D FFT of an image stack\n\nCommand: `cargo run --release -- bench fft3`  \nMachine: {}, {} rayon threads  \nReference: numpy {} `numpy.fft.fftn`\n\n\
         A 512 x 256 x 256 stack of random float64 (the same bytes for both, as .npy), complex 3D transform, median of {repeats}; \
         granlat's time includes making the complex copy. Largest difference at 4 probe bins: {dev:.1e} of |X(0)|.\n\n\
         | granlat fft3 (s) | numpy.fft.fftn (s) | ratio numpy/granlat |\n|---|---|---|\n| {ours:.3} | {theirs:.3} | **{:.2}x** |\n\n\
         Target: at least as fast as numpy: **{}**.\n",
        machine(),
        rayon::current_num_threads(),
        py["numpy"].as_str().unwrap_or("?"),
        theirs / ours,
        if ours <= theirs { "met" } else { "NOT met" }
    );
    update_section(&args.out.join("performance.md"), "fft3", &body)?;
    println!("{body}");
    Ok(())
}

/// Peak finding + localization on 20 rendered 256 x 256 frames against trackpy.
pub fn peaks(args: &Args) -> Result<(), String> {
    let n = 34;
    let frames = 20;
    let l = Lattice::geometry(n, 1.0, Boundary::Periodic);
    let mut s: u64 = 77;
    let disp: Vec<f64> = (0..frames * 2 * n * n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            0.3 * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect();
    let traj = Trajectory {
        size: n,
        spacing: 1.0,
        boundary: Boundary::Free,
        sample_hz: 1.0,
        source: "bench".into(),
        sites: l.sites(),
        displacements: disp,
        velocities: None,
        extra: Default::default(),
    };
    let cam = render::Camera {
        pixels: 256,
        noise: 0.01,
        ..render::Camera::default()
    };
    let scratch = Scratch::new("bench-peaks")?;
    let rendered: Vec<imaging::Frame> = (0..frames)
        .map(|k| render::render_frame(&traj, k, &cam))
        .collect();
    let mut truth = Vec::new();
    for (k, f) in rendered.iter().enumerate() {
        granlat::io::write_atomic(
            &scratch.0.join(format!("frame_{k:03}.png")),
            &imaging::encode_png(f, true),
        )
        .map_err(|e| e.to_string())?;
        truth.extend(
            render::positions(&traj, k, 256)
                .into_iter()
                .flat_map(|p| [p.0, p.1]),
        );
    }
    let truth_path = scratch.0.join("..").join(format!(
        "granlat-bench-peaks-truth-{}.npy",
        std::process::id()
    ));
    granlat::io::write_npy(&truth_path, &[frames, n * n, 2], &truth).map_err(|e| e.to_string())?;
    // granlat: every frame read back from its PNG (the same quantized pixels trackpy sees).
    let frames_png = imaging::read_stack(&scratch.0).map_err(|e| e.to_string())?;
    let params = peaks::PeakParams::for_spacing(256.0 / n as f64);
    let mut times = Vec::new();
    let (mut sq, mut found) = (0.0, 0usize);
    for (k, f) in frames_png.iter().enumerate() {
        let start = std::time::Instant::now();
        let pk = peaks::find_peaks(f, &params);
        times.push(start.elapsed().as_secs_f64());
        let tr = &truth[k * 2 * n * n..(k + 1) * 2 * n * n];
        for p in &pk {
            let (d2, _) = tr
                .chunks(2)
                .map(|t| ((t[0] - p.x).powi(2) + (t[1] - p.y).powi(2), 0))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
            if d2 < 4.0 {
                sq += d2 / 2.0;
                found += 1;
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let ours = times[times.len() / 2];
    let rms = (sq / found.max(1) as f64).sqrt();
    eprintln!("bench peaks: trackpy ...");
    let py = python(
        args,
        include_str!("trackpy_locate.py"),
        &[
            scratch.0.display().to_string(),
            truth_path.display().to_string(),
            "7".into(),
            "4".into(),
        ],
        "pip install trackpy",
    );
    let _ = std::fs::remove_file(&truth_path);
    let py = py?;
    let theirs = py["seconds_per_frame"]
        .as_f64()
        .ok_or("trackpy side gave no time")?;
    let trms = py["rms_px"].as_f64().unwrap_or(f64::NAN);
    let body = format!(
        "## Peak finding and sub-pixel localization\n\nCommand: `cargo run --release -- bench peaks`  \nMachine: {}  \nReference: trackpy {} `trackpy.locate` (diameter 7, separation 4, preprocess)\n\n\
         20 frames, 256 x 256 16-bit PNG, 1156 blobs (σ = 0.2 a = 1.5 px) at known positions (random displacements ±0.15 a), 1% read noise; \
         both read the same files; time per frame is the median over frames, single-threaded on both sides.\n\n\
         | | time per frame (ms) | rms error per coordinate (px) | peaks matched |\n|---|---|---|---|\n\
         | granlat (band-pass + Gaussian fit) | {:.2} | {rms:.4} | {found} / {} |\n| trackpy.locate | {:.2} | {trms:.4} | {} / {} |\n\n\
         Ratio trackpy/granlat: **{:.1}x** at {} accuracy. Target ≥ 2x at equal or better accuracy: **{}**.\n",
        machine(),
        py["trackpy"].as_str().unwrap_or("?"),
        1e3 * ours,
        frames * n * n,
        1e3 * theirs,
        py["found"].as_u64().unwrap_or(0),
        py["expected"].as_u64().unwrap_or(0),
        theirs / ours,
        if rms <= trms { "better" } else { "worse" },
        if theirs / ours >= 2.0 && rms <= trms { "met" } else { "NOT met" }
    );
    update_section(&args.out.join("performance.md"), "peaks", &body)?;
    println!("{body}");
    Ok(())
}
