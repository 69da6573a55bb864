//! Law: the splitting integrators are symplectic for γ = 0, so their energy error stays
//! bounded — it oscillates with amplitude O((ω h)²) (verlet) or O((ω h)⁴) (yoshida4) and
//! does not drift — over 10⁶ steps, here on the anharmonic lattice (quartic β = 5, bond
//! stretches up to ~0.1 a), where conservation is not automatic. No drift: the mean
//! |ΔE| of the last tenth of the run is within 3x that of the first tenth, and the
//! maximum is below C (ωh)^p with C = 1 (the backward-error Hamiltonian differs from
//! E by O((ωh)^p) relative).

use crate::common;
use common::lattice;
use granlat::dynamics::integrate::{self, Method, Observer, ObserverStop, Settings};
use granlat::dynamics::State;
use granlat::dynamics::System;
use granlat::lattice::DisplacementField;
use granlat::scene::Boundary;

struct EnergyLog<'a> {
    sys: &'a System,
    e0: f64,
    rel: Vec<f64>,
}

impl Observer for EnergyLog<'_> {
    fn observe_sample(&mut self, _k: usize, s: &State) -> Result<(), ObserverStop> {
        let (k, p) = self.sys.energies(&s.u, &s.v, s.t);
        if self.rel.is_empty() {
            self.e0 = k + p;
        }
        self.rel.push(((k + p) - self.e0).abs() / self.e0);
        Ok(())
    }
}

#[test]
fn splitting_methods_conserve_energy_without_drift_over_a_million_steps() {
    let mut l = lattice(4, Boundary::Periodic, 2.0, 0.37, 1.0);
    l.springs.quartic = 5.0;
    let sys = System::new(l.clone(), 0.0, None, None);
    let mut s0 = State::rest(l.dof());
    s0.u = DisplacementField::mode_11t(&l, 1, 0.08).u;
    // A second, incommensurate excitation so the motion is not a single periodic orbit.
    for (u, w) in
        s0.u.iter_mut()
            .zip(DisplacementField::mode_11t(&l, 2, 0.03).u)
    {
        *u += w;
    }
    let omega = sys.omega_max();
    for (method, h, order) in [
        (Method::Verlet, 0.05 / omega, 2),
        (Method::Yoshida4, 0.15 / omega, 4),
    ] {
        let steps: u64 = 1_000_000 / method.evals_per_step().unwrap();
        let samples = 1000;
        let per = steps / samples;
        let settings = Settings {
            method,
            step: h,
            tolerance: 0.0,
            sample_hz: 1.0 / (per as f64 * h),
            samples: samples as usize,
        };
        let mut log = EnergyLog {
            sys: &sys,
            e0: 0.0,
            rel: Vec::new(),
        };
        let mut s = s0.clone();
        let stats = integrate::run(&sys, omega, &settings, &mut s, &mut log).unwrap();
        assert!(
            stats.rhs_evaluations >= 999_000,
            "{}",
            stats.rhs_evaluations
        );
        let tenth = log.rel.len() / 10;
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let first = mean(&log.rel[1..tenth]);
        let last = mean(&log.rel[log.rel.len() - tenth..]);
        let max = log.rel.iter().copied().fold(0.0, f64::max);
        let bound = (omega * h).powi(order);
        println!("{}: h ω = {:.3}, max |ΔE|/E = {max:.2e} (bound {bound:.2e}), first/last tenth {first:.2e} / {last:.2e}", method.name(), omega * h);
        assert!(
            max < bound,
            "{}: energy error {max} above {bound}",
            method.name()
        );
        assert!(
            last < 3.0 * first,
            "{}: drift {first} -> {last}",
            method.name()
        );
    }
}
