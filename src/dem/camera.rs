//! The DEM's camera: the top-surface height map of the layer, strobed once every two
//! drive periods, as a [`Frame`] (so the image pipeline — peaks, lattice, tracking — reads
//! it exactly as it reads a real camera), and the pattern's structure factor and
//! wavelength from such frames.
//!
//! Pixel (row r, column c) covers the column x ∈ [c, c+1)/p, y ∈ [r, r+1)/p (p pixels
//! per d); its value ([`HeightEstimate`]) is either the solid thickness of the column
//! through the pixel centre, h = Σ_grains 2 √(r² − ρ²) (ρ: the centre's distance from the
//! grain's axis; default), or the highest grain surface above it, h = z + √(r² − ρ²)
//! measured from the plate; divided by the full scale and clamped to [0, 1]. An empty
//! column reads 0. The column thickness is the local mass per area (divided by the
//! grains' density): a grain in flight adds its own chord, not the height it flies at,
//! so the map has none of the top surface's salt-and-pepper pixels.

use super::Bed;
use crate::imaging::Frame;
use rustfft::num_complex::Complex64;
use serde::Deserialize;

/// What a pixel of the DEM's height map measures (`[dem.camera] height`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum HeightEstimate {
    /// The solid thickness of the column above the pixel, Σ over grains of the chord
    /// 2 √(r² − ρ²): the local mass per area, which a grain in flight changes by its own
    /// chord only (no salt-and-pepper pixels).
    #[default]
    Column,
    /// The highest grain surface above the pixel, z + √(r² − ρ²) − z_plate: what a camera
    /// looking down sees, including every grain in flight.
    Top,
}

/// Height map of `sys` with `ppd` pixels per d, heights over `full_scale` d above the
/// plate. Periodic sides wrap the grains' footprints.
pub fn height_map(sys: &Bed, ppd: f64, full_scale: f64) -> Frame {
    // The map is a maximum over grains: the memory order does not matter.
    height_map_of(&sys.x, &sys.r, &view_of(sys), ppd, full_scale)
}

/// The map of `sys` the estimate asks for ([`height_map`] or [`column_map_of`]).
pub fn map(sys: &Bed, estimate: HeightEstimate, ppd: f64, full_scale: f64) -> Frame {
    match estimate {
        HeightEstimate::Top => height_map(sys, ppd, full_scale),
        // A sum: in grain-id order, so that no memory order shows in the frames.
        HeightEstimate::Column => column_map_of(
            &sys.positions(),
            &sys.radii(),
            &view_of(sys),
            ppd,
            full_scale,
        ),
    }
}

/// The map the estimate asks for of grains at `x` with radii `r` (in grain-id order: a
/// column map is a sum) seen in `view` — the same as [`map`] of a bed in that state.
pub fn map_of(
    x: &[[f64; 3]],
    r: &[f64],
    view: &View,
    estimate: HeightEstimate,
    ppd: f64,
    full_scale: f64,
) -> Frame {
    match estimate {
        HeightEstimate::Top => height_map_of(x, r, view, ppd, full_scale),
        HeightEstimate::Column => column_map_of(x, r, view, ppd, full_scale),
    }
}

/// The box and plate of `sys`.
fn view_of(sys: &Bed) -> View {
    let p = &sys.params;
    View {
        lx: p.lx,
        ly: p.ly,
        periodic: p.sides == super::Sides::Periodic,
        z_ref: sys.plate_z(),
    }
}

/// The box a height map looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Box side in x (d), from x = 0.
    pub lx: f64,
    /// Box side in y (d), from y = 0.
    pub ly: f64,
    /// Wrap footprints across the sides.
    pub periodic: bool,
    /// Height zero (the plate), d.
    pub z_ref: f64,
}

/// Height map of grains at `x` with radii `r` (any source: the DEM, a LAMMPS dump).
pub fn height_map_of(x: &[[f64; 3]], r: &[f64], view: &View, ppd: f64, full_scale: f64) -> Frame {
    paint(x, r, view, ppd, full_scale, |h, top, _| *h = h.max(top))
}

/// Column (solid-thickness) map of grains at `x` with radii `r`, summed in the order
/// given.
pub fn column_map_of(x: &[[f64; 3]], r: &[f64], view: &View, ppd: f64, full_scale: f64) -> Frame {
    paint(x, r, view, ppd, full_scale, |h, _, chord| *h += chord)
}

/// Visit every pixel centre under every grain's footprint with the grain's top surface
/// there (above the plate) and its chord 2 √(r² − ρ²); `add` folds them into the pixel.
fn paint(
    x: &[[f64; 3]],
    r: &[f64],
    view: &View,
    ppd: f64,
    full_scale: f64,
    add: impl Fn(&mut f64, f64, f64),
) -> Frame {
    let width = ((view.lx * ppd).round() as usize).max(1);
    let height = ((view.ly * ppd).round() as usize).max(1);
    let (sx, sy) = (view.lx / width as f64, view.ly / height as f64);
    let (zp, periodic) = (view.z_ref, view.periodic);
    let mut h = vec![0.0f64; width * height];
    for (x, &r) in x.iter().zip(r) {
        let c0 = ((x[0] - r) / sx).floor() as i64;
        let c1 = ((x[0] + r) / sx).ceil() as i64;
        let r0 = ((x[1] - r) / sy).floor() as i64;
        let r1 = ((x[1] + r) / sy).ceil() as i64;
        for row in r0..=r1 {
            for col in c0..=c1 {
                let (cx, cy) = ((col as f64 + 0.5) * sx, (row as f64 + 0.5) * sy);
                let rho2 = (cx - x[0]).powi(2) + (cy - x[1]).powi(2);
                if rho2 >= r * r {
                    continue;
                }
                let (cc, rr) = if periodic {
                    (
                        col.rem_euclid(width as i64) as usize,
                        row.rem_euclid(height as i64) as usize,
                    )
                } else if col < 0 || row < 0 || col >= width as i64 || row >= height as i64 {
                    continue;
                } else {
                    (col as usize, row as usize)
                };
                let half = (r * r - rho2).sqrt();
                add(&mut h[rr * width + cc], x[2] + half - zp, 2.0 * half);
            }
        }
    }
    Frame {
        width,
        height,
        pixels: h
            .into_iter()
            .map(|v| (v / full_scale).clamp(0.0, 1.0))
            .collect(),
    }
}

/// Structure factor S(k) = |FFT(h − ⟨h⟩)|² / N_px averaged over frames, fftshifted (k = 0
/// at the centre), row-major, same size as the frames.
pub fn structure_factor(frames: &[Frame]) -> Vec<f64> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    let (w, h) = (first.width, first.height);
    let mut s = vec![0.0; w * h];
    for f in frames {
        let mean = f.pixels.iter().sum::<f64>() / f.pixels.len() as f64;
        let mut buf: Vec<Complex64> = f
            .pixels
            .iter()
            .map(|&v| Complex64::new(v - mean, 0.0))
            .collect();
        crate::fft::fft_nd(&mut buf, &[h, w], rustfft::FftDirection::Forward);
        for r in 0..h {
            for c in 0..w {
                let (rs, cs) = ((r + h / 2) % h, (c + w / 2) % w);
                s[rs * w + cs] += buf[r * w + c].norm_sqr() / (w * h * frames.len()) as f64;
            }
        }
    }
    s
}

/// The dominant pattern wavelength (in d) of a fftshifted structure factor of a box of
/// side `lx` × `ly` d: the S-weighted mean |k| over the azimuthal-average peak ring
/// (half-maximum), λ = 2π/|k|. Returns (λ, |k| in 1/d).
pub fn wavelength(s: &[f64], width: usize, height: usize, lx: f64, ly: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let dk = 2.0 * PI / lx.max(ly);
    let kmag = |r: usize, c: usize| {
        let kx = (c as f64 - (width / 2) as f64) * 2.0 * PI / lx;
        let ky = (r as f64 - (height / 2) as f64) * 2.0 * PI / ly;
        (kx * kx + ky * ky).sqrt()
    };
    let nb = width.max(height);
    let mut ring = vec![(0.0f64, 0usize); nb];
    for r in 0..height {
        for c in 0..width {
            let b = (kmag(r, c) / dk).round() as usize;
            if b > 0 && b < nb {
                ring[b].0 += s[r * width + c];
                ring[b].1 += 1;
            }
        }
    }
    let avg: Vec<f64> = ring
        .iter()
        .map(|&(v, k)| if k > 0 { v / k as f64 } else { 0.0 })
        .collect();
    let (bpk, &peak) = avg
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap_or((1, &0.0));
    let (mut lo, mut hi) = (bpk, bpk);
    while lo > 1 && avg[lo - 1] >= 0.5 * peak {
        lo -= 1;
    }
    while hi + 1 < nb && avg[hi + 1] >= 0.5 * peak {
        hi += 1;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for r in 0..height {
        for c in 0..width {
            let k = kmag(r, c);
            let b = (k / dk).round() as usize;
            if (lo..=hi).contains(&b) {
                num += k * s[r * width + c];
                den += s[r * width + c];
            }
        }
    }
    let k = if den > 0.0 { num / den } else { f64::NAN };
    (2.0 * PI / k, k)
}
