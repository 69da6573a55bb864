//! Spectral pictures: the image power map |Ĩ(k_x, k_y, f)| at one frequency (the paper's
//! Fig. 2(b)(c): Bragg peaks and (1,1)_T sidebands), and the (k, f) power of the
//! (1,1)_T modes as a heat map with the fitted dispersion on top.

use super::{palette, text};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel size of a power map.
pub const MAP_SIZE: (u32, u32) = (760, 700);
/// Pixel size of the (k, f) heat map.
pub const KF_SIZE: (u32, u32) = (1000, 700);

use super::viridis as heat;

/// Width (px) of the colour bar beside a map.
const BAR: u32 = 120;

/// A power map: `values[i][j]` at k = (`kx[j]`, `ky[i]`) in units of 2π/a, log colour scale
/// over `decades`; `bragg` marks the Bragg peaks.
pub fn draw_map<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    kx: &[f64],
    ky: &[f64],
    values: &[Vec<f64>],
    bragg: &[(f64, f64)],
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let decades = 3.0;
    let (w, _) = root.dim_in_pixel();
    let (root, bar) = root.split_horizontally(w.saturating_sub(BAR));
    super::colour_bar(&bar, (-decades, 0.0), "log₁₀ |Ĩ|/|Ĩ|_max", &heat)?;
    let (x0, x1) = (
        kx.first().copied().unwrap_or(-1.0),
        kx.last().copied().unwrap_or(1.0),
    );
    let (y0, y1) = (
        ky.first().copied().unwrap_or(-1.0),
        ky.last().copied().unwrap_or(1.0),
    );
    let dx = (x1 - x0) / (kx.len().max(2) - 1) as f64;
    let dy = (y1 - y0) / (ky.len().max(2) - 1) as f64;
    let max = values
        .iter()
        .flatten()
        .copied()
        .fold(f64::MIN_POSITIVE, f64::max);
    let mut chart = super::chart_on(&root, title, 20)
        .margin(15)
        .x_label_area_size(super::px(50))
        .y_label_area_size(super::px(60))
        .build_cartesian_2d(x0 - dx / 2.0..x1 + dx / 2.0, y0 - dy / 2.0..y1 + dy / 2.0)
        .map_err(text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("k_x a / 2π")
        .y_desc("k_y a / 2π")
        .label_style(super::font(16))
        .axis_desc_style(super::font(18))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(values.iter().enumerate().flat_map(|(i, row)| {
            row.iter().enumerate().map(move |(j, &v)| {
                let l = ((v.max(max * 1e-30) / max).log10() / decades + 1.0).clamp(0.0, 1.0);
                Rectangle::new(
                    [
                        (kx[j] - dx / 2.0, ky[i] - dy / 2.0),
                        (kx[j] + dx / 2.0, ky[i] + dy / 2.0),
                    ],
                    heat(l).filled(),
                )
            })
        }))
        .map_err(text)?;
    chart
        .draw_series(
            bragg
                .iter()
                .map(|&p| Circle::new(p, 7, WHITE.stroke_width(2))),
        )
        .map_err(text)?
        .label("Bragg peaks of the square lattice")
        .legend(|(x, y)| Circle::new((x + 12, y), 6, BLACK.stroke_width(2)));
    super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(text)
}

/// The (k, f) power: `power[j][m]` for k index j = 0..=n/2 and frequency `f[m]` (Hz), log
/// colours over three decades per k column; `f_bz` = (f_BZ, its source: "fitted" or "the
/// scene's") overlays f_BZ |sin(π j/n)|, labelled with the source.
pub fn draw_kf<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    n: usize,
    freqs: &[f64],
    power: &[Vec<f64>],
    f_bz: Option<(f64, &str)>,
    title: &str,
) -> crate::plot::Drawn {
    root.fill(&WHITE).map_err(text)?;
    let (w, _) = root.dim_in_pixel();
    let (root, bar) = root.split_horizontally(w.saturating_sub(BAR));
    super::colour_bar(&bar, (-3.0, 0.0), "log₁₀ P/P_max (per k)", &heat)?;
    let df = if freqs.len() > 1 {
        freqs[1] - freqs[0]
    } else {
        1.0
    };
    let nyquist = freqs.last().copied().unwrap_or(1.0);
    let fmax = f_bz.map_or(nyquist, |(f, _)| (1.5 * f).min(nyquist));
    // Each k column is scaled to its own maximum (thermal power falls as 1/ω², which
    // would hide the high-k modes); j = 0 (uniform translation) is left out.
    let col_max: Vec<f64> = power
        .iter()
        .map(|row| row.iter().copied().fold(f64::MIN_POSITIVE, f64::max))
        .collect();
    let edge = n as f64 / 2.0;
    let mut chart = super::chart_on(&root, title, 20)
        .margin(15)
        .x_label_area_size(super::px(50))
        .y_label_area_size(super::px(70))
        .build_cartesian_2d(-0.5..edge + 0.5, 0.0..fmax)
        .map_err(text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("k  (units of 4π/(√2 a n), n sites per side)")
        .y_desc("frequency f (Hz)")
        .label_style(super::font(16))
        .axis_desc_style(super::font(18))
        .draw()
        .map_err(text)?;
    chart
        .draw_series(power.iter().enumerate().skip(1).flat_map(|(j, row)| {
            let max = col_max[j];
            row.iter()
                .enumerate()
                .filter(move |(m, _)| freqs[*m] <= fmax)
                .map(move |(m, &v)| {
                    let l = ((v.max(max * 1e-30) / max).log10() / 3.0 + 1.0).clamp(0.0, 1.0);
                    Rectangle::new(
                        [
                            (j as f64 - 0.5, freqs[m] - df / 2.0),
                            (j as f64 + 0.5, freqs[m] + df / 2.0),
                        ],
                        heat(l).filled(),
                    )
                })
        }))
        .map_err(text)?;
    if let Some((f_bz, source)) = f_bz {
        let curve: Vec<(f64, f64)> = (0..=200)
            .map(|i| {
                let j = edge * i as f64 / 200.0;
                (j, f_bz * (std::f64::consts::PI * j / n as f64).sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(curve, palette::RED.stroke_width(2)))
            .map_err(text)?
            .label(format!(
                "{source} f_BZ |sin(k a/(2√2))|, f_BZ = {f_bz:.4} Hz"
            ))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], palette::RED.stroke_width(2)));
        super::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    }
    root.present().map_err(text)
}
