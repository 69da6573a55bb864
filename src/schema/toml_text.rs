//! Scene text to typed sections with one-line errors: reading the file (not text, not
//! UTF-8, NUL bytes), TOML syntax with the line and the offending text, and serde's
//! unknown, missing or mistyped keys translated into full key paths. Shared by the
//! lattice scenes and the DEM scenes.

use super::SceneError;
use std::path::Path;

/// Parse TOML text into any scene type with one-line errors (NUL bytes, empty text,
/// syntax, unknown/missing/mistyped keys with their full key path).
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, SceneError> {
    if let Some(pos) = text.find('\0') {
        return Err(SceneError::NotText {
            file: file.into(),
            reason: format!("NUL byte at byte {pos}"),
        });
    }
    if text.trim().is_empty() {
        return Err(SceneError::Empty { file: file.into() });
    }
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let at = e
            .span()
            .and_then(|s| text.get(s))
            .map(one_line)
            .filter(|s| !s.is_empty())
            .map_or(String::new(), |s| format!(" at `{s}`"));
        SceneError::Syntax {
            file: file.into(),
            line: line_of(text, e.span()),
            message: format!("{}{at}", one_line(e.message())),
        }
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let message = one_line(e.inner().message());
        key_error(file, &key, &message, line_of(text, e.inner().span()))
    })
}

/// Read a scene file as UTF-8 text, with one-line errors.
pub(crate) fn read_text(path: &Path) -> Result<(String, String), SceneError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| SceneError::Read {
        file: file.clone(),
        reason: io_reason(&e, path),
    })?;
    let text = String::from_utf8(bytes).map_err(|e| SceneError::NotText {
        file: file.clone(),
        reason: format!("invalid UTF-8 at byte {}", e.utf8_error().valid_up_to()),
    })?;
    Ok((text, file))
}

/// Turn a serde error at `key` into a one-line [`SceneError::Key`] with a full key path.
fn key_error(file: &str, key: &str, message: &str, line: usize) -> SceneError {
    let join = |field: &str| {
        if key.is_empty() || key == "." {
            field.to_string()
        } else {
            format!("{key}.{field}")
        }
    };
    if let Some(field) = backticked(message, "missing field `") {
        let full = join(field);
        let what = if is_section(&full) {
            format!("missing section: add [{full}] (`granlat template` prints every key)")
        } else {
            "missing required key: add it (`granlat template` prints every key)".to_string()
        };
        return SceneError::Key {
            file: file.into(),
            key: full,
            message: what,
        };
    }
    if let Some(field) = backticked(message, "unknown field `") {
        let allowed = message
            .split_once(", expected")
            .map(|(_, rest)| format!("; allowed here:{rest}"))
            .unwrap_or_default();
        // serde_path_to_error's path already ends with the unknown key.
        let full = if key == field || key.ends_with(&format!(".{field}")) {
            key.to_string()
        } else {
            join(field)
        };
        return SceneError::Key {
            file: file.into(),
            key: full,
            message: format!("unknown key{}{allowed}", at_line(file, line)),
        };
    }
    SceneError::Key {
        file: file.into(),
        key: if key.is_empty() || key == "." {
            "(top level)".into()
        } else {
            key.into()
        },
        message: format!("{message}{}", at_line(file, line)),
    }
}

/// The name of a scene built from values (Python's keyword arguments and dicts): its
/// TOML text is generated, so its errors name the key and not a line of it.
pub const GENERATED: &str = "<python>";

/// " (line N)" for a scene file or text a user wrote; nothing for a [`GENERATED`] one.
fn at_line(file: &str, line: usize) -> String {
    if file == GENERATED {
        String::new()
    } else {
        format!(" (line {line})")
    }
}

fn is_section(key: &str) -> bool {
    matches!(
        key,
        "lattice"
            | "coupling"
            | "damping"
            | "forcing"
            | "bath"
            | "initial"
            | "run"
            | "experiment"
            | "sweep"
            | "ask"
            | "camera"
    )
}

/// The text between `prefix` and the next backtick, if `message` starts with `prefix`.
fn backticked<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    message.strip_prefix(prefix)?.split('`').next()
}

fn line_of(text: &str, span: Option<std::ops::Range<usize>>) -> usize {
    let at = span.map_or(0, |s| s.start.min(text.len()));
    text.as_bytes()[..at]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The parser's message on one line, a number it quotes (`` `0.000…01` ``) written
/// the way a user writes it (`1e-300`).
fn one_line(message: &str) -> String {
    let words = message.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut parts: Vec<String> = words.split('`').map(str::to_string).collect();
    for quoted in parts.iter_mut().skip(1).step_by(2) {
        if let Ok(x) = quoted.parse::<f64>() {
            *quoted = crate::io::num(x);
        }
    }
    parts.join("`")
}

fn io_reason(e: &std::io::Error, path: &Path) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file: check the path".into(),
        _ if path.is_dir() => "it is a directory: give a .toml scene file".into(),
        _ => e.to_string(),
    }
}
