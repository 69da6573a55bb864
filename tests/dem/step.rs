//! The DEM's default step, t_c/8 with the dashpot calibrated to the step
//! (`contact::damping_rate_at`), against the laws it must keep.
//!
//! Restitution: a linear contact integrated by velocity Verlet at a step Δt rebounds with
//! e_Δ = ρ^(π/θ) (ρ, θ the step map's eigenvalue), which the calibrated γ_n makes the
//! scene's e. A single collision also depends on where its contact starts and ends
//! between steps; averaged over that phase (16 phases, uniform) the restitution is the
//! law's. Tolerance 1 % (the issue's); the spread of single collisions is printed.
//!
//! Take-off: a settled layer on a plate at Γ = 2.5 leaves it (the plate's load falls below
//! a tenth of the weight) at the phase the t_c/30 reference gives, within 1° (the
//! reference's own spread between t_c/30, t_c/60 and t_c/120 is about 0.5°).

use granlat::dem::{
    contact::{bizon_restitution, damping_rate, Law},
    scene::{DemScene, Sides},
    Bed, Params,
};
use std::f64::consts::PI;

const KN: f64 = 5000.0;
const PHASES: usize = 16;

/// Contact time of two grains of diameter 1 (m_eff = 1/2) at restitution `e`.
fn contact_time(e: f64) -> f64 {
    PI / (KN / 0.5 - (0.5 * damping_rate(KN, e, 0.5)).powi(2)).sqrt()
}

fn params(grain: Law, plate: Law, dt: f64) -> Params {
    Params {
        lx: 10.0,
        ly: 10.0,
        sides: Sides::Periodic,
        grain,
        plate,
        contact: granlat::dem::contact::ContactModel::Hooke,
        amplitude: 0.0,
        omega: 1.0,
        gravity: 0.0,
        dt,
        skin: 0.4,
        modulation: None,
    }
}

/// Steps until the grains are apart again.
fn collide(mut s: Bed, steps: usize) -> Bed {
    for _ in 0..steps {
        s.step().unwrap();
    }
    s
}

/// Restitution of a head-on binary collision at approach speed `vn` whose contact starts
/// a fraction `phase` of a step into the step (gap `phase · vn · Δt` at the start).
fn binary(p: Params, vn: f64, phase: f64) -> f64 {
    let gap = (phase + 1e-9) * vn * p.dt;
    let x = vec![[4.0, 5.0, 5.0], [5.0 + gap, 5.0, 5.0]];
    let v = vec![[0.5 * vn, 0.0, 0.0], [-0.5 * vn, 0.0, 0.0]];
    let s = collide(Bed::new(p, x, v, vec![0.5, 0.5]).unwrap(), 40);
    let u = s.velocities();
    (u[1][0] - u[0][0]) / vn
}

/// The same for a grain falling onto the plate at rest.
fn plate(p: Params, vn: f64, phase: f64) -> f64 {
    let z0 = 0.5 + (phase + 1e-9) * vn * p.dt;
    let s = Bed::new(p, vec![[5.0, 5.0, z0]], vec![[0.0, 0.0, -vn]], vec![0.5]).unwrap();
    collide(s, 40).velocities()[0][2] / vn
}

/// Mean and range of the restitution over the phases of the contact.
fn over_phases(f: impl Fn(f64) -> f64) -> (f64, f64, f64) {
    let es: Vec<f64> = (0..PHASES).map(|k| f(k as f64 / PHASES as f64)).collect();
    let mean = es.iter().sum::<f64>() / PHASES as f64;
    let lo = es.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = es.iter().cloned().fold(0.0, f64::max);
    (mean, lo, hi)
}

const SPEEDS: [f64; 3] = [0.3, 1.0, 3.0];

#[test]
fn the_calibrated_step_keeps_the_constant_restitution() {
    let e = 0.7;
    let dt = contact_time(e) / 8.0;
    let grain = Law::from_restitution(KN, e, 0.5, 0.0).at_step(e, 0.5, dt);
    let wall = Law::from_restitution(KN, e, 1.0, 0.0).at_step(e, 1.0, dt);
    let p = params(grain, wall, dt);
    for vn in SPEEDS {
        for (what, (mean, lo, hi)) in [
            ("binary", over_phases(|ph| binary(p, vn, ph))),
            ("plate", over_phases(|ph| plate(p, vn, ph))),
        ] {
            eprintln!("{what} v_n = {vn}: mean e = {mean:.5} (single collisions {lo:.4}..{hi:.4}), law {e}");
            assert!(
                (mean / e - 1.0).abs() < 0.01,
                "{what} v_n = {vn}: e = {mean}"
            );
        }
    }
}

#[test]
fn the_calibrated_step_keeps_bizons_restitution() {
    let b = 0.3;
    // Bizon's slow collisions are elastic: the shortest contact sets the step.
    let dt = contact_time(1.0) / 8.0;
    let grain = Law::bizon(KN, b, 0.5, 0.0).at_step(1.0 - b, 0.5, dt);
    let wall = Law::bizon(KN, b, 1.0, 0.0).at_step(1.0 - b, 1.0, dt);
    let p = params(grain, wall, dt);
    for vn in SPEEDS {
        let want = bizon_restitution(b, vn);
        for (what, (mean, lo, hi)) in [
            ("binary", over_phases(|ph| binary(p, vn, ph))),
            ("plate", over_phases(|ph| plate(p, vn, ph))),
        ] {
            eprintln!("{what} v_n = {vn}: mean e = {mean:.5} (single collisions {lo:.4}..{hi:.4}), law {want:.5}");
            assert!(
                (mean / want - 1.0).abs() < 0.01,
                "{what} v_n = {vn}: e = {mean}, law {want}"
            );
        }
    }
}

/// Phase (degrees after the plate's upward zero crossing) at which a settled 2 d layer in
/// an 8 d box at Γ = 2.5 first takes off: the plate's load on it falls below a tenth of
/// its weight (an aggregate of every grain's contact, so no single grain's last bounce
/// decides it; the inelastic-ball model's asin(1/Γ) = 23.6°), with the scene's
/// [dem.run] keys `run`, the bed poured with `seed`.
fn takeoff(run: &str, seed: u64) -> f64 {
    let sc = DemScene::from_toml_str(
        &format!(
            "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.3\nstiffness = {KN}\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.3\n[dem.layer]\ndepth = 2.0\nbox = 8.0\n[dem.run]\nperiods = 1\n{run}"
        ),
        "t",
    )
    .unwrap();
    let p = sc.params();
    let mut s = Bed::poured(p, sc.grain_count(), 0.05, seed).unwrap();
    let weight: f64 = s.masses().iter().sum();
    s.stop_drive();
    for _ in 0..(10.0 / p.dt) as usize {
        s.step().unwrap();
    }
    s.start_drive();
    while s.time < 0.75 * 2.0 * PI / p.omega {
        s.step().unwrap();
        if s.time > 0.0 && s.plate_load() < 0.1 * weight {
            return (p.omega * s.time).to_degrees();
        }
    }
    f64::NAN
}

/// Mean and standard error of the take-off phase over beds poured with seeds 1..=`n`.
fn takeoff_mean(run: &str, n: u64) -> (f64, f64) {
    let phases: Vec<f64> = (1..=n).map(|seed| takeoff(run, seed)).collect();
    let mean = phases.iter().sum::<f64>() / n as f64;
    let var = phases.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt())
}

#[test]
fn the_layer_takes_off_at_the_reference_phase() {
    // The take-off of one settled bed scatters by about 2° with its packing: compare the
    // means over 12 beds, whose difference is then known to a few tenths of a degree.
    let (reference, se_r) = takeoff_mean("steps_per_contact = 30\ndashpot = \"continuous\"\n", 12);
    let (default, se_d) = takeoff_mean("", 12);
    let se = se_r.hypot(se_d);
    eprintln!(
        "take-off over 12 beds: t_c/30 continuous {reference:.3} ± {se_r:.3}°, default (t_c/8 calibrated) {default:.3} ± {se_d:.3}°"
    );
    assert!(
        se < 1.0 / 3.0,
        "the comparison cannot resolve 1°: standard error {se}°"
    );
    assert!(
        (default - reference).abs() < 1.0,
        "{default}° against {reference}°"
    );
}
