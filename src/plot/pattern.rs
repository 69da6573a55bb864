//! Pictures of a DEM pattern: a height map (linear grey scale, heights above the plate)
//! and its structure factor (log colour scale over four decades, k = 0 at the centre).

use super::text;
use crate::imaging::Frame;
use plotters::prelude::*;

/// Pixel size of the figure.
pub const SIZE: (u32, u32) = (760, 700);

/// The colour bar beside a map: what a pixel value means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourBar<'a> {
    /// The bar's axis label (quantity and unit).
    pub label: &'a str,
    /// Physical value of a pixel value of 1 (grey maps; ignored for spectra, whose bar
    /// is log₁₀ of the value over the map's maximum).
    pub scale: f64,
}

/// Render `map` over a square of side `extent` (0..extent, or −extent/2..extent/2 when
/// `spectrum`) with its colour bar, as PNG bytes.
pub fn render_map(
    map: &Frame,
    extent: f64,
    labels: (&str, &str),
    title: &str,
    spectrum: bool,
    bar: &ColourBar,
) -> Result<Vec<u8>, super::PlotError> {
    raster(title, SIZE, |root| {
        let (left, right) = root.split_horizontally(SIZE.0 - 120);
        draw(left, map, extent, labels, title, spectrum)?;
        draw_bar(right, map, spectrum, bar)?;
        root.present().map_err(text)
    })
}

/// The colour bar: the grey ramp 0 … max in physical units, or the Viridis ramp over
/// the four decades below the maximum.
fn draw_bar<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    map: &Frame,
    spectrum: bool,
    bar: &ColourBar,
) -> crate::plot::Drawn {
    let max = map.pixels.iter().copied().fold(f64::MIN_POSITIVE, f64::max);
    if spectrum {
        super::colour_bar(&area, (-4.0, 0.0), "log₁₀ S/S_max", &super::viridis)
    } else {
        super::colour_bar(&area, (0.0, max * bar.scale), bar.label, &|a| {
            let g = (a * 255.0).round() as u8;
            RGBColor(g, g, g)
        })
    }
}

/// Draw into an in-memory bitmap of `size` and encode it as PNG (these figures have no
/// SVG twin: they are pictures of pixels).
fn raster(
    figure: &str,
    size: (u32, u32),
    paint: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> crate::plot::Drawn,
) -> Result<Vec<u8>, super::PlotError> {
    super::register_font();
    let fail = |e: super::DrawError| super::PlotError {
        figure: figure.into(),
        reason: e.0,
    };
    let mut rgb = vec![255u8; (size.0 * size.1 * 3) as usize];
    paint(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area()).map_err(fail)?;
    super::encode_png(&rgb, size).map_err(fail)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    map: &Frame,
    extent: f64,
    (xlabel, ylabel): (&str, &str),
    title: &str,
    spectrum: bool,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let (lo, hi) = if spectrum {
        (-extent / 2.0, extent / 2.0)
    } else {
        (0.0, extent)
    };
    let mut chart = super::chart_on(&root, title, 18)
        .margin(15)
        .x_label_area_size(super::px(50))
        .y_label_area_size(super::px(60))
        .build_cartesian_2d(lo..hi, lo..hi)
        .map_err(text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .set_all_tick_mark_size(super::px(6))
        .x_desc(xlabel)
        .y_desc(ylabel)
        .label_style(super::font(16))
        .axis_desc_style(super::font(18))
        .draw()
        .map_err(text)?;
    let (w, h) = (map.width, map.height);
    let (dx, dy) = ((hi - lo) / w as f64, (hi - lo) / h as f64);
    let max = map.pixels.iter().copied().fold(f64::MIN_POSITIVE, f64::max);
    let colour = |v: f64| -> RGBColor {
        if spectrum {
            super::viridis((v.max(max * 1e-30) / max).log10() / 4.0 + 1.0)
        } else {
            let g = (v / max * 255.0).round().clamp(0.0, 255.0) as u8;
            RGBColor(g, g, g)
        }
    };
    chart
        .draw_series((0..h).flat_map(|r| {
            (0..w).map(move |c| {
                let (x, y) = (lo + c as f64 * dx, lo + r as f64 * dy);
                Rectangle::new([(x, y), (x + dx, y + dy)], colour(map.at(r, c)).filled())
            })
        }))
        .map_err(text)?;
    Ok(())
}

/// λ/H against f*: measured points (filled: the softest k_n of each f*, open: stiffer)
/// and the curve λ/H = 1.0 + 1.1 f*^(−1.32).
pub fn wavelength_plot(points: &[(f64, f64, f64)]) -> Result<Vec<u8>, super::PlotError> {
    let title = "pattern wavelength: DEM against Umbanhowar et al.";
    raster("dem_wavelength.png", (800, 600), |root| {
        root.fill(&WHITE).map_err(text)?;
        let ymax = points.iter().map(|p| p.1).fold(13.5f64, f64::max) * 1.1;
        let mut chart = super::chart_on(&root, title, 20)
            .margin(15)
            .x_label_area_size(super::px(50))
            .y_label_area_size(super::px(60))
            .build_cartesian_2d(0.15f64..0.5, 0.0..ymax)
            .map_err(text)?;
        chart
            .configure_mesh()
            .x_desc("f* = f_d √(H/g)")
            .y_desc("λ / H")
            .label_style(super::font(16))
            .axis_desc_style(super::font(18))
            .draw()
            .map_err(text)?;
        chart
            .draw_series(LineSeries::new(
                (0..=100).map(|i| {
                    let f = 0.15 + 0.35 * i as f64 / 100.0;
                    (f, crate::dem::scene::wavelength_over_depth(f))
                }),
                super::palette::BLUE.stroke_width(2),
            ))
            .map_err(text)?
            .label("1.0 + 1.1 f*^(−1.32)")
            .legend(|(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], super::palette::BLUE.stroke_width(2))
            });
        let kmin = points.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
        chart
            .draw_series(points.iter().map(|&(f, l, k)| {
                let style = if k <= kmin {
                    BLACK.filled()
                } else {
                    BLACK.stroke_width(2)
                };
                Circle::new((f, l), 6, style)
            }))
            .map_err(text)?
            .label("DEM (open: stiffer contacts)")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(super::font(16))
            .draw()
            .map_err(text)?;
        root.present().map_err(text)
    })
}
