//! The multi-dimensional FFT against a naive DFT (the slow, obviously-correct twin) on
//! small random inputs of awkward sizes: agreement to 1e-12 relative (rounding of the
//! O(n log n) algorithm against an O(n²) sum, both in double precision). And the
//! diagonal mode amplitudes of a standing wave: |A_j| = A/2 exactly, zero elsewhere.

use crate::common;
use common::lattice;
use granlat::lattice::DisplacementField;
use granlat::scene::Boundary;
use granlat::spectral::{diagonal_amplitudes, fft3, fft_nd, Diagonal};
use granlat::trajectory::Trajectory;
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;
use std::f64::consts::PI;

fn random(len: usize, seed: u64) -> Vec<Complex64> {
    let mut s = seed | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..len).map(|_| Complex64::new(next(), next())).collect()
}

fn naive(x: &[Complex64], shape: &[usize], sign: f64) -> Vec<Complex64> {
    let total: usize = shape.iter().product();
    let idx = |mut i: usize| -> Vec<usize> {
        let mut v = vec![0; shape.len()];
        for d in (0..shape.len()).rev() {
            v[d] = i % shape[d];
            i /= shape[d];
        }
        v
    };
    (0..total)
        .map(|k| {
            let kk = idx(k);
            (0..total)
                .map(|j| {
                    let jj = idx(j);
                    let phase: f64 = (0..shape.len())
                        .map(|d| (kk[d] * jj[d]) as f64 / shape[d] as f64)
                        .sum();
                    x[j] * Complex64::from_polar(1.0, sign * 2.0 * PI * phase)
                })
                .sum()
        })
        .collect()
}

#[test]
fn fft_equals_naive_dft() {
    for (shape, seed) in [
        (vec![5, 6, 7], 1u64),
        (vec![8, 3, 20], 2),
        (vec![2, 17, 4], 3),
        (vec![9, 10], 4),
        (vec![33], 5),
    ] {
        let total: usize = shape.iter().product();
        let x = random(total, seed);
        for (dir, sign) in [(FftDirection::Forward, -1.0), (FftDirection::Inverse, 1.0)] {
            let mut y = x.clone();
            if shape.len() == 3 {
                fft3(&mut y, shape[0], shape[1], shape[2], dir);
            } else {
                fft_nd(&mut y, &shape, dir);
            }
            let z = naive(&x, &shape, sign);
            let scale = z.iter().map(|c| c.norm()).fold(0.0, f64::max);
            let err = y
                .iter()
                .zip(&z)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
                / scale;
            assert!(err < 1e-12, "{shape:?} {dir:?}: {err:e}");
        }
    }
}

#[test]
fn diagonal_amplitudes_of_a_standing_wave() {
    let n = 12;
    let l = lattice(n, Boundary::Periodic, 2.0, 0.37, 1.0);
    let amp = 0.03;
    let u = DisplacementField::mode_11t(&l, 4, amp).u;
    let traj = Trajectory {
        size: n,
        spacing: 1.0,
        boundary: Boundary::Periodic,
        sample_hz: 1.0,
        source: "test".into(),
        sites: l.sites(),
        displacements: u,
        velocities: None,
        extra: Default::default(),
    };
    let plus = diagonal_amplitudes(&traj, Diagonal::Plus);
    let minus = diagonal_amplitudes(&traj, Diagonal::Minus);
    for j in 0..=n / 2 {
        let want = if j == 4 { amp / 2.0 } else { 0.0 };
        assert!(
            (plus[j][0].norm() - want).abs() < 1e-15,
            "j={j}: {}",
            plus[j][0]
        );
        assert!(
            minus[j][0].norm() < 1e-15,
            "the (1,-1) family is empty: {}",
            minus[j][0]
        );
    }
}

/// Tapers: unit-power normalization keeps the expected level of white noise,
/// E[P_m] = σ²Δ for every taper (Parseval with Σw²/T = 1); the tolerance is 5
/// standard errors of the frequency-averaged estimate (1/√T relative for a
/// single taper). And sidelobe decay: a tone half way between bins leaks as
/// 1/Δm² with no taper but as 1/Δm⁶ under Hann, so 100 bins away the tapered
/// leakage is below 1e-3 of the rectangular one.
#[test]
fn tapers_keep_noise_level_and_cut_leakage() {
    use granlat::spectral::{tapered_periodogram, Taper};
    let t = 4096;
    let dt = 0.05;
    // random() is uniform on (-0.5, 0.5) per component: σ² = 2/12 per complex sample.
    let x = random(t, 7);
    let sigma2 = 2.0 / 12.0;
    for taper in [Taper::Rect, Taper::Hann, Taper::Multitaper] {
        let p = tapered_periodogram(&x, dt, taper);
        let mean = p.iter().sum::<f64>() / t as f64;
        let rel = (mean / (sigma2 * dt) - 1.0).abs();
        assert!(
            rel < 5.0 / (t as f64).sqrt(),
            "{taper:?}: level off by {rel}"
        );
    }
    let tone: Vec<Complex64> = (0..t)
        .map(|k| Complex64::from_polar(1.0, 2.0 * PI * 10.5 * k as f64 / t as f64))
        .collect();
    let leak = |taper| {
        let p = tapered_periodogram(&tone, dt, taper);
        p[110] / p.iter().cloned().fold(0.0, f64::max)
    };
    let rect = leak(Taper::Rect);
    for taper in [Taper::Hann, Taper::Multitaper] {
        let l = leak(taper);
        assert!(l < 1e-3 * rect, "{taper:?}: leakage {l:e} vs rect {rect:e}");
    }
}

/// The (k, f) power of a known tone: a (1,1)_T standing wave j = 4 of amplitude A
/// oscillating as cos(2π f₀ t) with f₀ on a frequency bin. Its diagonal amplitude is
/// (A/2) cos(2π f₀ t) (above), whose untapered periodogram (Δ/T)|X_m|² is
/// (Δ/T)(A T/4)² at ±f₀ and zero elsewhere (no leakage on a bin); folded onto f ≥ 0 the
/// power at (j = 4, f₀) is T Δ A²/8, and every other cell is zero to rounding.
#[test]
fn kf_power_of_a_tone_sits_in_its_cell() {
    use granlat::spectral::kf_power_11t;
    use granlat::spectral::Taper;
    let (n, t, fs, m0) = (12, 256, 8.0, 37);
    let f0 = m0 as f64 * fs / t as f64;
    let l = lattice(n, Boundary::Periodic, 2.0, 0.37, 1.0);
    let amp = 0.03;
    let shape = DisplacementField::mode_11t(&l, 4, amp).u;
    let displacements: Vec<f64> = (0..t)
        .flat_map(|k| {
            let c = (2.0 * PI * f0 * k as f64 / fs).cos();
            shape.iter().map(move |u| u * c)
        })
        .collect();
    let traj = Trajectory {
        size: n,
        spacing: 1.0,
        boundary: Boundary::Periodic,
        sample_hz: fs,
        source: "test".into(),
        sites: l.sites(),
        displacements,
        velocities: None,
        extra: Default::default(),
    };
    let kf = kf_power_11t(&traj, Taper::Rect).unwrap();
    assert_eq!(kf.frequencies_hz.len(), t / 2 + 1);
    assert!((kf.frequencies_hz[m0] - f0).abs() < 1e-12);
    let want = t as f64 / fs * amp * amp / 8.0;
    for (j, row) in kf.power.iter().enumerate() {
        for (m, &p) in row.iter().enumerate() {
            if (j, m) == (4, m0) {
                assert!(
                    (p / want - 1.0).abs() < 1e-10,
                    "tone cell: {p} against {want}"
                );
            } else {
                assert!(p < 1e-20 * want, "leak at j = {j}, m = {m}: {p:e}");
            }
        }
    }
    // Fewer than 8 samples: refused.
    let short = Trajectory {
        displacements: traj.displacements[..7 * shape.len()].to_vec(),
        ..traj
    };
    assert!(kf_power_11t(&short, Taper::Rect).is_err());
}

/// One growing transverse plane wave u = p_T e^{σt} cos(q·R − 2πf t) on a 6 x 6 periodic
/// lattice, q = 2π(1, 2)/6, f on a frequency bin, plus a weak wave elsewhere: the dominant
/// mode is it (±q: a real field has A(−q) = A(q)*), transverse, at f, and its growth
/// rate is σ — exactly for a pure exponential, since the mean of e^{2σt} over the second
/// half of the record is e^{2σ Δt} times that over the first; the samples before `from`
/// (a different wave) are left out.
#[test]
fn the_dominant_mode_is_the_strongest_plane_wave_with_its_growth() {
    use granlat::spectral::dominant_mode;
    let (n, hz, samples, skip) = (6usize, 16.0, 64usize, 8usize);
    let geometry = granlat::lattice::Lattice::geometry(n, 1.0, Boundary::Periodic);
    let sites = geometry.sites();
    let (f, sigma) = (16.0 * 10.0 / (samples - skip) as f64, 0.3);
    let q = [2.0 * PI / 6.0, 4.0 * PI / 6.0];
    let norm = q[0].hypot(q[1]);
    let p = [-q[1] / norm, q[0] / norm];
    let mut d = Vec::new();
    for k in 0..samples {
        let t = (k as f64 - skip as f64) / hz;
        for r in &sites {
            let (main, other) = if k < skip {
                (0.0, 0.5 * (2.0 * PI * r[0] / 6.0 - 9.0 * t).cos())
            } else {
                (
                    0.05 * (sigma * t).exp() * (q[0] * r[0] + q[1] * r[1] - 2.0 * PI * f * t).cos(),
                    0.002 * (2.0 * PI * r[1] / 6.0 - 5.0 * t).cos(),
                )
            };
            d.push(main * p[0] + other);
            d.push(main * p[1]);
        }
    }
    let traj = Trajectory {
        size: n,
        spacing: 1.0,
        boundary: Boundary::Periodic,
        sample_hz: hz,
        source: "t".into(),
        sites,
        displacements: d,
        velocities: None,
        extra: Default::default(),
    };
    let m = dominant_mode(&traj, skip).expect("a periodic record");
    assert!(m.m == [1, 2] || m.m == [-1, -2], "{m:?}");
    assert!(!m.longitudinal, "{m:?}");
    assert!((m.frequency_hz - f).abs() < 1e-9, "{m:?} against {f}");
    assert!((m.growth_rate - sigma).abs() < 0.02 * sigma, "{m:?}");
}

/// A growing standing wave u = p e^{σt} b(R) cos(2πf t) on a 5 x 5 block with free
/// ends (b = cos(π m₁ (i_x + ½)/5) cos(π m₂ (i_y + ½)/5), m = (2, 1)) and with held ends
/// (b = sin(π m₁ (i_x + 1)/6) sin(π m₂ (i_y + 1)/6), m = (1, 3)), plus a weaker standing
/// wave of another shape: the shapes of a boundary are orthogonal, so the dominant mode
/// is the strong one, with its polarization, its frequency bin and its growth rate σ
/// (exact for a pure exponential, as for the plane waves).
#[test]
fn the_dominant_mode_of_a_walled_block_is_its_strongest_standing_wave() {
    use granlat::spectral::{dominant_mode, mode_wavevector};
    let (n, hz, samples) = (5usize, 16.0, 40usize);
    let (f, sigma) = (16.0 * 6.0 / samples as f64, 0.25);
    for (boundary, m, weak, longitudinal) in [
        (Boundary::Free, [2i64, 1], [0i64, 3], false),
        (Boundary::Fixed, [1, 3], [2, 2], true),
    ] {
        let shape = |m: [i64; 2], ix: usize, iy: usize| {
            let one = |m: i64, j: usize| match boundary {
                Boundary::Fixed => (PI * m as f64 * (j + 1) as f64 / (n + 1) as f64).sin(),
                _ => (PI * m as f64 * (j as f64 + 0.5) / n as f64).cos(),
            };
            one(m[0], ix) * one(m[1], iy)
        };
        let q = mode_wavevector(boundary, n, 1.0, m);
        let norm = q[0].hypot(q[1]);
        let p = if longitudinal {
            [q[0] / norm, q[1] / norm]
        } else {
            [-q[1] / norm, q[0] / norm]
        };
        let geometry = granlat::lattice::Lattice::geometry(n, 1.0, boundary);
        let mut d = Vec::new();
        for k in 0..samples {
            let t = k as f64 / hz;
            for i in 0..n * n {
                let (ix, iy) = geometry.coords(i);
                let main = 0.05 * (sigma * t).exp() * shape(m, ix, iy) * (2.0 * PI * f * t).cos();
                let other = 0.004 * shape(weak, ix, iy) * (2.0 * PI * 3.1 * t).cos();
                d.push(main * p[0] + other);
                d.push(main * p[1] - other);
            }
        }
        let traj = Trajectory {
            size: n,
            spacing: 1.0,
            boundary,
            sample_hz: hz,
            source: "t".into(),
            sites: geometry.sites(),
            displacements: d,
            velocities: None,
            extra: Default::default(),
        };
        let dm = dominant_mode(&traj, 0).expect("a record of 40 samples");
        assert_eq!(dm.m, m, "{boundary}: {dm:?}");
        assert_eq!(dm.longitudinal, longitudinal, "{boundary}: {dm:?}");
        assert!(
            (dm.frequency_hz - f).abs() < 1e-9,
            "{boundary}: {dm:?} against {f}"
        );
        assert!(
            (dm.growth_rate - sigma).abs() < 0.02 * sigma,
            "{boundary}: {dm:?}"
        );
    }
}
