//! `granlat bench eigen`: normal modes, granlat versus numpy/LAPACK.

use super::{machine, median_seconds, update_section, Scratch};
use faer::Par;
use granlat::lattice::Boundary;
use granlat::lattice::{Lattice, Springs};
use granlat::modes::{bloch, dense, symmetry};
use std::path::PathBuf;
use std::process::Command;

/// Arguments of `granlat bench eigen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Lattice size n (2 n² degrees of freedom).
    #[arg(long, default_value_t = 34, value_parser = clap::value_parser!(u32).range(2..=64))]
    pub size: u32,
    /// Boundary of the finite lattice.
    #[arg(long, default_value = "fixed", value_parser = ["fixed", "free"])]
    pub boundary: String,
    /// Timed repetitions of each solver (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub repeats: u32,
    /// Python interpreter with numpy.
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// Markdown file whose `eigen` section is rewritten.
    #[arg(long, default_value = "results/performance.md")]
    pub out: PathBuf,
}

const SCRIPT: &str = include_str!("numpy_eigh.py");

/// Timings of one thread setting.
struct Row {
    threads: usize,
    ours_vals: f64,
    ours_vecs: f64,
    faer_full_vals: f64,
    numpy_vals: f64,
    numpy_vecs: f64,
}

/// Run the benchmark and write its section.
pub fn run(args: &Args) -> Result<(), String> {
    let n = args.size as usize;
    let boundary = if args.boundary == "free" {
        Boundary::Free
    } else {
        Boundary::Fixed
    };
    let lattice = Lattice {
        size: n,
        spacing: 1.0,
        mass: 1.0,
        boundary,
        springs: Springs {
            k1: (std::f64::consts::PI * 2.0).powi(2),
            k2: 0.37 * (std::f64::consts::PI * 2.0).powi(2),
            quartic: 0.0,
        },
    };
    let repeats = args.repeats as usize;
    let scratch = Scratch::new("bench-eigen")?;
    let matrix = dense::dynamical_matrix(&lattice);
    let dof = lattice.dof();
    let flat: Vec<f64> = (0..dof)
        .flat_map(|r| (0..dof).map(move |c| (r, c)))
        .map(|(r, c)| matrix[(r, c)])
        .collect();
    let npy = scratch.0.join("matrix.npy");
    granlat::io::write_npy(&npy, &[dof, dof], &flat).map_err(|e| e.to_string())?;
    drop(flat);

    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let mut settings = vec![1];
    if cores > 1 {
        settings.push(cores);
    }
    let mut rows = Vec::new();
    let mut numpy_info = String::new();
    let mut max_dev = 0.0f64;
    for &threads in &settings {
        eprintln!("bench eigen: n = {n} ({dof} dof), {threads} thread(s) ...");
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| e.to_string())?;
        let par = if threads == 1 {
            Par::Seq
        } else {
            Par::rayon(threads)
        };
        let (ours_vals, ours_vecs, faer_full_vals, w) = pool.install(|| {
            let w = symmetry::reduced_modes(&lattice, false).map(|r| r.0);
            let v = median_seconds(repeats, || symmetry::reduced_modes(&lattice, false));
            let vv = median_seconds(repeats, || symmetry::reduced_modes(&lattice, true));
            let f = median_seconds(repeats.min(3), || {
                dense::symmetric_eigen(dense::dynamical_matrix(&lattice).as_ref(), false, par)
            });
            (v, vv, f, w)
        });
        let w = w.map_err(|e| e.to_string())?;
        let out_w = scratch.0.join("numpy_eigenvalues.npy");
        let output = Command::new(&args.python)
            .arg("-c")
            .arg(SCRIPT)
            .arg(&npy)
            .arg(repeats.to_string())
            .arg(&out_w)
            .env("OPENBLAS_NUM_THREADS", threads.to_string())
            .env("OMP_NUM_THREADS", threads.to_string())
            .env("MKL_NUM_THREADS", threads.to_string())
            .output()
            .map_err(|e| {
                format!(
                    "cannot run {}: {e} (install Python 3 and `pip install numpy`)",
                    args.python
                )
            })?;
        if !output.status.success() {
            let err = String::from_utf8_lossy(&output.stderr);
            return Err(format!(
                "the numpy side failed ({}): {} — install it with `pip install numpy`",
                output.status,
                err.lines().last().unwrap_or("")
            ));
        }
        let json: serde_json::Value = serde_json::from_slice(&output.stdout)
            .map_err(|e| format!("unreadable output from the numpy side: {e}"))?;
        let get = |k: &str| {
            json[k]
                .as_f64()
                .ok_or(format!("numpy side: no `{k}` in its output"))
        };
        numpy_info = format!(
            "numpy {}, {}",
            json["numpy"].as_str().unwrap_or("?"),
            json["blas"].as_str().unwrap_or("?")
        );
        let (_, reference) = granlat::io::read_npy_f64(&out_w).map_err(|e| e.0)?;
        let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (a, b) in w.iter().zip(&reference) {
            max_dev = max_dev.max((a - b).abs() / scale);
        }
        rows.push(Row {
            threads,
            ours_vals,
            ours_vecs,
            faer_full_vals,
            numpy_vals: get("eigvalsh_s")?,
            numpy_vecs: get("eigh_s")?,
        });
    }

    // Periodic path: both Bloch branches at every allowed q of a 1000 x 1000 lattice.
    let big = Lattice {
        size: 1000,
        boundary: Boundary::Periodic,
        ..lattice.clone()
    };
    let t_bloch = median_seconds(3, || bloch::periodic_omega_sq(&big));
    let per_q_ns = t_bloch / 1e6 * 1e9;

    let mut body = format!(
        "## Normal modes: finite lattice versus LAPACK through numpy\n\n\
         Command: `cargo run --release -- bench eigen --size {n} --boundary {b} --repeats {repeats}`  \n\
         Machine: {m}  \nReference: {numpy_info}  \n\
         Matrix: the dense dynamical matrix of the {n}x{n} {b} lattice ({dof} x {dof}, k2/k1 = 0.37), \
         the same bytes for both sides (written as .npy). Median of {repeats} runs.\n\n\
         granlat's path splits the matrix into the four mirror-symmetry blocks (P_x, P_y) and \
         diagonalizes each with faer; `faer full` is faer on the unreduced matrix, for scale. \
         Largest eigenvalue difference granlat vs numpy: {max_dev:.1e} of the largest eigenvalue.\n\n\
         | threads | granlat eigenvalues (s) | numpy eigvalsh (s) | ratio numpy/granlat | granlat with vectors (s) | numpy eigh (s) | ratio | faer full, eigenvalues (s) |\n\
         |---|---|---|---|---|---|---|---|\n",
        b = args.boundary,
        m = machine(),
    );
    for r in &rows {
        body += &format!(
            "| {} | {:.4} | {:.4} | **{:.1}x** | {:.4} | {:.4} | **{:.1}x** | {:.4} |\n",
            r.threads,
            r.ours_vals,
            r.numpy_vals,
            r.numpy_vals / r.ours_vals,
            r.ours_vecs,
            r.numpy_vecs,
            r.numpy_vecs / r.ours_vecs,
            r.faer_full_vals
        );
    }
    if let Some(r) = rows.last() {
        body += &format!(
            "\nOn the unreduced matrix faer alone takes {:.2}x numpy's time ({} threads): the \
             speed-up comes from the symmetry reduction (four blocks of a quarter of the dimension, 1/16 of the \
             work), not from a faster dense solver.\n",
            r.faer_full_vals / r.numpy_vals,
            r.threads
        );
    }
    body += &format!(
        "\nPeriodic lattices need no eigensolver: both Bloch branches (closed-form 2x2) at all \
         10^6 wavevectors of a 1000x1000 lattice take {t_bloch:.3} s, **{per_q_ns:.0} ns per wavevector** \
         (one thread).\n"
    );
    update_section(&args.out, "eigen", &body)?;
    println!("{body}");
    println!("wrote {}", args.out.display());
    Ok(())
}
