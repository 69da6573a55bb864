//! LAMMPS text dumps (`dump … custom`), read column by column: each snapshot's timestep,
//! box (bounds and the periodicity flags of `ITEM: BOX BOUNDS`), the names of its
//! `ITEM: ATOMS` columns and their values. What the columns mean is the caller's: the
//! atom importer ([`super::atoms`]) takes id and positions, the grain reader
//! ([`crate::dem::lammps`]) id, positions and a radius.
//!
//! A value that is not a number is kept as NaN and refused only when a caller asks for
//! it, so a dump may carry text columns (e.g. `element`) beside the ones read.

use super::ImportError;

/// One snapshot of a dump.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The LAMMPS step.
    pub timestep: u64,
    /// The 1-based line of this snapshot's `ITEM: TIMESTEP`.
    pub line: usize,
    /// Box bounds (lo, hi) in x, y, z, in the dump's length unit.
    pub bounds: [[f64; 2]; 3],
    /// Periodic in x, y, z (`pp` in the `ITEM: BOX BOUNDS` flags; `boundary p p p` of
    /// the run). A header without flags (old dumps) reads as periodic.
    pub periodic: [bool; 3],
    /// The `ITEM: ATOMS` column names.
    pub columns: Vec<String>,
    /// Row-major atoms × columns; NaN where an entry is not a finite number.
    values: Vec<f64>,
}

impl Snapshot {
    /// Atoms in the snapshot.
    pub fn atoms(&self) -> usize {
        self.values.len() / self.columns.len().max(1)
    }

    /// The 1-based line of atom `a`'s row.
    pub fn atom_line(&self, a: usize) -> usize {
        self.line + 9 + a
    }

    /// The index of column `name`, or an error naming the line, the columns there are
    /// and `fix` (what to change).
    pub fn column(&self, name: &str, fix: &str) -> Result<usize, ImportError> {
        self.column_or(name, fix, None)
    }

    /// [`Self::column`], whose error also names `remedy`: what to change in the column
    /// mapping instead of the dump.
    pub fn column_or(
        &self,
        name: &str,
        fix: &str,
        remedy: Option<crate::remedy::Remedy>,
    ) -> Result<usize, ImportError> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| ImportError::NoColumn {
                line: self.line + 8,
                name: name.to_string(),
                columns: self.columns.join(" "),
                fix: fix.to_string(),
                remedy,
            })
    }

    /// Whether the snapshot has column `name`.
    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c == name)
    }

    /// Atom `a`'s value in column `c`, or an error naming its line.
    pub fn value(&self, a: usize, c: usize) -> Result<f64, ImportError> {
        let v = self.values[a * self.columns.len() + c];
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ImportError::Table {
                line: self.atom_line(a),
                reason: format!(
                    "the atom's `{}` is missing or not a finite number",
                    self.columns[c]
                ),
            })
        }
    }
}

/// Parse every snapshot of a LAMMPS text dump. Errors name the line and what was
/// expected there.
pub fn parse(text: &str) -> Result<Vec<Snapshot>, ImportError> {
    let lines: Vec<&str> = text.lines().collect();
    let at = |k: usize, what: &str| -> Result<&str, ImportError> {
        lines.get(k).copied().ok_or_else(|| ImportError::Table {
            line: k + 1,
            reason: format!("the dump ends where {what} was expected"),
        })
    };
    let fail = |k: usize, reason: String| ImportError::Table {
        line: k + 1,
        reason,
    };
    let mut out = Vec::new();
    let mut k = 0;
    while k < lines.len() {
        if lines[k].trim().is_empty() {
            k += 1;
            continue;
        }
        if lines[k].trim() != "ITEM: TIMESTEP" {
            return Err(fail(
                k,
                format!("expected `ITEM: TIMESTEP`, found `{}`", lines[k].trim()),
            ));
        }
        let number = |k: usize, what: &str| {
            at(k, what)?
                .trim()
                .parse::<u64>()
                .map_err(|_| fail(k, format!("{what} is not a whole number")))
        };
        let timestep = number(k + 1, "the timestep")?;
        if !at(k + 2, "ITEM: NUMBER OF ATOMS")?.starts_with("ITEM: NUMBER OF ATOMS") {
            return Err(fail(k + 2, "expected `ITEM: NUMBER OF ATOMS`".into()));
        }
        let n = number(k + 3, "the atom count")? as usize;
        let head = at(k + 4, "ITEM: BOX BOUNDS")?;
        let flags: Vec<&str> = head
            .strip_prefix("ITEM: BOX BOUNDS")
            .ok_or_else(|| fail(k + 4, "expected `ITEM: BOX BOUNDS`".into()))?
            .split_whitespace()
            .filter(|f| !matches!(*f, "xy" | "xz" | "yz"))
            .collect();
        let mut periodic = [true; 3];
        if flags.len() == 3 {
            for (p, f) in periodic.iter_mut().zip(&flags) {
                *p = *f == "pp";
            }
        }
        let mut bounds = [[0.0; 2]; 3];
        for (a, b) in bounds.iter_mut().enumerate() {
            let l = at(k + 5 + a, "box bounds")?;
            let v: Vec<f64> = l
                .split_whitespace()
                .take(2)
                .map(|s| s.parse().unwrap_or(f64::NAN))
                .collect();
            if v.len() < 2 || v.iter().any(|x| !x.is_finite()) || v[1] <= v[0] {
                return Err(fail(
                    k + 5 + a,
                    format!("box bounds `{}` are not lo < hi", l.trim()),
                ));
            }
            *b = [v[0], v[1]];
        }
        let columns: Vec<String> = at(k + 8, "ITEM: ATOMS")?
            .strip_prefix("ITEM: ATOMS")
            .ok_or_else(|| fail(k + 8, "expected `ITEM: ATOMS` and the column names".into()))?
            .split_whitespace()
            .map(str::to_string)
            .collect();
        if columns.is_empty() {
            return Err(fail(k + 8, "`ITEM: ATOMS` names no columns".into()));
        }
        if k + 9 + n > lines.len() {
            return Err(fail(
                k + 3,
                format!("{n} atoms announced but the dump ends after {} of them: a dump cut short (copy it again, or drop its last snapshot)", lines.len() - (k + 9).min(lines.len())),
            ));
        }
        let mut values = Vec::with_capacity(n * columns.len());
        for (a, l) in lines[k + 9..k + 9 + n].iter().enumerate() {
            let row: Vec<&str> = l.split_whitespace().collect();
            if row.len() != columns.len() {
                return Err(fail(
                    k + 9 + a,
                    format!(
                        "the atom line has {} values for the {} columns of `ITEM: ATOMS`",
                        row.len(),
                        columns.len()
                    ),
                ));
            }
            values.extend(row.iter().map(|s| {
                s.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .unwrap_or(f64::NAN)
            }));
        }
        out.push(Snapshot {
            timestep,
            line: k + 1,
            bounds,
            periodic,
            columns,
            values,
        });
        k += 9 + n;
    }
    if out.is_empty() {
        return Err(ImportError::Table {
            line: 1,
            reason: "the dump holds no snapshots (no `ITEM: TIMESTEP`): give a LAMMPS text dump (dump ID all custom N FILE id x y …)".into(),
        });
    }
    Ok(out)
}
