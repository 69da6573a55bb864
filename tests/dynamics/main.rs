//! The lattice as ODEs: forces, damping, the bath, forcing, and every integrator against exact solutions and its order.
//!
//! One test binary per area (linking one binary per file cost most of a cold
//! `cargo test --release`); each file is a module named for what it checks.

#[path = "../common/mod.rs"]
mod common;

mod bath;
mod damping;
mod dormand_prince;
mod energy_bounded;
mod forced_step;
mod forces;
mod integrators_exact;
mod modal;
mod nystrom;
mod parametric;
