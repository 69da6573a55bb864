//! Dense normal modes of a finite lattice: the dynamical matrix D = K/m and its
//! symmetric eigendecomposition with faer.
//!
//! The stiffness matrix K (2N x 2N, N = n² sites) collects, for every bond with unit
//! vector e and spring k, the 2 x 2 block k e eᵀ at (i,i) and (j,j) and −k e eᵀ at
//! (i,j) and (j,i); a bond to a fixed anchor contributes only its (i,i) block. The
//! equations of motion are m ü = −K u, so the eigenvalues of D = K/m are ω² (s⁻²).
//!
//! This module is the plain, obviously-correct path: build the full matrix, hand it to
//! faer. [`super::symmetry`] is the fast path used in production; the tests hold the
//! two to the same eigenvalues.

use super::ModesError;
use crate::lattice::{Lattice, Partner};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::{Mat, MatRef, Par};

/// One (possibly repeated) entry K[row, col] += value of the stiffness matrix.
pub type Entry = (usize, usize, f64);

/// The nonzero entries of K, block by block; repeated (row, col) pairs add up.
pub fn stiffness_entries(lattice: &Lattice) -> Vec<Entry> {
    let bonds = lattice.bonds();
    let mut out = Vec::with_capacity(16 * bonds.len());
    for b in &bonds {
        let k = lattice.springs.of(b.kind);
        let e = b.unit();
        for r in 0..2 {
            for c in 0..2 {
                let w = k * e[r] * e[c];
                out.push((2 * b.i + r, 2 * b.i + c, w));
                if let Partner::Site(j) = b.partner {
                    out.push((2 * j + r, 2 * j + c, w));
                    out.push((2 * b.i + r, 2 * j + c, -w));
                    out.push((2 * j + r, 2 * b.i + c, -w));
                }
            }
        }
    }
    out
}

/// The full dense dynamical matrix D = K/m (2N x 2N, s⁻²).
pub fn dynamical_matrix(lattice: &Lattice) -> Mat<f64> {
    let dof = lattice.dof();
    let mut d = Mat::<f64>::zeros(dof, dof);
    let inv_m = 1.0 / lattice.mass;
    for (r, c, w) in stiffness_entries(lattice) {
        d[(r, c)] += w * inv_m;
    }
    d
}

/// Eigenvalues (ascending) and, if asked, orthonormal eigenvectors (columns) of a
/// symmetric matrix, with faer's self-adjoint solver on `par` threads.
pub fn symmetric_eigen(
    matrix: MatRef<'_, f64>,
    vectors: bool,
    par: Par,
) -> Result<(Vec<f64>, Option<Mat<f64>>), ModesError> {
    let n = matrix.nrows();
    let want = if vectors {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = vectors.then(|| Mat::<f64>::zeros(n, n));
    let mut buffer = MemBuffer::new(self_adjoint_evd_scratch::<f64>(
        n,
        want,
        par,
        Default::default(),
    ));
    self_adjoint_evd(
        matrix,
        s.as_mut(),
        u.as_mut().map(|u| u.as_mut()),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|e| ModesError::NoConvergence(format!("{e:?}")))?;
    let values = s.column_vector().iter().copied().collect();
    Ok((values, u))
}

/// Normal modes of the whole lattice from the unreduced dense matrix — the slow twin
/// of [`super::finite_modes`].
pub fn unreduced_modes(
    lattice: &Lattice,
    vectors: bool,
    par: Par,
) -> Result<(Vec<f64>, Option<Mat<f64>>), ModesError> {
    symmetric_eigen(dynamical_matrix(lattice).as_ref(), vectors, par)
}
