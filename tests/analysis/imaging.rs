//! Camera frames: localization accuracy and bias, linking robustness, file formats and
//! bad input.
//!
//! - Localization: blobs drawn at known sub-pixel positions (pixel-integrated Gaussians,
//!   σ = 1.5 px, 1156 per 256 x 256 frame) must be found with rms error ≤ 0.05 px per
//!   coordinate at high SNR, and without pixel locking: the mean error in each tenth of
//!   the true fractional pixel position is below 0.01 px (and below 4 standard errors).
//! - Linking: blobs erased from a frame count as missing (their sites keep the previous
//!   displacement) and extra spots between sites are ignored; every other site is still
//!   linked to its own blob.

use crate::common;
use common::granlat;
use granlat::imaging::{self, peaks, render, Frame};
use granlat::lattice::Lattice;
use granlat::scene::Boundary;
use granlat::trajectory::Trajectory;

fn random_traj(n: usize, frames: usize, amp: f64, seed: u64) -> Trajectory {
    let l = Lattice::geometry(n, 1.0, Boundary::Periodic);
    let mut s = seed | 1;
    let d = (0..frames * 2 * n * n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            amp * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect();
    Trajectory {
        size: n,
        spacing: 1.0,
        boundary: Boundary::Periodic,
        sample_hz: 16.0,
        source: "t".into(),
        sites: l.sites(),
        displacements: d,
        velocities: None,
        extra: Default::default(),
    }
}

#[test]
fn localization_is_accurate_and_free_of_pixel_locking() {
    let n = 34;
    let traj = random_traj(n, 10, 0.3, 5);
    let cam = render::Camera {
        noise: 0.002,
        ..render::Camera::default()
    };
    let params = peaks::PeakParams::for_spacing(256.0 / n as f64);
    let mut errs: Vec<(f64, f64)> = Vec::new(); // (true fractional x, error x)
    let mut sq = 0.0;
    for k in 0..10 {
        let frame = render::render_frame(&traj, k, &cam);
        let truth = render::positions(&traj, k, 256);
        for p in peaks::find_peaks(&frame, &params) {
            let t = truth
                .iter()
                .min_by(|a, b| {
                    ((a.0 - p.x).hypot(a.1 - p.y)).total_cmp(&(b.0 - p.x).hypot(b.1 - p.y))
                })
                .unwrap();
            let (ex, ey) = (p.x - t.0, p.y - t.1);
            assert!(ex.hypot(ey) < 1.0, "matched peak far from its blob");
            sq += 0.5 * (ex * ex + ey * ey);
            errs.push((t.0 - t.0.floor(), ex));
        }
    }
    assert_eq!(errs.len(), 10 * n * n, "every blob found");
    let rms = (sq / errs.len() as f64).sqrt();
    println!("rms error {rms:.4} px");
    assert!(rms <= 0.05, "{rms}");
    for b in 0..10 {
        let bin: Vec<f64> = errs
            .iter()
            .filter(|(f, _)| (f * 10.0) as usize == b)
            .map(|e| e.1)
            .collect();
        let m = bin.iter().sum::<f64>() / bin.len() as f64;
        let se = (bin.iter().map(|e| (e - m).powi(2)).sum::<f64>()
            / (bin.len() - 1) as f64
            / bin.len() as f64)
            .sqrt();
        println!(
            "fraction {:.1}-{:.1}: mean error {m:+.4} ± {se:.4} px",
            b as f64 / 10.0,
            (b + 1) as f64 / 10.0
        );
        assert!(
            m.abs() < 0.01 && m.abs() < 4.0 * se.max(1e-4),
            "pixel locking in bin {b}: {m}"
        );
    }
}

/// Paint a disk of radius r px around (x, y) with the background level.
fn erase(frame: &mut Frame, x: f64, y: f64, r: f64, level: f64) {
    for row in 0..frame.height {
        for col in 0..frame.width {
            if (col as f64 - x).hypot(row as f64 - y) <= r {
                frame.pixels[row * frame.width + col] = level;
            }
        }
    }
}

/// Add a Gaussian spot.
fn spot(frame: &mut Frame, x: f64, y: f64, sigma: f64, amp: f64) {
    for row in 0..frame.height {
        for col in 0..frame.width {
            let d2 = (col as f64 - x).powi(2) + (row as f64 - y).powi(2);
            frame.pixels[row * frame.width + col] += amp * (-d2 / (2.0 * sigma * sigma)).exp();
        }
    }
}

#[test]
fn missing_and_spurious_peaks_do_not_corrupt_the_linking() {
    let n = 16;
    let frames_n = 6;
    let traj = random_traj(n, frames_n, 0.1, 9);
    let cam = render::Camera {
        pixels: 128,
        noise: 0.005,
        ..render::Camera::default()
    };
    let a_px = 128.0 / n as f64;
    let mut frames: Vec<Frame> = (0..frames_n)
        .map(|k| render::render_frame(&traj, k, &cam))
        .collect();
    // Frame 3: erase the blobs of sites 40 and 41, add two spots halfway between sites.
    let pos = render::positions(&traj, 3, 128);
    for s in [40usize, 41] {
        erase(
            &mut frames[3],
            pos[s].0,
            pos[s].1,
            0.45 * a_px,
            cam.background,
        );
    }
    spot(
        &mut frames[3],
        pos[100].0 + 0.5 * a_px,
        pos[100].1 + 0.5 * a_px,
        1.6,
        0.7,
    );
    spot(
        &mut frames[4],
        pos[150].0 + 0.5 * a_px,
        pos[150].1 + 0.5 * a_px,
        1.6,
        0.7,
    );
    let tracked = imaging::track::track(&frames, None, Boundary::Periodic, 16.0).unwrap();
    assert_eq!(tracked.trajectory.size, n);
    assert_eq!(tracked.missing, 2, "two site-frames without a blob");
    assert!(
        tracked.spurious >= 2,
        "the two extra spots are left unlinked ({})",
        tracked.spurious
    );
    let t = &tracked.trajectory;
    for k in 0..frames_n {
        for s in 0..n * n {
            let (got, want) = (
                &t.sample(k)[2 * s..2 * s + 2],
                &traj.sample(k)[2 * s..2 * s + 2],
            );
            let held = k == 3 && (s == 40 || s == 41);
            let reference = if held {
                &traj.sample(2)[2 * s..2 * s + 2]
            } else {
                want
            };
            let err = (got[0] - reference[0]).hypot(got[1] - reference[1]);
            // A wrong link would be off by ≥ 0.5 a. A spot's tail next to a blob biases
            // that blob's fit a little (real overlap, not linking); elsewhere 0.02 a.
            let near = |centre: usize| {
                let (cx, cy) = (centre / n, centre % n);
                let (sx, sy) = (s / n, s % n);
                (sx == cx || sx == cx + 1) && (sy == cy || sy == cy + 1)
            };
            let next_to_spot = (k == 3 && near(100)) || (k == 4 && near(150));
            let tol = if next_to_spot { 0.1 } else { 0.02 };
            assert!(
                err < tol,
                "frame {k} site {s}: {got:?} vs {reference:?} (held {held})"
            );
        }
    }
}

#[test]
fn png_and_tiff_frames_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let frame = Frame {
        width: 5,
        height: 3,
        pixels: (0..15).map(|i| i as f64 / 14.0).collect(),
    };
    std::fs::write(
        dir.path().join("frame_0.png"),
        imaging::encode_png(&frame, true),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("frame_1.png"),
        imaging::encode_png(&frame, false),
    )
    .unwrap();
    let mut tif = Vec::new();
    {
        let mut enc = tiff::encoder::TiffEncoder::new(std::io::Cursor::new(&mut tif)).unwrap();
        let data: Vec<u16> = frame
            .pixels
            .iter()
            .map(|v| (v * 65535.0).round() as u16)
            .collect();
        enc.write_image::<tiff::encoder::colortype::Gray16>(5, 3, &data)
            .unwrap();
    }
    std::fs::write(dir.path().join("frame_2.tif"), tif).unwrap();
    let stack = imaging::read_stack(dir.path()).unwrap();
    assert_eq!(stack.len(), 3);
    for (f, tol) in stack
        .iter()
        .zip([1.0 / 65535.0, 1.0 / 255.0, 1.0 / 65535.0])
    {
        assert_eq!((f.width, f.height), (5, 3));
        for (a, b) in f.pixels.iter().zip(&frame.pixels) {
            assert!((a - b).abs() <= tol, "{a} vs {b}");
        }
    }
}

fn track_fails(setup: impl FnOnce(&std::path::Path), expect: &str) {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    setup(&frames);
    let r = granlat(
        dir.path(),
        &["track", "frames", "--sample-hz", "16", "--out", "o"],
    );
    assert_eq!(r.code, Some(1), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        r.stderr.contains(expect),
        "expected {expect:?}: {}",
        r.stderr
    );
    assert!(!r.stderr.contains("panicked"));
    assert!(!dir.path().join("o").exists(), "nothing written");
}

#[test]
fn bad_frame_folders_are_refused() {
    let good = |w: usize| {
        imaging::encode_png(
            &Frame {
                width: w,
                height: 8,
                pixels: vec![0.5; w * 8],
            },
            false,
        )
    };
    track_fails(|_| {}, "holds no PNG or TIFF frames");
    track_fails(
        |d| {
            std::fs::write(d.join("f0.png"), good(8)).unwrap();
            std::fs::write(d.join("f1.png"), good(9)).unwrap();
        },
        "all frames must have one size",
    );
    track_fails(
        |d| {
            std::fs::write(d.join("f0.png"), good(8)).unwrap();
            std::fs::write(d.join("notes.txt"), "hello").unwrap();
        },
        "notes.txt is not a PNG or TIFF frame",
    );
    track_fails(
        |d| {
            let mut b = good(8);
            b.truncate(b.len() / 2);
            std::fs::write(d.join("f0.png"), b).unwrap();
        },
        "cannot be decoded",
    );
    track_fails(
        |d| std::fs::write(d.join("f0.png"), b"not a png at all").unwrap(),
        "cannot be decoded",
    );
    // A frame without a lattice in it.
    track_fails(
        |d| std::fs::write(d.join("f0.png"), good(8)).unwrap(),
        "no square lattice",
    );
}

#[test]
fn render_then_track_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let traj = random_traj(12, 5, 0.1, 3);
    traj.write(&dir.path().join("trajectory")).unwrap();
    let r = granlat(dir.path(), &["render", "trajectory", "--pixels", "96"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let r = granlat(
        dir.path(),
        &["track", "frames", "--boundary", "periodic", "--out", "t"],
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let back = Trajectory::read(&dir.path().join("t/trajectory")).unwrap();
    assert_eq!((back.size, back.samples(), back.sample_hz), (12, 5, 16.0));
    let err = back
        .displacements
        .iter()
        .zip(&traj.displacements)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 0.02, "tracked displacements within 0.02 a: {err}");
    let peaks_csv = std::fs::read_to_string(dir.path().join("t/peaks.csv")).unwrap();
    assert!(peaks_csv.starts_with("frame,x_px,y_px"));
}

/// A lattice must be supported by the data: frames of pure white noise have no Bragg
/// peak above the background by the stated factor (ln M + 14 times the mean power of M
/// candidate wavevectors, a false alarm of 1e-6 per frame), so tracking is refused —
/// for every one of 20 noise seeds; a pattern under per-pixel noise as large as its
/// blob contrast is still found (its Bragg peaks gather the power of all 256 blobs).
#[test]
fn noise_alone_shows_no_lattice() {
    use granlat::imaging::track::{track, TrackError};
    for seed in 1..=20u64 {
        let pixels = common::random_field(256 * 256, 1.0, seed)
            .into_iter()
            .map(|v| v + 0.5)
            .collect();
        let frame = Frame {
            width: 256,
            height: 256,
            pixels,
        };
        match track(&[frame.clone(), frame], None, Boundary::Periodic, 16.0) {
            Err(TrackError::NoLattice(m)) => assert!(m.contains("background"), "{m}"),
            Ok(t) => panic!(
                "seed {seed}: noise tracked as a lattice of {} peaks",
                t.peaks.len()
            ),
            Err(e) => panic!("seed {seed}: {e}"),
        }
    }
    let traj = random_traj(16, 2, 0.05, 3);
    let cam = render::Camera {
        noise: 1.0,
        ..render::Camera::default()
    };
    let weak: Vec<Frame> = (0..2)
        .map(|k| render::render_frame(&traj, k, &cam))
        .collect();
    track(&weak, None, Boundary::Periodic, 16.0).expect("a noisy pattern is still a lattice");
}

/// The separable renderer (column weights once per blob) against the direct sum: every
/// pixel gets amplitude·2πσ²·w_y(r)·w_x(c) from every blob image within reach, the pixel
/// integrals of a Gaussian, in site order — bit for bit, periodic and open.
#[test]
fn separable_render_equals_the_per_pixel_sum() {
    for boundary in [Boundary::Periodic, Boundary::Free] {
        let mut traj = random_traj(7, 2, 0.3, 5);
        traj.boundary = boundary;
        let cam = render::Camera {
            pixels: 61,
            noise: 0.0,
            ..Default::default()
        };
        let fast = render::render_frame(&traj, 1, &cam);
        let n = cam.pixels;
        let a_px = n as f64 / traj.size as f64;
        let sigma = cam.blob * a_px;
        let reach = (4.0 * sigma).ceil() as isize + 1;
        let norm = 2.0 * std::f64::consts::PI * sigma * sigma;
        let edge = |p: f64, c: f64| {
            let s = std::f64::consts::SQRT_2 * sigma;
            0.5 * (render::erf((c + 0.5 - p) / s) - render::erf((c - 0.5 - p) / s))
        };
        let mut slow = vec![cam.background; n * n];
        let shifts: &[f64] = if boundary == Boundary::Periodic {
            &[-(n as f64), 0.0, n as f64]
        } else {
            &[0.0]
        };
        for (x, y) in render::positions(&traj, 1, n) {
            for &sx in shifts {
                for &sy in shifts {
                    let (px, py) = (x + sx, y + sy);
                    let (cx, cy) = (px.round() as isize, py.round() as isize);
                    for r in 0..n as isize {
                        for c in 0..n as isize {
                            if (r - cy).abs() <= reach && (c - cx).abs() <= reach {
                                slow[r as usize * n + c as usize] +=
                                    cam.amplitude * norm * edge(py, r as f64) * edge(px, c as f64);
                            }
                        }
                    }
                }
            }
        }
        let slow: Vec<f64> = slow.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let worst = fast
            .pixels
            .iter()
            .zip(&slow)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            fast.pixels == slow,
            "{boundary}: largest difference {worst:e}"
        );
    }
}

/// Frames of a periodic lattice (`Boundary::Periodic`) whose whole lattice drifts 1.2 a
/// in x and 0.84 a in y over the record, so every blob crosses the frame's edges.
fn drifting_periodic(n: usize, frames: usize, seed: u64) -> Trajectory {
    let mut t = random_traj(n, frames, 0.1, seed);
    for k in 0..frames {
        for s in 0..n * n {
            t.displacements[(k * n * n + s) * 2] += 0.1 * k as f64 + 0.45;
            t.displacements[(k * n * n + s) * 2 + 1] += 0.07 * k as f64 + 0.45;
        }
    }
    t
}

/// The periodic peak finder against the plain one (the obviously correct twin): by the
/// translation symmetry of a periodic image, each peak the periodic finder reports —
/// those cut by the frame's edges too — is where the plain finder puts it in the frame
/// rolled to bring it to the centre (1e-6 px: the same pixels, fitted at other absolute
/// coordinates). And every one of the n² blobs is found once.
#[test]
fn periodic_peaks_match_the_plain_finder_on_the_rolled_frame() {
    let (n, px) = (6usize, 96usize);
    let traj = drifting_periodic(n, 4, 11);
    let cam = render::Camera {
        pixels: px,
        noise: 0.003,
        ..render::Camera::default()
    };
    let params = peaks::PeakParams::for_spacing(px as f64 / n as f64);
    let roll = |f: &Frame, dx: usize, dy: usize| Frame {
        width: px,
        height: px,
        pixels: (0..px * px)
            .map(|i| f.at((i / px + px - dy) % px, (i % px + px - dx) % px))
            .collect(),
    };
    let mut at_edge = 0;
    for k in 0..4 {
        let frame = render::render_frame(&traj, k, &cam);
        let found = peaks::find_peaks_periodic(&frame, &params);
        assert_eq!(found.len(), n * n, "frame {k}: every blob once");
        for p in &found {
            assert!((0.0..px as f64).contains(&p.x) && (0.0..px as f64).contains(&p.y));
            let near_edge = |v: f64| v.min(px as f64 - v) < 2.0 * params.radius as f64;
            at_edge += (near_edge(p.x) || near_edge(p.y)) as usize;
            let (dx, dy) = (
                (px / 2 + px - p.x.round() as usize) % px,
                (px / 2 + px - p.y.round() as usize) % px,
            );
            let twin = peaks::find_peaks(&roll(&frame, dx, dy), &params);
            let c = twin
                .iter()
                .min_by(|a, b| {
                    let d = |q: &peaks::Peak| (q.x - px as f64 / 2.0).hypot(q.y - px as f64 / 2.0);
                    d(a).total_cmp(&d(b))
                })
                .expect("the rolled frame has peaks");
            let back = |v: f64, d: usize| (v - d as f64).rem_euclid(px as f64);
            let (ex, ey) = (back(c.x, dx) - p.x, back(c.y, dy) - p.y);
            let err = (ex - px as f64 * (ex / px as f64).round())
                .hypot(ey - px as f64 * (ey / px as f64).round());
            assert!(err < 1e-6, "frame {k}: {p:?} against the twin's {c:?}");
        }
    }
    assert!(
        at_edge >= 8,
        "the case covers blobs cut by an edge ({at_edge})"
    );
}

/// Law: a periodic frame holds a whole n x n lattice, so tracking it finds all n² sites
/// (none missing, none spurious), and a site's displacement is continuous when its blob
/// crosses the frame's edge: every site's u(k) − u(0) equals the drawn one to the
/// localization error (0.01 a at this noise), through a drift of 1.2 a.
#[test]
fn periodic_tracking_follows_every_site_across_the_seam() {
    let (n, px, frames_n) = (6usize, 96usize, 13usize);
    let traj = drifting_periodic(n, frames_n, 3);
    let cam = render::Camera {
        pixels: px,
        noise: 0.003,
        ..render::Camera::default()
    };
    let frames: Vec<Frame> = (0..frames_n)
        .map(|k| render::render_frame(&traj, k, &cam))
        .collect();
    let t = imaging::track::track(&frames, None, Boundary::Periodic, 16.0).unwrap();
    assert_eq!(t.trajectory.size, n);
    assert_eq!((t.missing, t.spurious), (0, 0));
    assert_eq!(
        t.lattice.spacing_px(),
        px as f64 / n as f64,
        "a = W / n exactly"
    );
    let truth0 = render::positions(&traj, 0, px);
    let a_px = px as f64 / n as f64;
    let tr = &t.trajectory;
    for s in 0..n * n {
        // The drawn site under tracked site s in frame 0 (nearest by the minimum image).
        let f = [
            (s / n) as f64 + tr.sample(0)[2 * s],
            (s % n) as f64 + tr.sample(0)[2 * s + 1],
        ];
        let p = t.lattice.position(f);
        let wrapped = |d: f64| d - px as f64 * (d / px as f64).round();
        let drawn = (0..n * n)
            .min_by(|&a, &b| {
                let d = |q: usize| wrapped(truth0[q].0 - p[0]).hypot(wrapped(truth0[q].1 - p[1]));
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let d0 = wrapped(truth0[drawn].0 - p[0]).hypot(wrapped(truth0[drawn].1 - p[1]));
        assert!(
            d0 < 0.05 * a_px,
            "site {s}: no drawn blob under it ({d0} px)"
        );
        for k in 1..frames_n {
            for c in 0..2 {
                let got = tr.sample(k)[2 * s + c] - tr.sample(0)[2 * s + c];
                let want = traj.sample(k)[2 * drawn + c] - traj.sample(0)[2 * drawn + c];
                assert!(
                    (got - want).abs() < 0.01,
                    "site {s} frame {k}: {got} vs {want}"
                );
            }
        }
    }
}

/// A periodic frame whose lattice is rotated against its sides (Bragg peaks on the bins
/// (4, 1) and (−1, 4)) is not an n x n block of it: periodic tracking is refused in one
/// line that names the fix, and the open block tracks it.
#[test]
fn a_rotated_lattice_is_not_tracked_as_periodic() {
    use granlat::imaging::track::{track, TrackError};
    let w = 68usize;
    let tau = std::f64::consts::TAU;
    let pixels = (0..w * w)
        .map(|i| {
            let (x, y) = ((i % w) as f64, (i / w) as f64);
            let g = |kx: f64, ky: f64| (tau * (kx * x + ky * y) / w as f64).cos();
            0.5 + 0.2 * (g(4.0, 1.0) + g(-1.0, 4.0))
        })
        .collect();
    let frame = Frame {
        width: w,
        height: w,
        pixels,
    };
    let frames = [frame.clone(), frame];
    match track(&frames, None, Boundary::Periodic, 16.0) {
        Err(e @ TrackError::Incommensurate(_)) => {
            let m = e.to_string();
            assert!(m.contains("Bragg peaks") && !m.contains('\n'), "{m}");
            assert_eq!(
                granlat::remedy::Remedied::remedy(&e),
                Some(granlat::remedy::Remedy::FreeBoundary)
            );
        }
        other => panic!("a rotated lattice tracked as periodic: {other:?}"),
    }
    assert!(track(&frames, None, Boundary::Free, 16.0).is_ok());
}
