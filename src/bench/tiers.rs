//! `granlat bench tiers`: the modal tier against the integrators on the final state of
//! a long run — 10⁴ forcing periods — where the modal tier's cost does not grow with the
//! run and every integrator's does. No trajectory is written by either side.
//!
//! Problem: 34 x 34 periodic harmonic lattice, f_BZ = 2 Hz, FM depth h = 0.1 at
//! f_mr = 6 Hz (above 2 f_max, so no mode resonates and the state stays O(1)), light
//! damping γ = 1e-4 s⁻¹, thermal start, t = 10⁴/f_mr. Reference: dop853 at 1e-12.

use super::tradeoff::{modal_line, Point};
use super::{machine, median_seconds, update_section};
use granlat::dynamics::integrate::{self, Method, Recorder, Settings};
use granlat::dynamics::{initial, State};
use granlat::dynamics::{Forcing, System};
use granlat::lattice::Boundary;
use granlat::lattice::{Lattice, Springs};
use std::path::PathBuf;

/// Arguments of `granlat bench tiers`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Forcing periods of the run.
    #[arg(long, default_value_t = 10_000.0)]
    pub periods: f64,
    /// Timed repetitions of the modal tier (the integrators run once: they take seconds).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub repeats: u32,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

fn system() -> System {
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
        omega: 2.0 * std::f64::consts::PI * 6.0,
        phase: 0.0,
    };
    System::new(lattice, 1e-4, Some(forcing), None)
}

fn rel_error(s: &State, r: &State, omega: f64) -> f64 {
    let d: f64 =
        s.u.iter()
            .zip(&r.u)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            + s.v
                .iter()
                .zip(&r.v)
                .map(|(a, b)| ((a - b) / omega).powi(2))
                .sum::<f64>();
    let n: f64 = r.u.iter().map(|a| a * a).sum::<f64>()
        + r.v.iter().map(|a| (a / omega).powi(2)).sum::<f64>();
    (d / n).sqrt()
}

/// Run and record.
pub fn run(args: &Args) -> Result<(), String> {
    let sys = system();
    let s0 = initial::thermal(&sys, 0.1, 3).map_err(|e| e.to_string())?;
    let t_end = args.periods / 6.0;
    let omega = sys.omega_max_forced();
    let integrate = |method: Method, setting: f64| -> Result<(State, u64, f64), String> {
        let mut settings = Settings {
            method,
            step: setting,
            tolerance: setting,
            sample_hz: 1.0 / t_end,
            samples: 1,
        };
        if method.is_fixed_step() {
            settings.tolerance = 0.0;
        }
        let mut s = s0.clone();
        let start = std::time::Instant::now();
        let stats = integrate::run(&sys, omega, &settings, &mut s, &mut Recorder::default())
            .map_err(|e| e.to_string())?;
        Ok((s, stats.rhs_evaluations, start.elapsed().as_secs_f64()))
    };
    eprintln!("bench tiers: reference dop853 at 1e-12 over {t_end:.1} s ...");
    let (reference, _, ref_seconds) = integrate(Method::Dop853, 1e-12)?;
    let mut points = Vec::new();
    for (method, setting) in [
        (Method::Yoshida4, 0.01),
        (Method::Yoshida4, 0.005),
        (Method::Rk4, 0.005),
        (Method::Dop853, 1e-6),
        (Method::Dop853, 1e-8),
        (Method::Dop853, 1e-10),
    ] {
        eprintln!("bench tiers: {} at {setting:e} ...", method.name());
        let (s, evals, seconds) = integrate(method, setting)?;
        points.push(Point {
            integrator: method.name().into(),
            setting,
            error: rel_error(&s, &reference, omega),
            seconds,
            rhs_evaluations: evals,
        });
    }
    points.push(Point {
        integrator: "dop853 (reference)".into(),
        setting: 1e-12,
        error: 0.0,
        seconds: ref_seconds,
        rhs_evaluations: 0,
    });
    eprintln!("bench tiers: modal ...");
    let modal = granlat::modal::Modal::new(&sys).map_err(|e| e.to_string())?;
    let m = modal.state_at(&s0, t_end);
    let m_seconds = median_seconds(args.repeats as usize, || {
        granlat::modal::Modal::new(&sys).map(|m| m.state_at(&s0, t_end))
    });
    points.push(Point {
        integrator: "modal (tier 1)".into(),
        setting: 0.0,
        error: rel_error(&m, &reference, omega),
        seconds: m_seconds,
        rhs_evaluations: 0,
    });
    let mut body = format!(
        "## Tiers: the modal tier against the integrators over {} forcing periods\n\n\
         Command: `cargo run --release -- bench tiers`  \nMachine: {}  \n\
         Problem: 34x34 periodic harmonic lattice, f_BZ = 2 Hz, FM h = 0.1 at f_mr = 6 Hz, γ = 1e-4 s⁻¹, \
         thermal start, final state at t = {t_end:.1} s (no trajectory written). Error = relative 2-norm of \
         (u, u̇/ω_max) against dop853 at 1e-12 ({ref_seconds:.1} s). Integrators timed once; modal median of {}.\n\n\
         | method | setting | error | seconds | force evaluations |\n|---|---|---|---|---|\n",
        args.periods, machine(), args.repeats
    );
    for p in &points {
        body += &format!(
            "| {} | {:e} | {:.2e} | {:.4} | {} |\n",
            p.integrator, p.setting, p.error, p.seconds, p.rhs_evaluations
        );
    }
    let candidates: Vec<Point> = points
        .iter()
        .filter(|p| !p.integrator.contains("reference"))
        .cloned()
        .collect();
    body += &format!("\n{}", modal_line(&candidates));
    let m_err = candidates
        .iter()
        .find(|p| p.integrator.starts_with("modal"))
        .map_or(0.0, |p| p.error);
    if let Some((p, _)) = super::tradeoff::fastest_at_or_below(&candidates, m_err) {
        let ratio = p.seconds / m_seconds;
        body += &format!(
            "Target ≥ 1000x faster than the best integrator at equal error: **{}** ({ratio:.0}x).\n",
            if ratio >= 1000.0 { "met" } else { "NOT met" }
        );
    }
    update_section(&args.out.join("performance.md"), "tiers", &body)?;
    println!("{body}");
    Ok(())
}
