//! The LAMMPS deck runs in Debian's LAMMPS (`lmp`, package `lammps`) and its dumps read
//! back into the strobe → image pipe. Same contact law, same integrator, same initial
//! grains: the bed LAMMPS settles must sit where granlat's settles (the packing differs
//! grain by grain — chaos amplifies rounding — but the centre of mass of a settled bed
//! agrees to a small fraction of a diameter). Skipped, with a message, where `lmp` is
//! not installed (`apt-get install lammps`), except under GRANLAT_REQUIRE_LAMMPS=1, which
//! `.ci/run` sets after installing it.

use granlat::dem::{lammps, scene::DemScene, Bed};

const SCENE: &str = "name = \"tiny\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.5\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.5\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 4\nsettle = 8.0\nstrobe_start = 0\n";

#[test]
fn exported_deck_runs_in_lammps_and_reads_back() {
    if !crate::common::lammps_available() {
        return;
    }
    let scene = DemScene::from_toml_str(SCENE, "tiny.toml").unwrap();
    let params = scene.params();
    let sys = Bed::poured(params, scene.grain_count(), 0.0, 0).unwrap();
    let deck = lammps::deck(&scene, &sys);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("in.granlat"), &deck.input).unwrap();
    std::fs::write(dir.path().join("grains.data"), &deck.data).unwrap();
    crate::common::run_lmp(dir.path(), "in.granlat");
    // Settled bed: LAMMPS against granlat from the same grains.
    let settled = lammps::parse_dump(
        &std::fs::read_to_string(dir.path().join("settled.dump")).unwrap(),
        "radius",
    )
    .unwrap();
    assert_eq!(settled.len(), 1);
    assert_eq!(settled[0].id.len(), sys.len());
    let com = |z: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = z.collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let lmp_com = com(&mut settled[0].x.iter().map(|x| x[2]));
    let mut ours = sys.clone();
    ours.stop_drive();
    for _ in 0..(scene.dem.run.settle / params.dt).round() as usize {
        ours.step().unwrap();
    }
    let our_com = com(&mut ours.positions().iter().map(|x| x[2]));
    eprintln!("settled centre of mass: LAMMPS {lmp_com:.4} d, granlat {our_com:.4} d");
    assert!(
        (lmp_com - our_com).abs() < 0.05,
        "LAMMPS {lmp_com} vs granlat {our_com}"
    );
    // Radii survive the round trip.
    let radii = sys.radii();
    for (k, r) in settled[0].radius.iter().enumerate() {
        assert!((r - radii[settled[0].id[k] as usize - 1]).abs() < 1e-5);
    }
    // Strobe dumps → height maps for the tracking pipe.
    let text = std::fs::read_to_string(dir.path().join("dump.strobe")).unwrap();
    let frames = lammps::parse_dump(&text, "radius").unwrap();
    assert_eq!(
        frames.len(),
        3,
        "strobes at t = 0, 2T and 4T of a drive to t = 4T (from −T/4, as granlat's)"
    );
    let driver = granlat::dem::driver::Driver::new(&scene.timetable(params.dt));
    assert_eq!(frames.len(), driver.strobe_count(), "granlat's strobes");
    let maps = granlat::dem::lammps::height_maps(
        &text,
        2.0,
        6.0,
        granlat::dem::camera::HeightEstimate::Column,
        "radius",
    )
    .unwrap();
    assert_eq!(maps.len(), 3);
    assert_eq!((maps[0].width, maps[0].height), (12, 12));
    assert!(maps[0].pixels.iter().any(|&v| v > 0.0));
}

#[test]
fn corrupt_dumps_are_refused_with_the_line() {
    let good = "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp mm\n0 4\n0 4\n0 9\nITEM: ATOMS id type x y z radius\n1 1 1.0 1.0 0.5 0.5\n2 1 2.0 1.0 0.5 0.5\n";
    assert_eq!(lammps::parse_dump(good, "radius").unwrap()[0].x.len(), 2);
    // The radius column by any name (a radius dumped through a variable).
    let renamed = good.replace(" radius\n", " v_rad\n");
    assert_eq!(
        lammps::parse_dump(&renamed, "v_rad").unwrap()[0].radius,
        [0.5, 0.5]
    );
    // The fix names the missing column; the remedy (naming the column instead) is each
    // front end's to word.
    let e = lammps::parse_dump(&renamed, "radius").unwrap_err();
    assert_eq!(
        granlat::remedy::Remedied::remedy(&e),
        Some(granlat::remedy::Remedy::RadiusColumn)
    );
    assert!(e.to_string().contains("no `radius` column"), "{e}");
    let cases = [
        ("", "no snapshots"),
        ("hello\n", "line 1"),
        (
            &good.replace("1 1 1.0 1.0 0.5 0.5", "1 1 1.0 nan 0.5 0.5"),
            "line 10",
        ),
        (
            &good.replace("ITEM: NUMBER OF ATOMS\n2", "ITEM: NUMBER OF ATOMS\n3"),
            "ends",
        ),
        (
            &good.replace(" radius", "").replace(" 0.5\n", "\n"),
            "radius",
        ),
        (&good.replace("0 9", "9 0"), "lo < hi"),
        (&good[..good.len() - 20], "line"),
    ];
    for (text, needle) in cases {
        let e = lammps::parse_dump(text, "radius").unwrap_err().to_string();
        assert!(
            e.contains(needle) && !e.contains('\n'),
            "expected `{needle}`: {e}"
        );
    }
}

#[test]
fn a_deck_says_what_lammps_cannot_run() {
    // The constant law is LAMMPS's own: no notes. Bizon's velocity-dependent restitution
    // has no gran/hooke/history form: the deck says so in its header (and the CLI on
    // stderr) and runs e₀; the tangential stiffness ratio is written as k_t.
    let plain = DemScene::from_toml_str(SCENE, "tiny.toml").unwrap();
    let sys = Bed::poured(plain.params(), plain.grain_count(), 0.0, 0).unwrap();
    assert!(lammps::deck(&plain, &sys).notes.is_empty());
    let text = SCENE
        .replace(
            "restitution = 0.5\n[dem.plate]",
            "restitution = 0.5\nrestitution_law = \"bizon\"\ntangential_stiffness_ratio = 0.125\n[dem.plate]",
        );
    let bizon = DemScene::from_toml_str(&text, "bizon.toml").unwrap();
    let sys = Bed::poured(bizon.params(), bizon.grain_count(), 0.0, 0).unwrap();
    let deck = lammps::deck(&bizon, &sys);
    assert_eq!(deck.notes.len(), 1, "{:?}", deck.notes);
    assert!(deck.notes[0].contains("bizon") && deck.notes[0].contains("e0 = 0.5"));
    assert!(deck.input.contains("# NOT THE SAME PHYSICS"));
    let p = bizon.params();
    assert!(deck
        .input
        .contains(&format!("{:.17e} {:.17e}", p.grain.kn, 0.125 * p.grain.kn)));
}

const FM_SCENE: &str = "name = \"tinyfm\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.5\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\nrestitution = 0.5\nmodulation_rate_hz = 2.0\nmodulation_span_hz = 3.0\nmodulation_start_period = 1\nmodulation_holds = \"gamma\"\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 12\nsettle = 8.0\nstrobe_start = 0\n[dem.schedule]\nswitch_period = 5\nplate_friction_after = 0.1\n";

/// A frequency-modulated plate (Γ held, switched on after one period, a friction switch
/// at period 5) runs in LAMMPS as a plane region moved by variables. Laws: the plate's
/// height LAMMPS evaluates, printed every 97 steps with its drive time, is granlat's
/// z_p(t) = A(t) sin φ(t) at that time (to 1e-9 A: the variables are the formula, in
/// 17 digits); each strobe is dumped at the step nearest the time the plate's phase
/// reaches ω t_k (the camera locked to the plate: |φ(t_step) − ω t_k| ≤ φ̇ Δt/2); and no
/// grain sits below the plate at any strobe.
#[test]
fn a_modulated_plate_moves_in_lammps_as_in_granlat() {
    if !crate::common::lammps_available() {
        return;
    }
    let scene = DemScene::from_toml_str(FM_SCENE, "tinyfm.toml").unwrap();
    let p = scene.params();
    let sys = Bed::poured(p, scene.grain_count(), 0.0, 0).unwrap();
    let deck = lammps::deck(&scene, &sys);
    assert!(deck.input.contains("wall/gran/region") && !deck.input.contains("wiggle"));
    let input = deck.input.replacen(
        "units box\n",
        "units box\nfix zout all print 97 \"$(v_tg:%.17g) $(v_zp:%.17g)\" file plate.txt screen no\n",
        1,
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("in.granlat"), input).unwrap();
    std::fs::write(dir.path().join("grains.data"), &deck.data).unwrap();
    crate::common::run_lmp(dir.path(), "in.granlat");
    let printed = std::fs::read_to_string(dir.path().join("plate.txt")).unwrap();
    let mut rows = 0;
    for line in printed.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let (t, z) = (v[0], v[1]);
        assert!(
            (z - p.plate_z(t)).abs() < 1e-9 * p.amplitude,
            "t = {t}: LAMMPS z_p {z}, granlat {}",
            p.plate_z(t)
        );
        rows += 1;
    }
    assert!(rows > 200, "{rows} plate heights printed");
    let strobes = lammps::parse_dump(
        &std::fs::read_to_string(dir.path().join("dump.strobe")).unwrap(),
        "radius",
    )
    .unwrap();
    let driver = granlat::dem::driver::Driver::new(&scene.timetable(p.dt));
    assert_eq!(strobes.len(), driver.strobe_count());
    let settle = scene.settle_steps(p.dt);
    let quarter = 0.5 * std::f64::consts::PI / p.omega;
    for (k, f) in strobes.iter().enumerate() {
        let t = (f.timestep - settle) as f64 * p.dt - quarter;
        let (phi, dphi, _) = p.plate_phase(t);
        let target = p.omega * driver.strobe_time(k);
        assert!(
            (phi - target).abs() <= 0.5 * dphi * p.dt * (1.0 + 1e-9),
            "strobe {k}: phase {phi} against {target}"
        );
        let lowest =
            f.x.iter()
                .zip(&f.radius)
                .map(|(x, r)| x[2] - r)
                .fold(f64::INFINITY, f64::min);
        assert!(
            lowest > p.plate_z(t) - 0.2,
            "strobe {k}: a grain at {lowest} below the plate {}",
            p.plate_z(t)
        );
    }
}

/// A LAMMPS run comes back as a DEM result (`granlat dem SCENE --from-lammps DIR`): the
/// deck's strobes through the DEM's camera into frames/ (one per granlat strobe), the
/// native analysis, summary.json naming the engine with LAMMPS's own loop time and
/// ranks. Law: the camera's column map integrates the grains' solid volume, so each
/// frame's mean is the same for both engines' beds of the same grains, whatever chaos
/// has done to the packing — to the map's sampling of each sphere at 8 px per d (a few
/// per cent per grain, 0.3 % over the 83 grains; the test allows 2 %); a dump of another
/// scene is refused in one line.
#[test]
fn a_lammps_run_reads_back_as_a_dem_result() {
    if !crate::common::lammps_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let scene = format!("{SCENE}[dem.camera]\npixels_per_diameter = 8.0\n");
    std::fs::create_dir(p.join("models")).unwrap();
    std::fs::write(p.join("models/dem_tiny.toml"), &scene).unwrap();
    let file = "models/dem_tiny.toml";
    let run = |args: &[&str]| {
        let r = crate::common::granlat(p, args);
        assert_eq!(r.code, Some(0), "{args:?}: {}", r.stderr);
    };
    run(&["dem", file, "--export-lammps", "deck"]);
    crate::common::run_lmp(&p.join("deck"), "in.granlat");
    // By default into results/NAME_lammps/, where the status table finds it.
    run(&["dem", file, "--from-lammps", "deck"]);
    let back = p.join("results/tiny_lammps");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(back.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["engine"], "lammps");
    assert_eq!(
        (s["frames"].as_u64(), s["threads"].as_u64()),
        (Some(3), Some(1))
    );
    assert!(s["wall_s"].as_f64().unwrap() > 0.0);
    run(&["dem", file, "--quiet"]);
    let lmp = granlat::imaging::read_stack(&back.join("frames")).unwrap();
    let ours = granlat::imaging::read_stack(&p.join("results/tiny/frames")).unwrap();
    assert_eq!(lmp.len(), ours.len());
    let mean = |f: &granlat::imaging::Frame| f.pixels.iter().sum::<f64>() / f.pixels.len() as f64;
    for (a, b) in lmp.iter().zip(&ours) {
        println!("frame means: LAMMPS {}, granlat {}", mean(a), mean(b));
        assert!(
            (mean(a) / mean(b) - 1.0).abs() < 0.02,
            "{} against {}",
            mean(a),
            mean(b)
        );
    }
    // The deck's trace came back as trace.csv with the native columns; over the first
    // half period of the drive (the layer's rise: before the two engines' chaos, and
    // before the landing's kink that granlat's 32 samples per period cut) the centre of
    // mass follows the native one within 0.5 % of the layer's depth (measured 0.06 %),
    // and the plate is where granlat's closed form puts it.
    let table = |dir: &std::path::Path| {
        let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        let mut lines = text.lines();
        let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| {
                l.split(',')
                    .map(|c| c.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        (head, rows)
    };
    let ((head_l, lmp), (head_n, ours)) = (table(&back), table(&p.join("results/tiny")));
    assert_eq!(head_l, head_n);
    let sc = granlat::dem::scene::DemScene::from_toml_str(&scene, "dem_tiny.toml").unwrap();
    let (tu, mm, params) = (sc.time_unit_s(), sc.dem.grains.diameter_mm, sc.params());
    let period_s = 1.0 / sc.dem.plate.drive_hz;
    let depth = sc.dem.layer.thickness;
    let mut worst: f64 = 0.0;
    for r in &lmp {
        let zp = params.plate_z(r[0] / tu) * mm;
        assert!(
            (r[1] - zp).abs() < 1e-9 * mm,
            "plate {} against {zp} mm",
            r[1]
        );
    }
    // LAMMPS traces from the drive's start (t = −T/4), granlat from t = 0.
    for r in lmp
        .iter()
        .filter(|r| r[0] >= ours[0][0] && r[0] <= 0.5 * period_s)
    {
        let k = ours
            .partition_point(|o| o[0] < r[0])
            .clamp(1, ours.len() - 1);
        let (a, b) = (&ours[k - 1], &ours[k]);
        let com = a[2] + (b[2] - a[2]) * (r[0] - a[0]) / (b[0] - a[0]);
        worst = worst.max((r[2] - com).abs() / mm);
    }
    println!("first half period: COM heights within {worst} d of the native trace's");
    assert!(worst < 0.005 * depth, "COM {worst} d apart");
    let bulk = &s["bulk"];
    assert!(
        bulk["takeoff_deg"]["mean"].is_number() && bulk["max_overlap_d"].is_null(),
        "{bulk}"
    );
    // dem_status.md lists the LAMMPS run beside the native one.
    granlat::output::dem_tables::status_table(&p.join("models"), &p.join("results"), &[]).unwrap();
    let status = std::fs::read_to_string(p.join("results/dem_status.md")).unwrap();
    assert!(
        status.contains("| `tiny` | 83 |") && status.contains("| `tiny` (LAMMPS) | 83 |"),
        "{status}"
    );
    let other = scene
        .replace("box = 6.0", "box = 7.0")
        .replace("\"tiny\"", "\"other\"");
    std::fs::write(p.join("models/dem_other.toml"), other).unwrap();
    let r = crate::common::granlat(
        p,
        &[
            "dem",
            "models/dem_other.toml",
            "--from-lammps",
            "deck",
            "--out",
            "o",
        ],
    );
    assert!(
        r.code == Some(1) && r.stderr.contains("another scene") && r.stderr.lines().count() == 1,
        "{}",
        r.stderr
    );
}
