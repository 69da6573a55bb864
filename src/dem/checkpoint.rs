//! Snapshots: the DEM state a continuation needs and nothing derived, compact enough to
//! commit, so that a killed run resumes — and a finished one is extended — bit for bit.
//!
//! What is kept: the clock (time, steps, plate μ, drive flag), per grain its position,
//! velocity, spin and radius, and the contact histories that are not zero (grain pairs,
//! plate, side walls), every one by grain id. What is derived again on reading: the
//! masses ((2r)³), the kick factors, the memory order and the pair list (built at the
//! saved positions: the forces never depend on when or where a list was built, only the
//! cost does), and the forces — which the next step's first half kick would read: the
//! snapshot stores the velocities *after* that half kick, v + ½Δt F/m and ω + ½Δt τ/I
//! (the same operations the step does), and the restored bed skips it once. So a run
//! continued from a snapshot takes exactly the steps of the uninterrupted run.
//!
//! Layout (little endian): the magic `GRANLAT-DEM-SNAPSHOT-4\n`, then a deflate stream
//! (flate2) of the body, then a 64-bit FNV-1a checksum of everything before it (a
//! truncated or altered file is refused). Body: u64 lengths of the scene fingerprint,
//! the runner's own state (opaque bytes, e.g. JSON) and the physics record (JSON of
//! [`Physics`]: box, grain count, contact laws, drive), and the counts of grains, plate
//! contacts, side-wall contacts and grain pairs in contact; those bytes; the clock; then
//! the arrays, each stored byte plane by byte plane (all first bytes of its numbers, then
//! all second bytes, ...), which lets deflate find the shared signs and exponents. About
//! 120 bytes per grain for a bed at rest on its plate. The file I/O (write new, then
//! rename) is the caller's.

use super::contact::{ContactModel, History, Law, Restitution};
use super::Bed;
use super::Sides;
use serde::{Deserialize, Serialize};

const MAGIC: &[u8] = b"GRANLAT-DEM-SNAPSHOT-4\n";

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
    /// The normal contact model (stored as "hooke" or "hertz").
    pub contact: ContactModel,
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
            contact: p.contact,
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

/// The 64-bit FNV-1a hash of `bytes` (the snapshots' checksum; also the digest that
/// compares two runs' states bit for bit).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The body being written: numbers appended as byte planes.
struct Writer(Vec<u8>);
impl Writer {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// `values` (8-byte numbers as their bits) stored byte plane by byte plane.
    fn planes(&mut self, values: &[u64]) {
        for k in 0..8 {
            self.0.extend(values.iter().map(|v| (v >> (8 * k)) as u8));
        }
    }
    fn f64s<const K: usize>(&mut self, v: impl IntoIterator<Item = [f64; K]>) {
        let bits: Vec<u64> = v.into_iter().flatten().map(f64::to_bits).collect();
        self.planes(&bits);
    }
    fn ids(&mut self, v: impl IntoIterator<Item = u64>) {
        let bits: Vec<u64> = v.into_iter().collect();
        self.planes(&bits);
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
    /// `n` 8-byte numbers stored as byte planes.
    fn planes(&mut self, n: usize) -> Result<Vec<u64>, CheckpointError> {
        let bytes = self.take(
            n.checked_mul(8)
                .ok_or_else(|| CheckpointError::Corrupt("implausible count".into()))?,
        )?;
        let mut out = vec![0u64; n];
        for k in 0..8 {
            for (v, &b) in out.iter_mut().zip(&bytes[k * n..(k + 1) * n]) {
                *v |= (b as u64) << (8 * k);
            }
        }
        Ok(out)
    }
    fn f64s<const K: usize>(&mut self, n: usize) -> Result<Vec<[f64; K]>, CheckpointError> {
        let bits = self.planes(n * K)?;
        Ok(bits
            .chunks_exact(K.max(1))
            .map(|c| {
                let mut a = [0.0; K];
                for (x, &b) in a.iter_mut().zip(c) {
                    *x = f64::from_bits(b);
                }
                a
            })
            .collect())
    }
}

/// Serialize `sys` with the scene's fingerprint and the runner's state (see the module
/// docs for what is kept).
pub fn to_bytes(sys: &Bed, fingerprint: &str, runner: &[u8]) -> Vec<u8> {
    let physics = serde_json::to_vec(&Physics::of(sys)).unwrap_or_default();
    let zero: History = [0.0; 4];
    let pairs: Vec<(u32, u32, History)> = sys
        .contact_histories()
        .into_iter()
        .filter(|h| h.2 != zero)
        .collect();
    let plate: Vec<(u64, History)> = sys
        .by_id(&sys.plate_hist)
        .into_iter()
        .enumerate()
        .filter(|(_, h)| *h != zero)
        .map(|(i, h)| (i as u64, h))
        .collect();
    let side: Vec<(u64, History)> = sys
        .by_id(&sys.side_hist)
        .into_iter()
        .enumerate()
        .flat_map(|(i, walls)| {
            walls
                .into_iter()
                .enumerate()
                .map(move |(k, h)| ((4 * i + k) as u64, h))
        })
        .filter(|(_, h)| *h != zero)
        .collect();
    // The velocities after the next step's first half kick (the operations of the
    // step's own sweep), so the forces need not be kept.
    let (mut v, mut w) = (sys.v.clone(), sys.w.clone());
    if !sys.pre_kicked {
        for i in 0..sys.len() {
            let [a, b] = sys.kick[i];
            for k in 0..3 {
                v[i][k] += a * sys.f[i][k];
                w[i][k] += b * sys.tq[i][k];
            }
        }
    }
    let mut b = Writer(Vec::new());
    for len in [
        fingerprint.len(),
        runner.len(),
        physics.len(),
        sys.len(),
        plate.len(),
        side.len(),
        pairs.len(),
    ] {
        b.u64(len as u64);
    }
    b.0.extend_from_slice(fingerprint.as_bytes());
    b.0.extend_from_slice(runner);
    b.0.extend_from_slice(&physics);
    b.u64(sys.time.to_bits());
    b.u64(sys.steps);
    b.u64(sys.plate_mu.to_bits());
    b.u64(sys.driven as u64);
    b.f64s(sys.by_id(&sys.x));
    b.f64s(sys.by_id(&v));
    b.f64s(sys.by_id(&w));
    b.f64s(sys.radii().into_iter().map(|x| [x]));
    for contacts in [&plate, &side] {
        b.ids(contacts.iter().map(|c| c.0));
        b.f64s(contacts.iter().map(|c| c.1));
    }
    b.ids(pairs.iter().map(|c| ((c.0 as u64) << 32) | c.1 as u64));
    b.f64s(pairs.iter().map(|c| c.2));
    let mut out = MAGIC.to_vec();
    {
        use std::io::Write as _;
        let mut z = flate2::write::DeflateEncoder::new(&mut out, flate2::Compression::new(6));
        // Writing into a Vec cannot fail.
        let _ = z.write_all(&b.0);
        let _ = z.finish();
    }
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// A snapshot's contents, checked and decoded.
struct Saved {
    fingerprint: Vec<u8>,
    runner: Vec<u8>,
    physics: Option<Physics>,
    body: Vec<u8>,
    at: usize,
    counts: [usize; 4],
}

/// Largest body a snapshot may inflate to (bytes): 2 million grains at a few hundred
/// bytes each.
const MAX_BODY: u64 = 4 << 30;

fn open(bytes: &[u8]) -> Result<Saved, CheckpointError> {
    if bytes.len() < MAGIC.len() + 8 || !bytes.starts_with(MAGIC) {
        return Err(CheckpointError::Corrupt(
            "wrong header (a snapshot of another granlat version, or not one)".into(),
        ));
    }
    let (data, tail) = bytes.split_at(bytes.len() - 8);
    let sum = u64::from_le_bytes(tail.try_into().unwrap_or([0; 8]));
    if fnv1a(data) != sum {
        return Err(CheckpointError::Corrupt("checksum mismatch".into()));
    }
    let mut body = Vec::new();
    {
        use std::io::Read as _;
        flate2::read::DeflateDecoder::new(&data[MAGIC.len()..])
            .take(MAX_BODY)
            .read_to_end(&mut body)
            .map_err(|e| CheckpointError::Corrupt(format!("inflate: {e}")))?;
    }
    let mut r = Reader { b: &body, at: 0 };
    let max = body.len();
    let (lf, lr, lp) = (r.len(max)?, r.len(max)?, r.len(max)?);
    let counts = [
        r.len(max / 80)?,
        r.len(max / 40)?,
        r.len(max / 40)?,
        r.len(max / 40)?,
    ];
    let fingerprint = r.take(lf)?.to_vec();
    let runner = r.take(lr)?.to_vec();
    let physics = serde_json::from_slice(r.take(lp)?).ok();
    let at = r.at;
    Ok(Saved {
        fingerprint,
        runner,
        physics,
        body,
        at,
        counts,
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
    let runner = saved.runner.clone();
    install(template, &saved)?;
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
    install(template, &saved)?;
    template.plate_mu = mu;
    Ok(())
}

/// Read the arrays into a copy of `template`, rebuild what derives from them, and
/// replace `template` only when everything checked out.
fn install(template: &mut Bed, saved: &Saved) -> Result<(), CheckpointError> {
    let [n, np, ns, nc] = saved.counts;
    let r = &mut Reader {
        b: &saved.body,
        at: saved.at,
    };
    let mut s = template.clone();
    s.time = r.f64()?;
    s.steps = r.u64()?;
    s.plate_mu = r.f64()?;
    s.driven = r.u64()? != 0;
    // Id order: the identity layout until the list is rebuilt below.
    s.id = (0..n as u32).collect();
    s.pos = s.id.clone();
    s.x = r.f64s(n)?;
    s.v = r.f64s(n)?;
    s.w = r.f64s(n)?;
    s.r = r.f64s::<1>(n)?.into_iter().map(|a| a[0]).collect();
    if s.r.iter().any(|&ri| !(ri.is_finite() && ri > 0.0)) {
        return Err(CheckpointError::Corrupt("a radius is not positive".into()));
    }
    s.m = s.r.iter().map(|&ri| (2.0 * ri).powi(3)).collect();
    s.f = vec![[0.0; 3]; n];
    s.tq = vec![[0.0; 3]; n];
    s.plate_hist = vec![[0.0; 4]; n];
    s.side_hist = vec![[[0.0; 4]; 4]; n];
    let bad = |what: &str| CheckpointError::Corrupt(format!("{what} out of range"));
    let ids = r.planes(np)?;
    for (id, h) in ids.into_iter().zip(r.f64s::<4>(np)?) {
        *s.plate_hist
            .get_mut(id as usize)
            .ok_or_else(|| bad("a plate contact"))? = h;
    }
    let ids = r.planes(ns)?;
    for (id, h) in ids.into_iter().zip(r.f64s::<4>(ns)?) {
        let (i, k) = (id as usize / 4, id as usize % 4);
        s.side_hist
            .get_mut(i)
            .ok_or_else(|| bad("a wall contact"))?[k] = h;
    }
    let ids = r.planes(nc)?;
    let pair_hist = r.f64s::<4>(nc)?;
    if r.at != r.b.len() {
        return Err(CheckpointError::Corrupt("trailing bytes".into()));
    }
    if s.x
        .iter()
        .chain(&s.v)
        .chain(&s.w)
        .flatten()
        .any(|c| !c.is_finite())
    {
        return Err(CheckpointError::Corrupt(
            "a non-finite position or velocity".into(),
        ));
    }
    s.set_kick();
    s.x_at_build.clone_from(&s.x);
    s.hist = Vec::new();
    s.pairs = super::neighbor::PairList::default();
    // Sorted by cell at once (the arrays were read in id order).
    s.sort_at_next_build();
    s.rebuild();
    // The contacts' histories, by the ids of their grains.
    let mut row_of: std::collections::HashMap<(u32, u32), usize> =
        std::collections::HashMap::with_capacity(s.pairs.len());
    for i in 0..s.len() {
        for p in s.pairs.start[i]..s.pairs.start[i + 1] {
            row_of.insert((s.id[i], s.pairs.second_id[p]), p);
        }
    }
    for (key, h) in ids.into_iter().zip(pair_hist) {
        let (a, b) = ((key >> 32) as u32, key as u32);
        let p = *row_of.get(&(a, b)).ok_or_else(|| {
            CheckpointError::Corrupt(format!(
                "contact {a}–{b} is not a pair of the saved positions"
            ))
        })?;
        s.hist[p] = h;
    }
    s.slots = vec![[0.0; 6]; s.pairs.len()];
    s.touching = vec![true; s.pairs.len()];
    s.pre_kicked = true;
    *template = s;
    Ok(())
}
