//! The house rules (ARCHITECTURE.md), checked on the source tree:
//!
//! - **No import circle**: in each crate, the modules and the `crate::…`
//!   paths between them (`use` lines and paths in code, `super::` included;
//!   `#[cfg(test)]` modules left out, since a test may use anything) form a
//!   graph without a cycle.
//! - **Layers**: each of a crate's top-level folders imports only from the
//!   folders listed before it ([`CORE_LAYERS`], [`APP_LAYERS`]).
//! - **Sizes**: no source file over [`MAX_LINES`] lines (tests in the file
//!   included), and no folder with more than [`MAX_FILES`] source files
//!   directly in it.
//!
//! Each check is a plain function of file contents, and the tests at the end
//! feed it planted circles, upward imports and long files to show it fails.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_LINES: usize = 800;
const MAX_FILES: usize = 12;

/// casimir-core's layers, bottom first.
const CORE_LAYERS: &[&str] = &[
    "base",
    "dissipation",
    "systems",
    "integrators",
    "runs",
    "ensembles",
    "verify",
    "unified",
    "studies",
];

/// The app's feature folders (and top-level files), bottom first.
const APP_LAYERS: &[&str] = &[
    "setting", "live", "render", "scene", "cloud", "custom", "rn", "export", "fonts", "ui", "app",
    "native", "web",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, as (path relative to `dir`, contents).
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("a source folder") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(dir).expect("under dir");
                let text = std::fs::read_to_string(&path).expect("readable source");
                out.push((rel.to_string_lossy().replace('\\', "/"), text));
            }
        }
    }
    out.sort();
    out
}

/// A file's module path: `systems/custom.rs` → `systems::custom`,
/// `render/mod.rs` → `render`, `lib.rs` → `` (the crate root).
fn module_of(file: &str) -> String {
    let stem = file.trim_end_matches(".rs");
    let mut parts: Vec<&str> = stem.split('/').collect();
    if matches!(parts.last(), Some(&("mod" | "lib" | "main"))) {
        parts.pop();
    }
    parts.join("::")
}

/// The code of a file without comments, string literals and its
/// `#[cfg(test)]` items (a test module may use anything).
fn code_of(text: &str) -> String {
    let mut out = String::new();
    let mut depth = 0i64;
    // Inside a `#[cfg(test)]` item: the depth it started at, and whether
    // its body has opened.
    let mut skipping: Option<(i64, bool)> = None;
    for line in text.lines() {
        if line.trim_start().starts_with("//") {
            continue;
        }
        let line = strip_strings(line)
            .replace("'{'", "''")
            .replace("'}'", "''");
        if skipping.is_none() && line.trim_start().starts_with("#[cfg(test)]") {
            skipping = Some((depth, false));
            continue;
        }
        let opens = line.matches('{').count() as i64;
        depth += opens - line.matches('}').count() as i64;
        match skipping {
            Some((start, opened)) => {
                let opened = opened || opens > 0;
                let ended = if opened {
                    depth <= start
                } else {
                    line.trim_end().ends_with(';')
                };
                skipping = (!ended).then_some((start, opened));
            }
            None => {
                out.push_str(&line);
                out.push('\n');
            }
        }
    }
    out
}

/// `line` with the contents of its string literals removed (so a message
/// that mentions `crate::x` is not an import).
fn strip_strings(line: &str) -> String {
    let mut out = String::new();
    let mut in_string = false;
    let mut escaped = false;
    for c in line.chars() {
        if in_string {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
                out.push('"');
            }
        } else {
            if c == '"' {
                in_string = true;
            }
            out.push(c);
        }
    }
    out
}

/// The paths a piece of code names after `prefix` (`crate::` or `super::`),
/// `crate::{a, b::c}` groups expanded to their top-level items.
fn paths_after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if depth == 0 || (c == ',' && depth == 1) {
                    out.push(item.trim().to_owned());
                    item.clear();
                    if depth == 0 {
                        break;
                    }
                } else if depth == 1 {
                    item.push(c);
                }
            }
        } else {
            let path: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            out.push(path);
        }
    }
    out
}

/// The import graph of one crate: module → the modules it names.
fn graph(files: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeSet<String> = files.iter().map(|(f, _)| module_of(f)).collect();
    let resolve = |segments: &[&str]| -> Option<String> {
        (1..=segments.len())
            .rev()
            .map(|k| segments[..k].join("::"))
            .find(|m| modules.contains(m))
    };
    let mut out = BTreeMap::new();
    for (file, text) in files {
        let me = module_of(file);
        let code = code_of(text);
        let mut deps = BTreeSet::new();
        let parent: Vec<&str> = if me.is_empty() {
            Vec::new()
        } else {
            let mut p: Vec<&str> = me.split("::").collect();
            p.pop();
            p
        };
        let named = paths_after(&code, "crate::")
            .into_iter()
            .map(|p| p.split("::").map(str::to_owned).collect::<Vec<_>>())
            .chain(paths_after(&code, "super::").into_iter().map(|p| {
                parent
                    .iter()
                    .map(|s| (*s).to_owned())
                    .chain(p.split("::").map(str::to_owned))
                    .collect()
            }));
        for segments in named {
            let segments: Vec<&str> = segments
                .iter()
                .map(String::as_str)
                .filter(|s| !s.is_empty())
                .collect();
            if let Some(m) = resolve(&segments)
                && m != me
                && !me.starts_with(&format!("{m}::"))
                && !m.is_empty()
            {
                deps.insert(m);
            }
        }
        out.insert(me, deps);
    }
    out
}

/// The circles of `graph` (its strongly connected components of more than
/// one module, or a module naming itself), each sorted.
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Kosaraju: finish order on the graph, then components on its reverse.
    fn visit(
        v: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        seen: &mut BTreeSet<String>,
        order: &mut Vec<String>,
    ) {
        if !seen.insert(v.to_owned()) {
            return;
        }
        for w in g.get(v).into_iter().flatten() {
            visit(w, g, seen, order);
        }
        order.push(v.to_owned());
    }
    let mut order = Vec::new();
    let mut seen = BTreeSet::new();
    for v in graph.keys() {
        visit(v, graph, &mut seen, &mut order);
    }
    let mut reverse: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (v, ws) in graph {
        for w in ws {
            reverse.entry(w.clone()).or_default().insert(v.clone());
        }
    }
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for v in order.iter().rev() {
        let mut component = Vec::new();
        visit(v, &reverse, &mut seen, &mut component);
        component.sort();
        let self_loop = graph.get(v).is_some_and(|ws| ws.contains(v));
        if component.len() > 1 || (component.len() == 1 && self_loop) {
            out.push(component);
        }
    }
    out
}

/// The imports that go up the layers: `(module, named module)` where the
/// named module's folder comes after the importer's in `layers`.
fn upward(graph: &BTreeMap<String, BTreeSet<String>>, layers: &[&str]) -> Vec<(String, String)> {
    let rank = |m: &str| {
        layers
            .iter()
            .position(|l| *l == m.split("::").next().unwrap_or(""))
    };
    let mut out = Vec::new();
    for (m, deps) in graph {
        let Some(mine) = rank(m) else { continue };
        for d in deps {
            if rank(d).is_some_and(|theirs| theirs > mine) {
                out.push((m.clone(), d.clone()));
            }
        }
    }
    out
}

/// Files over [`MAX_LINES`] and folders with more than [`MAX_FILES`]
/// source files directly in them.
fn oversized(files: &[(String, String)]) -> Vec<String> {
    let mut out = Vec::new();
    let mut per_folder: BTreeMap<String, usize> = BTreeMap::new();
    for (f, text) in files {
        let lines = text.lines().count();
        if lines > MAX_LINES {
            out.push(format!("{f}: {lines} lines"));
        }
        let folder = f.rsplit_once('/').map_or("", |(d, _)| d).to_owned();
        *per_folder.entry(folder).or_default() += 1;
    }
    for (folder, n) in per_folder {
        if n > MAX_FILES {
            out.push(format!("{folder}/: {n} source files"));
        }
    }
    out
}

fn crates() -> [(&'static str, PathBuf, &'static [&'static str]); 2] {
    [
        (
            "casimir-core",
            root().join("crates/casimir-core/src"),
            CORE_LAYERS,
        ),
        ("casimir", root().join("src"), APP_LAYERS),
    ]
}

#[test]
fn no_crate_has_an_import_circle() {
    for (name, dir, _) in crates() {
        let g = graph(&sources(&dir));
        assert!(g.len() > 10, "{name}: only {} modules found", g.len());
        assert_eq!(
            circles(&g),
            Vec::<Vec<String>>::new(),
            "{name}: import circles"
        );
    }
}

#[test]
fn every_folder_imports_only_the_layers_below_it() {
    for (name, dir, layers) in crates() {
        let g = graph(&sources(&dir));
        for m in g.keys().filter(|m| !m.is_empty()) {
            let top = m.split("::").next().unwrap_or("");
            assert!(
                layers.contains(&top),
                "{name}: {m} is in no layer of {layers:?}"
            );
        }
        assert_eq!(
            upward(&g, layers),
            Vec::<(String, String)>::new(),
            "{name}: imports up the layers"
        );
    }
}

#[test]
fn no_file_is_too_long_and_no_folder_too_full() {
    let mut found = Vec::new();
    for dir in [
        "src",
        "crates/casimir-core/src",
        "tests",
        "crates/casimir-core/tests",
        "crates/casimir-py/src",
        "benches",
    ] {
        for line in oversized(&sources(&root().join(dir))) {
            found.push(format!("{dir}/{line}"));
        }
    }
    assert_eq!(found, Vec::<String>::new());
}

/// The checks fail on planted faults: a circle through `use` lines and one
/// through `super::` and a group, an import up the layers, a long file and a
/// full folder; and ignore imports in test modules, comments and strings.
#[test]
fn the_checks_fail_on_planted_faults() {
    let file = |f: &str, t: &str| (f.to_owned(), t.to_owned());
    let circle = [
        file("lib.rs", "pub mod a;\npub mod b;\n"),
        file("a/mod.rs", "pub mod x;\n"),
        file("a/x.rs", "use crate::b::y::Thing;\n"),
        file("b/mod.rs", "pub mod y;\n"),
        file("b/y.rs", "fn f() { crate::{a::x::g, a}; }\n"),
    ];
    let g = graph(&circle);
    assert_eq!(
        circles(&g),
        vec![vec!["a::x".to_owned(), "b::y".to_owned()]]
    );
    assert_eq!(
        upward(&g, &["a", "b"]),
        vec![("a::x".to_owned(), "b::y".to_owned())]
    );
    let through_super = [
        file("lib.rs", "pub mod a;\n"),
        file("a/mod.rs", "pub mod x;\npub mod y;\n"),
        file("a/x.rs", "use super::y::T;\n"),
        file("a/y.rs", "fn f() -> crate::a::x::U { todo!() }\n"),
    ];
    assert_eq!(circles(&graph(&through_super)).len(), 1);
    let harmless = [
        file("lib.rs", "pub mod a;\npub mod b;\n"),
        file("a.rs", "use crate::b::T;\n"),
        file(
            "b.rs",
            "// crate::a in a comment\nconst S: &str = \"crate::a\";\n#[cfg(test)]\nmod tests {\n    use crate::a::T;\n}\nfn after() {}\n",
        ),
    ];
    let g = graph(&harmless);
    assert_eq!(circles(&g), Vec::<Vec<String>>::new(), "{g:?}");
    assert!(g["b"].is_empty(), "{g:?}");
    let long = "x\n".repeat(MAX_LINES + 1);
    let mut full: Vec<(String, String)> = (0..=MAX_FILES)
        .map(|i| file(&format!("f/{i}.rs"), ""))
        .collect();
    full.push(file("long.rs", &long));
    assert_eq!(oversized(&full).len(), 2, "{:?}", oversized(&full));
}
