//! The vector kernels of the Dormand–Prince pairs (first-order and Nyström form): the
//! stage combinations out = base + Σ_j c_j x_j in one pass per block, and the error
//! norm's sums Σ (e_i/sc_i)², each summed in a fixed order (the same bits on every
//! build: AVX-512, AVX2 and the portable loop).

/// The error scale sc_i = atol + rtol·max(|y_i|, |y_i,new|) of a step's error norm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ErrorScale {
    /// Absolute tolerance.
    pub atol: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Hairer's sequential sum (one lane, dividing by sc_i), for the step-for-step
    /// comparison with ode_solvers.
    pub sequential: bool,
}

/// Stage combination out = base + Σ c_j x_j (or Σ c_j x_j without a base), per element
/// left to right. With `pre = Some(h)` each term is (x_j·h)·c_j instead (DOPRI5's
/// grouping in Hairer's code). One pass with the sum in a register, for 1 to 18 terms
/// (a stage has at most 15, and [`Terms`] holds 16; the Nyström form adds its two bases).
#[inline(always)]
fn combine_generic(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(f64, &[f64])],
    pre: Option<f64>,
) {
    macro_rules! fixed {
        ($($n:literal)*) => {
            match terms.len() {
                $($n => combine_fixed::<$n>(out, base, terms, pre),)*
                n => unreachable!("{n} terms: a combination has 1 to 18"),
            }
        };
    }
    fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18)
}

/// [`combine_generic`] for exactly N terms: one pass, the running sum in a register.
#[inline(always)]
fn combine_fixed<const N: usize>(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(f64, &[f64])],
    pre: Option<f64>,
) {
    let len = out.len();
    let c: [f64; N] = std::array::from_fn(|j| terms[j].0);
    let x: [&[f64]; N] = std::array::from_fn(|j| &terms[j].1[..len]);
    match (base, pre) {
        (Some(b), None) => {
            let b = &b[..len];
            for i in 0..len {
                let mut acc = b[i];
                for j in 0..N {
                    acc += c[j] * x[j][i];
                }
                out[i] = acc;
            }
        }
        (Some(b), Some(h)) => {
            let b = &b[..len];
            for i in 0..len {
                let mut acc = b[i];
                for j in 0..N {
                    acc += x[j][i] * h * c[j];
                }
                out[i] = acc;
            }
        }
        (None, None) => {
            for i in 0..len {
                let mut acc = c[0] * x[0][i];
                for j in 1..N {
                    acc += c[j] * x[j][i];
                }
                out[i] = acc;
            }
        }
        (None, Some(h)) => {
            for i in 0..len {
                let mut acc = c[0] * x[0][i];
                for j in 1..N {
                    acc += x[j][i] * h * c[j];
                }
                out[i] = acc;
            }
        }
    }
}

crate::simd::kernel! {
    /// [`combine_generic`] on the widest vector unit up to `level` (the same bits).
    fn combine_in[](
        level,
        out: &mut [f64],
        base: Option<&[f64]>,
        terms: &[(f64, &[f64])],
        pre: Option<f64>,
    ) = combine_generic[] on ["avx512f", "avx2"]
}

pub(super) fn combine(out: &mut [f64], base: Option<&[f64]>, terms: &[(f64, &[f64])]) {
    combine_pre(out, base, terms, None)
}

pub(super) fn combine_pre(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(f64, &[f64])],
    pre: Option<f64>,
) {
    combine_in(crate::simd::level(), out, base, terms, pre)
}

/// Σ_i (e_i/sc_i)² and Σ_i (f_i/sc_i)² with sc_i = atol + rtol·max(|y_i|, |w_i|), in L
/// interleaved partial sums added in a fixed order at the end (deterministic, and a
/// loop the compiler vectorizes: chunks of L lanes, the larger of |y_i| and |w_i| by a
/// comparison, which for finite values is `f64::max` without its NaN branch; `f` may
/// be absent, its sum is then 0). With one lane (Hairer's order) each term divides by
/// sc_i as Hairer's code does; with more, by one reciprocal 1/sc_i per element (a
/// division is the slowest vector operation; the sums differ in the last bits).
#[inline(always)]
fn error_sums_lanes<const L: usize>(
    c: ErrorScale,
    y: &[f64],
    w: &[f64],
    e: &[f64],
    f: Option<&[f64]>,
) -> (f64, f64) {
    let (mut se, mut sf) = ([0.0; L], [0.0; L]);
    let n = y.len();
    let (w, e, f) = (&w[..n], &e[..n], f.map(|f| &f[..n]));
    let full = n / L * L;
    // Element i's terms (e_i/sc_i, f_i/sc_i): by a division (one lane, Hairer's) or by
    // a product with 1/sc_i (more lanes).
    let terms = |i: usize| {
        let (a, b) = (y[i].abs(), w[i].abs());
        let s = c.atol + (if a > b { a } else { b }) * c.rtol;
        let (r, fi) = (1.0 / s, f.map_or(0.0, |f| f[i]));
        match L {
            1 => (e[i] / s, fi / s),
            _ => (e[i] * r, fi * r),
        }
    };
    for i in 0..n {
        // Lane i mod L for the whole chunks, then lanes 0, 1, ... for the tail.
        let l = if i < full { i % L } else { i - full };
        let (p, q) = terms(i);
        se[l] += p * p;
        if f.is_some() {
            sf[l] += q * q;
        }
    }
    (se.iter().sum(), sf.iter().sum())
}

/// [`error_sums_lanes`] with 8 lanes in two AVX registers per sum: per lane the same
/// operations in the same order (|x| by clearing the sign bit, the larger by
/// `max_pd`, which is `a > b ? a : b`), the tail and the final sum as there, so the
/// same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn error_sums_avx(c: ErrorScale, y: &[f64], w: &[f64], e: &[f64], f: Option<&[f64]>) -> (f64, f64) {
    use std::arch::x86_64::*;
    let n = y.len();
    let (w, e, f) = (&w[..n], &e[..n], f.map(|f| &f[..n]));
    let full = n / 8 * 8;
    let (atol, rtol, one) = (
        _mm256_set1_pd(c.atol),
        _mm256_set1_pd(c.rtol),
        _mm256_set1_pd(1.0),
    );
    let sign = _mm256_set1_pd(-0.0);
    let mut acc = [_mm256_setzero_pd(); 4];
    for i in (0..full).step_by(4) {
        // SAFETY: i + 4 <= full <= n, the length of y, w, e and f.
        unsafe {
            let load = |x: &[f64]| _mm256_loadu_pd(x.as_ptr().add(i));
            let (a, b) = (
                _mm256_andnot_pd(sign, load(y)),
                _mm256_andnot_pd(sign, load(w)),
            );
            let s = _mm256_add_pd(atol, _mm256_mul_pd(_mm256_max_pd(a, b), rtol));
            let r = _mm256_div_pd(one, s);
            let half = (i / 4) % 2;
            let p = _mm256_mul_pd(load(e), r);
            acc[half] = _mm256_add_pd(acc[half], _mm256_mul_pd(p, p));
            if let Some(f) = f {
                let q = _mm256_mul_pd(load(f), r);
                acc[2 + half] = _mm256_add_pd(acc[2 + half], _mm256_mul_pd(q, q));
            }
        }
    }
    let (mut se, mut sf) = ([0.0; 8], [0.0; 8]);
    // SAFETY: each array holds 8 values, two registers of 4.
    unsafe {
        _mm256_storeu_pd(se.as_mut_ptr(), acc[0]);
        _mm256_storeu_pd(se.as_mut_ptr().add(4), acc[1]);
        _mm256_storeu_pd(sf.as_mut_ptr(), acc[2]);
        _mm256_storeu_pd(sf.as_mut_ptr().add(4), acc[3]);
    }
    for j in full..n {
        let (a, b) = (y[j].abs(), w[j].abs());
        let r = 1.0 / (c.atol + (if a > b { a } else { b }) * c.rtol);
        let p = e[j] * r;
        se[j - full] += p * p;
        if let Some(f) = f {
            let q = f[j] * r;
            sf[j - full] += q * q;
        }
    }
    (se.iter().sum(), sf.iter().sum())
}

/// [`error_sums_lanes`] with 8 partial sums, in AVX registers where the CPU has them (the
/// same bits on every build: the lanes, not the vector width, fix the order of the
/// sums), or with one for [`ErrorScale::sequential`] (Hairer's order).
pub(super) fn error_sums(
    c: ErrorScale,
    y: &[f64],
    w: &[f64],
    e: &[f64],
    f: Option<&[f64]>,
) -> (f64, f64) {
    error_sums_at(crate::simd::level(), c, y, w, e, f)
}

/// [`error_sums`] at `level` (the AVX registers from [`Level::Avx`] up, where the CPU
/// has them).
fn error_sums_at(
    level: crate::simd::Level,
    c: ErrorScale,
    y: &[f64],
    w: &[f64],
    e: &[f64],
    f: Option<&[f64]>,
) -> (f64, f64) {
    if c.sequential {
        return error_sums_lanes::<1>(c, y, w, e, f);
    }
    #[cfg(target_arch = "x86_64")]
    if level.supported() >= crate::simd::Level::Avx {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { error_sums_avx(c, y, w, e, f) };
    }
    let _ = level;
    error_sums_lanes::<8>(c, y, w, e, f)
}

/// At most 18 terms of a stage combination, on the stack.
pub(super) struct Terms<'a> {
    buf: [(f64, &'a [f64]); 18],
    len: usize,
}

impl<'a> Terms<'a> {
    /// No terms.
    pub(super) fn new() -> Terms<'a> {
        Terms {
            buf: [(0.0, &[]); 18],
            len: 0,
        }
    }

    /// The nonzero terms (scale · w_j, k_j), j in order.
    pub(super) fn of(w: &[f64], scale: f64, k: &'a [Vec<f64>]) -> Terms<'a> {
        let mut t = Terms::new();
        for (a, kj) in w.iter().zip(k) {
            t.push(scale * a, kj);
        }
        t
    }

    /// Append c·x unless c is 0.
    pub(super) fn push(&mut self, c: f64, x: &'a [f64]) {
        if c != 0.0 {
            self.buf[self.len] = (c, x);
            self.len += 1;
        }
    }

    pub(super) fn get(&self) -> &[(f64, &'a [f64])] {
        &self.buf[..self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error norm's AVX sums are the portable 8-lane sums to the bit (lengths with
    /// and without a tail, with and without the second estimate), at every level the
    /// CPU has.
    #[test]
    fn the_vector_error_sums_equal_the_portable_ones() {
        let c = ErrorScale {
            atol: 1e-7,
            rtol: 1e-7,
            sequential: false,
        };
        let mut s = 0x2545f4914f6cdd1du64;
        let mut draw = |len: usize| -> Vec<f64> {
            (0..len)
                .map(|_| {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                })
                .collect()
        };
        for len in [1, 7, 8, 13, 64, 4625] {
            let (y, w, e, f) = (draw(len), draw(len), draw(len), draw(len));
            for f in [None, Some(f.as_slice())] {
                let portable = error_sums_lanes::<8>(c, &y, &w, &e, f);
                for level in crate::simd::testable() {
                    let wide = error_sums_at(level, c, &y, &w, &e, f);
                    assert_eq!(wide, portable, "length {len}, {}", level.name());
                }
            }
        }
    }

    /// Every vector build of the stage combination is the portable loop to the bit:
    /// 1 to 18 terms, with and without a base and DOPRI5's (x·h)·c grouping, lengths
    /// with and without a tail.
    #[test]
    fn every_build_of_the_stage_combination_has_the_portable_bits() {
        let draw = |len: usize, seed: u64| -> Vec<f64> {
            (0..len)
                .map(|i| ((i as u64 * 2654435761 + seed) % 1000) as f64 / 37.0 - 13.0)
                .collect()
        };
        for len in [1, 9, 64, 1003] {
            let xs: Vec<Vec<f64>> = (0..18).map(|j| draw(len, j)).collect();
            let base = draw(len, 99);
            for n in 1..=18 {
                let terms: Vec<(f64, &[f64])> = (0..n)
                    .map(|j| (0.1 * j as f64 - 0.77, xs[j].as_slice()))
                    .collect();
                for (b, pre) in [
                    (None, None),
                    (Some(&base[..]), None),
                    (Some(&base[..]), Some(0.013)),
                    (None, Some(0.3)),
                ] {
                    let mut portable = vec![0.0; len];
                    combine_generic(&mut portable, b, &terms, pre);
                    for level in crate::simd::testable() {
                        let mut wide = vec![f64::NAN; len];
                        combine_in(level, &mut wide, b, &terms, pre);
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&wide), bits(&portable), "{n} terms, {}", level.name());
                    }
                }
            }
        }
    }
}
