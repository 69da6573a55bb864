//! The files of `granlat track`: `trajectory/` (the tracked sites), `peaks.csv` (every
//! localized peak: `frame,x_px,y_px,amplitude,sigma_px,error_px,site`, site −1 for a
//! peak linked to none) and `structure.csv` (ξ, Ψ₄ from the images).

use super::OutputError;
use crate::io::{num, Csv};
use crate::jobs::TrackJob;
use std::path::Path;

/// What [`write()`] writes into its folder.
pub const FILES: &[&str] = &["trajectory", "peaks.csv", "structure.csv"];

/// Write a track job's files into `out`.
pub fn write(job: &TrackJob, out: &Path) -> Result<(), OutputError> {
    let tracked = &job.tracked;
    tracked.trajectory.write(&out.join("trajectory"))?;
    peaks_table(job).write(&out.join("peaks.csv"))?;
    super::structure_table(&job.structure).write(&out.join("structure.csv"))?;
    Ok(())
}

/// peaks.csv: every localized peak of a track job (what [`write()`] writes).
pub fn peaks_table(job: &TrackJob) -> Csv {
    let tracked = &job.tracked;
    let mut csv = Csv::new(&[
        "frame",
        "x_px",
        "y_px",
        "amplitude",
        "sigma_px",
        "error_px",
        "site",
    ]);
    for tp in &tracked.peaks {
        let (p, site) = (
            &tp.peak,
            tp.site.map_or("-1".to_string(), |s| s.to_string()),
        );
        csv.row(&[
            &tp.frame,
            &num(p.x),
            &num(p.y),
            &num(p.amplitude),
            &num(p.sigma),
            &num(p.error),
            &site,
        ]);
    }
    csv
}
