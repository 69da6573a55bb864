//! The FM check's (k, f) figure: for each DEM run, the measured power of the tracked
//! lattice's plane-wave modes after the modulation's start — by |q| (the modes of one star
//! summed), L and T side by side — against frequency, with the predicted mode and response
//! frequency marked and the line f_mr/2.

use super::{text, viridis as heat};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size of the whole figure (its panels side by side).
pub const SIZE: (u32, u32) = (1500, 640);

/// One run's panel.
#[derive(Debug, Clone)]
pub struct Panel {
    /// The run's label.
    pub label: String,
    /// Columns: (|q| in units of 2π/(n a), longitudinal, power at each frequency of
    /// `freqs`).
    pub columns: Vec<(f64, bool, Vec<f64>)>,
    /// Frequencies of the power (Hz), evenly spaced from 0.
    pub freqs: Vec<f64>,
    /// f_mr/2 (Hz).
    pub half_rate: Option<f64>,
    /// The predicted mode: |q| (same units), longitudinal, response frequency (Hz).
    pub predicted: Option<(f64, bool, f64)>,
}

/// Width of a column, in |q| units; L sits left of its |q|, T right.
const COLUMN: f64 = 0.16;

/// Draw the panels side by side, each on a log colour scale over three decades of its
/// own largest power above f = 0.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let (w, _) = root.dim_in_pixel();
    let (root, bar) = root.split_horizontally(w.saturating_sub(super::px(110)));
    super::colour_bar(&bar, (-3.0, 0.0), "log₁₀ P/P_max (per run)", &heat)?;
    let root = root.titled(title, super::font(22)).map_err(text)?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (area, p) in areas.iter().zip(panels) {
        draw_panel(area, p)?;
    }
    root.present().map_err(text)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> crate::plot::Drawn {
    let df = p.freqs.get(1).copied().unwrap_or(1.0);
    let f_hi = p.freqs.last().copied().unwrap_or(1.0) + 0.5 * df;
    let q_hi = p.columns.iter().map(|c| c.0).fold(1.0, f64::max) + 0.5;
    let max = p
        .columns
        .iter()
        .flat_map(|c| c.2.iter().skip(1))
        .copied()
        .fold(f64::MIN_POSITIVE, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.label, super::font(16))
        .margin(8)
        .x_label_area_size(super::px(45))
        .y_label_area_size(super::px(50))
        .build_cartesian_2d(0.5..q_hi, 0.0..f_hi)
        .map_err(text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("|q| (2π/(n a)); L left, T right")
        .y_desc("f (Hz)")
        .label_style(super::font(13))
        .axis_desc_style(super::font(14))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(p.columns.iter().flat_map(|(q, longitudinal, power)| {
            let x = if *longitudinal {
                q - COLUMN
            } else {
                q + COLUMN
            };
            power.iter().enumerate().skip(1).map(move |(k, &v)| {
                let l = ((v.max(max * 1e-30) / max).log10() / 3.0 + 1.0).clamp(0.0, 1.0);
                let f = k as f64 * df;
                Rectangle::new(
                    [(x - COLUMN, f - 0.5 * df), (x + COLUMN, f + 0.5 * df)],
                    heat(l).filled(),
                )
            })
        }))
        .map_err(text)?;
    if let Some(h) = p.half_rate.filter(|h| *h < f_hi) {
        chart
            .draw_series(DashedLineSeries::new(
                [(0.5, h), (q_hi, h)],
                6,
                4,
                WHITE.stroke_width(2),
            ))
            .map_err(text)?;
    }
    if let Some((q, longitudinal, f)) = p.predicted.filter(|m| m.2 < f_hi) {
        let x = if longitudinal { q - COLUMN } else { q + COLUMN };
        chart
            .draw_series([Circle::new((x, f), 9, RED.stroke_width(3))])
            .map_err(text)?;
    }
    Ok(())
}
