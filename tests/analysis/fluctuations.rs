//! The springs from equal-time fluctuations (`granlat::fit::fluctuations`), the estimator
//! of LAMMPS's `fix phonon`. Law: in equilibrium at k_B T the displacement correlation of
//! a periodic harmonic lattice is G(q) = (k_B T/m) D(q)⁻¹ at every q, so D(q) — and the
//! springs it is linear in — follow from equal-time averages alone, at any strobe rate.
//! Tolerances: 4 of the estimator's own jackknife standard errors (a Gaussian deviation
//! beyond 4σ has probability 6e-5), and those errors below a few per cent at these record
//! lengths (≈ 30 independent samples per mode over 2·16² modes).

use crate::common::Thermal;
use granlat::fit::fluctuations::{fluctuation_fit, Temperature};
use granlat::fit::Estimate;

const F_BZ: f64 = 2.0;
const RATIO: f64 = 0.37;

fn k1_true() -> f64 {
    (std::f64::consts::PI * F_BZ).powi(2)
}

fn within(e: Estimate, truth: f64, what: &str) {
    println!(
        "{what}: {:.4} ± {:.4} (truth {truth:.4})",
        e.value, e.stderr
    );
    assert!(
        e.stderr > 0.0 && e.stderr.is_finite(),
        "{what}: σ {}",
        e.stderr
    );
    assert!(
        (e.value - truth).abs() < 4.0 * e.stderr,
        "{what}: {} ± {} against {truth}",
        e.value,
        e.stderr
    );
}

/// A thermal periodic 16 x 16 record strobed at `sample_hz` for `duration` s.
fn record(sample_hz: f64, duration: f64, seed: u64) -> granlat::trajectory::Trajectory {
    let text = format!(
        "name = \"thermal\"\n[lattice]\nsize = 16\nboundary = \"periodic\"\n[coupling]\n\
         f_bz_hz = {F_BZ}\nnext_nearest_ratio = {RATIO}\n[damping]\nrate = 0.3\n[bath]\n\
         temperature = 1e-3\nseed = {seed}\n[initial]\nthermal = true\nseed = {}\n[run]\n\
         duration = {duration}\nsample_hz = {sample_hz}\n",
        seed + 1
    );
    let scene = granlat::scene::Scene::from_toml_str(&text, "thermal").unwrap();
    let sim = granlat::simulation::Simulation::from_scene(&scene).unwrap();
    sim.run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap()
        .trajectory
}

/// With velocities (k_B T/m from them): k1/m, k2/m and k2/k1 within 4σ of the scene's,
/// the temperature within 4σ of the bath's 1e-3, each error below 5 %.
#[test]
fn the_springs_follow_from_equal_time_fluctuations() {
    let traj = Thermal {
        size: 16,
        boundary: "periodic",
        f_bz: F_BZ,
        ratio: RATIO,
        seed: 5,
        start_seed: 6,
        duration: 200.0,
    }
    .record(false);
    assert!(traj.velocities.is_some(), "the record keeps velocities");
    let f = fluctuation_fit(&traj, None).unwrap();
    assert_eq!(f.wavevectors, 16 * 16 - 1);
    within(f.k1_over_m, k1_true(), "k1/m");
    within(f.k2_over_m, RATIO * k1_true(), "k2/m");
    within(f.ratio, RATIO, "k2/k1");
    for e in [f.k1_over_m, f.k2_over_m] {
        assert!(e.stderr < 0.05 * e.value, "σ {} of {}", e.stderr, e.value);
    }
    match f.temperature {
        Temperature::Velocities(kt) => within(kt, 1e-3, "k_B T/m"),
        other => panic!("{other:?}"),
    }
    // The measured D(q)'s eigenvalues at M = (π/a, π/a) are 4 k1/m twice.
    let m = f
        .points
        .iter()
        .find(|(q, _)| (q[0] - std::f64::consts::PI).abs() < 1e-9 && (q[1] - q[0]).abs() < 1e-9)
        .unwrap();
    for w2 in m.1 {
        assert!((w2 / (4.0 * k1_true()) - 1.0).abs() < 0.3, "ω² at M {w2}");
    }
}

/// Strobed at 0.5 Hz — the modes reach 2.3 Hz, so every one of them is aliased and the
/// spectral fit returns an alias, far from the truth — the fluctuations still give the
/// springs within 4σ; without velocities, scaled to the true f_BZ, k2/k1 alike.
#[test]
fn under_sampled_strobes_still_give_the_springs() {
    let traj = record(0.5, 800.0, 11);
    // The spectral fit sees only aliases: measured 0.18 ± 0.03 Hz for the true 2 Hz.
    let dynamic = granlat::fit::fit(&traj).map(|r| r.f_bz);
    if let Ok(d) = dynamic {
        assert!((d.value - F_BZ).abs() > 10.0 * d.stderr, "{d:?}");
    }
    let f = fluctuation_fit(&traj, None).unwrap();
    within(f.k1_over_m, k1_true(), "k1/m at 0.5 Hz");
    within(f.k2_over_m, RATIO * k1_true(), "k2/m at 0.5 Hz");
    let shape = granlat::trajectory::Trajectory {
        velocities: None,
        ..traj
    };
    assert!(
        fluctuation_fit(&shape, None).is_err(),
        "no velocities, no scale"
    );
    let s = fluctuation_fit(&shape, Some((F_BZ, 0.0))).unwrap();
    within(s.ratio, RATIO, "k2/k1 from the shape");
    assert!(matches!(s.temperature, Temperature::ScaledTo { .. }));
    assert!((s.k1_over_m.value - k1_true()).abs() < 1e-9);
}

/// A record that is not periodic is refused (its q are not the lattice's Fourier modes).
#[test]
fn a_bounded_record_is_refused() {
    let traj = Thermal {
        size: 4,
        boundary: "fixed",
        f_bz: F_BZ,
        ratio: RATIO,
        seed: 1,
        start_seed: 2,
        duration: 2.0,
    }
    .record(false);
    let e = fluctuation_fit(&traj, None).unwrap_err().to_string();
    assert!(e.contains("periodic"), "{e}");
}
