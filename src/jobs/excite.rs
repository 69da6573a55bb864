//! The excite job: which normal mode a scene's `[forcing]` pumps, how fast, from which
//! depth, when γ_M reaches the melting line — and, on request, the stability chart over
//! (f_mr, h) (`granlat excite [--chart]`).

use super::{each, JobError};
use crate::excite::{
    self, ChartGrid, ChartPoint, Drive, NoMelting, SceneAnalysis, MAX_PERIOD_RATIO,
    MELTING_LINDEMANN,
};
use crate::lattice::{DisplacementField, Lattice};
use crate::scene::Scene;
use std::f64::consts::PI;

/// What the analysis says it is (excite.json's `notes`).
pub const NOTES: &str = "linear stability of the lattice (quartic ignored); growth_rate = ln(multiplier) f_mr; predicted_melting_time from the exact per-mode moments (see the excite module docs)";

/// excite.json's `units`.
pub const UNITS: &str = "frequency_hz, response_frequency_hz, dominant_frequency_hz, dominant_11T_frequency_hz, rate_hz in Hz; growth_rate, max_growth_rate, dominant_11T_growth_rate, damping_rate in 1/s; qx, qy, dominant_wavevector in 1/(length unit of lattice.spacing); px, py, dominant_polarization unit vectors; predicted_melting_time in s; temperature in m a^2 s^-2; multiplier, depth, lindemann_weight, melting_lindemann dimensionless";

/// The grid of a stability chart as a caller asks for it: the modulation rates f_mr
/// (Hz) from `rate_min` to `rate_max` in `rate_steps` columns (by default 0.1 to 2.4
/// times the highest mode frequency f_max, which spans the principal tongues 2 f/n of
/// every mode), the depths h from 0 to `depth_max` in `depth_steps` rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartRequest {
    /// Lowest f_mr (Hz); None: 0.1 f_max.
    pub rate_min: Option<f64>,
    /// Highest f_mr (Hz); None: 2.4 f_max.
    pub rate_max: Option<f64>,
    /// Columns, at least 2.
    pub rate_steps: usize,
    /// Largest depth h, in (0, 1].
    pub depth_max: f64,
    /// Rows, at least 2.
    pub depth_steps: usize,
}

impl Default for ChartRequest {
    /// 200 x 200 points, f_mr from 0.1 to 2.4 f_max, h from 0 to 1 (the command line's).
    fn default() -> ChartRequest {
        ChartRequest {
            rate_min: None,
            rate_max: None,
            rate_steps: 200,
            depth_max: 1.0,
            depth_steps: 200,
        }
    }
}

impl ChartRequest {
    /// The grid for a lattice whose highest mode is `f_max` (Hz), checked: refused in
    /// one line (naming the command line's option) when the range is empty or so slow
    /// that the highest mode is more than [`MAX_PERIOD_RATIO`] times faster.
    pub fn grid(&self, f_max: f64) -> Result<ChartGrid, JobError> {
        let grid = ChartGrid {
            rate: excite::Axis {
                lo: self.rate_min.unwrap_or(0.1 * f_max),
                hi: self.rate_max.unwrap_or(2.4 * f_max),
                steps: self.rate_steps,
            },
            depth: excite::Axis {
                lo: 0.0,
                hi: self.depth_max,
                steps: self.depth_steps,
            },
        };
        let (lo, hi) = (grid.rate.lo, grid.rate.hi);
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err(JobError::ChartRates { lo, hi });
        }
        if f_max / lo > MAX_PERIOD_RATIO {
            return Err(JobError::ChartTooSlow {
                lo,
                f_max_hz: f_max,
            });
        }
        if !(self.depth_max > 0.0 && self.depth_max <= 1.0) {
            return Err(JobError::ChartDepth(self.depth_max));
        }
        if self.depth_steps < 2 || self.rate_steps < 2 {
            return Err(JobError::ChartPoints {
                rates: self.rate_steps,
                depths: self.depth_steps,
            });
        }
        Ok(grid)
    }
}

/// A stability chart: its grid and its points (depth outer, rate inner).
#[derive(Debug, Clone)]
pub struct Chart {
    /// The grid.
    pub grid: ChartGrid,
    /// Every point's largest growth rate and dominant mode.
    pub points: Vec<ChartPoint>,
    /// Wall time of the evaluation (s).
    pub seconds: f64,
}

/// One lattice's forcing analysed.
#[derive(Debug, Clone)]
pub struct ExciteRun {
    /// The run's label (the scene's name, or the sweep variant's label).
    pub label: String,
    /// The variant's folder name (None: the scene itself).
    pub slug: Option<String>,
    /// Every mode's Floquet result, the dominant mode, threshold and melting time.
    pub analysis: SceneAnalysis,
    /// The record of the analysis (excite.json, summary.json).
    pub summary: ExciteSummary,
    /// The stability chart, if asked for.
    pub chart: Option<Chart>,
    /// What the caller must be told (e.g. a quartic coupling the analysis ignores).
    pub warnings: Vec<String>,
}

/// excite.json (and summary.json). Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExciteSummary {
    /// Damping rate γ (s⁻¹).
    pub damping_rate: f64,
    /// Modulation depth h.
    pub depth: f64,
    /// Frequency of the fastest-growing (1,1)_T mode (Hz; periodic lattices, else null).
    #[serde(rename = "dominant_11T_frequency_hz")]
    pub dominant_11t_frequency_hz: Option<f64>,
    /// Its growth rate (s⁻¹; negative when it decays).
    #[serde(rename = "dominant_11T_growth_rate")]
    pub dominant_11t_growth_rate: Option<f64>,
    /// Its index j (k_j = j 4π/(√2 a n)).
    #[serde(rename = "dominant_11T_k_index")]
    pub dominant_11t_k_index: Option<usize>,
    /// The dominant mode's branch: `11T`, `L`, `T` (by its polarization against its
    /// wavevector) or `normal` (a fixed or free lattice's mode).
    pub dominant_branch: String,
    /// Frequency of the dominant mode: the fastest-growing one, on any branch (Hz).
    pub dominant_frequency_hz: f64,
    /// Its unit polarization (px, py) (periodic lattices, else null).
    pub dominant_polarization: Option<[f64; 2]>,
    /// Its wavevector (qx, qy) in the first zone, 1/(length unit of the spacing)
    /// (periodic lattices, else null).
    pub dominant_wavevector: Option<[f64; 2]>,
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

impl ExciteSummary {
    /// The record of analysis `a` of scene `name`.
    pub fn new(name: &str, a: &SceneAnalysis) -> ExciteSummary {
        let (dm, dr) = (&a.modes[a.dominant], &a.results[a.dominant]);
        let d11 = a.dominant_11t;
        ExciteSummary {
            damping_rate: a.drive.gamma,
            depth: a.drive.forcing.depth,
            dominant_11t_frequency_hz: d11.map(|k| a.modes[k].omega / (2.0 * PI)),
            dominant_11t_growth_rate: d11.map(|k| a.results[k].growth_rate),
            dominant_11t_k_index: d11.and_then(|k| a.modes[k].k_index),
            dominant_branch: dm.branch().label().to_string(),
            dominant_frequency_hz: dm.omega / (2.0 * PI),
            dominant_polarization: dm.polarization,
            dominant_wavevector: dm.q,
            growth_rate: dr.growth_rate,
            lindemann_definition: crate::observe::LINDEMANN_DEFINITION.into(),
            melting_lindemann: MELTING_LINDEMANN,
            multiplier: dr.multiplier,
            notes: NOTES.into(),
            predicted_melting_time: a.melting,
            predicted_melting_note: a.no_melting.map(|w| no_melting_note(w).to_string()),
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

/// Why there is no predicted melting time, in words (with the scene keys that would
/// give one).
pub fn no_melting_note(why: NoMelting) -> &'static str {
    match why {
        NoMelting::NoModeGrows => "no mode grows at this forcing: γ_M stays at its initial level",
        NoMelting::NothingToGrow => "a mode grows, but from nothing: the scene has no temperature and no initial mode amplitude; give [bath] temperature (or [initial] thermal = true with a bath) or [initial] mode_k_index and mode_amplitude",
        NoMelting::BeyondHorizon => "γ_M does not reach 0.1 within 2^40 forcing periods",
    }
}

/// The drive of a scene's `[forcing]` (rate and depth) and `[damping]`.
pub fn drive(scene: &Scene) -> Result<Drive, JobError> {
    let f = scene.forcing.as_ref().ok_or(JobError::NoForcing)?;
    Ok(Drive {
        forcing: f.forcing(),
        gamma: scene.damping.rate,
    })
}

/// Analyse the forcing of one lattice's `scene` (linear stability: the quartic term is
/// ignored); a modulation so slow that the highest mode is more than
/// [`MAX_PERIOD_RATIO`] times faster is refused before it runs for hours.
pub fn analyse(scene: &Scene) -> Result<SceneAnalysis, JobError> {
    let drive = drive(scene)?;
    let lattice = Lattice::from_scene(scene);
    // One modulation period is integrated in steps of the fastest mode: the cost grows
    // as f_max / f_mr.
    let f_max = crate::dynamics::max_bloch_omega(&lattice) / (2.0 * PI);
    let f_mr = drive.forcing.omega / (2.0 * PI);
    if f_max / f_mr > MAX_PERIOD_RATIO {
        return Err(JobError::SlowModulation {
            rate_hz: f_mr,
            f_max_hz: f_max,
        });
    }
    let u0 = scene
        .initial
        .as_ref()
        .and_then(|i| match (i.mode_k_index, i.mode_amplitude) {
            (Some(j), Some(a)) => Some(DisplacementField::mode_11t(&lattice, j, a).u),
            _ => None,
        });
    let temperature = match scene.initial_temperature() {
        t if t > 0.0 => t,
        _ => scene.bath.as_ref().map_or(0.0, |b| b.temperature),
    };
    let bath = scene.bath.is_some();
    Ok(excite::analyse(
        lattice,
        drive,
        u0.as_deref(),
        temperature,
        bath,
    )?)
}

/// The excite job: every lattice of `scene` (with a `[sweep]`, each variant) analysed,
/// and with `chart` its stability chart on that grid. All lattices are analysed before
/// any is returned; a chart's range is checked before its evaluation.
///
/// ```
/// use granlat::jobs::{self, ChartRequest};
/// use granlat::scene::Scene;
///
/// let scene = Scene::from_toml_str(
///     "name = \"fm\"\n[lattice]\nsize = 8\nboundary = \"periodic\"\n\
///      [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.37\n[damping]\nrate = 0.05\n\
///      [forcing]\nrate_hz = 2.8284271247\ndepth = 0.2\n",
///     "fm.toml",
/// )?;
/// let small = ChartRequest { rate_steps: 20, depth_steps: 10, ..ChartRequest::default() };
/// let run = jobs::excite(&scene, Some(&small))?.remove(0);
/// // Parametric resonance: the dominant mode responds at half the modulation rate.
/// assert!((run.summary.response_frequency_hz - 2.8284271247 / 2.0).abs() < 1e-6);
/// let chart = run.chart.expect("asked for");
/// assert_eq!(chart.points.len(), 20 * 10);
/// // A chart range that cannot be: refused before any work, naming the option.
/// let bad = ChartRequest { rate_min: Some(5.0), rate_max: Some(1.0), ..small };
/// assert!(jobs::excite(&scene, Some(&bad)).unwrap_err().to_string().contains("rate_min"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn excite(scene: &Scene, chart: Option<&ChartRequest>) -> Result<Vec<ExciteRun>, JobError> {
    each(scene)
        .into_iter()
        .map(|e| {
            let mut warnings = Vec::new();
            if e.scene.coupling.quartic != 0.0 {
                warnings.push("coupling.quartic is ignored: the Floquet analysis is the linear stability of the lattice".to_string());
            }
            let a = analyse(e.scene)?;
            let chart = match chart {
                Some(request) => {
                    let grid = request.grid(a.f_max())?;
                    let start = std::time::Instant::now();
                    let points = excite::chart(&a.modes, a.drive.gamma, &grid);
                    Some(Chart {
                        grid,
                        points,
                        seconds: start.elapsed().as_secs_f64(),
                    })
                }
                None => None,
            };
            Ok(ExciteRun {
                label: e.label.to_string(),
                slug: e.slug.map(str::to_string),
                summary: ExciteSummary::new(&e.scene.name, &a),
                analysis: a,
                chart,
                warnings,
            })
        })
        .collect()
}
