//! The files of a forcing analysis ([`crate::excite::analyse_scene`]): growth.csv (every
//! mode by frequency), excite.json and summary.json ([`ExciteSummary`]) and, with a
//! stability chart, tongues.csv and tongues.png.

use super::OutputError;
use crate::excite::{nearest_11t_index, ChartGrid, ChartPoint, SceneAnalysis, MELTING_LINDEMANN};
use crate::io::{self, num, Csv};
use crate::lattice::Boundary;
use std::f64::consts::PI;
use std::path::Path;

/// What the analysis says it is (excite.json's `notes`).
pub const NOTES: &str = "linear stability of the lattice (quartic ignored); growth_rate = ln(multiplier) f_mr; predicted_melting_time from the exact per-mode moments (see the excite module docs)";

/// excite.json (and summary.json). Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExciteSummary {
    /// Damping rate γ (s⁻¹).
    pub damping_rate: f64,
    /// Modulation depth h.
    pub depth: f64,
    /// (1,1)_T index j nearest the dominant mode's frequency (periodic lattices).
    #[serde(rename = "dominant_11T_k_index")]
    pub dominant_11t_k_index: Option<usize>,
    /// Frequency of the dominant mode (Hz).
    pub dominant_frequency_hz: f64,
    /// Its growth rate (s⁻¹).
    pub growth_rate: f64,
    /// What γ_M means.
    pub lindemann_definition: String,
    /// The melting line of γ_M.
    pub melting_lindemann: f64,
    /// Its Floquet multiplier |ρ|.
    pub multiplier: f64,
    /// What the analysis is.
    pub notes: String,
    /// Predicted melting time (s), null if never.
    pub predicted_melting_time: Option<f64>,
    /// Why there is no predicted melting time (null when there is one).
    pub predicted_melting_note: Option<String>,
    /// Modulation rate f_mr (Hz).
    pub rate_hz: f64,
    /// Frequency at which the dominant mode responds (Hz).
    pub response_frequency_hz: f64,
    /// The scene.
    pub scene: String,
    /// The thermal level the growth starts from.
    pub temperature: f64,
    /// Smallest depth at which a mode grows, null below 1.
    pub threshold_depth: Option<f64>,
    /// Modes that grow.
    pub unstable_modes: usize,
    /// Units of this record and of growth.csv / tongues.csv.
    pub units: String,
}

/// excite.json's `units`.
pub const UNITS: &str = "frequency_hz, response_frequency_hz, dominant_frequency_hz, rate_hz in Hz; growth_rate, max_growth_rate, damping_rate in 1/s; predicted_melting_time in s; temperature in m a^2 s^-2; multiplier, depth, lindemann_weight, melting_lindemann dimensionless";

impl ExciteSummary {
    /// The record of analysis `a` of scene `name`.
    pub fn new(name: &str, a: &SceneAnalysis) -> ExciteSummary {
        let (dm, dr) = (&a.modes[a.dominant], &a.results[a.dominant]);
        ExciteSummary {
            damping_rate: a.drive.gamma,
            depth: a.drive.forcing.depth,
            dominant_11t_k_index: (a.lattice.boundary == Boundary::Periodic)
                .then(|| nearest_11t_index(&a.lattice, dm.omega)),
            dominant_frequency_hz: dm.omega / (2.0 * PI),
            growth_rate: dr.growth_rate,
            lindemann_definition: crate::observe::LINDEMANN_DEFINITION.into(),
            melting_lindemann: MELTING_LINDEMANN,
            multiplier: dr.multiplier,
            notes: NOTES.into(),
            predicted_melting_time: a.melting,
            predicted_melting_note: a.melting_note.clone(),
            rate_hz: a.drive.forcing.omega / (2.0 * PI),
            response_frequency_hz: dr.response_hz,
            scene: name.into(),
            temperature: a.temperature,
            threshold_depth: a.threshold,
            unstable_modes: a.results.iter().filter(|r| r.unstable).count(),
            units: UNITS.into(),
        }
    }
}

/// The files [`write()`] writes (tongues.* with a chart).
pub const FILES: &[&str] = &[
    "growth.csv",
    "excite.json",
    "summary.json",
    "tongues.csv",
    "tongues.png",
];

/// Write analysis `a` of scene `name` (and its stability chart, if computed) into `out`.
pub fn write(
    name: &str,
    a: &SceneAnalysis,
    chart: Option<(&ChartGrid, &[ChartPoint])>,
    out: &Path,
) -> Result<ExciteSummary, OutputError> {
    let (modes, results) = (&a.modes, &a.results);
    io::ensure_dir(out)?;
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
    ]);
    for (rank, &k) in order.iter().enumerate() {
        let (m, r) = (&modes[k], &results[k]);
        let j = m.k_index.map_or(String::new(), |j| j.to_string());
        csv.row(&[
            &rank,
            &num(m.omega / (2.0 * PI)),
            &num(r.multiplier),
            &num(r.growth_rate),
            &num(r.response_hz),
            &r.unstable,
            &num(m.weight),
            &j,
        ]);
    }
    csv.write(&out.join("growth.csv"))?;
    let summary = ExciteSummary::new(name, a);
    io::write_json(&out.join("excite.json"), &summary)?;
    io::write_json(&out.join("summary.json"), &summary)?;
    if let Some((grid, points)) = chart {
        let mut t = Csv::new(&[
            "rate_hz",
            "depth",
            "max_growth_rate",
            "dominant_k_index",
            "unstable_undamped",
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
            t.row(&[&r, &d, &g, &j, &p.unstable_undamped]);
        }
        t.write(&out.join("tongues.csv"))?;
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
    Ok(summary)
}
