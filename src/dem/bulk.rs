//! The layer's bulk behaviour over a run, from its trace: what a convergence study of the
//! DEM compares across steps, stiffnesses and contact laws (results/dem_convergence/).
//!
//! Per drive period k (phase φ = ω t from 0, the plate at z = 0 going up, to 360°):
//! - the take-off and landing phases: the ends of the period's flight, the longest span
//!   in which the plate's load Σ k_n δ over the layer's weight stays below ½ (the
//!   inelastic ball's take-off is sin φ = 1/Γ; a landing after 360° is counted on past
//!   it), each linear between trace samples;
//! - the centre of mass's apex, its largest height in the period (d);
//! - the period's means of the horizontal, vertical (about the centre of mass's motion) and
//!   rotational kinetic energy per grain (m g d), and its largest overlaps (d).
//!
//! Each is then averaged over the periods from `skip` on, with the standard error of that
//! mean from the period-to-period spread (s/√P; the periods of a driven layer decorrelate
//! within one or two). Over the same periods, the centre of mass's height against the
//! drive phase, what two engines' runs of one scene compare (results/
//! dem_lammps_agreement/): at each of [`PROFILE_BINS`] phases φ_b = 360° (b + ½)/B, per
//! period linear between the trace samples around it, then averaged over the periods (at
//! the same phases whatever the sampling: a bin's mean of its samples would be taken at
//! the samples' own mean phase, which two samplings put apart). A frequency-modulated drive has no fixed phase: no
//! summary.

use super::driver::TraceRow;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Phase bins of the centre of mass's profile ([`BulkSummary::com_profile_d`]): 10° each.
pub const PROFILE_BINS: usize = 36;

/// The phase (degrees) of the profile's bin `b`: 360° (b + ½)/[`PROFILE_BINS`].
pub fn profile_phase_deg(b: usize) -> f64 {
    360.0 * (b as f64 + 0.5) / PROFILE_BINS as f64
}

/// A mean over drive periods and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mean {
    /// The mean over the periods.
    pub mean: f64,
    /// Its standard error, s/√P (0 with one period).
    pub stderr: f64,
}

/// The finite values' count, mean and sample variance (0 with one value); None without
/// any.
pub fn moments(values: impl IntoIterator<Item = f64>) -> Option<(usize, f64, f64)> {
    let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    Some((v.len(), mean, var))
}

impl Mean {
    fn of(values: &[f64]) -> Option<Mean> {
        let (n, mean, var) = moments(values.iter().copied())?;
        Some(Mean {
            mean,
            stderr: (var / n as f64).sqrt(),
        })
    }
}

/// The bulk summary of a run (see the module docs); summary.json's `bulk`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BulkSummary {
    /// Drive periods averaged (from `first_period` on).
    pub periods: usize,
    /// The first period averaged.
    pub first_period: usize,
    /// Horizontal kinetic energy per grain (m g d).
    pub horizontal_ke: Option<Mean>,
    /// Vertical kinetic energy per grain about the centre of mass's motion (m g d).
    pub vertical_ke: Option<Mean>,
    /// Rotational kinetic energy per grain (m g d).
    pub rotational_ke: Option<Mean>,
    /// Take-off phase (degrees).
    pub takeoff_deg: Option<Mean>,
    /// Landing phase (degrees; above 360 when the layer lands in the next period).
    pub landing_deg: Option<Mean>,
    /// The centre of mass's apex (d).
    pub com_apex_d: Option<Mean>,
    /// Each period's largest grain–grain overlap (d).
    pub max_overlap_d: Option<Mean>,
    /// Each period's largest grain–plate overlap (d).
    pub max_plate_overlap_d: Option<Mean>,
    /// The centre of mass's height (d) at the phases 360° (b + ½)/[`PROFILE_BINS`],
    /// averaged over the periods (module docs; NaN where no period has samples around
    /// it; empty in summaries written before it was kept).
    #[serde(default, skip_serializing_if = "Vec::is_empty", with = "nan_as_null")]
    pub com_profile_d: Vec<f64>,
}

/// A profile's NaN (an empty bin) as JSON null, and back.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.is_finite().then_some(*x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

impl BulkSummary {
    /// The observable summary.json names `key` (`horizontal_ke`, `vertical_ke`,
    /// `rotational_ke`, `takeoff_deg`, `landing_deg`, `com_apex_d`, `max_overlap_d`,
    /// `max_plate_overlap_d`); None for another key or an observable not measured.
    pub fn get(&self, key: &str) -> Option<Mean> {
        match key {
            "horizontal_ke" => self.horizontal_ke,
            "vertical_ke" => self.vertical_ke,
            "rotational_ke" => self.rotational_ke,
            "takeoff_deg" => self.takeoff_deg,
            "landing_deg" => self.landing_deg,
            "com_apex_d" => self.com_apex_d,
            "max_overlap_d" => self.max_overlap_d,
            "max_plate_overlap_d" => self.max_plate_overlap_d,
            _ => None,
        }
    }
}

/// The flight of one period: the longest run of samples with `load` below `level`
/// that starts in the period (phase `x` < 360°; a rattling grain's brief lift-offs are
/// shorter), its two ends linear between the samples around them: (take-off, landing) in
/// degrees, the landing NaN when the run outlasts the samples.
fn flight(x: &[f64], load: &[f64], level: f64) -> Option<(f64, f64)> {
    let cross = |k: usize| {
        let (a, b) = (load[k - 1] - level, load[k] - level);
        x[k - 1] + (x[k] - x[k - 1]) * a / (a - b)
    };
    let mut best: Option<(usize, usize)> = None;
    let mut k = 1;
    while k < load.len() {
        if load[k - 1] >= level && load[k] < level && x[k - 1] < 360.0 {
            let start = k;
            while k < load.len() && load[k] < level {
                k += 1;
            }
            if best.is_none_or(|(s, e)| k - start > e - s) {
                best = Some((start, k));
            }
        } else {
            k += 1;
        }
    }
    best.map(|(s, e)| (cross(s), if e < load.len() { cross(e) } else { f64::NAN }))
}

/// The bulk summary of `trace` (drive angular frequency `omega` in 1/√(d/g)) over the
/// periods from `skip` on; None without agitation samples (an old trace) or a full
/// period after `skip`.
pub fn summarize(trace: &[TraceRow], omega: f64, skip: usize) -> Option<BulkSummary> {
    let rows: Vec<&TraceRow> = trace
        .iter()
        .filter(|r| r.agitation.is_some() && r.time >= 0.0)
        .collect();
    let period_of = |r: &TraceRow| (omega * r.time / (2.0 * PI)).floor() as usize;
    let last = rows.last().map(|r| period_of(r))?;
    let mut per = PerPeriod::default();
    // Periods with a sample after them (the last one may be cut short).
    for k in skip..last {
        let span: Vec<&&TraceRow> = rows
            .iter()
            .filter(|r| {
                let p = period_of(r);
                p == k || p == k + 1
            })
            .collect();
        let phase: Vec<f64> = span
            .iter()
            .map(|r| omega * r.time * 180.0 / PI - 360.0 * k as f64)
            .collect();
        let ag: Vec<super::Agitation> = span.iter().filter_map(|r| r.agitation).collect();
        let own: Vec<usize> = (0..span.len()).filter(|&i| phase[i] < 360.0).collect();
        if own.len() < 4 {
            continue;
        }
        let load: Vec<f64> = ag.iter().map(|a| a.plate_load).collect();
        let (takeoff, landing) = flight(&phase, &load, 0.5).unwrap_or((f64::NAN, f64::NAN));
        per.takeoff.push(takeoff);
        per.landing.push(landing);
        let mean = |f: &dyn Fn(&super::Agitation) -> f64| {
            own.iter().map(|&i| f(&ag[i])).sum::<f64>() / own.len() as f64
        };
        // The largest value, NaN where any sample lacks it (a quantity not traced).
        let most = |f: &dyn Fn(&super::Agitation) -> f64| {
            own.iter().map(|&i| f(&ag[i])).fold(0.0, |m: f64, x| {
                if m.is_nan() || x.is_nan() {
                    f64::NAN
                } else {
                    m.max(x)
                }
            })
        };
        per.horizontal.push(mean(&|a| a.horizontal));
        per.vertical.push(mean(&|a| a.vertical));
        per.rotational.push(mean(&|a| a.rotational));
        per.overlap.push(most(&|a| a.max_overlap));
        per.plate_overlap.push(most(&|a| a.max_plate_overlap));
        per.apex
            .push(own.iter().map(|&i| span[i].com_z).fold(f64::MIN, f64::max));
        for (b, slot) in per.profile.iter_mut().enumerate() {
            if let Some(z) = between(&rows, omega, k, profile_phase_deg(b)) {
                slot.0 += z;
                slot.1 += 1;
            }
        }
    }
    if per.horizontal.is_empty() {
        return None;
    }
    Some(BulkSummary {
        periods: per.horizontal.len(),
        first_period: skip,
        horizontal_ke: Mean::of(&per.horizontal),
        vertical_ke: Mean::of(&per.vertical),
        rotational_ke: Mean::of(&per.rotational),
        takeoff_deg: Mean::of(&per.takeoff),
        landing_deg: Mean::of(&per.landing),
        com_apex_d: Mean::of(&per.apex),
        max_overlap_d: Mean::of(&per.overlap),
        max_plate_overlap_d: Mean::of(&per.plate_overlap),
        com_profile_d: per
            .profile
            .iter()
            .map(|&(sum, n)| if n > 0 { sum / n as f64 } else { f64::NAN })
            .collect(),
    })
}

/// The centre of mass's height at phase `deg` of period `k` (ω t = 2π k + deg°), linear
/// between the two samples of `rows` (time order) around it; None outside them.
fn between(rows: &[&TraceRow], omega: f64, k: usize, deg: f64) -> Option<f64> {
    let t = (2.0 * PI * k as f64 + deg.to_radians()) / omega;
    let j = rows.partition_point(|r| r.time < t);
    let (a, b) = (rows.get(j.checked_sub(1)?)?, rows.get(j)?);
    let w = if b.time > a.time {
        (t - a.time) / (b.time - a.time)
    } else {
        0.0
    };
    Some(a.com_z + w * (b.com_z - a.com_z))
}

/// The per-period values before averaging.
struct PerPeriod {
    takeoff: Vec<f64>,
    landing: Vec<f64>,
    horizontal: Vec<f64>,
    vertical: Vec<f64>,
    rotational: Vec<f64>,
    overlap: Vec<f64>,
    plate_overlap: Vec<f64>,
    apex: Vec<f64>,
    /// Per profile phase: the sum of the periods' interpolated heights and the periods.
    profile: [(f64, usize); PROFILE_BINS],
}

impl Default for PerPeriod {
    fn default() -> PerPeriod {
        PerPeriod {
            takeoff: Vec::new(),
            landing: Vec::new(),
            horizontal: Vec::new(),
            vertical: Vec::new(),
            rotational: Vec::new(),
            overlap: Vec::new(),
            plate_overlap: Vec::new(),
            apex: Vec::new(),
            profile: [(0.0, 0); PROFILE_BINS],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::Agitation;

    /// A trace sample at `time` with the centre of mass at `com_z`, the plate's `load`
    /// and the largest grain overlap `max_overlap`; energies ¼, ½, ⅛ and a plate overlap
    /// of 0.02.
    fn row(time: f64, com_z: f64, load: f64, max_overlap: f64) -> TraceRow {
        TraceRow {
            time,
            plate_z: 0.0,
            com_z,
            kinetic_per_grain: 0.0,
            drive_omega: None,
            agitation: Some(Agitation {
                horizontal: 0.25,
                vertical: 0.5,
                rotational: 0.125,
                plate_load: load,
                max_overlap,
                max_plate_overlap: 0.02,
            }),
        }
    }

    /// A synthetic trace: the load a square wave (on the plate from `land` to `off` + 360
    /// degrees) with a rattle (a two-sample lift-off at 5°), known energies; the summary
    /// returns the flight's ends to the sampling's linear interpolation (the rounding of
    /// the phases aside) and the means exactly.
    #[test]
    fn crossings_and_means_of_a_known_trace() {
        let omega = 2.0 * PI; // one period per unit time
        let (off, land) = (20.0, 250.0);
        let per = 360;
        let trace: Vec<TraceRow> = (0..per * 6)
            .map(|s| {
                // Samples half a degree off the steps' edges.
                let t = (s as f64 + 0.5) / per as f64;
                let phi = (360.0 * t) % 360.0;
                let on = !(off..land).contains(&phi) && !(5.0..7.0).contains(&phi);
                let load = if on { 1.0 } else { 0.0 };
                row(t, 2.0 + (phi * PI / 180.0).sin(), load, 0.01)
            })
            .collect();
        let b = summarize(&trace, omega, 1).unwrap();
        assert_eq!(b.periods, 4);
        // A step between two samples one degree apart crosses ½ half-way between them.
        let t = b.takeoff_deg.unwrap();
        assert!((t.mean - off).abs() < 1e-6 && t.stderr < 1e-6, "{t:?}");
        let l = b.landing_deg.unwrap();
        assert!((l.mean - land).abs() < 1e-6, "{l:?}");
        assert_eq!(b.horizontal_ke.unwrap().mean, 0.25);
        // The apex sampled half a degree off the top: 1 − cos 0.5° = 3.8e-5 below it.
        assert!((b.com_apex_d.unwrap().mean - 3.0).abs() < 4e-5);
        assert_eq!(b.max_plate_overlap_d.unwrap().mean, 0.02);
        // The profile: 2 + sin φ at φ_b = 10° b + 5°, linear between the samples 1°
        // apart around it (at φ_b ± ½°): below sin φ_b by (1 − cos ½°) sin φ_b.
        assert_eq!(b.com_profile_d.len(), PROFILE_BINS);
        for (k, z) in b.com_profile_d.iter().enumerate() {
            let phi = (10.0 * k as f64 + 5.0).to_radians();
            let expect = 2.0 + 0.5f64.to_radians().cos() * phi.sin();
            assert!((z - expect).abs() < 1e-9, "bin {k}: {z} against {expect}");
        }
    }

    /// A quantity a trace lacks (NaN: LAMMPS's decks trace no grain–grain overlap) has
    /// no mean, rather than a zero.
    #[test]
    fn an_untraced_quantity_has_no_mean() {
        let omega = 2.0 * PI;
        let trace: Vec<TraceRow> = (0..360 * 3)
            .map(|s| row((s as f64 + 0.5) / 360.0, 1.0, 1.0, f64::NAN))
            .collect();
        let b = summarize(&trace, omega, 0).unwrap();
        assert_eq!(b.max_overlap_d, None);
        assert_eq!(b.max_plate_overlap_d.unwrap().mean, 0.02);
    }

    /// The profile does not depend on where the samples fall: one curve z = 2 + sin φ
    /// sampled at 64 fixed phases per period and with a drifting phase (64.39 samples
    /// per period, as a LAMMPS deck's trace) gives profiles within the linear
    /// interpolation's error ⅛ max|z″| h² = (2π/64)²/8 = 1.2e-3 of each other.
    #[test]
    fn the_profile_does_not_depend_on_the_sampling() {
        let omega = 2.0 * PI;
        let trace = |per_period: f64, offset: f64| -> Vec<TraceRow> {
            (0..(per_period * 12.0) as usize)
                .map(|s| {
                    let t = (s as f64 + offset) / per_period;
                    row(t, 2.0 + (omega * t).sin(), 1.0, 0.0)
                })
                .collect()
        };
        let fixed = summarize(&trace(64.0, 0.0), omega, 1)
            .unwrap()
            .com_profile_d;
        let drifting = summarize(&trace(64.39, 0.3), omega, 1)
            .unwrap()
            .com_profile_d;
        let bound = (2.0 * PI / 64.0f64).powi(2) / 8.0;
        for (b, (x, y)) in fixed.iter().zip(&drifting).enumerate() {
            let exact = 2.0 + (2.0 * PI * (b as f64 + 0.5) / PROFILE_BINS as f64).sin();
            assert!(
                (x - exact).abs() <= bound && (y - exact).abs() <= bound,
                "bin {b}: {x} {y} {exact}"
            );
        }
    }
}
