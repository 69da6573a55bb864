//! What a DEM run shows, judged by fixed criteria: pure functions of a run's analysis
//! ([`DemAnalysis`]) and its `melting.csv` series ([`Series`]); `output::dem` writes
//! the table (results/dem_status.md).
//!
//! The criteria:
//! - the wavelength is reproduced within [`WAVELENGTH_TOLERANCE`] of
//!   λ/H = 1 + 1.1 f*^(−1.32);
//! - tracking is reliable with at least [`MIN_RELIABLE_SITES`] sites and at most
//!   [`MAX_MISSING_FRACTION`] of the site-frames missing (judged from
//!   [`SWITCH_WINDOW_PERIODS`] before a friction switch on, where it is used);
//! - a square lattice when the tracked frames' mean Ψ₄ reaches [`SQUARE_PSI4`] and the
//!   tracked lattice's sides agree within [`SQUARE_SIDES`] and its angle is within
//!   [`SQUARE_ANGLE_DEG`] of 90°;
//! - melting after a friction switch when γ_M over the record's last ten drive periods
//!   exceeds [`crate::excite::MELTING_LINDEMANN`] and twice its value over the ten
//!   periods before the switch.

use crate::dem::analysis::DemAnalysis;
use crate::excite::MELTING_LINDEMANN;

/// Relative deviation of the measured from the predicted wavelength still "reproduced".
pub const WAVELENGTH_TOLERANCE: f64 = 0.25;
/// Mean Ψ₄ at or above which the tracked lattice counts as square.
pub const SQUARE_PSI4: f64 = 0.7;
/// Largest relative difference of the tracked lattice's two sides for a square.
pub const SQUARE_SIDES: f64 = 0.05;
/// Largest deviation of the tracked lattice's angle from 90° for a square (degrees).
pub const SQUARE_ANGLE_DEG: f64 = 5.0;
/// Fewest tracked sites for a reliable lattice (3 x 3).
pub const MIN_RELIABLE_SITES: u64 = 9;
/// Largest fraction of missing site-frames for a reliable lattice.
pub const MAX_MISSING_FRACTION: f64 = 0.3;
/// Drive periods on either side of a friction switch that its verdict compares: the
/// state just before it and the end of the record.
pub const SWITCH_WINDOW_PERIODS: f64 = 10.0;

/// A table of numbers with named columns and a `time_s` column (a run's melting.csv).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Column names.
    pub head: Vec<String>,
    /// Rows, one value per column (NaN where a cell does not parse).
    pub rows: Vec<Vec<f64>>,
}

impl Series {
    /// Parse CSV text (header line, then numbers); empty text gives an empty series.
    pub fn parse(text: &str) -> Series {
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

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.head.iter().position(|h| h == name)
    }

    /// The values of column `name`, None without it.
    pub fn values(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.column(name)?;
        Some(
            self.rows
                .iter()
                .map(|r| r.get(c).copied().unwrap_or(f64::NAN))
                .collect(),
        )
    }

    /// The last `time_s`.
    pub fn last_time(&self) -> Option<f64> {
        let ct = self.column("time_s")?;
        self.rows
            .iter()
            .filter_map(|r| r.get(ct).copied())
            .reduce(f64::max)
    }

    /// Mean of the finite values of `col` over rows whose `time_s` lies in [from, to);
    /// None when there are none.
    pub fn mean(&self, col: &str, from: f64, to: f64) -> Option<f64> {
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

/// What a friction switch did to the tracked lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Melting {
    /// γ_M rose through the melting line and to more than twice its value before.
    Melts,
    /// It did not.
    DoesNotMelt,
    /// Tracking was unreliable around the switch: no verdict.
    Inconclusive,
}

/// The means compared around a friction switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchVerdict {
    /// Mean γ_M over the window before the switch.
    pub lindemann_before: f64,
    /// Mean γ_M over the record's last window.
    pub lindemann_after: f64,
    /// Mean ξ (a) over the window before the switch (NaN without values).
    pub xi_before: f64,
    /// Mean ξ (a) over the last window.
    pub xi_after: f64,
    /// The largest ξ the tracked n x n block can show ([`crate::structure::perfect_xi`]):
    /// a ξ before the switch within [`crate::structure::BOX_CAP_FRACTION`] of it is the
    /// box's, not a correlation length of the order.
    pub xi_cap: f64,
    /// The verdict.
    pub melting: Melting,
}

/// How reliable the tracked lattice is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracking {
    /// Tracked sites.
    pub sites: u64,
    /// Fraction of site-frames missing where tracking is judged.
    pub missing: f64,
    /// Enough sites and few enough missing.
    pub reliable: bool,
    /// Mean Ψ₄ over the record.
    pub psi4: f64,
    /// The tracked lattice's sides (d) and angle (degrees), when recorded.
    pub shape: Option<([f64; 2], f64)>,
}

/// Why a run has no tracked lattice: the tracker's reason.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Untracked(pub String);

/// A DEM run judged.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// Measured λ / predicted λ − 1.
    pub wavelength_off: f64,
    /// The tracked lattice, or why none was tracked.
    pub tracking: Result<Tracking, Untracked>,
    /// The friction switch, when the scene has one: None when there are not enough
    /// tracked frames on both sides.
    pub switch: Option<Option<SwitchVerdict>>,
    /// μ_plate after the switch, when known ([`Status::with_friction_after`]): what the
    /// paper's MD did there — melted (μ → 0 or 0.1) or weakly oscillated (μ = 0.5).
    pub friction_after: Option<f64>,
}

/// μ_plate after a switch from which the paper's MD lattice weakly oscillates instead of
/// melting (its μ = 0.5 run); below it (0 and 0.1) the lattice melted.
pub const PAPER_OSCILLATING_FRICTION: f64 = 0.5;

/// The cap of ξ for a tracked block of `sites` (n² of them): the perfect n x n lattice's
/// ξ (NaN below 2 x 2).
pub fn xi_cap(sites: u64) -> f64 {
    let n = (sites as f64).sqrt().round() as usize;
    if n < 2 {
        f64::NAN
    } else {
        crate::structure::perfect_xi(n, true)
    }
}

/// ξ before and after a switch in words: "ξ 2.10 → 1.30 a", and, when the value before is
/// within [`crate::structure::BOX_CAP_FRACTION`] of the box's cap, that it is the box's
/// (no correlation length of the order to fall from).
pub fn xi_words(before: f64, after: f64, cap: f64) -> String {
    if before >= crate::structure::BOX_CAP_FRACTION * cap {
        format!("ξ {before:.2} → {after:.2} a (the value before is the box's cap, {cap:.2} a, not a correlation length of the order)")
    } else {
        format!("ξ {before:.2} → {after:.2} a")
    }
}

/// Judge a run from its analysis, its melting series and the drive frequency (Hz).
pub fn judge(a: &DemAnalysis, melting: &Series, drive_hz: f64) -> Status {
    let lam = a.wavelength_d.unwrap_or(f64::NAN);
    let pred = a.wavelength_predicted_d.unwrap_or(f64::NAN);
    let frames = a.frames.unwrap_or(0).max(1);
    let window = SWITCH_WINDOW_PERIODS / drive_hz;
    // Tracking is judged where it is used: from a window before the switch on.
    let judged_from = a.switch_time_s.map_or(0.0, |ts| ts - window);
    let missing = melting
        .mean("missing_fraction", judged_from, f64::INFINITY)
        .unwrap_or(
            a.missing_site_frames.unwrap_or(0) as f64
                / (a.tracked_sites.unwrap_or(1).max(1) * frames) as f64,
        );
    let reliable =
        a.tracked_sites.unwrap_or(0) >= MIN_RELIABLE_SITES && missing <= MAX_MISSING_FRACTION;
    let tracking = match a.tracked_sites {
        Some(sites) => Ok(Tracking {
            sites,
            missing,
            reliable,
            psi4: melting.mean("psi4", 0.0, f64::INFINITY).unwrap_or(f64::NAN),
            shape: a.lattice_sides_d.zip(a.lattice_angle_deg),
        }),
        None => Err(Untracked(
            a.tracking.clone().unwrap_or_else(|| "not tracked".into()),
        )),
    };
    let switch = a.switch_time_s.map(|ts| {
        let end = melting.last_time().unwrap_or(ts);
        let tail = (end - window).max(ts);
        let before = melting.mean("lindemann", ts - window, ts)?;
        let after = melting.mean("lindemann", tail, f64::INFINITY)?;
        Some(SwitchVerdict {
            lindemann_before: before,
            lindemann_after: after,
            xi_before: melting.mean("xi_a", ts - window, ts).unwrap_or(f64::NAN),
            xi_after: melting
                .mean("xi_a", tail, f64::INFINITY)
                .unwrap_or(f64::NAN),
            xi_cap: xi_cap(a.tracked_sites.unwrap_or(0)),
            melting: if !reliable {
                Melting::Inconclusive
            } else if after > MELTING_LINDEMANN && after > 2.0 * before {
                Melting::Melts
            } else {
                Melting::DoesNotMelt
            },
        })
    });
    Status {
        wavelength_off: lam / pred - 1.0,
        tracking,
        switch,
        friction_after: None,
    }
}

impl Status {
    /// The status with the run's μ_plate after its switch, so the verdict compares with
    /// what the paper's MD did at that friction (a control that keeps μ = 0.5 and melts
    /// is not "as in the paper").
    pub fn with_friction_after(mut self, mu: f64) -> Status {
        self.friction_after = Some(mu);
        self
    }

    /// The lattice column of the status table.
    pub fn lattice_text(&self) -> String {
        match &self.tracking {
            Ok(t) => format!("{} sites tracked, mean Ψ₄ {:.2}", t.sites, t.psi4),
            Err(why) => why.0.clone(),
        }
    }

    /// The verdict column of the status table: the criteria met and not met, in words.
    pub fn verdict_text(&self) -> String {
        let mut verdict = Vec::new();
        let off = self.wavelength_off;
        verdict.push(if off.abs() <= WAVELENGTH_TOLERANCE {
            format!("wavelength reproduced ({:+.0} %)", 100.0 * off)
        } else {
            format!("wavelength NOT reproduced ({:+.0} %)", 100.0 * off)
        });
        match &self.tracking {
            Ok(t) => {
                if !t.reliable {
                    verdict.push(format!(
                        "tracking unreliable ({} sites, {:.0} % of site-frames missing{})",
                        t.sites,
                        100.0 * t.missing,
                        if self.switch.is_some() {
                            " around the switch"
                        } else {
                            ""
                        }
                    ));
                }
                let shape = t.shape.map_or(String::new(), |([a, b], angle)| {
                    format!(", sides {a:.1} and {b:.1} d, angle {angle:.1}°")
                });
                let square_shape = t.shape.is_none_or(|([a, b], angle)| {
                    (a / b - 1.0).abs() <= SQUARE_SIDES && (angle - 90.0).abs() <= SQUARE_ANGLE_DEG
                });
                verdict.push(if t.psi4 >= SQUARE_PSI4 && square_shape {
                    format!("square lattice (Ψ₄ = {:.2}{shape})", t.psi4)
                } else {
                    format!("no clean square lattice (Ψ₄ = {:.2}{shape})", t.psi4)
                });
            }
            Err(_) => verdict.push("no lattice tracked".into()),
        }
        match self.switch {
            Some(Some(s)) => verdict.push(format!(
                "γ_M {:.3} over the {SWITCH_WINDOW_PERIODS} periods before the switch → {:.3} over the last {SWITCH_WINDOW_PERIODS}, {}: {}",
                s.lindemann_before,
                s.lindemann_after,
                xi_words(s.xi_before, s.xi_after, s.xi_cap),
                match (s.melting, self.friction_after) {
                    (Melting::Inconclusive, _) => "inconclusive (tracking unreliable)",
                    (Melting::Melts, Some(mu)) if mu >= PAPER_OSCILLATING_FRICTION =>
                        "melts, where the paper's lattice (μ = 0.5) only weakly oscillates",
                    (Melting::DoesNotMelt, Some(mu)) if mu >= PAPER_OSCILLATING_FRICTION =>
                        "stays a lattice, as the paper's does at μ = 0.5",
                    (Melting::Melts, _) => "melts, as in the paper",
                    (Melting::DoesNotMelt, _) => "does NOT melt as in the paper",
                }
            )),
            Some(None) => verdict.push("switch: not enough tracked frames on both sides".into()),
            None => {}
        }
        verdict.join("; ")
    }
}
