//! `granlat bench tradeoff`: the speed/accuracy trade of every integrator, measured.
//!
//! Reference problem: a 34 x 34 periodic lattice (f_BZ = 2 Hz, k2/k1 = 0.37), FM forcing
//! (h = 0.1, f_mr = 2 Hz, just above the principal-tongue threshold of the 1 Hz modes),
//! light damping γ = 0.3 s⁻¹, from a thermal draw (k_BT = 0.1, every mode excited), for
//! 300 forcing periods (150 s), with the harmonic law and with the geometric law and a
//! quartic term β = 20 (the anharmonic scenes; at this temperature the quartic term
//! shifts the bond stiffness by a few per cent). Error: relative 2-norm of the final
//! state (u, u̇/ω_max) against dop853 at rtol = atol = 1e-13. Time: median of repeated
//! runs. SciPy's solve_ivp (DOP853; sparse matrix–vector right-hand side for the harmonic
//! law, numpy `np.roll` stencil for the geometric one) runs the identical problems in the
//! same invocation, and both sides time one right-hand-side evaluation alone. Last, the
//! cost of dop853 against the lattice size (34, 128, 512 by default) and of the force
//! stencil on one thread and on all.

use super::{median_seconds, update_section, Scratch};
use granlat::dynamics::forces::Kernel;
use granlat::dynamics::integrate::dormand_prince::FirstOrder;
use granlat::dynamics::integrate::{self, adaptive, Method, Recorder, RunStats, Settings};
use granlat::dynamics::{initial, State};
use granlat::dynamics::{Forcing, System};
use granlat::io::{self, num, Csv};
use granlat::lattice::Boundary;
use granlat::lattice::{Lattice, Springs};
use granlat::modes::dense::stiffness_entries;
use std::path::PathBuf;
use std::process::Command;

mod report;

use report::report;
pub use report::{fastest_at_or_below, modal_line};

/// Arguments of `granlat bench tradeoff`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Timed repetitions per point (median reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub repeats: u32,
    /// Simulated time in s (default 150 s = 300 forcing periods).
    #[arg(long, default_value_t = 150.0)]
    pub duration: f64,
    /// Python interpreter with numpy and scipy; "none" skips the SciPy side.
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// Lattice sides for the cost-against-size table (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "34,128,512")]
    pub sizes: Vec<usize>,
    /// Folder for tradeoff.csv, tradeoff.png, tradeoff_quartic.png and performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

const SCRIPT: &str = include_str!("../scipy_dop853.py");

pub use granlat::plot::tradeoff::Point;

/// The force law of a benchmark problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// Linearized harmonic springs.
    Harmonic,
    /// Geometric central springs with the quartic term β = [`QUARTIC`].
    Quartic,
}

/// β of the quartic problem.
pub const QUARTIC: f64 = 20.0;

impl Law {
    fn name(self) -> &'static str {
        match self {
            Law::Harmonic => "harmonic",
            Law::Quartic => "quartic",
        }
    }
}

/// The reference problem on an n x n lattice (the bench's is n = 34).
pub fn problem(n: usize, duration: f64, law: Law) -> (System, State, Settings) {
    let k1 = (std::f64::consts::PI * 2.0).powi(2);
    let lattice = Lattice {
        size: n,
        spacing: 1.0,
        mass: 1.0,
        boundary: Boundary::Periodic,
        springs: Springs {
            k1,
            k2: 0.37 * k1,
            quartic: if law == Law::Quartic { QUARTIC } else { 0.0 },
        },
    };
    let forcing = Forcing {
        depth: 0.1,
        omega: 2.0 * std::f64::consts::PI * 2.0,
        phase: 0.0,
    };
    let system = System::new(lattice, 0.3, Some(forcing), None);
    // A thermal draw needs no bath in the dynamics: it is only the initial state.
    let state = initial::thermal(&system, 0.1, 1).unwrap_or_else(|_| State::rest(system.dof()));
    let settings = Settings {
        method: Method::Dop853,
        step: 1.0,
        tolerance: 1e-13,
        sample_hz: 1.0 / duration,
        samples: 1,
    };
    (system, state, settings)
}

fn final_state(
    system: &System,
    s0: &State,
    settings: &Settings,
) -> Result<(State, RunStats), String> {
    let mut s = s0.clone();
    let mut rec = Recorder::default();
    let stats = integrate::run(
        system,
        system.omega_max_forced(),
        settings,
        &mut s,
        &mut rec,
    )
    .map_err(|e| e.to_string())?;
    Ok((s, stats))
}

/// Relative error of (u, v/ω) against the reference.
fn rel_error(s: &State, r: &State, omega: f64) -> f64 {
    let sq = |a: &[f64], b: Option<&[f64]>, w: f64| -> f64 {
        a.iter()
            .enumerate()
            .map(|(i, x)| ((x - b.map_or(0.0, |b| b[i])) * w).powi(2))
            .sum()
    };
    let num = sq(&s.u, Some(&r.u), 1.0) + sq(&s.v, Some(&r.v), 1.0 / omega);
    let den = sq(&r.u, None, 1.0) + sq(&r.v, None, 1.0 / omega);
    (num / den).sqrt()
}

/// What one law's measurements hold.
struct LawRun {
    law: Law,
    points: Vec<Point>,
    scipy: Vec<Point>,
    scipy_rhs_us: Option<f64>,
    rhs: RhsCost,
}

/// µs per force evaluation (accelerations φ F/m) of the 34 x 34 problem, median.
#[derive(Debug, Clone, Copy)]
struct RhsCost {
    gather: f64,
    stencil: f64,
    baseline: f64,
    /// The whole first-order right-hand side (u̇ = v, v̇ = a − γ v) with the stencil.
    first_order: f64,
    /// The Nyström form's right-hand side e^{qτ}(a + q² u): the stencil with its
    /// restoring term, on the displacements u alone.
    nystrom: f64,
}

/// Time `f` per call in µs: median over `repeats` batches of calls lasting ≳ 50 ms.
fn micros_per_call(repeats: usize, mut f: impl FnMut()) -> f64 {
    let start = std::time::Instant::now();
    let mut calls = 0u64;
    while start.elapsed().as_secs_f64() < 0.05 {
        f();
        calls += 1;
    }
    let batch = calls.max(1);
    1e6 * median_seconds(repeats.max(3), || {
        for _ in 0..batch {
            f();
        }
    }) / batch as f64
}

fn rhs_cost(system: &System, s0: &State, repeats: usize) -> RhsCost {
    let mut out = vec![0.0; system.dof()];
    let f = &system.forces;
    let mut time = |k: Kernel| {
        micros_per_call(repeats, || {
            f.forces_with(k, std::hint::black_box(&s0.u), 0.9, &mut out)
        })
    };
    let (gather, stencil, baseline) = (
        time(Kernel::Gather),
        time(Kernel::Auto),
        time(Kernel::StencilBaseline),
    );
    // The right-hand side the adaptive pairs call.
    let rhs = adaptive::Lattice::new(system, system.dof());
    let y: Vec<f64> = s0.u.iter().chain(&s0.v).copied().collect();
    let mut dy = vec![0.0; y.len()];
    let first_order = micros_per_call(repeats, || rhs.rhs(0.3, std::hint::black_box(&y), &mut dy));
    let q = 0.5 * system.damping;
    let nystrom = micros_per_call(repeats, || {
        system.accelerations_affine(std::hint::black_box(&s0.u), 0.3, 1.1, 1.1 * q * q, &mut out)
    });
    RhsCost {
        gather,
        stencil,
        baseline,
        first_order,
        nystrom,
    }
}

/// The integrators and settings of the work-precision ladder.
fn ladder() -> Vec<(Method, &'static [f64])> {
    vec![
        (
            Method::Verlet,
            &[0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625],
        ),
        (Method::Yoshida4, &[0.04, 0.02, 0.01, 0.005, 0.0025]),
        (Method::Rk4, &[0.04, 0.02, 0.01, 0.005, 0.0025]),
        (Method::Dopri5, &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]),
        (Method::Dop853, &[1e-4, 1e-6, 1e-8, 1e-10, 1e-11, 1e-12]),
        (
            Method::Dop853Nystrom,
            &[1e-4, 1e-6, 1e-8, 1e-10, 1e-11, 1e-12],
        ),
        (Method::OdeSolversDop853, &[1e-4, 1e-6, 1e-8, 1e-10]),
    ]
}

fn measure_law(args: &Args, law: Law) -> Result<LawRun, String> {
    let (system, s0, base) = problem(34, args.duration, law);
    let omega = system.omega_max_forced();
    let repeats = args.repeats as usize;
    let tag = law.name();
    eprintln!("bench tradeoff [{tag}]: reference (dop853 at 1e-13) ...");
    let (reference, _) = final_state(&system, &s0, &base)?;
    let mut points = Vec::new();
    for (method, values) in ladder() {
        for &v in values {
            eprintln!("bench tradeoff [{tag}]: {} at {v:e} ...", method.name());
            let mut settings = Settings { method, ..base };
            if method.is_fixed_step() {
                settings.step = v;
            } else {
                settings.tolerance = v;
            }
            let (s, stats) = final_state(&system, &s0, &settings)?;
            let seconds = median_seconds(repeats, || final_state(&system, &s0, &settings));
            points.push(Point {
                integrator: method.name().into(),
                setting: v,
                error: rel_error(&s, &reference, omega),
                seconds,
                rhs_evaluations: stats.rhs_evaluations,
            });
        }
    }
    if law == Law::Harmonic {
        // The modal tier (final state only: cost independent of the run's length).
        eprintln!("bench tradeoff [{tag}]: modal tier ...");
        let modal = granlat::modal::Modal::new(&system).map_err(|e| e.to_string())?;
        let m_state = modal.state_at(&s0, args.duration);
        let m_seconds = median_seconds(repeats, || {
            granlat::modal::Modal::new(&system).map(|m| m.state_at(&s0, args.duration))
        });
        points.push(Point {
            integrator: "modal (tier 1)".into(),
            setting: 0.0,
            error: rel_error(&m_state, &reference, omega),
            seconds: m_seconds,
            rhs_evaluations: 0,
        });
    }
    eprintln!("bench tradeoff [{tag}]: µs per right-hand side ...");
    let rhs = rhs_cost(&system, &s0, repeats);
    let (scipy, scipy_rhs_us) = if args.python == "none" {
        (Vec::new(), None)
    } else {
        scipy_side(args, &system, &s0, &reference, omega)?
    };
    Ok(LawRun {
        law,
        points,
        scipy,
        scipy_rhs_us,
        rhs,
    })
}

/// The methods of the cost-against-size table.
const SIZE_METHODS: [Method; 2] = [Method::Dop853, Method::Dop853Nystrom];

/// One row of the cost-against-size table: per method of [`SIZE_METHODS`] the median
/// wall time and the work, then the stencil alone.
struct SizeRow {
    n: usize,
    runs: Vec<(f64, RunStats)>,
    stencil_one: f64,
    stencil_all: f64,
}

fn measure_sizes(args: &Args) -> Result<Vec<SizeRow>, String> {
    let duration = 10.0;
    let mut rows = Vec::new();
    for &n in &args.sizes {
        let (system, s0, mut settings) = problem(n, duration, Law::Harmonic);
        settings.tolerance = 1e-8;
        let mut runs = Vec::new();
        for method in SIZE_METHODS {
            eprintln!(
                "bench tradeoff: {} at 1e-8 on {n}x{n}, {duration} s ...",
                method.name()
            );
            let settings = Settings { method, ..settings };
            let (_, stats) = final_state(&system, &s0, &settings)?;
            let seconds = median_seconds(args.repeats as usize, || {
                final_state(&system, &s0, &settings)
            });
            runs.push((seconds, stats));
        }
        let mut out = vec![0.0; system.dof()];
        let mut on = |threads: usize| -> Result<f64, String> {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| e.to_string())?;
            Ok(pool.install(|| {
                micros_per_call(args.repeats as usize, || {
                    system.forces.forces(&s0.u, 1.0, &mut out)
                })
            }))
        };
        let stencil_one = on(1)?;
        let stencil_all = on(std::thread::available_parallelism().map_or(1, |c| c.get()))?;
        rows.push(SizeRow {
            n,
            runs,
            stencil_one,
            stencil_all,
        });
    }
    Ok(rows)
}

/// Run the ladders, the SciPy side, the sizes, and write the outputs.
pub fn run(args: &Args) -> Result<(), String> {
    let runs = [
        measure_law(args, Law::Harmonic)?,
        measure_law(args, Law::Quartic)?,
    ];
    let sizes = measure_sizes(args)?;
    let mut csv = Csv::new(&[
        "problem",
        "integrator",
        "setting",
        "error",
        "seconds",
        "rhs_evaluations",
    ]);
    for r in &runs {
        for p in r.points.iter().chain(&r.scipy) {
            csv.row(&[
                &r.law.name(),
                &p.integrator,
                &num(p.setting),
                &num(p.error),
                &num(p.seconds),
                &p.rhs_evaluations,
            ]);
        }
    }
    io::ensure_dir(&args.out).map_err(|e| e.to_string())?;
    csv.write(&args.out.join("tradeoff.csv"))
        .map_err(|e| e.to_string())?;
    for r in &runs {
        let file = match r.law {
            Law::Harmonic => "tradeoff",
            Law::Quartic => "tradeoff_quartic",
        };
        let title = format!(
            "Work-precision: 34×34 FM-forced damped {} lattice, {} s ({} forcing periods)",
            r.law.name(),
            args.duration,
            args.duration * 2.0
        );
        let all: Vec<Point> = r.points.iter().chain(&r.scipy).cloned().collect();
        let fig = granlat::plot::render(
            &format!("{file}.png"),
            granlat::plot::tradeoff::SIZE,
            |d| granlat::plot::tradeoff::draw(d, &all, &title),
            |d| granlat::plot::tradeoff::draw(d, &all, &title),
        )
        .map_err(|e| e.to_string())?;
        io::write_atomic(&args.out.join(format!("{file}.png")), &fig.png)
            .map_err(|e| e.to_string())?;
        io::write_atomic(&args.out.join(format!("{file}.svg")), fig.svg.as_bytes())
            .map_err(|e| e.to_string())?;
    }
    let body = report(args, &runs, &sizes);
    update_section(&args.out.join("performance.md"), "tradeoff", &body)?;
    println!("{body}");
    Ok(())
}

/// Export the problem, run the SciPy script, collect its points and its µs per
/// right-hand side.
fn scipy_side(
    args: &Args,
    system: &System,
    s0: &State,
    reference: &State,
    omega: f64,
) -> Result<(Vec<Point>, Option<f64>), String> {
    let scratch = Scratch::new("bench-tradeoff")?;
    let d = &scratch.0;
    let entries = stiffness_entries(&system.lattice);
    let col = |f: &dyn Fn(&(usize, usize, f64)) -> f64| entries.iter().map(f).collect::<Vec<f64>>();
    let w = |name: &str, data: &[f64]| {
        io::write_npy(&d.join(format!("{name}.npy")), &[data.len()], data)
            .map_err(|e| e.to_string())
    };
    w("k_row", &col(&|e| e.0 as f64))?;
    w("k_col", &col(&|e| e.1 as f64))?;
    w("k_val", &col(&|e| e.2))?;
    let y0: Vec<f64> = s0.u.iter().chain(&s0.v).copied().collect();
    let yr: Vec<f64> = reference.u.iter().chain(&reference.v).copied().collect();
    w("y0", &y0)?;
    w("reference", &yr)?;
    let f = system.forcing.unwrap_or(Forcing {
        depth: 0.0,
        omega: 0.0,
        phase: 0.0,
    });
    let l = &system.lattice;
    let params = serde_json::json!({
        "dof": system.dof(), "side": l.size, "inv_m": 1.0 / l.mass, "gamma": system.damping,
        "depth": f.depth, "omega": f.omega, "phase": f.phase, "t_end": args.duration, "omega_max": omega,
        "k1": l.springs.k1, "k2": l.springs.k2, "quartic": l.springs.quartic, "spacing": l.spacing,
    });
    io::write_json(&d.join("params.json"), &params).map_err(|e| e.to_string())?;
    let tols = "1e-4,1e-6,1e-8,1e-10";
    eprintln!("bench tradeoff: SciPy solve_ivp DOP853 at {tols} ...");
    let out = Command::new(&args.python)
        .arg("-c")
        .arg(SCRIPT)
        .arg(d)
        .arg(args.repeats.to_string())
        .arg(tols)
        .output()
        .map_err(|e| format!("cannot run {}: {e} (install Python 3, `pip install numpy scipy`, or pass --python none)", args.python))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "the SciPy side failed: {} — `pip install numpy scipy`, or pass --python none",
            err.lines().last().unwrap_or("")
        ));
    }
    let mut points = Vec::new();
    let mut rhs_us = None;
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("SciPy side output: {e}"))?;
        if let Some(us) = v["rhs_us"].as_f64() {
            rhs_us = Some(us);
            continue;
        }
        points.push(Point {
            integrator: format!("scipy-dop853 ({})", v["scipy"].as_str().unwrap_or("?")),
            setting: v["tolerance"].as_f64().unwrap_or(0.0),
            error: v["error"].as_f64().unwrap_or(f64::NAN),
            seconds: v["seconds"].as_f64().unwrap_or(f64::NAN),
            rhs_evaluations: v["rhs_evaluations"].as_u64().unwrap_or(0),
        });
    }
    Ok((points, rhs_us))
}
