//! `[sweep]`: one scene per value of a swept key, each built from the scene's text with
//! the key replaced and validated like any scene, named by a label and a folder slug.

use super::{Scene, SceneError, SweepSection, Variant};

/// Build and validate the scenes of a sweep.
pub(super) fn variants(
    text: &str,
    file: &str,
    sweep: &SweepSection,
) -> Result<Vec<Variant>, SceneError> {
    let key_err = |key: &str, message: String| SceneError::Key {
        file: file.into(),
        key: key.into(),
        message,
    };
    if sweep.values.is_empty() {
        return Err(key_err("sweep.values", "give at least one value".into()));
    }
    if let Some(l) = &sweep.labels {
        // A label names a folder inside the output folder: never a path out of it.
        if let Some(bad) = l
            .iter()
            .find(|l| l.trim().is_empty() || l.contains(['/', '\\']) || slug(l).starts_with('.'))
        {
            return Err(key_err(
                "sweep.labels",
                format!(
                    "{bad:?} would not be a folder inside the output folder: give non-empty labels without '/' or '\\' that do not start with '.'"
                ),
            ));
        }
        if l.len() != sweep.values.len() {
            return Err(key_err(
                "sweep.labels",
                format!(
                    "{} labels for {} values: give one label per value",
                    l.len(),
                    sweep.values.len()
                ),
            ));
        }
    }
    let path: Vec<&str> = sweep.key.split('.').collect();
    if path.len() != 2 || path.iter().any(|p| p.is_empty()) {
        return Err(key_err(
            "sweep.key",
            format!(
                "{:?} is not a `section.key` path such as \"damping.rate\"",
                sweep.key
            ),
        ));
    }
    // Parsing succeeded once already, so the text is a valid TOML table.
    let base: toml::Table =
        toml::from_str(text).map_err(|e| key_err("sweep", e.message().to_string()))?;
    let mut out = Vec::new();
    let mut slugs = std::collections::BTreeSet::new();
    for (i, &value) in sweep.values.iter().enumerate() {
        let mut table = base.clone();
        table.remove("sweep");
        let section = table
            .entry(path[0].to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let Some(section) = section.as_table_mut() else {
            return Err(key_err(
                "sweep.key",
                format!("{} is not a section", path[0]),
            ));
        };
        // A whole value goes in as an integer, so that integer keys (lattice.size,
        // seeds) take it; float keys read integers too.
        let v = if value.fract() == 0.0 && value.abs() < 9.0e15 {
            toml::Value::Integer(value as i64)
        } else {
            toml::Value::Float(value)
        };
        section.insert(path[1].to_string(), v);
        let (label, slug) = match &sweep.labels {
            Some(l) => (format!("{} ({} = {value})", l[i], sweep.key), slug(&l[i])),
            None => (
                format!("{} = {value}", sweep.key),
                slug(&format!("{}_{value}", sweep.key)),
            ),
        };
        if !slugs.insert(slug.clone()) {
            return Err(key_err(
                "sweep.labels",
                format!("two variants would share the folder {slug:?}: make the labels distinct"),
            ));
        }
        let at = format!("{file} [sweep value {i}: {} = {value}]", sweep.key);
        let scene = Scene::from_toml_str(&toml::to_string(&table).unwrap_or_default(), &at)?;
        out.push(Variant { label, slug, scene });
    }
    Ok(out)
}

/// A directory name from a label: runs of characters other than letters, digits, `-`
/// and `.` become one `_` ("mu = 0.5" → "mu_0.5").
fn slug(label: &str) -> String {
    let mut out = String::new();
    for c in label.chars() {
        if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
            out.push(c);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    match out.trim_matches('_') {
        "" => "variant".into(),
        s => s.to_string(),
    }
}
