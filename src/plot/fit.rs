//! The fitted dispersion (the paper's Fig. 2(a) from data): points with error bars,
//! the fitted f_BZ |sin(k a/(2√2))|, the equipartition estimates, the zone edge dashed.

use super::{palette, text, FAMILY};
use crate::fit::FitReport;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1000, 700);

/// Draw the figure for a lattice of n rows.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    r: &FitReport,
    n: usize,
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(text)?;
    let edge = n as f64 / 2.0;
    let top = r
        .points
        .iter()
        .map(|p| p.frequency_hz + 2.0 * p.frequency_stderr_hz)
        .fold(r.f_bz.value, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 22))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.08 * edge, 0.0..top)
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("k  (units of 4π/(√2 a N))")
        .y_desc("frequency f_L (Hz)")
        .x_label_formatter(&|k| format!("{k:.0}"))
        .label_style((FAMILY, 18))
        .axis_desc_style((FAMILY, 20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(DashedLineSeries::new(
            [(edge, 0.0), (edge, top)],
            8,
            6,
            palette::GREY.stroke_width(2),
        ))
        .map_err(text)?
        .label("zone edge k_BZ")
        .legend(|(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new([(0, 0), (9, 0)], palette::GREY.stroke_width(2))
                + PathElement::new([(15, 0), (24, 0)], palette::GREY.stroke_width(2))
        });
    let f_bz = r.f_bz.value;
    let curve: Vec<(f64, f64)> = (0..=300)
        .map(|i| {
            let j = edge * i as f64 / 300.0;
            (j, f_bz * (std::f64::consts::PI * j / n as f64).sin())
        })
        .collect();
    chart
        .draw_series(LineSeries::new(curve, palette::BLUE.stroke_width(3)))
        .map_err(text)?
        .label(format!(
            "f_BZ |sin(k a/(2√2))|, f_BZ = {:.4} ± {:.4} Hz",
            f_bz, r.f_bz.stderr
        ))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], palette::BLUE.stroke_width(3)));
    chart
        .draw_series(r.points.iter().map(|p| {
            ErrorBar::new_vertical(
                p.k_index as f64,
                p.frequency_hz - p.frequency_stderr_hz,
                p.frequency_hz,
                p.frequency_hz + p.frequency_stderr_hz,
                palette::RED.stroke_width(2),
                10,
            )
        }))
        .map_err(text)?;
    chart
        .draw_series(r.points.iter().map(|p| {
            Circle::new(
                (p.k_index as f64, p.frequency_hz),
                5,
                palette::RED.stroke_width(2),
            )
        }))
        .map_err(text)?
        .label("spectral peaks (Whittle fit, ±1σ)")
        .legend(|(x, y)| Circle::new((x + 12, y), 5, palette::RED.stroke_width(2)));
    let green = palette::SERIES[2];
    chart
        .draw_series(r.equipartition.iter().map(|p| {
            TriangleMarker::new((p.k_index as f64 + 0.15, p.frequency_hz), 5, green.filled())
        }))
        .map_err(text)?
        .label(format!(
            "equipartition ⟨|du/dt|²⟩/⟨|u|²⟩: f_BZ = {:.4} ± {:.4} Hz",
            r.f_bz_equipartition.value, r.f_bz_equipartition.stderr
        ))
        .legend(move |(x, y)| TriangleMarker::new((x + 12, y), 5, green.filled()));
    super::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(text)
}
