//! The DEM's fast neighbour machinery against its slow, obviously-correct twins:
//! the cell-list Verlet list equals the O(N²) scan of all pairs (minimum image with
//! periodic sides), and a trajectory computed with a thin skin (frequent rebuilds,
//! tangential histories carried across them, the relative-displacement rebuild
//! criterion) equals, to the last bit, the one computed with a skin so large that the
//! list holds every pair and is never rebuilt. The law: a Verlet list is exact as long
//! as no pair outside it can touch, so the forces — and the trajectory — cannot depend
//! on it.

use granlat::dem::{
    neighbor::{Geometry, PairList},
    scene::DemScene,
    Bed,
};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

fn brute_force(geo: &Geometry, x: &[[f64; 3]], r: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let mut pairs = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let mut d = [x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]];
            if geo.periodic {
                d[0] -= geo.lx * (d[0] / geo.lx).round();
                d[1] -= geo.ly * (d[1] / geo.ly).round();
            }
            let rc = r[i] + r[j] + skin;
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    pairs
}

#[test]
fn verlet_list_equals_the_scan_of_all_pairs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for periodic in [true, false] {
        for (n, lx, ly, height) in [
            (400, 9.0, 7.0, 3.0),
            (60, 2.5, 11.0, 20.0),
            (3, 1.0, 1.0, 1.0),
        ] {
            let geo = Geometry { lx, ly, periodic };
            let mut x: Vec<[f64; 3]> = (0..n)
                .map(|_| {
                    [
                        rng.random::<f64>() * lx,
                        rng.random::<f64>() * ly,
                        rng.random::<f64>() * height,
                    ]
                })
                .collect();
            // Grains on the box edges, where the minimum image matters, and one stray far up.
            x[0] = [0.0, 0.0, 0.5];
            x[1] = [lx - 1e-9, ly - 1e-9, 0.5];
            x[2][2] = 1e3;
            let r: Vec<f64> = (0..n).map(|_| 0.4 + 0.2 * rng.random::<f64>()).collect();
            for skin in [0.0, 0.15, 0.6] {
                let list = PairList::build(&geo, &x, &r, skin);
                let mut got: Vec<(u32, u32)> = (0..n)
                    .flat_map(|i| list.row(i).iter().map(move |&j| (i as u32, j)))
                    .collect();
                for i in 0..n {
                    assert!(
                        list.row(i).windows(2).all(|w| w[0] < w[1]),
                        "row {i} unsorted"
                    );
                }
                let want = brute_force(&geo, &x, &r, skin);
                assert_eq!(
                    list.len(),
                    want.len(),
                    "n {n} periodic {periodic} skin {skin}"
                );
                got.sort_unstable();
                assert_eq!(got, want, "n {n} periodic {periodic} skin {skin}");
                // The reverse incidence lists every pair once, under its second member,
                // by increasing id of the first (the ids of `build` are the indices): the
                // order in which a grain sums its pairs.
                for j in 0..n {
                    for &p in list.reverse(j) {
                        assert_eq!(list.second[p as usize] as usize, j);
                    }
                    let firsts: Vec<u32> = list
                        .reverse(j)
                        .iter()
                        .map(|&p| list.first[p as usize])
                        .collect();
                    assert!(
                        firsts.windows(2).all(|w| w[0] < w[1]),
                        "reverse row {j} not by first member: {firsts:?}"
                    );
                }
                let reversed: usize = (0..n).map(|j| list.reverse(j).len()).sum();
                assert_eq!(reversed, list.len());
            }
        }
    }
}

#[test]
fn rows_and_reverse_rows_follow_the_ids_whatever_the_memory_order() {
    // Grains whose ids are a shuffle of their memory slots (a bed sorted by cell): each
    // row is ordered by the partners' ids, each reverse row by the first members' ids,
    // and the pairs are those of the scan of all pairs — the order in which a grain
    // sums its forces depends on the ids alone.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let (n, l) = (900, 12.0);
    let geo = Geometry {
        lx: l,
        ly: l,
        periodic: true,
    };
    let x: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            [
                rng.random::<f64>() * l,
                rng.random::<f64>() * l,
                rng.random::<f64>() * 4.0,
            ]
        })
        .collect();
    let r: Vec<f64> = (0..n).map(|_| 0.45 + 0.1 * rng.random::<f64>()).collect();
    let mut id: Vec<u32> = (0..n as u32).collect();
    for k in (1..n).rev() {
        id.swap(k, rng.random_range(0..=k));
    }
    let mut pos = vec![0u32; n];
    for (k, &i) in id.iter().enumerate() {
        pos[i as usize] = k as u32;
    }
    let cells = granlat::dem::neighbor::Cells::new(&geo, &x, &r, 0.3, &pos);
    let list = PairList::build_in(&geo, &cells, &x, &r, &id);
    let mut got: Vec<(u32, u32)> = Vec::new();
    for i in 0..n {
        let ids: Vec<u32> = list.row(i).iter().map(|&j| id[j as usize]).collect();
        assert!(ids.windows(2).all(|w| w[0] < w[1]), "row {i} not by id");
        assert!(ids.iter().all(|&k| k > id[i]), "row {i} holds a smaller id");
        let firsts: Vec<u32> = list
            .reverse(i)
            .iter()
            .map(|&p| id[list.first[p as usize] as usize])
            .collect();
        assert!(
            firsts.windows(2).all(|w| w[0] < w[1]),
            "reverse row {i} not by id"
        );
        for &j in list.row(i) {
            let (a, b) = (i.min(j as usize), i.max(j as usize));
            got.push((a as u32, b as u32));
        }
    }
    let reversed: usize = (0..n).map(|j| list.reverse(j).len()).sum();
    assert_eq!(reversed, list.len());
    got.sort_unstable();
    assert_eq!(got, brute_force(&geo, &x, &r, 0.3));
}

fn shaken_bed_sides(skin: f64, steps: usize, sides: &str) -> Bed {
    let sc = DemScene::from_toml_str(
        &format!(
            "name = \"lists\"\n[dem.grains]\ndiameter_mm = 1.0\npolydispersity = 0.1\n\
             [dem.plate]\ngamma = 3.0\ndrive_hz = 25.0\n[dem.layer]\ndepth = 3.0\nbox = 14.0\n\
             sides = \"{sides}\"\n[dem.run]\nperiods = 1\n"
        ),
        "lists",
    )
    .unwrap();
    let mut p = sc.params();
    p.skin = skin;
    let mut s = Bed::poured(p, sc.grain_count(), 0.1, 3).unwrap();
    s.start_drive();
    for _ in 0..steps {
        s.step().unwrap();
    }
    s
}

/// Law: the forces never depend on when the list is rebuilt, only the cost does — and
/// the list the engine keeps (rebuilt when a pair may be missing, D₁ + D₂ ≥ skin, unless
/// the exact check of the hot grains finds every touching pair listed) is complete at
/// every step: the trajectory equals the one with every pair listed, to the bit, with
/// periodic sides and with walls. The thin skin makes the check run hundreds of times.
#[test]
fn trajectory_does_not_depend_on_the_verlet_skin() {
    for sides in ["periodic", "walls"] {
        skin_does_not_matter(sides);
    }
}

fn skin_does_not_matter(sides: &str) {
    // Half a drive period: the bed is lifted, thrown and lands, grains slide and roll
    // (tangential histories), and the thin skin forces many rebuilds.
    let steps = 1200;
    // More than 512 grains: the sweeps and the history carry split into tasks.
    let thin = shaken_bed_sides(0.02, steps, sides);
    let c = thin.cost();
    assert!(
        c.checks > 100,
        "{sides}: the check of the hot grains ran {} times",
        c.checks
    );
    assert!(c.builds > 50, "{sides}: {} builds", c.builds);
    // A skin larger than the box: every pair is in the list from the start.
    let all = shaken_bed_sides(20.0, steps, sides);
    let n = thin.len();
    assert!(n > 600, "{n} grains");
    assert_eq!(
        all.pair_count(),
        n * (n - 1) / 2,
        "the wide list holds every pair"
    );
    assert!(thin.pair_count() < n * 4, "the thin list is local");
    assert_eq!(thin.positions(), all.positions(), "positions differ");
    assert_eq!(thin.velocities(), all.velocities(), "velocities differ");
    assert_eq!(thin.spins(), all.spins(), "spins differ");
}

fn shaken_bed_with(layout: granlat::dem::Layout, sides: &str, steps: usize) -> Bed {
    let sc = DemScene::from_toml_str(
        &format!(
            "name = \"lists\"\n[dem.grains]\ndiameter_mm = 1.0\npolydispersity = 0.1\n\
             [dem.plate]\ngamma = 3.0\ndrive_hz = 25.0\n[dem.layer]\ndepth = 3.0\nbox = 14.0\nsides = \"{sides}\"\n[dem.run]\nperiods = 1\n"
        ),
        "lists",
    )
    .unwrap();
    let mut p = sc.params();
    p.skin = 0.05;
    let mut s = Bed::poured(p, sc.grain_count(), 0.1, 3).unwrap();
    s.set_layout(layout);
    s.start_drive();
    for _ in 0..steps {
        s.step().unwrap();
    }
    s
}

#[test]
fn sorting_the_grains_in_memory_is_invisible() {
    // The law: forces are sums over contacts, oriented and ordered by grain id; where
    // a grain sits in memory only changes the cost. A bed sorted by cell at every list
    // build (the default) and one kept in id order agree to the last bit in every
    // grain's state and every contact's history, with periodic sides and with walls.
    use granlat::dem::Layout;
    for sides in ["periodic", "walls"] {
        let sorted = shaken_bed_with(Layout::SortedByCell, sides, 1500);
        let plain = shaken_bed_with(Layout::IdOrder, sides, 1500);
        assert!(sorted.cost().builds > 20, "{sides}: too few list builds");
        assert_eq!(sorted.positions(), plain.positions(), "{sides}: positions");
        assert_eq!(
            sorted.velocities(),
            plain.velocities(),
            "{sides}: velocities"
        );
        assert_eq!(sorted.spins(), plain.spins(), "{sides}: spins");
        assert_eq!(
            sorted.contact_histories(),
            plain.contact_histories(),
            "{sides}: contact histories"
        );
        assert_eq!(sorted.totals(), plain.totals(), "{sides}: totals");
        assert!(sorted == plain, "{sides}: states differ");
    }
}

#[test]
fn the_sort_keeps_neighbours_close_in_memory() {
    // A bed whose ids are shuffled (as a long-mixed bed's are): in id order a grain's
    // partners sit anywhere in memory (median |i − j| about n/3); sorted by cell they
    // sit within a few rows of cells (median below n/10).
    use granlat::dem::Layout;
    let bed = shaken_bed_with(Layout::IdOrder, "periodic", 1500);
    let (x, v, r) = (bed.positions(), bed.velocities(), bed.radii());
    let mut order: Vec<usize> = (0..x.len()).collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for k in (1..order.len()).rev() {
        order.swap(k, rng.random_range(0..=k));
    }
    let pick = |a: &Vec<[f64; 3]>| order.iter().map(|&k| a[k]).collect::<Vec<_>>();
    let radii = order.iter().map(|&k| r[k]).collect::<Vec<_>>();
    let make =
        |layout| Bed::with_layout(bed.params, pick(&x), pick(&v), radii.clone(), layout).unwrap();
    let (sorted, plain) = (make(Layout::SortedByCell), make(Layout::IdOrder));
    let n = sorted.len();
    let (ds, dp) = (sorted.pair_memory_distance(), plain.pair_memory_distance());
    eprintln!("{n} grains: median memory distance of pairs {ds} (sorted) vs {dp} (shuffled ids)");
    assert!(
        dp * 5 > n,
        "the shuffle did not scatter the ids: {dp} of {n}"
    );
    assert!(ds * 10 < n, "sorted: {ds} of {n}");
}

#[test]
fn the_constant_law_is_the_engine_it_was() {
    // Regression against the engine before the sort by cell and Bizon's law (commit
    // 463efd3, one array order, no per-contact damping): the same shaken bed, 1500
    // steps, gives the same bits. FNV-1a of every grain's x, v, ω (id order), recorded
    // by that engine on this machine's x86-64 (IEEE double, the same libm sin/cos); at
    // that engine's step and dashpot (t_c/30, continuous), which the scene pins.
    use granlat::dem::Layout;
    let fnv = |s: &Bed| {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let (x, v, w) = (s.positions(), s.velocities(), s.spins());
        for i in 0..s.len() {
            for k in 0..3 {
                for c in [x[i][k], v[i][k], w[i][k]] {
                    for b in c.to_bits().to_le_bytes() {
                        h ^= b as u64;
                        h = h.wrapping_mul(0x0000_0100_0000_01b3);
                    }
                }
            }
        }
        h
    };
    for (sides, want) in [
        ("periodic", 0x8a6b_3d17_0cdd_407e_u64),
        ("walls", 0x689e_0c33_dce1_cd5f),
    ] {
        let sc = DemScene::from_toml_str(
            &format!(
                "name = \"lists\"\n[dem.grains]\ndiameter_mm = 1.0\npolydispersity = 0.1\n\
                 [dem.plate]\ngamma = 3.0\ndrive_hz = 25.0\n[dem.layer]\ndepth = 3.0\nbox = 14.0\nsides = \"{sides}\"\n[dem.run]\nperiods = 1\nsteps_per_contact = 30\ndashpot = \"continuous\"\n"
            ),
            "lists",
        )
        .unwrap();
        let mut s = Bed::poured(sc.params(), sc.grain_count(), 0.1, 3).unwrap();
        assert_eq!(s.layout(), Layout::SortedByCell);
        s.start_drive();
        for _ in 0..1500 {
            s.step().unwrap();
        }
        assert_eq!(
            fnv(&s),
            want,
            "{sides}: the state differs from the engine's"
        );
    }
}

#[test]
fn fused_steps_equal_single_steps() {
    // `run` shares one sweep over the grains between the end of a step and the start
    // of the next; its slow twin calls `step` as often. The arithmetic per grain is the
    // same in the same order, so the states agree to the last bit (periodic and walls).
    use granlat::dem::Layout;
    for sides in ["periodic", "walls"] {
        let mut a = shaken_bed_with(Layout::SortedByCell, sides, 0);
        let mut b = a.clone();
        let mut taken = 0;
        a.run(|_| {
            taken += 1;
            taken < 1500
        })
        .unwrap();
        for _ in 0..1500 {
            b.step().unwrap();
        }
        assert_eq!(a.steps, b.steps);
        assert!(a.cost().builds > 20, "{sides}: too few list builds");
        assert!(a == b, "{sides}: run and step differ");
    }
}
