//! Normal modes of the lattice.
//!
//! - [`bloch`]: the analytic solution of the periodic lattice, 2 x 2 per wavevector;
//! - [`dense`]: the dense dynamical matrix of any finite lattice, diagonalized by faer;
//! - [`symmetry`]: the same problem split into four mirror blocks (the production path);
//! - [`chain`]: the paper's 1D (1,1)-row chain;
//! - [`path`]: Brillouin-zone paths and the paper's (1,1)_T wavenumbers.
//!
//! [`lattice_omega_sq`] chooses: Bloch for periodic lattices (no eigensolver), mirror
//! blocks otherwise. Frequencies are f = √ω² / (2π) in Hz, ascending.

pub mod bloch;
pub mod chain;
pub mod dense;
pub mod path;
pub mod symmetry;

use crate::lattice::Boundary;
use crate::lattice::Lattice;

/// Largest n accepted by the dense (non-periodic) path: 2 n² = 8192 modes.
pub const MAX_DENSE_SIZE: usize = 64;

/// Relative size below which an eigenvalue counts as a zero mode: |ω²| ≤ ZERO_TOL ω²_max.
/// Rounding in the eigensolver is of order 1e-15 ω²_max; the softest genuine mode of a
/// lattice with k2/k1 ≥ 0.01 and n ≤ 64 is above 1e-6 ω²_max.
pub const ZERO_TOL: f64 = 1e-9;

/// What can go wrong computing modes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    /// The dense path was asked for a lattice too large for it.
    #[error("lattice.size = {size} with boundary = {boundary} needs a dense eigensolver over {dof} modes; the limit is n <= {max}: use boundary = \"periodic\" (analytic Bloch modes, any n) or a smaller lattice")]
    TooLarge {
        /// n.
        size: usize,
        /// The boundary.
        boundary: Boundary,
        /// 2 n².
        dof: usize,
        /// [`MAX_DENSE_SIZE`].
        max: usize,
    },
    /// The eigensolver did not converge.
    #[error("the eigensolver did not converge ({0})")]
    NoConvergence(String),
}

/// Normal modes of a finite lattice: ω² ascending and optionally the eigenvectors.
#[derive(Debug, Clone)]
pub struct NormalModes {
    /// ω² in s⁻², ascending. Zero modes may carry rounding noise of either sign.
    pub omega_sq: Vec<f64>,
    /// Orthonormal eigenvectors as columns (2N x 2N), in the order of `omega_sq`.
    pub vectors: Option<faer::Mat<f64>>,
}

impl NormalModes {
    /// Frequencies f = √max(ω², 0)/(2π) in Hz, ascending.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega_sq
            .iter()
            .map(|&w| bloch::omega_sq_to_hz(w))
            .collect()
    }

    /// Number of zero modes, |ω²| ≤ [`ZERO_TOL`] · max ω².
    pub fn zero_modes(&self) -> usize {
        count_zero_modes(&self.omega_sq)
    }
}

/// Number of entries with |ω²| ≤ [`ZERO_TOL`] · max |ω²|.
pub fn count_zero_modes(omega_sq: &[f64]) -> usize {
    let max = omega_sq.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    omega_sq
        .iter()
        .filter(|w| w.abs() <= ZERO_TOL * max)
        .count()
}

/// Normal modes of a finite lattice of any boundary by the mirror-block fast path.
pub fn finite_modes(lattice: &Lattice, vectors: bool) -> Result<NormalModes, ModesError> {
    check_dense_size(lattice)?;
    let (omega_sq, vectors) = symmetry::reduced_modes(lattice, vectors)?;
    Ok(NormalModes { omega_sq, vectors })
}

/// Error if the lattice is too large for a dense eigensolver.
pub fn check_dense_size(lattice: &Lattice) -> Result<(), ModesError> {
    if lattice.size > MAX_DENSE_SIZE {
        return Err(ModesError::TooLarge {
            size: lattice.size,
            boundary: lattice.boundary,
            dof: lattice.dof(),
            max: MAX_DENSE_SIZE,
        });
    }
    Ok(())
}

/// ω² of all 2 n² modes, ascending: Bloch for periodic lattices (any size, no
/// eigensolver), mirror blocks otherwise.
pub fn lattice_omega_sq(lattice: &Lattice) -> Result<Vec<f64>, ModesError> {
    match lattice.boundary {
        Boundary::Periodic => {
            let mut w = bloch::periodic_omega_sq(lattice);
            w.sort_by(f64::total_cmp);
            Ok(w)
        }
        _ => Ok(finite_modes(lattice, false)?.omega_sq),
    }
}

/// Number of zero modes the boundary implies for a rigid lattice (k2 > 0): two
/// translations for periodic, two translations and a rotation for free, none for fixed.
pub fn rigid_zero_modes(boundary: Boundary) -> usize {
    match boundary {
        Boundary::Periodic => 2,
        Boundary::Free => 3,
        Boundary::Fixed => 0,
    }
}

/// k2/k1 below which the (1,0)_T branch counts as soft: its zone-edge frequency
/// √(k2/m)/π is then below 10% of f_BZ = √(k1/m)/π.
pub const SOFT_RATIO: f64 = 0.01;

/// Physics warnings about a lattice (empty when it is mechanically sound).
///
/// k2 → 0 makes the (1,0)_T branch ω² = (4 k2/m) sin²(qa/2) soft: the square lattice
/// of central springs has no shear rigidity without next-nearest bonds, and at k2 = 0 a
/// whole line of zero modes appears.
pub fn warnings(lattice: &Lattice, omega_sq: Option<&[f64]>) -> Vec<String> {
    let mut out = Vec::new();
    let (k1, k2) = (lattice.springs.k1, lattice.springs.k2);
    if k2 < SOFT_RATIO * k1 {
        let f_x = (k2 / lattice.mass).sqrt() / std::f64::consts::PI;
        out.push(format!(
            "(1,0)_T branch is soft: coupling.next_nearest_ratio = {} gives f_X = {} Hz for (1,0)_T at the zone edge (f_BZ = {} Hz); the lattice has little or no shear rigidity",
            crate::io::sig(k2 / k1, 6),
            crate::io::sig(f_x, 4),
            crate::io::sig(lattice.f_bz_hz(), 4)
        ));
    }
    if let Some(w) = omega_sq {
        let zeros = count_zero_modes(w);
        let rigid = rigid_zero_modes(lattice.boundary);
        if zeros > rigid {
            out.push(format!(
                "{zeros} zero modes where a rigid {} lattice has {rigid}: the extra {} are floppy (mechanism) modes",
                lattice.boundary,
                zeros - rigid
            ));
        }
    }
    out
}
