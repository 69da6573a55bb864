//! Checkpoints: the complete DEM state as bytes, so a killed run resumes bit-identically
//! and another run can start from it.
//!
//! Layout (little endian): the magic `GRANLAT-DEM-CHECKPOINT-3\n`; u64 lengths of the
//! scene fingerprint, the runner's own state (opaque bytes, e.g. JSON) and the physics
//! record (JSON of [`Physics`]: box, grain count, contact laws, drive), and the grain
//! and pair counts; those bytes; then the arrays, every one in grain-id order (time,
//! steps, plate μ, drive flag, positions, velocities, angular velocities, radii, masses,
//! forces, torques, plate and side-wall histories, the positions at the last list build,
//! the pair histories row by row in id order); last, a 64-bit FNV-1a checksum of
//! everything before it. A truncated or altered file fails the checksum and is refused.
//! The memory order is not stored: it is a function of the positions at the last build.
//! The file I/O (write new, then rename) is the caller's.

use super::contact::{History, Law, Restitution};
use super::scene::Sides;
use super::{Bed, Layout};
use serde::{Deserialize, Serialize};

const MAGIC: &[u8] = b"GRANLAT-DEM-CHECKPOINT-3\n";

/// Why a checkpoint cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// Not a checkpoint, or damaged.
    #[error("not a granlat DEM checkpoint of this version, or damaged ({0})")]
    Corrupt(String),
    /// Written for another scene.
    #[error("the checkpoint was written for another scene (or another version of it)")]
    OtherScene,
    /// Its grains cannot continue under this scene (box, count, contact law, drive).
    #[error("the saved state does not fit this scene: {0}")]
    Mismatch(String),
}

/// What a state must share with a scene that continues it: the box, the grains, the
/// contact laws (plate friction aside: the schedule changes it) and the drive frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Physics {
    /// Number of grains.
    pub grains: usize,
    /// Box sides (d).
    pub box_d: [f64; 2],
    /// "periodic" or "walls".
    pub sides: String,
    /// "hooke" or "hertz".
    pub contact: String,
    /// Grain–grain law: k_n, k_t, γ_n, γ_t, μ, and Bizon's slope (0: constant e).
    pub grain_law: [f64; 6],
    /// Grain–plate law: k_n, k_t, γ_n, γ_t, and Bizon's slope (0: constant e).
    pub plate_law: [f64; 5],
    /// Plate angular frequency ω (1/√(d/g)).
    pub omega: f64,
}

fn slope(l: &Law) -> f64 {
    match l.restitution {
        Restitution::Constant => 0.0,
        Restitution::Bizon { slope, .. } => slope,
    }
}

impl Physics {
    /// The record of a system.
    pub fn of(sys: &Bed) -> Physics {
        let p = &sys.params;
        let (g, pl) = (&p.grain, &p.plate);
        Physics {
            grains: sys.len(),
            box_d: [p.lx, p.ly],
            sides: match p.sides {
                Sides::Periodic => "periodic",
                Sides::Walls => "walls",
            }
            .into(),
            contact: if p.hertz { "hertz" } else { "hooke" }.into(),
            grain_law: [g.kn, g.kt, g.gamma_n, g.gamma_t, g.mu, slope(g)],
            plate_law: [pl.kn, pl.kt, pl.gamma_n, pl.gamma_t, slope(pl)],
            omega: p.omega,
        }
    }

    /// Why a state with this record cannot continue as `want` (None: it can).
    pub fn mismatch(&self, want: &Physics) -> Option<String> {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
        if self.grains != want.grains {
            Some(format!(
                "{} grains saved, the scene makes {} (same depth, box and polydispersity)",
                self.grains, want.grains
            ))
        } else if !(close(self.box_d[0], want.box_d[0]) && close(self.box_d[1], want.box_d[1]))
            || self.sides != want.sides
        {
            Some(format!(
                "box {:.3} x {:.3} d ({}) saved, the scene has {:.3} x {:.3} d ({})",
                self.box_d[0], self.box_d[1], self.sides, want.box_d[0], want.box_d[1], want.sides
            ))
        } else if self.contact != want.contact
            || !self
                .grain_law
                .iter()
                .zip(&want.grain_law)
                .all(|(a, b)| close(*a, *b))
            || !self
                .plate_law
                .iter()
                .zip(&want.plate_law)
                .all(|(a, b)| close(*a, *b))
        {
            Some(format!(
                "the contact law differs ({} k_n, k_t, γ_n, γ_t, μ, B = {:?} and plate {:?} saved; the scene has {} {:?} and {:?}): use the source's [dem.grains] and plate restitution",
                self.contact, self.grain_law, self.plate_law, want.contact, want.grain_law, want.plate_law
            ))
        } else if !close(self.omega, want.omega) {
            Some("the drive frequency differs: a run continues the source's drive phase at the same dem.plate.drive_hz".into())
        } else {
            None
        }
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

struct Writer(Vec<u8>);
impl Writer {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64s<const K: usize>(&mut self, v: impl IntoIterator<Item = [f64; K]>) {
        for a in v {
            a.iter()
                .for_each(|&x| self.0.extend_from_slice(&x.to_le_bytes()));
        }
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}
impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| CheckpointError::Corrupt("truncated".into()))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, CheckpointError> {
        let s = self.take(8)?;
        Ok(u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
    }
    fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn len(&mut self, max: usize) -> Result<usize, CheckpointError> {
        let n = self.u64()?;
        if n as usize > max {
            return Err(CheckpointError::Corrupt(format!("implausible count {n}")));
        }
        Ok(n as usize)
    }
    fn f64s<const K: usize>(&mut self, n: usize) -> Result<Vec<[f64; K]>, CheckpointError> {
        (0..n)
            .map(|_| {
                let mut a = [0.0; K];
                for x in &mut a {
                    *x = self.f64()?;
                }
                Ok(a)
            })
            .collect()
    }
}

/// Serialize `sys` with the scene's fingerprint and the runner's state.
pub fn to_bytes(sys: &Bed, fingerprint: &str, runner: &[u8]) -> Vec<u8> {
    let physics = serde_json::to_vec(&Physics::of(sys)).unwrap_or_default();
    let mut w = Writer(MAGIC.to_vec());
    let hist = sys.contact_histories();
    for len in [
        fingerprint.len(),
        runner.len(),
        physics.len(),
        sys.len(),
        hist.len(),
    ] {
        w.u64(len as u64);
    }
    w.0.extend_from_slice(fingerprint.as_bytes());
    w.0.extend_from_slice(runner);
    w.0.extend_from_slice(&physics);
    w.f64s([[sys.time]]);
    w.u64(sys.steps);
    w.f64s([[sys.plate_mu]]);
    w.u64(sys.driven as u64);
    for a in [&sys.x, &sys.v, &sys.w] {
        w.f64s(sys.by_id(a));
    }
    w.f64s(sys.radii().into_iter().map(|x| [x]));
    w.f64s(sys.masses().into_iter().map(|x| [x]));
    w.f64s(sys.by_id(&sys.f));
    w.f64s(sys.by_id(&sys.tq));
    w.f64s(sys.by_id(&sys.plate_hist));
    w.f64s(sys.by_id(&sys.side_hist).into_iter().flatten());
    w.f64s(sys.by_id(&sys.x_at_build));
    w.f64s(hist.iter().map(|h| h.2));
    let sum = fnv1a(&w.0);
    w.u64(sum);
    w.0
}

/// A checkpoint's contents, checked and decoded.
struct Saved<'a> {
    fingerprint: &'a [u8],
    runner: &'a [u8],
    physics: Option<Physics>,
    reader: Reader<'a>,
    grains: usize,
    pairs: usize,
}

fn open(bytes: &[u8]) -> Result<Saved<'_>, CheckpointError> {
    if bytes.len() < MAGIC.len() + 8 || !bytes.starts_with(MAGIC) {
        return Err(CheckpointError::Corrupt("wrong header".into()));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let sum = u64::from_le_bytes(tail.try_into().unwrap_or([0; 8]));
    if fnv1a(body) != sum {
        return Err(CheckpointError::Corrupt("checksum mismatch".into()));
    }
    let mut r = Reader {
        b: body,
        at: MAGIC.len(),
    };
    let max = body.len();
    let (lf, lr, lp) = (r.len(max)?, r.len(max)?, r.len(max)?);
    let (grains, pairs) = (r.len(max / 24)?, r.len(max / 32)?);
    let fingerprint = r.take(lf)?;
    let runner = r.take(lr)?;
    let physics = serde_json::from_slice(r.take(lp)?).ok();
    Ok(Saved {
        fingerprint,
        runner,
        physics,
        reader: r,
        grains,
        pairs,
    })
}

/// Restore a system saved by [`to_bytes`] into `template` (a system of the same scene:
/// its parameters are kept). Returns the runner's state.
pub fn restore(
    template: &mut Bed,
    bytes: &[u8],
    fingerprint: &str,
) -> Result<Vec<u8>, CheckpointError> {
    let saved = open(bytes)?;
    if saved.fingerprint != fingerprint.as_bytes() {
        return Err(CheckpointError::OtherScene);
    }
    let runner = saved.runner.to_vec();
    install(template, saved)?;
    Ok(runner)
}

/// Continue the saved state under `template`'s scene (another scene's run, its own
/// schedule): refused when the box, the grain count, the contact laws or the drive
/// frequency differ. The template's parameters and plate friction are kept; the
/// grains, contacts and clock (the drive phase) are the saved ones.
pub fn continue_from(template: &mut Bed, bytes: &[u8]) -> Result<(), CheckpointError> {
    let saved = open(bytes)?;
    let physics = saved
        .physics
        .clone()
        .ok_or_else(|| CheckpointError::Corrupt("no physics record".into()))?;
    if let Some(why) = physics.mismatch(&Physics::of(template)) {
        return Err(CheckpointError::Mismatch(why));
    }
    let mu = template.plate_mu;
    install(template, saved)?;
    template.plate_mu = mu;
    Ok(())
}

/// Read the arrays into a copy of `template`, rebuild what derives from them, and
/// replace `template` only when everything checked out.
fn install(template: &mut Bed, saved: Saved) -> Result<(), CheckpointError> {
    let Saved {
        mut reader,
        grains: n,
        pairs: np,
        ..
    } = saved;
    let r = &mut reader;
    let mut s = template.clone();
    s.time = r.f64()?;
    s.steps = r.u64()?;
    s.plate_mu = r.f64()?;
    s.driven = r.u64()? != 0;
    // Id order: the identity layout until the derived state is rebuilt below.
    s.id = (0..n as u32).collect();
    s.pos = s.id.clone();
    s.x = r.f64s(n)?;
    s.v = r.f64s(n)?;
    s.w = r.f64s(n)?;
    s.r = r.f64s::<1>(n)?.into_iter().map(|a| a[0]).collect();
    s.m = r.f64s::<1>(n)?.into_iter().map(|a| a[0]).collect();
    s.f = r.f64s(n)?;
    s.tq = r.f64s(n)?;
    s.plate_hist = r.f64s(n)?;
    let side: Vec<History> = r.f64s(4 * n)?;
    s.side_hist = side.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    s.x_at_build = r.f64s(n)?;
    let hist: Vec<History> = r.f64s(np)?;
    if r.at != r.b.len() {
        return Err(CheckpointError::Corrupt("trailing bytes".into()));
    }
    restore_derived(&mut s, hist)?;
    *template = s;
    Ok(())
}

/// The derived state of a system whose arrays were just read in id order: the kick
/// factors, the memory order and pair list of the last build (at `x_at_build`), the
/// pair histories given row by row in id order, the common displacement.
fn restore_derived(s: &mut Bed, hist: Vec<History>) -> Result<(), CheckpointError> {
    s.set_kick();
    let geo = s.params.geometry();
    let cells = super::neighbor::Cells::new(&geo, &s.x_at_build, &s.r, s.params.skin, &s.pos);
    let cells = if s.layout == Layout::SortedByCell {
        let order = cells.order().to_vec();
        s.reorder(&order, true);
        cells.sorted()
    } else {
        cells
    };
    s.pairs = super::neighbor::PairList::build_in(&geo, &cells, &s.x_at_build, &s.r, &s.id, &s.pos);
    if s.pairs.len() != hist.len() {
        return Err(CheckpointError::Corrupt("pair list does not match".into()));
    }
    s.hist = vec![[0.0; 4]; hist.len()];
    let rows = s.pos.iter().flat_map(|&i| {
        let i = i as usize;
        s.pairs.start[i]..s.pairs.start[i + 1]
    });
    for (p, h) in rows.collect::<Vec<_>>().into_iter().zip(hist) {
        s.hist[p] = h;
    }
    s.slots = vec![[0.0; 6]; s.pairs.len()];
    s.shift = super::step::shift_since_build(s);
    Ok(())
}
