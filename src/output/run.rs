//! The folders and files of `granlat run`: every job of a scene's `[ask]`
//! ([`crate::jobs::run()`]) into `out` — the dispersion into `out/` (a sweep: each
//! variant's `out/SLUG/`), the forcing analysis into `…/excite/`, the camera round trip
//! into `out/camera/`, the simulate job's runs and figures as `granlat simulate` writes
//! them.

use super::{OutputError, Said};
use crate::io::claim::{self, ClaimError};
use crate::jobs::{Job, JobOutcome};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// The folder of each lattice of `scene` in `out`: `out` itself, or with a `[sweep]`
/// each variant's `out/SLUG/`, in the order of [`crate::jobs::each`].
pub fn folders(scene: &Scene, out: &Path) -> Vec<PathBuf> {
    crate::jobs::each(scene)
        .iter()
        .map(|e| e.slug.map_or(out.to_path_buf(), |s| out.join(s)))
        .collect()
}

/// Claim the outputs `job` of `scene` (read from `file`) writes into `out`
/// ([`crate::io::claim`]; `overwrite` replaces what another command or input wrote).
pub fn claim(
    scene: &Scene,
    job: Job,
    file: &Path,
    out: &Path,
    overwrite: bool,
) -> Result<(), ClaimError> {
    let take = |dir: &Path, files: &[&str], by: &str| claim::claim(dir, files, by, file, overwrite);
    let dirs = folders(scene, out);
    match job {
        Job::Dispersion => dirs
            .iter()
            .try_for_each(|d| take(d, super::dispersion::FILES, "dispersion")),
        Job::Excite | Job::Chart => dirs
            .iter()
            .try_for_each(|d| take(&d.join("excite"), super::excite::FILES, "excite")),
        Job::Camera => take(&out.join("camera"), super::roundtrip::FILES, "run"),
        Job::Simulate => {
            take(out, super::simulate::FIGURES, "simulate")?;
            dirs.iter()
                .try_for_each(|d| take(d, super::simulate::RUN_FILES, "simulate"))
        }
    }
}

/// Write what one job of `scene` computed into `out` (`trajectory`: the simulate job's
/// trajectory/ too); says what it did.
pub fn write(
    scene: &Scene,
    out: &Path,
    outcome: &JobOutcome,
    trajectory: bool,
) -> Result<Said, OutputError> {
    let mut said = Said::default();
    let dirs = folders(scene, out);
    let lattices = crate::jobs::each(scene);
    match outcome {
        JobOutcome::Dispersion(runs) => {
            for ((e, dir), run) in lattices.iter().zip(&dirs).zip(runs) {
                said.extend(super::dispersion::write(e.scene, run, dir)?);
            }
        }
        JobOutcome::Excite(runs) => {
            for ((e, dir), run) in lattices.iter().zip(&dirs).zip(runs) {
                said.extend(super::excite::write(
                    &e.scene.name,
                    run,
                    &dir.join("excite"),
                )?);
            }
        }
        JobOutcome::Camera(rt) => {
            let camera = out.join("camera");
            said.notes
                .push(super::roundtrip::write(&scene.name, rt, &camera)?);
        }
        JobOutcome::Simulate(runs) => {
            let reports = super::simulate::write_runs(scene, runs, out, trajectory)?;
            said.lines.extend(reports.into_iter().map(|r| r.line));
        }
        JobOutcome::Skipped(_) => {}
    }
    Ok(said)
}
