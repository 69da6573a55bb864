//! The record's reference frame: the uniform translation of the whole pattern.
//!
//! A camera's or a tracker's pattern drifts as a whole; a DEM's bed slides on its plate.
//! That translation, ū(t) = (1/N) Σ_i u_i(t) (units of a), is the q = 0 motion of the
//! lattice — a zero mode of a periodic or a free lattice, no restoring force behind it —
//! and is removed before a fit of either (u_i → u_i − ū, the velocities likewise). On a
//! lattice held by fixed walls it is motion against the walls, part of the modes the fit
//! reads, and is kept. Either way its rms, √(⟨|ū|²⟩_t), is reported (fit.json's
//! `translation_rms_a`).
//!
//! With the modes' phases taken on the lattice index ([`crate::spectral::diagonal_amplitudes`])
//! the periodic and free fits are already blind to it; removing it also keeps it out of
//! the caveats' checks (the displacement sizes) and says how large it was.

use crate::lattice::Boundary;
use crate::trajectory::Trajectory;
use std::borrow::Cow;

/// The record's uniform translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Translation {
    /// √(⟨|ū(t)|²⟩ over the samples), ū the mean displacement of all sites (units of a).
    pub rms_a: f64,
    /// Whether it was removed before the fit (periodic and free lattices).
    pub removed: bool,
}

/// The mean displacement ū(t_k) of every sample of a T x N x 2 field (sample-major).
pub fn mean_displacement(field: &[f64], sites: usize) -> Vec<[f64; 2]> {
    let w = 2 * sites.max(1);
    let inv = 1.0 / sites.max(1) as f64;
    field
        .chunks_exact(w)
        .map(|s| {
            let (mut x, mut y) = (0.0, 0.0);
            for u in s.chunks_exact(2) {
                x += u[0];
                y += u[1];
            }
            [x * inv, y * inv]
        })
        .collect()
}

/// `field` with each sample's mean `mean[k]` subtracted from every site.
fn subtract(field: &[f64], mean: &[[f64; 2]], sites: usize) -> Vec<f64> {
    let w = 2 * sites.max(1);
    let mut out = Vec::with_capacity(field.len());
    for (s, m) in field.chunks_exact(w).zip(mean) {
        for u in s.chunks_exact(2) {
            out.push(u[0] - m[0]);
            out.push(u[1] - m[1]);
        }
    }
    out
}

/// The record as the fit reads it: its uniform translation removed where it is a zero
/// mode (periodic and free lattices), and that translation's size. A fixed lattice, or a
/// record without translation, is borrowed as it is.
pub fn without_translation(traj: &Trajectory) -> (Cow<'_, Trajectory>, Translation) {
    let sites = traj.sites_count();
    let mean = mean_displacement(&traj.displacements, sites);
    let samples = mean.len().max(1) as f64;
    let rms_a = (mean.iter().map(|m| m[0] * m[0] + m[1] * m[1]).sum::<f64>() / samples).sqrt();
    let zero_mode = traj.boundary != Boundary::Fixed;
    if !zero_mode || rms_a == 0.0 {
        return (
            Cow::Borrowed(traj),
            Translation {
                rms_a,
                removed: false,
            },
        );
    }
    let velocities = traj
        .velocities
        .as_ref()
        .map(|v| subtract(v, &mean_displacement(v, sites), sites));
    let clean = Trajectory {
        size: traj.size,
        spacing: traj.spacing,
        boundary: traj.boundary,
        sample_hz: traj.sample_hz,
        source: traj.source.clone(),
        sites: traj.sites.clone(),
        displacements: subtract(&traj.displacements, &mean, sites),
        velocities,
        extra: traj.extra.clone(),
    };
    (
        Cow::Owned(clean),
        Translation {
            rms_a,
            removed: true,
        },
    )
}
