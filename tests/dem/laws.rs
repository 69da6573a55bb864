//! The bundled DEM against the laws it must obey, on tiny systems:
//! restitution of binary and plate collisions (the linear spring-dashpot's exact
//! e = exp(−γ_n t_c/2), approached at first order in Δt/t_c because contacts begin and
//! end between steps), energy conservation of a frictionless elastic gas (velocity
//! Verlet: bounded O((ω₀Δt)²) error, no drift), exact momentum conservation with
//! periodic sides (pair forces are applied as ±F), the take-off phase of a layer
//! (inelastic-ball model: sin φ = 1/Γ), the height of settled beds (a column's exact
//! elastic compression; a random bed's centre of mass at H/2 for random packings),
//! bit-identical results for 1 and 2 threads, checkpoints that resume exactly and
//! refuse damage, and bad input.

use granlat::dem::{
    checkpoint, contact::Law, scene::DemScene, scene::Sides, Bed, DemError, Params,
};
use std::f64::consts::PI;

fn params(kn: f64, e: f64, mu: f64, gravity: f64, frac: f64) -> Params {
    let grain = Law::from_restitution(kn, e, 0.5, mu);
    let plate = Law::from_restitution(kn, e, 1.0, mu);
    Params {
        lx: 10.0,
        ly: 10.0,
        sides: Sides::Periodic,
        grain,
        plate,
        contact: granlat::dem::contact::ContactModel::Hooke,
        amplitude: 0.0,
        omega: 1.0,
        gravity,
        dt: frac * contact_time(&grain, 0.5),
        skin: 0.15,
        modulation: None,
    }
}

fn contact_time(law: &Law, meff: f64) -> f64 {
    PI / (law.kn / meff - 0.25 * law.gamma_n * law.gamma_n).sqrt()
}

/// e(Δt) for `collide` at Δt = t_c/10 ... t_c/160: the log-log slope is 1 ± 0.25 (first
/// order) and every error is below Δt/t_c.
fn check_first_order(label: &str, collide: impl Fn(f64) -> f64, e: f64) {
    let fracs = [0.1, 0.05, 0.025, 0.0125, 0.00625];
    let errs: Vec<f64> = fracs.iter().map(|&f| (collide(f) - e).abs()).collect();
    let n = fracs.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = fracs
        .iter()
        .zip(&errs)
        .map(|(f, e)| (f.ln(), e.ln()))
        .unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let slope = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / lx.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    eprintln!("{label}: errors {errs:?}, slope {slope:.3}");
    assert!((slope - 1.0).abs() < 0.25, "{label}: order {slope}");
    // The constant is of order one: the onset is missed by at most one step.
    for (f, e) in fracs.iter().zip(&errs) {
        assert!(*e < *f, "{label}: error {e} above Δt/t_c = {f}");
    }
}

#[test]
fn binary_collision_restitution() {
    for e in [0.5, 0.9] {
        let collide = |frac: f64| {
            let p = params(1e4, e, 0.0, 0.0, frac);
            let x = vec![[3.0, 5.0, 5.0], [4.2, 5.0, 5.0]];
            let v = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]];
            let mut s = Bed::new(p, x, v, vec![0.5, 0.5]).unwrap();
            for _ in 0..(0.5 / p.dt) as usize {
                s.step().unwrap();
            }
            (s.velocities()[1][0] - s.velocities()[0][0]) / 2.0
        };
        check_first_order(&format!("binary e = {e}"), collide, e);
    }
}

#[test]
fn plate_collision_restitution() {
    let e = 0.6;
    let collide = |frac: f64| {
        let mut p = params(1e4, e, 0.0, 0.0, 1.0);
        p.dt = frac * contact_time(&p.plate, 1.0);
        let mut s = Bed::new(p, vec![[5.0, 5.0, 0.7]], vec![[0.0, 0.0, -1.0]], vec![0.5]).unwrap();
        for _ in 0..(0.6 / p.dt) as usize {
            s.step().unwrap();
        }
        s.velocities()[0][2]
    };
    check_first_order("plate e = 0.6", collide, e);
}

fn lattice_gas(n_side: usize, spacing: f64, z0: f64, seed: u64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut s = seed | 1;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut x = Vec::new();
    let mut v = Vec::new();
    for k in 0..n_side * n_side * 3 {
        let (i, j, l) = (k % n_side, (k / n_side) % n_side, k / (n_side * n_side));
        x.push([
            (i as f64 + 0.5) * spacing,
            (j as f64 + 0.5) * spacing,
            z0 + l as f64 * spacing,
        ]);
        v.push([2.0 * rnd(), 2.0 * rnd(), 2.0 * rnd()]);
    }
    (x, v)
}

#[test]
fn elastic_gas_conserves_energy() {
    elastic_gas(Sides::Periodic);
}

#[test]
fn elastic_gas_between_walls_conserves_energy() {
    // The side walls use the plate's law with e = 1: the same bound holds (their
    // elastic energy is counted like the plate's).
    elastic_gas(Sides::Walls);
}

#[test]
fn hertz_elastic_collision_keeps_its_speed() {
    // Hertz with γ = 0 is conservative: the rebound speed equals the approach speed up
    // to the first-order onset error, below Δt/t_c.
    let mut p = params(1e4, 1.0, 0.0, 0.0, 1.0 / 100.0);
    p.contact = granlat::dem::contact::ContactModel::Hertz;
    let x = vec![[3.0, 5.0, 5.0], [4.2, 5.0, 5.0]];
    let v = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]];
    let mut s = Bed::new(p, x, v, vec![0.5, 0.5]).unwrap();
    for _ in 0..(1.0 / p.dt) as usize {
        s.step().unwrap();
    }
    let e = (s.velocities()[1][0] - s.velocities()[0][0]) / 2.0;
    assert!(s.velocities()[0][0] < 0.0, "no collision");
    assert!((e - 1.0).abs() < 0.01, "Hertz elastic rebound {e}");
}

fn elastic_gas(sides: Sides) {
    // e = 1, μ = 0, elastic plate below, gravity: E = K + Σ m g z + ½k Σδ² is conserved.
    let mut p = params(1e4, 1.0, 0.0, 1.0, 1.0 / 50.0);
    p.sides = sides;
    p.lx = 6.0;
    p.ly = 6.0;
    let (x, v) = lattice_gas(4, 1.5, 1.0, 3);
    let n = x.len();
    let mut s = Bed::new(p, x, v, vec![0.5; n]).unwrap();
    let energy = |s: &Bed| {
        let t = s.totals();
        let (x, m, r) = (s.positions(), s.masses(), s.radii());
        let pot: f64 = x.iter().zip(&m).map(|(x, m)| m * x[2]).sum();
        let walls: f64 = if s.params.sides == Sides::Walls {
            x.iter()
                .zip(&r)
                .map(|(x, &r)| {
                    [x[0], s.params.lx - x[0], x[1], s.params.ly - x[1]]
                        .iter()
                        .map(|g| 0.5 * s.params.plate.kn * (r - g).max(0.0).powi(2))
                        .sum::<f64>()
                })
                .sum()
        } else {
            0.0
        };
        t.kinetic + t.rotational + t.elastic + pot + s.plate_elastic() + walls
    };
    let e0 = energy(&s);
    let steps = 40_000;
    let mut dev: Vec<f64> = Vec::new();
    for _ in 0..steps {
        s.step().unwrap();
        dev.push((energy(&s) - e0) / e0);
    }
    let max = dev.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let w0dt = (2.0 * p.grain.kn).sqrt() * p.dt;
    let tenth = steps / 10;
    let first = dev[..tenth].iter().sum::<f64>() / tenth as f64;
    let last = dev[steps - tenth..].iter().sum::<f64>() / tenth as f64;
    eprintln!("elastic gas: max |ΔE|/E {max:.3e}, (ω₀Δt)² {:.3e}, mean first/last tenth {first:.2e}/{last:.2e}", w0dt * w0dt);
    assert!(max < w0dt * w0dt, "energy error {max} above (ω₀Δt)²");
    assert!(
        (last - first).abs() < 0.1 * w0dt * w0dt,
        "energy drifts: {first} -> {last}"
    );
}

#[test]
fn momentum_is_conserved_with_periodic_sides() {
    // Far above the plate, no gravity: only pair forces, applied as ±F.
    let mut p = params(1e4, 0.7, 0.5, 0.0, 1.0 / 30.0);
    p.lx = 4.5;
    p.ly = 4.5;
    let (x, v) = lattice_gas(3, 1.5, 20.0, 9);
    let n = x.len();
    let mut s = Bed::new(p, x, v, vec![0.5; n]).unwrap();
    let p0 = s.totals().momentum;
    let scale: f64 = s
        .velocities()
        .iter()
        .map(|v| v.iter().map(|c| c.abs()).sum::<f64>())
        .sum();
    let mut collided = false;
    for _ in 0..20_000 {
        s.step().unwrap();
        collided |= s.totals().elastic > 0.0;
    }
    let p1 = s.totals().momentum;
    let err = (0..3).map(|c| (p1[c] - p0[c]).abs()).fold(0.0, f64::max) / scale;
    eprintln!("momentum: relative change {err:.2e}");
    assert!(collided, "no collision happened: the test tests nothing");
    assert!(err < 1e-13, "momentum changed by {err}");
}

fn scene(extra: &str) -> DemScene {
    DemScene::from_toml_str(
        &format!(
            "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.3\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.3\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 1\n{extra}"
        ),
        "t.toml",
    )
    .unwrap()
}

#[test]
fn layer_takes_off_at_sin_phi_one_over_gamma() {
    let sc = scene("");
    let p = sc.params();
    let mut s = Bed::poured(p, sc.grain_count(), 0.0, 4).unwrap();
    s.stop_drive();
    for _ in 0..(10.0 / p.dt) as usize {
        s.step().unwrap();
    }
    s.start_drive();
    assert!(s.plate_contacts() > 0);
    // The layer has left when the plate carries less than a tenth of its weight (the
    // last single grain to leave is a rattle, not the layer).
    let weight: f64 = s.masses().iter().sum();
    let mut phase = None;
    while s.time < 0.75 * 2.0 * PI / p.omega {
        s.step().unwrap();
        if s.time > 0.0 && s.plate_load() < 0.1 * weight {
            phase = Some((p.omega * s.time).to_degrees());
            break;
        }
    }
    let expected = (1.0 / sc.dem.plate.acceleration).asin().to_degrees();
    let phase = phase.expect("the layer never left the plate");
    eprintln!(
        "take-off at {phase:.2}° (inelastic ball: {expected:.2}°), {} grains",
        s.len()
    );
    assert!(
        (phase - expected).abs() < 3.0,
        "take-off at {phase}°, expected {expected}°"
    );
}

#[test]
fn settled_column_has_the_elastic_height() {
    // Four grains stacked in a 1.2 d periodic cell (their images do not touch): grain i
    // (from the bottom) carries the 4 − i grains above it, so δ_plate = 4 m g/k and
    // δ(i, i+1) = (3 − i) m g/k.
    let mut p = params(1e4, 0.3, 0.5, 1.0, 1.0 / 30.0);
    p.lx = 1.2;
    p.ly = 1.2;
    let x: Vec<[f64; 3]> = (0..4).map(|i| [0.6, 0.6, 0.52 + 1.02 * i as f64]).collect();
    let mut s = Bed::new(p, x, vec![[0.0; 3]; 4], vec![0.5; 4]).unwrap();
    for _ in 0..(40.0 / p.dt) as usize {
        s.step().unwrap();
    }
    let k = p.grain.kn;
    let mut z = 0.5 - 4.0 / k;
    for (i, xi) in s.positions().iter().enumerate() {
        eprintln!("grain {i}: z = {:.10}, expected {z:.10}", xi[2]);
        assert!((xi[2] - z).abs() < 1e-8, "grain {i} at {} not {z}", xi[2]);
        z += 1.0 - (3 - i) as f64 / k;
    }
}

#[test]
fn settled_random_bed_has_the_expected_height() {
    // Frictionless grains poured under gravity pack between φ = 0.60 (with the
    // plate's layering) and random close packing 0.64. H = N V/(0.6 A), so the centre
    // of mass sits at (H/2)(0.6/φ) ∈ [0.94, 1.0] H/2 (plus the half grain of
    // roughness at the top: allow 1.03).
    let sc = DemScene::from_toml_str(
        "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\nfriction = 0.0\nrestitution = 0.3\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nfriction = 0.0\nrestitution = 0.3\n[dem.layer]\ndepth = 4.0\nbox = 8.0\n[dem.run]\nperiods = 1",
        "t.toml",
    )
    .unwrap();
    let p = sc.params();
    let mut s = Bed::poured(p, sc.grain_count(), 0.0, 5).unwrap();
    s.stop_drive();
    for _ in 0..(15.0 / p.dt) as usize {
        s.step().unwrap();
    }
    let h = sc.dem.layer.thickness;
    let ratio = (s.totals().com_z - s.plate_z()) / (0.5 * h);
    eprintln!(
        "settled bed: centre of mass {:.3} d, ratio to H/2 {ratio:.3}, {} grains",
        s.totals().com_z,
        s.len()
    );
    assert!(
        (0.94..=1.03).contains(&ratio),
        "centre of mass at {ratio} H/2"
    );
}

fn run_pool(threads: usize, steps: usize) -> Bed {
    let sc = scene("");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s = Bed::poured(sc.params(), 3000, 0.1, 6).unwrap();
        for _ in 0..steps {
            s.step().unwrap();
        }
        s
    })
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    // 3000 grains: above the one-thread cut-off, so the sweeps really split.
    let a = run_pool(1, 300);
    let b = run_pool(2, 300);
    assert!(a.pair_count() > 0);
    assert_eq!(a, b, "1 and 2 threads differ");
}

#[test]
fn checkpoint_resumes_exactly_and_refuses_damage() {
    let sc = scene("");
    let mut s = Bed::poured(sc.params(), 60, 0.05, 7).unwrap();
    for _ in 0..200 {
        s.step().unwrap();
    }
    let bytes = checkpoint::to_bytes(&s, "scene-A", b"runner");
    let mut a = s.clone();
    for _ in 0..200 {
        a.step().unwrap();
    }
    let mut b = Bed::poured(sc.params(), 60, 0.05, 7).unwrap();
    assert_eq!(
        checkpoint::restore(&mut b, &bytes, "scene-A").unwrap(),
        b"runner"
    );
    for _ in 0..200 {
        b.step().unwrap();
    }
    assert_eq!(a, b, "resumed run differs");
    let mut c = b.clone();
    assert!(matches!(
        checkpoint::restore(&mut c, &bytes, "scene-B"),
        Err(checkpoint::CheckpointError::OtherScene)
    ));
    for cut in [10, bytes.len() / 2, bytes.len() - 1] {
        assert!(checkpoint::restore(&mut c, &bytes[..cut], "scene-A").is_err());
    }
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 3] ^= 1;
    let err = checkpoint::restore(&mut c, &flipped, "scene-A").unwrap_err();
    assert!(err.to_string().contains("checksum"), "{err}");
    assert_eq!(c, b, "a refused checkpoint changed the system");
}

#[test]
fn bad_grains_are_refused() {
    let p = params(1e4, 0.7, 0.5, 1.0, 1.0 / 30.0);
    let e = Bed::new(
        p,
        vec![[2.0, 2.0, 2.0], [2.5, 2.0, 2.0]],
        vec![[0.0; 3]; 2],
        vec![0.5; 2],
    )
    .unwrap_err();
    assert!(matches!(e, DemError::Overlap(0, 1, _)), "{e}");
    let e = Bed::new(p, vec![[2.0, 2.0, -1.0]], vec![[0.0; 3]], vec![0.5]).unwrap_err();
    assert!(matches!(e, DemError::OutOfBox(..)), "{e}");
    let mut q = p;
    q.sides = Sides::Walls;
    let e = Bed::new(q, vec![[12.0, 2.0, 2.0]], vec![[0.0; 3]], vec![0.5]).unwrap_err();
    assert!(matches!(e, DemError::OutOfBox(..)), "{e}");
    let mut q = p;
    q.grain.mu = -0.1;
    assert!(Bed::new(q, vec![[2.0, 2.0, 2.0]], vec![[0.0; 3]], vec![0.5]).is_err());
    let e = Bed::new(p, vec![[2.0, f64::NAN, 2.0]], vec![[0.0; 3]], vec![0.5]).unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
}

#[test]
fn bad_scenes_name_the_key() {
    let base = |plate: &str, run: &str, grains: &str| {
        format!("name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\n{grains}\n[dem.plate]\ndrive_hz = 20.0\n{plate}\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 1\n{run}")
    };
    let cases = [
        (base("gamma = 0.0", "", ""), "dem.plate.gamma"),
        (base("gamma = -1.0", "", ""), "dem.plate.gamma"),
        (
            base("gamma = 3.0", "", "friction = -0.2"),
            "dem.grains.friction",
        ),
        (
            base("gamma = 3.0\nfriction = -1", "", ""),
            "dem.plate.friction",
        ),
        (base("gamma = 3.0", "step = 0.01", ""), "stable limit"),
        (
            base("gamma = 3.0", "", "restitution = 1.5"),
            "dem.grains.restitution",
        ),
        (
            base("gamma = 3.0", "", "stiffnes = 3"),
            "dem.grains.stiffnes",
        ),
    ];
    for (text, key) in cases {
        let e = DemScene::from_toml_str(&text, "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && !e.contains('\n'), "expected {key}: {e}");
    }
}

#[test]
fn the_dem_template_parses() {
    let s = DemScene::from_toml_str(granlat::dem::scene::TEMPLATE, "template").unwrap();
    assert!(granlat::dem::scene::is_dem_text(
        granlat::dem::scene::TEMPLATE
    ));
    assert!(s.grain_count() > 1000);
    // The commented-out keys are real keys: uncommented, they parse.
    let t = granlat::dem::scene::TEMPLATE
        .replace("# restitution_slope", "restitution_slope")
        .replace(
            "restitution_law = \"constant\"",
            "restitution_law = \"bizon\"",
        )
        .replace("# [dem.imprint]", "[dem.imprint]")
        .replace("# amplitude", "amplitude")
        .replace("# wavelength = ", "wavelength = ")
        .replace("# [dem.schedule]", "[dem.schedule]")
        .replace("# plate_friction_after", "plate_friction_after")
        .replace("# switch_period", "switch_period");
    let s = DemScene::from_toml_str(&t, "template").unwrap();
    assert!(s.dem.imprint.is_some() && s.dem.schedule.is_some());
    let with_start = granlat::dem::scene::TEMPLATE.replace("# start_from", "start_from");
    let s = DemScene::from_toml_str(&with_start, "template").unwrap();
    assert!(s.dem.run.start_from.is_some());
}

#[test]
fn bizon_keys_are_checked() {
    let base = |grains: &str, plate: &str| {
        format!("name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\n{grains}\n[dem.plate]\ngamma = 3.0\ndrive_hz = 20.0\n{plate}\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 1\n")
    };
    let ok = DemScene::from_toml_str(
        &base(
            "restitution_law = \"bizon\"\nrestitution_slope = 0.3",
            "restitution_law = \"bizon\"",
        ),
        "t.toml",
    )
    .unwrap();
    assert_eq!(ok.grain_restitution(), 0.7);
    let cases = [
        (
            base("restitution_slope = 0.3", ""),
            "dem.grains.restitution_slope",
        ),
        (
            base("restitution_law = \"bizon\"\nrestitution_slope = 1.2", ""),
            "dem.grains.restitution_slope",
        ),
        (
            base(
                "restitution_law = \"bizon\"\nrestitution_slope = 0.3\nrestitution = 0.5",
                "",
            ),
            "dem.grains.restitution_slope",
        ),
        (
            base("restitution_law = \"hertz\"", ""),
            "dem.grains.restitution_law",
        ),
        (
            base("tangential_stiffness_ratio = 0.0", ""),
            "dem.grains.tangential_stiffness_ratio",
        ),
        (
            base("", "tangential_stiffness_ratio = -1"),
            "dem.plate.tangential_stiffness_ratio",
        ),
    ];
    for (text, key) in cases {
        let e = DemScene::from_toml_str(&text, "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && !e.contains('\n'), "expected {key}: {e}");
    }
}

#[test]
fn an_imprinted_bed_carries_the_square_mode() {
    // Column (x, y) gets a share ∝ 1 + a (cos kx + cos ky)/2 of the grains, so the
    // grains' mean of cos kx is a/4 (⟨cos² kx⟩ = 1/2 over whole wavelengths), up to the
    // rounding of each column's count to whole grains (< 1 grain in 30 per column);
    // a flat bed's is zero up to the same rounding.
    let text = "name = \"t\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 3.0\ndrive_hz = 20.0\n[dem.layer]\ndepth = 4.0\nbox = 24.0\n[dem.run]\nperiods = 1\n[dem.imprint]\namplitude = 0.8\nwavelength = 12.0\n";
    let sc = DemScene::from_toml_str(text, "t.toml").unwrap();
    assert_eq!(sc.imprint_wavelength(None), Some(12.0));
    let mode = |s: &Bed| {
        let k = 2.0 * PI / 12.0;
        let x = s.positions();
        x.iter()
            .map(|p| 0.5 * ((k * p[0]).cos() + (k * p[1]).cos()))
            .sum::<f64>()
            / x.len() as f64
    };
    let imprinted = sc.pour().unwrap();
    let flat = DemScene::from_toml_str(
        &text.replace("[dem.imprint]\namplitude = 0.8\nwavelength = 12.0\n", ""),
        "t.toml",
    )
    .unwrap()
    .pour()
    .unwrap();
    let (m, m0) = (mode(&imprinted), mode(&flat));
    eprintln!("mean of (cos kx + cos ky)/2: imprinted {m:.4} (a/4 = 0.2), flat {m0:.4}");
    assert!((m - 0.2).abs() < 0.02, "imprinted mode {m}");
    assert!(m0.abs() < 0.02, "flat mode {m0}");
    assert_eq!(imprinted.len(), flat.len());
    // The wavelength is rounded to whole wavelengths across the box; bad keys are refused.
    let odd = DemScene::from_toml_str(
        &text.replace("wavelength = 12.0", "wavelength = 10.0"),
        "t.toml",
    )
    .unwrap();
    assert_eq!(odd.imprint_wavelength(None), Some(12.0));
    for (bad, key) in [
        (
            text.replace("amplitude = 0.8", "amplitude = 1.5"),
            "dem.imprint.amplitude",
        ),
        (
            text.replace("wavelength = 12.0", "wavelength = 1.0"),
            "dem.imprint.wavelength",
        ),
        (
            text.replace("periods = 1\n", "periods = 1\nstart_from = \"x.bin\"\n"),
            "dem.imprint",
        ),
    ] {
        let e = DemScene::from_toml_str(&bad, "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && !e.contains('\n'), "{key}: {e}");
    }
}
