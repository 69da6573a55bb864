//! The modal tier: exact per-mode propagation, against dop853 at tight tolerance.
//! Law: a linear lattice is a set of independent 2 x 2 systems; the modal result must
//! equal a high-accuracy integration of the full ODEs to 1e-8 relative (dop853 at
//! rtol = atol = 1e-12 has ~1e-10 error here; the Magnus propagators ~1e-10), for
//! periodic (Fourier basis) and fixed/free (dense basis) lattices, forced or not.
//! With a bath (unforced) the exact OU update must sample the canonical ensemble: the
//! time-averaged γ_M equals the exact thermal value within 3 standard errors.
//! And the planner (auto) never picks modal for a quartic scene.

use crate::common;
use common::lattice;
use granlat::dynamics::integrate::{self, Method, Recorder, Settings};
use granlat::dynamics::{initial, Bath, Forcing, System};
use granlat::modal::Modal;
use granlat::observe;
use granlat::scene::{Boundary, Scene};
use granlat::simulation::Simulation;

#[test]
fn modal_equals_dop853_on_linear_scenes() {
    let cases = [
        (
            Boundary::Periodic,
            0.3,
            Some(Forcing {
                depth: 0.3,
                omega: 2.0 * std::f64::consts::PI * 2.1,
                phase: 0.7,
            }),
        ),
        (Boundary::Fixed, 0.5, None),
        (
            Boundary::Free,
            0.1,
            Some(Forcing {
                depth: 0.5,
                omega: 2.0 * std::f64::consts::PI * 3.3,
                phase: 0.0,
            }),
        ),
        (Boundary::Periodic, 0.0, None),
        // f_mr = 37.3 Hz sampled at 4 Hz: each interval spans 9.3 modulation periods,
        // propagated as the period's monodromy powered (cost independent of the count).
        (
            Boundary::Periodic,
            0.2,
            Some(Forcing {
                depth: 0.4,
                omega: 2.0 * std::f64::consts::PI * 37.3,
                phase: 0.1,
            }),
        ),
        // f_mr = 2 Hz sampled at 4 Hz: the phase repeats every second interval, so the
        // run reuses its first two propagators (the cached path).
        (
            Boundary::Periodic,
            0.2,
            Some(Forcing {
                depth: 0.2,
                omega: 2.0 * std::f64::consts::PI * 2.0,
                phase: 0.3,
            }),
        ),
    ];
    for (boundary, gamma, forcing) in cases {
        let l = lattice(6, boundary, 2.0, 0.37, 1.2);
        let sys = System::new(l.clone(), gamma, forcing, None);
        let start = initial::thermal(&sys, 1e-3, 9).unwrap();
        let (fs, samples) = (4.0, 40);
        let settings = Settings {
            method: Method::Dop853,
            step: 0.0,
            tolerance: 1e-12,
            sample_hz: fs,
            samples,
        };
        let mut s = start.clone();
        let mut rec = Recorder::default();
        integrate::run(&sys, sys.omega_max_forced(), &settings, &mut s, &mut rec).unwrap();
        let modal = Modal::new(&sys).unwrap();
        let mut mrec = Recorder::default();
        modal
            .run(&start, 1.0 / fs, samples, |_, st| {
                mrec.displacements.extend_from_slice(&st.u);
                Ok(())
            })
            .unwrap();
        let scale = rec.displacements.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err = rec
            .displacements
            .iter()
            .zip(&mrec.displacements)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale;
        println!(
            "{boundary} γ={gamma} forced={}: max relative difference {err:.2e}",
            forcing.is_some()
        );
        assert!(err < 1e-8, "{boundary}: {err}");
        // The final state straight from t = 0 (cost independent of t) agrees as well.
        let direct = modal.state_at(&start, samples as f64 / fs);
        let last = &mrec.displacements[samples * l.dof()..];
        let e2 = direct
            .u
            .iter()
            .zip(last)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale;
        assert!(e2 < 1e-9, "{boundary}: direct {e2}");
    }
}

/// The phase cycle of sampled forcing: q·dt a whole number of periods, or none.
#[test]
fn commensurate_sampling_finds_the_phase_cycle() {
    use granlat::modal::commensurate;
    assert_eq!(commensurate(1.0 / 16.0, 0.5, 2400), Some(8));
    assert_eq!(commensurate(0.25, 1.0 / 2.1, 40), Some(40));
    assert_eq!(
        commensurate(0.25, std::f64::consts::FRAC_1_SQRT_2, 1000),
        None
    );
    // Shorter than a period per interval, never a cycle of zero periods.
    assert_eq!(commensurate(1e-9, 0.5, 10), None);
}

#[test]
fn modal_bath_samples_the_canonical_ensemble() {
    for boundary in [Boundary::Periodic, Boundary::Fixed] {
        let l = lattice(8, boundary, 2.0, 0.37, 1.0);
        let kt = 1e-3;
        let sys = System::new(
            l.clone(),
            1.0,
            None,
            Some(Bath {
                temperature: kt,
                seed: 5,
            }),
        );
        let start = initial::thermal(&sys, kt, 6).unwrap();
        let modal = Modal::new(&sys).unwrap();
        let pairs = observe::nearest_pairs(&l);
        let mut g = Vec::new();
        modal
            .run(&start, 0.25, 3200, |_, st| {
                g.push(observe::lindemann(&st.u, &pairs, 1.0));
                Ok(())
            })
            .unwrap();
        let blocks = 80;
        let len = g.len() / blocks;
        let means: Vec<f64> = (0..blocks)
            .map(|b| g[b * len..(b + 1) * len].iter().sum::<f64>() / len as f64)
            .collect();
        let m = means.iter().sum::<f64>() / blocks as f64;
        let se = (means.iter().map(|x| (x - m).powi(2)).sum::<f64>()
            / (blocks - 1) as f64
            / blocks as f64)
            .sqrt();
        let exact = observe::lindemann_thermal_exact(&l, kt).unwrap();
        println!("{boundary}: modal γ_M {m:.5e} ± {se:.1e}, exact {exact:.5e}");
        assert!(
            (m - exact).abs() < 3.0 * se,
            "{boundary}: {m} ± {se} vs {exact}"
        );
    }
}

#[test]
fn auto_picks_modal_only_for_linear_scenes() {
    let base = r#"
name = "p"
[lattice]
size = 6
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.37
QUARTIC
[forcing]
rate_hz = 2.0
depth = 0.2
[run]
duration = 2.0
sample_hz = 4.0
"#;
    let linear =
        Simulation::from_scene(&Scene::from_toml_str(&base.replace("QUARTIC", ""), "p").unwrap())
            .unwrap();
    assert!(linear.modal, "auto picks modal for a linear scene");
    let quartic = Simulation::from_scene(
        &Scene::from_toml_str(&base.replace("QUARTIC", "quartic = 1.0"), "p").unwrap(),
    )
    .unwrap();
    assert!(!quartic.modal, "never modal with a quartic term");
    let forced = Scene::from_toml_str(
        &base
            .replace("QUARTIC", "quartic = 1.0")
            .replace("sample_hz = 4.0", "sample_hz = 4.0\nintegrator = \"modal\""),
        "p",
    )
    .unwrap();
    let e = Simulation::from_scene(&forced).unwrap_err().to_string();
    assert!(e.contains("linear lattice"), "{e}");
}
