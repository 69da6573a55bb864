//! Extreme inputs as a regression (issue: hardening). Every scene key at every extreme
//! value, and every numeric command-line option at the values a user can mistype, is
//! either accepted or refused in one line that names what to change: no panic, no hang,
//! no non-finite number or 300-digit decimal in what is printed. Cases of the sweeps
//! that found faults: `spectrum --sample-hz 0` panicked in the colour map, `nan` wrote
//! NaN tables, `inf` hung; `--frequencies 1e300` built a file name of 300 digits; `plan`
//! printed `quartic = 0.000…0001`; clap's refusals took four lines and `-1` was read as
//! an unknown flag; DEM scenes with 1e300 mm grains, a 1e300 Hz drive or 1e300 periods
//! ran for ever.

use crate::common;
use common::granlat;
use std::path::Path;

/// A full lattice scene: every section a `[run]` can use.
const FULL: &[(&str, &[(&str, &str)])] = &[
    (
        "lattice",
        &[
            ("size", "6"),
            ("spacing", "1.0"),
            ("mass", "1.0"),
            ("boundary", "\"periodic\""),
        ],
    ),
    (
        "coupling",
        &[
            ("f_bz_hz", "2.0"),
            ("next_nearest_ratio", "0.37"),
            ("quartic", "0.0"),
        ],
    ),
    ("damping", &[("rate", "0.05")]),
    (
        "forcing",
        &[("rate_hz", "2.0"), ("depth", "0.1"), ("phase", "0.0")],
    ),
    ("bath", &[("temperature", "1e-4"), ("seed", "7")]),
    (
        "initial",
        &[
            ("mode_k_index", "2"),
            ("mode_amplitude", "0.05"),
            ("seed", "7"),
        ],
    ),
    (
        "run",
        &[
            ("duration", "5.0"),
            ("sample_hz", "8.0"),
            ("integrator", "\"auto\""),
            ("tolerance", "1e-6"),
        ],
    ),
];

const EXTREMES: [&str; 13] = [
    "0",
    "-1",
    "1e-300",
    "-1e-300",
    "1e300",
    "1e-20",
    "1e20",
    "nan",
    "inf",
    "-inf",
    "18446744073709551615",
    "1.5",
    "\"x\"",
];

/// FULL with `section.key = value`.
fn scene_with(section: &str, key: &str, value: &str) -> String {
    let mut text = String::from("name = \"x\"\n");
    for (s, keys) in FULL {
        text.push_str(&format!("[{s}]\n"));
        for (k, v) in *keys {
            let v = if *s == section && *k == key { value } else { v };
            text.push_str(&format!("{k} = {v}\n"));
        }
    }
    text
}

/// No panic; a refusal is one line of granlat's; what is printed has no non-finite
/// number and no run of a dozen zeros.
fn check(r: &common::Run, what: &str) {
    assert!(!r.stderr.contains("panicked"), "{what}: {}", r.stderr);
    let printed = format!("{}{}", r.stdout, r.stderr);
    assert!(!printed.contains("000000000000"), "{what}: {printed}");
    match r.code {
        Some(0) => {
            let words: Vec<&str> = r.stdout.split(|c: char| !c.is_alphanumeric()).collect();
            for bad in ["NaN", "nan", "inf", "Infinity"] {
                assert!(!words.contains(&bad), "{what}: {}", r.stdout);
            }
        }
        Some(1 | 2) => {
            let lines: Vec<&str> = r.stderr.lines().collect();
            assert_eq!(lines.len(), 1, "{what}: not one line: {:?}", r.stderr);
            assert!(
                lines[0].starts_with("granlat: error: "),
                "{what}: {}",
                lines[0]
            );
        }
        c => panic!("{what}: exit {c:?}: {}", r.stderr),
    }
}

/// Law: validation is total — `plan` (which validates the scene and prices every job)
/// answers every key at every extreme with a plan or one line, never a panic.
#[test]
fn every_key_at_every_extreme_is_planned_or_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let mut refused = 0;
    for (section, keys) in FULL {
        for (key, _) in *keys {
            for value in EXTREMES {
                std::fs::write(p.join("s.toml"), scene_with(section, key, value)).unwrap();
                let r = granlat(p, &["plan", "s.toml"]);
                check(&r, &format!("{section}.{key} = {value}"));
                if r.code != Some(0) {
                    // A refusal names a key: this one or the derived quantity's.
                    refused += 1;
                    let named = FULL.iter().any(|(s, ks)| {
                        ks.iter()
                            .any(|(k, _)| r.stderr.contains(&format!("{s}.{k}")))
                    });
                    assert!(named, "{section}.{key} = {value}: {}", r.stderr);
                }
            }
        }
    }
    // Most extremes are out of range somewhere; the sweep must have exercised refusals.
    assert!(refused > 150, "{refused} refusals");
}

/// A small record of one excited (1,1)_T mode and its frames in `p`: sim/trajectory
/// and frames/.
fn record(p: &Path) {
    common::simulated(
        p,
        "[initial]\nmode_k_index = 1\nmode_amplitude = 0.05\n[run]\nduration = 4.0\nsample_hz = 8.0\n",
    );
    let r = common::render_frames(p, "48", &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
}

/// Law: a command-line number is checked like a scene value — finite and in its range,
/// refused in one line naming the option (exit 2 for what clap refuses, 1 for what
/// the command refuses), before any output is written.
#[test]
fn command_line_numbers_are_checked_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    record(p);
    let cases: &[(&[&str], &str)] = &[
        (&["spectrum", "frames", "--sample-hz"], "--sample-hz"),
        (&["track", "frames", "--sample-hz"], "--sample-hz"),
        (
            &["track", "frames", "--pixels-per-diameter"],
            "--pixels-per-diameter",
        ),
        (&["track", "frames", "--full-scale"], "--full-scale"),
        (&["render", "sim/trajectory", "--blob"], "--blob"),
        (&["render", "sim/trajectory", "--noise"], "--noise"),
        (
            &["spectrum", "sim/trajectory", "--frequencies"],
            "--frequencies",
        ),
        (
            &["excite", "s.toml", "--chart", "--depth-max"],
            "--depth-max",
        ),
        (&["excite", "s.toml", "--chart", "--rate-max"], "--rate-max"),
        (&["dispersion", "s.toml", "--points"], "--points"),
    ];
    for (args, flag) in cases {
        for value in ["nan", "inf", "-1", "-1e-300", "1e300", "abc"] {
            // 1e300 is a valid number for some options; it must then be refused by range.
            let _ = std::fs::remove_dir_all(p.join("out"));
            let mut a: Vec<&str> = args.to_vec();
            a.extend([value, "--out", "out"]);
            let r = granlat(p, &a);
            let what = a.join(" ");
            check(&r, &what);
            if value == "1e300" && (*flag == "--full-scale" || *flag == "--pixels-per-diameter") {
                continue; // only read with --lammps-dump: any positive scale is a scale
            }
            if value == "1e300" && *flag == "--rate-max" {
                continue; // a chart to 1e300 Hz is a chart (fast modulation averages out)
            }
            assert_ne!(r.code, Some(0), "{what} was accepted");
            assert!(r.stderr.contains(flag), "{what}: {}", r.stderr);
            assert!(!p.join("out").exists(), "{what} wrote before refusing");
        }
    }
    // 0 Hz strobing panicked in the colour map of the power maps.
    let r = granlat(
        p,
        &["spectrum", "frames", "--sample-hz", "0", "--out", "out"],
    );
    check(&r, "spectrum --sample-hz 0");
    assert_eq!(r.code, Some(2));
    // A map frequency above Nyquist is refused by name, not written as a 300-digit file.
    let r = granlat(
        p,
        &[
            "spectrum",
            "sim/trajectory",
            "--frequencies",
            "5",
            "--out",
            "out",
        ],
    );
    check(&r, "spectrum --frequencies 5 at 8 Hz");
    assert_eq!(r.code, Some(1));
    assert!(r.stderr.contains("Nyquist"), "{}", r.stderr);
    // A missing argument is one line that names it.
    let r = granlat(p, &["simulate"]);
    check(&r, "simulate without a scene");
    assert!(r.stderr.contains("<SCENE>"), "{}", r.stderr);
    // And a good command still runs: two targets on one bin give one map.
    let r = granlat(
        p,
        &[
            "spectrum",
            "sim/trajectory",
            "--frequencies",
            "1,1.0001",
            "--out",
            "out",
        ],
    );
    check(&r, "spectrum --frequencies 1,1.0001");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let maps = std::fs::read_dir(p.join("out"))
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with("power_map_")
        })
        .count();
    assert_eq!(maps, 1);
}

const DEM: &str = "name = \"d\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 4\nsettle = 2.0\nstrobe_start = 1\n";

/// Law: a DEM run's cost is bounded before it starts — a drive period spans at least 20
/// steps and the whole run at most 1e10 — so the extremes that ran for ever (grains of
/// 1e300 mm or a 1e300 Hz drive: a period far below one step; 1e300 periods or settling
/// times) are refused in one line naming the key to change.
#[test]
fn dem_runs_that_cannot_end_are_refused_up_front() {
    let base = granlat::dem::scene::DemScene::from_toml_str(DEM, "d.toml");
    assert!(base.is_ok(), "{:?}", base.err());
    for (from, to, key) in [
        (
            "diameter_mm = 1.0",
            "diameter_mm = 1e300",
            "dem.plate.drive_hz",
        ),
        ("drive_hz = 20.0", "drive_hz = 1e300", "dem.plate.drive_hz"),
        (
            "drive_hz = 20.0",
            "drive_hz = 18446744073709551615",
            "dem.plate.drive_hz",
        ),
        ("periods = 4", "periods = 1e300", "dem.run.periods"),
        ("settle = 2.0", "settle = 1e300", "dem.run.settle"),
        (
            "diameter_mm = 1.0",
            "diameter_mm = 1e-300",
            "dem.run.periods",
        ),
    ] {
        let text = DEM.replace(from, to);
        assert_ne!(text, DEM);
        let e = granlat::dem::scene::DemScene::from_toml_str(&text, "d.toml")
            .err()
            .unwrap_or_else(|| panic!("{to} accepted"))
            .to_string();
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains(key), "{to}: {e}");
        assert!(!e.contains("000000000000"), "{e}");
    }
    // The bound itself, at the scene's own step: 1 % more periods than 1e10 steps hold is
    // refused, 1 % fewer accepted (the settling adds 2 √(d/g), far below 1 % of the run).
    let scene = base.unwrap();
    let period_steps = 1.0 / (20.0 * scene.time_unit_s()) / scene.step();
    let limit = granlat::dem::scene::MAX_STEPS / period_steps;
    for (factor, accepted) in [(1.01, false), (0.99, true)] {
        let periods = (limit * factor).round();
        let text = DEM.replace("periods = 4", &format!("periods = {periods:e}"));
        let got = granlat::dem::scene::DemScene::from_toml_str(&text, "d.toml");
        assert_eq!(
            got.is_ok(),
            accepted,
            "periods = {periods:e}: {:?}",
            got.err()
        );
        if let Err(e) = got {
            assert!(e.to_string().contains("dem.run.periods"), "{e}");
        }
    }
}

/// Largest |a − b| over two records' displacements, relative to b's largest |u|.
fn record_error(a: &granlat::trajectory::Trajectory, b: &granlat::trajectory::Trajectory) -> f64 {
    let scale = b.displacements.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = a
        .displacements
        .iter()
        .zip(&b.displacements)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    worst / scale
}

/// Law: an adaptive pair holds its error to the tolerance in absolute terms below unit
/// size (rtol = atol), so a state of amplitude A ≪ tolerance is integrated to an error
/// of order the tolerance — most of A. Accepted, such a run warns; at the tolerance the
/// warning gives it meets the exact (modal) record to 1e-3 of A.
#[test]
fn a_tolerance_coarser_than_the_state_warns() {
    let text = |tol: &str| {
        format!(
            "{}[damping]\nrate = 0.05\n[forcing]\nrate_hz = 2.0\ndepth = 0.1\n[initial]\nmode_k_index = 2\nmode_amplitude = 1e-12\n[run]\nduration = 5.0\nsample_hz = 8.0\nintegrator = \"dopri5\"\ntolerance = {tol}\n",
            common::GOOD_SCENE
        )
    };
    let run = |tol: &str, modal: bool| {
        let scene = granlat::scene::Scene::from_toml_str(&text(tol), "s.toml").unwrap();
        let mut sim = granlat::simulation::Simulation::from_scene(&scene).unwrap();
        sim.modal = modal;
        let warning = sim.coarse_tolerance_warning();
        let record = sim
            .run(&mut granlat::dynamics::integrate::Recorder::default())
            .unwrap()
            .trajectory;
        (warning, record)
    };
    let (_, exact) = run("1e-6", true);
    let (warning, coarse) = run("1e-6", false);
    let warning = warning.expect("a warning for a tolerance 1e6 times the amplitude");
    assert!(warning.contains("run.tolerance"), "{warning}");
    assert!(
        record_error(&coarse, &exact) > 0.01,
        "the warning is warranted"
    );
    let suggested = warning.rsplit("<= ").next().unwrap().trim().to_string();
    let (none, fine) = run(&suggested, false);
    assert!(none.is_none(), "{none:?}");
    let e = record_error(&fine, &exact);
    assert!(e < 1e-3, "at run.tolerance = {suggested}: {e}");
}

/// Law: a record without motion (every site at rest for the whole run) holds no
/// spectrum and no frequency: `fit` and `spectrum` refuse it in one line, instead of an
/// empty power plot whose curve claims a fitted f_BZ (the scene's f_BZ was drawn).
#[test]
fn a_record_at_rest_has_no_spectrum_and_no_fit() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    common::simulated(p, "[run]\nduration = 4.0\nsample_hz = 8.0\n");
    for command in ["fit", "spectrum"] {
        let r = granlat(p, &[command, "sim/trajectory", "--out", "out"]);
        check(&r, command);
        assert_eq!(r.code, Some(1), "{command} accepted a record at rest");
        assert!(!p.join("out").exists(), "{command} wrote before refusing");
    }
}
