//! The paper's 1D model: (1,1) rows of the square lattice, each moving rigidly
//! transverse to itself, harmonically coupled to the neighbouring rows.
//!
//! Rows are spaced d = a/√2 apart; with row spring K and row mass M, K/M = k1/m, and the
//! dispersion is `ω = 2 √(K/M) |sin(k d / 2)|` — identical to the 2D (1,1)_T branch
//! `f = f_BZ |sin(k a/(2√2))|`, f_BZ = √(4 k1/m)/(2π). For N rows the normal modes are
//! (j indexes the modes, ω_BZ = 2√(K/M)):
//! - periodic: ω_j = ω_BZ |sin(π j / N)|, j = 0..N−1 (k_j = 2π j/(N d) = j 4π/(√2 a N));
//! - fixed (rows beyond the ends held at rest): ω_j = ω_BZ sin(π j / (2(N+1))), j = 1..N;
//! - free (no rows beyond the ends): ω_j = ω_BZ sin(π j / (2N)), j = 0..N−1.

use super::ModesError;
use crate::lattice::Boundary;
use faer::{Mat, Par};
use std::f64::consts::{PI, SQRT_2};

/// A chain of N transverse (1,1) rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowChain {
    /// Number of rows N (≥ 2).
    pub rows: usize,
    /// K/M = k1/m, in s⁻².
    pub spring_per_mass: f64,
    /// Row spacing d = a/√2.
    pub row_spacing: f64,
    /// Boundary at the two ends.
    pub boundary: Boundary,
}

impl RowChain {
    /// The chain standing for a lattice of constant `spacing` with springs k1 and mass m.
    pub fn from_lattice(rows: usize, k1: f64, mass: f64, spacing: f64, boundary: Boundary) -> Self {
        RowChain {
            rows,
            spring_per_mass: k1 / mass,
            row_spacing: spacing / SQRT_2,
            boundary,
        }
    }

    /// Zone-edge angular frequency ω_BZ = 2 √(K/M).
    pub fn omega_bz(&self) -> f64 {
        2.0 * self.spring_per_mass.sqrt()
    }

    /// Dispersion ω(k) = ω_BZ |sin(k d/2)| of the infinite chain, k in inverse length units.
    pub fn omega(&self, k: f64) -> f64 {
        self.omega_bz() * (0.5 * k * self.row_spacing).sin().abs()
    }

    /// The N normal-mode angular frequencies in closed form, ascending.
    pub fn omegas(&self) -> Vec<f64> {
        let n = self.rows as f64;
        let w = self.omega_bz();
        let mut out: Vec<f64> = match self.boundary {
            Boundary::Periodic => (0..self.rows)
                .map(|j| w * (PI * j as f64 / n).sin().abs())
                .collect(),
            Boundary::Fixed => (1..=self.rows)
                .map(|j| w * (PI * j as f64 / (2.0 * (n + 1.0))).sin())
                .collect(),
            Boundary::Free => (0..self.rows)
                .map(|j| w * (PI * j as f64 / (2.0 * n)).sin())
                .collect(),
        };
        out.sort_by(f64::total_cmp);
        out
    }

    /// The N x N dynamical matrix (s⁻²) of the chain with its boundary.
    pub fn dynamical_matrix(&self) -> Mat<f64> {
        let n = self.rows;
        let g = self.spring_per_mass;
        let mut d = Mat::<f64>::zeros(n, n);
        let mut bond = |i: usize, j: Option<usize>| {
            d[(i, i)] += g;
            if let Some(j) = j {
                d[(j, j)] += g;
                d[(i, j)] -= g;
                d[(j, i)] -= g;
            }
        };
        for i in 0..n - 1 {
            bond(i, Some(i + 1));
        }
        match self.boundary {
            Boundary::Periodic => bond(n - 1, Some(0)),
            Boundary::Fixed => {
                bond(0, None);
                bond(n - 1, None);
            }
            Boundary::Free => {}
        }
        d
    }

    /// The N angular frequencies from the dense matrix (faer), ascending — the
    /// numerical twin of [`RowChain::omegas`].
    pub fn omegas_dense(&self) -> Result<Vec<f64>, ModesError> {
        let (w2, _) =
            super::dense::symmetric_eigen(self.dynamical_matrix().as_ref(), false, Par::Seq)?;
        Ok(w2.into_iter().map(|x| x.max(0.0).sqrt()).collect())
    }
}
