//! File output: atomic writes, CSV tables, JSON summaries.
//!
//! Every file is written atomically: the bytes go to a hidden temporary file in the
//! same directory, which is flushed to disk and then renamed over the target, so a
//! killed run leaves either the old file or the new one, never half of one.
//!
//! Temporaries in flight are listed ([`clean_up_in_flight`]): the binary's signal guard
//! calls it on SIGINT/SIGTERM, so an interrupted write leaves no `.NAME.tmp-PID` file
//! or `.NAME.new-PID` folder behind, and a folder caught between its old and new
//! contents gets the old ones back.

pub mod claim;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What to undo for one write in flight.
#[derive(Debug, Clone, PartialEq)]
enum Undo {
    /// Remove this temporary file or folder.
    Remove(PathBuf),
    /// Put `from` (the old contents) back at `to` if `to` is missing.
    Restore { from: PathBuf, to: PathBuf },
}

/// Writes in flight, and whether the process is ending (then no new write starts).
static IN_FLIGHT: Mutex<(Vec<Undo>, bool)> = Mutex::new((Vec::new(), false));

/// Register `undo` unless the process is ending.
fn begin(undo: Undo) -> std::io::Result<()> {
    let mut g = IN_FLIGHT.lock().unwrap_or_else(|p| p.into_inner());
    if g.1 {
        return Err(std::io::Error::other("the process is being interrupted"));
    }
    g.0.push(undo);
    Ok(())
}

fn end(undo: &Undo) {
    let mut g = IN_FLIGHT.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(i) = g.0.iter().rposition(|u| u == undo) {
        g.0.remove(i);
    }
}

/// Undo every write in flight (remove temporaries, restore folders caught mid-swap) and
/// refuse new ones. Returns how many were undone. For the signal guard of the binary:
/// call it, then exit.
pub fn clean_up_in_flight() -> usize {
    let mut g = IN_FLIGHT.lock().unwrap_or_else(|p| p.into_inner());
    g.1 = true;
    for u in g.0.iter().rev() {
        match u {
            Undo::Remove(p) => {
                let _ = std::fs::remove_file(p);
                let _ = std::fs::remove_dir_all(p);
            }
            Undo::Restore { from, to } => {
                if to.exists() {
                    let _ = std::fs::remove_dir_all(from);
                } else {
                    let _ = std::fs::rename(from, to);
                }
            }
        }
    }
    std::mem::take(&mut g.0).len()
}

/// Milliseconds every atomic write holds between creating its temporary and renaming it
/// (0: none); see [`set_write_pause`].
static WRITE_PAUSE_MS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Hold every atomic write `ms` milliseconds between creating its temporary and renaming
/// it (0: not at all) — fault injection for the command line's signal tests, which
/// interrupt a write in flight (the binary sets it from `GRANLAT_TEST_WRITE_PAUSE_MS`).
pub fn set_write_pause(ms: u64) {
    WRITE_PAUSE_MS.store(ms, std::sync::atomic::Ordering::Relaxed);
}

fn test_pause() {
    let ms = WRITE_PAUSE_MS.load(std::sync::atomic::Ordering::Relaxed);
    if ms > 0 {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

/// An I/O failure, naming the path.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    /// The file or directory.
    pub path: PathBuf,
    /// The operating system's error.
    #[source]
    pub source: std::io::Error,
}

fn err(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |source| WriteError {
        path: path.to_path_buf(),
        source,
    }
}

/// Create `dir` and its parents.
pub fn ensure_dir(dir: &Path) -> Result<(), WriteError> {
    std::fs::create_dir_all(dir).map_err(err(dir))
}

/// Write `bytes` to `path` atomically (temporary file in the same directory + rename).
/// Where claims are enforced ([`claim::enforce`]), a path outside every claimed output
/// is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// [`write_atomic`] of what `fill` writes (through a buffer: many small writes cost
/// no system call each), for a file too large to hold twice in memory.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    if !claim::permitted(path) {
        return Err(WriteError {
            path: path.to_path_buf(),
            source: std::io::Error::other(
                "it is not among the outputs this command declared (a granlat bug: please report it)",
            ),
        });
    }
    claim::flush(path)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let undo = Undo::Remove(tmp.clone());
    begin(undo.clone()).map_err(err(path))?;
    let result = (|| {
        let mut f = std::io::BufWriter::with_capacity(1 << 16, std::fs::File::create(&tmp)?);
        fill(&mut f)?;
        let f = f.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        test_pause();
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    end(&undo);
    result.map_err(err(path))
}

/// Replace the folder `dir` as a whole: `fill` writes the new contents into a fresh
/// hidden sibling folder, which then takes `dir`'s place (the old folder is moved aside
/// and removed). A reader sees the old set or the new one, never a mix — no frame or
/// array of an earlier run is left beside the new ones — and a failed `fill` leaves the
/// old folder untouched (its partial sibling is removed). A folder holding any entry
/// `owned` does not claim (a user's own files) is refused, never replaced.
pub fn replace_dir<E: From<WriteError>>(
    dir: &Path,
    owned: impl Fn(&str) -> bool,
    fill: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if !owned(&n) {
                return Err(E::from(WriteError {
                    path: dir.to_path_buf(),
                    source: std::io::Error::other(format!(
                        "it holds {n}, which this output does not own: give an empty folder or one it wrote"
                    )),
                }));
            }
        }
    }
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty());
    let sibling = |tag: &str| {
        let n = format!(".{name}.{tag}-{}", std::process::id());
        parent.map_or_else(|| PathBuf::from(&n), |p| p.join(&n))
    };
    let (new, old) = (sibling("new"), sibling("old"));
    let _ = std::fs::remove_dir_all(&new);
    let fresh = Undo::Remove(new.clone());
    begin(fresh.clone()).map_err(err(dir))?;
    ensure_dir(&new).inspect_err(|_| end(&fresh))?;
    if let Err(e) = fill(&new) {
        let _ = std::fs::remove_dir_all(&new);
        end(&fresh);
        return Err(e);
    }
    // The folder's record of who wrote it travels with it.
    let marker = dir.join(claim::MARKER);
    if marker.exists() && !new.join(claim::MARKER).exists() {
        let _ = std::fs::copy(&marker, new.join(claim::MARKER));
    }
    let restore = Undo::Restore {
        from: old.clone(),
        to: dir.to_path_buf(),
    };
    let swap = || -> std::io::Result<()> {
        begin(restore.clone())?;
        let moved = dir.exists();
        if moved {
            std::fs::rename(dir, &old)?;
        }
        if let Err(e) = std::fs::rename(&new, dir) {
            if moved {
                let _ = std::fs::rename(&old, dir);
            }
            return Err(e);
        }
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    };
    let result = swap();
    end(&restore);
    end(&fresh);
    result.map_err(|source| {
        let _ = std::fs::remove_dir_all(&new);
        E::from(WriteError {
            path: dir.to_path_buf(),
            source,
        })
    })
}

/// A CSV table built in memory: a header line and rows of already formatted cells.
#[derive(Debug, Clone)]
pub struct Csv {
    text: String,
    columns: usize,
}

impl Csv {
    /// A table with these column names.
    pub fn new(columns: &[&str]) -> Csv {
        Csv {
            text: format!("{}\n", columns.join(",")),
            columns: columns.len(),
        }
    }

    /// A table read back from its text (a header line and rows of cells).
    pub fn from_text(text: &str) -> Csv {
        let columns = text.lines().next().map_or(0, |h| h.split(',').count());
        let mut text = text.to_string();
        if !text.ends_with('\n') {
            text.push('\n');
        }
        Csv { text, columns }
    }

    /// Append one row; panics (a programmer error) if the cell count is wrong.
    pub fn row(&mut self, cells: &[&dyn std::fmt::Display]) {
        assert_eq!(cells.len(), self.columns, "CSV row width");
        for (i, c) in cells.iter().enumerate() {
            let sep = if i + 1 == cells.len() { "\n" } else { "," };
            // Writing to a String cannot fail.
            let _ = write!(self.text, "{c}{sep}");
        }
    }

    /// The table as text.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Write the table atomically to `path`.
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        write_atomic(path, self.text.as_bytes())
    }
}

/// Format a float with the shortest digits that read back to the same f64
/// (plain notation in 1e-4 ≤ |x| < 1e15, scientific outside).
pub fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Format a derived quantity for a message with `digits` significant digits (plain
/// notation in 1e-3 ≤ |x| < 1e6, scientific outside), trailing zeros dropped:
///
/// ```
/// use granlat::io::sig;
/// assert_eq!(sig(2.3409399821, 4), "2.341");
/// assert_eq!(sig(0.0625, 6), "0.0625");
/// assert_eq!(sig(2.34e-9, 3), "2.34e-9");
/// assert_eq!(sig(1e300, 4), "1e300");
/// assert_eq!(sig(16.0, 4), "16");
/// ```
pub fn sig(x: f64, digits: usize) -> String {
    let a = x.abs();
    let d = digits.max(1);
    if !x.is_finite() || a == 0.0 {
        return format!("{x}");
    }
    if (1e-3..1e6).contains(&a) {
        let decimals = (d as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        let t = format!("{x:.decimals$}");
        // Trailing zeros of the fraction say nothing.
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    } else {
        let t = format!("{x:.prec$e}", prec = d - 1);
        match t.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => t,
        }
    }
}

/// Write a JSON value atomically, pretty-printed.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), WriteError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| WriteError {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })? + "\n";
    write_atomic(path, text.as_bytes())
}

/// Write `value` as pretty JSON to `path` ([`write_json`]) unless the file there already
/// holds the same record but for the top-level keys `timings` (wall times, threads): a
/// re-run that reproduces a record leaves the file — and the wall time of the run that
/// made it — as it was, so committed results change only when their numbers do.
pub fn write_json_record<T: serde::Serialize + ?Sized>(
    path: &Path,
    value: &T,
    timings: &[&str],
) -> Result<(), WriteError> {
    let new = serde_json::to_value(value).map_err(|e| WriteError {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    let old: Option<serde_json::Value> = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let without = |v: &serde_json::Value| {
        let mut v = v.clone();
        if let Some(m) = v.as_object_mut() {
            for k in timings {
                m.remove(*k);
            }
        }
        v
    };
    if old.is_some_and(|o| without(&o) == without(&new)) {
        return Ok(());
    }
    // The typed value, in its own key order (a `Value` would sort the keys).
    write_json(path, value)
}

/// Write `data` (C order, `shape`) to `path` as an NPY file, atomically ([`write_atomic`]),
/// streamed ([`write_npy_f64`]): never held twice in memory.
pub fn write_npy(path: &Path, shape: &[usize], data: &[f64]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| write_npy_f64(w, shape, data))
}

/// Encode a little-endian float64 array as an NPY (format 1.0) file, C order, into `w`
/// (on a little-endian machine the values' own bytes; else converted a block at a time,
/// never all held twice). Panics (a programmer error) if `data.len()` is not the
/// product of `shape`.
pub fn write_npy_f64(
    w: &mut dyn std::io::Write,
    shape: &[usize],
    data: &[f64],
) -> std::io::Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "NPY shape");
    let dims = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {dims}, }}");
    // magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
    let pad = (64 - (10 + header.len() + 1) % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    w.write_all(b"\x93NUMPY\x01\x00")?;
    w.write_all(&(header.len() as u16).to_le_bytes())?;
    w.write_all(header.as_bytes())?;
    if cfg!(target_endian = "little") {
        // A little-endian machine holds the file's bytes already: written as they lie
        // (larger than the writer's buffer, they pass it by).
        return w.write_all(bytemuck::cast_slice(data));
    }
    // 64 KB blocks: as large as the writer's buffer, so they pass it by.
    let mut block = vec![0u8; 8 * 8192];
    for chunk in data.chunks(8192) {
        for (bytes, x) in block.chunks_exact_mut(8).zip(chunk) {
            bytes.copy_from_slice(&x.to_le_bytes());
        }
        w.write_all(&block[..8 * chunk.len()])?;
    }
    Ok(())
}

/// A file that is not a float64 NPY array ([`read_npy_f64`]): the path, what is wrong and
/// how to save it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct NpyError(pub String);

/// Read a little-endian float64 C-order NPY file (format 1.x or 2.x, as numpy.save
/// writes it): its shape and data.
pub fn read_npy_f64(path: &Path) -> Result<(Vec<usize>, Vec<f64>), NpyError> {
    let bytes = std::fs::read(path)
        .map_err(|e| NpyError(format!("cannot read {}: {e}", path.display())))?;
    let bad = |why: &str| {
        NpyError(format!(
            "{} is not a float64 NPY array ({why})",
            path.display()
        ))
    };
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("no NPY magic"));
    }
    let (len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => return Err(bad("unknown NPY version")),
    };
    let header = bytes
        .get(start..start + len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("truncated header"))?;
    if !header.contains("'descr': '<f8'") {
        let found = header
            .split("'descr':")
            .nth(1)
            .and_then(|r| r.split('\'').nth(1))
            .unwrap_or("unknown");
        return Err(bad(&format!(
            "its dtype is '{found}', not '<f8': save it as float64, e.g. np.save(path, a.astype(np.float64))"
        )));
    }
    if header.contains("'fortran_order': True") {
        return Err(bad("Fortran order"));
    }
    let shape_text = header
        .split("'shape':")
        .nth(1)
        .and_then(|r| r.split('(').nth(1))
        .and_then(|r| r.split(')').next())
        .ok_or_else(|| bad("no shape"))?;
    let shape = shape_text
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| d.parse::<usize>().map_err(|_| bad("bad shape")))
        .collect::<Result<Vec<_>, _>>()?;
    let count: usize = shape.iter().product();
    let body = &bytes[start + len..];
    if body.len() != 8 * count {
        return Err(bad(&format!(
            "{} data bytes for shape {shape:?}",
            body.len()
        )));
    }
    let data = body
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    Ok((shape, data))
}
