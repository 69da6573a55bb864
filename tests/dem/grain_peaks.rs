//! Peaks from the grains (`dem::grain_peaks`). Law: the height-weighted centre of mass of
//! a ring of equal grains is the ring's centre; so grains piled symmetrically about
//! known points give back those points as the sites' positions — where the camera put
//! the site elsewhere, across a periodic side, and after a frame the camera missed —
//! to the f32 resolution of the stored grains; a disc with too few grains is missing.

use granlat::dem::grain_peaks::{
    decode, encode, grain_trajectory, GrainView, StrobeGrains, MIN_GRAINS,
};
use granlat::imaging::peaks::Peak;
use granlat::imaging::track::{ImageLattice, TrackedPeak};
use granlat::scene::Boundary;
use granlat::trajectory::Trajectory;

const N: usize = 3;
const A: f64 = 10.0; // lattice constant, d (1 px per d)

/// Site s's base position in d: x = 9 + 10 i (one column at x = 29, next to the side
/// x = 30), y = 5 + 10 j.
fn base_d(s: usize) -> [f64; 2] {
    [9.0 + A * (s / N) as f64, 5.0 + A * (s % N) as f64]
}

/// A ring of 12 grains of height 0.5 and radius 2 d about `c`, wrapped into the box.
fn ring(c: [f64; 2], count: usize) -> Vec<[f64; 3]> {
    (0..count)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / count as f64;
            let x = (c[0] + 2.0 * t.cos()).rem_euclid(30.0);
            let y = (c[1] + 2.0 * t.sin()).rem_euclid(30.0);
            [x, y, 0.5]
        })
        .collect()
}

/// A tracked run of `frames` frames: the camera's trajectory (0.05 a off in x), its
/// lattice and frame 0's linked peaks, and rings of grains about the true positions, with
/// too few grains for site 4 in frame 2 (and in frame 1 when `gap`).
struct Fixture {
    camera: Trajectory,
    lattice: ImageLattice,
    peaks: Vec<TrackedPeak>,
    strobes: Vec<Vec<[f64; 3]>>,
    view: GrainView,
}

/// The true displacement (units of a) of site s in frame k.
fn truth(s: usize, k: usize) -> [f64; 2] {
    [0.02 * s as f64 - 0.1 * k as f64, 0.01 * k as f64]
}

fn fixture(frames: usize, gap: bool) -> Fixture {
    // Pixel centre (c, r) sits at ((c + ½), (r + ½)) d: the lattice origin at px (8.5, 4.5).
    let lattice = ImageLattice {
        origin: [8.5, 4.5],
        a1: [A, 0.0],
        a2: [0.0, A],
    };
    let sites = N * N;
    // The camera's displacements (units of a), off the true ones by 0.05 a in x.
    let mut cam = Vec::new();
    for k in 0..frames {
        for s in 0..sites {
            let t = truth(s, k);
            cam.extend_from_slice(&[t[0] + 0.05, t[1]]);
        }
    }
    let camera = Trajectory {
        size: N,
        spacing: 1.0,
        boundary: Boundary::Periodic,
        sample_hz: 16.0,
        source: "test".into(),
        sites: (0..sites)
            .map(|s| [(s / N) as f64, (s % N) as f64])
            .collect(),
        displacements: cam.clone(),
        velocities: None,
        extra: Default::default(),
    };
    // Frame 0's linked peaks at the camera's positions (px).
    let peaks: Vec<TrackedPeak> = (0..sites)
        .map(|s| {
            let b = base_d(s);
            TrackedPeak {
                frame: 0,
                peak: Peak {
                    x: b[0] - 0.5 + A * cam[2 * s],
                    y: b[1] - 0.5 + A * cam[2 * s + 1],
                    amplitude: 1.0,
                    sigma: 1.0,
                    error: 0.0,
                },
                site: Some(s),
            }
        })
        .collect();
    // Rings about the true positions, some too thin.
    let strobes: Vec<Vec<[f64; 3]>> = (0..frames)
        .map(|k| {
            (0..sites)
                .flat_map(|s| {
                    let (b, t) = (base_d(s), truth(s, k));
                    let thin = (k, s) == (2, 4) || (gap && (k, s) == (1, 4));
                    let count = if thin { MIN_GRAINS - 2 } else { 12 };
                    ring([b[0] + A * t[0], b[1] + A * t[1]], count)
                })
                .collect()
        })
        .map(|g: Vec<[f64; 3]>| decode(&encode(&g)).unwrap())
        .collect();
    let view = GrainView {
        lx: 30.0,
        ly: 30.0,
        periodic: true,
        ppd: 1.0,
    };
    Fixture {
        camera,
        lattice,
        peaks,
        strobes,
        view,
    }
}

#[test]
fn grain_centres_of_mass_give_the_sites_back() {
    let frames = 3;
    let sites = N * N;
    let Fixture {
        camera,
        lattice,
        peaks,
        strobes,
        view,
    } = fixture(frames, false);
    let (g, missing) = grain_trajectory(
        &camera,
        &lattice,
        &peaks,
        &StrobeGrains::all(strobes),
        &view,
    )
    .unwrap();
    // One missing site-frame: site 4 in frame 2.
    let want: Vec<usize> = (0..frames).map(|k| (k == 2) as usize).collect();
    assert_eq!(missing, want);
    for k in 0..frames {
        for s in 0..sites {
            // The missing site-frame holds the site's last grain-based displacement.
            let want = if (k, s) == (2, 4) {
                truth(4, 1)
            } else {
                truth(s, k)
            };
            let u = &g.sample(k)[2 * s..2 * s + 2];
            // f32 storage: positions to ~2e-6 d, i.e. 2e-7 a.
            assert!(
                (u[0] - want[0]).abs() < 1e-5 && (u[1] - want[1]).abs() < 1e-5,
                "site {s}, frame {k}: {u:?} against {want:?}"
            );
        }
    }
}

fn bits(t: &Trajectory) -> Vec<u64> {
    t.displacements.iter().map(|x| x.to_bits()).collect()
}

/// Law: the grain path is causal — a frame depends on its own grains and on what the
/// frames before it left (each site's last grain-based position) — so a record measured
/// in two parts, the first K frames taken from an earlier measurement (their grains gone,
/// as in a fresh checkout of a committed record) and the rest on their grains, is the
/// record measured at once on all its grains, to the last bit and with the same missing
/// site-frames, at every K; a frame with neither grains nor an earlier measurement, or
/// an earlier measurement of other sites or on another image lattice, gives no grain
/// path; one on the same lattice with its origin slightly moved is shifted onto it.
#[test]
fn a_record_measured_in_two_parts_is_the_record_measured_at_once() {
    let frames = 5;
    // Site 4 is missing in frames 1 and 2: the kept position crosses the split.
    let f = fixture(frames, true);
    let measure = |camera: &Trajectory, grains: &StrobeGrains| {
        grain_trajectory(camera, &f.lattice, &f.peaks, grains, &f.view)
    };
    let (whole, whole_missing) = measure(&f.camera, &StrobeGrains::all(f.strobes.clone())).unwrap();
    assert_eq!(whole_missing, [0, 1, 1, 0, 0]);
    let per_frame = 2 * N * N;
    for split in 1..frames {
        let first = Trajectory {
            displacements: f.camera.displacements[..split * per_frame].to_vec(),
            ..f.camera.clone()
        };
        let (early, _) = measure(&first, &StrobeGrains::all(f.strobes[..split].to_vec())).unwrap();
        let parts = StrobeGrains {
            strobes: (0..frames)
                .map(|k| (k >= split).then(|| f.strobes[k].clone()))
                .collect(),
            earlier: Some(early),
        };
        assert!(parts.covers(frames));
        let (got, missing) = measure(&f.camera, &parts).unwrap();
        assert_eq!(bits(&got), bits(&whole), "split at frame {split}");
        assert_eq!(missing, whole_missing, "split at frame {split}");
    }
    let hole = StrobeGrains {
        strobes: (0..frames)
            .map(|k| (k != 3).then(|| f.strobes[k].clone()))
            .collect(),
        earlier: None,
    };
    assert!(!hole.covers(frames) && measure(&f.camera, &hole).is_none());
    let other = StrobeGrains {
        strobes: vec![None; frames],
        earlier: Some(Trajectory {
            sites: vec![[0.5, 0.5]; N * N],
            ..whole.clone()
        }),
    };
    assert!(other.covers(frames) && measure(&f.camera, &other).is_none());
    // Measured on another image lattice (another tracker or reference frame): refused.
    let mut moved = whole.clone();
    moved.extra.insert(
        "lattice_px".into(),
        serde_json::json!({"a1": [30.0, 0.0], "a2": [0.0, 30.0], "origin": [1.0, 2.0], "spacing_px": 30.0}),
    );
    let shifted = StrobeGrains {
        strobes: vec![None; frames],
        earlier: Some(moved),
    };
    assert!(shifted.covers(frames) && measure(&f.camera, &shifted).is_none());
    // The same lattice with its origin moved by less than a tenth of a spacing (a longer
    // record's tracker averages its origin over more frames): the sites keep their
    // labels, and the earlier displacements move by Δf = L⁻¹ (o_now − o_then), every one
    // (kept positions of missing sites alike).
    let record = |origin: [f64; 2]| serde_json::json!({"a1": [30.0, 0.0], "a2": [0.0, 30.0], "origin": origin, "spacing_px": 30.0});
    let mut camera = f.camera.clone();
    camera.extra.insert("lattice_px".into(), record([8.5, 4.5]));
    let mut then = whole.clone();
    then.extra.insert("lattice_px".into(), record([9.1, 4.2]));
    let earlier = StrobeGrains {
        strobes: vec![None; frames],
        earlier: Some(then),
    };
    let (got, missing) = measure(&camera, &earlier).unwrap();
    let df = [-0.6 / 30.0, 0.3 / 30.0];
    let expect: Vec<f64> = whole
        .displacements
        .iter()
        .enumerate()
        .map(|(i, u)| u - df[i % 2])
        .collect();
    // Δf from the records' rounded origins: equal to the last bits of 8.5 − 9.1.
    for (g, e) in got.displacements.iter().zip(&expect) {
        assert!((g - e).abs() < 1e-15, "{g} against {e}");
    }
    assert_eq!(missing, whole_missing);
}

#[test]
fn strobe_grain_files_round_trip_and_damaged_ones_are_refused() {
    let g = vec![[1.0, 2.0, 0.25], [3.5, 4.0, 1.0]];
    assert_eq!(decode(&encode(&g)).unwrap(), g);
    let mut bad = encode(&g);
    bad.pop();
    assert!(decode(&bad).is_err());
    assert!(decode(b"nonsense").is_err());
}

/// A 4 x 4 lattice of spacing 30 d in a periodic box of 120 d (1 px per d): frame k's
/// height map has a Gaussian blob (σ = 4 px) at each site's true position plus the
/// camera's offset `CAMERA_OFFSET_A` (a) in x, and its grains are a ring of 12 about the
/// true position; site (0, 0) sits at (`origin`, `origin`) d (15.5: every blob inside the
/// frame; 0.5: the blobs of the first row and column cut by the box's edges). Returns
/// the frames and the strobes' grains.
const CAMERA_OFFSET_A: f64 = 0.03;
fn blob_lattice(frames: usize, origin: f64) -> (Vec<granlat::imaging::Frame>, Vec<Vec<[f64; 3]>>) {
    let (n, a, side) = (4usize, 30.0, 120usize);
    let truth = |s: usize, k: usize| {
        let phase = 0.7 * k as f64 + s as f64;
        [0.04 * phase.sin(), 0.04 * (1.3 * phase).cos()]
    };
    // Site s's true position in d; the blob's pixel centre (c, r) sits at (c + ½, r + ½).
    let at = |s: usize, k: usize| {
        let t = truth(s, k);
        [
            origin + a * ((s / n) as f64 + t[0]),
            origin + a * ((s % n) as f64 + t[1]),
        ]
    };
    let mut stack = Vec::new();
    let mut strobes = Vec::new();
    for k in 0..frames {
        let mut pixels = vec![0.0; side * side];
        for s in 0..n * n {
            let c = at(s, k);
            let (x0, y0) = (c[0] - 0.5 + a * CAMERA_OFFSET_A, c[1] - 0.5);
            for r in 0..side {
                for col in 0..side {
                    let wrap = |d: f64| d - side as f64 * (d / side as f64).round();
                    let (dx, dy) = (wrap(col as f64 - x0), wrap(r as f64 - y0));
                    pixels[r * side + col] += 0.9 * (-(dx * dx + dy * dy) / 32.0).exp();
                }
            }
        }
        stack.push(granlat::imaging::Frame {
            width: side,
            height: side,
            pixels,
        });
        strobes.push(
            (0..n * n)
                .flat_map(|s| {
                    let c = at(s, k);
                    (0..12).map(move |j| {
                        let t = std::f64::consts::PI * j as f64 / 6.0;
                        let x = (c[0] + 2.0 * t.cos()).rem_euclid(120.0);
                        [x, (c[1] + 2.0 * t.sin()).rem_euclid(120.0), 0.5]
                    })
                })
                .collect(),
        );
    }
    (stack, strobes)
}

/// A DEM scene of [`blob_lattice`]'s box, with `peaks` (a line of `[dem.camera]`).
fn scene(peaks: &str) -> granlat::dem::scene::DemScene {
    granlat::dem::scene::DemScene::from_toml_str(
        &format!(
            "name = \"t\"\n[dem.grains]\ndiameter_mm = 0.17\n[dem.plate]\ngamma = 3.0\n\
             drive_hz = 32.0\n[dem.layer]\ndepth = 4.0\nbox = 120.0\n[dem.run]\nperiods = 20\n\
             [dem.camera]\npixels_per_diameter = 1.0\n{peaks}"
        ),
        "t.toml",
    )
    .unwrap()
}

#[test]
fn the_scenes_choice_of_peaks_decides_the_trajectory() {
    use granlat::dem::analysis::analyse_frames;
    use granlat::dem::scene::PeakSource;
    // Law: both paths measure the same sites; the grains' centres of mass are the true
    // positions and the blobs are drawn CAMERA_OFFSET_A further in x, so the camera path
    // minus the grain path is (CAMERA_OFFSET_A, 0) at every site-frame, to the tracker's
    // localization of noise-free blobs (well below 0.1 px = 0.0033 a).
    // In a periodic box all 16 sites, also when the blobs of a row and a column are cut
    // by the box's edges (origin 0.5 d).
    for origin in [0.5, 15.5] {
        let (frames, strobes) = blob_lattice(8, origin);
        let strobes = StrobeGrains::all(strobes);
        let by_default = analyse_frames(&scene(""), &frames, 0.0, 0.0, Some(&strobes));
        let t = by_default.tracked.expect("the blobs make a lattice");
        assert_eq!(t.trajectory.sites_count(), 16, "origin {origin} d");
        let camera = t.alternate.expect("the camera path beside it");
        let g = by_default.analysis.grain_path.expect("the comparison");
        assert_eq!(g.missing_fraction_grains, 0.0);
        for k in 0..frames.len() {
            for (ug, uc) in t
                .trajectory
                .sample(k)
                .chunks(2)
                .zip(camera.sample(k).chunks(2))
            {
                assert!(
                    (uc[0] - ug[0] - CAMERA_OFFSET_A).abs() < 0.0033,
                    "origin {origin}: {uc:?} {ug:?}"
                );
                assert!(
                    (uc[1] - ug[1]).abs() < 0.0033,
                    "origin {origin}: {uc:?} {ug:?}"
                );
            }
        }
    }
    let (frames, strobes) = blob_lattice(8, 15.5);
    let strobes = StrobeGrains::all(strobes);
    let by_default = analyse_frames(&scene(""), &frames, 0.0, 0.0, Some(&strobes));
    let t = by_default.tracked.expect("the blobs make a lattice");
    assert_eq!(t.peaks_from, PeakSource::Grains);
    assert_eq!(by_default.analysis.peaks_from.as_deref(), Some("grains"));
    let camera = t.alternate.expect("the camera path beside it");
    let g = by_default.analysis.grain_path.expect("the comparison");
    assert_eq!(g.missing_fraction_grains, 0.0);
    // The rms length of the difference vectors is the offset.
    let rms = g.rms_difference_a;
    assert!((rms - CAMERA_OFFSET_A).abs() < 0.0033, "{rms}");
    // Asked for the camera: trajectory/ is the camera path, the grains' beside it.
    let cam = analyse_frames(
        &scene("peaks = \"camera\""),
        &frames,
        0.0,
        0.0,
        Some(&strobes),
    );
    let tc = cam.tracked.unwrap();
    assert_eq!(tc.peaks_from, PeakSource::Camera);
    assert_eq!(tc.trajectory.displacements, camera.displacements);
    assert_eq!(
        tc.alternate.unwrap().displacements,
        t.trajectory.displacements
    );
    // A run that kept no grains: the camera path, and the note says why.
    let none = analyse_frames(&scene(""), &frames, 0.0, 0.0, None);
    let tn = none.tracked.unwrap();
    assert_eq!(tn.peaks_from, PeakSource::Camera);
    assert!(tn.alternate.is_none() && none.analysis.grain_path.is_none());
    assert!(
        none.analysis.note.contains("kept no grains"),
        "{}",
        none.analysis.note
    );
}

#[test]
fn a_run_folder_holds_one_trajectory_of_each_kind() {
    // The folder a run's analysis leaves: trajectory/ from the grains and the camera's
    // beside it; a stale trajectory_grains/ of an earlier analysis is removed; without
    // the strobes' grains (a fresh checkout) the grain path trajectory/ measured is
    // kept, to the bit; without either, trajectory/ is the camera's and nothing else is
    // left.
    let dir = std::env::temp_dir().join(format!("granlat-grain-folders-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (frames, strobes) = blob_lattice(8, 15.5);
    for sub in ["frames", "grains"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    for (k, (f, g)) in frames.iter().zip(&strobes).enumerate() {
        let png = granlat::imaging::encode_png(f, true);
        std::fs::write(dir.join(format!("frames/frame_{k:05}.png")), png).unwrap();
        std::fs::write(dir.join(format!("grains/strobe_{k:05}.bin")), encode(g)).unwrap();
    }
    let meta = |sub: &str| std::fs::read_to_string(dir.join(sub).join("meta.json")).ok();
    let sc = scene("");
    granlat::output::dem::analyse(&sc, &dir, 0.0, 0.0).unwrap();
    // An earlier layout's folder, as a run before the choice wrote it.
    std::fs::rename(dir.join("trajectory_camera"), dir.join("trajectory_grains")).unwrap();
    let a = granlat::output::dem::analyse(&sc, &dir, 0.0, 0.0).unwrap();
    assert_eq!(a.peaks_from.as_deref(), Some("grains"));
    assert!(meta("trajectory")
        .unwrap()
        .contains("grain centres of mass"));
    assert!(!meta("trajectory_camera")
        .unwrap()
        .contains("grain centres of mass"));
    assert!(
        meta("trajectory_grains").is_none(),
        "stale trajectory_grains/ left"
    );
    let measured = std::fs::read(dir.join("trajectory/displacements.npy")).unwrap();
    std::fs::remove_dir_all(dir.join("grains")).unwrap();
    let a = granlat::output::dem::analyse(&sc, &dir, 0.0, 0.0).unwrap();
    assert_eq!(a.peaks_from.as_deref(), Some("grains"));
    let again = std::fs::read(dir.join("trajectory/displacements.npy")).unwrap();
    assert_eq!(again, measured, "the grain path changed without its grains");
    std::fs::remove_dir_all(dir.join("trajectory")).unwrap();
    let a = granlat::output::dem::analyse(&sc, &dir, 0.0, 0.0).unwrap();
    assert_eq!(a.peaks_from.as_deref(), Some("camera"));
    assert!(!meta("trajectory")
        .unwrap()
        .contains("grain centres of mass"));
    assert!(meta("trajectory_camera").is_none() && meta("trajectory_grains").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}
