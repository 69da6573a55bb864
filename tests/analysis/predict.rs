//! The prediction job against a lattice whose truth is known.
//!
//! Law: a thermal record of a lattice, fitted, gives k1/m, k2/m and γ with standard
//! errors; the prediction's band for the growth rate under a modulation of the springs
//! propagates those errors, so the growth the lattice simulator shows under that
//! modulation (the truth lattice's, measured as in tests/modes/excite.rs from the (1,1)_T power
//! of the pumped mode, to ~2 %) lies inside the 2σ band for at least 2/3 of independent
//! records (for a calibrated band, 95 % of them: six records miss it twice or more with
//! probability 0.3 %). The predicted mode is the pumped one and responds at f_mr/2.

use granlat::jobs::{self, Depth, FitJob, FittedLattice, FmDrive, PredictOptions};
use granlat::observe;
use granlat::scene::Scene;
use granlat::simulation::Simulation;

/// 8 x 8, f_BZ = 2 Hz, k2/k1 = 0.37, γ = 0.2 s⁻¹; the (1,1)_T mode j = 2 is at
/// f_BZ sin(π/4) = √2 Hz, pumped at f_mr = 2√2 Hz.
const LATTICE: &str = "name = \"truth\"\n[lattice]\nsize = 8\nboundary = \"periodic\"\n\
     [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n[damping]\nrate = 0.2\n";
const RATE_HZ: f64 = 2.8284271247461903;
const DEPTH: f64 = 0.25;

/// The growth rate of the (1,1)_T power of mode j = 2 in the truth lattice under the
/// modulation, from a weak thermal start (period averages over the last 2/3 of the run).
fn simulated_growth() -> f64 {
    let scene = Scene::from_toml_str(
        &format!(
            "{LATTICE}[forcing]\nrate_hz = {RATE_HZ}\ndepth = {DEPTH}\n[bath]\ntemperature = 1e-6\nseed = 11\n\
             [initial]\nthermal = true\nseed = 11\n[run]\nduration = 40.0\nsample_hz = {}\nintegrator = \"verlet\"\nstep = 0.002\n",
            8.0 * RATE_HZ
        ),
        "fm.toml",
    )
    .unwrap();
    let mut sim = Simulation::from_scene(&scene).unwrap();
    // The bath seeds the start only: the growth is measured without noise.
    sim.system.bath = None;
    let traj = sim
        .run(&mut granlat::dynamics::integrate::Recorder::default())
        .unwrap()
        .trajectory;
    let lattice = &sim.system.lattice;
    let per_period = 8;
    let periods = traj.samples() / per_period;
    let avg = |p: usize| {
        (p * per_period..(p + 1) * per_period)
            .map(|k| observe::mode_power_11t(traj.sample(k), lattice)[2])
            .sum::<f64>()
            / per_period as f64
    };
    let (first, last) = (periods / 3, periods - 1);
    (avg(last) / avg(first)).ln() / ((last - first) as f64 / RATE_HZ) / 2.0
}

/// The fit of a thermal record of the truth lattice (seed `seed`), as a fitted lattice.
fn fitted(seed: u64) -> FittedLattice {
    let scene = Scene::from_toml_str(
        &format!(
            "{LATTICE}[bath]\ntemperature = 1e-4\nseed = {seed}\n[initial]\nthermal = true\nseed = {seed}\n\
             [run]\nduration = 300.0\nsample_hz = 8.0\n"
        ),
        "thermal.toml",
    )
    .unwrap();
    let run = jobs::simulate(&scene, None, &mut ()).unwrap().remove(0);
    let traj = &run.outcome.trajectory;
    let job = jobs::fit(traj).unwrap();
    assert!(matches!(job, FitJob::Periodic { .. }));
    let numbers = jobs::predict::FitNumbers::from(&job.record(traj));
    FittedLattice::from_fit(&numbers, 8, traj.boundary).unwrap()
}

#[test]
fn the_growth_under_modulation_lies_in_the_fits_band() {
    let measured = simulated_growth();
    let drive = FmDrive {
        drive_hz: 32.0,
        rate_hz: RATE_HZ,
        depth: Depth::Given(DEPTH),
    };
    let options = PredictOptions {
        samples: 200,
        ..PredictOptions::default()
    };
    let seeds = [1u64, 2, 3, 4, 5, 6];
    let mut inside = 0;
    for &seed in &seeds {
        let fit = fitted(seed);
        let p = jobs::predict(&fit, &drive, &options).unwrap().record;
        let g = p.growth_rate;
        println!(
            "seed {seed}: k1/m = {:.3} ± {:.3}, k2/m = {:.3} ± {:.3}, γ = {:.4} ± {:.4}; predicted {:.4} (2σ {:.4} … {:.4}), simulated {measured:.4} 1/s",
            fit.k1_over_m.value,
            fit.k1_over_m.stderr,
            fit.k2_over_m.value,
            fit.k2_over_m.stderr,
            fit.damping.value,
            fit.damping.stderr,
            g.value,
            g.low_2sigma,
            g.high_2sigma
        );
        // The pumped mode, responding at f_mr/2, in every record.
        assert!(
            (p.frequency_hz.value - RATE_HZ / 2.0).abs() < 0.1,
            "{:?}",
            p.frequency_hz
        );
        assert!((p.response_frequency_hz.value - RATE_HZ / 2.0).abs() < 1e-9);
        assert!(g.low_2sigma <= g.low && g.low <= g.high && g.high <= g.high_2sigma);
        inside += usize::from((g.low_2sigma..=g.high_2sigma).contains(&measured));
    }
    assert!(
        3 * inside >= 2 * seeds.len(),
        "the simulated growth {measured} lies in {inside} of {} bands",
        seeds.len()
    );
}

/// Law: S is the log-log slope of f_BZ(f_d). Exact power-law points give it back to
/// rounding; two points with errors give σ_S = √((σ₁/f₁)² + (σ₂/f₂)²) / ln(f_d2/f_d1)
/// (error propagation through the slope of a line through two points); one record, or
/// two at one f_d, is refused.
#[test]
fn the_sensitivity_is_the_log_log_slope_of_f_bz() {
    use jobs::predict::{sensitivity, Measured};
    let at = |fd: f64, s: f64| {
        (
            fd,
            Measured {
                value: 0.7 * fd.powf(s),
                stderr: 0.01,
            },
        )
    };
    for s in [-0.4, 0.0, 0.35, 1.2] {
        let got = sensitivity(&[at(25.0, s), at(32.0, s), at(40.0, s)]).unwrap();
        assert!((got.value - s).abs() < 1e-12, "{s}: {got:?}");
    }
    let (a, b) = (at(25.0, 0.5), at(40.0, 0.5));
    let got = sensitivity(&[a, b]).unwrap();
    let want = ((a.1.stderr / a.1.value).powi(2) + (b.1.stderr / b.1.value).powi(2)).sqrt()
        / (40.0f64 / 25.0).ln();
    assert!(
        (got.stderr - want).abs() < 1e-12 * want,
        "{} vs {want}",
        got.stderr
    );
    assert!(sensitivity(&[a]).is_err());
    assert!(sensitivity(&[a, a]).is_err());
}
