//! The dispersion job: a scene's normal modes and Bloch bands (`granlat dispersion`).

use super::{each, JobError};
use crate::dispersion::Dispersion;
use crate::lattice::Lattice;
use crate::scene::Scene;

/// Units of the tables (dispersion.json's `units`).
pub const UNITS: &str =
    "frequencies in Hz; k, kx, ky, path_position in 1/(length unit of lattice.spacing); k1 and k2 in (mass unit of lattice.mass) s^-2 (k/m in s^-2 for the default unit mass)";

/// One lattice's dispersion: the tables, the lattice they are of, and its summary.
#[derive(Debug, Clone)]
pub struct DispersionRun {
    /// The run's label (the scene's name, or the sweep variant's label).
    pub label: String,
    /// The variant's folder name (None: the scene itself).
    pub slug: Option<String>,
    /// The lattice.
    pub lattice: Lattice,
    /// Every normal mode, the (1,1)_T branch and the bands along Γ–X–M–Γ.
    pub dispersion: Dispersion,
    /// The numbers a reader wants first (dispersion.json).
    pub summary: DispersionSummary,
}

/// dispersion.json. Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DispersionSummary {
    /// Lattice boundary.
    pub boundary: String,
    /// f_BZ = √(k1/m)/π (Hz).
    pub f_bz_hz: f64,
    /// Highest normal mode (Hz).
    pub highest_mode_hz: f64,
    /// Nearest-neighbour spring constant k1 = m (π f_BZ)² (mass units of m per s²).
    pub k1: f64,
    /// Next-nearest-neighbour spring constant k2 (mass units of m per s²).
    pub k2: f64,
    /// Band frequency at M (Hz).
    pub m_point_hz: f64,
    /// Normal modes.
    pub modes: usize,
    /// The scene.
    pub scene: String,
    /// Sites per side.
    pub size: usize,
    /// Units of the tables.
    pub units: String,
    /// What the computation warns about.
    pub warnings: Vec<String>,
    /// The two band frequencies at X (Hz).
    pub x_point_hz: [f64; 2],
    /// Zero (rigid-motion) modes.
    pub zero_modes: usize,
}

/// The dispersion of `scene` (with a `[sweep]`, of each variant), `points` samples on the
/// Γ–X edge of the path (X–M gets as many, M–Γ √2 times as many); every lattice is
/// computed before the first is returned.
pub fn dispersion(scene: &Scene, points: usize) -> Result<Vec<DispersionRun>, JobError> {
    each(scene)
        .into_iter()
        .map(|e| {
            let lattice = Lattice::from_scene(e.scene);
            let d = Dispersion::compute(&lattice, points)?;
            let c = d.corner_frequencies_hz();
            let summary = DispersionSummary {
                boundary: lattice.boundary.to_string(),
                f_bz_hz: lattice.f_bz_hz(),
                highest_mode_hz: d.modes_hz.last().copied().unwrap_or(0.0),
                k1: lattice.springs.k1,
                k2: lattice.springs.k2,
                m_point_hz: c.m,
                modes: d.modes_hz.len(),
                scene: e.scene.name.clone(),
                size: lattice.size,
                units: UNITS.into(),
                warnings: d.warnings.clone(),
                x_point_hz: [c.x_lower, c.x_upper],
                zero_modes: d.zero_modes,
            };
            Ok(DispersionRun {
                label: e.label.to_string(),
                slug: e.slug.map(str::to_string),
                lattice,
                dispersion: d,
                summary,
            })
        })
        .collect()
}
