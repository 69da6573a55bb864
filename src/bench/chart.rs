//! `granlat bench chart`: the time of a stability chart for the n = 34 lattice.

use super::{machine, update_section};
use granlat::excite::{self, ChartGrid};
use granlat::lattice::Boundary;
use granlat::lattice::{Lattice, Springs};
use std::path::PathBuf;

/// Arguments of `granlat bench chart`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Grid points along each axis.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=2000))]
    pub points: u32,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// Time the chart and record it.
pub fn run(args: &Args) -> Result<(), String> {
    let k1 = (std::f64::consts::PI * 2.0).powi(2);
    let lattice = Lattice {
        size: 34,
        spacing: 1.0,
        mass: 1.0,
        boundary: Boundary::Periodic,
        springs: Springs {
            k1,
            k2: 0.37 * k1,
            quartic: 0.0,
        },
    };
    let modes = excite::mode_set(&lattice, None).map_err(|e| e.to_string())?;
    let f_max = modes.iter().map(|m| m.omega).fold(0.0, f64::max) / (2.0 * std::f64::consts::PI);
    let n = args.points as usize;
    let grid = ChartGrid {
        rate: granlat::excite::Axis {
            lo: 0.1 * f_max,
            hi: 2.4 * f_max,
            steps: n,
        },
        depth: granlat::excite::Axis {
            lo: 0.0,
            hi: 1.0,
            steps: n,
        },
    };
    let threads = rayon::current_num_threads();
    let start = std::time::Instant::now();
    let points = excite::chart(&modes, 0.2, &grid);
    let seconds = start.elapsed().as_secs_f64();
    let unstable = points.iter().filter(|p| p.max_growth_rate > 0.0).count();
    let body = format!(
        "## Stability chart\n\nCommand: `cargo run --release -- bench chart --points {n}`  \nMachine: {}, {threads} rayon threads\n\n\
         A {n} x {n} chart (f_mr from {:.3} to {:.3} Hz, h from 0 to 1, γ = 0.2 s⁻¹) of the 34x34 periodic lattice \
         (2312 modes, {} distinct frequencies), with the γ = 0 stability at every point: **{seconds:.2} s** \
         (target: under 10 s for 200 x 200). {unstable} of {} points have a growing mode.\n",
        machine(),
        grid.rate.lo,
        grid.rate.hi,
        excite::distinct_frequencies(&modes).len(),
        points.len()
    );
    update_section(&args.out.join("performance.md"), "chart", &body)?;
    println!("{body}");
    Ok(())
}
