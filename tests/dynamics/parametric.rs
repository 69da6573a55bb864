//! Law: with every spring scaled by 1 + h cos Ωt, each mode obeys the damped Mathieu
//! equation ẍ + γẋ + ω²(1 + h cos Ωt)x = 0. At the principal resonance Ω = 2ω and
//! h above threshold (h_c ≈ 2γ/ω) the mode grows at σ ≈ hω/4 − γ/2 and oscillates at
//! exactly Ω/2 = f_mr/2; a mode far from resonance does not grow.
//! Checks: the resonant (1,1)_T power grows by the predicted factor e^{2σT} within 15%
//! in the exponent (σ is the small-h approximation; the O(h²) correction is ≈ 1%),
//! its zero crossings give f_mr/2 within 0.5%, and the off-resonant mode's power does
//! not grow.

use crate::common;
use common::lattice;
use granlat::dynamics::integrate::{self, Method, Recorder, Settings};
use granlat::dynamics::State;
use granlat::dynamics::{Forcing, System};
use granlat::lattice::DisplacementField;
use granlat::observe;
use granlat::scene::Boundary;
use std::f64::consts::PI;

#[test]
fn principal_resonance_grows_the_mode_at_half_the_modulation_rate() {
    let n = 8;
    let l = lattice(n, Boundary::Periodic, 2.0, 0.37, 1.0);
    let (jr, jo) = (2, 1); // resonant and off-resonant modes
    let f_q = 2.0 * (PI * jr as f64 / n as f64).sin();
    let omega = 2.0 * PI * f_q;
    let (h, gamma) = (0.2, 0.1);
    let forcing = Forcing {
        depth: h,
        omega: 2.0 * omega,
        phase: 0.0,
    };
    let sys = System::new(l.clone(), gamma, Some(forcing), None);
    let mut s = State::rest(l.dof());
    s.u = DisplacementField::mode_11t(&l, jr, 1e-4).u;
    for (u, w) in
        s.u.iter_mut()
            .zip(DisplacementField::mode_11t(&l, jo, 1e-4).u)
    {
        *u += w;
    }
    let fs = 32.0;
    let duration = 15.0;
    let settings = Settings {
        method: Method::Verlet,
        step: 1e-3,
        tolerance: 0.0,
        sample_hz: fs,
        samples: (duration * fs) as usize,
    };
    let mut rec = Recorder::default();
    integrate::run(&sys, sys.omega_max_forced(), &settings, &mut s, &mut rec).unwrap();
    let dof = l.dof();
    let frames = rec.times.len();
    let power = |k: usize, j: usize| {
        observe::mode_power_11t(&rec.displacements[k * dof..(k + 1) * dof], &l)[j]
    };
    // Growth: compare mean power over the first and last two seconds (whole periods).
    let window = (2.0 * fs) as usize;
    let avg = |from: usize, j: usize| {
        (from..from + window).map(|k| power(k, j)).sum::<f64>() / window as f64
    };
    let growth = (avg(frames - window, jr) / avg(0, jr)).ln() / (duration - 2.0);
    let sigma = h * omega / 4.0 - gamma / 2.0;
    println!(
        "resonant power growth {growth:.4} 1/s, predicted 2σ = {:.4}",
        2.0 * sigma
    );
    assert!(
        (growth - 2.0 * sigma).abs() < 0.15 * 2.0 * sigma,
        "{growth} vs {}",
        2.0 * sigma
    );
    let off = (avg(frames - window, jo) / avg(0, jo)).ln();
    assert!(off < 0.1, "off-resonant mode grew by e^{off}");
    // Oscillation frequency of the resonant standing wave: zero crossings of its
    // projection over the last 10 s.
    let shape = DisplacementField::mode_11t(&l, jr, 1.0).u;
    let x: Vec<f64> = (0..frames)
        .map(|k| {
            rec.displacements[k * dof..(k + 1) * dof]
                .iter()
                .zip(&shape)
                .map(|(a, b)| a * b)
                .sum()
        })
        .collect();
    let start = frames - (10.0 * fs) as usize;
    let crossings: Vec<f64> = (start..frames - 1)
        .filter(|&k| x[k] * x[k + 1] < 0.0)
        .map(|k| rec.times[k] + (rec.times[k + 1] - rec.times[k]) * x[k] / (x[k] - x[k + 1]))
        .collect();
    let freq = (crossings.len() - 1) as f64 / (2.0 * (crossings.last().unwrap() - crossings[0]));
    let f_mr = 2.0 * f_q;
    println!("response {freq:.4} Hz, f_mr/2 = {:.4} Hz", f_mr / 2.0);
    assert!(
        (freq - f_mr / 2.0).abs() < 0.005 * f_mr / 2.0,
        "{freq} vs {}",
        f_mr / 2.0
    );
}
