//! The dispersion figure: Bloch bands along Γ–X–M–Γ (left) and, for periodic
//! lattices, the (1,1)_T branch in the paper's units as in its Fig. 2(a) (right); for
//! fixed and free lattices the right panel is the spectrum of the finite lattice's modes.

use super::{palette, text};
use crate::dispersion::{Branch, Dispersion};
use crate::modes::path;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size of the dispersion figure.
pub const SIZE: (u32, u32) = (1500, 640);

/// Draw the two-panel dispersion figure with a title line.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    d: &Dispersion,
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let root = root
        .titled(title, super::fitting(title, 26, root.dim_in_pixel().0))
        .map_err(text)?;
    let (left, right) = root.split_horizontally(SIZE.0 * 55 / 100);
    bands(&left, d)?;
    match &d.branch_11t {
        Some(_) => branch_11t(&right, d)?,
        None => spectrum(&right, d)?,
    }
    root.present().map_err(text)
}

fn f_max(d: &Dispersion) -> f64 {
    let top = d.path.iter().map(|s| s.frequency_hz).fold(0.0, f64::max);
    1.08 * top.max(f64::MIN_POSITIVE)
}

/// Left panel: both branches on Γ–X–M–Γ, zone-boundary points X and M marked.
fn bands<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &Dispersion) -> crate::plot::Drawn {
    let a = d.lattice.spacing;
    let corners = path::corner_positions(a);
    let labels = path::symmetry_points(a).map(|p| p.label);
    let x_end = corners[3];
    let top = f_max(d);
    let mut chart = super::chart_on(
        area,
        "Bloch bands of the infinite lattice, path Γ–X–M–Γ",
        22,
    )
    .margin(18)
    .x_label_area_size(super::px(75))
    .y_label_area_size(super::px(80))
    .build_cartesian_2d(0.0..x_end, 0.0..top)
    .map_err(text)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc("wavevector q along the path (zone-boundary points X, M)")
        .y_desc("frequency f (Hz)")
        .x_labels(0)
        .label_style(super::font(20))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    // Tick labels Γ, X, M, Γ under the corners, drawn in pixel coordinates.
    for (&c, label) in corners.iter().zip(labels) {
        let (px, py) = chart.backend_coord(&(c, 0.0));
        let (bx, by) = area.get_base_pixel();
        let (px, py) = (px - bx, py - by);
        let style = TextStyle::from(super::font(24).into_font()).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        );
        area.draw(&Text::new(label, (px, py + 8), style))
            .map_err(text)?;
    }
    for &c in &corners[1..3] {
        chart
            .draw_series(DashedLineSeries::new(
                [(c, 0.0), (c, top)],
                8,
                6,
                palette::GREY.stroke_width(2),
            ))
            .map_err(text)?;
    }
    for (branch, colour, name) in [
        (Branch::Longitudinal, palette::BLUE, "L (polarization ∥ q)"),
        (Branch::Transverse, palette::RED, "T (polarization ⊥ q)"),
    ] {
        let pts: Vec<(f64, f64)> = d
            .path
            .iter()
            .filter(|s| s.branch == branch)
            .map(|s| (s.position, s.frequency_hz))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(3)))
            .map_err(text)?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
    }
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// Right panel (periodic): the (1,1)_T branch in the paper's unit 4π/(√2 a n) (its N is n).
fn branch_11t<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &Dispersion,
) -> crate::plot::Drawn {
    let n = d.lattice.size;
    let points = d.branch_11t.as_deref().unwrap_or(&[]);
    let k_edge = n as f64 / 2.0;
    let f_bz = d.lattice.f_bz_hz();
    let top = 1.15 * f_bz;
    let mut chart = super::chart_on(
        area,
        format!("(1,1)_T branch, n = {n} rows (the paper's N; its Fig. 2(a))"),
        22,
    )
    .margin(18)
    .x_label_area_size(super::px(60))
    .y_label_area_size(super::px(80))
    .build_cartesian_2d(0.0..1.08 * k_edge, 0.0..top)
    .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("k  (units of 4π/(√2 a n), n sites per side)")
        .x_label_formatter(&|k| format!("{k:.0}"))
        .y_desc("frequency f_L (Hz)")
        .label_style(super::font(20))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(DashedLineSeries::new(
            [(k_edge, 0.0), (k_edge, top)],
            8,
            6,
            palette::GREY.stroke_width(2),
        ))
        .map_err(text)?
        .label("zone edge k_BZ = 2π/(√2 a)")
        .legend(|(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new([(0, 0), (9, 0)], palette::GREY.stroke_width(2))
                + PathElement::new([(15, 0), (24, 0)], palette::GREY.stroke_width(2))
        });
    let curve: Vec<(f64, f64)> = (0..=400)
        .map(|i| {
            let j = k_edge * i as f64 / 400.0;
            (j, f_bz * (std::f64::consts::PI * j / n as f64).sin().abs())
        })
        .collect();
    chart
        .draw_series(LineSeries::new(curve, palette::BLUE.stroke_width(3)))
        .map_err(text)?
        .label(format!("f_BZ |sin(k a/(2√2))|, f_BZ = {f_bz:.3} Hz"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], palette::BLUE.stroke_width(3)));
    chart
        .draw_series(points.iter().map(|p| {
            Circle::new(
                (p.k_index as f64, p.frequency_hz),
                6,
                palette::RED.stroke_width(2),
            )
        }))
        .map_err(text)?
        .label("lattice normal modes j = 0..N/2")
        .legend(|(x, y)| Circle::new((x + 12, y), 6, palette::RED.stroke_width(2)));
    super::legend(&mut chart, SeriesLabelPosition::LowerRight)
}

/// Right panel (fixed, free): histogram of the finite lattice's mode frequencies.
fn spectrum<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &Dispersion,
) -> crate::plot::Drawn {
    let top = f_max(d);
    let bins = 60usize;
    let width = top / bins as f64;
    let mut counts = vec![0usize; bins];
    for &f in &d.modes_hz {
        counts[((f / width) as usize).min(bins - 1)] += 1;
    }
    let c_max = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let mut chart = super::chart_on(
        area,
        format!(
            "{} normal modes of the {} {}x{} lattice",
            d.modes_hz.len(),
            d.lattice.boundary,
            d.lattice.size,
            d.lattice.size
        ),
        22,
    )
    .margin(18)
    .x_label_area_size(super::px(60))
    .y_label_area_size(super::px(80))
    .build_cartesian_2d(0.0..top, 0.0..c_max)
    .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("frequency f (Hz)")
        .y_desc(format!("modes per {:.3} Hz bin", width))
        .y_label_formatter(&|c| format!("{c:.0}"))
        .label_style(super::font(20))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x0 = i as f64 * width;
            Rectangle::new(
                [(x0, 0.0), (x0 + width, c as f64)],
                palette::BLUE.mix(0.6).filled(),
            )
        }))
        .map_err(text)?;
    // Zone-boundary frequencies: the van Hove features of the spectrum.
    let c = d.corner_frequencies_hz();
    for (i, f) in [c.x_lower, c.m, c.x_upper].into_iter().enumerate() {
        let series = chart
            .draw_series(DashedLineSeries::new(
                [(f, 0.0), (f, c_max)],
                8,
                6,
                palette::RED.stroke_width(2),
            ))
            .map_err(text)?;
        if i == 0 {
            series
                .label("zone-boundary frequencies: X (T), M, X (L)")
                .legend(|(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new([(0, 0), (9, 0)], palette::RED.stroke_width(2))
                        + PathElement::new([(15, 0), (24, 0)], palette::RED.stroke_width(2))
                });
        }
    }
    super::legend(&mut chart, SeriesLabelPosition::UpperLeft)
}
