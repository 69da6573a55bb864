//! Classical fourth-order Runge–Kutta on y = (u, v), ẏ = (v, a(u, t) − γ v), fixed
//! step, four force evaluations per step, all buffers allocated once.

use super::{Model, Stepper};
use crate::dynamics::State;

/// RK4 with caller-sized buffers.
pub struct Rk4 {
    ku: [Vec<f64>; 4],
    kv: [Vec<f64>; 4],
    u: Vec<f64>,
    v: Vec<f64>,
}

impl Rk4 {
    /// A stepper for `dof` degrees of freedom.
    pub fn new(dof: usize) -> Rk4 {
        let z = || vec![0.0; dof];
        Rk4 {
            ku: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            u: z(),
            v: z(),
        }
    }
}

impl<M: Model> Stepper<M> for Rk4 {
    fn init(&mut self, _model: &M, _s: &State) {}

    fn step(&mut self, model: &M, s: &mut State, h: f64) {
        let gamma = model.damping();
        let stages = [(0.0, 0.0), (0.5, 0.5), (0.5, 0.5), (1.0, 1.0)];
        for (k, &(c, a)) in stages.iter().enumerate() {
            // Stage input y + a h k_{k−1}.
            if k == 0 {
                self.u.copy_from_slice(&s.u);
                self.v.copy_from_slice(&s.v);
            } else {
                let (pu, pv) = (&self.ku[k - 1], &self.kv[k - 1]);
                for i in 0..s.u.len() {
                    self.u[i] = s.u[i] + a * h * pu[i];
                    self.v[i] = s.v[i] + a * h * pv[i];
                }
            }
            model.accelerations(&self.u, s.t + c * h, &mut self.kv[k]);
            for i in 0..s.u.len() {
                self.ku[k][i] = self.v[i];
                self.kv[k][i] -= gamma * self.v[i];
            }
        }
        let w = h / 6.0;
        for i in 0..s.u.len() {
            s.u[i] +=
                w * (self.ku[0][i] + 2.0 * self.ku[1][i] + 2.0 * self.ku[2][i] + self.ku[3][i]);
            s.v[i] +=
                w * (self.kv[0][i] + 2.0 * self.kv[1][i] + 2.0 * self.kv[2][i] + self.kv[3][i]);
        }
        s.t += h;
    }

    fn evals_per_step(&self) -> u64 {
        4
    }

    fn order(&self) -> u32 {
        4
    }
}
