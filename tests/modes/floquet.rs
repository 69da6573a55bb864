//! The Floquet analysis of one mode against independent references.
//!
//! - γ = 0: the stability boundaries of x'' + (a − 2q cos 2τ)x = 0 are the Mathieu
//!   characteristic values a_r(q), b_r(q). References: eigenvalues of the standard
//!   truncated recurrence matrices (Abramowitz & Stegun 20.2; order 40, converged to
//!   machine precision), computed with nalgebra — nothing shared with the Magnus code.
//!   Our boundary (root of |tr M| = 2 in a at fixed q) must agree to 1e-6 relative.
//! - Small damping at exact resonance Ω = 2ω: h_c → 2γ/ω and σ → hω/4 − γ/2, with
//!   corrections O(h²) and O(γ²/ω²) relative; checked at h, γ/ω ≤ 0.02 to 3%.
//! - Convergence: the trace at the accurate step count is within 1e-8 relative
//!   (max(1, |tr|)) of a 16x finer monodromy (O(N⁻⁴) Magnus error), the chart count
//!   within 1e-5; the half-period trace equals the full monodromy's trace.
//! - det M = e^{−γT} (Liouville) to 1e-12.
//! - Extremes: h = 1, Ω far above and below 2ω, γ = 0, ω = 0: finite results.

use granlat::floquet::{mathieu_aq, Hill, ACCURATE_STEPS, CHART_STEPS};
use nalgebra::DMatrix;

/// Mathieu characteristic values from the recurrence matrices (A&S 20.2.10–20.2.13).
fn characteristic(kind: &str, q: f64, index: usize) -> f64 {
    let n = 40;
    let mut m = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        let (diag, first_fix) = match kind {
            "a_even" => ((2 * k) as f64, 0.0),   // a_0, a_2, ...
            "a_odd" => ((2 * k + 1) as f64, q),  // a_1, a_3, ...
            "b_odd" => ((2 * k + 1) as f64, -q), // b_1, b_3, ...
            _ => ((2 * k + 2) as f64, 0.0),      // b_2, b_4, ...
        };
        m[(k, k)] = diag * diag + if k == 0 { first_fix } else { 0.0 };
        if k + 1 < n {
            let off = if kind == "a_even" && k == 0 {
                2f64.sqrt() * q
            } else {
                q
            };
            m[(k, k + 1)] = off;
            m[(k + 1, k)] = off;
        }
    }
    let mut ev: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    ev[index]
}

/// |tr M| − 2 for the undamped Mathieu equation at (a, q), via ω = √a, Ω = 2, h = −2q/a.
fn indicator(a: f64, q: f64) -> f64 {
    let hill = Hill {
        omega: a.sqrt(),
        gamma: 0.0,
        depth: -2.0 * q / a,
        drive: 2.0,
    };
    hill.trace(hill.steps(ACCURATE_STEPS)).abs() - 2.0
}

/// Root of the indicator in a near `guess` (the boundary of a tongue), by bisection
/// between a stable and an unstable point found by stepping away from it.
fn boundary_near(guess: f64, q: f64, unstable_side: f64) -> f64 {
    let d = 1e-3 * guess.abs().max(0.1);
    let (mut s, mut u) = (guess - unstable_side * d, guess + unstable_side * d);
    assert!(
        indicator(s, q) < 0.0 && indicator(u, q) > 0.0,
        "bracket at a = {guess}, q = {q}"
    );
    for _ in 0..60 {
        let mid = 0.5 * (s + u);
        if indicator(mid, q) > 0.0 {
            u = mid;
        } else {
            s = mid;
        }
    }
    0.5 * (s + u)
}

#[test]
fn undamped_tongue_boundaries_are_the_mathieu_characteristic_values() {
    for q in [0.2, 0.5, 0.8] {
        // Tongue 1 lies between b_1 and a_1; tongue 2 between b_2 and a_2.
        for (kind, index, unstable_side) in [
            ("b_odd", 0, 1.0),
            ("a_odd", 0, -1.0),
            ("b_even", 0, 1.0),
            ("a_even", 1, -1.0),
        ] {
            let reference = characteristic(kind, q, index);
            let ours = boundary_near(reference, q, unstable_side);
            let rel = (ours - reference).abs() / reference.abs();
            println!("q = {q}: {kind}[{index}] reference {reference:.12}, Floquet {ours:.12}, rel {rel:.1e}");
            assert!(rel < 1e-6, "{kind} q={q}: {ours} vs {reference}");
        }
    }
}

#[test]
fn small_damping_limits_at_exact_resonance() {
    let omega = 2.0 * std::f64::consts::PI * 1.3;
    for (gamma, h) in [(0.02 * omega, 0.02), (0.005 * omega, 0.015)] {
        let hill = Hill {
            omega,
            gamma,
            depth: h,
            drive: 2.0 * omega,
        };
        let hc = hill.threshold_depth(1.0, 200).unwrap();
        let want = 2.0 * gamma / omega;
        println!(
            "γ/ω = {:.3}: h_c = {hc:.6}, 2γ/ω = {want:.6}",
            gamma / omega
        );
        assert!((hc - want).abs() < 0.03 * want, "h_c {hc} vs {want}");
        let r = hill.analyse();
        let sigma = h * omega / 4.0 - gamma / 2.0;
        println!("  σ = {:.6}, hω/4 − γ/2 = {sigma:.6}", r.growth_rate);
        assert!(
            (r.growth_rate - sigma).abs() < 0.03 * (h * omega / 4.0),
            "{} vs {sigma}",
            r.growth_rate
        );
        assert!(
            (r.response_hz - omega / (2.0 * std::f64::consts::PI)).abs() < 1e-12,
            "principal tongue: f_mr/2"
        );
    }
}

#[test]
fn monodromy_is_converged_and_satisfies_liouville() {
    for hill in [
        Hill {
            omega: 6.0,
            gamma: 0.3,
            depth: 0.4,
            drive: 12.5,
        },
        Hill {
            omega: 17.0,
            gamma: 0.1,
            depth: 0.9,
            drive: 2.0,
        },
        Hill {
            omega: 1.0,
            gamma: 2.0,
            depth: 0.2,
            drive: 30.0,
        },
    ] {
        let fine = hill.monodromy(16 * hill.steps(ACCURATE_STEPS));
        let tf = fine[0][0] + fine[1][1];
        let scale = tf.abs().max(1.0);
        for (per, tol) in [(ACCURATE_STEPS, 1e-8), (CHART_STEPS, 1e-5)] {
            let t = hill.trace(hill.steps(per));
            println!(
                "{hill:?}: {per} per unit: rel {:.1e}",
                (t - tf).abs() / scale
            );
            assert!((t - tf).abs() < tol * scale, "{hill:?}: {t} vs {tf}");
        }
        let a = hill.monodromy(hill.steps(ACCURATE_STEPS));
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let want = (-hill.gamma * hill.period()).exp();
        assert!(
            (det - want).abs() < 1e-12 * want.max(1e-300) + 1e-14,
            "{hill:?}: det {det} vs {want}"
        );
    }
}

#[test]
fn standard_form_parameters() {
    let hill = Hill {
        omega: 3.0,
        gamma: 0.0,
        depth: 0.5,
        drive: 4.0,
    };
    let (a, q) = mathieu_aq(&hill);
    assert!((a - 4.0 * 9.0 / 16.0).abs() < 1e-15 && (q + 2.0 * 0.5 * 9.0 / 16.0).abs() < 1e-15);
}

#[test]
fn extreme_inputs_give_finite_documented_results() {
    let omega = 10.0;
    for (name, hill) in [
        (
            "h = 1 (springs vanish once per period)",
            Hill {
                omega,
                gamma: 0.1,
                depth: 1.0,
                drive: 2.0 * omega,
            },
        ),
        (
            "Ω ≫ 2ω",
            Hill {
                omega,
                gamma: 0.1,
                depth: 0.5,
                drive: 1e4,
            },
        ),
        (
            "Ω ≪ 2ω",
            Hill {
                omega,
                gamma: 0.1,
                depth: 0.5,
                drive: 0.05,
            },
        ),
        (
            "γ = 0",
            Hill {
                omega,
                gamma: 0.0,
                depth: 0.3,
                drive: 2.0 * omega,
            },
        ),
        (
            "ω = 0 (zero mode)",
            Hill {
                omega: 0.0,
                gamma: 0.1,
                depth: 0.5,
                drive: 3.0,
            },
        ),
        (
            "ω = 0, γ = 0",
            Hill {
                omega: 0.0,
                gamma: 0.0,
                depth: 0.5,
                drive: 3.0,
            },
        ),
    ] {
        let r = hill.analyse();
        println!(
            "{name}: multiplier {:.4e}, σ = {:.4e}, response {:.4} Hz",
            r.multiplier, r.growth_rate, r.response_hz
        );
        assert!(
            r.multiplier.is_finite() && r.growth_rate.is_finite() && r.response_hz.is_finite(),
            "{name}"
        );
    }
    // Far above 2ω the mode is stable and decays at γ/2 (no resonance).
    let r = Hill {
        omega,
        gamma: 0.1,
        depth: 0.5,
        drive: 1e4,
    }
    .analyse();
    assert!(!r.unstable && (r.growth_rate + 0.05).abs() < 1e-6);
    // A zero mode does not grow: x'' + γx' = 0 has multipliers 1 and e^{−γT}.
    let z = Hill {
        omega: 0.0,
        gamma: 0.1,
        depth: 0.5,
        drive: 3.0,
    }
    .analyse();
    assert!((z.multiplier - 1.0).abs() < 1e-12 && z.growth_rate.abs() < 1e-12);
}

/// Law: a strongly overdamped mode, γẋ ≈ −ω²(1 + h cos Ωt) x, creeps with multiplier
/// exp(−∫ω²(t)dt/γ) = exp(−ω²T/γ) per period (the cosine averages out), so its growth
/// rate is −ω²/γ (1 + O(ω²/γ²)); at γT/2 ≫ 700 the undamped transform of tr M would
/// overflow (it gave −∞ and NaN before).
#[test]
fn an_overdamped_mode_creeps_at_omega_squared_over_gamma() {
    for gamma in [3e3, 1e5, 1e6] {
        let hill = granlat::floquet::Hill {
            omega: 3.0,
            gamma,
            depth: 0.5,
            drive: 2.0 * std::f64::consts::PI * 4.0,
        };
        let r = hill.analyse();
        let want = -9.0 / gamma;
        assert!(
            r.growth_rate.is_finite() && r.response_hz.is_finite(),
            "γ {gamma}: {r:?}"
        );
        assert!(
            (r.growth_rate / want - 1.0).abs() < 1e-3,
            "γ {gamma}: {} against {want}",
            r.growth_rate
        );
    }
}
