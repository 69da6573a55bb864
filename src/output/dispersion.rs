//! The files of `granlat dispersion`: modes.csv (every normal mode), branch_11T.csv
//! (the (1,1)_T branch of a periodic lattice), dispersion.csv (both Bloch bands along
//! Γ–X–M–Γ), dispersion.json ([`DispersionSummary`]) and dispersion.png/svg.

use super::OutputError;
use crate::dispersion::Dispersion;
use crate::io::{self, num, Csv};
use crate::lattice::Lattice;
use crate::scene::Scene;
use std::path::Path;

/// Units of the tables (dispersion.json's `units`).
pub const UNITS: &str =
    "frequencies in Hz; k, kx, ky, path_position in 1/(length unit of lattice.spacing)";

/// The files [`write()`] writes.
pub const FILES: &[&str] = &[
    "modes.csv",
    "branch_11T.csv",
    "dispersion.csv",
    "dispersion.json",
    "dispersion.png",
    "dispersion.svg",
];

/// dispersion.json. Fields in alphabetical order, the order of the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DispersionSummary {
    /// Lattice boundary.
    pub boundary: String,
    /// f_BZ = √(k1/m)/π (Hz).
    pub f_bz_hz: f64,
    /// Highest normal mode (Hz).
    pub highest_mode_hz: f64,
    /// Nearest-neighbour spring constant k1.
    pub k1: f64,
    /// Next-nearest-neighbour spring constant k2.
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

/// Compute the dispersion of `scene` (`points` samples on the Γ–X edge) and write every
/// file into `out`; returns the tables and the lattice.
pub fn write(
    scene: &Scene,
    out: &Path,
    points: usize,
) -> Result<(Dispersion, Lattice), OutputError> {
    let lattice = Lattice::from_scene(scene);
    let d = Dispersion::compute(&lattice, points).map_err(|e| OutputError::Input(e.to_string()))?;
    let title = title(scene, &lattice);
    let figure = crate::plot::render(
        "dispersion.png",
        crate::plot::dispersion::SIZE,
        |r| crate::plot::dispersion::draw(r, &d, &title),
        |r| crate::plot::dispersion::draw(r, &d, &title),
    )?;
    io::ensure_dir(out)?;
    let mut modes = Csv::new(&["mode", "frequency_hz"]);
    for (i, f) in d.modes_hz.iter().enumerate() {
        modes.row(&[&i, &num(*f)]);
    }
    modes.write(&out.join("modes.csv"))?;
    if let Some(branch) = &d.branch_11t {
        let mut csv = Csv::new(&["k_index", "k", "frequency_hz"]);
        for p in branch {
            csv.row(&[&p.k_index, &num(p.k), &num(p.frequency_hz)]);
        }
        csv.write(&out.join("branch_11T.csv"))?;
    }
    let mut bands = Csv::new(&["path_position", "kx", "ky", "branch", "frequency_hz"]);
    for s in &d.path {
        bands.row(&[
            &num(s.position),
            &num(s.q[0]),
            &num(s.q[1]),
            &s.branch.label(),
            &num(s.frequency_hz),
        ]);
    }
    bands.write(&out.join("dispersion.csv"))?;
    let c = d.corner_frequencies_hz();
    let summary = DispersionSummary {
        boundary: lattice.boundary.to_string(),
        f_bz_hz: lattice.f_bz_hz(),
        highest_mode_hz: d.modes_hz.last().copied().unwrap_or(0.0),
        k1: lattice.springs.k1,
        k2: lattice.springs.k2,
        m_point_hz: c.m,
        modes: d.modes_hz.len(),
        scene: scene.name.clone(),
        size: lattice.size,
        units: UNITS.into(),
        warnings: d.warnings.clone(),
        x_point_hz: [c.x_lower, c.x_upper],
        zero_modes: d.zero_modes,
    };
    io::write_json(&out.join("dispersion.json"), &summary)?;
    io::write_atomic(&out.join("dispersion.png"), &figure.png)?;
    io::write_atomic(&out.join("dispersion.svg"), figure.svg.as_bytes())?;
    Ok((d, lattice))
}

fn title(scene: &Scene, l: &Lattice) -> String {
    let mut t = format!(
        "{}: {n}×{n} {} lattice, f_BZ = {:.3} Hz, k2/k1 = {}",
        scene.name,
        l.boundary,
        l.f_bz_hz(),
        scene.coupling.next_nearest_ratio,
        n = l.size
    );
    if let Some(x) = &scene.experiment {
        if let Some(fd) = x.drive_hz {
            t += &format!(", f_d = {fd} Hz");
        }
        if let Some(g) = x.acceleration {
            t += &format!(", Γ = {g}");
        }
    }
    t
}
