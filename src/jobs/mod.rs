//! # Jobs: what granlat does, one typed call each
//!
//! Every job of the command line, without its files: each function takes values — a
//! [`Scene`] (parsed with [`Scene::from_toml_str`] or built in code and checked with
//! [`Scene::validated`]), a [`Trajectory`](crate::trajectory::Trajectory), a stack of
//! frames — and returns a typed record. Nothing here reads or writes a file, draws or
//! prints: [`crate::output`] only serializes these records, and the `granlat` binary only
//! prints them. Everything here builds without the default features (no clap, indicatif or
//! plotters: `cargo build --lib --no-default-features`).
//!
//! | job | call | returns |
//! |---|---|---|
//! | dispersion | [`dispersion()`] | a [`DispersionRun`] per lattice (a sweep: per variant) |
//! | excite | [`excite()`] | an [`ExciteRun`] per lattice, with the chart on a [`ChartRequest`] |
//! | simulate | [`simulate()`] | a [`SimRun`] per run: the trajectory, observables, summary |
//! | fit | [`fit()`] | a [`FitJob`]: f_BZ, k1/m, k2/m and the damping with errors, caveats |
//! | track | [`track()`] | a [`TrackJob`]: the trajectory of a frame stack, ξ and Ψ₄ |
//! | roundtrip | [`roundtrip()`] | the camera round trip with known truth |
//! | predict | [`predict()`] | a fitted lattice's response to an FM drive, with the fit's error band |
//! | plan | [`plan()`] | one [`Plan`] per job of the scene's `[ask]`, checked up front |
//! | run | [`run()`] | every job of the `[ask]` through the planner, as [`JobOutcome`]s |
//!
//! | DEM | [`dem`] | a bed driven event by event, its frames analysed and judged |
//!
//! A sweep's variants come back one record each, labelled.
//!
//! ```
//! use granlat::jobs;
//! use granlat::scene::Scene;
//!
//! let scene = Scene::from_toml_str(
//!     "name = \"demo\"\n\
//!      [lattice]\nsize = 8\nboundary = \"periodic\"\n\
//!      [coupling]\nf_bz_hz = 1.8\nnext_nearest_ratio = 0.1\n",
//!     "demo.toml",
//! )?;
//! let runs = jobs::dispersion(&scene, 60)?;
//! // The top of the bands on Γ–X–M–Γ is the longitudinal X point, √((k1 + k2)/m)/π.
//! let d = &runs[0].dispersion;
//! let top = d.path.iter().map(|s| s.frequency_hz).fold(0.0, f64::max);
//! let x = d.corner_frequencies_hz().x_upper;
//! assert!((top - x).abs() < 1e-9 * x);
//! assert!((x - 1.8 * 1.1f64.sqrt()).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod dem;
pub mod dispersion;
pub mod excite;
pub mod fit;
pub mod plan;
pub mod predict;
pub mod run;
pub mod simulate;
pub mod track;

pub use crate::plan::{Job, Plan, Tier};
pub use crate::roundtrip::roundtrip;
pub use dispersion::{dispersion, DispersionRun, DispersionSummary};
pub use excite::{excite, Chart, ChartRequest, ExciteRun, ExciteSummary};
pub use fit::{fit, FitJob};
pub use plan::plan;
pub use predict::{
    predict, Depth, FittedLattice, FmDrive, PredictOptions, Prediction, PredictionJob,
};
pub use run::{run, JobOutcome, JobReport, RunHooks, RunOptions};
pub use simulate::{
    simulate, simulations, Observables, SimRun, SimSummary, SimulateHooks, Simulated,
};
pub use track::{track, TrackJob, TrackOptions};

use crate::excite::MAX_PERIOD_RATIO;
use crate::io::{num, sig};
use crate::scene::{Scene, SceneError};

/// Why a job could not run: its input, named, with the fix.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// A scene that does not parse or validate.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The normal modes could not be computed.
    #[error(transparent)]
    Modes(#[from] crate::modes::ModesError),
    /// A simulation could not be built or run.
    #[error(transparent)]
    Simulation(#[from] crate::simulation::SimulationError),
    /// A trajectory the fit cannot use.
    #[error(transparent)]
    Fit(#[from] crate::fit::FitError),
    /// Frames in which no lattice could be tracked.
    #[error(transparent)]
    Track(#[from] crate::imaging::track::TrackError),
    /// A forcing analysis that cannot run.
    #[error(transparent)]
    Excite(#[from] crate::excite::ExciteError),
    /// A job the planner cannot answer (as asked).
    #[error(transparent)]
    Plan(#[from] crate::plan::PlanError),
    /// A camera round trip that cannot run.
    #[error(transparent)]
    Roundtrip(#[from] crate::roundtrip::RoundtripError),
    /// The excite job of a scene without a `[forcing]`.
    #[error("excite needs a [forcing] section (rate_hz and depth): `granlat template` shows it")]
    NoForcing,
    /// A modulation so slow that the Floquet analysis would run for hours.
    #[error("forcing.rate_hz = {} is too slow for the Floquet analysis: the highest mode ({} Hz) is {:.0} times faster, above {} (the cost grows with that ratio; the modulation is then adiabatic): raise forcing.rate_hz above {} Hz", num(*rate_hz), sig(*f_max_hz, 4), f_max_hz / rate_hz, MAX_PERIOD_RATIO, sig(f_max_hz / MAX_PERIOD_RATIO, 3))]
    SlowModulation {
        /// f_mr (Hz).
        rate_hz: f64,
        /// The highest mode frequency (Hz).
        f_max_hz: f64,
    },
    /// A chart whose rates do not span a range.
    #[error("rate_min {} and rate_max {} must satisfy 0 < min < max", num(*lo), num(*hi))]
    ChartRates {
        /// Lowest f_mr asked for (Hz).
        lo: f64,
        /// Highest f_mr asked for (Hz).
        hi: f64,
    },
    /// A chart whose slowest modulation would make it run for hours.
    #[error("rate_min {} Hz is too slow: the highest mode ({f_max_hz:.4} Hz) would be more than {} times faster (the chart's cost grows with that ratio): give rate_min above {:.3e} Hz", num(*lo), MAX_PERIOD_RATIO, f_max_hz / MAX_PERIOD_RATIO)]
    ChartTooSlow {
        /// Lowest f_mr asked for (Hz).
        lo: f64,
        /// The highest mode frequency (Hz).
        f_max_hz: f64,
    },
    /// A chart's largest depth outside (0, 1].
    #[error("depth_max {} must be in (0, 1]", num(*.0))]
    ChartDepth(f64),
    /// A chart of fewer than 2 x 2 points.
    #[error("a chart of {rates} x {depths} points: give at least 2 rates and 2 depths")]
    ChartPoints {
        /// Columns (rates).
        rates: usize,
        /// Rows (depths).
        depths: usize,
    },
    /// A fit without the numbers a prediction needs.
    #[error("a fitted lattice with k1/m = {}, k2/m = {}, γ = {}: the prediction needs k1/m > 0, k2/m >= 0 and γ >= 0 (a fit that resolved both ratios and the damping)", num(*k1_over_m), num(*k2_over_m), num(*damping))]
    UnusableFit {
        /// k1/m (s⁻²).
        k1_over_m: f64,
        /// k2/m (s⁻²).
        k2_over_m: f64,
        /// γ (s⁻¹).
        damping: f64,
    },
    /// A drive the prediction cannot take.
    #[error("a drive of f_d = {} Hz, f_mr = {} Hz and depth h = {}: give f_d, f_mr > 0 and a depth 0 <= h <= 1", num(*drive_hz), num(*rate_hz), num(*depth))]
    UnusableDrive {
        /// f_d (Hz).
        drive_hz: f64,
        /// f_mr (Hz).
        rate_hz: f64,
        /// h.
        depth: f64,
    },
    /// Too few records to measure S = d ln f_BZ / d ln f_d.
    #[error("S = d ln f_BZ / d ln f_d needs records at two or more drive frequencies, each with a resolved f_BZ and its error ({records} given)")]
    Sensitivity {
        /// Records given.
        records: usize,
    },
    /// A strobe rate that is not a positive number.
    #[error("a strobe rate of {} Hz: give the frames' rate in Hz, > 0 (e.g. f_d/2)", num(*.0))]
    StrobeRate(f64),
}

impl crate::remedy::Remedied for JobError {
    fn remedy(&self) -> Option<crate::remedy::Remedy> {
        match self {
            JobError::Track(e) => e.remedy(),
            _ => None,
        }
    }

    fn options(&self) -> Vec<&'static str> {
        match self {
            JobError::ChartRates { .. } => vec!["rate_min", "rate_max"],
            JobError::ChartTooSlow { .. } => vec!["rate_min"],
            JobError::ChartDepth(_) => vec!["depth_max"],
            _ => Vec::new(),
        }
    }
}

/// One lattice of a scene: the scene itself, or one variant of its `[sweep]`.
#[derive(Debug, Clone, Copy)]
pub struct Each<'a> {
    /// The run's label: the scene's name, or the variant's label.
    pub label: &'a str,
    /// The variant's folder name inside the output folder (None: the scene itself).
    pub slug: Option<&'a str>,
    /// The scene of this lattice.
    pub scene: &'a Scene,
}

/// The lattices a job runs: `scene`, or with a `[sweep]` each of its variants.
pub fn each(scene: &Scene) -> Vec<Each<'_>> {
    if scene.variants.is_empty() {
        vec![Each {
            label: &scene.name,
            slug: None,
            scene,
        }]
    } else {
        scene
            .variants
            .iter()
            .map(|v| Each {
                label: &v.label,
                slug: Some(&v.slug),
                scene: &v.scene,
            })
            .collect()
    }
}
