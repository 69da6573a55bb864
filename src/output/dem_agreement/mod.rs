//! results/dem_lammps_agreement/: the bundled DEM against LAMMPS on one driven layer
//! (issue 45 item 3a; the 4 x 4 lattice of item 3b in [`lattice`]), over the
//! `dem_lammps_agreement_*` scenes — one seed each, run by both engines (results/NAME/
//! natively, results/NAME_lammps/ read back from LAMMPS with `granlat dem NAME
//! --from-lammps DIR`). Written by `granlat reproduce --tables`:
//! agreement.csv (every run's bulk means), agreement.md (per engine the mean over its
//! seeds and their spread, the difference against the tolerance and against the seeds'
//! combined error; then the lattice's section), lattice.csv and com_profile.png/.svg
//! ([`crate::plot::agreement`]). The plan with what was expected before the runs is
//! plan.md there.
//!
//! Per observable x and engine e with seeds s = 1..n: the engine's mean x̄_e, the seeds'
//! spread σ_e (sample standard deviation), the mean's error σ_e/√n; the difference
//! Δ = x̄_lammps − x̄_native agrees within the tolerance when |Δ| ≤ tol and within chaos
//! when |Δ| ≤ 2 √(σ_n²/n_n + σ_l²/n_l).

use super::dem::DemSummary;
use super::dem_tables::{dem_scene_files, lammps_dir};
use super::OutputError;
use crate::dem::bulk::{moments, profile_phase_deg, BulkSummary, PROFILE_BINS};
use crate::dem::scene::DemScene;
use crate::io::{self, num, Csv};
use crate::plot::agreement::Profile;
use std::path::Path;

pub mod lattice;

/// The folder under the results folder.
pub const DIR: &str = "dem_lammps_agreement";

/// What [`agreement_table`] writes into [`DIR`].
pub const FILES: &[&str] = &[
    "agreement.csv",
    "agreement.md",
    "com_profile.png",
    "com_profile.svg",
    "lattice.csv",
];

/// The scenes of the study.
const PREFIX: &str = "dem_lammps_agreement_";

/// The scalar observables: (summary.json key, heading, unit, tolerance, relative).
const OBSERVABLES: [(&str, &str, &str, f64, bool); 6] = [
    ("takeoff_deg", "take-off phase", "°", 2.0, false),
    ("landing_deg", "landing phase", "°", 2.0, false),
    (
        "horizontal_ke",
        "horizontal KE per grain",
        "m g d",
        0.05,
        true,
    ),
    ("vertical_ke", "vertical KE per grain", "m g d", 0.05, true),
    (
        "rotational_ke",
        "rotational KE per grain",
        "m g d",
        f64::NAN,
        true,
    ),
    ("com_apex_d", "COM apex", "d", f64::NAN, false),
];

/// The COM profile's tolerance: this fraction of the layer's depth, in every bin.
const PROFILE_TOLERANCE: f64 = 0.02;

/// The mean over seeds, the seeds' spread (sample standard deviation; 0 with one seed)
/// and the seeds counted, of the finite values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverSeeds {
    /// Mean of the seeds' values.
    pub mean: f64,
    /// Their sample standard deviation.
    pub spread: f64,
    /// How many seeds.
    pub seeds: usize,
}

impl OverSeeds {
    /// Of `values` (non-finite ones left out); None without any.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<OverSeeds> {
        let (seeds, mean, var) = moments(values)?;
        Some(OverSeeds {
            mean,
            spread: var.sqrt(),
            seeds,
        })
    }

    /// The error of the mean, σ/√n.
    pub fn error(&self) -> f64 {
        self.spread / (self.seeds as f64).sqrt()
    }
}

/// Engine B's mean against engine A's: (Δ = B − A, twice the combined error of the two
/// means) — Δ within the second is agreement within the seeds' chaos.
pub fn difference(a: OverSeeds, b: OverSeeds) -> (f64, f64) {
    (b.mean - a.mean, 2.0 * a.error().hypot(b.error()))
}

/// A result folder of a study's scene and the command that makes it.
pub(crate) type RunDir = (std::path::PathBuf, &'static str);

/// The scenes of `models` whose file names start with `prefix`, each with its two
/// result folders: granlat's (results/NAME/) and the LAMMPS read-back's
/// (results/NAME_lammps/), and the command that makes each.
pub(crate) fn study_scenes(
    models: &Path,
    results: &Path,
    prefix: &str,
) -> Result<Vec<(DemScene, [RunDir; 2])>, OutputError> {
    let mut scenes = Vec::new();
    for f in dem_scene_files(models)? {
        let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        if !stem.starts_with(prefix) {
            continue;
        }
        let scene = DemScene::load(&f).map_err(|e| OutputError::Input(e.to_string()))?;
        let dirs = [
            (results.join(&scene.name), "granlat dem"),
            (
                lammps_dir(results, &scene.name),
                "granlat dem --from-lammps",
            ),
        ];
        scenes.push((scene, dirs));
    }
    Ok(scenes)
}

/// One engine's runs of the study: (scene, bulk).
type Runs = Vec<(String, BulkSummary)>;

/// Write the study's tables and figure from the runs under `results`; nothing when
/// models/ has no `dem_lammps_agreement_*` scene. Runs not yet made are listed as such.
pub fn agreement_table(models: &Path, results: &Path) -> Result<(), OutputError> {
    let (mut native, mut lammps, mut missing): (Runs, Runs, Vec<String>) = Default::default();
    let mut depth = f64::NAN;
    let mut plate = Vec::new();
    for (scene, [native_dir, lammps_dir]) in study_scenes(models, results, PREFIX)? {
        depth = scene.dem.layer.thickness;
        let p = scene.params();
        plate = (0..=360)
            .map(|deg| (deg as f64, p.amplitude * (deg as f64).to_radians().sin()))
            .collect();
        for ((dir, how), runs) in [(native_dir, &mut native), (lammps_dir, &mut lammps)] {
            match DemSummary::read(&dir).and_then(|s| s.bulk) {
                Some(b) if b.com_profile_d.len() == PROFILE_BINS => {
                    runs.push((scene.name.clone(), b))
                }
                _ => missing.push(format!("{} ({how})", dir.display())),
            }
        }
    }
    let lattice_runs = lattice::runs(models, results)?;
    if native.is_empty()
        && lammps.is_empty()
        && missing.is_empty()
        && lattice_runs.missing.is_empty()
    {
        return Ok(());
    }
    let out = results.join(DIR);
    io::ensure_dir(&out)?;
    write_csv(&out, &native, &lammps)?;
    lattice::write_csv(&out, &lattice_runs)?;
    let (pn, pl) = (profile(&native), profile(&lammps));
    // Per phase, (Δ, chaos) where both engines have the phase.
    let gaps: Vec<Option<(f64, f64)>> = pn
        .iter()
        .zip(&pl)
        .map(|(a, l)| Some(difference((*a)?, (*l)?)))
        .collect();
    let md = report(&native, &lammps, &gaps, &missing, depth) + &lattice::section(&lattice_runs);
    io::write_atomic(&out.join("agreement.md"), md.as_bytes())?;
    let profiles: Vec<Profile> = [("granlat", &native, &pn), ("LAMMPS", &lammps, &pl)]
        .into_iter()
        .filter(|(_, runs, _)| !runs.is_empty())
        .map(|(engine, runs, over_seeds)| Profile {
            label: format!("{engine} ({} seeds; band ± the seeds' spread)", runs.len()),
            points: over_seeds
                .iter()
                .enumerate()
                .map(|(b, s)| {
                    let phase = profile_phase_deg(b);
                    s.map_or((phase, f64::NAN, 0.0), |s| (phase, s.mean, s.spread))
                })
                .collect(),
        })
        .collect();
    let difference = crate::plot::agreement::Difference {
        label: "LAMMPS − granlat (mean over seeds)".into(),
        points: gaps
            .iter()
            .enumerate()
            .map(|(b, g)| {
                let (d, chaos) = g.unwrap_or((f64::NAN, 0.0));
                (profile_phase_deg(b), d, chaos)
            })
            .collect(),
        tolerance: PROFILE_TOLERANCE * depth,
    };
    let shown = (!native.is_empty() && !lammps.is_empty()).then_some(&difference);
    let title = "Centre of mass against drive phase: granlat and LAMMPS, same scene";
    super::write_figure(
        &out,
        "com_profile",
        crate::plot::agreement::SIZE,
        |root| crate::plot::agreement::draw(root, &profiles, &plate, shown, title),
        |root| crate::plot::agreement::draw(root, &profiles, &plate, shown, title),
    )
}

/// Per phase bin, the seeds' COM height over `runs`.
fn profile(runs: &Runs) -> Vec<Option<OverSeeds>> {
    (0..PROFILE_BINS)
        .map(|b| OverSeeds::of(runs.iter().map(|r| r.1.com_profile_d[b])))
        .collect()
}

/// agreement.csv: one row per run, its engine, the observables' means and standard
/// errors, then the COM profile.
fn write_csv(out: &Path, native: &Runs, lammps: &Runs) -> Result<(), OutputError> {
    let mut heads: Vec<String> = vec!["scene".into(), "engine".into()];
    for o in OBSERVABLES {
        heads.push(o.0.into());
        heads.push(format!("{}_stderr", o.0));
    }
    heads.extend((0..PROFILE_BINS).map(|b| format!("com_d_bin{b:02}")));
    let refs: Vec<&str> = heads.iter().map(String::as_str).collect();
    let mut csv = Csv::new(&refs);
    for (engine, runs) in [("granlat", native), ("lammps", lammps)] {
        for (scene, b) in runs {
            let mut cells = vec![scene.clone(), engine.to_string()];
            for o in OBSERVABLES {
                let m = b.get(o.0);
                cells.push(num(m.map_or(f64::NAN, |m| m.mean)));
                cells.push(num(m.map_or(f64::NAN, |m| m.stderr)));
            }
            cells.extend(b.com_profile_d.iter().map(|&z| num(z)));
            let r: Vec<&dyn std::fmt::Display> =
                cells.iter().map(|c| c as &dyn std::fmt::Display).collect();
            csv.row(&r);
        }
    }
    Ok(csv.write(&out.join("agreement.csv"))?)
}

/// agreement.md's text (module docs).
fn report(
    native: &Runs,
    lammps: &Runs,
    gaps: &[Option<(f64, f64)>],
    missing: &[String],
    depth: f64,
) -> String {
    let mut md = String::from(
        "# The bundled DEM against LAMMPS on one driven layer\n\n\
         Written by `granlat reproduce --tables` from the `dem_lammps_agreement_*` runs \
         (summary.json `bulk`: means over the drive periods after the first 4) — each seed \
         run natively (results/NAME/) and by LAMMPS from the exported deck \
         (results/NAME_lammps/). Per engine: the mean over its seeds ± the seeds' spread \
         (sample standard deviation); Δ = LAMMPS − granlat; \"chaos\" is twice the combined \
         error of the two means (spread/√seeds each): a Δ inside it is no difference the \
         seeds can resolve. What was expected before the runs: plan.md.\n\n",
    );
    md += &format!(
        "Runs: granlat {} ({}), LAMMPS {} ({}).\n\n",
        native.len(),
        names(native),
        lammps.len(),
        names(lammps)
    );
    md += "| observable | granlat | LAMMPS | Δ | tolerance | within tolerance | chaos (2σ) | within chaos |\n\
           |---|---|---|---|---|---|---|---|\n";
    for (key, heading, unit, tol, relative) in OBSERVABLES {
        let a = OverSeeds::of(native.iter().filter_map(|r| r.1.get(key)).map(|m| m.mean));
        let b = OverSeeds::of(lammps.iter().filter_map(|r| r.1.get(key)).map(|m| m.mean));
        let (Some(a), Some(b)) = (a, b) else {
            md += &format!("| {heading} ({unit}) | — | — | — | — | — | — | — |\n");
            continue;
        };
        let (d, chaos) = difference(a, b);
        let shown = |x: f64| {
            if relative {
                format!("{:+.1} %", 100.0 * x / a.mean)
            } else {
                format!("{x:+.2} {unit}")
            }
        };
        let tol_text = match (tol.is_finite(), relative) {
            (false, _) => "—".to_string(),
            (true, true) => format!("{:.0} %", 100.0 * tol),
            (true, false) => format!("{tol} {unit}"),
        };
        let within = if !tol.is_finite() {
            "—"
        } else if (if relative { d.abs() / a.mean } else { d.abs() }) <= tol {
            "yes"
        } else {
            "**no**"
        };
        md += &format!(
            "| {heading} ({unit}) | {:.4} ± {:.4} | {:.4} ± {:.4} | {} | {tol_text} | {within} | {} | {} |\n",
            a.mean,
            a.spread,
            b.mean,
            b.spread,
            shown(d),
            shown(chaos).trim_start_matches('+'),
            if d.abs() <= chaos { "yes" } else { "**no**" }
        );
    }
    let bins: Vec<(usize, f64, f64)> = gaps
        .iter()
        .enumerate()
        .filter_map(|(k, g)| g.map(|(d, chaos)| (k, d, chaos)))
        .collect();
    if let Some(&(k, d, chaos)) = bins.iter().max_by(|x, y| x.1.abs().total_cmp(&y.1.abs())) {
        let tol = PROFILE_TOLERANCE * depth;
        let beyond = bins.iter().filter(|b| b.1.abs() > b.2).count();
        let phase = profile_phase_deg(k);
        md +=
            &format!(
            "\nCentre of mass against the drive phase (at {PROFILE_BINS} phases {}° apart, each \
             interpolated per period between the trace's samples, then averaged; \
             com_profile.png): the largest |Δ| is {:.4} d at φ = {phase}° ({:.2} % of the \
             layer's depth {depth} d; tolerance {} %: {}); its chaos there {:.4} d; {beyond} \
             of {} phases differ beyond their chaos.\n",
            360 / PROFILE_BINS,
            d.abs(),
            100.0 * d.abs() / depth,
            100.0 * PROFILE_TOLERANCE,
            if d.abs() <= tol { "within" } else { "**beyond**" },
            chaos,
            bins.len()
        );
    }
    for m in missing {
        md += &format!("\nNot run yet: {m}.");
    }
    md + "\n"
}

fn names(runs: &Runs) -> String {
    runs.iter()
        .map(|r| format!("`{}`", r.0))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeds' statistics: mean, sample spread and the error of the mean; the difference
    /// of two engines and its chaos, 2 √(σ_a²/n_a + σ_b²/n_b).
    #[test]
    fn over_seeds_and_the_difference_of_two_engines() {
        let a = OverSeeds::of([1.0, 2.0, 3.0, f64::NAN]).unwrap();
        assert_eq!((a.mean, a.spread, a.seeds), (2.0, 1.0, 3));
        let b = OverSeeds::of([4.0, 4.0]).unwrap();
        let (d, chaos) = difference(a, b);
        assert_eq!(d, 2.0);
        assert!((chaos - 2.0 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(OverSeeds::of([f64::NAN]), None);
    }
}
