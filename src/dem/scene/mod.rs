//! DEM scene files (`models/dem_*.toml`): the experiment's language — Γ, f_d in Hz, the
//! grain diameter in mm, the layer depth in grain diameters, the box in diameters or in
//! pattern wavelengths — turned into the DEM's internal units (d, g, √(d/g)) by
//! [`DemScene::params`]. The schema (the tables and their keys) lives here; the rules a
//! scene must keep in scene/validate.rs, the internal units and the poured bed in
//! scene/build.rs.
//!
//! A DEM scene is recognized by its `[dem]` table; every key sits under it:
//!
//! ```
//! let s = granlat::dem::scene::DemScene::from_toml_str(r#"
//!     name = "demo"
//!     [dem.grains]
//!     diameter_mm = 1.0
//!     [dem.plate]
//!     gamma = 3.0
//!     drive_hz = 32.0
//!     [dem.layer]
//!     depth = 4.0
//!     box = 20.0
//!     [dem.run]
//!     periods = 10
//! "#, "demo.toml").unwrap();
//! assert_eq!(s.dem.grains.friction, 0.5); // default
//! ```

mod build;
mod validate;

pub use super::camera::HeightEstimate;
pub use super::Sides;
use crate::schema::{parse_toml, read_text, SceneError};
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::Path;

/// A complete, annotated DEM scene with every key (`granlat template --dem`); the tests
/// hold it to parsing.
pub const TEMPLATE: &str = include_str!("../scene_template.toml");

/// Standard gravity, m/s².
pub const G: f64 = 9.81;

/// Packing fraction that defines the layer depth: N grains of volume V fill a depth
/// H = N V / (φ L_x L_y) with φ = 0.6 (a loose random packing).
pub const DEPTH_PACKING: f64 = 0.6;

/// Fraction of the contact time t_c above which a step is refused.
pub const STEP_LIMIT: f64 = 0.2;

/// Most steps a DEM run may take (settling and driven periods), as for a lattice run's
/// `run.step`; a scene beyond it is refused before any work.
pub const MAX_STEPS: f64 = 1e10;

/// Fewest steps a drive period may span (the plate's motion resolved).
pub const MIN_PERIOD_STEPS: f64 = 20.0;

/// Default steps per contact time t_c (the step t_c/8) of the linear (Hooke) law, whose
/// dashpot is then calibrated to the step ([`Dashpot::Calibrated`]; tests/dem/step.rs
/// holds the restitution and the take-off phase of a layer to their t_c/30 values).
pub const STEPS_PER_CONTACT: f64 = 8.0;

/// Default steps per contact time of the Hertz law (whose dashpot is the continuous
/// equation's).
pub const STEPS_PER_CONTACT_HERTZ: f64 = 30.0;

/// How the normal dashpot γ_n is set from the restitution.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Dashpot {
    /// For the step the run takes: the discrete integrator's collision returns e
    /// ([`super::contact::damping_rate_at`]; Hooke contacts only).
    #[default]
    Calibrated,
    /// The continuous equation's γ_n = 2|ln e|√(k/m)/√(π² + ln² e) (exact as the step
    /// goes to 0; the versions before the calibrated default, and the Hertz law).
    Continuous,
}

/// Verlet-list skin (d): pairs are listed within r_i + r_j + SKIN and the list is rebuilt
/// when two grains may have approached by it. 0.4 d balances the rebuilds (each a sort
/// and a cell scan) against the listed pairs the pair sweep visits at the default step
/// (results/performance.md).
pub const SKIN: f64 = 0.4;

/// Largest accepted grain count.
pub const MAX_GRAINS: usize = 2_000_000;

/// A validated DEM scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemScene {
    /// Short name; results go to `results/<name>/`.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[dem]`: every DEM key.
    pub dem: DemSection,
}

/// `[dem]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemSection {
    /// `[dem.grains]`.
    pub grains: Grains,
    /// `[dem.plate]`.
    pub plate: Plate,
    /// `[dem.layer]`.
    pub layer: Layer,
    /// `[dem.run]`.
    pub run: DemRun,
    /// `[dem.camera]` (optional).
    #[serde(default)]
    pub camera: DemCamera,
    /// `[dem.schedule]`: the plate friction switch (optional).
    pub schedule: Option<Schedule>,
    /// `[dem.imprint]`: a square modulation of the poured bed's height (optional).
    pub imprint: Option<Imprint>,
}

/// `[dem.imprint]`: pour the bed with a square modulation of its height, so that a
/// square pattern need not emerge from noise: the local depth is
/// H (1 + a (cos k x + cos k y)/2), peaks on a square lattice of spacing λ = 2π/k with
/// a whole number of wavelengths across the box.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Imprint {
    /// Relative amplitude a, 0 < a <= 1.
    pub amplitude: f64,
    /// Wavelength λ in d [default: the predicted λ = H (1 + 1.1 f*^-1.32), or the one
    /// `wavelength_from` names]; rounded to the nearest whole number across the box.
    pub wavelength: Option<f64>,
    /// The `summary.json` of a finished run whose measured wavelength
    /// (`analysis.wavelength_d`) to imprint (a path from the working directory).
    pub wavelength_from: Option<String>,
}

/// `[dem.grains]`: the grains and their contacts.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grains {
    /// Mean grain diameter d in mm: the unit of length.
    pub diameter_mm: f64,
    /// Diameters uniform in d (1 ± p); p < 0.3.
    #[serde(default)]
    pub polydispersity: f64,
    /// Normal restitution e of a grain–grain collision (sets γ_n); under Bizon's law the
    /// restitution e₀ = 1 − B of fast collisions [default 0.7].
    pub restitution: Option<f64>,
    /// `"constant"` (default) or `"bizon"`: e(v_n) = 1 − B (v_n/√(g d))^(3/4) below
    /// √(g d), e₀ = 1 − B above.
    #[serde(default)]
    pub restitution_law: RestitutionLaw,
    /// Bizon's B [default 1 − restitution].
    pub restitution_slope: Option<f64>,
    /// k_t/k_n [default 2/7, LAMMPS's].
    #[serde(default = "default_kt_ratio")]
    pub tangential_stiffness_ratio: f64,
    /// Coulomb friction μ between grains.
    #[serde(default = "half")]
    pub friction: f64,
    /// Normal stiffness k_n in m g / d (m: mass of a grain of diameter d).
    #[serde(default = "default_stiffness")]
    pub stiffness: f64,
    /// `"hooke"` (linear spring-dashpot, default) or `"hertz"` (k_n √(δ/d)).
    #[serde(default)]
    pub contact: ContactModel,
}

pub use crate::dem::contact::ContactModel;

/// How the normal restitution of a contact is set.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RestitutionLaw {
    /// One e for every collision.
    #[default]
    Constant,
    /// Bizon et al. (PRL 80, 57, 1998): e(v_n) = 1 − B (v_n/√(g d))^(3/4) for
    /// v_n < √(g d), e₀ = 1 − B above; fixed per contact at its approach speed.
    Bizon,
}

/// The restitution keys of one kind of contact (grain–grain or grain–plate).
struct RestitutionKeys<'a> {
    prefix: &'a str,
    restitution: Option<f64>,
    law: RestitutionLaw,
    slope: Option<f64>,
    ratio: f64,
}

impl RestitutionKeys<'_> {
    /// e (constant law) or e₀ = 1 − B (Bizon's).
    fn e0(&self) -> f64 {
        match (self.law, self.slope) {
            (RestitutionLaw::Bizon, Some(b)) => 1.0 - b,
            _ => self.restitution.unwrap_or_else(default_restitution),
        }
    }
}

/// `[dem.plate]`: the vibrating plate z_p = A sin(2π f_d t).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plate {
    /// Peak acceleration Γ = A (2π f_d)² / g (scene key `gamma`).
    #[serde(rename = "gamma")]
    pub acceleration: f64,
    /// Drive frequency f_d, Hz.
    pub drive_hz: f64,
    /// Restitution of a grain–plate collision (e₀ under Bizon's law) [default 0.7].
    pub restitution: Option<f64>,
    /// `"constant"` (default) or `"bizon"`, as for the grains.
    #[serde(default)]
    pub restitution_law: RestitutionLaw,
    /// Bizon's B for the plate [default 1 − restitution].
    pub restitution_slope: Option<f64>,
    /// k_t/k_n of grain–plate (and side-wall) contacts [default 2/7].
    #[serde(default = "default_kt_ratio")]
    pub tangential_stiffness_ratio: f64,
    /// Coulomb friction μ_plate between grains and plate.
    #[serde(default = "half")]
    pub friction: f64,
    /// Frequency modulation of the drive: its rate f_mr, Hz (with `modulation_span_hz`;
    /// see [`super::Modulation`]).
    pub modulation_rate_hz: Option<f64>,
    /// Its span f_ms, Hz: the drive frequency swings f_d ± f_ms (0 ≤ f_ms < f_d).
    pub modulation_span_hz: Option<f64>,
    /// What the plate keeps as f_d swings: `"amplitude"` A (the paper's signal
    /// y = A sin(…), default) or `"gamma"` Γ (A ∝ 1/f²).
    #[serde(default)]
    pub modulation_holds: ModulationHolds,
    /// The drive period at which the modulation switches on [default 0: with the drive].
    #[serde(default)]
    pub modulation_start_period: f64,
}

/// What a frequency-modulated plate keeps as its frequency swings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModulationHolds {
    /// The displacement amplitude A (Γ swings as f²): the paper's y = A sin(…).
    #[default]
    Amplitude,
    /// The peak acceleration Γ (A swings as 1/f²).
    Gamma,
}

/// `[dem.layer]`: how much material, in what box.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// Layer thickness H/d at rest (scene key `depth`; grains N = H φ L_x L_y / V,
    /// φ = 0.6). Not the modulation depth h of a lattice scene's `[forcing]`.
    #[serde(rename = "depth")]
    pub thickness: f64,
    /// Box side in d (square box). Give this or `box_wavelengths`.
    #[serde(rename = "box")]
    pub box_d: Option<f64>,
    /// Box side in pattern wavelengths λ = H (1 + 1.1 f*^-1.32), f* = f_d √(H/g).
    pub box_wavelengths: Option<f64>,
    /// `"periodic"` (default) or `"walls"` (flat frictional side walls).
    #[serde(default)]
    pub sides: Sides,
    /// Seed of the initial placement and diameters.
    #[serde(default)]
    pub seed: u64,
}

/// `[dem.run]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemRun {
    /// Drive periods to run after settling.
    pub periods: f64,
    /// Settling time before the drive starts, in √(d/g).
    #[serde(default = "default_settle")]
    pub settle: f64,
    /// Time step in √(d/g) [default t_c / steps_per_contact; refused above 0.2 t_c].
    pub step: Option<f64>,
    /// Steps per contact time t_c [default 8 for Hooke contacts, 30 for Hertz; at least
    /// 5]: the step when `step` is not given.
    pub steps_per_contact: Option<f64>,
    /// `"calibrated"` (default for Hooke contacts: γ_n such that the step's collisions
    /// return e) or `"continuous"` (γ_n of the continuous equation; the Hertz law's).
    pub dashpot: Option<Dashpot>,
    /// Strobe phase of the plate, degrees (0: z_p = 0 going up).
    #[serde(default)]
    pub strobe_phase_deg: f64,
    /// First strobed drive period (skip the transient).
    #[serde(default)]
    pub strobe_start: f64,
    /// Checkpoint interval in drive periods.
    #[serde(default = "default_checkpoint")]
    pub checkpoint_periods: f64,
    /// Plate and centre-of-mass trace samples per drive period.
    #[serde(default = "default_trace")]
    pub trace_per_period: usize,
    /// Continue another run's saved state (its `state.bin` or a `checkpoint.bin`, a path
    /// from the working directory): its grains, contacts and drive phase, then this
    /// scene's schedule, counted from the first whole period of the state; no settling.
    pub start_from: Option<String>,
}

/// `[dem.camera]`: the strobed height map.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemCamera {
    /// Pixels per grain diameter.
    #[serde(default = "default_ppd")]
    pub pixels_per_diameter: f64,
    /// Height of full scale above the plate, in d [default 3 · depth].
    pub full_scale: Option<f64>,
    /// What a pixel's height is ([`HeightEstimate`], default the column's solid
    /// thickness).
    #[serde(default)]
    pub height: HeightEstimate,
    /// Which measurement of the tracked sites is the run's trajectory/ ([`PeakSource`],
    /// default the grains'); the other goes to trajectory_camera/ or trajectory_grains/.
    #[serde(default)]
    pub peaks: PeakSource,
}

impl Default for DemCamera {
    fn default() -> Self {
        DemCamera {
            pixels_per_diameter: default_ppd(),
            full_scale: None,
            height: HeightEstimate::default(),
            peaks: PeakSource::default(),
        }
    }
}

/// Where the positions of a DEM run's tracked sites come from (`[dem.camera] peaks`).
/// Both need the camera: it finds the lattice and links its sites.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PeakSource {
    /// The height-weighted centre of mass of the grains above the bed within a/2 of
    /// each site ([`crate::dem::grain_peaks`]); the camera's where the run did not keep
    /// its strobes' grains. The default: on the Fig. 5 runs (results/dem_status.md) it
    /// misses 0–12 % of the site-frames where the camera misses 20–40 %, and gives f_BZ
    /// with the same or a smaller relative error.
    #[default]
    Grains,
    /// The camera's peaks: the centroids of the height maps' maxima, as the
    /// experiment sees them.
    Camera,
}

impl PeakSource {
    /// The name a scene file and summary.json use.
    pub fn name(self) -> &'static str {
        match self {
            PeakSource::Grains => "grains",
            PeakSource::Camera => "camera",
        }
    }
}

/// `[dem.schedule]`: μ_plate switched at a chosen time (the paper's Fig. 4c/5).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Plate friction after the switch.
    pub plate_friction_after: f64,
    /// Drive period at which it switches.
    pub switch_period: f64,
}

fn default_restitution() -> f64 {
    0.7
}
fn default_kt_ratio() -> f64 {
    2.0 / 7.0
}
fn half() -> f64 {
    0.5
}
fn default_stiffness() -> f64 {
    2.0e4
}
fn default_settle() -> f64 {
    15.0
}
fn default_checkpoint() -> f64 {
    10.0
}
fn default_trace() -> usize {
    32
}
fn default_ppd() -> f64 {
    2.0
}

/// Predicted pattern wavelength over depth (Umbanhowar et al.):
/// λ/H = 1.0 + 1.1 f*^(−1.32), f* = f_d √(H/g).
pub fn wavelength_over_depth(f_star: f64) -> f64 {
    1.0 + 1.1 * f_star.powf(-1.32)
}

/// Does this TOML text describe a DEM scene (a top-level `[dem]` table)?
pub fn is_dem_text(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("dem"))
}

impl DemScene {
    /// Read and validate a DEM scene file.
    pub fn load(path: &Path) -> Result<DemScene, SceneError> {
        let (text, file) = read_text(path)?;
        DemScene::from_toml_str(&text, &file)
    }

    /// Parse and validate; `file` names the source in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<DemScene, SceneError> {
        if toml::from_str::<toml::Table>(text).is_ok() && !is_dem_text(text) {
            return Err(SceneError::Key {
                file: file.into(),
                key: "dem".into(),
                message: "not a DEM scene (no [dem] table): `granlat dem` runs scenes like models/dem_squares_fd32.toml (`granlat template --dem`); lattice scenes go to `granlat run`".into(),
            });
        }
        let s: DemScene = parse_toml(text, file)?;
        s.validate(file)?;
        Ok(s)
    }

    /// f* = f_d √(H/g).
    pub fn f_star(&self) -> f64 {
        let h_m = self.dem.layer.thickness * self.dem.grains.diameter_mm * 1e-3;
        self.dem.plate.drive_hz * (h_m / G).sqrt()
    }

    /// Box side in d.
    pub fn box_side(&self) -> f64 {
        let l = &self.dem.layer;
        match (l.box_d, l.box_wavelengths) {
            (Some(b), _) => b,
            (None, Some(w)) => w * l.thickness * wavelength_over_depth(self.f_star()),
            (None, None) => 0.0,
        }
    }

    /// Time unit √(d/g) in seconds.
    pub fn time_unit_s(&self) -> f64 {
        (self.dem.grains.diameter_mm * 1e-3 / G).sqrt()
    }

    /// Number of grains: N = depth · φ L² / V̄, φ = [`DEPTH_PACKING`], V̄ the mean volume.
    pub fn grain_count(&self) -> usize {
        let p = self.dem.grains.polydispersity;
        // ⟨d³⟩ for d uniform in (1 ± p): 1 + p².
        let mean_volume = PI / 6.0 * (1.0 + p * p);
        let l = self.box_side();
        (self.dem.layer.thickness * DEPTH_PACKING * l * l / mean_volume).round() as usize
    }

    fn grain_keys(&self) -> RestitutionKeys<'_> {
        let g = &self.dem.grains;
        RestitutionKeys {
            prefix: "dem.grains",
            restitution: g.restitution,
            law: g.restitution_law,
            slope: g.restitution_slope,
            ratio: g.tangential_stiffness_ratio,
        }
    }

    fn plate_keys(&self) -> RestitutionKeys<'_> {
        let p = &self.dem.plate;
        RestitutionKeys {
            prefix: "dem.plate",
            restitution: p.restitution,
            law: p.restitution_law,
            slope: p.restitution_slope,
            ratio: p.tangential_stiffness_ratio,
        }
    }

    /// Grain–grain restitution e (e₀ = 1 − B under Bizon's law).
    pub fn grain_restitution(&self) -> f64 {
        self.grain_keys().e0()
    }

    /// Grain–plate restitution e (e₀ = 1 − B under Bizon's law).
    pub fn plate_restitution(&self) -> f64 {
        self.plate_keys().e0()
    }
}
