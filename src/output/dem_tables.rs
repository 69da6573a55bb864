//! Tables over the DEM scenes of a models folder, from their last runs in a results
//! folder (as `granlat reproduce` writes them): dem_status.md (each run judged by
//! [`crate::dem::verdict`]), dem_wavelength.csv/.md/.png (the wavelength against the
//! drive frequency); the groups of runs drawn together are [`super::dem_groups`].

use super::dem::DemSummary;
use super::OutputError;
use crate::dem::scene::{is_dem_text, wavelength_over_depth, DemScene};
use crate::dem::verdict::{judge, Series};
use crate::io::{self, num, Csv};
use std::path::{Path, PathBuf};

/// The DEM scene files (a `[dem]` table) of a folder, sorted by name.
pub fn dem_scene_files(models: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(models)
        .map_err(|e| {
            OutputError::Input(format!("cannot list scenes in {}: {e}", models.display()))
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "toml")
                && std::fs::read_to_string(p).is_ok_and(|t| is_dem_text(&t))
        })
        .collect();
    files.sort();
    Ok(files)
}

fn load(file: &Path) -> Result<DemScene, OutputError> {
    DemScene::load(file).map_err(|e| OutputError::Input(e.to_string()))
}

/// A run's melting.csv (empty when missing or unreadable).
pub fn read_series(path: &Path) -> Series {
    Series::parse(&std::fs::read_to_string(path).unwrap_or_default())
}

/// Collect the `dem_wavelength_*` scenes' measured wavelengths (from their
/// summary.json under `results`) into dem_wavelength.csv/.md/.png against
/// λ/H = 1.0 + 1.1 f*^(−1.32). Scenes not yet run are listed as such.
pub fn wavelength_table(models: &Path, results: &Path) -> Result<(), OutputError> {
    let files: Vec<PathBuf> = dem_scene_files(models)?
        .into_iter()
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("dem_wavelength_"))
        })
        .collect();
    if files.is_empty() {
        return Ok(());
    }
    let mut csv = Csv::new(&[
        "scene",
        "drive_hz",
        "stiffness",
        "f_star",
        "lambda_over_h_measured",
        "lambda_over_h_predicted",
        "lambda_mm",
        "frames",
    ]);
    let mut md = String::from("# Pattern wavelength against drive frequency (DEM)\n\n\
        Written by `granlat reproduce` from the `dem_wavelength_*` scenes' summary.json. λ from the \
        ring of the height maps' structure factor (S-weighted mean |k| over the half-maximum ring of \
        the azimuthal average), against Umbanhowar et al.'s λ/H = 1.0 + 1.1 f*^(−1.32), f* = f_d √(H/g).\n\n\
        | scene | f_d (Hz) | k_n (m g/d) | f* | λ/H measured | λ/H predicted | ratio |\n|---|---|---|---|---|---|---|\n");
    let mut points = Vec::new();
    for f in &files {
        let scene = load(f)?;
        let h = scene.dem.layer.thickness;
        let pred = wavelength_over_depth(scene.f_star());
        // The columns every row shares: scene, f_d, k_n, f*.
        let lead = format!(
            "| `{}` | {} | {} | {:.3} |",
            scene.name,
            scene.dem.plate.drive_hz,
            scene.dem.grains.stiffness,
            scene.f_star()
        );
        let summary = DemSummary::read(&results.join(&scene.name));
        let lam = summary.as_ref().and_then(|s| s.analysis.wavelength_d);
        let frames = summary
            .as_ref()
            .and_then(|s| s.analysis.frames)
            .unwrap_or(0);
        match lam {
            Some(l) => {
                csv.row(&[
                    &scene.name,
                    &num(scene.dem.plate.drive_hz),
                    &num(scene.dem.grains.stiffness),
                    &num(scene.f_star()),
                    &num(l / h),
                    &num(pred),
                    &num(l * scene.dem.grains.diameter_mm),
                    &frames,
                ]);
                md += &format!("{lead} {:.2} | {pred:.2} | {:.2} |\n", l / h, l / h / pred);
                points.push((scene.f_star(), l / h, scene.dem.grains.stiffness));
            }
            None => {
                md += &format!(
                    "{lead} not run yet (`granlat dem {}`) | {pred:.2} | |\n",
                    f.display()
                );
            }
        }
    }
    csv.write(&results.join("dem_wavelength.csv"))?;
    io::write_atomic(&results.join("dem_wavelength.md"), md.as_bytes())?;
    let png = crate::plot::pattern::wavelength_plot(&points)?;
    io::write_atomic(&results.join("dem_wavelength.png"), &png)?;
    Ok(())
}

/// results/dem_status.md: what each DEM scene's last run shows, judged by the criteria
/// of [`crate::dem::verdict`].
///
/// `checked` are the groups' tables of predicted against measured ([`super::dem_groups::group_figures`]),
/// appended at the end.
pub fn status_table(models: &Path, results: &Path, checked: &[String]) -> Result<(), OutputError> {
    let files = dem_scene_files(models)?;
    if files.is_empty() {
        return Ok(());
    }
    let mut md = String::from(
        "# What the bundled DEM reproduces (from the last runs)\n\n\
         Written by `granlat reproduce` from each DEM scene's `summary.json` and `melting.csv`; \
         criteria: wavelength within 25 % of λ/H = 1 + 1.1 f*^(−1.32); tracking reliable with at \
         least 3 x 3 sites and at most 30 % of site-frames missing; a square lattice when the \
         tracked frames' mean Ψ₄ ≥ 0.7 and the tracked lattice's sides agree within 5 % and its angle within 5° of 90°; melting after a friction switch when γ_M over the last ten \
         drive periods exceeds 0.1 and twice its value over the ten periods before the switch \
         (judged only when tracking is reliable from ten periods before the switch on).\n\n\
         | scene | grains | wall time | λ (d): measured / predicted | lattice | verdict |\n|---|---|---|---|---|---|\n",
    );
    for f in &files {
        let scene = load(f)?;
        let dir = results.join(&scene.name);
        let Some(sum) = DemSummary::read(&dir) else {
            md += &format!(
                "| `{}` | {} | not run yet | | | run `granlat dem {}` |\n",
                scene.name,
                scene.grain_count(),
                f.display()
            );
            continue;
        };
        // The same scene run by LAMMPS and read back (`--from-lammps`), beside it.
        let lammps = lammps_dir(results, &scene.name);
        let runs = std::iter::once((dir, sum, "")).chain(
            DemSummary::read(&lammps)
                .filter(|s| s.engine.as_deref() == Some("lammps"))
                .map(|s| (lammps, s, " (LAMMPS)")),
        );
        for (dir, sum, engine) in runs {
            let a = &sum.analysis;
            let melting = read_series(&dir.join("melting.csv"));
            let status = judge(a, &melting, scene.dem.plate.drive_hz);
            let status = match &scene.dem.schedule {
                Some(s) => status.with_friction_after(s.plate_friction_after),
                None => status,
            };
            md += &format!(
            "| `{}`{engine} | {} | {:.0} s ({:.0} ns/grain-step, {} threads) | {:.1} / {:.1} | {} | {} |\n",
            scene.name,
            sum.grains,
            sum.wall_s,
            sum.ns_per_particle_step,
            sum.threads,
            a.wavelength_d.unwrap_or(f64::NAN),
            a.wavelength_predicted_d.unwrap_or(f64::NAN),
            status.lattice_text(),
            status.verdict_text()
        );
        }
    }
    md += &grain_path_section(&files, results)?;
    md += &f_bz_section(&files, results)?;
    for c in checked {
        md += c;
    }
    io::write_atomic(&results.join("dem_status.md"), md.as_bytes())?;
    Ok(())
}

/// Where `granlat dem SCENE --from-lammps DIR` writes by default: results/NAME_lammps.
pub fn lammps_dir(results: &Path, name: &str) -> PathBuf {
    results.join(format!("{name}_lammps"))
}

/// An optional number with `digits` decimals, "—" without it.
fn opt(x: Option<f64>, digits: usize) -> String {
    x.filter(|v| v.is_finite())
        .map_or("—".into(), |v| format!("{v:.digits$}"))
}

/// The runs that kept their strobes' grains: the lattice measured on the grains
/// against the camera's on the same run (`analysis.grain_path`), and which one each
/// run's trajectory/ holds.
fn grain_path_section(files: &[PathBuf], results: &Path) -> Result<String, OutputError> {
    let mut rows = String::new();
    // Runs where the grains miss fewer site-frames; give f_BZ the smaller error; the
    // camera does.
    let (mut runs, mut tally) = (0, [0usize; 3]);
    for f in files {
        let scene = load(f)?;
        let Some(sum) = DemSummary::read(&results.join(&scene.name)) else {
            continue;
        };
        let Some(recorded) = &sum.analysis.grain_path else {
            continue;
        };
        // Both paths fitted now, by this version's `fit`, from the committed
        // trajectories; the missing fractions as the run's analysis counted them.
        let dir = results.join(&scene.name);
        let grains_from = sum.analysis.peaks_from.as_deref() == Some("grains");
        let (gdir, cdir) = if grains_from {
            ("trajectory", "trajectory_camera")
        } else {
            ("trajectory_grains", "trajectory")
        };
        let read = |d: &str| crate::trajectory::Trajectory::read(&dir.join(d)).ok();
        let (Some(gt), Some(ct)) = (read(gdir), read(cdir)) else {
            continue;
        };
        let fitted = |t: &crate::trajectory::Trajectory| {
            crate::fit::fit(t).map_or((None, None), |r| (Some(r.f_bz.value), Some(r.f_bz.stderr)))
        };
        let ((fg, eg), (fc, ec)) = (fitted(&gt), fitted(&ct));
        let g = crate::dem::analysis::GrainPathRecord {
            f_bz_camera_hz: fc,
            f_bz_camera_stderr_hz: ec,
            f_bz_grains_hz: fg,
            f_bz_grains_stderr_hz: eg,
            rms_difference_a: crate::dem::analysis::rms_difference(&ct, &gt),
            ..recorded.clone()
        };
        let err = |v: Option<f64>, e: Option<f64>| match (v, e) {
            (Some(v), Some(e)) => format!("{v:.2} ± {e:.2} ({:.0} %)", 100.0 * e / v.abs()),
            _ => "no fit".into(),
        };
        // Which path misses fewer site-frames, which gives f_BZ the smaller relative
        // error (within EQUAL_WITHIN of each other: equal).
        let rel =
            |v: Option<f64>, e: Option<f64>| v.zip(e).map_or(f64::INFINITY, |(v, e)| e / v.abs());
        let which = |grains: f64, camera: f64| {
            if grains.is_infinite() && camera.is_infinite() {
                "—"
            } else if (grains - camera).abs() <= EQUAL_WITHIN * grains.min(camera) {
                "equal"
            } else if grains < camera {
                "grains"
            } else {
                "camera"
            }
        };
        let fewer = which(g.missing_fraction_grains, g.missing_fraction_camera);
        let precise = which(
            rel(g.f_bz_grains_hz, g.f_bz_grains_stderr_hz),
            rel(g.f_bz_camera_hz, g.f_bz_camera_stderr_hz),
        );
        runs += 1;
        tally[0] += (fewer == "grains") as usize;
        tally[1] += (precise == "grains") as usize;
        tally[2] += (precise == "camera") as usize;
        rows += &format!(
            "| `{}` | {} | {:.3} | {:.0} % / {:.0} % | {} | {} | {fewer} | {precise} |\n",
            scene.name,
            sum.analysis.peaks_from.as_deref().unwrap_or("camera"),
            g.rms_difference_a,
            100.0 * g.missing_fraction_camera,
            100.0 * g.missing_fraction_grains,
            err(g.f_bz_camera_hz, g.f_bz_camera_stderr_hz),
            err(g.f_bz_grains_hz, g.f_bz_grains_stderr_hz),
        );
    }
    if runs == 0 {
        return Ok(String::new());
    }
    Ok(format!(
        "\n## Peaks from the grains against the camera\n\n\
         The same tracked sites measured two ways on each run that kept its strobes' grains \
         (its trajectory/ and trajectory_grains/ or trajectory_camera/, both fitted by this \
         version; the missing fractions from `analysis.grain_path` of summary.json): the \
         camera's peaks in the height maps, and \
         the height-weighted centre of mass of the grains above the bed within a/2 of each \
         site. Compared: which misses fewer site-frames (a missing one holds the site's last \
         value, which biases γ_M and the spectra), and which gives f_BZ the smaller relative \
         standard error (\"equal\" within {:.0} % of each other). Of {runs} runs, the grains \
         miss fewer site-frames in {}; f_BZ is more precise from the grains in {} and from \
         the camera in {}. `[dem.camera] peaks` chooses what trajectory/ holds (default \
         \"grains\", the other path beside it in trajectory_camera/ or trajectory_grains/; \
         runs analysed before the choice existed hold the camera's).\n\n\
         | scene | trajectory/ from | rms difference (a) | site-frames missing: camera / grains | f_BZ from the camera (Hz) | f_BZ from the grains (Hz) | fewer missing | more precise f_BZ |\n|---|---|---|---|---|---|---|---|\n{rows}",
        100.0 * EQUAL_WITHIN,
        tally[0],
        tally[1],
        tally[2]
    ))
}

/// Relative difference within which two paths' missing fractions or f_BZ errors count
/// as equal.
const EQUAL_WITHIN: f64 = 0.1;

/// Relative standard error of f_BZ below which a DEM run's f_BZ counts as measured.
pub const F_BZ_TARGET: f64 = 0.1;
/// Fewest (1,1)_T dispersion points for a measured f_BZ.
pub const F_BZ_POINTS: u64 = 3;
/// The paper's f_BZ range (Hz): its experiment, as Γ and f_d vary over the squares.
pub const PAPER_F_BZ_HZ: [f64; 2] = [1.5, 2.5];

/// f_BZ fitted now to every DEM run's trajectory/, judged against the target of a
/// measured f_BZ and the paper's range.
fn f_bz_section(files: &[PathBuf], results: &Path) -> Result<String, OutputError> {
    let mut rows = String::new();
    for f in files {
        let scene = load(f)?;
        let dir = results.join(&scene.name);
        let Some(sum) = DemSummary::read(&dir) else {
            continue;
        };
        // Fitted now, by this version's `fit`, from the committed trajectory.
        let Ok(traj) = crate::trajectory::Trajectory::read(&dir.join("trajectory")) else {
            continue;
        };
        let record = traj.samples() as f64 / traj.sample_hz;
        let fit = crate::fit::fit(&traj);
        let (points, f_bz, e) = match &fit {
            Ok(r) => (
                r.points.len() as u64,
                Some(r.f_bz.value),
                Some(r.f_bz.stderr),
            ),
            Err(_) => (0, None, None),
        };
        let rel = f_bz.zip(e).map(|(v, e)| e / v.abs());
        let measured = points >= F_BZ_POINTS && rel.is_some_and(|r| r < F_BZ_TARGET);
        let verdict = match (measured, f_bz, &fit) {
            (_, _, Err(why)) => format!("no fit: {why}"),
            (true, Some(v), _) => {
                let [lo, hi] = PAPER_F_BZ_HZ;
                let e = e.unwrap_or(0.0);
                format!(
                    "measured; {} the paper's {lo}–{hi} Hz",
                    if v + 3.0 * e < lo || v - 3.0 * e > hi {
                        "outside (by more than 3 σ)"
                    } else {
                        "consistent with"
                    }
                )
            }
            _ => format!(
                "NOT measured (needs ≥ {F_BZ_POINTS} points and < {:.0} %)",
                100.0 * F_BZ_TARGET
            ),
        };
        rows += &format!(
            "| `{}` | {} | {} | {} | {} ± {} | {} | {} |\n",
            scene.name,
            sum.analysis.peaks_from.as_deref().unwrap_or("camera"),
            opt(Some(record), 2),
            points,
            opt(f_bz, 2),
            opt(e, 2),
            rel.map_or("—".into(), |r| format!("{:.0} %", 100.0 * r)),
            verdict
        );
    }
    if rows.is_empty() {
        return Ok(String::new());
    }
    Ok(format!(
        "\n## f_BZ from the DEM\n\n\
         `granlat fit` on each run's trajectory/, by this version (a run's own fit.json is \
         from the version that analysed it): f_BZ from the (1,1)_T dispersion points the \
         record resolves. Measured when at least {F_BZ_POINTS} points \
         give f_BZ to better than {:.0} %; then compared with the paper's {}–{} Hz (its \
         experiment, over the range of Γ and f_d where squares form). Runs with a friction switch mix two states.\n\n\
         | scene | trajectory/ from | record (s) | (1,1)_T points | f_BZ (Hz) | relative error | verdict |\n|---|---|---|---|---|---|---|\n{rows}",
        100.0 * F_BZ_TARGET,
        PAPER_F_BZ_HZ[0],
        PAPER_F_BZ_HZ[1]
    ))
}
