//! The rules a DEM scene must keep: every key's range, and what the keys must agree on
//! (one line per broken rule, naming the key and the fix).

use super::{
    ContactModel, Dashpot, DemScene, RestitutionKeys, RestitutionLaw, MAX_GRAINS, MAX_STEPS,
    MIN_PERIOD_STEPS, STEP_LIMIT,
};
use crate::io::num;
use crate::schema::{SceneError, Validator};

impl RestitutionKeys<'_> {
    fn validate(&self, v: &mut Validator) {
        let key = |k: &str| format!("{}.{k}", self.prefix);
        if let Some(e) = self.restitution {
            v.restitution(&key("restitution"), e);
        }
        v.check(
            &key("tangential_stiffness_ratio"),
            &num(self.ratio),
            self.ratio.is_finite() && self.ratio > 0.0 && self.ratio <= 2.0,
            "a number 0 < k_t/k_n <= 2 (2/7: LAMMPS's default; about 0.125 gives Bizon's rotational restitution 0.35)",
        );
        match (self.law, self.slope, self.restitution) {
            (RestitutionLaw::Constant, Some(b), _) => v.check(
                &key("restitution_slope"),
                &num(b),
                false,
                "only with restitution_law = \"bizon\" (remove it, or set the law)",
            ),
            (RestitutionLaw::Bizon, Some(b), e) => {
                v.check(
                    &key("restitution_slope"),
                    &num(b),
                    b.is_finite() && (0.0..1.0).contains(&b),
                    "a number 0 <= B < 1 (e₀ = 1 − B > 0)",
                );
                if let Some(e) = e {
                    v.check(
                        &key("restitution_slope"),
                        &format!("{b} with restitution {e}"),
                        (1.0 - b - e).abs() < 1e-12,
                        "B = 1 − restitution (e is continuous at √(g d)): give one of the two",
                    );
                }
            }
            _ => {}
        }
    }
}

impl DemScene {
    pub(super) fn validate(&self, file: &str) -> Result<(), SceneError> {
        let mut v = Validator { file, first: None };
        v.name(&self.name);
        let d = &self.dem;
        v.positive("dem.grains.diameter_mm", d.grains.diameter_mm);
        v.range(
            "dem.grains.polydispersity",
            d.grains.polydispersity,
            0.0,
            0.3,
        );
        self.grain_keys().validate(&mut v);
        v.non_negative("dem.grains.friction", d.grains.friction);
        v.positive("dem.grains.stiffness", d.grains.stiffness);
        v.positive("dem.plate.gamma", d.plate.acceleration);
        v.positive("dem.plate.drive_hz", d.plate.drive_hz);
        self.plate_keys().validate(&mut v);
        v.non_negative("dem.plate.friction", d.plate.friction);
        v.positive("dem.layer.depth", d.layer.thickness);
        match (d.layer.box_d, d.layer.box_wavelengths) {
            (Some(_), Some(_)) => v.missing(
                "dem.layer.box",
                "give either `box` (in d) or `box_wavelengths`, not both",
            ),
            (None, None) => v.missing(
                "dem.layer.box",
                "missing: give `box` (side in d) or `box_wavelengths`",
            ),
            (Some(b), None) => v.check(
                "dem.layer.box",
                &num(b),
                b.is_finite() && b >= 3.0,
                "a side of at least 3 grain diameters",
            ),
            (None, Some(w)) => v.positive("dem.layer.box_wavelengths", w),
        }
        v.positive("dem.run.periods", d.run.periods);
        v.non_negative("dem.run.settle", d.run.settle);
        v.finite("dem.run.strobe_phase_deg", d.run.strobe_phase_deg);
        v.non_negative("dem.run.strobe_start", d.run.strobe_start);
        // A run must strobe at least one frame: its analysis reads them.
        v.check(
            "dem.run.strobe_start",
            &num(d.run.strobe_start),
            d.run.strobe_start < d.run.periods,
            &format!(
                "a period before the run's end, dem.run.periods = {} (one frame every two periods from it)",
                num(d.run.periods)
            ),
        );
        v.positive("dem.run.checkpoint_periods", d.run.checkpoint_periods);
        if let Some(f) = &d.run.start_from {
            v.check(
                "dem.run.start_from",
                &format!("{f:?}"),
                !f.trim().is_empty(),
                "the path of a run's state.bin or checkpoint.bin",
            );
        }
        v.check(
            "dem.run.trace_per_period",
            &d.run.trace_per_period.to_string(),
            (1..=10_000).contains(&d.run.trace_per_period),
            "an integer 1..=10000",
        );
        v.within(
            "dem.camera.pixels_per_diameter",
            d.camera.pixels_per_diameter,
            &crate::schema::ranges::PIXELS_PER_DIAMETER,
        );
        if let Some(f) = d.camera.full_scale {
            v.positive("dem.camera.full_scale", f);
        }
        if let Some(im) = &d.imprint {
            v.check(
                "dem.imprint.amplitude",
                &num(im.amplitude),
                im.amplitude.is_finite() && im.amplitude > 0.0 && im.amplitude <= 1.0,
                "a number 0 < a <= 1 (the relative height modulation)",
            );
            if let Some(w) = im.wavelength {
                v.check(
                    "dem.imprint.wavelength",
                    &num(w),
                    w.is_finite() && w >= 3.0,
                    "a wavelength of at least 3 grain diameters",
                );
            }
            if im.wavelength.is_some() && im.wavelength_from.is_some() {
                v.missing(
                    "dem.imprint.wavelength_from",
                    "give `wavelength` or `wavelength_from`, not both",
                );
            }
            if d.run.start_from.is_some() {
                v.missing(
                    "dem.imprint",
                    "a run that starts from another run's state pours no bed: remove [dem.imprint] or dem.run.start_from",
                );
            }
        }
        if let Some(s) = &d.schedule {
            v.non_negative("dem.schedule.plate_friction_after", s.plate_friction_after);
            v.non_negative("dem.schedule.switch_period", s.switch_period);
        }
        let p = &d.plate;
        match (p.modulation_rate_hz, p.modulation_span_hz) {
            (Some(rate), Some(span)) => {
                v.positive("dem.plate.modulation_rate_hz", rate);
                v.check(
                    "dem.plate.modulation_span_hz",
                    &num(span),
                    span.is_finite() && span >= 0.0 && span < p.drive_hz,
                    &format!(
                        "a span 0 <= f_ms < dem.plate.drive_hz = {} Hz (the drive frequency f_d ± f_ms stays positive)",
                        num(p.drive_hz)
                    ),
                );
                v.check(
                    "dem.plate.modulation_start_period",
                    &num(p.modulation_start_period),
                    p.modulation_start_period.is_finite()
                        && p.modulation_start_period >= 0.0
                        && p.modulation_start_period < d.run.periods,
                    "a drive period 0 <= start < dem.run.periods",
                );
            }
            (None, None) => {}
            _ => v.missing(
                "dem.plate.modulation_rate_hz",
                "a frequency modulation needs both modulation_rate_hz (f_mr) and modulation_span_hz (f_ms)",
            ),
        }
        if let Some(e) = v.first.take() {
            return Err(e);
        }
        let side = self.box_side();
        v.check(
            "dem.layer",
            &format!("box {side:.1} d"),
            side.is_finite() && (3.0..=10_000.0).contains(&side),
            "a box side of 3 to 10000 grain diameters",
        );
        let n = self.grain_count();
        v.check(
            "dem.layer",
            &format!("{n} grains"),
            (1..=MAX_GRAINS).contains(&n),
            &format!("1 to {MAX_GRAINS} grains (depth · 0.6 · box² / V)"),
        );
        let tc = self.contact_time();
        if let Some(k) = d.run.steps_per_contact {
            v.check(
                "dem.run.steps_per_contact",
                &num(k),
                k.is_finite() && (1.0 / STEP_LIMIT..=1e6).contains(&k),
                &format!(
                    "a number of steps per contact time from {} (the stable limit 0.2 t_c) to 1e6",
                    1.0 / STEP_LIMIT
                ),
            );
            if d.run.step.is_some() {
                v.check(
                    "dem.run.steps_per_contact",
                    &num(k),
                    false,
                    "either dem.run.step or dem.run.steps_per_contact, not both",
                );
            }
        }
        if d.grains.contact == ContactModel::Hertz && d.run.dashpot == Some(Dashpot::Calibrated) {
            v.check(
                "dem.run.dashpot",
                "\"calibrated\"",
                false,
                "\"continuous\" with contact = \"hertz\" (the calibration is that of the linear law)",
            );
        }
        if let Some(step) = d.run.step {
            v.check(
                "dem.run.step",
                &num(step),
                step.is_finite() && step > 0.0 && step <= STEP_LIMIT * tc,
                &format!(
                    "0 < step <= the stable limit {:.3e} (0.2 t_c, t_c = {tc:.3e} √(d/g) for stiffness {}): lower the step or the stiffness",
                    STEP_LIMIT * tc,
                    d.grains.stiffness
                ),
            );
        }
        let period_steps = 1.0 / (d.plate.drive_hz * self.time_unit_s()) / self.step();
        v.check(
            "dem.plate.drive_hz",
            &format!(
                "{} Hz (a drive period of {} steps for {} mm grains)",
                num(d.plate.drive_hz),
                crate::io::sig(period_steps, 3),
                num(d.grains.diameter_mm)
            ),
            period_steps >= MIN_PERIOD_STEPS,
            "slow enough that a drive period spans at least 20 steps (lower dem.plate.drive_hz, dem.grains.diameter_mm or dem.run.step)",
        );
        let (settle_steps, run_steps) = (d.run.settle / self.step(), d.run.periods * period_steps);
        let (key, value) = if settle_steps > run_steps {
            ("dem.run.settle", d.run.settle)
        } else {
            ("dem.run.periods", d.run.periods)
        };
        v.check(
            key,
            &format!(
                "{} ({} steps of {} √(d/g), settling included)",
                num(value),
                crate::io::sig(settle_steps + run_steps, 3),
                crate::io::sig(self.step(), 3)
            ),
            settle_steps + run_steps <= MAX_STEPS,
            "small enough that the run (dem.run.settle and dem.run.periods) takes at most 1e10 steps",
        );
        v.first.map_or(Ok(()), Err)
    }
}
