//! The DEM runs drawn together by group (results/dem_melting/, results/dem_melting_study/,
//! results/dem_fm_prediction/, results/dem_imprint/): each group's table of the switch
//! and the dominant mode before it, its γ_M(t) and ξ(t), Ψ₄(t) figures, and for a
//! prediction the table of predicted against measured.

use super::dem::DemSummary;
use super::dem_tables::{dem_scene_files, read_series};
use super::OutputError;
use crate::dem::scene::DemScene;
use crate::dem::verdict::{Series, SWITCH_WINDOW_PERIODS};
use crate::io;
use crate::structure::StructurePoint;
use std::path::{Path, PathBuf};
/// A comparison of DEM runs drawn together: the output folder under results/, the
/// figures' title, what the runs share (for the table's header) and the runs (scene
/// name, label).
struct Group {
    out: &'static str,
    title: &'static str,
    header: &'static str,
    /// What the paper reports, printed after the table for comparison ("" for none).
    paper: &'static str,
    runs: &'static [(&'static str, &'static str)],
    /// Whether to add each run's dominant mode after the switch (a second table).
    modes: bool,
    /// Whether to add each run's dominant mode before the switch (the whole record
    /// when there is none; a second table).
    modes_before: bool,
    /// The folder (under the results folder) of each run's prediction.json, by the last
    /// component of the run's name ("" for none).
    predictions: &'static str,
}

/// The comparisons `granlat reproduce` draws.
const GROUPS: [Group; 4] = [
    Group {
        out: "dem_imprint",
        title: "flat vs imprinted start",
        header: "# What an imprinted start buys (DEM)\n\nWritten by `granlat reproduce` from the runs of \
                 `models/dem_imprint_flat.toml` and `models/dem_imprint_square.toml` (the same bed, poured flat or with \
                 a square height modulation at the predicted wavelength).",
        paper: "",
        runs: &[
            ("dem_imprint_flat", "flat start"),
            ("dem_imprint_square", "imprinted start"),
        ],
        modes: false,
        modes_before: false,
        predictions: "",
    },
    Group {
        out: "dem_melting",
        title: "plate friction switched from 0.5",
        header: "# Melting after the plate-friction switch (DEM, the paper's Fig. 5)\n\nWritten by `granlat reproduce` \
                 from the runs of `models/dem_melting_mu_*.toml`, at the configuration of the melting study \
                 (results/dem_melting_study/) closest to the paper: side walls, a box of four wavelengths \
                 (119.44 d, 65 384 grains), Γ = 3.6, f_d = 32 Hz, from the imprinted pour, μ_plate switched from \
                 0.5 to 0, 0.1 and 0.5 (the control) after 25 drive periods, 60 periods after the switch.",
        paper: "What the paper reports (Goldman et al. 2003, Fig. 5, MD in a box of about ten wavelengths): \
                after the switch to μ = 0 the lattice melts rapidly — γ_M rises through 0.1 and the correlation \
                length ξ falls from about 5a to about 2a, with a minimum about 30 plate oscillations after the \
                switch, then oscillates about 2a; at μ = 0.1 γ_M grows until local melting events; at μ = 0.5 \
                the lattice stays ordered. In a box of four wavelengths ξ cannot exceed about 2a, so here only \
                its fall, not its level, compares.",
        runs: &[
            ("dem_melting/mu_0", "μ_plate → 0"),
            ("dem_melting/mu_0.1", "μ_plate → 0.1"),
            ("dem_melting/mu_0.5", "μ_plate → 0.5"),
        ],
        modes: false,
        modes_before: true,
        predictions: "",
    },
    Group {
        out: "dem_melting_study",
        title: "melting study: plate friction switched from 0.5",
        header: "# Why the DEM lattice does not melt: the study's runs\n\nWritten by `granlat reproduce` from the \
                 runs of `models/dem_melting_study_*.toml` (plan.md beside this file: the factors, one at a time, and \
                 what was expected before each run), each pair started from an imprinted square state of its own \
                 configuration, μ_plate switched from 0.5 to 0 or kept at 0.5 (the control).",
        paper: "The paper (Goldman et al. 2003, Fig. 5, MD): after the switch to μ = 0 γ_M rises through 0.1 and ξ \
                falls from about 5a to 2a, a minimum about 30 plate oscillations after the switch; at μ = 0.5 the \
                pattern weakly oscillates. The study's pass: μ → 0 crosses 0.1 within 60 periods after the switch \
                while μ = 0.5 stays below it.",
        runs: &[
            ("dem_melting_study/walls_mu_0", "walls, μ_plate → 0"),
            ("dem_melting_study/walls_mu_0.5", "walls, μ_plate = 0.5 (control)"),
            ("dem_melting_study/periodic45_mu_0", "periodic 4.5 λ, μ_plate → 0"),
            (
                "dem_melting_study/periodic45_mu_0.5",
                "periodic 4.5 λ, μ_plate = 0.5 (control)",
            ),
            (
                "dem_melting_study/walls_gamma_3.3",
                "walls, Γ = 3.3, μ_plate = 0.5 (no switch: the control)",
            ),
            (
                "dem_melting_study/walls_gamma_3.3_mu_0",
                "walls, Γ = 3.3, μ_plate → 0",
            ),
            (
                "dem_melting_study/walls_gamma_3.6",
                "walls, Γ = 3.6, μ_plate = 0.5 (no switch: the control)",
            ),
            (
                "dem_melting_study/walls_gamma_3.6_mu_0",
                "walls, Γ = 3.6, μ_plate → 0",
            ),
            (
                "dem_melting_study/walls_gamma_3.6_mu_0.05",
                "walls, Γ = 3.6, μ_plate → 0.05",
            ),
            (
                "dem_melting_study/walls_gamma_3.9",
                "walls, Γ = 3.9, μ_plate = 0.5 (no switch)",
            ),
        ],
        modes: false,
        modes_before: true,
        predictions: "",
    },
    Group {
        out: "dem_fm_prediction",
        title: "frequency modulation switched on (f_ms = 5 Hz; the deciding pair at 1 Hz)",
        header: "# The lattice model's FM prediction checked in the DEM\n\nWritten by `granlat reproduce` from the \
                 runs of `models/dem_fm_*.toml`: the annealed quiescent lattice of `dem_quiescent` continued with its \
                 drive frequency-modulated (f_d = 32 Hz, f_ms = 5 Hz; the pair marked f_ms = 1 Hz at a fifth of the swing) \
                 from period 4 at the f_mr the prediction tuned \
                 (resonant, 7 Hz), off every tongue (control, 1 Hz; the fast control, 12 Hz, above every \
                 tongue; the control with Γ held instead of the plate's amplitude) and the paper's Fig. 4a f_mr \
                 (2 Hz); the \"switch\" columns are the modulation's start.",
        paper: "What was predicted before the runs (prediction.md beside this file, from the quiescent record's \
                fit): no mode grows in any run (growth −2.70 s⁻¹ resonant, −4.21 Fig. 4a, −5.42 = −γ/2 in every \
                control); γ_M stays at the quiescent level, about 0.002.",
        runs: &[
            ("dem_fm_prediction/resonant", "resonant, f_mr = 7 Hz"),
            ("dem_fm_prediction/control", "control, f_mr = 1 Hz"),
            ("dem_fm_prediction/fig4a", "Fig. 4a, f_mr = 2 Hz"),
            ("dem_fm_prediction/control_gamma", "control, Γ held"),
            ("dem_fm_prediction/control_fast", "fast control, f_mr = 12 Hz"),
            (
                "dem_fm_prediction/resonant_span1",
                "resonant, f_mr = 7 Hz, f_ms = 1 Hz",
            ),
            (
                "dem_fm_prediction/control_fast_span1",
                "fast control, f_mr = 12 Hz, f_ms = 1 Hz",
            ),
        ],
        modes: true,
        modes_before: false,
        predictions: "dem_fm_prediction/predictions",
    },
];

/// The tables [`super::dem_tables::wavelength_table`] and
/// [`super::dem_tables::status_table`] write into the results folder.
pub const TABLES: &[&str] = &[
    "dem_wavelength.csv",
    "dem_wavelength.md",
    "dem_wavelength.png",
    "dem_status.md",
];

/// The folders of [`group_figures`] under the results folder, each with what it writes.
pub fn group_files() -> Vec<(&'static str, Vec<String>)> {
    GROUPS
        .iter()
        .map(|g| {
            let mut f: Vec<String> = super::simulate::FIGURES
                .iter()
                .map(|s| s.to_string())
                .collect();
            if g.modes {
                f.extend(["kf_power.png".to_string(), "kf_power.svg".to_string()]);
            }
            f.push(format!("{}.md", g.out));
            (g.out, f)
        })
        .collect()
}

/// Row `k`'s value of column `col` (NaN when absent).
fn melting_value(s: &Series, col: &str, k: usize) -> f64 {
    s.column(col)
        .and_then(|c| s.rows.get(k).and_then(|r| r.get(c).copied()))
        .unwrap_or(f64::NAN)
}

/// The comparison figures: for each group that has a run, results/OUT/lindemann.png
/// (γ_M(t) of every run with the melting line), structure.png (ξ(t), Ψ₄(t)) and OUT.md
/// (means over each record's last ten drive periods). Scenes are found by name among the
/// DEM scenes of `models`.
///
/// Returns, for each group checked against a prediction, its table of predicted against
/// measured (for results/dem_status.md).
pub fn group_figures(models: &Path, results: &Path) -> Result<Vec<String>, OutputError> {
    let scenes: Vec<(PathBuf, DemScene)> = dem_scene_files(models)?
        .into_iter()
        .filter_map(|f| DemScene::load(&f).ok().map(|s| (f, s)))
        .collect();
    let mut checked = Vec::new();
    for g in &GROUPS {
        checked.extend(group_figure(g, &scenes, results)?);
    }
    Ok(checked)
}

fn group_figure(
    g: &Group,
    scenes: &[(PathBuf, DemScene)],
    results: &Path,
) -> Result<Option<String>, OutputError> {
    let mut curves = Vec::new();
    let mut structures = Vec::new();
    let mut md = format!(
        "{} Means over the last ten drive periods of the tracked lattice, and, for a switch, γ_M over \
         the ten periods before it, its largest value after it (with the drive periods since the \
         switch), the drive periods after it until γ_M first reaches 0.1 (none: not within the \
         record) and the smallest ξ after it:\n\n\
         | scene | run | sites tracked | Ψ₄ | γ_M | ξ (a) | γ_M before switch | largest γ_M after (periods) | periods to γ_M = 0.1 | ξ before → smallest after (periods) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        g.header
    );
    let mut drive_hz = None;
    let mut panels = Vec::new();
    let mut modes = String::from(
        "\nThe dominant mode of each record after the switch (`spectral::dominant_mode`: the strongest \
         plane wave of the tracked lattice over every wavevector but q = 0 and both polarizations, the \
         largest periodogram value above f = 0, and its power's growth from the first half of the \
         record to the second; q in units of 2π/(n a), folded into the first zone):\n\n\
         | scene | run | frames after | q | polarization | f (Hz) | f_mr/2 (Hz) | growth (1/s) | predicted: q, branch, response (Hz), growth (1/s, 1σ) | verdict |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut modes_before = String::from(MODES_BEFORE_HEADER);
    for (name, label) in g.runs {
        let Some((file, scene)) = scenes.iter().find(|(_, s)| s.name == *name) else {
            continue;
        };
        let dir = results.join(name);
        let melting = read_series(&dir.join("melting.csv"));
        let (Some(t), Some(gm), Some(x), Some(p)) = (
            melting.values("time_s"),
            melting.values("lindemann"),
            melting.values("xi_a"),
            melting.values("psi4"),
        ) else {
            md += &format!(
                "| `{name}` | {label} | not run yet (`granlat dem {}`) | | | | | | | |\n",
                file.display()
            );
            continue;
        };
        let fd = scene.dem.plate.drive_hz;
        drive_hz = Some(fd);
        let summary = DemSummary::read(&dir);
        let sites = summary
            .as_ref()
            .and_then(|s| s.analysis.tracked_sites)
            .unwrap_or(0);
        // The friction switch, or else the start of a modulated drive.
        let switch = summary.as_ref().and_then(|s| {
            s.analysis.switch_time_s.or_else(|| {
                let p = &scene.dem.plate;
                p.modulation_rate_hz
                    .map(|_| s.origin_s + p.modulation_start_period / fd)
            })
        });
        curves.push(crate::plot::lindemann::Curve {
            label: label.to_string(),
            points: t.iter().copied().zip(gm.iter().copied()).collect(),
        });
        let points = (0..t.len())
            .map(|k| StructurePoint {
                time: t[k],
                xi: x[k],
                box_limited: false,
                psi4: p[k],
            })
            .collect();
        structures.push((label.to_string(), points));
        let from = melting.last_time().unwrap_or(0.0) - SWITCH_WINDOW_PERIODS / fd;
        let m = |c: &str| melting.mean(c, from, f64::INFINITY).unwrap_or(f64::NAN);
        let after = |col: &str, pick: fn(f64, f64) -> bool| {
            let ts = switch?;
            (0..t.len())
                .filter(|&k| t[k] >= ts && melting_value(&melting, col, k).is_finite())
                .map(|k| (melting_value(&melting, col, k), (t[k] - ts) * fd))
                .reduce(|a, b| if pick(b.0, a.0) { b } else { a })
        };
        let cell = |v: Option<(f64, f64)>, digits: usize| {
            v.map_or("—".to_string(), |(x, periods)| {
                format!("{x:.digits$} ({periods:.0})")
            })
        };
        let before = |col: &str| {
            switch
                .and_then(|ts| melting.mean(col, ts - SWITCH_WINDOW_PERIODS / fd, ts))
                .map_or("—".to_string(), |v| format!("{v:.3}"))
        };
        let crossing = switch.and_then(|ts| periods_to_melt(&t, &gm, ts, fd));
        if g.modes {
            let from = switch.map_or(0, |ts| t.iter().filter(|&&x| x < ts).count());
            let traj = crate::trajectory::Trajectory::read(&dir.join("trajectory")).ok();
            let half_rate = scene
                .dem
                .plate
                .modulation_rate_hz
                .map_or("—".to_string(), |r| format!("{:.2}", r / 2.0));
            let size = traj.as_ref().map_or(0, |tr| tr.size);
            let prediction = read_prediction(results, g.predictions, name);
            let predicted = predicted_mode(prediction.as_ref(), size);
            // Every mode's spectrum once: the figure's panel and the table's dominant mode.
            let spectra = traj
                .as_ref()
                .and_then(|tr| crate::spectral::mode_spectra(tr, from).map(|s| (tr, s)));
            if let Some((tr, (s, df))) = &spectra {
                panels.push(kf_panel(s, *df, tr.size, label, scene, prediction.as_ref()));
            }
            let span = switch.map_or(0.0, |ts| (t.last().copied().unwrap_or(ts) - ts) * fd);
            let verdict = fm_verdict(
                prediction.as_ref(),
                after("lindemann", |a, b| a > b),
                crossing,
                span,
            );
            modes += &match spectra.as_ref().and_then(|(tr, (s, df))| {
                crate::spectral::strongest(s, *df).map(|m| (tr.samples() - from, m))
            }) {
                Some((count, m)) => format!(
                    "| `{name}` | {label} | {count} | ({}, {}) | {} | {:.2} | {half_rate} | {:+.2} | {predicted} | {verdict} |\n",
                    m.m[0],
                    m.m[1],
                    if m.longitudinal { "L" } else { "T" },
                    m.frequency_hz,
                    m.growth_rate
                ),
                None => format!(
                    "| `{name}` | {label} | — | — | — | — | {half_rate} | — | {predicted} | {verdict} |\n"
                ),
            };
        }
        if g.modes_before {
            modes_before += &mode_before_row(name, label, &dir, &t, switch);
        }
        // A ξ at the tracked block's cap before the switch is the box's, not the order's
        // (no correlation length to fall from), and the row says so.
        let cap = crate::dem::verdict::xi_cap(sites);
        let xi_before = switch
            .and_then(|ts| melting.mean("xi_a", ts - SWITCH_WINDOW_PERIODS / fd, ts))
            .unwrap_or(f64::NAN);
        let xi_capped = if xi_before >= crate::structure::BOX_CAP_FRACTION * cap {
            format!(", the value before is the box's cap ({cap:.2} a), not the order's")
        } else {
            String::new()
        };
        let to_melt = match (switch, crossing) {
            (None, _) => "—".to_string(),
            (Some(_), None) => "none".to_string(),
            (Some(_), Some(c)) => format!("{c:.0}"),
        };
        md += &format!(
            "| `{name}` | {label} | {sites} | {:.2} | {:.3} | {:.2} | {} | {} | {to_melt} | {} → {} |\n",
            m("psi4"),
            m("lindemann"),
            m("xi_a"),
            before("lindemann"),
            cell(after("lindemann", |a, b| a > b), 3),
            before("xi_a"),
            cell(after("xi_a", |a, b| a < b), 2) + &xi_capped,
        );
    }
    if curves.is_empty() {
        return Ok(None);
    }
    if g.modes {
        md += &modes;
    }
    if g.modes_before {
        md += &modes_before;
    }
    if !g.paper.is_empty() {
        md += &format!("\n{}\n", g.paper);
    }
    let out = results.join(g.out);
    super::write_melting_figures(&out, g.title, "", &curves, &structures, drive_hz)?;
    if !panels.is_empty() {
        let title = "the tracked lattice's (k, f) power after the start (red ○: the predicted mode at its response; dashes: f_mr/2)";
        use crate::plot::fm_check;
        super::write_figure(
            &out,
            "kf_power",
            fm_check::SIZE,
            |r| fm_check::draw(r, &panels, title),
            |r| fm_check::draw(r, &panels, title),
        )?;
    }
    io::write_atomic(&out.join(format!("{}.md", g.out)), md.as_bytes())?;
    Ok((g.modes && !g.predictions.is_empty()).then(|| {
        format!(
            "\n## {}: predicted against measured\n\nFrom `{}/` (its .md and figures beside; the prediction committed before the runs: `{}/`).\n{modes}",
            g.title, g.out, g.predictions
        )
    }))
}

/// The head of the table of each run's dominant mode before the switch.
const MODES_BEFORE_HEADER: &str = "\nThe dominant mode of each record before the switch (the whole record \
     when there is none; `spectral::dominant_mode`: the strongest mode of the tracked lattice, standing \
     waves with walls — q in units of π/(n a), free ends — and plane waves in a periodic box — q in units \
     of 2π/(n a) — both polarizations, the largest periodogram value above f = 0 with the record's \
     frequency step, and its power's growth from the first half of the record to the second):\n\n\
     | scene | run | frames before | q | polarization | f (Hz) | frequency step (Hz) | growth (1/s) |\n\
     |---|---|---|---|---|---|---|---|\n";

/// One run's row of [`MODES_BEFORE_HEADER`]'s table: the dominant mode of its tracked
/// trajectory (in `dir`) over the strobes (times `t`, s) before the switch at `switch`
/// (s; None: every strobe).
fn mode_before_row(name: &str, label: &str, dir: &Path, t: &[f64], switch: Option<f64>) -> String {
    let before = switch.map_or(t.len(), |ts| t.iter().filter(|&&x| x < ts).count());
    let mode = crate::trajectory::Trajectory::read(&dir.join("trajectory"))
        .ok()
        .and_then(|tr| {
            let tr = tr.head(before);
            let (spectra, df) = crate::spectral::mode_spectra(&tr, 0)?;
            crate::spectral::strongest(&spectra, df).map(|m| (tr.samples(), df, m))
        });
    match mode {
        Some((count, df, m)) => format!(
            "| `{name}` | {label} | {count} | ({}, {}) | {} | {:.2} | {df:.2} | {:+.2} |\n",
            m.m[0],
            m.m[1],
            if m.longitudinal { "L" } else { "T" },
            m.frequency_hz,
            m.growth_rate
        ),
        None => format!("| `{name}` | {label} | — | — | — | — | — | — |\n"),
    }
}

/// The verdict of one run against its prediction, on what the record can judge: whether
/// the lattice melts (`crossing`: the drive periods after the switch at which γ_M first
/// reaches 0.1; `largest`: the largest γ_M after it, with its periods; `span`: the
/// periods recorded after the switch) where the prediction says it does or does not.
/// The drive periods (at `fd` Hz) after the switch at `ts` (s) of the first strobe
/// (times `t`, s) whose γ_M (`gm`) reaches the melting line 0.1; None if none does.
fn periods_to_melt(t: &[f64], gm: &[f64], ts: f64, fd: f64) -> Option<f64> {
    (0..t.len().min(gm.len()))
        .find(|&k| t[k] >= ts && gm[k] >= crate::excite::MELTING_LINDEMANN)
        .map(|k| (t[k] - ts) * fd)
}

fn fm_verdict(
    prediction: Option<&crate::jobs::predict::Prediction>,
    largest: Option<(f64, f64)>,
    crossing: Option<f64>,
    span: f64,
) -> String {
    let (Some(p), Some((gm, _))) = (prediction, largest) else {
        return "—".to_string();
    };
    let melts = crossing.is_some();
    let predicted = p.melting_time_s.is_some() || p.growth_rate.value > 0.0;
    let seen = match crossing {
        Some(c) => format!("melts (γ_M through 0.1 {c:.0} periods in, largest {gm:.3})"),
        None => format!("stays below 0.1 over {span:.0} periods (largest γ_M {gm:.3})"),
    };
    let said = if predicted { "growth" } else { "decay" };
    let agree = if melts == predicted {
        "agrees"
    } else {
        "**disagrees**"
    };
    format!("{agree}: {seen}; predicted {said}")
}

/// One run's panel of the (k, f) figure: its tracked lattice's mode `spectra` (frequency
/// step `df`, an n x n lattice), the modes of one |q| summed per polarization, with the
/// prediction's mode and response frequency.
fn kf_panel(
    spectra: &[crate::spectral::ModeSpectrum],
    df: f64,
    n: usize,
    label: &str,
    scene: &DemScene,
    prediction: Option<&crate::jobs::predict::Prediction>,
) -> crate::plot::fm_check::Panel {
    let mut columns: Vec<(f64, bool, Vec<f64>)> = Vec::new();
    for s in spectra {
        let q = ((s.m[0] * s.m[0] + s.m[1] * s.m[1]) as f64).sqrt();
        match columns
            .iter_mut()
            .find(|c| (c.0 - q).abs() < 1e-9 && c.1 == s.longitudinal)
        {
            Some(c) => c.2.iter_mut().zip(&s.power).for_each(|(a, b)| *a += b),
            None => columns.push((q, s.longitudinal, s.power.clone())),
        }
    }
    let bins = columns.first().map_or(0, |c| c.2.len());
    let predicted = prediction.and_then(|p| {
        let m = mode_index(p.dominant.wavevector?, n);
        Some((
            m[0].hypot(m[1]),
            p.dominant.branch == "L",
            p.response_frequency_hz.value,
        ))
    });
    crate::plot::fm_check::Panel {
        label: label.to_string(),
        columns,
        freqs: (0..bins).map(|k| k as f64 * df).collect(),
        half_rate: scene.dem.plate.modulation_rate_hz.map(|r| 0.5 * r),
        predicted,
    }
}

/// A predicted wavevector q (units of 1/a, the fitted lattice's) as the mode index m of
/// q = 2π m/(n a) on an n x n lattice.
fn mode_index(q: [f64; 2], n: usize) -> [f64; 2] {
    let scale = n as f64 / (2.0 * std::f64::consts::PI);
    [q[0] * scale, q[1] * scale]
}

/// The prediction of run `name`: `<results>/<folder>/<last component of name>/
/// prediction.json` (None without one).
fn read_prediction(
    results: &Path,
    folder: &str,
    name: &str,
) -> Option<crate::jobs::predict::Prediction> {
    let file = results
        .join(folder)
        .join(name.rsplit('/').next().unwrap_or(name))
        .join("prediction.json");
    (!folder.is_empty())
        .then(|| std::fs::read_to_string(&file).ok())
        .flatten()
        .and_then(|t| serde_json::from_str(&t).ok())
}

/// A prediction as a table cell: q in units of 2π/(n a) (n = `size`), the branch, the
/// response frequency and the growth rate with its 1σ band; "—" without one.
fn predicted_mode(p: Option<&crate::jobs::predict::Prediction>, size: usize) -> String {
    let Some(p) = p else {
        return "—".to_string();
    };
    let q = p.dominant.wavevector.map_or("—".to_string(), |q| {
        let m = mode_index(q, size);
        format!("({:.0}, {:.0})", m[0], m[1])
    });
    format!(
        "{q}, {}, {:.2}, {:.2} ({:.2} … {:.2})",
        p.dominant.branch,
        p.response_frequency_hz.value,
        p.growth_rate.value,
        p.growth_rate.low,
        p.growth_rate.high,
    )
}

#[cfg(test)]
mod tests {
    use super::periods_to_melt;

    /// The melting line is γ_M = 0.1, counted in drive periods from the switch; a value
    /// above it before the switch does not count.
    #[test]
    fn periods_to_melt_counts_from_the_switch() {
        let t: Vec<f64> = (0..10).map(|k| k as f64 * 0.0625).collect(); // strobes at f_d/2, f_d = 32 Hz
        let gm = [0.2, 0.01, 0.01, 0.05, 0.099, 0.1, 0.3, 0.05, 0.2, 0.2];
        assert_eq!(
            periods_to_melt(&t, &gm, 0.1, 32.0),
            Some((0.3125 - 0.1) * 32.0)
        );
        assert_eq!(periods_to_melt(&t, &gm[..5], 0.1, 32.0), None);
        assert_eq!(periods_to_melt(&t, &gm, 1.0, 32.0), None);
    }
}
