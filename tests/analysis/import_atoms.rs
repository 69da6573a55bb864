//! LAMMPS dumps of lattice atoms to a lattice trajectory (`granlat::import::atoms`).
//! Law: the import is the identity on a record up to what it removes by definition — a
//! thermal record written as a dump in each of LAMMPS's position conventions (`xu yu`;
//! `x y` wrapped into the box with `ix iy`; `x y` wrapped alone, unwrapped by continuity;
//! positions under `v_` names mapped by option), columns permuted, atoms unsorted, an atom
//! that crossed the box before the first snapshot, gives back its displacements less each
//! site's time average and the uniform translation, and its velocities less their mean,
//! to the dump's 12 printed digits (1e-9 a); the box's periodicity comes from the header;
//! the fit of the imported record finds the scene's f_BZ within 4 of its standard errors.

use crate::common::{unit, Thermal};
use granlat::import::atoms::{from_dump, Columns, Rate};
use granlat::lattice::Boundary;
use granlat::trajectory::Trajectory;

/// The lattice constant in the dump's length unit.
const A: f64 = 1.25;
/// Steps between snapshots, and the run's timestep (1/(10 · 0.00625) = 16 Hz, the
/// record's rate).
const STRIDE: u64 = 10;
const DT: f64 = 0.00625;

/// How a dump gives positions.
#[derive(Clone, Copy, PartialEq)]
enum Style {
    Unwrapped,
    Images,
    Wrapped,
    Mapped,
}

/// `traj` as a LAMMPS dump: site (ix, iy) at A·(ix, iy) in the box [0, nA)², a drift of
/// the whole pattern, atom ids 1 + i in a shuffled order, `flags` the box flags; with
/// `crossed`, atom 4 crossed the box in x before the first snapshot (its unwrapped x a
/// box further).
fn dump(traj: &Trajectory, style: Style, flags: &str, crossed: bool) -> String {
    let n = traj.size;
    let l = n as f64 * A;
    let v = traj.velocities.as_ref().expect("the record has velocities");
    let header = match style {
        Style::Unwrapped => "vy id xu type yu vx",
        Style::Images => "iy x id y vx ix vy",
        Style::Wrapped => "id x y vx vy",
        Style::Mapped => "v_py id v_px vx vy",
    };
    let mut out = String::new();
    for k in 0..traj.samples() {
        out += &format!(
            "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS {flags}\n0 {l}\n0 {l}\n-0.5 0.5\nITEM: ATOMS {header}\n",
            1000 + k as u64 * STRIDE,
            n * n
        );
        let drift = [
            0.3 * (0.1 * k as f64).sin(),
            0.2 * k as f64 / traj.samples() as f64,
        ];
        let mut order: Vec<usize> = (0..n * n).collect();
        order.sort_by(|&a, &b| {
            unit((k * n * n + a) as u64).total_cmp(&unit((k * n * n + b) as u64))
        });
        for i in order {
            let u = &traj.sample(k)[2 * i..2 * i + 2];
            let vel = &v[(k * n * n + i) * 2..(k * n * n + i) * 2 + 2];
            let mut p = [
                A * ((i / n) as f64 + u[0] + drift[0]),
                A * ((i % n) as f64 + u[1] + drift[1]),
            ];
            if crossed && i == 3 {
                p[0] += l;
            }
            let image = p.map(|x| (x / l).floor());
            let w = [p[0] - image[0] * l, p[1] - image[1] * l];
            let (vx, vy) = (A * vel[0], A * vel[1]);
            let id = i + 1;
            out += &match style {
                Style::Unwrapped => {
                    format!("{vy:.12e} {id} {:.12e} 1 {:.12e} {vx:.12e}\n", p[0], p[1])
                }
                Style::Images => format!(
                    "{} {:.12e} {id} {:.12e} {vx:.12e} {} {vy:.12e}\n",
                    image[1], w[0], w[1], image[0]
                ),
                Style::Wrapped => format!("{id} {:.12e} {:.12e} {vx:.12e} {vy:.12e}\n", w[0], w[1]),
                Style::Mapped => format!("{:.12e} {id} {:.12e} {vx:.12e} {vy:.12e}\n", p[1], p[0]),
            };
        }
    }
    out
}

/// `x` (T x N x 2) less each site's time average (`sites`) and each frame's mean.
fn centred(x: &[f64], t: usize, ns: usize, sites: bool) -> Vec<f64> {
    let mut e = x.to_vec();
    for c in 0..2 {
        if sites {
            for i in 0..ns {
                let m = (0..t).map(|k| e[(k * ns + i) * 2 + c]).sum::<f64>() / t as f64;
                (0..t).for_each(|k| e[(k * ns + i) * 2 + c] -= m);
            }
        }
        for k in 0..t {
            let m = (0..ns).map(|i| e[(k * ns + i) * 2 + c]).sum::<f64>() / ns as f64;
            (0..ns).for_each(|i| e[(k * ns + i) * 2 + c] -= m);
        }
    }
    e
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn thermal(boundary: &'static str) -> Trajectory {
    Thermal {
        size: 6,
        boundary,
        f_bz: 2.0,
        ratio: 0.37,
        seed: 31,
        start_seed: 32,
        duration: 48.0,
    }
    .record(false)
}

#[test]
fn a_lammps_dump_of_lattice_atoms_becomes_the_lattice_record() {
    let traj = thermal("periodic");
    let (t, ns) = (traj.samples(), traj.sites_count());
    let u = centred(&traj.displacements, t, ns, true);
    let v = centred(traj.velocities.as_ref().unwrap(), t, ns, false);
    let mut mapped = Columns::default();
    mapped.set("x", "v_px").unwrap();
    mapped.set("y", "v_py").unwrap();
    for (style, columns, by) in [
        (Style::Unwrapped, Columns::default(), "xu yu"),
        (Style::Images, Columns::default(), "image flags"),
        (Style::Wrapped, Columns::default(), "continuity"),
        (Style::Mapped, mapped, "xu yu"),
    ] {
        let text = dump(&traj, style, "pp pp pp", true);
        let imp = from_dump(&text, &columns, Rate::Timestep(DT), None).unwrap();
        let r = &imp.import.trajectory;
        assert_eq!((imp.unwrapped_by, imp.stride), (by, STRIDE));
        assert_eq!((r.size, r.boundary), (traj.size, Boundary::Periodic));
        assert!((r.sample_hz - 16.0).abs() < 1e-12, "{}", r.sample_hz);
        assert!(
            (imp.import.spacing / A - 1.0).abs() < 0.02,
            "a {}",
            imp.import.spacing
        );
        // Displacements are in units of the measured a (the median nearest distance).
        let scale = A / imp.import.spacing;
        let scaled: Vec<f64> = u.iter().map(|x| x * scale).collect();
        let du = worst(&scaled, &r.displacements);
        let dv = worst(
            &v.iter().map(|x| x * scale).collect::<Vec<_>>(),
            r.velocities.as_ref().unwrap(),
        );
        assert!(du < 1e-9 && dv < 1e-9, "{by}: worst {du} a, {dv} a/s");
        assert!(imp.import.translation_rms_a > 0.05);
    }
    // The fit of the imported record finds the scene's f_BZ.
    let text = dump(&traj, Style::Images, "pp pp pp", true);
    let imp = from_dump(&text, &Columns::default(), Rate::SampleHz(16.0), None).unwrap();
    let job = granlat::jobs::fit(&imp.import.trajectory).unwrap();
    let granlat::jobs::FitJob::Periodic { fit, .. } = job else {
        panic!("a periodic record")
    };
    assert!(
        (fit.f_bz.value - 2.0).abs() < 4.0 * fit.f_bz.stderr,
        "f_BZ {} ± {}",
        fit.f_bz.value,
        fit.f_bz.stderr
    );
}

#[test]
fn a_box_with_free_sides_is_a_free_lattice() {
    let traj = thermal("free");
    let (t, ns) = (traj.samples(), traj.sites_count());
    let text = dump(&traj, Style::Unwrapped, "ff ff pp", false);
    let imp = from_dump(&text, &Columns::default(), Rate::SampleHz(16.0), None).unwrap();
    let r = &imp.import.trajectory;
    assert_eq!((r.boundary, imp.unwrapped_by), (Boundary::Free, "none"));
    let scale = A / imp.import.spacing;
    let u: Vec<f64> = centred(&traj.displacements, t, ns, true)
        .iter()
        .map(|x| x * scale)
        .collect();
    assert!(worst(&u, &r.displacements) < 1e-9);
}

/// A malformed dump is refused in one line naming the line and what to change.
#[test]
fn a_malformed_dump_names_its_line() {
    let traj = thermal("periodic");
    let good = dump(&traj, Style::Unwrapped, "pp pp pp", true);
    let e = |text: &str, columns: &Columns| {
        // In the command line's words (the remedy of a missing column is its mapping).
        let words = granlat::remedy::Words {
            remedy: |r| format!("{r:?}"),
            option: str::to_string,
        };
        let err = from_dump(text, columns, Rate::SampleHz(16.0), None).unwrap_err();
        granlat::remedy::Remedied::said(&err, &words)
    };
    let plain = Columns::default();
    let m = e(&good.replace("\n1020\n", "\n1023\n"), &plain);
    assert!(
        m.contains("even spacing of 10 steps") && m.starts_with("line "),
        "{m}"
    );
    let m = e(&good.replace(" xu ", " q "), &plain);
    assert!(
        m.contains("dump xu (or x with ix), or MapColumn(\"x\")") && m.starts_with("line 9:"),
        "{m}"
    );
    let m = e(&good.replacen("\n0 7.5\n", "\n0 7.6\n", 2), &plain);
    assert!(m.contains("box changed"), "{m}");
    // Atom 36 never dumped: 35 atoms are no n x n lattice.
    let short: String = good
        .lines()
        .filter(|l| l.split(' ').nth(1) != Some("36") || l.starts_with("ITEM"))
        .map(|l| format!("{l}\n"))
        .collect::<String>()
        .replace("NUMBER OF ATOMS\n36", "NUMBER OF ATOMS\n35");
    let m = e(&short, &plain);
    assert!(m.contains("35 atoms, not n x n"), "{m}");
    let mut bad = Columns::default();
    assert!(bad
        .set("z", "v_z")
        .unwrap_err()
        .to_string()
        .contains("not one of"));
    bad.set("vx", "v_vel").unwrap();
    assert!(e(&good, &bad).contains("no `v_vel` column"));
    for m in [
        e(&good.replacen("ATOMS\n36", "ATOMS\nmany", 1), &plain),
        e("", &plain),
        e(&good.replacen("ITEM: ATOMS", "ITEM: ATOMZ", 1), &plain),
    ] {
        assert!(!m.contains('\n') && !m.is_empty(), "{m}");
    }
}
