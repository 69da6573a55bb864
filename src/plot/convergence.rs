//! The DEM's bulk against the contact stiffness (results/dem_convergence/): three panels
//! over k_n (m g/d, log axis) — the horizontal, vertical and rotational kinetic energy per
//! grain as a fraction of the reference run's (the stiffest at the default step), the
//! take-off and landing phases less the reference's (degrees of the drive), and the largest grain–grain
//! overlap (d, log axis) against the collision's k_n^(−1/2). Error bars are one standard
//! error of the period means. Filled: Bizon's e(v) at the default step; open squares:
//! one e for every collision; crosses: a finer step.

use super::{palette, text};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size.
pub const SIZE: (u32, u32) = (1500, 520);

/// How a point was run, which sets its marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Bizon's e(v) at the default step t_c/8.
    Bizon,
    /// One restitution for every collision.
    Constant,
    /// Bizon's e(v) at a finer step.
    FinerStep,
}

/// One run: its k_n and its observables as (mean, standard error).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// How it was run.
    pub kind: Kind,
    /// Contact stiffness k_n (m g/d).
    pub stiffness: f64,
    /// Horizontal, vertical and rotational kinetic energy per grain over the reference's.
    pub energies: [(f64, f64); 3],
    /// Take-off and landing phase (degrees) less the reference's.
    pub phases: [(f64, f64); 2],
    /// Largest grain–grain overlap (d).
    pub overlap: (f64, f64),
}

/// Draw the three panels; `reference_phases` are the reference's take-off and landing
/// phases (degrees), named in the legend.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    points: &[Point],
    reference_phases: [f64; 2],
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let root = root
        .titled(title, super::fitting(title, 22, root.dim_in_pixel().0))
        .map_err(text)?;
    let panels = root.split_evenly((1, 3));
    let (kmin, kmax) = points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.stiffness), b.max(p.stiffness))
    });
    let (kmin, kmax) = if kmin < kmax {
        (kmin / 2.0, kmax * 2.0)
    } else {
        (1e3, 1e7)
    };
    let spread = |sel: &dyn Fn(&Point) -> Vec<(f64, f64)>| {
        points
            .iter()
            .flat_map(sel)
            .filter(|v| v.0.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (m, e)| {
                (a.min(m - e), b.max(m + e))
            })
    };
    // Panel 1: the energies over the reference's.
    let (lo, hi) = spread(&|p: &Point| p.energies.to_vec());
    let pad = 0.05 * (hi - lo).max(0.1);
    let mut chart = panel(&panels[0])
        .build_cartesian_2d((kmin..kmax).log_scale(), (lo - pad)..(hi + pad))
        .map_err(text)?;
    mesh(&mut chart, "kinetic energy per grain / reference's")?;
    let names = ["horizontal", "vertical", "rotational"];
    for (c, name) in names.iter().enumerate() {
        let colour = palette::SERIES[c];
        let series = points
            .iter()
            .map(|p| (p.kind, p.stiffness, p.energies[c]))
            .collect::<Vec<_>>();
        draw_points(&mut chart, &series, colour, name)?;
    }
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    // Panel 2: the phases.
    let (lo, hi) = spread(&|p: &Point| p.phases.to_vec());
    let pad = 0.05 * (hi - lo).max(1.0);
    let mut chart = panel(&panels[1])
        .build_cartesian_2d((kmin..kmax).log_scale(), (lo - pad)..(hi + pad))
        .map_err(text)?;
    mesh(
        &mut chart,
        "phase less the reference's (degrees of the drive)",
    )?;
    let names = [
        format!("take-off (reference {:.1}°)", reference_phases[0]),
        format!("landing (reference {:.1}°)", reference_phases[1]),
    ];
    for (c, name) in names.iter().enumerate() {
        let series = points
            .iter()
            .map(|p| (p.kind, p.stiffness, p.phases[c]))
            .collect::<Vec<_>>();
        draw_points(&mut chart, &series, palette::SERIES[c + 3], name)?;
    }
    super::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    // Panel 3: the overlaps against k_n^(−1/2) through the softest Bizon point.
    let (lo, hi) = spread(&|p: &Point| vec![p.overlap]);
    let (lo, hi) = if lo > 0.0 && lo < hi {
        (lo / 2.0, hi * 2.0)
    } else {
        (1e-3, 1.0)
    };
    let mut chart = panel(&panels[2])
        .build_cartesian_2d((kmin..kmax).log_scale(), (lo..hi).log_scale())
        .map_err(text)?;
    mesh(&mut chart, "largest grain–grain overlap (d)")?;
    if let Some(soft) = points
        .iter()
        .filter(|p| p.kind == Kind::Bizon)
        .min_by(|a, b| a.stiffness.total_cmp(&b.stiffness))
    {
        let law = |k: f64| soft.overlap.0 * (soft.stiffness / k).sqrt();
        chart
            .draw_series(LineSeries::new(
                (0..=40).map(|i| {
                    let k = kmin * (kmax / kmin).powf(i as f64 / 40.0);
                    (k, law(k))
                }),
                palette::GREY.stroke_width(2),
            ))
            .map_err(text)?
            .label("∝ k_n^(−1/2) (v √(m/k_n))")
            .legend(|(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], palette::GREY.stroke_width(2))
            });
    }
    let series = points
        .iter()
        .map(|p| (p.kind, p.stiffness, p.overlap))
        .collect::<Vec<_>>();
    draw_points(&mut chart, &series, palette::SERIES[5], "overlap")?;
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

/// A panel's chart builder: margins and label room shared by the three.
fn panel<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(15)
        .x_label_area_size(super::px(50))
        .y_label_area_size(super::px(70));
    b
}

/// A panel's axes: k_n on a log axis (labels as 1e4), `y_desc` up, no minor lines.
fn mesh<DB, X, Y>(chart: &mut Chart<'_, '_, DB, X, Y>, y_desc: &str) -> crate::plot::Drawn
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc("contact stiffness k_n (m g/d)")
        .y_desc(y_desc)
        .light_line_style(TRANSPARENT)
        .x_label_formatter(&|k| format!("{k:.0e}"))
        .label_style(super::font(15))
        .axis_desc_style(super::font(17))
        .draw()
        .map_err(text)
}

type Chart<'a, 'b, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// Points with one-standard-error bars, the marker by kind (a filled circle, an open
/// square, a cross); the first series carries `name` into the legend.
fn draw_points<DB, X, Y>(
    chart: &mut Chart<'_, '_, DB, X, Y>,
    series: &[(Kind, f64, (f64, f64))],
    colour: RGBColor,
    name: &str,
) -> crate::plot::Drawn
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let finite: Vec<_> = series.iter().filter(|s| s.2 .0.is_finite()).collect();
    chart
        .draw_series(finite.iter().map(|&&(_, k, (m, e))| {
            PathElement::new([(k, m - e), (k, m + e)], colour.stroke_width(2))
        }))
        .map_err(text)?;
    let of = |kind: Kind| {
        finite
            .iter()
            .filter(move |s| s.0 == kind)
            .map(|s| (s.1, s.2 .0))
    };
    chart
        .draw_series(of(Kind::Bizon).map(|c| Circle::new(c, 6, colour.filled())))
        .map_err(text)?
        .label(name.to_string())
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
    chart
        .draw_series(of(Kind::Constant).map(|c| {
            EmptyElement::at(c) + Rectangle::new([(-6, -6), (6, 6)], colour.stroke_width(2))
        }))
        .map_err(text)?;
    chart
        .draw_series(of(Kind::FinerStep).map(|c| Cross::new(c, 7, colour.stroke_width(2))))
        .map_err(text)?;
    Ok(())
}
