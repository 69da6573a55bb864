//! Laws of the two templates (`granlat template`, `granlat template --dem`), checked
//! against the code that reads scenes:
//! - every key each section accepts appears in the template, set or commented out;
//! - every key set in a template is required (removing its line makes the scene an
//!   error), shows the code's default (removing its line changes nothing the run reads),
//!   or says `(default X)` in its comment: removing its line gives what the value X gives
//!   (`none`: removing it is allowed; the key is then absent).

use super::TEMPLATE;
use crate::dem::scene::{DemScene, TEMPLATE as DEM_TEMPLATE};

/// The active `key = value` lines of a template: (line index, key, the default its
/// comment names — the word after "default" on its line or on the comment lines that
/// continue it).
fn active_keys(text: &str) -> Vec<(usize, String, Option<String>)> {
    let lines: Vec<&str> = text.lines().collect();
    lines
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            let l = l.trim_start();
            if l.starts_with('#') || l.starts_with('[') {
                return None;
            }
            let (key, _) = l.split_once('=')?;
            // The line's comment and its continuation lines (indented comments).
            let mut comment = l.split_once('#').map_or("", |c| c.1).to_string();
            for next in &lines[i + 1..] {
                let t = next.trim_start();
                if !(next.starts_with(' ') && t.starts_with('#')) {
                    break;
                }
                comment.push(' ');
                comment.push_str(t.trim_start_matches('#'));
            }
            let default = comment.split_once("default").map(|(_, rest)| {
                rest.trim_start_matches(':')
                    .split_whitespace()
                    .next()
                    .unwrap_or("")
                    .trim_end_matches([')', ';', ',', ':'])
                    .to_string()
            });
            Some((i, key.trim().to_string(), default))
        })
        .collect()
}

/// The text with line `at` set to `key = value`.
fn with_value(text: &str, at: usize, key: &str, value: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            if i == at {
                format!("{key} = {value}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect()
}

/// The law for one template: `parse` gives what a run reads of a scene text (resolved,
/// every default applied), or None when the text is not a scene.
fn check_defaults(template: &str, parse: &dyn Fn(&str) -> Option<String>) {
    let resolved = parse(template).expect("the template parses");
    for (line, key, default) in active_keys(template) {
        let without = parse(&without_line(template, line));
        let here = format!("`{key}` (template line {})", line + 1);
        match (without, default.as_deref()) {
            // Required: the scene is an error without it.
            (None, _) => {}
            (Some(_), Some("none")) => {}
            // A default named as a value ("(default 0)") is what leaving the line out
            // gives; one named in words ("[default 2/7, LAMMPS's]") is the value shown.
            (Some(w), Some(d)) => match parse(&with_value(template, line, &key, d)) {
                Some(named) => {
                    assert_eq!(
                        w, named,
                        "{here}: left out it is not its stated default {d}"
                    )
                }
                None => assert_eq!(w, resolved, "{here}: left out it is not the value shown"),
            },
            (Some(w), None) => assert_eq!(
                w, resolved,
                "{here} shows a value that is not its default, and names none"
            ),
        }
    }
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
fn a_set_key_of_the_lattice_template_is_required_or_says_its_default() {
    check_defaults(TEMPLATE, &|text| {
        let s = super::Scene::from_toml_str(text, "template").ok()?;
        // The [ask] flags' defaults depend on the other sections: what a run reads of
        // them is the job list.
        let jobs = crate::plan::jobs(&s);
        Some(format!("{:?} {jobs:?}", super::Scene { ask: None, ..s }))
    });
}

#[test]
fn a_set_key_of_the_dem_template_is_required_or_says_its_default() {
    check_defaults(DEM_TEMPLATE, &|text| {
        DemScene::from_toml_str(text, "template")
            .ok()
            .map(|s| format!("{} {:?}", dem_resolved(&s), s.description))
    });
}
