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

mod bonds;
pub mod sites;

pub use bonds::psi4;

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
    crate::fft::fft2(&mut data, ph, pw, FftDirection::Forward);
    for z in &mut data {
        *z = Complex64::new(z.norm_sqr(), 0.0);
    }
    crate::fft::fft2(&mut data, ph, pw, FftDirection::Inverse);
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
    xi_from_profile(profile, a_px)
}

/// ξ from a ring profile C(r), r = 0, 1, ..., rmax px (normalised, C(0) = 1) of an image
/// whose lattice constant is `a_px` px: the envelope fit of the module's method, shared by
/// the image route ([`correlation_length`]) and the site route ([`sites`]).
pub fn xi_from_profile(profile: Vec<f64>, a_px: f64) -> CorrelationLength {
    let rmax = profile.len().saturating_sub(1);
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

/// A measured ξ at or above this fraction of a perfect lattice's of the same size and
/// boundary ([`perfect_xi`]) is set by the box, not by the lattice's order: flagged
/// `box_limited`. A perfect lattice's ξ is about 0.29 n a (the window's own decay); a
/// lattice at γ_M ≈ 0.1 gives 0.8–1.6 a at any n, below 0.75 of the cap from n ≈ 8 on, so
/// a 4 x 4 box (cap 0.92 a) measures the box, not the order, until the lattice is far gone.
pub const BOX_CAP_FRACTION: f64 = 0.75;

/// ξ (units of a) of the perfect n x n lattice (periodic or open), measured as the series
/// measure it ([`SeriesProbe`], the site route): the largest ξ a box of that size and
/// boundary can show.
pub fn perfect_xi(n: usize, periodic: bool) -> f64 {
    let cam = series_camera(n);
    let frame = sites::SiteFrame::<f32>::new(n, series_px_per_a(n), cam.blob, periodic);
    let lattice = crate::lattice::Lattice::geometry(n, 1.0, crate::lattice::Boundary::Free);
    let rest = vec![0.0; 2 * n * n];
    let centres = crate::imaging::render::site_pixels(&lattice.sites(), 1.0, n, &rest, cam.pixels);
    frame.correlation_length(&centres).xi
}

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

/// How `simulate` measures ξ of a trajectory (scene key `run.structure`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Route {
    /// From the site positions ([`sites`]): the structure factor times the blob's form
    /// factor — the correlation a noise-free render would give, no image (the default).
    #[default]
    Sites,
    /// From the rendered image ([`correlation_length`] of
    /// [`crate::imaging::render::render_frame`]): the slow, literal route.
    Image,
}

/// The noise-free camera ξ(t) of a trajectory is measured with: [`series_px_per_a`] px
/// per lattice constant, the default blob.
pub fn series_camera(n: usize) -> crate::imaging::render::Camera {
    crate::imaging::render::Camera {
        pixels: series_px_per_a(n) * n,
        noise: 0.0,
        ..Default::default()
    }
}

/// How one sample of a lattice is measured for its ξ(t), Ψ₄(t) series: ξ of the
/// noise-free image of [`series_camera`] (by `route`: from the sites, or from the
/// rendered frame), Ψ₄ from the site positions. Built once per lattice (the site route's
/// transforms planned, its tables made); a sample's point depends on the sample alone,
/// so points measured while a run goes ([`crate::jobs::simulate()`]) and after it
/// ([`trajectory_series`]) are the same to the bit.
#[derive(Debug)]
pub struct SeriesProbe {
    sites: Vec<[f64; 2]>,
    spacing: f64,
    size: usize,
    periodic: bool,
    cam: crate::imaging::render::Camera,
    px_per_a: usize,
    frame: Option<sites::SiteFrame>,
    /// ξ of the perfect lattice of this size and boundary ([`perfect_xi`]).
    cap: f64,
}

impl SeriesProbe {
    /// The probe of an n x n lattice (`size`) with equilibrium `sites` and lattice
    /// constant `spacing`.
    pub fn new(
        size: usize,
        spacing: f64,
        boundary: crate::lattice::Boundary,
        sites: Vec<[f64; 2]>,
        route: Route,
    ) -> SeriesProbe {
        let px_per_a = series_px_per_a(size);
        let cam = series_camera(size);
        let periodic = boundary == crate::lattice::Boundary::Periodic;
        let frame = (route == Route::Sites)
            .then(|| sites::SiteFrame::new(size, px_per_a, cam.blob, periodic));
        SeriesProbe {
            sites,
            spacing,
            size,
            periodic,
            cam,
            px_per_a,
            frame,
            cap: perfect_xi(size, periodic),
        }
    }

    /// The probe of `traj`'s lattice.
    pub fn of(traj: &crate::trajectory::Trajectory, route: Route) -> SeriesProbe {
        SeriesProbe::new(
            traj.size,
            traj.spacing,
            traj.boundary,
            traj.sites.clone(),
            route,
        )
    }

    /// ξ and Ψ₄ of sample `k` at `time` (s), its displacements `u` (units of a,
    /// interleaved x, y per site).
    pub fn point(&self, k: usize, time: f64, u: &[f64]) -> StructurePoint {
        use crate::imaging::render;
        let centres = render::site_pixels(&self.sites, self.spacing, self.size, u, self.cam.pixels);
        let xi = match &self.frame {
            Some(f) => f.correlation_length(&centres),
            None => correlation_length(
                &render::render_centres(&centres, self.size, self.periodic, k, &self.cam),
                self.px_per_a as f64,
            ),
        };
        let pts: Vec<[f64; 2]> = self
            .sites
            .iter()
            .enumerate()
            .map(|(i, r)| {
                [
                    r[0] / self.spacing + u[2 * i],
                    r[1] / self.spacing + u[2 * i + 1],
                ]
            })
            .collect();
        StructurePoint {
            time,
            xi: xi.xi,
            box_limited: xi.box_limited || xi.xi >= BOX_CAP_FRACTION * self.cap,
            psi4: psi4(&pts, 1.0, self.periodic.then_some(self.size as f64)),
        }
    }
}

/// ξ(t) and Ψ₄(t) of a trajectory at up to `max_points` samples ([`stride`]), each
/// measured by [`SeriesProbe::point`], in parallel.
pub fn trajectory_series(
    traj: &crate::trajectory::Trajectory,
    max_points: usize,
    route: Route,
) -> Vec<StructurePoint> {
    use rayon::prelude::*;
    let probe = SeriesProbe::of(traj, route);
    stride(traj.samples(), max_points)
        .into_par_iter()
        .map(|k| probe.point(k, traj.time(k), traj.sample(k)))
        .collect()
}

/// ξ(t) (units of a) and Ψ₄(t) of an image stack at up to `max_points` frames: ξ from
/// the frames, Ψ₄ from each frame's peak positions (px), in a box periodic with side
/// `period_px` when given (a periodic pattern: its edge peaks have their neighbours
/// across the side) or open; frame k is at time k / sample_hz. ξ is flagged box-limited
/// at or above [`BOX_CAP_FRACTION`] of the perfect lattice's of the frames' size in
/// lattice constants (the frame side over `a_px`, rounded).
pub fn frames_series(
    frames: &[Frame],
    peaks: &[Vec<[f64; 2]>],
    a_px: f64,
    sample_hz: f64,
    max_points: usize,
    period_px: Option<f64>,
) -> Vec<StructurePoint> {
    use rayon::prelude::*;
    let side = frames.first().map_or(0, |f| f.width.min(f.height));
    let n = ((side as f64 / a_px).round() as usize).max(2);
    let cap = perfect_xi(n, period_px.is_some());
    stride(frames.len(), max_points)
        .into_par_iter()
        .map(|k| {
            let xi = correlation_length(&frames[k], a_px);
            StructurePoint {
                time: k as f64 / sample_hz,
                xi: xi.xi,
                box_limited: xi.box_limited || xi.xi >= BOX_CAP_FRACTION * cap,
                psi4: peaks.get(k).map_or(0.0, |p| psi4(p, a_px, period_px)),
            }
        })
        .collect()
}
