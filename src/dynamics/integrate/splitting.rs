//! Splitting integrators: Strang splitting with the damping applied exactly, BAOAB for
//! the Langevin bath, and Yoshida's fourth-order composition.
//!
//! Without a bath (`verlet`): with B(h) the kick v += h a(u, t) and Φ(h) the exact flow
//! of the damped free motion u̇ = v, v̇ = −γ v,
//!
//! ```text
//! Φ(h): v ← e^{−γh} v,  u ← u + v (1 − e^{−γh})/γ,       step = B(h/2) Φ(h) B(h/2),
//! ```
//!
//! second order, symplectic for γ = 0 (velocity Verlet), and exact in the overdamped
//! limit (γh ≫ 1 it becomes u ← u + h F/(mγ)), so any γ is stable.
//! With a bath (BAOAB, Leimkuhler & Matthews 2013): B(h/2) A(h/2) O(h) A(h/2) B(h/2),
//! A the drift u += h v, O the exact Ornstein–Uhlenbeck velocity update
//! `v ← e^{−γh} v + √((1 − e^{−2γh}) k_B T/m) ξ` — for harmonic springs the sampled
//! configurations have exactly the equilibrium distribution at every stable step.
//!
//! `yoshida4`: S(w₁h) S(w₀h) S(w₁h), S the bath-free step, w₁ = 1/(2 − 2^{1/3}),
//! w₀ = 1 − 2w₁; fourth order because S is symmetric (Φ(−h) = Φ(h)⁻¹).
//! One force evaluation per S (the last kick's force is reused by the next step).

use super::{Model, Stepper};
use crate::dynamics::State;
use rand_distr::{Distribution, StandardNormal};

/// The bath-free Strang step and BAOAB (when the model has a temperature).
pub struct Verlet {
    acc: Vec<f64>,
    rng: rand::rngs::Xoshiro256PlusPlus,
    /// Use BAOAB even at zero temperature (for the step analysis of bath runs).
    pub force_baoab: bool,
}

impl Verlet {
    /// A stepper for `dof` degrees of freedom; `seed` drives the bath noise.
    pub fn new(dof: usize, seed: u64) -> Verlet {
        Verlet {
            acc: vec![0.0; dof],
            rng: crate::rng::rng(seed ^ 0x5eed_ba7b_0000_0001),
            force_baoab: false,
        }
    }
}

/// e^{−γh} and (1 − e^{−γh})/γ (→ h as γ → 0), without cancellation.
fn damped_drift(gamma: f64, h: f64) -> (f64, f64) {
    let x = gamma * h;
    let c = (-x).exp();
    let g = if x.abs() < 1e-300 {
        h
    } else {
        -(-x).exp_m1() / gamma
    };
    (c, g)
}

/// B(h/2) Φ(h) B(h/2) from time s.t (acc holds a(u, t) on entry and a(u, t+h) on exit).
fn strang<M: Model>(model: &M, acc: &mut [f64], s: &mut State, h: f64) {
    let (c, g) = damped_drift(model.damping(), h);
    let half = 0.5 * h;
    for ((u, v), a) in s.u.iter_mut().zip(s.v.iter_mut()).zip(acc.iter()) {
        *v += half * a;
        *u += g * *v;
        *v *= c;
    }
    s.t += h;
    model.accelerations(&s.u, s.t, acc);
    for (v, a) in s.v.iter_mut().zip(acc.iter()) {
        *v += half * a;
    }
}

impl<M: Model> Stepper<M> for Verlet {
    fn init(&mut self, model: &M, s: &State) {
        model.accelerations(&s.u, s.t, &mut self.acc);
    }

    fn step(&mut self, model: &M, s: &mut State, h: f64) {
        let kt = model.temperature();
        if kt <= 0.0 && !self.force_baoab {
            strang(model, &mut self.acc, s, h);
            return;
        }
        let half = 0.5 * h;
        let c = (-model.damping() * h).exp();
        let sigma = (-(-2.0 * model.damping() * h).exp_m1() * kt / model.mass()).sqrt();
        for ((u, v), a) in s.u.iter_mut().zip(s.v.iter_mut()).zip(self.acc.iter()) {
            *v += half * a;
            *u += half * *v;
            let xi: f64 = StandardNormal.sample(&mut self.rng);
            *v = c * *v + sigma * xi;
            *u += half * *v;
        }
        s.t += h;
        model.accelerations(&s.u, s.t, &mut self.acc);
        for (v, a) in s.v.iter_mut().zip(self.acc.iter()) {
            *v += half * a;
        }
    }

    fn evals_per_step(&self) -> u64 {
        1
    }

    fn order(&self) -> u32 {
        2
    }
}

/// Yoshida's fourth-order composition of the bath-free Strang step.
pub struct Yoshida4 {
    acc: Vec<f64>,
}

impl Yoshida4 {
    /// A stepper for `dof` degrees of freedom.
    pub fn new(dof: usize) -> Yoshida4 {
        Yoshida4 {
            acc: vec![0.0; dof],
        }
    }
}

/// Yoshida's weights (w₁, w₀).
pub fn yoshida_weights() -> (f64, f64) {
    let w1 = 1.0 / (2.0 - 2f64.cbrt());
    (w1, 1.0 - 2.0 * w1)
}

impl<M: Model> Stepper<M> for Yoshida4 {
    fn init(&mut self, model: &M, s: &State) {
        model.accelerations(&s.u, s.t, &mut self.acc);
    }

    fn step(&mut self, model: &M, s: &mut State, h: f64) {
        let (w1, w0) = yoshida_weights();
        for w in [w1, w0, w1] {
            strang(model, &mut self.acc, s, w * h);
        }
    }

    fn evals_per_step(&self) -> u64 {
        3
    }

    fn order(&self) -> u32 {
        4
    }
}
