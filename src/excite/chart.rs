//! The stability chart: over a grid of modulation rates f_mr and depths h, the largest
//! Floquet growth rate over a lattice's distinct mode frequencies.

use super::modes::{distinct_frequencies, ModeInfo};
use crate::floquet::Hill;
use rayon::prelude::*;
use std::f64::consts::PI;

/// One point of the stability chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartPoint {
    /// f_mr in Hz.
    pub rate_hz: f64,
    /// Depth h.
    pub depth: f64,
    /// Largest growth rate over the modes (s⁻¹).
    pub max_growth_rate: f64,
    /// ω of the mode with that rate.
    pub dominant_omega: f64,
    /// Whether some mode is unstable without damping (γ = 0).
    pub unstable_undamped: bool,
}

/// The grid of a stability chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartGrid {
    /// f_mr (Hz): the columns.
    pub rate: Axis,
    /// Depth h: the rows.
    pub depth: Axis,
}

/// One axis of the chart: `steps` evenly spaced values from `lo` to `hi` inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values (at least 2).
    pub steps: usize,
}

/// Evaluate the chart: for every (f_mr, h) the largest Floquet growth rate over the
/// distinct mode frequencies (damping γ), and the γ = 0 stability, with
/// [`crate::floquet::CHART_STEPS`] (tr M to ≲ 1e-6). Rows in parallel; points in row-major
/// order (depth outer, rate inner), independent of the thread count.
pub fn chart(modes: &[ModeInfo], gamma: f64, grid: &ChartGrid) -> Vec<ChartPoint> {
    let omegas = distinct_frequencies(modes);
    let Axis {
        lo: r0,
        hi: r1,
        steps: nr,
    } = grid.rate;
    let Axis {
        lo: d0,
        hi: d1,
        steps: nd,
    } = grid.depth;
    let at = |lo: f64, hi: f64, n: usize, i: usize| {
        if n <= 1 {
            lo
        } else {
            lo + (hi - lo) * i as f64 / (n - 1) as f64
        }
    };
    (0..nd)
        .into_par_iter()
        .flat_map_iter(|row| {
            let depth = at(d0, d1, nd, row);
            let omegas = &omegas;
            (0..nr).map(move |col| {
                let rate_hz = at(r0, r1, nr, col);
                let drive = 2.0 * PI * rate_hz;
                let mut best = (-0.5 * gamma, 0.0);
                let mut undamped = false;
                for &omega in omegas {
                    let h = Hill {
                        omega,
                        gamma,
                        depth,
                        drive,
                    };
                    use crate::floquet::{grows, CHART_STEPS};
                    let steps = h.steps(CHART_STEPS);
                    let r = h.analyse_with(steps);
                    if r.growth_rate > best.0 {
                        best = (r.growth_rate, omega);
                    }
                    // Damping only shrinks the tongues: damped-unstable implies undamped-unstable.
                    if !undamped {
                        undamped = r.unstable
                            || (depth != 0.0 && grows(Hill { gamma: 0.0, ..h }.trace(steps), 1.0));
                    }
                }
                ChartPoint {
                    rate_hz,
                    depth,
                    max_growth_rate: best.0,
                    dominant_omega: best.1,
                    unstable_undamped: undamped,
                }
            })
        })
        .collect()
}
