//! The DEM's wavelength estimator (`dem::camera::structure_factor` + `wavelength`) on
//! height maps of known wavelength. Law (Fourier): a pattern made of waves periodic in
//! the box has S(k) only at its wavevectors k = 2π (p, q)/L; the S-weighted mean |k|
//! over the ring is then exactly |k| and λ = 2π/|k| = L/√(p² + q²), to rounding.

use granlat::dem::camera::{structure_factor, wavelength};
use granlat::imaging::Frame;
use std::f64::consts::PI;

/// A square pattern h = cos(k₁·x) + cos(k₂·x) with k₁ = 2π (p, q)/L, k₂ ⟂ k₁, on a
/// `px` x `px` frame of a box of side `side` d, plus `offset` (removed by S).
fn square(px: usize, side: f64, p: i32, q: i32, offset: f64) -> Frame {
    let pixels = (0..px * px)
        .map(|i| {
            let (r, c) = ((i / px) as f64, (i % px) as f64);
            let (x, y) = (c * side / px as f64, r * side / px as f64);
            let k = 2.0 * PI / side;
            let a = k * (p as f64 * x + q as f64 * y);
            let b = k * (-(q as f64) * x + p as f64 * y);
            offset + a.cos() + b.cos()
        })
        .collect();
    Frame {
        width: px,
        height: px,
        pixels,
    }
}

#[test]
fn the_wavelength_of_a_square_pattern_is_recovered() {
    for (p, q, side) in [(4, 0, 64.0), (4, 3, 64.0), (3, 0, 90.0)] {
        let frames = vec![square(64, side, p, q, 0.5), square(64, side, p, q, 0.2)];
        let s = structure_factor(&frames);
        let (lambda, k) = wavelength(&s, 64, 64, side, side);
        let want = side / ((p * p + q * q) as f64).sqrt();
        assert!(
            (lambda / want - 1.0).abs() < 1e-9,
            "(p, q) = ({p}, {q}), L = {side}: λ = {lambda} against {want}"
        );
        assert!((k * lambda - 2.0 * PI).abs() < 1e-9);
    }
}
