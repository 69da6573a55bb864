//! Work-precision plot: wall time against error, both logarithmic, one line per
//! integrator (`granlat bench tradeoff`).

use super::{palette, text};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One measured point of the work-precision diagram: an integrator at one setting.
#[derive(Debug, Clone)]
pub struct Point {
    /// Integrator name.
    pub integrator: String,
    /// Step (s) or tolerance.
    pub setting: f64,
    /// Relative error of the final state.
    pub error: f64,
    /// Median wall time, s.
    pub seconds: f64,
    /// Force evaluations.
    pub rhs_evaluations: u64,
}

/// Pixel size.
pub const SIZE: (u32, u32) = (1100, 750);

/// Draw the work-precision diagram.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    points: &[Point],
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let ok: Vec<&Point> = points
        .iter()
        .filter(|p| p.error > 0.0 && p.seconds > 0.0 && p.error.is_finite())
        .collect();
    let (mut e0, mut e1, mut t0, mut t1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for p in &ok {
        e0 = e0.min(p.error);
        e1 = e1.max(p.error);
        t0 = t0.min(p.seconds);
        t1 = t1.max(p.seconds);
    }
    if ok.is_empty() {
        (e0, e1, t0, t1) = (1e-12, 1.0, 1e-3, 1.0);
    }
    let mut chart = super::chart_on(&root, title, 22)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(90))
        .build_cartesian_2d(
            (e0 / 3.0..e1 * 3.0).log_scale(),
            (t0 / 2.0..t1 * 2.0).log_scale(),
        )
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("relative error of the final state (log)")
        .y_desc("wall time, s (log; median of repeats)")
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    let mut names: Vec<&str> = ok.iter().map(|p| p.integrator.as_str()).collect();
    names.dedup();
    for (i, name) in names.iter().enumerate() {
        let colour = palette::SERIES[i % palette::SERIES.len()];
        let mut pts: Vec<(f64, f64)> = ok
            .iter()
            .filter(|p| p.integrator == *name)
            .map(|p| (p.error, p.seconds))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(3)))
            .map_err(text)?
            .label(name.to_string())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 5, colour.filled())))
            .map_err(text)?;
    }
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(text)
}
