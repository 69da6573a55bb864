//! The words and tables of `bench tradeoff`: granlat's time to a given error against
//! SciPy's, the modal tier's line, the work–precision and size tables.

use super::{Args, Law, LawRun, Point, SizeRow, QUARTIC};
use crate::bench::machine;
use granlat::dynamics::integrate::RunStats;
use granlat::dynamics::stencil;

/// Time granlat needs to reach error ≤ `err`: the fastest point of any integrator with
/// error ≤ err, or, between points, log-log interpolation along each integrator's curve.
fn best_time_at(points: &[Point], err: f64) -> Option<(f64, String)> {
    let mut best: Option<(f64, String)> = None;
    let names: Vec<&str> = {
        let mut v: Vec<&str> = points
            .iter()
            .filter(|p| !p.integrator.starts_with("scipy") && !p.integrator.starts_with("modal"))
            .map(|p| p.integrator.as_str())
            .collect();
        v.dedup();
        v
    };
    for name in names {
        let mut curve: Vec<&Point> = points
            .iter()
            .filter(|p| p.integrator == name && p.error > 0.0)
            .collect();
        // A point already at or below the error (an upper bound on the time needed).
        for p in curve.iter().filter(|p| p.error <= err) {
            if best.as_ref().is_none_or(|(bt, _)| p.seconds < *bt) {
                best = Some((p.seconds, name.to_string()));
            }
        }
        curve.sort_by(|a, b| b.error.total_cmp(&a.error));
        for w in curve.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.error >= err && err >= b.error {
                let f = (err.ln() - a.error.ln()) / (b.error.ln() - a.error.ln());
                let t = (a.seconds.ln() + f * (b.seconds.ln() - a.seconds.ln())).exp();
                if best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                    best = Some((t, name.to_string()));
                }
            }
        }
    }
    best
}

/// The fastest integrator point whose error is at most `err`, or else the most accurate
/// one (then the comparison is a lower bound on the other's advantage).
pub fn fastest_at_or_below(points: &[Point], err: f64) -> Option<(&Point, bool)> {
    let integrators = || {
        points
            .iter()
            .filter(|p| !p.integrator.starts_with("scipy") && !p.integrator.starts_with("modal"))
    };
    integrators()
        .filter(|p| p.error <= err)
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds))
        .map(|p| (p, true))
        .or_else(|| {
            integrators()
                .min_by(|a, b| a.error.total_cmp(&b.error))
                .map(|p| (p, false))
        })
}

/// One line comparing the modal point with the integrators.
pub fn modal_line(points: &[Point]) -> String {
    let Some(m) = points.iter().find(|p| p.integrator.starts_with("modal")) else {
        return String::new();
    };
    match fastest_at_or_below(points, m.error) {
        Some((p, true)) => format!(
            "Modal tier: error {:.1e} in {:.4} s; the fastest integrator at that error or better is {} at {:e} ({:.1e}, {:.3} s): **{:.0}x** faster.\n",
            m.error, m.seconds, p.integrator, p.setting, p.error, p.seconds, p.seconds / m.seconds
        ),
        Some((p, false)) => format!(
            "Modal tier: error {:.1e} in {:.4} s; no integrator reached that error — the most accurate, {} at {:e}, has error {:.1e} in {:.3} s: the modal tier is **{:.0}x** faster *and* more accurate (a lower bound at equal error).\n",
            m.error, m.seconds, p.integrator, p.setting, p.error, p.seconds, p.seconds / m.seconds
        ),
        None => String::new(),
    }
}

pub(super) fn report(args: &Args, runs: &[LawRun], sizes: &[SizeRow]) -> String {
    let mut s = format!(
        "## Integrators: speed/accuracy trade and SciPy at equal error\n\n\
         Command: `cargo run --release -- bench tradeoff --repeats {}`  \nMachine: {}; force stencil built for {}  \n\
         Problems: 34x34 periodic lattice (4624 ODEs as first-order system), f_BZ = 2 Hz, k2/k1 = 0.37, \
         FM depth h = 0.1 at f_mr = 2 Hz, γ = 0.3 s⁻¹, thermal initial state (k_BT = 0.1), {} s; harmonic \
         law, and geometric law with quartic β = {QUARTIC}. Error = relative 2-norm of the final (u, u̇/ω_max) \
         against dop853 at 1e-13; time = median of {} runs. SciPy: solve_ivp DOP853, sparse matrix–vector \
         right-hand side (harmonic) or numpy `np.roll` stencil (geometric). Table and plots: \
         `results/tradeoff.csv`, `results/tradeoff.png`, `results/tradeoff_quartic.png`.\n\n",
        args.repeats,
        machine(),
        stencil::instruction_set(),
        args.duration,
        args.repeats
    );
    s += "### µs per right-hand-side evaluation (34 x 34, one thread)\n\n\
          | law | granlat gather (bond tables) | granlat stencil | stencil, baseline SSE2 build | granlat first-order RHS (stencil + v, −γv) | granlat Nyström-form RHS (stencil + q²u, one pass) | SciPy RHS | SciPy / granlat first-order | SciPy / granlat Nyström |\n|---|---|---|---|---|---|---|---|---|\n";
    for r in runs {
        let c = r.rhs;
        let (sc, ratio, ratio_n) = match r.scipy_rhs_us {
            Some(us) => (
                format!("{us:.1}"),
                format!("**{:.0}x**", us / c.first_order),
                format!("**{:.0}x**", us / c.nystrom),
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        s += &format!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {sc} | {ratio} | {ratio_n} |\n",
            r.law.name(),
            c.gather,
            c.stencil,
            c.baseline,
            c.first_order,
            c.nystrom
        );
    }
    s += "\nPhysical limit (the issue's estimate): ~40 flops per site for the harmonic law, ~46 000 for n = 34, \
          a few µs at this machine's vector width. The harmonic stencil sums each bond line's second difference \
          once with the square lattice's structure (~24 operations per site against the gather's ~80; equal to it \
          within rounding), on interleaved (x, y) in AVX registers (the x ↔ y partner by an in-lane permute); the geometric stencil does the gather's exact arithmetic (its bits equal the gather's) \
          and adds a square root and a division per bond.\n";
    let (mut all_ratios, mut answer_ratios) = (Vec::new(), Vec::new());
    for r in runs {
        s += &format!("\n### Work–precision, {} law\n\n", r.law.name());
        s += &modal_line(&r.points);
        if r.scipy.is_empty() {
            s += "SciPy side skipped (--python none).\n";
            continue;
        }
        s += "\n| SciPy DOP853 tol | SciPy error | SciPy (s) | granlat dop853 same tol: error, s | ratio (same method) | ode_solvers dop853 same tol: s | granlat integrators: fastest at SciPy's error | ratio (equal error) | granlat's answer (what `auto` runs) | ratio |\n|---|---|---|---|---|---|---|---|---|---|\n";
        for p in &r.scipy {
            let at = |name: &str| {
                r.points.iter().find(|q| {
                    q.integrator == name && (q.setting - p.setting).abs() < 1e-3 * p.setting
                })
            };
            let same = at("dop853");
            let same_txt = same.map_or("—".into(), |q| {
                format!("{:.1e}, {:.4}", q.error, q.seconds)
            });
            let same_ratio =
                same.map_or("—".into(), |q| format!("{:.0}x", p.seconds / q.seconds));
            let reference =
                at("ode_solvers_dop853").map_or("—".into(), |q| format!("{:.4}", q.seconds));
            let best = best_time_at(&r.points, p.error);
            let (best_txt, best_ratio) = match &best {
                Some((t, name)) => {
                    all_ratios.push(p.seconds / t);
                    (
                        format!("{name}, {t:.4} s"),
                        format!("**{:.0}x**", p.seconds / t),
                    )
                }
                None => ("outside granlat's measured range".into(), "—".into()),
            };
            // The linear law is answered by the modal tier when it is at least as accurate.
            let modal = r
                .points
                .iter()
                .find(|q| q.integrator.starts_with("modal") && q.error <= p.error)
                .map(|q| (q.seconds, "modal tier".to_string()));
            let (answer_txt, answer_ratio) = match modal.or(best) {
                Some((t, name)) => {
                    answer_ratios.push(p.seconds / t);
                    (
                        format!("{name}, {t:.4} s"),
                        format!("**{:.0}x**", p.seconds / t),
                    )
                }
                None => ("—".into(), "—".into()),
            };
            s += &format!(
                "| {:.0e} | {:.1e} | {:.3} | {same_txt} | {same_ratio} | {reference} | {best_txt} | {best_ratio} | {answer_txt} | {answer_ratio} |\n",
                p.setting, p.error, p.seconds
            );
        }
    }
    let verdict = |v: &[f64]| {
        v.iter().copied().reduce(f64::min).map(|min| {
            let word = if min >= 10.0 { "met" } else { "NOT met" };
            format!("**{word}** (smallest ratio {min:.1}x)")
        })
    };
    if let (Some(integrators), Some(answer)) = (verdict(&all_ratios), verdict(&answer_ratios)) {
        s += &format!(
            "\nTarget ≥ 10x faster than SciPy at equal error, both laws, every tolerance: by the integrators alone {integrators}; by granlat's answer (the modal tier for the linear law, the integrators for the quartic one) {answer}.\n"
        );
        if let Some(h) = runs.iter().find(|r| r.law == Law::Harmonic) {
            if let Some(us) = h.scipy_rhs_us {
                let scipy_eval = h
                    .scipy
                    .iter()
                    .map(|p| 1e6 * p.seconds / p.rhs_evaluations.max(1) as f64)
                    .fold(f64::INFINITY, f64::min);
                s += &format!(
                    "\nWhat bounds the harmonic integrators: at equal error they take about SciPy's evaluations, so the ratio is SciPy's cost per evaluation ({scipy_eval:.0} µs, its RHS {us:.0} µs) over granlat's: {:.1} µs for dop853's first-order RHS alone ({:.0}x with free stage sums), {:.1} µs for the Nyström form's ({:.0}x with free stage sums).\n",
                    h.rhs.first_order,
                    scipy_eval / h.rhs.first_order,
                    h.rhs.nystrom,
                    scipy_eval / h.rhs.nystrom
                );
            }
        }
    }
    s += "\n### Cost against lattice size (harmonic, 1e-8, 10 s)\n\n\
          | n | sites | dop853: wall (s), evaluations, µs each | dop853_nystrom: wall (s), evaluations, µs each | ns per site-evaluation (nystrom) | stencil µs, 1 thread | stencil µs, all threads | threads pay |\n|---|---|---|---|---|---|---|---|\n";
    let per_eval =
        |(seconds, stats): &(f64, RunStats)| 1e6 * seconds / stats.rhs_evaluations.max(1) as f64;
    for z in sizes {
        let sites = z.n * z.n;
        let cell = |r: &(f64, RunStats)| {
            format!("{:.3}, {}, {:.1}", r.0, r.1.rhs_evaluations, per_eval(r))
        };
        s += &format!(
            "| {} | {sites} | {} | {} | {:.1} | {:.1} | {:.1} | {} |\n",
            z.n,
            cell(&z.runs[0]),
            cell(&z.runs[1]),
            1e3 * per_eval(&z.runs[1]) / sites as f64,
            z.stencil_one,
            z.stencil_all,
            if z.stencil_all < 0.9 * z.stencil_one {
                "yes"
            } else {
                "no"
            }
        );
    }
    if let (Some(z), Some(h)) = (
        sizes.iter().find(|z| z.n == 34),
        runs.iter().find(|r| r.law == Law::Harmonic),
    ) {
        let (first, nys) = (per_eval(&z.runs[0]), per_eval(&z.runs[1]));
        s += &format!(
            "\nAt n = 34 a dop853 evaluation costs {first:.1} µs, of which the first-order right-hand side is {:.1} µs; \
             a dop853_nystrom evaluation {nys:.1} µs, of which its right-hand side (the stencil on u alone, with its \
             restoring term) is {:.1} µs. The rest ({:.1} µs) is the stage sums, the error norm and the dense output: \
             one sum of displacement-sized vectors (2N values) per stage over up to 15 stored accelerations (16 x 18.5 KB, beyond L1), read from L2. \
             That, and the stencil's stores, bound the harmonic integrators at SciPy's evaluations.\n",
            h.rhs.first_order,
            h.rhs.nystrom,
            nys - h.rhs.nystrom
        );
    }
    s
}
