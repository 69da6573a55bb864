//! γ_M(t) on a log scale with the melting line γ_M = 0.1 (the paper's Fig. 5), one
//! curve per run of a sweep.

use super::{palette, text};
use crate::excite::MELTING_LINDEMANN;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1200, 700);

/// One curve: label and (t in s, γ_M) points.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// (time s, γ_M).
    pub points: Vec<(f64, f64)>,
}

/// Draw γ_M(t) curves; `drive_hz` (f_d) adds the time in plate oscillations to the axis.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    curves: &[Curve],
    title: &str,
    drive_hz: Option<f64>,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let positive = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .filter(|&g| g > 0.0 && g.is_finite());
    let lo = positive.clone().fold(f64::INFINITY, f64::min).min(0.05);
    let hi = positive.fold(0.0, f64::max).max(0.2);
    let (lo, hi) = (lo / 2.0, hi * 2.0);
    let t_end = curves
        .iter()
        .flat_map(|c| c.points.last().map(|p| p.0))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    // A run continued from another's state starts at that state's time.
    let t_start = curves
        .iter()
        .flat_map(|c| c.points.first().map(|p| p.0))
        .fold(f64::INFINITY, f64::min)
        .clamp(0.0, t_end * (1.0 - 1e-9));
    let x_desc = match drive_hz {
        Some(fd) => format!("time t (s)    (f_d = {fd} Hz: {fd} plate oscillations per second)"),
        None => "time t (s)".to_string(),
    };
    let mut chart = super::chart_on(&root, title, 24)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(90))
        .build_cartesian_2d(t_start..t_end, (lo..hi).log_scale())
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("Lindemann ratio γ_M = ⟨|u_m − u_n|²⟩ / a²")
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, MELTING_LINDEMANN), (t_end, MELTING_LINDEMANN)],
            10,
            6,
            BLACK.stroke_width(2),
        ))
        .map_err(text)?
        .label(format!("melting criterion γ_M = {MELTING_LINDEMANN}"))
        .legend(|(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new([(0, 0), (9, 0)], BLACK.stroke_width(2))
                + PathElement::new([(15, 0), (24, 0)], BLACK.stroke_width(2))
        });
    for (i, c) in curves.iter().enumerate() {
        let colour = palette::SERIES[i % palette::SERIES.len()];
        let pts: Vec<(f64, f64)> = c.points.iter().map(|&(t, g)| (t, g.max(lo))).collect();
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(3)))
            .map_err(text)?
            .label(c.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
    }
    super::legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(text)
}
