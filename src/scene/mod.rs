//! Scene files: the TOML description of one lattice experiment (every key in `granlat template`).
//!
//! A scene is parsed with serde (unknown keys are errors), then validated: every value
//! is checked against its allowed range, and the first violation is reported as one line
//! naming the key path (`coupling.f_bz_hz`), the value and the allowed range. Nothing in
//! this module panics on any input, text or binary.
//!
//! Units: lengths in units of the lattice constant `a` (the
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

mod build;
mod sweep;
#[cfg(test)]
mod template_check;
mod validate;

pub use crate::schema::SceneError;
use crate::schema::{parse_toml, read_text};

pub use crate::dynamics::integrate::IntegratorChoice;
pub use crate::lattice::Boundary;
use serde::Deserialize;
use std::path::Path;
use sweep::variants;

/// Largest accepted `lattice.size` (n). An n x n lattice has 2 n² degrees of freedom;
/// beyond this even the periodic (Bloch) path writes files of tens of megabytes.
pub const MAX_SIZE: usize = 1024;

/// A complete, annotated scene with every key (printed by `granlat template`). It
/// parses: the tests hold it to that.
pub const TEMPLATE: &str = include_str!("scene_template.toml");

/// A validated scene. Construct with [`Scene::load`] or [`Scene::from_toml_str`], or in
/// code with [`Scene::new`] and [`Scene::validated`].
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

impl Default for CameraSection {
    /// The defaults of every key (those of [`crate::imaging::render::Camera`]).
    fn default() -> CameraSection {
        CameraSection {
            pixels: default_pixels(),
            blob: default_blob(),
            noise: default_noise(),
            records: Vec::new(),
        }
    }
}

fn default_pixels() -> usize {
    crate::imaging::render::Camera::default().pixels
}
fn default_blob() -> f64 {
    crate::imaging::render::Camera::default().blob
}
fn default_noise() -> f64 {
    crate::imaging::render::Camera::default().noise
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
/// `h = 2 S f_ms / f_d` (h ≈ 2 (d ln f_BZ/d f_d) f_ms). A negative S means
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
    /// The lattice ODE's spring modulation this section describes: 1 + h cos(2π f_mr t +
    /// φ) with h and φ from [`ForcingSection::depth_and_phase`].
    pub fn forcing(&self) -> crate::dynamics::Forcing {
        let (depth, phase) = self.depth_and_phase();
        crate::dynamics::Forcing {
            depth,
            omega: 2.0 * std::f64::consts::PI * self.rate_hz,
            phase,
        }
    }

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
    /// Accuracy target for adaptive methods and for `auto`, 0 < tol < 1 (default
    /// [`DEFAULT_TOLERANCE`], 1e-8; with a `[bath]`, [`STOCHASTIC_TOLERANCE`], 1e-3).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Fixed step in s for verlet, yoshida4 and rk4 (default: chosen from `tolerance`).
    /// Must not exceed the sampling interval 1/sample_hz.
    pub step: Option<f64>,
    /// How ξ(t) of structure.csv is measured: `sites` (default: from the site positions,
    /// no image) or `image` (from a rendered frame per sample, the literal route).
    #[serde(default)]
    pub structure: crate::structure::Route,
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
    DEFAULT_TOLERANCE
}

/// `run.tolerance` when a scene gives none and has no bath: the fastest mode's error
/// over the run held to 1e-8 (of its amplitude, or absolute below 1 a).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// `run.tolerance` when a scene with a `[bath]` gives none: the phase accuracy of the
/// fastest mode to 1e-3. A stochastic run's observables carry statistical errors far
/// above that (⟨γ_M⟩ over N sites and T samples: ~1/√(NT) relative), so the 1e-8 of a
/// deterministic run would buy nothing at ~1000x the steps (the bundled stochastic scenes,
/// models/friction_melting.toml and fm_excitation.toml, give 1e-3 too).
pub const STOCHASTIC_TOLERANCE: f64 = 1e-3;

/// Whether the TOML `text` (already parsed once) gives `section.key`.
fn given(text: &str, section: &str, key: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| {
        t.get(section)
            .and_then(|s| s.as_table())
            .is_some_and(|s| s.contains_key(key))
    })
}

impl Scene {
    /// Read and validate a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let (text, file) = read_text(path)?;
        Scene::from_toml_str(&text, &file)
    }

    /// Parse and validate scene text; `file` names the source in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        if crate::dem::scene::is_dem_text(text) {
            return Err(SceneError::Key {
                file: file.into(),
                key: "dem".into(),
                message: "this is a DEM scene (a [dem] table): the grains are run by `granlat dem`, not by the lattice tiers of plan, run, dispersion, excite or simulate".into(),
            });
        }
        let mut scene: Scene = parse_toml(text, file)?;
        if scene.bath.is_some() && !given(text, "run", "tolerance") {
            if let Some(run) = scene.run.as_mut() {
                run.tolerance = STOCHASTIC_TOLERANCE;
            }
        }
        scene.validate(file)?;
        if let Some(sweep) = scene.sweep.clone() {
            scene.variants = variants(text, file, &sweep)?;
        }
        Ok(scene)
    }

    /// A scene built in code: `name`, its lattice and coupling, and every optional section
    /// absent (no damping, forcing, bath, initial displacement, run, ...). Set what the
    /// job needs, then check it with [`Scene::validated`].
    ///
    /// ```
    /// use granlat::scene::{Boundary, CouplingSection, DampingSection, LatticeSection, Scene};
    ///
    /// let lattice = LatticeSection { size: 8, spacing: 1.0, mass: 1.0, boundary: Boundary::Periodic };
    /// let coupling = CouplingSection { f_bz_hz: 1.8, next_nearest_ratio: 0.1, quartic: 0.0 };
    /// let mut scene = Scene::new("built", lattice, coupling);
    /// scene.damping = DampingSection { rate: 0.2 };
    /// let scene = scene.validated()?;
    /// assert_eq!(scene.spring_constants().0, (std::f64::consts::PI * 1.8).powi(2));
    ///
    /// // Out of range: the same one-line message a scene file gets.
    /// let mut bad = scene.clone();
    /// bad.coupling.f_bz_hz = -1.0;
    /// assert!(bad.validated().unwrap_err().to_string().contains("coupling.f_bz_hz"));
    /// # Ok::<(), granlat::scene::SceneError>(())
    /// ```
    pub fn new(name: &str, lattice: LatticeSection, coupling: CouplingSection) -> Scene {
        Scene {
            name: name.to_string(),
            description: String::new(),
            lattice,
            coupling,
            damping: DampingSection::default(),
            forcing: None,
            bath: None,
            initial: None,
            run: None,
            experiment: None,
            sweep: None,
            ask: None,
            camera: None,
            variants: Vec::new(),
        }
    }

    /// Check a scene built or changed in code against every range, as a parsed scene is
    /// checked: the first violation is the error, one line naming the key and the fix. A
    /// `[sweep]` is expanded from scene text: a scene built in code with one is refused
    /// (give it to [`Scene::from_toml_str`], or build each variant as its own scene).
    pub fn validated(self) -> Result<Scene, SceneError> {
        const SOURCE: &str = "(scene built in code)";
        self.validate(SOURCE)?;
        if self.sweep.is_some() && self.variants.is_empty() {
            return Err(SceneError::Key {
                file: SOURCE.into(),
                key: "sweep".into(),
                message: "a sweep is expanded from scene text: give the scene to Scene::from_toml_str, or build each variant as its own scene".into(),
            });
        }
        Ok(self)
    }

    /// Spring constants implied by the scene: k1 = m (π f_BZ)², k2 = ratio · k1.
    pub fn spring_constants(&self) -> (f64, f64) {
        let k1 = self.lattice.mass * (std::f64::consts::PI * self.coupling.f_bz_hz).powi(2);
        (k1, self.coupling.next_nearest_ratio * k1)
    }
}
