//! Law: without next-nearest springs the (1,0)_T branch ω² = (4 k2/m) sin²(qa/2) is
//! identically zero — the central-force square lattice has no shear rigidity. k2 → 0 is
//! reported as a warning; the modes are still computed (finite, non-negative) and the
//! command still succeeds.

use crate::common;
use common::{granlat, lattice, GOOD_SCENE};
use granlat::dispersion::Dispersion;
use granlat::modes::{self, bloch};
use granlat::scene::Boundary;

#[test]
fn k2_zero_gives_soft_10t_branch_and_a_warning() {
    for boundary in [Boundary::Periodic, Boundary::Fixed, Boundary::Free] {
        for ratio in [0.0, 1e-6, 1e-3] {
            let l = lattice(8, boundary, 2.0, ratio, 1.0);
            let d = Dispersion::compute(&l, 20).unwrap();
            assert!(d.modes_hz.iter().all(|f| f.is_finite() && *f >= 0.0));
            assert!(
                d.warnings
                    .iter()
                    .any(|w| w.contains("(1,0)_T branch is soft")),
                "{boundary} ratio={ratio}: {:?}",
                d.warnings
            );
            if ratio == 0.0 {
                // The whole Γ–X transverse branch is zero.
                for i in 0..=10 {
                    let q = std::f64::consts::PI * i as f64 / 10.0;
                    let f = bloch::modes_at(&l, [q, 0.0]).frequencies_hz();
                    assert!(f[0].abs() < 1e-12, "q={q}: {f:?}");
                }
                if boundary != Boundary::Fixed {
                    assert!(
                        d.zero_modes > modes::rigid_zero_modes(boundary),
                        "{boundary}: floppy modes"
                    );
                    assert!(d.warnings.iter().any(|w| w.contains("floppy")));
                }
            }
        }
    }
    // A rigid lattice gets no warning.
    let d = Dispersion::compute(&lattice(8, Boundary::Free, 2.0, 0.37, 1.0), 20).unwrap();
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
}

#[test]
fn cli_warns_and_succeeds_for_k2_zero() {
    let dir = tempfile::tempdir().unwrap();
    let scene = GOOD_SCENE.replace("next_nearest_ratio = 0.37", "next_nearest_ratio = 0.0");
    std::fs::write(dir.path().join("soft.toml"), scene).unwrap();
    let r = granlat(dir.path(), &["dispersion", "soft.toml", "--out", "out"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stderr.contains("warning: (1,0)_T branch is soft"),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("panicked"));
    assert!(dir.path().join("out/modes.csv").exists());
}
