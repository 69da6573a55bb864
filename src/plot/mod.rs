//! Figures, rendered by plotters with the DejaVu Sans font shipped in this crate (no
//! system fontconfig), to PNG (encoded in memory) and SVG.
//!
//! Each figure is one function generic over the plotters backend, so PNG and SVG are
//! drawn by the same code; [`render`] runs it for both and returns the bytes, which the
//! caller writes atomically.

pub mod agreement;
pub mod convergence;
pub mod dispersion;
pub mod fit;
pub mod fm_check;
pub mod lindemann;
pub mod pattern;
pub mod prediction;
pub mod roundtrip;
pub mod spectrum;
pub mod structure;
pub mod tongues;
pub mod tradeoff;

use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

/// The font file drawn into every figure (Bitstream Vera license, see fonts/).
static FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Font family name used by the figures.
pub const FAMILY: &str = "sans-serif";

/// The scale of every figure's type and of the label areas that hold it, as bits of an
/// f64 (1 by default).
static FONT_SCALE: std::sync::atomic::AtomicU64 =
    std::sync::atomic::AtomicU64::new(0x3ff0_0000_0000_0000);

/// Scale every figure's type (and the label areas) by `scale` from now on, e.g. 2.5 for a
/// figure printed at one column's width (3.4 in), where the default 18 px labels of a
/// 1000 px figure come out near 4 pt. Values outside 0.25..=8 are clamped.
pub fn set_font_scale(scale: f64) {
    let s = if scale.is_finite() {
        scale.clamp(0.25, 8.0)
    } else {
        1.0
    };
    FONT_SCALE.store(s.to_bits(), std::sync::atomic::Ordering::Relaxed);
}

/// The current type scale ([`set_font_scale`]).
pub fn font_scale() -> f64 {
    f64::from_bits(FONT_SCALE.load(std::sync::atomic::Ordering::Relaxed))
}

/// The house font at `size` px, times the type scale.
pub fn font(size: u32) -> (&'static str, f64) {
    (FAMILY, size as f64 * font_scale())
}

/// A label area of `size` px at the default type, scaled with it.
pub fn px(size: u32) -> u32 {
    (size as f64 * font_scale()).round() as u32
}

/// The house font at `size` px times the type scale, shrunk if need be so that `text`
/// fits in `width` px (95 % of it): a title never runs off its figure.
pub fn fitting(text: &str, size: u32, width: u32) -> (&'static str, f64) {
    register_font();
    let (family, px) = font(size);
    let room = 0.95 * width as f64;
    match FontDesc::new(FontFamily::Name(family), px, FontStyle::Normal).box_size(text) {
        Ok((w, _)) if w as f64 > room && w > 0 => (family, px * room / w as f64),
        _ => (family, px),
    }
}

/// A chart builder on `area` with `caption` at `size` px (scaled, and fitted to the
/// area's width by [`fitting`]).
pub fn chart_on<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: impl AsRef<str>,
    size: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let caption = caption.as_ref();
    let mut builder = ChartBuilder::on(area);
    builder.caption(caption, fitting(caption, size, area.dim_in_pixel().0));
    builder
}

/// Register the shipped font with plotters (idempotent).
pub fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in and known to parse; a failure would leave text
        // undrawn, not crash, so the result is ignored.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// A figure could not be drawn.
#[derive(Debug, Clone, thiserror::Error)]
#[error("cannot draw {figure}: {reason}")]
pub struct PlotError {
    /// Which figure.
    pub figure: String,
    /// What went wrong.
    pub reason: String,
}

/// Why a figure could not be drawn: the drawing library's (or the PNG encoder's) own
/// message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(pub String);

/// What a drawing function returns.
pub type Drawn = Result<(), DrawError>;

/// A rendered figure: PNG bytes and SVG text.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// PNG file contents.
    pub png: Vec<u8>,
    /// SVG file contents.
    pub svg: String,
}

/// Draw `draw` into a `size` pixel PNG and SVG.
pub fn render<F, G>(
    figure: &str,
    size: (u32, u32),
    draw_png: F,
    draw_svg: G,
) -> Result<Rendered, PlotError>
where
    F: FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> crate::plot::Drawn + Send,
    G: FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> crate::plot::Drawn + Send,
{
    register_font();
    let fail = |e: DrawError| PlotError {
        figure: figure.into(),
        reason: e.0,
    };
    // The two renderings are independent: the pixels (drawn and encoded) beside the SVG.
    let (png, svg) = rayon::join(
        || {
            let mut rgb = vec![255u8; (size.0 * size.1 * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                draw_png(root)?;
            }
            encode_png(&rgb, size)
        },
        || {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                draw_svg(root)?;
            }
            Ok::<String, DrawError>(svg)
        },
    );
    Ok(Rendered {
        png: png.map_err(fail)?,
        svg: svg.map_err(fail)?,
    })
}

/// Encode 8-bit RGB pixels as PNG.
pub fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, DrawError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Default);
        enc.set_filter(png::FilterType::Paeth);
        let mut writer = enc.write_header().map_err(text)?;
        writer.write_image_data(rgb).map_err(text)?;
    }
    Ok(out)
}

/// Any plotters (or PNG) error as a [`DrawError`] (its own message, not its Rust form).
pub fn text<E: std::fmt::Display>(e: E) -> DrawError {
    DrawError(e.to_string())
}

/// Colours used for branches and data, chosen to be distinguishable in grey scale too.
pub mod palette {
    use plotters::style::RGBColor;
    /// Longitudinal branch / fitted curves.
    pub const BLUE: RGBColor = RGBColor(31, 90, 180);
    /// Transverse branch / data.
    pub const RED: RGBColor = RGBColor(200, 50, 40);
    /// Guides (zone edges).
    pub const GREY: RGBColor = RGBColor(120, 120, 120);
    /// Colours for several series, in order (13 before one repeats: the melting study's
    /// figures draw a dozen runs).
    pub const SERIES: [RGBColor; 13] = [
        BLUE,
        RED,
        RGBColor(40, 150, 60),
        RGBColor(150, 80, 170),
        RGBColor(220, 140, 20),
        RGBColor(0, 0, 0),
        GREY,
        RGBColor(0, 150, 160),
        RGBColor(140, 90, 40),
        RGBColor(230, 90, 160),
        RGBColor(130, 140, 0),
        RGBColor(110, 170, 230),
        RGBColor(120, 0, 40),
    ];
}

/// The Viridis colour of l = 0…1 (clamped; a non-finite l is drawn as 0), the house
/// heat-map scale.
pub fn viridis(l: f64) -> RGBColor {
    let l = if l.is_finite() {
        l.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = plotters::style::colors::colormaps::ViridisRGB::get_color(l);
    RGBColor(c.0, c.1, c.2)
}

/// A vertical colour bar in `area`: `colour(l)` for l = 0…1 painted over the axis
/// range lo…hi, labelled `label` (the quantity and its unit or scale).
pub fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (lo, hi): (f64, f64),
    label: &str,
    colour: &dyn Fn(f64) -> RGBColor,
) -> crate::plot::Drawn {
    let mut chart = ChartBuilder::on(area)
        .margin_top(45)
        .margin_bottom(65)
        .margin_right(10)
        .y_label_area_size(px(70))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        // A visible tick beside each value: the default 1–2 px mark read as a full stop
        // after the number ("1.4.").
        .set_all_tick_mark_size(px(6))
        .y_desc(label)
        .label_style(font(14))
        .axis_desc_style(font(16))
        .draw()
        .map_err(text)?;
    let steps = 128;
    chart
        .draw_series((0..steps).map(|i| {
            let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
                colour(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(text)?;
    Ok(())
}

/// Draw the legend box of a chart at `position`, in the house style.
pub fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> crate::plot::Drawn
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(font(18))
        .draw()
        .map_err(text)
}
