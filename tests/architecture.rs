//! The library's layering, read from its source. Law: the `use` graph of src/ files has
//! no circle (each file can be read, tested and changed knowing only the files below
//! it), and the core — lattice, modes, dynamics, spectral, fit, structure, imaging and
//! the DEM's physics — names nothing of the file schemas (scene/, schema/,
//! dem/scene/), so that a caller builds it from values, not from TOML.
//!
//! An edge A → B is a path `crate::B…` or `super::B…` in A's source outside its test
//! module and comments, resolved to the longest module prefix that is a file; a parent
//! declaring its children (`mod x;`) and re-exporting them is not an edge; a file declared
//! only for the tests (`#[cfg(test)] mod x;`) is test code and not read.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module path ("dynamics::forces") of every file under src/ (the crate root excluded),
/// with its source stripped of comments and of the trailing `#[cfg(test)] mod tests`.
fn modules() -> BTreeMap<String, String> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root).unwrap().with_extension("");
                let mut parts: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                if parts.last().is_some_and(|l| l == "mod") {
                    parts.pop();
                }
                if parts == ["lib"] || parts == ["main"] || parts.is_empty() {
                    continue;
                }
                let text = std::fs::read_to_string(&p).unwrap();
                let text = match text.find("#[cfg(test)]\nmod tests") {
                    Some(i) => &text[..i],
                    None => &text,
                };
                let code: String = text
                    .lines()
                    .map(|l| l.split("//").next().unwrap_or(""))
                    .collect::<Vec<_>>()
                    .join("\n");
                out.insert(parts.join("::"), code);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    walk(&root, &root, &mut out);
    // A file its parent declares only for the tests (`#[cfg(test)] mod x;`) is test code.
    let test_only: Vec<String> = out
        .iter()
        .flat_map(|(m, code)| {
            code.match_indices("#[cfg(test)]\nmod ")
                .map(|(i, _)| {
                    let rest = &code[i + "#[cfg(test)]\nmod ".len()..];
                    format!("{m}::{}", rest.split(';').next().unwrap_or("").trim())
                })
                .collect::<Vec<_>>()
        })
        .collect();
    for m in test_only {
        out.remove(&m);
    }
    out
}

/// The modules of `path` (`a::b::c…`) and, for a `{…}` group after it, of each member.
fn targets(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let ident = |c: char| c.is_alphanumeric() || c == '_' || c == ':';
    for (i, _) in code.match_indices(prefix) {
        if code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &code[i + prefix.len()..];
        let path: String = rest.chars().take_while(|&c| ident(c)).collect();
        let base = path.trim_end_matches(':').to_string();
        out.push(base.clone());
        if let Some(group) = rest[path.len()..].strip_prefix('{') {
            let group = group.split('}').next().unwrap_or("");
            for item in group.split(',') {
                let item: String = item.trim().chars().take_while(|&c| ident(c)).collect();
                if !item.is_empty() && item != "self" {
                    out.push(format!("{base}::{item}"));
                }
            }
        }
    }
    out
}

/// Every file's imports among the files.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules();
    let resolve = |path: &str| -> Option<String> {
        let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
        (1..=segs.len())
            .rev()
            .map(|k| segs[..k].join("::"))
            .find(|m| mods.contains_key(m))
    };
    mods.iter()
        .map(|(m, code)| {
            let mut edges = BTreeSet::new();
            for t in targets(code, "crate::") {
                edges.extend(resolve(&t));
            }
            let parent: Vec<&str> = m.split("::").collect();
            let parent = parent[..parent.len() - 1].join("::");
            for t in targets(code, "super::") {
                edges.extend(resolve(&format!("{parent}::{t}")));
            }
            edges.remove(m);
            (m.clone(), edges)
        })
        .collect()
}

#[test]
fn no_file_imports_itself_through_others() {
    let g = graph();
    assert!(g.len() > 100, "only {} files found", g.len());
    // Depth-first search for a back edge; the circle it closes is reported.
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(m.to_string(), 1);
        stack.push(m.to_string());
        for n in &g[m] {
            match state.get(n.as_str()).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|s| s == n).unwrap_or(0);
                    let mut circle = stack[from..].to_vec();
                    circle.push(n.clone());
                    return Some(circle);
                }
                0 => {
                    if let Some(c) = visit(n, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(m.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in g.keys() {
        if state.get(m.as_str()).copied().unwrap_or(0) == 0 {
            let circle = visit(m, &g, &mut state, &mut Vec::new());
            assert!(
                circle.is_none(),
                "import circle: {}",
                circle.unwrap().join(" → ")
            );
        }
    }
}

/// The same law one level up: the top-level modules (lattice, modes, spectral, imaging, …)
/// import each other without a circle, so a module can be read and tested knowing only
/// the modules below it. The file-level test cannot see a circle through two different
/// files of two modules (lattice ↔ modes through modes::path; imaging ↔ spectral through
/// imaging::track and spectral's frames). The command line and the benchmarks sit on top
/// and are left out; the output layer and the plots, which the jobs call back, are
/// checked like the rest.
#[test]
fn no_module_imports_itself_through_others() {
    let top = |m: &str| m.split("::").next().unwrap_or(m).to_string();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, edges) in graph() {
        let from = top(&m);
        if from == "cli" || from == "bench" {
            continue;
        }
        let entry = g.entry(from.clone()).or_default();
        for e in edges {
            let to = top(&e);
            if to != from {
                entry.insert(to);
            }
        }
    }
    for targets in g.clone().values() {
        for t in targets {
            g.entry(t.clone()).or_default();
        }
    }
    assert!(g.len() > 20, "only {} modules found", g.len());
    let mut circles = Vec::new();
    // A circle exists where a module reaches itself: every such pair reported.
    for m in g.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<(String, Vec<String>)> = vec![(m.clone(), vec![m.clone()])];
        while let Some((at, path)) = stack.pop() {
            for n in &g[&at] {
                if n == m {
                    circles.push(format!("{} → {m}", path.join(" → ")));
                } else if seen.insert(n.clone()) {
                    let mut p = path.clone();
                    p.push(n.clone());
                    stack.push((n.clone(), p));
                }
            }
        }
    }
    assert!(
        circles.is_empty(),
        "module circles:\n{}",
        circles.join("\n")
    );
}

#[test]
fn the_core_names_no_file_schema() {
    let core = [
        "lattice",
        "modes",
        "dynamics",
        "spectral",
        "fit",
        "structure",
        "imaging",
        "trajectory",
        "observe",
        "floquet",
        "mat2",
        "rng",
    ];
    let dem_physics = [
        "dem",
        "dem::contact",
        "dem::forces",
        "dem::neighbor",
        "dem::step",
        "dem::checkpoint",
        "dem::camera",
        "dem::grain_peaks",
        "dem::driver",
        "dem::engine",
        "dem::verdict",
    ];
    let schemas = ["scene", "schema", "dem::scene"];
    let g = graph();
    let sources = modules();
    let is_schema = |m: &str| {
        schemas
            .iter()
            .any(|s| m == *s || m.starts_with(&format!("{s}::")))
    };
    let mut checked = 0;
    for (m, edges) in &g {
        let in_core = core
            .iter()
            .any(|c| m == c || m.starts_with(&format!("{c}::")))
            || dem_physics.contains(&m.as_str());
        if !in_core {
            continue;
        }
        checked += 1;
        let named: Vec<&String> = edges.iter().filter(|e| is_schema(e)).collect();
        assert!(named.is_empty(), "{m} imports the file schema {named:?}");
        // A parent's own child path (`use scene::…` in dem/mod.rs) is no `crate::` path.
        let code = &sources[m];
        for word in ["scene::", "schema::", "DemScene", "Scene"] {
            let hit = code
                .match_indices(word)
                .any(|(i, _)| !code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_'));
            assert!(!hit, "{m} names `{word}`");
        }
    }
    assert!(checked >= 40, "only {checked} core files found");
}

/// Law: the library speaks no front end's words. No string in src/ outside the command
/// line (cli/, main.rs) and the benchmarks names a command-line flag (`--out`) unless it
/// spells out the command the flag belongs to (`granlat dem SCENE --export-lammps DIR`):
/// a library error names an option as the library spells it (`depth_max`) and its fix
/// as a remedy (granlat::remedy), and each front end says them in its own words
/// (`--depth-max`, `--overwrite`; Python's `depth_max`, `overwrite=True`).
#[test]
fn the_library_speaks_no_flags() {
    // A flag: `--` then a letter, at the start of the text or after a space, `(` or `` ` ``.
    let flags = |lit: &str| -> Vec<usize> {
        lit.match_indices("--")
            .map(|(i, _)| i)
            .filter(|&i| {
                let after = lit[i + 2..].chars().next();
                let before = lit[..i].chars().last();
                after.is_some_and(|c| c.is_ascii_lowercase())
                    && before.is_none_or(|c| " (`".contains(c))
            })
            .collect()
    };
    let mut found = Vec::new();
    let mut strings = 0;
    for (m, code) in modules() {
        let top = m.split("::").next().unwrap_or("");
        if top == "cli" || top == "bench" {
            continue;
        }
        for line in code.lines() {
            // The odd pieces between double quotes: the line's string literals.
            for lit in line.split('"').skip(1).step_by(2) {
                strings += 1;
                for i in flags(lit) {
                    if !lit[..i].contains("granlat ") {
                        found.push(format!("{m}: \"{lit}\""));
                    }
                }
            }
        }
    }
    assert!(strings > 1000, "only {strings} strings read");
    assert!(
        found.is_empty(),
        "flags in library strings:\n{}",
        found.join("\n")
    );
}
