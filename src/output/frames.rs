//! Frame folders: a trajectory drawn by the synthetic camera (`granlat render`:
//! `frame_00000.png …` and the camera file [`CAMERA_FILE`]), and the height maps of a
//! LAMMPS dump (`granlat track --lammps-dump`).

use super::OutputError;
use crate::imaging::{self, render::Camera, CameraMeta, Frame, CAMERA_FILE};
use crate::io::{self, num};
use crate::trajectory::Trajectory;
use std::path::Path;

/// What [`render`] writes into its frame folder.
pub const RENDER_FILES: &[&str] = &["frame_*.png", "frame_*.tif", CAMERA_FILE];

/// Draw the first `count` samples of `traj` with `cam` as `bits16` (else 8-bit) PNG
/// frames into `out`, with the camera file (sample rate, camera, lattice) beside them.
/// The frame folder is replaced as a set: no frame of an earlier render stays.
pub fn render(
    traj: &Trajectory,
    cam: &Camera,
    count: usize,
    bits16: bool,
    out: &Path,
) -> Result<(), OutputError> {
    let meta = CameraMeta {
        bits: Some(if bits16 { 16 } else { 8 }),
        blob_a: Some(cam.blob),
        boundary: Some(traj.boundary.to_string()),
        noise: Some(cam.noise),
        pixels: Some(cam.pixels),
        sample_hz: traj.sample_hz,
        size: Some(traj.size),
        spacing_px: Some(cam.pixels as f64 / traj.size as f64),
        ..Default::default()
    };
    let owned = |n: &str| n.starts_with("frame_") || n.starts_with('.');
    io::replace_dir(out, owned, |dir| -> Result<(), io::WriteError> {
        let frames: Vec<Vec<u8>> = {
            use rayon::prelude::*;
            (0..count)
                .into_par_iter()
                .map(|k| imaging::encode_png(&imaging::render::render_frame(traj, k, cam), bits16))
                .collect()
        };
        for (k, png) in frames.iter().enumerate() {
            io::write_atomic(&dir.join(format!("frame_{k:05}.png")), png)?;
        }
        io::write_json(&dir.join(CAMERA_FILE), &meta)
    })?;
    Ok(())
}

/// Write height maps as 16-bit PNG frames `frame_00000.png …` into `dir`, replacing the
/// folder's frames as a set ([`io::replace_dir`]: no frame of an earlier, longer dump is
/// left beside them; a folder holding anything but frames is refused).
pub fn write_height_maps(frames: &[Frame], dir: &Path) -> Result<(), OutputError> {
    let owned = |n: &str| n.starts_with("frame_") || n.starts_with('.');
    io::replace_dir(dir, owned, |d| -> Result<(), io::WriteError> {
        for (k, f) in frames.iter().enumerate() {
            io::write_atomic(
                &d.join(format!("frame_{k:05}.png")),
                &imaging::encode_png(f, true),
            )?;
        }
        Ok(())
    })?;
    Ok(())
}

/// The height maps of a LAMMPS text dump's frames (`pixels_per_diameter` in
/// [`crate::schema::ranges::PIXELS_PER_DIAMETER`], `full_scale` > 0 diameters above the lowest grain, the radii in
/// the dump column named `radius`; see [`crate::dem::lammps::height_maps`]).
pub fn read_lammps_dump(
    dump: &Path,
    pixels_per_diameter: f64,
    full_scale: f64,
    height: crate::dem::camera::HeightEstimate,
    radius: &str,
) -> Result<Vec<Frame>, OutputError> {
    let ppd = pixels_per_diameter;
    let range = crate::schema::ranges::PIXELS_PER_DIAMETER;
    if !range.contains(ppd) {
        return Err(OutputError::Options {
            message: format!(
                "pixels_per_diameter {} must be {}",
                num(ppd),
                range.allowed()
            ),
            options: vec!["pixels_per_diameter"],
        });
    }
    if !(full_scale.is_finite() && full_scale > 0.0) {
        return Err(OutputError::Options {
            message: format!("full_scale {} must be a finite number > 0", num(full_scale)),
            options: vec!["full_scale"],
        });
    }
    let text = std::fs::read_to_string(dump).map_err(|e| {
        OutputError::Input(format!(
            "cannot read the LAMMPS dump {}: {e}",
            dump.display()
        ))
    })?;
    crate::dem::lammps::height_maps(&text, ppd, full_scale, height, radius).map_err(|source| {
        OutputError::Table {
            what: format!("LAMMPS dump {}", dump.display()),
            source: Box::new(source),
        }
    })
}
