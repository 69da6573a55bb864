//! `granlat bench steady`: the DEM's cost per drive period in steady flight — a bed
//! restored from a finished run's saved state (by default the 65 384-grain
//! `dem_quiescent` after its 400 periods), stepped period by period with the engine's
//! own timers ([`StepCost`]): where the time goes once the layer flies every period,
//! which a run timed from its pour (settling, the first periods) does not show. The
//! final state's digest lets two builds or two list triggers be compared bit for bit.

use super::dem::{steps, steps_per_period};
use granlat::dem::{checkpoint, scene::DemScene, Bed};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `granlat bench steady`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene whose saved state is stepped.
    #[arg(long, default_value = "models/dem_quiescent.toml")]
    pub scene: PathBuf,
    /// Its saved state (a run's state.bin or checkpoint.bin).
    #[arg(long, default_value = "results/dem_quiescent/state.bin")]
    pub state: PathBuf,
    /// Drive periods timed one by one.
    #[arg(long, default_value_t = 2)]
    pub periods: usize,
    /// Threads.
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Write the restored state as a neutral dump (little-endian f64s: n, time, steps,
    /// plate μ, driven, then by grain id x, v, w, r, m) to this file and stop: the input
    /// of an older version's `bench steady` (forces and histories not kept: it starts
    /// them at zero), for a side-by-side timing on the same state.
    #[arg(long)]
    pub dump: Option<PathBuf>,
}

/// The neutral dump of `s` (see [`Args::dump`]).
fn dump(s: &Bed) -> Vec<u8> {
    let mut v = vec![
        s.len() as f64,
        s.time,
        s.steps as f64,
        s.plate_mu,
        s.driven as u8 as f64,
    ];
    let (x, u, w, r, m) = (
        s.positions(),
        s.velocities(),
        s.spins(),
        s.radii(),
        s.masses(),
    );
    for k in 0..s.len() {
        v.extend(x[k].iter().chain(&u[k]).chain(&w[k]));
        v.extend([r[k], m[k]]);
    }
    v.iter().flat_map(|a| a.to_le_bytes()).collect()
}

/// FNV-1a over the bits of every grain's position, velocity and spin, in id order.
fn digest(s: &Bed) -> u64 {
    let bytes: Vec<u8> = [s.positions(), s.velocities(), s.spins()]
        .iter()
        .flatten()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    checkpoint::fnv1a(&bytes)
}

/// Run the benchmark: one table row per drive period on stdout.
pub fn run(args: &Args) -> Result<(), String> {
    let scene = DemScene::load(&args.scene).map_err(|e| e.to_string())?;
    let bytes = std::fs::read(&args.state)
        .map_err(|e| format!("{}: {e} (run the scene first)", args.state.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let mut s = scene.pour().map_err(|e| e.to_string())?;
        checkpoint::continue_from(&mut s, &bytes)
            .map_err(|e| format!("{}: {e}", args.state.display()))?;
        if let Some(path) = &args.dump {
            return granlat::io::write_atomic(path, &dump(&s)).map_err(|e| e.to_string());
        }
        let per = steps_per_period(&s);
        println!(
            "{} grains, {} threads, {per} steps per drive period, from {}",
            s.len(),
            args.threads,
            args.state.display()
        );
        println!("| period | wall (s) | grain sweeps (s) | pair forces (s) | list builds (s) | builds | checks | pairs listed |");
        println!("|---|---|---|---|---|---|---|---|");
        for k in 1..=args.periods {
            let (c0, start) = (s.cost(), Instant::now());
            steps(&mut s, per)?;
            let wall = start.elapsed().as_secs_f64();
            let d = s.cost().since(&c0);
            println!(
                "| {k} | {wall:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} |",
                d.grain_sweeps,
                d.pair_forces,
                d.list_build,
                d.builds,
                d.checks,
                s.pair_count()
            );
        }
        println!("state digest {:016x}", digest(&s));
        Ok(())
    })
}
