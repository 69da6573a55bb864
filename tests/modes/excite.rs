//! `excite` against brute force and the interface.
//!
//! Law: a forced, damped lattice above threshold grows at the largest Floquet rate σ of
//! its modes. A verlet run (small step, so its own error ≪ 0.1%) of the same linear
//! lattice from a weak thermal state must show: the (1,1)_T power of the dominant k
//! growing at 2σ within 2% (fit over whole forcing periods after the transient), that
//! k being the one excite names, and the oscillation at f_mr/2.

use crate::common;
use common::granlat;
use granlat::excite::{self, Drive};
use granlat::lattice::{DisplacementField, Lattice};
use granlat::observe;
use granlat::scene::Scene;
use granlat::simulation::Simulation;

const SCENE: &str = r#"
name = "pump"
[lattice]
size = 8
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.37
[damping]
rate = 0.2
[forcing]
rate_hz = 2.8284271247461903   # 2 f_q of j = 2: f_q = 2 sin(pi/4)
depth = 0.25
[bath]
temperature = 1e-8
seed = 1
[initial]
thermal = true
seed = 2
[run]
duration = 16.0
sample_hz = 45.254833995939045   # 16 samples per forcing period
integrator = "verlet"
step = 0.001
"#;

#[test]
fn excite_predicts_the_simulated_growth_mode_and_response() {
    let mut scene = Scene::from_toml_str(SCENE, "pump.toml").unwrap();
    // The bath only seeds the initial state; the growth is measured without noise.
    let lattice = Lattice::from_scene(&scene);
    let modes = excite::mode_set(&lattice, None).unwrap();
    let drive = Drive {
        forcing: granlat::dynamics::Forcing {
            depth: 0.25,
            omega: 2.0 * std::f64::consts::PI * 2.8284271247461903,
            phase: 0.0,
        },
        gamma: 0.2,
    };
    let results = excite::growth(&modes, &drive);
    let dominant = (0..modes.len())
        .max_by(|&a, &b| results[a].growth_rate.total_cmp(&results[b].growth_rate))
        .unwrap();
    let sigma = results[dominant].growth_rate;
    let j = excite::nearest_11t_index(&lattice, modes[dominant].omega);
    assert_eq!(j, 2);
    assert!((results[dominant].response_hz - 2.8284271247461903 / 2.0).abs() < 1e-12);

    let mut sim = Simulation::from_scene(&scene).unwrap();
    sim.system.bath = None;
    scene.bath = None;
    let out = sim
        .run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap();
    let traj = out.trajectory;
    let per_period = 16;
    let periods = traj.samples() / per_period;
    // Period-averaged power of every (1,1)_T index.
    let avg = |p: usize, j: usize| {
        (p * per_period..(p + 1) * per_period)
            .map(|k| observe::mode_power_11t(traj.sample(k), &lattice)[j])
            .sum::<f64>()
            / per_period as f64
    };
    let (first, last) = (periods / 3, periods - 1);
    let fitted = (avg(last, j) / avg(first, j)).ln()
        / ((last - first) as f64 * per_period as f64 / traj.sample_hz)
        / 2.0;
    println!("excite σ = {sigma:.5} 1/s, simulated {fitted:.5} 1/s");
    assert!((fitted - sigma).abs() < 0.02 * sigma, "{fitted} vs {sigma}");
    let final_power: Vec<f64> = (0..=4).map(|jj| avg(last, jj)).collect();
    let sim_dominant = (1..=4)
        .max_by(|&a, &b| final_power[a].total_cmp(&final_power[b]))
        .unwrap();
    assert_eq!(sim_dominant, j, "{final_power:?}");
    // Oscillation of the mode's standing wave at f_mr/2 (zero crossings, last half).
    let shape = DisplacementField::mode_11t(&lattice, j, 1.0).u;
    let x: Vec<f64> = (0..traj.samples())
        .map(|k| traj.sample(k).iter().zip(&shape).map(|(a, b)| a * b).sum())
        .collect();
    let t0 = traj.samples() / 2;
    let crossings: Vec<f64> = (t0..traj.samples() - 1)
        .filter(|&k| x[k] * x[k + 1] < 0.0)
        .map(|k| traj.time(k) + (x[k] / (x[k] - x[k + 1])) / traj.sample_hz)
        .collect();
    let f = (crossings.len() - 1) as f64 / (2.0 * (crossings.last().unwrap() - crossings[0]));
    println!(
        "simulated oscillation {f:.5} Hz, f_mr/2 = {:.5} Hz",
        2.8284271247461903 / 2.0
    );
    assert!((f - 2.8284271247461903 / 2.0).abs() < 0.005 * 1.414, "{f}");
}

#[test]
fn excite_writes_the_interface_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.toml"), SCENE).unwrap();
    let r = granlat(dir.path(), &["excite", "p.toml", "--out", "o"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let growth = std::fs::read_to_string(dir.path().join("o/growth.csv")).unwrap();
    assert!(
        growth.starts_with("mode,frequency_hz,multiplier,growth_rate"),
        "{}",
        &growth[..80]
    );
    assert_eq!(growth.lines().count(), 1 + 128);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/summary.json")).unwrap())
            .unwrap();
    for key in [
        "dominant_frequency_hz",
        "response_frequency_hz",
        "growth_rate",
        "threshold_depth",
        "predicted_melting_time",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert!(s["threshold_depth"].as_f64().unwrap() < 0.25);
    // Far above 2 f_max nothing resonates at h ≤ 1 with this damping: threshold null,
    // melting never (the bath level stays far below 0.1).
    let quiet = SCENE.replace("rate_hz = 2.8284271247461903", "rate_hz = 40.0");
    std::fs::write(dir.path().join("q.toml"), quiet).unwrap();
    let r = granlat(dir.path(), &["excite", "q.toml", "--out", "q"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("q/summary.json")).unwrap())
            .unwrap();
    assert!(
        s["threshold_depth"].is_null() && s["predicted_melting_time"].is_null(),
        "{s}"
    );
}

#[test]
fn free_lattice_with_zero_modes_and_extremes_do_not_panic() {
    for (boundary, rate, depth, damping) in [
        ("free", "2.0", "1.0", "0.0"),
        ("fixed", "0.01", "0.5", "5.0"),
        ("free", "1000.0", "0.9", "0.1"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let text = SCENE
            .replace("\"periodic\"", &format!("\"{boundary}\""))
            .replace("rate_hz = 2.8284271247461903", &format!("rate_hz = {rate}"))
            .replace("depth = 0.25", &format!("depth = {depth}"))
            .replace("rate = 0.2", &format!("rate = {damping}"));
        std::fs::write(dir.path().join("s.toml"), text).unwrap();
        let r = granlat(dir.path(), &["excite", "s.toml", "--out", "o"]);
        assert_eq!(r.code, Some(0), "{boundary} {rate} {depth}: {}", r.stderr);
        let g = std::fs::read_to_string(dir.path().join("o/growth.csv")).unwrap();
        assert!(
            !g.contains("NaN") && !g.contains("inf"),
            "finite growth.csv"
        );
    }
}

#[test]
fn excite_without_forcing_is_a_one_line_error() {
    let dir = tempfile::tempdir().unwrap();
    let text = SCENE.replace("[forcing]\nrate_hz = 2.8284271247461903   # 2 f_q of j = 2: f_q = 2 sin(pi/4)\ndepth = 0.25\n", "");
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let r = granlat(dir.path(), &["excite", "s.toml", "--out", "o"]);
    assert_eq!(r.code, Some(1));
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("[forcing]"));
    assert!(!dir.path().join("o").exists());
}

/// Law: a periodic lattice's normal mode of wavevector q and polarization p is an
/// eigenvector of the dynamical matrix, D(q) p = ω² p with
/// D(q) = (2/m) Σ_d k_d (1 − cos q·d) d̂ d̂ᵀ over the bonds d = (a,0), (0,a) (k1) and
/// (a,±a) (k2): every mode excite names must satisfy it to rounding (1e-9 ω_max²). The
/// dominant mode is the fastest-growing one on any branch, and the fastest (1,1)_T mode is
/// reported beside it under its own name, each the argmax of its rows of growth.csv.
#[test]
fn every_mode_is_named_by_its_wavevector_and_the_dominant_is_the_fastest_anywhere() {
    // The new user's case: 34 x 34, f_BZ = 2 Hz, f_mr = 2 Hz (the fastest modes sit off
    // the (1,1) line).
    let text = SCENE
        .replace("size = 8", "size = 34")
        .replace("rate_hz = 2.8284271247461903", "rate_hz = 2.0")
        .replace("rate = 0.2", "rate = 0.05")
        .replace("depth = 0.25", "depth = 0.1");
    let scene = Scene::from_toml_str(&text, "fm34.toml").unwrap();
    let run = granlat::jobs::excite(&scene, None).unwrap().remove(0);
    let a = &run.analysis;
    let l = &a.lattice;
    let (k1, k2, m) = (l.springs.k1, l.springs.k2, l.mass);
    let w2_max = a
        .modes
        .iter()
        .map(|x| x.omega * x.omega)
        .fold(0.0, f64::max);
    for (k, mode) in a.modes.iter().enumerate() {
        let (q, p) = (mode.q.unwrap(), mode.polarization.unwrap());
        let mut d = [[0.0; 2]; 2];
        let s = l.spacing;
        for (dx, dy, kb) in [(s, 0.0, k1), (0.0, s, k1), (s, s, k2), (s, -s, k2)] {
            let c = 2.0 * kb / m * (1.0 - (q[0] * dx + q[1] * dy).cos()) / (dx * dx + dy * dy);
            d[0][0] += c * dx * dx;
            d[0][1] += c * dx * dy;
            d[1][0] += c * dy * dx;
            d[1][1] += c * dy * dy;
        }
        let w2 = mode.omega * mode.omega;
        for i in 0..2 {
            let r = d[i][0] * p[0] + d[i][1] * p[1] - w2 * p[i];
            assert!(
                r.abs() < 1e-9 * w2_max,
                "mode {k}: q {q:?} p {p:?} residual {r}"
            );
        }
        // Inside the first zone, and a (1,1)_T mode on the diagonal, polarized across it.
        assert!(q
            .iter()
            .all(|x| x.abs() <= std::f64::consts::PI / s + 1e-12));
        if mode.k_index.is_some() {
            assert!((q[0] - q[1]).abs() < 1e-12 && (p[0] + p[1]).abs() < 1e-9);
            assert_eq!(mode.branch(), granlat::excite::ModeBranch::Diagonal11T);
        }
    }
    let growth = |k: usize| a.results[k].growth_rate;
    let best = (0..a.modes.len())
        .map(growth)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(growth(a.dominant), best);
    let diagonal: Vec<usize> = (0..a.modes.len())
        .filter(|&k| a.modes[k].k_index.is_some() && a.modes[k].omega > 0.0)
        .collect();
    let best_11t = diagonal
        .iter()
        .map(|&k| growth(k))
        .fold(f64::NEG_INFINITY, f64::max);
    let s = &run.summary;
    assert_eq!(s.dominant_11t_growth_rate, Some(best_11t));
    let j = s.dominant_11t_k_index.unwrap();
    assert!(diagonal
        .iter()
        .any(|&k| a.modes[k].k_index == Some(j) && growth(k) == best_11t));
    // Here the two differ: the dominant mode is off the diagonal, named by its branch and
    // wavevector, and faster than every (1,1)_T mode.
    assert_ne!(s.dominant_branch, "11T", "{s:?}");
    let q = s.dominant_wavevector.unwrap();
    assert!((q[0].abs() - q[1].abs()).abs() > 1e-9, "{q:?}");
    assert!(s.growth_rate > best_11t);
    println!(
        "dominant {} mode at q = {q:?}, {:.4} Hz, {:.4} 1/s; fastest (1,1)_T j = {j} at {best_11t:.4} 1/s",
        s.dominant_branch, s.dominant_frequency_hz, s.growth_rate
    );
}
