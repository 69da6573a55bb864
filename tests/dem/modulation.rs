//! The frequency-modulated plate (the paper's Fig. 4a drive) against its closed form.
//!
//! Laws: (1) the plate's velocity is the time derivative of its height (central
//! differences, error O(h²) of the plate's z'''); (2) its instantaneous frequency
//! f(t) = f_d + f_ms sin 2π f_mr (t − t₀): between successive upward zero crossings the
//! phase advances by 2π, so 1/Δt is f's mean over the interval, which differs from f at
//! the midpoint by f''Δt²/24 ≤ f_ms (2π f_mr)² / (24 (f_d − f_ms)²);
//! (3) with the amplitude held, every cycle peaks at ±A; with Γ held, every cycle's peak
//! acceleration is Γ to the O(φ̈/φ̇²) terms of z'' = A φ̇² sin φ + (2Ȧφ̇ + Aφ̈) cos φ + Ä
//! sin φ, whose relative size is at most 6 Ω_s Ω_r / (ω − Ω_s)²; (4) before the switch the
//! plate is the unmodulated one to the bit, and at the switch phase and frequency are
//! continuous; (5) a modulated bed resumed from its checkpoint takes the uninterrupted
//! run's steps to the bit. And the scene keys: both or neither, f_ms < f_d, no LAMMPS deck.

use granlat::dem::{checkpoint, scene::DemScene, Bed, Modulation, Params};
use std::f64::consts::PI;

/// A tiny scene's parameters with the drive at ω = 2π (period 1), Γ = 3.
fn base() -> Params {
    let scene = DemScene::from_toml_str(
        "name = \"m\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 3.0\n\
         drive_hz = 20.0\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 2\n",
        "m.toml",
    )
    .unwrap();
    let mut p = scene.params();
    p.omega = 2.0 * PI;
    p.amplitude = 3.0 / (p.omega * p.omega);
    p
}

/// f_d = 1, f_ms = 0.2, f_mr = 0.02 (in units of the drive), switched on at t₀ = 3.
fn modulated(hold_gamma: bool) -> Params {
    Params {
        modulation: Some(Modulation {
            rate: 2.0 * PI * 0.02,
            swing: 2.0 * PI * 0.2,
            start: 3.0,
            hold_gamma,
        }),
        ..base()
    }
}

#[test]
fn the_modulated_plate_follows_its_closed_form() {
    let (fd, fms, fmr, t0) = (1.0, 0.2, 0.02, 3.0);
    for hold_gamma in [false, true] {
        let p = modulated(hold_gamma);
        let plain = base();
        // (4) Before the switch: the unmodulated plate, bit for bit.
        for k in 0..300 {
            let t = -0.25 + k as f64 * 0.01;
            assert_eq!(p.plate_z(t).to_bits(), plain.plate_z(t).to_bits());
            assert_eq!(p.plate_v(t).to_bits(), plain.plate_v(t).to_bits());
        }
        // ... and continuous through it (a step of 1e-9 moves z by v·1e-9 at most).
        let (z0, v0) = (plain.plate_z(t0), plain.plate_v(t0));
        let eps = 1e-9;
        assert!((p.plate_z(t0 + eps) - z0).abs() < 2.0 * v0.abs().max(1.0) * eps);
        assert!((p.plate_v(t0 + eps) - v0).abs() < 1e-6 * v0.abs().max(1.0));
        // (1) v = dz/dt: central differences with h = 1e-4, error h²/6 |z'''| ≤ h² A ω³.
        let h = 1e-4;
        let w = 2.0 * PI * (fd + fms);
        for k in 0..2000 {
            let t = t0 + 0.013 + k as f64 * 0.0517;
            let numeric = (p.plate_z(t + h) - p.plate_z(t - h)) / (2.0 * h);
            let bound = h * h * 4.0 * p.amplitude * w * w * w + 1e-9;
            assert!(
                (numeric - p.plate_v(t)).abs() < bound,
                "t = {t}: {numeric} vs {}",
                p.plate_v(t)
            );
        }
        // (2) The instantaneous frequency from the upward zero crossings.
        let crossings = upward_crossings(&p, t0, t0 + 60.0);
        let bound = fms * (2.0 * PI * fmr).powi(2) / (24.0 * (fd - fms) * (fd - fms));
        assert!(crossings.len() > 50);
        for pair in crossings.windows(2) {
            let f = 1.0 / (pair[1] - pair[0]);
            let mid = 0.5 * (pair[0] + pair[1]);
            let want = fd + fms * (2.0 * PI * fmr * (mid - t0)).sin();
            // Plus the crossings' bisection (1e-13 in each) against Δt ≈ 1.
            assert!(
                (f - want).abs() < bound + 1e-11,
                "at t = {mid}: {f} vs {want}"
            );
        }
        // (3) What the plate holds, cycle by cycle.
        let hold_bound =
            6.0 * (2.0 * PI * fms) * (2.0 * PI * fmr) / (2.0 * PI * (fd - fms)).powi(2);
        for pair in crossings.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let n = 4000;
            let at = |i: usize| a + (b - a) * i as f64 / n as f64;
            if hold_gamma {
                let dt = (b - a) / n as f64;
                let peak = (1..n)
                    .map(|i| ((p.plate_v(at(i) + dt) - p.plate_v(at(i) - dt)) / (2.0 * dt)).abs())
                    .fold(0.0, f64::max);
                assert!(
                    (peak / 3.0 - 1.0).abs() < hold_bound,
                    "Γ held: peak acceleration {peak} in [{a}, {b}]"
                );
            } else {
                let peak = (0..=n).map(|i| p.plate_z(at(i)).abs()).fold(0.0, f64::max);
                // Sampled peak of A sin: within A (1 − cos(π/n)) of A.
                assert!(
                    (peak - p.amplitude).abs()
                        <= p.amplitude * (1.0 - (PI / n as f64).cos()) + 1e-15,
                    "A held: peak {peak} vs {}",
                    p.amplitude
                );
            }
        }
    }
}

/// Upward zero crossings of z_p in [from, to], by bisection to 1e-13.
fn upward_crossings(p: &Params, from: f64, to: f64) -> Vec<f64> {
    let step = 0.01;
    let mut out = Vec::new();
    let mut t = from;
    while t < to {
        let (za, zb) = (p.plate_z(t), p.plate_z(t + step));
        if za < 0.0 && zb >= 0.0 {
            let (mut lo, mut hi) = (t, t + step);
            while hi - lo > 1e-13 {
                let mid = 0.5 * (lo + hi);
                if p.plate_z(mid) < 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            out.push(0.5 * (lo + hi));
        }
        t += step;
    }
    out
}

#[test]
fn a_modulated_bed_resumes_bit_for_bit() {
    // The modulation on with the drive: 300 steps, a checkpoint, 300 more,
    // against 600 uninterrupted.
    let mut p = modulated(true);
    if let Some(m) = &mut p.modulation {
        // The drive starts at −T/4.
        m.start = -0.25;
    }
    let mut s = Bed::poured(p, 60, 0.05, 3).unwrap();
    s.start_drive();
    for _ in 0..300 {
        s.step().unwrap();
    }
    let bytes = checkpoint::to_bytes(&s, "fm", b"runner");
    let mut a = s.clone();
    for _ in 0..300 {
        a.step().unwrap();
    }
    let mut b = Bed::poured(p, 60, 0.05, 3).unwrap();
    checkpoint::restore(&mut b, &bytes, "fm").unwrap();
    for _ in 0..300 {
        b.step().unwrap();
    }
    assert_eq!(a, b, "the resumed modulated run differs");
    assert!(
        a.plate_z() != base().plate_z(a.time),
        "the plate is modulated"
    );
}

#[test]
fn modulation_keys_are_checked() {
    let scene = |plate: &str| {
        DemScene::from_toml_str(
            &format!(
                "name = \"m\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 3.0\n\
                 drive_hz = 32.0\n{plate}\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n\
                 [dem.run]\nperiods = 40\n"
            ),
            "m.toml",
        )
    };
    let ok =
        scene("modulation_rate_hz = 2.0\nmodulation_span_hz = 5.0\nmodulation_start_period = 10")
            .unwrap();
    let m = ok.params().modulation.expect("modulated");
    // Internal units: Ω/ω = f/f_d, the start at 10 drive periods.
    assert!((m.swing / ok.params().omega - 5.0 / 32.0).abs() < 1e-15);
    assert!((m.rate / ok.params().omega - 2.0 / 32.0).abs() < 1e-15);
    assert!((m.start - 10.0 * 2.0 * PI / ok.params().omega).abs() < 1e-12);
    assert!(!m.hold_gamma);
    for (plate, key) in [
        ("modulation_rate_hz = 2.0", "modulation_rate_hz"),
        (
            "modulation_rate_hz = 2.0\nmodulation_span_hz = 32.0",
            "modulation_span_hz",
        ),
        (
            "modulation_rate_hz = -1.0\nmodulation_span_hz = 5.0",
            "modulation_rate_hz",
        ),
        (
            "modulation_rate_hz = 2.0\nmodulation_span_hz = 5.0\nmodulation_start_period = 40",
            "modulation_start_period",
        ),
        (
            "modulation_rate_hz = 2.0\nmodulation_span_hz = 5.0\nmodulation_holds = \"phase\"",
            "modulation_holds",
        ),
    ] {
        let e = scene(plate).unwrap_err().to_string();
        assert!(e.contains(key), "{plate}: {e}");
    }
    let g =
        scene("modulation_rate_hz = 2.0\nmodulation_span_hz = 5.0\nmodulation_holds = \"gamma\"")
            .unwrap();
    assert!(g.params().modulation.unwrap().hold_gamma);
}

/// Law: the camera is locked to the plate — strobe k fires when the plate's phase reaches
/// ω(t₀ + 2kT), the phase the unmodulated plate has at the nominal strobe time (to 1e-12
/// of the phase), so a modulated plate, which runs ahead (φ ≥ ωt, by at most 2Ω_s/Ω_r),
/// is strobed earlier, never after t_k and by at most 2Ω_s/(Ω_r (ω − Ω_s));
/// without modulation the strobes are the nominal times to the bit.
#[test]
fn the_camera_fires_at_the_plates_phase() {
    use granlat::dem::driver::Driver;
    let scene = DemScene::from_toml_str(
        "name = \"m\"\n[dem.grains]\ndiameter_mm = 1.0\n[dem.plate]\ngamma = 3.0\n\
         drive_hz = 20.0\n[dem.layer]\ndepth = 2.0\nbox = 5.0\n[dem.run]\nperiods = 200\n",
        "m.toml",
    )
    .unwrap();
    let mut d = Driver::new(&scene.timetable(1e-3));
    d.period = 1.0;
    d.strobe0 = 0.25;
    let (p, plain) = (modulated(false), base());
    let mut earliest = 0.0f64;
    for k in 0..100 {
        let nominal = d.strobe_time(k);
        assert_eq!(d.strobe_at(k, &plain).to_bits(), nominal.to_bits());
        let t = d.strobe_at(k, &p);
        let phi = p.plate_phase(t).0;
        assert!(
            (phi - p.omega * nominal).abs() <= 1e-12 * p.omega * nominal,
            "strobe {k}"
        );
        assert!(t <= nominal + 1e-12, "strobe {k} after its nominal time");
        earliest = earliest.max(nominal - t);
    }
    // The lead φ − ωt ≤ 2Ω_s/Ω_r, caught up at φ̇ ≥ ω − Ω_s.
    let bound = 2.0 * 0.2 / 0.02 / (2.0 * PI * (1.0 - 0.2));
    assert!(
        earliest > 0.1 * bound && earliest <= bound,
        "{earliest} against {bound}"
    );
}
