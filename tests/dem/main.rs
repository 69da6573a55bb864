//! The bundled DEM: its contact laws, step, lists, camera, grain path, modulated drive, verdicts, wavelength and the LAMMPS round trip.
//!
//! One test binary per area (linking one binary per file cost most of a cold
//! `cargo test --release`); each file is a module named for what it checks.

#[path = "../common/mod.rs"]
mod common;

mod bizon;
mod camera;
mod grain_peaks;
mod lammps;
mod laws;
mod lists;
mod modulation;
mod step;
mod verdict;
mod wavelength;
