//! `granlat bench dem`: the DEM against LAMMPS (Debian's `lmp`, GRANULAR package) on
//! the same physical input — the same poured grains, the same `gran/hooke/history`
//! contacts, plate and schedule, exported by `granlat dem --export-lammps` — in ns per
//! particle-step; granlat on 1 and 2 threads (bit-identical results); and the accuracy
//! trade of softer contacts: the take-off phase of a layer and the step size against
//! k_n.

use super::{machine, update_section};
use crate::dem::{lammps, scene::DemScene, System};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `granlat bench dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Box side in grain diameters (depth 4 d: about 4.6 grains per d²).
    #[arg(long, default_value_t = 40.0)]
    pub side: f64,
    /// Drive periods (after 3 √(d/g) of settling).
    #[arg(long, default_value_t = 2.0)]
    pub periods: f64,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

fn scene(side: f64, periods: f64, kn: f64, settle: f64) -> Result<DemScene, String> {
    DemScene::from_toml_str(
        &format!(
            "name = \"bench\"\n[dem.grains]\ndiameter_mm = 0.17\nstiffness = {kn}\n[dem.plate]\ngamma = 3.0\ndrive_hz = 32.0\n\
             [dem.layer]\ndepth = 4.0\nbox = {side}\n[dem.run]\nperiods = {periods}\nsettle = {settle}\nstrobe_start = 1000\n"
        ),
        "bench",
    )
    .map_err(|e| e.to_string())
}

/// Run granlat's schedule (settle, drive) on `threads` threads; seconds and the state.
fn ours(sc: &DemScene, sys: &System, threads: usize) -> Result<(f64, System), String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let mut s = sys.clone();
        let mut d = crate::dem::driver::Driver::new(sc, s.params.dt);
        let start = Instant::now();
        loop {
            match d.advance(&mut s).map_err(|e| e.to_string())? {
                crate::dem::driver::Event::Done => break,
                _ => continue,
            }
        }
        Ok((start.elapsed().as_secs_f64(), s))
    })
}

/// Run the exported deck in LAMMPS with `np` MPI ranks (1: no mpirun); wall seconds of
/// its loops (LAMMPS's own "Loop time" lines, so start-up is not counted) and steps.
fn theirs(sc: &DemScene, sys: &System, np: usize) -> Result<(f64, u64), String> {
    let dir = std::env::temp_dir().join(format!("granlat-bench-dem-{}-{np}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let deck = lammps::deck(sc, sys);
    std::fs::write(dir.join("in.granlat"), &deck.input).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("grains.data"), &deck.data).map_err(|e| e.to_string())?;
    let mut cmd = if np > 1 {
        let mut c = std::process::Command::new("mpirun");
        c.args(["--allow-run-as-root", "-np", &np.to_string(), "lmp"]);
        c
    } else {
        std::process::Command::new("lmp")
    };
    let out = cmd
        .args(["-in", "in.granlat", "-log", "none"])
        .env("OMP_NUM_THREADS", "1")
        .current_dir(&dir)
        .output()
        .map_err(|e| format!("cannot run lmp ({e}): apt-get install lammps"))?;
    let _ = std::fs::remove_dir_all(&dir);
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(format!(
            "lmp failed: {}",
            text.lines().rev().take(3).collect::<Vec<_>>().join(" | ")
        ));
    }
    let (mut secs, mut steps) = (0.0, 0u64);
    for l in text.lines().filter(|l| l.starts_with("Loop time of")) {
        // "Loop time of 0.16 on 1 procs for 14920 steps with 83 atoms"
        let w: Vec<&str> = l.split_whitespace().collect();
        secs += w.get(3).and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0);
        steps += w.get(8).and_then(|s| s.parse::<u64>().ok()).unwrap_or(0);
    }
    Ok((secs, steps))
}

/// Take-off phase (degrees after the upward zero crossing) of a small layer at Γ = 2.5.
fn takeoff(kn: f64) -> Result<f64, String> {
    let sc = DemScene::from_toml_str(
        &format!(
            "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.3\nstiffness = {kn}\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.3\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 1\n"
        ),
        "t",
    )
    .map_err(|e| e.to_string())?;
    let p = sc.params();
    let mut s = System::poured(p, sc.grain_count(), 0.0, 4).map_err(|e| e.to_string())?;
    s.stop_drive();
    for _ in 0..(10.0 / p.dt) as usize {
        s.step().map_err(|e| e.to_string())?;
    }
    s.start_drive();
    while s.time < 0.75 * 2.0 * std::f64::consts::PI / p.omega {
        s.step().map_err(|e| e.to_string())?;
        if s.plate_contacts() == 0 {
            return Ok((p.omega * s.time).to_degrees());
        }
    }
    Ok(f64::NAN)
}

/// Run the benchmark and record it.
pub fn run(args: &Args) -> Result<(), String> {
    let sc = scene(args.side, args.periods, 5000.0, 3.0)?;
    let sys = System::poured(sc.params(), sc.grain_count(), 0.0, 1).map_err(|e| e.to_string())?;
    let n = sys.len();
    eprintln!("bench dem: {n} grains, granlat on 1 thread ...");
    let (t1, s1) = ours(&sc, &sys, 1)?;
    eprintln!("granlat on 2 threads ...");
    let (t2, s2) = ours(&sc, &sys, 2)?;
    let identical = s1 == s2;
    let steps = s1.steps;
    eprintln!("LAMMPS, 1 process ...");
    let (tl, lsteps) = theirs(&sc, &sys, 1)?;
    let l2 = theirs(&sc, &sys, 2).ok();
    let ns = |t: f64, st: u64| t * 1e9 / (st as f64 * n as f64);
    let (g1, g2, lm) = (ns(t1, steps), ns(t2, steps), ns(tl, lsteps));
    let lammps2 = l2.map_or("mpirun -np 2 not available".to_string(), |(t, st)| {
        format!("{:.1} ns ({:.2}x its 1-process time)", ns(t, st), tl / t)
    });
    let mut trade = String::from("| k_n (m g/d) | t_c (√(d/g)) | step (√(d/g)) | steps per drive period | take-off phase (°) | − inelastic-ball 23.58° |\n|---|---|---|---|---|---|\n");
    for kn in [1e3, 2e3, 5e3, 2e4, 1e5] {
        let s = scene(args.side, 1.0, kn, 3.0)?;
        let phi = takeoff(kn)?;
        let period = 2.0 * std::f64::consts::PI / s.params().omega;
        trade += &format!(
            "| {kn:.0} | {:.4} | {:.2e} | {:.0} | {phi:.2} | {:+.2} |\n",
            s.contact_time(),
            s.step(),
            period / s.step(),
            phi - (1.0f64 / 2.5).asin().to_degrees()
        );
    }
    let body = format!(
        "## DEM against LAMMPS\n\nCommand: `cargo run --release -- bench dem --side {} --periods {}`  \nMachine: {}\n\n\
         The same input for both: {n} poured grains (0.17 mm, depth 4 d, box {} d periodic), `gran/hooke/history` \
         with k_n = 5000 m g/d, e = 0.7, μ = 0.5, plate Γ = 3.0 at 32 Hz, 3 √(d/g) of settling then {} drive periods \
         ({steps} steps of {:.3e} √(d/g)); LAMMPS runs the deck `granlat dem --export-lammps` writes \
         (its own loop times, start-up excluded; LAMMPS steps {lsteps}).\n\n\
         | code | threads / ranks | wall (s) | ns per particle-step |\n|---|---|---|---|\n\
         | granlat | 1 | {t1:.2} | **{g1:.1}** |\n| granlat | 2 | {t2:.2} | **{g2:.1}** |\n| LAMMPS (29 Sep 2021, Debian) | 1 | {tl:.2} | {lm:.1} |\n\n\
         granlat single-threaded is **{:.2}x** LAMMPS single-process (target: faster than LAMMPS, i.e. > 1); \
         granlat on 2 threads is {:.2}x its 1-thread speed (target near-linear, 2); LAMMPS on 2 MPI ranks: {lammps2}. \
         1- and 2-thread granlat states bit-identical: **{identical}**.\n\n\
         Softer contacts buy larger steps (Δt = t_c/30 ∝ k_n^(−1/2)) at the cost of accuracy: the take-off phase of a \
         2 d layer at Γ = 2.5 (inelastic-ball model: asin(1/Γ) = 23.58°) lags further behind as k_n drops:\n\n{trade}\n\
         The pattern wavelength against k_n: see results/dem_wavelength.md (the (c) scenes at two stiffnesses).\n",
        args.side,
        args.periods,
        machine(),
        args.side,
        args.periods,
        sc.step(),
        lm / g1,
        t1 / t2,
    );
    update_section(&args.out.join("performance.md"), "dem", &body)?;
    println!("{body}");
    Ok(())
}
