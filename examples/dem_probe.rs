use granlat::dem::scene::DemScene;
use granlat::dem::System;
fn main() {
    let s = DemScene::from_toml_str(
        r#"
name = "p"
[dem.grains]
diameter_mm = 1.0
[dem.plate]
gamma = 3.0
drive_hz = 32.0
[dem.layer]
depth = 4.0
box = 20.0
[dem.run]
periods = 2
"#,
        "p",
    )
    .unwrap();
    let p = s.params();
    let n = s.grain_count();
    println!(
        "n {n} dt {} tc {} A {} omega {}",
        p.dt,
        s.contact_time(),
        p.amplitude,
        p.omega
    );
    let mut sys = System::poured(p, n, 0.0, 1).unwrap();
    sys.stop_drive();
    let t0 = std::time::Instant::now();
    let steps = (15.0 / p.dt) as usize;
    for k in 0..steps {
        sys.step().unwrap();
        if k % (steps / 10) == 0 {
            let t = sys.totals();
            println!(
                "t {:.2} com {:.3} ke {:.3e} pairs {}",
                sys.time,
                t.com_z,
                t.kinetic,
                sys.pair_count()
            );
        }
    }
    let el = t0.elapsed().as_secs_f64();
    println!(
        "settle {el:.2}s  {:.1} ns/particle-step",
        el * 1e9 / (steps * n) as f64
    );
    let zmax = sys.x.iter().map(|x| x[2]).fold(0.0, f64::max);
    println!("com {:.3} (H/2 = 2), zmax {zmax:.2}", sys.totals().com_z);
}
