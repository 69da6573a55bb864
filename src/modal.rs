//! The `modal` tier: exact propagation of a linear lattice mode by mode.
//!
//! Every normal mode (x, ẋ) of the harmonic lattice obeys ẍ + γẋ + ω²φ(t)x = 0 (plus
//! noise), independently of the others, so the lattice is propagated by 2 x 2 maps:
//! - unforced: Φ(Δ) = exp(AΔ), A = [[0, 1], [−ω², −γ]], in closed form;
//! - forced: the Magnus propagators of [`crate::floquet`]; a final time t = K T + τ is
//!   reached as Φ(τ) M^K with M^K by binary powering — cost independent of K; a
//!   sampled run whose sample interval is commensurate with the modulation (q intervals
//!   = whole periods, [`commensurate`]) computes the propagators of the first q
//!   intervals only and reuses them;
//! - bath (unforced only): the exact Ornstein–Uhlenbeck update, mean Φ(Δ)X and
//!   covariance Σ_Δ = ∫₀^Δ Φ(s) diag(0, 2γk_BT/m) Φ(s)ᵀ ds (32-point Gauss–Legendre
//!   on subintervals of at most 1/(4 max(ω, γ)), exact to rounding for this integrand;
//!   past 64 subintervals, Σ_Δ = Σ_∞ − Φ Σ_∞ Φᵀ or the free Brownian form, in closed form).
//!
//! Bases: Fourier modes for periodic lattices (2D FFT of u and u̇, then the two
//! polarizations of D(q); any n), dense eigenmodes of [`crate::modes`] otherwise (n ≤ 64).

use crate::dynamics::integrate::ObserverStop;
use crate::dynamics::State;
use crate::dynamics::System;
use crate::floquet::{Hill, ACCURATE_STEPS};
use crate::lattice::Boundary;
use crate::mat2::{expm, mul, Mat2, IDENTITY};
use crate::modes::{self, bloch, ModesError};
use crate::rng::rng;
use rand_distr::{Distribution, StandardNormal};
use rustfft::num_complex::Complex64;
use rustfft::FftDirection;
use std::collections::HashMap;

/// Why the modal tier cannot run a system.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// Anharmonic springs couple the modes.
    #[error("the modal tier needs a linear lattice, but coupling.quartic = {}: anharmonic springs couple the modes; use an integrator", crate::io::num(*.0))]
    Nonlinear(f64),
    /// Forcing and bath together.
    #[error("the modal tier does not propagate a bath under parametric forcing (the noise covariance is then time-dependent); use integrator = \"verlet\"")]
    ForcedBath,
    /// Dense modes out of reach.
    #[error(transparent)]
    Modes(#[from] ModesError),
}

/// Why a modal run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalStop {
    /// The propagated state stopped being finite.
    #[error("non-finite modal state at t = {t}")]
    NonFinite {
        /// Time of the sample (s).
        t: f64,
    },
    /// The observer stopped the run.
    #[error(transparent)]
    Observer(#[from] ObserverStop),
}

/// The modal coordinates of a lattice: ω per coordinate and the transforms.
enum Basis {
    /// Periodic: per q (site-index order) two polarizations (columns).
    Fourier {
        n: usize,
        polarization: Vec<[[f64; 2]; 2]>,
    },
    /// Dense eigenvectors (columns).
    Dense(faer::Mat<f64>),
}

/// A linear system ready to be propagated mode by mode.
pub struct Modal {
    basis: Basis,
    /// ω of every modal coordinate.
    pub omegas: Vec<f64>,
    gamma: f64,
    forcing: Option<crate::dynamics::Forcing>,
    temperature: f64,
    mass: f64,
    seed: u64,
}

/// Whether the modal tier can propagate `system` (cheap checks, no eigensolver).
pub fn applicable(system: &System) -> Result<(), ModalError> {
    let l = &system.lattice;
    if l.springs.quartic != 0.0 {
        return Err(ModalError::Nonlinear(l.springs.quartic));
    }
    if system.forcing.is_some() && system.bath.is_some() {
        return Err(ModalError::ForcedBath);
    }
    if l.boundary != Boundary::Periodic {
        modes::check_dense_size(l)?;
    }
    Ok(())
}

impl Modal {
    /// Prepare the modal propagation of `system`.
    pub fn new(system: &System) -> Result<Modal, ModalError> {
        let l = &system.lattice;
        applicable(system)?;
        let (basis, omegas) = if l.boundary == Boundary::Periodic {
            let n = l.size;
            let mut pol = Vec::with_capacity(n * n);
            let mut om = Vec::with_capacity(2 * n * n);
            for (_, q) in bloch::allowed_wavevectors(l) {
                let m = bloch::modes_at(l, q);
                pol.push(m.polarization);
                om.extend(m.omega_sq.iter().map(|w| w.max(0.0).sqrt()));
            }
            (
                Basis::Fourier {
                    n,
                    polarization: pol,
                },
                om,
            )
        } else {
            let nm = modes::finite_modes(l, true)?;
            let om = nm.omega_sq.iter().map(|w| w.max(0.0).sqrt()).collect();
            // `finite_modes` was asked for vectors, so they are present.
            (
                Basis::Dense(nm.vectors.expect("eigenvectors were requested")),
                om,
            )
        };
        Ok(Modal {
            basis,
            omegas,
            gamma: system.damping,
            forcing: system.forcing,
            temperature: system.bath.map_or(0.0, |b| b.temperature),
            mass: l.mass,
            seed: system.bath.map_or(0, |b| b.seed),
        })
    }

    /// Modal amplitudes of a field (2N components).
    fn to_modal(&self, u: &[f64]) -> Vec<Complex64> {
        match &self.basis {
            Basis::Fourier { n, polarization } => {
                let f = fourier(u, *n, FftDirection::Forward);
                let mut out = Vec::with_capacity(u.len());
                for (i, p) in polarization.iter().enumerate() {
                    let (x, y) = (f[0][i], f[1][i]);
                    out.push(x * p[0][0] + y * p[0][1]);
                    out.push(x * p[1][0] + y * p[1][1]);
                }
                out
            }
            Basis::Dense(v) => {
                let x = v.transpose() * faer::Col::<f64>::from_fn(u.len(), |i| u[i]);
                x.iter().map(|&r| Complex64::new(r, 0.0)).collect()
            }
        }
    }

    /// The field (2N components) of modal amplitudes.
    fn field_of(&self, c: &[Complex64]) -> Vec<f64> {
        match &self.basis {
            Basis::Fourier { n, polarization } => {
                let nn = n * n;
                let mut f = [
                    vec![Complex64::new(0.0, 0.0); nn],
                    vec![Complex64::new(0.0, 0.0); nn],
                ];
                for (i, p) in polarization.iter().enumerate() {
                    let (a, b) = (c[2 * i], c[2 * i + 1]);
                    f[0][i] = a * p[0][0] + b * p[1][0];
                    f[1][i] = a * p[0][1] + b * p[1][1];
                }
                let mut u = vec![0.0; 2 * nn];
                for (comp, field) in f.iter_mut().enumerate() {
                    crate::fft::fft2(field, *n, *n, FftDirection::Inverse);
                    for (i, z) in field.iter().enumerate() {
                        u[2 * i + comp] = z.re / nn as f64;
                    }
                }
                u
            }
            Basis::Dense(v) => {
                let u = v * faer::Col::<f64>::from_fn(c.len(), |k| c[k].re);
                u.iter().copied().collect()
            }
        }
    }

    /// The unforced propagator exp(AΔ) of a mode.
    fn free(&self, omega: f64, dt: f64) -> Mat2 {
        expm(&[[0.0, dt], [-omega * omega * dt, -self.gamma * dt]])
    }

    /// Propagator of a mode from t0 to t0 + dt (forced: Magnus from the phase of t0;
    /// an interval longer than a modulation period goes by [`Self::to_time`]).
    fn interval(&self, omega: f64, t0: f64, dt: f64) -> Mat2 {
        match self.forcing {
            None => self.free(omega, dt),
            Some(f) => {
                let hill = Hill {
                    omega,
                    gamma: self.gamma,
                    depth: f.depth,
                    drive: f.omega,
                };
                // Over more than a modulation period: the period's monodromy powered,
                // at a cost independent of how many periods the interval spans.
                if dt > hill.period() {
                    return self.to_time(omega, t0, dt);
                }
                let steps = ((4 * hill.steps(ACCURATE_STEPS)) as f64 * dt / hill.period())
                    .ceil()
                    .max(4.0) as usize;
                // Shift time so the modulation's phase is included: cos(Ω(t0 + s) + φ).
                let shift = t0 + f.phase / f.omega;
                hill.propagator_from(shift, dt, steps)
            }
        }
    }

    /// Propagator of a mode from t0 over `length`, with cost independent of the length.
    fn to_time(&self, omega: f64, t0: f64, length: f64) -> Mat2 {
        match self.forcing {
            None => self.free(omega, length),
            Some(f) => {
                let hill = Hill {
                    omega,
                    gamma: self.gamma,
                    depth: f.depth,
                    drive: f.omega,
                };
                let period = hill.period();
                let k = (length / period).floor();
                let tau = length - k * period;
                let shift = t0 + f.phase / f.omega;
                let m = hill.propagator_from(shift, period, 4 * hill.steps(ACCURATE_STEPS));
                let mut pow = IDENTITY;
                let (mut base, mut e) = (m, k as u64);
                while e > 0 {
                    if e & 1 == 1 {
                        pow = mul(&base, &pow);
                    }
                    base = mul(&base, &base);
                    e >>= 1;
                }
                let steps = ((4 * hill.steps(ACCURATE_STEPS)) as f64 * tau / period)
                    .ceil()
                    .max(1.0) as usize;
                mul(&hill.propagator_from(shift + k * period, tau, steps), &pow)
            }
        }
    }

    /// Exact OU covariance of an unforced mode over dt (see the module docs).
    fn noise(&self, omega: f64, dt: f64) -> Mat2 {
        if self.gamma * self.temperature == 0.0 {
            return [[0.0; 2]; 2];
        }
        let pieces = (dt * 4.0 * omega.max(self.gamma)).ceil().max(1.0);
        if pieces > MAX_NOISE_PIECES && self.gamma * dt >= 1e-6 {
            // A strongly damped or fast mode over the interval: the closed form, exact
            // and as accurate here (its cancellation costs at most ε/(γΔ) relative).
            self.noise_closed(omega, dt)
        } else {
            self.noise_quadrature(omega, dt, pieces as usize)
        }
    }

    /// Σ_Δ = ∫₀^Δ Φ(s) diag(0, 2γk_BT/m) Φ(s)ᵀ ds by 32-point Gauss–Legendre on `pieces`
    /// equal subintervals.
    fn noise_quadrature(&self, omega: f64, dt: f64, pieces: usize) -> Mat2 {
        let d = 2.0 * self.gamma * self.temperature / self.mass;
        let (x, w) = gauss_legendre_32();
        let h = dt / pieces as f64;
        let mut s = [[0.0; 2]; 2];
        for p in 0..pieces {
            for (xi, wi) in x.iter().zip(&w) {
                let t = h * (p as f64 + 0.5 * (xi + 1.0));
                let phi = self.free(omega, t);
                let (a, b) = (phi[0][1], phi[1][1]);
                let f = 0.5 * h * wi * d;
                s[0][0] += f * a * a;
                s[0][1] += f * a * b;
                s[1][1] += f * b * b;
            }
        }
        s[1][0] = s[0][1];
        s
    }

    /// The same Σ_Δ in closed form. ω > 0, a stationary OU process: Σ_Δ = Σ_∞ − Φ Σ_∞ Φᵀ
    /// with Σ_∞ = k_BT/m diag(1/ω², 1); ω = 0, a free Brownian particle: Var v = k_BT/m
    /// (1 − e^{−2γΔ}), Cov = k_BT/(mγ) (1 − e^{−γΔ})², Var x = k_BT/(mγ²) (2γΔ − 3 +
    /// 4e^{−γΔ} − e^{−2γΔ}).
    fn noise_closed(&self, omega: f64, dt: f64) -> Mat2 {
        let kt = self.temperature / self.mass;
        if omega > 0.0 {
            let phi = self.free(omega, dt);
            let inf = [kt / (omega * omega), kt];
            let e = |i: usize, j: usize| {
                phi[i][0] * phi[j][0] * inf[0] + phi[i][1] * phi[j][1] * inf[1]
            };
            return [[inf[0] - e(0, 0), -e(0, 1)], [-e(1, 0), inf[1] - e(1, 1)]];
        }
        let (g, e1) = (self.gamma, (-self.gamma * dt).exp());
        let c = kt / g * (1.0 - e1).powi(2);
        [
            [kt / (g * g) * (2.0 * g * dt - 3.0 + 4.0 * e1 - e1 * e1), c],
            [c, kt * (1.0 - e1 * e1)],
        ]
    }

    /// The state at time `t` from `start`, without noise (exact at any t, with cost
    /// independent of t).
    pub fn state_at(&self, start: &State, t: f64) -> State {
        let (x, v) = (self.to_modal(&start.u), self.to_modal(&start.v));
        let mut cache: HashMap<u64, Mat2> = HashMap::new();
        let mut xo = x.clone();
        let mut vo = v.clone();
        for (k, &w) in self.omegas.iter().enumerate() {
            let p = *cache
                .entry(w.to_bits())
                .or_insert_with(|| self.to_time(w, start.t, t - start.t));
            xo[k] = x[k] * p[0][0] + v[k] * p[0][1];
            vo[k] = x[k] * p[1][0] + v[k] * p[1][1];
        }
        State {
            t,
            u: self.field_of(&xo),
            v: self.field_of(&vo),
        }
    }

    /// Samples at t_k = start.t + k dt, k = 0..=samples, calling `sample` for each.
    pub fn run(
        &self,
        start: &State,
        dt: f64,
        samples: usize,
        mut sample: impl FnMut(usize, &State) -> Result<(), ObserverStop>,
    ) -> Result<(), ModalStop> {
        sample(0, start)?;
        let mut x = self.to_modal(&start.u);
        let mut v = self.to_modal(&start.v);
        let mut rng = rng(self.seed ^ 0x0d0d_a1a1_5eed_0002);
        let mut normal = move || -> f64 { StandardNormal.sample(&mut rng) };
        let noisy = self.temperature > 0.0 && self.gamma > 0.0;
        let mut free: HashMap<u64, (Mat2, [f64; 3])> = HashMap::new();
        // Under forcing, an interval's propagator depends on the modulation's phase at
        // its start; when the sampling repeats that phase every `cycle` intervals, the
        // propagators of the first cycle serve every later one.
        let cycle = self.forcing.and_then(|f| {
            let distinct = self.omegas.len().min(MAX_CACHED_PROPAGATORS);
            commensurate(dt, 2.0 * std::f64::consts::PI / f.omega, samples)
                .filter(|&q| q * distinct <= MAX_CACHED_PROPAGATORS)
        });
        let mut cached: Vec<HashMap<u64, Mat2>> = vec![HashMap::new(); cycle.unwrap_or(0)];
        let mut fresh: HashMap<u64, Mat2> = HashMap::new();
        let mut block = Vec::with_capacity(FIELD_BLOCK);
        for s in 1..=samples {
            // Phase index j: interval s starts at the phase of interval j's start.
            let j = cycle.map_or(s - 1, |q| (s - 1) % q);
            let t0 = start.t + j as f64 * dt;
            let forced = match cycle {
                Some(_) => &mut cached[j],
                None => {
                    fresh.clear();
                    &mut fresh
                }
            };
            let (xi1, xi2) = if noisy {
                self.white_pair(&mut normal)
            } else {
                (Vec::new(), Vec::new())
            };
            for (k, &w) in self.omegas.iter().enumerate() {
                let (p, chol) = match self.forcing {
                    None => *free
                        .entry(w.to_bits())
                        .or_insert_with(|| (self.free(w, dt), cholesky(&self.noise(w, dt)))),
                    Some(_) => (
                        *forced
                            .entry(w.to_bits())
                            .or_insert_with(|| self.interval(w, t0, dt)),
                        [0.0; 3],
                    ),
                };
                let (nx, nv) = (x[k], v[k]);
                x[k] = nx * p[0][0] + nv * p[0][1];
                v[k] = nx * p[1][0] + nv * p[1][1];
                if noisy {
                    x[k] += xi1[k] * chol[0];
                    v[k] += xi1[k] * chol[1] + xi2[k] * chol[2];
                }
            }
            block.push((x.clone(), v.clone()));
            if block.len() == FIELD_BLOCK || s == samples {
                let first = s + 1 - block.len();
                for (i, (u, v)) in self.fields_of(&block).into_iter().enumerate() {
                    let state = State {
                        t: start.t + (first + i) as f64 * dt,
                        u,
                        v,
                    };
                    if !state.is_finite() {
                        return Err(ModalStop::NonFinite { t: state.t });
                    }
                    sample(first + i, &state)?;
                }
                block.clear();
            }
        }
        Ok(())
    }

    /// The fields (u, u̇) of a block of modal states (x, ẋ). Dense basis: one matrix
    /// product V [x₁ … x_B] per block instead of a matrix–vector product per sample
    /// (the eigenvectors, 43 MB at n = 34, are then read once per block, not twice per
    /// sample), single-threaded per product so the sums do not depend on the thread
    /// count; u and u̇ in parallel.
    fn fields_of(&self, block: &[ModalState]) -> Vec<(Vec<f64>, Vec<f64>)> {
        let Basis::Dense(vectors) = &self.basis else {
            return block
                .iter()
                .map(|(x, v)| (self.field_of(x), self.field_of(v)))
                .collect();
        };
        let product = |pick: fn(&ModalState) -> &Vec<Complex64>| {
            let coords = faer::Mat::<f64>::from_fn(vectors.ncols(), block.len(), |k, b| {
                pick(&block[b])[k].re
            });
            let mut out = faer::Mat::<f64>::zeros(vectors.nrows(), block.len());
            faer::linalg::matmul::matmul(
                out.as_mut(),
                faer::Accum::Replace,
                vectors.as_ref(),
                coords.as_ref(),
                1.0,
                faer::Par::Seq,
            );
            out
        };
        let (u, v) = rayon::join(|| product(|p| &p.0), || product(|p| &p.1));
        (0..block.len())
            .map(|b| {
                (
                    u.col(b).iter().copied().collect(),
                    v.col(b).iter().copied().collect(),
                )
            })
            .collect()
    }

    /// Two independent white-noise vectors in modal coordinates, drawn as real white
    /// fields (unit variance per component) and transformed, so they carry the Hermitian
    /// structure of real fields and the basis' own normalization (Fourier: E|c|² = N,
    /// the same as the FFT amplitudes the propagation acts on; dense: 1).
    /// The dense basis is orthonormal, so Vᵀξ of a white ξ is white with the same law:
    /// its coordinates are drawn directly (no transform per sample).
    fn white_pair(&self, normal: &mut impl FnMut() -> f64) -> (Vec<Complex64>, Vec<Complex64>) {
        let dof = self.omegas.len();
        let dense = matches!(self.basis, Basis::Dense(_));
        let mut draw = || -> Vec<Complex64> {
            let field: Vec<f64> = (0..dof).map(|_| normal()).collect();
            if dense {
                field.into_iter().map(|r| Complex64::new(r, 0.0)).collect()
            } else {
                self.to_modal(&field)
            }
        };
        let a = draw();
        (a, draw())
    }
}

/// Lower Cholesky factor [l11, l21, l22] of a 2 x 2 covariance (semi-definite safe).
/// Most Gauss–Legendre subintervals of a mode's noise covariance over one interval;
/// beyond, the closed forms ([`Modal`]'s bath update).
const MAX_NOISE_PIECES: f64 = 64.0;

/// A sample's modal coordinates and velocities (x, ẋ).
type ModalState = (Vec<Complex64>, Vec<Complex64>);

/// Samples whose fields are formed together ([`Modal::fields_of`]).
const FIELD_BLOCK: usize = 64;

/// Most propagators (phases × distinct frequencies) a forced run keeps (32 MB).
const MAX_CACHED_PROPAGATORS: usize = 1 << 20;

/// Smallest q ≤ 4096 with q·dt a whole number of modulation periods `period`, to within
/// a phase drift of 1e-12 rad over `samples` intervals (so reusing propagators changes
/// nothing above rounding); None when there is none.
pub fn commensurate(dt: f64, period: f64, samples: usize) -> Option<usize> {
    (1..=4096usize).find(|&q| {
        let x = q as f64 * dt / period;
        let cycles = (samples / q).max(1) as f64;
        x.round() >= 1.0 && 2.0 * std::f64::consts::PI * (x - x.round()).abs() * cycles <= 1e-12
    })
}

fn cholesky(s: &Mat2) -> [f64; 3] {
    let l11 = s[0][0].max(0.0).sqrt();
    let l21 = if l11 > 0.0 { s[1][0] / l11 } else { 0.0 };
    let l22 = (s[1][1] - l21 * l21).max(0.0).sqrt();
    [l11, l21, l22]
}

/// Both components' 2D FFTs of an interleaved field.
fn fourier(u: &[f64], n: usize, dir: FftDirection) -> [Vec<Complex64>; 2] {
    let mut f = [
        vec![Complex64::new(0.0, 0.0); n * n],
        vec![Complex64::new(0.0, 0.0); n * n],
    ];
    for i in 0..n * n {
        f[0][i].re = u[2 * i];
        f[1][i].re = u[2 * i + 1];
    }
    for c in &mut f {
        crate::fft::fft2(c, n, n, dir);
    }
    f
}

/// 32-point Gauss–Legendre nodes and weights on [−1, 1] (Newton on P₃₂).
fn gauss_legendre_32() -> ([f64; 32], [f64; 32]) {
    let n = 32;
    let (mut x, mut w) = ([0.0; 32], [0.0; 32]);
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Bath;
    use crate::lattice::{Lattice, Springs};

    fn modal(gamma: f64) -> Modal {
        let lattice = Lattice {
            size: 4,
            spacing: 1.0,
            mass: 1.3,
            boundary: Boundary::Periodic,
            springs: Springs {
                k1: 20.0,
                k2: 7.0,
                quartic: 0.0,
            },
        };
        let bath = Bath {
            temperature: 0.02,
            seed: 1,
        };
        Modal::new(&System::new(lattice, gamma, None, Some(bath))).unwrap()
    }

    /// Law: the covariance an interval adds to an OU mode is Σ_∞ − ΦΣ_∞Φᵀ (stationary
    /// mode) or the free Brownian one (ω = 0); both closed forms must equal the
    /// quadrature of its integral where the quadrature is exact (few subintervals).
    #[test]
    fn closed_form_noise_equals_the_quadrature() {
        for (gamma, omega, dt) in [
            (3.0, 5.0, 1.5),
            (0.7, 2.0, 3.0),
            (2.0, 0.0, 2.5),
            (9.0, 0.0, 0.7),
        ] {
            let m = modal(gamma);
            let pieces = (dt * 4.0 * f64::max(omega, gamma)).ceil() as usize;
            let (q, c) = (
                m.noise_quadrature(omega, dt, pieces),
                m.noise_closed(omega, dt),
            );
            let scale = q[0][0].abs().max(q[1][1].abs());
            for (a, b) in q.iter().flatten().zip(c.iter().flatten()) {
                assert!(
                    (a - b).abs() < 1e-12 * scale,
                    "γ {gamma} ω {omega}: {q:?} {c:?}"
                );
            }
        }
    }

    /// An overdamped mode (γΔ = 6e7) takes the closed form and stays finite: its
    /// velocity variance is k_BT/m, its position creeps by 2 k_BT Δ/(mγ) at ω = 0.
    #[test]
    fn strongly_damped_noise_is_finite() {
        let (gamma, dt) = (1e9, 0.0625);
        let m = modal(gamma);
        let kt = 0.02 / 1.3;
        let free = m.noise(0.0, dt);
        assert!((free[1][1] / kt - 1.0).abs() < 1e-12, "{free:?}");
        assert!(
            (free[0][0] / (2.0 * kt * dt / gamma) - 1.0).abs() < 1e-6,
            "{free:?}"
        );
        let bound = m.noise(10.0, dt);
        assert!(bound.iter().flatten().all(|x| x.is_finite()), "{bound:?}");
        assert!((bound[1][1] / kt - 1.0).abs() < 1e-9, "{bound:?}");
    }
}
