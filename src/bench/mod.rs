//! Benchmarks measured side by side in one run on this machine; each writes its own
//! section of `results/performance.md` (between `<!-- bench:NAME -->` markers), so
//! the sections of different benchmarks coexist.
//!
//! `granlat bench eigen`: the finite-lattice normal-mode path (mirror blocks + faer)
//! against LAPACK's symmetric eigensolver through numpy on the same dense matrix, and
//! the periodic Bloch path per wavevector.

mod chart;
mod dem;
mod eigen;
mod fit;
mod imaging;
mod observables;
mod steady;
pub mod tiers;
pub mod tradeoff;

use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `granlat bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which benchmark.
    #[command(subcommand)]
    pub which: Which,
}

/// The benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum Which {
    /// Normal modes of an n x n lattice: granlat versus numpy (LAPACK dsyevd), and the
    /// Bloch path per wavevector. Needs python3 with numpy (`pip install numpy`).
    Eigen(eigen::Args),
    /// Every integrator at a ladder of steps/tolerances on a forced 34 x 34 lattice:
    /// results/tradeoff.csv and .png, and SciPy's solve_ivp (DOP853) on the same problem.
    /// Needs python3 with numpy and scipy (or --python none).
    Tradeoff(tradeoff::Args),
    /// The modal tier against the integrators on the final state of 10^4 forcing periods.
    Tiers(tiers::Args),
    /// Time a 200 x 200 stability chart of the 34 x 34 lattice.
    Chart(chart::Args),
    /// The joint k1/m, k2/m fit of thermal 34 x 34 x 2048-frame records, periodic,
    /// fixed and free.
    Fit(fit::Args),
    /// 3D FFT of a 512 x 256 x 256 stack against numpy.fft.fftn (pip install numpy).
    Fft3(imaging::Args),
    /// Peak finding + localization against trackpy.locate (pip install trackpy).
    Peaks(imaging::Args),
    /// A lattice run's observables beside its integration: ξ, Ψ₄ by the site route and
    /// by the image route (34 x 34, 200 s at 4 Hz).
    Observables(observables::Args),
    /// The DEM against LAMMPS on the same input (apt-get install lammps), 1 and 2
    /// threads, and the take-off phase against the contact stiffness.
    Dem(dem::Args),
    /// The DEM's cost per drive period in steady flight: a finished run's saved state
    /// (dem_quiescent's by default) stepped with the engine's timers, and its digest.
    Steady(steady::Args),
}

/// Run a benchmark.
pub fn run(args: &Args) -> Result<(), String> {
    match &args.which {
        Which::Eigen(a) => eigen::run(a),
        Which::Tradeoff(a) => tradeoff::run(a),
        Which::Tiers(a) => tiers::run(a),
        Which::Chart(a) => chart::run(a),
        Which::Fit(a) => fit::run(a),
        Which::Fft3(a) => imaging::fft3(a),
        Which::Peaks(a) => imaging::peaks(a),
        Which::Dem(a) => dem::run(a),
        Which::Observables(a) => observables::run(a),
        Which::Steady(a) => steady::run(a),
    }
}

/// Median wall time of `repeats` calls of `f`, in seconds.
pub fn median_seconds<T>(repeats: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut t: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// One line describing this machine: CPU model and logical cores.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!(
        "{cpu}, {cores} logical cores, {} {}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// Replace (or append) the section `name` of the Markdown file `path`, atomically.
pub fn update_section(path: &Path, name: &str, body: &str) -> Result<(), String> {
    let begin = format!("<!-- bench:{name} -->");
    let end = format!("<!-- /bench:{name} -->");
    let old = std::fs::read_to_string(path).unwrap_or_else(|_| {
        "# Performance\n\nSide-by-side measurements on this machine; every section names the command that reproduces it.\n".into()
    });
    let block = format!("{begin}\n{}\n{end}", body.trim_end());
    let new = match (old.find(&begin), old.find(&end)) {
        (Some(b), Some(e)) if e > b => format!("{}{block}{}", &old[..b], &old[e + end.len()..]),
        _ => format!("{}\n{block}\n", old.trim_end()),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        granlat::io::ensure_dir(dir).map_err(|e| e.to_string())?;
    }
    granlat::io::write_atomic(path, new.as_bytes()).map_err(|e| e.to_string())
}

/// A scratch directory under the system temp dir, removed on drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// Create a fresh scratch directory.
    pub fn new(tag: &str) -> Result<Scratch, String> {
        let dir = std::env::temp_dir().join(format!("granlat-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        Ok(Scratch(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
