//! `granlat bench observables`: what a lattice run's observables cost beside its
//! integration, on the case of `observables_case.toml` (34 x 34, 200 s at 4 Hz): the
//! integration, γ_M / energies / (1,1)_T powers, and ξ(t), Ψ₄(t) by the site route (the
//! default) and by the image route, with the largest difference of their ξ.

use super::{machine, median_seconds, update_section};
use granlat::scene::Scene;
use granlat::structure::{trajectory_series, Route, SeriesProbe, SERIES_POINTS};
use std::path::PathBuf;
use std::time::Instant;

/// The case's scene text.
pub const CASE: &str = include_str!("observables_case.toml");

/// Arguments of `granlat bench observables`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Timed repeats of each part (the median is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub repeats: u32,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// Time the parts and record them.
pub fn run(args: &Args) -> Result<(), String> {
    let scene = Scene::from_toml_str(CASE, "observables_case.toml").map_err(|e| e.to_string())?;
    let runs = granlat::jobs::simulations(&scene, None).map_err(|e| e.to_string())?;
    let run = runs.first().ok_or("the case has no run")?;
    let repeats = args.repeats as usize;
    let mut integration = Vec::new();
    let mut job = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let r = run.run(&mut Silent).map_err(|e| e.to_string())?;
        job.push(start.elapsed().as_secs_f64());
        integration.push(r.summary.wall_seconds);
        last = Some(r);
    }
    let r = last.ok_or("no run")?;
    let traj = &r.outcome.trajectory;
    let sites = median_seconds(repeats, || {
        trajectory_series(traj, SERIES_POINTS, Route::Sites)
    });
    let image = median_seconds(repeats, || {
        trajectory_series(traj, SERIES_POINTS, Route::Image)
    });
    // One sample's point of the lattice while it is still ordered (the samples before
    // t = 10 s, before γ_M crosses 0.1), on one thread: the cost where ξ and Ψ₄ matter.
    let probe = SeriesProbe::of(traj, Route::Sites);
    let early: Vec<usize> = (0..traj.samples())
        .filter(|&k| traj.time(k) < 10.0)
        .collect();
    let per_point = median_seconds(repeats, || {
        early
            .iter()
            .map(|&k| probe.point(k, traj.time(k), traj.sample(k)).xi)
            .sum::<f64>()
    }) / early.len().max(1) as f64;
    let a = trajectory_series(traj, SERIES_POINTS, Route::Sites);
    let b = trajectory_series(traj, SERIES_POINTS, Route::Image);
    // The render draws a periodic site displaced by at most one box: compare the routes
    // where every site is drawn (|u| < n/2 a); past that (the lattice blown up) the site
    // route wraps every site into the box and sees a liquid, the render loses the sites.
    let half_box = 0.5 * traj.size as f64 * traj.spacing;
    let drawn: Vec<bool> = granlat::structure::stride(traj.samples(), SERIES_POINTS)
        .into_iter()
        .map(|k| traj.sample(k).iter().all(|u| u.abs() < half_box))
        .collect();
    let (mut worst, mut psi, mut compared) = (0.0f64, 0.0f64, 0);
    for ((p, q), _) in a.iter().zip(&b).zip(&drawn).filter(|(_, &d)| d) {
        if q.xi > 0.0 {
            worst = worst.max((p.xi / q.xi - 1.0).abs());
        }
        psi = psi.max((p.psi4 - q.psi4).abs());
        compared += 1;
    }
    let ordered = b
        .iter()
        .zip(&drawn)
        .filter(|(p, &d)| d && p.xi >= 2.0)
        .count();
    let threads = rayon::current_num_threads();
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (integ, job) = (median(&mut integration), median(&mut job));
    let body = format!(
        "## Observables beside the integration\n\nCommand: `cargo run --release -- bench observables`  \n\
         Machine: {}, {threads} rayon threads\n\n\
         Case: src/bench/observables_case.toml (34 x 34 periodic, FM-forced and damped, 200 s at 4 Hz, \
         {} samples; the modal tier). Medians of {repeats}:\n\n\
         | part | s |\n|---|---|\n\
         | integration (the modal tier) | {integ:.3} |\n\
         | the simulate job: integration + γ_M, energies, (1,1)_T powers + ξ, Ψ₄ (site route) | {job:.3} |\n\
         | ξ(t), Ψ₄(t) at {SERIES_POINTS} samples, site route (structure factor x form factor) | {sites:.3} |\n\
         | ξ(t), Ψ₄(t) at {SERIES_POINTS} samples, image route (render + 2W x 2W FFT) | {image:.3} |\n\
         | ξ and Ψ₄ of one sample of the ordered lattice (the {} samples before t = 10 s), site route, one thread | {per_point:.5} |\n\n\
         The site route is **{:.1}x** faster than the image route; its ξ within {:.1e} (relative) of the \
         image route's at the {compared} samples where the render draws every site (|u| < n/2 a; \
         {ordered} of them ordered, ξ ≥ 2 a; of {} samples: past that the linear lattice has blown up, \
         the site route wraps the sites into the box and sees a liquid, the render draws none of them), \
         Ψ₄ equal to {psi:.0e}. The job is {:.2}x its integration.\n",
        machine(),
        traj.samples(),
        early.len(),
        image / sites,
        worst,
        b.len(),
        job / integ,
    );
    update_section(&args.out.join("performance.md"), "observables", &body)?;
    println!("{body}");
    Ok(())
}

/// An observer that sees nothing.
struct Silent;

impl granlat::dynamics::integrate::Observer for Silent {
    fn observe_sample(
        &mut self,
        _: usize,
        _: &granlat::dynamics::State,
    ) -> Result<(), granlat::dynamics::integrate::ObserverStop> {
        Ok(())
    }
}
