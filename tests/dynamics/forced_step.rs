//! A fixed step under spring modulation must not resonate with it. Law: the discrete map
//! of a modulated oscillator has Floquet tongues of its own, inside the bare stability
//! limit h* = 2/ω_max of verlet; a run there grows spuriously. The simulation refuses
//! such a step (naming one that works), and at the step it names the run agrees with the
//! exact modal tier.

use granlat::scene::Scene;
use granlat::simulation::{Simulation, SimulationError};

fn scene(rate_hz: f64, step: Option<f64>, integrator: &str) -> Scene {
    let step = step.map_or(String::new(), |h| format!("step = {h:e}\n"));
    Scene::from_toml_str(
        &format!(
            "name = \"f\"\n[lattice]\nsize = 6\nboundary = \"periodic\"\n[coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n[damping]\nrate = 0.05\n[forcing]\nrate_hz = {rate_hz}\ndepth = 0.3\n[initial]\nmode_k_index = 1\nmode_amplitude = 0.001\n[run]\nduration = 30.0\nsample_hz = 4.0\nintegrator = \"{integrator}\"\n{step}"
        ),
        "f.toml",
    )
    .unwrap()
}

fn final_lindemann(s: &Scene, modal: bool) -> f64 {
    let mut sim = Simulation::from_scene(s).unwrap();
    sim.modal = modal;
    let traj = sim
        .run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap()
        .trajectory;
    *granlat::observe::lindemann_series(&traj).last().unwrap()
}

#[test]
fn a_resonant_verlet_step_is_refused_and_the_suggested_one_is_right() {
    let w_max = granlat::dynamics::max_bloch_omega(&granlat::lattice::Lattice::from_scene(&scene(
        1.0, None, "verlet",
    )));
    let limit = 2.0 / w_max;
    let mut refused = 0;
    for rate in [3.0, 5.0, 8.0, 12.0] {
        for frac in [0.9, 0.95, 0.98, 0.995] {
            let s = scene(rate, Some(frac * limit), "verlet");
            let suggest = match Simulation::from_scene(&s) {
                Err(SimulationError::ForcedResonance {
                    suggest, factor, ..
                }) => {
                    assert!(factor > 1.1, "refused without cause: {factor}");
                    Some(suggest)
                }
                // A step that does not resolve the modulation's period is refused too.
                Err(SimulationError::ForcingUnresolved { suggest, .. }) => Some(suggest),
                Err(e) => panic!("{e}"),
                Ok(_) => None,
            };
            if let Some(suggest) = suggest {
                refused += 1;
                // At the suggested step the run follows the exact modal tier.
                let ok = scene(rate, Some(suggest), "verlet");
                let (num, exact) = (final_lindemann(&ok, false), final_lindemann(&ok, true));
                assert!(
                    (num / exact - 1.0).abs() < 0.25,
                    "f_mr {rate}, h {suggest:e}: verlet γ_M {num:e} against modal {exact:e}"
                );
            }
        }
    }
    assert!(refused > 0, "no resonant step near the limit was found");
}
