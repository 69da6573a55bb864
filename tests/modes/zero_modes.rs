//! Law: the zero modes of a finite lattice are its rigid motions. A free block can
//! translate in x and y and rotate in the plane: exactly 3 zero modes. A periodic
//! lattice (a torus) can translate but not rotate: exactly 2. A block held by a fixed
//! ring has none. (Needs k2 > 0: nearest-neighbour springs alone give no shear rigidity.)
//! Counted as |ω²| ≤ 1e-9 ω²_max (modes::ZERO_TOL); the gap is ≥ 1e-4 here.
//!
//! Also the rigid motions themselves are null vectors of K to rounding: K u = 0 for the
//! uniform translations and, for the free block, the infinitesimal rotation u = ẑ × R.

use crate::common;
use common::lattice;
use granlat::modes::{self, dense, rigid_zero_modes};
use granlat::scene::Boundary;

#[test]
fn zero_mode_counts_per_boundary() {
    for n in [2, 3, 4, 7, 12] {
        for ratio in [0.1, 0.37, 1.0] {
            for (boundary, want) in [
                (Boundary::Free, 3),
                (Boundary::Periodic, 2),
                (Boundary::Fixed, 0),
            ] {
                let l = lattice(n, boundary, 2.0, ratio, 1.0);
                let w = modes::lattice_omega_sq(&l).unwrap();
                assert_eq!(
                    modes::count_zero_modes(&w),
                    want,
                    "{boundary} n={n} ratio={ratio}"
                );
                assert_eq!(rigid_zero_modes(boundary), want);
                // The softest genuine mode is far above the zero threshold.
                let max = w.last().copied().unwrap();
                let soft = w[want];
                assert!(
                    soft > 1e-4 * max,
                    "{boundary} n={n}: gap {soft:e} vs {max:e}"
                );
            }
        }
    }
}

fn apply_k(l: &granlat::lattice::Lattice, u: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; u.len()];
    for (r, c, w) in dense::stiffness_entries(l) {
        out[r] += w * u[c];
    }
    out
}

#[test]
fn rigid_motions_are_null_vectors() {
    let n = 6;
    for boundary in [Boundary::Free, Boundary::Periodic, Boundary::Fixed] {
        let l = lattice(n, boundary, 2.0, 0.37, 1.0);
        let scale = 8.0 * (l.springs.k1 + l.springs.k2);
        let sites = l.sites();
        let tx: Vec<f64> = sites.iter().flat_map(|_| [1.0, 0.0]).collect();
        let ty: Vec<f64> = sites.iter().flat_map(|_| [0.0, 1.0]).collect();
        let c = (n as f64 - 1.0) / 2.0;
        let rot: Vec<f64> = sites.iter().flat_map(|r| [-(r[1] - c), r[0] - c]).collect();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        for (name, u, null) in [
            ("x translation", &tx, boundary != Boundary::Fixed),
            ("y translation", &ty, boundary != Boundary::Fixed),
            ("rotation", &rot, boundary == Boundary::Free),
        ] {
            let ku = norm(&apply_k(&l, u)) / (scale * norm(u));
            if null {
                assert!(ku < 1e-14, "{boundary} {name}: |Ku|/|K||u| = {ku:e}");
            } else {
                assert!(ku > 1e-3, "{boundary} {name} should cost energy: {ku:e}");
            }
        }
    }
}
