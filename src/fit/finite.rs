//! The normal modes of fixed and free lattices for the joint spring fit.
//!
//! A bounded lattice's normal modes φ_k are not plane waves and their shapes depend on
//! k2/k1, so they are taken at a trial ratio r: the eigenvectors of D(k1/m = 1, k2/m = r).
//! Each mode's coordinate a_k(t) = φ_kᵀ u(t) is one real damped oscillator, fitted by
//! the same de-biased Whittle likelihood as the Bloch modes, and
//! ω_k² = α_k k1/m + β_k k2/m with α_k = φ_kᵀ D(1, 0) φ_k and β_k = φ_kᵀ D(0, 1) φ_k —
//! exact when r is the true ratio, and the Rayleigh quotient is stationary in the mode
//! shape, so a trial ratio off by δ errs only at O(δ²). The joint fit then gives a new
//! ratio and the modes are taken again there, until the ratio moves by less than three
//! standard errors ([`super::springs::fit_springs`]). Zero modes (a free
//! lattice's rigid translations and rotation) carry no restoring force and are skipped.

use super::equipartition::{equipartition_differences, equipartition_velocity};
use super::mode_point::{resolved, Line, ModePoint};
use super::whittle::whittle_fit;
use super::FitError;
use crate::lattice::{Lattice, Springs};
use crate::trajectory::Trajectory;
use faer::Mat;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// The lattice of `traj` with springs k1, k2 and unit mass.
pub(super) fn unit(traj: &Trajectory, k1: f64, k2: f64) -> Lattice {
    Lattice {
        size: traj.size,
        spacing: traj.spacing,
        mass: 1.0,
        boundary: traj.boundary,
        springs: Springs {
            k1,
            k2,
            quartic: 0.0,
        },
    }
}

/// φ_kᵀ D φ_k of every column of V, from the sparse entries of D (unit mass): O(bonds)
/// per mode instead of a dense product.
fn rayleigh(entries: &[crate::modes::dense::Entry], v: &Mat<f64>) -> Vec<f64> {
    (0..v.ncols())
        .map(|k| {
            entries
                .iter()
                .map(|&(r, c, w)| w * v[(r, k)] * v[(c, k)])
                .sum()
        })
        .collect()
}

/// The samples of `data` (samples x dof, row-major) projected on the columns of `v`:
/// column k of the result is a_k(t).
fn project(data: &[f64], samples: usize, v: &Mat<f64>) -> Mat<f64> {
    let dof = v.nrows();
    let u = Mat::<f64>::from_fn(samples, dof, |t, i| data[t * dof + i]);
    &u * v
}

/// Every `stride`-th (1: every) resolved normal mode of the fixed or free record `traj`
/// at trial ratio `ratio` = k2/k1: (line variance, point), in mode order.
pub(super) fn normal_mode_points(
    traj: &Trajectory,
    ratio: f64,
    stride: usize,
) -> Result<Vec<(f64, ModePoint)>, FitError> {
    let trial = unit(traj, 1.0, ratio);
    let modes =
        crate::modes::finite_modes(&trial, true).map_err(|e| FitError::Modes(e.to_string()))?;
    let Some(v) = modes.vectors else {
        return Err(FitError::Modes("no eigenvectors".into()));
    };
    let zero = crate::modes::count_zero_modes(&modes.omega_sq);
    // The modes fitted: every stride-th above the zero modes, as the columns of V.
    let chosen: Vec<usize> = (zero..v.ncols()).step_by(stride.max(1)).collect();
    let v = Mat::<f64>::from_fn(v.nrows(), chosen.len(), |i, j| v[(i, chosen[j])]);
    let alpha = rayleigh(
        &crate::modes::dense::stiffness_entries(&unit(traj, 1.0, 0.0)),
        &v,
    );
    let beta = rayleigh(
        &crate::modes::dense::stiffness_entries(&unit(traj, 0.0, 1.0)),
        &v,
    );
    let samples = traj.samples();
    let dt = 1.0 / traj.sample_hz;
    let a = project(&traj.displacements, samples, &v);
    let adot = traj
        .velocities
        .as_ref()
        .map(|vel| project(vel, samples, &v));
    let series = |m: &Mat<f64>, j: usize| -> Vec<Complex64> {
        (0..samples)
            .map(|t| Complex64::new(m[(t, j)], 0.0))
            .collect()
    };
    Ok((0..chosen.len())
        .into_par_iter()
        .filter_map(|j| {
            let s = series(&a, j);
            let fit = whittle_fit(&[&s], dt, true)?;
            if !resolved(&fit) {
                return None;
            }
            let eq = match &adot {
                Some(m) => equipartition_velocity(&[&s], &[&series(m, j)]),
                None => equipartition_differences(&[&s], dt),
            };
            Some((
                fit.variance,
                ModePoint {
                    line: Line::Normal,
                    q: [0.0; 2],
                    polarization: [0.0; 2],
                    mode: Some(chosen[j]),
                    alpha: alpha[j],
                    beta: beta[j],
                    frequency_hz: fit.omega / (2.0 * PI),
                    frequency_stderr_hz: fit.omega_stderr / (2.0 * PI),
                    equipartition_hz: eq.map(|(w, s)| (w / (2.0 * PI), s / (2.0 * PI))),
                },
            ))
        })
        .collect())
}
