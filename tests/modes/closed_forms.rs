//! Closed forms of the square-lattice dispersion (DESIGN.md), checked against the
//! general 2 x 2 Bloch solution and the finite lattices. Tolerances are a few ulp of
//! the arithmetic involved (1e-14 relative): these are identities, not approximations.
//!
//! - (1,1)_T branch: f = f_BZ |sin(k a/(2√2))|, f_BZ = √(4k1/m)/(2π), k2 drops out;
//! - X = (π/a, 0): f = √((k1+k2)/m)/π and √(k2/m)/π;
//! - M = (π/a, π/a): f = √(k1/m)/π for both branches;
//! - (1,0)_T: ω² = (4 k2/m) sin²(qa/2) = (2 k2/m)(1 − cos qa). (DESIGN.md writes
//!   (4 k2/m)(1 − cos qa); that would give 8 k2/m at X, contradicting the X-point form.)
//! - the 1D (1,1)-row chain: closed-form modes for each boundary equal its dense matrix,
//!   and the periodic chain of n rows has exactly the 2D lattice's (1,1)_T frequencies.

use crate::common;
use common::lattice;
use granlat::dispersion::Dispersion;
use granlat::modes::chain::RowChain;
use granlat::modes::{bloch, path};
use granlat::scene::Boundary;
use std::f64::consts::PI;

const TOL: f64 = 1e-14;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

#[test]
fn branch_11t_is_f_bz_sin_exactly_and_independent_of_k2() {
    for n in [4, 10, 34] {
        for ratio in [0.0, 0.2, 0.37, 3.0] {
            for f_bz in [1.5, 2.0, 2.5] {
                let l = lattice(n, Boundary::Periodic, f_bz, ratio, 0.7);
                assert!(close(l.f_bz_hz(), f_bz, TOL));
                for j in 0..=n / 2 {
                    let k = path::k_11t(j, n, l.spacing);
                    let want = f_bz * (k * l.spacing / (2.0 * 2f64.sqrt())).sin().abs();
                    let got = bloch::branch_11t_hz(&l, k);
                    assert!(
                        close(got, want, TOL) || (want == 0.0 && got == 0.0),
                        "n={n} j={j}: {got} vs {want}"
                    );
                    // The same number is one of the two eigenfrequencies of D(q).
                    let q = k / 2f64.sqrt();
                    let f = bloch::modes_at(&l, [q, q]).frequencies_hz();
                    assert!(
                        f.iter().any(|&x| (x - want).abs() <= 1e-13 * f_bz),
                        "n={n} j={j}: {f:?} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn zone_edge_of_the_11_branch_is_m_and_k_bz() {
    let n = 34;
    let l = lattice(n, Boundary::Periodic, 2.0, 0.37, 1.0);
    let k_edge = path::k_11t(n / 2, n, 1.0);
    assert!(close(k_edge, path::k_bz_11(1.0), TOL));
    assert!(
        close(k_edge / 2f64.sqrt(), PI, TOL),
        "q = k (1,1)/√2 = (π/a, π/a)"
    );
    assert!(close(bloch::branch_11t_hz(&l, k_edge), 2.0, TOL));
}

#[test]
fn x_and_m_points() {
    for ratio in [0.1, 0.37, 1.0] {
        for mass in [0.5, 1.0, 3.0] {
            let l = lattice(8, Boundary::Periodic, 2.2, ratio, mass);
            let (k1, k2, m) = (l.springs.k1, l.springs.k2, l.mass);
            let x = bloch::modes_at(&l, [PI, 0.0]).frequencies_hz();
            assert!(close(x[0], (k2 / m).sqrt() / PI, TOL), "X lower {x:?}");
            assert!(
                close(x[1], ((k1 + k2) / m).sqrt() / PI, TOL),
                "X upper {x:?}"
            );
            let mm = bloch::modes_at(&l, [PI, PI]).frequencies_hz();
            for f in mm {
                assert!(close(f, (k1 / m).sqrt() / PI, TOL), "M {mm:?}");
            }
            let c = Dispersion::compute(&l, 10).unwrap().corner_frequencies_hz();
            assert!(
                close(c.x_lower, x[0], TOL)
                    && close(c.x_upper, x[1], TOL)
                    && close(c.m, mm[0], TOL)
            );
        }
    }
}

#[test]
fn x_and_m_frequencies_are_modes_of_the_even_periodic_lattice() {
    // For even n the points X and M are allowed Bloch vectors of the finite lattice.
    let l = lattice(6, Boundary::Periodic, 2.0, 0.37, 1.0);
    let (k1, k2, m) = (l.springs.k1, l.springs.k2, l.mass);
    let modes = bloch::periodic_frequencies_hz(&l);
    for want in [
        (k2 / m).sqrt() / PI,
        ((k1 + k2) / m).sqrt() / PI,
        (k1 / m).sqrt() / PI,
    ] {
        assert!(
            modes.iter().any(|&f| close(f, want, 1e-13)),
            "{want} not among the modes"
        );
    }
}

#[test]
fn branch_10t_closed_form() {
    let l = lattice(8, Boundary::Periodic, 2.0, 0.37, 1.2);
    for i in 0..=20 {
        let q = PI * i as f64 / 20.0;
        let want_w2 = 4.0 * l.springs.k2 / l.mass * (q / 2.0).sin().powi(2);
        let m = bloch::modes_at(&l, [q, 0.0]);
        // Transverse = polarization ⊥ q = the branch that is not longitudinal
        // (at q = 0 both branches are 0, so either will do).
        let t = 1 - m.longitudinal([q, 0.0]);
        assert!(
            (m.omega_sq[t] - want_w2).abs() <= 1e-13 * (4.0 * l.springs.k1),
            "q={q}"
        );
    }
}

#[test]
fn row_chain_closed_forms_equal_its_dense_matrix() {
    // Dense eigenvalues are backward stable: |δω²| ≲ N ε ω²_BZ, so |δω| ≲ 1e-7 ω_BZ at
    // worst for ω → 0 (√ of rounding); above 1% of ω_BZ the relative error is ≲ 1e-10.
    for boundary in [Boundary::Periodic, Boundary::Fixed, Boundary::Free] {
        for rows in [2, 3, 17, 34] {
            let c = RowChain::from_lattice(rows, 40.0, 1.5, 1.0, boundary);
            let exact = c.omegas();
            let dense = c.omegas_dense().unwrap();
            assert_eq!(exact.len(), rows);
            for (a, b) in exact.iter().zip(&dense) {
                assert!(
                    (a - b).abs() <= 1e-7 * c.omega_bz(),
                    "{boundary} N={rows}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn periodic_chain_is_the_2d_11t_branch() {
    let n = 34;
    let l = lattice(n, Boundary::Periodic, 2.35, 0.37, 1.0);
    let c = RowChain::from_lattice(n, l.springs.k1, l.mass, l.spacing, Boundary::Periodic);
    for j in 0..=n / 2 {
        let k = path::k_11t(j, n, 1.0);
        let f_chain = c.omega(k) / (2.0 * PI);
        let f_2d = bloch::branch_11t_hz(&l, k);
        assert!(
            (f_chain - f_2d).abs() <= 1e-14 * 2.35,
            "j={j}: {f_chain} vs {f_2d}"
        );
    }
}
