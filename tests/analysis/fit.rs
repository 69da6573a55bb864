//! Fitting f_BZ and γ back out of a thermal trajectory of known parameters.
//! Law: the thermal lattice's transverse (1,1) modes are independent damped
//! oscillators at ω_j = 2π f_BZ sin(π j/n). From ≈ 2000 samples at 16 Hz of a 34 x 34
//! lattice the estimate must be within 1% (f_BZ) and 10% (γ) of the truth, and the
//! truth within 3 of its standard errors — for every seed tried (the errors are
//! calibrated: z-scores over many seeds have unit spread, checked while developing).

use crate::common;
use common::granlat;
use granlat::fit::{fit, Estimator, FitError};
use granlat::trajectory::Trajectory;

fn thermal(duration: f64, seed: u64) -> Trajectory {
    common::Thermal {
        size: 34,
        boundary: "periodic",
        f_bz: 2.0,
        ratio: 0.37,
        seed,
        start_seed: seed + 100,
        duration,
    }
    .record(false)
}

#[test]
fn recovers_f_bz_and_damping_within_errors() {
    for seed in [3, 8] {
        let traj = thermal(125.0, seed);
        assert_eq!(traj.samples(), 2001);
        let r = fit(&traj).unwrap();
        println!(
            "seed {seed}: f_BZ {:.5} ± {:.5}, γ {:.4} ± {:.4}",
            r.f_bz.value, r.f_bz.stderr, r.damping.value, r.damping.stderr
        );
        assert!((r.f_bz.value - 2.0).abs() < 0.01 * 2.0, "f_BZ within 1%");
        assert!(
            (r.f_bz.value - 2.0).abs() < 3.0 * r.f_bz.stderr,
            "truth within 3σ of f_BZ"
        );
        assert!((r.damping.value - 0.3).abs() < 0.1 * 0.3, "γ within 10%");
        assert!(
            (r.damping.value - 0.3).abs() < 3.0 * r.damping.stderr,
            "truth within 3σ of γ"
        );
        assert!(r.points.iter().all(|p| p.method == Estimator::Whittle));
        // Equipartition, from the velocities, agrees.
        assert!((r.f_bz_equipartition.value - 2.0).abs() < 3.0 * r.f_bz_equipartition.stderr);
        assert!(!r.disagree);
        // Without velocities: the exact sampled-oscillator relation of lags 0..3.
        let bare = Trajectory {
            velocities: None,
            ..traj.clone()
        };
        let rb = fit(&bare).unwrap();
        println!(
            "  from lags 0..3: {:.5} ± {:.5}",
            rb.f_bz_equipartition.value, rb.f_bz_equipartition.stderr
        );
        assert!((rb.f_bz_equipartition.value - 2.0).abs() < 3.0 * rb.f_bz_equipartition.stderr);
        assert!((rb.f_bz_equipartition.value - 2.0).abs() < 0.01 * 2.0);
    }
}

#[test]
fn white_measurement_noise_is_absorbed_by_both_estimators() {
    // Position noise (a camera's localization error) adds a white floor: the Whittle fit
    // absorbs it (floor parameter), the lag-1..4 relation never sees it (lag 0 only).
    let mut traj = thermal(125.0, 5);
    traj.velocities = None;
    let rms = {
        let d = &traj.displacements;
        (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt()
    };
    let mut s: u64 = 99;
    for x in traj.displacements.iter_mut() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        *x += 1.5 * rms * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
    }
    let r = fit(&traj).unwrap();
    println!(
        "noisy: whittle {:.4} ± {:.4}, lags {:.4} ± {:.4}, γ {:.3} ± {:.3}",
        r.f_bz.value,
        r.f_bz.stderr,
        r.f_bz_equipartition.value,
        r.f_bz_equipartition.stderr,
        r.damping.value,
        r.damping.stderr
    );
    assert!(
        (r.f_bz.value - 2.0).abs() < 3.0 * r.f_bz.stderr && (r.f_bz.value - 2.0).abs() < 0.01 * 2.0
    );
    assert!((r.damping.value - 0.3).abs() < 3.0 * r.damping.stderr);
    assert!(!r.disagree);
}

/// A periodic lattice whose (1,1)_T mode amplitudes are given processes: u = Σ_j 2 Re(A_j e^{iq_j·R}) p
/// (0 < j < n/2) on the (1,1) family, so `diagonal_amplitudes` returns A_j exactly.
fn from_modes(
    n: usize,
    samples: usize,
    sample_hz: f64,
    amp: impl Fn(usize, usize) -> (f64, f64),
) -> Trajectory {
    let l = granlat::lattice::Lattice::geometry(n, 1.0, granlat::scene::Boundary::Periodic);
    let sites = l.sites();
    let p = std::f64::consts::FRAC_1_SQRT_2;
    let mut d = vec![0.0; samples * 2 * n * n];
    for j in 1..n / 2 {
        let q = granlat::modes::path::k_11t(j, n, 1.0) / std::f64::consts::SQRT_2;
        for k in 0..samples {
            let (re, im) = amp(j, k);
            for (i, r) in sites.iter().enumerate() {
                let ph = q * (r[0] + r[1]);
                let v = 2.0 * (re * ph.cos() - im * ph.sin());
                d[k * 2 * n * n + 2 * i] += v * p;
                d[k * 2 * n * n + 2 * i + 1] -= v * p;
            }
        }
    }
    Trajectory {
        size: n,
        spacing: 1.0,
        boundary: granlat::scene::Boundary::Periodic,
        sample_hz,
        source: "synthetic".into(),
        sites,
        displacements: d,
        velocities: None,
        extra: Default::default(),
    }
}

#[test]
fn a_coloured_bath_is_flagged_as_not_thermal() {
    // Oscillators driven by strongly coloured noise (an OU force with correlation time
    // 1/ω₀): the spectrum is no longer a thermal oscillator's, so the Whittle points scatter
    // about the sine law far beyond their errors (χ²/dof ≫ 3), whatever the lag relation says.
    let (n, samples, fs) = (12, 4000, 16.0);
    let dt = 1.0 / fs;
    let mut s: u64 = 3;
    let mut normal = move || {
        let mut u = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (-2.0 * u().max(1e-300).ln()).sqrt() * (2.0 * std::f64::consts::PI * u()).cos()
    };
    let mut series = vec![vec![(0.0, 0.0); samples]; n / 2];
    for (j, out) in series.iter_mut().enumerate().skip(1) {
        let w =
            2.0 * std::f64::consts::PI * 2.0 * (std::f64::consts::PI * j as f64 / n as f64).sin();
        let (gamma, lam) = (0.3, w);
        let h = dt / 20.0;
        let (mut x, mut v, mut f) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
        for k in 0..samples * 20 {
            for c in 0..2 {
                f[c] += -lam * f[c] * h + (2.0 * lam * h).sqrt() * normal();
                v[c] += (-w * w * x[c] - gamma * v[c] + f[c]) * h;
                x[c] += v[c] * h;
            }
            if k % 20 == 0 {
                out[k / 20] = (x[0], x[1]);
            }
        }
    }
    let traj = from_modes(n, samples, fs, |j, k| series[j][k]);
    let r = fit(&traj).unwrap();
    println!(
        "coloured: whittle {:.4} ± {:.4} (χ²/dof {:.1}), lags {:.4} ± {:.4}",
        r.f_bz.value,
        r.f_bz.stderr,
        r.f_bz.chi2_dof,
        r.f_bz_equipartition.value,
        r.f_bz_equipartition.stderr
    );
    // Not a thermal lattice: its caveats say so (the spectral points misfit the sine law).
    let c = granlat::fit::caveats::caveats(&traj, Some(&r), None);
    assert!(
        c.iter().any(|c| c.contains("not a thermal lattice")),
        "flagged: {c:?}"
    );
}

#[test]
fn short_records_use_the_matrix_pencil() {
    let traj = thermal(6.0, 7);
    let r = fit(&traj).unwrap();
    let pencil = r
        .points
        .iter()
        .filter(|p| p.method == Estimator::Pencil)
        .count();
    println!(
        "97 samples: {pencil} pencil points, f_BZ {:.4} ± {:.4}",
        r.f_bz.value, r.f_bz.stderr
    );
    assert!(pencil > 0, "low modes have fewer than 8 periods in 6 s");
    assert!(r.f_bz.value.is_finite() && r.f_bz.stderr.is_finite());
    assert!(
        (r.f_bz.value - 2.0).abs() < 3.0 * r.f_bz.stderr,
        "honest error bars"
    );
}

#[test]
fn bad_trajectories_are_refused() {
    let traj = thermal(0.5, 1);
    assert!(matches!(fit(&traj), Err(FitError::TooShort(9))));
    let mut t = thermal(4.0, 1);
    t.displacements[100] = f64::NAN;
    assert!(matches!(fit(&t), Err(FitError::NotFinite(0))));
    // CLI: one line, non-zero, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let mut t = thermal(4.0, 1);
    t.displacements[5000] = f64::NAN;
    t.write(&dir.path().join("trajectory")).unwrap();
    let r = granlat(dir.path(), &["fit", "trajectory", "--out", "o"]);
    assert_eq!(r.code, Some(1));
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("non-finite"), "{}", r.stderr);
    assert!(!dir.path().join("o").exists());
    let r = granlat(dir.path(), &["fit", "nowhere", "--out", "o"]);
    assert_eq!(r.code, Some(1));
    assert!(r.stderr.contains("meta.json"), "{}", r.stderr);
}

/// The record `traj` as a drifting, tracked pattern: every site's displacement shifted by
/// one uniform translation U(t) (a slow wander of rms ≈ `drift` a, ten times the thermal
/// rms at `drift` = 0.02) and sites.npy replaced by a tracked lattice, the ideal sites
/// jittered by up to ±`jitter` a (the displacements as they were).
fn drifting_and_tracked(traj: &Trajectory, drift: f64, jitter: f64) -> Trajectory {
    let n = traj.sites_count();
    let jit = common::random_field(2 * n, 2.0 * jitter, 11);
    let mut out = traj.clone();
    for (i, s) in out.sites.iter_mut().enumerate() {
        s[0] += jit[2 * i];
        s[1] += jit[2 * i + 1];
    }
    let translate = |field: &mut Vec<f64>, scale: f64| {
        for (k, sample) in field.chunks_exact_mut(2 * n).enumerate() {
            let t = k as f64 / traj.sample_hz;
            let u = [
                drift * (0.9 * (0.05 * t).sin() + 0.5 * (0.31 * t + 1.0).cos()),
                drift * (1.1 * (0.07 * t + 0.4).sin()),
            ];
            for p in sample.chunks_exact_mut(2) {
                p[0] += scale * u[0];
                p[1] += scale * u[1];
            }
        }
    };
    translate(&mut out.displacements, 1.0);
    if let Some(v) = out.velocities.as_mut() {
        // A velocity field shifted by a uniform amount: the translation's own rate.
        translate(v, 0.05);
    }
    out
}

/// Law: a uniform translation of the whole pattern is the lattice's q = 0 motion,
/// orthogonal to every mode the fit reads, and the modes' phases belong to the lattice
/// index, not to measured site positions. So the fit of a drifting record with tracked
/// (jittered) sites is the fit of the clean one: f_BZ, γ, k1/m and k2/m equal to rounding
/// (the inputs differ by one subtraction per value, ~1e-16 relative, and the optimisers
/// stop within 1e-4 of a standard error of their optimum, so two fits of one record
/// agree within 2e-4 σ), the translation's rms reported. Before the phases moved to the
/// index, 0.01 a of jitter took k1/m from 39.5 to −0.004 s⁻² (issue 43).
/// Periodic (the (1,1)_T fit and the joint spring fit) and free (normal modes). A free
/// record's modes are retaken at the fitted k2/k1 until it settles within three errors
/// (`fit::fit_springs`), a discrete path that rounding can change by one round; its final
/// fits with the modes taken anywhere in 0.35–0.39 agree within 0.3 σ (measured there),
/// so a free record's numbers are held to 0.3 σ.
#[test]
fn the_fit_ignores_a_drifting_pattern_and_tracked_sites() {
    use granlat::jobs::{self, FitJob};
    for boundary in ["periodic", "free"] {
        let clean = common::Thermal {
            size: 16,
            boundary,
            f_bz: 2.0,
            ratio: 0.37,
            seed: 5,
            start_seed: 6,
            duration: 60.0,
        }
        .record(false);
        for (drift, jitter) in [(0.02, 0.01), (0.02, 0.2)] {
            let moved = drifting_and_tracked(&clean, drift, jitter);
            let (a, b) = (jobs::fit(&clean).unwrap(), jobs::fit(&moved).unwrap());
            let (ra, rb) = (a.record(&clean), b.record(&moved));
            assert!(rb.translation_removed, "{boundary}: a zero mode");
            assert!(
                rb.translation_rms_a > 0.5 * drift && rb.translation_rms_a < 2.0 * drift,
                "{boundary}: rms {} reported",
                rb.translation_rms_a
            );
            let within = if boundary == "free" { 0.3 } else { 2e-4 };
            let same = |what: &str, x: Option<f64>, y: Option<f64>, se: Option<f64>| {
                let (x, y, se) = (x.unwrap(), y.unwrap(), se.unwrap());
                println!("{boundary} drift {drift} jitter {jitter}: {what} {x} vs {y} (σ {se})");
                assert!(
                    (x - y).abs() <= within * se,
                    "{boundary}: {what} {x} vs {y}"
                );
            };
            same("k1/m", ra.k1_over_m, rb.k1_over_m, ra.k1_over_m_stderr);
            same("k2/m", ra.k2_over_m, rb.k2_over_m, ra.k2_over_m_stderr);
            if let (FitJob::Periodic { fit: fa, .. }, FitJob::Periodic { fit: fb, .. }) = (&a, &b) {
                let f = |r: &granlat::fit::FitReport| Some(r.f_bz.value);
                same("f_BZ", f(fa), f(fb), Some(fa.f_bz.stderr));
                let g = |r: &granlat::fit::FitReport| Some(r.damping.value);
                same("γ", g(fa), g(fb), Some(fa.damping.stderr));
                assert!((fa.f_bz.value - 2.0).abs() < 3.0 * fa.f_bz.stderr);
            }
        }
    }
}
