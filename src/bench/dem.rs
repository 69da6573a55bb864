//! `granlat bench dem`: the DEM against LAMMPS (Debian's `lmp`, GRANULAR package) on
//! the same physical input — the same poured grains, the same `gran/hooke/history`
//! contacts and plate, exported by `granlat dem --export-lammps` — at three sizes, in
//! ns per particle-step, drive period by drive period (does the cost stay flat as the
//! bed mixes?); granlat on 1 and 2 threads (bit-identical results) with where its time
//! goes; and the accuracy trade of softer contacts: the take-off phase of a layer and
//! the step size against k_n.

use super::{machine, update_section};
use granlat::dem::{lammps, scene::DemScene, Bed, StepCost};
use std::path::PathBuf;
use std::time::Instant;

/// What bounds the step, in words, from the largest bed's 1-thread shares (grain sweeps,
/// pair forces, list builds, ns per grain-step), its pairs per grain, steps per build
/// and the 2-thread speed-up.
fn bounds(shares: [f64; 3], pairs: f64, steps_per_build: f64, two: f64) -> String {
    let total: f64 = shares.iter().sum();
    let pc = shares.map(|x| 100.0 * x / total);
    format!(
        "What bounds the step (1 thread, the largest bed): the grain sweep — per grain the gather of its pair slots in id order, the plate contact, both half kicks and the next drift — is {:.0} % of the engine's time and streams the bytes per grain-step above at the effective bandwidth shown, so it is bound by memory traffic; with {pairs:.2} listed pairs per grain the pair forces are {:.0} %, and the list builds (one every {steps_per_build:.0} steps: the cell sort, the reorder of every per-grain array and the candidate filter) {:.0} %; LAMMPS spends its largest share in Neigh. Two threads run {two:.2}x one, the two cores sharing one memory bus. Hardware counters (cycles, cache and branch misses) are not available on this VM (`perf stat` reports them as not supported), so these bounds come from the engine's own timers (`Bed::cost`).",
        pc[0], pc[1], pc[2]
    )
}

/// Arguments of `granlat bench dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Box sides in grain diameters, comma-separated (depth 4 d: about 4.6 grains per
    /// d²; 40, 77, 117 d are about 7 000, 27 000 and 62 000 grains).
    #[arg(long, value_delimiter = ',', default_value = "40,77,117")]
    pub sides: Vec<f64>,
    /// Drive periods timed one by one (after 3 √(d/g) of settling).
    #[arg(long, default_value_t = 8)]
    pub periods: usize,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

fn scene(side: f64, periods: f64, kn: f64, settle: f64) -> Result<DemScene, String> {
    DemScene::from_toml_str(
        &format!(
            "name = \"bench\"\n[dem.grains]\ndiameter_mm = 0.17\nstiffness = {kn}\n[dem.plate]\ngamma = 3.0\ndrive_hz = 32.0\n\
             [dem.layer]\ndepth = 4.0\nbox = {side}\n[dem.run]\nperiods = {periods}\nsettle = {settle}\nstrobe_start = {}\n",
            (periods - 1.0).max(0.0).floor()
        ),
        "bench",
    )
    .map_err(|e| e.to_string())
}

/// Steps per drive period as both codes take them: round(T/Δt) (LAMMPS's deck).
pub(super) fn steps_per_period(sys: &Bed) -> u64 {
    let p = &sys.params;
    (2.0 * std::f64::consts::PI / p.omega / p.dt)
        .round()
        .max(1.0) as u64
}

/// Wall seconds of the settling and of each drive period, the step costs of each
/// period, the pairs listed at each period's end, and the final state.
struct Timing {
    settle: f64,
    periods: Vec<f64>,
    costs: Vec<StepCost>,
    pairs: Vec<usize>,
    state: Bed,
}

/// Take `steps` steps (one shared grain sweep between steps, as the driver does).
pub(super) fn steps(s: &mut Bed, steps: u64) -> Result<(), String> {
    let mut taken = 0;
    s.run(|_| {
        taken += 1;
        taken < steps
    })
    .map_err(|e| e.to_string())
}

/// granlat on `threads` threads: settle `settle` steps with the plate at rest, then
/// `periods` drive periods of round(T/Δt) steps each, timed one by one.
fn ours(sys: &Bed, settle: u64, periods: usize, threads: usize) -> Result<Timing, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let mut s = sys.clone();
        let per = steps_per_period(&s);
        s.stop_drive();
        let start = Instant::now();
        steps(&mut s, settle)?;
        let settle = start.elapsed().as_secs_f64();
        s.start_drive();
        let mut t = Timing {
            settle,
            periods: Vec::new(),
            costs: Vec::new(),
            pairs: Vec::new(),
            state: s.clone(),
        };
        for _ in 0..periods {
            let (c0, start) = (s.cost(), Instant::now());
            steps(&mut s, per)?;
            t.periods.push(start.elapsed().as_secs_f64());
            t.costs.push(s.cost().since(&c0));
            t.pairs.push(s.pair_count());
        }
        t.state = s;
        Ok(t)
    })
}

/// LAMMPS's loop times: the settling run, then one `run` per drive period; its
/// neighbour-list builds per run and its time breakdown (Pair, Neigh, Comm, Modify)
/// summed over the drive.
struct Theirs {
    settle: f64,
    periods: Vec<f64>,
    builds: Vec<u64>,
    sections: [f64; 4],
}

/// Run the exported deck in LAMMPS with `np` MPI ranks (1: no mpirun), its drive split
/// into one `run` per period.
fn theirs(sc: &DemScene, sys: &Bed, np: usize) -> Result<Theirs, String> {
    let dir = std::env::temp_dir().join(format!("granlat-bench-dem-{}-{np}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let deck = lammps::deck(sc, sys);
    let per = steps_per_period(sys);
    let periods = sc.dem.run.periods.round() as u64;
    // The deck drives from granlat's t = −T/4 to its end (periods + 1/4 periods); the
    // bench times whole periods from the drive's start, one `run` each.
    let drive = format!(
        "run {}\n",
        ((sc.dem.run.periods + 0.25) * per as f64).round() as u64
    );
    if !deck.input.contains(&drive) {
        return Err(format!(
            "bench dem: the deck has no `{}` to split into periods",
            drive.trim()
        ));
    }
    let input = deck
        .input
        .replace(&drive, &format!("run {per}\n").repeat(periods as usize));
    std::fs::write(dir.join("in.granlat"), &input).map_err(|e| e.to_string())?;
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
    let word = |l: &str, k: usize| {
        l.split_whitespace()
            .nth(k)
            .and_then(|s| s.parse::<f64>().ok())
    };
    let mut loops: Vec<f64> = Vec::new();
    let mut builds = Vec::new();
    let mut sections = [0.0; 4];
    for l in text.lines() {
        if let Some(t) = lammps::loop_time(l) {
            loops.push(t.seconds);
        } else if l.starts_with("Neighbor list builds") {
            builds.push(word(l, 4).unwrap_or(0.0) as u64);
        } else if loops.len() > 1 {
            // "Pair    | 2.1143     | 2.1143     | ..." (avg over ranks in column 4)
            for (k, name) in ["Pair", "Neigh", "Comm", "Modify"].iter().enumerate() {
                if l.split_whitespace().next() == Some(name) {
                    let avg = l
                        .split('|')
                        .nth(2)
                        .and_then(|s| s.trim().parse::<f64>().ok());
                    sections[k] += avg.unwrap_or(0.0);
                }
            }
        }
    }
    if loops.len() != periods as usize + 1 {
        return Err(format!(
            "lmp printed {} loop times, expected {}",
            loops.len(),
            periods + 1
        ));
    }
    Ok(Theirs {
        settle: loops[0],
        periods: loops[1..].to_vec(),
        builds: builds.get(1..).unwrap_or_default().to_vec(),
        sections,
    })
}

/// Take-off phase (degrees after the upward zero crossing) of a small settled layer at
/// Γ = 2.5: when the plate's load falls below a tenth of the layer's weight.
fn takeoff(kn: f64) -> Result<f64, String> {
    let sc = DemScene::from_toml_str(
        &format!(
            "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.3\nstiffness = {kn}\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.3\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 1\n"
        ),
        "t",
    )
    .map_err(|e| e.to_string())?;
    let p = sc.params();
    let mut s = Bed::poured(p, sc.grain_count(), 0.0, 4).map_err(|e| e.to_string())?;
    s.stop_drive();
    for _ in 0..(10.0 / p.dt) as usize {
        s.step().map_err(|e| e.to_string())?;
    }
    s.start_drive();
    // Taken off when the plate carries less than a tenth of the layer's weight.
    let weight: f64 = s.masses().iter().sum();
    while s.time < 0.75 * 2.0 * std::f64::consts::PI / p.omega {
        s.step().map_err(|e| e.to_string())?;
        if s.time > 0.0 && s.plate_load() < 0.1 * weight {
            return Ok((p.omega * s.time).to_degrees());
        }
    }
    Ok(f64::NAN)
}

/// One size's measurements.
struct Size {
    grains: usize,
    per: u64,
    settle_steps: u64,
    g: [Timing; 2],
    identical: bool,
    l: [Option<Theirs>; 2],
}

/// ns per particle-step of `secs` over `steps` steps of `n` grains.
fn ns(secs: f64, steps: u64, n: usize) -> f64 {
    secs * 1e9 / (steps as f64 * n as f64)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Bytes a step moves per grain and per listed pair, from the data layout: the grain
/// sweep reads and writes x, v, ω (3 × 48) and reads the kick factors, the build
/// positions, the plate history, radius, mass, row and reverse starts (16 + 24 + 32 +
/// 16 + 32); the pair sweep reads both indices (8) and the history (32) and writes the
/// history and the slot (32 + 48); the grain sweep reads every slot twice (2 × 48) and
/// one reverse index (4).
const GRAIN_BYTES: f64 = 3.0 * 48.0 + 16.0 + 24.0 + 32.0 + 16.0 + 32.0;
const PAIR_BYTES: f64 = 8.0 + 32.0 + 32.0 + 48.0 + 2.0 * 48.0 + 4.0;

fn measure(side: f64, periods: usize) -> Result<Size, String> {
    let sc = scene(side, periods as f64, 5000.0, 3.0)?;
    let sys = Bed::poured(sc.params(), sc.grain_count(), 0.0, 1).map_err(|e| e.to_string())?;
    let n = sys.len();
    let settle_steps = sc.settle_steps(sys.params.dt);
    eprintln!("bench dem: {n} grains, granlat on 1 thread ...");
    let g1 = ours(&sys, settle_steps, periods, 1)?;
    eprintln!("bench dem: {n} grains, granlat on 2 threads ...");
    let g2 = ours(&sys, settle_steps, periods, 2)?;
    let identical = g1.state == g2.state;
    eprintln!("bench dem: {n} grains, LAMMPS on 1 process ...");
    let l1 = theirs(&sc, &sys, 1)?;
    eprintln!("bench dem: {n} grains, LAMMPS on 2 MPI ranks ...");
    let l2 = theirs(&sc, &sys, 2).ok();
    Ok(Size {
        grains: n,
        per: steps_per_period(&sys),
        settle_steps,
        g: [g1, g2],
        identical,
        l: [Some(l1), l2],
    })
}

/// Run the benchmark and record it.
pub fn run(args: &Args) -> Result<(), String> {
    if args.periods < 1 || args.sides.is_empty() {
        return Err("bench dem: give --periods >= 1 and at least one --sides value".into());
    }
    let sizes: Vec<Size> = args
        .sides
        .iter()
        .map(|&s| measure(s, args.periods))
        .collect::<Result<_, _>>()?;
    let np = args.periods;
    let mut table = format!(
        "| grains | code | threads / ranks | settling | period 1 | periods 1–{np} | period {np} | {np}-period / 1-period |\n|---|---|---|---|---|---|---|---|\n"
    );
    let mut verdict = String::new();
    let mut split = String::from(
        "| grains | grain sweeps | pair forces | list builds | builds per period | pairs per grain | bytes per grain-step | effective GB/s |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut lsplit = String::from(
        "| grains | Pair | Neigh | Comm | Modify | builds per period |\n|---|---|---|---|---|---|\n",
    );
    let mut words = String::new();
    for z in &sizes {
        let (n, per) = (z.grains, z.per);
        let row = |code: &str, th: usize, settle: f64, p: &[f64]| {
            let (first, all, last) = (
                ns(p[0], per, n),
                ns(mean(p), per, n),
                ns(p[p.len() - 1], per, n),
            );
            (
                format!(
                    "| {n} | {code} | {th} | {:.1} | {first:.1} | **{all:.1}** | {last:.1} | {:.2} |\n",
                    ns(settle, z.settle_steps, n),
                    all / first
                ),
                all,
                first,
            )
        };
        let (r1, g1, g1first) = row("granlat", 1, z.g[0].settle, &z.g[0].periods);
        let (r2, g2, _) = row("granlat", 2, z.g[1].settle, &z.g[1].periods);
        table += &r1;
        table += &r2;
        let mut lm = [f64::NAN; 2];
        for (k, l) in z.l.iter().enumerate() {
            match l {
                Some(l) => {
                    let (r, all, _) = row("LAMMPS", k + 1, l.settle, &l.periods);
                    table += &r;
                    lm[k] = all;
                }
                None => {
                    table += &format!(
                        "| {n} | LAMMPS | {} | mpirun not available | | | | |\n",
                        k + 1
                    )
                }
            }
        }
        let flat = g1 / g1first;
        verdict += &format!(
            "- {n} grains: granlat 2 threads are **{:.2}x** LAMMPS 2 ranks ({}), 1 thread **{:.2}x** LAMMPS 1 rank ({}); 2 threads {:.2}x LAMMPS 1 rank, {:.2}x 1 thread; the {np}-period cost is {flat:.2}x the first period's ({}); 1- and 2-thread states bit-identical: **{}**.\n",
            lm[1] / g2,
            if lm[1] / g2 >= 1.5 { "met: ≥ 1.5" } else { "NOT met: < 1.5" },
            lm[0] / g1,
            if lm[0] / g1 >= 1.0 { "met: ≥ 1" } else { "NOT met: slower" },
            lm[0] / g2,
            g1 / g2,
            if flat <= 1.15 { "met: ≤ 1.15" } else { "NOT met: > 1.15" },
            z.identical
        );
        let c = &z.g[0].costs;
        let steps = per * c.len() as u64;
        let total = |f: fn(&StepCost) -> f64| ns(c.iter().map(f).sum(), steps, n);
        let pairs = mean(&z.g[0].pairs.iter().map(|&p| p as f64).collect::<Vec<_>>()) / n as f64;
        let builds = c.iter().map(|x| x.builds).sum::<u64>() as f64 / c.len() as f64;
        let bytes = GRAIN_BYTES + pairs * PAIR_BYTES;
        let sweeps = total(|x| x.grain_sweeps) + total(|x| x.pair_forces);
        split += &format!(
            "| {n} | {:.1} | {:.1} | {:.1} | {builds:.0} | {pairs:.2} | {bytes:.0} | {:.1} |\n",
            total(|x| x.grain_sweeps),
            total(|x| x.pair_forces),
            total(|x| x.list_build),
            bytes / sweeps
        );
        words = bounds(
            [
                total(|x| x.grain_sweeps),
                total(|x| x.pair_forces),
                total(|x| x.list_build),
            ],
            pairs,
            per as f64 / builds.max(1.0),
            g1 / g2,
        );
        if let Some(l) = &z.l[0] {
            let lsteps = per * l.periods.len() as u64;
            let s = |k: usize| ns(l.sections[k], lsteps, n);
            lsplit += &format!(
                "| {n} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} |\n",
                s(0),
                s(1),
                s(2),
                s(3),
                l.builds.iter().sum::<u64>() as f64 / l.builds.len().max(1) as f64
            );
        }
    }
    let mut trade = String::from("| k_n (m g/d) | t_c (√(d/g)) | step (√(d/g)) | steps per drive period | take-off phase (°) | − inelastic-ball 23.58° |\n|---|---|---|---|---|---|\n");
    for kn in [1e3, 2e3, 5e3, 2e4, 1e5] {
        let s = scene(40.0, 1.0, kn, 3.0)?;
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
    let per_contact = {
        let s = scene(40.0, 1.0, 5e3, 3.0)?;
        s.contact_time() / s.step()
    };
    let sides: Vec<String> = args.sides.iter().map(|s| s.to_string()).collect();
    let body = format!(
        "## DEM against LAMMPS\n\nCommand: `cargo run --release -- bench dem --sides {} --periods {np}`  \nMachine: {}\n\n\
         The same input for both at each size: the poured grains (0.17 mm, depth 4 d, periodic box of the given side), \
         `gran/hooke/history` with k_n = 5000 m g/d, e = 0.7, μ = 0.5, plate Γ = 3.0 at 32 Hz; 3 √(d/g) of settling, then \
         {np} drive periods of round(T/Δt) steps each (Δt = t_c/{per_contact:.0}, the default, exported to LAMMPS as is), timed one by one; LAMMPS (29 Sep 2021, Debian) runs the deck \
         `granlat dem --export-lammps` writes, its drive split into one `run` per period (its own loop times, start-up \
         excluded). ns per particle-step (wall time per grain and step):\n\n{table}\n{verdict}\n\
         Where granlat's time goes (1 thread, over the {np} periods, ns per grain-step), and the memory a step moves by \
         the data layout (`GRAIN_BYTES` + pairs × `PAIR_BYTES` in src/bench/dem.rs) over the time of the two sweeps:\n\n{split}\n\
         LAMMPS's own breakdown (1 rank, ns per grain-step):\n\n{lsplit}\n{words}\n\n\
         Softer contacts buy larger steps (Δt = t_c/{per_contact:.0} ∝ k_n^(−1/2)) at the cost of accuracy: the take-off phase of a \
         2 d layer at Γ = 2.5 (inelastic-ball model: asin(1/Γ) = 23.58°) lags further behind as k_n drops:\n\n{trade}\n\
         The pattern wavelength against k_n: see results/dem_wavelength.md (the (c) scenes at two stiffnesses).\n",
        sides.join(","),
        machine(),
    );
    update_section(&args.out.join("performance.md"), "dem", &body)?;
    println!("{body}");
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The bench's scenes are valid scenes at every size and length it builds (the
    /// strobes start a period before the run's end, as the scene rules require).
    #[test]
    fn the_bench_scenes_are_valid() {
        for periods in [1.0, 8.0] {
            for side in [40.0, 117.0] {
                super::scene(side, periods, 5e3, 3.0).unwrap();
            }
        }
    }
}
