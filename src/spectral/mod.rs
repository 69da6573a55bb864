//! Discrete Fourier transforms of lattice fields and image stacks, built from rustfft's
//! 1D transforms, and the (1,1)_T / (1,−1)_T mode amplitudes of a trajectory.
//!
//! Convention (rustfft's): forward `X(k) = Σ_j x(j) e^{−2πi jk/n}`, inverse
//! `x(j) = Σ_k X(k) e^{+2πi jk/n}` without the 1/n, which callers apply. Multi-
//! dimensional arrays are row-major: element (i0, i1, i2) at `(i0 n1 + i1) n2 + i2`.
//! For an image stack the axes are (time, row y, column x), so the 3D transform is
//! Ĩ(f, k_y, k_x) with f in cycles per sample interval, k in cycles per pixel.

pub mod periodogram;

pub use periodogram::{periodogram, tapered_periodogram, Taper};

use crate::lattice::Boundary;
use crate::modes::path;
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;

pub use crate::fft::{fft2, fft3, fft_nd};

/// The two degenerate transverse families along the diagonals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Diagonal {
    /// q ∥ (1,1), polarization (1,−1)/√2: the paper's (1,1)_T.
    Plus,
    /// q ∥ (1,−1), polarization (1,1)/√2: the degenerate (1,−1)_T.
    Minus,
}

/// The polarization of a diagonal family and the phases e^{−i q_j·R_i}/N of its mode j
/// on the given sites (n x n, spacing a).
pub fn diagonal_phases(
    sites: &[[f64; 2]],
    n: usize,
    spacing: f64,
    j: usize,
    diagonal: Diagonal,
) -> ([f64; 2], Vec<Complex64>) {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let (p, dir) = match diagonal {
        Diagonal::Plus => ([s, -s], [1.0, 1.0]),
        Diagonal::Minus => ([s, s], [1.0, -1.0]),
    };
    let inv_n = 1.0 / sites.len() as f64;
    let q = path::k_11t(j, n, spacing) / std::f64::consts::SQRT_2;
    let phases = sites
        .iter()
        .map(|r| Complex64::from_polar(inv_n, -q * (dir[0] * r[0] + dir[1] * r[1])))
        .collect();
    (p, phases)
}

/// The amplitude Σ_i phase_i (p·u_i) of one displacement field (interleaved x, y).
pub fn project(u: &[f64], p: [f64; 2], phases: &[Complex64]) -> Complex64 {
    phases
        .iter()
        .enumerate()
        .map(|(i, ph)| ph * (p[0] * u[2 * i] + p[1] * u[2 * i + 1]))
        .sum()
}

/// Complex transverse mode amplitudes A_j(t_k) = (1/N) Σ_i (p·u_i) e^{−i q_j·R_i} of
/// every sample, for j = 0..=n/2 and the chosen diagonal; returned as `[j][k]`.
/// A standing wave u_i = A p cos(q_j·R_i) has |A_j| = A/2 (0 < j < n/2).
///
/// R_i is the lattice site of index i = ix·n + iy, a (ix, iy), whatever the record's
/// `sites` hold: a tracked record's sites are measured (jittered) positions, and phases
/// taken there would not sum to zero over the lattice, so a uniform translation of the
/// pattern (drift) would leak into every mode. On the index, Σ_i e^{−i q_j·R_i} = 0 for
/// every j ≠ 0 and the translation (the j = 0 amplitude) is orthogonal to every mode.
pub fn diagonal_amplitudes(traj: &Trajectory, diagonal: Diagonal) -> Vec<Vec<Complex64>> {
    let n = traj.size;
    let sites = traj.lattice().sites();
    (0..=n / 2)
        .into_par_iter()
        .map(|j| {
            let (p, phases) = diagonal_phases(&sites, n, traj.spacing, j, diagonal);
            (0..traj.samples())
                .map(|k| project(traj.sample(k), p, &phases))
                .collect()
        })
        .collect()
}

/// The (k, f) power of the (1,1)_T modes of a trajectory ([`kf_power_11t`]).
#[derive(Debug, Clone, PartialEq)]
pub struct KfPower {
    /// Frequencies f_m = m f_s / T, m = 0 … T/2 (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Power per (1,1)_T index j = 0 … n/2 and frequency bin m (a² s): the tapered
    /// periodograms of both diagonal families summed, ±f folded onto f ≥ 0.
    pub power: Vec<Vec<f64>>,
}

/// Why a spectrum cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// Fewer samples than a spectrum needs.
    #[error("{0} samples: a spectrum needs at least 8")]
    TooShort(usize),
}

/// The (k, f) power of the (1,1)_T modes: both diagonal families' amplitudes
/// ([`diagonal_amplitudes`]), each one's tapered periodogram (sampling interval
/// 1/f_s), summed, the negative frequencies folded onto the positive ones (bins 0 and
/// T/2 once). At least 8 samples.
pub fn kf_power_11t(traj: &Trajectory, taper: Taper) -> Result<KfPower, SpectrumError> {
    let (fs, n, t) = (traj.sample_hz, traj.size, traj.samples());
    if t < 8 {
        return Err(SpectrumError::TooShort(t));
    }
    let plus = diagonal_amplitudes(traj, Diagonal::Plus);
    let minus = diagonal_amplitudes(traj, Diagonal::Minus);
    let half = t / 2;
    let frequencies_hz = (0..=half).map(|m| m as f64 * fs / t as f64).collect();
    let power = (0..=n / 2)
        .map(|j| {
            let p: Vec<Vec<f64>> = [&plus[j], &minus[j]]
                .iter()
                .map(|s| tapered_periodogram(s, 1.0 / fs, taper))
                .collect();
            (0..=half)
                .map(|m| {
                    p.iter()
                        .map(|q| q[m] + if m == 0 || 2 * m == t { 0.0 } else { q[t - m] })
                        .sum()
                })
                .collect()
        })
        .collect();
    Ok(KfPower {
        frequencies_hz,
        power,
    })
}

/// One image power map |Ĩ(k_x, k_y, f)| ([`image_power_maps`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PowerMap {
    /// The frequency bin nearest the one asked for (Hz).
    pub frequency_hz: f64,
    /// k_x of the columns, in units of 1/a (cycles per lattice constant), ascending.
    pub kx: Vec<f64>,
    /// k_y of the rows, likewise.
    pub ky: Vec<f64>,
    /// |Ĩ| at (+f) plus at (−f), rows by ky, columns by kx.
    pub values: Vec<Vec<f64>>,
}

/// Frequency of FFT bin i of n in cycles per sample (−½..½).
fn bin_frequency(i: usize, n: usize) -> f64 {
    if i <= n / 2 {
        i as f64 / n as f64
    } else {
        i as f64 / n as f64 - 1.0
    }
}

/// Image power maps of a frame stack (strobed at `sample_hz`, lattice constant `a_px`
/// pixels) at the frequency bins nearest `targets` (Hz): the 3D FFT of the frames (mean
/// removed), |Ĩ| at +f and −f added, within |k| ≤ 1.6/a on both axes. At least one
/// frame.
pub fn image_power_maps(
    frames: &[crate::imaging::Frame],
    a_px: f64,
    sample_hz: f64,
    targets: &[f64],
) -> Vec<PowerMap> {
    let (tt, h, w) = (frames.len(), frames[0].height, frames[0].width);
    let mean = frames.iter().flat_map(|f| f.pixels.iter()).sum::<f64>() / (tt * h * w) as f64;
    let mut cube: Vec<Complex64> = frames
        .iter()
        .flat_map(|f| f.pixels.iter().map(|&v| Complex64::new(v - mean, 0.0)))
        .collect();
    fft3(&mut cube, tt, h, w, FftDirection::Forward);
    let kmax = 1.6 / a_px; // cycles/px shown
    let sorted = |len: usize| {
        let mut idx: Vec<usize> = (0..len)
            .filter(|&i| bin_frequency(i, len).abs() <= kmax)
            .collect();
        idx.sort_by(|&a, &b| bin_frequency(a, len).total_cmp(&bin_frequency(b, len)));
        idx
    };
    let (cols, rows) = (sorted(w), sorted(h));
    let kx: Vec<f64> = cols.iter().map(|&c| bin_frequency(c, w) * a_px).collect();
    let ky: Vec<f64> = rows.iter().map(|&r| bin_frequency(r, h) * a_px).collect();
    targets
        .iter()
        .map(|&f| {
            let m = ((f / sample_hz * tt as f64).round() as usize).min(tt / 2);
            let values = rows
                .iter()
                .map(|&r| {
                    cols.iter()
                        .map(|&c| {
                            let a = cube[(m * h + r) * w + c].norm();
                            let b = if m == 0 {
                                0.0
                            } else {
                                cube[(((tt - m) % tt) * h + r) * w + c].norm()
                            };
                            a + b
                        })
                        .collect()
                })
                .collect();
            PowerMap {
                frequency_hz: m as f64 * sample_hz / tt as f64,
                kx: kx.clone(),
                ky: ky.clone(),
                values,
            }
        })
        .collect()
}

/// Complex amplitude A(t_k) = (1/N) Σ_i (p·u_i) e^{−i q·R_i} of every sample of the
/// plane wave of wavevector `q` (1/length) and polarization `p` (unit vector), R_i the
/// lattice site of index i, a (ix, iy) (length) — see [`diagonal_amplitudes`] for why
/// not the record's `sites`. A real field has A(−q) = A(q)*.
pub fn mode_amplitudes(traj: &Trajectory, q: [f64; 2], p: [f64; 2]) -> Vec<Complex64> {
    let inv_n = 1.0 / traj.sites.len().max(1) as f64;
    let phases: Vec<Complex64> = traj
        .lattice()
        .sites()
        .iter()
        .map(|r| Complex64::from_polar(inv_n, -(q[0] * r[0] + q[1] * r[1])))
        .collect();
    (0..traj.samples())
        .map(|k| {
            let u = traj.sample(k);
            phases
                .iter()
                .enumerate()
                .map(|(i, ph)| ph * (p[0] * u[2 * i] + p[1] * u[2 * i + 1]))
                .sum()
        })
        .collect()
}

/// The strongest mode of a lattice's record: its wavevector, its polarization, the
/// frequency of its power's maximum, and how fast its power grew.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DominantMode {
    /// The mode's indices (m₁, m₂), whose meaning the boundary sets ([`mode_spectra`]).
    pub m: [i64; 2],
    /// Longitudinal (p ∥ q) rather than transverse.
    pub longitudinal: bool,
    /// Frequency of the largest periodogram value, Hz (0 < f ≤ Nyquist).
    pub frequency_hz: f64,
    /// That value (a² s).
    pub power: f64,
    /// σ = ln(⟨|A|²⟩ over the second half / over the first half) / (2 Δt), Δt the time
    /// between the halves' midpoints: the amplitude's growth rate (s⁻¹; negative: decay).
    pub growth_rate: f64,
}

/// The periodogram of one mode of a lattice's record.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSpectrum {
    /// The mode's indices (m₁, m₂), whose meaning the boundary sets ([`mode_spectra`]).
    pub m: [i64; 2],
    /// Longitudinal (p ∥ q) rather than transverse.
    pub longitudinal: bool,
    /// The plain periodogram of the mode amplitude (its mean removed), a² s, at the
    /// frequencies k / (len Δt), k = 0 ..= len/2.
    pub power: Vec<f64>,
    /// ⟨|A|²⟩ over the first and over the second half of the record (a²).
    pub halves: [f64; 2],
}

/// The wavevector (1/length) of mode `m` of an n x n lattice of constant `a` with
/// `boundary` ([`mode_spectra`]'s conventions).
pub fn mode_wavevector(boundary: Boundary, n: usize, a: f64, m: [i64; 2]) -> [f64; 2] {
    use std::f64::consts::PI;
    let unit = match boundary {
        Boundary::Periodic => 2.0 * PI / (n as f64 * a),
        Boundary::Free => PI / (n as f64 * a),
        Boundary::Fixed => PI / ((n + 1) as f64 * a),
    };
    [unit * m[0] as f64, unit * m[1] as f64]
}

/// Every mode of the samples from `from` on of a trajectory (None for fewer than four
/// samples or n < 2), both polarizations (L along q, T across), with the frequency step
/// 1/(len Δt). The modes are those of a uniform lattice with the record's boundary:
///
/// - periodic: the plane waves, A(t) = (1/N) Σ_i (p·u_i) e^{−i q·R_i} ([`mode_amplitudes`]),
///   q = 2π (m₁, m₂)/(n a) folded into −n/2 < m ≤ n/2, every q but 0;
/// - free ends: the standing waves b_i = cos(π m₁ (i_x + ½)/n) cos(π m₂ (i_y + ½)/n),
///   q = π (m₁, m₂)/(n a), 0 ≤ m < n, every m but (0, 0) (the block's translation);
/// - held ends: b_i = sin(π m₁ (i_x + 1)/(n + 1)) sin(π m₂ (i_y + 1)/(n + 1)),
///   q = π (m₁, m₂)/((n + 1) a), 1 ≤ m ≤ n;
///
/// a standing wave's amplitude A(t) = Σ_i b_i (p·u_i) / Σ_i b_i², the coefficient of
/// u = A b p (its least-squares projection: the cosines, or the sines, are orthogonal).
/// They are the exact modes of nearest-neighbour springs along each axis, and close to
/// those of a lattice with diagonal springs too.
pub fn mode_spectra(traj: &Trajectory, from: usize) -> Option<(Vec<ModeSpectrum>, f64)> {
    let n = traj.size;
    let samples = traj.samples().saturating_sub(from);
    if samples < 4 || n < 2 {
        return None;
    }
    let dt = 1.0 / traj.sample_hz;
    let fold = |m: usize| {
        let m = m as i64;
        if 2 * m > n as i64 {
            m - n as i64
        } else {
            m
        }
    };
    let lattice = traj.lattice();
    let standing = |m: [i64; 2]| -> Vec<f64> {
        use std::f64::consts::PI;
        let shape = |m: i64, j: usize| match traj.boundary {
            Boundary::Fixed => (PI * m as f64 * (j + 1) as f64 / (n + 1) as f64).sin(),
            _ => (PI * m as f64 * (j as f64 + 0.5) / n as f64).cos(),
        };
        (0..traj.sites.len())
            .map(|i| {
                let (ix, iy) = lattice.coords(i);
                shape(m[0], ix) * shape(m[1], iy)
            })
            .collect()
    };
    let indices: Vec<[i64; 2]> = match traj.boundary {
        Boundary::Periodic => (0..n)
            .flat_map(|m1| (0..n).map(move |m2| [m1, m2]))
            .filter(|&m| m != [0, 0])
            .map(|[m1, m2]| [fold(m1), fold(m2)])
            .collect(),
        Boundary::Free => (0..n as i64)
            .flat_map(|m1| (0..n as i64).map(move |m2| [m1, m2]))
            .filter(|&m| m != [0, 0])
            .collect(),
        Boundary::Fixed => (1..=n as i64)
            .flat_map(|m1| (1..=n as i64).map(move |m2| [m1, m2]))
            .collect(),
    };
    let mut out = Vec::with_capacity(2 * indices.len());
    for m in indices {
        let q = mode_wavevector(traj.boundary, n, traj.spacing, m);
        let norm = q[0].hypot(q[1]);
        let shape = (traj.boundary != Boundary::Periodic).then(|| standing(m));
        for longitudinal in [true, false] {
            let p = if longitudinal {
                [q[0] / norm, q[1] / norm]
            } else {
                [-q[1] / norm, q[0] / norm]
            };
            let amplitudes = match &shape {
                None => mode_amplitudes(traj, q, p),
                Some(b) => standing_amplitudes(traj, b, p),
            };
            let a = &amplitudes[from..];
            let mean = a.iter().sum::<Complex64>() / a.len() as f64;
            let x: Vec<Complex64> = a.iter().map(|v| v - mean).collect();
            // Two-sided FFT order: bins 0 ..= len/2 are f ≥ 0.
            let mut power = periodogram(&x, dt);
            power.truncate(x.len() / 2 + 1);
            let half = x.len() / 2;
            let mean_power =
                |s: &[Complex64]| s.iter().map(|v| v.norm_sqr()).sum::<f64>() / s.len() as f64;
            out.push(ModeSpectrum {
                m,
                longitudinal,
                power,
                halves: [mean_power(&x[..half]), mean_power(&x[half..])],
            });
        }
    }
    Some((out, 1.0 / (samples as f64 * dt)))
}

/// A(t_k) = Σ_i b_i (p·u_i) / Σ_i b_i² of every sample: the amplitude of the standing
/// wave of shape `b` (one value per site) and polarization `p` ([`mode_spectra`]).
fn standing_amplitudes(traj: &Trajectory, b: &[f64], p: [f64; 2]) -> Vec<Complex64> {
    let norm = 1.0 / b.iter().map(|v| v * v).sum::<f64>().max(f64::MIN_POSITIVE);
    (0..traj.samples())
        .map(|k| {
            let u = traj.sample(k);
            let a: f64 = b
                .iter()
                .enumerate()
                .map(|(i, bi)| bi * (p[0] * u[2 * i] + p[1] * u[2 * i + 1]))
                .sum();
            Complex64::new(a * norm, 0.0)
        })
        .collect()
}

/// [`DominantMode`] of the samples from `from` on of a trajectory (None for fewer than
/// four samples): [`strongest`] of its [`mode_spectra`].
pub fn dominant_mode(traj: &Trajectory, from: usize) -> Option<DominantMode> {
    let (spectra, df) = mode_spectra(traj, from)?;
    strongest(&spectra, df)
}

/// The mode of the largest periodogram value above f = 0 among `spectra` (frequency step
/// `df`, so a record of 1/df; the first mode met on a tie), and its growth between the
/// record's halves, whose midpoints are 1/(2 df) apart.
pub fn strongest(spectra: &[ModeSpectrum], df: f64) -> Option<DominantMode> {
    let gap = 0.5 / df;
    let mut best: Option<DominantMode> = None;
    for s in spectra {
        let Some((bin, &power)) = s
            .power
            .iter()
            .enumerate()
            .skip(1)
            .max_by(|a, b| a.1.total_cmp(b.1))
        else {
            continue;
        };
        if best.is_some_and(|b| b.power >= power) {
            continue;
        }
        best = Some(DominantMode {
            m: s.m,
            longitudinal: s.longitudinal,
            frequency_hz: bin as f64 * df,
            power,
            growth_rate: (s.halves[1] / s.halves[0]).ln() / (2.0 * gap),
        });
    }
    best
}
