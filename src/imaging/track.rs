//! From frames to a Trajectory: identify the lattice, link peaks to sites, measure
//! displacements.
//!
//! 1. Lattice vectors: the two strongest, roughly perpendicular Fourier peaks of the
//!    first frame give reciprocal vectors k₁, k₂ (cycles/px); [a₁ a₂] = [k₁ k₂]⁻ᵀ.
//!    a₁ is taken nearest +x (columns), a₂ nearest +y (rows).
//! 2. Peaks of the first frame are given integer lattice coordinates (i, j) =
//!    round(M⁻¹(p − o)), M = [a₁ a₂]; o, a₁, a₂ are then refined by linear least squares
//!    on all of them (three rounds). The sites are the largest square block of (i, j)
//!    the first frame covers.
//! 3. Linking: in every frame each site takes the nearest peak to its previous position
//!    within 0.4 a (greedy by distance, one peak per site); peaks farther than that from
//!    every site are spurious and ignored; a site without a peak keeps its previous
//!    displacement and counts as missing.
//! 4. Displacements u = M⁻¹(p − o) − (i, j), in units of a in the lattice frame.
//!
//! Periodic frames (`Boundary::Periodic`: the image of a periodic box, its right edge
//! continuing at its left): the frame holds a whole n x n lattice, so its Bragg peaks sit
//! on the DFT bins (±n, 0) and (0, ±n) of a square frame — anything else is refused
//! ([`TrackError::Incommensurate`]). Then a₁ = (W/n, 0), a₂ = (0, W/n) exactly (a
//! periodic crystal's mean spacing is the box's), only the origin is refined, peaks are
//! found on the wrapped image ([`find_peaks_periodic`]), every one of the n² sites is
//! tracked, and links and displacements take the minimum image: u advances by the
//! wrapped step from the site's previous position, so it stays continuous (unwrapped)
//! when a peak crosses the frame's edge.

use super::peaks::{find_peaks, find_peaks_periodic, Peak, PeakParams};
use super::Frame;
use crate::lattice::Boundary;
use crate::trajectory::Trajectory;
use rustfft::num_complex::Complex64;

/// The lattice found in the images: p = origin + i a₁ + j a₂ (px).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageLattice {
    /// Origin (x, y) in px.
    pub origin: [f64; 2],
    /// First lattice vector (px).
    pub a1: [f64; 2],
    /// Second lattice vector (px).
    pub a2: [f64; 2],
}

impl ImageLattice {
    /// Lattice constant in px (mean of |a₁|, |a₂|).
    pub fn spacing_px(&self) -> f64 {
        0.5 * (self.a1[0].hypot(self.a1[1]) + self.a2[0].hypot(self.a2[1]))
    }
    /// Fractional lattice coordinates of a pixel position.
    pub fn fractional(&self, p: [f64; 2]) -> [f64; 2] {
        let (a, b, c, d) = (self.a1[0], self.a2[0], self.a1[1], self.a2[1]);
        let det = a * d - b * c;
        let (x, y) = (p[0] - self.origin[0], p[1] - self.origin[1]);
        [(d * x - b * y) / det, (-c * x + a * y) / det]
    }
    /// Pixel position of fractional coordinates.
    pub fn position(&self, f: [f64; 2]) -> [f64; 2] {
        [
            self.origin[0] + f[0] * self.a1[0] + f[1] * self.a2[0],
            self.origin[1] + f[0] * self.a1[1] + f[1] * self.a2[1],
        ]
    }
}

/// What tracking found.
#[derive(Debug, Clone)]
pub struct Tracked {
    /// The trajectory (units of a).
    pub trajectory: Trajectory,
    /// Every localized peak, frame by frame.
    pub peaks: Vec<TrackedPeak>,
    /// The lattice.
    pub lattice: ImageLattice,
    /// Site-frames without a peak.
    pub missing: usize,
    /// Peaks linked to no site.
    pub spurious: usize,
}

/// The image lattice as a trajectory's meta.json records it (`lattice_px`, pixels).
/// Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LatticeRecord {
    /// First lattice vector.
    pub a1: [f64; 2],
    /// Second lattice vector.
    pub a2: [f64; 2],
    /// Origin.
    pub origin: [f64; 2],
    /// Lattice constant.
    pub spacing_px: f64,
}

/// A localized peak of one frame and the lattice site it was linked to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedPeak {
    /// The frame.
    pub frame: usize,
    /// The peak.
    pub peak: Peak,
    /// The site it was linked to; None for a spurious peak.
    pub site: Option<usize>,
}

/// Why tracking failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// No lattice in the first frame.
    #[error("no square lattice found in the first frame: {0}")]
    NoLattice(String),
    /// Too few sites.
    #[error(
        "the first frame covers only a {0} x {0} block of lattice sites: at least 2 x 2 are needed"
    )]
    TooSmall(usize),
    /// Periodic frames whose lattice is not an n x n block tiling a square frame.
    #[error("{0}")]
    Incommensurate(String),
}

impl crate::remedy::Remedied for TrackError {
    fn remedy(&self) -> Option<crate::remedy::Remedy> {
        matches!(self, TrackError::Incommensurate(_)).then_some(crate::remedy::Remedy::FreeBoundary)
    }
}

/// Reciprocal vectors (cycles/px) of the two strongest perpendicular Fourier peaks.
fn reciprocal(frame: &Frame) -> Result<([f64; 2], [f64; 2]), TrackError> {
    reciprocal_with_power(frame).map(|(k1, k2, _)| (k1, k2))
}

/// The two Bragg vectors and the power of the stronger.
fn reciprocal_with_power(frame: &Frame) -> Result<([f64; 2], [f64; 2], f64), TrackError> {
    let (w, h) = (frame.width, frame.height);
    let mean = frame.pixels.iter().sum::<f64>() / frame.pixels.len() as f64;
    let mut data: Vec<Complex64> = frame
        .pixels
        .iter()
        .map(|&v| Complex64::new(v - mean, 0.0))
        .collect();
    crate::fft::fft2(&mut data, h, w, rustfft::FftDirection::Forward);
    let freq = |i: usize, n: usize| {
        if i <= n / 2 {
            i as f64 / n as f64
        } else {
            i as f64 / n as f64 - 1.0
        }
    };
    let mut cands: Vec<(f64, [f64; 2])> = Vec::new();
    for r in 0..h {
        for c in 0..w {
            let k = [freq(c, w), freq(r, h)];
            let kk = k[0].hypot(k[1]);
            if kk < 2.5 / w.min(h) as f64 || kk > 0.45 {
                continue;
            }
            cands.push((data[r * w + c].norm_sqr(), k));
        }
    }
    cands.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (power, first) = *cands
        .first()
        .ok_or_else(|| TrackError::NoLattice("the frame is blank".into()))?;
    // Support: for white noise |F(k)|² is exponentially distributed, so the largest of M
    // candidates exceeds x times the mean with probability ≈ M e^{−x}. A Bragg peak must
    // pass x = ln M + 14 (false alarm 1e-6 per frame); the mean is estimated robustly,
    // median / ln 2.
    let background = cands[cands.len() / 2].0 / std::f64::consts::LN_2;
    let needed = (cands.len() as f64).ln() + 14.0;
    let supported = |p: f64| background <= 0.0 || p > needed * background;
    if !supported(power) {
        return Err(TrackError::NoLattice(format!(
            "the strongest Fourier peak is only {:.1} times the mean background power, and a lattice needs more than {needed:.1} (white noise reaches that with probability 1e-6): the frame shows no periodic pattern",
            power / background
        )));
    }
    let second = cands
        .iter()
        .filter(|c| supported(c.0))
        .map(|c| c.1)
        .find(|k| {
            let cos =
                (k[0] * first[0] + k[1] * first[1]) / (k[0].hypot(k[1]) * first[0].hypot(first[1]));
            let ratio = k[0].hypot(k[1]) / first[0].hypot(first[1]);
            cos.abs() < 0.2 && (0.8..1.25).contains(&ratio)
        })
        .ok_or_else(|| {
            TrackError::NoLattice(
                "no second Bragg peak perpendicular to the first stands above the background"
                    .into(),
            )
        })?;
    Ok((first, second, power))
}

/// Real-space vectors from reciprocal ones, a₁ nearest +x and a₂ nearest +y.
fn real_space(k1: [f64; 2], k2: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    // [a1 a2]ᵀ [k1 k2] = I  ⇒  [a1 a2] = [k1 k2]⁻ᵀ.
    let det = k1[0] * k2[1] - k2[0] * k1[1];
    let mut a = [[k2[1] / det, -k2[0] / det], [-k1[1] / det, k1[0] / det]];
    // Order and orient: a1 along ±x, a2 along ±y, both pointing to increasing x, y.
    if a[0][0].abs() < a[1][0].abs() {
        a.swap(0, 1);
    }
    if a[0][0] < 0.0 {
        a[0] = [-a[0][0], -a[0][1]];
    }
    if a[1][1] < 0.0 {
        a[1] = [-a[1][0], -a[1][1]];
    }
    (a[0], a[1])
}

/// Least-squares (o, a₁, a₂) from peaks with integer coordinates.
fn refine(lat: &ImageLattice, peaks: &[Peak]) -> ImageLattice {
    let mut l = *lat;
    for _ in 0..3 {
        let mut ata = nalgebra::Matrix3::<f64>::zeros();
        let mut atx = nalgebra::Vector3::<f64>::zeros();
        let mut aty = nalgebra::Vector3::<f64>::zeros();
        for p in peaks {
            let f = l.fractional([p.x, p.y]);
            let (i, j) = (f[0].round(), f[1].round());
            if (f[0] - i).abs() > 0.3 || (f[1] - j).abs() > 0.3 {
                continue;
            }
            let row = nalgebra::Vector3::new(1.0, i, j);
            ata += row * row.transpose();
            atx += row * p.x;
            aty += row * p.y;
        }
        let Some(inv) = ata.try_inverse() else { break };
        let (bx, by) = (inv * atx, inv * aty);
        l = ImageLattice {
            origin: [bx[0], by[0]],
            a1: [bx[1], by[1]],
            a2: [bx[2], by[2]],
        };
    }
    l
}

/// The lattice of a periodic frame (w x h px) from its Bragg vectors (cycles/px): n and
/// a₁ = (w/n, 0), a₂ = (0, h/n), when the two sit on the bins (±n, 0), (0, ±n) of a
/// square frame.
fn periodic_lattice(
    k1: [f64; 2],
    k2: [f64; 2],
    w: usize,
    h: usize,
) -> Result<(usize, [f64; 2], [f64; 2]), TrackError> {
    let bins = |k: [f64; 2]| [k[0] * w as f64, k[1] * h as f64];
    let (b1, b2) = (bins(k1), bins(k2));
    let on_axis = |b: [f64; 2], axis: usize| {
        let n = b[axis].abs().round();
        (n >= 1.0 && b[1 - axis].abs() < 0.5 && (b[axis].abs() - n).abs() < 0.5).then_some(n)
    };
    let n = match (on_axis(b1, 0), on_axis(b2, 1), on_axis(b1, 1), on_axis(b2, 0)) {
        (Some(n1), Some(n2), _, _) | (_, _, Some(n2), Some(n1)) if n1 == n2 && w == h => {
            n1 as usize
        }
        _ => {
            return Err(TrackError::Incommensurate(format!(
                "the periodic {w} x {h} px frames show Bragg peaks at ({:.1}, {:.1}) and ({:.1}, {:.1}) cycles per frame, not the bins (n, 0) and (0, n) of an n x n lattice tiling a square frame",
                b1[0], b1[1], b2[0], b2[1]
            )))
        }
    };
    Ok((n, [w as f64 / n as f64, 0.0], [0.0, h as f64 / n as f64]))
}

/// The origin of a periodic lattice with fixed vectors: three rounds of the mean offset
/// of the peaks from their nearest sites, then reduced into the first cell.
fn refine_origin(lat: &ImageLattice, peaks: &[Peak]) -> ImageLattice {
    let mut l = *lat;
    for _ in 0..3 {
        let (mut sx, mut sy, mut count) = (0.0, 0.0, 0usize);
        for p in peaks {
            let f = l.fractional([p.x, p.y]);
            let (i, j) = (f[0].round(), f[1].round());
            if (f[0] - i).abs() > 0.3 || (f[1] - j).abs() > 0.3 {
                continue;
            }
            let q = l.position([i, j]);
            sx += p.x - q[0];
            sy += p.y - q[1];
            count += 1;
        }
        if count == 0 {
            break;
        }
        l.origin = [
            l.origin[0] + sx / count as f64,
            l.origin[1] + sy / count as f64,
        ];
    }
    l.origin = [
        l.origin[0].rem_euclid(l.a1[0]),
        l.origin[1].rem_euclid(l.a2[1]),
    ];
    l
}

/// The largest square block of integer lattice coordinates that `peaks` cover (within
/// 0.4 of a site), centred in their range: its side n and first coordinates (i₀, j₀).
fn open_block(lattice: &ImageLattice, peaks: &[Peak]) -> (usize, i64, i64) {
    let coords: Vec<(i64, i64)> = peaks
        .iter()
        .map(|p| lattice.fractional([p.x, p.y]))
        .filter(|f| (f[0] - f[0].round()).abs() < 0.4 && (f[1] - f[1].round()).abs() < 0.4)
        .map(|f| (f[0].round() as i64, f[1].round() as i64))
        .collect();
    let range = |c: fn(&(i64, i64)) -> i64| {
        (
            coords.iter().map(c).min().unwrap_or(0),
            coords.iter().map(c).max().unwrap_or(0),
        )
    };
    let ((imin, imax), (jmin, jmax)) = (range(|c| c.0), range(|c| c.1));
    let n = ((imax - imin + 1).min(jmax - jmin + 1)).max(0) as usize;
    (
        n,
        imin + ((imax - imin + 1) as usize).saturating_sub(n) as i64 / 2,
        jmin + ((jmax - jmin + 1) as usize).saturating_sub(n) as i64 / 2,
    )
}

/// `d` reduced to the minimum image of a period `n` (none when `n` is None).
fn min_image(d: f64, n: Option<f64>) -> f64 {
    n.map_or(d, |n| d - n * (d / n).round())
}

/// Track a stack of frames.
pub fn track(
    frames: &[Frame],
    params: Option<PeakParams>,
    boundary: Boundary,
    sample_hz: f64,
) -> Result<Tracked, TrackError> {
    if frames.is_empty() {
        return Err(TrackError::NoLattice("no frames".into()));
    }
    // The reference frame: the one with the strongest Bragg peak (a pattern that forms
    // during the record is read from where it is clearest); ties go to the earliest.
    let strength: Vec<f64> = {
        use rayon::prelude::*;
        frames
            .par_iter()
            .map(|f| reciprocal_with_power(f).map_or(-1.0, |r| r.2))
            .collect()
    };
    let reference = strength
        .iter()
        .enumerate()
        .fold(0, |best, (k, &p)| if p > strength[best] { k } else { best });
    let (k1, k2) = reciprocal(&frames[reference])?;
    let periodic = match boundary {
        Boundary::Periodic => Some(periodic_lattice(
            k1,
            k2,
            frames[reference].width,
            frames[reference].height,
        )?),
        Boundary::Free | Boundary::Fixed => None,
    };
    let (a1, a2) = periodic.map_or_else(|| real_space(k1, k2), |(_, a1, a2)| (a1, a2));
    let params = params.unwrap_or_else(|| {
        PeakParams::for_spacing(0.5 * (a1[0].hypot(a1[1]) + a2[0].hypot(a2[1])))
    });
    let all: Vec<Vec<Peak>> = {
        use rayon::prelude::*;
        let find = if periodic.is_some() {
            find_peaks_periodic
        } else {
            find_peaks
        };
        frames.par_iter().map(|f| find(f, &params)).collect()
    };
    let p0 = &all[reference];
    let seed = p0
        .iter()
        .min_by(|a, b| (a.x + a.y).total_cmp(&(b.x + b.y)))
        .ok_or_else(|| TrackError::NoLattice("no peaks in the first frame".into()))?;
    let start = ImageLattice {
        origin: [seed.x, seed.y],
        a1,
        a2,
    };
    let lattice = if periodic.is_some() {
        refine_origin(&start, p0)
    } else {
        refine(&start, p0)
    };
    // The sites: a periodic frame's whole n x n lattice from (0, 0), or the largest
    // centred square block of integer coordinates the reference frame covers.
    let (n, i0, j0) = match periodic {
        Some((n, ..)) => (n, 0, 0),
        None => open_block(&lattice, p0),
    };
    if n < 2 {
        return Err(TrackError::TooSmall(n));
    }
    // The period of fractional coordinates (periodic frames), and its cells' wrap.
    let period = periodic.map(|_| n as f64);
    let wrap_cell = |c: i64| periodic.map_or(c, |_| c.rem_euclid(n as i64));
    let site_frac = |s: usize| [(i0 + (s / n) as i64) as f64, (j0 + (s % n) as i64) as f64];
    let nsites = n * n;
    let mut u = vec![0.0; 2 * nsites];
    let mut snapshots: Vec<Vec<f64>> = vec![Vec::new(); frames.len()];
    let mut peaks_by_frame: Vec<Vec<TrackedPeak>> = vec![Vec::new(); frames.len()];
    let (mut missing, mut spurious) = (0, 0);
    // Link forward from the reference frame, then backward from it.
    let order: Vec<usize> = (reference..frames.len())
        .chain((0..reference).rev())
        .collect();
    for (step, &k) in order.iter().enumerate() {
        if k + 1 == reference && step > 0 {
            u.copy_from_slice(&snapshots[reference]);
        }
        let peaks = &all[k];
        // Candidate (distance, site, peak) pairs within 0.4 a of the previous positions.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        let fr: Vec<[f64; 2]> = peaks
            .iter()
            .map(|p| lattice.fractional([p.x, p.y]))
            .collect();
        let mut by_cell: std::collections::HashMap<(i64, i64), Vec<usize>> =
            std::collections::HashMap::new();
        for (pi, f) in fr.iter().enumerate() {
            by_cell
                .entry((
                    wrap_cell(f[0].floor() as i64),
                    wrap_cell(f[1].floor() as i64),
                ))
                .or_default()
                .push(pi);
        }
        // The step from a site's previous position to a peak (minimum image if periodic).
        let step_to = |prev: [f64; 2], pi: usize| {
            [
                min_image(fr[pi][0] - prev[0], period),
                min_image(fr[pi][1] - prev[1], period),
            ]
        };
        for s in 0..nsites {
            let base = site_frac(s);
            let prev = [base[0] + u[2 * s], base[1] + u[2 * s + 1]];
            let (ci, cj) = (prev[0].floor() as i64, prev[1].floor() as i64);
            let mut cells: Vec<(i64, i64)> = (-1..=1)
                .flat_map(|di| (-1..=1).map(move |dj| (ci + di, cj + dj)))
                .map(|(a, b)| (wrap_cell(a), wrap_cell(b)))
                .collect();
            cells.sort_unstable();
            cells.dedup();
            for cell in cells {
                if let Some(list) = by_cell.get(&cell) {
                    for &pi in list {
                        let st = step_to(prev, pi);
                        let d = st[0].hypot(st[1]);
                        if d < 0.4 {
                            pairs.push((d, s, pi));
                        }
                    }
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut site_taken = vec![false; nsites];
        let mut peak_site: Vec<Option<usize>> = vec![None; peaks.len()];
        for (_, s, pi) in pairs {
            if !site_taken[s] && peak_site[pi].is_none() {
                site_taken[s] = true;
                peak_site[pi] = Some(s);
                let base = site_frac(s);
                if period.is_some() {
                    let st = step_to([base[0] + u[2 * s], base[1] + u[2 * s + 1]], pi);
                    u[2 * s] += st[0];
                    u[2 * s + 1] += st[1];
                } else {
                    u[2 * s] = fr[pi][0] - base[0];
                    u[2 * s + 1] = fr[pi][1] - base[1];
                }
            }
        }
        missing += site_taken.iter().filter(|t| !**t).count();
        spurious += peak_site.iter().filter(|p| p.is_none()).count();
        for (pi, p) in peaks.iter().enumerate() {
            peaks_by_frame[k].push(TrackedPeak {
                frame: k,
                peak: *p,
                site: peak_site[pi],
            });
        }
        snapshots[k] = u.clone();
    }
    let displacements: Vec<f64> = snapshots.concat();
    let peaks_out: Vec<TrackedPeak> = peaks_by_frame.concat();
    let sites: Vec<[f64; 2]> = (0..nsites)
        .map(|s| [(s / n) as f64, (s % n) as f64])
        .collect();
    let mut extra = serde_json::Map::new();
    let record = LatticeRecord {
        a1: lattice.a1,
        a2: lattice.a2,
        origin: lattice.origin,
        spacing_px: lattice.spacing_px(),
    };
    if let Ok(v) = serde_json::to_value(record) {
        extra.insert("lattice_px".into(), v);
    }
    extra.insert("missing_site_frames".into(), missing.into());
    extra.insert("spurious_peaks".into(), spurious.into());
    Ok(Tracked {
        trajectory: Trajectory {
            size: n,
            spacing: 1.0,
            boundary,
            sample_hz,
            source: "camera".into(),
            sites,
            displacements,
            velocities: None,
            extra,
        },
        peaks: peaks_out,
        lattice,
        missing,
        spurious,
    })
}
