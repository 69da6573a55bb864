//! The state every integrator advances and every observer sees: time, displacements and
//! velocities of the lattice's sites.

/// A state of the lattice: time, displacements and velocities (interleaved, 2N).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time t in s.
    pub t: f64,
    /// Displacements u (length units of a).
    pub u: Vec<f64>,
    /// Velocities u̇.
    pub v: Vec<f64>,
}

impl State {
    /// Every site at rest on its lattice site at t = 0.
    pub fn rest(dof: usize) -> State {
        State {
            t: 0.0,
            u: vec![0.0; dof],
            v: vec![0.0; dof],
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.u.iter().chain(&self.v).all(|x| x.is_finite())
    }
}
