//! The seam between a run's schedule and the engine that integrates the grains: what a
//! [`super::driver::Driver`] (and the job that drives it, `jobs::dem::run`) needs of a
//! DEM engine — its clock and parameters, stepping, the plate's drive and friction, the
//! totals a trace records. Today's engine, [`Bed`], implements it; a second backend (a
//! GPU engine, LAMMPS as a library) would implement it and run under the same schedule,
//! checkpoints aside (those are the engine's own bytes).

use super::{Agitation, Bed, DemError, Params, Totals};

/// A DEM engine as the schedule drives it. Times in √(d/g), heights in d.
pub trait Engine: Send {
    /// The run's parameters (step, box, contact laws, drive, modulation).
    fn params(&self) -> &Params;
    /// Drive time t (√(d/g)).
    fn time(&self) -> f64;
    /// Steps taken since the bed was poured.
    fn steps(&self) -> u64;
    /// Number of grains.
    fn grains(&self) -> usize;
    /// Whether the plate is driven (false while the bed settles on a plate at rest).
    fn driven(&self) -> bool;
    /// Take steps while `more(t)` holds after a step (at least one step).
    fn run(&mut self, more: &mut dyn FnMut(f64) -> bool) -> Result<(), DemError>;
    /// Drive the plate from now on (its phase counted from drive time 0).
    fn start_drive(&mut self);
    /// Hold the plate at rest.
    fn stop_drive(&mut self);
    /// Set the plate's friction coefficient μ_plate.
    fn set_plate_friction(&mut self, mu: f64);
    /// The plate's height now (d).
    fn plate_z(&self) -> f64;
    /// Energies and the centre of mass's height.
    fn totals(&self) -> Totals;
    /// The layer's agitation (kinetic energies per grain, plate load, overlaps).
    fn agitation(&self) -> Agitation;
}

impl Engine for Bed {
    fn params(&self) -> &Params {
        &self.params
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn grains(&self) -> usize {
        self.len()
    }
    fn driven(&self) -> bool {
        self.driven
    }
    fn run(&mut self, more: &mut dyn FnMut(f64) -> bool) -> Result<(), DemError> {
        Bed::run(self, more)
    }
    fn start_drive(&mut self) {
        Bed::start_drive(self)
    }
    fn stop_drive(&mut self) {
        Bed::stop_drive(self)
    }
    fn set_plate_friction(&mut self, mu: f64) {
        Bed::set_plate_friction(self, mu)
    }
    fn plate_z(&self) -> f64 {
        Bed::plate_z(self)
    }
    fn totals(&self) -> Totals {
        Bed::totals(self)
    }
    fn agitation(&self) -> Agitation {
        Bed::agitation(self)
    }
}
