//! A synthetic camera: every site of a trajectory drawn as a Gaussian blob, integrated
//! over the pixel area, on a background, with Gaussian read noise — for round trips with
//! known truth (render → track → fit).
//!
//! Geometry: an n x n lattice fills `pixels` x `pixels` with a_px = pixels/n; site
//! (ix, iy) displaced by u (units of a) is at x_px = (ix + ½ + u_x) a_px − ½,
//! y_px = (iy + ½ + u_y) a_px − ½ (pixel centres at integers). Periodic lattices wrap.

use super::Frame;
use crate::lattice::Boundary;
use crate::trajectory::Trajectory;
use rand_distr::{Distribution, StandardNormal};

/// Camera settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Frame width and height in px.
    pub pixels: usize,
    /// Blob width σ in units of a.
    pub blob: f64,
    /// Blob peak intensity (0..1).
    pub amplitude: f64,
    /// Background level (0..1).
    pub background: f64,
    /// Read noise, rms in intensity units.
    pub noise: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Default for Camera {
    fn default() -> Camera {
        Camera {
            pixels: 256,
            blob: 0.2,
            amplitude: 0.7,
            background: 0.1,
            noise: 0.01,
            seed: 0,
        }
    }
}

/// The first `count` samples of `traj` as frames ([`render_frame`] each, in parallel;
/// the frames do not depend on the thread count).
pub fn render_frames(traj: &Trajectory, count: usize, camera: &Camera) -> Vec<Frame> {
    use rayon::prelude::*;
    (0..count.min(traj.samples()))
        .into_par_iter()
        .map(|k| render_frame(traj, k, camera))
        .collect()
}

/// erf(x) to 1.2e-7 (Numerical Recipes' erfc Chebyshev fit).
pub fn erf(x: f64) -> f64 {
    let z = x.abs();
    if z > 9.0 {
        // erfc < e^{−81}, far below half an ulp of 1: the fit's own 1 − erfc is ±1
        // exactly, without the exponential's slow underflow path.
        return if x > 0.0 { 1.0 } else { -1.0 };
    }
    erf_fit(x)
}

/// [`erf`]'s fit itself, for every x.
fn erf_fit(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398
                                + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 {
        1.0 - erfc
    } else {
        erfc - 1.0
    }
}

/// Pixel position (x, y) of every site in sample k.
pub fn positions(traj: &Trajectory, k: usize, pixels: usize) -> Vec<(f64, f64)> {
    site_pixels(&traj.sites, traj.spacing, traj.size, traj.sample(k), pixels)
}

/// Pixel position (x, y) of every site of an n x n lattice (equilibrium `sites`, lattice
/// constant `spacing`) displaced by `u` (units of a, interleaved), in a frame of
/// `pixels` px: the module's geometry.
pub fn site_pixels(
    sites: &[[f64; 2]],
    spacing: f64,
    n: usize,
    u: &[f64],
    pixels: usize,
) -> Vec<(f64, f64)> {
    let a_px = pixels as f64 / n as f64;
    sites
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (x, y) = (
                r[0] / spacing + 0.5 + u[2 * i],
                r[1] / spacing + 0.5 + u[2 * i + 1],
            );
            (x * a_px - 0.5, y * a_px - 0.5)
        })
        .collect()
}

/// Draw sample k of `traj`.
pub fn render_frame(traj: &Trajectory, k: usize, cam: &Camera) -> Frame {
    let centres = positions(traj, k, cam.pixels);
    render_centres(
        &centres,
        traj.size,
        traj.boundary == Boundary::Periodic,
        k,
        cam,
    )
}

/// Draw the blobs at `centres` (px, [`site_pixels`]) of an n x n lattice, wrapped when
/// `periodic`; `k` (the sample) seeds the read noise.
pub fn render_centres(
    centres: &[(f64, f64)],
    lattice_n: usize,
    periodic: bool,
    k: usize,
    cam: &Camera,
) -> Frame {
    let n = cam.pixels;
    let a_px = n as f64 / lattice_n as f64;
    let sigma = cam.blob * a_px;
    let reach = (4.0 * sigma).ceil() as isize + 1;
    let mut img = vec![cam.background; n * n];
    let norm = 2.0 * std::f64::consts::PI * sigma * sigma; // so a centred blob peaks near `amplitude`
    let edge = |p: f64, c: f64| {
        0.5 * (erf((c + 0.5 - p) / (std::f64::consts::SQRT_2 * sigma))
            - erf((c - 0.5 - p) / (std::f64::consts::SQRT_2 * sigma)))
    };
    let mut wx = Vec::with_capacity(2 * reach as usize + 1);
    for &(x, y) in centres {
        let shifts: &[f64] = if periodic {
            &[-(n as f64), 0.0, n as f64]
        } else {
            &[0.0]
        };
        for &sx in shifts {
            for &sy in shifts {
                let (px, py) = (x + sx, y + sy);
                let (cx, cy) = (px.round() as isize, py.round() as isize);
                if cx + reach < 0
                    || cy + reach < 0
                    || cx - reach >= n as isize
                    || cy - reach >= n as isize
                {
                    continue;
                }
                // The blob is separable: the column weights once per blob, not per pixel.
                let (c0, c1) = ((cx - reach).max(0), (cx + reach).min(n as isize - 1));
                wx.clear();
                wx.extend((c0..=c1).map(|c| edge(px, c as f64)));
                for r in (cy - reach).max(0)..=(cy + reach).min(n as isize - 1) {
                    let wy = edge(py, r as f64);
                    let row = &mut img[r as usize * n + c0 as usize..=r as usize * n + c1 as usize];
                    for (p, w) in row.iter_mut().zip(&wx) {
                        *p += cam.amplitude * norm * wy * w;
                    }
                }
            }
        }
    }
    let mut rng = crate::rng::rng(cam.seed ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    for v in &mut img {
        let z: f64 = StandardNormal.sample(&mut rng);
        *v = (*v + cam.noise * z).clamp(0.0, 1.0);
    }
    Frame {
        width: n,
        height: n,
        pixels: img,
    }
}

#[cfg(test)]
mod tests {
    use super::{erf, erf_fit};

    #[test]
    fn erf_beyond_nine_is_the_fits_own_value() {
        // Past |x| = 9 the fit's erfc is below e^{−81}: 1 − erfc rounds to 1 exactly, so
        // the shortcut returns the same bits as the fit, up to where the exponential
        // underflows and beyond.
        for i in 0..=4000 {
            let x = 9.0 + i as f64 * 0.01 + 1e-9;
            for x in [x, -x, 1e3 * x, -1e3 * x] {
                assert_eq!(erf(x).to_bits(), erf_fit(x).to_bits(), "x = {x}");
            }
        }
        assert_eq!(erf(f64::INFINITY), 1.0);
        assert_eq!(erf(f64::NEG_INFINITY), -1.0);
        assert!(erf(f64::NAN).is_nan());
    }
}
