//! The fitted dispersion (the paper's Fig. 2(a) from data): points with error bars,
//! the fitted f_BZ |sin(k a/(2√2))|, the equipartition estimates, the zone edge dashed.

use super::{palette, text};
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
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let edge = n as f64 / 2.0;
    let top = r
        .points
        .iter()
        // An error bar past the point's own size does not set the axis (clipped).
        .map(|p| p.frequency_hz + 2.0 * p.frequency_stderr_hz.min(p.frequency_hz))
        .fold(r.f_bz.value, f64::max)
        * 1.15;
    let mut chart = super::chart_on(&root, title, 22)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(80))
        .build_cartesian_2d(0.0..1.08 * edge, 0.0..top)
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("k  (units of 4π/(√2 a n), n sites per side)")
        .y_desc("frequency f_L (Hz)")
        .x_labels((edge as usize + 2).min(12))
        .x_label_formatter(&|k| crate::io::sig(*k, 3))
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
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

/// Pixel size of the two-panel figure ((1,1)_T and both branches).
pub const SIZE_BOTH: (u32, u32) = (1800, 700);

/// Path coordinate of a symmetry-line wavevector along Γ–X–M–Γ (units of π/a: Γ–X is
/// 0..1, X–M 1..2, M–Γ 2..2 + √2); None for a bounded lattice's normal mode (no q).
fn path_position(line: crate::fit::Line, q: [f64; 2], a: f64) -> Option<f64> {
    use crate::fit::Line;
    let u = a / std::f64::consts::PI;
    match line {
        Line::GammaX => Some(q[0].abs().max(q[1].abs()) * u),
        Line::XM => Some(1.0 + q[0].abs().min(q[1].abs()) * u),
        Line::GammaM => Some(2.0 + std::f64::consts::SQRT_2 * (1.0 - q[0].abs() * u)),
        Line::Normal => None,
    }
}

/// Where a wavevector q (1/length, components in [0, 2π/a)) lies on the path
/// Γ (0) – X (1) – M (2) – Γ (2 + √2), in units of π/a, if it lies on it at all: q is
/// folded by D(q) = D(−q) = D(q + 2π/a) and the square's mirror to 0 ≤ q_y ≤ q_x ≤ π/a.
fn folded_path_position(q: [f64; 2], a: f64) -> Option<f64> {
    let zone = 2.0 * std::f64::consts::PI / a;
    let fold = |x: f64| {
        let x = x.rem_euclid(zone);
        x.min(zone - x) * a / std::f64::consts::PI
    };
    let (u, v) = (fold(q[0]), fold(q[1]));
    let (x, y) = (u.max(v), u.min(v));
    let eps = 1e-9;
    if y < eps {
        Some(x)
    } else if (x - 1.0).abs() < eps {
        Some(1.0 + y)
    } else if (x - y).abs() < eps {
        Some(2.0 + std::f64::consts::SQRT_2 * (1.0 - x))
    } else {
        None
    }
}

/// The (1,1)_T panel beside the fit of both spring ratios: every fitted mode along
/// Γ–X–M–Γ with ±1σ and both Bloch branches of the fitted lattice (k1/m, k2/m); k2 not
/// given (`s.k2_over_m` None) draws the points only, with the reason. With `fluct` (the
/// equal-time fluctuation fit), its branches dashed and its measured √ω²(q)/2π at every
/// wavevector on the path, as an independent estimate beside the spectral one.
pub fn draw_both<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    r: &FitReport,
    s: &crate::fit::SpringFit,
    fluct: Option<&crate::fit::fluctuations::FluctuationFit>,
    (n, a): (usize, f64),
    title: &str,
) -> crate::plot::Drawn {
    let (left, right) = root.split_horizontally(SIZE.0);
    draw(left, r, n, title)?;
    right.fill(&WHITE).map_err(text)?;
    let end = 2.0 + std::f64::consts::SQRT_2;
    let pi = std::f64::consts::PI / a;
    let q_at = |x: f64| -> [f64; 2] {
        if x <= 1.0 {
            [x * pi, 0.0]
        } else if x <= 2.0 {
            [pi, (x - 1.0) * pi]
        } else {
            let f = 1.0 - (x - 2.0) / std::f64::consts::SQRT_2;
            [f * pi, f * pi]
        }
    };
    // Both Bloch branches of the lattice (k1/m, k2/m) along the path, L then T.
    let branches = |k1: f64, k2: f64| -> [Vec<(f64, f64)>; 2] {
        let lattice = crate::lattice::Lattice {
            size: n,
            spacing: a,
            mass: 1.0,
            boundary: crate::lattice::Boundary::Periodic,
            springs: crate::lattice::Springs {
                k1,
                k2,
                quartic: 0.0,
            },
        };
        [true, false].map(|longitudinal| {
            (0..=400)
                .map(|i| {
                    let x = end * i as f64 / 400.0;
                    let q = q_at(x);
                    let m = crate::modes::bloch::modes_at(&lattice, q);
                    let l = m.longitudinal(q);
                    let w2 = m.omega_sq[if longitudinal { l } else { 1 - l }];
                    (x, w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
                })
                .collect()
        })
    };
    let spectral = s.k2_over_m.map(|k2| branches(s.k1_over_m.value, k2.value));
    let from_fluctuations = fluct.map(|f| branches(f.k1_over_m.value, f.k2_over_m.value));
    let curves_top = spectral
        .iter()
        .chain(&from_fluctuations)
        .flatten()
        .flatten()
        .map(|p| p.1)
        .fold(0.0, f64::max);
    let top = s
        .points
        .iter()
        // A point known to better than half its value sets the axis; a wilder one (an
        // alias, a mode the record does not resolve) is drawn clipped.
        .filter(|p| p.frequency_stderr_hz < 0.5 * p.frequency_hz)
        .map(|p| p.frequency_hz + 2.0 * p.frequency_stderr_hz)
        .fold(curves_top, f64::max)
        .max(fluct.map_or(0.0, |f| {
            f.points
                .iter()
                .filter(|(q, _)| folded_path_position(*q, a).is_some())
                .map(|(_, w2)| w2[1].max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
                .fold(0.0, f64::max)
        }))
        // Room above the branches for the legend.
        * 1.6;
    let mut chart = super::chart_on(&right, "both branches along Γ–X–M–Γ", 22)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(80))
        .build_cartesian_2d(0.0..end, 0.0..top.max(1e-9))
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("path Γ (0) – X (1) – M (2) – Γ (2 + √2), units of π/a")
        .y_desc("frequency (Hz)")
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    for x in [1.0, 2.0] {
        chart
            .draw_series(LineSeries::new(
                [(x, 0.0), (x, top)],
                palette::GREY.stroke_width(1),
            ))
            .map_err(text)?;
    }
    if let Some([l, t]) = spectral {
        // Coloured by polarization as in dispersion.png: L (∥ q) blue, T (⊥ q) red.
        let fitted = format!(
            "spectral k1/m = {:.3} ± {:.3} s⁻², k2/k1 = {}",
            s.k1_over_m.value,
            s.k1_over_m.stderr,
            s.ratio.map_or("–".into(), |r| format!(
                "{:.4} ± {:.4}",
                r.value, r.stderr
            ))
        );
        for (curve, c, label) in [
            (l, palette::BLUE, format!("L (∥ q), {fitted}")),
            (t, palette::RED, "T (⊥ q)".to_string()),
        ] {
            chart
                .draw_series(LineSeries::new(curve, c.stroke_width(3)))
                .map_err(text)?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], c.stroke_width(3)));
        }
    }
    if let (Some(f), Some([l, t])) = (fluct, from_fluctuations) {
        let grey = palette::GREY;
        for (k, (curve, c)) in [(l, palette::BLUE), (t, palette::RED)]
            .into_iter()
            .enumerate()
        {
            let series = chart
                .draw_series(DashedLineSeries::new(curve, 10, 6, c.stroke_width(2)))
                .map_err(text)?;
            if k == 0 {
                series
                    .label(format!(
                        "fluctuations (dashed): k1/m = {:.3} ± {:.3} s⁻², k2/k1 = {:.4} ± {:.4}",
                        f.k1_over_m.value, f.k1_over_m.stderr, f.ratio.value, f.ratio.stderr
                    ))
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 24, y)], c.stroke_width(2))
                    });
            }
        }
        let measured: Vec<(f64, f64)> = f
            .points
            .iter()
            .filter_map(|(q, w2)| Some((folded_path_position(*q, a)?, *w2)))
            .flat_map(|(x, w2)| w2.map(|w| (x, w.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))))
            .collect();
        chart
            .draw_series(
                measured
                    .into_iter()
                    .map(|p| Cross::new(p, 4, grey.stroke_width(2))),
            )
            .map_err(text)?
            .label("√ω²/2π of D(q) = (k_B T/m) G(q)⁻¹")
            .legend(move |(x, y)| Cross::new((x + 12, y), 4, grey.stroke_width(2)));
    }
    let black = palette::SERIES[5];
    chart
        .draw_series(s.points.iter().filter_map(|p| {
            let x = path_position(p.line, p.q, a)?;
            // Clipped to the axis (a wild point's bar would cross the caption).
            Some(ErrorBar::new_vertical(
                x,
                (p.frequency_hz - p.frequency_stderr_hz).max(0.0),
                p.frequency_hz.min(top),
                (p.frequency_hz + p.frequency_stderr_hz).min(top),
                black.stroke_width(2),
                8,
            ))
        }))
        .map_err(text)?;
    chart
        .draw_series(s.points.iter().filter_map(|p| {
            Some(Circle::new(
                (path_position(p.line, p.q, a)?, p.frequency_hz),
                4,
                black.stroke_width(2),
            ))
        }))
        .map_err(text)?
        .label("modes (Whittle, ±1σ)")
        .legend(move |(x, y)| Circle::new((x + 12, y), 4, black.stroke_width(2)));
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    if let Some(why) = &s.k2_reason {
        note(&right, &format!("k2 not given: {why}"))?;
    }
    root.present().map_err(text)
}

/// A note in small type under a panel's caption, wrapped to the panel's width.
fn note<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text_line: &str) -> crate::plot::Drawn {
    let width = area.dim_in_pixel().0 as usize;
    // DejaVu Sans at 15 px averages about 8 px per character.
    let per_line = (width.saturating_sub(140) / 8).max(20);
    let mut lines = vec![String::new()];
    for word in text_line.split_whitespace() {
        let last = lines.last_mut().expect("lines starts non-empty");
        if !last.is_empty() && last.len() + 1 + word.len() > per_line {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    for (i, l) in lines.iter().enumerate() {
        area.draw(&Text::new(
            l.as_str(),
            (110, 62 + 18 * i as i32),
            super::font(15),
        ))
        .map_err(text)?;
    }
    Ok(())
}

/// A fixed or free lattice's fit of both ratios: every fitted normal mode's frequency
/// (±1σ) against its index in ascending order, with the fitted model's
/// √(α k1/m + β k2/m)/2π for the same mode.
pub fn draw_normal_modes<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    s: &crate::fit::SpringFit,
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let k2 = s.k2_over_m.map_or(0.0, |e| e.value);
    let model = |p: &crate::fit::ModePoint| {
        (p.alpha * s.k1_over_m.value + p.beta * k2).max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
    };
    let mut points: Vec<&crate::fit::ModePoint> = s.points.iter().collect();
    points.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    let top = points
        .iter()
        .map(|p| (p.frequency_hz + 2.0 * p.frequency_stderr_hz.min(p.frequency_hz)).max(model(p)))
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.1;
    let n = points.len().max(1) as f64;
    let mut chart = super::chart_on(&root, title, 22)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(80))
        .build_cartesian_2d(-1.0..n, 0.0..top)
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("normal mode, in ascending measured frequency")
        .y_desc("frequency f (Hz)")
        .x_label_formatter(&|k| crate::io::sig(*k, 3))
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    let red = palette::RED;
    chart
        .draw_series(
            points
                .iter()
                .enumerate()
                .map(|(i, p)| Cross::new((i as f64, model(p)), 5, red.stroke_width(2))),
        )
        .map_err(text)?
        .label(format!(
            "fitted: k1/m = {:.3} ± {:.3} s⁻², k2/k1 = {}",
            s.k1_over_m.value,
            s.k1_over_m.stderr,
            s.ratio.map_or("not given".into(), |r| format!(
                "{:.4} ± {:.4}",
                r.value, r.stderr
            ))
        ))
        .legend(move |(x, y)| Cross::new((x + 12, y), 5, red.stroke_width(2)));
    let black = palette::SERIES[5];
    chart
        .draw_series(points.iter().enumerate().map(|(i, p)| {
            ErrorBar::new_vertical(
                i as f64,
                p.frequency_hz - p.frequency_stderr_hz,
                p.frequency_hz,
                p.frequency_hz + p.frequency_stderr_hz,
                black.stroke_width(2),
                6,
            )
        }))
        .map_err(text)?
        .label("modes (Whittle, ±1σ)")
        .legend(move |(x, y)| {
            PathElement::new([(x + 12, y - 6), (x + 12, y + 6)], black.stroke_width(2))
        });
    super::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    if let Some(why) = &s.k2_reason {
        note(&root, &format!("k2 not given: {why}"))?;
    }
    root.present().map_err(text)
}

#[cfg(test)]
mod tests {
    use super::folded_path_position as at;
    use std::f64::consts::{PI, SQRT_2};

    /// Folding by D(q) = D(−q) = D(q + 2π/a) and the square's mirror puts a wavevector on
    /// Γ–X–M–Γ where, and only where, one of its images lies on the path.
    #[test]
    fn wavevectors_fold_onto_the_path() {
        let a = 2.0;
        let q = |x: f64, y: f64| [x * PI / a, y * PI / a];
        let close = |v: Option<f64>, want: f64| (v.unwrap() - want).abs() < 1e-12;
        assert!(close(at(q(1.0, 0.0), a), 1.0));
        assert!(close(at(q(1.5, 0.0), a), 0.5));
        assert!(close(at(q(0.0, 1.75), a), 0.25));
        assert!(close(at(q(1.0, 1.5), a), 1.5));
        assert!(close(at(q(0.5, 1.5), a), 2.0 + SQRT_2 * 0.5));
        assert!(close(at(q(1.0, 1.0), a), 2.0));
        assert_eq!(at(q(0.25, 0.5), a), None);
    }
}
