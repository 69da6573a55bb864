//! Both spring/mass ratios, k1/m and k2/m, from every mode a record resolves: the Bloch
//! modes on the symmetry lines of a periodic lattice (below), the normal modes of a fixed
//! or free one ([`super::finite`], the same joint fit).
//!
//! **Modes.** On the symmetry lines of the zone — Γ–X (q = (q, 0)), X–M (q = (π/a, q))
//! and Γ–M (q = (q, q)) — the polarizations are fixed by the lattice's mirror symmetry
//! whatever k2/k1 is (along and across q on Γ–X and Γ–M, along x and y on X–M), so each
//! mode's amplitude A(t) = (1/N) Σ_i (p·u_i) e^{−iq·R_i} can be formed without knowing
//! the answer. The star of q (q and its image under the 90° rotation, or under the
//! diagonal mirror on Γ–M) gives independent looks at the same frequency, as the two
//! diagonal families do for the (1,1)_T fit. Each mode is fitted by the same de-biased
//! Whittle likelihood as [`super::fit`] (ω₀ with its Fisher error); modes below the
//! noise (line power under [`MIN_SNR`] floor powers within a line width, or a
//! likelihood ratio over a flat spectrum under [`super::MIN_DETECTION`]) or not
//! populated (variance under [`MIN_RELATIVE_VARIANCE`] of the strongest mode's) are
//! dropped.
//!
//! **Springs.** With fixed polarization p the mode's ω² = pᵀ D(q) p is linear in the two
//! ratios: ω² = (k1/m) α(q, p) + (k2/m) β(q, p), where α and β are pᵀDp of the lattice
//! with (k1, k2) = (1, 0) and (0, 1). Weighted least squares of ω_i² (σ_i = 2 ω_i σ_ωi)
//! on (α_i, β_i) gives k1/m and k2/m with their covariance (scaled by χ²/dof when that
//! exceeds 1), k2/k1 by the delta method. The (1,1)_T branch has β = 0 (it does not feel
//! k2): a record whose resolved modes all have β ≈ 0, or too few of them, or whose modes
//! misfit ω²(q) (χ²/dof above [`MAX_CHI2_DOF`]: driven, not thermal, motion), does not
//! support k2, and the fit says so instead of giving a number.
//!
//! **Equipartition** gives an independent ω² per mode (from the velocities, or from the
//! sampled autocovariance at lags 1..4, as for f_BZ) and the same least squares an
//! independent k1/m, k2/m; the two are flagged when they differ by more than 3 combined
//! standard errors.

use super::equipartition::{equipartition_differences, equipartition_velocity};
use super::mode_point::resolved;
pub use super::mode_point::{Line, ModePoint, MIN_SNR};
use super::whittle::whittle_fit;
use super::{Estimate, FitError};
use crate::lattice::Lattice;
use crate::modes::bloch::dynamical_matrix;
use crate::spectral::mode_amplitudes;
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Fewest resolved modes that feel k2 (|β| > 0.1 max |α|) for k2 to be given.
pub const MIN_K2_MODES: usize = 3;

/// Largest χ²/dof of the joint fit for which k2 is given: beyond it the modes do not
/// follow the lattice's ω²(q) as thermal normal modes do (the same bound flags the
/// (1,1)_T fit).
pub const MAX_CHI2_DOF: f64 = 3.0;

/// Smallest line variance of a used mode relative to the strongest mode's: a mode the
/// record does not populate (rounding noise under one excited mode) is not a mode.
pub const MIN_RELATIVE_VARIANCE: f64 = 1e-6;

/// The fit of both ratios.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringFit {
    /// Every mode used.
    pub points: Vec<ModePoint>,
    /// k1/m (s⁻²).
    pub k1_over_m: Estimate,
    /// k2/m (s⁻²), None when the record does not support it (see `k2_reason`).
    pub k2_over_m: Option<Estimate>,
    /// k2/k1, likewise.
    pub ratio: Option<Estimate>,
    /// Why k2 is not given.
    pub k2_reason: Option<String>,
    /// The equipartition k1/m and k2/m, when they can be formed.
    pub equipartition: Option<(Estimate, Estimate)>,
    /// The spectral and equipartition estimates differ by more than 3 combined errors
    /// (false when the equipartition ones cannot be formed).
    pub disagree: bool,
    /// Modes set aside from the joint fit as outliers (residual beyond [`CLIP_Z`]
    /// standard errors), with their residual in standard errors.
    pub set_aside: Vec<(ModePoint, f64)>,
    /// The k2/k1 at which a fixed or free lattice's normal modes were taken (None for
    /// periodic records, whose Bloch modes do not depend on it).
    pub trial_ratio: Option<f64>,
}

/// A mode whose frequency misses the joint fit by more than this many standard errors
/// is set aside (the worst first, refitting after each, at most a tenth of the modes):
/// for 100 modes with Gaussian errors a residual beyond 5σ happens with probability
/// 6e-5, so what is set aside is something the record's noise cannot explain — for a
/// camera, pixel locking at the wavevector where the lattice aliases the pixel grid
/// (there the localization bias is a static pattern that the periodogram's peak picks
/// at ~0 Hz instead of the mode).
pub const CLIP_Z: f64 = 5.0;

/// The joint fit with outliers set aside: (k/m values, covariance, χ²/dof, indices of
/// the rows set aside with their residuals in standard errors of the frequency).
///
/// Outliers are found in frequency, z = (ω − ω_fit)/σ_ω, against a fit whose weights
/// come from the fitted frequencies (σ(ω²) = 2 ω_fit σ_ω, starting unweighted): with
/// the measured ω in the weights, a mode wrongly measured near 0 Hz would carry a tiny
/// σ(ω²) and pull the fit onto itself. The values returned are the usual weighted fit
/// of the modes kept, so a record without outliers gets exactly that fit.
#[allow(clippy::type_complexity)]
fn clipped_fit(
    rows: &[(f64, f64, f64, f64)],
) -> Option<([f64; 2], [[f64; 2]; 2], f64, Vec<(usize, f64)>)> {
    // σ_ω of each row from σ(ω²) = 2 ω σ_ω at the measured ω.
    let sigma_omega: Vec<f64> = rows
        .iter()
        .map(|r| r.3 / (2.0 * r.2.max(0.0).sqrt()))
        .collect();
    let mut keep: Vec<usize> = (0..rows.len()).collect();
    let mut aside = Vec::new();
    loop {
        let predicted =
            |x: [f64; 2], i: usize| (rows[i].0 * x[0] + rows[i].1 * x[1]).max(0.0).sqrt();
        let with = |sig: &dyn Fn(usize) -> f64| -> Vec<(f64, f64, f64, f64)> {
            keep.iter()
                .map(|&i| (rows[i].0, rows[i].1, rows[i].2, sig(i)))
                .collect()
        };
        let (mut x, _, _) = two_parameter_fit(&with(&|_| 1.0))?;
        for _ in 0..3 {
            let xs = x;
            let sig = |i: usize| (2.0 * predicted(xs, i) * sigma_omega[i]).max(f64::MIN_POSITIVE);
            x = two_parameter_fit(&with(&sig))?.0;
        }
        let worst = keep
            .iter()
            .enumerate()
            .map(|(pos, &i)| {
                let z = (rows[i].2.max(0.0).sqrt() - predicted(x, i)).abs() / sigma_omega[i];
                (pos, z)
            })
            .max_by(|p, q| p.1.total_cmp(&q.1));
        match worst {
            Some((pos, z)) if z > CLIP_Z && aside.len() < rows.len() / 10 => {
                aside.push((keep.remove(pos), z));
            }
            _ => {
                let (x, c, chi2) = two_parameter_fit(&with(&|i| rows[i].3))?;
                return Some((x, c, chi2, aside));
            }
        }
    }
}

/// The modes on the symmetry lines of an n x n periodic lattice: (line, looks of
/// (q, p), real-valued). Looks are the star members at the same frequency.
#[allow(clippy::type_complexity)]
fn modes(n: usize, a: f64) -> Vec<(Line, Vec<([f64; 2], [f64; 2])>, bool)> {
    let dq = 2.0 * PI / (n as f64 * a);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut out = Vec::new();
    let half = n / 2;
    for j in 1..=half {
        let q = j as f64 * dq;
        let edge = 2 * j == n;
        // Γ–X: L along the axis, T across; the star (q, 0) and (0, q).
        out.push((
            Line::GammaX,
            vec![([q, 0.0], [1.0, 0.0]), ([0.0, q], [0.0, 1.0])],
            edge,
        ));
        out.push((
            Line::GammaX,
            vec![([q, 0.0], [0.0, 1.0]), ([0.0, q], [1.0, 0.0])],
            edge,
        ));
        // Γ–M: L along (1,1), T along (1,−1); the star (q, q) and (q, −q).
        out.push((
            Line::GammaM,
            vec![([q, q], [s, s]), ([q, -q], [s, -s])],
            edge,
        ));
        // At M (j = n/2) the two polarizations are one degenerate pair: the L entry
        // above already holds both as its looks.
        if !edge {
            out.push((
                Line::GammaM,
                vec![([q, q], [s, -s]), ([q, -q], [s, s])],
                edge,
            ));
        }
    }
    if n.is_multiple_of(2) {
        let qx = half as f64 * dq;
        for j in 1..half {
            let q = j as f64 * dq;
            // X–M: polarizations along x and y; the star (π/a, q) and (q, π/a).
            out.push((
                Line::XM,
                vec![([qx, q], [1.0, 0.0]), ([q, qx], [0.0, 1.0])],
                false,
            ));
            out.push((
                Line::XM,
                vec![([qx, q], [0.0, 1.0]), ([q, qx], [1.0, 0.0])],
                false,
            ));
        }
    }
    out
}

/// pᵀ D(q) p of `lattice` (s⁻²).
fn projected(lattice: &Lattice, q: [f64; 2], p: [f64; 2]) -> f64 {
    let [dxx, dxy, dyy] = dynamical_matrix(lattice, q);
    p[0] * p[0] * dxx + 2.0 * p[0] * p[1] * dxy + p[1] * p[1] * dyy
}

/// Weighted least squares of y_i = α_i x₁ + β_i x₂ with errors σ_i: (x, covariance,
/// χ²/dof); the covariance scaled by χ²/dof when that exceeds 1. None when singular.
#[allow(clippy::type_complexity)]
fn two_parameter_fit(rows: &[(f64, f64, f64, f64)]) -> Option<([f64; 2], [[f64; 2]; 2], f64)> {
    let (mut saa, mut sab, mut sbb, mut say, mut sby) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(a, b, y, s) in rows {
        let w = 1.0 / (s * s);
        saa += w * a * a;
        sab += w * a * b;
        sbb += w * b * b;
        say += w * a * y;
        sby += w * b * y;
    }
    let det = saa * sbb - sab * sab;
    if det.is_nan() || det <= 1e-12 * saa * sbb || rows.len() < 2 {
        return None;
    }
    let x = [(sbb * say - sab * sby) / det, (saa * sby - sab * say) / det];
    let chi2: f64 = rows
        .iter()
        .map(|&(a, b, y, s)| ((y - a * x[0] - b * x[1]) / s).powi(2))
        .sum();
    let dof = rows.len().saturating_sub(2).max(1) as f64;
    let scale = (chi2 / dof).max(1.0);
    let cov = [
        [scale * sbb / det, -scale * sab / det],
        [-scale * sab / det, scale * saa / det],
    ];
    Some((x, cov, chi2 / dof))
}

impl SpringFit {
    /// f_BZ = √(k1/m)/π (Hz) and its error σ_k1/(2π² f_BZ), from the joint fit's k1/m.
    pub fn f_bz_hz(&self) -> (f64, f64) {
        f_bz_of(self.k1_over_m)
    }
}

/// f_BZ = √(k1/m)/π (Hz) of a k1/m estimate and its error σ_k1/(2π² f_BZ).
pub fn f_bz_of(k1_over_m: Estimate) -> (f64, f64) {
    let f = k1_over_m.value.max(0.0).sqrt() / PI;
    (f, k1_over_m.stderr / (2.0 * PI * PI * f))
}

/// Trial k2/k1 at which a fixed or free lattice's modes are first taken.
pub const START_RATIO: f64 = 0.5;

/// Most times a fixed or free lattice's modes are retaken at the fitted ratio.
pub const MAX_ITERATIONS: usize = 8;

/// Most modes a round that moves a bounded lattice's trial ratio fits (the last round
/// fits all): the ratio's error from 256 modes is a few times the full set's, and the
/// Rayleigh quotient's O(δ²) makes the remaining offset of the mode shapes negligible.
const SEARCH_MODES: usize = 256;

/// Largest trial k2/k1 (the scene's own bound on coupling.next_nearest_ratio).
const MAX_RATIO: f64 = 1e6;

/// Fit k1/m and k2/m to a trajectory (see the module docs): periodic from the Bloch
/// modes on the symmetry lines, fixed and free from the normal modes, retaken at the
/// fitted ratio until it moves by less than three standard errors
/// ([`super::finite`]).
pub fn fit_springs(traj: &Trajectory) -> Result<SpringFit, FitError> {
    super::check_samples(traj)?;
    if traj.boundary == crate::lattice::Boundary::Periodic {
        return joint_fit(bloch_points(traj)).map(|f| f.0);
    }
    // The rounds that move the trial ratio use a sample of at most ~SEARCH_MODES modes
    // (every stride-th); the last round, at the settled ratio, uses them all.
    let modes = traj.sites.len() * 2;
    let stride = modes.div_ceil(SEARCH_MODES).max(1);
    let points = |trial: f64, stride: usize| super::finite::normal_mode_points(traj, trial, stride);
    let mut trial = START_RATIO;
    let (mut fit, mut next) = joint_fit(points(trial, stride)?)?;
    for _ in 0..MAX_ITERATIONS {
        let Some(r) = next.filter(|&r| r > 0.0 && r < MAX_RATIO) else {
            break;
        };
        // Settled: the modes were taken within three error bars of the search round's
        // answer (or, unresolved, within 1e-3 of it). Closer is neither reachable nor
        // needed: a search round's sample of modes changes as the modes reorder with
        // the ratio, which moves its estimate by 1–2 error bars from round to round,
        // while the final fit barely feels the trial (the shapes' bias is O(δ²)). On a
        // 34 x 34 fixed record (k2/k1 = 0.37, final error 0.0003) final fits with the
        // modes taken at 0.35, 0.36, 0.367, 0.3697 and 0.39 agreed within 0.3 error bars.
        let tolerance = fit.ratio.map_or(1e-3 * r, |e| 3.0 * e.stderr);
        if (r - trial).abs() <= tolerance {
            break;
        }
        trial = r;
        (fit, next) = joint_fit(points(trial, stride)?)?;
    }
    if stride > 1 {
        fit = joint_fit(points(trial, 1)?)?.0;
    }
    fit.trial_ratio = Some(trial);
    Ok(fit)
}

/// Every resolved Bloch mode of a periodic record on the symmetry lines: (line
/// variance, point).
fn bloch_points(traj: &Trajectory) -> Vec<(f64, ModePoint)> {
    let dt = 1.0 / traj.sample_hz;
    let (l1, l2) = (
        super::finite::unit(traj, 1.0, 0.0),
        super::finite::unit(traj, 0.0, 1.0),
    );
    let velocities = traj.velocities.as_ref().map(|v| Trajectory {
        displacements: v.clone(),
        velocities: None,
        ..traj.clone()
    });
    modes(traj.size, traj.spacing)
        .into_par_iter()
        .filter_map(|(line, looks, edge)| {
            let series: Vec<Vec<Complex64>> = looks
                .iter()
                .map(|&(q, p)| mode_amplitudes(traj, q, p))
                .collect();
            let refs: Vec<&Vec<Complex64>> = series.iter().collect();
            let m = whittle_fit(&refs, dt, edge)?;
            if !resolved(&m) {
                return None;
            }
            let eq = match &velocities {
                Some(vt) => {
                    let vs: Vec<Vec<Complex64>> = looks
                        .iter()
                        .map(|&(q, p)| mode_amplitudes(vt, q, p))
                        .collect();
                    let vrefs: Vec<&Vec<Complex64>> = vs.iter().collect();
                    equipartition_velocity(&refs, &vrefs)
                }
                None => equipartition_differences(&refs, dt),
            };
            let (q, p) = looks[0];
            Some((
                m.variance,
                ModePoint {
                    line,
                    q,
                    polarization: p,
                    mode: None,
                    alpha: projected(&l1, q, p),
                    beta: projected(&l2, q, p),
                    frequency_hz: m.omega / (2.0 * PI),
                    frequency_stderr_hz: m.omega_stderr / (2.0 * PI),
                    equipartition_hz: eq.map(|(w, s)| (w / (2.0 * PI), s / (2.0 * PI))),
                },
            ))
        })
        .collect()
}

/// The joint fit of both ratios to the resolved modes `fitted` (line variance, point),
/// and the fitted k2/k1 even where the record does not support it.
fn joint_fit(fitted: Vec<(f64, ModePoint)>) -> Result<(SpringFit, Option<f64>), FitError> {
    let strongest = fitted.iter().map(|f| f.0).fold(0.0, f64::max);
    let points: Vec<ModePoint> = fitted
        .into_iter()
        .filter(|f| f.0 > MIN_RELATIVE_VARIANCE * strongest)
        .map(|f| f.1)
        .collect();
    if points.is_empty() {
        return Err(FitError::Nothing);
    }
    let indexed =
        |freq: &dyn Fn(&ModePoint) -> Option<(f64, f64)>| -> Vec<(usize, (f64, f64, f64, f64))> {
            points
                .iter()
                .enumerate()
                .filter_map(|(i, p)| {
                    let (f, s) = freq(p)?;
                    let w = 2.0 * PI * f;
                    (s > 0.0 && s.is_finite())
                        .then_some((i, (p.alpha, p.beta, w * w, 2.0 * w * 2.0 * PI * s)))
                })
                .collect()
        };
    let rows = |freq: &dyn Fn(&ModePoint) -> Option<(f64, f64)>| -> Vec<(f64, f64, f64, f64)> {
        indexed(freq).into_iter().map(|r| r.1).collect()
    };
    let spectral_indexed = indexed(&|p| Some((p.frequency_hz, p.frequency_stderr_hz)));
    let spectral: Vec<(f64, f64, f64, f64)> = spectral_indexed.iter().map(|r| r.1).collect();
    let amax = points.iter().map(|p| p.alpha.abs()).fold(0.0, f64::max);
    let feeling_k2 = points.iter().filter(|p| p.beta.abs() > 0.1 * amax).count();
    let estimate = |x: f64, var: f64, chi2: f64| Estimate {
        value: x,
        stderr: var.max(0.0).sqrt(),
        chi2_dof: chi2,
    };
    let joint = if feeling_k2 >= MIN_K2_MODES {
        clipped_fit(&spectral)
    } else {
        None
    };
    let set_aside: Vec<(ModePoint, f64)> = joint
        .as_ref()
        .map(|j| {
            j.3.iter()
                .map(|&(row, z)| (points[spectral_indexed[row].0], z))
                .collect()
        })
        .unwrap_or_default();
    let used = spectral.len() - set_aside.len();
    // The fit's k2/k1 whether or not the record supports it: where a bounded lattice's
    // modes are taken next (at a wrong trial ratio the modes misfit ω²).
    let raw_ratio = joint
        .as_ref()
        .map(|j| j.0[1] / j.0[0])
        .filter(|r| r.is_finite());
    let (k1_over_m, k2_over_m, ratio, k2_reason) = match joint.map(|j| (j.0, j.1, j.2)) {
        Some((x, c, chi2)) => {
            let r = x[1] / x[0];
            let var_r = r
                * r
                * (c[1][1] / (x[1] * x[1]) + c[0][0] / (x[0] * x[0])
                    - 2.0 * c[0][1] / (x[0] * x[1]));
            let k2 = estimate(x[1], c[1][1], chi2);
            // Support: the modes must follow ω²(q), and k2 stand out of its own error.
            if chi2 > MAX_CHI2_DOF {
                (
                    estimate(x[0], c[0][0], chi2),
                    None,
                    None,
                    Some(format!(
                        "the {used} modes do not follow the lattice's ω²(q) (χ²/dof = {chi2:.3e} > {MAX_CHI2_DOF}): not thermal normal modes, k2 is not given"
                    )),
                )
            } else if k2.stderr.is_finite() && k2.stderr < 0.5 * k2.value.abs() {
                (
                    estimate(x[0], c[0][0], chi2),
                    Some(k2),
                    Some(estimate(r, var_r, chi2)),
                    None,
                )
            } else {
                (
                    estimate(x[0], c[0][0], chi2),
                    None,
                    None,
                    Some(format!(
                        "k2/m = {:.3e} ± {:.3e} s⁻² is not resolved (error above half the value)",
                        k2.value, k2.stderr
                    )),
                )
            }
        }
        None => {
            // k1/m alone from the modes that do not feel k2.
            let only: Vec<(f64, f64, f64, f64)> = spectral
                .iter()
                .filter(|r| r.1.abs() <= 0.1 * amax)
                .copied()
                .collect();
            let (num, den) = only.iter().fold((0.0, 0.0), |(n, d), &(a, _, y, s)| {
                (n + a * y / (s * s), d + a * a / (s * s))
            });
            let k1 = if den > 0.0 { num / den } else { f64::NAN };
            (
                estimate(k1, 1.0 / den, f64::NAN),
                None,
                None,
                Some(if feeling_k2 >= MIN_K2_MODES {
                    format!(
                        "the joint fit of the {} resolved modes is singular (their α, β do not separate k1 from k2): k2 is not given",
                        spectral.len()
                    )
                } else {
                    format!(
                        "only {feeling_k2} resolved mode(s) feel k2 (at least {MIN_K2_MODES} needed; the (1,1)_T branch does not depend on it): k2 is not given"
                    )
                }),
            )
        }
    };
    // The equipartition check uses the same modes as the spectral fit.
    let aside_points: Vec<ModePoint> = set_aside.iter().map(|a| a.0).collect();
    let equipartition = two_parameter_fit(&rows(&|p| {
        p.equipartition_hz.filter(|_| !aside_points.contains(p))
    }))
    .filter(|_| feeling_k2 >= MIN_K2_MODES)
    .map(|(x, c, chi2)| (estimate(x[0], c[0][0], chi2), estimate(x[1], c[1][1], chi2)));
    let differs =
        |a: &Estimate, b: &Estimate| (a.value - b.value).abs() > 3.0 * a.stderr.hypot(b.stderr);
    let disagree = match (&equipartition, &k2_over_m) {
        (Some((e1, e2)), Some(k2)) => differs(&k1_over_m, e1) || differs(k2, e2),
        (Some((e1, _)), None) => differs(&k1_over_m, e1),
        // No independent estimate, nothing to disagree with (a caveat says so).
        (None, _) => false,
    };
    Ok((
        SpringFit {
            points,
            k1_over_m,
            k2_over_m,
            ratio,
            k2_reason,
            equipartition,
            disagree,
            set_aside,
            trial_ratio: None,
        },
        raw_ratio,
    ))
}
