//! Two engines' centre-of-mass height against the drive phase (results/
//! dem_lammps_agreement/): above, per engine the mean over its seeds, a band of ± the
//! seeds' spread, and the plate's closed form; below, the difference of the second
//! engine from the first with its chaos band (twice the combined error of the means) and
//! the tolerance.

use super::{palette, text};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1200, 900);

/// The difference panel: (φ °, Δ d, chaos d) per phase, and the tolerance (d).
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// Legend text of Δ.
    pub label: String,
    /// (φ °, Δ d, chaos d).
    pub points: Vec<(f64, f64, f64)>,
    /// ± this is within tolerance (d).
    pub tolerance: f64,
}

/// One engine's profile: legend text and (phase in degrees at the bin's centre, mean
/// height in d, the seeds' spread in d) per bin.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Legend text.
    pub label: String,
    /// (φ °, mean d, spread d).
    pub points: Vec<(f64, f64, f64)>,
}

/// Draw the profiles over one drive period, with the plate `plate` ((φ °, z_p d)).
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    profiles: &[Profile],
    plate: &[(f64, f64)],
    difference: Option<&Difference>,
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let (top, bottom) = root.split_vertically(super::px(560));
    draw_profiles(&top, profiles, plate, title)?;
    if let Some(d) = difference {
        draw_difference(&bottom, d)?;
    }
    root.present().map_err(text)
}

fn draw_profiles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    profiles: &[Profile],
    plate: &[(f64, f64)],
    title: &str,
) -> crate::plot::Drawn {
    let values = profiles
        .iter()
        .flat_map(|p| p.points.iter().flat_map(|q| [q.1 - q.2, q.1 + q.2]))
        .chain(plate.iter().map(|q| q.1))
        .filter(|v| v.is_finite());
    let lo = values.clone().fold(f64::INFINITY, f64::min);
    let hi = values.fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo < hi { (lo, hi) } else { (-1.0, 1.0) };
    let pad = 0.05 * (hi - lo);
    // Room above the curves for the legend.
    let mut chart = super::chart_on(root, title, 24)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(90))
        .build_cartesian_2d(0.0..360.0, (lo - pad)..(hi + 8.0 * pad))
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("drive phase φ = 2π f_d t (degrees; 0: plate at rest height going up)")
        .y_desc("height z (grain diameters d)")
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(LineSeries::new(
            plate.iter().map(|q| (q.0, q.1)),
            palette::GREY.stroke_width(2),
        ))
        .map_err(text)?
        .label("plate z_p = A sin φ")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], palette::GREY.stroke_width(2)));
    for (i, p) in profiles.iter().enumerate() {
        let colour = palette::SERIES[i % palette::SERIES.len()];
        let finite: Vec<(f64, f64, f64)> = p
            .points
            .iter()
            .copied()
            .filter(|q| q.1.is_finite())
            .collect();
        let band = band(&finite, |q| (q.1 + q.2, q.1 - q.2));
        chart
            .draw_series(std::iter::once(Polygon::new(
                band,
                colour.mix(0.2).filled(),
            )))
            .map_err(text)?;
        chart
            .draw_series(LineSeries::new(
                finite.iter().map(|q| (q.0, q.1)),
                colour.stroke_width(3),
            ))
            .map_err(text)?
            .label(p.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
    }
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// The outline of a band over `points` (φ first): out along the upper edge, back along
/// the lower, `edges(q)` = (upper, lower).
fn band(
    points: &[(f64, f64, f64)],
    edges: impl Fn(&(f64, f64, f64)) -> (f64, f64),
) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|q| (q.0, edges(q).0))
        .chain(points.iter().rev().map(|q| (q.0, edges(q).1)))
        .collect()
}

fn draw_difference<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &Difference,
) -> crate::plot::Drawn {
    let finite: Vec<(f64, f64, f64)> = d
        .points
        .iter()
        .copied()
        .filter(|q| q.1.is_finite())
        .collect();
    let span = finite
        .iter()
        .map(|q| q.1.abs() + q.2)
        .fold(d.tolerance, f64::max)
        * 1.3;
    let mut chart = ChartBuilder::on(root)
        .margin(20)
        .x_label_area_size(super::px(60))
        .y_label_area_size(super::px(90))
        .build_cartesian_2d(0.0..360.0, -span..span)
        .map_err(text)?;
    chart
        .configure_mesh()
        .x_desc("drive phase φ (degrees)")
        .y_desc("Δ z (d)")
        .label_style(super::font(18))
        .axis_desc_style(super::font(20))
        .draw()
        .map_err(text)?;
    let band = band(&finite, |q| (q.2, -q.2));
    chart
        .draw_series(std::iter::once(Polygon::new(
            band,
            palette::GREY.mix(0.25).filled(),
        )))
        .map_err(text)?
        .label("chaos: ± 2 × the combined error of the two means (seeds)")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 6), (x + 24, y + 6)],
                palette::GREY.mix(0.25).filled(),
            )
        });
    for sign in [1.0, -1.0] {
        let series = chart
            .draw_series(DashedLineSeries::new(
                [(0.0, sign * d.tolerance), (360.0, sign * d.tolerance)],
                10,
                6,
                BLACK.stroke_width(2),
            ))
            .map_err(text)?;
        if sign > 0.0 {
            series
                .label(format!(
                    "tolerance ± {:.3} d (2 % of the depth)",
                    d.tolerance
                ))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BLACK.stroke_width(2)));
        }
    }
    let colour = palette::SERIES[1];
    chart
        .draw_series(LineSeries::new(
            finite.iter().map(|q| (q.0, q.1)),
            colour.stroke_width(3),
        ))
        .map_err(text)?
        .label(d.label.clone())
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
    super::legend(&mut chart, SeriesLabelPosition::LowerLeft)
}
