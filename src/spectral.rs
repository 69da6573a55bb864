//! Discrete Fourier transforms of lattice fields, built from rustfft's 1D transforms.
//!
//! Convention (rustfft's): forward `X(k) = Σ_j x(j) e^{−2πi jk/n}`, inverse
//! `x(j) = Σ_k X(k) e^{+2πi jk/n}` without the 1/n, which callers apply.

use rustfft::num_complex::Complex64;
use rustfft::{FftDirection, FftPlanner};

/// In-place 2D DFT of an `n0 x n1` row-major array (element (i0, i1) at `i0 * n1 + i1`):
/// 1D transforms along rows, then along columns (through a transpose).
pub fn fft2(data: &mut [Complex64], n0: usize, n1: usize, direction: FftDirection) {
    assert_eq!(data.len(), n0 * n1, "fft2 shape");
    let mut planner = FftPlanner::<f64>::new();
    let rows = planner.plan_fft(n1, direction);
    rows.process(data);
    let mut t = vec![Complex64::new(0.0, 0.0); n0 * n1];
    transpose(data, &mut t, n0, n1);
    let cols = planner.plan_fft(n0, direction);
    cols.process(&mut t);
    transpose(&t, data, n1, n0);
}

/// `dst[c * rows + r] = src[r * cols + c]`.
fn transpose(src: &[Complex64], dst: &mut [Complex64], rows: usize, cols: usize) {
    for r in 0..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}
