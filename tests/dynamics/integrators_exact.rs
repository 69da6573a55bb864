//! Law: an undamped periodic harmonic lattice with one (1,1)_T standing wave excited
//! evolves exactly as u_i(t) = A p cos(q·R_i) cos(ω_j t), ω_j = 2π f_BZ |sin(π j/n)|.
//! Every integrator must reproduce it, and the observed order of convergence (slope
//! of log error against log step) must match the method's order: 2 for verlet, 4 for
//! yoshida4 and rk4. Adaptive methods: the error must fall with the tolerance, and the
//! error against force evaluations must fall at least as fast as order 5 (dopri5) and
//! order 7 (dop853) predicts, within a margin of one order for the step controller (it
//! may fall faster: Hairer's controller on one mode gives ~10 for dop853), and the
//! in-place pairs must match ode_solvers' (the reference) in error.

use crate::common;
use common::lattice;
use granlat::dynamics::integrate::{self, analysis, Method, Recorder, Settings};
use granlat::dynamics::State;
use granlat::dynamics::System;
use granlat::lattice::DisplacementField;
use granlat::scene::Boundary;

const N: usize = 8;
const J: usize = 3;
const A: f64 = 0.05;

fn setup() -> (System, State, f64) {
    let l = lattice(N, Boundary::Periodic, 2.0, 0.37, 1.0);
    let sys = System::new(l.clone(), 0.0, None, None);
    let u = DisplacementField::mode_11t(&l, J, A).u;
    let omega =
        2.0 * std::f64::consts::PI * 2.0 * (std::f64::consts::PI * J as f64 / N as f64).sin();
    let mut s = State::rest(l.dof());
    s.u = u;
    (sys, s, omega)
}

/// Max-norm error over all samples (8 per second) against the exact standing wave,
/// relative to A. (The maximum over many phases, not one final sample, so the error is
/// not hidden where cos(ωt) is near an extremum.)
fn error(method: Method, step: f64, tol: f64, duration: f64) -> (f64, u64) {
    let (sys, s0, omega) = setup();
    let fs = 8.0;
    let settings = Settings {
        method,
        step,
        tolerance: tol,
        sample_hz: fs,
        samples: (duration * fs) as usize,
    };
    let mut s = s0.clone();
    let mut rec = Recorder::default();
    let stats = integrate::run(&sys, sys.omega_max(), &settings, &mut s, &mut rec).unwrap();
    let dof = s0.u.len();
    let mut err: f64 = 0.0;
    for (k, t) in rec.times.iter().enumerate() {
        let c = (omega * t).cos();
        let frame = &rec.displacements[k * dof..(k + 1) * dof];
        for (u, u0) in frame.iter().zip(&s0.u) {
            err = err.max((u - u0 * c).abs() / A);
        }
    }
    (err, stats.steps + stats.rejected_steps)
}

fn slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let (mx, my) = (
        lx.iter().sum::<f64>() / lx.len() as f64,
        ly.iter().sum::<f64>() / ly.len() as f64,
    );
    let num: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let den: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    num / den
}

#[test]
fn fixed_step_methods_converge_at_their_order() {
    for (method, order, steps) in [
        (Method::Verlet, 2.0, [0.0125, 0.00625, 0.003125, 0.0015625]),
        (Method::Yoshida4, 4.0, [0.025, 0.0125, 0.00625, 0.003125]),
        (Method::Rk4, 4.0, [0.025, 0.0125, 0.00625, 0.003125]),
    ] {
        let errs: Vec<f64> = steps
            .iter()
            .map(|&h| error(method, h, 0.0, 10.0).0)
            .collect();
        let p = slope(&steps, &errs);
        println!("{}: errors {errs:?}, observed order {p:.3}", method.name());
        assert!(
            (p - order).abs() < 0.15,
            "{}: observed order {p} vs {order}",
            method.name()
        );
        // The error of one excited mode is fixed by the method's one-step matrix: the
        // accumulated phase + amplitude error (T/h)(|θ − ωh| + |ln ρ|). The sampled max
        // error must match it within a factor 1.5 (the max of |sin| over the samples ≤ 1).
        let (_, _, omega) = setup();
        for (&h, &e) in steps.iter().zip(&errs) {
            let predicted = analysis::predicted_error(method, omega, h, 10.0, false);
            println!("  h = {h}: error {e:.3e}, predicted {predicted:.3e}");
            assert!(
                e <= 1.5 * predicted && e >= 0.5 * predicted,
                "{}: h={h}: {e} vs {predicted}",
                method.name()
            );
        }
    }
}

#[test]
fn adaptive_methods_agree_and_converge() {
    let mut all = Vec::new();
    for (method, order) in [
        (Method::Dopri5, 5.0),
        (Method::Dop853, 8.0),
        (Method::OdeSolversDopri5, 5.0),
        (Method::OdeSolversDop853, 8.0),
        (Method::Dop853Nystrom, 8.0),
    ] {
        let tols = [1e-6, 1e-8, 1e-10];
        let runs: Vec<(f64, u64)> = tols.iter().map(|&t| error(method, 0.0, t, 10.0)).collect();
        println!("{}: {runs:?}", method.name());
        for ((err, _), tol) in runs.iter().zip(tols) {
            assert!(
                *err < 1e3 * tol,
                "{} at tol {tol}: error {err}",
                method.name()
            );
        }
        // Work in steps tried: DOP853's dense output adds 3 evaluations only to steps
        // that hold a sample, a per-sample cost outside the order law error ∝ h^p.
        let evals: Vec<f64> = runs.iter().map(|r| r.1 as f64).collect();
        let errs: Vec<f64> = runs.iter().map(|r| r.0).collect();
        let p = -slope(&evals, &errs);
        println!("{}: observed order vs steps {p:.2}", method.name());
        assert!(p > order - 1.0, "{}: {p}", method.name());
        all.push(runs);
    }
    // The in-place pairs and ode_solvers' (the reference, with τ in its state, so its
    // error norm averages over one more component) give the same errors within 5 %.
    // Undamped, the Nyström form is DOP853 itself (its transform is the identity).
    for (mine, theirs) in [(0, 2), (1, 3), (4, 1)] {
        for (a, b) in all[mine].iter().zip(&all[theirs]) {
            assert!(
                (a.0 / b.0 - 1.0).abs() < 0.05,
                "{:?} vs {:?}",
                all[mine],
                all[theirs]
            );
        }
    }
}

#[test]
fn adaptive_methods_handle_time_dependent_forcing() {
    // Regression for ode_solvers 0.6.2's DOP853 stage time c₁₂ = 0: with parametric
    // forcing the adaptive methods must agree with RK4 at a tiny step (RK4 error
    // ≈ (T/h)(ωh)⁵/120 ≈ 1e-12 here) and need no more steps than without forcing × 2.
    use granlat::dynamics::Forcing;
    let (plain, s0, _) = setup();
    let forcing = Forcing {
        depth: 0.3,
        omega: 2.0 * std::f64::consts::PI * 3.1,
        phase: 0.4,
    };
    let forced = System::new(plain.lattice.clone(), 0.1, Some(forcing), None);
    let run = |sys: &System, method: Method, step: f64, tol: f64| {
        let settings = Settings {
            method,
            step,
            tolerance: tol,
            sample_hz: 0.5,
            samples: 1,
        };
        let mut s = s0.clone();
        let stats = integrate::run(
            sys,
            sys.omega_max_forced(),
            &settings,
            &mut s,
            &mut Recorder::default(),
        )
        .unwrap();
        (s, stats)
    };
    let (reference, _) = run(&forced, Method::Rk4, 2e-4, 0.0);
    for method in [
        Method::Dopri5,
        Method::Dop853,
        Method::OdeSolversDopri5,
        Method::OdeSolversDop853,
        Method::Dop853Nystrom,
    ] {
        let (s, stats) = run(&forced, method, 0.0, 1e-10);
        let (_, unforced) = run(&plain, method, 0.0, 1e-10);
        let err =
            s.u.iter()
                .zip(&reference.u)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / A;
        println!(
            "{}: error {err:.2e}, steps {} (unforced {})",
            method.name(),
            stats.steps,
            unforced.steps
        );
        assert!(err < 1e-7, "{}: {err}", method.name());
        assert!(
            stats.steps <= 2 * unforced.steps + 10,
            "{}: {} vs {}",
            method.name(),
            stats.steps,
            unforced.steps
        );
    }
}

#[test]
fn auto_meets_the_tolerance_it_is_given() {
    // `auto` sizes a fixed step from the fastest mode's predicted error (an upper bound
    // for every slower mode), or an adaptive pair's rtol from a pilot on the fastest mode
    // at the state's amplitude: either way the single-mode run must land within the
    // tolerance. Conservative (a splitting is chosen) and damped (every method is a
    // candidate; the pairs win here), against the exact damped standing wave
    // u0 e^{−γt/2} (cos ω_d t + γ/(2ω_d) sin ω_d t), ω_d = √(ω² − γ²/4).
    use granlat::scene::{IntegratorChoice, RunSection};
    use granlat::simulation::choose_settings;
    let (sys0, s0, omega) = setup();
    for gamma in [0.0, 0.2] {
        let sys = System::new(sys0.lattice.clone(), gamma, None, None);
        let wd = (omega * omega - 0.25 * gamma * gamma).sqrt();
        for tol in [1e-3, 1e-5, 1e-7] {
            let run = RunSection {
                duration: 10.0,
                sample_hz: 8.0,
                integrator: IntegratorChoice::Auto,
                tolerance: tol,
                step: None,
                structure: Default::default(),
            };
            let settings = choose_settings(&sys, &run, &s0, sys.omega_max()).unwrap();
            let mut s = s0.clone();
            let mut rec = Recorder::default();
            integrate::run(&sys, sys.omega_max(), &settings, &mut s, &mut rec).unwrap();
            let dof = s0.u.len();
            let err = rec
                .times
                .iter()
                .enumerate()
                .flat_map(|(k, t)| {
                    let c = (-0.5 * gamma * t).exp()
                        * ((wd * t).cos() + 0.5 * gamma / wd * (wd * t).sin());
                    rec.displacements[k * dof..(k + 1) * dof]
                        .iter()
                        .zip(&s0.u)
                        .map(move |(u, u0)| (u - u0 * c).abs() / A)
                        .collect::<Vec<_>>()
                })
                .fold(0.0, f64::max);
            println!(
                "γ {gamma}, tol {tol:e}: {} step {:.2e} rtol {:e}, error {err:.2e}",
                settings.method.name(),
                settings.effective_step(),
                settings.tolerance
            );
            assert!(err <= tol, "γ {gamma}, tol {tol}: error {err}");
        }
    }
}

/// Law: an explicit pair is stable only for h|λ| inside its stability region, so on a
/// heavily damped lattice (γ = 10⁵ s⁻¹ against ω ≈ 10 s⁻¹) the step is held by
/// stability, not accuracy. Hairer's stiffness test must stop the run with a message
/// pointing to verlet (exact damping) instead of taking ~10⁸ steps; the reference pairs
/// of ode_solvers stop the same way.
#[test]
fn adaptive_methods_refuse_stiff_damping() {
    let (plain, s0, _) = setup();
    let stiff = System::new(plain.lattice.clone(), 1e5, None, None);
    for method in [
        Method::Dopri5,
        Method::Dop853,
        Method::OdeSolversDopri5,
        Method::OdeSolversDop853,
        Method::Dop853Nystrom,
    ] {
        let settings = Settings {
            method,
            step: 0.0,
            tolerance: 1e-8,
            sample_hz: 1.0,
            samples: 100,
        };
        let mut s = s0.clone();
        let err = integrate::run(
            &stiff,
            stiff.omega_max(),
            &settings,
            &mut s,
            &mut Recorder::default(),
        )
        .expect_err("stiff damping is refused");
        let text = err.to_string();
        assert!(
            text.contains("stiff") && text.contains("verlet"),
            "{}: {text}",
            method.name()
        );
    }
}

/// Law: the damped standing wave u₀ e^{−γt/2} (cos ω_d t + γ/(2ω_d) sin ω_d t),
/// ω_d = √(ω² − γ²/4), which the Nyström form integrates through its per-step
/// transform w = e^{γτ/2} u (exact for the damping): its error must stay within the
/// bound the undamped runs meet (10³ × tolerance), as the first-order DOP853's does,
/// from light to near-critical damping (γ/2 up to 0.9 ω).
#[test]
fn the_nystrom_form_follows_the_damped_wave() {
    let (sys0, s0, omega) = setup();
    for gamma in [0.05, 1.0, 1.8 * omega] {
        let sys = System::new(sys0.lattice.clone(), gamma, None, None);
        let wd = (omega * omega - 0.25 * gamma * gamma).sqrt();
        for tol in [1e-6, 1e-9] {
            for method in [Method::Dop853, Method::Dop853Nystrom] {
                let settings = Settings {
                    method,
                    step: 0.0,
                    tolerance: tol,
                    sample_hz: 8.0,
                    samples: 40,
                };
                let mut s = s0.clone();
                let mut rec = Recorder::default();
                integrate::run(&sys, sys.omega_max(), &settings, &mut s, &mut rec).unwrap();
                let dof = s0.u.len();
                let mut err: f64 = 0.0;
                for (k, t) in rec.times.iter().enumerate() {
                    let c = (-0.5 * gamma * t).exp()
                        * ((wd * t).cos() + 0.5 * gamma / wd * (wd * t).sin());
                    for (u, u0) in rec.displacements[k * dof..(k + 1) * dof].iter().zip(&s0.u) {
                        err = err.max((u - u0 * c).abs() / A);
                    }
                }
                println!(
                    "γ {gamma:.3}, tol {tol:e}, {}: error {err:.2e}",
                    method.name()
                );
                assert!(
                    err < 1e3 * tol,
                    "γ {gamma}, tol {tol}, {}: {err}",
                    method.name()
                );
            }
        }
    }
}
