//! ξ from the site positions, with no image: the ring profile C(r) that
//! [`super::correlation_length`] measures on a noise-free render of the sites
//! ([`crate::imaging::render::render_frame`]), from the pattern's structure factor and the
//! blob's form factor.
//!
//! A render is I(x) = b + F(x) on the pixels x of a W x W frame, F = Σ_i P(x − p_i): P
//! the pixel-integrated Gaussian blob of width σ px (unit mass), p_i the blob centres in
//! px (pixel centres at integers). The image route's correlation is the zero-padded
//! autocorrelation of F − μ on the frame (μ the frame's mean of F), whose transform is
//!
//! Ĉ(k) = |F̂(k) − μ Ŵ₁(k)|²,   F̂(k) = P̂(k) Σ_i e^{−ik·p_i},   P̂(k) = e^{−σ²k²/2} sinc(kx/2) sinc(ky/2),
//!
//! Ŵ₁ the transform of the frame's indicator: the structure factor of the sites times
//! the blob's form factor, less the mean. Here Σ_i e^{−ik·p_i} comes from the sites
//! deposited on a P x P grid (P ≥ W + W/2 + the blob's reach, so lags up to W/2 do not
//! wrap) with the cubic B-spline β₃ and divided by its transform sinc⁴(k/2) per axis; the
//! aliases the deposit makes are of order P̂(π) = e^{−σ²π²/2} (3e-6 at σ = 0.2 a, 8 px per
//! a). C(Δ) is the inverse transform, its ring averages over {Δ : round |Δ| = r} the
//! profile, normalised by C(0), and ξ follows by the image route's own envelope fit
//! ([`super::xi_from_profile`]). A periodic lattice's centres are wrapped into the frame.
//!
//! The grids and transforms are f32 by default ([`Precision`]; f64 on request): the
//! profile moves by ~1e-7 of C(0) (tests/analysis/structure.rs holds it to 1e-5 and ξ to 1e-4 of
//! the f64 route's), well inside the deposit's aliases; Ĉ is formed in the same type
//! (the form factor and window tabulated in f64, then rounded), the ring sums in f64.
//!
//! What the route leaves out of the image (the twin test in tests/analysis/structure.rs bounds
//! it): the render clips a blob at the frame's edges (or, periodic, wraps its tail to
//! the other side), here the tail stays beyond the edge; the render clamps intensities
//! above 1 (blobs piled onto each other in a melted lattice), here nothing is clamped; the
//! render draws a periodic site's copies one box to either side only, so a site displaced
//! by more than a box (a run that blew up) is lost from its image, here it is wrapped in.

use super::{xi_from_profile, CorrelationLength};
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::{Complex, Complex64};
use rustfft::{Fft, FftNum, FftPlanner};
use std::sync::Arc;

/// The frame the sites would be rendered into, its transforms planned and its tables
/// (multipliers, window transform, ring of every lag) built once for a whole trajectory.
pub struct SiteFrame<T: Precision = f32> {
    /// Frame side W, px.
    pub pixels: usize,
    /// Pixels per lattice constant.
    pub a_px: f64,
    /// Blob width σ, px.
    pub sigma: f64,
    /// A periodic lattice: its centres are wrapped into the frame.
    pub periodic: bool,
    /// The transform side P.
    grid: usize,
    rmax: usize,
    /// P̂/β̂₃ along one axis, for the signed frequency of every index (computed in f64,
    /// rounded to T: Ĉ is formed in T).
    multiplier: Vec<T>,
    /// Ŵ₁ along one axis.
    window: Vec<Complex64>,
    /// `window` rounded to T.
    window_t: Vec<Complex<T>>,
    /// Ring of the lag (dx, dy), dx in −rmax ..= rmax, dy in 0 ..= rmax (C is even: the
    /// rows dy < 0 are those mirrored), row-major (u32::MAX: none).
    ring: Vec<u32>,
    /// Lags of each ring over the whole (2 rmax + 1)² window.
    count: Vec<f64>,
    rows_forward: Arc<dyn RealToComplex<T>>,
    rows_inverse: Arc<dyn ComplexToReal<T>>,
    columns_forward: Arc<dyn Fft<T>>,
    columns_inverse: Arc<dyn Fft<T>>,
    /// Buffers of finished profiles, for the next (one set per thread at work).
    pool: std::sync::Mutex<Vec<Work<T>>>,
    /// 2^e mod W for e = 0 ..= 1023 ([`remainder`]).
    powers: Vec<u64>,
}

impl<T: Precision> std::fmt::Debug for SiteFrame<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SiteFrame")
            .field("pixels", &self.pixels)
            .field("a_px", &self.a_px)
            .field("sigma", &self.sigma)
            .field("periodic", &self.periodic)
            .field("grid", &self.grid)
            .finish()
    }
}

impl<T: Precision> SiteFrame<T> {
    /// The frame of an n x n lattice drawn at `a_px` px per lattice constant with blobs of
    /// width `blob` lattice constants (the camera's σ), periodic or open.
    pub fn new(n: usize, a_px: usize, blob: f64, periodic: bool) -> SiteFrame<T> {
        let pixels = n * a_px;
        let sigma = blob * a_px as f64;
        let rmax = pixels / 2;
        // Lags up to rmax must not meet the cyclic image of a field that reaches the
        // blob's tails (and the spline's two nodes) beyond either edge.
        let reach = (5.0 * sigma).ceil() as usize + 3;
        let grid = smooth_size(pixels + rmax + 2 * reach + 1);
        let tau = std::f64::consts::TAU;
        let multiplier = (0..grid)
            .map(|f| {
                let k = tau * signed(f, grid) as f64 / grid as f64;
                let s = sinc(0.5 * k);
                T::of((-0.5 * sigma * sigma * k * k).exp() / (s * s * s))
            })
            .collect();
        let window: Vec<Complex64> = (0..grid)
            .map(|f| {
                let theta = tau * f as f64 / grid as f64;
                let w = pixels as f64;
                if f == 0 {
                    Complex64::new(w, 0.0)
                } else {
                    Complex64::from_polar(
                        (0.5 * w * theta).sin() / (0.5 * theta).sin(),
                        -0.5 * (w - 1.0) * theta,
                    )
                }
            })
            .collect();
        let side = 2 * rmax + 1;
        let mut ring = vec![u32::MAX; side * (rmax + 1)];
        let mut count = vec![0.0; rmax + 1];
        for (dy, row) in ring.chunks_mut(side).enumerate() {
            let mirrored = if dy == 0 { 1.0 } else { 2.0 };
            for (ix, slot) in row.iter_mut().enumerate() {
                let dx = ix as f64 - rmax as f64;
                let r = (dx * dx + (dy * dy) as f64).sqrt().round() as usize;
                if r <= rmax {
                    *slot = r as u32;
                    count[r] += mirrored;
                }
            }
        }
        let mut real = RealFftPlanner::<T>::new();
        let mut complex = FftPlanner::<T>::new();
        SiteFrame {
            pixels,
            a_px: a_px as f64,
            sigma,
            periodic,
            grid,
            rmax,
            window_t: window
                .iter()
                .map(|w| Complex::new(T::of(w.re), T::of(w.im)))
                .collect(),
            multiplier,
            window,
            ring,
            count,
            rows_forward: real.plan_fft_forward(grid),
            rows_inverse: real.plan_fft_inverse(grid),
            columns_forward: complex.plan_fft_forward(grid),
            columns_inverse: complex.plan_fft_inverse(grid),
            pool: std::sync::Mutex::new(Vec::new()),
            powers: powers_of_two(pixels as u64),
        }
    }

    /// ξ of the blobs centred at `centres` (px, pixel centres at integers, as
    /// [`crate::imaging::render::positions`] gives them).
    pub fn correlation_length(&self, centres: &[(f64, f64)]) -> CorrelationLength {
        xi_from_profile(self.profile(centres), self.a_px)
    }

    /// The normalised ring profile C(r), r = 0 ..= W/2 px.
    ///
    /// The work, per sample: the deposit; a real transform of each row the blobs reach;
    /// a complex transform of each of the P/2 + 1 columns of the half spectrum, where Ĉ
    /// is formed; back along the columns two at a time (Ĉ is real: columns a and b go as
    /// one transform of a + ib, split after by the symmetry of a real input's transform),
    /// keeping only the rows of lags 0 ≤ dy ≤ W/2; back along those rows, summed into the
    /// rings. The buffers come from a pool and go back to it zeroed where they need to be.
    pub fn profile(&self, centres: &[(f64, f64)]) -> Vec<f64> {
        let mut work = self.take_work();
        let profile = self.profile_with(centres, &mut work);
        self.give_back(work);
        profile
    }

    /// [`SiteFrame::profile`] into `work`, on the widest vector unit the CPU has (the
    /// same bits: Rust neither fuses a·b + c nor reorders sums, so the wide build does
    /// the portable one's arithmetic, lane by lane).
    fn profile_with(&self, centres: &[(f64, f64)], work: &mut Work<T>) -> Vec<f64> {
        profile_in(crate::simd::level(), self, centres, work)
    }

    /// Ĉ of column `fx` of the half spectrum, in place (real, held in the real parts):
    /// |F̂ P̂/β̂₃ − μ Ŵ₁|² after the column's forward transform.
    #[inline(always)]
    fn spectrum(&self, fx: usize, mu: f64, col: &mut [Complex<T>], scratch: &mut [Complex<T>]) {
        self.columns_forward.process_with_scratch(col, scratch);
        let wx = mu * self.window[fx];
        let (mx, wx) = (
            self.multiplier[fx],
            Complex::new(T::of(wx.re), T::of(wx.im)),
        );
        for ((v, &my), &wy) in col.iter_mut().zip(&self.multiplier).zip(&self.window_t) {
            let f = *v * (mx * my) - wx * wy;
            *v = Complex::new(f.norm_sqr(), T::zero());
        }
    }

    // No closures in here: a closure is not compiled with the target features of
    // `profile_in`'s wide build, which inlines this.
    #[inline(always)]
    fn profile_portable(&self, centres: &[(f64, f64)], work: &mut Work<T>) -> Vec<f64> {
        let p = self.grid;
        let half = p / 2 + 1;
        let w = self.pixels as f64;
        let Work {
            field,
            rowspec,
            columns,
            back,
            out,
            rows,
            scratch,
        } = work;
        // The deposit, and the blobs' mass inside the frame (the frame's mean of F).
        rows.fill(false);
        let mut mass = 0.0;
        let s2 = std::f64::consts::SQRT_2 * self.sigma;
        let inside = |c: f64| {
            0.5 * (crate::imaging::render::erf((w - 0.5 - c) / s2)
                - crate::imaging::render::erf((-0.5 - c) / s2))
        };
        for &(x, y) in centres {
            let (x, y) = if self.periodic {
                (wrap(x, w, &self.powers), wrap(y, w, &self.powers))
            } else {
                (x, y)
            };
            let share = if x.is_finite() && y.is_finite() {
                inside(x) * inside(y)
            } else {
                0.0
            };
            if share < 1e-6 {
                continue; // a blob outside the frame draws nothing in it
            }
            mass += share;
            let (bx, wx) = spline(x);
            let (by, wy) = spline(y);
            let nodes_x = nodes(bx, p);
            for (r, wyj) in nodes(by, p).into_iter().zip(wy) {
                rows[r] = true;
                let row = &mut field[r * p..(r + 1) * p];
                for (&c, wxi) in nodes_x.iter().zip(wx) {
                    row[c] = row[c] + T::of(wyj * wxi);
                }
            }
        }
        // The rows the deposit reached to the half spectrum, rowspec[y * half + fx]; each
        // row left zero.
        for (y, &used) in rows.iter().enumerate() {
            if used {
                let row = &mut field[y * p..(y + 1) * p];
                // Lengths are the planned ones: the transform cannot fail.
                let _ = self.rows_forward.process_with_scratch(
                    row,
                    &mut rowspec[y * half..(y + 1) * half],
                    scratch,
                );
                row.fill(T::zero());
            }
        }
        if mass == 0.0 {
            // No blob in the frame: the image is flat, its correlation zero everywhere.
            return vec![0.0; self.rmax + 1];
        }
        let mu = mass / (w * w);
        let rmax = self.rmax;
        // The columns GROUP at a time (a group's elements of a row share a cache line),
        // gathered, transformed, Ĉ formed, back along the columns in pairs; the lags kept
        // go to back[dy * half + fx].
        let zero = Complex::new(T::zero(), T::zero());
        let half_t = T::of(0.5);
        for g in (0..half).step_by(GROUP) {
            let width = (half - g).min(GROUP);
            for (y, &used) in rows.iter().enumerate() {
                let from = &rowspec[y * half + g..y * half + g + width];
                for (c, v) in from.iter().enumerate() {
                    columns[c * p + y] = if used { *v } else { zero };
                }
            }
            for c in 0..width {
                self.spectrum(g + c, mu, &mut columns[c * p..(c + 1) * p], scratch);
            }
            for c in (0..width).step_by(2) {
                let (a, b) = columns[c * p..].split_at_mut(p);
                if c + 1 == width {
                    // A column alone: its own (real-input) transform.
                    self.columns_inverse.process_with_scratch(a, scratch);
                    for (y, z) in a[..=rmax].iter().enumerate() {
                        back[y * half + g + c] = *z;
                    }
                    continue;
                }
                let b = &b[..p];
                for (za, zb) in a.iter_mut().zip(b) {
                    za.im = zb.re;
                }
                self.columns_inverse.process_with_scratch(a, scratch);
                // Z = A + iB, A and B the transforms of the real columns: A(y) = (Z(y) +
                // Z*(−y))/2, B(y) = (Z(y) − Z*(−y))/2i, for the lags kept.
                for y in 0..=rmax {
                    let z = a[y];
                    let zc = a[(p - y) % p].conj();
                    let d = (z - zc) * half_t;
                    back[y * half + g + c] = (z + zc) * half_t;
                    back[y * half + g + c + 1] = Complex::new(d.im, -d.re);
                }
            }
        }
        // Back along the rows, only those of lags 0 ≤ dy ≤ rmax (C is even, C(−Δ) = C(Δ):
        // the rows dy > 0 count for their mirror images too); then the rings.
        let side = 2 * rmax + 1;
        let mut sum = vec![0.0; rmax + 1];
        for (dy, rings) in self.ring.chunks(side).enumerate() {
            let line = &mut back[dy * half..(dy + 1) * half];
            line[0].im = T::zero();
            line[half - 1].im = T::zero();
            let _ = self.rows_inverse.process_with_scratch(line, out, scratch);
            let weight = if dy == 0 { 1.0 } else { 2.0 };
            // Lag dx = ix − rmax is at x = dx (dx ≥ 0) or P + dx (dx < 0).
            let (negative, positive) = rings.split_at(rmax);
            let lags = negative
                .iter()
                .zip(&out[p - rmax..])
                .chain(positive.iter().zip(&*out));
            // Rings come in runs along a row: each run summed before it is added.
            let (mut ring, mut run) = (u32::MAX, 0.0);
            for (&r, &c) in lags.filter(|(&r, _)| r != u32::MAX) {
                if r != ring {
                    if let Some(s) = sum.get_mut(ring as usize) {
                        *s += weight * run;
                    }
                    (ring, run) = (r, 0.0);
                }
                run += c.into();
            }
            if let Some(s) = sum.get_mut(ring as usize) {
                *s += weight * run;
            }
        }
        let c0 = sum[0];
        sum.iter()
            .zip(&self.count)
            .map(|(s, c)| s / c / c0.max(f64::MIN_POSITIVE))
            .collect()
    }

    /// A set of buffers for one profile: from the pool, or new.
    fn take_work(&self) -> Work<T> {
        let pooled = self.pool.lock().ok().and_then(|mut pool| pool.pop());
        pooled.unwrap_or_else(|| {
            let p = self.grid;
            let zero = Complex::new(T::zero(), T::zero());
            let longest = [
                self.rows_forward.get_scratch_len(),
                self.rows_inverse.get_scratch_len(),
                self.columns_forward.get_inplace_scratch_len(),
                self.columns_inverse.get_inplace_scratch_len(),
            ];
            Work {
                field: vec![T::zero(); p * p],
                rowspec: vec![zero; (p / 2 + 1) * p],
                columns: vec![zero; GROUP * p],
                back: vec![zero; (p / 2 + 1) * (self.rmax + 1)],
                out: vec![T::zero(); p],
                rows: vec![false; p],
                scratch: vec![zero; longest.into_iter().max().unwrap_or(0)],
            }
        })
    }

    /// Return buffers to the pool (their field zero again).
    fn give_back(&self, work: Work<T>) {
        if let Ok(mut pool) = self.pool.lock() {
            pool.push(work);
        }
    }
}

crate::simd::kernel! {
    /// [`SiteFrame::profile`] into `work` on the widest vector unit up to `level`.
    fn profile_in[T: Precision](
        level,
        frame: &SiteFrame<T>,
        centres: &[(f64, f64)],
        work: &mut Work<T>,
    ) -> Vec<f64> = profile_portable[T] on ["avx2"]
}

/// The portable profile (the body [`profile_in`] builds again for wider units).
#[inline(always)]
fn profile_portable<T: Precision>(
    frame: &SiteFrame<T>,
    centres: &[(f64, f64)],
    work: &mut Work<T>,
) -> Vec<f64> {
    frame.profile_portable(centres, work)
}

/// The buffers of one profile. `field` is all zero between uses (each row the deposit
/// touched is zeroed once transformed); the rest is overwritten before it is read.
struct Work<T> {
    /// The deposit, P x P.
    field: Vec<T>,
    /// The half spectrum of the rows, P x (P/2 + 1), row-major.
    rowspec: Vec<Complex<T>>,
    /// A group of columns, each P long.
    columns: Vec<Complex<T>>,
    /// The columns transformed back, the lags 0 ..= W/2 kept, row-major.
    back: Vec<Complex<T>>,
    out: Vec<T>,
    rows: Vec<bool>,
    scratch: Vec<Complex<T>>,
}

/// The number type of [`SiteFrame`]'s grids and transforms: f32 (the default; twice the
/// values per vector instruction and half the memory of f64) or f64. The form factor and
/// the window are tabulated in f64 and rounded to this type, in which Ĉ is formed; the
/// ring sums are f64 either way.
pub trait Precision: FftNum + Into<f64> {
    /// `x` rounded to this type.
    fn of(x: f64) -> Self;
}

impl Precision for f32 {
    fn of(x: f64) -> f32 {
        x as f32
    }
}

impl Precision for f64 {
    fn of(x: f64) -> f64 {
        x
    }
}

/// Columns of the half spectrum transformed together (eight complex f32 values of a row
/// fill a 64-byte cache line).
const GROUP: usize = 8;

/// The first node and the four weights of the cubic B-spline β₃ centred at `x`.
fn spline(x: f64) -> (isize, [f64; 4]) {
    let f = x.floor();
    let t = x - f;
    let u = 1.0 - t;
    (
        f as isize - 1,
        [
            u * u * u / 6.0,
            (4.0 - 6.0 * t * t + 3.0 * t * t * t) / 6.0,
            (4.0 - 6.0 * u * u + 3.0 * u * u * u) / 6.0,
            t * t * t / 6.0,
        ],
    )
}

/// The grid indices of the four spline nodes from `first` on, wrapped into 0 .. P (a
/// division only for the nodes beyond an edge).
fn nodes(first: isize, p: usize) -> [usize; 4] {
    let p = p as isize;
    [0, 1, 2, 3].map(|i| {
        let k = first + i;
        (if (0..p).contains(&k) {
            k
        } else {
            k.rem_euclid(p)
        }) as usize
    })
}

/// sin x / x.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0
    } else {
        x.sin() / x
    }
}

/// The signed frequency of DFT index f of a length-n transform.
fn signed(f: usize, n: usize) -> isize {
    if f <= n / 2 {
        f as isize
    } else {
        f as isize - n as isize
    }
}

/// The smallest 2^a 3^b 5^c at least `n` (sizes the FFTs handle fastest).
fn smooth_size(n: usize) -> usize {
    (n.max(1)..)
        .find(|&m| {
            let mut m = m;
            for q in [2, 3, 5] {
                while m % q == 0 {
                    m /= q;
                }
            }
            m == 1
        })
        .unwrap_or(n)
}

/// p brought into [−½, W − ½), the span of a W-pixel frame: (p + ½) mod W − ½, as
/// `rem_euclid` gives it (W a whole number of pixels, `powers` its [`powers_of_two`]).
fn wrap(p: f64, w: f64, powers: &[u64]) -> f64 {
    let q = p + 0.5;
    (if (0.0..w).contains(&q) {
        q // inside, `rem_euclid` returns its argument
    } else {
        remainder(q, w, powers)
    }) - 0.5
}

/// 2^e mod w for e = 0 ..= 1023 (every exponent of a finite f64); empty for w = 0 or w
/// beyond 2³².
fn powers_of_two(w: u64) -> Vec<u64> {
    if !(1..=1 << 32).contains(&w) {
        return Vec::new();
    }
    std::iter::successors(Some(1 % w), |&x| Some(2 * x % w))
        .take(1024)
        .collect()
}

/// `q.rem_euclid(w)` for a whole w in 1 ..= 2³² (`powers` = [`powers_of_two`] of w), the
/// same bits, without the library's remainder, which takes a step per few bits of q's
/// exponent beyond w's (a scattered or blown-up lattice's sites): below 2⁵² by
/// [`truncated_remainder`], from 2⁵³ on — a whole number ±m 2^e — as the whole number
/// (m mod w)(2^e mod w) mod w, exact (for q < 0 its complement w − r; where r = 0 the
/// library gives −0, which `wrap` makes the same −½).
fn remainder(q: f64, w: f64, powers: &[u64]) -> f64 {
    let whole = powers.len() == 1024 && w.fract() == 0.0 && (1.0..=4.294_967_296e9).contains(&w);
    if !(q.is_finite() && whole) {
        return q.rem_euclid(w);
    }
    if q.abs() < 4.503_599_627_370_496e15 {
        // rem_euclid's own step after the remainder.
        let r = truncated_remainder(q, w);
        return if r < 0.0 { r + w } else { r };
    }
    if q.abs() < 9.007_199_254_740_992e15 {
        return q.rem_euclid(w); // 2⁵² ≤ |q| < 2⁵³: rare, and few steps
    }
    let bits = q.to_bits();
    let m = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    let e = ((bits >> 52) & 0x7ff) - 1075; // 1 ..= 971: 2⁵³ ≤ |q| < 2¹⁰²⁴
    let w = w as u64;
    let r = (m % w) * powers[e as usize] % w;
    (if q < 0.0 && r != 0 { w - r } else { r }) as f64
}

/// `q % w` (the truncated remainder: exact, q's sign, zero signed as q) for |q| < 2⁵² and
/// a whole w ≥ 1, by one division: t = trunc(q / w) is off by at most one (the quotient
/// errs by less than 1), t w is a whole number below 2⁵³ (exact), and q − t w is a
/// multiple of q's ulp (≤ 1) no larger than max(|q|, 2w) in the representable range
/// (exact); one step of w corrects t.
fn truncated_remainder(q: f64, w: f64) -> f64 {
    let t = (q / w) as i64 as f64;
    let mut r = q - t * w;
    if r != 0.0 && (r < 0.0) != (q < 0.0) {
        r += w.copysign(q); // t one past the quotient
    } else if r.abs() >= w {
        r -= w.copysign(q); // t one short
    }
    if r == 0.0 {
        0.0f64.copysign(q)
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::{powers_of_two, profile_in, remainder, truncated_remainder, wrap, SiteFrame};

    #[test]
    fn the_wide_build_of_the_profile_is_the_portable_ones_bits() {
        // Law: the same operations on the same operands give the same bits whatever the
        // vector width (no fused multiply-add, no reordered sums). Ordered, shaken and
        // scattered sites, periodic and open, f32 and f64.
        let n = 12;
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (rms, periodic) in [(0.0, true), (0.3, true), (40.0, true), (0.3, false)] {
            let centres: Vec<(f64, f64)> = (0..n * n)
                .map(|i| {
                    let (x, y) = ((i / n) as f64, (i % n) as f64);
                    (8.0 * (x + rms * next()), 8.0 * (y + rms * next()))
                })
                .collect();
            let f32s = SiteFrame::<f32>::new(n, 8, 0.2, periodic);
            let f64s = SiteFrame::<f64>::new(n, 8, 0.2, periodic);
            let bits = |p: Vec<f64>| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let (mut a, mut b) = (f32s.take_work(), f64s.take_work());
            let portable32 = bits(f32s.profile_portable(&centres, &mut a));
            let portable64 = bits(f64s.profile_portable(&centres, &mut b));
            for level in crate::simd::testable() {
                let wide32 = profile_in(level, &f32s, &centres, &mut a);
                let wide64 = profile_in(level, &f64s, &centres, &mut b);
                assert_eq!(bits(wide32), portable32, "{}", level.name());
                assert_eq!(bits(wide64), portable64, "{}", level.name());
            }
        }
    }

    #[test]
    fn the_remainder_of_huge_coordinates_is_the_librarys() {
        // Law: for a whole w the remainder of a whole q = ±m 2^e is (m mod w)(2^e mod w)
        // mod w, and below 2⁵² q − w trunc(q/w) corrected by one w; checked against `rem_euclid` over every exponent from 2⁵³ up, both signs,
        // the frame widths of the series and the extremes of w, and through `wrap`.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for w in [1.0, 7.0, 216.0, 272.0, 1000.0, 4_294_967_296.0] {
            let powers = powers_of_two(w as u64);
            for e in 53..1024 {
                let m = (next() & ((1 << 52) - 1)) | (1 << 52);
                let q = m as f64 * 2f64.powi(e - 52);
                for q in [q, -q, 2f64.powi(e), -(2f64.powi(e))] {
                    let ours = remainder(q, w, &powers);
                    let library = q.rem_euclid(w);
                    assert_eq!(ours, library, "{q:e} mod {w}");
                    assert!((0.0..w).contains(&ours), "{q:e} mod {w} = {ours}");
                    assert_eq!(
                        wrap(q - 0.5, w, &powers).to_bits(),
                        ((q - 0.5 + 0.5).rem_euclid(w) - 0.5).to_bits(),
                        "wrap({q:e}) in {w}"
                    );
                }
            }
        }
        // Below 2⁵³, by one division: every binade both signs, tiny values (whose
        // complement w − |q| rounds), whole multiples of w (signed zeros), and values
        // one ulp either side of a multiple.
        for w in [1.0, 7.0, 216.0, 272.0, 1000.0, 4_294_967_296.0] {
            let powers = powers_of_two(w as u64);
            let mut qs = vec![0.0, -0.0, 1e-300, -1e-300, 5e-324, w, -w, 3.0 * w, -3.0 * w];
            for e in -60..53 {
                let m = (next() >> 11) as f64 / (1u64 << 53) as f64 + 0.5;
                qs.push(m * 2f64.powi(e));
            }
            for k in [1.0, 2.0, 12345.0, 1e9, 1e12] {
                let x = k * w;
                qs.extend([
                    x,
                    f64::from_bits(x.to_bits() + 1),
                    f64::from_bits(x.to_bits() - 1),
                ]);
            }
            for q in qs.clone().into_iter().flat_map(|q| [q, -q]) {
                let (ours, library) = (remainder(q, w, &powers), q.rem_euclid(w));
                // (From 2⁵³ on a zero remainder is +0 against the library's −0.)
                if q.abs() < 9.0e15 {
                    assert_eq!(ours.to_bits(), library.to_bits(), "{q:e} mod {w}");
                } else {
                    assert_eq!(ours, library, "{q:e} mod {w}");
                }
                if q.abs() < 4.5e15 {
                    assert_eq!(
                        truncated_remainder(q, w).to_bits(),
                        (q % w).to_bits(),
                        "{q:e} % {w}"
                    );
                }
            }
        }
        // Not whole, not finite: the library's own answer.
        for (q, w) in [
            (1e300, 272.5),
            (f64::INFINITY, 272.0),
            (-3.25, 272.5),
            (1e17, 0.5),
        ] {
            let powers = powers_of_two(w as u64);
            let (ours, library) = (remainder(q, w, &powers), q.rem_euclid(w));
            assert!(
                ours == library || (ours.is_nan() && library.is_nan()),
                "{q} {w}"
            );
        }
    }
}
