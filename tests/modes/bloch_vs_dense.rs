//! Law: the analytic Bloch solution of a periodic lattice and the dense dynamical
//! matrix of the same finite lattice are the same linear problem, so their 2 n²
//! eigenfrequencies coincide. Tolerance 1e-9 relative: the dense eigensolver is
//! backward stable, |δω²| ≲ 2n²·ε·ω²_max ≈ 1e-12 ω²_max, and the softest nonzero mode
//! here has ω² ≳ 1e-3 ω²_max, so the relative error is ≲ 1e-9.
//! Zero modes (ω² = 0 exactly from Bloch at q = 0) are compared in ω², |ω²_dense| ≤ 1e-11 ω²_max.
//!
//! Also: the mirror-block fast path equals the unreduced dense path for every boundary
//! (same tolerance), and its eigenvectors solve D v = ω² v and are orthonormal.

use crate::common;
use common::lattice;
use faer::Par;
use granlat::modes::{bloch, dense, symmetry};
use granlat::scene::Boundary;

fn assert_same_spectrum(reference: &[f64], other: &[f64], what: &str) {
    assert_eq!(reference.len(), other.len(), "{what}: mode count");
    let max = reference.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    for (i, (&a, &b)) in reference.iter().zip(other).enumerate() {
        if a <= 1e-12 * max {
            assert!(
                b.abs() <= 1e-11 * max,
                "{what}: zero mode {i}: ω² = {b:e} (max {max:e})"
            );
        } else {
            let (fa, fb) = (a.sqrt(), b.max(0.0).sqrt());
            let rel = (fa - fb).abs() / fa;
            assert!(rel <= 1e-9, "{what}: mode {i}: f {fa} vs {fb}, rel {rel:e}");
        }
    }
}

#[test]
fn bloch_equals_dense_periodic_for_several_sizes_and_ratios() {
    for n in [2, 3, 4, 5, 8, 11] {
        for ratio in [0.05, 0.37, 1.0, 2.5] {
            let l = lattice(n, Boundary::Periodic, 2.0, ratio, 1.3);
            let mut b = bloch::periodic_omega_sq(&l);
            b.sort_by(f64::total_cmp);
            let (d, _) = dense::unreduced_modes(&l, false, Par::Seq).unwrap();
            assert_same_spectrum(&b, &d, &format!("n={n} ratio={ratio} unreduced"));
            let (r, _) = symmetry::reduced_modes(&l, false).unwrap();
            assert_same_spectrum(&b, &r, &format!("n={n} ratio={ratio} mirror blocks"));
        }
    }
}

#[test]
fn mirror_blocks_equal_unreduced_for_every_boundary() {
    for boundary in [Boundary::Fixed, Boundary::Free, Boundary::Periodic] {
        for n in [2, 3, 6, 9] {
            let l = lattice(n, boundary, 1.7, 0.37, 0.8);
            let (full, _) = dense::unreduced_modes(&l, false, Par::Seq).unwrap();
            let (fast, _) = symmetry::reduced_modes(&l, false).unwrap();
            assert_same_spectrum(&full, &fast, &format!("{boundary} n={n}"));
        }
    }
}

#[test]
fn sector_bases_partition_the_degrees_of_freedom() {
    for n in [2, 3, 4, 7] {
        let mut seen = vec![0usize; 2 * n * n];
        let mut total = 0;
        for s in symmetry::SECTORS {
            let b = symmetry::sector_basis(n, s);
            total += b.dim;
            // Each basis vector has unit norm.
            let mut norm = vec![0.0; b.dim];
            for (p, m) in b.member.iter().enumerate() {
                if let Some((a, c)) = m {
                    norm[*a] += c * c;
                    seen[p] += 1;
                }
            }
            assert!(
                norm.iter().all(|x| (x - 1.0).abs() < 1e-14),
                "n={n} sector {s:?}"
            );
        }
        assert_eq!(total, 2 * n * n, "n={n}: sector dimensions add up to 2n²");
        // Every degree of freedom appears in as many sectors as its orbit allows (≥ 1).
        assert!(seen.iter().all(|&c| c >= 1), "n={n}");
    }
}

#[test]
fn mirror_block_eigenvectors_solve_the_full_problem() {
    // Residual ‖D v − ω² v‖ ≤ 1e-12 ω²_max and orthonormality ‖VᵀV − I‖_max ≤ 1e-12:
    // both hold to a few hundred ε for a backward-stable solver at this size.
    for boundary in [Boundary::Fixed, Boundary::Free] {
        let l = lattice(5, boundary, 2.0, 0.37, 1.0);
        let d = dense::dynamical_matrix(&l);
        let (w, v) = symmetry::reduced_modes(&l, true).unwrap();
        let v = v.unwrap();
        let dof = l.dof();
        let max = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in 0..dof {
            for r in 0..dof {
                let dv: f64 = (0..dof).map(|c| d[(r, c)] * v[(c, k)]).sum();
                assert!(
                    (dv - w[k] * v[(r, k)]).abs() <= 1e-12 * max,
                    "{boundary} mode {k}"
                );
            }
            for j in 0..dof {
                let dot: f64 = (0..dof).map(|r| v[(r, k)] * v[(r, j)]).sum();
                let want = if j == k { 1.0 } else { 0.0 };
                assert!(
                    (dot - want).abs() <= 1e-12,
                    "{boundary} ⟨v{k}, v{j}⟩ = {dot}"
                );
            }
        }
    }
}
