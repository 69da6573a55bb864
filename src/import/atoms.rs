//! LAMMPS dumps of lattice atoms (`dump ID all custom N FILE id xu yu` — or `x y ix iy`,
//! any column order, `v_*` names mapped) to the n x n record, through the particle
//! import's site assignment ([`super::particles::from_rows`]): the sites are the atoms'
//! time-averaged positions on the lattice index i = ix·n + iy, the uniform translation
//! is removed and reported.
//!
//! - Positions: `xu yu` (unwrapped) if the dump has them, else `x y` unwrapped by the
//!   image flags `ix iy` if it has them, else by continuity (each step between snapshots
//!   taken as its minimum image: atoms must move less than half the box between dumps).
//!   A position column mapped by [`Columns`] is taken as unwrapped unless the image
//!   flags are mapped too.
//! - Periodic boxes: each atom's unwrapped path is shifted by whole boxes so its mean
//!   lies in the window [φ − a/2, φ − a/2 + L) of its axis, a = L/n, φ the lattice's
//!   offset (the circular mean of the atoms' mean positions modulo a): an atom that
//!   crossed the box before the first snapshot sits at its site, not a box away.
//! - Velocities `vx vy` where the dump has them (for the fluctuation fit's k_B T/m).
//! - Time: the snapshots' timesteps must be evenly spaced (Δ steps); the record's rate
//!   is given, or 1/(Δ · dt) from the run's timestep dt.
//! - The boundary is the dump header's: periodic if x and y are `pp`, free otherwise.

use super::lammps::{parse, Snapshot};
use super::particles::{from_rows, ParticleImport, ParticleRow};
use super::ImportError;
use crate::lattice::Boundary;
use crate::remedy::Remedy;

/// The dump columns that hold each quantity, where they are not LAMMPS's own names
/// (e.g. `x=v_ux` for a position computed by a variable). `None`: found by name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// Atom id [default `id`].
    pub id: Option<String>,
    /// x position [default `xu`, else `x`].
    pub x: Option<String>,
    /// y position [default `yu`, else `y`].
    pub y: Option<String>,
    /// x image flag [default `ix` where x is `x`].
    pub ix: Option<String>,
    /// y image flag [default `iy` where y is `y`].
    pub iy: Option<String>,
    /// x velocity [default `vx` if present].
    pub vx: Option<String>,
    /// y velocity [default `vy` if present].
    pub vy: Option<String>,
}

/// The roles [`Columns::set`] accepts.
pub const ROLES: [&str; 7] = ["id", "x", "y", "ix", "iy", "vx", "vy"];

impl Columns {
    /// Map `role` (one of [`ROLES`]) to the dump column `name`.
    pub fn set(&mut self, role: &str, name: &str) -> Result<(), ImportError> {
        let slot = match role {
            "id" => &mut self.id,
            "x" => &mut self.x,
            "y" => &mut self.y,
            "ix" => &mut self.ix,
            "iy" => &mut self.iy,
            "vx" => &mut self.vx,
            "vy" => &mut self.vy,
            other => {
                return Err(ImportError::Mapping(format!(
                    "column role `{other}` is not one of {}: give e.g. x=v_ux",
                    ROLES.join(", ")
                )))
            }
        };
        if name.is_empty() {
            return Err(ImportError::Mapping(format!(
                "column role `{role}` maps to no name: give {role}=NAME"
            )));
        }
        *slot = Some(name.to_string());
        Ok(())
    }
}

/// How the record's rate is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rate {
    /// Snapshots per second (per the run's time unit).
    SampleHz(f64),
    /// The run's timestep dt (its time unit): the rate is 1/(Δ · dt).
    Timestep(f64),
}

/// The import's account of a dump.
#[derive(Debug, Clone, PartialEq)]
pub struct AtomImport {
    /// The record and the site assignment's counts (as the particle import's).
    pub import: ParticleImport,
    /// Steps between snapshots.
    pub stride: u64,
    /// How positions were unwrapped: `"xu yu"`, `"image flags"`, `"continuity"`, `"none"`
    /// (not periodic).
    pub unwrapped_by: &'static str,
    /// The box side (x, y) in the dump's length unit.
    pub box_side: [f64; 2],
}

/// The columns of one axis: position, image flag, velocity.
struct Axis {
    position: usize,
    image: Option<usize>,
    velocity: Option<usize>,
}

fn axis(
    s: &Snapshot,
    name: &str,
    given: &Option<String>,
    image: &Option<String>,
    velocity: &Option<String>,
) -> Result<(Axis, bool), ImportError> {
    let fix = format!("dump {name}u (or {name} with i{name})");
    let remedy = Some(Remedy::MapColumn(name.to_string()));
    let unwrapped = format!("{name}u");
    let (position, by_name) = match given {
        Some(g) => (s.column_or(g, &fix, remedy)?, false),
        None if s.has(&unwrapped) => (s.column_or(&unwrapped, &fix, remedy)?, false),
        None => (s.column_or(name, &fix, remedy)?, true),
    };
    let flag = format!("i{name}");
    let image = match image {
        Some(g) => Some(s.column(g, "dump the image flags, or drop the mapping")?),
        None if by_name && s.has(&flag) => Some(s.column(&flag, "")?),
        None => None,
    };
    let vname = format!("v{name}");
    let velocity = match velocity {
        Some(g) => Some(s.column(g, "dump the velocities, or drop the mapping")?),
        None if s.has(&vname) => Some(s.column(&vname, "")?),
        None => None,
    };
    let wrapped = image.is_none() && by_name;
    Ok((
        Axis {
            position,
            image,
            velocity,
        },
        wrapped,
    ))
}

/// The lattice record of a LAMMPS text dump (`text`) of n x n lattice atoms.
pub fn from_dump(
    text: &str,
    columns: &Columns,
    rate: Rate,
    boundary: Option<Boundary>,
) -> Result<AtomImport, ImportError> {
    let snaps = parse(text)?;
    let s0 = &snaps[0];
    let table = |line: usize, reason: String| ImportError::Table { line, reason };
    for s in &snaps[1..] {
        if s.columns != s0.columns {
            return Err(table(
                s.line + 8,
                format!(
                    "the columns `{}` differ from the first snapshot's `{}`: one dump command per file",
                    s.columns.join(" "),
                    s0.columns.join(" ")
                ),
            ));
        }
    }
    let id = s0.column_or(
        columns.id.as_deref().unwrap_or("id"),
        "dump the atom ids (id)",
        Some(Remedy::MapColumn("id".into())),
    )?;
    let (ax, wrapped_x) = axis(s0, "x", &columns.x, &columns.ix, &columns.vx)?;
    let (ay, wrapped_y) = axis(s0, "y", &columns.y, &columns.iy, &columns.vy)?;
    let periodic = s0.periodic[0] && s0.periodic[1];
    let side = [0, 1].map(|c| s0.bounds[c][1] - s0.bounds[c][0]);
    // Time: evenly spaced snapshots.
    let stride = snaps
        .get(1)
        .map_or(0, |s| s.timestep.saturating_sub(s0.timestep));
    if snaps.len() < 2 || stride == 0 {
        return Err(table(
            snaps.get(1).map_or(s0.line, |s| s.line + 1),
            "a record needs two or more snapshots at increasing timesteps".into(),
        ));
    }
    for (k, s) in snaps.iter().enumerate() {
        if s.timestep != s0.timestep + k as u64 * stride {
            return Err(table(
                s.line + 1,
                format!(
                    "timestep {} breaks the dump's even spacing of {stride} steps (expected {}): dump every N steps, one run per file",
                    s.timestep,
                    s0.timestep + k as u64 * stride
                ),
            ));
        }
        if s.bounds[..2] != s0.bounds[..2] {
            return Err(table(
                s.line + 5,
                "the box changed between snapshots: a lattice record needs a fixed box (no fix deform or npt)".into(),
            ));
        }
    }
    let sample_hz = match rate {
        Rate::SampleHz(f) => f,
        Rate::Timestep(dt) => 1.0 / (stride as f64 * dt),
    };
    // Paths per atom id, unwrapped.
    use std::collections::BTreeMap;
    let mut paths: BTreeMap<i64, Vec<(i64, [f64; 4])>> = BTreeMap::new();
    let velocities = ax.velocity.is_some() && ay.velocity.is_some();
    for (k, s) in snaps.iter().enumerate() {
        for a in 0..s.atoms() {
            let idv = s.value(a, id)?;
            if idv.fract() != 0.0 {
                return Err(table(
                    s.atom_line(a),
                    format!("the atom id {idv} is not whole"),
                ));
            }
            let mut p = [0.0; 4];
            for (c, ax) in [&ax, &ay].into_iter().enumerate() {
                p[c] = s.value(a, ax.position)?;
                if let Some(i) = ax.image {
                    p[c] += s.value(a, i)? * side[c];
                }
                if let (true, Some(v)) = (velocities, ax.velocity) {
                    p[2 + c] = s.value(a, v)?;
                }
            }
            paths.entry(idv as i64).or_default().push((k as i64, p));
        }
    }
    let n = (paths.len() as f64).sqrt().round() as usize;
    if n * n != paths.len() || n < 2 {
        return Err(ImportError::NotALattice(format!(
            "the dump holds {} atoms, not n x n: dump the lattice's atoms only (dump ID GROUP …)",
            paths.len()
        )));
    }
    let unwrapped_by = if !periodic {
        "none"
    } else if ax.image.is_some() || ay.image.is_some() {
        "image flags"
    } else if wrapped_x || wrapped_y {
        "continuity"
    } else {
        "xu yu"
    };
    if periodic {
        let wrapped = [wrapped_x, wrapped_y];
        let a = side.map(|l| l / n as f64);
        for path in paths.values_mut() {
            for c in 0..2 {
                if wrapped[c] {
                    for k in 1..path.len() {
                        let d = path[k].1[c] - path[k - 1].1[c];
                        path[k].1[c] = path[k - 1].1[c] + d - side[c] * (d / side[c]).round();
                    }
                }
            }
        }
        // The lattice's offset per axis: the circular mean of the atoms' means modulo a.
        let means: Vec<[f64; 2]> = paths
            .values()
            .map(|p| {
                let s = p
                    .iter()
                    .fold([0.0; 2], |m, q| [m[0] + q.1[0], m[1] + q.1[1]]);
                [s[0] / p.len() as f64, s[1] / p.len() as f64]
            })
            .collect();
        let offset = [0, 1].map(|c| {
            let (sn, cs) = means.iter().fold((0.0, 0.0), |(sn, cs), m| {
                let th = std::f64::consts::TAU * m[c] / a[c];
                (sn + th.sin(), cs + th.cos())
            });
            f64::atan2(sn, cs) / std::f64::consts::TAU * a[c]
        });
        for (path, m) in paths.values_mut().zip(&means) {
            for c in 0..2 {
                let lo = offset[c] - 0.5 * a[c];
                let shift = side[c] * ((m[c] - lo) / side[c]).floor();
                for q in path.iter_mut() {
                    q.1[c] -= shift;
                }
            }
        }
    }
    let rows: Vec<ParticleRow> = paths
        .iter()
        .flat_map(|(&id, p)| {
            p.iter().map(move |&(frame, q)| ParticleRow {
                frame,
                particle: id,
                x: q[0],
                y: q[1],
                velocity: velocities.then_some([q[2], q[3]]),
            })
        })
        .collect();
    let boundary = boundary.unwrap_or(if periodic {
        Boundary::Periodic
    } else {
        Boundary::Free
    });
    let mut import = from_rows(&rows, sample_hz, boundary)?;
    let t = &mut import.trajectory;
    t.source = "lammps-atoms".into();
    t.extra.insert("lammps_stride_steps".into(), stride.into());
    t.extra.insert("unwrapped_by".into(), unwrapped_by.into());
    Ok(AtomImport {
        import,
        stride,
        unwrapped_by,
        box_side: side,
    })
}
