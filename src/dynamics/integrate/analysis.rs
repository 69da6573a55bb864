//! Step-size analysis of the fixed-step methods, exact for the harmonic lattice.
//!
//! Every normal mode of the linear lattice is an oscillator ẍ = −ω² x − γ ẋ, and a
//! fixed-step method maps (x, ẋ) linearly: one step is a 2 x 2 matrix M(ωh, γh),
//! obtained here by running the method itself on a one-site model. From M:
//! - stability: spectral radius ρ(M) ≤ 1. The limit h* is the first h (scanning up in
//!   steps of 2%, then bisecting) where ρ > 1 + 1e-12; the fastest mode decides it;
//! - accuracy: for γ = 0 the eigenvalues are ρ e^{±iθ}, so over a run of duration T the
//!   fastest mode accumulates a phase error (T/h)|θ − ωh| and an amplitude error
//!   (T/h)|ln ρ| — their sum, relative to the amplitude, is the error estimate `auto`
//!   holds to `run.tolerance`.

use super::splitting::{Verlet, Yoshida4};
use super::{rk4::Rk4, Method, Model, Stepper};
use crate::dynamics::State;
use crate::mat2::Mat2;

/// One oscillator ẍ = −ω² φ(t) x − γ ẋ, unit mass; φ = 1 without forcing, else the
/// spring modulation 1 + h cos(Ω t + ϕ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// ω in s⁻¹.
    pub omega: f64,
    /// γ in s⁻¹.
    pub gamma: f64,
    /// The spring modulation, if any.
    pub forcing: Option<crate::dynamics::Forcing>,
}

impl Model for Oscillator {
    fn accelerations(&self, u: &[f64], t: f64, out: &mut [f64]) {
        let k = self.omega * self.omega * self.forcing.map_or(1.0, |f| f.factor(t));
        for (o, x) in out.iter_mut().zip(u) {
            *o = -k * x;
        }
    }
    fn damping(&self) -> f64 {
        self.gamma
    }
    fn temperature(&self) -> f64 {
        0.0
    }
    fn mass(&self) -> f64 {
        1.0
    }
}

/// The one-step matrix of a fixed-step `method` on the oscillator; columns are the
/// images of (x, ẋ) = (1, 0) and (0, 1). `thermal` selects the BAOAB form of
/// `verlet` (its noise is additive and does not enter M). Panics for adaptive methods
/// (programmer error).
pub fn one_step_matrix(method: Method, omega: f64, gamma: f64, h: f64, thermal: bool) -> Mat2 {
    let osc = Oscillator {
        omega,
        gamma,
        forcing: None,
    };
    let mut m = [[0.0; 2]; 2];
    for (col, (x, v)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
        let mut s = State {
            t: 0.0,
            u: vec![x],
            v: vec![v],
        };
        let mut stepper: Box<dyn Stepper<Oscillator>> = match method {
            Method::Verlet => {
                let mut v = Verlet::new(1, 0);
                v.force_baoab = thermal;
                Box::new(v)
            }
            Method::Yoshida4 => Box::new(Yoshida4::new(1)),
            Method::Rk4 => Box::new(Rk4::new(1)),
            _ => panic!("one_step_matrix needs a fixed-step method"),
        };
        stepper.init(&osc, &s);
        stepper.step(&osc, &mut s, h);
        m[0][col] = s.u[0];
        m[1][col] = s.v[0];
    }
    m
}

fn stable(method: Method, omega: f64, gamma: f64, h: f64, thermal: bool) -> bool {
    let rho = crate::mat2::spectral_radius(one_step_matrix(method, omega, gamma, h, thermal));
    rho.is_finite() && rho <= 1.0 + 1e-12
}

/// Largest stable step for the fastest mode ω (s), or infinity if no limit below
/// 10⁴/ω exists (adaptive methods: always infinity — their controller keeps them stable).
pub fn stability_limit(method: Method, omega: f64, gamma: f64, thermal: bool) -> f64 {
    if !method.is_fixed_step() || omega <= 0.0 {
        return f64::INFINITY;
    }
    let mut h = 1e-3 / omega;
    while h < 1e4 / omega {
        let next = h * 1.02;
        if !stable(method, omega, gamma, next, thermal) {
            let (mut lo, mut hi) = (h, next);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if stable(method, omega, gamma, mid, thermal) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return lo;
        }
        h = next;
    }
    f64::INFINITY
}

/// Predicted relative error of the fastest mode after `duration` with step h (γ = 0).
pub fn predicted_error(method: Method, omega: f64, h: f64, duration: f64, thermal: bool) -> f64 {
    let m = one_step_matrix(method, omega, 0.0, h, thermal);
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = det - 0.25 * tr * tr;
    if disc <= 0.0 {
        return f64::INFINITY;
    }
    let theta = disc.sqrt().atan2(0.5 * tr);
    let per_step = (theta - omega * h).abs() + 0.5 * det.ln().abs();
    duration / h * per_step
}

/// The largest step h ≤ `h_max` (and below the stability limit) whose predicted error
/// over `duration` is within `tolerance`; None if it would be below 10⁻⁸/ω.
pub fn step_for_tolerance(
    method: Method,
    omega: f64,
    gamma: f64,
    thermal: bool,
    duration: f64,
    tolerance: f64,
    h_max: f64,
) -> Option<f64> {
    if omega <= 0.0 {
        return Some(h_max);
    }
    let mut h = h_max.min(0.9 * stability_limit(method, omega, gamma, thermal));
    while h > 1e-8 / omega {
        if predicted_error(method, omega, h, duration, thermal) <= tolerance {
            return Some(h);
        }
        h /= 1.05;
    }
    None
}

/// Most steps of one modulation period the forced check integrates.
const MAX_PERIOD_STEPS: f64 = 2.0e6;

/// Growth rate (s⁻¹) of a fixed-step `method` with step `h` on one modulated mode,
/// ẍ = −ω² (1 + h_d cos Ω t) x − γ ẋ, over whole modulation periods: ln ρ(M)/T of the
/// method's own map over one period (its discrete Floquet multiplier), the step
/// adjusted so that a whole number of steps fills the period. None when a period takes
/// more than 2e6 steps (the check would cost more than it saves).
pub fn forced_growth_rate(
    method: Method,
    omega: f64,
    gamma: f64,
    forcing: crate::dynamics::Forcing,
    h: f64,
) -> Option<f64> {
    let period = 2.0 * std::f64::consts::PI / forcing.omega;
    let steps = (period / h).ceil();
    if !(steps.is_finite() && steps <= MAX_PERIOD_STEPS) {
        return None;
    }
    let h = period / steps;
    let model = Oscillator {
        omega,
        gamma,
        forcing: Some(forcing),
    };
    // Two independent copies: (x, v) = (1, 0) and (0, 1), the map's columns.
    let mut s = State {
        t: 0.0,
        u: vec![1.0, 0.0],
        v: vec![0.0, 1.0],
    };
    let mut stepper: Box<dyn Stepper<Oscillator>> = match method {
        Method::Verlet => Box::new(Verlet::new(2, 0)),
        Method::Yoshida4 => Box::new(Yoshida4::new(2)),
        Method::Rk4 => Box::new(Rk4::new(2)),
        _ => return None,
    };
    stepper.init(&model, &s);
    for _ in 0..steps as u64 {
        stepper.step(&model, &mut s, h);
    }
    let m: Mat2 = [[s.u[0], s.u[1]], [s.v[0], s.v[1]]];
    let rho = crate::mat2::spectral_radius(m);
    Some(rho.ln() / period)
}

/// What an adaptive pair costs for a run, from a pilot on its fastest mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptivePilot {
    /// rtol = atol at which the fastest mode's predicted error meets the target.
    pub rtol: f64,
    /// Predicted right-hand side evaluations over the run.
    pub evaluations: f64,
    /// Predicted relative error of the fastest mode at the end of the run.
    pub error: f64,
}

/// Periods of the fastest mode a pilot integrates (at most; fewer if the run is shorter).
const PILOT_PERIODS: f64 = 200.0;

/// Loosest rtol (= atol) of `pair` whose fastest-mode error over `duration` stays
/// within `tolerance`, and the evaluations that costs: the pair runs on the undamped
/// oscillator ẍ = −ω² x from (A, 0), A = `amplitude` (the state's largest displacement:
/// with atol = rtol the control is absolute below unit size, so the relative error
/// depends on it), over T_p = min(duration, 200 periods); its error against A cos ωt
/// (the larger of the 2-norm of (x, ẋ/ω) relative to A and the relative energy error)
/// grows linearly with time (phase and energy drift), so the
/// run's error is predicted as e(T_p)·duration/T_p, the evaluations as n(T_p)·duration/T_p.
/// rtol is tried at `tolerance`·10^(−k/2) down to 1e-14; None if none holds.
///
/// The same error measure as the fixed-step [`step_for_tolerance`], so `auto` compares
/// methods at equal predicted error. A lattice's fast modes usually carry less of the
/// norm than the pilot's, so its steps are longer: the estimate errs on the costly side.
pub fn adaptive_pilot(
    pair: super::dormand_prince::Pair,
    omega: f64,
    amplitude: f64,
    duration: f64,
    tolerance: f64,
) -> Option<AdaptivePilot> {
    if !(omega > 0.0 && duration > 0.0 && tolerance > 0.0) {
        return None;
    }
    for k in 0..=40 {
        // tolerance·10^(−k/2), to three digits (1e-8, 3.16e-9, 1e-9, ...).
        let rtol: f64 = format!("{:.2e}", tolerance.min(0.1) * 10f64.powf(-0.5 * k as f64))
            .parse()
            .unwrap_or(f64::NAN);
        if rtol.is_nan() || rtol < 1e-14 {
            break;
        }
        let (error, evaluations) = pilot_run(pair, omega, amplitude, duration, rtol)?;
        if error <= tolerance {
            return Some(AdaptivePilot {
                rtol,
                evaluations,
                error,
            });
        }
    }
    None
}

/// One pilot of [`adaptive_pilot`] at `rtol`: the predicted fastest-mode error over
/// `duration` and the predicted evaluations (None if the pair stops early).
pub fn pilot_run(
    pair: super::dormand_prince::Pair,
    omega: f64,
    amplitude: f64,
    duration: f64,
    rtol: f64,
) -> Option<(f64, f64)> {
    use super::dormand_prince::{integrate, Control, FirstOrder, Sampling};
    struct Osc(f64);
    impl FirstOrder for Osc {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -self.0 * self.0 * y[0];
        }
    }
    if !(omega > 0.0 && duration > 0.0 && rtol > 0.0 && amplitude > 0.0 && amplitude.is_finite()) {
        return None;
    }
    let t_p = duration.min(PILOT_PERIODS * 2.0 * std::f64::consts::PI / omega);
    let scale = duration / t_p;
    let mut y = [amplitude, 0.0];
    let at = Sampling {
        t0: 0.0,
        dt: t_p,
        samples: 1,
    };
    let control = Control::hairer(pair, rtol);
    let stats = integrate(pair, &Osc(omega), &control, at, &mut y, |_, _, _| {
        Ok::<(), std::convert::Infallible>(())
    })
    .ok()?;
    let (c, s) = ((omega * t_p).cos(), (omega * t_p).sin());
    let (x, v) = (y[0] / amplitude, y[1] / (omega * amplitude));
    // The state's error and the energy's: an explicit pair's energy drifts secularly
    // (about twice its amplitude error), which a conservative run reports.
    let error = (x - c).hypot(v + s).max((x * x + v * v - 1.0).abs()) * scale;
    Some((error, stats.evaluations as f64 * scale))
}
