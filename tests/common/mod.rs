//! Shared helpers for the integration tests: lattices and running the binary.
#![allow(dead_code)]

use granlat::lattice::{Lattice, Springs};
use granlat::scene::Boundary;
use std::path::Path;
use std::process::Command;

/// A lattice with f_BZ = `f_bz` Hz (k1 = m (π f_BZ)²) and k2 = ratio · k1.
pub fn lattice(n: usize, boundary: Boundary, f_bz: f64, ratio: f64, mass: f64) -> Lattice {
    let k1 = mass * (std::f64::consts::PI * f_bz).powi(2);
    Lattice {
        size: n,
        spacing: 1.0,
        mass,
        boundary,
        springs: Springs {
            k1,
            k2: ratio * k1,
            quartic: 0.0,
        },
    }
}

/// Output of one run of the `granlat` binary.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

/// Run `granlat` with `args` in directory `cwd`.
pub fn granlat(cwd: &Path, args: &[&str]) -> Run {
    granlat_env(cwd, args, &[])
}

/// Run `granlat` with extra environment variables.
pub fn granlat_env(cwd: &Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_granlat"))
        .args(args)
        .current_dir(cwd)
        .envs(env.iter().copied())
        .output()
        .expect("the granlat binary runs");
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A valid scene text to mutate.
pub const GOOD_SCENE: &str = r#"
name = "t"
[lattice]
size = 6
spacing = 1.0
mass = 1.0
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.37
"#;

/// [`GOOD_SCENE`] followed by `sections` (e.g. an `[initial]` and a `[run]`) as s.toml in
/// `dir`, simulated into dir/sim (the run must succeed).
pub fn simulated(dir: &Path, sections: &str) {
    std::fs::write(dir.join("s.toml"), format!("{GOOD_SCENE}{sections}")).unwrap();
    let r = granlat(dir, &["simulate", "s.toml", "--out", "sim", "--quiet"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
}

/// `granlat render sim/trajectory --out frames --pixels <pixels>` and `extra`, in `dir`.
pub fn render_frames(dir: &Path, pixels: &str, extra: &[&str]) -> Run {
    let mut args = vec![
        "render",
        "sim/trajectory",
        "--out",
        "frames",
        "--pixels",
        pixels,
    ];
    args.extend_from_slice(extra);
    granlat(dir, &args)
}

/// `len` values uniform in [−amp/2, amp/2) from a xorshift stream seeded by `seed`.
pub fn random_field(len: usize, amp: f64, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9e3779b97f4a7c15) | 1;
    (0..len)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            amp * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect()
}

/// A thermal lattice record for the fit tests: an n x n lattice of the given boundary,
/// f_BZ and k2/k1, damping 0.3 s⁻¹ in a bath of k_B T = 1e-3 m a² s⁻² (noise seed
/// `seed`), started from the bath's equilibrium (seed `start_seed`), strobed at 16 Hz.
pub struct Thermal<'a> {
    pub size: usize,
    pub boundary: &'a str,
    pub f_bz: f64,
    pub ratio: f64,
    pub seed: u64,
    pub start_seed: u64,
    pub duration: f64,
}

impl Thermal<'_> {
    /// The record, by the tier the planner picks or, with `modal`, the exact modal tier.
    pub fn record(&self, modal: bool) -> granlat::trajectory::Trajectory {
        let text = format!(
            "name = \"thermal\"\n[lattice]\nsize = {}\nboundary = \"{}\"\n[coupling]\n\
             f_bz_hz = {}\nnext_nearest_ratio = {}\n[damping]\nrate = 0.3\n[bath]\n\
             temperature = 1e-3\nseed = {}\n[initial]\nthermal = true\nseed = {}\n[run]\n\
             duration = {}\nsample_hz = 16.0\n",
            self.size,
            self.boundary,
            self.f_bz,
            self.ratio,
            self.seed,
            self.start_seed,
            self.duration
        );
        let scene = granlat::scene::Scene::from_toml_str(&text, "thermal").unwrap();
        let mut sim = granlat::simulation::Simulation::from_scene(&scene).unwrap();
        if modal {
            sim.modal = true;
        }
        sim.run(&mut granlat::dynamics::integrate::Recorder::default())
            .unwrap()
            .trajectory
    }
}

/// Whether Debian's LAMMPS (`lmp`) runs here; where it does not, the caller skips, saying
/// so — except under `GRANLAT_REQUIRE_LAMMPS=1` (`.ci/run` sets it), where it fails.
pub fn lammps_available() -> bool {
    if Command::new("lmp").arg("-h").output().is_ok() {
        return true;
    }
    assert!(
        std::env::var_os("GRANLAT_REQUIRE_LAMMPS").is_none(),
        "GRANLAT_REQUIRE_LAMMPS is set but `lmp` does not run: apt-get install lammps"
    );
    eprintln!("SKIPPED: no `lmp` on this machine (apt-get install lammps)");
    false
}

/// Run `lmp -in INPUT` in `dir` (its log in dir/log.lammps, screen output kept for the
/// failure message), failing with LAMMPS's own words if it fails.
pub fn run_lmp(dir: &Path, input: &str) {
    let out = Command::new("lmp")
        .args(["-in", input])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "lmp failed: {} {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A deterministic hash of `k` in [0, 1) (splitmix-style), for shuffles and drops in
/// synthetic inputs.
pub fn unit(k: u64) -> f64 {
    let mut s = k.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    s ^= s >> 29;
    s = s.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    s ^= s >> 32;
    (s >> 11) as f64 / (1u64 << 53) as f64
}
