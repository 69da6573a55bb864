//! The plan job: which tier answers each job of a scene's `[ask]`, why, and what it
//! will cost (`granlat plan`).

use super::JobError;
use crate::plan::{self, Job, Plan, Tier};
use crate::scene::Scene;

/// Plan every job of `scene`'s `[ask]` (in the order [`super::run()`] does them), with
/// `simulate_tier` forced on the simulate job; the first job that cannot be answered is
/// the error, before any work.
///
/// ```
/// use granlat::jobs::{self, Job, Tier};
/// use granlat::scene::Scene;
///
/// // A fixed 6 x 6 lattice with a run: dispersion and simulate by default.
/// let scene = Scene::from_toml_str(
///     "name = \"p\"\n[lattice]\nsize = 6\nboundary = \"fixed\"\n\
///      [coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.2\n\
///      [initial]\nmode_k_index = 1\nmode_amplitude = 0.01\n\
///      [run]\nduration = 10.0\nsample_hz = 16.0\n",
///     "p.toml",
/// )?;
/// let plans = jobs::plan(&scene, None)?;
/// assert_eq!(plans.iter().map(|p| p.job).collect::<Vec<_>>(), [Job::Dispersion, Job::Simulate]);
/// // Fixed walls: no Bloch waves, so the dense modes (tier 1) answer the dispersion.
/// assert_eq!(plans[0].tier, Tier::Modal);
/// // A linear lattice's run is exact mode by mode; the ODE tier only when forced.
/// assert_eq!(plans[1].tier, Tier::Modal);
/// assert_eq!(jobs::plan(&scene, Some(Tier::Lattice))?[1].tier, Tier::Lattice);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan(scene: &Scene, simulate_tier: Option<Tier>) -> Result<Vec<Plan>, JobError> {
    plan::jobs(scene)
        .into_iter()
        .map(|job| {
            let force = (job == Job::Simulate).then_some(simulate_tier).flatten();
            Ok(plan::plan(scene, job, force)?)
        })
        .collect()
}
