//! Interrupting a command (SIGINT, SIGTERM) while it writes: the signal guard undoes the
//! writes in flight — no `.NAME.tmp-PID` file or `.NAME.new-PID`/`.NAME.old-PID` folder is
//! left — every output present is whole, and the exit code is 128 + the signal number.
//! A test hook (GRANLAT_TEST_WRITE_PAUSE_MS) holds each write between creating its
//! temporary and renaming it, so the signal lands mid-write, not by luck.

use crate::common;
use common::GOOD_SCENE;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn leftovers(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return found;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.contains(".tmp-") || name.contains(".new-") || name.contains(".old-") {
            found.push(name.clone());
        }
        if e.path().is_dir() {
            found.extend(leftovers(&e.path()));
        }
    }
    found
}

fn interrupt(signal: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let scene = format!("{GOOD_SCENE}\n[run]\nduration = 4.0\nsample_hz = 8.0\n");
    std::fs::write(dir.path().join("s.toml"), scene).unwrap();
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(["simulate", "s.toml", "--out", "out"])
        .current_dir(dir.path())
        .env("GRANLAT_TEST_WRITE_PAUSE_MS", "4000")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until a write is in flight (its temporary exists).
    let start = Instant::now();
    while leftovers(dir.path()).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no write started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(code), "{signal}: {err}");
    assert!(err.contains("interrupted"), "{signal}: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(
        leftovers(dir.path()).is_empty(),
        "{signal}: left {:?}",
        leftovers(dir.path())
    );
    // Whatever was written is whole (JSON parses, CSV rows all full).
    for f in ["summary.json", "observables.csv"] {
        if let Ok(text) = std::fs::read_to_string(out.join(f)) {
            if f.ends_with(".json") {
                serde_json::from_str::<serde_json::Value>(&text).expect("whole JSON");
            } else {
                let w = text.lines().next().unwrap().split(',').count();
                assert!(text.lines().all(|l| l.split(',').count() == w), "whole CSV");
            }
        }
    }
}

#[test]
fn sigterm_mid_write_leaves_no_temporaries() {
    interrupt("TERM", 143);
}

#[test]
fn sigint_mid_write_leaves_no_temporaries() {
    interrupt("INT", 130);
}
