//! Particle tracks (frame, particle, x, y) to a lattice trajectory
//! (`granlat::import::particles`). Laws: the importer's displacements are the tracked
//! positions less their time-averaged sites, in units of a, less the uniform translation,
//! with a site missing from a frame held at its last position — checked against that
//! rule written out directly from the known lattice index (to rounding, 1e-9 a) on a
//! table whose rows are shuffled, whose columns are permuted, with 2 % of its rows dropped
//! and one track lost and born again under a new id; and the fit of the imported record
//! gives the scene's f_BZ within 4 of its standard errors.

use crate::common::{unit, Thermal};
use granlat::import::particles::{from_rows, parse_csv, ParticleRow};
use granlat::lattice::Boundary;

const A: f64 = 12.5;
const ORIGIN: [f64; 2] = [103.7, 55.1];

/// The table of `traj` at lattice constant A (px) and a drift, as CSV text with the
/// columns permuted and the rows shuffled; the rows dropped (k, i) and the true positions.
fn table(traj: &granlat::trajectory::Trajectory) -> (String, Vec<bool>, Vec<[f64; 2]>) {
    let n = traj.size;
    let (t, sites) = (traj.samples(), n * n);
    let mut kept = vec![true; t * sites];
    let mut pos = vec![[0.0; 2]; t * sites];
    let mut rows = Vec::new();
    for k in 0..t {
        let drift = [0.3 * (0.1 * k as f64).sin(), 0.2 * k as f64 / t as f64];
        for i in 0..sites {
            let u = &traj.sample(k)[2 * i..2 * i + 2];
            let p = [
                ORIGIN[0] + A * ((i / n) as f64 + u[0] + drift[0]),
                ORIGIN[1] + A * ((i % n) as f64 + u[1] + drift[1]),
            ];
            pos[k * sites + i] = p;
            // Site 5's track is lost halfway and born again as particle 9999; frame 0
            // keeps every site (each is seen before it is first held).
            let id = if i == 5 && 2 * k >= t {
                9999
            } else {
                1000 + i as i64
            };
            if k > 0 && unit((k * sites + i) as u64) < 0.02 {
                kept[k * sites + i] = false;
                continue;
            }
            rows.push((unit(7 + (k * sites + i) as u64), k, id, p));
        }
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut csv = String::from("y,frame,mass,x,particle\n");
    for (_, k, id, p) in rows {
        csv += &format!("{:.12},{k},1.5,{:.12},{id}\n", p[1], p[0]);
    }
    (csv, kept, pos)
}

#[test]
fn a_particle_table_becomes_the_lattice_record() {
    let traj = Thermal {
        size: 8,
        boundary: "periodic",
        f_bz: 2.0,
        ratio: 0.37,
        seed: 21,
        start_seed: 22,
        duration: 64.0,
    }
    .record(false);
    let (n, t) = (traj.size, traj.samples());
    let sites = n * n;
    let (csv, kept, pos) = table(&traj);
    let rows: Vec<ParticleRow> = parse_csv(&csv).unwrap();
    let imp = from_rows(&rows, traj.sample_hz, Boundary::Periodic).unwrap();
    assert_eq!(imp.trajectory.size, n);
    assert_eq!(imp.particles, sites + 1);
    assert_eq!(imp.merged, 1, "the re-born track joins its site");
    let dropped = kept.iter().filter(|k| !**k).count();
    assert!(dropped > 100, "{dropped} dropped");
    assert_eq!(imp.missing_site_frames, dropped);
    assert!((imp.spacing / A - 1.0).abs() < 0.05, "a = {}", imp.spacing);
    // The rule, written out: hold, average, subtract, divide, remove the translation.
    let mut held = pos.clone();
    for k in 1..t {
        for i in 0..sites {
            if !kept[k * sites + i] {
                held[k * sites + i] = held[(k - 1) * sites + i];
            }
        }
    }
    let mut expect = vec![0.0; t * sites * 2];
    for c in 0..2 {
        for i in 0..sites {
            let site = (0..t).map(|k| held[k * sites + i][c]).sum::<f64>() / t as f64;
            for k in 0..t {
                expect[(k * sites + i) * 2 + c] = (held[k * sites + i][c] - site) / imp.spacing;
            }
        }
        for k in 0..t {
            let bar = (0..sites)
                .map(|i| expect[(k * sites + i) * 2 + c])
                .sum::<f64>()
                / sites as f64;
            for i in 0..sites {
                expect[(k * sites + i) * 2 + c] -= bar;
            }
        }
    }
    let worst = expect
        .iter()
        .zip(&imp.trajectory.displacements)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "worst difference {worst} a");
    assert!(
        imp.translation_rms_a > 0.05,
        "drift {}",
        imp.translation_rms_a
    );
    // The fit of the imported record finds the scene's f_BZ.
    let job = granlat::jobs::fit(&imp.trajectory).unwrap();
    let granlat::jobs::FitJob::Periodic { fit, .. } = job else {
        panic!("a periodic record")
    };
    println!("f_BZ {} ± {}", fit.f_bz.value, fit.f_bz.stderr);
    assert!((fit.f_bz.value - 2.0).abs() < 4.0 * fit.f_bz.stderr);
}

/// A malformed table is refused in one line naming the line and what to change.
#[test]
fn a_malformed_table_names_its_line() {
    let e = |text: &str| parse_csv(text).unwrap_err().to_string();
    assert!(e("frame,particle,x\n0,1,2\n").contains("no column `y`"));
    let m = e("frame,particle,x,y\n0,1,2.0,3.0\n1,1,2.0,abc\n");
    assert!(
        m.starts_with("line 3:") && m.contains("`y` (column 4) is `abc`"),
        "{m}"
    );
    assert!(e("frame,particle,x,y\n0.5,1,2,3\n").contains("whole number"));
    assert!(e("").contains("empty"));
    // Three particles are no lattice.
    let rows =
        parse_csv("frame,particle,x,y\n0,1,0,0\n0,2,1,0\n0,3,0,1\n1,1,0,0\n1,2,1,0\n1,3,0,1\n")
            .unwrap();
    let m = from_rows(&rows, 1.0, Boundary::Free)
        .unwrap_err()
        .to_string();
    assert!(m.contains("a lattice needs 4 or more"), "{m}");
    // Five particles in a row are no square lattice.
    let mut text = String::from("frame,particle,x,y\n");
    for f in 0..4 {
        for p in 0..5 {
            text += &format!("{f},{p},{},0\n", 10 * p);
        }
    }
    let m = from_rows(&parse_csv(&text).unwrap(), 1.0, Boundary::Free)
        .unwrap_err()
        .to_string();
    assert!(m.contains("not n x n"), "{m}");
}
