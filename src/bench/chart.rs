//! `granlat bench chart`: the time of a stability chart for the n = 34 lattice at two
//! grid sizes, and its points against the mode-by-mode analysis (the slow twin
//! [`excite::chart_point_direct`]) and against the converged monodromy.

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
    /// Grid points along each axis of the second, larger chart (0: none).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(0..=4000))]
    pub large: u32,
    /// Points of the first chart checked against the slow twin and the converged
    /// monodromy (a fixed pseudo-random sample).
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u32).range(0..=100000))]
    pub sample: u32,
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
    let grid = |n: usize| ChartGrid {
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
    let timed = |n: usize| {
        let start = std::time::Instant::now();
        let points = excite::chart(&modes, GAMMA, &grid(n));
        (points, start.elapsed().as_secs_f64())
    };
    let n = args.points as usize;
    let (points, seconds) = timed(n);
    let large = match args.large as usize {
        0 => String::new(),
        m => format!("; {m} x {m}: **{:.2} s** (target: under 10 s)", timed(m).1),
    };
    let threads = rayon::current_num_threads();
    let unstable = points.iter().filter(|p| p.max_growth_rate > 0.0).count();
    let omegas = excite::distinct_frequencies(&modes);
    let accuracy = check(&points, &omegas, args.sample as usize);
    let g = grid(n);
    let body = format!(
        "## Stability chart\n\nCommand: `cargo run --release -- bench chart --points {n} --large {}`  \nMachine: {}, {threads} rayon threads\n\n\
         A {n} x {n} chart (f_mr from {:.3} to {:.3} Hz, h from 0 to 1, γ = {GAMMA} s⁻¹) of the 34x34 periodic lattice \
         (2312 modes, {} distinct frequencies), with the γ = 0 stability at every point: **{seconds:.2} s** \
         (target: under 1 s){large}. {unstable} of {} points have a growing mode.\n\n{accuracy}\n",
        args.large,
        machine(),
        g.rate.lo,
        g.rate.hi,
        omegas.len(),
        points.len()
    );
    update_section(&args.out.join("performance.md"), "chart", &body)?;
    println!("{body}");
    Ok(())
}

/// The chart's damping rate (s⁻¹).
const GAMMA: f64 = 0.2;

/// `sample` points of the chart against the slow twin (the same step count) and against
/// the converged monodromy (every mode at [`granlat::floquet::ACCURATE_STEPS`]): the
/// largest differences of the growth rate, and how often the dominant mode and the γ = 0
/// stability agree.
fn check(points: &[excite::ChartPoint], omegas: &[f64], sample: usize) -> String {
    use granlat::floquet::Hill;
    if sample == 0 || points.is_empty() {
        return String::new();
    }
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let picks: Vec<usize> = (0..sample)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % points.len() as u64) as usize
        })
        .collect();
    let (mut twin, mut converged, mut same_mode, mut same_flag) = (0.0f64, 0.0f64, 0, 0);
    for &k in &picks {
        let p = points[k];
        let slow = excite::chart_point_direct(omegas, GAMMA, p.rate_hz, p.depth);
        twin = twin.max((slow.max_growth_rate - p.max_growth_rate).abs());
        same_mode += (slow.dominant_omega == p.dominant_omega) as usize;
        same_flag += (slow.unstable_undamped == p.unstable_undamped) as usize;
        let best = omegas.iter().fold(-0.5 * GAMMA, |m, &omega| {
            let h = Hill {
                omega,
                gamma: GAMMA,
                depth: p.depth,
                drive: 2.0 * std::f64::consts::PI * p.rate_hz,
            };
            m.max(h.analyse().growth_rate)
        });
        converged = converged.max((best - p.max_growth_rate).abs());
    }
    format!(
        "Against the mode-by-mode analysis at the same steps (the previous chart's \
         algorithm), on {sample} sampled points: largest |Δσ| {twin:.1e} s⁻¹, the same \
         dominant mode at {same_mode} and the same γ = 0 stability at {same_flag}. Against \
         the converged monodromy (every mode at 64 steps per unit, tr M to ≲ 1e-9): \
         largest |Δσ| {converged:.1e} s⁻¹ — the chart's step count, not the batch, sets \
         its accuracy."
    )
}
