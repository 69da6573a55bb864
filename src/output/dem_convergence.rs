//! results/dem_convergence/: the DEM layer's bulk (summary.json's `bulk`,
//! [`crate::dem::bulk`]) over the `dem_convergence_*` scenes — contact stiffness, step and
//! restitution law — against a reference run: the stiffest Bizon run at the default step
//! t_c/8. Written by `granlat reproduce` (and `--tables`) from the runs in the results
//! folder: convergence.csv (every run's means and standard errors), convergence.md (each
//! observable's departure from the reference with its combined standard error) and
//! convergence.png/.svg ([`crate::plot::convergence`]). The plan with what was expected
//! before the runs is results/dem_convergence/plan.md.

use super::dem::DemSummary;
use super::dem_tables::dem_scene_files;
use super::OutputError;
use crate::dem::bulk::{BulkSummary, Mean};
use crate::dem::scene::{DemScene, RestitutionLaw};
use crate::io::{self, num, Csv};
use crate::plot::convergence::{Kind, Point};
use std::path::Path;

/// The folder under the results folder.
pub const DIR: &str = "dem_convergence";

/// What [`convergence_table`] writes into [`DIR`].
pub const FILES: &[&str] = &[
    "convergence.csv",
    "convergence.md",
    "convergence.png",
    "convergence.svg",
];

/// The default number of steps per contact time (the step t_c/8).
const DEFAULT_STEPS_PER_CONTACT: f64 = 8.0;

/// One finished run of the study.
struct Run {
    scene: String,
    law: RestitutionLaw,
    stiffness: f64,
    steps_per_contact: f64,
    bulk: BulkSummary,
}

impl Run {
    fn kind(&self) -> Kind {
        match self.law {
            RestitutionLaw::Constant => Kind::Constant,
            RestitutionLaw::Bizon if self.steps_per_contact > DEFAULT_STEPS_PER_CONTACT * 1.01 => {
                Kind::FinerStep
            }
            RestitutionLaw::Bizon => Kind::Bizon,
        }
    }
}

/// The observables, in the tables' order: (summary.json key, heading, unit, how its
/// departure is given — relative (%) or absolute).
const OBSERVABLES: [(&str, &str, &str, bool); 7] = [
    ("horizontal_ke", "horizontal KE", "m g d", true),
    ("vertical_ke", "vertical KE", "m g d", true),
    ("rotational_ke", "rotational KE", "m g d", true),
    ("takeoff_deg", "take-off", "°", false),
    ("landing_deg", "landing", "°", false),
    ("com_apex_d", "COM apex", "d", true),
    ("max_overlap_d", "largest overlap", "d", false),
];

const NAN: Mean = Mean {
    mean: f64::NAN,
    stderr: f64::NAN,
};

/// The departure of `m` from the reference `r`: relative (m/r − 1, its error from both
/// standard errors in quadrature) or absolute (m − r).
fn departure(m: Mean, r: Mean, relative: bool) -> Mean {
    if relative {
        let q = m.mean / r.mean;
        Mean {
            mean: q - 1.0,
            stderr: q * ((m.stderr / m.mean).powi(2) + (r.stderr / r.mean).powi(2)).sqrt(),
        }
    } else {
        Mean {
            mean: m.mean - r.mean,
            stderr: m.stderr.hypot(r.stderr),
        }
    }
}

/// Write the study's tables and figure from the finished runs under `results`; nothing
/// when models/ has no `dem_convergence_*` scene. Runs not yet made are listed as such.
pub fn convergence_table(models: &Path, results: &Path) -> Result<(), OutputError> {
    let mut runs = Vec::new();
    let mut missing = Vec::new();
    for f in dem_scene_files(models)? {
        let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        if !stem.starts_with("dem_convergence_") {
            continue;
        }
        let scene = DemScene::load(&f).map_err(|e| OutputError::Input(e.to_string()))?;
        let summary = DemSummary::read(&results.join(&scene.name));
        match summary.and_then(|s| s.bulk.map(|b| (s.contact_time / s.step, b))) {
            Some((steps_per_contact, bulk)) => runs.push(Run {
                scene: scene.name.clone(),
                law: scene.dem.grains.restitution_law,
                stiffness: scene.dem.grains.stiffness,
                steps_per_contact,
                bulk,
            }),
            None => missing.push(format!("`granlat dem {}`", f.display())),
        }
    }
    if runs.is_empty() && missing.is_empty() {
        return Ok(());
    }
    runs.sort_by(|a, b| {
        (a.kind() as u8, a.stiffness)
            .partial_cmp(&(b.kind() as u8, b.stiffness))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let reference = runs
        .iter()
        .filter(|r| r.kind() == Kind::Bizon)
        .max_by(|a, b| a.stiffness.total_cmp(&b.stiffness));
    let out = results.join(DIR);
    io::ensure_dir(&out)?;
    let mut heads = vec!["scene", "restitution_law", "stiffness", "steps_per_contact"];
    let errs: Vec<String> = OBSERVABLES
        .iter()
        .map(|o| format!("{}_stderr", o.0))
        .collect();
    for (o, e) in OBSERVABLES.iter().zip(&errs) {
        heads.push(o.0);
        heads.push(e);
    }
    let mut csv = Csv::new(&heads);
    let mut md = String::from(
        "# The DEM's bulk against stiffness, step and restitution law\n\n\
         Written by `granlat reproduce` from the `dem_convergence_*` runs' summary.json `bulk` \
         (means over the drive periods after the transient, ± one standard error from the \
         period-to-period spread). What was expected before the runs: plan.md.\n\n",
    );
    if let Some(r) = reference {
        md += &format!(
            "Departures are from the reference `{}` (Bizon's e(v), k_n = {} m g/d, t_c/{:.0}): \
             kinetic energies and the apex in %, phases in degrees (± combined standard \
             error), overlaps as a ratio.\n\n",
            r.scene, r.stiffness, r.steps_per_contact
        );
    }
    md += "| scene | law | k_n (m g/d) | step |";
    for o in OBSERVABLES {
        md += &format!(" {} ({}) |", o.1, o.2);
    }
    md += "\n|---|---|---|---|";
    md += &"---|".repeat(OBSERVABLES.len());
    md += "\n";
    let mut points = Vec::new();
    for run in &runs {
        let law = match run.law {
            RestitutionLaw::Bizon => "bizon",
            RestitutionLaw::Constant => "constant",
        };
        let mut cells = vec![
            run.scene.clone(),
            law.to_string(),
            num(run.stiffness),
            num(run.steps_per_contact),
        ];
        md += &format!(
            "| `{}` | {law} | {} | t_c/{:.0} |",
            run.scene, run.stiffness, run.steps_per_contact
        );
        let is_reference = reference.is_some_and(|r| std::ptr::eq(run, r));
        for (key, _, _, relative) in OBSERVABLES {
            let m = run.bulk.get(key).unwrap_or(NAN);
            cells.push(num(m.mean));
            cells.push(num(m.stderr));
            md += &format!(" {:.4} ± {:.4}", m.mean, m.stderr);
            match reference.and_then(|r| r.bulk.get(key)) {
                Some(r) if !is_reference => {
                    let d = departure(m, r, relative);
                    md += &if relative {
                        format!(" ({:+.1} ± {:.1} %)", 100.0 * d.mean, 100.0 * d.stderr)
                    } else if key == "max_overlap_d" {
                        format!(" (×{:.2})", m.mean / r.mean)
                    } else {
                        format!(" ({:+.1} ± {:.1}°)", d.mean, d.stderr)
                    };
                }
                _ => {}
            }
            md += " |";
        }
        md += "\n";
        let cells_ref: Vec<&dyn std::fmt::Display> =
            cells.iter().map(|c| c as &dyn std::fmt::Display).collect();
        csv.row(&cells_ref);
        if let Some(r) = reference {
            let ratio = |key: &str| match (run.bulk.get(key), r.bulk.get(key)) {
                (Some(m), Some(r)) => (m.mean / r.mean, m.stderr / r.mean),
                _ => (f64::NAN, f64::NAN),
            };
            let pair = |key: &str| {
                run.bulk
                    .get(key)
                    .map_or((f64::NAN, f64::NAN), |m| (m.mean, m.stderr))
            };
            let shifted = |key: &str| {
                let (m, e) = pair(key);
                (m - r.bulk.get(key).map_or(f64::NAN, |r| r.mean), e)
            };
            points.push(Point {
                kind: run.kind(),
                stiffness: run.stiffness,
                energies: [
                    ratio("horizontal_ke"),
                    ratio("vertical_ke"),
                    ratio("rotational_ke"),
                ],
                phases: [shifted("takeoff_deg"), shifted("landing_deg")],
                overlap: pair("max_overlap_d"),
            });
        }
    }
    for m in &missing {
        md += &format!("\nNot run yet: {m}.");
    }
    md += "\n";
    csv.write(&out.join("convergence.csv"))?;
    io::write_atomic(&out.join("convergence.md"), md.as_bytes())?;
    let reference_phases = ["takeoff_deg", "landing_deg"].map(|key| {
        reference
            .and_then(|r| r.bulk.get(key))
            .map_or(f64::NAN, |m| m.mean)
    });
    let title = "DEM bulk against k_n (● Bizon t_c/8, □ constant e, × finer step; ± 1 s.e.)";
    super::write_figure(
        &out,
        "convergence",
        crate::plot::convergence::SIZE,
        |root| crate::plot::convergence::draw(root, &points, reference_phases, title),
        |root| crate::plot::convergence::draw(root, &points, reference_phases, title),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean(mean: f64, stderr: f64) -> Option<Mean> {
        Some(Mean { mean, stderr })
    }

    /// The table's departures are m/r − 1 with the two standard errors in quadrature
    /// (relative) and m − r (phases), from the stiffest Bizon run at t_c/8; a scene not yet
    /// run is listed as such.
    #[test]
    fn departures_are_from_the_stiffest_bizon_run() {
        let dir = tempfile::tempdir().unwrap();
        let (models, results) = (dir.path().join("models"), dir.path().join("results"));
        std::fs::create_dir_all(&models).unwrap();
        for (name, k) in [("soft", 5000.0), ("stiff", 1e6), ("later", 2e4)] {
            let text = std::fs::read_to_string("models/dem_convergence_kn_5000.toml")
                .unwrap()
                .replace(
                    "dem_convergence/kn_5000",
                    &format!("dem_convergence/{name}"),
                )
                .replace("stiffness = 5000.0", &format!("stiffness = {k}"));
            std::fs::write(models.join(format!("dem_convergence_{name}.toml")), text).unwrap();
        }
        for (name, ke, phase) in [("soft", 1.2, 40.0), ("stiff", 1.0, 37.0)] {
            let bulk = BulkSummary {
                periods: 40,
                first_period: 10,
                horizontal_ke: mean(ke, 0.03),
                takeoff_deg: mean(phase, 0.3),
                ..Default::default()
            };
            let s = DemSummary {
                bulk: Some(bulk),
                contact_time: 8.0,
                step: 1.0,
                ..Default::default()
            };
            let d = results.join(format!("dem_convergence/{name}"));
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("summary.json"), serde_json::to_string(&s).unwrap()).unwrap();
        }
        convergence_table(&models, &results).unwrap();
        let md = std::fs::read_to_string(results.join("dem_convergence/convergence.md")).unwrap();
        // 1.2/1.0 − 1 = +20 %, error 1.2·√(0.025² + 0.03²) = 4.7 %; 40 − 37 = +3.0 ± 0.42°.
        assert!(md.contains("(+20.0 ± 4.7 %)"), "{md}");
        assert!(md.contains("(+3.0 ± 0.4°)"), "{md}");
        assert!(md.contains("reference `dem_convergence/stiff`"), "{md}");
        assert!(md.contains("Not run yet") && md.contains("dem_convergence_later.toml"));
        for f in FILES {
            assert!(results.join(DIR).join(f).is_file(), "{f}");
        }
    }
}
