//! ξ(t) and Ψ₄(t), one curve per run (the paper's Fig. 5 inset).

use super::{palette, text};
use crate::structure::StructurePoint;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1200, 560);

/// Draw both panels; `runs` are (label, series).
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    runs: &[(String, Vec<StructurePoint>)],
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let root = root
        .titled(title, super::fitting(title, 22, root.dim_in_pixel().0))
        .map_err(text)?;
    let (left, right) = root.split_horizontally(SIZE.0 / 2);
    let t_end = runs
        .iter()
        .flat_map(|r| r.1.last().map(|p| p.time))
        .fold(0.0, f64::max)
        .max(1e-9);
    // A run continued from another's state starts at that state's time.
    let t_start = runs
        .iter()
        .flat_map(|r| r.1.first().map(|p| p.time))
        .fold(f64::INFINITY, f64::min)
        .clamp(0.0, t_end * (1.0 - 1e-9));
    let xi_max = runs
        .iter()
        .flat_map(|r| r.1.iter().map(|p| p.xi))
        .fold(1.0, f64::max)
        * 1.1;
    for (panel, (area, ylabel, top)) in [
        (&left, "correlation length ξ (lattice constants a)", xi_max),
        (&right, "bond-orientational order Ψ₄", 1.05),
    ]
    .into_iter()
    .enumerate()
    {
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(super::px(50))
            .y_label_area_size(super::px(70))
            .build_cartesian_2d(t_start..t_end, 0.0..top)
            .map_err(text)?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc(ylabel)
            .label_style(super::font(16))
            .axis_desc_style(super::font(18))
            .draw()
            .map_err(text)?;
        for (i, (label, pts)) in runs.iter().enumerate() {
            let colour = palette::SERIES[i % palette::SERIES.len()];
            let series: Vec<(f64, f64)> = pts
                .iter()
                .map(|p| (p.time, if panel == 0 { p.xi } else { p.psi4 }))
                .collect();
            chart
                .draw_series(LineSeries::new(series, colour.stroke_width(3)))
                .map_err(text)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        }
        super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present().map_err(text)
}
