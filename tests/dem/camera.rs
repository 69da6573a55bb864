//! The DEM camera's two height estimates (`dem::camera`). Laws: the column map is the
//! solid thickness Σ 2 √(r² − ρ²), so its integral over the box is the grains' volume
//! Σ (4/3) π r³ (the midpoint rule on each pixel: the error falls as the pixels shrink);
//! a grain in flight adds at most its own chord 2r to the column map, while the top map
//! reads the height it flies at.

use granlat::dem::camera::{column_map_of, height_map_of, View};
use std::f64::consts::PI;

/// A simple-cubic block of `layers` layers of spheres of radius 0.45 at spacing 1 in a
/// periodic box of side 8, resting on z = 0.
fn block(layers: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut x = Vec::new();
    for k in 0..layers {
        for i in 0..8 {
            for j in 0..8 {
                x.push([i as f64 + 0.5, j as f64 + 0.5, 0.45 + k as f64]);
            }
        }
    }
    let r = vec![0.45; x.len()];
    (x, r)
}

const VIEW: View = View {
    lx: 8.0,
    ly: 8.0,
    periodic: true,
    z_ref: 0.0,
};

#[test]
fn the_column_map_integrates_to_the_volume() {
    let (x, r) = block(2);
    let volume: f64 = r.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
    let full = 10.0;
    let mut errors = Vec::new();
    for ppd in [4.0, 8.0, 16.0] {
        let m = column_map_of(&x, &r, &VIEW, ppd, full);
        let integral: f64 = m.pixels.iter().sum::<f64>() * full / (ppd * ppd);
        errors.push((integral / volume - 1.0).abs());
    }
    // Converges (each halving of the pixel cuts the error), to within 1 % at 16 px/d.
    assert!(errors[2] < 0.01, "{errors:?}");
    assert!(errors[1] < errors[0] && errors[2] < errors[1], "{errors:?}");
}

#[test]
fn a_grain_in_flight_moves_the_top_map_not_the_column() {
    let (mut x, mut r) = block(2);
    let full = 20.0;
    let ppd = 4.0;
    let before_top = height_map_of(&x, &r, &VIEW, ppd, full);
    let before_col = column_map_of(&x, &r, &VIEW, ppd, full);
    x.push([3.5, 3.5, 15.0]);
    r.push(0.45);
    let top = height_map_of(&x, &r, &VIEW, ppd, full);
    let col = column_map_of(&x, &r, &VIEW, ppd, full);
    let jump = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p - q).abs() * full)
            .fold(0.0, f64::max)
    };
    // The top surface jumps from the bed's 1.9 d to the flier's 15.45 d.
    assert!(jump(&top.pixels, &before_top.pixels) > 13.0);
    // The column gains the flier's chord, at most its diameter 0.9 d.
    let dc = jump(&col.pixels, &before_col.pixels);
    assert!(dc > 0.5 && dc <= 0.9 + 1e-12, "{dc}");
}
