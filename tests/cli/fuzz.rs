//! Bounded fuzzing of every reader of user input: the lattice and DEM scene parsers, the
//! trajectory reader and the frame reader get thousands of mutated inputs (bytes flipped,
//! inserted, deleted, lines duplicated or cut, numbers replaced by extremes) from a fixed
//! seed, within a few seconds. The contract: no panic, and every refusal is one line.

use crate::common;
use common::GOOD_SCENE;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// A small deterministic generator (xorshift64*).
struct Gen(u64);

impl Gen {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const TOKENS: [&str; 14] = [
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-0",
    "0",
    "1e-320",
    "\"\"",
    "[",
    "]",
    "=",
    "\n[x]\n",
    "18446744073709551616",
    "\u{0}",
];

/// One mutation of `input`.
fn mutate(g: &mut Gen, input: &[u8]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..1 + g.below(3) {
        let at = g.below(v.len() + 1);
        match g.below(6) {
            0 if !v.is_empty() => {
                let i = g.below(v.len());
                v[i] ^= 1 << g.below(8);
            }
            1 => {
                let t = TOKENS[g.below(TOKENS.len())].as_bytes();
                v.splice(at..at, t.iter().copied());
            }
            2 if at < v.len() => {
                let end = (at + 1 + g.below(8)).min(v.len());
                v.drain(at..end);
            }
            3 => v.truncate(at),
            4 => {
                // Replace a number by an extreme.
                if let Some(i) = (at..v.len()).find(|&i| v[i].is_ascii_digit()) {
                    let end = (i..v.len())
                        .find(|&j| !v[j].is_ascii_digit() && v[j] != b'.')
                        .unwrap_or(v.len());
                    let t = TOKENS[g.below(7)].as_bytes();
                    v.splice(i..end, t.iter().copied());
                }
            }
            _ => {
                let line_end = (at..v.len()).find(|&i| v[i] == b'\n').unwrap_or(v.len());
                let line: Vec<u8> = v[at.min(line_end)..line_end].to_vec();
                v.splice(line_end..line_end, line);
            }
        }
    }
    v
}

/// Run `check` on mutations of `seed_input` for at most `budget` or `max` cases.
fn fuzz(seed_input: &[u8], seed: u64, max: usize, budget: Duration, check: impl Fn(&[u8])) {
    let mut g = Gen(seed);
    let start = Instant::now();
    let mut n = 0;
    while n < max && start.elapsed() < budget {
        let input = mutate(&mut g, seed_input);
        let r = catch_unwind(AssertUnwindSafe(|| check(&input)));
        assert!(
            r.is_ok(),
            "panic on input {:?}",
            String::from_utf8_lossy(&input)
        );
        n += 1;
    }
    assert!(n >= 100, "only {n} cases in the time budget");
}

fn one_line(e: &str) {
    assert!(!e.contains('\n') && !e.is_empty(), "not one line: {e:?}");
}

const DEM: &str = "name = \"d\"\n[dem.grains]\ndiameter_mm = 1.0\nrestitution = 0.5\nrestitution_law = \"bizon\"\n[dem.plate]\ngamma = 2.5\ndrive_hz = 20.0\n[dem.layer]\ndepth = 2.0\nbox = 6.0\n[dem.run]\nperiods = 4\nsettle = 2.0\nstrobe_start = 1\n[dem.imprint]\namplitude = 0.5\n";

#[test]
fn the_scene_parsers_never_panic() {
    let sweep = format!("{GOOD_SCENE}[forcing]\nrate_hz = 2.0\ndepth = 0.1\n[run]\nduration = 2.0\nsample_hz = 8.0\n[sweep]\nkey = \"damping.rate\"\nvalues = [0.1, 2]\n");
    fuzz(sweep.as_bytes(), 1, 4000, Duration::from_secs(4), |b| {
        let text = String::from_utf8_lossy(b);
        if let Err(e) = granlat::scene::Scene::from_toml_str(&text, "f.toml") {
            one_line(&e.to_string());
        }
    });
    fuzz(DEM.as_bytes(), 2, 4000, Duration::from_secs(4), |b| {
        let text = String::from_utf8_lossy(b);
        match granlat::dem::scene::DemScene::from_toml_str(&text, "f.toml") {
            Err(e) => one_line(&e.to_string()),
            // An accepted scene must also give its derived quantities without a panic.
            Ok(s) => {
                let _ = (s.grain_count(), s.step(), s.box_side(), s.f_star());
            }
        }
    });
}

#[test]
fn the_trajectory_and_frame_readers_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let n = 4;
    let traj = granlat::trajectory::Trajectory {
        size: n,
        spacing: 1.0,
        boundary: granlat::scene::Boundary::Periodic,
        sample_hz: 8.0,
        source: "fuzz".into(),
        sites: (0..n * n)
            .map(|s| [(s / n) as f64, (s % n) as f64])
            .collect(),
        displacements: vec![0.01; 8 * n * n * 2],
        velocities: Some(vec![0.0; 8 * n * n * 2]),
        extra: Default::default(),
    };
    let good = dir.path().join("good");
    traj.write(&good).unwrap();
    for (k, file) in ["meta.json", "displacements.npy", "sites.npy"]
        .iter()
        .enumerate()
    {
        let bytes = std::fs::read(good.join(file)).unwrap();
        let case = dir.path().join(format!("case{k}"));
        std::fs::create_dir_all(&case).unwrap();
        for f in [
            "meta.json",
            "displacements.npy",
            "sites.npy",
            "velocities.npy",
        ] {
            std::fs::copy(good.join(f), case.join(f)).unwrap();
        }
        fuzz(&bytes, 10 + k as u64, 600, Duration::from_secs(2), |b| {
            std::fs::write(case.join(file), b).unwrap();
            if let Err(e) = granlat::trajectory::Trajectory::read(&case) {
                one_line(&e.to_string());
            }
        });
    }
    // Frames: a rendered 16-bit PNG, mutated.
    let cam = granlat::imaging::render::Camera {
        pixels: 32,
        ..Default::default()
    };
    let png = granlat::imaging::encode_png(
        &granlat::imaging::render::render_frame(&traj, 0, &cam),
        true,
    );
    let f = dir.path().join("frame_00000.png");
    fuzz(&png, 20, 800, Duration::from_secs(2), |b| {
        std::fs::write(&f, b).unwrap();
        if let Err(e) = granlat::imaging::read_frame(&f) {
            one_line(&e.to_string());
        }
    });
}
