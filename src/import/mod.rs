//! The data researchers bring, to granlat's trajectory: particle tracks (a table of
//! frame, particle, x, y: [`particles`]) and LAMMPS atom dumps of a lattice ([`atoms`],
//! read by [`lammps`], which the DEM's grain-dump reader shares). Parsing and the lattice
//! assignment only; the files are read and written by the caller.

pub mod atoms;
pub mod lammps;
pub mod particles;

/// Why a table or dump is not a lattice record; each names what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// A malformed table.
    #[error("line {line}: {reason}")]
    Table {
        /// 1-based line of the table.
        line: usize,
        /// What is wrong and what to change.
        reason: String,
    },
    /// The particles do not make a square lattice.
    #[error("{0}")]
    NotALattice(String),
    /// A column mapping (role = name) that names no role or no column.
    #[error("{0}")]
    Mapping(String),
}
