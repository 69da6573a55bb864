//! `granlat dispersion` writes exactly the files and columns of INTERFACE.md, atomically
//! (no temporary files left), and deterministically: the same scene gives bit-identical
//! tables whatever the thread count.

use crate::common;
use common::{granlat, granlat_env, GOOD_SCENE};
use std::path::Path;

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn bundled_fd25_scene_writes_the_interface_files() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/dispersion_fd25.toml");
    let r = granlat(
        dir.path(),
        &["dispersion", scene.to_str().unwrap(), "--out", "o"],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let o = dir.path().join("o");
    let modes = read(&o.join("modes.csv"));
    assert_eq!(modes.lines().next(), Some("mode,frequency_hz"));
    let m = rows(&modes);
    assert_eq!(m.len(), 2 * 34 * 34, "all 2n² modes");
    let f: Vec<f64> = m.iter().map(|r| r[1].parse().unwrap()).collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "ascending");
    assert!(m.iter().enumerate().all(|(i, r)| r[0] == i.to_string()));

    let branch = read(&o.join("branch_11T.csv"));
    assert_eq!(branch.lines().next(), Some("k_index,k,frequency_hz"));
    let b = rows(&branch);
    assert_eq!(b.len(), 34 / 2 + 1, "j = 0..n/2");
    let f_edge: f64 = b[17][2].parse().unwrap();
    assert!((f_edge - 2.35).abs() < 1e-12, "zone edge at f_BZ: {f_edge}");

    let disp = read(&o.join("dispersion.csv"));
    assert_eq!(
        disp.lines().next(),
        Some("path_position,kx,ky,branch,frequency_hz")
    );
    let d = rows(&disp);
    assert!(d.iter().all(|r| r[3] == "L" || r[3] == "T"));
    let pos: Vec<f64> = d.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(
        pos.windows(2).all(|w| w[0] <= w[1]),
        "path positions non-decreasing"
    );
    let end = (2.0 + 2f64.sqrt()) * std::f64::consts::PI;
    assert!(
        (pos.last().unwrap() - end).abs() < 1e-12,
        "path ends at Γ after Γ–X–M–Γ"
    );

    let png = std::fs::read(o.join("dispersion.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = read(&o.join("dispersion.svg"));
    assert!(svg.trim_start().starts_with("<svg"), "svg");
    assert!(
        svg.contains("frequency f (Hz)"),
        "axis label with unit in the svg"
    );
    let json: serde_json::Value = serde_json::from_str(&read(&o.join("dispersion.json"))).unwrap();
    assert_eq!(json["zero_modes"], 2);
    // Atomic writes leave no temporary files behind (the hidden file beside the outputs
    // is the record of who wrote them).
    for e in std::fs::read_dir(&o).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(
            !name.starts_with('.') || name == granlat::io::claim::MARKER,
            "leftover {name}"
        );
    }
}

#[test]
fn non_periodic_lattices_have_no_11t_file_but_all_modes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("f.toml"),
        GOOD_SCENE.replace("periodic", "free"),
    )
    .unwrap();
    let r = granlat(dir.path(), &["dispersion", "f.toml"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let o = dir.path().join("results/t");
    assert!(!o.join("branch_11T.csv").exists());
    assert_eq!(rows(&read(&o.join("modes.csv"))).len(), 72);
    let json: serde_json::Value = serde_json::from_str(&read(&o.join("dispersion.json"))).unwrap();
    assert_eq!(json["zero_modes"], 3);
}

#[test]
fn output_is_bit_identical_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let scene = GOOD_SCENE
        .replace("size = 6", "size = 20")
        .replace("periodic", "fixed");
    std::fs::write(dir.path().join("f.toml"), scene).unwrap();
    let mut tables = Vec::new();
    for threads in ["1", "2", "3"] {
        let out = format!("o{threads}");
        let r = granlat_env(
            dir.path(),
            &["dispersion", "f.toml", "--out", &out],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        tables.push(std::fs::read(dir.path().join(&out).join("modes.csv")).unwrap());
    }
    assert!(tables.windows(2).all(|w| w[0] == w[1]));
}

#[test]
fn the_annotated_template_is_a_valid_scene() {
    let dir = tempfile::tempdir().unwrap();
    let t = granlat(dir.path(), &["template"]);
    assert_eq!(t.code, Some(0));
    assert_eq!(t.stdout, granlat::scene::TEMPLATE);
    std::fs::write(dir.path().join("t.toml"), &t.stdout).unwrap();
    let r = granlat(dir.path(), &["dispersion", "t.toml", "--out", "o"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
}
