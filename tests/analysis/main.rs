//! What is measured from records: the spring fits, spectra, structure (ξ, Ψ₄), imaging and the trajectory arrays, predictions.
//!
//! One test binary per area (linking one binary per file cost most of a cold
//! `cargo test --release`); each file is a module named for what it checks.

#[path = "../common/mod.rs"]
mod common;

mod fit;
mod fit_caveats;
mod fit_short;
mod fit_springs;
mod fluctuations;
mod imaging;
mod import_atoms;
mod import_particles;
mod lammps_lattice;
mod predict;
mod spectral;
mod structure;
mod trajectory_arrays;
