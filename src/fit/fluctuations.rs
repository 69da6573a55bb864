//! The springs from equal-time fluctuations: the estimator of LAMMPS's `fix phonon`,
//! which needs no time resolution at all — it works on a record strobed far below the
//! modes' frequencies, where the spectral fits cannot.
//!
//! For a periodic n x n harmonic lattice in equilibrium at k_B T, with the displacements'
//! lattice Fourier transform ũ(q) = N^(−1/2) Σ_i u_i e^{−i q·R_i} (R_i = a (ix, iy) of
//! the site index i = ix·n + iy), equipartition of the energy (m/2) Σ_q ũ(q)† D(q) ũ(q)
//! gives the 2 x 2 displacement correlation
//!
//! ```text
//! G(q) = ⟨ũ(q) ũ(q)†⟩ = (k_B T/m) D(q)⁻¹,   so   D(q) = (k_B T/m) G(q)⁻¹,
//! ```
//!
//! D(q) the dynamical matrix ([`crate::modes::bloch::dynamical_matrix`], s⁻²), linear in
//! the springs: D(q) = (k1/m) B1(q) + (k2/m) B2(q), B the unit springs' matrices. G is
//! averaged over the record (q ≠ 0: the uniform translation is no spring's), inverted per
//! q, and (k1/m, k2/m) follow by linear least squares over the three entries of every q,
//! each q weighted by 1/tr(B1 + B2)² (G's sampling error is relative, so D's is too).
//! k_B T/m = ⟨|v − v̄|²⟩/2 per site from the velocities where the record has them;
//! otherwise only the shape is measured (G⁻¹ up to the factor k_B T/m), and it is scaled so
//! that √(k1/m)/π equals a given f_BZ (the dynamic fit's), which then carries its error
//! into k1/m and k2/m; k2/k1 is independent of it.
//!
//! Estimates and errors: the jackknife over [`BLOCKS`] consecutive time blocks
//! (correlated samples within a block do not understate the error). G⁻¹ of a mean over ν
//! independent samples is high by about 3/ν (the inverse Wishart's ν/(ν − 3)): a 200 s
//! record at γ = 0.3 s⁻¹ has ν ≈ 60 per q, a bias of several per cent — three times the
//! statistical error of the springs — so every estimate is the jackknife's bias-corrected
//! one, which removes the 1/ν term.

use super::{check_record, Estimate, FitError};
use crate::lattice::Lattice;
use crate::trajectory::Trajectory;
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;

/// Time blocks of the jackknife.
pub const BLOCKS: usize = 10;

/// Where k_B T/m came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Temperature {
    /// ⟨|v − v̄|²⟩/2 per site from the record's velocities (m² s⁻² in units of a²).
    Velocities(Estimate),
    /// No velocities: the shape scaled to this f_BZ (Hz), with its standard error.
    ScaledTo {
        /// f_BZ (Hz) k1/m was scaled to.
        f_bz_hz: f64,
        /// Its standard error (Hz).
        f_bz_stderr_hz: f64,
    },
}

/// The springs from the record's equal-time fluctuations (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FluctuationFit {
    /// k1/m (s⁻²).
    pub k1_over_m: Estimate,
    /// k2/m (s⁻²).
    pub k2_over_m: Estimate,
    /// k2/k1, independent of the temperature.
    pub ratio: Estimate,
    /// Where k_B T/m came from.
    pub temperature: Temperature,
    /// Wavevectors used (q ≠ 0).
    pub wavevectors: usize,
    /// Every used q (inverse length units) with the measured D(q)'s two eigenvalues ω²
    /// (s⁻², ascending), for drawing against the fitted branches.
    pub points: Vec<([f64; 2], [f64; 2])>,
}

/// Per block: Σ_t over its samples of Gxx, Gyy, Re Gxy at every q, the sample count, and
/// Σ |v − v̄|² with its site-sample count.
#[derive(Clone)]
struct BlockSums {
    g: Vec<[f64; 3]>,
    samples: f64,
    v2: f64,
    v_count: f64,
}

impl BlockSums {
    fn zero(q: usize) -> Self {
        BlockSums {
            g: vec![[0.0; 3]; q],
            samples: 0.0,
            v2: 0.0,
            v_count: 0.0,
        }
    }

    fn add(&mut self, o: &BlockSums, sign: f64) {
        for (a, b) in self.g.iter_mut().zip(&o.g) {
            for c in 0..3 {
                a[c] += sign * b[c];
            }
        }
        self.samples += sign * o.samples;
        self.v2 += sign * o.v2;
        self.v_count += sign * o.v_count;
    }
}

/// The lattice Fourier transform of one component of one sample (n x n, 1/√N).
fn transform(field: &[f64], c: usize, n: usize, buf: &mut Vec<Complex64>) {
    buf.clear();
    let scale = 1.0 / (n as f64);
    buf.extend((0..n * n).map(|i| Complex64::new(field[2 * i + c] * scale, 0.0)));
    crate::fft::fft2(buf, n, n, FftDirection::Forward);
}

/// The sums of one block of samples `range`.
fn block_sums(traj: &Trajectory, range: std::ops::Range<usize>) -> BlockSums {
    let n = traj.size;
    let sites = n * n;
    let mut s = BlockSums::zero(sites);
    let (mut ux, mut uy) = (Vec::new(), Vec::new());
    for k in range {
        let u = traj.sample(k);
        transform(u, 0, n, &mut ux);
        transform(u, 1, n, &mut uy);
        for (q, g) in s.g.iter_mut().enumerate() {
            let (x, y) = (ux[q], uy[q]);
            g[0] += x.norm_sqr();
            g[1] += (x * y.conj()).re;
            g[2] += y.norm_sqr();
        }
        s.samples += 1.0;
        if let Some(v) = &traj.velocities {
            let v = &v[2 * sites * k..2 * sites * (k + 1)];
            let mean = [0, 1].map(|c| v.iter().skip(c).step_by(2).sum::<f64>() / sites as f64);
            s.v2 += v
                .chunks_exact(2)
                .map(|w| (w[0] - mean[0]).powi(2) + (w[1] - mean[1]).powi(2))
                .sum::<f64>();
            // The centre-of-mass velocity took 2 of the 2N degrees of freedom.
            s.v_count += 2.0 * (sites as f64 - 1.0);
        }
    }
    s
}

/// The unit springs' dynamical matrices B1(q), B2(q) as [xx, xy, yy].
fn unit_matrices(traj: &Trajectory, q: [f64; 2]) -> [[f64; 3]; 2] {
    let unit = |k1: f64, k2: f64| {
        let mut l = Lattice::geometry(traj.size, traj.spacing, traj.boundary);
        (l.springs.k1, l.springs.k2) = (k1, k2);
        crate::modes::bloch::dynamical_matrix(&l, q)
    };
    [unit(1.0, 0.0), unit(0.0, 1.0)]
}

/// (s k1/m, s k2/m) by weighted least squares from the sums `b` (s = m/(k_B T) · kt, the
/// temperature factor `kt` applied), None when degenerate.
fn springs_from(b: &BlockSums, basis: &[(usize, [[f64; 3]; 2])], kt: f64) -> Option<[f64; 2]> {
    if b.samples <= 0.0 {
        return None;
    }
    let t = b.samples;
    // Normal equations of Σ_q w_q Σ_e (D_e − k1 B1_e − k2 B2_e)², e over xx, √2 xy, yy.
    let (mut a11, mut a12, mut a22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(q, [b1, b2]) in basis {
        let g = b.g[q].map(|x| x / t);
        let det = g[0] * g[2] - g[1] * g[1];
        if det.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        // D = kt G⁻¹.
        let d = [kt * g[2] / det, -kt * g[1] / det, kt * g[0] / det];
        let tr = b1[0] + b1[2] + b2[0] + b2[2];
        let w = 1.0 / (tr * tr);
        for (e, f) in [(0, 1.0), (1, 2.0), (2, 1.0)] {
            a11 += w * f * b1[e] * b1[e];
            a12 += w * f * b1[e] * b2[e];
            a22 += w * f * b2[e] * b2[e];
            r1 += w * f * b1[e] * d[e];
            r2 += w * f * b2[e] * d[e];
        }
    }
    let det = a11 * a22 - a12 * a12;
    (det > 0.0).then(|| [(a22 * r1 - a12 * r2) / det, (a11 * r2 - a12 * r1) / det])
}

/// The jackknife estimate of `full` from its B leave-one-block-out values: bias-corrected,
/// B θ − (B − 1) mean(θ₋ᵦ) (which removes a bias ∝ 1/ν, as G⁻¹'s), and its standard error
/// √((B − 1)/B Σ (θ₋ᵦ − mean)²).
fn jackknife(full: f64, leave: &[f64]) -> Estimate {
    let b = leave.len() as f64;
    let mean = leave.iter().sum::<f64>() / b;
    let var = (b - 1.0) / b * leave.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    Estimate {
        value: b * full - (b - 1.0) * mean,
        stderr: var.sqrt(),
        chi2_dof: f64::NAN,
    }
}

/// The springs from the equal-time fluctuations of a periodic record (module docs);
/// `f_bz` (Hz, with its standard error) scales a record without velocities.
pub fn fluctuation_fit(
    traj: &Trajectory,
    f_bz: Option<(f64, f64)>,
) -> Result<FluctuationFit, FitError> {
    check_record(traj)?;
    let n = traj.size;
    let t = traj.samples();
    if t < BLOCKS {
        return Err(FitError::TooShort(t));
    }
    let with_v = traj.velocities.is_some();
    if !with_v && f_bz.is_none() {
        return Err(FitError::Nothing);
    }
    let blocks: Vec<BlockSums> = {
        use rayon::prelude::*;
        (0..BLOCKS)
            .into_par_iter()
            .map(|b| block_sums(traj, b * t / BLOCKS..(b + 1) * t / BLOCKS))
            .collect()
    };
    let mut total = BlockSums::zero(n * n);
    for b in &blocks {
        total.add(b, 1.0);
    }
    let dq = 2.0 * std::f64::consts::PI / (n as f64 * traj.spacing);
    let wavevector = |q: usize| [(q / n) as f64 * dq, (q % n) as f64 * dq];
    let basis: Vec<(usize, [[f64; 3]; 2])> = (1..n * n)
        .map(|q| (q, unit_matrices(traj, wavevector(q))))
        .collect();
    let kt = |b: &BlockSums| if with_v { b.v2 / b.v_count } else { 1.0 };
    let full = springs_from(&total, &basis, kt(&total)).ok_or(FitError::Nothing)?;
    let leave: Vec<([f64; 2], f64)> = blocks
        .iter()
        .map(|b| {
            let mut rest = total.clone();
            rest.add(b, -1.0);
            springs_from(&rest, &basis, kt(&rest)).map(|k| (k, kt(&rest)))
        })
        .collect::<Option<_>>()
        .ok_or(FitError::Nothing)?;
    let ratio = jackknife(
        full[1] / full[0],
        &leave.iter().map(|(k, _)| k[1] / k[0]).collect::<Vec<_>>(),
    );
    let (k1, k2, temperature) = if with_v {
        let k1 = jackknife(
            full[0],
            &leave.iter().map(|(k, _)| k[0]).collect::<Vec<_>>(),
        );
        let k2 = jackknife(
            full[1],
            &leave.iter().map(|(k, _)| k[1]).collect::<Vec<_>>(),
        );
        let kt_full = kt(&total);
        let kt_est = jackknife(kt_full, &leave.iter().map(|l| l.1).collect::<Vec<_>>());
        (k1, k2, Temperature::Velocities(kt_est))
    } else {
        let (f, sf) = f_bz.unwrap_or((f64::NAN, f64::NAN));
        // k1/m = (π f_BZ)², its relative error twice f_BZ's; k2/m = ratio · k1/m.
        let k1 = (std::f64::consts::PI * f).powi(2);
        let rel = 2.0 * sf / f;
        let k1e = Estimate {
            value: k1,
            stderr: k1 * rel,
            chi2_dof: f64::NAN,
        };
        let k2 = ratio.value * k1;
        let k2e = Estimate {
            value: k2,
            stderr: k2.abs() * ((ratio.stderr / ratio.value).powi(2) + rel * rel).sqrt(),
            chi2_dof: f64::NAN,
        };
        (
            k1e,
            k2e,
            Temperature::ScaledTo {
                f_bz_hz: f,
                f_bz_stderr_hz: sf,
            },
        )
    };
    // Scale of the measured D(q): the temperature, or the factor that sets k1/m.
    let scale = if with_v {
        kt(&total)
    } else {
        k1.value / full[0]
    };
    let tt = total.samples;
    let points = basis
        .iter()
        .map(|&(q, _)| {
            let g = total.g[q].map(|x| x / tt);
            let det = g[0] * g[2] - g[1] * g[1];
            let d = [scale * g[2] / det, -scale * g[1] / det, scale * g[0] / det];
            (wavevector(q), crate::modes::bloch::eigenvalues(d))
        })
        .collect();
    Ok(FluctuationFit {
        k1_over_m: k1,
        k2_over_m: k2,
        ratio,
        temperature,
        wavevectors: basis.len(),
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT route of ũ(q) against the defining sum N^(−1/2) Σ_i u_i e^{−i q·R_i},
    /// R_i = (ix, iy) of i = ix·n + iy, q = 2π (jx, jy)/n at index jx·n + jy (n = 5, not
    /// a power of two): equal to rounding.
    #[test]
    fn the_transform_is_the_lattice_fourier_sum() {
        let n = 5;
        let field: Vec<f64> = (0..2 * n * n)
            .map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.1)
            .collect();
        for c in 0..2 {
            let mut fast = Vec::new();
            transform(&field, c, n, &mut fast);
            for jx in 0..n {
                for jy in 0..n {
                    let slow: Complex64 = (0..n * n)
                        .map(|i| {
                            let phase = -2.0
                                * std::f64::consts::PI
                                * ((jx * (i / n) + jy * (i % n)) as f64)
                                / n as f64;
                            Complex64::from_polar(field[2 * i + c], phase)
                        })
                        .sum::<Complex64>()
                        / (n as f64);
                    assert!((fast[jx * n + jy] - slow).norm() < 1e-12, "{jx} {jy}");
                }
            }
        }
    }
}
