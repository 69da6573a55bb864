//! What a validated scene builds: its lattice, its system of ODEs and its initial state.
//!
//! The core types ([`Lattice`], [`System`], [`State`]) know nothing of the file schema;
//! this is the one place where the schema meets them.

use super::Scene;
use crate::dynamics::initial::{thermal, InitialError};
use crate::dynamics::{Bath, State, System};
use crate::lattice::{DisplacementField, Lattice, Springs};

impl Lattice {
    /// The lattice a validated scene describes (k1 = m (π f_BZ)², k2 = ratio · k1).
    pub fn from_scene(scene: &Scene) -> Lattice {
        let (k1, k2) = scene.spring_constants();
        Lattice {
            size: scene.lattice.size,
            spacing: scene.lattice.spacing,
            mass: scene.lattice.mass,
            boundary: scene.lattice.boundary,
            springs: Springs {
                k1,
                k2,
                quartic: scene.coupling.quartic,
            },
        }
    }
}

impl System {
    /// The system a validated scene describes.
    pub fn from_scene(scene: &Scene) -> System {
        let lattice = Lattice::from_scene(scene);
        let forcing = scene.forcing.as_ref().map(|f| f.forcing());
        let bath = scene.bath.as_ref().map(|b| Bath {
            temperature: b.temperature,
            seed: b.seed,
        });
        System::new(lattice, scene.damping.rate, forcing, bath)
    }
}

impl Scene {
    /// The initial state the scene asks for (`[initial]`; default at rest) of `system`
    /// (built from this scene).
    pub fn initial_state(&self, system: &System) -> Result<State, InitialError> {
        let mut state = State::rest(system.dof());
        let Some(init) = &self.initial else {
            return Ok(state);
        };
        if init.thermal {
            state = thermal(system, self.initial_temperature(), init.seed)?;
        }
        if let (Some(j), Some(a)) = (init.mode_k_index, init.mode_amplitude) {
            let wave = DisplacementField::mode_11t(&system.lattice, j, a);
            for (u, w) in state.u.iter_mut().zip(wave.u) {
                *u += w;
            }
        }
        Ok(state)
    }
}
