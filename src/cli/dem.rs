//! `granlat dem SCENE`: run the bundled DEM of a vibrated layer, with a progress bar,
//! periodic checkpoints (`--resume` continues after a kill), the plate and
//! centre-of-mass trace, strobed height-map frames (the DEM's camera), the pattern's
//! structure factor and wavelength, and — when the frames show a lattice — the tracked
//! trajectory with γ_M(t) and ξ(t). `--export-lammps DIR` writes an equivalent LAMMPS
//! deck instead of running.

use crate::dem::{camera, checkpoint, driver::Driver, driver::Event, lammps, scene::DemScene};
use crate::dem::{scene::Sides, System};
use crate::imaging::{self, Frame};
use crate::io::{self, num, Csv};
use crate::scene::Boundary;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `granlat dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A DEM scene file (models/dem_*.toml).
    pub scene: PathBuf,
    /// Output directory [default: results/NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue from the output directory's checkpoint.bin.
    #[arg(long)]
    pub resume: bool,
    /// Write an equivalent LAMMPS deck (in.granlat, grains.data) into DIR and stop.
    #[arg(long, value_name = "DIR")]
    pub export_lammps: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Redo only the analysis (structure factor, tracking, fit, melting.csv) of a
    /// finished run's frames in the output directory, without running the DEM.
    #[arg(long, conflicts_with_all = ["resume", "export_lammps"])]
    pub reanalyse: bool,
    /// Start from another run's saved state (its state.bin, or a checkpoint.bin): its
    /// grains, velocities, contacts and drive phase, then this scene's schedule
    /// [default: the scene's dem.run.start_from].
    #[arg(long, value_name = "FILE", conflicts_with_all = ["resume", "reanalyse"])]
    pub start_from: Option<PathBuf>,
}

/// Name of the final state a finished run leaves (another run may start from it).
pub const STATE: &str = "state.bin";

/// Name of the checkpoint file in the output directory.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// `granlat dem`.
pub fn run(args: &Args) -> Result<(), String> {
    let scene = DemScene::load(&args.scene).map_err(|e| e.to_string())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&scene.name));
    if args.reanalyse {
        return reanalyse(&scene, &out);
    }
    let mut sys = pour(&scene, &args.scene)?;
    if let Some(dir) = &args.export_lammps {
        let deck = lammps::deck(&scene, &sys);
        for n in &deck.notes {
            eprintln!("warning: {n}");
        }
        let e = |e: io::WriteError| e.to_string();
        io::ensure_dir(dir).map_err(e)?;
        io::write_atomic(&dir.join("grains.data"), deck.data.as_bytes()).map_err(e)?;
        io::write_atomic(&dir.join("in.granlat"), deck.input.as_bytes()).map_err(e)?;
        println!(
            "wrote {}/in.granlat and grains.data ({} grains): run `lmp -in in.granlat` there (mpirun -np N lmp ... on a cluster)",
            dir.display(),
            sys.len()
        );
        return Ok(());
    }
    let start = if args.resume {
        Start::Resume
    } else if let Some(f) = &args.start_from {
        Start::From(f.clone())
    } else if let Some(f) = &scene.dem.run.start_from {
        Start::From(PathBuf::from(f))
    } else {
        Start::Poured
    };
    let summary = run_scene(&scene, &args.scene, &out, &mut sys, start, !args.quiet)?;
    println!("{summary}");
    Ok(())
}

/// The wavelength the imprint's `wavelength_from` names (a finished run's
/// `analysis.wavelength_d`), None without one.
fn measured_wavelength(scene: &DemScene, file: &Path) -> Result<Option<f64>, String> {
    let Some(from) = scene
        .dem
        .imprint
        .as_ref()
        .and_then(|i| i.wavelength_from.as_ref())
    else {
        return Ok(None);
    };
    std::fs::read_to_string(from)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["analysis"]["wavelength_d"].as_f64())
        .filter(|l| l.is_finite() && *l >= 3.0)
        .map(Some)
        .ok_or_else(|| {
            format!(
                "{}: dem.imprint.wavelength_from {from}: no measured wavelength (analysis.wavelength_d of at least 3 d) there: run that scene first, or give dem.imprint.wavelength",
                file.display()
            )
        })
}

/// The scene's poured bed (with its imprint, if any).
pub fn pour(scene: &DemScene, file: &Path) -> Result<System, String> {
    let measured = measured_wavelength(scene, file)?;
    scene
        .pour_with(measured)
        .map_err(|e| format!("{}: {e}", file.display()))
}

/// Redo the analysis of a finished run in `out`.
fn reanalyse(scene: &DemScene, out: &Path) -> Result<(), String> {
    let path = out.join("summary.json");
    let mut summary: serde_json::Value = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .ok_or_else(|| {
            format!(
                "{}: no finished run to reanalyse (run `granlat dem` first)",
                path.display()
            )
        })?;
    let d = Driver::new(scene, scene.step());
    let origin_s = summary["origin_s"].as_f64().unwrap_or(0.0);
    let analysis = analyse(
        scene,
        out,
        &out.join("frames"),
        d.strobe_time(0) * scene.time_unit_s() + origin_s,
        origin_s,
    )?;
    println!(
        "{}: {}",
        scene.name,
        analysis["note"].as_str().unwrap_or("")
    );
    summary["analysis"] = analysis;
    io::write_json(&path, &summary).map_err(|e| e.to_string())
}

fn fingerprint(scene_text: &str) -> String {
    format!("{}:{}", env!("CARGO_PKG_VERSION"), scene_text)
}

/// Where a run starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// From the scene's poured bed (settling first).
    Poured,
    /// From the output directory's checkpoint (`--resume`).
    Resume,
    /// From another run's saved state, with this scene's schedule after it.
    From(PathBuf),
}

/// Run a DEM scene into `out`; returns a one-line summary. Used by `granlat dem` and
/// `granlat reproduce`. Nothing is written before the start is known to be good.
pub fn run_scene(
    scene: &DemScene,
    file: &Path,
    out: &Path,
    sys: &mut System,
    start: Start,
    progress: bool,
) -> Result<String, String> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let fp = fingerprint(&text);
    let e = |e: io::WriteError| e.to_string();
    let frames_dir = out.join("frames");
    let ckpt = out.join(CHECKPOINT);
    let driver = match &start {
        Start::Poured => Driver::new(scene, sys.params.dt),
        Start::Resume => {
            let bytes = std::fs::read(&ckpt).map_err(|err| {
                format!("{}: {err}: run without --resume to start", ckpt.display())
            })?;
            let state = checkpoint::restore(sys, &bytes, &fp).map_err(|err| {
                format!(
                    "{}: {err}: delete it and run without --resume",
                    ckpt.display()
                )
            })?;
            serde_json::from_slice(&state)
                .map_err(|err| format!("{}: damaged runner state ({err})", ckpt.display()))?
        }
        Start::From(src) => {
            let bytes = std::fs::read(src).map_err(|err| {
                format!(
                    "start from {}: {err}: run the source scene first (a finished run leaves {STATE}) or point at a checkpoint.bin",
                    src.display()
                )
            })?;
            checkpoint::continue_from(sys, &bytes).map_err(|err| {
                format!(
                    "start from {}: {err}: start from a run of the same box, grains and contact laws",
                    src.display()
                )
            })?;
            Driver::continued(scene, sys.params.dt, sys.time)
        }
    };
    let mut driver = driver;
    io::ensure_dir(&frames_dir).map_err(e)?;
    let fd = scene.dem.plate.drive_hz;
    let tu = scene.time_unit_s();
    let mm = scene.dem.grains.diameter_mm;
    let ppd = scene.dem.camera.pixels_per_diameter;
    let full = scene
        .dem
        .camera
        .full_scale
        .unwrap_or(3.0 * scene.dem.layer.depth);
    io::write_json(
        &frames_dir.join(super::camera::CAMERA_FILE),
        &serde_json::json!({
            "source": "granlat dem",
            "scene": scene.name,
            "sample_hz": fd / 2.0,
            "mm_per_px": mm / ppd,
            "full_scale_mm": full * mm,
        }),
    )
    .map_err(e)?;
    let from_time = if driver.settle_left > 0 {
        -0.25 * driver.period
    } else {
        sys.time
    };
    let total = sys.steps + driver.total_steps(sys.params.dt, driver.settle_left, from_time);
    let bar = progress_bar(total, progress, &scene.name);
    let clock = Instant::now();
    loop {
        let ev = driver
            .advance(sys)
            .map_err(|err| format!("{}: {err}", file.display()))?;
        bar.set_position(sys.steps);
        match ev {
            Event::Strobe(k) => {
                let f = camera::height_map(sys, ppd, full);
                io::write_atomic(
                    &frames_dir.join(format!("frame_{k:05}.png")),
                    &imaging::encode_png(&f, true),
                )
                .map_err(e)?;
            }
            Event::Checkpoint | Event::DriveStarts => {
                let mut d = driver.clone();
                d.wall_before += clock.elapsed().as_secs_f64();
                let state = serde_json::to_vec(&d).unwrap_or_default();
                io::write_atomic(&ckpt, &checkpoint::to_bytes(sys, &fp, &state)).map_err(e)?;
            }
            Event::Done => break,
            Event::Trace | Event::Switch(_) | Event::Settling => {}
        }
    }
    bar.finish_and_clear();
    let wall = driver.wall_before + clock.elapsed().as_secs_f64();
    let mut csv = Csv::new(&["time_s", "plate_z_mm", "com_z_mm", "kinetic_per_grain_mgd"]);
    for r in &driver.trace {
        csv.row(&[
            &num(r[0] * tu),
            &num(r[1] * mm),
            &num(r[2] * mm),
            &num(r[3]),
        ]);
    }
    csv.write(&out.join("trace.csv")).map_err(e)?;
    let origin_s = driver.origin * tu;
    let imprinted = scene.imprint_wavelength(measured_wavelength(scene, file)?);
    let analysis = analyse(
        scene,
        out,
        &frames_dir,
        driver.strobe_time(0) * tu,
        origin_s,
    )?;
    let steps = sys.steps;
    let ns = wall * 1e9 / (steps as f64 * sys.len() as f64);
    let summary = serde_json::json!({
        "scene": scene.name,
        "grains": sys.len(),
        "box_d": sys.params.lx,
        "steps": steps,
        "step": sys.params.dt,
        "contact_time": scene.contact_time(),
        "time_unit_s": tu,
        "f_star": scene.f_star(),
        "wall_s": wall,
        "ns_per_particle_step": ns,
        "threads": rayon::current_num_threads(),
        "frames": driver.strobe_count(),
        "start_from": match &start {
            Start::From(src) => serde_json::json!(src.display().to_string()),
            _ => serde_json::Value::Null,
        },
        "origin_s": origin_s,
        "imprint": scene.dem.imprint.as_ref().map(|im| serde_json::json!({
            "amplitude": im.amplitude,
            "wavelength_d": imprinted,
        })),
        "analysis": analysis,
    });
    // The final state, for runs that continue this one (`dem.run.start_from`).
    let state = serde_json::to_vec(&driver).unwrap_or_default();
    io::write_atomic(&out.join(STATE), &checkpoint::to_bytes(sys, &fp, &state)).map_err(e)?;
    io::write_json(&out.join("summary.json"), &summary).map_err(e)?;
    // The run is complete and its outputs are written: the checkpoint has nothing left
    // to resume (state.bin holds the end).
    let _ = std::fs::remove_file(&ckpt);
    Ok(format!(
        "{}: {} grains, {} steps in {:.1} s ({:.0} ns per grain-step, {} threads); {}",
        scene.name,
        sys.len(),
        steps,
        wall,
        ns,
        rayon::current_num_threads(),
        analysis["note"].as_str().unwrap_or("")
    ))
}

fn progress_bar(total: u64, enabled: bool, name: &str) -> indicatif::ProgressBar {
    let target = if enabled {
        indicatif::ProgressDrawTarget::stderr()
    } else {
        indicatif::ProgressDrawTarget::hidden()
    };
    let bar = indicatif::ProgressBar::with_draw_target(Some(total), target);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{name}: {{bar:40}} {{pos}}/{{len}} steps, {{elapsed}} elapsed, ~{{eta}} left"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Structure factor, wavelength, pattern images; tracking when a lattice shows.
fn analyse(
    scene: &DemScene,
    out: &Path,
    frames_dir: &Path,
    first_strobe_s: f64,
    origin_s: f64,
) -> Result<serde_json::Value, String> {
    let e = |e: io::WriteError| e.to_string();
    let frames = match imaging::read_stack(frames_dir) {
        Ok(f) => f,
        Err(_) => {
            return Ok(
                serde_json::json!({"note": "no strobed frames (run longer than dem.run.strobe_start)"}),
            )
        }
    };
    let side = scene.box_side();
    let s = camera::structure_factor(&frames);
    let (w, h) = (frames[0].width, frames[0].height);
    let (lambda, _) = camera::wavelength(&s, w, h, side, side);
    let depth = scene.dem.layer.depth;
    let predicted = depth * crate::dem::scene::wavelength_over_depth(scene.f_star());
    write_images(out, &frames, &s, side, scene, lambda)?;
    let mut json = serde_json::json!({
        "frames": frames.len(),
        "wavelength_d": lambda,
        "wavelength_mm": lambda * scene.dem.grains.diameter_mm,
        "wavelength_predicted_d": predicted,
        "wavelength_rel_diff": lambda / predicted - 1.0,
    });
    let boundary = if scene.dem.layer.sides == Sides::Periodic {
        Boundary::Periodic
    } else {
        Boundary::Free
    };
    let sample_hz = scene.dem.plate.drive_hz / 2.0;
    let note = match imaging::track::track(&frames, None, boundary, sample_hz) {
        Ok(t) => {
            t.trajectory.write(&out.join("trajectory")).map_err(e)?;
            let gm = crate::observe::lindemann_series(&t.trajectory);
            let a_px = t.lattice.spacing_px();
            let mut per_frame: Vec<Vec<[f64; 2]>> = vec![Vec::new(); frames.len()];
            let mut linked = vec![0usize; frames.len()];
            for (k, p, site) in &t.peaks {
                per_frame[*k].push([p.x, p.y]);
                linked[*k] += site.is_some() as usize;
            }
            let sites = t.trajectory.sites_count().max(1);
            let st =
                crate::structure::frames_series(&frames, &per_frame, a_px, sample_hz, frames.len());
            let mut csv = Csv::new(&["time_s", "lindemann", "xi_a", "psi4", "missing_fraction"]);
            for (k, p) in st.iter().enumerate() {
                // Times since the drive started (the plate's first upward zero crossing).
                csv.row(&[
                    &num(first_strobe_s + p.time),
                    &num(gm.get(k).copied().unwrap_or(f64::NAN)),
                    &num(p.xi),
                    &num(p.psi4),
                    &num(1.0 - linked.get(k).copied().unwrap_or(0) as f64 / sites as f64),
                ]);
            }
            csv.write(&out.join("melting.csv")).map_err(e)?;
            // The paper's Fig. 5 for the DEM: γ_M(t) with the melting line, ξ(t), Ψ₄(t).
            let times: Vec<f64> = st.iter().map(|p| first_strobe_s + p.time).collect();
            let curve = crate::plot::lindemann::Curve {
                label: format!("{} tracked sites", t.trajectory.sites_count()),
                points: times.iter().zip(&gm).map(|(&t, &g)| (t, g)).collect(),
            };
            let shifted: Vec<_> = st
                .iter()
                .zip(&times)
                .map(|(p, &time)| crate::structure::StructurePoint { time, ..*p })
                .collect();
            let when = scene.dem.schedule.as_ref().map_or(String::new(), |s| {
                format!(
                    " (μ_plate {} → {} at t = {:.3} s)",
                    scene.dem.plate.friction,
                    s.plate_friction_after,
                    origin_s + s.switch_period / scene.dem.plate.drive_hz
                )
            });
            super::write_melting_figures(
                out,
                &scene.name,
                &when,
                &[curve],
                &[("DEM".to_string(), shifted)],
                Some(scene.dem.plate.drive_hz),
            )?;
            json["tracked_sites"] = serde_json::json!(t.trajectory.sites_count());
            // Close the loop: f_BZ and the damping of the tracked lattice (fit.json,
            // dispersion_points.csv, fit.png), when the record allows a fit.
            match super::fit::write(&t.trajectory, out) {
                Ok(()) => {
                    let fit: Option<serde_json::Value> =
                        std::fs::read_to_string(out.join("fit.json"))
                            .ok()
                            .and_then(|x| serde_json::from_str(&x).ok());
                    if let Some(f) = fit {
                        json["f_bz_hz"] = f["f_bz_hz"].clone();
                        json["f_bz_stderr_hz"] = f["f_bz_stderr_hz"].clone();
                        json["damping_rate"] = f["damping_rate"].clone();
                    }
                }
                Err(err) => json["fit"] = serde_json::json!(format!("no fit: {err}")),
            }
            if let Some(sw) = &scene.dem.schedule {
                json["switch_time_s"] =
                    serde_json::json!(origin_s + sw.switch_period / scene.dem.plate.drive_hz);
            }
            json["tracked_spacing_d"] =
                serde_json::json!(a_px / scene.dem.camera.pixels_per_diameter);
            json["missing_site_frames"] = serde_json::json!(t.missing);
            format!("λ = {lambda:.2} d (predicted {predicted:.2} d); tracked {} sites → trajectory/, melting.csv", t.trajectory.sites_count())
        }
        Err(err) => {
            json["tracking"] = serde_json::json!(err.to_string());
            format!("λ = {lambda:.2} d (predicted {predicted:.2} d); no lattice tracked ({err})")
        }
    };
    json["note"] = serde_json::json!(note);
    Ok(json)
}

fn write_images(
    out: &Path,
    frames: &[Frame],
    s: &[f64],
    side: f64,
    scene: &DemScene,
    lambda: f64,
) -> Result<(), String> {
    let e = |e: crate::plot::PlotError| e.to_string();
    let last = frames.last().ok_or("no frames")?;
    let mm = scene.dem.grains.diameter_mm;
    let title = format!(
        "{}: height map, strobe {} (Γ = {}, f_d = {} Hz)",
        scene.name,
        frames.len() - 1,
        scene.dem.plate.gamma,
        scene.dem.plate.drive_hz
    );
    let fig = crate::plot::pattern::render_map(last, side * mm, "x (mm)", "y (mm)", &title, false)
        .map_err(e)?;
    io::write_atomic(&out.join("pattern.png"), &fig).map_err(|e| e.to_string())?;
    // Show |k| up to 3 pattern wavenumbers: the window of ±3 L/λ pixels about k = 0.
    let (w, h) = (last.width, last.height);
    let half = ((3.0 * side / lambda).ceil() as usize).clamp(2, (w.min(h) / 2).max(3) - 1);
    let (cx, cy) = (w / 2, h / 2);
    let size = 2 * half + 1;
    let mut crop = Vec::with_capacity(size * size);
    for r in cy.saturating_sub(half)..(cy + half + 1).min(h) {
        let (c0, c1) = (cx.saturating_sub(half), (cx + half + 1).min(w));
        crop.extend_from_slice(&s[r * w + c0..r * w + c1]);
    }
    let side_px = (crop.len() as f64).sqrt() as usize;
    let sf = Frame {
        width: side_px,
        height: crop.len() / side_px.max(1),
        pixels: crop,
    };
    let dk = 2.0 * std::f64::consts::PI / side / mm;
    let kmax = 0.5 * side_px as f64 * dk;
    let title = format!(
        "structure factor, {} frames; ring at λ = {:.2} mm",
        frames.len(),
        lambda * mm
    );
    let fig = crate::plot::pattern::render_map(
        &sf,
        2.0 * kmax,
        "k_x (rad/mm)",
        "k_y (rad/mm)",
        &title,
        true,
    )
    .map_err(e)?;
    io::write_atomic(&out.join("structure_factor.png"), &fig).map_err(|e| e.to_string())?;
    Ok(())
}

/// Frames for the strobe → image → lattice pipe from a LAMMPS dump: each dump frame's
/// height map (heights above the lowest grain bottom), periodic in x and y.
pub fn frames_from_dump(text: &str, ppd: f64, full_scale: f64) -> Result<Vec<Frame>, String> {
    let dump = lammps::parse_dump(text)?;
    Ok(dump
        .iter()
        .map(|f| {
            let [bx, by, _] = f.bounds;
            let x: Vec<[f64; 3]> =
                f.x.iter()
                    .map(|p| [p[0] - bx[0], p[1] - by[0], p[2]])
                    .collect();
            let z_ref = x
                .iter()
                .zip(&f.radius)
                .map(|(p, r)| p[2] - r)
                .fold(f64::INFINITY, f64::min);
            let view = camera::View {
                lx: bx[1] - bx[0],
                ly: by[1] - by[0],
                periodic: true,
                z_ref,
            };
            camera::height_map_of(&x, &f.radius, &view, ppd, full_scale)
        })
        .collect())
}

/// Collect the `dem_wavelength_*` scenes' measured wavelengths (from their
/// summary.json under `results`) into dem_wavelength.csv/.md/.png against
/// λ/H = 1.0 + 1.1 f*^(−1.32). Scenes not yet run are listed as such.
pub fn wavelength_table(models: &Path, results: &Path) -> Result<(), String> {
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
        let scene = DemScene::load(f).map_err(|e| e.to_string())?;
        let h = scene.dem.layer.depth;
        let pred = crate::dem::scene::wavelength_over_depth(scene.f_star());
        // The columns every row shares: scene, f_d, k_n, f*.
        let lead = format!(
            "| `{}` | {} | {} | {:.3} |",
            scene.name,
            scene.dem.plate.drive_hz,
            scene.dem.grains.stiffness,
            scene.f_star()
        );
        let summary: Option<serde_json::Value> =
            std::fs::read_to_string(results.join(&scene.name).join("summary.json"))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
        let lam = summary
            .as_ref()
            .and_then(|s| s["analysis"]["wavelength_d"].as_f64());
        let frames = summary
            .as_ref()
            .and_then(|s| s["analysis"]["frames"].as_u64())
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
    let e = |e: io::WriteError| e.to_string();
    csv.write(&results.join("dem_wavelength.csv")).map_err(e)?;
    io::write_atomic(&results.join("dem_wavelength.md"), md.as_bytes()).map_err(e)?;
    let png = crate::plot::pattern::wavelength_plot(&points).map_err(|e| e.to_string())?;
    io::write_atomic(&results.join("dem_wavelength.png"), &png).map_err(e)?;
    Ok(())
}

/// The DEM scene files (a `[dem]` table) of a folder, sorted by name.
pub fn dem_scene_files(models: &Path) -> Result<Vec<PathBuf>, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(models)
        .map_err(|e| format!("cannot list scenes in {}: {e}", models.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "toml")
                && std::fs::read_to_string(p).is_ok_and(|t| crate::dem::scene::is_dem_text(&t))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// A CSV file with a `time_s` column, read once (empty when missing or unreadable).
struct Series {
    head: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Series {
    fn load(path: &Path) -> Series {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        let mut lines = text.lines();
        let head = lines
            .next()
            .map_or(Vec::new(), |h| h.split(',').map(String::from).collect());
        let rows = lines
            .map(|l| {
                l.split(',')
                    .map(|x| x.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        Series { head, rows }
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.head.iter().position(|h| h == name)
    }

    /// The last `time_s`.
    fn last_time(&self) -> Option<f64> {
        let ct = self.column("time_s")?;
        self.rows
            .iter()
            .filter_map(|r| r.get(ct).copied())
            .reduce(f64::max)
    }

    /// Mean of the finite values of `col` over rows whose `time_s` lies in [from, to).
    fn mean(&self, col: &str, from: f64, to: f64) -> Option<f64> {
        let (ct, cc) = (self.column("time_s")?, self.column(col)?);
        let v: Vec<f64> = self
            .rows
            .iter()
            .filter_map(|r| {
                let (t, x) = (*r.get(ct)?, *r.get(cc)?);
                ((from..to).contains(&t) && x.is_finite()).then_some(x)
            })
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// The scenes that measure what an imprinted start buys (flat against imprinted).
const IMPRINT_SCENES: [(&str, &str); 2] = [
    ("dem_imprint_flat", "flat start"),
    ("dem_imprint_square", "imprinted start"),
];

/// results/dem_imprint/: γ_M(t) of the tracked lattice (lindemann.png) and ξ(t), Ψ₄(t)
/// (structure.png) of the flat and the imprinted runs in one figure each, and
/// imprint.md with their means over the record's last ten drive periods. Nothing when
/// neither has run.
pub fn imprint_figure(models: &Path, results: &Path) -> Result<(), String> {
    let mut curves = Vec::new();
    let mut structures = Vec::new();
    let mut md = String::from(
        "# What an imprinted start buys (DEM)\n\nWritten by `granlat reproduce` from the runs of \
         `models/dem_imprint_flat.toml` and `models/dem_imprint_square.toml` (the same bed, poured flat or with \
         a square height modulation at the predicted wavelength). Means over the last ten drive periods of the \
         tracked lattice:\n\n| scene | start | sites tracked | Ψ₄ | γ_M | ξ (a) |\n|---|---|---|---|---|---|\n",
    );
    let mut drive_hz = None;
    for (name, label) in IMPRINT_SCENES {
        let file = models.join(format!("{name}.toml"));
        let (Ok(scene), dir) = (DemScene::load(&file), results.join(name)) else {
            continue;
        };
        let melting = Series::load(&dir.join("melting.csv"));
        let (Some(ct), Some(cg), Some(cx), Some(cp)) = (
            melting.column("time_s"),
            melting.column("lindemann"),
            melting.column("xi_a"),
            melting.column("psi4"),
        ) else {
            md += &format!("| `{name}` | {label} | not run yet (`granlat dem {}`) | | | |\n", file.display());
            continue;
        };
        let fd = scene.dem.plate.drive_hz;
        drive_hz = Some(fd);
        let sites = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["analysis"]["tracked_sites"].as_u64())
            .unwrap_or(0);
        curves.push(crate::plot::lindemann::Curve {
            label: label.to_string(),
            points: melting.rows.iter().map(|r| (r[ct], r[cg])).collect(),
        });
        structures.push((
            label.to_string(),
            melting
                .rows
                .iter()
                .map(|r| crate::structure::StructurePoint {
                    time: r[ct],
                    xi: r[cx],
                    box_limited: false,
                    psi4: r[cp],
                })
                .collect(),
        ));
        let from = melting.last_time().unwrap_or(0.0) - SWITCH_WINDOW_PERIODS / fd;
        let m = |c: &str| melting.mean(c, from, f64::INFINITY).unwrap_or(f64::NAN);
        md += &format!(
            "| `{name}` | {label} | {sites} | {:.2} | {:.3} | {:.2} |\n",
            m("psi4"),
            m("lindemann"),
            m("xi_a")
        );
    }
    if curves.is_empty() {
        return Ok(());
    }
    let out = results.join("dem_imprint");
    io::ensure_dir(&out).map_err(|e| e.to_string())?;
    super::write_melting_figures(&out, "flat vs imprinted start", "", &curves, &structures, drive_hz)?;
    io::write_atomic(&out.join("imprint.md"), md.as_bytes()).map_err(|e| e.to_string())
}

/// Drive periods on either side of a friction switch that its verdict compares: the
/// state just before it and the end of the record.
const SWITCH_WINDOW_PERIODS: f64 = 10.0;

/// results/dem_status.md: what each DEM scene's last run shows, judged by fixed
/// criteria (wavelength within 25 % of λ/H = 1 + 1.1 f*^−1.32; a square lattice when
/// the tracked frames' mean Ψ₄ exceeds 0.7; melting after a friction switch when γ_M
/// over the record's last ten periods exceeds 0.1 and twice its value over the ten
/// periods before the switch).
pub fn status_table(models: &Path, results: &Path) -> Result<(), String> {
    let files = dem_scene_files(models)?;
    if files.is_empty() {
        return Ok(());
    }
    let mut md = String::from(
        "# What the bundled DEM reproduces (from the last runs)\n\n\
         Written by `granlat reproduce` from each DEM scene's `summary.json` and `melting.csv`; \
         criteria: wavelength within 25 % of λ/H = 1 + 1.1 f*^(−1.32); tracking reliable with at \
         least 3 x 3 sites and at most 30 % of site-frames missing; a square lattice when the \
         tracked frames' mean Ψ₄ > 0.7; melting after a friction switch when γ_M over the last ten \
         drive periods exceeds 0.1 and twice its value over the ten periods before the switch \
         (judged only when tracking is reliable from ten periods before the switch on).\n\n\
         | scene | grains | wall time | λ (d): measured / predicted | lattice | verdict |\n|---|---|---|---|---|---|\n",
    );
    for f in &files {
        let scene = DemScene::load(f).map_err(|e| e.to_string())?;
        let dir = results.join(&scene.name);
        let Some(sum) = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        else {
            md += &format!(
                "| `{}` | {} | not run yet | | | run `granlat dem {}` |\n",
                scene.name,
                scene.grain_count(),
                f.display()
            );
            continue;
        };
        let a = &sum["analysis"];
        let lam = a["wavelength_d"].as_f64().unwrap_or(f64::NAN);
        let pred = a["wavelength_predicted_d"].as_f64().unwrap_or(f64::NAN);
        let mut verdict = Vec::new();
        let off = lam / pred - 1.0;
        verdict.push(if off.abs() <= 0.25 {
            format!("wavelength reproduced ({:+.0} %)", 100.0 * off)
        } else {
            format!("wavelength NOT reproduced ({:+.0} %)", 100.0 * off)
        });
        let melting = Series::load(&dir.join("melting.csv"));
        let frames = a["frames"].as_u64().unwrap_or(0).max(1);
        let switch = a["switch_time_s"].as_f64();
        let window = SWITCH_WINDOW_PERIODS / scene.dem.plate.drive_hz;
        // Tracking is judged where it is used: from a window before the switch on.
        let judged_from = switch.map_or(0.0, |ts| ts - window);
        let missing = melting
            .mean("missing_fraction", judged_from, f64::INFINITY)
            .unwrap_or(
                a["missing_site_frames"].as_u64().unwrap_or(0) as f64
                    / (a["tracked_sites"].as_u64().unwrap_or(1).max(1) * frames) as f64,
            );
        let reliable = a["tracked_sites"].as_u64().unwrap_or(0) >= 9 && missing <= 0.3;
        let lattice = match a["tracked_sites"].as_u64() {
            Some(n) => {
                if !reliable {
                    verdict.push(format!(
                        "tracking unreliable ({n} sites, {:.0} % of site-frames missing{})",
                        100.0 * missing,
                        if switch.is_some() {
                            " around the switch"
                        } else {
                            ""
                        }
                    ));
                }
                let psi = melting.mean("psi4", 0.0, f64::INFINITY).unwrap_or(f64::NAN);
                verdict.push(if psi > 0.7 {
                    format!("square lattice (Ψ₄ = {psi:.2})")
                } else {
                    format!("no clean square lattice (Ψ₄ = {psi:.2})")
                });
                format!("{n} sites tracked, mean Ψ₄ {psi:.2}")
            }
            None => {
                verdict.push("no lattice tracked".into());
                a["tracking"].as_str().unwrap_or("not tracked").to_string()
            }
        };
        if let Some(ts) = switch {
            let end = melting.last_time().unwrap_or(ts);
            let tail = (end - window).max(ts);
            let before = melting.mean("lindemann", ts - window, ts);
            let after = melting.mean("lindemann", tail, f64::INFINITY);
            let xb = melting.mean("xi_a", ts - window, ts);
            let xa = melting.mean("xi_a", tail, f64::INFINITY);
            match (before, after) {
                (Some(b), Some(af)) => verdict.push(format!(
                    "γ_M {b:.3} over the {SWITCH_WINDOW_PERIODS} periods before the switch → {af:.3} over the last {SWITCH_WINDOW_PERIODS}, ξ {:.2} → {:.2} a: {}",
                    xb.unwrap_or(f64::NAN),
                    xa.unwrap_or(f64::NAN),
                    if !reliable {
                        "inconclusive (tracking unreliable)"
                    } else if af > 0.1 && af > 2.0 * b {
                        "melts, as in the paper"
                    } else {
                        "does NOT melt as in the paper"
                    }
                )),
                _ => verdict.push("switch: not enough tracked frames on both sides".into()),
            }
        }
        md += &format!(
            "| `{}` | {} | {:.0} s ({:.0} ns/grain-step, {} threads) | {lam:.1} / {pred:.1} | {lattice} | {} |\n",
            scene.name,
            sum["grains"],
            sum["wall_s"].as_f64().unwrap_or(f64::NAN),
            sum["ns_per_particle_step"].as_f64().unwrap_or(f64::NAN),
            sum["threads"],
            verdict.join("; ")
        );
    }
    io::write_atomic(&results.join("dem_status.md"), md.as_bytes()).map_err(|e| e.to_string())
}
