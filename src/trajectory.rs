//! The hub type: strobed site displacements of a square lattice, whatever made them
//! (the lattice ODEs, the DEM, a camera). Every source produces a [`Trajectory`],
//! every analysis consumes one.
//!
//! Directory format, readable from Python with numpy alone:
//! - `meta.json`: `{"size", "spacing", "boundary", "sample_hz", "source", ...}`;
//! - `sites.npy`: float64 (N, 2), equilibrium sites, site index `ix * n + iy`;
//! - `displacements.npy`: float64 (T, N, 2), u(t_k) in units of a, t_k = k / sample_hz;
//! - `velocities.npy` (optional, model sources): float64 (T, N, 2), u̇ in a s⁻¹.

use crate::io::{self, read_npy_f64};
use crate::lattice::Boundary;
use crate::lattice::Lattice;
use std::path::Path;

/// Largest displacement a trajectory may hold (units of a): its square summed over
/// 10⁸ values stays far inside f64.
pub const MAX_DISPLACEMENT: f64 = 1e100;
/// Largest sample rate of a trajectory (Hz).
pub const MAX_SAMPLE_HZ: f64 = 1e9;

/// Strobed displacements of every site.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// n (the lattice is n x n).
    pub size: usize,
    /// Lattice constant a.
    pub spacing: f64,
    /// Boundary of the lattice.
    pub boundary: Boundary,
    /// Sampling rate in Hz.
    pub sample_hz: f64,
    /// What made it ("lattice:verlet", "dem", "camera", ...).
    pub source: String,
    /// Equilibrium sites (N).
    pub sites: Vec<[f64; 2]>,
    /// Displacements, T x N x 2, sample-major.
    pub displacements: Vec<f64>,
    /// Velocities, same layout, when the source knows them.
    pub velocities: Option<Vec<f64>>,
    /// Further meta.json keys (model parameters, scene name, ...).
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// Arrays that are not a trajectory ([`Trajectory::from_arrays`]): what is wrong, naming
/// the argument, and what to give.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct InvalidArrays(pub String);

/// A trajectory directory could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("trajectory {dir}: {reason}")]
pub struct TrajectoryError {
    /// The directory.
    pub dir: String,
    /// What is wrong.
    pub reason: String,
}

impl Trajectory {
    /// Number of sites N.
    pub fn sites_count(&self) -> usize {
        self.sites.len()
    }

    /// Number of samples T.
    pub fn samples(&self) -> usize {
        self.displacements.len() / (2 * self.sites_count()).max(1)
    }

    /// Time of sample k, k / sample_hz.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.sample_hz
    }

    /// Displacements of sample k (2N, interleaved).
    pub fn sample(&self, k: usize) -> &[f64] {
        let w = 2 * self.sites_count();
        &self.displacements[k * w..(k + 1) * w]
    }

    /// Velocities of sample k, if known.
    pub fn velocity_sample(&self, k: usize) -> Option<&[f64]> {
        let w = 2 * self.sites_count();
        self.velocities.as_ref().map(|v| &v[k * w..(k + 1) * w])
    }

    /// The first `samples` samples (all if fewer).
    pub fn head(&self, samples: usize) -> Trajectory {
        let w = 2 * self.sites_count();
        let k = samples.min(self.samples());
        Trajectory {
            displacements: self.displacements[..k * w].to_vec(),
            velocities: self.velocities.as_ref().map(|v| v[..k * w].to_vec()),
            ..self.clone()
        }
    }

    /// The lattice geometry (no springs) the sites belong to.
    pub fn lattice(&self) -> Lattice {
        Lattice::geometry(self.size, self.spacing, self.boundary)
    }

    /// Whether `name` is a file a trajectory directory holds (or a hidden temporary).
    fn owns(name: &str) -> bool {
        matches!(
            name,
            "meta.json" | "sites.npy" | "displacements.npy" | "velocities.npy"
        ) || name.starts_with('.')
    }

    /// Remove the trajectory directory `dir` an earlier run left, if it holds nothing
    /// but trajectory files (a run that writes none must not leave an old one beside
    /// its new summary); anything else there is left alone.
    pub fn remove_written(dir: &Path) -> Result<(), io::WriteError> {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Ok(());
        };
        let names: Vec<String> = entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        if names.iter().all(|n| Self::owns(n)) {
            std::fs::remove_dir_all(dir).map_err(|source| io::WriteError {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        Ok(())
    }

    /// Write the directory as a set ([`io::replace_dir`]: an earlier trajectory there is
    /// replaced whole, never mixed with this one).
    pub fn write(&self, dir: &Path) -> Result<(), io::WriteError> {
        io::replace_dir(dir, Self::owns, |d| self.write_into(d))
    }

    /// Write the files into the existing folder `dir`.
    fn write_into(&self, dir: &Path) -> Result<(), io::WriteError> {
        let n = self.sites_count();
        let t = self.samples();
        let mut meta = serde_json::Map::new();
        meta.insert("size".into(), self.size.into());
        meta.insert("spacing".into(), self.spacing.into());
        meta.insert("boundary".into(), self.boundary.to_string().into());
        meta.insert("sample_hz".into(), self.sample_hz.into());
        meta.insert("source".into(), self.source.clone().into());
        meta.insert("samples".into(), t.into());
        meta.insert(
            "units".into(),
            "lengths in lattice constants a, time in s".into(),
        );
        for (k, v) in &self.extra {
            meta.entry(k.clone()).or_insert(v.clone());
        }
        let flat_sites: Vec<f64> = self.sites.iter().flat_map(|s| [s[0], s[1]]).collect();
        io::write_npy(&dir.join("sites.npy"), &[n, 2], &flat_sites)?;
        io::write_npy(
            &dir.join("displacements.npy"),
            &[t, n, 2],
            &self.displacements,
        )?;
        if let Some(v) = &self.velocities {
            io::write_npy(&dir.join("velocities.npy"), &[t, n, 2], v)?;
        }
        io::write_json(&dir.join("meta.json"), &serde_json::Value::Object(meta))
    }

    /// A trajectory of an n x n lattice from flat arrays, checked as [`Trajectory::read`]
    /// checks a folder (the messages name the arguments): `sites` (N x 2, site index
    /// `ix * n + iy`, units of a; None: the square lattice `(ix a, iy a)`),
    /// `displacements` (T x N x 2, units of a, sample-major), `velocities` (same layout,
    /// a s⁻¹); `size` n ≥ 1, `spacing` a > 0, `sample_hz` > 0.
    #[allow(clippy::too_many_arguments)]
    pub fn from_arrays(
        size: usize,
        spacing: f64,
        boundary: Boundary,
        sample_hz: f64,
        source: &str,
        sites: Option<Vec<f64>>,
        displacements: Vec<f64>,
        velocities: Option<Vec<f64>>,
    ) -> Result<Trajectory, InvalidArrays> {
        if !((1..=1_000_000).contains(&size)
            && (1e-100..=1e100).contains(&spacing)
            && sample_hz > 0.0
            && sample_hz <= MAX_SAMPLE_HZ)
        {
            return Err(InvalidArrays(format!(
                "size = {size}, spacing = {} and sample_hz = {} Hz: give 1 <= size <= 1e6, 1e-100 <= spacing <= 1e100 and 0 < sample_hz <= {} Hz",
                io::num(spacing),
                io::num(sample_hz),
                io::sig(MAX_SAMPLE_HZ, 3)
            )));
        }
        let n = size * size;
        let sites = sites.unwrap_or_else(|| {
            let grid = Lattice::geometry(size, spacing, boundary).sites();
            grid.iter().flatten().copied().collect()
        });
        if sites.len() != 2 * n {
            return Err(InvalidArrays(format!(
                "sites hold {} positions, expected {n} (size {size}: an {size} x {size} lattice)",
                sites.len() / 2
            )));
        }
        if !displacements.len().is_multiple_of(2 * n) || displacements.is_empty() {
            return Err(InvalidArrays(format!(
                "displacements hold {} values: give T x {n} x 2 (T >= 1 samples of {n} sites)",
                displacements.len()
            )));
        }
        let samples = displacements.len() / (2 * n);
        if let Some(v) = &velocities {
            if v.len() != displacements.len() {
                return Err(InvalidArrays(format!(
                    "velocities hold {} values, the displacements {}: give both T x {n} x 2",
                    v.len(),
                    displacements.len()
                )));
            }
        }
        check_values(
            &sites,
            &displacements,
            velocities.as_deref(),
            [size, samples],
            [spacing, sample_hz],
            ["sites", "displacements", "velocities", "the spacing"],
        )?;
        Ok(Trajectory {
            size,
            spacing,
            boundary,
            sample_hz,
            source: source.to_string(),
            sites: sites.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            displacements,
            velocities,
            extra: serde_json::Map::new(),
        })
    }

    /// Read a trajectory directory, checking that the files agree with each other and
    /// that the numbers are finite and within what the spectra can square and sum
    /// (|u| ≤ [`MAX_DISPLACEMENT`] a, sample rate ≤ [`MAX_SAMPLE_HZ`]).
    pub fn read(dir: &Path) -> Result<Trajectory, TrajectoryError> {
        let fail = |reason: String| TrajectoryError {
            dir: dir.display().to_string(),
            reason,
        };
        let meta_text = std::fs::read_to_string(dir.join("meta.json"))
            .map_err(|e| fail(format!("cannot read meta.json: {e}")))?;
        let meta: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&meta_text)
            .map_err(|e| fail(format!("meta.json is not a JSON object: {e}")))?;
        let num = |k: &str| {
            meta.get(k)
                .and_then(|v| v.as_f64())
                .ok_or_else(|| fail(format!("meta.json has no number `{k}`")))
        };
        let size_value = num("size")?;
        if !(size_value.fract() == 0.0 && (1.0..=1e6).contains(&size_value)) {
            return Err(fail(format!(
                "meta.json: size = {} must be a whole number of sites per side, 1 ..= 1e6 (n of the n x n lattice)",
                io::num(size_value)
            )));
        }
        let size = size_value as usize;
        let spacing = num("spacing")?;
        let sample_hz = num("sample_hz")?;
        if !(spacing > 0.0 && sample_hz > 0.0 && size >= 1) {
            return Err(fail(
                "meta.json: size, spacing and sample_hz must be positive".into(),
            ));
        }
        // What the spectra and fits downstream can hold (the scene's own ranges).
        if !((1e-100..=1e100).contains(&spacing) && sample_hz <= MAX_SAMPLE_HZ) {
            return Err(fail(format!(
                "meta.json: spacing = {} and sample_hz = {} Hz must lie in 1e-100 ..= 1e100 and 0 < f <= {} Hz",
                io::num(spacing),
                io::num(sample_hz),
                io::sig(MAX_SAMPLE_HZ, 3)
            )));
        }
        let boundary = match meta.get("boundary").and_then(|v| v.as_str()) {
            Some("periodic") => Boundary::Periodic,
            Some("fixed") => Boundary::Fixed,
            Some("free") => Boundary::Free,
            Some(other) => {
                return Err(fail(format!(
                    "meta.json: boundary \"{other}\" is not periodic, fixed or free"
                )))
            }
            None => {
                return Err(fail(
                    "meta.json: no boundary (\"periodic\", \"fixed\" or \"free\")".into(),
                ))
            }
        };
        let source = meta
            .get("source")
            .and_then(|v| v.as_str())
            .unwrap_or("unknown")
            .to_string();
        let (ss, sites) = read_npy_f64(&dir.join("sites.npy")).map_err(|e| fail(e.0))?;
        let n = size * size;
        if ss != [n, 2] {
            return Err(fail(format!(
                "sites.npy has shape {ss:?}, expected [{n}, 2] for size {size}"
            )));
        }
        let (ds, displacements) =
            read_npy_f64(&dir.join("displacements.npy")).map_err(|e| fail(e.0))?;
        if ds.len() != 3 || ds[1] != n || ds[2] != 2 {
            return Err(fail(format!(
                "displacements.npy has shape {ds:?}, expected [T, {n}, 2]"
            )));
        }
        let velocities = match dir.join("velocities.npy") {
            p if p.exists() => {
                let (vs, v) = read_npy_f64(&p).map_err(|e| fail(e.0))?;
                if vs != ds {
                    return Err(fail(format!(
                        "velocities.npy has shape {vs:?}, displacements {ds:?}"
                    )));
                }
                Some(v)
            }
            _ => None,
        };
        check_values(
            &sites,
            &displacements,
            velocities.as_deref(),
            [size, ds[0]],
            [spacing, sample_hz],
            [
                "sites.npy",
                "displacements.npy",
                "velocities.npy",
                "meta.json",
            ],
        )
        .map_err(|e| fail(e.0))?;
        let mut extra = meta.clone();
        for k in [
            "size",
            "spacing",
            "boundary",
            "sample_hz",
            "source",
            "samples",
            "units",
        ] {
            extra.remove(k);
        }
        Ok(Trajectory {
            size,
            spacing,
            boundary,
            sample_hz,
            source,
            sites: sites.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            displacements,
            velocities,
            extra,
        })
    }
}

/// The checks every trajectory passes, read from a folder or built from arrays: finite
/// displacements (and velocities) within what the spectra can square and sum, finite
/// sites whose index neighbours lie `spacing` apart. `[n, samples]`, `[spacing,
/// sample_hz]`; `names` are the sites', displacements', velocities' and the spacing's
/// sources as the messages name them.
fn check_values(
    sites: &[f64],
    displacements: &[f64],
    velocities: Option<&[f64]>,
    [size, _samples]: [usize; 2],
    [spacing, sample_hz]: [f64; 2],
    [sites_name, disp_name, vel_name, spacing_name]: [&str; 4],
) -> Result<(), InvalidArrays> {
    // Non-finite data are refused here, for every command that reads a trajectory:
    // no table or figure is ever made of NaN.
    let per_sample = 2 * (size * size).max(1);
    // Velocities are bounded per sample interval: MAX_DISPLACEMENT a over 1/f.
    for (file, data, limit, bound) in [
        (
            disp_name,
            Some(displacements),
            MAX_DISPLACEMENT,
            format!("{} a", io::sig(MAX_DISPLACEMENT, 3)),
        ),
        (
            vel_name,
            velocities,
            MAX_DISPLACEMENT * sample_hz,
            format!(
                "{} a/s ({} a per sample interval)",
                io::sig(MAX_DISPLACEMENT * sample_hz, 3),
                io::sig(MAX_DISPLACEMENT, 3)
            ),
        ),
    ] {
        if let Some(i) = data.and_then(|d| d.iter().position(|x| !x.is_finite())) {
            return Err(InvalidArrays(format!(
                "{file} holds a non-finite value (sample {}, site {}): clean the data first",
                i / per_sample,
                (i % per_sample) / 2
            )));
        }
        if let Some(i) = data.and_then(|d| d.iter().position(|x| x.abs() > limit)) {
            return Err(InvalidArrays(format!(
                "{file} holds {} (sample {}, site {}), beyond {bound}: its power would overflow the spectra (the values are in units of the lattice constant a)",
                io::num(data.map_or(0.0, |d| d[i])),
                i / per_sample,
                (i % per_sample) / 2,
            )));
        }
    }
    if sites.iter().any(|x| !x.is_finite()) {
        return Err(InvalidArrays(format!(
            "{sites_name} holds a non-finite position"
        )));
    }
    if let Some(d) = neighbour_distance(sites, size) {
        if (d / spacing - 1.0).abs() > 0.1 {
            return Err(InvalidArrays(format!(
                "neighbouring sites of {sites_name} (index ix * n + iy) lie {} apart (median), but {spacing_name} says spacing = {}: give the sites in the unit of spacing, ordered ix * n + iy, or the spacing they have",
                io::sig(d, 4),
                io::num(spacing)
            )));
        }
    }
    Ok(())
}

/// The median distance between index neighbours ((ix, iy)–(ix, iy + 1) and
/// (ix, iy)–(ix + 1, iy)) of flat `sites` (x, y pairs, index ix * n + iy); None below
/// 2 x 2 sites.
fn neighbour_distance(sites: &[f64], n: usize) -> Option<f64> {
    if n < 2 {
        return None;
    }
    let at = |i: usize| [sites[2 * i], sites[2 * i + 1]];
    let dist = |i: usize, j: usize| {
        let (a, b) = (at(i), at(j));
        (a[0] - b[0]).hypot(a[1] - b[1])
    };
    let mut d: Vec<f64> = Vec::with_capacity(2 * n * n);
    for ix in 0..n {
        for iy in 0..n {
            let i = ix * n + iy;
            if iy + 1 < n {
                d.push(dist(i, i + 1));
            }
            if ix + 1 < n {
                d.push(dist(i, i + n));
            }
        }
    }
    d.sort_by(f64::total_cmp);
    Some(d[d.len() / 2])
}
