//! Normal modes, Floquet multipliers and the mode-excitation analysis against closed forms and slow twins.
//!
//! One test binary per area (linking one binary per file cost most of a cold
//! `cargo test --release`); each file is a module named for what it checks.

#[path = "../common/mod.rs"]
mod common;

mod bloch_vs_dense;
mod chart;
mod closed_forms;
mod excite;
mod floquet;
mod soft_branch;
mod zero_modes;
