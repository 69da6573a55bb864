//! The tier planner and `granlat run`: the cheapest tier that can answer each job is
//! chosen, the reasons for ruling out cheaper tiers are printed, a forced tier is
//! honoured or refused with one line, and run writes what the jobs write.

use crate::common;
use common::granlat;
use granlat::plan::{plan, Job, Tier};
use granlat::scene::Scene;
use std::path::Path;

fn model(name: &str) -> Scene {
    Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models")
            .join(name),
    )
    .unwrap()
}

#[test]
fn tiers_of_the_bundled_scenes() {
    assert_eq!(
        plan(&model("dispersion_fd25.toml"), Job::Dispersion, None)
            .unwrap()
            .tier,
        Tier::Analytic
    );
    assert_eq!(
        plan(&model("container_fd25.toml"), Job::Dispersion, None)
            .unwrap()
            .tier,
        Tier::Modal
    );
    let fm = plan(&model("fm_excitation.toml"), Job::Simulate, None).unwrap();
    assert_eq!(fm.tier, Tier::Lattice, "quartic: integrator");
    assert!(
        fm.ruled_out
            .iter()
            .any(|(t, why)| *t == Tier::Modal && why.contains("quartic")),
        "{fm}"
    );
    let lin = plan(&model("fm_prediction.toml"), Job::Simulate, None).unwrap();
    assert_eq!(lin.tier, Tier::Modal, "linear: modal");
    assert!(lin.estimated_seconds > 0.0 && lin.estimated_seconds < 60.0);
    assert_eq!(
        plan(
            &model("fm_prediction.toml"),
            Job::Simulate,
            Some(Tier::Lattice)
        )
        .unwrap()
        .tier,
        Tier::Lattice
    );
    let e = plan(
        &model("fm_excitation.toml"),
        Job::Simulate,
        Some(Tier::Modal),
    )
    .unwrap_err();
    assert!(e.to_string().contains("linear lattice"), "{e}");
}

#[test]
fn plan_and_run_commands() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/fm_prediction.toml");
    let s = scene.to_str().unwrap();
    let p = granlat(dir.path(), &["plan", s]);
    assert_eq!(p.code, Some(0), "{}", p.stderr);
    assert!(
        p.stdout.contains("simulate: tier 1 (modal)") && p.stdout.contains("not tier 0 (analytic)"),
        "{}",
        p.stdout
    );
    let r = granlat(dir.path(), &["run", s, "--out", "o", "--tier", "lattice"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/summary.json")).unwrap())
            .unwrap();
    assert_ne!(summary["integrator"], "modal", "forced to the lattice tier");
    assert!(dir.path().join("o/excite/growth.csv").exists());
    assert!(dir.path().join("o/modes.csv").exists());
    assert!(dir.path().join("o/trajectory/displacements.npy").exists());
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/fm_excitation.toml");
    let r = granlat(
        dir.path(),
        &[
            "run",
            bad.to_str().unwrap(),
            "--out",
            "b",
            "--tier",
            "modal",
        ],
    );
    assert_eq!(r.code, Some(1));
    assert_eq!(
        r.stderr
            .lines()
            .filter(|l| l.starts_with("granlat: error"))
            .count(),
        1,
        "{}",
        r.stderr
    );
    assert!(!dir.path().join("b").exists(), "refused before any output");
}
