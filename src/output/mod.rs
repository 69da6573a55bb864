//! Outputs: the files a run leaves, written atomically from typed records — the layer
//! between the jobs ([`crate::jobs`], which do no I/O) and the command line (which only
//! parses and prints). A library user runs a DEM scene into a folder, analyses its frames or writes
//! a fit through these functions exactly as `granlat` does.
//!
//! - [`dem`]: a DEM scene run into `results/NAME/` (checkpoints, frames, trace,
//!   summary.json, the analysis of its frames); [`dem_tables`]: the tables over all DEM
//!   scenes (dem_status.md, dem_wavelength.md); [`dem_groups`]: runs drawn together
//!   (the melting figures and study, the FM prediction, the imprint comparison);
//! - [`dispersion`]: a scene's normal modes and Bloch bands;
//! - [`excite`]: a forcing analysis (growth.csv, excite.json, the stability chart);
//! - [`frames`]: frame folders (a rendered trajectory, a LAMMPS dump's height maps);
//! - [`fit`]: fit.json, dispersion_points.csv and fit.png of a trajectory;
//! - [`simulate`]: a lattice scene's runs (observables, structure, summary, trajectory);
//! - [`spectrum`]: the (k, f) power and image power maps;
//! - [`predict`]: a prediction's record, figure and the DEM scene that checks it;
//! - [`reproduce`]: the scenes `granlat reproduce` runs and its reproduce.md;
//! - [`roundtrip`]: the camera round trip's tables, figures and record;
//! - [`run`]: every job of a scene's `[ask]` (`granlat run`): the folders, the files;
//! - [`track`]: a tracked frame stack (trajectory/, peaks.csv, structure.csv);
//! - [`write_figure`]: every figure, as `STEM.png` and `STEM.svg`.

pub mod dem;
pub mod dem_agreement;
pub mod dem_convergence;
pub mod dem_groups;
pub mod dem_tables;
pub mod dispersion;
pub mod excite;
pub mod fit;
pub mod frames;
pub mod predict;
pub mod reproduce;
pub mod roundtrip;
pub mod run;
pub mod simulate;
pub mod spectrum;
pub mod track;

use crate::io::{self, WriteError};
use crate::plot::{self, PlotError};
use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::prelude::{BitMapBackend, SVGBackend};
use std::path::Path;

/// A failure writing outputs: a file that could not be written or a figure that could
/// not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file or folder could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// An input (a scene, a folder) could not be read.
    #[error("{0}")]
    Input(String),
    /// An option refused (a number outside its range, a missing one), the message
    /// naming `options` as the library spells them (`pixels_per_diameter`; each front
    /// end respells them, [`crate::remedy::Words`]).
    #[error("{message}")]
    Options {
        /// The one-line message.
        message: String,
        /// The options it names.
        options: Vec<&'static str>,
    },
    /// A table (a dump) that cannot be read as asked, and which.
    #[error("{what}: {source}")]
    Table {
        /// The table, in words ("LAMMPS dump run/dump.strobe").
        what: String,
        /// Why (boxed: the error stays small).
        source: Box<crate::import::ImportError>,
    },
}

impl crate::remedy::Remedied for OutputError {
    fn options(&self) -> Vec<&'static str> {
        match self {
            OutputError::Options { options, .. } => options.clone(),
            _ => Vec::new(),
        }
    }

    fn said(&self, words: &crate::remedy::Words) -> String {
        match self {
            OutputError::Table { what, source } => format!("{what}: {}", source.said(words)),
            _ => crate::remedy::plainly(self, words),
        }
    }
}

/// What a written job tells its user, in the order the command line prints it: warnings
/// (`granlat: warning: …` on stderr), notes (stderr as they are) and the result lines
/// (stdout).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Said {
    /// What the user must know about the result.
    pub warnings: Vec<String>,
    /// How it went (timings, the camera round trip's line).
    pub notes: Vec<String>,
    /// The results, a line per lattice or run.
    pub lines: Vec<String>,
}

impl Said {
    /// Everything `other` says after what this says.
    pub fn extend(&mut self, other: Said) {
        self.warnings.extend(other.warnings);
        self.notes.extend(other.notes);
        self.lines.extend(other.lines);
    }
}

/// Render a figure and write `STEM.png` and `STEM.svg` into `out` (atomically). The two
/// closures draw the same figure on the bitmap and on the SVG backend.
pub fn write_figure<F, G>(
    out: &Path,
    stem: &str,
    size: (u32, u32),
    draw_png: F,
    draw_svg: G,
) -> Result<(), OutputError>
where
    F: FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> crate::plot::Drawn + Send,
    G: FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> crate::plot::Drawn + Send,
{
    let fig = plot::render(&format!("{stem}.png"), size, draw_png, draw_svg)?;
    io::ensure_dir(out)?;
    io::write_atomic(&out.join(format!("{stem}.png")), &fig.png)?;
    io::write_atomic(&out.join(format!("{stem}.svg")), fig.svg.as_bytes())?;
    Ok(())
}

/// The paper's Fig. 5 into `out`: `lindemann.png` (γ_M(t) curves with the melting
/// line) and `structure.png` (ξ(t), Ψ₄(t) per run), titled `name` + `suffix`; the
/// drive frequency (Hz), when given, adds a drive-period axis.
pub fn write_melting_figures(
    out: &Path,
    name: &str,
    suffix: &str,
    curves: &[plot::lindemann::Curve],
    structures: &[(String, Vec<crate::structure::StructurePoint>)],
    drive_hz: Option<f64>,
) -> Result<(), OutputError> {
    use plot::{lindemann, structure};
    // The two figures are independent: drawn and encoded side by side.
    let (a, b) = rayon::join(
        || {
            let title = format!("{name}: Lindemann ratio γ_M(t){suffix}");
            write_figure(
                out,
                "lindemann",
                lindemann::SIZE,
                |r| lindemann::draw(r, curves, &title, drive_hz),
                |r| lindemann::draw(r, curves, &title, drive_hz),
            )
        },
        || {
            let title = format!("{name}: correlation length and square order{suffix}");
            write_figure(
                out,
                "structure",
                structure::SIZE,
                |r| structure::draw(r, structures, &title),
                |r| structure::draw(r, structures, &title),
            )
        },
    );
    a.and(b)
}

/// structure.csv: ξ (lattice constants; `xi_box_limited` where it reached the box) and
/// Ψ₄ per structure sample, as `simulate` and `track` write it.
pub fn structure_table(points: &[crate::structure::StructurePoint]) -> crate::io::Csv {
    let mut sc = crate::io::Csv::new(&["time", "xi", "xi_box_limited", "psi4"]);
    for p in points {
        let n = crate::io::num;
        sc.row(&[&n(p.time), &n(p.xi), &p.box_limited, &n(p.psi4)]);
    }
    sc
}
