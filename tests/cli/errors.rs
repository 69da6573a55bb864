//! Bad input never panics and never leaves output: every case below must exit
//! non-zero with exactly one line on stderr that names what is wrong, and must not
//! create the output directory.

use crate::common;
use common::{granlat, GOOD_SCENE};
use std::path::Path;

/// Write `contents` as a scene, run `granlat dispersion` on it, check the contract,
/// and return the error line.
fn rejected(name: &str, contents: &[u8]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(name);
    std::fs::write(&file, contents).unwrap();
    rejected_path(dir.path(), name)
}

fn rejected_path(cwd: &Path, scene: &str) -> String {
    let r = granlat(cwd, &["dispersion", scene, "--out", "out"]);
    assert_eq!(r.code, Some(1), "exit code; stderr: {}", r.stderr);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {:?}", r.stderr);
    assert!(lines[0].starts_with("granlat: error: "), "{}", lines[0]);
    assert!(!cwd.join("out").exists(), "no output on bad input");
    assert!(r.stdout.is_empty(), "nothing on stdout: {}", r.stdout);
    lines[0].to_string()
}

fn with(from: &str, to: &str) -> Vec<u8> {
    assert!(GOOD_SCENE.contains(from));
    GOOD_SCENE.replacen(from, to, 1).into_bytes()
}

#[test]
fn the_good_scene_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ok.toml"), GOOD_SCENE).unwrap();
    let r = granlat(dir.path(), &["dispersion", "ok.toml", "--out", "out"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
}

#[test]
fn unknown_key() {
    let e = rejected("s.toml", &with("f_bz_hz", "f_bz"));
    assert!(e.contains("coupling.f_bz: unknown key"), "{e}");
    assert!(e.contains("f_bz_hz"), "suggests the allowed keys: {e}");
}

#[test]
fn unknown_section() {
    let mut s = GOOD_SCENE.to_string();
    s.push_str("[dampng]\nrate = 0.1\n");
    let e = rejected("s.toml", s.as_bytes());
    assert!(e.contains("dampng: unknown key"), "{e}");
}

#[test]
fn missing_section() {
    let cut = GOOD_SCENE.find("[coupling]").unwrap();
    let e = rejected("s.toml", &GOOD_SCENE.as_bytes()[..cut]);
    assert!(e.contains("missing section: add [coupling]"), "{e}");
}

#[test]
fn missing_key() {
    let e = rejected("s.toml", &with("boundary = \"periodic\"", ""));
    assert!(e.contains("lattice.boundary: missing required key"), "{e}");
}

#[test]
fn size_below_two() {
    let e = rejected("s.toml", &with("size = 6", "size = 1"));
    assert!(e.contains("lattice.size = 1 is not allowed"), "{e}");
    assert!(e.contains("2 <= n"), "names the range: {e}");
}

#[test]
fn negative_size() {
    let e = rejected("s.toml", &with("size = 6", "size = -4"));
    assert!(e.contains("lattice.size"), "{e}");
}

#[test]
fn mass_zero_and_negative() {
    for m in ["0", "-1.5"] {
        let e = rejected("s.toml", &with("mass = 1.0", &format!("mass = {m}")));
        assert!(
            e.contains(&format!("lattice.mass = {m} is not allowed")),
            "{e}"
        );
        assert!(e.contains("> 0"), "{e}");
    }
}

#[test]
fn nan_and_infinity() {
    let e = rejected("s.toml", &with("f_bz_hz = 2.0", "f_bz_hz = nan"));
    assert!(e.contains("coupling.f_bz_hz = NaN is not allowed"), "{e}");
    let e = rejected("s.toml", &with("spacing = 1.0", "spacing = inf"));
    assert!(e.contains("lattice.spacing = inf is not allowed"), "{e}");
}

#[test]
fn negative_ratio() {
    let e = rejected(
        "s.toml",
        &with("next_nearest_ratio = 0.37", "next_nearest_ratio = -0.1"),
    );
    assert!(e.contains("coupling.next_nearest_ratio = -0.1"), "{e}");
}

#[test]
fn string_where_a_number_goes() {
    let e = rejected("s.toml", &with("size = 6", "size = \"34\""));
    assert!(e.contains("lattice.size: invalid type: string"), "{e}");
    let e = rejected("s.toml", &with("f_bz_hz = 2.0", "f_bz_hz = \"2.0\""));
    assert!(e.contains("coupling.f_bz_hz: invalid type: string"), "{e}");
}

#[test]
fn unknown_boundary() {
    let e = rejected("s.toml", &with("\"periodic\"", "\"perodic\""));
    assert!(
        e.contains("lattice.boundary: unknown variant `perodic`"),
        "{e}"
    );
}

#[test]
fn toml_syntax_error() {
    let e = rejected("s.toml", &with("size = 6", "size = 6 6"));
    assert!(e.contains("line 4"), "{e}");
}

#[test]
fn unsafe_name() {
    let e = rejected("s.toml", &with("name = \"t\"", "name = \"../escape\""));
    assert!(e.contains("name = \"../escape\" is not allowed"), "{e}");
}

#[test]
fn non_existent_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = rejected_path(dir.path(), "nowhere.toml");
    assert!(
        e.contains("nowhere.toml") && e.contains("no such file"),
        "{e}"
    );
}

#[test]
fn a_directory() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("d.toml")).unwrap();
    let e = rejected_path(dir.path(), "d.toml");
    assert!(e.contains("directory"), "{e}");
}

#[test]
fn empty_file() {
    for blank in ["", "\n  \n"] {
        let e = rejected("s.toml", blank.as_bytes());
        assert!(e.contains("s.toml is empty"), "{e}");
    }
}

#[test]
fn binary_file() {
    let e = rejected(
        "s.toml",
        &[0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a, 0xff, 0xfe],
    );
    assert!(e.contains("is not a text file"), "{e}");
    let e = rejected("s.toml", b"name = \"t\"\0\x01\x02");
    assert!(e.contains("is not a text file") && e.contains("NUL"), "{e}");
}

#[test]
fn too_large_for_the_dense_path() {
    let s = GOOD_SCENE
        .replace("size = 6", "size = 100")
        .replace("periodic", "fixed");
    let e = rejected("s.toml", s.as_bytes());
    assert!(
        e.contains("lattice.size = 100") && e.contains("periodic"),
        "{e}"
    );
}

#[test]
fn out_of_range_mode_index_and_missing_amplitude() {
    let mut s = GOOD_SCENE.to_string();
    s.push_str("[initial]\nmode_k_index = 4\nmode_amplitude = 0.1\n");
    let e = rejected("s.toml", s.as_bytes());
    assert!(e.contains("initial.mode_k_index = 4 is not allowed"), "{e}");
    let mut s = GOOD_SCENE.to_string();
    s.push_str("[initial]\nmode_k_index = 2\n");
    let e = rejected("s.toml", s.as_bytes());
    assert!(e.contains("initial.mode_amplitude"), "{e}");
}

#[test]
fn mangled_scenes_never_panic() {
    // Every truncation and 3000 pseudo-random byte edits of a good scene parse to
    // Ok or to a one-line Err — never a panic.
    let good = GOOD_SCENE.as_bytes();
    let check = |bytes: &[u8]| {
        let text = String::from_utf8_lossy(bytes);
        if let Err(e) = granlat::scene::Scene::from_toml_str(&text, "m.toml") {
            assert!(!e.to_string().contains('\n'), "one line: {e}");
        }
    };
    for cut in 0..good.len() {
        check(&good[..cut]);
    }
    let mut state: u64 = 0x9e3779b97f4a7c15;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let alphabet = b"=[]\"'.#-+0123456789eEnaif \n\t\x00\xff";
    for _ in 0..3000 {
        let mut b = good.to_vec();
        for _ in 0..1 + next() % 4 {
            let at = (next() as usize) % b.len();
            b[at] = alphabet[(next() as usize) % alphabet.len()];
        }
        check(&b);
    }
}
