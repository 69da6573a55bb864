//! What the state says about itself: energies, momentum, centre of mass, contacts.
//! Sums run in grain-id order, so they do not depend on the memory order.

use super::contact::{dot, History};
use super::Bed;

/// Kinetic energies and momentum of the grains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Totals {
    /// Translational kinetic energy (m g d).
    pub kinetic: f64,
    /// Rotational kinetic energy.
    pub rotational: f64,
    /// Elastic energy in the normal springs (Hooke) of grain pairs.
    pub elastic: f64,
    /// Total momentum.
    pub momentum: [f64; 3],
    /// Centre-of-mass height (d).
    pub com_z: f64,
}

/// The layer's state in a few numbers, per grain: what a convergence study compares
/// (`dem::bulk`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Agitation {
    /// Horizontal kinetic energy per grain, Σ ½ m (v_x² + v_y²) / N (m g d).
    pub horizontal: f64,
    /// Vertical kinetic energy per grain about the centre of mass's vertical motion,
    /// Σ ½ m (v_z − V_z)² / N (m g d): the flight of the layer as a whole left out.
    pub vertical: f64,
    /// Rotational kinetic energy per grain, Σ ½ I ω² / N, I = m d_i²/10 (m g d).
    pub rotational: f64,
    /// The plate's normal spring force over the layer's weight, Σ k_n δ / (Σ m g): about
    /// 1 at rest on the plate, 0 in flight.
    pub plate_load: f64,
    /// The largest grain–grain overlap (d).
    pub max_overlap: f64,
    /// The largest grain–plate overlap (d).
    pub max_plate_overlap: f64,
}

impl Bed {
    /// The layer's agitation now ([`Agitation`]); sums in grain-id order.
    pub fn agitation(&self) -> Agitation {
        let (mut mass, mut pz) = (0.0, 0.0);
        for &i in &self.pos {
            let i = i as usize;
            mass += self.m[i];
            pz += self.m[i] * self.v[i][2];
        }
        let vz = pz / mass.max(f64::MIN_POSITIVE);
        let (mut h, mut v, mut rot) = (0.0, 0.0, 0.0);
        for &i in &self.pos {
            let i = i as usize;
            let (m, u, w, r) = (self.m[i], self.v[i], self.w[i], self.r[i]);
            h += 0.5 * m * (u[0] * u[0] + u[1] * u[1]);
            v += 0.5 * m * (u[2] - vz) * (u[2] - vz);
            rot += 0.5 * 0.4 * m * r * r * dot(w, w);
        }
        let zp = self.plate_z();
        let plate_overlap = self
            .pos
            .iter()
            .map(|&i| self.r[i as usize] - (self.x[i as usize][2] - zp))
            .fold(0.0f64, f64::max);
        let n = self.len().max(1) as f64;
        let weight = (self.params.gravity * mass).max(f64::MIN_POSITIVE);
        Agitation {
            horizontal: h / n,
            vertical: v / n,
            rotational: rot / n,
            plate_load: self.plate_load() / weight,
            max_overlap: self.contacts().map(|c| c.2).fold(0.0, f64::max),
            max_plate_overlap: plate_overlap,
        }
    }

    /// Grain pairs in contact, as grain ids (id i < id j), with their overlaps, in id
    /// order.
    pub(super) fn contacts(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let geo = self.params.geometry();
        self.pos.iter().flat_map(move |&i| {
            let i = i as usize;
            self.pairs.row(i).iter().filter_map(move |&j| {
                let j = j as usize;
                let d = geo.separation(self.x[i], self.x[j]);
                let delta = self.r[i] + self.r[j] - dot(d, d).sqrt();
                (delta > 0.0).then_some((self.id[i] as usize, self.id[j] as usize, delta))
            })
        })
    }

    /// Every listed pair's history with its grain ids (id i < id j), in id order.
    pub fn contact_histories(&self) -> Vec<(u32, u32, History)> {
        self.pos
            .iter()
            .flat_map(|&i| {
                let i = i as usize;
                (self.pairs.start[i]..self.pairs.start[i + 1])
                    .map(move |p| (self.id[i], self.pairs.second_id[p], self.hist[p]))
            })
            .collect()
    }

    /// The histories that are not zero (pairs in contact, or just parted this step), with
    /// their grain ids (id i < id j), in id order: the contact state, whatever pairs the
    /// list holds besides.
    pub fn touching_histories(&self) -> Vec<(u32, u32, History)> {
        let mut h = self.contact_histories();
        h.retain(|c| c.2 != [0.0; 4]);
        h
    }

    /// Grains touching the plate now.
    pub fn plate_contacts(&self) -> usize {
        let zp = self.plate_z();
        self.x
            .iter()
            .zip(&self.r)
            .filter(|(x, &r)| x[2] - zp < r)
            .count()
    }

    /// The plate's normal spring force on the grains, Σ k_n δ over the grains touching it
    /// (Hooke; m g per unit): the layer has left the plate when it falls well below the
    /// layer's weight, whatever single grains still rattle on it.
    pub fn plate_load(&self) -> f64 {
        let zp = self.plate_z();
        self.pos
            .iter()
            .map(|&i| {
                let i = i as usize;
                (self.r[i] - (self.x[i][2] - zp)).max(0.0)
            })
            .map(|d| self.params.plate.kn * d)
            .sum()
    }

    /// Elastic energy of the plate contacts, ½ k_n δ² summed (Hooke).
    pub fn plate_elastic(&self) -> f64 {
        let zp = self.plate_z();
        self.pos
            .iter()
            .map(|&i| {
                let i = i as usize;
                (self.r[i] - (self.x[i][2] - zp)).max(0.0)
            })
            .map(|d| 0.5 * self.params.plate.kn * d * d)
            .sum()
    }

    /// Energies, momentum and centre-of-mass height.
    pub fn totals(&self) -> Totals {
        let mut t = Totals {
            kinetic: 0.0,
            rotational: 0.0,
            elastic: 0.0,
            momentum: [0.0; 3],
            com_z: 0.0,
        };
        let mut mass = 0.0;
        for &i in &self.pos {
            let i = i as usize;
            let (m, v, w, r) = (self.m[i], self.v[i], self.w[i], self.r[i]);
            t.kinetic += 0.5 * m * dot(v, v);
            t.rotational += 0.5 * 0.4 * m * r * r * dot(w, w);
            for (pc, vc) in t.momentum.iter_mut().zip(v) {
                *pc += m * vc;
            }
            t.com_z += m * self.x[i][2];
            mass += m;
        }
        t.com_z /= mass.max(f64::MIN_POSITIVE);
        t.elastic = self
            .contacts()
            .map(|(_, _, delta)| 0.5 * self.params.grain.kn * delta * delta)
            .sum();
        t
    }
}

impl Bed {
    /// The median distance in memory |i − j| between the two grains of a listed pair:
    /// how local the memory order is (small after a sort by cell).
    pub fn pair_memory_distance(&self) -> usize {
        let mut d: Vec<usize> = self
            .pairs
            .first
            .iter()
            .zip(&self.pairs.second)
            .map(|(&i, &j)| (i as usize).abs_diff(j as usize))
            .collect();
        if d.is_empty() {
            return 0;
        }
        let mid = d.len() / 2;
        *d.select_nth_unstable(mid).1
    }
}
