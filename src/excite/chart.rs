//! The stability chart: over a grid of modulation rates f_mr and depths h, the largest
//! Floquet growth rate over a lattice's distinct mode frequencies.

use super::modes::{distinct_frequencies, ModeInfo};
use super::traces::{traces_or_direct, GaussCosines, LANES};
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
/// [`crate::floquet::CHART_STEPS`] (tr M to ≲ 1e-5 relative). Columns (one f_mr each) in
/// parallel, the depths of a column side by side ([`super::traces::traces`]); points in
/// row-major order (depth outer, rate inner), independent of the thread count.
///
/// Each point is what [`Hill::analyse_with`] gives mode by mode (tr M within 1e-12
/// relative of it: the batch's exponential differs in rounding only) — the slow twin in
/// the tests.
pub fn chart(modes: &[ModeInfo], gamma: f64, grid: &ChartGrid) -> Vec<ChartPoint> {
    let omegas = distinct_frequencies(modes);
    let values = |a: &Axis| -> Vec<f64> {
        (0..a.steps)
            .map(|i| {
                if a.steps <= 1 {
                    a.lo
                } else {
                    a.lo + (a.hi - a.lo) * i as f64 / (a.steps - 1) as f64
                }
            })
            .collect()
    };
    let (rates, depths) = (values(&grid.rate), values(&grid.depth));
    let columns: Vec<Vec<ChartPoint>> = rates
        .par_iter()
        .map(|&rate_hz| column(&omegas, gamma, rate_hz, &depths))
        .collect();
    (0..depths.len())
        .flat_map(|row| columns.iter().map(move |c| c[row]))
        .collect()
}

/// One column of the chart: every depth at one f_mr.
fn column(omegas: &[f64], gamma: f64, rate_hz: f64, depths: &[f64]) -> Vec<ChartPoint> {
    use crate::floquet::{grows, growth, CHART_STEPS};
    let drive = 2.0 * PI * rate_hz;
    let period = 2.0 * PI / drive;
    let det = (-gamma * period).exp();
    let mut best = vec![(-0.5 * gamma, 0.0); depths.len()];
    // Whether some mode is unstable without damping. Damping only shrinks the tongues:
    // damped-unstable implies undamped-unstable, so the γ = 0 trace is taken only where
    // no mode has shown it yet.
    let mut undamped = vec![false; depths.len()];
    let mut tables: std::collections::HashMap<usize, GaussCosines> = Default::default();
    // The traces of `rows`, LANES at a time (the last batch padded with h = 0).
    let traces_of = |omega: f64, g: f64, cos: &GaussCosines, rows: Vec<usize>| {
        let mut out = Vec::with_capacity(rows.len());
        for c in rows.chunks(LANES) {
            let h = std::array::from_fn(|l| c.get(l).map_or(0.0, |&r| depths[r]));
            let tr = traces_or_direct(omega, g, cos, &h);
            out.extend(c.iter().zip(tr).map(|(&r, t)| (r, t)));
        }
        out
    };
    for &omega in omegas {
        let mode = Hill {
            omega,
            gamma,
            depth: 0.0,
            drive,
        };
        let steps = mode.steps(CHART_STEPS);
        let cos = tables
            .entry(steps)
            .or_insert_with(|| GaussCosines::new(drive, steps));
        for (row, tr) in traces_of(omega, gamma, cos, (0..depths.len()).collect()) {
            let (g, unstable) = growth(tr, det, gamma, period, depths[row] != 0.0);
            if g > best[row].0 {
                best[row] = (g, omega);
            }
            undamped[row] |= unstable;
        }
        let pending: Vec<usize> = (0..depths.len())
            .filter(|&r| !undamped[r] && depths[r] != 0.0)
            .collect();
        if gamma != 0.0 && !pending.is_empty() {
            for (row, tr) in traces_of(omega, 0.0, cos, pending) {
                undamped[row] |= grows(tr, 1.0);
            }
        }
    }
    depths
        .iter()
        .zip(best.iter().zip(&undamped))
        .map(|(&depth, (&(g, w), &u))| ChartPoint {
            rate_hz,
            depth,
            max_growth_rate: g,
            dominant_omega: w,
            unstable_undamped: u,
        })
        .collect()
}

/// One chart point the slow way — every mode's own [`Hill::analyse_with`] at the chart's
/// step count, and its γ = 0 trace until some mode shows undamped growth — as the
/// chart was computed before the batch: the twin [`chart`] is tested and benchmarked
/// against. `omegas` as [`distinct_frequencies`] gives them.
pub fn chart_point_direct(omegas: &[f64], gamma: f64, rate_hz: f64, depth: f64) -> ChartPoint {
    use crate::floquet::{grows, CHART_STEPS};
    let mut best = (-0.5 * gamma, 0.0);
    let mut undamped = false;
    for &omega in omegas {
        let h = Hill {
            omega,
            gamma,
            depth,
            drive: 2.0 * PI * rate_hz,
        };
        let steps = h.steps(CHART_STEPS);
        let r = h.analyse_with(steps);
        if r.growth_rate > best.0 {
            best = (r.growth_rate, omega);
        }
        if !undamped {
            undamped =
                r.unstable || (depth != 0.0 && grows(Hill { gamma: 0.0, ..h }.trace(steps), 1.0));
        }
    }
    ChartPoint {
        rate_hz,
        depth,
        max_growth_rate: best.0,
        dominant_omega: best.1,
        unstable_undamped: undamped,
    }
}
