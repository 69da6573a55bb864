//! Law: `dop853_nystrom` is DOP853 applied, step by step, to the damping-free transform
//! w(τ) = e^{γτ/2} u(x + τ), p = ẇ, of `ü = a(u, t) − γ u̇`, written in Nyström form
//! (the stage derivatives of w are the stage values of p, so W_s = w₀ + c_s h p₀ +
//! h² Σ (A·A)_sj g_j). Its slow, obviously-correct twin is the first-order in-place
//! DOP853 on (w, p) with ẇ = p, ṗ = e^{qτ}(a(e^{−qτ}w) + q² e^{−qτ}w), one step at a
//! time from the mapped state, mapped back after each step. The two differ only in the
//! rounding of the products A·A, b·A (a few ε of each weight) and in how the stage sums
//! of at most 17 terms are grouped (≤ 2ε per term): about 64 ε of the state's size per
//! step, so K steps stay within K · 64 ε · max|y| (the steps are short, h ω ≈ 0.2, so
//! nothing amplifies the differences over 40 steps).

use crate::common;
use common::{lattice, random_field};
use granlat::dynamics::integrate::dormand_prince::{
    self as dp, Control, FirstOrder, Pair, Sampling,
};
use granlat::dynamics::integrate::{nystrom, Model};
use granlat::dynamics::State;
use granlat::dynamics::{Forcing, System};
use granlat::scene::Boundary;

/// The transformed system on (w, p) for a step starting at `x`.
struct Transformed<'a> {
    system: &'a System,
    x: f64,
    n: usize,
}

impl FirstOrder for Transformed<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&self, tau: f64, y: &[f64], dy: &mut [f64]) {
        let q = 0.5 * self.system.damping();
        let (w, p) = y.split_at(self.n);
        let (dw, dp) = dy.split_at_mut(self.n);
        dw.copy_from_slice(p);
        let u: Vec<f64> = w.iter().map(|wi| (-q * tau).exp() * wi).collect();
        Model::accelerations(self.system, &u, self.x + tau, dp);
        for (g, ui) in dp.iter_mut().zip(&u) {
            *g = (q * tau).exp() * (*g + q * q * ui);
        }
    }
}

/// Every step accepted at exactly h (a tolerance no error reaches, h_max = h).
fn fixed(h: f64) -> Control {
    Control {
        h_first: h,
        h_max: h,
        ..Control::hairer(Pair::Dop853, 1e30)
    }
}

/// K steps of the twin from (u, v) at t0.
fn twin(system: &System, s: &State, h: f64, steps: usize) -> Vec<f64> {
    let n = s.u.len();
    let q = 0.5 * system.damping();
    let mut u = s.u.clone();
    let mut v = s.v.clone();
    for k in 0..steps {
        let x = s.t + k as f64 * h;
        let f = Transformed { system, x, n };
        // (w, p) = (u, v + q u) at τ = 0.
        let mut y: Vec<f64> = u
            .iter()
            .copied()
            .chain(v.iter().zip(&u).map(|(vi, ui)| vi + q * ui))
            .collect();
        let at = Sampling {
            t0: 0.0,
            dt: h,
            samples: 1,
        };
        dp::integrate(Pair::Dop853, &f, &fixed(h), at, &mut y, |_, _, _| {
            Ok::<(), String>(())
        })
        .unwrap();
        let sig = (-q * h).exp();
        for i in 0..n {
            u[i] = sig * y[i];
            v[i] = sig * (y[n + i] - q * y[i]);
        }
    }
    u.into_iter().chain(v).collect()
}

fn nystrom_run(system: &System, s: &State, h: f64, steps: usize) -> Vec<f64> {
    let mut y: Vec<f64> = s.u.iter().chain(&s.v).copied().collect();
    let at = Sampling {
        t0: s.t,
        dt: steps as f64 * h,
        samples: 1,
    };
    let st = nystrom::integrate(
        system,
        &fixed(h),
        at,
        &mut y,
        |_, _, _| Ok::<(), String>(()),
    )
    .unwrap();
    assert_eq!(st.accepted, steps as u64, "one accepted step per h");
    y
}

#[test]
fn the_nystrom_form_is_dop853_on_the_transformed_system() {
    let forcing = Forcing {
        depth: 0.3,
        omega: 2.0 * std::f64::consts::PI * 1.7,
        phase: 0.2,
    };
    let cases = [
        // (boundary, quartic β, γ, forcing)
        (Boundary::Periodic, 0.0, 0.4, Some(forcing)),
        (Boundary::Periodic, 20.0, 0.4, Some(forcing)),
        (Boundary::Fixed, 0.0, 2.0, None),
        (Boundary::Free, 20.0, 0.0, Some(forcing)),
    ];
    for (boundary, beta, gamma, forcing) in cases {
        let mut l = lattice(6, boundary, 2.0, 0.37, 1.0);
        l.springs.quartic = beta;
        let system = System::new(l.clone(), gamma, forcing, None);
        let mut s = State::rest(l.dof());
        s.u = random_field(l.dof(), 0.05, 3);
        s.v = random_field(l.dof(), 0.2, 4);
        s.t = 0.3;
        let (h, steps) = (0.02, 40);
        let a = nystrom_run(&system, &s, h, steps);
        let b = twin(&system, &s, h, steps);
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diff = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        let bound = steps as f64 * 64.0 * f64::EPSILON * scale;
        println!("{boundary:?} β {beta} γ {gamma}: |Δ| {diff:.2e} (bound {bound:.2e}, scale {scale:.2e})");
        assert!(
            diff <= bound,
            "{boundary:?} β {beta} γ {gamma}: {diff:e} > {bound:e}"
        );
        // And the step is not trivial: the state moved by far more than the bound.
        let moved = a
            .iter()
            .zip(s.u.iter().chain(&s.v))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(moved > 1e8 * bound, "{boundary:?}: moved {moved:e}");
    }
}
