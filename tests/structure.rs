//! Order parameters of the pattern. Laws: a perfect lattice image has correlations that
//! decay only through the finite window — ξ of the order of the box; a random
//! (liquid-like) arrangement of the same blobs decorrelates within a lattice constant —
//! ξ of order a. Ψ₄ is 1 for a square lattice, small for random points, and barely
//! changed by thermal displacements of 0.05 a.

mod common;
use granlat::imaging::render::{render_frame, Camera};
use granlat::lattice::Lattice;
use granlat::scene::Boundary;
use granlat::structure::{correlation_length, psi4};
use granlat::trajectory::Trajectory;

fn traj(n: usize, disp: Vec<f64>, boundary: Boundary) -> Trajectory {
    let l = Lattice::geometry(n, 1.0, boundary);
    Trajectory {
        size: n,
        spacing: 1.0,
        boundary,
        sample_hz: 1.0,
        source: "t".into(),
        sites: l.sites(),
        displacements: disp,
        velocities: None,
        extra: Default::default(),
    }
}

fn uniform(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed | 1;
    (0..len)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

#[test]
fn correlation_length_of_ordered_and_random_patterns() {
    // Perfect lattices in two boxes: ξ scales with the box (it is the window that ends
    // the correlation), within 20%.
    let mut xis = Vec::new();
    for n in [16, 32] {
        let cam = Camera {
            pixels: 8 * n,
            noise: 0.0,
            ..Camera::default()
        };
        let perfect = render_frame(&traj(n, vec![0.0; 2 * n * n], Boundary::Free), 0, &cam);
        let xi = correlation_length(&perfect, 8.0);
        println!("perfect {n} x {n}: ξ = {:.2} a", xi.xi);
        xis.push(xi.xi);
    }
    assert!((xis[1] / xis[0] - 2.0).abs() < 0.4, "ξ ∝ box: {xis:?}");
    // Random positions anywhere in the box (a liquid-like arrangement of the same blobs).
    let n = 24;
    let cam = Camera {
        pixels: 8 * n,
        noise: 0.0,
        ..Camera::default()
    };
    let r = uniform(2 * n * n, 7);
    let sites = Lattice::geometry(n, 1.0, Boundary::Free).sites();
    let liquid: Vec<f64> = (0..n * n)
        .flat_map(|i| {
            [
                r[2 * i] * n as f64 - sites[i][0],
                r[2 * i + 1] * n as f64 - sites[i][1],
            ]
        })
        .collect();
    let random = render_frame(&traj(n, liquid, Boundary::Free), 0, &cam);
    let xl = correlation_length(&random, 8.0);
    println!("random: ξ = {:.2} a", xl.xi);
    assert!(
        xl.xi < 1.5 && xl.xi > 0.05,
        "liquid: ξ of order a, {}",
        xl.xi
    );
}

#[test]
fn psi4_of_square_thermal_and_random_points() {
    let n = 20;
    let sites = Lattice::geometry(n, 1.0, Boundary::Periodic).sites();
    assert!(
        (psi4(&sites, 1.0, Some(n as f64)) - 1.0).abs() < 1e-12,
        "square lattice"
    );
    let r = uniform(2 * n * n, 3);
    let shaken: Vec<[f64; 2]> = sites
        .iter()
        .enumerate()
        .map(|(i, s)| {
            [
                s[0] + 0.1 * (r[2 * i] - 0.5),
                s[1] + 0.1 * (r[2 * i + 1] - 0.5),
            ]
        })
        .collect();
    let p = psi4(&shaken, 1.0, Some(n as f64));
    assert!(p > 0.9, "small displacements keep the order: {p}");
    let random: Vec<[f64; 2]> = (0..n * n)
        .map(|i| [r[2 * i] * n as f64, r[2 * i + 1] * n as f64])
        .collect();
    let q = psi4(&random, 1.0, Some(n as f64));
    // |⟨ψ₄⟩| of N random points ~ 1/√N ≈ 0.05 (each ψ₄ has |ψ₄| ≤ 1): below 0.2.
    assert!(q < 0.2, "random points: {q}");
}

/// Ψ₄ of a small periodic pattern needs its periodic images: in a 4 x 4 box 12 of the 16
/// sites are on the edge, and without the images their nearest neighbours include the
/// diagonal ones (e^{4i·45°} = −1), which cancel the order. `frames_series` with the
/// frame's period gives the perfect lattice Ψ₄ = 1.
#[test]
fn psi4_of_a_periodic_frame_counts_its_images() {
    let (n, a) = (4usize, 10.0);
    let pts: Vec<[f64; 2]> = (0..n * n)
        .map(|s| [a * (s / n) as f64 + 5.0, a * (s % n) as f64 + 5.0])
        .collect();
    let side = n as f64 * a;
    assert!((psi4(&pts, a, Some(side)) - 1.0).abs() < 1e-12);
    assert!(
        psi4(&pts, a, None) < 0.9,
        "open box: {}",
        psi4(&pts, a, None)
    );
    let frame = granlat::imaging::Frame {
        width: side as usize,
        height: side as usize,
        pixels: vec![0.0; (side * side) as usize],
    };
    let series = granlat::structure::frames_series(&[frame], &[pts], a, 1.0, 1, Some(side));
    assert!((series[0].psi4 - 1.0).abs() < 1e-12, "{}", series[0].psi4);
}
