//! LAMMPS interchange: an input deck equivalent to a DEM scene (for MPI runs on a
//! cluster), and a reader of LAMMPS text dumps of grains (`id type x y z radius`, the
//! radius column by any name; the dump itself is read by [`crate::import::lammps`]).
//!
//! The deck uses `units lj` with granlat's internal units (d = 1, g = 1, m of a grain of
//! diameter d = 1, so density 6/π), `pair_style gran/hooke/history` (or hertz) with the
//! same k_n, k_t, γ_n, γ_t, μ as [`super::contact`], `fix nve/sphere`, `fix gravity`,
//! and the plate as `fix wall/gran ... zplane ... wiggle`. LAMMPS's wiggle moves the
//! wall as z₀ + A(1 − cos ωt′); with z₀ = −A this is granlat's A sin ωt at t = t′ − T/4,
//! and both start the drive there (plate at its lowest point, at rest, where the bed
//! settled). A friction switch re-creates the wall fix at a whole number of
//! LAMMPS periods (LAMMPS restarts the wiggle clock there, so the phase is continuous),
//! i.e. at the plate's lowest point T/4 before granlat's switch time; steps per period
//! are rounded, a phase slip below one step. Strobe dumps are written every 2T (rounded to whole steps).
//! A frequency-modulated plate moves as a plane region driven by variables instead
//! (`region_drive`), its strobes locked to the plate's phase as granlat's camera is.

use super::scene::{ContactModel, DemScene, Sides};
use super::Bed;
use std::f64::consts::PI;
use std::fmt::Write;

/// The deck: `in.granlat` and `grains.data`.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// The LAMMPS input script.
    pub input: String,
    /// The data file it reads.
    pub data: String,
    /// What the deck cannot express and what it runs instead (one line each; also in
    /// the deck's header). Empty when the deck is the scene's physics exactly.
    pub notes: Vec<String>,
}

/// What LAMMPS's `gran/hooke/history` cannot express of a scene, one line each.
fn inexpressible(scene: &DemScene) -> Vec<String> {
    use super::scene::RestitutionLaw;
    let mut notes = Vec::new();
    for (what, law, e0) in [
        (
            "grain–grain",
            scene.dem.grains.restitution_law,
            scene.grain_restitution(),
        ),
        (
            "grain–plate",
            scene.dem.plate.restitution_law,
            scene.plate_restitution(),
        ),
    ] {
        if law == RestitutionLaw::Bizon {
            notes.push(format!(
                "{what} restitution_law = \"bizon\" (e depends on the impact speed) has no LAMMPS gran/hooke/history form: the deck uses the constant e0 = {e0} of fast impacts"
            ));
        }
    }
    notes
}

/// The deck for `scene`, starting from the grains of `sys` (poured, not yet settled).
pub fn deck(scene: &DemScene, sys: &Bed) -> Deck {
    let p = &sys.params;
    let d = &scene.dem;
    let periodic = p.sides == Sides::Periodic;
    let mut data = String::new();
    // Atoms in grain-id order (LAMMPS id = grain id + 1).
    let (x, r, v, w) = (sys.positions(), sys.radii(), sys.velocities(), sys.spins());
    let zmax = x.iter().map(|x| x[2]).fold(0.0, f64::max);
    let _ = writeln!(
        data,
        "granlat export of scene {} (LAMMPS data, atom_style sphere)\n",
        scene.name
    );
    let _ = writeln!(data, "{} atoms\n1 atom types\n", sys.len());
    let _ = writeln!(data, "0 {:.17e} xlo xhi\n0 {:.17e} ylo yhi", p.lx, p.ly);
    let _ = writeln!(
        data,
        "{:.17e} {:.17e} zlo zhi\n",
        -p.amplitude - 1.0,
        zmax + 2.0
    );
    let _ = writeln!(data, "Atoms # sphere\n");
    let rho = 6.0 / PI;
    for (i, (x, r)) in x.iter().zip(&r).enumerate() {
        let _ = writeln!(
            data,
            "{} 1 {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
            i + 1,
            2.0 * r,
            rho,
            x[0],
            x[1],
            x[2]
        );
    }
    let _ = writeln!(data, "\nVelocities\n");
    for (i, (v, w)) in v.iter().zip(&w).enumerate() {
        let _ = writeln!(
            data,
            "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
            i + 1,
            v[0],
            v[1],
            v[2],
            w[0],
            w[1],
            w[2]
        );
    }
    let style = match p.contact {
        ContactModel::Hooke => "hooke/history",
        ContactModel::Hertz => "hertz/history",
    };
    let g = &p.grain;
    let pl = &p.plate;
    let period = 2.0 * PI / p.omega;
    let per = (period / p.dt).round().max(1.0) as u64;
    let settle = scene.settle_steps(p.dt);
    // The drive runs from granlat's t = −T/4 (the plate at its lowest point) to its end
    // at t = periods · T, as granlat's does.
    let total = ((d.run.periods + 0.25) * per as f64).round() as u64;
    let wall = |mu: f64, wiggle: bool| {
        let mut s = format!(
            "fix plate all wall/gran {style} {:.17e} {:.17e} {:.17e} {:.17e} {mu} 1 zplane {} NULL",
            pl.kn, pl.kt, pl.gamma_n, pl.gamma_t, -p.amplitude
        );
        if wiggle {
            let _ = write!(s, " wiggle z {:.17e} {:.17e}", p.amplitude, period);
        }
        s
    };
    let notes = inexpressible(scene);
    let mut inp = String::new();
    let _ = writeln!(
        inp,
        "# LAMMPS deck written by granlat for scene {}",
        scene.name
    );
    let _ = writeln!(
        inp,
        "# run in this folder: lmp -in in.granlat (one core), or mpirun -np N lmp -in in.granlat (N MPI ranks)"
    );
    for n in &notes {
        let _ = writeln!(inp, "# NOT THE SAME PHYSICS: {n}");
    }
    let _ = writeln!(
        inp,
        "# units: d = 1, g = 1, m(d) = 1, time sqrt(d/g) = {:.6e} s; Γ = {}, f_d = {} Hz",
        scene.time_unit_s(),
        d.plate.acceleration,
        d.plate.drive_hz
    );
    if p.modulation.is_none() {
        let _ = writeln!(inp, "# plate: wiggle z0 + A(1 - cos ωt') with z0 = -A equals granlat's A sin ωt at t = t' - T/4");
    }
    let _ = writeln!(inp, "units lj\natom_style sphere\ndimension 3");
    let _ = writeln!(inp, "boundary {} m", if periodic { "p p" } else { "f f" });
    let _ = writeln!(
        inp,
        "newton off\ncomm_modify vel yes\nread_data grains.data"
    );
    let _ = writeln!(
        inp,
        "neighbor {} bin\nneigh_modify delay 0 every 1 check yes",
        p.skin
    );
    let _ = writeln!(
        inp,
        "pair_style gran/{style} {:.17e} {:.17e} {:.17e} {:.17e} {} 1\npair_coeff * *",
        g.kn, g.kt, g.gamma_n, g.gamma_t, g.mu
    );
    let _ = writeln!(inp, "timestep {:.17e}", p.dt);
    let _ = writeln!(
        inp,
        "fix integrate all nve/sphere\nfix weight all gravity 1.0 vector 0 0 -1"
    );
    if !periodic {
        let side = format!(
            "{:.17e} {:.17e} {:.17e} {:.17e} {} 1",
            pl.kn, pl.kt, pl.gamma_n, pl.gamma_t, g.mu
        );
        let _ = writeln!(
            inp,
            "fix sidex all wall/gran {style} {side} xplane 0.0 {:.17e}",
            p.lx
        );
        let _ = writeln!(
            inp,
            "fix sidey all wall/gran {style} {side} yplane 0.0 {:.17e}",
            p.ly
        );
    }
    let _ = writeln!(
        inp,
        "thermo {}\nthermo_style custom step time ke atoms",
        per
    );
    let _ = writeln!(
        inp,
        "# settle on the plate at rest\n{}\nrun {settle}\nwrite_dump all custom settled.dump id type x y z radius modify sort id\nunfix plate",
        wall(d.plate.friction, false)
    );
    if let Some(m) = p.modulation {
        let coeffs = format!(
            "{style} {:.17e} {:.17e} {:.17e} {:.17e}",
            pl.kn, pl.kt, pl.gamma_n, pl.gamma_t
        );
        region_drive(&mut inp, scene, p, m, &coeffs, [per, settle, total]);
        return Deck {
            input: inp,
            data,
            notes,
        };
    }
    let _ = writeln!(inp, "# drive\n{}", wall(d.plate.friction, true));
    let _ = writeln!(
        inp,
        "# the plate's height, granlat's A sin ωt at t = t' - T/4: -A cos ωt', t' the time since the drive began\nvariable zp equal {:.17e}*cos({:.17e}*(step-{settle}))",
        -p.amplitude,
        p.omega * p.dt
    );
    trace(&mut inp, scene, p, per);
    // Strobe k at granlat's t = (start + φ/360 + 2k) T, i.e. LAMMPS's t' = t + T/4
    // after the drive began (LAMMPS counts steps from the start of the settling).
    let phase = (d.run.strobe_phase_deg / 360.0).rem_euclid(1.0) + 0.25;
    let first = settle + ((d.run.strobe_start + phase) * per as f64).round() as u64;
    if first <= settle + total {
        let _ = writeln!(
        inp,
        "variable strobe equal stride({first},{},{})\ndump strobe all custom {} dump.strobe id type x y z radius\ndump_modify strobe sort id every v_strobe",
        // The limit lies past the run's end, so stride always has a next strobe.
        settle + total + 4 * per,
        2 * per,
        2 * per
    );
    }
    let switch = d
        .schedule
        .as_ref()
        .map(|s| (s.switch_period.round() as u64 * per).min(total));
    let mut at = 0u64;
    if let Some(sw) = switch {
        if sw > at {
            let _ = writeln!(inp, "run {sw}");
            at = sw;
        }
        let mu = d.schedule.as_ref().map_or(0.0, |s| s.plate_friction_after);
        let _ = writeln!(
            inp,
            "# friction switch (the wiggle clock restarts at a whole period)\nunfix plate\n{}",
            wall(mu, true)
        );
    }
    if total > at {
        let _ = writeln!(inp, "run {}", total - at);
    }
    Deck {
        input: inp,
        data,
        notes,
    }
}

/// The drive of a frequency-modulated plate: the plate a plane region moved by equal-style
/// variables that evaluate granlat's z_p(t) = A(t) sin φ(t) ([`super::Params::plate_z`]) at
/// granlat's drive time t = LAMMPS's time since the drive began − T/4, with
/// `fix wall/gran/region` (its wall velocity LAMMPS's finite difference of the region's
/// displacement per step, where granlat takes ż_p exactly); the friction switch at
/// granlat's switch step; strobes where the plate's phase reaches ω t_k
/// ([`super::driver::Driver::strobe_at`]), each appended to dump.strobe by `write_dump` at
/// its step, the drive run in pieces between them.
fn region_drive(
    inp: &mut String,
    scene: &DemScene,
    p: &super::Params,
    m: super::Modulation,
    coeffs: &str,
    [per, settle, total]: [u64; 3],
) {
    let d = &scene.dem;
    let quarter = 0.5 * PI / p.omega;
    let amplitude = if m.hold_gamma {
        format!("{:.17e}*({:.17e}/v_dphi)^2", p.amplitude, p.omega)
    } else {
        format!("{:.17e}", p.amplitude)
    };
    let _ = writeln!(
        inp,
        "# drive: a frequency-modulated plate (phase φ = ωt + (Ω_s/Ω_r)(1 − cos Ω_r(t − t₀)) after t₀, {}), a plane region moved by variables; t = LAMMPS time since the drive began − T/4\n\
         # the wall's velocity is LAMMPS's finite difference of the region's displacement per step (granlat takes dz_p/dt exactly)\n\
         variable tg equal time-{:.17e}\nvariable on equal v_tg>{:.17e}\nvariable x equal {:.17e}*(v_tg-{:.17e})\n\
         variable phi equal {:.17e}*v_tg+v_on*{:.17e}*(1-cos(v_x))\nvariable dphi equal {:.17e}+v_on*{:.17e}*sin(v_x)\n\
         variable zp equal {amplitude}*sin(v_phi)\nregion plate plane 0 0 0 0 0 1 side in move NULL NULL v_zp units box",
        if m.hold_gamma { "Γ held: A ∝ 1/φ̇²" } else { "A held" },
        settle as f64 * p.dt + quarter,
        m.start,
        m.rate,
        m.start,
        p.omega,
        m.swing / m.rate,
        p.omega,
        m.swing
    );
    let wall = |mu: f64| format!("fix plate all wall/gran/region {coeffs} {mu} 1 region plate");
    let _ = writeln!(inp, "{}", wall(d.plate.friction));
    trace(inp, scene, p, per);
    // Steps (counted from the start of the settling) of granlat's drive time t.
    let step = |t: f64| settle + ((t + quarter) / p.dt).round().max(0.0) as u64;
    let end = settle + total;
    let driver = super::driver::Driver::new(&scene.timetable(p.dt));
    let mut events: Vec<(u64, Option<f64>)> = (0..driver.strobe_count())
        .map(|k| (step(driver.strobe_at(k, p)), None))
        .filter(|e| e.0 <= end)
        .collect();
    if let Some(s) = &d.schedule {
        let t = s.switch_period * 2.0 * PI / p.omega;
        events.push((step(t).min(end), Some(s.plate_friction_after)));
    }
    // The switch before a strobe at the same step (the state is the same either way).
    events.sort_by_key(|e| (e.0, e.1.is_none()));
    let (mut at, mut dumped) = (settle, false);
    for (k, mu) in events {
        if k > at {
            let _ = writeln!(inp, "run {} post no", k - at);
            at = k;
        }
        match mu {
            Some(mu) => {
                let _ = writeln!(inp, "# friction switch\nunfix plate\n{}", wall(mu));
            }
            None => {
                let _ = writeln!(
                    inp,
                    "write_dump all custom dump.strobe id type x y z radius modify sort id{}",
                    if dumped { " append yes" } else { "" }
                );
                dumped = true;
            }
        }
    }
    if end > at {
        let _ = writeln!(inp, "run {}", end - at);
    }
}

/// The file the deck's trace goes to, in the deck's folder (written by its `fix ave/time`,
/// read by [`parse_trace`]).
pub const TRACE_FILE: &str = "trace.lammps";

/// The deck's trace of the drive, granlat's trace.csv quantities every
/// `per / trace_per_period` steps (rounded) into [`TRACE_FILE`] by `fix ave/time`:
/// the step, the plate height `v_zp`, the centre of mass's height, the translational
/// kinetic energy per grain, its horizontal part, the vertical part
/// about the centre of mass's motion Σ ½ m (v_z − V_z)², the rotational part Σ ½ I ω²
/// (I = 2/5 m r², LAMMPS's), each per grain, the plate's load Σ k_n δ over the weight
/// Σ m g (δ = r − (z − z_p) of the grains touching it: the spring part, as granlat's),
/// and the largest plate overlap — each as granlat's [`super::Agitation`] defines it.
fn trace(inp: &mut String, scene: &DemScene, p: &super::Params, per: u64) {
    let every = (per as f64 / scene.dem.run.trace_per_period as f64)
        .round()
        .max(1.0) as u64;
    let _ = writeln!(
        inp,
        "# trace (granlat's trace.csv, per grain in m g d): step, plate z, COM z, translational KE, horizontal KE, vertical KE about the COM, rotational KE, plate load / weight, largest plate overlap\n\
         variable vcz equal vcm(all,z)\nvariable zc equal xcm(all,z)\nvariable n equal count(all)\n\
         variable kh atom 0.5*mass*(vx*vx+vy*vy)\nvariable kv atom 0.5*mass*(vz-v_vcz)^2\nvariable kz atom 0.5*mass*vz*vz\n\
         compute rad all property/atom radius\nvariable dp atom (c_rad-(z-v_zp))*((z-v_zp)<c_rad)\n\
         compute sums all reduce sum v_kh v_kv v_kz v_dp\ncompute most all reduce max v_dp\ncompute rot all erotate/sphere\n\
         variable ke equal (c_sums[1]+c_sums[3])/v_n\nvariable h equal c_sums[1]/v_n\nvariable v equal c_sums[2]/v_n\nvariable r equal c_rot/v_n\n\
         variable load equal {:.17e}*c_sums[4]/({:.17e}*mass(all))\nvariable od equal c_most*(c_most>0)\n\
         fix trace all ave/time {every} 1 {every} v_zp v_zc v_ke v_h v_v v_r v_load v_od file {TRACE_FILE} format \" %.15g\"",
        p.plate.kn, p.gravity
    );
}

/// The columns of [`TRACE_FILE`] after the step, in order.
const TRACE_COLUMNS: [&str; 8] = [
    "v_zp", "v_zc", "v_ke", "v_h", "v_v", "v_r", "v_load", "v_od",
];

/// The deck's trace ([`TRACE_FILE`]'s text) as granlat's trace rows: the drive time
/// t = (step − `settle`)·dt − T/4 (`quarter` = T/4, in √(d/g)), the plate height, the
/// centre of mass, and the agitation ([`super::Agitation`]; the grain–grain overlap is
/// not traced: NaN); a modulated drive's instantaneous frequency from `p`. Errors name
/// the line.
pub fn parse_trace(
    text: &str,
    p: &super::Params,
    settle: u64,
    quarter: f64,
) -> Result<Vec<super::driver::TraceRow>, crate::import::ImportError> {
    use crate::import::ImportError::Table;
    let mut header = false;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if let Some(names) = line.strip_prefix("# TimeStep") {
            let names: Vec<&str> = names.split_whitespace().collect();
            if names != TRACE_COLUMNS {
                return Err(Table {
                    line: k + 1,
                    reason: format!(
                        "columns {names:?}, where this granlat's deck traces {TRACE_COLUMNS:?}: export the deck again (granlat dem SCENE --export-lammps DIR) and rerun it"
                    ),
                });
            }
            header = true;
            continue;
        }
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |reason: String| Table {
            line: k + 1,
            reason,
        };
        if !header {
            return Err(bad(
                "a trace row before the `# TimeStep ...` header: not a granlat deck's trace".into(),
            ));
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() != 1 + TRACE_COLUMNS.len() {
            return Err(bad(format!(
                "{} values, where a row has {}",
                w.len(),
                1 + TRACE_COLUMNS.len()
            )));
        }
        let step: u64 = w[0]
            .parse()
            .map_err(|_| bad(format!("step {:?} is not a whole number", w[0])))?;
        let mut v = [0.0; 8];
        for (x, text) in v.iter_mut().zip(&w[1..]) {
            *x = text
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{text:?} is not a finite number")))?;
        }
        let time = step.saturating_sub(settle) as f64 * p.dt - quarter;
        rows.push(super::driver::TraceRow {
            time,
            plate_z: v[0],
            com_z: v[1],
            kinetic_per_grain: v[2],
            drive_omega: p.modulation.map(|_| p.plate_phase(time).1),
            agitation: Some(super::Agitation {
                horizontal: v[3],
                vertical: v[4],
                rotational: v[5],
                plate_load: v[6],
                max_overlap: f64::NAN,
                max_plate_overlap: v[7],
            }),
        });
    }
    Ok(rows)
}

/// One `run` as LAMMPS's log accounts for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopTime {
    /// Wall seconds of the run's loop.
    pub seconds: f64,
    /// MPI ranks.
    pub ranks: u64,
    /// Steps run.
    pub steps: u64,
}

/// The run a log line `Loop time of T on P procs for N steps with M atoms` accounts for;
/// None for any other line.
pub fn loop_time(line: &str) -> Option<LoopTime> {
    let w: Vec<&str> = line
        .strip_prefix("Loop time of ")?
        .split_whitespace()
        .collect();
    Some(LoopTime {
        seconds: w.first()?.parse().ok()?,
        ranks: w.get(2)?.parse().ok()?,
        steps: w.get(5)?.parse().ok()?,
    })
}

/// One frame of a LAMMPS text dump.
#[derive(Debug, Clone, PartialEq)]
pub struct DumpFrame {
    /// The LAMMPS step.
    pub timestep: u64,
    /// Box bounds (lo, hi) in x, y, z.
    pub bounds: [[f64; 2]; 3],
    /// Atom ids.
    pub id: Vec<u64>,
    /// Positions.
    pub x: Vec<[f64; 3]>,
    /// Radii.
    pub radius: Vec<f64>,
}

/// Parse a LAMMPS text dump of grains with columns id, x, y, z and a radius column
/// named `radius` (`radius` as the deck dumps it, or any per-atom name, e.g. `v_rad`),
/// in any order, others ignored. Errors name the line.
pub fn parse_dump(text: &str, radius: &str) -> Result<Vec<DumpFrame>, crate::import::ImportError> {
    let fix = format!("dump id type x y z {radius}");
    let one =
        |s: &crate::import::lammps::Snapshot| -> Result<DumpFrame, crate::import::ImportError> {
            let [ci, cx, cy, cz] = ["id", "x", "y", "z"].map(|c| s.column(c, &fix));
            let (ci, cx, cy, cz) = (ci?, cx?, cy?, cz?);
            let cr = s.column_or(radius, &fix, Some(crate::remedy::Remedy::RadiusColumn))?;
            let n = s.atoms();
            let mut f = DumpFrame {
                timestep: s.timestep,
                bounds: s.bounds,
                id: Vec::with_capacity(n),
                x: Vec::with_capacity(n),
                radius: Vec::with_capacity(n),
            };
            for a in 0..n {
                let r = s.value(a, cr)?;
                if r <= 0.0 {
                    return Err(crate::import::ImportError::Table {
                        line: s.atom_line(a),
                        reason: format!("radius {r} must be > 0"),
                    });
                }
                f.id.push(s.value(a, ci)? as u64);
                f.x.push([s.value(a, cx)?, s.value(a, cy)?, s.value(a, cz)?]);
                f.radius.push(r);
            }
            Ok(f)
        };
    crate::import::lammps::parse(text).and_then(|snaps| snaps.iter().map(one).collect())
}

/// Height maps of a LAMMPS dump's frames (the dump's text), for the strobe → image →
/// lattice pipe: `estimate` (as the DEM's camera) with heights above the lowest grain
/// bottom, `ppd` pixels per d, white at `full_scale` d, periodic in x and y; the radii in
/// the column named `radius` ([`parse_dump`]).
pub fn height_maps(
    text: &str,
    ppd: f64,
    full_scale: f64,
    estimate: super::camera::HeightEstimate,
    radius: &str,
) -> Result<Vec<crate::imaging::Frame>, crate::import::ImportError> {
    let dump = parse_dump(text, radius)?;
    Ok(dump
        .iter()
        .map(|f| {
            let [bx, by, _] = f.bounds;
            let x: Vec<[f64; 3]> =
                f.x.iter()
                    .map(|p| [p[0] - bx[0], p[1] - by[0], p[2]])
                    .collect();
            let z_ref = x
                .iter()
                .zip(&f.radius)
                .map(|(p, r)| p[2] - r)
                .fold(f64::INFINITY, f64::min);
            let view = super::camera::View {
                lx: bx[1] - bx[0],
                ly: by[1] - by[0],
                periodic: true,
                z_ref,
            };
            match estimate {
                super::camera::HeightEstimate::Top => {
                    super::camera::height_map_of(&x, &f.radius, &view, ppd, full_scale)
                }
                super::camera::HeightEstimate::Column => {
                    super::camera::column_map_of(&x, &f.radius, &view, ppd, full_scale)
                }
            }
        })
        .collect())
}
