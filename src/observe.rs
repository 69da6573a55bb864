//! Observables of a lattice state or of a whole [`Trajectory`], whatever made it.
//!
//! **Lindemann ratio** (2D form, the paper's definition; finite in 2D unlike ⟨u²⟩):
//! `γ_M = ⟨|u_m − u_n|²⟩ / a²`, the average over all nearest-neighbour pairs (m, n) of
//! sites of the block (for a fixed boundary, pairs with the resting ring are not
//! counted). Melting when γ_M passes ≈ 0.1. Other papers use ⟨|u_m − u_n|²⟩/(2a²) and
//! a threshold of 0.033 — divide this γ_M by 2 to compare. [`LINDEMANN_DEFINITION`]
//! is printed in every output that reports γ_M.
//!
//! **(1,1)_T mode power**: for wavenumber k_j = j 4π/(√2 a n) along (1,1),
//! `A_j = (1/N) Σ_i (p·u_i) e^{−i q_j·R_i}` with q_j = k_j (1,1)/√2, p = (1,−1)/√2;
//! the power is the mean-square transverse displacement carried by ±k_j,
//! `P_j = 2|A_j|²` (0 < j < n/2) and `|A_j|²` (j = 0, n/2), in a² — a standing wave
//! u_i = A p cos(q_j·R_i) has P_j = A²/2 (A²: j = 0, n/2).

use crate::dynamics::System;
use crate::lattice::Boundary;
use crate::lattice::{BondKind, Lattice, Partner};
use crate::modes::{self, bloch, ModesError};
use crate::trajectory::Trajectory;

/// The definition printed with every γ_M.
pub const LINDEMANN_DEFINITION: &str = "gamma_M = <|u_m - u_n|^2> / a^2 over all nearest-neighbour pairs (Goldman et al. 2003; melting near 0.1). Papers using <|u_m - u_n|^2>/(2 a^2) quote a threshold of 0.033: divide by 2 to compare.";

/// Nearest-neighbour pairs of sites of the block.
pub fn nearest_pairs(lattice: &Lattice) -> Vec<(usize, usize)> {
    lattice
        .bonds()
        .into_iter()
        .filter(|b| b.kind == BondKind::Nearest)
        .filter_map(|b| match b.partner {
            Partner::Site(j) => Some((b.i, j)),
            Partner::Anchor => None,
        })
        .collect()
}

/// γ_M of one displacement field u (interleaved, 2N) for the given pairs.
pub fn lindemann(u: &[f64], pairs: &[(usize, usize)], spacing: f64) -> f64 {
    if pairs.is_empty() {
        return 0.0;
    }
    let sum: f64 = pairs
        .iter()
        .map(|&(m, n)| {
            let dx = u[2 * m] - u[2 * n];
            let dy = u[2 * m + 1] - u[2 * n + 1];
            dx * dx + dy * dy
        })
        .sum();
    sum / (pairs.len() as f64 * spacing * spacing)
}

/// γ_M(t_k) for every sample of a trajectory.
pub fn lindemann_series(traj: &Trajectory) -> Vec<f64> {
    use rayon::prelude::*;
    let pairs = nearest_pairs(&traj.lattice());
    (0..traj.samples())
        .into_par_iter()
        .map(|k| lindemann(traj.sample(k), &pairs, traj.spacing))
        .collect()
}

/// Total, kinetic and potential energy (m a² s⁻²) of every sample, when the trajectory
/// carries velocities; the springs (and forcing factor) come from `system`.
pub fn energy_series(traj: &Trajectory, system: &System) -> Option<Vec<[f64; 3]>> {
    use rayon::prelude::*;
    traj.velocities.as_ref()?;
    Some(
        (0..traj.samples())
            .into_par_iter()
            .map(|k| sample_energy(traj, system, k))
            .collect(),
    )
}

/// Total, kinetic and potential energy of sample k (a trajectory with velocities).
fn sample_energy(traj: &Trajectory, system: &System, k: usize) -> [f64; 3] {
    let v = traj.velocity_sample(k).unwrap_or(&[]);
    let (kin, pot) = system.energies(traj.sample(k), v, traj.time(k));
    [kin + pot, kin, pot]
}

/// γ_M, the energies and the (1,1)_T powers of every sample of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSeries {
    /// γ_M per sample ([`lindemann_series`]).
    pub lindemann: Vec<f64>,
    /// Total, kinetic and potential energy per sample ([`energy_series`]; empty without
    /// velocities).
    pub energy: Vec<[f64; 3]>,
    /// The (1,1)_T powers, sample-major: n/2 + 1 per sample ([`Power11t::powers`]).
    pub power_11t: Vec<f64>,
}

/// [`SampleSeries`] of `traj` in one pass over its samples (each read once, while it is
/// in cache, by the threads in parallel): the same values, bit for bit, as
/// [`lindemann_series`], [`energy_series`] and [`Power11t::powers`] sample by sample.
pub fn sample_series(traj: &Trajectory, system: &System) -> SampleSeries {
    use rayon::prelude::*;
    let pairs = nearest_pairs(&traj.lattice());
    let projector = Power11t::new(&system.lattice);
    let each: Vec<(f64, Option<[f64; 3]>, Vec<f64>)> = (0..traj.samples())
        .into_par_iter()
        .map(|k| {
            let u = traj.sample(k);
            let energy = traj
                .velocities
                .as_ref()
                .map(|_| sample_energy(traj, system, k));
            (
                lindemann(u, &pairs, traj.spacing),
                energy,
                projector.powers(u),
            )
        })
        .collect();
    let mut series = SampleSeries {
        lindemann: Vec::with_capacity(each.len()),
        energy: Vec::with_capacity(each.len()),
        power_11t: Vec::with_capacity(each.len() * (system.lattice.size / 2 + 1)),
    };
    for (g, e, p) in each {
        series.lindemann.push(g);
        series.energy.extend(e);
        series.power_11t.extend(p);
    }
    series
}

/// (1,1)_T mode powers P_j, j = 0..=n/2, of one displacement field (units a²).
/// For many fields of one lattice, build a [`Power11t`] once.
pub fn mode_power_11t(u: &[f64], lattice: &Lattice) -> Vec<f64> {
    Power11t::new(lattice).powers(u)
}

/// The (1,1)_T projections of a lattice, phases e^{−iq_j·R_i}/N tabulated once:
/// P_j = |A_j|² for j = 0 and n/2, 2|A_j|² otherwise (the ± q pair), A_j = Σ_i
/// (p·u_i) e^{−iq_j·R_i}/N on the (1,1) diagonal.
///
/// q_j lies along (1,1), so a site's phase depends on it only through x_i + y_i: the
/// sites of one anti-diagonal (the same x + y, to the bit) share it, and A_j = Σ_g
/// e^{−iq_j d_g}/N b_g with b_g = Σ_{i ∈ g} p·u_i — 2n − 1 groups on the square lattice
/// instead of n² sites per mode (the same sum, grouped: the powers move by rounding only;
/// the slow twin, [`crate::spectral::project`] over every site, in the unit test).
pub struct Power11t {
    n: usize,
    /// The polarization p (the same for every j).
    p: [f64; 2],
    /// Each site's group.
    group: Vec<usize>,
    /// e^{−iq_j d_g}/N, `[j][g]`.
    phases: Vec<Vec<rustfft::num_complex::Complex64>>,
}

impl Power11t {
    /// Tabulate the phases of `lattice`'s n/2 + 1 (1,1)_T wavevectors.
    pub fn new(lattice: &Lattice) -> Power11t {
        use crate::spectral::{diagonal_phases, Diagonal};
        let n = lattice.size;
        let sites = lattice.sites();
        // Groups by the bits of the diagonal coordinate, numbered in order of first site.
        let mut seen = std::collections::HashMap::new();
        let mut first = Vec::new();
        let group: Vec<usize> = sites
            .iter()
            .enumerate()
            .map(|(i, r)| {
                *seen.entry((r[0] + r[1]).to_bits()).or_insert_with(|| {
                    first.push(i);
                    first.len() - 1
                })
            })
            .collect();
        let tables: Vec<_> = (0..=n / 2)
            .map(|j| diagonal_phases(&sites, n, lattice.spacing, j, Diagonal::Plus))
            .collect();
        let p = tables.first().map_or([0.0; 2], |t| t.0);
        let phases = tables
            .into_iter()
            .map(|(_, all)| first.iter().map(|&i| all[i]).collect())
            .collect();
        Power11t {
            n,
            p,
            group,
            phases,
        }
    }

    /// P_j, j = 0..=n/2, of the displacement field `u` (units a²).
    pub fn powers(&self, u: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; self.phases.first().map_or(0, Vec::len)];
        for (i, &g) in self.group.iter().enumerate() {
            b[g] += self.p[0] * u[2 * i] + self.p[1] * u[2 * i + 1];
        }
        self.phases
            .iter()
            .enumerate()
            .map(|(j, phases)| {
                let a: rustfft::num_complex::Complex64 =
                    phases.iter().zip(&b).map(|(ph, bg)| ph * bg).sum();
                let a2 = a.norm_sqr();
                if j == 0 || 2 * j == self.n {
                    a2
                } else {
                    2.0 * a2
                }
            })
            .collect()
    }
}

/// Exact equilibrium γ_M of the harmonic lattice at k_B T = `temperature`.
///
/// Periodic (Bloch sum): `⟨|u_m − u_n|²⟩ = (k_B T/(m N)) Σ_{q≠0} Σ_s
/// 2(1 − cos q·δ)/ω_s²(q)`, averaged over δ = (a,0) and (0,a). Fixed and free: the
/// same sum over the dense normal modes φ_k, `(k_B T/m) Σ_k (φ_k(m) − φ_k(n))²/ω_k²`,
/// averaged over the nearest-neighbour pairs; zero modes carry no restoring force and
/// are left out (they do not change |u_m − u_n| anyway).
pub fn lindemann_thermal_exact(lattice: &Lattice, temperature: f64) -> Result<f64, ModesError> {
    let a = lattice.spacing;
    let m = lattice.mass;
    if lattice.boundary == Boundary::Periodic {
        let n = lattice.size;
        let max = crate::dynamics::max_bloch_omega(lattice).powi(2);
        let mut sum = 0.0;
        for (_, q) in bloch::allowed_wavevectors(lattice).skip(1) {
            let g = 0.5 * ((1.0 - (q[0] * a).cos()) + (1.0 - (q[1] * a).cos())) * 2.0;
            for w2 in bloch::modes_at(lattice, q).omega_sq {
                if w2 > modes::ZERO_TOL * max {
                    sum += g / w2;
                }
            }
        }
        return Ok(temperature / (m * (n * n) as f64) * sum / (a * a));
    }
    let nm = modes::finite_modes(lattice, true)?;
    // `finite_modes` was asked for vectors, so they are present.
    let v = nm.vectors.as_ref().expect("eigenvectors were requested");
    let pairs = nearest_pairs(lattice);
    let max = nm.omega_sq.last().copied().unwrap_or(0.0);
    let mut sum = 0.0;
    for (k, &w2) in nm.omega_sq.iter().enumerate() {
        if w2 <= modes::ZERO_TOL * max {
            continue;
        }
        let d: f64 = pairs
            .iter()
            .map(|&(p, q)| {
                let dx = v[(2 * p, k)] - v[(2 * q, k)];
                let dy = v[(2 * p + 1, k)] - v[(2 * q + 1, k)];
                dx * dx + dy * dy
            })
            .sum();
        sum += d / w2;
    }
    Ok(temperature / m * sum / (pairs.len().max(1) as f64 * a * a))
}

#[cfg(test)]
mod tests {
    use super::Power11t;
    use crate::lattice::{Boundary, Lattice};

    #[test]
    fn grouped_mode_powers_are_the_projections_over_every_site() {
        // Law: A_j = Σ_i e^{−iq_j·R_i}/N (p·u_i) summed site by site (the slow twin,
        // `spectral::project`) or anti-diagonal by anti-diagonal is one sum in another
        // order: equal to rounding, |ΔA| ≤ 1e-13 Σ_i |p·u_i|/N.
        use crate::spectral::{diagonal_phases, project, Diagonal};
        for boundary in [Boundary::Periodic, Boundary::Free, Boundary::Fixed] {
            for n in [5usize, 16, 34] {
                let l = Lattice::geometry(n, 1.3, boundary);
                let sites = l.sites();
                let mut state = 0x2545_f491_4f6c_dd1du64 ^ n as u64;
                let u: Vec<f64> = (0..2 * n * n)
                    .map(|_| {
                        state ^= state << 13;
                        state ^= state >> 7;
                        state ^= state << 17;
                        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                    })
                    .collect();
                let fast = Power11t::new(&l).powers(&u);
                let scale: f64 = u.iter().map(|x| x.abs()).sum::<f64>() / (n * n) as f64;
                for (j, &pj) in fast.iter().enumerate() {
                    let (p, phases) = diagonal_phases(&sites, n, l.spacing, j, Diagonal::Plus);
                    let a = project(&u, p, &phases).norm();
                    let weight = if j == 0 || 2 * j == n { 1.0 } else { 2.0 };
                    let ours = (pj / weight).sqrt();
                    assert!(
                        (ours - a).abs() <= 1e-13 * scale,
                        "{boundary:?} n = {n}, j = {j}: |A| {ours} against {a}"
                    );
                }
            }
        }
    }
}
