//! Both spring/mass ratios from a thermal record (`fit::fit_springs`). Law: the
//! thermal lattice's normal modes on the symmetry lines are independent damped
//! oscillators at ω² = α k1/m + β k2/m (α, β from the dynamical matrix), so the joint fit
//! must find the true k1/m = (π f_BZ)² and k2/k1 within 3 of its standard errors at
//! every ratio tried, and the errors must be calibrated: the z-scores (estimate − truth)
//! / stderr of 18 records (6 seeds at each of 3 ratios) spread with a standard deviation
//! within a factor 1.5 of 1 (the sampling spread of a standard deviation from 18 values
//! is ±17 %, so 1.5 is more than two of those). A record in which only one (1,1)_T mode
//! moves does not support k2, and the fit says so.

use crate::common;
use granlat::fit::fit_springs;
use granlat::scene::Scene;
use granlat::simulation::Simulation;
use granlat::trajectory::Trajectory;

fn thermal(ratio: f64, seed: u64) -> Trajectory {
    thermal_on(ratio, seed, "periodic", 12)
}

fn thermal_on(ratio: f64, seed: u64, boundary: &str, size: usize) -> Trajectory {
    // The exact modal tier: an integrator's own dispersion error would bend ω²(q) off
    // the lattice's and show as misfit.
    common::Thermal {
        size,
        boundary,
        f_bz: 2.0,
        ratio,
        seed,
        start_seed: seed + 100,
        duration: 127.9375,
    }
    .record(true)
}

#[test]
fn both_ratios_come_back_with_calibrated_errors() {
    let mut z = Vec::new();
    for ratio in [0.1, 0.37, 0.8] {
        for seed in 0..6 {
            let r = fit_springs(&thermal(ratio, seed)).unwrap();
            z.push(within_three_sigma(
                &r,
                ratio,
                &format!("k2/k1 = {ratio}, seed {seed}"),
            ));
        }
    }
    assert_calibrated(&z);
}

/// k1/m = (2π)² s⁻² (f_BZ = 2 Hz) and k2/k1 = `ratio` within 3 standard errors of the
/// fit `r`, and equipartition agreeing; returns the two z-scores (estimate − truth)/σ.
fn within_three_sigma(r: &granlat::fit::SpringFit, ratio: f64, what: &str) -> [f64; 2] {
    let k1 = (std::f64::consts::PI * 2.0).powi(2);
    let est = r.ratio.expect("a thermal record resolves k2");
    println!(
        "{what}: modes at {:?}, k1/m = {:.3} ± {:.3} (truth {k1:.3}), k2/k1 = {:.4} ± {:.4}, {} modes, χ²/dof {:.2}",
        r.trial_ratio, r.k1_over_m.value, r.k1_over_m.stderr, est.value, est.stderr, r.points.len(), r.k1_over_m.chi2_dof
    );
    assert!(
        (r.k1_over_m.value - k1).abs() < 3.0 * r.k1_over_m.stderr,
        "{what}: k1/m off by more than 3σ"
    );
    assert!(
        (est.value - ratio).abs() < 3.0 * est.stderr,
        "{what}: k2/k1 off by more than 3σ"
    );
    assert!(!r.disagree, "{what}: equipartition disagrees");
    [
        (r.k1_over_m.value - k1) / r.k1_over_m.stderr,
        (est.value - ratio) / est.stderr,
    ]
}

/// Calibration: the z-scores of k1/m and of k2/k1 each spread with a standard deviation
/// within a factor 1.5 of 1.
fn assert_calibrated(z: &[[f64; 2]]) {
    for (i, name) in ["k1/m", "k2/k1"].into_iter().enumerate() {
        let z: Vec<f64> = z.iter().map(|p| p[i]).collect();
        let m = z.iter().sum::<f64>() / z.len() as f64;
        let sd = (z.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (z.len() - 1) as f64).sqrt();
        println!("{name}: z-scores mean {m:.2}, spread {sd:.2}");
        assert!(
            (1.0 / 1.5..=1.5).contains(&sd),
            "{name}: z-scores spread {sd:.2}"
        );
    }
}

#[test]
fn one_excited_11t_mode_does_not_support_k2() {
    // A single (1,1)_T standing wave, no bath: only it moves (to first order).
    let text = r#"
name = "one"
[lattice]
size = 16
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.37
[damping]
rate = 0.05
[initial]
mode_k_index = 3
mode_amplitude = 0.01
[run]
duration = 60.0
sample_hz = 16.0
"#;
    let scene = Scene::from_toml_str(text, "one").unwrap();
    let traj = Simulation::from_scene(&scene)
        .unwrap()
        .run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap()
        .trajectory;
    let r = fit_springs(&traj).unwrap();
    assert!(r.k2_over_m.is_none() && r.ratio.is_none(), "{:?}", r.ratio);
    // The other modes are not quite still (small motion, much of it at the excited
    // mode's frequency): they misfit ω²(q) and are refused as thermal modes.
    let reason = r.k2_reason.unwrap();
    assert!(reason.contains("k2 is not given"), "{reason}");
    println!("{reason}");
}

/// A camera artifact at one wavevector — a slowly drifting displacement pattern along x
/// at q = (5·2π/12, 0), as pixel locking leaves where the lattice aliases the pixel grid
/// (its bias is modulated by the slow long-wavelength motion) — is a mode no thermal
/// lattice explains: its periodogram peak sits near 0 Hz. The fit sets it aside (and
/// only it) and still finds k2/k1 within 3 standard errors of the truth.
#[test]
fn a_drifting_pattern_at_one_wavevector_is_set_aside() {
    let ratio = 0.37;
    let mut traj = thermal(ratio, 4);
    let n = traj.size;
    let q = 5.0 * 2.0 * std::f64::consts::PI / n as f64;
    // Comparable to the thermal rms displacement of a mode near X (~0.003 a): large
    // enough that the periodogram's peak of that mode is the static line.
    let amp = 0.02;
    let dof = 2 * n * n;
    let slow = 2.0 * std::f64::consts::PI * 0.03;
    for k in 0..traj.samples() {
        let drift = (slow * k as f64 / traj.sample_hz).cos();
        for (i, r) in traj.sites.clone().iter().enumerate() {
            traj.displacements[k * dof + 2 * i] += amp * drift * (q * r[0]).cos();
        }
    }
    let r = fit_springs(&traj).unwrap();
    assert_eq!(r.set_aside.len(), 1, "{:?}", r.set_aside);
    let (p, z) = r.set_aside[0];
    assert!((p.q[0] - q).abs() < 1e-9 && p.q[1] == 0.0, "{:?}", p.q);
    assert!(z > granlat::fit::CLIP_Z);
    let e = r
        .ratio
        .expect("k2 supported once the artifact is set aside");
    assert!(
        (e.value - ratio).abs() < 3.0 * e.stderr,
        "{} ± {}",
        e.value,
        e.stderr
    );
}

/// Fixed and free lattices: the normal modes are taken at a trial k2/k1 (0.5) and
/// retaken at the fitted one until it settles, so the law and the calibration are the
/// periodic test's: truth within 3 standard errors for every record, and the z-scores of
/// 18 records (3 ratios x 3 seeds x both boundaries, 6 x 6 sites) spread with a standard
/// deviation within a factor 1.5 of 1.
#[test]
fn bounded_lattices_give_both_ratios_with_calibrated_errors() {
    let mut z = Vec::new();
    for boundary in ["fixed", "free"] {
        for ratio in [0.1, 0.37, 0.8] {
            for seed in 0..3 {
                let r = fit_springs(&thermal_on(ratio, seed, boundary, 6)).unwrap();
                let what = format!("{boundary}, k2/k1 = {ratio}, seed {seed}");
                z.push(within_three_sigma(&r, ratio, &what));
            }
        }
    }
    assert_calibrated(&z);
}

/// `granlat fit` on a fixed lattice's record: no (1,1)_T Bloch branch, so both ratios
/// come from the normal modes (the law of the test above); fit.json carries them and
/// f_BZ = √(k1/m)/π, the damping keys null, dispersion_points.csv only its header, and
/// modes_fitted.csv a row per normal mode with its index.
#[test]
fn fit_on_the_command_line_takes_a_fixed_record() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let scene = r#"
name = "fixed"
[lattice]
size = 4
boundary = "fixed"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.37
[damping]
rate = 0.3
[bath]
temperature = 1e-3
seed = 3
[initial]
thermal = true
seed = 4
[run]
duration = 127.9375
sample_hz = 16.0
"#;
    std::fs::write(p.join("fixed.toml"), scene).unwrap();
    let bin = env!("CARGO_BIN_EXE_granlat");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(bin)
            .args(args)
            .current_dir(p)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    run(&["simulate", "fixed.toml", "--out", "fx", "--quiet"]);
    let stdout = run(&["fit", "fx/trajectory", "--out", "fit"]);
    assert!(stdout.contains("normal modes"), "{stdout}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("fit/fit.json")).unwrap()).unwrap();
    let (r, s) = (
        j["next_nearest_ratio"].as_f64().unwrap(),
        j["next_nearest_ratio_stderr"].as_f64().unwrap(),
    );
    assert!((r - 0.37).abs() < 3.0 * s, "k2/k1 = {r} ± {s}");
    let (f, fs) = (
        j["f_bz_hz"].as_f64().unwrap(),
        j["f_bz_stderr_hz"].as_f64().unwrap(),
    );
    assert!((f - 2.0).abs() < 3.0 * fs, "f_BZ = {f} ± {fs}");
    assert!(j["damping_rate"].is_null());
    let dispersion = std::fs::read_to_string(p.join("fit/dispersion_points.csv")).unwrap();
    assert_eq!(dispersion.lines().count(), 1, "{dispersion}");
    let modes = std::fs::read_to_string(p.join("fit/modes_fitted.csv")).unwrap();
    assert!(
        modes.lines().nth(1).unwrap().starts_with("mode,,,,,"),
        "{modes}"
    );
    assert!(p.join("fit/fit.png").exists());
}
