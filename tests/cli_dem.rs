//! `granlat dem` as a user meets it: a tiny scene runs and writes its files; bad scenes
//! and a damaged checkpoint are one-line errors that write nothing and keep the
//! checkpoint; a killed-and-resumed run gives bit-identical output.

mod common;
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
    // A run killed after its first drive checkpoint: emulate by running a shorter
    // scene with the same fingerprint is impossible, so kill the process instead.
    let bin = env!("CARGO_BIN_EXE_granlat");
    let mut child = std::process::Command::new(bin)
        .args(["dem", "t.toml", "--out", "part", "--quiet"])
        .current_dir(dir.path())
        .spawn()
        .unwrap();
    let ckpt = dir.path().join("part/checkpoint.bin");
    let t0 = std::time::Instant::now();
    while !ckpt.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(ckpt.exists(), "no checkpoint written");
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
