//! The files of `granlat dispersion`: modes.csv (every normal mode), branch_11T.csv
//! (the (1,1)_T branch of a periodic lattice), dispersion.csv (both Bloch bands along
//! Γ–X–M–Γ), dispersion.json ([`DispersionSummary`]) and dispersion.png/svg.

use super::{OutputError, Said};
use crate::io::{self, num, Csv};
use crate::jobs::DispersionRun;
use crate::lattice::Lattice;
use crate::scene::Scene;
use std::path::Path;

pub use crate::jobs::DispersionSummary;

/// The files [`write()`] writes.
pub const FILES: &[&str] = &[
    "modes.csv",
    "branch_11T.csv",
    "dispersion.csv",
    "dispersion.json",
    "dispersion.png",
    "dispersion.svg",
];

/// Write every file of one lattice's dispersion (a [`DispersionRun`] of
/// [`crate::jobs::dispersion()`], of `scene` or its variant) into `out`; says the
/// computation's warnings and the lattice's line.
pub fn write(scene: &Scene, run: &DispersionRun, out: &Path) -> Result<Said, OutputError> {
    let (d, lattice) = (&run.dispersion, &run.lattice);
    let title = title(scene, lattice);
    let figure = crate::plot::render(
        "dispersion.png",
        crate::plot::dispersion::SIZE,
        |r| crate::plot::dispersion::draw(r, d, &title),
        |r| crate::plot::dispersion::draw(r, d, &title),
    )?;
    io::ensure_dir(out)?;
    for (file, csv) in tables(run) {
        csv.write(&out.join(file))?;
    }
    io::write_json(&out.join("dispersion.json"), &run.summary)?;
    io::write_atomic(&out.join("dispersion.png"), &figure.png)?;
    io::write_atomic(&out.join("dispersion.svg"), figure.svg.as_bytes())?;
    let c = d.corner_frequencies_hz();
    Ok(Said {
        warnings: d.warnings.clone(),
        lines: vec![format!(
            "{}: {n}x{n} {} lattice, {} modes ({} zero), f_BZ = {:.4} Hz, X = {:.4} / {:.4} Hz, M = {:.4} Hz -> {}",
            scene.name,
            lattice.boundary,
            d.modes_hz.len(),
            d.zero_modes,
            lattice.f_bz_hz(),
            c.x_lower,
            c.x_upper,
            c.m,
            out.display(),
            n = lattice.size,
        )],
        ..Said::default()
    })
}

/// The tables of one lattice's dispersion, each with its file name: modes.csv,
/// branch_11T.csv (periodic lattices) and dispersion.csv. What [`write()`] writes, and
/// what the Python package returns as arrays.
pub fn tables(run: &DispersionRun) -> Vec<(&'static str, Csv)> {
    let d = &run.dispersion;
    let mut out = Vec::new();
    let mut modes = Csv::new(&["mode", "frequency_hz"]);
    for (i, f) in d.modes_hz.iter().enumerate() {
        modes.row(&[&i, &num(*f)]);
    }
    out.push(("modes.csv", modes));
    if let Some(branch) = &d.branch_11t {
        let mut csv = Csv::new(&["k_index", "k", "frequency_hz"]);
        for p in branch {
            csv.row(&[&p.k_index, &num(p.k), &num(p.frequency_hz)]);
        }
        out.push(("branch_11T.csv", csv));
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
    out.push(("dispersion.csv", bands));
    out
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
