//! Peaks from the grains (`dem::grain_peaks`). Law: the height-weighted centre of mass of
//! a ring of equal grains is the ring's centre; so grains piled symmetrically about
//! known points give back those points as the sites' positions — where the camera put
//! the site elsewhere, across a periodic side, and after a frame the camera missed —
//! to the f32 resolution of the stored grains; a disc with too few grains is missing.

use granlat::dem::grain_peaks::{decode, encode, grain_trajectory, GrainView, MIN_GRAINS};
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

#[test]
fn grain_centres_of_mass_give_the_sites_back() {
    // Pixel centre (c, r) sits at ((c + ½), (r + ½)) d: the lattice origin at px (8.5, 4.5).
    let lattice = ImageLattice {
        origin: [8.5, 4.5],
        a1: [A, 0.0],
        a2: [0.0, A],
    };
    let sites = N * N;
    let frames = 3;
    // The true displacement (units of a) of site s in frame k, and the camera's, off by
    // 0.05 a in x.
    let truth = |s: usize, k: usize| [0.02 * s as f64 - 0.1 * k as f64, 0.01 * k as f64];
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
    // Rings about the true positions; in frame 2 site 4 has too few grains.
    let strobes: Vec<Vec<[f64; 3]>> = (0..frames)
        .map(|k| {
            (0..sites)
                .flat_map(|s| {
                    let (b, t) = (base_d(s), truth(s, k));
                    let count = if (k, s) == (2, 4) { MIN_GRAINS - 2 } else { 12 };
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
    let (g, missing) = grain_trajectory(&camera, &lattice, &peaks, &strobes, &view);
    assert_eq!(missing, 1);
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

#[test]
fn strobe_grain_files_round_trip_and_damaged_ones_are_refused() {
    let g = vec![[1.0, 2.0, 0.25], [3.5, 4.0, 1.0]];
    assert_eq!(decode(&encode(&g)).unwrap(), g);
    let mut bad = encode(&g);
    bad.pop();
    assert!(decode(&bad).is_err());
    assert!(decode(b"nonsense").is_err());
}
