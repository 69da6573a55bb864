//! Adaptive Dormand–Prince integrators on the lattice: `dopri5` (order 5(4)) and
//! `dop853` (order 8(5,3)), with their dense output giving the samples.
//!
//! [`run`] uses the in-place solver of [`super::dormand_prince`] on y = (u, v), with
//! exact stage times, or DOP853 in the Nyström form of [`super::nystrom`]. [`run_ode_solvers`] is the same pair from the ode_solvers crate,
//! kept as the reference (`ode_solvers_dopri5`, `ode_solvers_dop853`):
//!
//! The system is made autonomous before it is handed over: time rides along as an extra
//! state component τ with τ' = 1, and the forces are evaluated at τ. ode_solvers 0.6.2
//! evaluates DOP853's 12th stage at t instead of t + h (its c₁₂ is 0, not 1), which for
//! time-dependent forcing silently degrades the method to low order and trips its
//! stiffness detector; with τ in the state the stage times are exact (Σ_j a_sj = c_s).
//!
//! ode_solvers stores every dense-output sample and allocates per step, so the run is
//! cut into chunks of samples (each chunk a fresh solve starting from the last sample,
//! which costs a few extra evaluations to pick its first step) to bound memory. Each
//! chunk starts from the dense-output sample that ended the previous one.

use super::dormand_prince::{self as dp, Control};
pub use super::first_order::Lattice;
use super::{nystrom, Model, RunStats};
use crate::dynamics::State;
use ode_solvers::OutputType;
use ode_solvers::{DVector, Dop853, Dopri5};

/// Which Dormand–Prince pair (the in-place solver's and ode_solvers' alike).
pub use super::dormand_prince::Pair;

/// The autonomous first-order system y = (u, v, τ), ẏ = (v, a(u, τ) − γ v, 1).
struct Rhs<'a, M: Model> {
    model: &'a M,
    n: usize,
}

impl<M: Model> ode_solvers::System<f64, DVector<f64>> for Rhs<'_, M> {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let (y, dy) = (y.as_slice(), dy.as_mut_slice());
        let tau = y[2 * self.n];
        dy[2 * self.n] = 1.0;
        let (dy_u, rest) = dy.split_at_mut(self.n);
        let dy_v = &mut rest[..self.n];
        self.model.accelerations(&y[..self.n], tau, dy_v);
        let gamma = self.model.damping();
        for i in 0..self.n {
            dy_u[i] = y[self.n + i];
            dy_v[i] -= gamma * y[self.n + i];
        }
    }
}

/// How the in-place solver sees the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// The first-order system y = (u, v) ([`Lattice`], any pair).
    FirstOrder,
    /// DOP853 in Nyström form on the damping-free transform ([`super::nystrom`]; the
    /// pair is DOP853's).
    Nystrom,
}

/// Why an adaptive run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum AdaptiveStop<E> {
    /// The sample callback refused to go on, for its own reason.
    Sample(E),
    /// The solver gave up (step underflow, stiffness, ode_solvers' own error), in words.
    Solver(String),
}

/// Integrate from `state` through `samples` further sample intervals of `dt` with the
/// in-place solver in `form`, calling `sample(k, state)` for k = 1..=samples. Returns
/// the statistics, or why it stopped.
#[allow(clippy::too_many_arguments)]
pub fn run<M: Model, E>(
    model: &M,
    pair: Pair,
    form: Form,
    tolerance: f64,
    state: &mut State,
    dt: f64,
    samples: usize,
    mut sample: impl FnMut(usize, &State) -> Result<(), E>,
) -> Result<RunStats, AdaptiveStop<E>> {
    let n = state.u.len();
    let system = Lattice::new(model, n);
    let mut y: Vec<f64> = state.u.iter().chain(&state.v).copied().collect();
    let mut view = state.clone();
    let at = dp::Sampling {
        t0: state.t,
        dt,
        samples,
    };
    let each = |k, t, yk: &[f64]| {
        view.u.copy_from_slice(&yk[..n]);
        view.v.copy_from_slice(&yk[n..]);
        view.t = t;
        sample(k, &view)
    };
    let control = Control::hairer(pair, tolerance);
    let st = match form {
        Form::FirstOrder => dp::integrate(pair, &system, &control, at, &mut y, each),
        Form::Nystrom => nystrom::integrate(model, &control, at, &mut y, each),
    }
    .map_err(|stop| match stop {
        dp::Stop::Underflow { t } => {
            AdaptiveStop::Solver(format!("step size underflow at t = {t} s"))
        }
        dp::Stop::Stiff { t } => AdaptiveStop::Solver(format!(
            "the problem is stiff at t = {t:.4} s (the step is held by the method's stability, not by the tolerance)"
        )),
        dp::Stop::Sample(e) => AdaptiveStop::Sample(e),
    })?;
    *state = view;
    Ok(RunStats {
        steps: st.accepted,
        rejected_steps: st.rejected,
        rhs_evaluations: st.evaluations,
    })
}

/// Bytes of dense output one chunk may hold.
const CHUNK_BYTES: usize = 64 << 20;

/// [`run`] with ode_solvers' solver (the reference; see the module docs).
pub fn run_ode_solvers<M: Model, E>(
    model: &M,
    pair: Pair,
    tolerance: f64,
    state: &mut State,
    dt: f64,
    samples: usize,
    mut sample: impl FnMut(usize, &State) -> Result<(), E>,
) -> Result<RunStats, AdaptiveStop<E>> {
    let n = state.u.len();
    let per_chunk = (CHUNK_BYTES / (16 * n.max(1))).clamp(1, 4096);
    let t0 = state.t;
    let mut stats = RunStats::default();
    let mut done = 0;
    while done < samples {
        let m = per_chunk.min(samples - done);
        let ta = t0 + done as f64 * dt;
        // ode_solvers 0.6.2 fills the dense-output point at exactly x_end from a stale
        // interpolant; ending a hair (1e-6 of a sample interval) later keeps every sample
        // we use strictly inside a step.
        let tb = t0 + (done + m) as f64 * dt + 1e-6 * dt;
        let y0 = DVector::from_iterator(
            2 * n + 1,
            state.u.iter().chain(&state.v).copied().chain([ta]),
        );
        let rhs = Rhs { model, n };
        let mut emit = |xs: &[f64], ys: &[DVector<f64>]| -> Result<(), AdaptiveStop<E>> {
            // Dense output holds ta, ta + dt, ..., tb in order.
            for (k, (x, y)) in xs.iter().zip(ys).enumerate().skip(1).take(m) {
                let want = ta + k as f64 * dt;
                let y = Some(y.as_slice())
                    .filter(|_| (x - want).abs() <= 1e-6 * dt)
                    .ok_or_else(|| {
                        AdaptiveStop::Solver(format!(
                            "internal: ode_solvers gave no dense output at t = {want} s"
                        ))
                    })?;
                state.u.copy_from_slice(&y[..n]);
                state.v.copy_from_slice(&y[n..2 * n]);
                state.t = want;
                sample(done + k, state).map_err(AdaptiveStop::Sample)?;
            }
            if xs.len() <= m {
                return Err(AdaptiveStop::Solver(format!(
                    "internal: ode_solvers gave {} dense outputs, expected {}",
                    xs.len(),
                    m + 1
                )));
            }
            Ok(())
        };
        // Hairer's defaults for safety, β, fac_min, fac_max; n_max effectively unbounded.
        macro_rules! solve {
            ($solver:ident, $beta:expr, $fac_min:expr, $fac_max:expr) => {{
                let mut s = $solver::from_param(
                    rhs,
                    ta,
                    tb,
                    dt,
                    y0,
                    tolerance,
                    tolerance,
                    0.9,
                    $beta,
                    $fac_min,
                    $fac_max,
                    tb - ta,
                    0.0,
                    u32::MAX,
                    1000,
                    OutputType::Dense,
                );
                let st = s
                    .integrate()
                    .map_err(|e| AdaptiveStop::Solver(format!("{e}")))?;
                let (xs, ys) = s.results().get();
                emit(xs, ys)?;
                st
            }};
        }
        let st = match pair {
            Pair::Dopri5 => solve!(Dopri5, 0.04, 0.2, 10.0),
            Pair::Dop853 => solve!(Dop853, 0.0, 0.333, 6.0),
        };
        stats.rhs_evaluations += u64::from(st.num_eval);
        stats.steps += u64::from(st.accepted_steps);
        stats.rejected_steps += u64::from(st.rejected_steps);
        done += m;
    }
    Ok(stats)
}
