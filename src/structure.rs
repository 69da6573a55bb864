//! Order of the pattern: the correlation length ξ of its image and the square
//! bond-orientational order ψ₄ of its peaks — time series for a Trajectory or an image
//! stack (the paper's Fig. 5 inset: ξ falls from about 5a to 2a on melting).
//!
//! **ξ** (the paper's method): the 2D autocorrelation of the mean-subtracted image by
//! FFT, zero-padded so it does not wrap, C(Δ) = Σ_x I(x) I(x + Δ) / Σ_x I(x)², its
//! azimuthal average C(r) in 1-px rings, the envelope of |C(r)| (its local maxima — the
//! lattice shells), and ξ from a least-squares fit ln|C| = c − r/ξ to the envelope
//! points above 0.02 (at least three; with fewer, ξ is where C(r) first drops below
//! 1/e); in units of a. A perfect lattice's envelope decays only through the
//! finite window (C ∝ (1 − Δx/W)(1 − Δy/H)), so its ξ is of the order of the box; when
//! the fitted slope is not negative, ξ is reported as the box size and flagged.
//!
//! **ψ₄**: for every peak, ψ₄ = ¼ Σ_{4 nearest} e^{4iθ}, θ the bond angles; the order
//! parameter is Ψ₄ = |⟨ψ₄⟩| (1 for a square lattice, ≈ 0 for a liquid).

use crate::imaging::Frame;
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;

/// A correlation-length measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrelationLength {
    /// ξ in units of a.
    pub xi: f64,
    /// The fit found no decay: ξ is the box size (lower bound).
    pub box_limited: bool,
    /// The azimuthal average C(r), r = 0, 1, 2, ... px.
    pub profile: Vec<f64>,
}

/// ξ of one image whose lattice constant is `a_px` pixels.
pub fn correlation_length(frame: &Frame, a_px: f64) -> CorrelationLength {
    let (w, h) = (frame.width, frame.height);
    let (pw, ph) = (2 * w, 2 * h);
    let mean = frame.pixels.iter().sum::<f64>() / frame.pixels.len().max(1) as f64;
    let mut data = vec![Complex64::new(0.0, 0.0); pw * ph];
    for r in 0..h {
        for c in 0..w {
            data[r * pw + c].re = frame.at(r, c) - mean;
        }
    }
    crate::spectral::fft2(&mut data, ph, pw, FftDirection::Forward);
    for z in &mut data {
        *z = Complex64::new(z.norm_sqr(), 0.0);
    }
    crate::spectral::fft2(&mut data, ph, pw, FftDirection::Inverse);
    let c0 = data[0].re;
    let rmax = w.min(h) / 2;
    let mut sum = vec![0.0; rmax + 1];
    let mut count = vec![0usize; rmax + 1];
    for dy in -(rmax as isize)..=rmax as isize {
        for dx in -(rmax as isize)..=rmax as isize {
            let r = ((dx * dx + dy * dy) as f64).sqrt().round() as usize;
            if r > rmax {
                continue;
            }
            let (ix, iy) = (
                dx.rem_euclid(pw as isize) as usize,
                dy.rem_euclid(ph as isize) as usize,
            );
            sum[r] += data[iy * pw + ix].re / c0.max(f64::MIN_POSITIVE);
            count[r] += 1;
        }
    }
    let profile: Vec<f64> = sum
        .iter()
        .zip(&count)
        .map(|(s, &n)| if n > 0 { s / n as f64 } else { 0.0 })
        .collect();
    let envelope: Vec<(f64, f64)> = (1..profile.len().saturating_sub(1))
        .filter(|&r| {
            profile[r].abs() >= profile[r - 1].abs()
                && profile[r].abs() >= profile[r + 1].abs()
                && profile[r].abs() > 0.02
        })
        .filter(|&r| r as f64 >= 0.5 * a_px)
        .map(|r| (r as f64, profile[r].abs().ln()))
        .collect();
    let box_a = rmax as f64 / a_px;
    if envelope.len() < 3 {
        // Fewer than three shells above the floor: the correlation dies within a shell or
        // two, and ξ is where C(r) first falls below 1/e.
        let first = profile
            .iter()
            .position(|c| c.abs() < (-1.0f64).exp())
            .unwrap_or(rmax);
        return CorrelationLength {
            xi: first as f64 / a_px,
            box_limited: false,
            profile,
        };
    }
    let n = envelope.len() as f64;
    let (mx, my) = (
        envelope.iter().map(|p| p.0).sum::<f64>() / n,
        envelope.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = envelope
        .iter()
        .map(|p| (p.0 - mx) * (p.1 - my))
        .sum::<f64>()
        / envelope
            .iter()
            .map(|p| (p.0 - mx).powi(2))
            .sum::<f64>()
            .max(f64::MIN_POSITIVE);
    if slope >= 0.0 || -1.0 / slope / a_px > box_a {
        return CorrelationLength {
            xi: box_a,
            box_limited: true,
            profile,
        };
    }
    CorrelationLength {
        xi: -1.0 / slope / a_px,
        box_limited: false,
        profile,
    }
}

/// Ψ₄ = |⟨ψ₄⟩| of a set of points (any length unit); `period` wraps distances for a
/// periodic box of that side (None: open).
pub fn psi4(points: &[[f64; 2]], spacing: f64, period: Option<f64>) -> f64 {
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

/// ξ (units of a) and Ψ₄ at sample times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructurePoint {
    /// Time in s.
    pub time: f64,
    /// Correlation length in a.
    pub xi: f64,
    /// Whether ξ is box-limited.
    pub box_limited: bool,
    /// Ψ₄.
    pub psi4: f64,
}

/// Samples of a trajectory at which `simulate` writes ξ(t) and Ψ₄(t) (structure.csv).
pub const SERIES_POINTS: usize = 200;

/// Pixels per lattice constant of the frames ξ(t) is measured on (8, fewer past 64 sites
/// per side so a frame stays ≤ 512 px, at least 4).
pub fn series_px_per_a(n: usize) -> usize {
    (512 / n.max(1)).clamp(4, 8)
}

/// Evenly spaced sample indices, at most `max` of them, always including the first and last.
pub fn stride(samples: usize, max: usize) -> Vec<usize> {
    if samples == 0 {
        return Vec::new();
    }
    let m = max.clamp(2, samples.max(2));
    let mut v: Vec<usize> = (0..m)
        .map(|i| (i * (samples - 1)) / (m - 1).max(1))
        .collect();
    v.dedup();
    v
}

/// ξ(t) and Ψ₄(t) of a trajectory at up to `max_points` samples: ξ from a rendered image
/// (8 px per lattice constant, noise-free), Ψ₄ from the site positions.
pub fn trajectory_series(
    traj: &crate::trajectory::Trajectory,
    max_points: usize,
) -> Vec<StructurePoint> {
    use rayon::prelude::*;
    let px_per_a = series_px_per_a(traj.size);
    let cam = crate::imaging::render::Camera {
        pixels: px_per_a * traj.size,
        noise: 0.0,
        ..Default::default()
    };
    let period = (traj.boundary == crate::lattice::Boundary::Periodic).then_some(traj.size as f64);
    stride(traj.samples(), max_points)
        .into_par_iter()
        .map(|k| {
            let frame = crate::imaging::render::render_frame(traj, k, &cam);
            let xi = correlation_length(&frame, px_per_a as f64);
            let u = traj.sample(k);
            let pts: Vec<[f64; 2]> = traj
                .sites
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    [
                        r[0] / traj.spacing + u[2 * i],
                        r[1] / traj.spacing + u[2 * i + 1],
                    ]
                })
                .collect();
            StructurePoint {
                time: traj.time(k),
                xi: xi.xi,
                box_limited: xi.box_limited,
                psi4: psi4(&pts, 1.0, period),
            }
        })
        .collect()
}

/// ξ(t) (units of a) and Ψ₄(t) of an image stack at up to `max_points` frames: ξ from
/// the frames, Ψ₄ from each frame's peak positions (px), in a box periodic with side
/// `period_px` when given (a periodic pattern: its edge peaks have their neighbours
/// across the side) or open; frame k is at time k / sample_hz.
pub fn frames_series(
    frames: &[Frame],
    peaks: &[Vec<[f64; 2]>],
    a_px: f64,
    sample_hz: f64,
    max_points: usize,
    period_px: Option<f64>,
) -> Vec<StructurePoint> {
    use rayon::prelude::*;
    stride(frames.len(), max_points)
        .into_par_iter()
        .map(|k| {
            let xi = correlation_length(&frames[k], a_px);
            StructurePoint {
                time: k as f64 / sample_hz,
                xi: xi.xi,
                box_limited: xi.box_limited,
                psi4: peaks.get(k).map_or(0.0, |p| psi4(p, a_px, period_px)),
            }
        })
        .collect()
}
