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

pub mod sites;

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

/// Ψ₄ = |⟨ψ₄⟩| of a set of points (any length unit); `period` wraps distances for a
/// periodic box of that side (None: open).
///
/// Each point's bonds are its 4 nearest among the points in the 5 x 5 cells of side
/// `spacing` around its own (cell indices wrapped in a periodic box of round(side /
/// spacing) cells; a point with fewer than 4 there adds nothing, but counts in the mean),
/// e^{4iθ} = (z/|z|)⁴ of each bond z = Δx + iΔy (minimum image when periodic). Points
/// beyond 2⁴⁰ cells from the origin (a run that blew up) have no neighbours.
pub fn psi4(points: &[[f64; 2]], spacing: f64, period: Option<f64>) -> f64 {
    if points.len() < 5 {
        return 0.0;
    }
    let grid = CellGrid::new(points, spacing.max(f64::MIN_POSITIVE), period);
    let delta = |a: f64, b: f64| {
        let d = b - a;
        // Within 0.49 of a box no image is nearer (d / l rounds to ±0): no division.
        period.map_or(d, |l| {
            if d.abs() < 0.49 * l {
                d + 0.0 // as d − l · (±0): −0 becomes +0
            } else {
                d - l * round_half_away(d / l)
            }
        })
    };
    let mut total = Complex64::new(0.0, 0.0);
    let mut cells = Vec::with_capacity(25);
    for (i, &p) in points.iter().enumerate() {
        let Some(home) = grid.keys[i] else { continue };
        grid.around(home, &mut cells);
        // The 4 nearest, ties kept in the order they are met: (d², Δx, Δy).
        let mut best = [(f64::INFINITY, 0.0, 0.0); 4];
        let mut found = 0;
        for &c in &cells {
            for q in grid.members(c) {
                let (ex, ey) = (delta(p[0], q[0]), delta(p[1], q[1]));
                let d2 = ex * ex + ey * ey;
                if d2 > 0.0 && d2 < best[3].0 {
                    let mut k = 3;
                    while k > 0 && best[k - 1].0 > d2 {
                        best[k] = best[k - 1];
                        k -= 1;
                    }
                    best[k] = (d2, ex, ey);
                    found += 1;
                }
            }
        }
        if found >= 4 {
            for &(d2, ex, ey) in &best {
                // (z/|z|)⁴ from z² = (Δx² − Δy²) + 2iΔxΔy.
                let (c, s) = (ex * ex - ey * ey, 2.0 * ex * ey);
                total += Complex64::new(c * c - s * s, 2.0 * c * s) * (0.25 / (d2 * d2));
            }
        }
    }
    (total / points.len() as f64).norm()
}

/// `q.round()` (halves away from zero, the same bits) without the library call that
/// `f64::round` is on x86-64 without SSE4.1: the truncation by conversion, then the
/// fraction's correction (exact for |q| < 4e15 < 2⁵², where q − trunc q is exact).
fn round_half_away(q: f64) -> f64 {
    if q.abs() < 4.0e15 {
        let t = q as i64 as f64;
        let f = q - t;
        if f >= 0.5 {
            t + 1.0
        } else if f <= -0.5 {
            t - 1.0
        } else {
            t.copysign(q) // −0 for −½ < q ≤ −0, as f64::round
        }
    } else {
        q.round()
    }
}

/// `k.rem_euclid(c)` for a cell index at most 2 cells outside 0 .. c (one correction
/// when c ≥ 2: no integer division).
fn wrap_cell(k: i64, c: i64) -> i64 {
    if c < 2 {
        k.rem_euclid(c)
    } else if k < 0 {
        k + c
    } else if k >= c {
        k - c
    } else {
        k
    }
}

/// A cell (kx, ky) and its members' span `start..end` of [`CellGrid`]'s order.
type Slot = ((i64, i64), usize, usize);

/// Where [`CellGrid`] finds a cell's members: a dense array over the occupied cells'
/// bounding rectangle when it is not much larger than the points (a lattice, ordered or
/// melted), else an open-addressing table of the occupied cells (points scattered far).
enum Table {
    /// Cell (kx, ky) at ((kx − x0) · ny + ky − y0); an empty cell's span is empty.
    Dense {
        x0: i64,
        y0: i64,
        nx: i64,
        ny: i64,
        spans: Vec<(usize, usize)>,
    },
    Hash(Vec<Option<Slot>>),
}

/// Points binned in square cells (members in cell order), for [`psi4`]'s neighbour
/// search.
struct CellGrid {
    /// Each point's cell (None: beyond the table's reach).
    keys: Vec<Option<(i64, i64)>>,
    /// Cells per side of a periodic box.
    wrap: Option<i64>,
    table: Table,
    /// The binned points' positions in cell order (a cell's members side by side).
    members: Vec<[f64; 2]>,
}

impl CellGrid {
    fn new(points: &[[f64; 2]], cell: f64, period: Option<f64>) -> CellGrid {
        let wrap = period.map(|l| ((l / cell).round() as i64).max(1));
        const REACH: f64 = (1u64 << 40) as f64;
        let keys: Vec<Option<(i64, i64)>> = points
            .iter()
            .map(|p| {
                let (x, y) = ((p[0] / cell).floor(), (p[1] / cell).floor());
                (x.abs() < REACH && y.abs() < REACH).then(|| {
                    let k = (x as i64, y as i64);
                    wrap.map_or(k, |c| (k.0.rem_euclid(c), k.1.rem_euclid(c)))
                })
            })
            .collect();
        let mut order: Vec<usize> = (0..points.len()).filter(|&i| keys[i].is_some()).collect();
        order.sort_by_key(|&i| keys[i]);
        // The occupied cells in order, each with its members' span.
        let mut cells = Vec::new();
        let mut start = 0;
        while start < order.len() {
            let k = keys[order[start]].unwrap_or_default();
            let mut end = start + 1;
            while end < order.len() && keys[order[end]] == Some(k) {
                end += 1;
            }
            cells.push((k, start, end));
            start = end;
        }
        let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
        for &((kx, ky), _, _) in &cells {
            lo = (lo.0.min(kx), lo.1.min(ky));
            hi = (hi.0.max(kx), hi.1.max(ky));
        }
        let span = |a: i64, b: i64| b.saturating_sub(a).saturating_add(1);
        let area = span(lo.0, hi.0).saturating_mul(span(lo.1, hi.1));
        let table = if !cells.is_empty() && area <= 16 * cells.len() as i64 + 1024 {
            let (nx, ny) = (span(lo.0, hi.0), span(lo.1, hi.1));
            let mut spans = vec![(0, 0); area as usize];
            for &((kx, ky), start, end) in &cells {
                spans[((kx - lo.0) * ny + ky - lo.1) as usize] = (start, end);
            }
            Table::Dense {
                x0: lo.0,
                y0: lo.1,
                nx,
                ny,
                spans,
            }
        } else {
            let mut slots = vec![None; (2 * order.len()).next_power_of_two().max(4)];
            for &(k, start, end) in &cells {
                let mut at = Self::hash(k, slots.len());
                while slots[at].is_some() {
                    at = (at + 1) & (slots.len() - 1);
                }
                slots[at] = Some((k, start, end));
            }
            Table::Hash(slots)
        };
        CellGrid {
            keys,
            wrap,
            table,
            members: order.iter().map(|&i| points[i]).collect(),
        }
    }

    /// A slot for cell `k` in a table of `len` (a power of two) slots.
    fn hash(k: (i64, i64), len: usize) -> usize {
        let h = (k.0 as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
            ^ (k.1 as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f);
        (h ^ (h >> 29)) as usize & (len - 1)
    }

    /// The members' span of cell `k`, if occupied.
    fn find(&self, k: (i64, i64)) -> Option<(usize, usize)> {
        match &self.table {
            Table::Dense {
                x0,
                y0,
                nx,
                ny,
                spans,
            } => {
                let (ix, iy) = (k.0.wrapping_sub(*x0), k.1.wrapping_sub(*y0));
                if (0..*nx).contains(&ix) && (0..*ny).contains(&iy) {
                    let s = spans[(ix * ny + iy) as usize];
                    (s.1 > s.0).then_some(s)
                } else {
                    None
                }
            }
            Table::Hash(slots) => {
                let mut at = Self::hash(k, slots.len());
                while let Some((key, start, end)) = slots[at] {
                    if key == k {
                        return Some((start, end));
                    }
                    at = (at + 1) & (slots.len() - 1);
                }
                None
            }
        }
    }

    /// The distinct occupied cells of the 5 x 5 block around `home`, in the order
    /// dx = −2 ..= 2, then dy = −2 ..= 2, as spans of the cell order.
    fn around(&self, home: (i64, i64), out: &mut Vec<(usize, usize)>) {
        out.clear();
        for dx in -2..=2 {
            for dy in -2..=2 {
                let (mut kx, mut ky) = (home.0 + dx, home.1 + dy);
                if let Some(c) = self.wrap {
                    (kx, ky) = (wrap_cell(kx, c), wrap_cell(ky, c));
                }
                if let Some(span) = self.find((kx, ky)) {
                    // Only a periodic box of fewer than 5 cells a side meets a cell twice.
                    if self.wrap.is_none_or(|c| c >= 5) || !out.contains(&span) {
                        out.push(span);
                    }
                }
            }
        }
    }

    /// The positions of a span's points.
    fn members(&self, (start, end): (usize, usize)) -> &[[f64; 2]] {
        &self.members[start..end]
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
            box_limited: xi.box_limited,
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

#[cfg(test)]
mod tests {
    use super::round_half_away;

    #[test]
    fn rounding_without_the_library_call_is_f64_round() {
        // Halves away from zero, the largest double below ½ (whose q + ½ rounds to 1),
        // values past the fast range, signed zeros and non-finite values.
        let below_half = 0.5 - f64::EPSILON / 4.0;
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            below_half,
            -below_half,
            1.0e15 + 0.5,
            -1.0e15 - 0.5,
            4.0e15,
            1.0e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        cases.extend((0..2000).map(|i| (i as f64 - 1000.0) * 0.0137 + 1e-3));
        for q in cases {
            assert_eq!(round_half_away(q).to_bits(), q.round().to_bits(), "{q}");
        }
        assert!(round_half_away(f64::NAN).is_nan());
    }
}
