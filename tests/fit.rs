//! Fitting f_BZ and γ back out of a thermal trajectory of known parameters.
//! Law: the thermal lattice's transverse (1,1) modes are independent damped
//! oscillators at ω_j = 2π f_BZ sin(π j/n). From ≈ 2000 samples at 16 Hz of a 34 x 34
//! lattice the estimate must be within 1% (f_BZ) and 10% (γ) of the truth, and the
//! truth within 3 of its standard errors — for every seed tried (the errors are
//! calibrated: z-scores over many seeds have unit spread, checked while developing).

mod common;
use common::granlat;
use granlat::fit::{fit, FitError, Method};
use granlat::scene::Scene;
use granlat::simulation::Simulation;
use granlat::trajectory::Trajectory;

fn thermal(duration: f64, seed: u64) -> Trajectory {
    let text = format!(
        r#"
name = "fit"
[lattice]
size = 34
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.37
[damping]
rate = 0.3
[bath]
temperature = 1e-3
seed = {seed}
[initial]
thermal = true
seed = {}
[run]
duration = {duration}
sample_hz = 16.0
"#,
        seed + 100
    );
    let scene = Scene::from_toml_str(&text, "fit").unwrap();
    let sim = Simulation::from_scene(&scene).unwrap();
    sim.run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap()
        .trajectory
}

#[test]
fn recovers_f_bz_and_damping_within_errors() {
    for seed in [3, 8] {
        let traj = thermal(125.0, seed);
        assert_eq!(traj.samples(), 2001);
        let r = fit(&traj).unwrap();
        println!(
            "seed {seed}: f_BZ {:.5} ± {:.5}, γ {:.4} ± {:.4}",
            r.f_bz.value, r.f_bz.stderr, r.damping.value, r.damping.stderr
        );
        assert!((r.f_bz.value - 2.0).abs() < 0.01 * 2.0, "f_BZ within 1%");
        assert!(
            (r.f_bz.value - 2.0).abs() < 3.0 * r.f_bz.stderr,
            "truth within 3σ of f_BZ"
        );
        assert!((r.damping.value - 0.3).abs() < 0.1 * 0.3, "γ within 10%");
        assert!(
            (r.damping.value - 0.3).abs() < 3.0 * r.damping.stderr,
            "truth within 3σ of γ"
        );
        assert!(r.points.iter().all(|p| p.method == Method::Whittle));
        // Equipartition, from the velocities, agrees.
        assert!((r.f_bz_equipartition.value - 2.0).abs() < 3.0 * r.f_bz_equipartition.stderr);
        assert!(!r.disagree);
        // Without velocities: the exact sampled-oscillator relation of lags 0..3.
        let bare = Trajectory {
            velocities: None,
            ..traj.clone()
        };
        let rb = fit(&bare).unwrap();
        println!(
            "  from lags 0..3: {:.5} ± {:.5}",
            rb.f_bz_equipartition.value, rb.f_bz_equipartition.stderr
        );
        assert!((rb.f_bz_equipartition.value - 2.0).abs() < 3.0 * rb.f_bz_equipartition.stderr);
        assert!((rb.f_bz_equipartition.value - 2.0).abs() < 0.01 * 2.0);
    }
}

#[test]
fn white_measurement_noise_makes_the_estimators_disagree() {
    // Position noise (a camera's localization error) adds a white floor: the Whittle fit
    // absorbs it (floor parameter); the lag relation of a thermal oscillator no longer
    // holds, and that is flagged.
    let mut traj = thermal(125.0, 5);
    traj.velocities = None;
    let rms = {
        let d = &traj.displacements;
        (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt()
    };
    let mut s: u64 = 99;
    for x in traj.displacements.iter_mut() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        *x += 1.5 * rms * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
    }
    let r = fit(&traj).unwrap();
    println!(
        "noisy: whittle {:.4} ± {:.4}, equipartition {:.4} ± {:.4}",
        r.f_bz.value, r.f_bz.stderr, r.f_bz_equipartition.value, r.f_bz_equipartition.stderr
    );
    assert!(
        (r.f_bz.value - 2.0).abs() < 0.02 * 2.0,
        "the spectral fit survives the noise"
    );
    assert!(r.disagree, "the disagreement is flagged");
}

#[test]
fn short_records_use_the_matrix_pencil() {
    let traj = thermal(6.0, 7);
    let r = fit(&traj).unwrap();
    let pencil = r
        .points
        .iter()
        .filter(|p| p.method == Method::Pencil)
        .count();
    println!(
        "97 samples: {pencil} pencil points, f_BZ {:.4} ± {:.4}",
        r.f_bz.value, r.f_bz.stderr
    );
    assert!(pencil > 0, "low modes have fewer than 8 periods in 6 s");
    assert!(r.f_bz.value.is_finite() && r.f_bz.stderr.is_finite());
    assert!(
        (r.f_bz.value - 2.0).abs() < 3.0 * r.f_bz.stderr,
        "honest error bars"
    );
}

#[test]
fn bad_trajectories_are_refused() {
    let traj = thermal(0.5, 1);
    assert!(matches!(fit(&traj), Err(FitError::TooShort(9))));
    let mut t = thermal(4.0, 1);
    t.displacements[100] = f64::NAN;
    assert!(matches!(fit(&t), Err(FitError::NotFinite(0))));
    // CLI: one line, non-zero, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let mut t = thermal(4.0, 1);
    t.displacements[5000] = f64::NAN;
    t.write(&dir.path().join("trajectory")).unwrap();
    let r = granlat(dir.path(), &["fit", "trajectory", "--out", "o"]);
    assert_eq!(r.code, Some(1));
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("non-finite"), "{}", r.stderr);
    assert!(!dir.path().join("o").exists());
    let r = granlat(dir.path(), &["fit", "nowhere", "--out", "o"]);
    assert_eq!(r.code, Some(1));
    assert!(r.stderr.contains("meta.json"), "{}", r.stderr);
}
