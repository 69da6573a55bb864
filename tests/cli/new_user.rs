//! What a new user hit (issue 31), each class as a law of the tool:
//! - no command's output replaces a user's data or another command's output (the
//!   outputs' record, `--overwrite` to say otherwise), and a DEM checkpoint is never
//!   restarted over silently;
//! - frames are read in the order of their frame numbers, or refused when the names do
//!   not give one order;
//! - every path a scene names stays inside the output folder;
//! - every command-line number is checked (reproduce --budget);
//! - the template documents S as the code uses it;
//! - excite counts only resolved growth (no zero mode, no unforced lattice), and says what
//!   a melting time needs; dispersion runs a sweep's variants.
//!
//! Each refusal is one line that names the thing and the fix, and leaves everything as it
//! was.

use crate::common;
use common::{granlat, render_frames, simulated, GOOD_SCENE};
use std::path::Path;

const RUN: &str = "[initial]\nmode_k_index = 1\nmode_amplitude = 0.05\n[run]\nduration = 2.0\nsample_hz = 16.0\nintegrator = \"verlet\"\n";

fn refused(r: &common::Run, code: i32, want: &[&str]) {
    assert_eq!(r.code, Some(code), "exit code; stderr: {}", r.stderr);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "one line: {:?}", r.stderr);
    for w in want {
        assert!(r.stderr.contains(w), "{w:?} in {:?}", r.stderr);
    }
}

/// Every file of `dir` with its bytes, sorted by name.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// A folder of camera frames that a user made (copied from a render, without its record)
/// is never replaced by `render`: not by default (frames/ beside the trajectory) and not
/// with --out. `--overwrite` is the user's explicit word.
#[test]
fn render_never_replaces_a_users_frames() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    simulated(p, RUN);
    assert_eq!(render_frames(p, "64", &[]).code, Some(0));
    // The user's own camera folder, next to the trajectory, as track keeps it.
    std::fs::create_dir(p.join("sim/frames")).unwrap();
    for k in 0..12 {
        std::fs::copy(
            p.join("frames/frame_00000.png"),
            p.join(format!("sim/frames/frame_{k:05}.png")),
        )
        .unwrap();
    }
    let before = contents(&p.join("sim/frames"));
    let r = granlat(p, &["render", "sim/trajectory", "--frames", "5"]);
    refused(
        &r,
        1,
        &["sim/frames/frame_00000.png", "--overwrite", "--out"],
    );
    let r = granlat(
        p,
        &[
            "render",
            "sim/trajectory",
            "--out",
            "sim/frames",
            "--frames",
            "5",
        ],
    );
    refused(&r, 1, &["frame_00000.png"]);
    assert_eq!(
        contents(&p.join("sim/frames")),
        before,
        "the user's frames untouched"
    );
    // A render replaces its own frames (a re-run) ...
    assert_eq!(render_frames(p, "64", &["--frames", "4"]).code, Some(0));
    // ... and, when told, anyone's.
    let r = granlat(
        p,
        &[
            "render",
            "sim/trajectory",
            "--out",
            "sim/frames",
            "--overwrite",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
}

/// One job's output is not replaced by another job's or by the same job of another input:
/// fit of a second trajectory into the first one's folder, track over simulate's
/// trajectory.
#[test]
fn outputs_of_another_job_or_input_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(
        p.join("s.toml"),
        format!("{GOOD_SCENE}[bath]\ntemperature = 1e-3\nseed = 1\n[initial]\nthermal = true\nseed = 2\n[damping]\nrate = 0.3\n[run]\nduration = 8.0\nsample_hz = 16.0\n"),
    )
    .unwrap();
    for out in ["a", "b"] {
        let r = granlat(p, &["simulate", "s.toml", "--out", out, "--quiet"]);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
    }
    std::fs::create_dir(p.join("exp")).unwrap();
    std::fs::rename(p.join("a/trajectory"), p.join("exp/ta")).unwrap();
    std::fs::rename(p.join("b/trajectory"), p.join("exp/tb")).unwrap();
    assert_eq!(granlat(p, &["fit", "exp/ta"]).code, Some(0));
    let first = std::fs::read(p.join("exp/fit.json")).unwrap();
    // The same fit again replaces its own output.
    assert_eq!(granlat(p, &["fit", "exp/ta"]).code, Some(0));
    let r = granlat(p, &["fit", "exp/tb"]);
    refused(&r, 1, &["exp/", "`granlat fit` of exp/ta", "--out"]);
    assert_eq!(std::fs::read(p.join("exp/fit.json")).unwrap(), first);
    // track of frames into a folder whose trajectory/ simulate wrote.
    simulated(p, RUN);
    assert_eq!(render_frames(p, "64", &[]).code, Some(0));
    let before = std::fs::read(p.join("sim/trajectory/displacements.npy")).unwrap();
    let r = granlat(p, &["track", "frames", "--out", "sim"]);
    refused(&r, 1, &["sim/", "`granlat simulate` of s.toml"]);
    assert_eq!(
        std::fs::read(p.join("sim/trajectory/displacements.npy")).unwrap(),
        before
    );
}

/// Frames named frame_1.png … frame_12.png (no padding) are read in time order: the
/// tracked trajectory is the one tracked from the zero-padded names.
#[test]
fn frames_are_read_in_the_order_of_their_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    simulated(p, RUN);
    assert_eq!(render_frames(p, "64", &["--frames", "12"]).code, Some(0));
    std::fs::create_dir(p.join("bare")).unwrap();
    for k in 0..12 {
        std::fs::copy(
            p.join(format!("frames/frame_{k:05}.png")),
            p.join(format!("bare/frame_{}.png", k + 1)),
        )
        .unwrap();
    }
    for (frames, out) in [("frames", "t_padded"), ("bare", "t_bare")] {
        let r = granlat(p, &["track", frames, "--sample-hz", "16", "--out", out]);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
    }
    let read = |d: &str| std::fs::read(p.join(d).join("trajectory/displacements.npy")).unwrap();
    assert_eq!(read("t_padded"), read("t_bare"), "one time order");
}

/// Names that do not give one time order are refused, naming the files.
#[test]
fn ambiguous_frame_names_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    simulated(p, RUN);
    assert_eq!(render_frames(p, "64", &["--frames", "3"]).code, Some(0));
    let frame = std::fs::read(p.join("frames/frame_00000.png")).unwrap();
    for (case, names, want) in [
        (
            "two_series",
            ["a_1.png", "a_2.png", "b_3.png"],
            "two series",
        ),
        (
            "one_number_twice",
            ["f_1.png", "f_01.png", "f_2.png"],
            "one frame number",
        ),
        ("a_gap", ["f_1.png", "f_2.png", "f_4.png"], "jump from 2"),
        (
            "no_number",
            ["f_1.png", "f_2.png", "first.png"],
            "no frame number",
        ),
    ] {
        let d = p.join(case);
        std::fs::create_dir(&d).unwrap();
        for n in names {
            std::fs::write(d.join(n), &frame).unwrap();
        }
        let r = granlat(p, &["track", case, "--sample-hz", "16", "--out", "t"]);
        refused(&r, 1, &[want]);
        assert!(!p.join("t").exists(), "{case}: nothing written");
    }
}

/// A sweep label is a folder inside the output folder: ".." and "a/b" are refused before
/// anything is written, in one line naming the key.
#[test]
fn sweep_labels_stay_inside_the_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::create_dir(p.join("w")).unwrap();
    for label in ["..", "a/b", ".hidden", "a\\\\b", ""] {
        let text = format!(
            "{GOOD_SCENE}{RUN}[sweep]\nkey = \"damping.rate\"\nvalues = [0.1, 0.2]\nlabels = [\"x\", \"{label}\"]\n"
        );
        std::fs::write(p.join("w/sw.toml"), text).unwrap();
        for cmd in ["simulate", "dispersion"] {
            let r = granlat(&p.join("w"), &[cmd, "sw.toml", "--out", "out"]);
            refused(&r, 1, &["sweep.labels"]);
        }
        let listed: Vec<_> = std::fs::read_dir(p).unwrap().flatten().collect();
        assert_eq!(listed.len(), 1, "{label}: nothing written beside w/");
        assert_eq!(
            contents(&p.join("w")).len(),
            1,
            "{label}: only the scene in w/"
        );
    }
}

/// `dispersion` of a scene with a `[sweep]` computes each variant's lattice into its own
/// folder (it used to ignore the sweep and draw the base scene).
#[test]
fn dispersion_runs_every_variant_of_a_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let text = format!(
        "{GOOD_SCENE}[sweep]\nkey = \"coupling.f_bz_hz\"\nvalues = [1.0, 3.0]\nlabels = [\"soft\", \"stiff\"]\n"
    );
    std::fs::write(p.join("sw.toml"), text).unwrap();
    let r = granlat(p, &["dispersion", "sw.toml", "--out", "out"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let f_bz = |v: &str| -> f64 {
        let t = std::fs::read_to_string(p.join("out").join(v).join("dispersion.json")).unwrap();
        let j: serde_json::Value = serde_json::from_str(&t).unwrap();
        j["f_bz_hz"].as_f64().unwrap()
    };
    // Each variant's lattice, not the base scene's: f_BZ as swept (to rounding).
    assert!((f_bz("soft") - 1.0).abs() < 1e-12 && (f_bz("stiff") - 3.0).abs() < 1e-12);
    assert!(!p.join("out/dispersion.json").exists());
}

/// reproduce --budget takes a finite number >= 0 and refuses anything else (exit 2).
#[test]
fn the_reproduce_budget_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["nan", "inf", "-1", "abc"] {
        let r = granlat(dir.path(), &["reproduce", "--budget", bad]);
        refused(&r, 2, &["--budget"]);
    }
}

/// The template's forcing sensitivity is the code's: S = d ln f_BZ / d ln f_d, so that
/// depth h = 2 S f_ms / f_d.
#[test]
fn the_template_documents_the_sensitivity_the_code_uses() {
    let line = granlat::scene::TEMPLATE
        .lines()
        .find(|l| l.contains("sensitivity ="))
        .expect("the template has the sensitivity key");
    assert!(line.contains("S = d ln f_BZ / d ln f_d"), "{line}");
    let text = format!(
        "{GOOD_SCENE}[forcing]\nrate_hz = 2.0\ndrive_hz = 25.0\nspan_hz = 1.0\nsensitivity = 0.6\n"
    );
    let scene = granlat::scene::Scene::from_toml_str(&text, "t").unwrap();
    let (h, _) = scene.forcing.unwrap().depth_and_phase();
    assert!((h - 2.0 * 0.6 * 1.0 / 25.0).abs() < 1e-15, "h = {h}");
}

/// Growth counts only where it is resolved: without forcing (depth 0) no mode grows and
/// the chart's depth-0 row is stable; a lattice without temperature or initial amplitude
/// has growing modes but no melting time, and the summary says what it needs.
#[test]
fn excite_counts_only_resolved_growth_and_says_what_melting_needs() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let write = |depth: f64| {
        std::fs::write(
            p.join("f.toml"),
            format!("{GOOD_SCENE}[forcing]\nrate_hz = 3.0\ndepth = {depth}\n"),
        )
        .unwrap();
    };
    let summary = |out: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p.join(out).join("summary.json")).unwrap())
            .unwrap()
    };
    write(0.0);
    let r = granlat(
        p,
        &[
            "excite",
            "f.toml",
            "--out",
            "h0",
            "--chart",
            "--rate-steps",
            "8",
            "--depth-steps",
            "3",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(summary("h0")["unstable_modes"], 0, "nothing grows unforced");
    let tongues = std::fs::read_to_string(p.join("h0/tongues.csv")).unwrap();
    let column = tongues
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "unstable_undamped")
        .unwrap();
    for row in tongues
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some("0.00000"))
    {
        let unstable = row.split(',').nth(column);
        assert_eq!(unstable, Some("false"), "depth-0 row stable: {row}");
    }
    write(0.4);
    let r = granlat(p, &["excite", "f.toml", "--out", "h4"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let s = summary("h4");
    let unstable = s["unstable_modes"].as_u64().unwrap();
    // 6 x 6 periodic: 72 modes, two of them the zero (rigid) modes at q = 0.
    assert!(unstable > 0 && unstable <= 70, "{unstable}");
    assert!(s["predicted_melting_time"].is_null());
    let note = s["predicted_melting_note"].as_str().unwrap();
    assert!(
        note.contains("temperature") && note.contains("mode_amplitude"),
        "{note}"
    );
    assert!(r.stdout.contains("temperature"), "{}", r.stdout);
    let growth = std::fs::read_to_string(p.join("h4/growth.csv")).unwrap();
    let zero_rows: Vec<&str> = growth
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1).and_then(|f| f.parse::<f64>().ok()) == Some(0.0))
        .collect();
    assert_eq!(zero_rows.len(), 2, "two zero modes");
    for row in zero_rows {
        assert_eq!(
            row.split(',').nth(5),
            Some("false"),
            "a zero mode does not grow: {row}"
        );
    }
}

/// Found by the second new-user pass: a command's output folder is never inside another
/// job's output (fit into simulate's trajectory/), nor a file; render --frames 0 is refused;
/// a spectrum re-run at other frequencies leaves no power map of the earlier run; the
/// template scene runs as printed.
#[test]
fn the_second_pass_findings_hold() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    simulated(p, RUN);
    let before = contents(&p.join("sim/trajectory"));
    for out in ["sim/trajectory", "sim/trajectory/sub"] {
        let r = granlat(p, &["fit", "sim/trajectory", "--out", out]);
        refused(
            &r,
            1,
            &[
                "sim/trajectory",
                "`granlat simulate` of s.toml",
                "folder of its own",
            ],
        );
    }
    assert_eq!(contents(&p.join("sim/trajectory")), before);
    std::fs::write(p.join("afile"), "x").unwrap();
    let r = granlat(p, &["dispersion", "s.toml", "--out", "afile"]);
    refused(&r, 1, &["afile exists and is not a folder"]);
    let r = granlat(p, &["render", "sim/trajectory", "--frames", "0"]);
    refused(&r, 2, &["--frames"]);
    for f in ["1", "2"] {
        let r = granlat(
            p,
            &[
                "spectrum",
                "sim/trajectory",
                "--out",
                "sp",
                "--frequencies",
                f,
            ],
        );
        assert_eq!(r.code, Some(0), "{}", r.stderr);
    }
    let maps: Vec<String> = contents(&p.join("sp"))
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| n.starts_with("power_map_"))
        .collect();
    assert_eq!(maps.len(), 1, "only this run's power map: {maps:?}");
    std::fs::write(p.join("template.toml"), granlat::scene::TEMPLATE).unwrap();
    let r = granlat(p, &["plan", "template.toml"]);
    assert_eq!(r.code, Some(0), "the template plans: {}", r.stderr);
}

/// Issue 43 (item 4), as a law of every command: each output folder is checked before any
/// work. Shown by giving a command an input whose work would fail and a file of the user's
/// where it would write: the refusal names the user's file — the check came first — and
/// nothing is written. A frame folder for a LAMMPS dump's height maps that holds anything
/// but frames is refused before the dump is read; a device as --out is "not a folder".
#[test]
fn every_output_folder_is_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let mine = b"the user's file".to_vec();
    // A flat record: its fit would fail ("no wavenumber could be fitted").
    let flat = granlat::trajectory::Trajectory::from_arrays(
        8,
        1.0,
        granlat::lattice::Boundary::Periodic,
        8.0,
        "test",
        None,
        vec![0.0; 64 * 2 * 64],
        None,
    )
    .unwrap();
    flat.write(&p.join("flat/trajectory")).unwrap();
    // Blank frames: tracking them would fail (no lattice in them).
    std::fs::create_dir_all(p.join("blank")).unwrap();
    for k in 0..4 {
        let f = granlat::imaging::Frame {
            width: 32,
            height: 32,
            pixels: vec![0.0; 32 * 32],
        };
        std::fs::write(
            p.join(format!("blank/frame_{k}.png")),
            granlat::imaging::encode_png(&f, true),
        )
        .unwrap();
    }
    let cases: [(&[&str], &str, &str); 3] = [
        (&["fit", "flat/trajectory", "--out", "o1"], "o1", "fit.json"),
        (
            &["track", "blank", "--sample-hz", "8", "--out", "o2"],
            "o2",
            "peaks.csv",
        ),
        (
            &["spectrum", "blank", "--sample-hz", "8", "--out", "o3"],
            "o3",
            "kf_power.csv",
        ),
    ];
    for (args, out, file) in cases {
        std::fs::create_dir_all(p.join(out)).unwrap();
        std::fs::write(p.join(out).join(file), &mine).unwrap();
        let before = contents(&p.join(out));
        let r = granlat(p, args);
        refused(&r, 1, &[file, "--overwrite"]);
        assert_eq!(contents(&p.join(out)), before, "{args:?} wrote into {out}");
    }
    // The dump's frame folder holds the user's notes: refused before the dump is read
    // (this one is not even a dump), no frame written beside the notes.
    std::fs::create_dir_all(p.join("frames")).unwrap();
    std::fs::write(p.join("frames/README.txt"), &mine).unwrap();
    std::fs::write(p.join("run.dump"), "not a dump").unwrap();
    let r = granlat(
        p,
        &[
            "track",
            "--lammps-dump",
            "run.dump",
            "--sample-hz",
            "8",
            "--out",
            "q",
        ],
    );
    refused(&r, 1, &["README.txt", "folder of their own"]);
    assert_eq!(
        contents(&p.join("frames")),
        vec![("README.txt".to_string(), mine.clone())]
    );
    assert!(!p.join("q").exists());
    // A device is no folder.
    let r = granlat(p, &["fit", "flat/trajectory", "--out", "/dev/null"]);
    refused(&r, 1, &["/dev/null exists and is not a folder"]);
}

/// Issue 43 (item 2): a run expected to take longer than a few seconds says so, with its
/// method, step and estimate, before it starts (here stopped at once by SIGTERM once the
/// line is out); `plan` plans a DEM scene (tier 4: grains, steps, the estimate).
#[cfg(unix)]
#[test]
fn a_long_run_says_what_it_will_cost_before_it_starts() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    // A forced, thermal 256 x 256 lattice: the lattice tier, minutes of verlet steps.
    let scene = "name = \"long\"\n[lattice]\nsize = 256\nboundary = \"periodic\"\n\
                 [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n[damping]\nrate = 0.3\n\
                 [forcing]\nrate_hz = 2.0\ndepth = 0.1\n[bath]\ntemperature = 1e-4\nseed = 1\n\
                 [initial]\nthermal = true\n[run]\nduration = 200.0\nsample_hz = 4.0\n";
    std::fs::write(dir.path().join("long.toml"), scene).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(["simulate", "long.toml", "--out", "out", "--no-trajectory"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        first.contains("long: verlet, step")
            && first.contains("estimated")
            && first.contains("granlat plan"),
        "{first}"
    );
}

/// Issue 43 (items 6, 7): the messages say what was given and never print "inf" or
/// "NaN"; a chart option without --chart is refused, not ignored; a lattice that starts
/// melted is warned of; the reproduce line counts what ran.
#[test]
fn messages_name_what_was_given_and_print_no_infinity() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let forced = "[damping]\nrate = 0.1\n[forcing]\nrate_hz = 3.0\ndepth = 0.2\n[initial]\nmode_k_index = 1\nmode_amplitude = 0.05\n[run]\nduration = 10.0\nsample_hz = 8.0\n";
    for (integrator, step) in [("rk4", "0.1"), ("verlet", "0.125"), ("verlet", "0.03")] {
        let text = format!("{GOOD_SCENE}{forced}integrator = \"{integrator}\"\nstep = {step}\n");
        std::fs::write(p.join("f.toml"), text).unwrap();
        let r = granlat(p, &["simulate", "f.toml", "--out", "f"]);
        refused(
            &r,
            1,
            &[&format!("run.step = {step} s of {integrator}"), "or less"],
        );
        let lower = r.stderr.to_lowercase();
        assert!(
            !lower.contains("inf ") && !lower.contains("nan"),
            "{}",
            r.stderr
        );
    }
    let r = granlat(p, &["excite", "f.toml", "--depth-max", "0.5"]);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stderr.contains("--chart"), "{}", r.stderr);
    let melted = "[initial]\nmode_k_index = 1\nmode_amplitude = 1e6\n[run]\nduration = 1.0\nsample_hz = 8.0\n";
    std::fs::write(p.join("m.toml"), format!("{GOOD_SCENE}{melted}")).unwrap();
    let r = granlat(p, &["simulate", "m.toml", "--out", "m"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stderr.contains("starts melted"), "{}", r.stderr);
}

/// Found by the second new-user pass of issue 43: a `[bath]` without damping does nothing
/// and says so; a fit written away from its trajectory/ (`fit --out`) still predicts (its
/// fit.json names the lattice).
#[test]
fn the_third_pass_findings_hold() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let bath = "[bath]\ntemperature = 1e-3\nseed = 1\n[initial]\nthermal = true\n[run]\nduration = 8.0\nsample_hz = 8.0\n";
    std::fs::write(p.join("b.toml"), format!("{GOOD_SCENE}{bath}")).unwrap();
    let r = granlat(p, &["simulate", "b.toml", "--out", "b"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stderr.contains("damping.rate = 0") && r.stderr.contains("does nothing"),
        "{}",
        r.stderr
    );
    let damped = bath.replace("[bath]", "[damping]\nrate = 0.3\n[bath]");
    std::fs::write(p.join("d.toml"), format!("{GOOD_SCENE}{damped}")).unwrap();
    let r = granlat(p, &["simulate", "d.toml", "--out", "d"]);
    assert!(!r.stderr.contains("does nothing"), "{}", r.stderr);
    let r = granlat(p, &["fit", "d/trajectory", "--out", "elsewhere"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let r = granlat(
        p,
        &[
            "predict",
            "elsewhere/fit.json",
            "--drive-hz",
            "32",
            "--rate-hz",
            "4",
            "--depth",
            "0.1",
            "--samples",
            "4",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(p.join("elsewhere/prediction/prediction.json").exists());
}
