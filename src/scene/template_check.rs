//! Laws of the two templates (`granlat template`, `granlat template --dem`), checked
//! against the code that reads scenes:
//! - every key each section accepts appears in the template, set or commented out;
//! - every key set in a template is required (removing its line makes the scene an
//!   error) or shows the code's default (removing its line changes nothing the run reads).

use super::TEMPLATE;
use crate::dem::scene::{DemScene, TEMPLATE as DEM_TEMPLATE};

/// The active `key = value` lines of a template: (line index, key).
fn active_keys(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let l = l.trim_start();
            if l.starts_with('#') || l.starts_with('[') {
                return None;
            }
            let (key, _) = l.split_once('=')?;
            Some((i, key.trim().to_string()))
        })
        .collect()
}

/// The text without line `skip`.
fn without_line(text: &str, skip: usize) -> String {
    text.lines()
        .enumerate()
        .filter(|&(i, _)| i != skip)
        .map(|(_, l)| format!("{l}\n"))
        .collect()
}

/// Every section header of a template, set or commented out (`[dem.grains]`, `# [sweep]`),
/// with its line index.
fn sections(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let l = l.trim_start().trim_start_matches('#').trim_start();
            let rest = l.strip_prefix('[')?;
            let (name, _) = rest.split_once(']')?;
            (!name.contains(['"', ',', ' '])).then(|| (i, name.to_string()))
        })
        .collect()
}

/// The keys a section accepts, read off the parser's refusal of an unknown one: `parse`
/// of the template with the section's header set and a probe key under it (a probe at the
/// top for the top level).
fn accepted(
    text: &str,
    header: Option<(usize, &str)>,
    parse: &dyn Fn(&str) -> String,
) -> Vec<String> {
    const PROBE: &str = "granlat_probe_key = 1";
    let probed: String = match header {
        None => format!("{PROBE}\n{text}"),
        Some((line, name)) => text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                if i == line {
                    format!("[{name}]\n{PROBE}\n")
                } else {
                    format!("{l}\n")
                }
            })
            .collect(),
    };
    let message = parse(&probed);
    let list = message
        .split_once("allowed here:")
        .unwrap_or_else(|| panic!("probe of {header:?}: {message}"))
        .1;
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// Whether the template names `key`: `key =` on a line (set or commented) or as a
/// section `[.. key]`.
fn names(text: &str, key: &str) -> bool {
    text.lines().any(|l| {
        let l = l.trim_start().trim_start_matches('#').trim_start();
        l.strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with('='))
            || l.starts_with('[') && l.contains(&format!("{key}]"))
            || l.starts_with(&format!("[{key}."))
            || l.starts_with('[') && l.contains(&format!(".{key}."))
    })
}

fn check_every_key_named(text: &str, parse: &dyn Fn(&str) -> String) {
    let mut groups = vec![accepted(text, None, parse)];
    for (line, name) in sections(text) {
        groups.push(accepted(text, Some((line, &name)), parse));
    }
    for key in groups.iter().flatten() {
        assert!(
            names(text, key),
            "the template does not show the key `{key}`"
        );
    }
}

fn lattice_error(text: &str) -> String {
    super::Scene::from_toml_str(text, "template")
        .map(|_| String::new())
        .unwrap_or_else(|e| e.to_string())
}

fn dem_error(text: &str) -> String {
    DemScene::from_toml_str(text, "template")
        .map(|_| String::new())
        .unwrap_or_else(|e| e.to_string())
}

/// What a DEM run reads of its scene, resolved (every default applied).
fn dem_resolved(s: &DemScene) -> String {
    let d = &s.dem;
    format!(
        "{:?} {} {} {} {:?} {:?} {} {} {} {} {} {:?} {:?} {} {} {:?} {:?}",
        s.params(),
        s.grain_count(),
        s.full_scale(),
        d.grains.polydispersity,
        d.grains.restitution_law,
        d.plate.restitution_law,
        d.layer.seed,
        d.run.settle,
        d.run.strobe_phase_deg,
        d.run.strobe_start,
        d.run.checkpoint_periods,
        d.run.trace_per_period,
        d.layer.sides,
        d.camera.pixels_per_diameter,
        d.plate.modulation_start_period,
        d.camera.height,
        d.camera.peaks,
    )
}

#[test]
fn every_key_the_parser_accepts_is_in_the_templates() {
    check_every_key_named(TEMPLATE, &lattice_error);
    check_every_key_named(DEM_TEMPLATE, &dem_error);
}

#[test]
fn a_set_key_of_the_lattice_template_is_required_or_its_default() {
    let base = super::Scene::from_toml_str(TEMPLATE, "template").expect("the template parses");
    let resolved = format!("{base:?}");
    for (line, key) in active_keys(TEMPLATE) {
        let text = without_line(TEMPLATE, line);
        if let Ok(s) = super::Scene::from_toml_str(&text, "template") {
            assert_eq!(
                format!("{s:?}"),
                resolved,
                "`{key}` (template line {}) shows a value that is not its default",
                line + 1
            );
        }
    }
}

#[test]
fn a_set_key_of_the_dem_template_is_required_or_its_default() {
    let base = DemScene::from_toml_str(DEM_TEMPLATE, "template").expect("the template parses");
    let resolved = dem_resolved(&base);
    for (line, key) in active_keys(DEM_TEMPLATE) {
        let text = without_line(DEM_TEMPLATE, line);
        if let Ok(s) = DemScene::from_toml_str(&text, "template") {
            assert_eq!(
                dem_resolved(&s),
                resolved,
                "`{key}` (template line {}) shows a value that is not its default",
                line + 1
            );
        }
    }
}
