//! Validation of a parsed scene: every value against its allowed range (ranges that
//! follow from the physics and from what the arithmetic downstream can hold); the first
//! violation is the error, one line naming the key, the value and the range.

use super::{Scene, SceneError, MAX_SIZE};
use crate::io::{num, sig};
use crate::lattice::Boundary;
use crate::schema::Validator;

impl Scene {
    /// Check every value against its range; the first violation is the error.
    pub(super) fn validate(&self, file: &str) -> Result<(), SceneError> {
        let mut v = Validator { file, first: None };
        v.name(&self.name);
        let l = &self.lattice;
        v.check(
            "lattice.size",
            &l.size.to_string(),
            (2..=MAX_SIZE).contains(&l.size),
            &format!("an integer 2 <= n <= {MAX_SIZE}"),
        );
        v.positive("lattice.spacing", l.spacing);
        v.positive("lattice.mass", l.mass);
        let c = &self.coupling;
        v.positive("coupling.f_bz_hz", c.f_bz_hz);
        v.non_negative("coupling.next_nearest_ratio", c.next_nearest_ratio);
        v.non_negative("coupling.quartic", c.quartic);
        // Above 1e6 s⁻¹ (γ T beyond 10⁵ per modulation period) the Magnus steps of the
        // Floquet analysis no longer converge; the frequencies have the same ceiling.
        v.range("damping.rate", self.damping.rate, 0.0, 1e6);
        if let Some(f) = &self.forcing {
            v.positive("forcing.rate_hz", f.rate_hz);
            v.finite("forcing.phase", f.phase);
            let experiment = [f.drive_hz, f.span_hz, f.sensitivity];
            match f.depth {
                Some(h) => {
                    v.range("forcing.depth", h, 0.0, 1.0);
                    if experiment.iter().any(Option::is_some) {
                        v.missing(
                            "forcing.depth",
                            "give either depth or drive_hz + span_hz + sensitivity, not both",
                        );
                    }
                }
                None if experiment.iter().all(Option::is_some) => {
                    v.positive("forcing.drive_hz", f.drive_hz.unwrap_or(0.0));
                    v.non_negative("forcing.span_hz", f.span_hz.unwrap_or(-1.0));
                    v.finite("forcing.sensitivity", f.sensitivity.unwrap_or(f64::NAN));
                    let (h, _) = f.depth_and_phase();
                    v.check(
                        "forcing.span_hz",
                        &format!(
                            "{} (h = 2 S f_ms/f_d = {})",
                            num(f.span_hz.unwrap_or(0.0)),
                            sig(h, 4)
                        ),
                        h <= 1.0,
                        "small enough that the depth h = 2 |S| f_ms / f_d <= 1",
                    );
                }
                None => v.missing(
                    "forcing.depth",
                    "missing: give depth = h (0..1), or drive_hz, span_hz and sensitivity (h = 2 S f_ms/f_d)",
                ),
            }
        }
        if let Some(b) = &self.bath {
            v.non_negative("bath.temperature", b.temperature);
        }
        if let Some(i) = &self.initial {
            if let Some(j) = i.mode_k_index {
                v.check(
                    "initial.mode_k_index",
                    &j.to_string(),
                    j <= l.size / 2,
                    &format!("an integer 0 <= j <= n/2 = {}", l.size / 2),
                );
                match i.mode_amplitude {
                    Some(a) => v.finite("initial.mode_amplitude", a),
                    None => v.missing(
                        "initial.mode_amplitude",
                        "required with initial.mode_k_index: add mode_amplitude = 0.05 (units of a)",
                    ),
                }
            }
            if let Some(t) = i.temperature {
                v.non_negative("initial.temperature", t);
            }
            if i.thermal && self.bath.is_none() && i.temperature.is_none() {
                v.missing(
                    "initial.temperature",
                    "initial.thermal = true needs a temperature: initial.temperature or a [bath]",
                );
            }
        }
        if let Some(r) = &self.run {
            v.positive("run.duration", r.duration);
            let max_hz = crate::trajectory::MAX_SAMPLE_HZ;
            v.check(
                "run.sample_hz",
                &num(r.sample_hz),
                r.sample_hz > 0.0 && r.sample_hz <= max_hz,
                &format!("a number 0 < x <= {}", num(max_hz)),
            );
            v.check(
                "run.tolerance",
                &num(r.tolerance),
                r.tolerance > 0.0 && r.tolerance < 1.0,
                "a number 0 < tol < 1",
            );
            if let Some(h) = r.step {
                v.positive("run.step", h);
                if r.sample_hz.is_finite() && r.sample_hz > 0.0 {
                    v.check(
                        "run.step",
                        &format!("{} s (step rate {} Hz)", num(h), sig(1.0 / h, 4)),
                        h <= 1.0 / r.sample_hz * (1.0 + 1e-12),
                        &format!(
                            "at most the sampling interval 1/run.sample_hz = {} s: the sample rate cannot exceed the step rate",
                            sig(1.0 / r.sample_hz, 6)
                        ),
                    );
                }
            }
        }
        let jobs = self.jobs();
        if (jobs.excite || jobs.chart) && self.forcing.is_none() {
            v.missing(
                "ask.excite",
                "excite and chart need a [forcing] section (rate_hz, depth)",
            );
        }
        if let Some(c) = &self.camera {
            v.check(
                "camera.pixels",
                &c.pixels.to_string(),
                (16..=4096).contains(&c.pixels),
                "an integer 16 <= px <= 4096",
            );
            v.within("camera.blob", c.blob, &crate::schema::ranges::BLOB);
            v.within("camera.noise", c.noise, &crate::schema::ranges::NOISE);
            if let Some(&r) = c.records.iter().find(|&&r| r < 16) {
                v.check(
                    "camera.records",
                    &r.to_string(),
                    false,
                    "record lengths of at least 16 frames",
                );
            }
        }
        if jobs.camera && (self.run.is_none() || self.lattice.boundary != Boundary::Periodic) {
            v.missing("ask.camera", "the camera round trip needs a [run] and a periodic lattice (the fit uses its Fourier modes)");
        }
        if jobs.simulate && self.run.is_none() {
            v.missing(
                "ask.simulate",
                "simulate needs a [run] section (duration, sample_hz)",
            );
        }
        if let Some(e) = &self.experiment {
            if let Some(fd) = e.drive_hz {
                v.positive("experiment.drive_hz", fd);
            }
            if let Some(g) = e.acceleration {
                v.positive("experiment.acceleration", g);
            }
        }
        if v.first.is_none() {
            self.validate_derived(&mut v);
        }
        v.first.map_or(Ok(()), Err)
    }

    /// Ranges that follow from what the arithmetic downstream holds: every value may be
    /// in range alone and still overflow a product (k1 = m (π f_BZ)², the energy
    /// ½ k1 (A a)² N, a sample count). Checked once the values themselves are.
    fn validate_derived(&self, v: &mut Validator) {
        let (l, c) = (&self.lattice, &self.coupling);
        // Lengths, masses and frequencies whose squares and reciprocals stay normal
        // floats, and frequencies the figures' axes and the sampling grids can hold.
        v.range("lattice.spacing", l.spacing, 1e-100, 1e100);
        v.range("lattice.mass", l.mass, 1e-100, 1e100);
        v.within(
            "coupling.f_bz_hz",
            c.f_bz_hz,
            &crate::schema::ranges::RATE_HZ,
        );
        v.range(
            "coupling.next_nearest_ratio",
            c.next_nearest_ratio,
            0.0,
            1e6,
        );
        let f_max = c.f_bz_hz * (1.0 + 2.0 * c.next_nearest_ratio).sqrt();
        v.check(
            "coupling.next_nearest_ratio",
            &format!(
                "{} (highest mode ≈ {} Hz)",
                num(c.next_nearest_ratio),
                num(f_max)
            ),
            f_max <= 1e6,
            "small enough that the highest mode, about f_BZ √(1 + 2 k2/k1), stays below 1e6 Hz",
        );
        if let Some(f) = &self.forcing {
            v.within(
                "forcing.rate_hz",
                f.rate_hz,
                &crate::schema::ranges::RATE_HZ,
            );
        }
        let (k1, _) = self.spring_constants();
        let sites = (l.size * l.size) as f64;
        // The largest energy a run holds: a mode's ½ k1 (A a)² per site, or k_B T per
        // degree of freedom.
        if let Some(a) = self.initial.as_ref().and_then(|i| i.mode_amplitude) {
            let energy = 0.5 * k1 * (a * l.spacing).powi(2) * sites;
            v.check(
                "initial.mode_amplitude",
                &num(a),
                energy.is_finite() && energy < 1e250,
                &format!(
                    "small enough that the energy ½ k1 (A a)² N = {} m a² s⁻² is representable (< 1e250)",
                    num(energy)
                ),
            );
        }
        let temperature = self
            .initial_temperature()
            .max(self.bath.as_ref().map_or(0.0, |b| b.temperature));
        v.check(
            "bath.temperature",
            &num(temperature),
            temperature * 2.0 * sites < 1e250,
            "small enough that the thermal energy 2 N k_B T is representable (< 1e250)",
        );
        if let Some(r) = &self.run {
            let samples = r.duration * r.sample_hz + 1.0;
            let values = samples * 2.0 * sites;
            v.check(
                "run.duration",
                &format!("{} s ({} samples of {} values)", num(r.duration), num(samples.floor()), 2.0 * sites),
                values <= 2.5e8,
                "short enough (or run.sample_hz low enough) that the trajectory, samples x 2 n², holds at most 2.5e8 values (2 GB with velocities)",
            );
            if let Some(h) = r.step {
                let steps = r.duration / h;
                v.check(
                    "run.step",
                    &format!("{} s ({} steps)", num(h), num(steps)),
                    steps <= 1e10,
                    "large enough that the run takes at most 1e10 steps",
                );
            }
        }
    }
}
