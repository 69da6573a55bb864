//! `granlat dem` as a user meets it: a tiny scene runs and writes its files; bad scenes
//! and a damaged checkpoint are one-line errors that write nothing and keep the
//! checkpoint; a killed-and-resumed run gives bit-identical output.

use crate::common;
use common::granlat;

const TINY: &str = "name = \"tiny\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.5\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.5\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 6\nsettle = 4.0\nstrobe_start = 0\ncheckpoint_periods = 2\n";

fn one_line_error(r: &common::Run) -> String {
    assert_eq!(r.code, Some(1), "exit code; stderr: {}", r.stderr);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {:?}", r.stderr);
    lines[0].to_string()
}

#[test]
fn bad_dem_scenes_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, needle) in [
        (
            "g.toml",
            TINY.replace("gamma = 2.5", "gamma = 0.0"),
            "dem.plate.gamma",
        ),
        (
            "m.toml",
            TINY.replace(
                "restitution = 0.5\n[dem.plate]",
                "restitution = 0.5\nfriction = -1\n[dem.plate]",
            ),
            "dem.grains.friction",
        ),
        (
            "s.toml",
            TINY.replace("periods = 6", "periods = 6\nstep = 0.5"),
            "stable limit",
        ),
        (
            "l.toml",
            "name = \"x\"\n[lattice]\nsize = 4\n[coupling]\nf_bz_hz = 2.0\n".to_string(),
            "dem",
        ),
    ] {
        std::fs::write(dir.path().join(name), text).unwrap();
        let r = granlat(dir.path(), &["dem", name, "--out", "out", "--quiet"]);
        let e = one_line_error(&r);
        assert!(e.contains(needle), "{name}: {e}");
        assert!(
            !dir.path().join("out").exists(),
            "{name}: output on bad input"
        );
    }
}

#[test]
fn runs_resumes_bit_identically_and_guards_its_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.toml"), TINY).unwrap();
    let r = granlat(dir.path(), &["dem", "t.toml", "--out", "full", "--quiet"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    for f in [
        "trace.csv",
        "summary.json",
        "pattern.png",
        "structure_factor.png",
        "frames/frame_00000.png",
        "frames/frame_00003.png",
    ] {
        assert!(dir.path().join("full").join(f).exists(), "{f} missing");
    }
    assert!(
        !dir.path().join("full/checkpoint.bin").exists(),
        "a finished run keeps no checkpoint"
    );
    assert!(
        dir.path().join("full/state.bin").exists(),
        "a finished run leaves its final state"
    );
    // A run killed after its first drive checkpoint: emulate by running a shorter
    // scene with the same fingerprint is impossible, so kill the process instead.
    let ckpt = kill_after_checkpoint(dir.path(), "t.toml", "part");
    // Damage a copy: --resume refuses it in one line and leaves it as it was.
    let good = std::fs::read(&ckpt).unwrap();
    let mut bad = good.clone();
    let k = bad.len() / 2;
    bad[k] ^= 0xff;
    std::fs::write(&ckpt, &bad).unwrap();
    let r = granlat(
        dir.path(),
        &["dem", "t.toml", "--out", "part", "--resume", "--quiet"],
    );
    assert!(one_line_error(&r).contains("checksum"), "{}", r.stderr);
    assert_eq!(
        std::fs::read(&ckpt).unwrap(),
        bad,
        "the checkpoint was touched"
    );
    std::fs::write(&ckpt, &good).unwrap();
    // A run of the folder without --resume would start over: refused, the checkpoint kept.
    let r = granlat(dir.path(), &["dem", "t.toml", "--out", "part", "--quiet"]);
    let line = one_line_error(&r);
    assert!(
        line.contains("--resume") && line.contains("--overwrite"),
        "{line}"
    );
    assert_eq!(
        std::fs::read(&ckpt).unwrap(),
        good,
        "the checkpoint was touched"
    );
    let r = granlat(
        dir.path(),
        &["dem", "t.toml", "--out", "part", "--resume", "--quiet"],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    for f in [
        "trace.csv",
        "frames/frame_00000.png",
        "frames/frame_00003.png",
    ] {
        let a = std::fs::read(dir.path().join("full").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("part").join(f)).unwrap();
        assert_eq!(a, b, "{f} differs after resume");
    }
}

/// The state saved in `file`, read into a bed of `scene`.
/// Start `granlat dem SCENE --out OUT` in `dir` and kill it once its first checkpoint
/// exists (a run stopped mid-way); returns the checkpoint's path.
fn kill_after_checkpoint(dir: &std::path::Path, scene: &str, out: &str) -> std::path::PathBuf {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(["dem", scene, "--out", out, "--quiet"])
        .current_dir(dir)
        .spawn()
        .unwrap();
    let ckpt = dir.join(out).join("checkpoint.bin");
    let t0 = std::time::Instant::now();
    while !ckpt.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(ckpt.exists(), "no checkpoint written");
    ckpt
}

/// A run that fails after its first checkpoint (an instability; here the test hook
/// GRANLAT_TEST_DEM_FAIL_AT_STEP) keeps that checkpoint for inspection as
/// checkpoint.failed.bin, which `--resume` does not read: resuming would fail the same
/// way (the integration is deterministic), so --resume says there is no checkpoint.
#[test]
fn a_failed_run_sets_its_checkpoint_aside() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(p.join("t.toml"), TINY).unwrap();
    // Where the first checkpoint is: the steps of the run killed after it.
    let ckpt = kill_after_checkpoint(p, "t.toml", "probe");
    let steps = saved_state(TINY, &ckpt).steps;
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(["dem", "t.toml", "--out", "failed", "--quiet"])
        .env("GRANLAT_TEST_DEM_FAIL_AT_STEP", (steps + 1).to_string())
        .current_dir(p)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("unstable"), "{stderr}");
    assert!(
        p.join("failed/checkpoint.failed.bin").exists(),
        "no failed checkpoint kept"
    );
    assert!(
        !p.join("failed/checkpoint.bin").exists(),
        "a resumable checkpoint left behind"
    );
    let r = granlat(
        p,
        &["dem", "t.toml", "--out", "failed", "--resume", "--quiet"],
    );
    assert_ne!(r.code, Some(0));
    assert!(r.stderr.lines().count() == 1, "{}", r.stderr);
}

fn saved_state(scene: &str, file: &std::path::Path) -> granlat::dem::Bed {
    let sc = granlat::dem::scene::DemScene::from_toml_str(scene, "t.toml").unwrap();
    let mut s = sc.pour().unwrap();
    granlat::dem::checkpoint::continue_from(&mut s, &std::fs::read(file).unwrap()).unwrap();
    s
}

#[test]
fn a_run_continues_another_runs_state_exactly() {
    // The law: the schedule (trace, strobes, checkpoints) only reads the state, so six
    // periods in one run and three periods continued for three more are the same
    // sequence of steps: the final states agree to the last bit, and so does the trace
    // where the two runs overlap.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(p.join("full.toml"), TINY).unwrap();
    std::fs::write(
        p.join("half.toml"),
        TINY.replace("periods = 6", "periods = 3"),
    )
    .unwrap();
    let more = TINY.replace(
        "periods = 6",
        "periods = 3\nstart_from = \"half/state.bin\"",
    );
    std::fs::write(p.join("more.toml"), &more).unwrap();
    for (scene, out) in [
        ("full.toml", "full"),
        ("half.toml", "half"),
        ("more.toml", "more"),
    ] {
        let r = granlat(p, &["dem", scene, "--out", out, "--quiet"]);
        assert_eq!(r.code, Some(0), "{scene}: {}", r.stderr);
    }
    let full = saved_state(TINY, &p.join("full/state.bin"));
    let more_state = saved_state(TINY, &p.join("more/state.bin"));
    assert!(
        full.steps > 0 && full == more_state,
        "the continued run ends elsewhere"
    );
    // The continued run's trace is the tail of the full run's.
    let trace = |d: &str| std::fs::read_to_string(p.join(d).join("trace.csv")).unwrap();
    let (a, b) = (trace("full"), trace("more"));
    let tail: Vec<&str> = b.lines().skip(1).collect();
    assert!(tail.len() > 10, "{} trace rows", tail.len());
    assert!(a.ends_with(
        &b.lines()
            .skip(1)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("more/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["start_from"], "half/state.bin");
    assert!((summary["origin_s"].as_f64().unwrap() - 3.0 / 20.0).abs() < 1e-9);
    // It counts its own steps (the full run's minus the half run's), not the source's.
    let steps = |d: &str| {
        serde_json::from_str::<serde_json::Value>(
            &std::fs::read_to_string(p.join(d).join("summary.json")).unwrap(),
        )
        .unwrap()["steps"]
            .as_u64()
            .unwrap()
    };
    assert_eq!(steps("more"), steps("full") - steps("half"));
    assert_eq!(summary["steps_before"].as_u64(), Some(steps("half")));
    // The flag does the same as the key.
    let r = granlat(
        p,
        &[
            "dem",
            "half.toml",
            "--out",
            "flag",
            "--start-from",
            "half/state.bin",
            "--quiet",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(saved_state(TINY, &p.join("flag/state.bin")) == more_state);
    // Killed after a checkpoint and resumed, the continuation still names its source and
    // counts its own steps (a resumed run once lost both).
    kill_after_checkpoint(p, "more.toml", "resumed");
    let r = granlat(
        p,
        &[
            "dem",
            "more.toml",
            "--out",
            "resumed",
            "--resume",
            "--quiet",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let resumed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("resumed/summary.json")).unwrap())
            .unwrap();
    assert_eq!(resumed["start_from"], "half/state.bin");
    assert_eq!(steps("resumed"), steps("more"));
    assert_eq!(resumed["steps_before"].as_u64(), Some(steps("half")));
}

#[test]
fn a_bad_start_is_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(
        p.join("src.toml"),
        TINY.replace("periods = 6", "periods = 1"),
    )
    .unwrap();
    assert_eq!(
        granlat(p, &["dem", "src.toml", "--out", "src", "--quiet"]).code,
        Some(0)
    );
    let good = std::fs::read(p.join("src/state.bin")).unwrap();
    let mut bad = good.clone();
    let k = bad.len() / 3;
    bad[k] ^= 1;
    std::fs::write(p.join("bad.bin"), &bad).unwrap();
    let with = |extra: &str, from: &str| {
        TINY.replace("box = 6.0", extra).replace(
            "periods = 6",
            &format!("periods = 1\nstart_from = \"{from}\""),
        )
    };
    for (name, text, needle) in [
        (
            "missing.toml",
            with("box = 6.0", "nowhere/state.bin"),
            "run the source scene first",
        ),
        (
            "box.toml",
            with("box = 7.0", "src/state.bin"),
            "grains saved",
        ),
        (
            "law.toml",
            with("box = 6.0\nsides = \"walls\"", "src/state.bin"),
            "box",
        ),
        ("damaged.toml", with("box = 6.0", "bad.bin"), "checksum"),
    ] {
        std::fs::write(p.join(name), &text).unwrap();
        let r = granlat(p, &["dem", name, "--out", "out", "--quiet"]);
        let e = one_line_error(&r);
        assert!(
            e.contains("start from") && e.contains(needle),
            "{name}: {e}"
        );
        assert!(!p.join("out").exists(), "{name}: output on bad input");
    }
    // Another contact law: the grains fit, their contacts do not.
    let stiff = TINY
        .replace(
            "restitution = 0.5\n[dem.plate]",
            "restitution = 0.5\nstiffness = 30000\n[dem.plate]",
        )
        .replace("periods = 6", "periods = 1\nstart_from = \"src/state.bin\"");
    std::fs::write(p.join("stiff.toml"), stiff).unwrap();
    let e = one_line_error(&granlat(
        p,
        &["dem", "stiff.toml", "--out", "out", "--quiet"],
    ));
    assert!(e.contains("contact law"), "{e}");
    assert!(!p.join("out").exists());
}

/// A run that cannot finish in time ends at its checkpoint with `--finish`. Law: the
/// schedule only reads the state, so a 40-period run stopped at its checkpoint after P
/// periods and a run scheduled for P periods took the same steps: the same final
/// grains to the last bit, the same trace and frames, the same counts in summary.json.
#[test]
fn a_run_finished_at_its_checkpoint_is_the_shorter_run() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let long = TINY.replace("periods = 6", "periods = 40");
    std::fs::write(p.join("long.toml"), &long).unwrap();
    // Kill the long run once a checkpoint past the drive's start exists.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(["dem", "long.toml", "--out", "part", "--quiet"])
        .current_dir(p)
        .spawn()
        .unwrap();
    let ckpt = p.join("part/checkpoint.bin");
    let t0 = std::time::Instant::now();
    let mut at = None;
    while at.is_none() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
        if let Ok(bytes) = std::fs::read(&ckpt) {
            let sc = granlat::dem::scene::DemScene::from_toml_str(&long, "long.toml").unwrap();
            let mut s = sc.pour().unwrap();
            if granlat::dem::checkpoint::continue_from(&mut s, &bytes).is_ok() && s.time > 0.0 {
                at = Some(s.time);
            }
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    let period = {
        let sc = granlat::dem::scene::DemScene::from_toml_str(&long, "long.toml").unwrap();
        2.0 * std::f64::consts::PI / sc.params().omega
    };
    let periods = (at.expect("a checkpoint in the drive") / period).round() as usize;
    assert!(
        (2..40).contains(&periods),
        "checkpoint after {periods} periods"
    );
    let r = granlat(
        p,
        &["dem", "long.toml", "--out", "part", "--finish", "--quiet"],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(!ckpt.exists(), "a finished run keeps no checkpoint");
    let short = TINY.replace("periods = 6", &format!("periods = {periods}"));
    std::fs::write(p.join("short.toml"), &short).unwrap();
    let r = granlat(p, &["dem", "short.toml", "--out", "short", "--quiet"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let a = saved_state(&short, &p.join("short/state.bin"));
    let b = saved_state(&short, &p.join("part/state.bin"));
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.positions(), b.positions(), "final grains differ");
    let file = |d: &str, f: &str| std::fs::read(p.join(d).join(f)).unwrap();
    let text = |d: &str| String::from_utf8(file(d, "trace.csv")).unwrap();
    let (ts, tp) = (text("short"), text("part"));
    let diff: Vec<(&str, &str)> = ts.lines().zip(tp.lines()).filter(|(a, b)| a != b).collect();
    assert!(
        diff.is_empty() && ts.lines().count() == tp.lines().count(),
        "trace.csv: {} against {} rows, first differences {:?}",
        ts.lines().count(),
        tp.lines().count(),
        &diff[..diff.len().min(3)]
    );
    let frames = periods / 2 + 1;
    for k in 0..frames {
        let f = format!("frames/frame_{k:05}.png");
        assert_eq!(file("short", &f), file("part", &f), "{f}");
    }
    let summary = |d: &str| -> serde_json::Value {
        serde_json::from_slice(&file(d, "summary.json")).unwrap()
    };
    for key in ["frames", "steps", "grains"] {
        assert_eq!(summary("short")[key], summary("part")[key], "{key}");
    }
}

/// A run whose trajectory/ was measured on the grains cannot be reanalysed without its
/// grains/ (git-ignored, absent from a fresh checkout): refused in one line, nothing
/// replaced, rather than silently falling back to the camera path.
#[test]
fn a_reanalysis_without_the_grains_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(p.join("t.toml"), TINY).unwrap();
    let r = granlat(p, &["dem", "t.toml", "--out", "run", "--quiet"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    // As a grain-path run checked out elsewhere: the summary says grains, grains/ is gone.
    let path = p.join("run/summary.json");
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    s["analysis"]["peaks_from"] = "grains".into();
    std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
    std::fs::remove_dir_all(p.join("run/grains")).unwrap();
    let before = std::fs::read(&path).unwrap();
    let r = granlat(p, &["dem", "t.toml", "--out", "run", "--reanalyse"]);
    let e = one_line_error(&r);
    assert!(e.contains("grains") && e.contains("camera"), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), before, "summary untouched");
}

/// A finished run extended by N periods (`--extend N`, from its state.bin) is the run N
/// periods longer: the same final state to the last bit, the same trace and frames, and
/// the summary says so — a long record built a session at a time.
#[test]
fn an_extended_run_is_the_longer_run() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(p.join("six.toml"), TINY).unwrap();
    let three = TINY.replace("periods = 6", "periods = 3");
    std::fs::write(p.join("three.toml"), &three).unwrap();
    for (scene, out) in [("six.toml", "six"), ("three.toml", "grown")] {
        let r = granlat(p, &["dem", scene, "--out", out, "--quiet"]);
        assert_eq!(r.code, Some(0), "{scene}: {}", r.stderr);
    }
    let r = granlat(
        p,
        &[
            "dem",
            "three.toml",
            "--out",
            "grown",
            "--extend",
            "3",
            "--quiet",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let (six, grown) = (
        saved_state(TINY, &p.join("six/state.bin")),
        saved_state(&three, &p.join("grown/state.bin")),
    );
    assert!(
        six.steps > 0 && six == grown,
        "the extended run ends elsewhere"
    );
    for f in [
        "trace.csv",
        "frames/frame_00000.png",
        "frames/frame_00002.png",
    ] {
        let (a, b) = (
            std::fs::read(p.join("six").join(f)).unwrap(),
            std::fs::read(p.join("grown").join(f)).unwrap(),
        );
        assert_eq!(a, b, "{f} differs");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("grown/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["extended_periods"], 3.0);
    let full: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("six/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["frames"], full["frames"]);
    assert_eq!(s["steps"], full["steps"]);
    // Without a finished run there is nothing to extend: one line, nothing written.
    let r = granlat(
        p,
        &[
            "dem",
            "three.toml",
            "--out",
            "empty",
            "--extend",
            "3",
            "--quiet",
        ],
    );
    assert!(
        one_line_error(&r).contains("no finished run"),
        "{}",
        r.stderr
    );
    assert!(!p.join("empty").exists());
}

/// The frequency-modulated drive through the command line. Laws: (1) a modulated run
/// killed after a checkpoint and resumed writes the uninterrupted run's trace and frames to
/// the bit; (2) the modulation's switch-on counts from the run's own period 0, so a plain
/// run of 3 periods continued by a modulated one switching on at its period 1 is the
/// 6-period modulated run switching on at period 4: the same final state to the bit and
/// the same trace (with its `drive_hz` column) where they overlap; (3) the trace's drive
/// frequency is f_d before the switch and f_d + f_ms sin 2π f_mr (t − t₀) after it.
#[test]
fn a_modulated_run_resumes_and_continues_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let fm = |start: u32| {
        format!(
            "gamma = 2.5\nmodulation_rate_hz = 4.0\nmodulation_span_hz = 5.0\nmodulation_start_period = {start}"
        )
    };
    let full = TINY.replace("gamma = 2.5", &fm(4));
    std::fs::write(p.join("full.toml"), &full).unwrap();
    let r = granlat(p, &["dem", "full.toml", "--out", "full", "--quiet"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    // (1) Killed and resumed.
    kill_after_checkpoint(p, "full.toml", "part");
    let r = granlat(
        p,
        &["dem", "full.toml", "--out", "part", "--resume", "--quiet"],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    for f in ["trace.csv", "frames/frame_00002.png", "state.bin"] {
        let a = std::fs::read(p.join("full").join(f)).unwrap();
        let b = std::fs::read(p.join("part").join(f)).unwrap();
        if f == "state.bin" {
            // The record's wall time differs; the physics may not.
            assert!(
                saved_state(&full, &p.join("full").join(f))
                    == saved_state(&full, &p.join("part").join(f))
            );
        } else {
            assert_eq!(a, b, "{f} differs after resume");
        }
    }
    // (2) Plain for 3 periods, then modulated from the continuation's period 1.
    std::fs::write(
        p.join("half.toml"),
        TINY.replace("periods = 6", "periods = 3"),
    )
    .unwrap();
    let more = full
        .replace(
            "periods = 6",
            "periods = 3\nstart_from = \"half/state.bin\"",
        )
        .replace("modulation_start_period = 4", "modulation_start_period = 1");
    std::fs::write(p.join("more.toml"), &more).unwrap();
    for (scene, out) in [("half.toml", "half"), ("more.toml", "more")] {
        let r = granlat(p, &["dem", scene, "--out", out, "--quiet"]);
        assert_eq!(r.code, Some(0), "{scene}: {}", r.stderr);
    }
    assert!(
        saved_state(&full, &p.join("full/state.bin"))
            == saved_state(&full, &p.join("more/state.bin")),
        "the continued modulated run ends elsewhere"
    );
    let trace = |d: &str| std::fs::read_to_string(p.join(d).join("trace.csv")).unwrap();
    let (a, b) = (trace("full"), trace("more"));
    assert!(
        a.lines().next().unwrap().split(',').nth(4) == Some("drive_hz"),
        "{}",
        a.lines().next().unwrap()
    );
    let tail: String = b.lines().skip(1).map(|l| format!("{l}\n")).collect();
    assert!(tail.lines().count() > 10 && a.ends_with(&tail));
    // (3) The drive frequency column against its closed form (t₀ = 4 periods = 0.2 s).
    for line in a.lines().skip(1) {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let (t, f) = (cells[0], cells[4]);
        let want = if t > 0.2 {
            20.0 + 5.0 * (2.0 * std::f64::consts::PI * 4.0 * (t - 0.2)).sin()
        } else {
            20.0
        };
        assert!((f - want).abs() < 1e-9 * want, "t = {t}: {f} vs {want}");
    }
}

/// A run its caller stops (the progress callback's `Break`: the Python package's Ctrl-C)
/// writes none of a finished run's outputs and keeps its last checkpoint, from which
/// `--resume` finishes it bit-identically to an uninterrupted run.
#[test]
fn a_run_stopped_by_its_caller_resumes_as_an_uninterrupted_one() {
    use granlat::output::dem::{DemRunError, Start};
    use std::ops::ControlFlow;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.toml"), TINY).unwrap();
    let r = granlat(dir.path(), &["dem", "t.toml", "--out", "full", "--quiet"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let scene = granlat::dem::scene::DemScene::from_toml_str(TINY, "t.toml").unwrap();
    let out = dir.path().join("part");
    let ckpt = out.join(granlat::output::dem::CHECKPOINT);
    // Claimed as `granlat dem` claims its folder, so that --resume may continue it.
    let files = granlat::output::dem::files();
    granlat::io::claim::claim(&out, &files, "dem", &dir.path().join("t.toml"), false).unwrap();
    let mut bed = granlat::output::dem::pour(&scene).unwrap();
    // Stop at the first event after the first drive checkpoint exists.
    let mut stop = |_: u64, _: u64| {
        if ckpt.exists() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let stopped = granlat::output::dem::run_scene(
        &scene,
        TINY,
        &out,
        &mut bed,
        &Start::Poured,
        &mut stop,
        None,
    );
    assert!(
        matches!(stopped, Err(DemRunError::Stopped { .. })),
        "{stopped:?}"
    );
    assert!(ckpt.exists() && !out.join("summary.json").exists());
    let r = granlat(
        dir.path(),
        &["dem", "t.toml", "--out", "part", "--resume", "--quiet"],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    // (state.bin also holds the wall time: not compared.)
    for f in ["trace.csv", "frames/frame_00003.png"] {
        let a = std::fs::read(dir.path().join("full").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("part").join(f)).unwrap();
        assert_eq!(a, b, "{f} differs after a stop and a resume");
    }
}
