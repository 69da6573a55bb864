//! The modes a forcing analysis works on: every normal mode with its γ_M weight and
//! initial amplitude, and the drive that turns each into a damped Mathieu oscillator.

use crate::dynamics::Forcing;
use crate::floquet::Hill;
use crate::lattice::{Boundary, Lattice};
use crate::modes::{self, bloch, path, ModesError};
use crate::observe;
use std::f64::consts::PI;

/// One normal mode as the excitation analysis needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeInfo {
    /// ω in s⁻¹.
    pub omega: f64,
    /// G_k: γ_M per unit x_k² (a⁻² per length²).
    pub weight: f64,
    /// Deterministic initial amplitude x_k(0) (ẋ_k(0) = 0).
    pub x0: f64,
    /// j if this is the (1,1)_T mode k_j = j 4π/(√2 a n) of a periodic lattice.
    pub k_index: Option<usize>,
    /// The Bloch wavevector (qx, qy) of a periodic lattice's mode, in 1/(length unit of
    /// the spacing), folded into the first zone (−π/a, π/a]; None for a fixed or free
    /// lattice, whose normal modes are not Bloch waves.
    pub q: Option<[f64; 2]>,
    /// Its unit polarization (px, py) (None as `q`).
    pub polarization: Option<[f64; 2]>,
}

/// Which branch a mode is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeBranch {
    /// The (1,1)_T branch: q along the diagonal (1,1), polarization along (1,−1).
    Diagonal11T,
    /// Polarization more nearly along q.
    Longitudinal,
    /// Polarization more nearly across q.
    Transverse,
    /// q = 0: a rigid translation of the whole lattice.
    Rigid,
    /// A normal mode of a fixed or free lattice (no wavevector).
    Normal,
}

impl ModeBranch {
    /// The name written in growth.csv and summary.json: `11T`, `L`, `T`, `rigid`,
    /// `normal`.
    pub fn label(self) -> &'static str {
        match self {
            ModeBranch::Diagonal11T => "11T",
            ModeBranch::Longitudinal => "L",
            ModeBranch::Transverse => "T",
            ModeBranch::Rigid => "rigid",
            ModeBranch::Normal => "normal",
        }
    }
}

impl ModeInfo {
    /// The branch of this mode: (1,1)_T when it is one, else longitudinal or transverse
    /// by |p·q̂| against |p×q̂|.
    pub fn branch(&self) -> ModeBranch {
        match (self.k_index, self.q, self.polarization) {
            (Some(_), ..) => ModeBranch::Diagonal11T,
            (None, Some(q), Some(p)) => {
                let norm = q[0].hypot(q[1]);
                if norm == 0.0 {
                    return ModeBranch::Rigid;
                }
                let along = (p[0] * q[0] + p[1] * q[1]).abs() / norm;
                let across = (p[0] * q[1] - p[1] * q[0]).abs() / norm;
                if along >= across {
                    ModeBranch::Longitudinal
                } else {
                    ModeBranch::Transverse
                }
            }
            _ => ModeBranch::Normal,
        }
    }
}

/// q folded into the first zone (−π/a, π/a] per component.
fn first_zone(q: [f64; 2], a: f64) -> [f64; 2] {
    let edge = PI / a;
    q.map(|x| if x > edge { x - 2.0 * edge } else { x })
}

/// The normal modes of `lattice` with their γ_M weights and the projection of the
/// initial displacement `u0` (if any). Periodic: Bloch modes (any n); otherwise the
/// dense eigenmodes (n ≤ 64).
pub fn mode_set(lattice: &Lattice, u0: Option<&[f64]>) -> Result<Vec<ModeInfo>, ModesError> {
    let n = lattice.size;
    let a = lattice.spacing;
    if lattice.boundary == Boundary::Periodic {
        let sites = (n * n) as f64;
        let gamma_m0 = u0.map(|u| observe::lindemann(u, &observe::nearest_pairs(lattice), a));
        let mut out = Vec::with_capacity(2 * n * n);
        for ([jx, jy], q) in bloch::allowed_wavevectors(lattice) {
            let g = (1.0 - (q[0] * a).cos()) + (1.0 - (q[1] * a).cos());
            let m = bloch::modes_at(lattice, q);
            let diagonal = jx == jy && jx <= n / 2;
            for (s, w2) in m.omega_sq.iter().enumerate() {
                let p = m.polarization[s];
                let transverse = diagonal && (p[0] + p[1]).abs() < 1e-9;
                let weight = g / (sites * a * a);
                // A (1,1)_T standing wave is one real mode of the periodic lattice.
                let x0 = match (gamma_m0, transverse) {
                    (Some(g0), true) if weight > 0.0 && g0 > 0.0 => (g0 / weight).sqrt(),
                    _ => 0.0,
                };
                out.push(ModeInfo {
                    omega: w2.max(0.0).sqrt(),
                    weight,
                    x0: if transverse { x0 } else { 0.0 },
                    k_index: transverse.then_some(jx),
                    q: Some(first_zone(q, a)),
                    polarization: Some(p),
                });
            }
        }
        // Only the standing wave's own k carries amplitude (its γ_M is all of u0's).
        if let Some(u) = u0 {
            let power = observe::mode_power_11t(u, lattice);
            for m in &mut out {
                if let Some(j) = m.k_index {
                    if power[j] <= 1e-30 {
                        m.x0 = 0.0;
                    }
                }
            }
        }
        return Ok(out);
    }
    let nm = modes::finite_modes(lattice, true)?;
    // `finite_modes` was asked for vectors, so they are present.
    let v = nm.vectors.as_ref().expect("eigenvectors were requested");
    let pairs = observe::nearest_pairs(lattice);
    let dof = lattice.dof();
    Ok(nm
        .omega_sq
        .iter()
        .enumerate()
        .map(|(k, w2)| {
            let weight = pairs
                .iter()
                .map(|&(p, q)| {
                    (v[(2 * p, k)] - v[(2 * q, k)]).powi(2)
                        + (v[(2 * p + 1, k)] - v[(2 * q + 1, k)]).powi(2)
                })
                .sum::<f64>()
                / (pairs.len().max(1) as f64 * a * a);
            let x0 = u0.map_or(0.0, |u| (0..dof).map(|p| u[p] * v[(p, k)]).sum());
            ModeInfo {
                omega: w2.max(0.0).sqrt(),
                weight,
                x0,
                k_index: None,
                q: None,
                polarization: None,
            }
        })
        .collect())
}

/// The parametric forcing (the lattice ODE's own [`Forcing`]; its phase does not change
/// a Floquet multiplier) and the damping the analysis applies to every mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The spring modulation 1 + h cos(Ω t + ϕ).
    pub forcing: Forcing,
    /// γ in s⁻¹.
    pub gamma: f64,
}

impl Drive {
    /// The damped Mathieu oscillator of a mode of angular frequency ω under this drive.
    pub fn hill(&self, omega: f64) -> Hill {
        Hill {
            omega,
            gamma: self.gamma,
            depth: self.forcing.depth,
            drive: self.forcing.omega,
        }
    }
}

/// The (1,1)_T index of the wavenumber nearest a mode with ω (periodic lattices), for
/// reporting: the j of f_BZ |sin(π j/n)| closest to ω/2π.
pub fn nearest_11t_index(lattice: &Lattice, omega: f64) -> usize {
    let n = lattice.size;
    (0..=n / 2)
        .min_by(|&a, &b| {
            let f = |j: usize| {
                (bloch::branch_11t_hz(lattice, path::k_11t(j, n, lattice.spacing))
                    - omega / (2.0 * PI))
                    .abs()
            };
            f(a).total_cmp(&f(b))
        })
        .unwrap_or(0)
}

/// The distinct non-zero ω of the modes, ascending; values within 1e-12 relative (the
/// rounding of symmetry-equivalent Bloch vectors) count once.
pub fn distinct_frequencies(modes: &[ModeInfo]) -> Vec<f64> {
    let mut omegas: Vec<f64> = modes.iter().map(|m| m.omega).filter(|&w| w > 0.0).collect();
    omegas.sort_by(f64::total_cmp);
    omegas.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
    omegas
}
