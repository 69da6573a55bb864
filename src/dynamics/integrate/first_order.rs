//! The lattice as a first-order system, the form the Dormand–Prince solvers integrate
//! (directly, [`super::adaptive`], or as the Nyström form's stage reference,
//! [`super::nystrom`]).

use super::dormand_prince::FirstOrder;
use super::Model;

/// The lattice as a first-order system y = (u, v): ẏ = (v, a(u, t) − γ v).
pub struct Lattice<'a, M: Model> {
    model: &'a M,
    n: usize,
}

impl<'a, M: Model> Lattice<'a, M> {
    /// The first-order form of `model` with `dof` = 2N displacement components.
    pub fn new(model: &'a M, dof: usize) -> Lattice<'a, M> {
        Lattice { model, n: dof }
    }
}

impl<M: Model> FirstOrder for Lattice<'_, M> {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (u, v) = y.split_at(self.n);
        let (du, dv) = dy.split_at_mut(self.n);
        du.copy_from_slice(v);
        self.model.accelerations(u, t, dv);
        let gamma = self.model.damping();
        for (a, vi) in dv.iter_mut().zip(v) {
            *a -= gamma * vi;
        }
    }
}
