//! Peaks from the grains themselves: the lattice trajectory of a DEM run measured on
//! its grains rather than on its camera frames.
//!
//! At every strobe the run keeps the grains above the bed — those whose height above
//! the plate exceeds the mean over all grains, (x, y, h) each ([`elevated`], stored by
//! [`encode`]). After tracking, every site of the camera's lattice gets, in every frame,
//! the centre of mass of the elevated grains within half a lattice constant of where the
//! camera put it (or, where the camera lost it, of its last position), weighted by
//! their height above the bed mean, and re-centred once ([`grain_trajectory`]). The
//! displacement is that centre's fractional lattice position minus the site's own.
//! A site-frame with fewer than [`MIN_GRAINS`] grains in its disc is missing.

use super::Bed;
use crate::imaging::track::{ImageLattice, TrackedPeak};
use crate::trajectory::Trajectory;

/// Fewest elevated grains in a site's disc for a grain-based position.
pub const MIN_GRAINS: usize = 8;

/// File magic of a strobe's elevated grains.
const MAGIC: &[u8; 8] = b"GLGRAIN1";

/// The grains of `sys` above the bed: (x, y, h − h̄) with h the height above the plate
/// and h̄ its mean over all grains, for h > h̄; in grain-id order.
pub fn elevated(sys: &Bed) -> Vec<[f64; 3]> {
    elevated_of(&sys.positions(), sys.plate_z())
}

/// [`elevated`] of grains at `x` (grain-id order) over a plate at height `zp`.
pub fn elevated_of(x: &[[f64; 3]], zp: f64) -> Vec<[f64; 3]> {
    let mean = x.iter().map(|p| p[2] - zp).sum::<f64>() / x.len().max(1) as f64;
    x.iter()
        .filter(|p| p[2] - zp > mean)
        .map(|p| [p[0], p[1], p[2] - zp - mean])
        .collect()
}

/// Bytes of a strobe's elevated grains: the magic, a u64 count, then (x, y, h) as
/// little-endian f32 (a micro-diameter resolution is ample for a centre of mass).
pub fn encode(grains: &[[f64; 3]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(16 + 12 * grains.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(grains.len() as u64).to_le_bytes());
    for g in grains {
        for v in g {
            out.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    out
}

/// Bytes that are not a strobe-grains file ([`decode`]): what is wrong with them.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BadGrainsFile(pub String);

/// The grains of [`encode`]'s bytes, or why they cannot be read.
pub fn decode(bytes: &[u8]) -> Result<Vec<[f64; 3]>, BadGrainsFile> {
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(BadGrainsFile("not a granlat strobe-grains file".into()));
    }
    let n = u64::from_le_bytes(bytes[8..16].try_into().unwrap_or([0; 8])) as usize;
    if bytes.len() != 16 + 12 * n {
        return Err(BadGrainsFile(format!(
            "{} bytes for {n} grains",
            bytes.len()
        )));
    }
    let f = |i: usize| {
        let b = &bytes[16 + 4 * i..20 + 4 * i];
        f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64
    };
    Ok((0..n)
        .map(|k| [f(3 * k), f(3 * k + 1), f(3 * k + 2)])
        .collect())
}

/// Where the grains were seen: the box (d, periodic or not) and the camera's pixels per d
/// (pixel (r, c) has its centre at x = (c + ½)/p, y = (r + ½)/p).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainView {
    /// Box side in x (d).
    pub lx: f64,
    /// Box side in y (d).
    pub ly: f64,
    /// Periodic sides.
    pub periodic: bool,
    /// Pixels per d.
    pub ppd: f64,
}

impl GrainView {
    /// The separation b − a, by the minimum image when periodic.
    fn delta(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        let mut d = [b[0] - a[0], b[1] - a[1]];
        if self.periodic {
            d[0] -= self.lx * (d[0] / self.lx).round();
            d[1] -= self.ly * (d[1] / self.ly).round();
        }
        d
    }

    /// Height-weighted centre of mass of `grains` within `radius` of `c` (d), the count.
    fn centre(&self, grains: &[[f64; 3]], c: [f64; 2], radius: f64) -> ([f64; 2], usize) {
        let (mut sx, mut sy, mut w, mut n) = (0.0, 0.0, 0.0, 0);
        for g in grains {
            let d = self.delta(c, [g[0], g[1]]);
            if d[0] * d[0] + d[1] * d[1] < radius * radius {
                sx += g[2] * d[0];
                sy += g[2] * d[1];
                w += g[2];
                n += 1;
            }
        }
        if w > 0.0 {
            ([c[0] + sx / w, c[1] + sy / w], n)
        } else {
            (c, n)
        }
    }
}

/// What the grain path reads: each strobe's elevated grains where they are kept, and the
/// grain path an earlier analysis of the same run measured, for the strobes whose grains
/// are not (grains/ is git-ignored, so a fresh checkout of a committed record has its
/// trajectory/ but none of its grains).
///
/// The path is causal — frame k depends on the grains of frame k and on what frames
/// before it left (each site's last grain-based position) — so taking the first K frames
/// from the earlier measurement and measuring the rest on their grains gives the
/// measurement of the whole record on all its grains, to the last bit.
#[derive(Debug, Clone, Default)]
pub struct StrobeGrains {
    /// The elevated grains of strobe k, where kept.
    pub strobes: Vec<Option<Vec<[f64; 3]>>>,
    /// The grain path measured earlier on the first frames of the same run.
    pub earlier: Option<Trajectory>,
}

impl StrobeGrains {
    /// Every strobe's grains (none measured earlier).
    pub fn all(strobes: Vec<Vec<[f64; 3]>>) -> StrobeGrains {
        StrobeGrains {
            strobes: strobes.into_iter().map(Some).collect(),
            earlier: None,
        }
    }

    /// Whether each of the first `frames` strobes has its grains or an earlier
    /// measurement.
    pub fn covers(&self, frames: usize) -> bool {
        let measured = self.earlier.as_ref().map_or(0, Trajectory::samples);
        (0..frames).all(|k| k < measured || matches!(self.strobes.get(k), Some(Some(_))))
    }
}

/// The image lattice a trajectory's meta.json records (`lattice_px`), if any.
fn lattice_record(t: &Trajectory) -> Option<crate::imaging::track::LatticeRecord> {
    serde_json::from_value(t.extra.get("lattice_px")?.clone()).ok()
}

/// The shift Δf = L⁻¹ (o_now − o_then) of fractional coordinates from the image lattice
/// `then` to `now` (L = [a₁ a₂]): zero for two unrecorded lattices; None unless both
/// have the same vectors (to 1e-9 of the spacing) and origins less than a tenth of a
/// spacing apart (the sites keep their labels).
fn origin_shift(
    then: Option<crate::imaging::track::LatticeRecord>,
    now: Option<crate::imaging::track::LatticeRecord>,
) -> Option<[f64; 2]> {
    let (a, b) = match (then, now) {
        (None, None) => return Some([0.0, 0.0]),
        (Some(a), Some(b)) => (a, b),
        _ => return None,
    };
    let tol = 1e-9 * b.spacing_px;
    let same = |u: [f64; 2], v: [f64; 2]| (u[0] - v[0]).abs() <= tol && (u[1] - v[1]).abs() <= tol;
    let d = [b.origin[0] - a.origin[0], b.origin[1] - a.origin[1]];
    if !same(a.a1, b.a1) || !same(a.a2, b.a2) || d[0].hypot(d[1]) >= 0.1 * b.spacing_px {
        return None;
    }
    if d == [0.0, 0.0] {
        return Some([0.0, 0.0]);
    }
    let (p, q) = (b.a1, b.a2);
    let det = p[0] * q[1] - p[1] * q[0];
    Some([
        (q[1] * d[0] - q[0] * d[1]) / det,
        (p[0] * d[1] - p[1] * d[0]) / det,
    ])
}

/// The grain-based lattice trajectory of a tracked run: `camera` (the tracker's
/// trajectory), its image `lattice` and linked `peaks`, and each frame's elevated
/// grains (`strobes`, as [`elevated`] gives them) or its earlier measurement. Returns
/// the trajectory (same sites, samples and metadata) and each frame's number of missing
/// sites (those keep the site's last grain-based displacement, the camera's where there
/// is none yet); None when a frame has neither grains nor an earlier measurement, or
/// the earlier measurement is of other sites or of another image lattice.
///
/// A frame taken from the earlier measurement restores what the frame left: a site
/// whose displacement there is exactly what a missing site keeps (its last grain-based
/// one, or the camera's) was missing; any other value is its new grain-based position.
/// (A centre of mass landing on the kept value to the last bit would be counted missing
/// — with the same displacement — at probability zero.)
pub fn grain_trajectory(
    camera: &Trajectory,
    lattice: &ImageLattice,
    peaks: &[TrackedPeak],
    strobes: &StrobeGrains,
    view: &GrainView,
) -> Option<(Trajectory, Vec<usize>)> {
    let nsites = camera.sites_count();
    // Each site's own fractional position: a linked peak's minus its displacement.
    let mut base: Vec<Option<[f64; 2]>> = vec![None; nsites];
    for tp in peaks {
        if let Some(s) = tp.site {
            if base[s].is_none() {
                let f = lattice.fractional([tp.peak.x, tp.peak.y]);
                let u = camera.sample(tp.frame);
                base[s] = Some([f[0] - u[2 * s], f[1] - u[2 * s + 1]]);
            }
        }
    }
    let radius = 0.5 * lattice.spacing_px() / view.ppd;
    let to_d = |px: [f64; 2]| [(px[0] + 0.5) / view.ppd, (px[1] + 0.5) / view.ppd];
    let to_px = |d: [f64; 2]| [d[0] * view.ppd - 0.5, d[1] * view.ppd - 0.5];
    let samples = camera.samples();
    let earlier = strobes.earlier.as_ref();
    // An earlier measurement is of these sites only if it was made on the same image
    // lattice (the tracker's, recorded in meta.json as `lattice_px`) up to a small shift
    // of its origin (a longer record's tracker averages over more frames): another
    // tracker, or another reference frame, may label the sites differently. The shift
    // moves every displacement by the same Δf = L⁻¹ (o_now − o_then) (lattice units).
    if !strobes.covers(samples)
        || earlier.is_some_and(|e| e.size != camera.size || e.sites != camera.sites)
    {
        return None;
    }
    let shift = match earlier {
        None => [0.0, 0.0],
        Some(e) => origin_shift(lattice_record(e), lattice_record(camera))?,
    };
    let mut disp = Vec::with_capacity(samples * 2 * nsites);
    let mut last: Vec<Option<[f64; 2]>> = vec![None; nsites];
    let mut missing = vec![0; samples];
    for (k, miss) in missing.iter_mut().enumerate() {
        let u = camera.sample(k);
        let grains = strobes.strobes.get(k).and_then(Option::as_ref);
        for s in 0..nsites {
            let cam = [u[2 * s], u[2 * s + 1]];
            let Some(b) = base[s] else {
                *miss += 1;
                disp.extend_from_slice(&cam);
                continue;
            };
            let start = last[s].unwrap_or(cam);
            let Some(grains) = grains else {
                // `covers` holds: the frame was measured earlier.
                let e = earlier?.sample(k);
                let ug = [e[2 * s] - shift[0], e[2 * s + 1] - shift[1]];
                if ug == start {
                    *miss += 1;
                } else {
                    last[s] = Some(ug);
                }
                disp.extend_from_slice(&ug);
                continue;
            };
            let c0 = to_d(lattice.position([b[0] + start[0], b[1] + start[1]]));
            let (c1, _) = view.centre(grains, c0, radius);
            let (c2, n) = view.centre(grains, c1, radius);
            if n < MIN_GRAINS {
                *miss += 1;
                disp.extend_from_slice(&start);
                continue;
            }
            let f = lattice.fractional(to_px(c2));
            let ug = [f[0] - b[0], f[1] - b[1]];
            last[s] = Some(ug);
            disp.extend_from_slice(&ug);
        }
    }
    let mut traj = Trajectory {
        displacements: disp,
        velocities: None,
        source: format!("{} (grain centres of mass)", camera.source),
        ..camera.clone()
    };
    traj.extra
        .insert("peaks_from".into(), serde_json::Value::from("grains"));
    Some((traj, missing))
}
