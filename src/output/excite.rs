//! The files of a forcing analysis ([`crate::jobs::excite()`]): growth.csv (every
//! mode by frequency), excite.json and summary.json ([`ExciteSummary`]) and, with a
//! stability chart, tongues.csv and tongues.png.

use super::{OutputError, Said};
use crate::excite::nearest_11t_index;
use crate::io::{self, num, Csv};
use crate::jobs::{Chart, ExciteRun};
use crate::lattice::Boundary;
use std::f64::consts::PI;
use std::path::Path;

pub use crate::jobs::excite::{ExciteSummary, NOTES, UNITS};

/// The files [`write()`] writes (tongues.* with a chart).
pub const FILES: &[&str] = &[
    "growth.csv",
    "excite.json",
    "summary.json",
    "tongues.csv",
    "tongues.png",
];

/// Write one lattice's forcing analysis (an [`ExciteRun`] of [`crate::jobs::excite()`],
/// of scene or variant `name`) and its stability chart, if computed, into `out`; says
/// its warnings, the chart's timing and the analysis's line.
pub fn write(name: &str, run: &ExciteRun, out: &Path) -> Result<Said, OutputError> {
    let a = &run.analysis;
    io::ensure_dir(out)?;
    growth_table(run).write(&out.join("growth.csv"))?;
    io::write_json(&out.join("excite.json"), &run.summary)?;
    io::write_json(&out.join("summary.json"), &run.summary)?;
    if let Some(chart) = &run.chart {
        let (grid, points) = (&chart.grid, chart.points.as_slice());
        chart_table(run, chart).write(&out.join("tongues.csv"))?;
        let title = format!(
            "{name}: growth rate of the fastest mode (γ = {} s⁻¹)",
            a.drive.gamma
        );
        let here = (a.drive.forcing.omega / (2.0 * PI), a.drive.forcing.depth);
        let fig = crate::plot::render(
            "tongues.png",
            crate::plot::tongues::SIZE,
            |r| crate::plot::tongues::draw(r, points, grid, &title, here),
            |r| crate::plot::tongues::draw(r, points, grid, &title, here),
        )?;
        // PNG only: as SVG the 40 000 cells of the heat map would be megabytes.
        io::write_atomic(&out.join("tongues.png"), &fig.png)?;
    }
    let s = &run.summary;
    Ok(Said {
        warnings: run.warnings.clone(),
        notes: run
            .chart
            .iter()
            .map(|c| {
                format!(
                    "chart: {} x {} points in {:.2} s",
                    c.grid.rate.steps, c.grid.depth.steps, c.seconds
                )
            })
            .collect(),
        lines: vec![format!(
            "{name}: dominant mode {:.4} Hz{} grows at {:.4} 1/s, responds at {:.4} Hz{}; threshold depth {}; predicted melting time {} -> {}",
            s.dominant_frequency_hz,
            mode_name(s),
            s.growth_rate,
            s.response_frequency_hz,
            match (s.dominant_11t_k_index, s.dominant_11t_growth_rate) {
                (Some(j), Some(g)) if s.dominant_branch != "11T" => {
                    format!("; the fastest (1,1)_T mode, j = {j}, {}", rate(g))
                }
                _ => String::new(),
            },
            s.threshold_depth.map_or("none below 1".into(), |h| format!("{h:.4}")),
            match (s.predicted_melting_time, &s.predicted_melting_note) {
                (Some(t), _) => format!("{t:.2} s"),
                (None, Some(why)) => format!("none ({why})"),
                (None, None) => "none".into(),
            },
            out.display()
        )],
    })
}

/// The dominant mode's branch and wavevector in words, e.g. " (T branch, q = (0.554,
/// 1.663) 1/a)", or " ((1,1)_T, j = 4)".
fn mode_name(s: &ExciteSummary) -> String {
    match (
        s.dominant_branch.as_str(),
        s.dominant_11t_k_index,
        s.dominant_wavevector,
    ) {
        ("11T", Some(j), _) => format!(" ((1,1)_T, j = {j})"),
        (b, _, Some(q)) => format!(" ({b} branch, q = ({:.3}, {:.3}) 1/a)", q[0], q[1]),
        _ => " (normal mode)".to_string(),
    }
}

/// A growth rate in words: "grows at 0.12 1/s" or "decays at 0.05 1/s".
fn rate(g: f64) -> String {
    if g > 0.0 {
        format!("grows at {g:.4} 1/s")
    } else {
        format!("decays at {:.4} 1/s", -g)
    }
}

/// growth.csv: every mode's Floquet result, by frequency, with its wavevector,
/// polarization and branch (what [`write()`] writes; the Python package's `growth`).
pub fn growth_table(run: &ExciteRun) -> Csv {
    let a = &run.analysis;
    let (modes, results) = (&a.modes, &a.results);
    let mut order: Vec<usize> = (0..modes.len()).collect();
    order.sort_by(|&x, &y| modes[x].omega.total_cmp(&modes[y].omega).then(x.cmp(&y)));
    let mut csv = Csv::new(&[
        "mode",
        "frequency_hz",
        "multiplier",
        "growth_rate",
        "response_frequency_hz",
        "unstable",
        "lindemann_weight",
        "k_index",
        "qx",
        "qy",
        "px",
        "py",
        "branch",
    ]);
    for (rank, &k) in order.iter().enumerate() {
        let (m, r) = (&modes[k], &results[k]);
        let j = m.k_index.map_or(String::new(), |j| j.to_string());
        // + 0.0 writes a signed zero as 0.
        let pair = |v: Option<[f64; 2]>| {
            v.map_or([String::new(), String::new()], |v| v.map(|x| num(x + 0.0)))
        };
        let (q, p) = (pair(m.q), pair(m.polarization));
        csv.row(&[
            &rank,
            &num(m.omega / (2.0 * PI)),
            &num(r.multiplier),
            &num(r.growth_rate),
            &num(r.response_hz),
            &r.unstable,
            &num(m.weight),
            &j,
            &q[0],
            &q[1],
            &p[0],
            &p[1],
            &m.branch().label(),
        ]);
    }
    csv
}

/// tongues.csv: the stability chart's points, six significant digits (what [`write()`]
/// writes).
pub fn chart_table(run: &ExciteRun, chart: &Chart) -> Csv {
    let a = &run.analysis;
    let points = chart.points.as_slice();
    let mut t = Csv::new(&[
        "rate_hz",
        "depth",
        "max_growth_rate",
        "dominant_k_index",
        "unstable_undamped",
        "dominant_frequency_hz",
    ]);
    for p in points {
        let j = if p.dominant_omega > 0.0 && a.lattice.boundary == Boundary::Periodic {
            nearest_11t_index(&a.lattice, p.dominant_omega).to_string()
        } else {
            String::new()
        };
        // Six significant digits: the chart's own accuracy (tr M to ~1e-5), and a
        // table a third the size of full precision.
        let (r, d, g) = (
            format!("{:.6}", p.rate_hz),
            format!("{:.5}", p.depth),
            format!("{:.5e}", p.max_growth_rate),
        );
        let f = format!("{:.6e}", p.dominant_omega / (2.0 * PI));
        t.row(&[&r, &d, &g, &j, &p.unstable_undamped, &f]);
    }
    t
}
