//! Bizon et al.'s collision law (PRL 80, 57, 1998) in the soft-sphere DEM: single
//! collisions against the law they must reproduce.
//!
//! Normal impacts: e(v_n) = 1 − B (v_n/√(g d))^(3/4) below √(g d), e₀ = 1 − B above.
//! Each contact fixes its damping from its approach speed at the first step of overlap
//! (exact: no force acts before it), and the linear spring-dashpot then gives that e up
//! to the first-order onset error of a contact that starts between steps, below
//! Δt/t_c = 1/200 here: well inside the 2 % asked.
//!
//! Oblique impacts: a sticking contact's tangential spring reverses the surface velocity
//! of the contact point by the rotational restitution β = −u′/u; with k_t/k_n ≈ 0.125
//! it is Bizon's β₀ = 0.35 (tolerance 0.05), and with LAMMPS's 2/7 — a tangential
//! oscillation as fast as the normal one — it rebounds more.

use granlat::dem::{
    contact::{bizon_restitution, Law},
    scene::Sides,
    Bed, Params,
};
use std::f64::consts::PI;

const KN: f64 = 1e4;
const B: f64 = 0.3;

fn params(grain: Law, plate: Law) -> Params {
    // The shortest contact (elastic, m_eff = 1/2) sets the step: t_c/200.
    let tc = PI / (KN / 0.5).sqrt();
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
        dt: tc / 200.0,
        skin: 0.15,
        modulation: None,
    }
}

/// Run until the grains have separated (no contact for a while) and return the system.
fn collide(mut s: Bed) -> Bed {
    let steps = (1.0 / s.params.dt) as usize;
    for _ in 0..steps {
        s.step().unwrap();
    }
    s
}

const SPEEDS: [f64; 6] = [0.05, 0.2, 0.5, 0.9, 1.5, 3.0];

#[test]
fn binary_impacts_follow_bizons_restitution() {
    let law = Law::bizon(KN, B, 0.5, 0.0);
    for vn in SPEEDS {
        let p = params(law, law);
        // Approach speed vn along x, the gap closed within 0.05 / vn.
        let gap = 0.02 * vn.min(1.0);
        let x = vec![[4.0, 5.0, 5.0], [5.0 + gap, 5.0, 5.0]];
        let v = vec![[0.5 * vn, 0.0, 0.0], [-0.5 * vn, 0.0, 0.0]];
        let s = collide(Bed::new(p, x, v, vec![0.5, 0.5]).unwrap());
        let u = s.velocities();
        let e = (u[1][0] - u[0][0]) / vn;
        let want = bizon_restitution(B, vn);
        eprintln!("binary v_n = {vn}: e = {e:.5}, law {want:.5}");
        assert!(
            (e / want - 1.0).abs() < 0.02,
            "v_n = {vn}: e = {e}, law {want}"
        );
    }
}

#[test]
fn plate_impacts_follow_bizons_restitution() {
    let law = Law::bizon(KN, B, 1.0, 0.0);
    for vn in SPEEDS {
        let mut p = params(law, law);
        p.dt = PI / KN.sqrt() / 200.0;
        let z0 = 0.5 + 0.02 * vn.min(1.0);
        let s = Bed::new(p, vec![[5.0, 5.0, z0]], vec![[0.0, 0.0, -vn]], vec![0.5]).unwrap();
        let s = collide(s);
        let e = s.velocities()[0][2] / vn;
        let want = bizon_restitution(B, vn);
        eprintln!("plate v_n = {vn}: e = {e:.5}, law {want:.5}");
        assert!(
            (e / want - 1.0).abs() < 0.02,
            "v_n = {vn}: e = {e}, law {want}"
        );
    }
}

/// β = −u′/u of the contact point of a grain hitting the plate at normal speed 2 √(g d)
/// (e₀ regime) with tangential speed 0.1 of it (μ = 0.5: the contact sticks).
fn plate_beta(ratio: f64) -> f64 {
    let law = Law::bizon(KN, B, 1.0, 0.5).with_tangential_ratio(ratio);
    let mut p = params(law, law);
    p.dt = PI / KN.sqrt() / 200.0;
    let (vn, vt) = (2.0, 0.2);
    let s = Bed::new(p, vec![[5.0, 5.0, 0.52]], vec![[vt, 0.0, -vn]], vec![0.5]).unwrap();
    let s = collide(s);
    let (v, w) = (s.velocities()[0], s.spins()[0]);
    // Contact point below the centre: u = v_x − r ω_y.
    let u = v[0] - 0.5 * w[1];
    -u / vt
}

/// The same for two grains meeting head on with a small transverse velocity.
fn binary_beta(ratio: f64) -> f64 {
    let law = Law::bizon(KN, B, 0.5, 0.5).with_tangential_ratio(ratio);
    let p = params(law, law);
    let (vn, vt) = (2.0, 0.2);
    let x = vec![[4.0, 5.0, 5.0], [5.02, 5.0, 5.0]];
    let v = vec![[0.5 * vn, 0.5 * vt, 0.0], [-0.5 * vn, -0.5 * vt, 0.0]];
    let s = collide(Bed::new(p, x, v, vec![0.5, 0.5]).unwrap());
    let (v, w) = (s.velocities(), s.spins());
    // Relative surface velocity at the contact along y: v_i − v_j + n × (r ω_i + r ω_j),
    // n = −x̂ from j to i.
    let wz = 0.5 * (w[0][2] + w[1][2]);
    let u = (v[0][1] - v[1][1]) + wz;
    -u / vt
}

#[test]
fn oblique_impacts_give_bizons_rotational_restitution() {
    for (what, beta) in [
        ("plate", plate_beta as fn(f64) -> f64),
        ("binary", binary_beta),
    ] {
        let b = beta(0.125);
        let lammps = beta(2.0 / 7.0);
        eprintln!("{what}: β = {b:.4} at k_t/k_n = 0.125, {lammps:.4} at 2/7");
        assert!(
            (b - 0.35).abs() < 0.05,
            "{what}: β = {b} at k_t/k_n = 0.125"
        );
        assert!(lammps > b + 0.1, "{what}: 2/7 gives β = {lammps}");
    }
}
