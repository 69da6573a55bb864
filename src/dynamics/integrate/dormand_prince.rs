//! Embedded Runge–Kutta pairs of Dormand and Prince, in place: `dopri5` (order 5(4),
//! dense output of order 4) and `dop853` (order 8(5,3), dense output of order 7), for
//! any first-order system ẏ = f(t, y).
//!
//! Nothing is allocated in the step: the stage vectors, the dense-output coefficients
//! and the work vectors are allocated once per run, and every stage combination
//! y + h Σ_j a_sj k_j is one pass over cache-sized blocks (summed left to right, term by
//! term, as a sequence of axpy passes would; on x86-64 compiled for the widest vector
//! unit, with the same bits).
//!
//! Step control is Hairer's (`dopri5.f`, `dop853.f`; Hairer, Nørsett & Wanner, *Solving
//! ODEs I*, §II.4): error norm err = ‖e/sc‖ with sc_i = atol + rtol·max(|y_i|, |y_i,new|)
//! (DOP853 blends its 5th- and 3rd-order estimates, err = |h|·E₅² / √((E₅² + 0.01 E₃²)·n)),
//! accepted when err ≤ 1 (the sums over i in 8 interleaved partial sums, so they
//! vectorize; the order is fixed, so the result is deterministic); the new step h/fac with
//! fac = clamp(err^α · err_old^(−β) / safety, 1/fac_max, 1/fac_min),
//! α = 1/8 − β/5 (DOP853) or 1/5 − 3β/4 (DOPRI5), and no growth right after a
//! rejection. The initial step and its norms are those of ode_solvers 0.6.2, so on the
//! same problem and settings this solver takes the same steps as ode_solvers' (tested),
//! but evaluates DOP853's 12th stage at t + h (ode_solvers 0.6.2 uses t, wrong for
//! time-dependent f) and computes the three extra dense-output stages only in steps that
//! hold a sample.

use super::stage_sums::{combine, combine_pre, error_sums, ErrorScale, Terms};
use super::tableau::{dop853 as t8, dopri5 as t5};

/// A first-order system ẏ = f(t, y) of fixed dimension.
pub trait FirstOrder {
    /// Dimension of y.
    fn dim(&self) -> usize;
    /// dy = f(t, y).
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]);
}

/// Which Dormand–Prince pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pair {
    /// 5(4), 6 evaluations per step (FSAL).
    Dopri5,
    /// 8(5,3), 12 evaluations per step (FSAL) + 3 in steps with dense output.
    Dop853,
}

/// Step-control parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Control {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Safety factor (Hairer: 0.9).
    pub safety: f64,
    /// β of the PI controller (Hairer: 0.04 for DOPRI5, 0 for DOP853).
    pub beta: f64,
    /// Smallest step ratio h_new/h (Hairer: 0.2 DOPRI5, 0.333 DOP853).
    pub fac_min: f64,
    /// Largest step ratio (Hairer: 10 DOPRI5, 6 DOP853).
    pub fac_max: f64,
    /// Largest step (s); infinity for none.
    pub h_max: f64,
    /// First step (s); 0 picks it from f's size (Hairer's `hinit`).
    pub h_first: f64,
    /// Sum the error norm in index order, as Hairer's code and ode_solvers do (then the
    /// steps agree with theirs to the last bit; slower). By default the sum runs in 8
    /// interleaved partial sums, which vectorizes and rounds differently.
    pub sequential_norm: bool,
}

impl Control {
    /// The error scale of this control's norm.
    pub(super) fn scale(&self) -> ErrorScale {
        ErrorScale {
            atol: self.atol,
            rtol: self.rtol,
            sequential: self.sequential_norm,
        }
    }

    /// Hairer's defaults for `pair` at rtol = atol = `tolerance`.
    pub fn hairer(pair: Pair, tolerance: f64) -> Control {
        let (beta, fac_min, fac_max) = match pair {
            Pair::Dopri5 => (0.04, 0.2, 10.0),
            Pair::Dop853 => (0.0, 0.333, 6.0),
        };
        Control {
            rtol: tolerance,
            atol: tolerance,
            safety: 0.9,
            beta,
            fac_min,
            fac_max,
            h_max: f64::INFINITY,
            h_first: 0.0,
            sequential_norm: false,
        }
    }
}

/// Work done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (after the first accepted one, as Hairer counts them).
    pub rejected: u64,
    /// Evaluations of f.
    pub evaluations: u64,
}

impl Stats {
    /// Count a rejected step (Hairer counts none before the first accepted one).
    pub(super) fn reject(&mut self) {
        if self.accepted >= 1 {
            self.rejected += 1;
        }
    }
}

/// Why a run stopped early; `E` is the sample callback's own reason.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop<E> {
    /// The step fell below the rounding of t (0.1 |h| ≤ ε |t|).
    Underflow {
        /// Where.
        t: f64,
    },
    /// Hairer's stiffness test fired 15 times without 6 quiet steps between: the step is
    /// held by the stability of the method, not by accuracy (h·|λ| beyond the boundary
    /// of the stability region), so an explicit pair would take ever more steps.
    Stiff {
        /// Where.
        t: f64,
    },
    /// The sample callback refused to go on.
    Sample(E),
}

/// Hairer's stiffness test (dopri5.f, dop853.f): every 1000 accepted steps, and at
/// every step while it keeps firing, h|λ| ≈ h‖f(y_new) − f(y_s)‖/‖y_new − y_s‖ with s
/// the last stage is compared with the stability boundary along the negative real axis
/// (3.25 for DOPRI5, 6.1 for DOP853).
#[derive(Debug, Default)]
pub(super) struct StiffnessTest {
    fired: u32,
    quiet: u32,
}

impl StiffnessTest {
    const EVERY: u64 = 1000;
    const FIRINGS: u32 = 15;
    const QUIET: u32 = 6;

    pub(super) fn due(&self, accepted: u64) -> bool {
        accepted.is_multiple_of(Self::EVERY) || self.fired > 0
    }

    /// Record one test of h|λ| against `boundary`; true when the run is stiff.
    pub(super) fn record(&mut self, h_lambda: f64, boundary: f64) -> bool {
        if h_lambda > boundary {
            self.quiet = 0;
            self.fired += 1;
            self.fired >= Self::FIRINGS
        } else {
            self.quiet += 1;
            if self.quiet == Self::QUIET {
                self.fired = 0;
            }
            false
        }
    }
}

/// h ‖a − b‖ / ‖c − d‖ (0 when the denominator is 0).
fn h_lambda(h: f64, a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> f64 {
    let sq = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| (p - q) * (p - q)).sum::<f64>();
    let den = sq(c, d);
    if den > 0.0 {
        h * (sq(a, b) / den).sqrt()
    } else {
        0.0
    }
}

/// Hairer's PI step-size controller.
pub(super) struct Controller {
    alpha: f64,
    beta: f64,
    inv_fac_min: f64,
    inv_fac_max: f64,
    err_old: f64,
    h_max: f64,
    safety: f64,
    rejected_last: bool,
}

impl Controller {
    pub(super) fn new(pair: Pair, c: &Control, h_max: f64) -> Controller {
        let alpha = match pair {
            Pair::Dopri5 => 0.2 - 0.75 * c.beta,
            Pair::Dop853 => 0.125 - 0.2 * c.beta,
        };
        Controller {
            alpha,
            beta: c.beta,
            inv_fac_min: 1.0 / c.fac_min,
            inv_fac_max: 1.0 / c.fac_max,
            err_old: 1e-4,
            h_max,
            safety: c.safety,
            rejected_last: false,
        }
    }

    /// Accept or reject a step of size h with error norm err; returns (accepted, h_new).
    pub(super) fn judge(&mut self, err: f64, h: f64) -> (bool, f64) {
        let fac11 = err.powf(self.alpha);
        let fac = fac11 * self.err_old.powf(-self.beta);
        let fac = self
            .inv_fac_max
            .max(self.inv_fac_min.min(fac / self.safety));
        if err <= 1.0 {
            self.err_old = err.max(1e-4);
            let mut h_new = (h / fac).min(self.h_max);
            if self.rejected_last {
                h_new = h_new.min(h);
            }
            self.rejected_last = false;
            (true, h_new)
        } else {
            // Also taken for a non-finite err (min ignores the NaN): shrink by fac_min.
            self.rejected_last = true;
            (false, h / self.inv_fac_min.min(fac11 / self.safety))
        }
    }
}

/// Hairer's initial step, with the norms of ode_solvers 0.6.2 (see the module docs);
/// `y1`, `f1` are scratch.
#[allow(clippy::too_many_arguments)]
pub(super) fn initial_step<F: FirstOrder>(
    f: &F,
    order: f64,
    c: &Control,
    h_max: f64,
    t: f64,
    y: &[f64],
    f0: &[f64],
    y1: &mut [f64],
    f1: &mut [f64],
) -> f64 {
    let (mut d0, mut d1) = (0.0, 0.0);
    for (yi, fi) in y.iter().zip(f0) {
        let sc = c.atol + yi.abs() * c.rtol;
        d0 += (yi / sc) * (yi / sc);
        d1 += (fi / sc) * (fi / sc);
    }
    let h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * (d0 / d1).sqrt()
    }
    .min(h_max);
    combine(y1, Some(y), &[(h0, f0)]);
    f.rhs(t + h0, y1, f1);
    let mut d2 = 0.0;
    for ((a, b), yi) in f1.iter().zip(f0).zip(y) {
        let sc = c.atol + yi.abs() * c.rtol;
        d2 += ((a - b) / sc) * ((a - b) / sc);
    }
    let d2 = d2.sqrt() / h0;
    let der = d1.sqrt().max(d2.abs());
    let h1 = if der <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.sqrt().max(d2)).powf(1.0 / order)
    };
    (100.0 * h0).min(h1.min(h_max))
}

/// When the solution is sampled: t_k = t0 + k·dt for k = 1..=samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Start time (s).
    pub t0: f64,
    /// Interval (s), > 0.
    pub dt: f64,
    /// Number of samples after the start.
    pub samples: usize,
}

/// Where a run stands against its end t0 + samples·dt and its samples t_k = t0 + k·dt.
pub(super) struct Clock {
    at: Sampling,
    t_end: f64,
    next: usize,
}

impl Clock {
    pub(super) fn new(at: Sampling) -> Clock {
        Clock {
            at,
            t_end: at.t0 + at.samples as f64 * at.dt,
            next: 1,
        }
    }

    /// The end of the run.
    pub(super) fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Before a step of `h` from `x`: an underflow when h is below the rounding of t
    /// (0.1 |h| ≤ ε |x|); else h clipped to end the run when the step would (nearly,
    /// 1.01 h) reach it, and whether it does.
    pub(super) fn clip<E>(&self, x: f64, h: &mut f64) -> Result<bool, Stop<E>> {
        if 0.1 * h.abs() <= f64::EPSILON * x.abs() {
            return Err(Stop::Underflow { t: x });
        }
        let last = x + 1.01 * *h - self.t_end > 0.0;
        if last {
            *h = self.t_end - x;
        }
        Ok(last)
    }

    /// The next sample (k, t_k) if it falls at or before `x_new`.
    pub(super) fn due(&self, x_new: f64) -> Option<(usize, f64)> {
        let t = self.at.t0 + self.next as f64 * self.at.dt;
        (self.next <= self.at.samples && t <= x_new).then_some((self.next, t))
    }

    /// The sample of [`Clock::due`] is taken.
    pub(super) fn take(&mut self) {
        self.next += 1;
    }

    /// Whether sample k is the run's last (taken from the final step itself).
    pub(super) fn is_final(&self, k: usize) -> bool {
        k == self.at.samples
    }
}

/// DOP853's error norm from the sums of [`error_sums`](super::stage_sums::error_sums) over
/// `len` components:
/// err = |h| s₅ / √((s₅ + 0.01 s₃) len), the denominator taken as len when not positive.
pub(super) fn dop853_error(s5: f64, s3: f64, h: f64, len: usize) -> f64 {
    let mut deno = s5 + 0.01 * s3;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * s5 * (1.0 / (deno * len as f64)).sqrt()
}

/// Integrate ẏ = f(t, y) from `at.t0` (y is advanced in place to t0 + samples·dt),
/// calling `sample(k, t_k, y(t_k))` at every t_k of `at` from the dense output (the last
/// from the final step itself).
pub fn integrate<F: FirstOrder, E>(
    pair: Pair,
    f: &F,
    control: &Control,
    at: Sampling,
    y: &mut [f64],
    mut sample: impl FnMut(usize, f64, &[f64]) -> Result<(), E>,
) -> Result<Stats, Stop<E>> {
    let Sampling { t0, samples, .. } = at;
    let n = f.dim();
    assert_eq!(y.len(), n, "state length");
    let mut stats = Stats::default();
    if samples == 0 {
        return Ok(stats);
    }
    let mut clock = Clock::new(at);
    let t_end = clock.t_end();
    let h_max = control.h_max.min(t_end - t0);
    let stages = match pair {
        Pair::Dopri5 => 7,
        Pair::Dop853 => 16,
    };
    let (order, n_rcont) = match pair {
        Pair::Dopri5 => (5.0, 5),
        Pair::Dop853 => (8.0, 8),
    };
    let zeros = || vec![0.0; n];
    let mut k: Vec<Vec<f64>> = (0..stages).map(|_| zeros()).collect();
    let mut rcont: Vec<Vec<f64>> = (0..n_rcont).map(|_| zeros()).collect();
    let (mut ys, mut ynew, mut bsum, mut e5, mut e3) =
        (zeros(), zeros(), zeros(), zeros(), zeros());
    let mut out = zeros();

    f.rhs(t0, y, &mut k[0]);
    stats.evaluations += 1;
    let mut h = if control.h_first > 0.0 {
        control.h_first.min(h_max)
    } else {
        stats.evaluations += 1;
        let (a, b) = k.split_at_mut(1);
        initial_step(f, order, control, h_max, t0, y, &a[0], &mut ys, &mut b[0])
    };
    let mut ctl = Controller::new(pair, control, h_max);
    let mut stiffness = StiffnessTest::default();
    let mut x = t0;
    let mut last = false;
    while !last {
        last = clock.clip(x, &mut h)?;
        // Stages 2..=12 (DOP853) or 2..=7 (DOPRI5; the 7th is the FSAL one at t + h).
        let explicit = match pair {
            Pair::Dopri5 => 7,
            Pair::Dop853 => 12,
        };
        for s in 1..explicit {
            let (row, c) = match pair {
                Pair::Dopri5 => (t5::A[s - 1], t5::C[s]),
                Pair::Dop853 => (t8::A[s - 1], t8::C[s]),
            };
            let (done, rest) = k.split_at_mut(s);
            match pair {
                Pair::Dopri5 => {
                    combine_pre(&mut ys, Some(y), Terms::of(row, 1.0, done).get(), Some(h))
                }
                Pair::Dop853 => combine(&mut ys, Some(y), Terms::of(row, h, done).get()),
            }
            f.rhs(x + c * h, &ys, &mut rest[0]);
        }
        stats.evaluations += explicit as u64 - 1;
        let err = match pair {
            Pair::Dopri5 => {
                // ys holds y + h Σ b_j k_j (the 7th stage's argument): the new state.
                std::mem::swap(&mut ys, &mut ynew);
                combine(&mut e5, None, Terms::of(&t5::E, 1.0, &k).get());
                for e in e5.iter_mut() {
                    *e *= h;
                }
                let (sum, _) = error_sums(control.scale(), y, &ynew, &e5, None);
                (sum / n as f64).sqrt()
            }
            Pair::Dop853 => {
                combine(&mut bsum, None, Terms::of(&t8::B, 1.0, &k).get());
                combine(&mut ynew, Some(y), &[(h, &bsum)]);
                combine(&mut e5, None, Terms::of(&t8::E[..12], 1.0, &k).get());
                combine(
                    &mut e3,
                    Some(&bsum),
                    &[
                        (-t8::BHH[0], &k[0]),
                        (-t8::BHH[1], &k[8]),
                        (-t8::BHH[2], &k[11]),
                    ],
                );
                let (s5, s3) = error_sums(control.scale(), y, &ynew, &e5, Some(&e3));
                dop853_error(s5, s3, h, n)
            }
        };
        let (accepted, h_new) = ctl.judge(err, h);
        if !accepted {
            last = false;
            stats.reject();
            h = h_new;
            continue;
        }
        stats.accepted += 1;
        let fsal = match pair {
            Pair::Dopri5 => 6,
            Pair::Dop853 => {
                f.rhs(x + h, &ynew, &mut k[12]);
                stats.evaluations += 1;
                12
            }
        };
        if stiffness.due(stats.accepted) {
            let (h_lam, boundary) = match pair {
                Pair::Dop853 => (h_lambda(h, &k[12], &k[11], &ynew, &ys), 6.1),
                Pair::Dopri5 => {
                    // The 6th stage's argument, y + h Σ_j a_6j k_j, rebuilt into `out`.
                    combine_pre(
                        &mut out,
                        Some(y),
                        Terms::of(t5::A[4], 1.0, &k[..5]).get(),
                        Some(h),
                    );
                    (h_lambda(h, &k[6], &k[5], &ynew, &out), 3.25)
                }
            };
            if stiffness.record(h_lam, boundary) {
                return Err(Stop::Stiff { t: x });
            }
        }
        let x_new = if last { t_end } else { x + h };
        // Samples in (x, x_new]: dense output, built only when one falls in this step.
        if clock.due(x_new).is_some() {
            dense_coefficients(pair, h, x, f, y, &ynew, &mut k, fsal, &mut rcont, &mut ys);
            if pair == Pair::Dop853 {
                stats.evaluations += 3;
            }
            while let Some((i, t)) = clock.due(x_new) {
                let yk: &[f64] = if last && clock.is_final(i) {
                    &ynew
                } else {
                    dense_eval(&rcont, (t - x) / h, &mut out);
                    &out
                };
                sample(i, t, yk).map_err(Stop::Sample)?;
                clock.take();
            }
        }
        y.copy_from_slice(&ynew);
        k.swap(0, fsal);
        x = x_new;
        h = h_new;
    }
    Ok(stats)
}

/// The dense-output coefficients of an accepted step from x to x + h (DOP853 evaluates
/// its stages 14–16 into k[13..16], using `tmp`).
#[allow(clippy::too_many_arguments)]
fn dense_coefficients<F: FirstOrder>(
    pair: Pair,
    h: f64,
    x: f64,
    f: &F,
    y: &[f64],
    ynew: &[f64],
    k: &mut [Vec<f64>],
    fsal: usize,
    rcont: &mut [Vec<f64>],
    tmp: &mut [f64],
) {
    let (r01, rest) = rcont.split_at_mut(2);
    r01[0].copy_from_slice(y);
    combine(&mut r01[1], Some(ynew), &[(-1.0, y)]);
    let (r2, rest) = rest.split_at_mut(1);
    combine(&mut r2[0], None, &[(h, &k[0]), (-1.0, &r01[1])]);
    let (r3, higher) = rest.split_at_mut(1);
    match pair {
        Pair::Dopri5 => {
            // r3 = −h k₇ + (y_new − y) − r2; r4 = h Σ d_j k_j.
            combine(
                &mut r3[0],
                None,
                &[(-h, &k[fsal]), (1.0, &r01[1]), (-1.0, &r2[0])],
            );
            combine(&mut higher[0], None, Terms::of(&t5::D, 1.0, k).get());
            for v in higher[0].iter_mut() {
                *v *= h;
            }
        }
        Pair::Dop853 => {
            combine(&mut r3[0], Some(&r01[1]), &[(-h, &k[fsal]), (-1.0, &r2[0])]);
            for (i, r) in higher.iter_mut().enumerate() {
                combine(r, None, Terms::of(&t8::D[i][..12], 1.0, k).get());
            }
            for s in 13..16 {
                let (done, rest) = k.split_at_mut(s);
                combine(tmp, None, Terms::of(t8::A[s - 1], 1.0, done).get());
                for (ti, yi) in tmp.iter_mut().zip(y) {
                    *ti = yi + *ti * h;
                }
                f.rhs(x + t8::C[s] * h, tmp, &mut rest[0]);
            }
            for (i, r) in higher.iter_mut().enumerate() {
                let d = &t8::D[i];
                let terms = [12, 13, 14, 15].map(|s| (d[s], k[s].as_slice()));
                combine(tmp, Some(r), &terms);
                for (ri, ti) in r.iter_mut().zip(tmp.iter()) {
                    *ri = ti * h;
                }
            }
        }
    }
}

/// y(x + θh) from the dense-output coefficients, into `out`.
pub(super) fn dense_eval(rcont: &[Vec<f64>], theta: f64, out: &mut [f64]) {
    let t1 = 1.0 - theta;
    // Horner in alternating θ, 1 − θ from the highest coefficient down.
    let m = rcont.len();
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = rcont[m - 1][i];
        for (j, r) in rcont[..m - 1].iter().enumerate().rev() {
            let w = if j % 2 == 0 { theta } else { t1 };
            acc = r[i] + acc * w;
        }
        *o = acc;
    }
}
