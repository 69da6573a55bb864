//! Spring forces of the lattice, in the form the integrators need: a gather over the 8
//! neighbour directions of every site, so each site's force is summed in a fixed order
//! and the result is bit-identical whether sites are processed on one thread or many.
//!
//! Two force laws:
//! - linearized harmonic (`quartic = 0`): the force on i from the bond to j is
//!   `k (e·(u_j − u_i)) e`, e the rest unit vector — valid for small displacements;
//! - full geometric central force (`quartic = β ≠ 0`): with bond vector
//!   `d = R_j − R_i + u_j − u_i`, length L = |d|, stretch s = L − L₀, the bond energy is
//!   `k/2 s² + β k/(4 a²) s⁴` and the force on i is `k s (1 + β s²/a²) d/L` — exact for
//!   large displacements, rotations and shear.
//!
//! The lattice is uniform, so a bond is fully described by its direction (one of 8) and
//! its partner: the tables are 8 partner indices per site plus 8 direction constants
//! (for the linear law the 2 x 2 matrix k e eᵀ). The slow, obviously-correct twins are
//! the stiffness entries of [`crate::modes::dense`] (linear) and a plain loop over
//! [`Lattice::bonds`] (geometric), held equal in the tests.
//!
//! Periodic lattices take the row stencil of [`super::stencil`] instead of the tables,
//! for the forces (no gathers; the geometric law equal to the tables to the last bit, the
//! linear law within rounding) and for the potential energy (within rounding); [`Kernel`]
//! selects either.
//!
//! Forces are in units of m a s⁻²; energies in m a² s⁻² (with the lattice's own m, a).

pub use super::stencil::Direction;
use super::stencil::{self, Law, Scale};
use crate::lattice::Boundary;
use crate::lattice::{Lattice, Partner, HALF_BONDS};
use rayon::prelude::*;

/// Sites per parallel work item.
const CHUNK: usize = 4096;

/// Fewest sites for which the forces are split over threads. Handing work to rayon's
/// pool and waking its threads costs tens of µs: at n = 64 (4 096 sites) the split
/// stencil took about 100 µs against 17 µs on one thread. The threshold, n = 256, is
/// provisional; `bench tradeoff`'s size table (n = 34, 128, 512, one thread against all)
/// measures where threads pay.
const PARALLEL_SITES: usize = 1 << 16;

thread_local! {
    /// The ghost-ring grid of the stencil (one per calling thread, kept
    /// between calls so that evaluations allocate nothing).
    static PADDED: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
}

/// Partner value: no bond in this direction (free boundary).
pub const NONE: u32 = u32::MAX;
/// Partner value: the bond goes to a fixed-ring site held at rest.
pub const ANCHOR: u32 = u32::MAX - 1;

/// The force model of one lattice.
#[derive(Debug, Clone)]
pub struct ForceModel {
    /// The 8 directions: the 4 half-bonds of [`HALF_BONDS`], then their reverses.
    pub directions: [Direction; 8],
    /// Partner of every site in every direction (site index, [`ANCHOR`] or [`NONE`]).
    pub partners: Vec<[u32; 8]>,
    /// β of the quartic term; 0 selects the linearized harmonic law.
    pub quartic: f64,
    /// Lattice constant a (the quartic term's length scale).
    pub spacing: f64,
    /// Side n of a periodic lattice (the stencil applies); None for fixed and free.
    periodic_side: Option<usize>,
    /// The force law's per-direction constants, for the stencil.
    law: Law,
}

/// Which kernel evaluates the forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// The fastest one that applies: the row stencil on the widest vector unit for
    /// periodic lattices, the table gather otherwise.
    Auto,
    /// The 8-partner table gather (every boundary).
    Gather,
    /// The row stencil compiled for the baseline instruction set (periodic only;
    /// falls back to the gather otherwise).
    StencilBaseline,
}

impl ForceModel {
    /// Build the force model of `lattice` (at most 2³² − 2 sites).
    pub fn new(lattice: &Lattice) -> ForceModel {
        let a = lattice.spacing;
        let directions: [Direction; 8] = std::array::from_fn(|d| {
            let (v, kind) = HALF_BONDS[d % 4];
            let s = if d < 4 { 1.0 } else { -1.0 };
            let rest = [s * v[0] as f64 * a, s * v[1] as f64 * a];
            let rest_len = rest[0].hypot(rest[1]);
            let e = [rest[0] / rest_len, rest[1] / rest_len];
            let k = lattice.springs.of(kind);
            Direction {
                rest,
                rest_len,
                k,
                stiffness: [k * e[0] * e[0], k * e[0] * e[1], k * e[1] * e[1]],
                half: d < 4,
            }
        });
        let mut partners = vec![[NONE; 8]; lattice.sites_count()];
        let dir_of = |rest: [f64; 2]| {
            directions
                .iter()
                .position(|d| (d.rest[0] - rest[0]).abs() + (d.rest[1] - rest[1]).abs() < 1e-9 * a)
        };
        for b in lattice.bonds() {
            // Every bond's rest vector is one of the 8 directions by construction.
            let d = dir_of(b.rest).expect("bond along a lattice direction");
            match b.partner {
                Partner::Site(j) => {
                    partners[b.i][d] = j as u32;
                    partners[j][(d + 4) % 8] = b.i as u32;
                }
                Partner::Anchor => partners[b.i][d] = ANCHOR,
            }
        }
        let quartic = lattice.springs.quartic;
        ForceModel {
            law: Law::new(&directions, quartic / (a * a)),
            directions,
            partners,
            quartic,
            spacing: a,
            periodic_side: (lattice.boundary == Boundary::Periodic).then_some(lattice.size),
        }
    }

    /// Number of sites.
    pub fn sites(&self) -> usize {
        self.partners.len()
    }

    /// Whether the force law is the linearized harmonic one.
    pub fn is_linear(&self) -> bool {
        self.quartic == 0.0
    }

    /// Spring forces `out = scale · F(u)` for displacements `u` (both interleaved,
    /// length 2N). `scale` is the parametric factor 1 + h cos(Ωt + φ), divided by m when
    /// the caller wants accelerations.
    pub fn forces(&self, u: &[f64], scale: f64, out: &mut [f64]) {
        self.forces_with(Kernel::Auto, u, scale, out)
    }

    /// [`ForceModel::forces`] with a chosen kernel (all give the same bits).
    pub fn forces_with(&self, kernel: Kernel, u: &[f64], scale: f64, out: &mut [f64]) {
        let scale = Scale {
            factor: scale,
            diag: 0.0,
        };
        self.forces_scaled(kernel, u, scale, out)
    }

    /// `out = factor · F(u) + diag · u`: the forces with a restoring term of every
    /// component, added in the stencil's own pass (periodic lattices) or after the
    /// gather. With diag = 0 the same bits as [`ForceModel::forces`].
    pub fn forces_affine(&self, u: &[f64], factor: f64, diag: f64, out: &mut [f64]) {
        self.forces_scaled(Kernel::Auto, u, Scale { factor, diag }, out)
    }

    fn forces_scaled(&self, kernel: Kernel, u: &[f64], scale: Scale, out: &mut [f64]) {
        assert_eq!(u.len(), 2 * self.sites(), "displacement length");
        assert_eq!(out.len(), u.len(), "force length");
        if let (Some(n), false) = (self.periodic_side, kernel == Kernel::Gather) {
            let baseline = kernel == Kernel::StencilBaseline;
            let (u2, _) = u.as_chunks::<2>();
            let (out2, _) = out.as_chunks_mut::<2>();
            // Scratch is taken out of the thread's slot while in use, so a call that
            // rayon nests on this thread (work stealing) finds it empty, not borrowed.
            let mut pad = PADDED.take();
            pad.resize(2 * (n + 2) * (n + 2), 0.0);
            stencil::pad(&self.law, n, u2, &mut pad);
            // Whole rows per work item, about CHUNK sites each.
            let rows_per = CHUNK.div_ceil(n).max(1);
            let block = |c: usize, o: &mut [[f64; 2]]| {
                stencil::rows(&self.law, n, &pad, scale, c * rows_per, o, baseline)
            };
            if self.sites() >= PARALLEL_SITES {
                out2.par_chunks_mut(rows_per * n)
                    .enumerate()
                    .for_each(|(c, o)| block(c, o));
            } else {
                block(0, out2);
            }
            PADDED.set(pad);
            return;
        }
        let run = |first: usize, block: &mut [f64]| {
            if self.is_linear() {
                self.linear_range(u, scale.factor, first, block)
            } else {
                self.geometric_range(u, scale.factor, first, block)
            }
            if scale.diag != 0.0 {
                for (o, ui) in block.iter_mut().zip(&u[2 * first..]) {
                    *o += scale.diag * ui;
                }
            }
        };
        if self.sites() >= PARALLEL_SITES {
            out.par_chunks_mut(2 * CHUNK)
                .enumerate()
                .for_each(|(c, block)| run(c * CHUNK, block));
        } else {
            run(0, out);
        }
    }

    /// Linear forces on sites `first..first + out.len()/2`.
    fn linear_range(&self, u: &[f64], scale: f64, first: usize, out: &mut [f64]) {
        let (u2, _) = u.as_chunks::<2>();
        let (out2, _) = out.as_chunks_mut::<2>();
        let k = self.directions.map(|d| d.stiffness);
        for (f, (ps, ui)) in out2
            .iter_mut()
            .zip(self.partners[first..].iter().zip(&u2[first..]))
        {
            let (mut fx, mut fy) = (0.0, 0.0);
            for (c, &j) in k.iter().zip(ps) {
                let uj = match j {
                    NONE => continue,
                    ANCHOR => [0.0, 0.0],
                    j => u2[j as usize],
                };
                let (dux, duy) = (uj[0] - ui[0], uj[1] - ui[1]);
                fx += c[0] * dux + c[1] * duy;
                fy += c[1] * dux + c[2] * duy;
            }
            *f = [scale * fx, scale * fy];
        }
    }

    /// Geometric (quartic) forces on sites `first..first + out.len()/2`.
    fn geometric_range(&self, u: &[f64], scale: f64, first: usize, out: &mut [f64]) {
        let beta_a2 = self.quartic / (self.spacing * self.spacing);
        for (s, f) in out.chunks_exact_mut(2).enumerate() {
            let i = first + s;
            let (ux, uy) = (u[2 * i], u[2 * i + 1]);
            let (mut fx, mut fy) = (0.0, 0.0);
            for (d, &j) in self.directions.iter().zip(&self.partners[i]) {
                let (vx, vy) = match j {
                    NONE => continue,
                    ANCHOR => (0.0, 0.0),
                    j => (u[2 * j as usize], u[2 * j as usize + 1]),
                };
                let (dx, dy) = (d.rest[0] + vx - ux, d.rest[1] + vy - uy);
                let len = (dx * dx + dy * dy).sqrt();
                let stretch = len - d.rest_len;
                let g = d.k * stretch * (1.0 + beta_a2 * stretch * stretch) / len;
                fx += g * dx;
                fy += g * dy;
            }
            f[0] = scale * fx;
            f[1] = scale * fy;
        }
    }

    /// Potential energy `scale · V(u)`, every spring once, in m a² s⁻² units of the
    /// lattice (V = k/2 s² + β k/(4 a²) s⁴, s the stretch; linearized s = e·Δu).
    pub fn potential_energy(&self, u: &[f64], scale: f64) -> f64 {
        self.potential_energy_with(Kernel::Auto, u, scale)
    }

    /// [`ForceModel::potential_energy`] with a chosen kernel: a periodic lattice's row
    /// stencil ([`super::stencil`]; its terms summed in another order, equal within
    /// rounding) or the gather over the partner tables (every boundary).
    pub fn potential_energy_with(&self, kernel: Kernel, u: &[f64], scale: f64) -> f64 {
        assert_eq!(u.len(), 2 * self.sites(), "displacement length");
        if let (Some(n), false) = (self.periodic_side, kernel == Kernel::Gather) {
            let (u2, _) = u.as_chunks::<2>();
            let mut pad = PADDED.take();
            pad.resize(2 * (n + 2) * (n + 2), 0.0);
            stencil::split_padded(n, u2, &mut pad);
            let beta_a2 = self.quartic / (self.spacing * self.spacing);
            let baseline = kernel == Kernel::StencilBaseline;
            let v = stencil::energy(&self.directions, beta_a2, n, &pad, baseline);
            PADDED.set(pad);
            return scale * v;
        }
        let beta_a2 = self.quartic / (self.spacing * self.spacing);
        let mut v = 0.0;
        for (i, ps) in self.partners.iter().enumerate() {
            for (d, &j) in self.directions.iter().zip(ps) {
                let (vx, vy) = match j {
                    NONE => continue,
                    ANCHOR => (0.0, 0.0),
                    _ if !d.half => continue,
                    j => (u[2 * j as usize], u[2 * j as usize + 1]),
                };
                let (dux, duy) = (vx - u[2 * i], vy - u[2 * i + 1]);
                v += if beta_a2 == 0.0 {
                    stencil::bond_energy::<true>(d, 0.0, dux, duy)
                } else {
                    stencil::bond_energy::<false>(d, beta_a2, dux, duy)
                };
            }
        }
        scale * v
    }
}
