//! What the two scene schemas — the lattice scenes ([`crate::scene`]) and the DEM scenes
//! ([`crate::dem::scene`]) — share, and nothing of either: reading a scene file, TOML to
//! typed sections with one-line errors, the error type, and the range checks — also of the
//! command line's numbers ([`numbers`]).

pub mod numbers;
pub mod ranges;
mod toml_text;
pub use toml_text::GENERATED;
mod validator;

pub(crate) use toml_text::{parse_toml, read_text};
pub(crate) use validator::Validator;

/// Why a scene could not be used. Every variant displays as one line naming the file,
/// the key and what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read (missing, a directory, no permission).
    #[error("cannot read scene {file}: {reason}")]
    Read {
        /// The scene file as given.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The file holds nothing but white space.
    #[error("scene {file} is empty: a scene needs at least `name`, [lattice] and [coupling] (`granlat template` prints every key)")]
    Empty {
        /// The scene file as given.
        file: String,
    },
    /// The file is not UTF-8 text or contains NUL bytes.
    #[error("scene {file} is not a text file ({reason}): give a TOML scene such as models/dispersion_fd25.toml")]
    NotText {
        /// The scene file as given.
        file: String,
        /// What gave it away.
        reason: String,
    },
    /// TOML syntax error.
    #[error("scene {file}, line {line}: {message}")]
    Syntax {
        /// The scene file as given.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A key is unknown, missing or of the wrong type.
    #[error("scene {file}: {key}: {message}")]
    Key {
        /// The scene file as given.
        file: String,
        /// Dotted key path, e.g. `coupling.f_bz_hz`.
        key: String,
        /// What is wrong and, where possible, what is allowed.
        message: String,
    },
    /// A value is outside its allowed range.
    #[error("scene {file}: {key} = {value} is not allowed: it must be {allowed}")]
    Range {
        /// The scene file as given.
        file: String,
        /// Dotted key path.
        key: String,
        /// The offending value as written.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}
