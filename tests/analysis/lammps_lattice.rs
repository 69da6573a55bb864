//! A check against an engine nobody here wrote: Debian's LAMMPS (`lmp`) runs a harmonic
//! square lattice — `bond_style harmonic` nearest-neighbour and diagonal bonds at rest
//! (E = K (r − r0)², so the force constant is k = 2K), 2D, periodic, a Langevin bath —
//! and dumps its atoms; the atom importer reads the dump and both estimators fit it.
//! Laws: the (1,1)_T branch is ω² = (4 k1/m) sin²(κa/(2√2)), so the spectral fit's f_BZ
//! is √(4 k1/m)/(2π) of the deck's k1; the equal-time fluctuations give D(q) = (k_B T/m)
//! G(q)⁻¹, linear in k1/m and k2/m (LAMMPS's `fix phonon`), and k_B T/m from the
//! velocities is the bath's T; the damping is the bath's 1/damp. Tolerances: 4 of each
//! estimator's own standard errors (a Gaussian deviation beyond 4σ has probability
//! 6e-5). The thermal strain, u_rms/a ≈ √(T/k1) ≈ 1.4 %, bends the central springs by
//! (u/a)² ≈ 2e-4 of their stiffness, far inside those errors.
//!
//! Skipped, saying so, where `lmp` is missing — except under `GRANLAT_REQUIRE_LAMMPS=1`
//! (`.ci/run` sets it), where a missing `lmp` fails.

use granlat::import::atoms::{from_dump, Columns, Rate};
use std::fmt::Write;

const N: usize = 16;
const K1: f64 = 10.0;
const K2: f64 = 3.7;
const T: f64 = 2e-3;
const DAMP: f64 = 10.0 / 3.0;
const DT: f64 = 0.01;
const STRIDE: u64 = 10;
const EQUILIBRATE: u64 = 6000;
const RECORD: u64 = 20000;

/// The lattice as a LAMMPS data file: N x N atoms at a = 1, each with its bonds to
/// (+1, 0), (0, +1) (type 1, r0 = 1) and (+1, ±1) (type 2, r0 = √2), periodic.
fn data() -> String {
    let mut s = format!(
        "harmonic square lattice\n\n{} atoms\n{} bonds\n1 atom types\n2 bond types\n\n0 {N} xlo xhi\n0 {N} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # bond\n\n",
        N * N,
        4 * N * N
    );
    let id = |ix: usize, iy: usize| (ix % N) * N + (iy % N) + 1;
    for ix in 0..N {
        for iy in 0..N {
            let _ = writeln!(s, "{} 1 1 {ix} {iy} 0", id(ix, iy));
        }
    }
    s += "\nBonds\n\n";
    let mut b = 0;
    for ix in 0..N {
        for iy in 0..N {
            for (dx, dy, ty) in [(1, 0, 1), (0, 1, 1), (1, 1, 2), (1, N - 1, 2)] {
                b += 1;
                let _ = writeln!(s, "{b} {ty} {} {}", id(ix, iy), id(ix + dx, iy + dy));
            }
        }
    }
    s
}

fn deck() -> String {
    format!(
        "units lj\ndimension 2\nboundary p p p\natom_style bond\nread_data lattice.data\nmass 1 1.0\n\
         pair_style zero 2.0\npair_coeff * *\nbond_style harmonic\nbond_coeff 1 {} 1.0\nbond_coeff 2 {} {}\n\
         comm_modify cutoff 2.5\nvelocity all create {T} 4928459 dist gaussian mom yes rot no\n\
         fix nve all nve\nfix bath all langevin {T} {T} {DAMP} 9117 zero yes\nfix plane all enforce2d\n\
         timestep {DT}\nthermo 5000\nrun {EQUILIBRATE}\n\
         dump atoms all custom {STRIDE} atoms.dump id xu yu vx vy\ndump_modify atoms format float %.12g\n\
         run {RECORD}\n",
        K1 / 2.0,
        K2 / 2.0,
        std::f64::consts::SQRT_2
    )
}

#[test]
fn a_lammps_harmonic_lattice_gives_back_its_springs() {
    if !crate::common::lammps_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("lattice.data"), data()).unwrap();
    std::fs::write(dir.path().join("in.lattice"), deck()).unwrap();
    crate::common::run_lmp(dir.path(), "in.lattice");
    let text = std::fs::read_to_string(dir.path().join("atoms.dump")).unwrap();
    let imp = from_dump(&text, &Columns::default(), Rate::Timestep(DT), None).unwrap();
    let traj = &imp.import.trajectory;
    assert_eq!(
        (traj.size, traj.boundary),
        (N, granlat::lattice::Boundary::Periodic)
    );
    assert!(
        (imp.import.spacing - 1.0).abs() < 0.01,
        "a {}",
        imp.import.spacing
    );
    let job = granlat::jobs::fit(traj).unwrap();
    let granlat::jobs::FitJob::Periodic {
        fit, fluctuations, ..
    } = job
    else {
        panic!("a periodic record")
    };
    let within = |what: &str, e: granlat::fit::Estimate, truth: f64| {
        println!("{what}: {} ± {} (deck {truth})", e.value, e.stderr);
        assert!(
            e.stderr > 0.0 && (e.value - truth).abs() < 4.0 * e.stderr,
            "{what}: {} ± {} against the deck's {truth}",
            e.value,
            e.stderr
        );
    };
    // The spectral fit: f_BZ of the deck's k1 (m = 1), and its damping.
    within("f_BZ", fit.f_bz, (4.0 * K1).sqrt() / std::f64::consts::TAU);
    within("gamma", fit.damping, 1.0 / DAMP);
    // The equal-time fluctuations, k_B T/m from the velocities.
    let f = fluctuations.expect("the record has velocities");
    within("k1/m (fluctuations)", f.k1_over_m, K1);
    within("k2/m (fluctuations)", f.k2_over_m, K2);
    match f.temperature {
        granlat::fit::fluctuations::Temperature::Velocities(kt) => within("k_B T/m", kt, T),
        other => panic!("{other:?}"),
    }
}
