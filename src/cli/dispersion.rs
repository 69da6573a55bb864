//! `granlat dispersion SCENE`.

use crate::dispersion::Dispersion;
use crate::io::{self, num, Csv};
use crate::lattice::Lattice;
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// Arguments of `granlat dispersion`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (TOML; `granlat template` prints every key), e.g. models/dispersion_fd25.toml.
    pub scene: PathBuf,
    /// Output directory [default: results/SCENE_NAME/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Samples of the Bloch bands on the Γ–X edge of the path (X–M gets as many, M–Γ √2
    /// times as many).
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub points: u32,
}

/// Compute and write; returns the output directory.
pub fn run(args: &Args) -> Result<PathBuf, String> {
    let scene = super::load_scene(&args.scene)?;
    let out = super::out_dir(&args.out, &scene);
    write(&scene, &out, args.points as usize)
        .map_err(|e| format!("scene {}: {e}", args.scene.display()))?;
    Ok(out)
}

/// Compute the dispersion of `scene` and write every file into `out`.
pub fn write(scene: &Scene, out: &Path, points: usize) -> Result<(), String> {
    let lattice = Lattice::from_scene(scene);
    let d = Dispersion::compute(&lattice, points).map_err(|e| e.to_string())?;
    let title = title(scene, &lattice);
    let figure = crate::plot::render(
        "dispersion.png",
        crate::plot::dispersion::SIZE,
        |r| crate::plot::dispersion::draw(r, &d, &title),
        |r| crate::plot::dispersion::draw(r, &d, &title),
    )
    .map_err(|e| e.to_string())?;
    for w in &d.warnings {
        super::warn(w);
    }
    let e = |e: io::WriteError| e.to_string();
    io::ensure_dir(out).map_err(e)?;
    let mut modes = Csv::new(&["mode", "frequency_hz"]);
    for (i, f) in d.modes_hz.iter().enumerate() {
        modes.row(&[&i, &num(*f)]);
    }
    modes.write(&out.join("modes.csv")).map_err(e)?;
    if let Some(branch) = &d.branch_11t {
        let mut csv = Csv::new(&["k_index", "k", "frequency_hz"]);
        for p in branch {
            csv.row(&[&p.k_index, &num(p.k), &num(p.frequency_hz)]);
        }
        csv.write(&out.join("branch_11T.csv")).map_err(e)?;
    }
    let mut bands = Csv::new(&["path_position", "kx", "ky", "branch", "frequency_hz"]);
    for s in &d.path {
        bands.row(&[
            &num(s.position),
            &num(s.q[0]),
            &num(s.q[1]),
            &s.branch.label(),
            &num(s.frequency_hz),
        ]);
    }
    bands.write(&out.join("dispersion.csv")).map_err(e)?;
    let c = d.corner_frequencies_hz();
    let summary = serde_json::json!({
        "scene": scene.name,
        "size": lattice.size,
        "boundary": lattice.boundary.to_string(),
        "modes": d.modes_hz.len(),
        "zero_modes": d.zero_modes,
        "f_bz_hz": lattice.f_bz_hz(),
        "k1": lattice.springs.k1,
        "k2": lattice.springs.k2,
        "x_point_hz": [c.x_lower, c.x_upper],
        "m_point_hz": c.m,
        "highest_mode_hz": d.modes_hz.last().copied().unwrap_or(0.0),
        "warnings": d.warnings,
        "units": "frequencies in Hz; k, kx, ky, path_position in 1/(length unit of lattice.spacing)",
    });
    io::write_json(&out.join("dispersion.json"), &summary).map_err(e)?;
    io::write_atomic(&out.join("dispersion.png"), &figure.png).map_err(e)?;
    io::write_atomic(&out.join("dispersion.svg"), figure.svg.as_bytes()).map_err(e)?;
    println!(
        "{}: {n}x{n} {} lattice, {} modes ({} zero), f_BZ = {:.4} Hz, X = {:.4} / {:.4} Hz, M = {:.4} Hz -> {}",
        scene.name,
        lattice.boundary,
        d.modes_hz.len(),
        d.zero_modes,
        lattice.f_bz_hz(),
        c.x_lower,
        c.x_upper,
        c.m,
        out.display(),
        n = lattice.size,
    );
    Ok(())
}

fn title(scene: &Scene, l: &Lattice) -> String {
    let mut t = format!(
        "{}: {n}×{n} {} lattice, f_BZ = {:.3} Hz, k2/k1 = {}",
        scene.name,
        l.boundary,
        l.f_bz_hz(),
        scene.coupling.next_nearest_ratio,
        n = l.size
    );
    if let Some(x) = &scene.experiment {
        if let Some(fd) = x.drive_hz {
            t += &format!(", f_d = {fd} Hz");
        }
        if let Some(g) = x.acceleration {
            t += &format!(", Γ = {g}");
        }
    }
    t
}
