//! The round trip's trade of error against record length: relative errors of f_BZ and γ
//! (with ±1σ bars) from camera frames and from the true trajectory, log-log.

use super::{palette, text};
use crate::roundtrip::RoundtripRow;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1200, 560);

/// Draw the two panels.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    rows: &[RoundtripRow],
    f: f64,
    g: f64,
    fs: f64,
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let root = root
        .titled(title, super::fitting(title, 20, root.dim_in_pixel().0))
        .map_err(text)?;
    let (left, right) = root.split_horizontally(SIZE.0 / 2);
    let t0 = rows.first().map_or(1.0, |r| r.frames as f64 / fs) / 1.5;
    let t1 = rows.last().map_or(10.0, |r| r.frames as f64 / fs) * 1.5;
    for (panel, area) in [&left, &right].into_iter().enumerate() {
        let pick = |r: &crate::fit::FitReport| {
            if panel == 0 {
                (r.f_bz.value, r.f_bz.stderr, f)
            } else {
                (r.damping.value, r.damping.stderr, g)
            }
        };
        let mut values = Vec::new();
        for row in rows {
            for (k, fit) in [&row.camera, &row.direct].into_iter().enumerate() {
                if let Ok(fit) = fit {
                    let (v, s, t) = pick(fit);
                    values.push((
                        k,
                        row.frames as f64 / fs,
                        ((v - t) / t).abs().max(1e-6),
                        (s / t).max(1e-6),
                    ));
                }
            }
        }
        let lo = values.iter().map(|v| v.2.min(v.3)).fold(1.0, f64::min) / 30.0;
        let hi = values.iter().map(|v| v.2.max(v.3)).fold(1e-3, f64::max) * 3.0;
        let mut chart = super::chart_on(area, if panel == 0 { "f_BZ" } else { "damping γ" }, 18)
            .margin(15)
            .x_label_area_size(super::px(50))
            .y_label_area_size(super::px(80))
            .build_cartesian_2d((t0..t1).log_scale(), (lo..hi).log_scale())
            .map_err(text)?;
        chart
            .configure_mesh()
            .x_desc("record length T (s)")
            .y_desc("relative error |estimate − truth| / truth")
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .x_labels(5)
            .label_style(super::font(16))
            .axis_desc_style(super::font(17))
            .draw()
            .map_err(text)?;
        for (k, name, colour) in [
            (0usize, "camera frames (render → track → fit)", palette::RED),
            (1, "true trajectory (no camera)", palette::BLUE),
        ] {
            let pts: Vec<(f64, f64)> = values
                .iter()
                .filter(|v| v.0 == k)
                .map(|v| (v.1 * if k == 0 { 1.0 } else { 1.04 }, v.2))
                .collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 5, colour.filled())))
                .map_err(text)?
                .label(format!("{name}: |error|"))
                .legend(move |(x, y)| Circle::new((x + 12, y), 5, colour.filled()));
            let sig: Vec<(f64, f64)> = values
                .iter()
                .filter(|v| v.0 == k)
                .map(|v| (v.1, v.3))
                .collect();
            chart
                .draw_series(LineSeries::new(sig, colour.stroke_width(2)))
                .map_err(text)?
                .label(format!("{name}: 1σ standard error"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(2))
                });
        }
        super::legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    }
    root.present().map_err(text)
}
