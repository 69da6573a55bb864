//! Scene files: the TOML description of one lattice experiment (INTERFACE.md).
//!
//! A scene is parsed with serde (unknown keys are errors), then validated: every value
//! is checked against its allowed range, and the first violation is reported as one line
//! naming the key path (`coupling.f_bz_hz`), the value and the allowed range. Nothing in
//! this module panics on any input, text or binary.
//!
//! Units follow INTERFACE.md: lengths in units of the lattice constant `a` (the
//! `lattice.spacing` key sets its value), time in seconds, frequencies in Hz.
//!
//! ```
//! let scene = granlat::scene::Scene::from_toml_str(r#"
//!     name = "demo"
//!     [lattice]
//!     size = 8
//!     boundary = "periodic"
//!     [coupling]
//!     f_bz_hz = 2.0
//!     next_nearest_ratio = 0.37
//! "#, "demo.toml").unwrap();
//! assert_eq!(scene.lattice.size, 8);
//! assert_eq!(scene.lattice.mass, 1.0); // default
//! ```

use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// Largest accepted `lattice.size` (n). An n x n lattice has 2 n² degrees of freedom;
/// beyond this even the periodic (Bloch) path writes files of tens of megabytes.
pub const MAX_SIZE: usize = 1024;

/// A complete, annotated scene with every key (printed by `granlat template`). It
/// parses: the tests hold it to that.
pub const TEMPLATE: &str = include_str!("scene_template.toml");

/// A validated scene. Construct with [`Scene::load`] or [`Scene::from_toml_str`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name; results go to `results/<name>/`. Letters, digits, `_`, `-`, `.`.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[lattice]`: geometry, mass and boundary.
    pub lattice: LatticeSection,
    /// `[coupling]`: spring constants, given through f_BZ.
    pub coupling: CouplingSection,
    /// `[damping]`: plate friction as a linear drag (optional, default none).
    #[serde(default)]
    pub damping: DampingSection,
    /// `[forcing]`: parametric modulation of every spring (optional).
    pub forcing: Option<ForcingSection>,
    /// `[bath]`: Langevin bath (optional).
    pub bath: Option<BathSection>,
    /// `[initial]`: the initial state (optional; default every site at rest on its site).
    pub initial: Option<InitialSection>,
    /// `[run]`: duration, sampling and integrator for time-dependent commands.
    pub run: Option<RunSection>,
    /// `[experiment]`: the experimental conditions this scene stands for (optional,
    /// provenance only: printed in outputs, not used by the lattice model).
    pub experiment: Option<ExperimentSection>,
    /// `[sweep]`: run the scene once per value of one numeric key (optional).
    pub sweep: Option<SweepSection>,
    /// `[ask]`: what `granlat run` and `granlat reproduce` compute for this scene.
    pub ask: Option<AskSection>,
    /// `[camera]`: the synthetic camera of the round-trip job (render → track → fit).
    pub camera: Option<CameraSection>,
    /// The scenes of the sweep, each validated, with its label (empty without a sweep).
    #[serde(skip)]
    pub variants: Vec<Variant>,
}

/// `[ask]`: the jobs a scene asks for. Without the section: the dispersion always,
/// `excite` when there is a `[forcing]`, `simulate` when there is a `[run]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AskSection {
    /// Normal modes and dispersion (`granlat dispersion`).
    pub dispersion: Option<bool>,
    /// Floquet analysis of the forcing (`granlat excite`; needs `[forcing]`).
    pub excite: Option<bool>,
    /// The stability chart (`granlat excite --chart`; needs `[forcing]`).
    pub chart: Option<bool>,
    /// Time evolution (`granlat simulate`; needs `[run]`).
    pub simulate: Option<bool>,
    /// The camera round trip: simulate, render frames, track, fit (needs `[run]`).
    pub camera: Option<bool>,
}

/// `[camera]`: the synthetic camera and the record lengths of the round trip.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Frame size in px (default 256, the paper's CCD).
    #[serde(default = "default_pixels")]
    pub pixels: usize,
    /// Blob width σ in lattice constants (default 0.2).
    #[serde(default = "default_blob")]
    pub blob: f64,
    /// Read noise rms, fraction of full scale (default 0.01).
    #[serde(default = "default_noise")]
    pub noise: f64,
    /// Record lengths (frames) to fit (default 125, 250, 500, 1000 and all).
    #[serde(default)]
    pub records: Vec<usize>,
}

fn default_pixels() -> usize {
    256
}
fn default_blob() -> f64 {
    0.2
}
fn default_noise() -> f64 {
    0.01
}

/// The jobs a scene asks for, defaults applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Jobs {
    /// `granlat dispersion`.
    pub dispersion: bool,
    /// `granlat excite`.
    pub excite: bool,
    /// `granlat excite --chart`.
    pub chart: bool,
    /// `granlat simulate`.
    pub simulate: bool,
    /// The camera round trip.
    pub camera: bool,
}

impl Scene {
    /// k_B T of the initial thermal draw: initial.temperature, else the bath's; 0 when
    /// the initial state is not thermal.
    pub fn initial_temperature(&self) -> f64 {
        match &self.initial {
            Some(i) if i.thermal => i
                .temperature
                .or(self.bath.as_ref().map(|b| b.temperature))
                .unwrap_or(0.0),
            _ => 0.0,
        }
    }

    /// The jobs of `[ask]`, with the defaults of [`AskSection`].
    pub fn jobs(&self) -> Jobs {
        let a = self.ask.clone().unwrap_or(AskSection {
            dispersion: None,
            excite: None,
            chart: None,
            simulate: None,
            camera: None,
        });
        Jobs {
            dispersion: a.dispersion.unwrap_or(true),
            excite: a.excite.unwrap_or(self.forcing.is_some()),
            chart: a.chart.unwrap_or(false),
            simulate: a.simulate.unwrap_or(self.run.is_some()),
            camera: a.camera.unwrap_or(false),
        }
    }
}

/// `[sweep]`: the same scene at several values of one numeric key, e.g. three damping
/// rates standing in for three friction coefficients (the paper's Fig. 5).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Dotted key path of a number, e.g. `damping.rate`.
    pub key: String,
    /// The values it takes.
    pub values: Vec<f64>,
    /// A label per value (default `key = value`).
    pub labels: Option<Vec<String>>,
}

/// One scene of a sweep.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Its label, e.g. "mu = 0.5 (damping.rate = 3)".
    pub label: String,
    /// A directory-safe form of the label.
    pub slug: String,
    /// The scene with the swept key set (and no `[sweep]`).
    pub scene: Scene,
}

/// Boundary of the n x n block of sites (INTERFACE.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Sites wrap around: site (n, iy) is site (0, iy).
    Periodic,
    /// One extra ring of sites around the block is held at rest; every nearest and
    /// next-nearest bond to it is kept.
    Fixed,
    /// Bonds leaving the block are dropped.
    Free,
}

impl fmt::Display for Boundary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Boundary::Periodic => "periodic",
            Boundary::Fixed => "fixed",
            Boundary::Free => "free",
        })
    }
}

/// `[lattice]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSection {
    /// n: the lattice has n x n sites, 2 ≤ n ≤ [`MAX_SIZE`].
    pub size: usize,
    /// Lattice constant a (default 1). Lengths elsewhere are in units of a.
    #[serde(default = "one")]
    pub spacing: f64,
    /// Mass m of one site (default 1).
    #[serde(default = "one")]
    pub mass: f64,
    /// Boundary condition.
    pub boundary: Boundary,
}

/// `[coupling]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSection {
    /// Zone-edge frequency of the (1,1)_T branch in Hz; sets k1 = m (π f_BZ)².
    pub f_bz_hz: f64,
    /// k2 / k1, the next-nearest-neighbour spring relative to the nearest one (≥ 0).
    pub next_nearest_ratio: f64,
    /// Quartic anharmonicity β ≥ 0: bond energy k/2 s² + β k/(4 a²) s⁴ (default 0).
    #[serde(default)]
    pub quartic: f64,
}

/// `[damping]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSection {
    /// γ in 1/s: force −m γ u̇ on every site (≥ 0, default 0).
    #[serde(default)]
    pub rate: f64,
}

/// `[forcing]`: every spring scales by 1 + h cos(2π f_mr t + φ).
///
/// The depth h is given either directly (`depth`) or in the experiment's terms: the
/// drive `y = A sin(2π f_d t + (f_ms/f_mr) sin 2π f_mr t)` has instantaneous frequency
/// f_d + f_ms cos(2π f_mr t); the pattern's stiffness follows f_BZ², so with the
/// logarithmic sensitivity S = d ln f_BZ / d ln f_d (`sensitivity`),
/// `h = 2 S f_ms / f_d` (DESIGN.md: h ≈ 2 (d ln f_BZ/d f_d) f_ms). A negative S means
/// the springs soften as f_d rises; it is folded into the phase (h → |h|, φ → φ + π).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcingSection {
    /// f_mr in Hz (> 0).
    pub rate_hz: f64,
    /// h, 0 ≤ h ≤ 1 (or give drive_hz, span_hz and sensitivity instead).
    pub depth: Option<f64>,
    /// φ in radians (default 0).
    #[serde(default)]
    pub phase: f64,
    /// f_d, the drive frequency in Hz.
    pub drive_hz: Option<f64>,
    /// f_ms, the modulation span in Hz.
    pub span_hz: Option<f64>,
    /// S = d ln f_BZ / d ln f_d, dimensionless (from a measured f_BZ(f_d) curve).
    pub sensitivity: Option<f64>,
}

impl ForcingSection {
    /// The modulation depth h ≥ 0 and phase φ this section describes.
    pub fn depth_and_phase(&self) -> (f64, f64) {
        match (self.depth, self.drive_hz, self.span_hz, self.sensitivity) {
            (Some(h), ..) => (h, self.phase),
            (None, Some(fd), Some(fms), Some(s)) => {
                let h = 2.0 * s * fms / fd;
                if h < 0.0 {
                    (-h, self.phase + std::f64::consts::PI)
                } else {
                    (h, self.phase)
                }
            }
            _ => (0.0, self.phase),
        }
    }
}

/// `[bath]`: Langevin force √(2 m γ k_B T) ξ(t).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BathSection {
    /// k_B T in m a² s⁻² (≥ 0).
    pub temperature: f64,
    /// Seed of the noise (default 0).
    #[serde(default)]
    pub seed: u64,
}

/// `[initial]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// Draw an equilibrium state at the bath temperature (or `temperature`).
    #[serde(default)]
    pub thermal: bool,
    /// k_B T of the thermal draw (default: bath.temperature); lets a scene start thermal
    /// without a bath acting during the run.
    pub temperature: Option<f64>,
    /// Excite the (1,1)_T standing wave k_j = j 4π/(√2 a n), 0 ≤ j ≤ n/2.
    pub mode_k_index: Option<usize>,
    /// Its amplitude A in units of a (required with `mode_k_index`).
    pub mode_amplitude: Option<f64>,
    /// Seed of the thermal draw (default 0).
    #[serde(default)]
    pub seed: u64,
}

/// Time integrator named by `run.integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorChoice {
    /// Let the planner choose one that meets `run.tolerance`.
    Auto,
    /// Strang splitting (velocity Verlet with exact damping; BAOAB with a bath).
    Verlet,
    /// Fourth-order Yoshida composition of the Verlet step.
    Yoshida4,
    /// Classical fixed-step Runge–Kutta.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) (ode_solvers).
    Dopri5,
    /// Adaptive Dormand–Prince 8(5,3) (ode_solvers).
    Dop853,
    /// Exact mode-by-mode propagation of a linear lattice.
    Modal,
}

/// `[run]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Duration in s (> 0).
    pub duration: f64,
    /// Sampling rate of the recorded trajectory in Hz (> 0), typically f_d/2.
    pub sample_hz: f64,
    /// Integrator (default `auto`).
    #[serde(default = "auto")]
    pub integrator: IntegratorChoice,
    /// Accuracy target for adaptive methods and for `auto`, 0 < tol < 1 (default 1e-8).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Fixed step in s for verlet, yoshida4 and rk4 (default: chosen from `tolerance`).
    /// Must not exceed the sampling interval 1/sample_hz.
    pub step: Option<f64>,
}

/// `[experiment]`: the conditions of the granular experiment a scene stands for.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    /// Drive frequency f_d in Hz.
    pub drive_hz: Option<f64>,
    /// Dimensionless peak plate acceleration Γ = A (2π f_d)² / g.
    pub acceleration: Option<f64>,
}

fn one() -> f64 {
    1.0
}
fn auto() -> IntegratorChoice {
    IntegratorChoice::Auto
}
fn default_tolerance() -> f64 {
    1e-8
}

/// Why a scene could not be used. Every variant displays as one line naming the file,
/// the key and what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read (missing, a directory, no permission).
    #[error("cannot read scene {file}: {reason}")]
    Read {
        /// The scene file as given.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The file holds nothing but white space.
    #[error("scene {file} is empty: a scene needs at least `name`, [lattice] and [coupling] (`granlat template` prints every key)")]
    Empty {
        /// The scene file as given.
        file: String,
    },
    /// The file is not UTF-8 text or contains NUL bytes.
    #[error("scene {file} is not a text file ({reason}): give a TOML scene such as models/dispersion_fd25.toml")]
    NotText {
        /// The scene file as given.
        file: String,
        /// What gave it away.
        reason: String,
    },
    /// TOML syntax error.
    #[error("scene {file}, line {line}: {message}")]
    Syntax {
        /// The scene file as given.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A key is unknown, missing or of the wrong type.
    #[error("scene {file}: {key}: {message}")]
    Key {
        /// The scene file as given.
        file: String,
        /// Dotted key path, e.g. `coupling.f_bz_hz`.
        key: String,
        /// What is wrong and, where possible, what is allowed.
        message: String,
    },
    /// A value is outside its allowed range.
    #[error("scene {file}: {key} = {value} is not allowed: it must be {allowed}")]
    Range {
        /// The scene file as given.
        file: String,
        /// Dotted key path.
        key: String,
        /// The offending value as written.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}

impl Scene {
    /// Read and validate a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let (text, file) = read_text(path)?;
        Scene::from_toml_str(&text, &file)
    }

    /// Parse and validate scene text; `file` names the source in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        let mut scene: Scene = parse_toml(text, file)?;
        scene.validate(file)?;
        if let Some(sweep) = scene.sweep.clone() {
            scene.variants = variants(text, file, &sweep)?;
        }
        Ok(scene)
    }

    /// Spring constants implied by the scene: k1 = m (π f_BZ)², k2 = ratio · k1.
    pub fn spring_constants(&self) -> (f64, f64) {
        let k1 = self.lattice.mass * (std::f64::consts::PI * self.coupling.f_bz_hz).powi(2);
        (k1, self.coupling.next_nearest_ratio * k1)
    }

    /// Check every value against its range; the first violation is the error.
    fn validate(&self, file: &str) -> Result<(), SceneError> {
        let mut v = Validator { file, first: None };
        v.name(&self.name);
        let l = &self.lattice;
        v.check(
            "lattice.size",
            &l.size.to_string(),
            (2..=MAX_SIZE).contains(&l.size),
            &format!("an integer 2 <= n <= {MAX_SIZE}"),
        );
        v.positive("lattice.spacing", l.spacing);
        v.positive("lattice.mass", l.mass);
        let c = &self.coupling;
        v.positive("coupling.f_bz_hz", c.f_bz_hz);
        v.non_negative("coupling.next_nearest_ratio", c.next_nearest_ratio);
        v.non_negative("coupling.quartic", c.quartic);
        v.non_negative("damping.rate", self.damping.rate);
        if let Some(f) = &self.forcing {
            v.positive("forcing.rate_hz", f.rate_hz);
            v.finite("forcing.phase", f.phase);
            let experiment = [f.drive_hz, f.span_hz, f.sensitivity];
            match f.depth {
                Some(h) => {
                    v.range("forcing.depth", h, 0.0, 1.0);
                    if experiment.iter().any(Option::is_some) {
                        v.missing(
                            "forcing.depth",
                            "give either depth or drive_hz + span_hz + sensitivity, not both",
                        );
                    }
                }
                None if experiment.iter().all(Option::is_some) => {
                    v.positive("forcing.drive_hz", f.drive_hz.unwrap_or(0.0));
                    v.non_negative("forcing.span_hz", f.span_hz.unwrap_or(-1.0));
                    v.finite("forcing.sensitivity", f.sensitivity.unwrap_or(f64::NAN));
                    let (h, _) = f.depth_and_phase();
                    v.check(
                        "forcing.span_hz",
                        &format!("{} (h = 2 S f_ms/f_d = {h})", f.span_hz.unwrap_or(0.0)),
                        h <= 1.0,
                        "small enough that the depth h = 2 |S| f_ms / f_d <= 1",
                    );
                }
                None => v.missing(
                    "forcing.depth",
                    "missing: give depth = h (0..1), or drive_hz, span_hz and sensitivity (h = 2 S f_ms/f_d)",
                ),
            }
        }
        if let Some(b) = &self.bath {
            v.non_negative("bath.temperature", b.temperature);
        }
        if let Some(i) = &self.initial {
            if let Some(j) = i.mode_k_index {
                v.check(
                    "initial.mode_k_index",
                    &j.to_string(),
                    j <= l.size / 2,
                    &format!("an integer 0 <= j <= n/2 = {}", l.size / 2),
                );
                match i.mode_amplitude {
                    Some(a) => v.finite("initial.mode_amplitude", a),
                    None => v.missing(
                        "initial.mode_amplitude",
                        "required with initial.mode_k_index: add mode_amplitude = 0.05 (units of a)",
                    ),
                }
            }
            if let Some(t) = i.temperature {
                v.non_negative("initial.temperature", t);
            }
            if i.thermal && self.bath.is_none() && i.temperature.is_none() {
                v.missing(
                    "initial.temperature",
                    "initial.thermal = true needs a temperature: initial.temperature or a [bath]",
                );
            }
        }
        if let Some(r) = &self.run {
            v.positive("run.duration", r.duration);
            v.positive("run.sample_hz", r.sample_hz);
            v.check(
                "run.tolerance",
                &r.tolerance.to_string(),
                r.tolerance > 0.0 && r.tolerance < 1.0,
                "a number 0 < tol < 1",
            );
            if let Some(h) = r.step {
                v.positive("run.step", h);
                if r.sample_hz.is_finite() && r.sample_hz > 0.0 {
                    v.check(
                        "run.step",
                        &format!("{h} s (step rate {} Hz)", 1.0 / h),
                        h <= 1.0 / r.sample_hz * (1.0 + 1e-12),
                        &format!(
                            "at most the sampling interval 1/run.sample_hz = {} s: the sample rate cannot exceed the step rate",
                            1.0 / r.sample_hz
                        ),
                    );
                }
            }
        }
        let jobs = self.jobs();
        if (jobs.excite || jobs.chart) && self.forcing.is_none() {
            v.missing(
                "ask.excite",
                "excite and chart need a [forcing] section (rate_hz, depth)",
            );
        }
        if let Some(c) = &self.camera {
            v.check(
                "camera.pixels",
                &c.pixels.to_string(),
                (16..=4096).contains(&c.pixels),
                "an integer 16 <= px <= 4096",
            );
            v.check(
                "camera.blob",
                &c.blob.to_string(),
                c.blob > 0.0 && c.blob < 1.0,
                "a number 0 < blob < 1 (lattice constants)",
            );
            v.check(
                "camera.noise",
                &c.noise.to_string(),
                (0.0..0.5).contains(&c.noise),
                "a number 0 <= noise < 0.5",
            );
            if let Some(&r) = c.records.iter().find(|&&r| r < 16) {
                v.check(
                    "camera.records",
                    &r.to_string(),
                    false,
                    "record lengths of at least 16 frames",
                );
            }
        }
        if jobs.camera && (self.run.is_none() || self.lattice.boundary != Boundary::Periodic) {
            v.missing("ask.camera", "the camera round trip needs a [run] and a periodic lattice (the fit uses its Fourier modes)");
        }
        if jobs.simulate && self.run.is_none() {
            v.missing(
                "ask.simulate",
                "simulate needs a [run] section (duration, sample_hz)",
            );
        }
        if let Some(e) = &self.experiment {
            if let Some(fd) = e.drive_hz {
                v.positive("experiment.drive_hz", fd);
            }
            if let Some(g) = e.acceleration {
                v.positive("experiment.acceleration", g);
            }
        }
        v.first.map_or(Ok(()), Err)
    }
}

/// Build and validate the scenes of a sweep.
fn variants(text: &str, file: &str, sweep: &SweepSection) -> Result<Vec<Variant>, SceneError> {
    let key_err = |key: &str, message: String| SceneError::Key {
        file: file.into(),
        key: key.into(),
        message,
    };
    if sweep.values.is_empty() {
        return Err(key_err("sweep.values", "give at least one value".into()));
    }
    if let Some(l) = &sweep.labels {
        if l.len() != sweep.values.len() {
            return Err(key_err(
                "sweep.labels",
                format!(
                    "{} labels for {} values: give one label per value",
                    l.len(),
                    sweep.values.len()
                ),
            ));
        }
    }
    let path: Vec<&str> = sweep.key.split('.').collect();
    if path.len() != 2 || path.iter().any(|p| p.is_empty()) {
        return Err(key_err(
            "sweep.key",
            format!(
                "{:?} is not a `section.key` path such as \"damping.rate\"",
                sweep.key
            ),
        ));
    }
    // Parsing succeeded once already, so the text is a valid TOML table.
    let base: toml::Table =
        toml::from_str(text).map_err(|e| key_err("sweep", e.message().to_string()))?;
    let mut out = Vec::new();
    let mut slugs = std::collections::BTreeSet::new();
    for (i, &value) in sweep.values.iter().enumerate() {
        let mut table = base.clone();
        table.remove("sweep");
        let section = table
            .entry(path[0].to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let Some(section) = section.as_table_mut() else {
            return Err(key_err(
                "sweep.key",
                format!("{} is not a section", path[0]),
            ));
        };
        section.insert(path[1].to_string(), toml::Value::Float(value));
        let (label, slug) = match &sweep.labels {
            Some(l) => (format!("{} ({} = {value})", l[i], sweep.key), slug(&l[i])),
            None => (
                format!("{} = {value}", sweep.key),
                slug(&format!("{}_{value}", sweep.key)),
            ),
        };
        if !slugs.insert(slug.clone()) {
            return Err(key_err(
                "sweep.labels",
                format!("two variants would share the folder {slug:?}: make the labels distinct"),
            ));
        }
        let at = format!("{file} [sweep value {i}: {} = {value}]", sweep.key);
        let scene = Scene::from_toml_str(&toml::to_string(&table).unwrap_or_default(), &at)?;
        out.push(Variant { label, slug, scene });
    }
    Ok(out)
}

/// A directory name from a label: runs of characters other than letters, digits, `-`
/// and `.` become one `_` ("mu = 0.5" → "mu_0.5").
fn slug(label: &str) -> String {
    let mut out = String::new();
    for c in label.chars() {
        if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
            out.push(c);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    match out.trim_matches('_') {
        "" => "variant".into(),
        s => s.to_string(),
    }
}

/// Parse TOML text into any scene type with one-line errors (NUL bytes, empty text,
/// syntax, unknown/missing/mistyped keys with their full key path).
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, SceneError> {
    if let Some(pos) = text.find('\0') {
        return Err(SceneError::NotText {
            file: file.into(),
            reason: format!("NUL byte at byte {pos}"),
        });
    }
    if text.trim().is_empty() {
        return Err(SceneError::Empty { file: file.into() });
    }
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let at = e
            .span()
            .and_then(|s| text.get(s))
            .map(one_line)
            .filter(|s| !s.is_empty())
            .map_or(String::new(), |s| format!(" at `{s}`"));
        SceneError::Syntax {
            file: file.into(),
            line: line_of(text, e.span()),
            message: format!("{}{at}", one_line(e.message())),
        }
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let message = one_line(e.inner().message());
        key_error(file, &key, &message, line_of(text, e.inner().span()))
    })
}

/// Read a scene file as UTF-8 text, with one-line errors.
pub(crate) fn read_text(path: &Path) -> Result<(String, String), SceneError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| SceneError::Read {
        file: file.clone(),
        reason: io_reason(&e, path),
    })?;
    let text = String::from_utf8(bytes).map_err(|e| SceneError::NotText {
        file: file.clone(),
        reason: format!("invalid UTF-8 at byte {}", e.utf8_error().valid_up_to()),
    })?;
    Ok((text, file))
}

/// Collects the first range violation.
pub(crate) struct Validator<'a> {
    pub(crate) file: &'a str,
    pub(crate) first: Option<SceneError>,
}

impl Validator<'_> {
    pub(crate) fn check(&mut self, key: &str, value: &str, ok: bool, allowed: &str) {
        if !ok && self.first.is_none() {
            self.first = Some(SceneError::Range {
                file: self.file.into(),
                key: key.into(),
                value: value.into(),
                allowed: allowed.into(),
            });
        }
    }
    pub(crate) fn missing(&mut self, key: &str, message: &str) {
        if self.first.is_none() {
            self.first = Some(SceneError::Key {
                file: self.file.into(),
                key: key.into(),
                message: message.into(),
            });
        }
    }
    /// A scene name: it becomes a directory under results/.
    pub(crate) fn name(&mut self, name: &str) {
        let ok = !name.is_empty()
            && !name.starts_with('.')
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
        self.check(
            "name",
            &format!("{name:?}"),
            ok,
            "a non-empty directory name of letters, digits, '_', '-', '.' (not starting with '.')",
        );
    }
    /// A restitution coefficient 0 < e <= 1.
    pub(crate) fn restitution(&mut self, key: &str, e: f64) {
        self.check(
            key,
            &e.to_string(),
            e > 0.0 && e <= 1.0,
            "a number 0 < e <= 1",
        );
    }
    pub(crate) fn finite(&mut self, key: &str, x: f64) {
        self.check(key, &x.to_string(), x.is_finite(), "a finite number");
    }
    pub(crate) fn positive(&mut self, key: &str, x: f64) {
        self.check(
            key,
            &x.to_string(),
            x.is_finite() && x > 0.0,
            "a finite number > 0",
        );
    }
    pub(crate) fn non_negative(&mut self, key: &str, x: f64) {
        self.check(
            key,
            &x.to_string(),
            x.is_finite() && x >= 0.0,
            "a finite number >= 0",
        );
    }
    pub(crate) fn range(&mut self, key: &str, x: f64, lo: f64, hi: f64) {
        self.check(
            key,
            &x.to_string(),
            x.is_finite() && (lo..=hi).contains(&x),
            &format!("a number {lo} <= x <= {hi}"),
        );
    }
}

/// Turn a serde error at `key` into a one-line [`SceneError::Key`] with a full key path.
fn key_error(file: &str, key: &str, message: &str, line: usize) -> SceneError {
    let join = |field: &str| {
        if key.is_empty() || key == "." {
            field.to_string()
        } else {
            format!("{key}.{field}")
        }
    };
    if let Some(field) = backticked(message, "missing field `") {
        let full = join(field);
        let what = if is_section(&full) {
            format!("missing section: add [{full}] (`granlat template` prints every key)")
        } else {
            "missing required key: add it (`granlat template` prints every key)".to_string()
        };
        return SceneError::Key {
            file: file.into(),
            key: full,
            message: what,
        };
    }
    if let Some(field) = backticked(message, "unknown field `") {
        let allowed = message
            .split_once(", expected")
            .map(|(_, rest)| format!("; allowed here:{rest}"))
            .unwrap_or_default();
        // serde_path_to_error's path already ends with the unknown key.
        let full = if key == field || key.ends_with(&format!(".{field}")) {
            key.to_string()
        } else {
            join(field)
        };
        return SceneError::Key {
            file: file.into(),
            key: full,
            message: format!("unknown key (line {line}){allowed}"),
        };
    }
    SceneError::Key {
        file: file.into(),
        key: if key.is_empty() || key == "." {
            "(top level)".into()
        } else {
            key.into()
        },
        message: format!("{message} (line {line})"),
    }
}

fn is_section(key: &str) -> bool {
    matches!(
        key,
        "lattice"
            | "coupling"
            | "damping"
            | "forcing"
            | "bath"
            | "initial"
            | "run"
            | "experiment"
            | "sweep"
            | "ask"
            | "camera"
    )
}

/// The text between `prefix` and the next backtick, if `message` starts with `prefix`.
fn backticked<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    message.strip_prefix(prefix)?.split('`').next()
}

fn line_of(text: &str, span: Option<std::ops::Range<usize>>) -> usize {
    let at = span.map_or(0, |s| s.start.min(text.len()));
    text.as_bytes()[..at]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn io_reason(e: &std::io::Error, path: &Path) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file: check the path".into(),
        _ if path.is_dir() => "it is a directory: give a .toml scene file".into(),
        _ => e.to_string(),
    }
}
