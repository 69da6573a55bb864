//! Spring forces of the lattice, in the form the integrators need: a gather over the
//! (at most 8) neighbours of every site, so each site's force is summed in a fixed
//! order and the result is bit-identical whether sites are processed on one thread or
//! many.
//!
//! Two force laws:
//! - linearized harmonic (`quartic = 0`): the force on i from the bond to j is
//!   `k (e·(u_j − u_i)) e`, e the rest unit vector — valid for small displacements;
//! - full geometric central force (`quartic = β ≠ 0`): with bond vector
//!   `d = R_j − R_i + u_j − u_i`, length L = |d|, stretch s = L − L₀, the bond energy is
//!   `k/2 s² + β k/(4 a²) s⁴` and the force on i is `k s (1 + β s²/a²) d/L` — exact for
//!   large displacements, rotations and shear.
//!
//! Forces are in units of m a s⁻²; energies in m a² s⁻² (with the lattice's own m, a).

use crate::lattice::{Lattice, Partner, HALF_BONDS};
use crate::scene::Boundary;
use rayon::prelude::*;

/// Sites per parallel work item; below 4 chunks' worth everything runs on one thread.
const CHUNK: usize = 1024;

/// One neighbour of a site.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Index of the neighbouring site, or [`ANCHOR`] for a site of the fixed ring.
    pub partner: usize,
    /// Rest vector R_j − R_i (length units).
    pub rest: [f64; 2],
    /// Rest unit vector e.
    pub unit: [f64; 2],
    /// Rest length L₀.
    pub rest_len: f64,
    /// Spring constant k.
    pub k: f64,
}

/// Partner value of a neighbour that is a fixed-ring anchor (held at rest).
pub const ANCHOR: usize = usize::MAX;

/// The force model of one lattice: neighbour tables and the force law.
#[derive(Debug, Clone)]
pub struct ForceModel {
    /// Neighbours of every site (up to 8: 4 nearest, 4 next-nearest).
    pub neighbors: Vec<Vec<Neighbor>>,
    /// Every spring once (for energies): (site, neighbour).
    pub bonds: Vec<(usize, Neighbor)>,
    /// β of the quartic term; 0 selects the linearized harmonic law.
    pub quartic: f64,
    /// Lattice constant a (the quartic term's length scale).
    pub spacing: f64,
}

impl ForceModel {
    /// Build the force model of `lattice`.
    pub fn new(lattice: &Lattice) -> ForceModel {
        let n_sites = lattice.sites_count();
        let mut neighbors = vec![Vec::with_capacity(8); n_sites];
        let mut bonds = Vec::with_capacity(4 * n_sites);
        let make = |partner: usize, rest: [f64; 2], k: f64| {
            let len = rest[0].hypot(rest[1]);
            Neighbor {
                partner,
                rest,
                unit: [rest[0] / len, rest[1] / len],
                rest_len: len,
                k,
            }
        };
        for b in lattice.bonds() {
            let k = lattice.springs.of(b.kind);
            let (partner, reverse) = match b.partner {
                Partner::Site(j) => (j, Some(j)),
                Partner::Anchor => (ANCHOR, None),
            };
            let nb = make(partner, b.rest, k);
            neighbors[b.i].push(nb);
            bonds.push((b.i, nb));
            if let Some(j) = reverse {
                neighbors[j].push(make(b.i, [-b.rest[0], -b.rest[1]], k));
            }
        }
        // A fixed order per site (by direction), independent of bond enumeration.
        for list in &mut neighbors {
            list.sort_by(|a, b| direction_key(a.rest).total_cmp(&direction_key(b.rest)));
        }
        debug_assert!(
            lattice.boundary != Boundary::Periodic
                || neighbors.iter().all(|l| l.len() == 2 * HALF_BONDS.len())
        );
        ForceModel {
            neighbors,
            bonds,
            quartic: lattice.springs.quartic,
            spacing: lattice.spacing,
        }
    }

    /// Number of sites.
    pub fn sites(&self) -> usize {
        self.neighbors.len()
    }

    /// Whether the force law is the linearized harmonic one.
    pub fn is_linear(&self) -> bool {
        self.quartic == 0.0
    }

    /// Spring forces `out = scale · F(u)` for displacements `u` (both interleaved,
    /// length 2N). `scale` is the parametric factor 1 + h cos(Ωt + φ) divided by m when
    /// the caller wants accelerations.
    pub fn forces(&self, u: &[f64], scale: f64, out: &mut [f64]) {
        assert_eq!(u.len(), 2 * self.sites(), "displacement length");
        assert_eq!(out.len(), u.len(), "force length");
        let chunks = out.len() / (2 * CHUNK);
        if chunks >= 4 {
            out.par_chunks_mut(2 * CHUNK)
                .enumerate()
                .for_each(|(c, block)| self.forces_range(u, scale, c * CHUNK, block));
        } else {
            self.forces_range(u, scale, 0, out);
        }
    }

    /// Forces on sites `first..first + out.len()/2`.
    fn forces_range(&self, u: &[f64], scale: f64, first: usize, out: &mut [f64]) {
        let beta_a2 = self.quartic / (self.spacing * self.spacing);
        for (s, f) in out.chunks_exact_mut(2).enumerate() {
            let i = first + s;
            let (ux, uy) = (u[2 * i], u[2 * i + 1]);
            let (mut fx, mut fy) = (0.0, 0.0);
            for nb in &self.neighbors[i] {
                let (vx, vy) = if nb.partner == ANCHOR {
                    (0.0, 0.0)
                } else {
                    (u[2 * nb.partner], u[2 * nb.partner + 1])
                };
                let (dux, duy) = (vx - ux, vy - uy);
                if beta_a2 == 0.0 {
                    let t = nb.k * (nb.unit[0] * dux + nb.unit[1] * duy);
                    fx += t * nb.unit[0];
                    fy += t * nb.unit[1];
                } else {
                    let (dx, dy) = (nb.rest[0] + dux, nb.rest[1] + duy);
                    let len = (dx * dx + dy * dy).sqrt();
                    let stretch = len - nb.rest_len;
                    let g = nb.k * stretch * (1.0 + beta_a2 * stretch * stretch) / len;
                    fx += g * dx;
                    fy += g * dy;
                }
            }
            f[0] = scale * fx;
            f[1] = scale * fy;
        }
    }

    /// Potential energy `scale · V(u)` summed over every spring once, in m a² s⁻² units
    /// of the lattice (V = k/2 s² + β k/(4 a²) s⁴, s the stretch; linearized s = e·Δu).
    pub fn potential_energy(&self, u: &[f64], scale: f64) -> f64 {
        let beta_a2 = self.quartic / (self.spacing * self.spacing);
        let mut v = 0.0;
        for (i, nb) in &self.bonds {
            let (vx, vy) = if nb.partner == ANCHOR {
                (0.0, 0.0)
            } else {
                (u[2 * nb.partner], u[2 * nb.partner + 1])
            };
            let (dux, duy) = (vx - u[2 * i], vy - u[2 * i + 1]);
            let s = if beta_a2 == 0.0 {
                nb.unit[0] * dux + nb.unit[1] * duy
            } else {
                ((nb.rest[0] + dux).powi(2) + (nb.rest[1] + duy).powi(2)).sqrt() - nb.rest_len
            };
            v += nb.k * s * s * (0.5 + 0.25 * beta_a2 * s * s);
        }
        scale * v
    }
}

/// Sort key of a rest vector: its angle.
fn direction_key(r: [f64; 2]) -> f64 {
    r[1].atan2(r[0])
}
