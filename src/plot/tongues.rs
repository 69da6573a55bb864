//! The stability chart (Arnold tongues): growth rate of the fastest mode over f_mr and
//! depth as a heat map, the γ = 0 tongue boundaries in black, the scene's operating
//! point as a cross — the analytic counterpart of the paper's Fig. 3.

use super::text;
use crate::excite::{ChartGrid, ChartPoint};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1200, 850);

/// Colour of a growth rate: grey when decaying, then a heat scale up to `max`.
fn colour(rate: f64, max: f64) -> RGBColor {
    if rate <= 0.0 {
        return RGBColor(235, 235, 235);
    }
    super::viridis(rate / max)
}

/// Draw the chart; `here` is the scene's (f_mr, h).
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    points: &[ChartPoint],
    grid: &ChartGrid,
    title: &str,
    here: (f64, f64),
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 150);
    let crate::excite::Axis {
        lo: r0,
        hi: r1,
        steps: nr,
    } = grid.rate;
    let crate::excite::Axis {
        lo: d0,
        hi: d1,
        steps: nd,
    } = grid.depth;
    let dr = (r1 - r0) / (nr.max(2) - 1) as f64;
    let dd = (d1 - d0) / (nd.max(2) - 1) as f64;
    let max = points
        .iter()
        .map(|p| p.max_growth_rate)
        .fold(0.0, f64::max)
        .max(1e-12);
    let mut chart = super::chart_on(&main, title, 22)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(80))
        .build_cartesian_2d(r0 - dr / 2.0..r1 + dr / 2.0, d0 - dd / 2.0..d1 + dd / 2.0)
        .map_err(text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("modulation rate f_mr (Hz)")
        .y_desc("modulation depth h (springs × (1 + h cos 2π f_mr t))")
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(points.iter().map(|p| {
            Rectangle::new(
                [
                    (p.rate_hz - dr / 2.0, p.depth - dd / 2.0),
                    (p.rate_hz + dr / 2.0, p.depth + dd / 2.0),
                ],
                colour(p.max_growth_rate, max).filled(),
            )
        }))
        .map_err(text)?;
    // γ = 0 tongue boundaries: cells whose undamped stability differs from a neighbour's.
    let idx = |row: usize, col: usize| row * nr + col;
    let mut edge = Vec::new();
    for row in 0..nd {
        for col in 0..nr {
            let s = points[idx(row, col)].unstable_undamped;
            let right = col + 1 < nr && points[idx(row, col + 1)].unstable_undamped != s;
            let up = row + 1 < nd && points[idx(row + 1, col)].unstable_undamped != s;
            if right || up {
                edge.push((points[idx(row, col)].rate_hz, points[idx(row, col)].depth));
            }
        }
    }
    chart
        .draw_series(edge.into_iter().map(|p| Circle::new(p, 1, BLACK.filled())))
        .map_err(text)?
        .label("γ = 0 tongue boundaries")
        .legend(|(x, y)| Circle::new((x + 12, y), 3, BLACK.filled()));
    chart
        .draw_series(std::iter::once(Cross::new(
            here,
            9,
            RGBColor(220, 30, 30).stroke_width(3),
        )))
        .map_err(text)?
        .label("this scene")
        .legend(|(x, y)| Cross::new((x + 12, y), 7, RGBColor(220, 30, 30).stroke_width(3)));
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    super::colour_bar(&bar, (0.0, max), "growth rate σ (1/s)", &|l| {
        colour(l * max, max)
    })?;
    root.present().map_err(text)
}
