//! Particle tracks to a lattice trajectory: a table of (frame, particle, x, y) rows — the
//! linked tracks trackpy and most experimental groups already have — to the n x n record
//! `fit`, `spectrum`, `render` and Python read.
//!
//! 1. Each particle's mean position over the frames it appears in.
//! 2. The lattice constant a: the median distance from each long-lived particle (present
//!    in at least half the frames) to its nearest long-lived neighbour.
//! 3. Sites: particles are taken longest-lived first; one whose mean lies within a/2 of a
//!    site already made joins it (a track lost and born again under a new id), otherwise
//!    it founds a site. The sites, on an axis-aligned grid, get the lattice index
//!    (ix, iy) = round((r − r_min)/a), i = ix·n + iy; they must fill the n x n grid once
//!    each (else the table is refused, naming the index).
//! 4. Per frame, a site's position is its particle's (the mean of them, if two ids of one
//!    site appear in one frame); a site missing from a frame holds its last position (its
//!    first one before it is first seen), as the camera tracker does, and is counted.
//! 5. The sites are the time-averaged positions; displacements are r − site in units of a;
//!    the record's uniform translation ū(t) is removed and its rms reported (a pattern's
//!    drift is no spring's; [`crate::fit::reference`]).
//!
//! Frames are the table's frame numbers, consecutive from the smallest; a frame number
//! absent from the table is a frame in which every site is missing.

pub use super::ImportError;
use crate::lattice::Boundary;
use crate::trajectory::Trajectory;

/// One row of a particle table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleRow {
    /// Frame number.
    pub frame: i64,
    /// Particle (track) id.
    pub particle: i64,
    /// Position (any length unit, the same for x and y).
    pub x: f64,
    /// Position.
    pub y: f64,
    /// Velocity (x, y) in the table's length unit per second, where the source has it
    /// (LAMMPS dumps with vx vy); a record keeps velocities only if every row has one.
    pub velocity: Option<[f64; 2]>,
}

/// The import's account of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleImport {
    /// The n x n trajectory (units of a).
    pub trajectory: Trajectory,
    /// The lattice constant in the table's length unit.
    pub spacing: f64,
    /// Distinct particle ids in the table.
    pub particles: usize,
    /// Ids that joined a site founded by another (tracks lost and born again).
    pub merged: usize,
    /// Site-frames without a particle (each held at its last position).
    pub missing_site_frames: usize,
    /// rms of the removed uniform translation (units of a).
    pub translation_rms_a: f64,
}

/// A frame number or particle id read as a number: the whole number it is, if it is one
/// (|v| < 1e15, exact in f64).
pub fn whole_number(v: f64) -> Option<i64> {
    (v.fract() == 0.0 && v.abs() < 1e15).then_some(v as i64)
}

/// Parse a CSV table whose header names the columns `frame`, `particle`, `x` and `y` (in
/// any order, other columns ignored; trackpy's DataFrame.to_csv writes them so).
pub fn parse_csv(text: &str) -> Result<Vec<ParticleRow>, ImportError> {
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().ok_or(ImportError::Table {
        line: 1,
        reason: "the table is empty: give a CSV with a header frame,particle,x,y".into(),
    })?;
    let names: Vec<&str> = header
        .split(',')
        .map(|h| h.trim().trim_matches('"'))
        .collect();
    let col = |want: &str| {
        names
            .iter()
            .position(|n| *n == want)
            .ok_or_else(|| ImportError::Table {
                line: 1,
                reason: format!(
                    "the header has no column `{want}` (it has {}): name the columns frame, particle, x, y",
                    names.join(", ")
                ),
            })
    };
    let cols = [col("frame")?, col("particle")?, col("x")?, col("y")?];
    let mut rows = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |c: usize, name: &str| -> Result<f64, ImportError> {
            let cell = cells.get(c).ok_or_else(|| ImportError::Table {
                line: i + 1,
                reason: format!("{} cells, no `{name}` (column {})", cells.len(), c + 1),
            })?;
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| ImportError::Table {
                    line: i + 1,
                    reason: format!(
                        "`{name}` (column {}) is `{cell}`, not a finite number",
                        c + 1
                    ),
                })
        };
        let whole = |v: f64, name: &str| -> Result<i64, ImportError> {
            whole_number(v).ok_or_else(|| ImportError::Table {
                line: i + 1,
                reason: format!("`{name}` is {v}: it must be a whole number"),
            })
        };
        rows.push(ParticleRow {
            frame: whole(get(cols[0], "frame")?, "frame")?,
            particle: whole(get(cols[1], "particle")?, "particle")?,
            x: get(cols[2], "x")?,
            y: get(cols[3], "y")?,
            velocity: None,
        });
    }
    if rows.is_empty() {
        return Err(ImportError::Table {
            line: 2,
            reason: "the table has a header and no rows".into(),
        });
    }
    Ok(rows)
}

/// The lattice record of particle `rows` strobed at `sample_hz`, its boundary given
/// (module docs).
pub fn from_rows(
    rows: &[ParticleRow],
    sample_hz: f64,
    boundary: Boundary,
) -> Result<ParticleImport, ImportError> {
    use std::collections::BTreeMap;
    let bad = |s: String| Err(ImportError::NotALattice(s));
    let first = rows.iter().map(|r| r.frame).min().unwrap_or(0);
    let last = rows.iter().map(|r| r.frame).max().unwrap_or(0);
    let frames = (last - first + 1) as usize;
    if frames < 2 {
        return bad(format!(
            "the table holds one frame ({first}): a record needs many"
        ));
    }
    // 1. Every particle's frames and mean position.
    let mut tracks: BTreeMap<i64, Vec<(usize, [f64; 2])>> = BTreeMap::new();
    for r in rows {
        tracks
            .entry(r.particle)
            .or_default()
            .push(((r.frame - first) as usize, [r.x, r.y]));
    }
    let mean = |t: &[(usize, [f64; 2])]| {
        let s = t
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p.1[0], a[1] + p.1[1]]);
        [s[0] / t.len() as f64, s[1] / t.len() as f64]
    };
    let mut order: Vec<(i64, [f64; 2], usize)> = tracks
        .iter()
        .map(|(&id, t)| (id, mean(t), t.len()))
        .collect();
    order.sort_by(|a, b| b.2.cmp(&a.2).then(a.0.cmp(&b.0)));
    // 2. The lattice constant from the long-lived particles.
    let long: Vec<[f64; 2]> = order
        .iter()
        .filter(|p| 2 * p.2 >= frames)
        .map(|p| p.1)
        .collect();
    if long.len() < 4 {
        return bad(format!(
            "{} particles are present in at least half of the {frames} frames: a lattice needs 4 or more (link the tracks over longer gaps)",
            long.len()
        ));
    }
    let mut nearest: Vec<f64> = long
        .iter()
        .enumerate()
        .map(|(i, p)| {
            long.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    let a = nearest[nearest.len() / 2];
    if a <= 0.0 {
        return bad(
            "two long-lived particles sit at the same place: the table's ids are not tracks".into(),
        );
    }
    // 3. Sites, longest-lived first; a mean within a/2 of a site joins it.
    let mut sites: Vec<([f64; 2], Vec<i64>)> = Vec::new();
    let mut merged = 0;
    for (id, m, _) in &order {
        match sites
            .iter_mut()
            .find(|s| (s.0[0] - m[0]).hypot(s.0[1] - m[1]) < 0.5 * a)
        {
            Some(s) => {
                s.1.push(*id);
                merged += 1;
            }
            None => sites.push((*m, vec![*id])),
        }
    }
    let (x0, y0) = sites
        .iter()
        .fold((f64::INFINITY, f64::INFINITY), |(x, y), s| {
            (x.min(s.0[0]), y.min(s.0[1]))
        });
    let index = |p: [f64; 2]| {
        (
            ((p[0] - x0) / a).round() as usize,
            ((p[1] - y0) / a).round() as usize,
        )
    };
    let n = (sites.len() as f64).sqrt().round() as usize;
    if n * n != sites.len() || n < 2 {
        return bad(format!(
            "the particles make {} sites (lattice constant {} in the table's unit), not n x n: an axis-aligned square lattice of tracked particles is needed",
            sites.len(),
            crate::io::sig(a, 4)
        ));
    }
    let mut at: Vec<Option<usize>> = vec![None; n * n];
    for (k, s) in sites.iter().enumerate() {
        let (ix, iy) = index(s.0);
        if ix >= n || iy >= n {
            return bad(format!(
                "a site at ({}, {}) has lattice index ({ix}, {iy}) outside the {n} x {n} grid: the lattice is not axis-aligned or not square",
                crate::io::sig(s.0[0], 5),
                crate::io::sig(s.0[1], 5)
            ));
        }
        if at[ix * n + iy].replace(k).is_some() {
            return bad(format!(
                "two sites have lattice index ({ix}, {iy}): the lattice is not axis-aligned or not square"
            ));
        }
    }
    // 4. Positions (and velocities) per frame, held where missing.
    let site_of: BTreeMap<i64, usize> = at
        .iter()
        .enumerate()
        .flat_map(|(i, k)| sites[k.unwrap_or(0)].1.iter().map(move |&id| (id, i)))
        .collect();
    let with_velocity = rows.iter().all(|r| r.velocity.is_some());
    let ns = n * n;
    let mut sum = vec![[0.0f64; 4]; frames * ns];
    let mut count = vec![0u32; frames * ns];
    for r in rows {
        let k = (r.frame - first) as usize * ns + site_of[&r.particle];
        let v = r.velocity.unwrap_or([0.0; 2]);
        for (s, x) in sum[k].iter_mut().zip([r.x, r.y, v[0], v[1]]) {
            *s += x;
        }
        count[k] += 1;
    }
    let mut pos = vec![[0.0f64; 4]; frames * ns];
    let mut missing = 0;
    let average = |k: usize| sum[k].map(|s| s / count[k] as f64);
    for i in 0..ns {
        let seen = (0..frames).find(|&f| count[f * ns + i] > 0);
        let mut held = seen.map_or([0.0; 4], |f| average(f * ns + i));
        for f in 0..frames {
            let k = f * ns + i;
            if count[k] > 0 {
                held = average(k);
            } else {
                missing += 1;
            }
            pos[k] = held;
        }
    }
    // 5. Sites as time averages, displacements (and velocities) in units of a, the
    // translation (and its rate) removed.
    let site_mean: Vec<[f64; 2]> = (0..ns)
        .map(|i| {
            let s = (0..frames).fold([0.0, 0.0], |acc, f| {
                [acc[0] + pos[f * ns + i][0], acc[1] + pos[f * ns + i][1]]
            });
            [s[0] / frames as f64, s[1] / frames as f64]
        })
        .collect();
    let mut u = vec![0.0; frames * ns * 2];
    let mut v = vec![0.0; if with_velocity { frames * ns * 2 } else { 0 }];
    let mut drift2 = 0.0;
    for f in 0..frames {
        let mut bar = [0.0; 4];
        for i in 0..ns {
            let p = pos[f * ns + i];
            for c in 0..2 {
                let d = (p[c] - site_mean[i][c]) / a;
                u[(f * ns + i) * 2 + c] = d;
                bar[c] += d / ns as f64;
                if with_velocity {
                    v[(f * ns + i) * 2 + c] = p[2 + c] / a;
                    bar[2 + c] += p[2 + c] / a / ns as f64;
                }
            }
        }
        for i in 0..ns {
            for c in 0..2 {
                u[(f * ns + i) * 2 + c] -= bar[c];
                if with_velocity {
                    v[(f * ns + i) * 2 + c] -= bar[2 + c];
                }
            }
        }
        drift2 += bar[0] * bar[0] + bar[1] * bar[1];
    }
    let sites_a: Vec<f64> = site_mean
        .iter()
        .flat_map(|s| [(s[0] - x0) / a, (s[1] - y0) / a])
        .collect();
    let mut trajectory = Trajectory::from_arrays(
        n,
        1.0,
        boundary,
        sample_hz,
        "particles",
        Some(sites_a),
        u,
        with_velocity.then_some(v),
    )
    .map_err(|e| ImportError::NotALattice(e.0))?;
    let translation_rms_a = (drift2 / frames as f64).sqrt();
    for (k, v) in [
        ("particles", serde_json::Value::from(tracks.len())),
        ("merged_particles", merged.into()),
        ("missing_site_frames", missing.into()),
        ("spacing_in_table_units", a.into()),
        ("translation_rms_a", translation_rms_a.into()),
    ] {
        trajectory.extra.insert(k.into(), v);
    }
    Ok(ParticleImport {
        trajectory,
        spacing: a,
        particles: tracks.len(),
        merged,
        missing_site_frames: missing,
        translation_rms_a,
    })
}
