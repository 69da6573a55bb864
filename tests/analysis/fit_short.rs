//! The matrix pencil's error bars on the records a DEM gives: a small lattice (4 x 4)
//! strobed for a few oscillations. Law: for independent thermal records of known f_BZ,
//! z = (f̂_BZ − f_BZ)/σ̂ has unit spread when σ̂ is calibrated; an error estimated from
//! too few independent estimates is sometimes far too small (a chance coincidence),
//! which shows as |z| ≫ 3.

use crate::common;
use granlat::fit::fit;

fn short_record(seed: u64) -> granlat::trajectory::Trajectory {
    common::Thermal {
        size: 4,
        boundary: "periodic",
        f_bz: 1.0,
        ratio: 0.37,
        seed,
        start_seed: seed + 1000,
        duration: 1.5,
    }
    .record(false)
}

#[test]
fn pencil_errors_on_short_small_records_are_calibrated() {
    // 60 records of 24 frames (1.5 oscillations of the zone-edge mode): each f_BZ from
    // two pencil points. Calibrated errors give an rms z within the project's factor
    // 1.5 of one; none may be too small by chance: with z ~ N(b, 1) (b ≈ −0.8, the
    // pencil's bias on a driven rather than freely decaying mode, about 3 % low here),
    // P(|z| > 4) in 60 draws is about 4 %, while point errors from two to four
    // estimates each gave |z| = 5.1.
    let mut z = Vec::new();
    for seed in 0..60 {
        let r = fit(&short_record(seed)).unwrap();
        z.push((r.f_bz.value - 1.0) / r.f_bz.stderr);
    }
    let rms = (z.iter().map(|z| z * z).sum::<f64>() / z.len() as f64).sqrt();
    let worst = z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
    println!("rms z {rms:.2}, largest |z| {worst:.2}");
    assert!((1.0 / 1.5..=1.5).contains(&rms), "rms z {rms}");
    assert!(
        worst < 4.0,
        "an error bar too small by chance: |z| = {worst}"
    );
}
