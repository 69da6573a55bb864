//! Hardening by class (issue: no hangs, no silently wrong answers): a closed pipe ends
//! the process quietly; what can be known from a scene is checked before work starts —
//! a DEM scene given to a lattice command, a DEM run that would strobe no frame, two
//! scenes of one name in `reproduce`; a sweep of an integer key takes whole values;
//! refused numbers are printed as written (no 300-digit decimals); modes holding only
//! measurement noise give no fit points.

use crate::common;
use common::{granlat, GOOD_SCENE};
use std::process::{Command, Stdio};

fn one_line(r: &common::Run) -> String {
    assert_eq!(r.code, Some(1), "exit code; stderr: {}", r.stderr);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {:?}", r.stderr);
    lines[0].to_string()
}

const DEM: &str = "name = \"d\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 4\nsettle = 2.0\n";

#[test]
fn a_closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), GOOD_SCENE).unwrap();
    // `granlat template | (read one line; close)`: the reader closes after one line.
    let mut child = Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(["template"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn a_dem_scene_is_pointed_to_granlat_dem() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("d.toml"), DEM).unwrap();
    for cmd in ["run", "dispersion", "simulate"] {
        let e = one_line(&granlat(dir.path(), &[cmd, "d.toml"]));
        assert!(
            e.contains("DEM scene") && e.contains("granlat dem"),
            "{cmd}: {e}"
        );
    }
    // `plan` plans it: tier 4, its grains and steps, and the command that runs it.
    let r = granlat(dir.path(), &["plan", "d.toml"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stdout.contains("tier 4 (DEM)")
            && r.stdout.contains("grains")
            && r.stdout.contains("granlat dem"),
        "{}",
        r.stdout
    );
    assert!(!dir.path().join("results").exists());
}

#[test]
fn a_dem_run_without_frames_is_refused_before_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let scene = DEM.replace("periods = 4", "periods = 4\nstrobe_start = 4");
    std::fs::write(dir.path().join("d.toml"), scene).unwrap();
    let e = one_line(&granlat(dir.path(), &["dem", "d.toml", "--out", "out"]));
    assert!(e.contains("dem.run.strobe_start = 4 is not allowed"), "{e}");
    assert!(!dir.path().join("out").exists());
}

#[test]
fn two_scenes_of_one_name_are_refused_by_reproduce() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::write(models.join("a.toml"), GOOD_SCENE).unwrap();
    std::fs::write(models.join("b.toml"), GOOD_SCENE).unwrap();
    let e = one_line(&granlat(
        dir.path(),
        &["reproduce", "--models", "models", "--results", "res"],
    ));
    assert!(
        e.contains("share the name") && e.contains("a.toml") && e.contains("b.toml"),
        "{e}"
    );
    assert!(!dir.path().join("res").exists());
}

/// A table of the user's where reproduce writes its own is refused in one line naming
/// reproduce's own flag for the folder (--results), not another command's (--out).
#[test]
fn reproduce_refuses_a_foreign_table_naming_its_flag() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("models")).unwrap();
    std::fs::write(dir.path().join("models/a.toml"), GOOD_SCENE).unwrap();
    std::fs::create_dir_all(dir.path().join("res")).unwrap();
    std::fs::write(dir.path().join("res/dem_status.md"), "my notes").unwrap();
    let args = [
        "reproduce",
        "--tables",
        "--models",
        "models",
        "--results",
        "res",
    ];
    let e = one_line(&granlat(dir.path(), &args));
    assert!(
        e.contains("res/dem_status.md exists") && e.contains("give --results a new folder"),
        "{e}"
    );
    let notes = std::fs::read_to_string(dir.path().join("res/dem_status.md")).unwrap();
    assert_eq!(notes, "my notes");
}

#[test]
fn a_sweep_of_an_integer_key_takes_whole_values() {
    let scene = format!("{GOOD_SCENE}\n[sweep]\nkey = \"lattice.size\"\nvalues = [4.0, 6]\n");
    let s = granlat::scene::Scene::from_toml_str(&scene, "s.toml").unwrap();
    let sizes: Vec<usize> = s.variants.iter().map(|v| v.scene.lattice.size).collect();
    assert_eq!(sizes, vec![4, 6]);
    // A whole value of a float key still reads as that float.
    let scene = format!("{GOOD_SCENE}\n[sweep]\nkey = \"coupling.f_bz_hz\"\nvalues = [3.0]\n");
    let s = granlat::scene::Scene::from_toml_str(&scene, "s.toml").unwrap();
    assert_eq!(s.variants[0].scene.coupling.f_bz_hz, 3.0);
}

#[test]
fn refused_numbers_are_printed_as_written() {
    let scene = GOOD_SCENE.replace("f_bz_hz = 2.0", "f_bz_hz = -1e-300");
    assert_ne!(scene, GOOD_SCENE);
    let e = granlat::scene::Scene::from_toml_str(&scene, "s.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("-1e-300"), "{e}");
    assert!(e.len() < 200, "{e}");
}

/// Values in range alone whose products overflow are refused, naming the key: the
/// frequency, length and mass scales, the energy of an initial mode, a trajectory too
/// large to hold, a modulation too slow for the Floquet analysis.
#[test]
fn derived_quantities_are_checked_before_work() {
    let cases = [
        ("f_bz_hz = 2.0", "f_bz_hz = 1e200", "coupling.f_bz_hz"),
        ("spacing = 1.0", "spacing = 1e-300", "lattice.spacing"),
        ("mass = 1.0", "mass = 1e250", "lattice.mass"),
        (
            "next_nearest_ratio = 0.37",
            "next_nearest_ratio = 1e30",
            "coupling.next_nearest_ratio",
        ),
        (
            "next_nearest_ratio = 0.37",
            "next_nearest_ratio = 0.37\n[initial]\nmode_k_index = 1\nmode_amplitude = 1e300",
            "initial.mode_amplitude",
        ),
        (
            "next_nearest_ratio = 0.37",
            "next_nearest_ratio = 0.37\n[run]\nduration = 1e9\nsample_hz = 100.0",
            "run.duration",
        ),
    ];
    for (from, to, key) in cases {
        let scene = GOOD_SCENE.replace(from, to);
        assert_ne!(scene, GOOD_SCENE, "{from}");
        let e = granlat::scene::Scene::from_toml_str(&scene, "s.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{to}: {e}");
    }
    // A modulation 1e4 times slower than the highest mode: refused, not hours of work.
    let scene = format!("{GOOD_SCENE}[forcing]\nrate_hz = 1e-4\ndepth = 0.1\n");
    let s = granlat::scene::Scene::from_toml_str(&scene, "s.toml").unwrap();
    let e = granlat::jobs::excite(&s, None).unwrap_err().to_string();
    assert!(e.contains("forcing.rate_hz") && e.contains("raise"), "{e}");
}

#[test]
fn every_bundled_scene_passes_the_derived_checks() {
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    for f in std::fs::read_dir(models).unwrap() {
        let p = f.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        if granlat::dem::scene::is_dem_text(&text) {
            granlat::dem::scene::DemScene::from_toml_str(&text, "m").unwrap();
        } else {
            granlat::scene::Scene::from_toml_str(&text, "m")
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
    }
}

/// A command owns its output folder as a set: a second render of fewer frames leaves
/// no frame of the first; a run without a trajectory removes the old one; a folder that
/// holds a user's own file is refused, the file kept.
#[test]
fn outputs_are_replaced_as_a_set() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    common::simulated(p, "[run]\nduration = 2.0\nsample_hz = 8.0\n");
    assert!(p.join("sim/trajectory/meta.json").exists());
    let frames = |args: &[&str]| {
        let r = common::render_frames(p, "32", args);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let mut names: Vec<String> = std::fs::read_dir(p.join("frames"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with('.'))
            .collect();
        names.sort();
        names
    };
    assert_eq!(frames(&["--frames", "10"]).len(), 10);
    let second = frames(&["--frames", "4"]);
    assert_eq!(second.len(), 4, "{second:?}");
    assert_eq!(second.last().unwrap(), "frame_00003.png");
    // No leftovers of the swap.
    let hidden: Vec<String> = std::fs::read_dir(p)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
    // A user's file in the folder: refused in one line, the file kept.
    std::fs::write(p.join("frames/notes.txt"), "mine").unwrap();
    let r = common::render_frames(p, "32", &[]);
    let e = one_line(&r);
    assert!(e.contains("notes.txt"), "{e}");
    assert!(p.join("frames/notes.txt").exists());
    // Without a trajectory the old one goes.
    let r = granlat(
        p,
        &[
            "simulate",
            "s.toml",
            "--out",
            "sim",
            "--quiet",
            "--no-trajectory",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(!p.join("sim/trajectory").exists());
    assert!(p.join("sim/summary.json").exists());
}

/// A conservative run (no damping, bath or forcing) reports its relative energy drift,
/// and warns when it exceeds the tolerance: a loose adaptive tolerance is never a
/// silently wrong answer.
#[test]
fn a_conservative_run_reports_its_energy_drift() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let base = format!(
        "{GOOD_SCENE}[initial]\nmode_k_index = 2\nmode_amplitude = 0.05\n[run]\nduration = 200.0\nsample_hz = 4.0\nintegrator = \"dopri5\"\ntolerance = TOL\n"
    );
    let mut drifts = Vec::new();
    for (name, tol) in [("loose", 1e-2), ("tight", 1e-12)] {
        std::fs::write(
            p.join(format!("{name}.toml")),
            base.replace("TOL", &tol.to_string()),
        )
        .unwrap();
        let r = granlat(
            p,
            &[
                "simulate",
                &format!("{name}.toml"),
                "--out",
                name,
                "--quiet",
            ],
        );
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(p.join(name).join("summary.json")).unwrap(),
        )
        .unwrap();
        let drift = s["energy_relative_drift"].as_f64().unwrap();
        // The rule: a warning exactly when the drift exceeds the tolerance asked for.
        assert_eq!(
            r.stderr.contains("drifted"),
            drift > tol,
            "{name}: drift {drift:e}, tolerance {tol:e}: {}",
            r.stderr
        );
        drifts.push(drift);
    }
    // The loose tolerance drifts, and warns; the tight one drifts far less.
    assert!(
        drifts[0] > 1e-2 && drifts[1] < 1e-4 * drifts[0],
        "{drifts:?}"
    );
}

/// `auto` with a strong quartic term picks its step from the stiffened springs at the
/// initial amplitude, not from the harmonic frequency: the conservative run keeps its
/// energy within the tolerance (it lost 0.2 % at 1e-4 when the harmonic ω_max set the
/// step), for β from weak to strong.
#[test]
fn auto_steps_for_the_anharmonic_frequency() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    for beta in [2.0, 50.0, 200.0] {
        let scene = format!(
            "{}[initial]\nmode_k_index = 2\nmode_amplitude = 0.3\n[run]\nduration = 5.0\nsample_hz = 16.0\nintegrator = \"auto\"\ntolerance = 1e-4\n",
            GOOD_SCENE.replace("next_nearest_ratio = 0.37", &format!("next_nearest_ratio = 0.37\nquartic = {beta}"))
        );
        std::fs::write(p.join("q.toml"), scene).unwrap();
        let r = granlat(p, &["simulate", "q.toml", "--out", "q", "--quiet"]);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.join("q/summary.json")).unwrap())
                .unwrap();
        let drift = s["energy_relative_drift"].as_f64().unwrap();
        assert!(drift <= 1e-4, "β = {beta}: drift {drift:e}");
        assert!(!r.stderr.contains("drifted"), "β = {beta}: {}", r.stderr);
    }
}

/// A periodic n x n trajectory at `hz` with the given displacements (T x n² x 2).
fn periodic_record(n: usize, hz: f64, displacements: Vec<f64>) -> granlat::trajectory::Trajectory {
    granlat::trajectory::Trajectory {
        size: n,
        spacing: 1.0,
        boundary: granlat::scene::Boundary::Periodic,
        sample_hz: hz,
        source: "test".into(),
        sites: (0..n * n)
            .map(|s| [(s / n) as f64, (s % n) as f64])
            .collect(),
        displacements,
        velocities: None,
        extra: Default::default(),
    }
}

/// Non-finite data are refused by every command that reads a trajectory, in one line,
/// with nothing written.
#[test]
fn every_reader_refuses_non_finite_data() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let n = 6;
    let samples = 32;
    let mut displacements = vec![0.001; samples * n * n * 2];
    displacements[2 * n * n * 5 + 7] = f64::NAN;
    periodic_record(n, 8.0, displacements)
        .write(&p.join("traj"))
        .unwrap();
    refused_by_every_reader(p, "traj", &["non-finite", "sample 5"]);
}

/// `fit`, `spectrum` and `render` of the trajectory `traj` in `p` each refuse in one
/// line containing every one of `want`, and write nothing.
fn refused_by_every_reader(p: &std::path::Path, traj: &str, want: &[&str]) {
    for cmd in ["fit", "spectrum", "render"] {
        let e = one_line(&granlat(p, &[cmd, traj, "--out", "o"]));
        assert!(want.iter().all(|w| e.contains(w)), "{cmd} {traj}: {e}");
        assert!(!p.join("o").exists(), "{cmd} {traj} wrote output");
    }
}

/// Finite but unrepresentable data are refused as well: a displacement of 1e300 a
/// (its power overflows every spectrum; one of them panicked) and a sample rate of
/// 1e308 Hz (the spectrum's frequency axis hung), each in one line naming the file
/// and the bound, with nothing written.
#[test]
fn every_reader_refuses_data_the_spectra_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let n = 6;
    let samples = 32;
    let traj = |u: f64, hz: f64| {
        let d = (0..samples * n * n * 2)
            .map(|i| if i == 2 * n * n * 3 { u } else { 0.001 })
            .collect();
        periodic_record(n, hz, d)
    };
    traj(1e300, 8.0).write(&p.join("huge")).unwrap();
    traj(0.001, 1e308).write(&p.join("fast")).unwrap();
    refused_by_every_reader(p, "huge", &["beyond 1e100 a"]);
    refused_by_every_reader(p, "fast", &["sample_hz = 1e308"]);
}

/// Class 4, silently wrong answers: a camera record of one excited (1,1)_T mode at rest
/// (8 x 8, 5 s, no bath) — the other wavenumbers hold only localization noise. Their
/// lines were fitted anyway (f_BZ 6.67 ± 0.12 Hz against the true 2); now a Whittle line
/// must beat a flat spectrum by the likelihood ratio fit::MIN_DETECTION and a pencil
/// series must put more of its Hankel energy in one oscillating pair than white noise
/// of its length does. The excited mode is one real standing-wave series, a single
/// pencil estimate without an error, so the camera record is refused with the reason;
/// the true trajectory still gives f_BZ within 3 errors of the truth.
#[test]
fn modes_holding_only_camera_noise_give_no_points() {
    let dir = tempfile::tempdir().unwrap();
    let scene = "name = \"single\"\n[lattice]\nsize = 8\nboundary = \"periodic\"\n\
                 [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n[damping]\nrate = 0.3\n\
                 [initial]\nmode_k_index = 2\nmode_amplitude = 0.05\n[run]\nduration = 5.0\n\
                 sample_hz = 16.0\n[camera]\npixels = 64\nblob = 0.2\nnoise = 0.01\n\
                 [ask]\ndispersion = false\nsimulate = false\ncamera = true\n";
    std::fs::write(dir.path().join("s.toml"), scene).unwrap();
    let r = granlat(dir.path(), &["run", "s.toml", "--out", "out"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let all = format!("{}{}", r.stdout, r.stderr);
    assert!(all.contains("could not be fitted: no wavenumber"), "{all}");
    let csv = std::fs::read_to_string(dir.path().join("out/camera/roundtrip.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.iter().all(|l| !l.contains(",camera,")), "{csv}");
    let direct: Vec<f64> = rows
        .iter()
        .find(|l| l.contains(",direct,"))
        .expect("the true trajectory is fitted")
        .split(',')
        .skip(3)
        .take(2)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((direct[0] - 2.0).abs() < 3.0 * direct[1], "{direct:?}");
}
