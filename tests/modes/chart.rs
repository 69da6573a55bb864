//! The stability chart's batched kernel against the mode-by-mode Floquet analysis.
//!
//! - The batch (depths in vector lanes, the step exponential by its power series) takes
//!   the same Magnus steps as `Hill::trace`; they differ only by the rounding of the
//!   exponential, so tr M agrees within 1e-12 relative (max(1, |tr|)) over the chart's
//!   depths (h ≤ 1), mode frequencies up to 10 oscillations per modulation period,
//!   damping from 0 to overdamped, and where the series does not apply; within 1e-10 at
//!   depths to 3, where the stiffness turns negative within the period and the partial
//!   products grow far beyond the net multiplier, amplifying the rounding of both.
//! - The chart is the mode-by-mode analysis (the slow twin `chart_point_direct`, the
//!   chart as it was computed before the batch): at every point the largest growth rate within 2√δ/T + 1e-12 s⁻¹, δ =
//!   1e-12 max(1, |tr|) the traces' difference (the square root: at a tongue edge σ rises
//!   as √(|tr| − 2)), the same dominant mode where the growth rates differ by more, and
//!   the same γ = 0 stability, on columns of 19 and 75 depths (padded last batches).

use crate::common;
use granlat::excite::traces::{traces, traces_or_direct, GaussCosines, LANES};
use granlat::excite::{chart, chart_point_direct, distinct_frequencies, mode_set, Axis, ChartGrid};
use granlat::floquet::{Hill, CHART_STEPS};
use granlat::scene::Boundary;
use std::f64::consts::PI;

/// xorshift uniforms in [0, 1).
fn uniforms(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn batched_traces_are_the_hill_traces() {
    let mut u = uniforms(7);
    let (mut batched, mut worst) = (0, 0.0f64);
    for case in 0..400 {
        let drive = 2.0 * PI * (0.2 + 8.0 * u());
        let omega = drive * 10.0 * u();
        let gamma = match case % 4 {
            0 => 0.0,
            1 => 0.2,
            2 => 2.0,
            _ => 3.0 * omega, // overdamped: p = ω² − γ²/4 < 0
        };
        let deep = if case % 3 == 0 { 3.0 } else { 1.0 };
        let depths: [f64; LANES] = std::array::from_fn(|_| deep * u());
        let steps = Hill {
            omega,
            gamma,
            depth: 0.0,
            drive,
        }
        .steps(CHART_STEPS);
        let cos = GaussCosines::new(drive, steps);
        batched += traces(omega, gamma, &cos, &depths).is_some() as usize;
        let got = traces_or_direct(omega, gamma, &cos, &depths);
        for l in 0..LANES {
            let want = Hill {
                omega,
                gamma,
                depth: depths[l],
                drive,
            }
            .trace(steps);
            let rel = (got[l] - want).abs() / want.abs().max(1.0);
            // h ≤ 1 (the chart's range: stiffness never negative): 1e-12. Deeper, the
            // stiffness is negative for part of the period and the partial products grow
            // far beyond the period's net multiplier, amplifying both routes' rounding:
            // 1e-10.
            let tol = if depths[l] <= 1.0 { 1e-12 } else { 1e-10 };
            if depths[l] <= 1.0 {
                worst = worst.max(rel);
            }
            assert!(
                rel <= tol,
                "case {case}: ω {omega} γ {gamma} h {} Ω {drive}: {} vs {want}",
                depths[l],
                got[l]
            );
        }
    }
    println!("batched {batched} of 400, worst relative difference at h ≤ 1 {worst:.1e}");
    assert!(
        batched >= 300,
        "the series route covers the chart's range ({batched})"
    );
    // Beyond the series' reach (|x| > 1 at some step: h = 20) the direct route is taken.
    let cos = GaussCosines::new(2.0 * PI, 40);
    assert!(traces(10.0, 0.1, &cos, &[20.0; LANES]).is_none());
    let direct = Hill {
        omega: 10.0,
        gamma: 0.1,
        depth: 20.0,
        drive: 2.0 * PI,
    }
    .trace(40);
    assert_eq!(
        traces_or_direct(10.0, 0.1, &cos, &[20.0; LANES]),
        [direct; LANES]
    );
}

#[test]
fn the_chart_is_the_mode_by_mode_analysis() {
    let lattice = common::lattice(8, Boundary::Periodic, 2.0, 0.37, 1.0);
    let modes = mode_set(&lattice, None).unwrap();
    let omegas = distinct_frequencies(&modes);
    for (gamma, rows) in [(0.0, 19), (0.3, 19), (0.0, 75), (0.3, 75)] {
        let grid = ChartGrid {
            rate: Axis {
                lo: 0.5,
                hi: 8.0,
                steps: 23,
            },
            depth: Axis {
                lo: 0.0,
                hi: 1.2,
                steps: rows, // not a multiple of the lanes: a padded batch
            },
        };
        let points = chart(&modes, gamma, &grid);
        assert_eq!(points.len(), 23 * rows);
        let mut unstable = 0;
        for p in &points {
            let slow = chart_point_direct(&omegas, gamma, p.rate_hz, p.depth);
            let (g, w, und) = (
                slow.max_growth_rate,
                slow.dominant_omega,
                slow.unstable_undamped,
            );
            // The largest |tr M| over the modes, for the tolerance.
            let scale = omegas.iter().fold(1.0f64, |m, &omega| {
                let h = Hill {
                    omega,
                    gamma,
                    depth: p.depth,
                    drive: 2.0 * PI * p.rate_hz,
                };
                m.max(h.trace(h.steps(CHART_STEPS)).abs())
            });
            let period = 1.0 / p.rate_hz;
            let tol = 2.0 * (1e-12 * scale).sqrt() / period + 1e-12;
            assert!(
                (p.max_growth_rate - g).abs() <= tol,
                "γ {gamma} f_mr {} h {}: σ {} vs {g}",
                p.rate_hz,
                p.depth,
                p.max_growth_rate
            );
            if p.dominant_omega != w {
                // Two modes tie within the tolerance.
                let other = Hill {
                    omega: p.dominant_omega,
                    gamma,
                    depth: p.depth,
                    drive: 2.0 * PI * p.rate_hz,
                };
                let s = other.analyse_with(other.steps(CHART_STEPS)).growth_rate;
                assert!(
                    (s - g).abs() <= tol,
                    "dominant mode {} vs {w}",
                    p.dominant_omega
                );
            }
            assert_eq!(p.unstable_undamped, und, "f_mr {} h {}", p.rate_hz, p.depth);
            unstable += und as usize;
        }
        assert!(
            unstable > 20,
            "the grid crosses tongues ({unstable} points)"
        );
    }
}
