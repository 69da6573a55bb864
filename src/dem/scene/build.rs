//! A DEM scene in the DEM's internal units (d, g, √(d/g)): the contact laws, the step,
//! the schedule's parameters ([`DemScene::params`]) and the poured bed.

use super::{
    wavelength_over_depth, ContactModel, Dashpot, DemScene, ModulationHolds, RestitutionKeys,
    RestitutionLaw, SKIN, STEPS_PER_CONTACT, STEPS_PER_CONTACT_HERTZ,
};
use std::f64::consts::PI;

impl RestitutionKeys<'_> {
    /// The contact law with stiffness `kn`, reference effective mass `meff`, friction
    /// `mu`, its dashpot calibrated to the step `dt` (0: continuous).
    fn law(&self, kn: f64, meff: f64, mu: f64, dt: f64) -> crate::dem::contact::Law {
        use crate::dem::contact::Law;
        let law = match self.law {
            RestitutionLaw::Constant => Law::from_restitution(kn, self.e0(), meff, mu),
            RestitutionLaw::Bizon => Law::bizon(kn, 1.0 - self.e0(), meff, mu),
        };
        law.with_tangential_ratio(self.ratio)
            .at_step(self.e0(), meff, dt)
    }
}

impl DemScene {
    /// Grain–grain contact time t_c = π/√(k/m_eff − γ_n²/4) of the linear law at the
    /// smallest grain pair (m_eff = m_min/2), in √(d/g); under Bizon's law the shortest,
    /// that of a slow (elastic) collision.
    pub fn contact_time(&self) -> f64 {
        let g = &self.dem.grains;
        let dmin = 1.0 - g.polydispersity;
        let meff = 0.5 * dmin.powi(3);
        let e = match g.restitution_law {
            RestitutionLaw::Constant => self.grain_restitution(),
            RestitutionLaw::Bizon => 1.0,
        };
        let law = crate::dem::contact::Law::from_restitution(g.stiffness, e, 0.5, 0.0);
        PI / (g.stiffness / meff - (law.gamma_n * 0.5).powi(2))
            .max(1e-300)
            .sqrt()
    }

    /// The step in √(d/g): the scene's, or t_c / [`DemScene::steps_per_contact`].
    pub fn step(&self) -> f64 {
        self.dem
            .run
            .step
            // t_c times the fraction (not divided by the count): the rounding of the
            // versions whose t_c/30 default the bundled scenes pin.
            .unwrap_or((1.0 / self.steps_per_contact()) * self.contact_time())
    }

    /// Steps per contact time when no step is given: the scene's, else
    /// [`STEPS_PER_CONTACT`] (Hooke) or [`STEPS_PER_CONTACT_HERTZ`].
    pub fn steps_per_contact(&self) -> f64 {
        self.dem.run.steps_per_contact.unwrap_or(
            if self.dem.grains.contact == ContactModel::Hertz {
                STEPS_PER_CONTACT_HERTZ
            } else {
                STEPS_PER_CONTACT
            },
        )
    }

    /// The dashpot: the scene's, else calibrated for Hooke contacts and continuous for
    /// Hertz.
    pub fn dashpot(&self) -> Dashpot {
        self.dem
            .run
            .dashpot
            .unwrap_or(if self.dem.grains.contact == ContactModel::Hertz {
                Dashpot::Continuous
            } else {
                Dashpot::Calibrated
            })
    }

    /// Settling steps of step `dt` (the plate at rest for `dem.run.settle` √(d/g)).
    pub fn settle_steps(&self, dt: f64) -> u64 {
        (self.dem.run.settle / dt).round() as u64
    }

    /// The run's timetable for a bed stepping by `dt` ([`crate::dem::driver::Driver::new`]).
    pub fn timetable(&self, dt: f64) -> crate::dem::driver::Timetable {
        let r = &self.dem.run;
        crate::dem::driver::Timetable {
            period: 2.0 * PI / self.params().omega,
            settle_steps: self.settle_steps(dt),
            periods: r.periods,
            trace_per_period: r.trace_per_period,
            first_strobe: r.strobe_start + (r.strobe_phase_deg / 360.0).rem_euclid(1.0),
            checkpoint_periods: r.checkpoint_periods,
            switch: self
                .dem
                .schedule
                .as_ref()
                .map(|s| (s.switch_period, s.plate_friction_after)),
        }
    }

    /// Height of the camera's full grey scale above the plate, in d: the scene's
    /// `dem.camera.full_scale`, else three times the depth.
    pub fn full_scale(&self) -> f64 {
        self.dem
            .camera
            .full_scale
            .unwrap_or(3.0 * self.dem.layer.thickness)
    }

    /// The imprint's wavelength in d: the scene's, else `measured` (what
    /// `wavelength_from` names, read by the caller), else the predicted one; rounded to
    /// a whole number of wavelengths across the box. None without `[dem.imprint]`.
    pub fn imprint_wavelength(&self, measured: Option<f64>) -> Option<f64> {
        let im = self.dem.imprint.as_ref()?;
        let predicted = self.dem.layer.thickness * wavelength_over_depth(self.f_star());
        let lambda = im.wavelength.or(measured).unwrap_or(predicted);
        let side = self.box_side();
        Some(side / (side / lambda).round().max(1.0))
    }

    /// The scene's grains poured above the plate (its count, polydispersity and seed),
    /// with the imprint's height modulation if it has one (wavelength as
    /// [`DemScene::imprint_wavelength`] with `measured`).
    pub fn pour_with(
        &self,
        measured: Option<f64>,
    ) -> Result<crate::dem::Bed, crate::dem::DemError> {
        let (p, n) = (self.params(), self.grain_count());
        let (poly, seed) = (self.dem.grains.polydispersity, self.dem.layer.seed);
        match (&self.dem.imprint, self.imprint_wavelength(measured)) {
            (Some(im), Some(lambda)) => {
                crate::dem::Bed::poured_imprinted(p, n, poly, seed, im.amplitude, 2.0 * PI / lambda)
            }
            _ => crate::dem::Bed::poured(p, n, poly, seed),
        }
    }

    /// [`DemScene::pour_with`] without a measured wavelength.
    pub fn pour(&self) -> Result<crate::dem::Bed, crate::dem::DemError> {
        self.pour_with(None)
    }

    /// Internal-unit parameters of the run.
    pub fn params(&self) -> crate::dem::Params {
        let d = &self.dem;
        let omega = 2.0 * PI * d.plate.drive_hz * self.time_unit_s();
        let dt = self.step();
        let calibrated = match self.dashpot() {
            Dashpot::Calibrated => dt,
            Dashpot::Continuous => 0.0,
        };
        let grain = self
            .grain_keys()
            .law(d.grains.stiffness, 0.5, d.grains.friction, calibrated);
        let plate = self
            .plate_keys()
            .law(d.grains.stiffness, 1.0, d.plate.friction, calibrated);
        let side = self.box_side();
        crate::dem::Params {
            lx: side,
            ly: side,
            sides: d.layer.sides,
            grain,
            plate,
            contact: d.grains.contact,
            amplitude: d.plate.acceleration / (omega * omega),
            omega,
            gravity: 1.0,
            dt,
            skin: SKIN,
            modulation: self.modulation(omega),
        }
    }

    /// The plate's frequency modulation in internal units, for drive angular frequency
    /// `omega` (1/√(d/g)); None without one.
    fn modulation(&self, omega: f64) -> Option<crate::dem::Modulation> {
        let p = &self.dem.plate;
        let (rate, span) = (p.modulation_rate_hz?, p.modulation_span_hz?);
        let per_hz = omega / p.drive_hz;
        Some(crate::dem::Modulation {
            rate: rate * per_hz,
            swing: span * per_hz,
            start: p.modulation_start_period * 2.0 * PI / omega,
            hold_gamma: p.modulation_holds == ModulationHolds::Gamma,
        })
    }
}
