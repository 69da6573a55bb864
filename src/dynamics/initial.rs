//! Initial states: at rest on the sites, a (1,1)_T standing wave, an equilibrium draw
//! at the bath temperature, or a thermal draw plus a standing wave.
//!
//! The thermal draw is exact for the harmonic lattice: displacements are Gaussian with
//! covariance ⟨u uᵀ⟩ = (k_B T/m) D⁻¹ on the non-zero modes (every mode carries
//! ½ k_B T of potential energy), velocities Gaussian with variance k_B T/m per
//! component, with the mean (centre-of-mass) velocity removed when the boundary lets
//! the lattice translate. Periodic lattices: white noise → 2D FFT → multiply by
//! √(k_B T/m) D(q)^(−1/2) → inverse FFT (any n). Fixed and free: the dense modes.

use super::{State, System};
use crate::lattice::Boundary;
use crate::modes::{self, bloch, ModesError};
use crate::rng::rng;
use rand_distr::{Distribution, StandardNormal};
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;

/// Why an initial state cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InitialError {
    /// A thermal draw needs every non-rigid mode to have a restoring force.
    #[error("initial.thermal = true needs a mechanically rigid lattice, but {0} modes besides the rigid motions have zero frequency: raise coupling.next_nearest_ratio above 0")]
    Floppy(usize),
    /// The dense modes of a fixed or free lattice are out of reach.
    #[error(transparent)]
    Modes(#[from] ModesError),
}

/// An exact equilibrium draw of the harmonic lattice at k_B T = `temperature`.
pub fn thermal(system: &System, temperature: f64, seed: u64) -> Result<State, InitialError> {
    let lattice = &system.lattice;
    let dof = lattice.dof();
    let mut rng = rng(seed);
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let scale = (temperature / lattice.mass).sqrt();
    let mut u = vec![0.0; dof];
    let mut v = vec![0.0; dof];
    if temperature > 0.0 {
        match lattice.boundary {
            Boundary::Periodic => {
                let n = lattice.size;
                let mut xi = [
                    vec![Complex64::new(0.0, 0.0); n * n],
                    vec![Complex64::new(0.0, 0.0); n * n],
                ];
                let [xi_x, xi_y] = &mut xi;
                for (x, y) in xi_x.iter_mut().zip(xi_y.iter_mut()) {
                    x.re = normal();
                    y.re = normal();
                }
                for f in &mut xi {
                    crate::fft::fft2(f, n, n, FftDirection::Forward);
                }
                let max = system.omega_max().powi(2);
                let mut floppy = 0;
                for ([jx, jy], q) in bloch::allowed_wavevectors(lattice) {
                    let i = jx * n + jy;
                    if i == 0 {
                        xi[0][0] = Complex64::new(0.0, 0.0);
                        xi[1][0] = Complex64::new(0.0, 0.0);
                        continue;
                    }
                    let m = bloch::modes_at(lattice, q);
                    let mut a = [[0.0; 2]; 2];
                    for (w2, p) in m.omega_sq.iter().zip(m.polarization) {
                        if *w2 <= modes::ZERO_TOL * max {
                            floppy += 1;
                            continue;
                        }
                        let s = scale / w2.sqrt();
                        for r in 0..2 {
                            for c in 0..2 {
                                a[r][c] += s * p[r] * p[c];
                            }
                        }
                    }
                    let (x, y) = (xi[0][i], xi[1][i]);
                    xi[0][i] = x * a[0][0] + y * a[0][1];
                    xi[1][i] = x * a[1][0] + y * a[1][1];
                }
                if floppy > 0 {
                    return Err(InitialError::Floppy(floppy));
                }
                for f in &mut xi {
                    crate::fft::fft2(f, n, n, FftDirection::Inverse);
                }
                let inv_n = 1.0 / (n * n) as f64;
                for i in 0..n * n {
                    u[2 * i] = xi[0][i].re * inv_n;
                    u[2 * i + 1] = xi[1][i].re * inv_n;
                }
            }
            _ => {
                let nm = modes::finite_modes(lattice, true)?;
                let rigid = modes::rigid_zero_modes(lattice.boundary);
                let zeros = nm.zero_modes();
                if zeros > rigid {
                    return Err(InitialError::Floppy(zeros - rigid));
                }
                // `finite_modes` was asked for vectors, so they are present.
                let vectors = nm.vectors.as_ref().expect("eigenvectors were requested");
                let max = nm.omega_sq.last().copied().unwrap_or(0.0);
                for (k, w2) in nm.omega_sq.iter().enumerate() {
                    let z = normal();
                    if *w2 <= modes::ZERO_TOL * max {
                        continue;
                    }
                    let amp = scale * z / w2.sqrt();
                    for (p, up) in u.iter_mut().enumerate() {
                        *up += amp * vectors[(p, k)];
                    }
                }
            }
        }
        for x in v.iter_mut() {
            *x = scale * normal();
        }
        if lattice.boundary != Boundary::Fixed {
            for c in 0..2 {
                let mean = v.iter().skip(c).step_by(2).sum::<f64>() / lattice.sites_count() as f64;
                v.iter_mut().skip(c).step_by(2).for_each(|x| *x -= mean);
            }
        }
    }
    Ok(State { t: 0.0, u, v })
}
