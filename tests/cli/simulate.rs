//! `granlat simulate`: the files of INTERFACE.md, determinism across thread counts, the
//! extremes (n = 2, n = 256, unstable steps, blow-ups) and bad input — each bad case one
//! line on stderr, non-zero exit, no output.

use crate::common;
use common::{granlat, granlat_env, GOOD_SCENE};
use std::path::Path;

fn scene_with_run(extra: &str) -> String {
    format!("{GOOD_SCENE}\n[damping]\nrate = 0.1\n{extra}")
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn rejected(text: &str, expect: &str) {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "s.toml", text);
    let r = granlat(dir.path(), &["simulate", "s.toml", "--out", "out"]);
    assert_eq!(r.code, Some(1), "stderr: {}", r.stderr);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "one line: {}", r.stderr);
    assert!(
        r.stderr.contains(expect),
        "expected {expect:?} in {}",
        r.stderr
    );
    assert!(!dir.path().join("out").exists(), "no output");
}

#[test]
fn writes_trajectory_observables_summary_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let text = scene_with_run("[initial]\nmode_k_index = 2\nmode_amplitude = 0.05\n[run]\nduration = 4.0\nsample_hz = 8.0\n");
    write(dir.path(), "s.toml", &text);
    let r = granlat(dir.path(), &["simulate", "s.toml", "--out", "o"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let o = dir.path().join("o");
    let obs = std::fs::read_to_string(o.join("observables.csv")).unwrap();
    assert!(obs.starts_with("time,lindemann,energy,"), "{}", &obs[..60]);
    assert_eq!(obs.lines().count(), 1 + 33, "samples at t = 0, 1/8, ..., 4");
    assert!(!obs.contains("NaN"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("summary.json")).unwrap()).unwrap();
    for key in [
        "integrator",
        "steps",
        "wall_seconds",
        "lindemann_definition",
    ] {
        assert!(!summary[key].is_null(), "summary.json lacks {key}");
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("trajectory/meta.json")).unwrap())
            .unwrap();
    assert_eq!(meta["size"], 6);
    assert_eq!(meta["sample_hz"], 8.0);
    let t = granlat::trajectory::Trajectory::read(&o.join("trajectory")).unwrap();
    assert_eq!((t.samples(), t.sites_count()), (33, 36));
    assert_eq!(
        &std::fs::read(o.join("lindemann.png")).unwrap()[..4],
        b"\x89PNG"
    );
}

/// The displacements `granlat simulate` writes for `scene` on 1 and on 2 threads.
fn displacements_on_1_and_2_threads(scene: &str) -> Vec<Vec<u8>> {
    displacements_under(
        scene,
        &[&[("RAYON_NUM_THREADS", "1")], &[("RAYON_NUM_THREADS", "2")]],
    )
}

/// The displacements `granlat simulate` writes for `scene` in each environment.
fn displacements_under(scene: &str, envs: &[&[(&str, &str)]]) -> Vec<Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "s.toml", scene);
    envs.iter()
        .enumerate()
        .map(|(i, env)| {
            let out = format!("o{i}");
            let r = granlat_env(
                dir.path(),
                &["simulate", "s.toml", "--out", &out, "--quiet"],
                env,
            );
            assert_eq!(r.code, Some(0), "{}", r.stderr);
            std::fs::read(dir.path().join(out).join("trajectory/displacements.npy")).unwrap()
        })
        .collect()
}

/// Law: every vector build computes the portable build's arithmetic (no fused
/// multiply–add, no reordered sums), so `GRANLAT_SIMD=portable` writes the same bits as
/// the widest build this CPU has — harmonic (hand-written AVX stencil) and quartic
/// (compiled-for stencil) springs, DOPRI5's stage sums and error norm.
#[test]
fn the_portable_build_writes_the_widest_builds_bits() {
    for springs in ["", "quartic = 0.3\n"] {
        let text = GOOD_SCENE.replace("size = 6", "size = 24").replacen("[coupling]\n", &format!("[coupling]\n{springs}"), 1)
            + "[damping]\nrate = 0.5\n[initial]\nthermal = true\ntemperature = 1e-3\nseed = 6\n[run]\nduration = 0.5\nsample_hz = 8.0\nintegrator = \"dopri5\"\ntolerance = 1e-7\n";
        let files = displacements_under(&text, &[&[], &[("GRANLAT_SIMD", "portable")]]);
        assert_eq!(files[0], files[1], "springs {springs:?}");
    }
}

/// An unknown vector level is refused in one line naming the variable and its values.
#[test]
fn an_unknown_vector_level_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "s.toml", &scene_with_run(""));
    let r = granlat_env(
        dir.path(),
        &["simulate", "s.toml", "--out", "o"],
        &[("GRANLAT_SIMD", "sse9")],
    );
    assert_eq!(r.code, Some(1), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("GRANLAT_SIMD=\"sse9\"")
            && r.stderr.contains("portable, avx, avx2 or avx512f"),
        "{}",
        r.stderr
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn bit_identical_whatever_the_thread_count() {
    // verlet with a bath on n = 64 (4096 sites, below the parallel forces' 65 536): the
    // bath noise is drawn in one sequential stream whatever the pool.
    let text = GOOD_SCENE.replace("size = 6", "size = 64")
        + "[damping]\nrate = 0.5\n[bath]\ntemperature = 1e-3\nseed = 5\n[initial]\nthermal = true\nseed = 6\n[run]\nduration = 0.5\nsample_hz = 8.0\ntolerance = 1e-3\n";
    let files = displacements_on_1_and_2_threads(&text);
    assert_eq!(files[0], files[1]);
}

#[test]
fn the_nystrom_pair_is_bit_identical_whatever_the_thread_count() {
    // n = 256 (65 536 sites) splits the stencil's rows over threads; the Nyström form's
    // stage sums run on one.
    let text = GOOD_SCENE.replace("size = 6", "size = 256")
        + "[damping]\nrate = 0.5\n[initial]\nthermal = true\ntemperature = 1e-3\nseed = 6\n[run]\nduration = 0.25\nsample_hz = 8.0\nintegrator = \"dop853_nystrom\"\ntolerance = 1e-6\n";
    let files = displacements_on_1_and_2_threads(&text);
    assert_eq!(files[0], files[1]);
}

#[test]
fn bounded_modal_records_and_their_spring_fits_are_bit_identical_whatever_the_thread_count() {
    // A fixed 16 x 16 thermal lattice: the modal tier's dense basis forms its fields in
    // blocks of 64 samples (here 2 full and 1 partial) by matrix products, and the
    // spring fit projects the record on the normal modes and fits every mode in parallel.
    let dir = tempfile::tempdir().unwrap();
    let text = GOOD_SCENE
        .replace("size = 6", "size = 16")
        .replace("boundary = \"periodic\"", "boundary = \"fixed\"")
        + "[damping]\nrate = 0.5\n[bath]\ntemperature = 1e-3\nseed = 5\n[initial]\nthermal = true\nseed = 6\n[run]\nduration = 10.0\nsample_hz = 16.0\n";
    write(dir.path(), "s.toml", &text);
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let out = format!("o{threads}");
        let env = [("RAYON_NUM_THREADS", threads)];
        let r = granlat_env(
            dir.path(),
            &["simulate", "s.toml", "--out", &out, "--quiet"],
            &env,
        );
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let traj = format!("{out}/trajectory");
        let fit = format!("{out}/fit");
        let r = granlat_env(dir.path(), &["fit", &traj, "--out", &fit], &env);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let o = dir.path().join(&out);
        files.push((
            std::fs::read(o.join("trajectory/displacements.npy")).unwrap(),
            std::fs::read(o.join("fit/fit.json")).unwrap(),
        ));
    }
    assert!(files[0].0 == files[1].0, "the trajectories differ");
    assert!(files[0].1 == files[1].1, "the fits differ");
}

#[test]
fn smallest_and_large_lattices_run() {
    for (n, duration) in [(2, "2.0"), (256, "0.25")] {
        let dir = tempfile::tempdir().unwrap();
        let text = GOOD_SCENE.replace("size = 6", &format!("size = {n}"))
            + &format!("[initial]\nmode_k_index = 1\nmode_amplitude = 0.01\n[run]\nduration = {duration}\nsample_hz = 8.0\ntolerance = 1e-4\n");
        write(dir.path(), "s.toml", &text);
        let r = granlat(dir.path(), &["simulate", "s.toml", "--out", "o", "--quiet"]);
        assert_eq!(r.code, Some(0), "n = {n}: {}", r.stderr);
    }
}

#[test]
fn a_step_beyond_the_stability_limit_is_refused_with_a_working_step() {
    // ω_max = 2π·2.34 Hz = 14.7 s⁻¹ (X point, f_BZ √1.37) for f_BZ = 2 Hz, k2/k1 = 0.37: verlet's limit 2/ω_max = 0.136 s.
    rejected(
        &scene_with_run(
            "[run]\nduration = 2.0\nsample_hz = 2.0\nintegrator = \"verlet\"\nstep = 0.5\n",
        ),
        "its stability limit is 1.3",
    );
    rejected(
        &scene_with_run(
            "[run]\nduration = 2.0\nsample_hz = 2.0\nintegrator = \"verlet\"\nstep = 0.5\n",
        ),
        "set run.step =",
    );
}

#[test]
fn a_step_too_long_for_the_anharmonic_springs_is_refused_before_it_blows_up() {
    // A huge quartic amplitude: the effective stiffness far exceeds the harmonic one.
    // The stability check includes the quartic stiffening at the initial amplitude, so
    // the step is refused up front (it used to blow up mid-run), with one that works.
    let text = GOOD_SCENE.replace("next_nearest_ratio = 0.37", "next_nearest_ratio = 0.37\nquartic = 50.0")
        + "[initial]\nmode_k_index = 3\nmode_amplitude = 3.0\n[run]\nduration = 5.0\nsample_hz = 4.0\nintegrator = \"verlet\"\nstep = 0.05\n";
    rejected(&text, "is unstable for the fastest mode");
    rejected(&text, "set run.step =");
}

#[test]
fn bad_run_sections() {
    rejected(
        &scene_with_run("[run]\nduration = 1.0\nsample_hz = 4.0\nintegrator = \"leapfrog\"\n"),
        "run.integrator: unknown variant `leapfrog`",
    );
    rejected(
        &scene_with_run("[run]\nduration = 0.0\nsample_hz = 4.0\n"),
        "run.duration = 0 is not allowed",
    );
    rejected(
        &scene_with_run("[run]\nduration = -1.0\nsample_hz = 4.0\n"),
        "run.duration = -1 is not allowed",
    );
    rejected(
        &scene_with_run("[run]\nduration = 1.0\nsample_hz = 0.0\n"),
        "run.sample_hz = 0 is not allowed",
    );
    rejected(
        &scene_with_run("[run]\nduration = 1.0\nsample_hz = -2.0\n"),
        "run.sample_hz = -2 is not allowed",
    );
    rejected(
        &scene_with_run("[run]\nduration = 1.0\nsample_hz = 100.0\nstep = 0.05\n"),
        "the sample rate cannot exceed the step rate",
    );
    rejected(
        &scene_with_run("[run]\nduration = 0.1\nsample_hz = 4.0\n"),
        "shorter than one sample interval",
    );
    rejected(&scene_with_run(""), "no [run] section");
    rejected(
        &scene_with_run("[bath]\ntemperature = 1e-3\n[run]\nduration = 1.0\nsample_hz = 4.0\nintegrator = \"rk4\"\n"),
        "cannot integrate the Langevin bath",
    );
    rejected(
        &scene_with_run("[run]\nduration = 1.0\nsample_hz = 4.0\nintegrator = \"modal\"\n")
            .replace(
                "next_nearest_ratio = 0.37",
                "next_nearest_ratio = 0.37\nquartic = 1.0",
            ),
        "the modal tier needs a linear lattice",
    );
    rejected(
        &scene_with_run("[forcing]\nrate_hz = 2.0\n[run]\nduration = 1.0\nsample_hz = 4.0\n"),
        "forcing.depth",
    );
    rejected(
        &scene_with_run("[forcing]\nrate_hz = 2.0\ndrive_hz = 32.0\nspan_hz = 50.0\nsensitivity = 1.5\n[run]\nduration = 1.0\nsample_hz = 4.0\n"),
        "h = 2 |S| f_ms / f_d <= 1",
    );
}
