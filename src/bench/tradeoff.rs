//! `granlat bench tradeoff`: the speed/accuracy trade of every integrator, measured.
//!
//! Reference problem: a 34 x 34 periodic harmonic lattice (f_BZ = 2 Hz, k2/k1 = 0.37),
//! FM forcing (h = 0.1, f_mr = 2 Hz, just above the principal-tongue threshold of the
//! 1 Hz modes), light damping γ = 0.3 s⁻¹, from a thermal draw (k_BT = 0.1, every mode
//! excited), for 300 forcing periods (150 s). Error: relative 2-norm of the final state
//! (u, u̇/ω_max) against dop853 at rtol = atol = 1e-13. Time: median of repeated runs.
//! SciPy's solve_ivp (DOP853, sparse numpy right-hand side) runs the identical problem
//! in the same invocation.

use super::{machine, median_seconds, update_section, Scratch};
use granlat::dynamics::initial::{self, State};
use granlat::dynamics::integrate::{self, Method, Recorder, RunStats, Settings};
use granlat::dynamics::{Forcing, System};
use granlat::io::{self, num, Csv};
use granlat::lattice::{Lattice, Springs};
use granlat::modes::dense::stiffness_entries;
use granlat::scene::Boundary;
use std::path::PathBuf;
use std::process::Command;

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
    /// Folder for tradeoff.csv, tradeoff.png and performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

const SCRIPT: &str = include_str!("scipy_dop853.py");

pub use granlat::plot::tradeoff::Point;

/// The reference problem.
pub fn problem(duration: f64) -> (System, State, Settings) {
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

/// Run the ladder, the SciPy side, and write the outputs.
pub fn run(args: &Args) -> Result<(), String> {
    let (system, s0, base) = problem(args.duration);
    let omega = system.omega_max_forced();
    eprintln!("bench tradeoff: reference (dop853 at 1e-13) ...");
    let (reference, _) = final_state(&system, &s0, &base)?;
    let repeats = args.repeats as usize;
    let ladders: [(Method, &[f64]); 5] = [
        (
            Method::Verlet,
            &[0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625],
        ),
        (Method::Yoshida4, &[0.04, 0.02, 0.01, 0.005, 0.0025]),
        (Method::Rk4, &[0.04, 0.02, 0.01, 0.005, 0.0025]),
        (Method::Dopri5, &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]),
        (Method::Dop853, &[1e-4, 1e-6, 1e-8, 1e-10, 1e-11, 1e-12]),
    ];
    let mut points = Vec::new();
    for (method, values) in ladders {
        for &v in values {
            eprintln!("bench tradeoff: {} at {v:e} ...", method.name());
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
    // The modal tier (final state only: cost independent of the run's length).
    eprintln!("bench tradeoff: modal tier ...");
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
    let scipy = if args.python == "none" {
        Vec::new()
    } else {
        scipy_side(args, &system, &s0, &reference, omega)?
    };
    points.extend(scipy.iter().cloned());

    let mut csv = Csv::new(&[
        "integrator",
        "setting",
        "error",
        "seconds",
        "rhs_evaluations",
    ]);
    for p in &points {
        csv.row(&[
            &p.integrator,
            &num(p.setting),
            &num(p.error),
            &num(p.seconds),
            &p.rhs_evaluations,
        ]);
    }
    io::ensure_dir(&args.out).map_err(|e| e.to_string())?;
    csv.write(&args.out.join("tradeoff.csv"))
        .map_err(|e| e.to_string())?;
    let title = format!(
        "Work-precision: 34×34 FM-forced damped lattice, {} s ({} forcing periods)",
        args.duration,
        args.duration * 2.0
    );
    let fig = granlat::plot::render(
        "tradeoff.png",
        granlat::plot::tradeoff::SIZE,
        |r| granlat::plot::tradeoff::draw(r, &points, &title),
        |r| granlat::plot::tradeoff::draw(r, &points, &title),
    )
    .map_err(|e| e.to_string())?;
    io::write_atomic(&args.out.join("tradeoff.png"), &fig.png).map_err(|e| e.to_string())?;
    io::write_atomic(&args.out.join("tradeoff.svg"), fig.svg.as_bytes())
        .map_err(|e| e.to_string())?;
    let body = report(args, &points, &scipy);
    update_section(&args.out.join("performance.md"), "tradeoff", &body)?;
    println!("{body}");
    Ok(())
}

/// Export the problem, run the SciPy script, collect its points.
fn scipy_side(
    args: &Args,
    system: &System,
    s0: &State,
    reference: &State,
    omega: f64,
) -> Result<Vec<Point>, String> {
    let scratch = Scratch::new("bench-tradeoff")?;
    let d = &scratch.0;
    let entries = stiffness_entries(&system.lattice);
    let col = |f: &dyn Fn(&(usize, usize, f64)) -> f64| entries.iter().map(f).collect::<Vec<f64>>();
    let w = |name: &str, data: &[f64]| {
        io::write_atomic(
            &d.join(format!("{name}.npy")),
            &io::npy_f64(&[data.len()], data),
        )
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
    let params = serde_json::json!({
        "dof": system.dof(), "inv_m": 1.0 / system.lattice.mass, "gamma": system.damping,
        "depth": f.depth, "omega": f.omega, "phase": f.phase, "t_end": args.duration, "omega_max": omega,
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
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|line| {
            let v: serde_json::Value =
                serde_json::from_str(line).map_err(|e| format!("SciPy side output: {e}"))?;
            Ok(Point {
                integrator: format!("scipy-dop853 ({})", v["scipy"].as_str().unwrap_or("?")),
                setting: v["tolerance"].as_f64().unwrap_or(0.0),
                error: v["error"].as_f64().unwrap_or(f64::NAN),
                seconds: v["seconds"].as_f64().unwrap_or(f64::NAN),
                rhs_evaluations: v["rhs_evaluations"].as_u64().unwrap_or(0),
            })
        })
        .collect()
}

/// Time granlat needs to reach error ≤ `err`: the fastest point of any integrator with
/// error ≤ err, or, between points, log-log interpolation along each integrator's curve.
fn best_time_at(points: &[Point], err: f64) -> Option<(f64, String)> {
    let mut best: Option<(f64, String)> = None;
    let names: Vec<&str> = {
        let mut v: Vec<&str> = points
            .iter()
            .filter(|p| !p.integrator.starts_with("scipy") && !p.integrator.starts_with("modal"))
            .map(|p| p.integrator.as_str())
            .collect();
        v.dedup();
        v
    };
    for name in names {
        let mut curve: Vec<&Point> = points
            .iter()
            .filter(|p| p.integrator == name && p.error > 0.0)
            .collect();
        curve.sort_by(|a, b| b.error.total_cmp(&a.error));
        for w in curve.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.error >= err && err >= b.error {
                let f = (err.ln() - a.error.ln()) / (b.error.ln() - a.error.ln());
                let t = (a.seconds.ln() + f * (b.seconds.ln() - a.seconds.ln())).exp();
                if best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                    best = Some((t, name.to_string()));
                }
            }
        }
    }
    best
}

/// The fastest integrator point whose error is at most `err`, or else the most accurate
/// one (then the comparison is a lower bound on the other's advantage).
pub fn fastest_at_or_below(points: &[Point], err: f64) -> Option<(&Point, bool)> {
    let integrators = || {
        points
            .iter()
            .filter(|p| !p.integrator.starts_with("scipy") && !p.integrator.starts_with("modal"))
    };
    integrators()
        .filter(|p| p.error <= err)
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds))
        .map(|p| (p, true))
        .or_else(|| {
            integrators()
                .min_by(|a, b| a.error.total_cmp(&b.error))
                .map(|p| (p, false))
        })
}

/// One line comparing the modal point with the integrators.
pub fn modal_line(points: &[Point]) -> String {
    let Some(m) = points.iter().find(|p| p.integrator.starts_with("modal")) else {
        return String::new();
    };
    match fastest_at_or_below(points, m.error) {
        Some((p, true)) => format!(
            "Modal tier: error {:.1e} in {:.4} s; the fastest integrator at that error or better is {} at {:e} ({:.1e}, {:.3} s): **{:.0}x** faster.\n",
            m.error, m.seconds, p.integrator, p.setting, p.error, p.seconds, p.seconds / m.seconds
        ),
        Some((p, false)) => format!(
            "Modal tier: error {:.1e} in {:.4} s; no integrator reached that error — the most accurate, {} at {:e}, has error {:.1e} in {:.3} s: the modal tier is **{:.0}x** faster *and* more accurate (a lower bound at equal error).\n",
            m.error, m.seconds, p.integrator, p.setting, p.error, p.seconds, p.seconds / m.seconds
        ),
        None => String::new(),
    }
}

fn report(args: &Args, points: &[Point], scipy: &[Point]) -> String {
    let mut s = format!(
        "## Integrators: speed/accuracy trade and SciPy at equal error\n\n\
         Command: `cargo run --release -- bench tradeoff --repeats {}`  \nMachine: {}  \n\
         Problem: 34x34 periodic harmonic lattice (4624 ODEs as first-order system), f_BZ = 2 Hz, \
         FM depth h = 0.1 at f_mr = 2 Hz, γ = 0.3 s⁻¹, thermal initial state, {} s. Error = relative \
         2-norm of the final (u, u̇/ω_max) against dop853 at 1e-13; time = median of {} runs. \
         Table and plot: `results/tradeoff.csv`, `results/tradeoff.png`.\n\n",
        args.repeats,
        machine(),
        args.duration,
        args.repeats
    );
    s += &modal_line(points);
    s += "\n";
    if scipy.is_empty() {
        s += "SciPy side skipped (--python none).\n";
        return s;
    }
    s += "| SciPy DOP853 tol | SciPy error | SciPy (s) | granlat dop853 same tol: error, s | ratio (same method) | granlat fastest at SciPy's error | ratio (equal error) |\n|---|---|---|---|---|---|---|\n";
    let mut ratios = Vec::new();
    for p in scipy {
        let same = points
            .iter()
            .find(|q| q.integrator == "dop853" && (q.setting - p.setting).abs() < 1e-3 * p.setting);
        let best = best_time_at(points, p.error);
        let same_txt = same.map_or("—".into(), |q| {
            format!("{:.1e}, {:.3}", q.error, q.seconds)
        });
        let same_ratio = same.map_or("—".into(), |q| format!("{:.0}x", p.seconds / q.seconds));
        let (best_txt, best_ratio) = match &best {
            Some((t, name)) => {
                ratios.push(p.seconds / t);
                (
                    format!("{name}, {t:.4} s"),
                    format!("**{:.0}x**", p.seconds / t),
                )
            }
            None => ("outside granlat's measured range".into(), "—".into()),
        };
        s += &format!(
            "| {:.0e} | {:.1e} | {:.3} | {same_txt} | {same_ratio} | {best_txt} | {best_ratio} |\n",
            p.setting, p.error, p.seconds
        );
    }
    if let Some(m) = points.iter().find(|p| p.integrator.starts_with("modal")) {
        let r: Vec<f64> = scipy
            .iter()
            .filter(|p| p.error >= m.error)
            .map(|p| p.seconds / m.seconds)
            .collect();
        if let (Some(lo), Some(hi)) = (
            r.iter().copied().reduce(f64::min),
            r.iter().copied().reduce(f64::max),
        ) {
            s += &format!(
                "\nNot an integrator, but the same problem: the modal tier (error {:.1e}, better than every SciPy point) takes {:.4} s, {lo:.0}x to {hi:.0}x less than SciPy.\n",
                m.error, m.seconds
            );
        }
    }
    if let Some(min) = ratios.iter().copied().reduce(f64::min) {
        let verdict = if min >= 30.0 { "met" } else { "NOT met" };
        s += &format!("\nTarget ≥ 30x faster than SciPy at equal error: **{verdict}** (smallest ratio {min:.1}x).\n");
    }
    // Cost per force evaluation, everything included, at the most expensive point of each.
    let per_eval = |name: &str| {
        points
            .iter()
            .filter(|p| p.integrator.starts_with(name) && p.rhs_evaluations > 0)
            .max_by(|a, b| a.seconds.total_cmp(&b.seconds))
            .map(|p| 1e6 * p.seconds / p.rhs_evaluations as f64)
    };
    if let (Some(v), Some(d), Some(sc)) =
        (per_eval("verlet"), per_eval("dop853"), per_eval("scipy"))
    {
        s += &format!(
            "\nWhy: at the same tolerance granlat's dop853 and SciPy's DOP853 take nearly the same number \
             of force evaluations (same algorithm), so the ratio is the cost per evaluation: {d:.0} µs for \
             ode_solvers' dop853 (it allocates and combines 4625-long vectors at every stage), {sc:.0} µs for \
             SciPy, {v:.0} µs for granlat's allocation-free verlet (a scalar gather over 9248 bond ends). \
             The fixed-step methods win at loose tolerances, dop853 at tight ones, but no integrator of \
             this size can be 30x cheaper per evaluation than SciPy's sparse matrix-vector product.\n"
        );
    }
    s
}
