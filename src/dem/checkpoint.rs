//! Checkpoints: the complete DEM state as bytes, so a killed run resumes bit-identically.
//!
//! Layout (little endian): the magic `GRANLAT-DEM-CHECKPOINT-1\n`; u64 lengths of the
//! scene fingerprint, the runner's own state (opaque bytes, e.g. JSON) and the grain
//! and pair counts; those bytes; then the arrays (time, steps, plate μ, drive flag,
//! positions, velocities, angular velocities, radii, masses, forces, torques, wall
//! histories, the positions at the last list build, the pair histories); last, a
//! 64-bit FNV-1a checksum of everything before it. A truncated or altered file fails
//! the checksum and is refused. The file I/O (write new, then rename) is the CLI's.

use super::System;

const MAGIC: &[u8] = b"GRANLAT-DEM-CHECKPOINT-2\n";

/// Why a checkpoint cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// Not a checkpoint, or damaged.
    #[error("not a granlat DEM checkpoint or damaged ({0}): delete it and run without --resume")]
    Corrupt(String),
    /// Written for another scene.
    #[error("the checkpoint was written for another scene (or another version of it): run without --resume to start over")]
    OtherScene,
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
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn vec3(&mut self, v: &[[f64; 3]]) {
        v.iter().flatten().for_each(|&x| self.f64(x));
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}
impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], CheckpointError> {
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
    fn vec3(&mut self, n: usize) -> Result<Vec<[f64; 3]>, CheckpointError> {
        (0..n)
            .map(|_| Ok([self.f64()?, self.f64()?, self.f64()?]))
            .collect()
    }
}

/// Serialize `sys` with the scene's fingerprint and the runner's state.
pub fn to_bytes(sys: &System, fingerprint: &str, runner: &[u8]) -> Vec<u8> {
    let mut w = Writer(MAGIC.to_vec());
    w.u64(fingerprint.len() as u64);
    w.u64(runner.len() as u64);
    w.u64(sys.len() as u64);
    w.u64(sys.hist.len() as u64);
    w.0.extend_from_slice(fingerprint.as_bytes());
    w.0.extend_from_slice(runner);
    w.f64(sys.time);
    w.u64(sys.steps);
    w.f64(sys.plate_mu);
    w.u64(sys.driven as u64);
    for a in [&sys.x, &sys.v, &sys.w] {
        w.vec3(a);
    }
    sys.r.iter().for_each(|&x| w.f64(x));
    sys.m.iter().for_each(|&x| w.f64(x));
    w.vec3(&sys.f);
    w.vec3(&sys.tq);
    for (p, h) in sys.plate_hist.iter().zip(&sys.side_hist) {
        w.vec3(&[*p, h[0], h[1], h[2], h[3]]);
    }
    w.vec3(&sys.x_at_build);
    w.vec3(&sys.hist);
    let sum = fnv1a(&w.0);
    w.u64(sum);
    w.0
}

/// Restore a system saved by [`to_bytes`] into `template` (a system of the same scene:
/// its parameters are kept). Returns the runner's state.
pub fn restore(
    template: &mut System,
    bytes: &[u8],
    fingerprint: &str,
) -> Result<Vec<u8>, CheckpointError> {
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
    let (lf, lr, n, np) = (r.len(max)?, r.len(max)?, r.len(max / 24)?, r.len(max / 24)?);
    if r.take(lf)? != fingerprint.as_bytes() {
        return Err(CheckpointError::OtherScene);
    }
    let runner = r.take(lr)?.to_vec();
    let mut s = template.clone();
    s.time = r.f64()?;
    s.steps = r.u64()?;
    s.plate_mu = r.f64()?;
    s.driven = r.u64()? != 0;
    s.x = r.vec3(n)?;
    s.v = r.vec3(n)?;
    s.w = r.vec3(n)?;
    s.r = (0..n).map(|_| r.f64()).collect::<Result<_, _>>()?;
    s.m = (0..n).map(|_| r.f64()).collect::<Result<_, _>>()?;
    s.f = r.vec3(n)?;
    s.tq = r.vec3(n)?;
    let walls = (0..n)
        .map(|_| r.vec3(5))
        .collect::<Result<Vec<_>, CheckpointError>>()?;
    s.plate_hist = walls.iter().map(|v| v[0]).collect();
    s.side_hist = walls.iter().map(|v| [v[1], v[2], v[3], v[4]]).collect();
    s.x_at_build = r.vec3(n)?;
    let hist = r.vec3(np)?;
    if r.at != body.len() {
        return Err(CheckpointError::Corrupt("trailing bytes".into()));
    }
    s.restore_derived();
    if s.pairs.len() != np {
        return Err(CheckpointError::Corrupt("pair list does not match".into()));
    }
    s.hist = hist;
    *template = s;
    Ok(runner)
}
