//! The data researchers bring, to granlat's trajectory: particle tracks (a table of
//! frame, particle, x, y: [`particles`]). Parsing and the lattice assignment only; the
//! files are read and written by the caller.

pub mod particles;
