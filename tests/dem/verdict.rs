//! The DEM status verdicts (`granlat::dem::verdict`) on constructed records: a friction
//! switch is judged by γ_M over the ten drive periods before it against the record's
//! last ten, tracking where it is used, and the wavelength and square-lattice criteria
//! at their thresholds (Ψ₄, the tracked lattice's sides and angle).

use granlat::dem::analysis::DemAnalysis;
use granlat::dem::verdict::{judge, Melting, Series};

/// Drive frequency of the constructed records: ten periods are 0.5 s.
const DRIVE_HZ: f64 = 20.0;

/// A melting.csv of 35 strobes every 0.1 s (every two periods) with γ_M(t) and the
/// missing fraction as given, ξ = 1 a and Ψ₄ = `psi4`.
fn series(lindemann: impl Fn(f64) -> f64, missing: impl Fn(f64) -> f64, psi4: f64) -> Series {
    let mut csv = String::from("time_s,lindemann,xi_a,psi4,missing_fraction\n");
    for k in 0..35 {
        let t = 0.1 * k as f64;
        csv += &format!("{t},{},1.0,{psi4},{}\n", lindemann(t), missing(t));
    }
    Series::parse(&csv)
}

/// The analysis of a run with 9 tracked sites, λ as predicted × (1 + `off`), and a
/// friction switch at 2 s when `switch`.
fn analysis(off: f64, switch: bool) -> DemAnalysis {
    DemAnalysis {
        wavelength_d: Some(10.0 * (1.0 + off)),
        wavelength_predicted_d: Some(10.0),
        frames: Some(35),
        tracked_sites: Some(9),
        missing_site_frames: Some(150),
        switch_time_s: switch.then_some(2.0),
        ..DemAnalysis::default()
    }
}

#[test]
fn the_switch_verdict_compares_the_windows_around_the_switch() {
    // A pattern that forms slowly (γ_M high and half the sites missing early on), is
    // ordered for ten periods before the switch and melts after it: the early frames
    // neither hide the melting nor make the tracking unreliable.
    let forming = |t: f64| if t < 1.0 { 0.8 } else { 0.05 };
    let melts = |t: f64| {
        if t < 2.0 {
            forming(t)
        } else {
            0.05 + 0.2 * (t - 2.0)
        }
    };
    let early_gaps = |t: f64| if t < 1.0 { 0.5 } else { 0.1 };
    let a = analysis(0.0, true);
    let s = judge(&a, &series(melts, early_gaps, 0.5), DRIVE_HZ);
    let sw = s.switch.unwrap().unwrap();
    assert_eq!(sw.melting, Melting::Melts, "{s:?}");
    // Before: the mean over [1.5, 2.0) s is the ordered 0.05; after: over the last
    // 0.5 s (t = 2.9 ... 3.4), 0.05 + 0.2 (t − 2) averages 0.28.
    assert!((sw.lindemann_before - 0.05).abs() < 1e-12, "{sw:?}");
    assert!((sw.lindemann_after - 0.28).abs() < 1e-9, "{sw:?}");
    let text = s.verdict_text();
    assert!(text.contains("melts, as in the paper"), "{text}");
    assert!(!text.contains("unreliable"), "{text}");
    // The same record from a control that keeps μ_plate = 0.5 is not the paper's: its
    // μ = 0.5 lattice only weakly oscillated; a switch to 0 or 0.1 melts as it did.
    let text = s.clone().with_friction_after(0.5).verdict_text();
    assert!(text.contains("only weakly oscillates"), "{text}");
    for mu in [0.0, 0.1] {
        let text = s.clone().with_friction_after(mu).verdict_text();
        assert!(text.contains("melts, as in the paper"), "{mu}: {text}");
    }
    // The same record without the rise: γ_M stays at its pre-switch value.
    let s = judge(&a, &series(forming, early_gaps, 0.5), DRIVE_HZ);
    assert_eq!(s.switch.unwrap().unwrap().melting, Melting::DoesNotMelt);
    assert!(s.verdict_text().contains("does NOT melt"));
    let text = s.clone().with_friction_after(0.5).verdict_text();
    assert!(text.contains("stays a lattice, as the paper's"), "{text}");
    // Sites lost around the switch: no verdict on melting.
    let s = judge(&a, &series(melts, |_| 0.5, 0.5), DRIVE_HZ);
    assert_eq!(s.switch.unwrap().unwrap().melting, Melting::Inconclusive);
    assert!(s.verdict_text().contains("inconclusive"));
    // A rise to twice the value before that stays below the melting line 0.1 is not
    // melting either.
    let s = judge(
        &a,
        &series(|t| if t < 2.0 { 0.02 } else { 0.08 }, |_| 0.0, 0.5),
        DRIVE_HZ,
    );
    assert_eq!(s.switch.unwrap().unwrap().melting, Melting::DoesNotMelt);
}

#[test]
fn the_wavelength_and_square_criteria_sit_at_their_thresholds() {
    let ordered = series(|_| 0.01, |_| 0.0, 0.75);
    let s = judge(&analysis(0.24, false), &ordered, DRIVE_HZ);
    let text = s.verdict_text();
    assert!(text.contains("wavelength reproduced (+24 %)"), "{text}");
    assert!(
        text.contains("square lattice (Ψ₄ = 0.75)") && !text.contains("no clean"),
        "{text}"
    );
    assert!(s.switch.is_none() && !text.contains("switch"), "{text}");
    let s = judge(
        &analysis(-0.26, false),
        &series(|_| 0.01, |_| 0.0, 0.65),
        DRIVE_HZ,
    );
    let text = s.verdict_text();
    assert!(text.contains("wavelength NOT reproduced (-26 %)"), "{text}");
    assert!(
        text.contains("no clean square lattice (Ψ₄ = 0.65)"),
        "{text}"
    );
    // The tracked lattice's shape: sides within 5 % and the angle within 5° of 90°.
    let shaped = |sides: [f64; 2], angle: f64| DemAnalysis {
        lattice_sides_d: Some(sides),
        lattice_angle_deg: Some(angle),
        ..analysis(0.0, false)
    };
    let t = judge(&shaped([10.0, 10.4], 94.0), &ordered, DRIVE_HZ).verdict_text();
    assert!(
        t.contains("square lattice (Ψ₄ = 0.75, sides 10.0 and 10.4 d, angle 94.0°)")
            && !t.contains("no clean"),
        "{t}"
    );
    let t = judge(&shaped([10.0, 10.6], 90.0), &ordered, DRIVE_HZ).verdict_text();
    assert!(t.contains("no clean square lattice"), "{t}");
    let t = judge(&shaped([10.0, 10.0], 84.0), &ordered, DRIVE_HZ).verdict_text();
    assert!(t.contains("no clean square lattice"), "{t}");
    // Fewer than 3 x 3 sites: unreliable, whatever the gaps.
    let mut few = analysis(0.0, false);
    few.tracked_sites = Some(4);
    assert!(judge(&few, &ordered, DRIVE_HZ)
        .verdict_text()
        .contains("tracking unreliable (4 sites"));
    // No lattice: the tracker's reason in the lattice column.
    let none = DemAnalysis {
        tracking: Some("no square lattice found".into()),
        tracked_sites: None,
        ..analysis(0.0, false)
    };
    let s = judge(&none, &Series::default(), DRIVE_HZ);
    assert_eq!(s.lattice_text(), "no square lattice found");
    assert!(s.verdict_text().contains("no lattice tracked"));
}

#[test]
fn a_series_reads_its_columns_and_means_over_half_open_windows() {
    let s = Series::parse("time_s,x\n0,1\n1,2\n2,nan\n3,4\n");
    assert_eq!(s.last_time(), Some(3.0));
    // [1, 3): the rows at 1 and 2; the NaN at 2 is skipped.
    assert_eq!(s.mean("x", 1.0, 3.0), Some(2.0));
    assert_eq!(s.mean("x", 5.0, 6.0), None);
    assert_eq!(s.mean("y", 0.0, 9.0), None);
    assert_eq!(s.values("x").unwrap().len(), 4);
}
