//! `granlat simulate SCENE`: integrate the lattice ODEs and write the trajectory, the
//! observables, a summary and the γ_M(t) plot. A scene with `[sweep]` runs every
//! variant into its own sub-folder and draws all of them in one plot.

use granlat::dynamics::integrate::{Observer, ObserverStop};
use granlat::dynamics::State;
use granlat::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `granlat simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file with a [run] section.
    pub scene: PathBuf,
    /// Output directory [default: results/SCENE_NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw a progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Do not write trajectory/ (observables, summary and plot only).
    #[arg(long)]
    pub no_trajectory: bool,
    /// Force a tier: modal (exact, linear scenes) or lattice (an integrator).
    #[arg(long, value_enum)]
    pub tier: Option<granlat::plan::Tier>,
}

/// Run a scene (or each variant of its sweep).
pub fn run(args: &Args) -> Result<(), String> {
    let scene = super::load_scene(&args.scene)?;
    let out = super::out_dir(&args.out, &scene);
    let fail = |e: String| format!("scene {}: {e}", args.scene.display());
    simulate_scene(
        &scene,
        &args.scene,
        &out,
        !args.quiet,
        !args.no_trajectory,
        args.tier,
    )
    .map_err(fail)
}

/// Simulate `scene` (read from `file`) into `out` with progress bars (see
/// [`granlat::output::simulate::simulate_scene`]) and print one line per run.
pub fn simulate_scene(
    scene: &Scene,
    file: &Path,
    out: &Path,
    progress: bool,
    trajectory: bool,
    tier: Option<granlat::plan::Tier>,
) -> Result<(), String> {
    let job = granlat::jobs::Job::Simulate;
    granlat::output::run::claim(scene, job, file, out, super::overwrite())
        .map_err(|e| super::said(&e))?;
    granlat::output::simulate::simulate_scene(
        scene,
        out,
        trajectory,
        tier,
        &mut Bars::new(progress),
    )
    .map(|_| ())
    .map_err(|e| e.to_string())
}

/// Progress bars on stderr (drawn once a run takes more than a second, from the start
/// when it is expected to take longer than [`SAY_ESTIMATE`]), the estimate of a long run
/// before it starts, warnings and the lines of finished runs.
pub(crate) struct Bars {
    /// Draw progress bars.
    pub progress: bool,
    /// Say a long run's estimate before it starts (`run` prints its plan instead).
    pub announce: bool,
    /// The planner's estimate of the run about to start (s).
    estimate: f64,
}

impl Bars {
    /// Bars (or none, without `progress`) that announce long runs.
    pub(crate) fn new(progress: bool) -> Bars {
        Bars {
            progress,
            announce: true,
            estimate: 0.0,
        }
    }
}

/// A run expected to take longer than this (s) is announced with its estimate, and its
/// progress bar is drawn from the start.
pub(crate) const SAY_ESTIMATE: f64 = 5.0;

impl granlat::jobs::simulate::SimulateHooks for Bars {
    fn run_starting(&mut self, label: &str, start: &granlat::jobs::simulate::RunStart) {
        self.estimate = start.estimated_seconds;
        if self.announce && start.estimated_seconds > SAY_ESTIMATE {
            let step = match (start.step_s, start.steps) {
                (Some(h), Some(n)) => format!(
                    ", step {} s ({} steps)",
                    granlat::io::sig(h, 3),
                    granlat::io::sig(n, 3)
                ),
                _ => String::new(),
            };
            eprintln!(
                "{label}: {}{step}: estimated {} (`granlat plan` says why; a looser run.tolerance or a larger run.step costs less)",
                start.method,
                granlat::plan::seconds(start.estimated_seconds)
            );
        }
    }
    fn observer(&mut self, label: &str, samples: usize) -> Box<dyn Observer> {
        let bar = super::progress_bar(label, "samples", Some(samples as u64), false);
        let mut progress = Progress {
            bar,
            start: Instant::now(),
            shown: false,
            enabled: self.progress,
            restyle: None,
        };
        if self.estimate > SAY_ESTIMATE {
            // Until the first sample gives a rate, the bar shows the planner's estimate.
            progress.bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{label}: {{bar:40}} {{pos}}/{{len}} samples, {{elapsed}} elapsed of ~{}",
                    granlat::plan::seconds(self.estimate)
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            progress.restyle = Some(super::progress_bar(label, "samples", None, false).style());
            progress.show();
        }
        Box::new(progress)
    }
    fn warning(&mut self, message: &str) {
        super::warn(message);
    }
}
impl granlat::output::simulate::WriteHooks for Bars {
    fn finished(&mut self, line: &str) {
        println!("{line}");
    }
}
impl granlat::jobs::RunHooks for Bars {
    fn starting(&mut self, plan: &granlat::jobs::Plan) {
        eprint!("{plan}");
    }
}

/// Progress on stderr, drawn only once a run has taken more than a second.
struct Progress {
    bar: indicatif::ProgressBar,
    start: Instant,
    shown: bool,
    enabled: bool,
    /// The style with the remaining time, put on at the first sample after t = 0.
    restyle: Option<indicatif::ProgressStyle>,
}

impl Progress {
    /// Draw the bar (if enabled), its elapsed time ticking between samples.
    fn show(&mut self) {
        if self.enabled && !self.shown {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.bar
                .enable_steady_tick(std::time::Duration::from_millis(500));
            self.shown = true;
        }
    }
}

impl Observer for Progress {
    fn observe_sample(&mut self, k: usize, _s: &State) -> Result<(), ObserverStop> {
        if self.start.elapsed().as_secs_f64() > 1.0 {
            self.show();
        }
        if k > 0 {
            if let Some(style) = self.restyle.take() {
                self.bar.set_style(style);
            }
        }
        self.bar.set_position(k as u64);
        Ok(())
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
