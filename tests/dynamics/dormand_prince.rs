//! The in-place Dormand–Prince solver against its reference, ode_solvers 0.6.2, on the
//! same problem and settings: with the error norm summed in index order as ode_solvers
//! does (`sequential_norm`), the same algorithm (Hairer's step control and initial
//! step) must take the same accepted and rejected steps and give the same samples to
//! rounding (1e-12 of the solution's size; the stage sums are grouped as theirs, so
//! they agree to a few ulps). The default solver sums the norm in 8 lanes: its steps
//! differ from those by rounding of the step sizes only, so the answers must be the
//! same steps' answers to well within the tolerance (0.5·tol).
//! The problem is autonomous (no forcing), where ode_solvers' DOP853 stage time c₁₂ = 0
//! does not matter; time-dependent problems are checked against exact answers in
//! tests/dynamics/integrators_exact.rs.

use granlat::dynamics::integrate::dormand_prince::{
    self as dp, Control, FirstOrder, Pair, Sampling,
};
use ode_solvers::{DVector, Dop853, Dopri5, OutputType};

/// A damped chain of N unit masses with fixed ends and unequal springs,
/// y = (x, v): ẍ_i = k_i (x_{i+1} − x_i) − k_{i−1} (x_i − x_{i−1}) − γ ẋ_i.
struct Chain {
    k: Vec<f64>,
    gamma: f64,
}

impl Chain {
    fn n(&self) -> usize {
        self.k.len() - 1
    }
    fn eval(&self, y: &[f64], dy: &mut [f64]) {
        let n = self.n();
        let x = |i: isize| {
            if i < 0 || i >= n as isize {
                0.0
            } else {
                y[i as usize]
            }
        };
        for i in 0..n {
            let ii = i as isize;
            dy[i] = y[n + i];
            dy[n + i] = self.k[i + 1] * (x(ii + 1) - x(ii))
                - self.k[i] * (x(ii) - x(ii - 1))
                - self.gamma * y[n + i];
        }
    }
}

impl FirstOrder for Chain {
    fn dim(&self) -> usize {
        2 * self.n()
    }
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        self.eval(y, dy)
    }
}

impl ode_solvers::System<f64, DVector<f64>> for &Chain {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.eval(y.as_slice(), dy.as_mut_slice())
    }
}

fn chain() -> (Chain, Vec<f64>) {
    let n = 24;
    let k = (0..=n)
        .map(|i| 40.0 * (1.0 + 0.5 * ((i as f64) * 0.7).sin()))
        .collect();
    let y0 = (0..2 * n)
        .map(|i| {
            if i < n {
                ((i as f64) * 1.3).cos()
            } else {
                0.2 * ((i as f64) * 0.4).sin()
            }
        })
        .collect();
    (Chain { k, gamma: 0.05 }, y0)
}

#[test]
fn same_steps_and_samples_as_ode_solvers() {
    let (sys, y0) = chain();
    let (t0, dt, samples) = (0.3, 0.05, 200);
    let t_end = t0 + samples as f64 * dt;
    for pair in [Pair::Dopri5, Pair::Dop853] {
        for tol in [1e-5, 1e-8, 1e-11] {
            let control = Control {
                sequential_norm: true,
                ..Control::hairer(pair, tol)
            };
            let solve = |control: &Control| {
                let mut y = y0.clone();
                let mut samples_out = vec![y0.clone()];
                let stats = dp::integrate(
                    pair,
                    &sys,
                    control,
                    Sampling { t0, dt, samples },
                    &mut y,
                    |_, _, yk| {
                        samples_out.push(yk.to_vec());
                        Ok::<(), String>(())
                    },
                )
                .unwrap();
                (stats, samples_out, y)
            };
            let (stats, mine, y) = solve(&control);
            let (fast_stats, fast, _) = solve(&Control::hairer(pair, tol));
            let (beta, fac_min, fac_max) = (control.beta, control.fac_min, control.fac_max);
            let yv = DVector::from_vec(y0.clone());
            macro_rules! reference {
                ($solver:ident) => {{
                    let mut s = $solver::from_param(
                        &sys,
                        t0,
                        t_end,
                        dt,
                        yv,
                        tol,
                        tol,
                        0.9,
                        beta,
                        fac_min,
                        fac_max,
                        t_end - t0,
                        0.0,
                        u32::MAX,
                        u32::MAX,
                        OutputType::Dense,
                    );
                    let st = s.integrate().unwrap();
                    let ys: Vec<Vec<f64>> =
                        s.y_out().iter().map(|v| v.as_slice().to_vec()).collect();
                    (st, ys, s.x_out().clone())
                }};
            }
            let (st, theirs, their_t) = match pair {
                Pair::Dopri5 => reference!(Dopri5),
                Pair::Dop853 => reference!(Dop853),
            };
            let name = format!("{pair:?} at {tol:e}");
            assert_eq!(
                stats.accepted,
                u64::from(st.accepted_steps),
                "{name}: accepted"
            );
            assert_eq!(
                stats.rejected,
                u64::from(st.rejected_steps),
                "{name}: rejected"
            );
            assert!(
                theirs.len() > samples,
                "{name}: ode_solvers gave {} samples",
                theirs.len()
            );
            let size = y0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // ode_solvers 0.6.2 fills its dense-output point at exactly t_end from the
            // previous step's interpolant (a known bug): compare the samples before it.
            // It also places sample k at t₀ + dt + dt + … (rounding drifts by ~k ulp);
            // mine are at t₀ + k·dt: move mine to its times to first order, y + Δt·f(y).
            let mut f = vec![0.0; y0.len()];
            let mut worst = 0.0f64;
            for k in 0..samples {
                let shift = their_t[k] - (t0 + k as f64 * dt);
                sys.eval(&mine[k], &mut f);
                for ((a, b), fi) in mine[k].iter().zip(&theirs[k]).zip(&f) {
                    worst = worst.max((a + shift * fi - b).abs() / size);
                }
            }
            println!(
                "{name}: {} steps, {} rejected, worst sample difference {worst:.1e}",
                stats.accepted, stats.rejected
            );
            assert!(worst < 1e-12, "{name}: samples differ by {worst:e}");
            assert_eq!(
                fast_stats.accepted, stats.accepted,
                "{name}: lanes, accepted"
            );
            let lanes = mine
                .iter()
                .zip(&fast)
                .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
                .fold(0.0, f64::max)
                / size;
            println!("{name}: 8-lane norm moves the samples by {lanes:.1e}");
            assert!(
                lanes < 0.5 * tol,
                "{name}: 8-lane norm moved samples by {lanes:e}"
            );
            // The final state is the last step's own end point.
            let last = &mine[samples];
            assert_eq!(last, &y, "{name}: final state");
        }
    }
}
