//! `granlat bench fit`: the joint spring fit (k1/m and k2/m, `fit::fit_springs`) of
//! thermal 34 x 34 records of 2048 frames on the three boundaries, against the truth.

use super::{machine, median_seconds, update_section};
use granlat::fit::fit_springs;
use granlat::simulation::Simulation;
use std::path::PathBuf;

/// Arguments of `granlat bench fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Lattice side n (n x n sites).
    #[arg(long, default_value_t = 34, value_parser = clap::value_parser!(u32).range(4..=64))]
    pub size: u32,
    /// Frames of each record (at 16 Hz).
    #[arg(long, default_value_t = 2048, value_parser = clap::value_parser!(u32).range(128..=16384))]
    pub frames: u32,
    /// Timed fits per boundary (the median is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
    pub repeats: u32,
    /// Folder for performance.md.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// The truth of the records: f_BZ (Hz) and k2/k1.
const F_BZ_HZ: f64 = 2.0;
const RATIO: f64 = 0.37;

/// Make each record, time its fit and record the table.
pub fn run(args: &Args) -> Result<(), String> {
    let (n, frames) = (args.size as usize, args.frames as usize);
    let k1_true = (std::f64::consts::PI * F_BZ_HZ).powi(2);
    let mut rows = String::new();
    for boundary in ["periodic", "fixed", "free"] {
        let text = format!(
            "name = \"bench_fit\"\n[lattice]\nsize = {n}\nboundary = \"{boundary}\"\n\
             [coupling]\nf_bz_hz = {F_BZ_HZ}\nnext_nearest_ratio = {RATIO}\n[damping]\nrate = 0.3\n\
             [bath]\ntemperature = 0.01\nseed = 31\n[initial]\nthermal = true\nseed = 32\n\
             [run]\nduration = {}\nsample_hz = 16.0\n",
            (frames - 1) as f64 / 16.0
        );
        let scene =
            granlat::scene::Scene::from_toml_str(&text, "bench fit").map_err(|e| e.to_string())?;
        let mut sim = Simulation::from_scene(&scene).map_err(|e| e.to_string())?;
        sim.modal = true;
        eprintln!("bench fit: {boundary} {n} x {n} record of {frames} frames (modal tier)");
        let traj = sim
            .run(&mut granlat::dynamics::integrate::Recorder::default())
            .map_err(|e| e.to_string())?
            .trajectory;
        let mut fit = None;
        let seconds = median_seconds(args.repeats as usize, || {
            fit = Some(fit_springs(&traj));
        });
        let fit = fit
            .expect("median_seconds runs at least once")
            .map_err(|e| format!("{boundary}: {e}"))?;
        let k1 = fit.k1_over_m;
        let ratio = fit.ratio.map_or("unresolved".to_string(), |r| {
            format!("{:.4} ± {:.4}", r.value, r.stderr)
        });
        rows.push_str(&format!(
            "| {boundary} | {} | **{seconds:.2}** | {:.3} ± {:.3} ({:+.1} σ) | {ratio} |\n",
            fit.points.len(),
            k1.value,
            k1.stderr,
            (k1.value - k1_true) / k1.stderr,
        ));
        eprintln!("bench fit: {boundary}: {seconds:.2} s");
    }
    let body = format!(
        "## Joint spring fit (k1/m, k2/m)\n\nCommand: `cargo run --release -- bench fit --size {n} --frames {frames} --repeats {}`  \n\
         Machine: {}, {} rayon threads\n\n\
         `fit_springs` on thermal {n} x {n} records of {frames} frames at 16 Hz (modal tier; f_BZ = {F_BZ_HZ} Hz, \
         k1/m = {k1_true:.3} s⁻², k2/k1 = {RATIO}, γ = 0.3 s⁻¹), median of {} fits. Periodic: a Whittle fit per \
         Bloch mode on the symmetry lines. Fixed and free: the normal modes at a trial ratio (dense eigenvectors), \
         every modal coordinate projected (a samples x dof x modes product) and fitted, search rounds on about 256 \
         modes until the ratio settles, then all modes. Target (issue 15): seconds.\n\n\
         | boundary | modes fitted | seconds | k1/m (s⁻²) | k2/k1 |\n|---|---|---|---|---|\n{rows}",
        args.repeats,
        machine(),
        rayon::current_num_threads(),
        args.repeats,
    );
    update_section(&args.out.join("performance.md"), "fit", &body)?;
    println!("{body}");
    Ok(())
}
