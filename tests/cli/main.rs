//! The command line as a user meets it: each command run as a process (the built `granlat`), its files, messages and exit codes; bounded fuzzing of every reader.
//!
//! One test binary per area (linking one binary per file cost most of a cold
//! `cargo test --release`); each file is a module named for what it checks.

#[path = "../common/mod.rs"]
mod common;

mod dem;
mod dispersion;
mod errors;
mod extremes;
mod fuzz;
mod hardening;
mod import;
mod new_user;
mod plan_run;
#[cfg(unix)]
mod signals;
mod simulate;
