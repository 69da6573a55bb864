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
    /// A table without a column it needs.
    #[error("line {line}: the dump has no `{name}` column (columns: {columns}); {fix}")]
    NoColumn {
        /// 1-based line of the table's header.
        line: usize,
        /// The column looked for.
        name: String,
        /// The columns there are, space-separated.
        columns: String,
        /// What to change in the table.
        fix: String,
        /// What to change in the mapping instead, if anything ([`crate::remedy`]).
        remedy: Option<crate::remedy::Remedy>,
    },
}

impl crate::remedy::Remedied for ImportError {
    fn remedy(&self) -> Option<crate::remedy::Remedy> {
        match self {
            ImportError::NoColumn { remedy, .. } => remedy.clone(),
            _ => None,
        }
    }

    /// A missing column's remedy is the alternative to its fix: `"{fix}, or {remedy}"`.
    fn said(&self, words: &crate::remedy::Words) -> String {
        match self.remedy() {
            Some(r) => format!("{self}, or {}", (words.remedy)(&r)),
            None => crate::remedy::plainly(self, words),
        }
    }
}
