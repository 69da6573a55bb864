//! The force kernel (8-direction gather tables) against its slow, obviously-correct
//! twins, and against the energy it derives from:
//! - linear law: F = −K u with K assembled entry by entry from the bonds (modes::dense);
//! - geometric law: a plain scatter loop over Lattice::bonds() with the textbook central
//!   force k s (1 + β s²/a²) d/L;
//! - both: F = −∇V, checked by central differences (error O(ε²) ≈ 1e-10 relative at
//!   ε = 1e-5 a, plus rounding ≈ 1e-16 V/ε; tolerance 1e-7);
//! - the geometric law tends to the linear one as u → 0 (difference O(|u|²));
//! - the periodic row stencil (baseline and wide-vector builds, one thread or many):
//!   the wide build equal to the baseline to the last bit; the geometric law equal to
//!   the table gather to the last bit, the linear law (which sums each bond line's
//!   second difference once) within the rounding of the two orderings.

use crate::common;
use common::{lattice, random_field};
use granlat::dynamics::forces::{ForceModel, Kernel};
use granlat::lattice::{Lattice, Partner};
use granlat::modes::dense::stiffness_entries;
use granlat::scene::Boundary;

fn lattices() -> Vec<Lattice> {
    let mut out = Vec::new();
    for boundary in [Boundary::Periodic, Boundary::Fixed, Boundary::Free] {
        for n in [2, 3, 5] {
            let mut l = lattice(n, boundary, 1.7, 0.37, 1.0);
            l.spacing = 1.3;
            out.push(l);
        }
    }
    out
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn linear_forces_equal_minus_k_u() {
    for l in lattices() {
        let f = ForceModel::new(&l);
        let u = random_field(l.dof(), 0.1, l.size as u64);
        let mut got = vec![0.0; u.len()];
        f.forces(&u, 1.0, &mut got);
        let mut want = vec![0.0; u.len()];
        for (r, c, w) in stiffness_entries(&l) {
            want[r] -= w * u[c];
        }
        assert!(max_rel(&got, &want) < 1e-13, "{} n={}", l.boundary, l.size);
    }
}

/// The twin: scatter over every bond with the textbook geometric force.
fn geometric_twin(l: &Lattice, u: &[f64]) -> Vec<f64> {
    let beta = l.springs.quartic / (l.spacing * l.spacing);
    let mut out = vec![0.0; u.len()];
    for b in l.bonds() {
        let k = l.springs.of(b.kind);
        let uj = match b.partner {
            Partner::Site(j) => [u[2 * j], u[2 * j + 1]],
            Partner::Anchor => [0.0, 0.0],
        };
        let d = [
            b.rest[0] + uj[0] - u[2 * b.i],
            b.rest[1] + uj[1] - u[2 * b.i + 1],
        ];
        let len = d[0].hypot(d[1]);
        let s = len - b.rest[0].hypot(b.rest[1]);
        let g = k * s * (1.0 + beta * s * s) / len;
        out[2 * b.i] += g * d[0];
        out[2 * b.i + 1] += g * d[1];
        if let Partner::Site(j) = b.partner {
            out[2 * j] -= g * d[0];
            out[2 * j + 1] -= g * d[1];
        }
    }
    out
}

#[test]
fn geometric_forces_equal_the_bond_loop() {
    for mut l in lattices() {
        l.springs.quartic = 3.0;
        let f = ForceModel::new(&l);
        let u = random_field(l.dof(), 0.4, 7 + l.size as u64);
        let mut got = vec![0.0; u.len()];
        f.forces(&u, 1.0, &mut got);
        assert!(
            max_rel(&got, &geometric_twin(&l, &u)) < 1e-13,
            "{} n={}",
            l.boundary,
            l.size
        );
    }
}

#[test]
fn forces_are_minus_the_energy_gradient() {
    for quartic in [0.0, 3.0] {
        for mut l in lattices() {
            l.springs.quartic = quartic;
            let f = ForceModel::new(&l);
            let u = random_field(l.dof(), 0.3, 11 + l.size as u64);
            let mut got = vec![0.0; u.len()];
            f.forces(&u, 1.0, &mut got);
            let eps = 1e-5;
            let grad: Vec<f64> = (0..u.len())
                .map(|p| {
                    let (mut a, mut b) = (u.clone(), u.clone());
                    a[p] += eps;
                    b[p] -= eps;
                    -(f.potential_energy(&a, 1.0) - f.potential_energy(&b, 1.0)) / (2.0 * eps)
                })
                .collect();
            assert!(
                max_rel(&got, &grad) < 1e-7,
                "β={quartic} {} n={}: {}",
                l.boundary,
                l.size,
                max_rel(&got, &grad)
            );
        }
    }
}

#[test]
fn geometric_law_tends_to_the_linear_one() {
    let l = lattice(5, Boundary::Free, 2.0, 0.37, 1.0);
    let mut g = l.clone();
    g.springs.quartic = 1e-12; // geometric law, negligible quartic term
    let (fl, fg) = (ForceModel::new(&l), ForceModel::new(&g));
    let mut prev = f64::INFINITY;
    for amp in [1e-2, 1e-3, 1e-4] {
        let u = random_field(l.dof(), amp, 5);
        let (mut a, mut b) = (vec![0.0; u.len()], vec![0.0; u.len()]);
        fl.forces(&u, 1.0, &mut a);
        fg.forces(&u, 1.0, &mut b);
        let rel = max_rel(&b, &a);
        // Second-order geometric terms: relative difference ∝ |u|/a.
        assert!(rel < 5.0 * amp, "amp {amp}: {rel}");
        assert!(rel < prev / 5.0, "shrinks with the amplitude");
        prev = rel;
    }
}

#[test]
fn periodic_stencil_equals_the_gather() {
    // Sizes below 3 (a row's neighbours are all ghosts of itself), small, the 34 of the
    // benches, and one large enough (256² = 2¹⁶ sites) for the row blocks to run on
    // several threads.
    for n in [1, 2, 3, 4, 5, 7, 34, 256] {
        for quartic in [0.0, 3.0] {
            let mut l = lattice(n, Boundary::Periodic, 1.7, 0.37, 1.0);
            l.spacing = 1.3;
            l.springs.quartic = quartic;
            let f = ForceModel::new(&l);
            let u = random_field(l.dof(), 0.4, 3 + n as u64);
            let run = |kernel| {
                let mut out = vec![0.0; u.len()];
                f.forces_with(kernel, &u, 0.83, &mut out);
                out.iter().map(|x| x.to_bits()).collect::<Vec<u64>>()
            };
            let gather = run(Kernel::Gather);
            let baseline = run(Kernel::StencilBaseline);
            assert_eq!(
                run(Kernel::Auto),
                baseline,
                "n = {n}, β = {quartic}: wide build"
            );
            if quartic > 0.0 {
                assert_eq!(baseline, gather, "n = {n}, β = {quartic}: stencil");
            } else {
                // The linear stencil sums each bond line's second difference (u₊ + u₋ −
                // 2u) once: the gather's terms in another order. Each force is a sum
                // of 16 terms of size ≤ t = k_max·2|u|_max·scale (|u| ≤ 0.2 here), and
                // a recursive sum of m terms errs by at most (m − 1)ε Σ|terms| ≤
                // 16·16 ε t, for either ordering.
                let t = l.springs.k1.max(l.springs.k2) * 2.0 * 0.2 * 0.83;
                let bound = 2.0 * 16.0 * 16.0 * f64::EPSILON * t;
                let worst = baseline
                    .iter()
                    .zip(&gather)
                    .map(|(a, b)| (f64::from_bits(*a) - f64::from_bits(*b)).abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst <= bound,
                    "n = {n}: stencil vs gather {worst:e} > {bound:e}"
                );
            }
        }
    }
}

/// Law: the potential energy is one sum over the bonds whatever its order. The periodic
/// stencil adds the gather's terms (each ≥ 0: k s² (½ + ¼ β s²/a²) with k, β ≥ 0) in
/// another order; a recursive sum of m non-negative terms errs by at most (m − 1)ε of
/// their sum, so the two differ by at most 2 · 4N ε V for the 4N bonds of N sites. The
/// wide build computes the portable one's bits. (n = 1: every bond ties a site to
/// itself, V = 0.)
#[test]
fn periodic_energy_stencil_equals_the_gather() {
    for n in [1, 2, 3, 4, 5, 7, 34, 64] {
        for quartic in [0.0, 3.0] {
            let mut l = lattice(n, Boundary::Periodic, 1.7, 0.37, 1.0);
            l.spacing = 1.3;
            l.springs.quartic = quartic;
            let f = ForceModel::new(&l);
            for rms in [0.01, 0.4, 30.0] {
                let u = random_field(l.dof(), rms, 5 + n as u64);
                let gather = f.potential_energy_with(Kernel::Gather, &u, 0.83);
                let baseline = f.potential_energy_with(Kernel::StencilBaseline, &u, 0.83);
                assert_eq!(
                    f.potential_energy(&u, 0.83).to_bits(),
                    baseline.to_bits(),
                    "n = {n}, β = {quartic}: wide build"
                );
                let bound = 2.0 * 4.0 * (n * n) as f64 * f64::EPSILON * gather;
                assert!(
                    (n == 1 || gather > 0.0) && (baseline - gather).abs() <= bound,
                    "n = {n}, β = {quartic}, rms {rms}: {baseline:e} against {gather:e} (bound {bound:e})"
                );
            }
        }
    }
}

/// Law: the affine forces factor · F(u) + diag · u of the Nyström form's transformed
/// system, summed in the stencil's own pass, are the forces and then the restoring term
/// (one product and one sum per component, in that order, so equal to the bit), on
/// every boundary and law; and diag = 0 gives the bits of the plain forces.
#[test]
fn affine_forces_are_the_forces_plus_the_restoring_term() {
    for mut l in lattices() {
        for beta in [0.0, 20.0] {
            l.springs.quartic = beta;
            let f = ForceModel::new(&l);
            let u = random_field(l.dof(), 0.1, 7);
            let (factor, diag) = (0.73, 0.0419);
            let mut plain = vec![0.0; u.len()];
            f.forces(&u, factor, &mut plain);
            let mut affine = vec![0.0; u.len()];
            f.forces_affine(&u, factor, diag, &mut affine);
            let twin: Vec<f64> = plain.iter().zip(&u).map(|(p, x)| p + diag * x).collect();
            assert_eq!(affine, twin, "{:?} β {beta}", l.boundary);
            f.forces_affine(&u, factor, 0.0, &mut affine);
            assert_eq!(affine, plain, "{:?} β {beta}, diag = 0", l.boundary);
        }
    }
}
