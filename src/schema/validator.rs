//! The range checks both schemas share: the first violation, as one line naming the key,
//! the value and what is allowed.

use super::SceneError;
use crate::io::num;

/// Collects the first range violation.
pub(crate) struct Validator<'a> {
    pub(crate) file: &'a str,
    pub(crate) first: Option<SceneError>,
}

impl Validator<'_> {
    pub(crate) fn check(&mut self, key: &str, value: &str, ok: bool, allowed: &str) {
        if !ok && self.first.is_none() {
            self.first = Some(SceneError::Range {
                file: self.file.into(),
                key: key.into(),
                value: value.into(),
                allowed: allowed.into(),
            });
        }
    }
    pub(crate) fn missing(&mut self, key: &str, message: &str) {
        if self.first.is_none() {
            self.first = Some(SceneError::Key {
                file: self.file.into(),
                key: key.into(),
                message: message.into(),
            });
        }
    }
    /// A scene name: it becomes a directory under results/ (one level of grouping
    /// allowed: `group/run`).
    pub(crate) fn name(&mut self, name: &str) {
        let part = |p: &str| {
            !p.is_empty()
                && !p.starts_with('.')
                && p.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
        };
        let parts: Vec<&str> = name.split('/').collect();
        let ok = parts.len() <= 2 && parts.iter().all(|p| part(p));
        self.check(
            "name",
            &format!("{name:?}"),
            ok,
            "a directory name of letters, digits, '_', '-', '.' (not starting with '.'), or group/name of two such",
        );
    }
    /// A restitution coefficient 0 < e <= 1.
    pub(crate) fn restitution(&mut self, key: &str, e: f64) {
        self.check(key, &num(e), e > 0.0 && e <= 1.0, "a number 0 < e <= 1");
    }
    pub(crate) fn finite(&mut self, key: &str, x: f64) {
        self.check(key, &num(x), x.is_finite(), "a finite number");
    }
    pub(crate) fn positive(&mut self, key: &str, x: f64) {
        self.check(
            key,
            &num(x),
            x.is_finite() && x > 0.0,
            "a finite number > 0",
        );
    }
    pub(crate) fn non_negative(&mut self, key: &str, x: f64) {
        self.check(
            key,
            &num(x),
            x.is_finite() && x >= 0.0,
            "a finite number >= 0",
        );
    }
    /// A number inside a range of the shared table ([`super::ranges`]).
    pub(crate) fn within(&mut self, key: &str, x: f64, range: &super::ranges::Range) {
        self.check(key, &num(x), range.contains(x), &range.allowed());
    }
    pub(crate) fn range(&mut self, key: &str, x: f64, lo: f64, hi: f64) {
        self.check(
            key,
            &num(x),
            x.is_finite() && (lo..=hi).contains(&x),
            &format!("a number {} <= x <= {}", num(lo), num(hi)),
        );
    }
}
