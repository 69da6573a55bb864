//! Law: with damping force −mγu̇ every normal mode is a damped oscillator
//! ẍ + γẋ + ω²x = 0. From x(0) = A, ẋ(0) = 0:
//! - underdamped: x = A e^{−γt/2} (cos ω_d t + γ/(2ω_d) sin ω_d t), ω_d = √(ω² − γ²/4)
//!   — the amplitude decays at γ/2;
//! - overdamped: x = A (r₊ e^{r₋ t} − r₋ e^{r₊ t})/(r₊ − r₋), r± = −γ/2 ± √(γ²/4 − ω²).
//!
//! Every integrator must follow the underdamped solution. At γ = 100 ω_max verlet
//! (exact damping) must stay stable and correct with a step that does not resolve 1/γ
//! (γh = 10). yoshida4's middle substep has a negative weight and so runs the damping
//! backwards; for γh > 1 it refuses with an error that names verlet, and with γh ≤ 1 it
//! is correct.

use crate::common;
use common::lattice;
use granlat::dynamics::integrate::{self, Method, Recorder, Settings};
use granlat::dynamics::State;
use granlat::dynamics::System;
use granlat::lattice::{DisplacementField, Lattice};
use granlat::scene::Boundary;

const A: f64 = 0.05;

type ModeRun = (Vec<f64>, Vec<f64>, f64);

#[allow(clippy::too_many_arguments)]
fn run_mode(
    l: &Lattice,
    gamma: f64,
    j: usize,
    method: Method,
    step: f64,
    tol: f64,
    fs: f64,
    samples: usize,
) -> Result<ModeRun, String> {
    let sys = System::new(l.clone(), gamma, None, None);
    let shape = DisplacementField::mode_11t(l, j, A).u;
    let mut s = State::rest(l.dof());
    s.u = shape.clone();
    let settings = Settings {
        method,
        step,
        tolerance: tol,
        sample_hz: fs,
        samples,
    };
    let mut rec = Recorder::default();
    integrate::run(&sys, sys.omega_max(), &settings, &mut s, &mut rec)
        .map_err(|e| e.to_string())?;
    // Mode coordinate x(t) = ⟨u, shape⟩/⟨shape, shape⟩ · A.
    let norm: f64 = shape.iter().map(|x| x * x).sum();
    let dof = shape.len();
    let x = (0..rec.times.len())
        .map(|k| {
            A * rec.displacements[k * dof..(k + 1) * dof]
                .iter()
                .zip(&shape)
                .map(|(u, p)| u * p)
                .sum::<f64>()
                / norm
        })
        .collect();
    let omega = 2.0
        * std::f64::consts::PI
        * l.f_bz_hz()
        * (std::f64::consts::PI * j as f64 / l.size as f64).sin();
    Ok((rec.times, x, omega))
}

fn underdamped(t: f64, omega: f64, gamma: f64) -> f64 {
    let wd = (omega * omega - 0.25 * gamma * gamma).sqrt();
    A * (-0.5 * gamma * t).exp() * ((wd * t).cos() + 0.5 * gamma / wd * (wd * t).sin())
}

#[test]
fn every_integrator_follows_the_damped_mode_and_the_amplitude_decays_at_half_gamma() {
    let l = lattice(8, Boundary::Periodic, 2.0, 0.37, 1.0);
    let gamma = 0.4;
    for (method, step, tol, allowed) in [
        // Allowed error relative to A: ~ the undamped phase error of each method at this
        // step over 10 s (see integrators_exact.rs), times 2.
        (Method::Verlet, 0.001, 0.0, 2e-3),
        (Method::Yoshida4, 0.005, 0.0, 2e-5),
        (Method::Rk4, 0.005, 0.0, 2e-5),
        (Method::Dopri5, 0.0, 1e-10, 1e-7),
        (Method::Dop853, 0.0, 1e-12, 1e-9),
    ] {
        let (t, x, omega) = run_mode(&l, gamma, 2, method, step, tol, 16.0, 160).unwrap();
        let err = t
            .iter()
            .zip(&x)
            .map(|(&t, &x)| (x - underdamped(t, omega, gamma)).abs() / A)
            .fold(0.0, f64::max);
        println!("{}: max error / A = {err:.2e}", method.name());
        assert!(err < allowed, "{}: {err}", method.name());
        // Decay rate of the amplitude: fit ln|x| at the turning points, where |x| is the envelope.
        let peaks: Vec<(f64, f64)> = (1..x.len() - 1)
            .filter(|&k| x[k].abs() > x[k - 1].abs() && x[k].abs() >= x[k + 1].abs())
            .map(|k| (t[k], x[k].abs().ln()))
            .collect();
        let n = peaks.len() as f64;
        let (mt, my) = (
            peaks.iter().map(|p| p.0).sum::<f64>() / n,
            peaks.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let rate = -peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>()
            / peaks.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
        // Sampled peaks sit within half a sample (1/32 s) of the true extrema, where the
        // envelope differs by at most 1 − cos(ω_d/32) ≈ 1.4% — a scatter, not a trend:
        // the fitted rate is within 2% of γ/2.
        assert!(
            (rate - gamma / 2.0).abs() < 0.02 * gamma / 2.0,
            "{}: rate {rate} vs {}",
            method.name(),
            gamma / 2.0
        );
    }
}

#[test]
fn splitting_integrators_are_stable_and_correct_when_heavily_overdamped() {
    let l = lattice(8, Boundary::Periodic, 2.0, 0.37, 1.0);
    let sys = System::new(l.clone(), 0.0, None, None);
    let omega_max = sys.omega_max();
    let gamma = 100.0 * omega_max;
    let h = 0.1 / omega_max; // γh = 10: the step does not resolve 1/γ.
                             // Slow relaxation rate of the mode: −r₊ ≈ ω²/γ; run for 3 of its time constants.
    let j = 4;
    let omega = 2.0 * std::f64::consts::PI * 2.0 * (std::f64::consts::PI * j as f64 / 8.0).sin();
    let lambda = omega * omega / gamma;
    let duration = 3.0 / lambda;
    let samples = 60;
    let fs = samples as f64 / duration;
    let disc = (0.25 * gamma * gamma - omega * omega).sqrt();
    let (rp, rm) = (-0.5 * gamma + disc, -0.5 * gamma - disc);
    let exact = |t: f64| A * (rp * (rm * t).exp() - rm * (rp * t).exp()) / (rp - rm);
    let e = run_mode(&l, gamma, j, Method::Yoshida4, h, 0.0, fs, samples).unwrap_err();
    assert!(e.contains("not accurate") && e.contains("verlet"), "{e}");
    for (method, h) in [(Method::Verlet, h), (Method::Yoshida4, 0.5 / gamma)] {
        let (t, x, _) = run_mode(&l, gamma, j, method, h, 0.0, fs, samples).unwrap();
        assert!(x.iter().all(|v| v.is_finite()), "{}: finite", method.name());
        assert!(
            x.windows(2).all(|w| w[1] <= w[0]),
            "{}: monotone relaxation",
            method.name()
        );
        let err = t
            .iter()
            .zip(&x)
            .map(|(&t, &x)| (x - exact(t)).abs() / A)
            .fold(0.0, f64::max);
        // Error budget: the fast component (amplitude (ω/γ)² A relative, decays within a
        // step in the exact solution) plus first-order error of the slow relaxation,
        // λh per step accumulating to ~ λh · (λ t) e^{−λt} ≤ λh. Both < 1e-4 here.
        let budget = 2.0 * ((omega / gamma).powi(2) + lambda * h);
        println!(
            "{}: max error / A = {err:.2e} (budget {budget:.2e})",
            method.name()
        );
        assert!(err < budget, "{}: {err} vs {budget}", method.name());
    }
}
