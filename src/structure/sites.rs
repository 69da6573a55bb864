//! ξ from the site positions, with no image: the ring profile C(r) that
//! [`super::correlation_length`] measures on a noise-free render of the sites
//! ([`crate::imaging::render::render_frame`]), from the pattern's structure factor and the
//! blob's form factor.
//!
//! A render is I(x) = b + F(x) on the pixels x of a W x W frame, F = Σ_i P(x − p_i): P
//! the pixel-integrated Gaussian blob of width σ px (unit mass), p_i the blob centres in
//! px (pixel centres at integers). The image route's correlation is the zero-padded
//! autocorrelation of F − μ on the frame (μ the frame's mean of F), whose transform is
//!
//! Ĉ(k) = |F̂(k) − μ Ŵ₁(k)|²,   F̂(k) = P̂(k) Σ_i e^{−ik·p_i},   P̂(k) = e^{−σ²k²/2} sinc(kx/2) sinc(ky/2),
//!
//! Ŵ₁ the transform of the frame's indicator: the structure factor of the sites times
//! the blob's form factor, less the mean. Here Σ_i e^{−ik·p_i} comes from the sites
//! deposited on a P x P grid (P ≥ W + W/2 + the blob's reach, so lags up to W/2 do not
//! wrap) with the cubic B-spline β₃ and divided by its transform sinc⁴(k/2) per axis; the
//! aliases the deposit makes are of order P̂(π) = e^{−σ²π²/2} (3e-6 at σ = 0.2 a, 8 px per
//! a). C(Δ) is the inverse transform, its ring averages over {Δ : round |Δ| = r} the
//! profile, normalised by C(0), and ξ follows by the image route's own envelope fit
//! ([`super::xi_from_profile`]). A periodic lattice's centres are wrapped into the frame.
//!
//! What the route leaves out of the image (the twin test in tests/structure.rs bounds
//! it): the render clips a blob at the frame's edges (or, periodic, wraps its tail to
//! the other side), here the tail stays beyond the edge; the render clamps intensities
//! above 1 (blobs piled onto each other in a melted lattice), here nothing is clamped; the
//! render draws a periodic site's copies one box to either side only, so a site displaced
//! by more than a box (a run that blew up) is lost from its image, here it is wrapped in.

use super::{xi_from_profile, CorrelationLength};
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// The frame the sites would be rendered into, its transforms planned and its tables
/// (multipliers, window transform, ring of every lag) built once for a whole trajectory.
pub struct SiteFrame {
    /// Frame side W, px.
    pub pixels: usize,
    /// Pixels per lattice constant.
    pub a_px: f64,
    /// Blob width σ, px.
    pub sigma: f64,
    /// A periodic lattice: its centres are wrapped into the frame.
    pub periodic: bool,
    /// The transform side P.
    grid: usize,
    rmax: usize,
    /// P̂/β̂₃ along one axis, for the signed frequency of every index.
    multiplier: Vec<f64>,
    /// Ŵ₁ along one axis.
    window: Vec<Complex64>,
    /// Ring of the lag (dx, dy), dx in −rmax ..= rmax, dy in 0 ..= rmax (C is even: the
    /// rows dy < 0 are those mirrored), row-major (u32::MAX: none).
    ring: Vec<u32>,
    /// Lags of each ring over the whole (2 rmax + 1)² window.
    count: Vec<f64>,
    rows_forward: Arc<dyn RealToComplex<f64>>,
    rows_inverse: Arc<dyn ComplexToReal<f64>>,
    columns_forward: Arc<dyn Fft<f64>>,
    columns_inverse: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for SiteFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SiteFrame")
            .field("pixels", &self.pixels)
            .field("a_px", &self.a_px)
            .field("sigma", &self.sigma)
            .field("periodic", &self.periodic)
            .field("grid", &self.grid)
            .finish()
    }
}

impl SiteFrame {
    /// The frame of an n x n lattice drawn at `a_px` px per lattice constant with blobs of
    /// width `blob` lattice constants (the camera's σ), periodic or open.
    pub fn new(n: usize, a_px: usize, blob: f64, periodic: bool) -> SiteFrame {
        let pixels = n * a_px;
        let sigma = blob * a_px as f64;
        let rmax = pixels / 2;
        // Lags up to rmax must not meet the cyclic image of a field that reaches the
        // blob's tails (and the spline's two nodes) beyond either edge.
        let reach = (5.0 * sigma).ceil() as usize + 3;
        let grid = smooth_size(pixels + rmax + 2 * reach + 1);
        let tau = std::f64::consts::TAU;
        let multiplier = (0..grid)
            .map(|f| {
                let k = tau * signed(f, grid) as f64 / grid as f64;
                let s = sinc(0.5 * k);
                (-0.5 * sigma * sigma * k * k).exp() / (s * s * s)
            })
            .collect();
        let window = (0..grid)
            .map(|f| {
                let theta = tau * f as f64 / grid as f64;
                let w = pixels as f64;
                if f == 0 {
                    Complex64::new(w, 0.0)
                } else {
                    Complex64::from_polar(
                        (0.5 * w * theta).sin() / (0.5 * theta).sin(),
                        -0.5 * (w - 1.0) * theta,
                    )
                }
            })
            .collect();
        let side = 2 * rmax + 1;
        let mut ring = vec![u32::MAX; side * (rmax + 1)];
        let mut count = vec![0.0; rmax + 1];
        for (dy, row) in ring.chunks_mut(side).enumerate() {
            let mirrored = if dy == 0 { 1.0 } else { 2.0 };
            for (ix, slot) in row.iter_mut().enumerate() {
                let dx = ix as f64 - rmax as f64;
                let r = (dx * dx + (dy * dy) as f64).sqrt().round() as usize;
                if r <= rmax {
                    *slot = r as u32;
                    count[r] += mirrored;
                }
            }
        }
        let mut real = RealFftPlanner::<f64>::new();
        let mut complex = FftPlanner::<f64>::new();
        SiteFrame {
            pixels,
            a_px: a_px as f64,
            sigma,
            periodic,
            grid,
            rmax,
            multiplier,
            window,
            ring,
            count,
            rows_forward: real.plan_fft_forward(grid),
            rows_inverse: real.plan_fft_inverse(grid),
            columns_forward: complex.plan_fft_forward(grid),
            columns_inverse: complex.plan_fft_inverse(grid),
        }
    }

    /// ξ of the blobs centred at `centres` (px, pixel centres at integers, as
    /// [`crate::imaging::render::positions`] gives them).
    pub fn correlation_length(&self, centres: &[(f64, f64)]) -> CorrelationLength {
        xi_from_profile(self.profile(centres), self.a_px)
    }

    /// The normalised ring profile C(r), r = 0 ..= W/2 px.
    pub fn profile(&self, centres: &[(f64, f64)]) -> Vec<f64> {
        let p = self.grid;
        let half = p / 2 + 1;
        let w = self.pixels as f64;
        // The deposit, and the blobs' mass inside the frame (the frame's mean of F).
        let mut field = vec![0.0; p * p];
        let mut rows = vec![false; p];
        let mut mass = 0.0;
        let s2 = std::f64::consts::SQRT_2 * self.sigma;
        let inside = |c: f64| {
            0.5 * (crate::imaging::render::erf((w - 0.5 - c) / s2)
                - crate::imaging::render::erf((-0.5 - c) / s2))
        };
        for &(x, y) in centres {
            let (x, y) = if self.periodic {
                (wrap(x, w), wrap(y, w))
            } else {
                (x, y)
            };
            let share = if x.is_finite() && y.is_finite() {
                inside(x) * inside(y)
            } else {
                0.0
            };
            if share < 1e-6 {
                continue; // a blob outside the frame draws nothing in it
            }
            mass += share;
            let (bx, wx) = spline(x);
            let (by, wy) = spline(y);
            for (j, wyj) in wy.iter().enumerate() {
                let r = (by + j as isize).rem_euclid(p as isize) as usize;
                rows[r] = true;
                let row = &mut field[r * p..(r + 1) * p];
                for (i, wxi) in wx.iter().enumerate() {
                    row[(bx + i as isize).rem_euclid(p as isize) as usize] += wyj * wxi;
                }
            }
        }
        if mass == 0.0 {
            // No blob in the frame: the image is flat, its correlation zero everywhere.
            return vec![0.0; self.rmax + 1];
        }
        let mu = mass / (w * w);
        // Rows to the half spectrum, transposed: spec[fx * p + y].
        let mut spec = vec![Complex64::new(0.0, 0.0); half * p];
        let mut line = vec![Complex64::new(0.0, 0.0); half];
        let mut scratch = self.rows_forward.make_scratch_vec();
        for y in (0..p).filter(|&y| rows[y]) {
            // Lengths are the planned ones: the transform cannot fail.
            let _ = self.rows_forward.process_with_scratch(
                &mut field[y * p..(y + 1) * p],
                &mut line,
                &mut scratch,
            );
            for (fx, v) in line.iter().enumerate() {
                spec[fx * p + y] = *v;
            }
        }
        let mut column_scratch =
            vec![Complex64::new(0.0, 0.0); self.columns_forward.get_inplace_scratch_len()];
        for (fx, col) in spec.chunks_mut(p).enumerate() {
            self.columns_forward
                .process_with_scratch(col, &mut column_scratch);
            let (mx, wx) = (self.multiplier[fx], self.window[fx]);
            for (fy, v) in col.iter_mut().enumerate() {
                let f = *v * (mx * self.multiplier[fy]) - mu * wx * self.window[fy];
                *v = Complex64::new(f.norm_sqr(), 0.0);
            }
            self.columns_inverse
                .process_with_scratch(col, &mut column_scratch);
        }
        // Back along the rows, only those of lags 0 ≤ dy ≤ rmax (C is even, C(−Δ) = C(Δ):
        // the rows dy > 0 count for their mirror images too); then the rings.
        let rmax = self.rmax;
        let side = 2 * rmax + 1;
        let mut sum = vec![0.0; rmax + 1];
        let mut out = vec![0.0; p];
        let mut inverse_scratch = self.rows_inverse.make_scratch_vec();
        for (dy, rings) in self.ring.chunks(side).enumerate() {
            for (fx, v) in line.iter_mut().enumerate() {
                *v = spec[fx * p + dy];
            }
            line[0].im = 0.0;
            line[half - 1].im = 0.0;
            let _ =
                self.rows_inverse
                    .process_with_scratch(&mut line, &mut out, &mut inverse_scratch);
            let weight = if dy == 0 { 1.0 } else { 2.0 };
            for (ix, &r) in rings.iter().enumerate() {
                if r != u32::MAX {
                    let x = (ix as isize - rmax as isize).rem_euclid(p as isize) as usize;
                    sum[r as usize] += weight * out[x];
                }
            }
        }
        let c0 = sum[0];
        sum.iter()
            .zip(&self.count)
            .map(|(s, c)| s / c / c0.max(f64::MIN_POSITIVE))
            .collect()
    }
}

/// The first node and the four weights of the cubic B-spline β₃ centred at `x`.
fn spline(x: f64) -> (isize, [f64; 4]) {
    let f = x.floor();
    let t = x - f;
    let u = 1.0 - t;
    (
        f as isize - 1,
        [
            u * u * u / 6.0,
            (4.0 - 6.0 * t * t + 3.0 * t * t * t) / 6.0,
            (4.0 - 6.0 * u * u + 3.0 * u * u * u) / 6.0,
            t * t * t / 6.0,
        ],
    )
}

/// sin x / x.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0
    } else {
        x.sin() / x
    }
}

/// The signed frequency of DFT index f of a length-n transform.
fn signed(f: usize, n: usize) -> isize {
    if f <= n / 2 {
        f as isize
    } else {
        f as isize - n as isize
    }
}

/// The smallest 2^a 3^b 5^c at least `n` (sizes the FFTs handle fastest).
fn smooth_size(n: usize) -> usize {
    (n.max(1)..)
        .find(|&m| {
            let mut m = m;
            for q in [2, 3, 5] {
                while m % q == 0 {
                    m /= q;
                }
            }
            m == 1
        })
        .unwrap_or(n)
}

/// p brought into [−½, W − ½), the span of a W-pixel frame.
fn wrap(p: f64, w: f64) -> f64 {
    (p + 0.5).rem_euclid(w) - 0.5
}
