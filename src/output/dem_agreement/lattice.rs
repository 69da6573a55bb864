//! Item 3(b) of the agreement study: the 4 x 4 periodic lattice run by both engines from
//! one imprint (the `dem_lammps_lattice_*` scenes, one seed each). Per run, from its
//! summary.json and melting.csv: the wavelength λ (analysis.wavelength_d, d), and Ψ₄ and
//! the Lindemann ratio γ_M (dimensionless), each the mean over the strobes from drive
//! period [`FROM_PERIOD`] on, the imprint's transient over. Per engine the seeds' mean and
//! spread; the difference against twice the combined error of the two means, as for the
//! driven layer ([`super::difference`]).

use super::{difference, OverSeeds};
use crate::dem::bulk::moments;
use crate::io::{num, Csv};
use crate::output::dem::DemSummary;
use crate::output::dem_tables::read_series;
use crate::output::OutputError;
use std::path::Path;

/// The scenes of this part.
const PREFIX: &str = "dem_lammps_lattice_";

/// The lattice observables are averaged over the strobes from this drive period on.
pub const FROM_PERIOD: f64 = 30.0;

/// The observables, in the order of [`Lattice::values`]: (heading, unit as shown).
const OBSERVABLES: [(&str, &str); 3] = [
    ("wavelength λ", " (d)"),
    ("Ψ₄ (mean from period 30)", ""),
    ("γ_M (mean from period 30)", ""),
];

/// One run's lattice numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// The scene.
    pub scene: String,
    /// [λ (d), mean Ψ₄, mean γ_M]; NaN where the run has none.
    pub values: [f64; 3],
    /// Strobes averaged.
    pub strobes: usize,
}

/// The means of `psi4` and `lindemann` over the rows of `time_s ≥ from_s` (NaN cells
/// left out): ([Ψ₄, γ_M], rows counted).
pub fn late_means(
    time_s: &[f64],
    psi4: &[f64],
    lindemann: &[f64],
    from_s: f64,
) -> ([f64; 2], usize) {
    let late = |col: &[f64]| {
        let v = time_s
            .iter()
            .zip(col)
            .filter(|(t, _)| **t >= from_s)
            .map(|(_, x)| *x);
        moments(v).map_or((f64::NAN, 0), |(n, m, _)| (m, n))
    };
    let ((p, n), (l, _)) = (late(psi4), late(lindemann));
    ([p, l], n)
}

/// The lattice part's runs: per engine, and the folders not run yet.
#[derive(Debug, Default)]
pub struct Runs {
    /// granlat's runs.
    pub native: Vec<Lattice>,
    /// LAMMPS's runs, read back.
    pub lammps: Vec<Lattice>,
    /// The result folders not there yet, with the command that makes each.
    pub missing: Vec<String>,
}

/// The runs of the `dem_lammps_lattice_*` scenes under `results`.
pub fn runs(models: &Path, results: &Path) -> Result<Runs, OutputError> {
    let mut out = Runs::default();
    for (scene, [native_dir, lammps_dir]) in super::study_scenes(models, results, PREFIX)? {
        let from_s = FROM_PERIOD / scene.dem.plate.drive_hz;
        for ((dir, how), runs) in [(native_dir, &mut out.native), (lammps_dir, &mut out.lammps)] {
            let series = read_series(&dir.join("melting.csv"));
            let cols = ["time_s", "psi4", "lindemann"].map(|c| series.values(c));
            match (DemSummary::read(&dir), cols) {
                (Some(s), [Some(t), Some(p), Some(l)]) => {
                    let ([psi4, gamma], strobes) = late_means(&t, &p, &l, from_s);
                    runs.push(Lattice {
                        scene: scene.name.clone(),
                        values: [s.analysis.wavelength_d.unwrap_or(f64::NAN), psi4, gamma],
                        strobes,
                    });
                }
                _ => out.missing.push(format!("{} ({how})", dir.display())),
            }
        }
    }
    Ok(out)
}

/// lattice.csv: one row per run.
pub fn write_csv(out: &Path, runs: &Runs) -> Result<(), OutputError> {
    let (native, lammps) = (&runs.native, &runs.lammps);
    let mut csv = Csv::new(&[
        "scene",
        "engine",
        "wavelength_d",
        "psi4",
        "lindemann",
        "strobes",
    ]);
    for (engine, runs) in [("granlat", native), ("lammps", lammps)] {
        for r in runs {
            let [w, p, l] = r.values.map(num);
            csv.row(&[&r.scene, &engine, &w, &p, &l, &r.strobes]);
        }
    }
    Ok(csv.write(&out.join("lattice.csv"))?)
}

/// agreement.md's section on the lattice.
pub fn section(runs: &Runs) -> String {
    let (native, lammps, missing) = (&runs.native, &runs.lammps, &runs.missing);
    let names = |runs: &[Lattice]| {
        runs.iter()
            .map(|r| format!("`{}`", r.scene))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut md = format!(
        "\n## The 4 x 4 periodic lattice (item 3b)\n\n\
         The `dem_lammps_lattice_*` runs (65 384 grains, 100 periods, one imprint, seed s \
         placing the grains; summary.json and melting.csv): the wavelength, and Ψ₄ and γ_M \
         averaged over the strobes from drive period {FROM_PERIOD} on. Runs: granlat {} \
         ({}), LAMMPS {} ({}).\n\n\
         | observable | granlat | LAMMPS | Δ | Δ / granlat | chaos (2σ) | within chaos |\n\
         |---|---|---|---|---|---|---|\n",
        native.len(),
        names(native),
        lammps.len(),
        names(lammps)
    );
    for (k, (heading, unit)) in OBSERVABLES.iter().enumerate() {
        let over = |runs: &[Lattice]| OverSeeds::of(runs.iter().map(|r| r.values[k]));
        let (Some(a), Some(b)) = (over(native), over(lammps)) else {
            md += &format!("| {heading}{unit} | — | — | — | — | — | — |\n");
            continue;
        };
        let (d, chaos) = difference(a, b);
        // The seeds' spread needs two seeds per engine.
        let (chaos, within) = if a.seeds < 2 || b.seeds < 2 {
            ("—".to_string(), "— (one seed)")
        } else {
            (
                format!("{chaos:.5}"),
                if d.abs() <= chaos { "yes" } else { "**no**" },
            )
        };
        md += &format!(
            "| {heading}{unit} | {:.5} ± {:.5} | {:.5} ± {:.5} | {d:+.5} | {:+.1} % | {chaos} | {within} |\n",
            a.mean,
            a.spread,
            b.mean,
            b.spread,
            100.0 * d / a.mean,
        );
    }
    for m in missing {
        md += &format!("\nNot run yet: {m}.");
    }
    md + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The late means take exactly the rows at or after the start, without NaN cells.
    #[test]
    fn late_means_average_the_rows_after_the_transient() {
        let t = [0.5, 0.9, 1.0, 1.5, 2.0];
        let psi = [0.0, 0.0, 0.9, f64::NAN, 0.7];
        let gam = [9.0, 9.0, 0.01, 0.02, 0.03];
        let ([p, g], n) = late_means(&t, &psi, &gam, 1.0);
        assert_eq!(n, 2);
        assert!((p - 0.8).abs() < 1e-15 && (g - 0.02).abs() < 1e-15);
        assert!(late_means(&t, &psi, &gam, 3.0).0[0].is_nan());
    }
}
