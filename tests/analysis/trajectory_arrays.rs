//! A trajectory built from arrays (`Trajectory::from_arrays`, the Python package's way
//! in) passes exactly the checks a trajectory folder's reader applies: the same record
//! round-trips through a folder unchanged, and the same bad value is refused by both
//! with the same reason, naming its own source.

use granlat::lattice::Boundary;
use granlat::trajectory::Trajectory;

fn record(samples: usize, n: usize) -> Vec<f64> {
    (0..samples * n * n * 2)
        .map(|i| 1e-3 * ((i * 7919) % 101) as f64)
        .collect()
}

#[test]
fn arrays_round_trip_through_a_folder() {
    let t = Trajectory::from_arrays(
        4,
        1.0,
        Boundary::Periodic,
        8.0,
        "test",
        None,
        record(5, 4),
        None,
    )
    .unwrap();
    assert_eq!(t.samples(), 5);
    // The default sites are the lattice's own, a (ix, iy).
    assert_eq!(t.sites, t.lattice().sites());
    let dir = tempfile::tempdir().unwrap();
    t.write(&dir.path().join("traj")).unwrap();
    let back = Trajectory::read(&dir.path().join("traj")).unwrap();
    assert_eq!(back.displacements, t.displacements);
    assert_eq!(back.sites, t.sites);
    assert_eq!(
        (back.size, back.sample_hz, back.boundary),
        (4, 8.0, Boundary::Periodic)
    );
}

#[test]
fn arrays_and_folders_are_refused_alike() {
    let mut bad = record(5, 4);
    bad[2 * 32 + 2 * 5 + 1] = f64::NAN; // sample 2, site 5, y
    let from_arrays = Trajectory::from_arrays(
        4,
        1.0,
        Boundary::Periodic,
        8.0,
        "test",
        None,
        bad.clone(),
        None,
    )
    .unwrap_err()
    .0;
    assert_eq!(
        from_arrays,
        "displacements holds a non-finite value (sample 2, site 5): clean the data first"
    );
    // The same values in a folder: the reader says the same of its file.
    let good = Trajectory::from_arrays(
        4,
        1.0,
        Boundary::Periodic,
        8.0,
        "t",
        None,
        record(5, 4),
        None,
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("traj");
    Trajectory {
        displacements: bad,
        ..good
    }
    .write(&path)
    .unwrap();
    let from_folder = Trajectory::read(&path).unwrap_err().reason;
    assert_eq!(
        from_folder,
        from_arrays.replace("displacements", "displacements.npy")
    );
    // Lengths, sizes, rates and spacings: (n, a, f, sites, displacements, velocities).
    let refused = |n, a, f, sites, u, v| {
        Trajectory::from_arrays(n, a, Boundary::Free, f, "t", sites, u, v)
            .unwrap_err()
            .0
    };
    assert!(refused(4, 1.0, 8.0, None, vec![0.0; 31], None).contains("T x 16 x 2"));
    assert!(refused(0, 1.0, 8.0, None, vec![], None).contains("1 <= size"));
    assert!(refused(4, 1.0, -8.0, None, record(1, 4), None).contains("sample_hz"));
    // Sites 3 apart for a spacing of 1.
    let spread: Vec<f64> = granlat::lattice::Lattice::geometry(4, 3.0, Boundary::Free)
        .sites()
        .iter()
        .flatten()
        .copied()
        .collect();
    assert!(refused(4, 1.0, 8.0, Some(spread), record(1, 4), None).contains("lie 3 apart"));
    let (u, v) = (record(2, 4), Some(record(1, 4)));
    assert!(refused(4, 1.0, 8.0, None, u, v).contains("velocities hold"));
}
