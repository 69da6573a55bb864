//! Order parameters of the pattern. Laws: a perfect lattice image has correlations that
//! decay only through the finite window — ξ of the order of the box; a random
//! (liquid-like) arrangement of the same blobs decorrelates within a lattice constant —
//! ξ of order a. Ψ₄ is 1 for a square lattice, small for random points, and barely
//! changed by thermal displacements of 0.05 a.

use crate::common;
use granlat::imaging::render::{render_frame, Camera};
use granlat::lattice::Lattice;
use granlat::scene::Boundary;
use granlat::structure::{correlation_length, psi4};
use granlat::trajectory::Trajectory;
use rustfft::num_complex::Complex64;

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

/// Gaussian displacements of rms `rms` per component (Box–Muller on `uniform`).
fn gaussian(len: usize, rms: f64, seed: u64) -> Vec<f64> {
    let r = uniform(len + 1, seed);
    (0..len)
        .map(|i| {
            let (u1, u2) = (r[i].max(1e-300), r[(i + 1) % len]);
            rms * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        })
        .collect()
}

/// The slow twin of `psi4`: the implementation it replaced (a hash map of cells, every
/// candidate's angle by atan2, all candidates sorted).
fn psi4_reference(points: &[[f64; 2]], spacing: f64, period: Option<f64>) -> f64 {
    if points.len() < 5 {
        return 0.0;
    }
    let cell = spacing.max(f64::MIN_POSITIVE);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    let cells = period.map(|l| ((l / cell).round() as i64).max(1));
    let key = |p: [f64; 2]| {
        let k = ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
        cells.map_or(k, |c| (k.0.rem_euclid(c), k.1.rem_euclid(c)))
    };
    for (i, &p) in points.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let delta = |a: f64, b: f64| {
        let d = b - a;
        period.map_or(d, |l| d - l * (d / l).round())
    };
    let mut total = Complex64::new(0.0, 0.0);
    for &p in points {
        let (cx, cy) = key(p);
        let mut near: Vec<(f64, f64)> = Vec::new(); // (distance², angle)
        for dx in -2..=2 {
            for dy in -2..=2 {
                let (mut kx, mut ky) = (cx + dx, cy + dy);
                if let Some(c) = cells {
                    kx = kx.rem_euclid(c);
                    ky = ky.rem_euclid(c);
                }
                if let Some(list) = grid.get(&(kx, ky)) {
                    for &j in list {
                        let (ex, ey) = (delta(p[0], points[j][0]), delta(p[1], points[j][1]));
                        let d2 = ex * ex + ey * ey;
                        if d2 > 0.0 {
                            near.push((d2, ey.atan2(ex)));
                        }
                    }
                }
            }
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
        if near.len() >= 4 {
            let s: Complex64 = near[..4]
                .iter()
                .map(|(_, t)| Complex64::from_polar(0.25, 4.0 * t))
                .sum();
            total += s;
        }
    }
    (total / points.len() as f64).norm()
}

#[test]
fn psi4_matches_its_slow_twin() {
    // The same bonds (4 nearest in the 5 x 5 cells) and the same e^{4iθ}, without trig:
    // equal to rounding. Square, shaken, random points; open and periodic; a box of fewer
    // than 5 cells a side (cells met twice); pixel units (spacing ≠ 1).
    let mut cases: Vec<(Vec<[f64; 2]>, f64, Option<f64>)> = Vec::new();
    for (n, boundary) in [
        (20, Boundary::Periodic),
        (17, Boundary::Free),
        (4, Boundary::Periodic),
    ] {
        let sites = Lattice::geometry(n, 1.0, boundary).sites();
        let period = (boundary == Boundary::Periodic).then_some(n as f64);
        for rms in [0.0, 0.05, 0.2, 0.5] {
            let g = gaussian(2 * n * n, rms, 11 + n as u64);
            let pts = sites
                .iter()
                .enumerate()
                .map(|(i, s)| [s[0] + g[2 * i], s[1] + g[2 * i + 1]])
                .collect();
            cases.push((pts, 1.0, period));
        }
        let r = uniform(2 * n * n, 5);
        let random = (0..n * n)
            .map(|i| [r[2 * i] * n as f64, r[2 * i + 1] * n as f64])
            .collect();
        cases.push((random, 1.0, period));
    }
    let px: Vec<[f64; 2]> = Lattice::geometry(12, 1.0, Boundary::Free)
        .sites()
        .iter()
        .zip(gaussian(288, 0.1, 3).chunks(2))
        .map(|(s, g)| [9.5 * (s[0] + g[0]) + 3.0, 9.5 * (s[1] + g[1]) + 3.0])
        .collect();
    cases.push((px, 9.5, None));
    // Points far from the rest (a run that blew up): the open box's cells too many for a
    // dense table (the hash table's route), and a periodic lattice whose sites lie many
    // boxes out (the minimum image of large differences).
    let mut far: Vec<[f64; 2]> = Lattice::geometry(10, 1.0, Boundary::Free).sites();
    far.extend([[1.0e5, -3.0e4], [1.0e5 + 0.7, -3.0e4 + 0.2], [-7.0e8, 2.5]]);
    cases.push((far, 1.0, None));
    let out: Vec<[f64; 2]> = Lattice::geometry(8, 1.0, Boundary::Periodic)
        .sites()
        .iter()
        .zip(gaussian(128, 0.2, 9).chunks(2))
        .enumerate()
        .map(|(i, (s, g))| {
            let boxes = 8.0 * (i as f64 * 37.0 - 1000.0);
            [s[0] + g[0] + boxes, s[1] + g[1] - 0.5 * boxes]
        })
        .collect();
    cases.push((out, 1.0, Some(8.0)));
    for (pts, spacing, period) in &cases {
        let (fast, slow) = (
            psi4(pts, *spacing, *period),
            psi4_reference(pts, *spacing, *period),
        );
        assert!(
            (fast - slow).abs() < 1e-12,
            "{} points: {fast} against {slow}",
            pts.len()
        );
    }
}

#[test]
fn the_site_route_measures_the_image_routes_correlation() {
    // Law: the site route is the image route's correlation, C(k) = |F(k) − μ W(k)|² with
    // F the structure factor times the blob's form factor; it leaves out only what the
    // render does at the frame's edges (a blob's tail clipped, or wrapped to the other
    // side) and the clamp of piled-up blobs. So the profiles differ by at most a few times
    // the blob mass beyond the edges, m_out (every profile value is a correlation per unit
    // C(0), and the misplaced mass enters each blob's correlation with the rest, at most
    // twice per pair): |ΔC(r)| ≤ 2 m_out + 1e-4
    // (1e-4: the deposit's aliases, of order e^{−σ²π²/2} = 4e-6). ξ follows from the profile
    // by the same fit: within 3 % (measured at most 1.3 %) where the lattice holds.
    use granlat::imaging::render::positions;
    use granlat::structure::sites::SiteFrame;
    for boundary in [Boundary::Periodic, Boundary::Free] {
        for n in [16usize, 34] {
            let cam = granlat::structure::series_camera(n);
            let apx = granlat::structure::series_px_per_a(n);
            let frame: SiteFrame = SiteFrame::new(n, apx, cam.blob, boundary == Boundary::Periodic);
            for rms in [0.0, 0.02, 0.05, 0.1, 0.2] {
                let t = traj(n, gaussian(2 * n * n, rms, 5 + n as u64), boundary);
                let image = correlation_length(&render_frame(&t, 0, &cam), apx as f64);
                let centres = positions(&t, 0, cam.pixels);
                let sites = frame.correlation_length(&centres);
                let m_out = mass_beyond_edges(&centres, cam.pixels as f64, cam.blob * apx as f64);
                let worst = image
                    .profile
                    .iter()
                    .zip(&sites.profile)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let what = format!("{boundary:?} {n} x {n}, rms {rms} a");
                println!(
                    "{what}: ξ image {:.4} a, sites {:.4} a; profile |Δ| ≤ {worst:.2e} (bound {:.2e})",
                    image.xi,
                    sites.xi,
                    2.0 * m_out + 1e-4
                );
                assert!(
                    worst <= 2.0 * m_out + 1e-4,
                    "{what}: profile off by {worst}"
                );
                assert_eq!(image.box_limited, sites.box_limited, "{what}");
                assert!(
                    (sites.xi / image.xi - 1.0).abs() < 0.03,
                    "{what}: ξ {} against the image's {}",
                    sites.xi,
                    image.xi
                );
            }
            // A liquid (the render clamps where blobs pile up): both see no order.
            let t = traj(n, gaussian(2 * n * n, 1.0, 9), boundary);
            let image = correlation_length(&render_frame(&t, 0, &cam), apx as f64);
            let sites = frame.correlation_length(&positions(&t, 0, cam.pixels));
            println!(
                "{boundary:?} {n} x {n} liquid: ξ image {:.3} a, sites {:.3} a",
                image.xi, sites.xi
            );
            if image.xi < 1.0 {
                assert!(sites.xi < 1.0, "liquid: sites ξ {}", sites.xi);
            }
        }
    }
}

#[test]
fn the_site_routes_single_precision_transforms_are_its_double_precision_ones() {
    // Law: the route's transforms in f32 (the default) round each value to 6e-8 of the
    // largest: through the four passes of a P = 432 grid (log₂ P ≈ 9 butterfly stages
    // each) the profile, normalised by C(0), moves by ~1e-6 at most; the bound asserted
    // is 1e-5 (the deposit's own aliases are 4e-6, the image-route twin's bound 1e-4).
    // ξ follows by the same fit: within 1e-4 (relative), its box flag the same, for the
    // ordered, thermal, disordered and liquid lattice, periodic and open.
    use granlat::imaging::render::positions;
    use granlat::structure::sites::SiteFrame;
    for boundary in [Boundary::Periodic, Boundary::Free] {
        let n = 34;
        let cam = granlat::structure::series_camera(n);
        let apx = granlat::structure::series_px_per_a(n);
        let periodic = boundary == Boundary::Periodic;
        let single: SiteFrame<f32> = SiteFrame::new(n, apx, cam.blob, periodic);
        let double: SiteFrame<f64> = SiteFrame::new(n, apx, cam.blob, periodic);
        for rms in [0.0, 0.02, 0.05, 0.1, 0.2, 1.0, 50.0] {
            let t = traj(n, gaussian(2 * n * n, rms, 17), boundary);
            let centres = positions(&t, 0, cam.pixels);
            let (a, b) = (
                double.correlation_length(&centres),
                single.correlation_length(&centres),
            );
            let worst = a
                .profile
                .iter()
                .zip(&b.profile)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            println!(
                "{boundary:?}, rms {rms} a: ξ f64 {:.6} a, f32 {:.6} a; profile |Δ| ≤ {worst:.1e}",
                a.xi, b.xi
            );
            assert!(
                worst <= 1e-5,
                "{boundary:?} rms {rms}: profile off by {worst}"
            );
            assert_eq!(a.box_limited, b.box_limited);
            assert!(
                (b.xi / a.xi - 1.0).abs() <= 1e-4,
                "{boundary:?} rms {rms}: ξ {} against {}",
                b.xi,
                a.xi
            );
        }
    }
}

/// The fraction of the blobs' mass the render puts elsewhere than the site route: the
/// tails beyond the frame's edges (clipped, or wrapped), m_out = Σ (1 − inside) / N.
fn mass_beyond_edges(centres: &[(f64, f64)], w: f64, sigma: f64) -> f64 {
    let s2 = std::f64::consts::SQRT_2 * sigma;
    let erf = granlat::imaging::render::erf;
    let inside = |c: f64| {
        let c = (c + 0.5).rem_euclid(w) - 0.5;
        0.5 * (erf((w - 0.5 - c) / s2) - erf((-0.5 - c) / s2))
    };
    centres
        .iter()
        .map(|&(x, y)| 1.0 - inside(x) * inside(y))
        .sum::<f64>()
        / centres.len() as f64
}

#[test]
fn the_site_route_follows_a_melting_trajectory_as_the_image_route_does() {
    // Disorder growing through the record (independent displacements of rms 0.01 a to
    // 0.3 a, a lattice melting): ξ(t) of both routes, sample by sample, within 3 % while
    // the lattice holds (ξ ≥ 2 a), and the first sample below 2 a the same; Ψ₄ is the
    // same computation in both.
    use granlat::structure::{trajectory_series, Route};
    let n = 16;
    let samples = 24;
    let noise = gaussian(2 * n * n * samples, 1.0, 4);
    let disp: Vec<f64> = (0..samples)
        .flat_map(|k| {
            let rms = 0.01 * (k as f64 * 30.0f64.ln() / (samples - 1) as f64).exp();
            noise[2 * n * n * k..2 * n * n * (k + 1)]
                .iter()
                .map(move |z| rms * z)
                .collect::<Vec<_>>()
        })
        .collect();
    let mut t = traj(n, disp, Boundary::Periodic);
    t.sample_hz = 4.0;
    let image = trajectory_series(&t, samples, Route::Image);
    let site = trajectory_series(&t, samples, Route::Sites);
    let below = |s: &[granlat::structure::StructurePoint]| s.iter().position(|p| p.xi < 2.0);
    for (a, b) in image.iter().zip(&site) {
        println!(
            "t {:.2} s: ξ image {:.3} a, sites {:.3} a, Ψ₄ {:.3}",
            a.time, a.xi, b.xi, a.psi4
        );
        assert_eq!(a.psi4, b.psi4);
        if a.xi >= 2.0 {
            assert!(
                (b.xi / a.xi - 1.0).abs() < 0.03,
                "t = {}: {} against {}",
                a.time,
                b.xi,
                a.xi
            );
        }
    }
    assert!(
        below(&image).is_some(),
        "the lattice melts within the record"
    );
    assert_eq!(below(&image), below(&site));
}

#[test]
fn the_series_measured_while_a_run_goes_is_the_series_of_its_trajectory() {
    // A point of ξ(t), Ψ₄(t) depends on its sample alone, so the series `simulate`
    // measures beside the integration (points taken by a second thread as samples are
    // made, the rest after) is, to the bit, the series of the finished trajectory — for
    // the modal tier (samples in blocks) and an integrator (sample by sample), by both
    // routes of ξ.
    use granlat::jobs;
    use granlat::plan::Tier;
    use granlat::scene::Scene;
    use granlat::structure::{trajectory_series, SERIES_POINTS};
    for (tier, boundary, route) in [
        (None, "periodic", "sites"),
        (Some(Tier::Lattice), "fixed", "sites"),
        (None, "periodic", "image"),
    ] {
        let text = format!(
            "name = \"stream\"\n\
             [experiment]\ndrive_hz = 32.0\nacceleration = 2.9\n\
             [lattice]\nsize = 10\nboundary = \"{boundary}\"\n\
             [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n\
             [damping]\nrate = 0.2\n\
             [forcing]\nrate_hz = 2.0\ndrive_hz = 32.0\nspan_hz = 5.0\nsensitivity = -1.5\n\
             [initial]\nthermal = true\ntemperature = 2e-4\nseed = 3\n\
             [run]\nduration = 60.0\nsample_hz = 8.0\nstructure = \"{route}\"\n"
        );
        let scene = Scene::from_toml_str(&text, "stream.toml").unwrap();
        let run = jobs::simulate(&scene, tier, &mut ()).unwrap().remove(0);
        let traj = &run.outcome.trajectory;
        let route = scene.run.as_ref().unwrap().structure;
        let after = trajectory_series(traj, SERIES_POINTS, route);
        assert_eq!(run.structure.len(), SERIES_POINTS.min(traj.samples()));
        assert_eq!(run.structure, after, "{tier:?} {boundary} {route:?}");
        // γ_M, the energies and the (1,1)_T powers `simulate` takes in one pass over the
        // samples are, to the bit, the three series computed one after the other.
        use granlat::observe::{energy_series, lindemann_series, Power11t};
        let system = &jobs::simulations(&scene, tier).unwrap()[0]
            .simulation
            .system;
        let powers = Power11t::new(&system.lattice);
        let separate: Vec<f64> = (0..traj.samples())
            .flat_map(|k| powers.powers(traj.sample(k)))
            .collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&run.observables.lindemann),
            bits(&lindemann_series(traj))
        );
        assert_eq!(bits(&run.observables.power_11t), bits(&separate));
        let energy = energy_series(traj, system).unwrap();
        assert!(!energy.is_empty());
        assert_eq!(
            bits(run.observables.energy.as_flattened()),
            bits(energy.as_flattened())
        );
    }
}

/// Law (issue 48): a perfect n x n lattice's ξ is set by the window, about 0.29 n a (the
/// envelope of C(r) ∝ (1 − Δx/W)(1 − Δy/H) fitted by an exponential; with few shells, at
/// n = 5 and 6, the fit is coarser: measured 0.24–0.43 n over n = 4..20), so it grows with
/// the box (measured: not by every step of n, as its shells enter the fit) and is the
/// largest ξ a box of that size shows. The series flag a perfect lattice as box-limited,
/// and a harmonic lattice in equilibrium at γ_M ≈ 0.1 at n = 16 and 20 not: its long
/// waves have broken the long-range order, and its ξ, of a few a, measures that.
/// (Uncorrelated displacements of the same γ_M keep the order — a Debye–Waller loss of
/// contrast — and their ξ stays at the cap; they are not a melted lattice.)
#[test]
fn xi_is_flagged_where_the_box_sets_it() {
    use granlat::structure::{perfect_xi, trajectory_series, Route, BOX_CAP_FRACTION};
    let caps: Vec<f64> = (4..=20).map(|n| perfect_xi(n, true)).collect();
    for (k, &cap) in caps.iter().enumerate() {
        let n = k + 4;
        println!("n {n}: perfect ξ {cap:.2} a ({:.3} n)", cap / n as f64);
        assert!(
            (0.2..0.45).contains(&(cap / n as f64)),
            "n {n}: perfect ξ {cap} a"
        );
        assert_eq!(cap, perfect_xi(n, false), "n {n}: the same for an open box");
        if k >= 4 {
            assert!(cap > caps[k - 4], "n {n}: the cap grows with the box");
        }
    }
    for n in [16, 20] {
        let still = traj(n, vec![0.0; 2 * n * n], Boundary::Periodic);
        assert!(
            trajectory_series(&still, 1, Route::Sites)[0].box_limited,
            "perfect n = {n}"
        );
        let melted = thermal_at(n, 0.1);
        let gm = granlat::observe::lindemann_series(&melted)[0];
        let p = trajectory_series(&melted, 1, Route::Sites)[0];
        let cap = perfect_xi(n, true);
        println!(
            "n {n}: thermal γ_M {gm:.3}, ξ {:.2} a, cap {cap:.2} a",
            p.xi
        );
        assert!((0.05..0.2).contains(&gm), "γ_M {gm}");
        assert!(
            !p.box_limited && p.xi < BOX_CAP_FRACTION * cap,
            "n {n}: ξ {} of cap {cap}",
            p.xi
        );
    }
}

/// A periodic n x n harmonic lattice (f_BZ 2 Hz, k2/k1 0.37) drawn in equilibrium at the
/// temperature whose exact γ_M is `gamma_m` (γ_M = ⟨|u_m − u_n|²⟩/a², ∝ T).
fn thermal_at(n: usize, gamma_m: f64) -> Trajectory {
    let l = common::lattice(n, Boundary::Periodic, 2.0, 0.37, 1.0);
    let unit = granlat::observe::lindemann_thermal_exact(&l, 1.0).unwrap();
    let text = format!(
        "name = \"t\"\n[lattice]\nsize = {n}\nboundary = \"periodic\"\n[coupling]\nf_bz_hz = 2.0\n\
         next_nearest_ratio = 0.37\n[initial]\nthermal = true\ntemperature = {}\nseed = 4\n\
         [run]\nduration = 1.0\nsample_hz = 1.0\nintegrator = \"modal\"\n",
        gamma_m / unit
    );
    let scene = granlat::scene::Scene::from_toml_str(&text, "t").unwrap();
    let sim = granlat::simulation::Simulation::from_scene(&scene).unwrap();
    sim.run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap()
        .trajectory
}
