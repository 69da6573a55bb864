//! `granlat import particles` as a user meets it. Law: a trackpy-style table of a
//! simulated lattice's tracks comes back as the trajectory it was made from (the fit of
//! both gives the same f_BZ to 1e-6 relative: the positions are written to 1e-9 a), the
//! command claims its folder before any work and refuses a bad table in one line naming
//! the line and the fix, writing nothing.

use crate::common::{granlat, simulated};

#[test]
fn a_track_table_imports_and_fits_as_its_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    simulated(
        p,
        "[damping]\nrate = 0.3\n[bath]\ntemperature = 1e-3\nseed = 3\n[initial]\nthermal = true\n\
         seed = 4\n[run]\nduration = 64.0\nsample_hz = 16.0\n",
    );
    let traj = granlat::trajectory::Trajectory::read(&p.join("sim/trajectory")).unwrap();
    let n = traj.size;
    let mut csv = String::from("x,y,frame,particle\n");
    for k in 0..traj.samples() {
        for i in 0..n * n {
            let u = &traj.sample(k)[2 * i..2 * i + 2];
            csv += &format!(
                "{:.12},{:.12},{k},{}\n",
                7.0 * ((i / n) as f64 + u[0]),
                7.0 * ((i % n) as f64 + u[1]),
                i + 1
            );
        }
    }
    std::fs::write(p.join("tracks.csv"), csv).unwrap();
    let r = granlat(
        p,
        &[
            "import",
            "particles",
            "tracks.csv",
            "--sample-hz",
            "16",
            "--boundary",
            "periodic",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stdout.contains("6 x 6 periodic lattice") && r.stdout.contains("0 site-frames missing"),
        "{}",
        r.stdout
    );
    let f_bz = |d: &str| {
        let r = granlat(
            p,
            &[
                "fit",
                &format!("{d}/trajectory"),
                "--out",
                &format!("{d}_fit"),
            ],
        );
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let j: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(p.join(format!("{d}_fit/fit.json"))).unwrap(),
        )
        .unwrap();
        j["f_bz_hz"].as_f64().unwrap()
    };
    let (a, b) = (f_bz("sim"), f_bz("."));
    assert!((a / b - 1.0).abs() < 1e-6, "{a} against {b}");
    // Again into the folder it wrote: replaced; into a user's file: refused, kept.
    let again = granlat(
        p,
        &["import", "particles", "tracks.csv", "--sample-hz", "16"],
    );
    assert_eq!(again.code, Some(0), "{}", again.stderr);
    std::fs::write(p.join("mine"), "my notes").unwrap();
    let r = granlat(
        p,
        &[
            "import",
            "particles",
            "tracks.csv",
            "--sample-hz",
            "16",
            "--out",
            "mine",
        ],
    );
    assert_eq!(r.code, Some(1));
    assert!(
        r.stderr.contains("mine") && r.stderr.contains("--overwrite"),
        "{}",
        r.stderr
    );
    assert_eq!(std::fs::read_to_string(p.join("mine")).unwrap(), "my notes");
}

#[test]
fn a_bad_table_is_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    for (text, says) in [
        ("frame,particle,x\n0,1,2\n", "no column `y`"),
        (
            "frame,particle,x,y\n0,1,2,3\n1,1,2,nan\n",
            "line 3: `y` (column 4) is `nan`",
        ),
    ] {
        std::fs::write(p.join("t.csv"), text).unwrap();
        let r = granlat(p, &["import", "particles", "t.csv", "--sample-hz", "1"]);
        assert_eq!(r.code, Some(1), "{text}");
        assert!(
            r.stderr.contains(says) && r.stderr.lines().count() == 1,
            "{}",
            r.stderr
        );
        assert!(!p.join("trajectory").exists());
    }
    let r = granlat(p, &["import", "particles", "none.csv", "--sample-hz", "1"]);
    assert!(
        r.stderr.contains("none.csv") && r.code == Some(1),
        "{}",
        r.stderr
    );
}

/// `granlat import lammps`: a dump of a 4 x 4 periodic lattice (xu yu) imports and says
/// how it was read; a dump it cannot read, a missing rate or a bad column map is one line
/// naming the input and the fix, and nothing is written.
#[test]
fn a_lammps_atom_dump_imports_or_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let mut dump = String::new();
    for k in 0..40u64 {
        dump += &format!(
            "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n16\nITEM: BOX BOUNDS pp pp pp\n0 8\n0 8\n-0.5 0.5\nITEM: ATOMS id xu yu\n",
            5 * k
        );
        for i in 0..16u64 {
            let w = 0.05 * ((k * 7 + i * 3) as f64).sin();
            dump += &format!(
                "{} {} {}\n",
                i + 1,
                2.0 * (i / 4) as f64 + w,
                2.0 * (i % 4) as f64 - w
            );
        }
    }
    std::fs::write(p.join("atoms.dump"), &dump).unwrap();
    for (args, says) in [
        (vec!["atoms.dump"], "--sample-hz"),
        (
            vec!["atoms.dump", "--sample-hz", "4", "--column", "x"],
            "give ROLE=NAME",
        ),
        (
            vec!["atoms.dump", "--sample-hz", "4", "--column", "x=v_ux"],
            "no `v_ux` column",
        ),
        (vec!["none.dump", "--timestep", "0.01"], "none.dump"),
    ] {
        let r = granlat(p, &[&["import", "lammps"], &args[..]].concat());
        assert_eq!(
            r.code,
            Some(if says == "--sample-hz" { 2 } else { 1 }),
            "{args:?}"
        );
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
        if says != "--sample-hz" {
            assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
        }
        assert!(!p.join("trajectory").exists());
    }
    let r = granlat(p, &["import", "lammps", "atoms.dump", "--timestep", "0.05"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stdout
            .contains("4 x 4 periodic lattice, 40 frames at 4 Hz")
            && r.stdout
                .contains("every 5 steps; positions unwrapped by xu yu"),
        "{}",
        r.stdout
    );
    let t = granlat::trajectory::Trajectory::read(&p.join("trajectory")).unwrap();
    assert_eq!((t.size, t.samples()), (4, 40));
}
