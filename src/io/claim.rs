//! Who may replace an output: every folder a job writes into keeps a small record,
//! [`MARKER`], naming for each of its outputs (a file or folder name, or a pattern with
//! one `*` such as `frame_*.png`) the job and the input that wrote it.
//!
//! A job replaces an existing entry only when the record says it wrote that entry itself
//! from the same input (a re-run), or when the user asks for it (`overwrite`, the
//! command line's `--overwrite`). Anything else — a user's camera frames, another job's
//! output, the fit of another trajectory — is refused in one line before any work
//! starts, naming the entry, who wrote it and the fix. Inputs are recorded relative to
//! the output folder, so a record reads the same in any checkout.
//!
//! A program that writes only what it claimed can ask for that to be enforced
//! ([`enforce`]): every atomic write ([`super::write_atomic`]) then checks that its
//! target lies inside a claimed entry, so a path built from a scene (a sweep label,
//! a scene name) can never write outside the folders the command declared.

use super::WriteError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

/// The record of who wrote what, one per output folder.
pub const MARKER: &str = ".granlat-outputs.json";

/// The writer of one output: a job (`fit`, `render`, `simulate`, ...) run on an input.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Writer {
    /// The job (the command's name, whichever command ran it: `run` and `reproduce` run
    /// the same `simulate` job as `granlat simulate`).
    pub job: String,
    /// The input the job read (a scene file, a trajectory or a frame folder), relative to
    /// the output folder.
    pub input: String,
}

impl std::fmt::Display for Writer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`granlat {}` of {}", self.job, self.input)
    }
}

/// The on-disk record.
#[derive(Debug, Default, Serialize, Deserialize)]
struct Record {
    /// Output name or pattern → its writer.
    outputs: BTreeMap<String, Writer>,
}

/// An output that a job may not replace.
#[derive(Debug, thiserror::Error)]
pub enum ClaimError {
    /// The entry exists and was written by someone else.
    #[error("{path} exists and {by}")]
    Foreign {
        /// The existing entry.
        path: PathBuf,
        /// Who wrote it, in words.
        by: String,
    },
    /// The output folder lies inside an output of another job.
    #[error("{} {}, an output of {by}", if dir == entry { "the output folder is".to_string() } else { format!("{} lies inside", dir.display()) }, entry.display())]
    Inside {
        /// The folder asked for.
        dir: PathBuf,
        /// The other job's output that holds it.
        entry: PathBuf,
        /// Who wrote that, in words.
        by: String,
    },
    /// The output folder is a file (or a device, a socket…).
    #[error("{0} exists and is not a folder")]
    NotAFolder(PathBuf),
    /// The folder could not be read or the record written.
    #[error(transparent)]
    Write(#[from] WriteError),
}

impl crate::remedy::Remedied for ClaimError {
    fn remedy(&self) -> Option<crate::remedy::Remedy> {
        use crate::remedy::Remedy;
        match self {
            ClaimError::Foreign { .. } => Some(Remedy::NewOutputOrOverwrite),
            ClaimError::Inside { .. } => Some(Remedy::OwnOutput),
            ClaimError::NotAFolder(_) => Some(Remedy::OutputFolder),
            ClaimError::Write(_) => None,
        }
    }
}

/// The outputs `job` will write into `dir` from `input`: checked against what is there
/// (nothing is written), then permitted and queued in the folder's record, which is
/// written just before the first of them ([`super::write_atomic`]), so a job refused
/// later, before it writes, leaves no trace. `outputs` are names or patterns with one
/// `*`.
pub fn claim(
    dir: &Path,
    outputs: &[&str],
    job: &str,
    input: &Path,
    overwrite: bool,
) -> Result<(), ClaimError> {
    let writer = Writer {
        job: job.to_string(),
        input: relative_to(&normal(dir), &normal(input)),
    };
    let key = normal(dir);
    if key.exists() && !key.is_dir() {
        return Err(ClaimError::NotAFolder(dir.to_path_buf()));
    }
    // A folder inside another job's output (a trajectory folder, say) is that job's.
    if !overwrite {
        if let Some((entry, by)) = inside_output(&key) {
            if by != writer_of(&entry, job, input) {
                return Err(ClaimError::Inside {
                    dir: PathBuf::from(shown(&key)),
                    entry: PathBuf::from(shown(&entry)),
                    by: format!(
                        "`granlat {}` of {}",
                        by.job,
                        shown(&normal(&entry.parent().unwrap_or(&entry).join(&by.input)))
                    ),
                });
            }
        }
    }
    let mut pending = PENDING.lock().unwrap_or_else(|p| p.into_inner());
    let mut record = match pending.iter().position(|(d, _)| *d == key) {
        Some(i) => pending.remove(i).1,
        None => read_record(dir),
    };
    if let Ok(entries) = std::fs::read_dir(dir) {
        let mut names: Vec<String> = entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in &names {
            let Some(pattern) = outputs.iter().find(|p| matches(p, name)) else {
                continue;
            };
            let by = record
                .outputs
                .get(*pattern)
                .or_else(|| record.outputs.get(name.as_str()));
            if overwrite || by == Some(&writer) {
                continue;
            }
            return Err(ClaimError::Foreign {
                path: dir.join(name),
                by: match by {
                    Some(w) => format!(
                        "was written by `granlat {}` of {}",
                        w.job,
                        shown(&normal(&dir.join(&w.input)))
                    ),
                    None => format!(
                        "was not written by `granlat {job}` of {} (a file of yours, or of an older granlat)",
                        shown(&normal(input))
                    ),
                },
            });
        }
    }
    for p in outputs {
        record.outputs.insert(p.to_string(), writer.clone());
    }
    pending.push((key, record));
    drop(pending);
    declare(dir, outputs);
    Ok(())
}

/// Records claimed but not yet written, by folder.
static PENDING: Mutex<Vec<(PathBuf, Record)>> = Mutex::new(Vec::new());

/// Write the record of every claimed folder that holds `path` and has not been written
/// yet (called by [`super::write_atomic`] before it writes `path`). A replaced folder's
/// fresh sibling (`.NAME.new-PID`) stands for NAME.
pub(super) fn flush(path: &Path) -> Result<(), WriteError> {
    let target = unsibling(path);
    let due: Vec<(PathBuf, Record)> = {
        let mut pending = PENDING.lock().unwrap_or_else(|p| p.into_inner());
        let (due, keep) = std::mem::take(&mut *pending)
            .into_iter()
            .partition(|(d, _)| target.starts_with(d));
        *pending = keep;
        due
    };
    for (dir, record) in due {
        super::ensure_dir(&dir)?;
        let text = serde_json::to_string_pretty(&record).unwrap_or_default() + "\n";
        super::write_atomic(&dir.join(MARKER), text.as_bytes())?;
    }
    Ok(())
}

/// The writer `job` of `input` as a record beside `entry` would name it.
fn writer_of(entry: &Path, job: &str, input: &Path) -> Writer {
    let parent = entry.parent().unwrap_or(entry);
    Writer {
        job: job.to_string(),
        input: relative_to(parent, &normal(input)),
    }
}

/// The nearest output entry (a folder another job claimed) that holds the normal path
/// `dir`, with its writer: read from the records of `dir`'s ancestors.
fn inside_output(dir: &Path) -> Option<(PathBuf, Writer)> {
    let mut child = dir;
    while let Some(parent) = child.parent() {
        let record = read_record(parent);
        let name = child.file_name()?.to_string_lossy().into_owned();
        if let Some((_, w)) = record.outputs.iter().find(|(p, _)| matches(p, &name)) {
            return Some((child.to_path_buf(), w.clone()));
        }
        child = parent;
    }
    None
}

fn read_record(dir: &Path) -> Record {
    std::fs::read_to_string(dir.join(MARKER))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default()
}

/// `name` against a pattern with at most one `*` (any run of characters).
fn matches(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            name.len() >= head.len() + tail.len() && name.starts_with(head) && name.ends_with(tail)
        }
    }
}

/// The claimed entries of this process, as (folder, pattern), when enforced.
static DECLARED: Mutex<Option<Vec<(PathBuf, String)>>> = Mutex::new(None);

/// From now on every atomic write of this process must lie inside an entry a claim made
/// (the binary turns this on for every command that writes outputs).
pub fn enforce() {
    let mut g = DECLARED.lock().unwrap_or_else(|p| p.into_inner());
    g.get_or_insert_with(Vec::new);
}

/// Permit writes into `dir`'s `outputs` (and, for a folder entry, below it) without a
/// record: for the temporary folders a job fills and discards.
pub fn declare(dir: &Path, outputs: &[&str]) {
    let mut g = DECLARED.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(list) = g.as_mut() {
        let d = normal(dir);
        list.extend(outputs.iter().map(|p| (d.clone(), p.to_string())));
        list.push((d, MARKER.to_string()));
    }
}

/// Whether a write to `path` is permitted: always, unless [`enforce`] was called; then
/// only inside a claimed entry. A replaced folder's fresh sibling (`.NAME.new-PID`)
/// stands for NAME.
pub(super) fn permitted(path: &Path) -> bool {
    let g = DECLARED.lock().unwrap_or_else(|p| p.into_inner());
    let Some(list) = g.as_ref() else {
        return true;
    };
    let path = unsibling(path);
    list.iter().any(|(dir, pattern)| {
        path.strip_prefix(dir)
            .ok()
            .and_then(|rest| rest.components().next())
            .is_some_and(|first| matches(pattern, &first.as_os_str().to_string_lossy()))
    })
}

/// An absolute normal path as the user would type it: relative to the working folder
/// when inside it.
fn shown(p: &Path) -> String {
    let here = normal(Path::new("."));
    match p.strip_prefix(&here) {
        Ok(r) if r.as_os_str().is_empty() => ".".into(),
        Ok(r) => r.display().to_string(),
        Err(_) => p.display().to_string(),
    }
}

/// `path` normal, with a replaced folder's fresh sibling `.NAME.new-PID` read as NAME.
fn unsibling(path: &Path) -> PathBuf {
    let pid = format!("-{}", std::process::id());
    normal(path)
        .components()
        .map(|c| {
            let s = c.as_os_str().to_string_lossy().into_owned();
            s.strip_prefix('.')
                .and_then(|r| r.strip_suffix(&pid))
                .and_then(|r| r.strip_suffix(".new"))
                .map_or(s.clone(), str::to_string)
        })
        .collect()
}

/// `p` absolute, with `.` and `..` resolved lexically (symbolic links are not followed:
/// the path a user named is the one compared).
pub fn normal(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

/// `to` relative to the folder `from` (both absolute and normal), `/`-separated.
fn relative_to(from: &Path, to: &Path) -> String {
    let a: Vec<_> = from.components().collect();
    let b: Vec<_> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".into(); a.len() - common];
    parts.extend(
        b[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    if parts.is_empty() {
        ".".into()
    } else {
        parts.join("/")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_match_one_star() {
        assert!(matches("frame_*.png", "frame_00001.png"));
        assert!(matches("frame_*.png", "frame_.png"));
        assert!(!matches("frame_*.png", "frame_1.tif"));
        assert!(matches("fit.json", "fit.json"));
        assert!(!matches("fit.json", "fit.json.bak"));
    }

    #[test]
    fn inputs_are_recorded_relative_to_the_output() {
        let f = |a: &str, b: &str| relative_to(Path::new(a), Path::new(b));
        assert_eq!(f("/w/results/x", "/w/models/x.toml"), "../../models/x.toml");
        assert_eq!(f("/w/exp", "/w/exp/trajectory"), "trajectory");
        assert_eq!(f("/w/exp", "/w/exp"), ".");
        assert_eq!(normal(Path::new("/a/b/../c/./d")), PathBuf::from("/a/c/d"));
    }
}
