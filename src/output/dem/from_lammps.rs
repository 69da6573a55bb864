//! A LAMMPS run of an exported deck (`granlat dem SCENE --export-lammps DIR`, then
//! `lmp -in in.granlat` in DIR) back as a DEM result ([`from_lammps`]): each strobe of
//! DIR/dump.strobe through the DEM's own camera (its height map over the plate at that
//! instant, `[dem.camera]`'s estimate and resolution) into frames/, the grains above the
//! bed into grains/, then the native analysis ([`super::analyse`]: pattern, wavelength,
//! trajectory/, melting.csv, the figures, the fit) and summary.json with `engine` =
//! "lammps", the wall time and ranks from LAMMPS's log (DIR/log.lammps) where it is there.
//! The deck's trace (DIR/trace.lammps, [`lammps::parse_trace`]) becomes trace.csv and,
//! for a plain drive, the bulk summary over the periods from `strobe_start` on, as a
//! native run's; a deck exported before decks traced has neither.

use super::{camera_meta, write_strobe, DemRunError, DemSummary, GRAINS, UNITS};
use crate::dem::driver::Driver;
use crate::dem::scene::{DemScene, Sides};
use crate::dem::{camera, grain_peaks, lammps};
use crate::imaging::CAMERA_FILE;
use crate::io;
use crate::output::OutputError;
use std::path::Path;

/// The LAMMPS run of `scene`'s deck in `deck` as the DEM result folder `out` (module
/// docs). Refuses a dump of another scene (its grain count or box) in one line.
pub fn from_lammps(scene: &DemScene, deck: &Path, out: &Path) -> Result<DemSummary, DemRunError> {
    let input = |why: String| DemRunError::Output(OutputError::Input(why));
    let dump = deck.join("dump.strobe");
    let text = std::fs::read_to_string(&dump).map_err(|e| {
        input(format!(
            "{}: {e}: run the deck there first (lmp -in in.granlat), then read it back",
            dump.display()
        ))
    })?;
    let strobes = lammps::parse_dump(&text, "radius")
        .map_err(|e| input(format!("{}: {e}", dump.display())))?;
    let p = scene.params();
    let grains = scene.grain_count();
    let quarter = 0.5 * std::f64::consts::PI / p.omega;
    let settle = scene.settle_steps(p.dt);
    let driver = Driver::new(&scene.timetable(p.dt));
    if strobes.len() > driver.strobe_count() {
        return Err(input(format!(
            "{}: {} strobes, more than the scene's {}: the dump of another scene's deck",
            dump.display(),
            strobes.len(),
            driver.strobe_count()
        )));
    }
    for f in &strobes {
        let side = [
            f.bounds[0][1] - f.bounds[0][0],
            f.bounds[1][1] - f.bounds[1][0],
        ];
        if f.x.len() != grains
            || (side[0] - p.lx).abs() > 1e-6 * p.lx
            || (side[1] - p.ly).abs() > 1e-6 * p.ly
        {
            return Err(input(format!(
                "{}: timestep {}: {} grains in a {} x {} d box, where scene {} has {grains} in {} x {} d: the dump of another scene's deck",
                dump.display(),
                f.timestep,
                f.x.len(),
                io::sig(side[0], 6),
                io::sig(side[1], 6),
                scene.name,
                io::sig(p.lx, 6),
                io::sig(p.ly, 6)
            )));
        }
    }
    let (frames_dir, grains_dir) = (out.join("frames"), out.join(GRAINS));
    for dir in [&frames_dir, &grains_dir] {
        let _ = std::fs::remove_dir_all(dir);
        io::ensure_dir(dir)?;
    }
    io::write_json(
        &frames_dir.join(CAMERA_FILE),
        &camera_meta(scene, "LAMMPS (granlat dem --from-lammps)"),
    )?;
    let (ppd, full) = (scene.dem.camera.pixels_per_diameter, scene.full_scale());
    let times: Vec<f64> = strobes
        .iter()
        .map(|f| f.timestep.saturating_sub(settle) as f64 * p.dt - quarter)
        .collect();
    for (k, (f, &t)) in strobes.iter().zip(&times).enumerate() {
        // Grain-id order (the dump is sorted by id): a column map is a sum.
        let mut order: Vec<usize> = (0..f.x.len()).collect();
        order.sort_by_key(|&i| f.id[i]);
        let x: Vec<[f64; 3]> = order.iter().map(|&i| f.x[i]).collect();
        let r: Vec<f64> = order.iter().map(|&i| f.radius[i]).collect();
        let zp = p.plate_z(t);
        let view = camera::View {
            lx: p.lx,
            ly: p.ly,
            periodic: p.sides == Sides::Periodic,
            z_ref: zp,
        };
        let map = camera::map_of(&x, &r, &view, scene.dem.camera.height, ppd, full);
        write_strobe(out, k, &map, &grain_peaks::elevated_of(&x, zp))?;
    }
    let trace_file = deck.join(lammps::TRACE_FILE);
    let trace = match std::fs::read_to_string(&trace_file) {
        Ok(text) => lammps::parse_trace(&text, &p, settle, quarter)
            .map_err(|e| input(format!("{}: {e}", trace_file.display())))?,
        Err(_) => Vec::new(),
    };
    if trace.is_empty() {
        let _ = std::fs::remove_file(out.join("trace.csv"));
    } else {
        super::write_trace(out, &trace, &p, scene)?;
    }
    let bulk = (p.modulation.is_none() && !trace.is_empty())
        .then(|| {
            let skip = scene.dem.run.strobe_start as usize;
            crate::dem::bulk::summarize(&trace, p.omega, skip)
        })
        .flatten();
    let tu = scene.time_unit_s();
    let first = times.first().copied().unwrap_or(driver.strobe_time(0));
    let analysis = super::analyse(scene, out, first * tu, 0.0)?;
    let log = std::fs::read_to_string(deck.join("log.lammps")).ok();
    let last_step = strobes.last().map_or(0, |f| f.timestep);
    // LAMMPS's own account of its runs, summed over the log's loop lines.
    let loops: Vec<lammps::LoopTime> = log
        .as_deref()
        .map(|l| l.lines().filter_map(lammps::loop_time).collect())
        .unwrap_or_default();
    let (wall, ranks, steps) = match loops.last() {
        Some(last) => (
            loops.iter().map(|t| t.seconds).sum(),
            last.ranks,
            loops.iter().map(|t| t.steps).sum(),
        ),
        None => (0.0, 0, last_step),
    };
    let summary = DemSummary {
        analysis,
        box_d: p.lx,
        bulk,
        contact_time: scene.contact_time(),
        engine: Some("lammps".into()),
        extended_periods: 0.0,
        f_star: scene.f_star(),
        frames: strobes.len() as u64,
        grains: grains as u64,
        imprint: None,
        ns_per_particle_step: if steps > 0 {
            wall * 1e9 / (steps as f64 * grains as f64)
        } else {
            0.0
        },
        origin_s: 0.0,
        scene: scene.name.clone(),
        start_from: None,
        step: p.dt,
        steps,
        steps_before: None,
        threads: ranks,
        time_unit_s: tu,
        units: format!("{UNITS}; engine lammps: wall_s and threads (MPI ranks) from LAMMPS's log.lammps (0 where it is missing)"),
        wall_s: wall,
    };
    io::write_json(&out.join("summary.json"), &summary)?;
    Ok(summary)
}
