//! Law: a harmonic lattice in contact with a Langevin bath samples the canonical
//! ensemble. The time-averaged Lindemann ratio must equal the exact Bloch sum
//! (k_BT/(mN)) Σ_{q≠0,s} 2(1 − cos q·δ)/ω_s²(q) / a² (DESIGN.md), and every mode must
//! carry k_BT (equipartition): ⟨K⟩ = N k_BT (2N velocity components, ½k_BT each),
//! ⟨V⟩ = (N − 1) k_BT (2N − 2 non-zero modes), and the (1,1)_T power
//! ⟨P_j⟩ = 2 k_BT/(N m ω_j²) for 0 < j < n/2.
//! Tolerance: 3 standard errors from block averages over blocks of 10/γ (≫ the
//! correlation time 1/γ), so a correct integrator fails with probability < 0.3% per check.
//! BAOAB samples harmonic configurations exactly at any stable step; its kinetic
//! energy carries an O((ωh)²) bias, here (0.05)²/4 < 1e-3, far below the error bar.

use crate::common;
use common::lattice;
use granlat::dynamics::integrate::{self, Method, Recorder, Settings};
use granlat::dynamics::{initial, Bath, System};
use granlat::observe;
use granlat::scene::Boundary;

/// Mean and standard error of `x` from `blocks` equal blocks.
fn mean_and_error(x: &[f64], blocks: usize) -> (f64, f64) {
    let len = x.len() / blocks;
    let means: Vec<f64> = (0..blocks)
        .map(|b| x[b * len..(b + 1) * len].iter().sum::<f64>() / len as f64)
        .collect();
    let m = means.iter().sum::<f64>() / blocks as f64;
    let var = means.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    (m, (var / blocks as f64).sqrt())
}

#[test]
fn thermal_lindemann_ratio_and_equipartition() {
    let n = 8;
    let l = lattice(n, Boundary::Periodic, 2.0, 0.37, 1.0);
    let kt = 1e-3;
    let gamma = 1.0;
    let sys = System::new(
        l.clone(),
        gamma,
        None,
        Some(Bath {
            temperature: kt,
            seed: 3,
        }),
    );
    let omega_max = sys.omega_max();
    let mut s = initial::thermal(&sys, kt, 4).unwrap();
    let fs = 4.0;
    let duration = 800.0;
    let settings = Settings {
        method: Method::Verlet,
        step: 0.05 / omega_max,
        tolerance: 0.0,
        sample_hz: fs,
        samples: (duration * fs) as usize,
    };
    let mut rec = Recorder::default();
    integrate::run(&sys, omega_max, &settings, &mut s, &mut rec).unwrap();
    let dof = l.dof();
    let pairs = observe::nearest_pairs(&l);
    let frames = rec.times.len();
    let gm: Vec<f64> = (0..frames)
        .map(|k| observe::lindemann(&rec.displacements[k * dof..(k + 1) * dof], &pairs, 1.0))
        .collect();
    let blocks = (duration * gamma / 10.0) as usize;
    let exact = observe::lindemann_thermal_exact(&l, kt).unwrap();
    let (m, e) = mean_and_error(&gm, blocks);
    println!("gamma_M: simulated {m:.5e} ± {e:.1e}, exact {exact:.5e}");
    assert!(
        (m - exact).abs() < 3.0 * e,
        "γ_M {m} ± {e} vs exact {exact}"
    );

    let mut kin = Vec::new();
    let mut pot = Vec::new();
    let mut power = vec![Vec::new(); n / 2 + 1];
    for k in 0..frames {
        let u = &rec.displacements[k * dof..(k + 1) * dof];
        let v = &rec.velocities[k * dof..(k + 1) * dof];
        let (kk, pp) = sys.energies(u, v, rec.times[k]);
        kin.push(kk / (l.sites_count() as f64 * kt));
        pot.push(pp / ((l.sites_count() - 1) as f64 * kt));
        for (j, p) in observe::mode_power_11t(u, &l).into_iter().enumerate() {
            power[j].push(p);
        }
    }
    for (name, x) in [("kinetic / N kT", &kin), ("potential / (N-1) kT", &pot)] {
        let (m, e) = mean_and_error(x, blocks);
        println!("{name}: {m:.4} ± {e:.4}");
        assert!((m - 1.0).abs() < 3.0 * e, "{name}: {m} ± {e}");
    }
    for (j, p) in power.iter().enumerate().take(n / 2).skip(1) {
        let w =
            2.0 * std::f64::consts::PI * 2.0 * (std::f64::consts::PI * j as f64 / n as f64).sin();
        let want = 2.0 * kt / (l.sites_count() as f64 * w * w);
        let (m, e) = mean_and_error(p, blocks);
        println!("P_{j}: {m:.4e} ± {e:.1e}, equipartition {want:.4e}");
        assert!((m - want).abs() < 3.0 * e, "P_{j}: {m} ± {e} vs {want}");
    }
}

#[test]
fn the_exact_thermal_draw_has_the_exact_lindemann_ratio() {
    // Independent draws: the mean over draws of γ_M equals the Bloch sum within 3
    // standard errors, for the FFT draw (periodic) and the dense-mode draw (fixed, free).
    for boundary in [Boundary::Periodic, Boundary::Fixed, Boundary::Free] {
        let l = lattice(6, boundary, 2.0, 0.37, 1.3);
        let sys = System::new(l.clone(), 0.0, None, None);
        let kt = 2e-3;
        let pairs = observe::nearest_pairs(&l);
        let g: Vec<f64> = (0..400)
            .map(|seed| {
                observe::lindemann(&initial::thermal(&sys, kt, seed).unwrap().u, &pairs, 1.0)
            })
            .collect();
        let (m, e) = mean_and_error(&g, 400);
        let exact = observe::lindemann_thermal_exact(&l, kt).unwrap();
        println!("{boundary}: draws {m:.5e} ± {e:.1e}, exact {exact:.5e}");
        assert!(
            (m - exact).abs() < 3.0 * e,
            "{boundary}: {m} ± {e} vs {exact}"
        );
    }
}
