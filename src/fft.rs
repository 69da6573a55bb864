//! Discrete Fourier transforms of row-major arrays in place (rustfft along every axis,
//! lines in parallel; the result does not depend on the thread count): the numerics that
//! the spectra ([`crate::spectral`]), the camera tracker, the structure measures and the
//! modal tier share. Convention: forward X_k = Σ_n x_n e^{−2πi kn/N}, unnormalised both
//! ways (an inverse after a forward multiplies by the number of elements).

use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftDirection, FftPlanner};
use std::sync::Arc;

/// In-place 2D DFT of an `n0 x n1` row-major array.
pub fn fft2(data: &mut [Complex64], n0: usize, n1: usize, direction: FftDirection) {
    fft_nd(data, &[n0, n1], direction);
}

/// In-place 3D DFT of an `n0 x n1 x n2` row-major array (lines in parallel; the
/// result does not depend on the thread count).
pub fn fft3(data: &mut [Complex64], n0: usize, n1: usize, n2: usize, direction: FftDirection) {
    fft_nd(data, &[n0, n1, n2], direction);
}

/// Lines gathered per work item along a strided axis: adjacent lines are read together
/// so every memory access touches `BLOCK` consecutive elements.
const BLOCK: usize = 16;

/// In-place n-dimensional DFT over every axis of a row-major array of `shape`.
pub fn fft_nd(data: &mut [Complex64], shape: &[usize], direction: FftDirection) {
    let total: usize = shape.iter().product();
    assert_eq!(data.len(), total, "fft shape");
    if total == 0 {
        return;
    }
    let mut planner = FftPlanner::<f64>::new();
    for axis in 0..shape.len() {
        let len = shape[axis];
        if len <= 1 {
            continue;
        }
        let fft = planner.plan_fft(len, direction);
        let stride: usize = shape[axis + 1..].iter().product();
        if stride == 1 {
            data.par_chunks_mut(len * 64).for_each(|rows| {
                let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
                for row in rows.chunks_exact_mut(len) {
                    fft.process_with_scratch(row, &mut scratch);
                }
            });
        } else {
            strided(data, len, stride, &fft);
        }
    }
}

/// Transform every line of length `len` and element stride `stride`: the array is a
/// sequence of slabs `len x stride`; within a slab, blocks of BLOCK adjacent lines are
/// gathered into a buffer (line-major), transformed and scattered back.
fn strided(data: &mut [Complex64], len: usize, stride: usize, fft: &Arc<dyn Fft<f64>>) {
    data.par_chunks_mut(len * stride).for_each(|slab| {
        let mut buf = vec![Complex64::new(0.0, 0.0); len * BLOCK];
        let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let mut start = 0;
        while start < stride {
            let width = BLOCK.min(stride - start);
            for i in 0..len {
                let src = &slab[i * stride + start..i * stride + start + width];
                for (b, &v) in src.iter().enumerate() {
                    buf[b * len + i] = v;
                }
            }
            for line in buf[..width * len].chunks_exact_mut(len) {
                fft.process_with_scratch(line, &mut scratch);
            }
            for i in 0..len {
                let dst = &mut slab[i * stride + start..i * stride + start + width];
                for (b, d) in dst.iter_mut().enumerate() {
                    *d = buf[b * len + i];
                }
            }
            start += width;
        }
    });
}
