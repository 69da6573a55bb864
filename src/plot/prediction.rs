//! The prediction's figure: every mode of the fitted lattice by its frequency and its
//! Floquet growth rate under the predicted drive — the (1,1)_T modes marked — with the
//! dominant mode's 1σ band from the fit's errors and the response line f_mr/2.

use super::{palette, text};
use crate::excite::SceneAnalysis;
use crate::jobs::Prediction;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::PI;

/// Pixel size.
pub const SIZE: (u32, u32) = (1200, 750);

/// Draw the modes' growth rates of `a` with the band of `p`.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    a: &SceneAnalysis,
    p: &Prediction,
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let points: Vec<(f64, f64, bool)> = a
        .modes
        .iter()
        .zip(&a.results)
        .filter(|(m, _)| m.omega > 0.0)
        .map(|(m, r)| (m.omega / (2.0 * PI), r.growth_rate, m.k_index.is_some()))
        .collect();
    let f_hi = points.iter().map(|p| p.0).fold(0.5 * p.rate_hz, f64::max) * 1.08;
    let band = p.growth_rate;
    let g_lo = points
        .iter()
        .map(|p| p.1)
        .fold(band.low_2sigma.min(0.0), f64::min);
    let g_hi = points
        .iter()
        .map(|p| p.1)
        .fold(band.high_2sigma.max(0.0), f64::max);
    let pad = 0.08 * (g_hi - g_lo).max(1e-6);
    let mut chart = super::chart_on(&root, title, 24)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(90))
        .build_cartesian_2d(0.0..f_hi, (g_lo - pad)..(g_hi + pad))
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("mode frequency f (Hz)")
        .y_desc("Floquet growth rate (1/s)")
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(LineSeries::new(
            [(0.0, 0.0), (f_hi, 0.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(text)?
        .label("growth rate 0: above it a mode grows")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BLACK.stroke_width(1)));
    let half = 0.5 * p.rate_hz;
    chart
        .draw_series(DashedLineSeries::new(
            [(half, g_lo - pad), (half, g_hi + pad)],
            8,
            6,
            palette::GREY.stroke_width(2),
        ))
        .map_err(text)?
        .label(format!("f_mr/2 = {half:.3} Hz"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], palette::GREY.stroke_width(2)));
    chart
        .draw_series(
            points
                .iter()
                .filter(|p| !p.2)
                .map(|&(f, g, _)| Circle::new((f, g), 3, palette::GREY.filled())),
        )
        .map_err(text)?
        .label("normal modes")
        .legend(|(x, y)| Circle::new((x + 12, y), 4, palette::GREY.filled()));
    chart
        .draw_series(
            points
                .iter()
                .filter(|p| p.2)
                .map(|&(f, g, _)| Circle::new((f, g), 5, palette::BLUE.filled())),
        )
        .map_err(text)?
        .label("(1,1)_T modes")
        .legend(|(x, y)| Circle::new((x + 12, y), 5, palette::BLUE.filled()));
    let (f, g) = (p.frequency_hz, p.growth_rate);
    chart
        .draw_series([ErrorBar::new_horizontal(
            g.value,
            f.low,
            f.value,
            f.high,
            palette::RED.stroke_width(3),
            14,
        )])
        .map_err(text)?;
    chart
        .draw_series([ErrorBar::new_vertical(
            f.value,
            g.low,
            g.value,
            g.high,
            palette::RED.stroke_width(3),
            14,
        )])
        .map_err(text)?
        .label(format!(
            "predicted: {} mode, {:.3} Hz, {:.3} (1σ {:.3} … {:.3}) 1/s",
            p.dominant.branch, f.value, g.value, g.low, g.high
        ))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], palette::RED.stroke_width(3)));
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(text)
}
