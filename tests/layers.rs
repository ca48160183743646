//! The module graph runs one way: every module of `src/` uses only modules of lower layers, as
//! the table in `src/lib.rs` assigns them, and inside a folder the files form no cycle.
//!
//! The check reads the sources (comments and string literals removed), resolves every
//! `crate::…` path (also in `use crate::{…}` groups), every `super::…` and `self::…` path to
//! the file that defines it, and fails on
//! - an edge from a module to one of the same or a higher layer (other than itself),
//! - an edge to `lib.rs` (a re-export at the root used from inside the crate: name the module),
//! - a cycle among the files of one top-level module,
//! - a top-level module missing from the table, or a row of the table without a module.
//!
//! `src/bin/` is a separate crate (it may use everything) and `src/lib.rs` is the root.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The layer of each top-level module: the rows `//! | N | [`module`] | …` of lib.rs's table.
fn layer_table(lib: &str) -> BTreeMap<String, u32> {
    let mut layers = BTreeMap::new();
    for line in lib.lines() {
        let Some(row) = line.strip_prefix("//! |") else {
            continue;
        };
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        if cells.len() < 2 {
            continue;
        }
        let Ok(layer) = cells[0].parse::<u32>() else {
            continue;
        };
        let name = cells[1].trim_matches(|c| c == '[' || c == ']' || c == '`');
        layers.insert(name.to_owned(), layer);
    }
    layers
}

/// The `mod NAME;` declarations of lib.rs (the top-level modules in files).
fn declared_modules(lib: &str) -> BTreeSet<String> {
    lib.lines()
        .filter_map(|l| {
            let l = l.trim();
            let rest = l
                .strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("mod "))?;
            rest.strip_suffix(';').map(str::to_owned)
        })
        .collect()
}

/// `text` without comments, string and char literals (replaced by spaces, lines kept).
fn strip(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if b[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !prev_is_word(&b, i) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                if b[j] == '\n' {
                    out.push('\n');
                }
                j += 1;
            }
            i = j;
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                if b.get(i) == Some(&'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' && next.is_some() && b.get(i + 2) == Some(&'\'') {
            i += 3; // 'x'
        } else if c == '\'' && next == Some('\\') {
            i += 2;
            while i < b.len() && b[i] != '\'' {
                i += 1;
            }
            i += 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn prev_is_word(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// The module path of a source file: `src/a/b.rs` → [a, b], `src/a/mod.rs` → [a].
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix("src").unwrap_or(file);
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_owned());
    }
    parts
}

/// The file that defines the longest module prefix of `path` (a path from the crate root),
/// among `files`; `src/lib.rs` if its first segment is not a module.
fn resolve(path: &[String], files: &BTreeSet<PathBuf>) -> PathBuf {
    let mut dir = PathBuf::from("src");
    let mut found = PathBuf::from("src/lib.rs");
    for seg in path {
        let as_file = dir.join(format!("{seg}.rs"));
        let as_dir = dir.join(seg).join("mod.rs");
        if files.contains(&as_file) {
            found = as_file;
        } else if files.contains(&as_dir) {
            found = as_dir;
        } else {
            break;
        }
        dir = dir.join(seg);
    }
    found
}

/// The paths (as segments from the crate root) that `text`, the stripped source of a file of
/// module `module`, refers to through `crate::`, `super::`, `self::` and the names of its
/// `children` modules. Inside an inline `mod NAME {` (the unit tests), `super` is the file's
/// own module.
fn referenced_paths(
    text: &str,
    module: &[String],
    children: &BTreeSet<String>,
) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    let mut inline = false;
    for line in text.lines() {
        let t = line.trim_start();
        if (t.starts_with("mod ") || t.starts_with("pub mod ")) && t.trim_end().ends_with('{') {
            inline = true;
        }
        let here: Vec<String> = if inline {
            let mut m = module.to_vec();
            m.push("<inline>".into());
            m
        } else {
            module.to_vec()
        };
        for (at, _) in line.match_indices("::") {
            // The word before this `::`.
            let head: String = line[..at]
                .chars()
                .rev()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            let before = &line[..at - head.len()];
            if before.ends_with("::") || before.ends_with('$') || before.ends_with("(in ") {
                continue; // the middle of a longer path, `$crate`, or a `pub(in path)`
            }
            let base: Vec<String> = match head.as_str() {
                "crate" => Vec::new(),
                "super" => here[..here.len().saturating_sub(1)].to_vec(),
                "self" => here.clone(),
                // A child module of this file's module, in scope by its `mod` declaration.
                word if children.contains(word) && !inline => {
                    let mut p = module.to_vec();
                    p.push(word.to_owned());
                    for tail in path_tails(&line[at + 2..]) {
                        paths.push(p.iter().cloned().chain(tail).collect());
                    }
                    continue;
                }
                _ => continue,
            };
            for tail in path_tails(&line[at + 2..]) {
                let mut p = base.clone();
                p.retain(|s| s != "<inline>");
                // `super::super::…`: one module up per further `super`.
                let ups = tail.iter().take_while(|s| *s == "super").count();
                p.truncate(p.len().saturating_sub(ups));
                p.extend(tail.into_iter().skip(ups));
                paths.push(p);
            }
        }
    }
    paths
}

/// The paths after a `crate::` (or `super::`): `a::b::C` gives [a, b, C]; a group
/// `{a::X, b::{Y, Z}}` gives each of its members.
fn path_tails(rest: &str) -> Vec<Vec<String>> {
    let rest = rest.trim_start();
    if let Some(group) = rest.strip_prefix('{') {
        let mut depth = 1;
        let mut end = group.len();
        for (i, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = i;
                        break;
                    }
                }
                _ => {}
            }
        }
        return split_top_level(&group[..end])
            .into_iter()
            .flat_map(path_tails)
            .collect();
    }
    let mut segs = Vec::new();
    let mut s = rest;
    loop {
        let word: String = s
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if word.is_empty() {
            break;
        }
        segs.push(word.clone());
        s = &s[word.len()..];
        if let Some(next) = s.strip_prefix("::") {
            if next.trim_start().starts_with('{') {
                return path_tails(next)
                    .into_iter()
                    .map(|t| segs.iter().cloned().chain(t).collect())
                    .collect();
            }
            s = next;
        } else {
            break;
        }
    }
    if segs.is_empty() { vec![] } else { vec![segs] }
}

fn split_top_level(s: &str) -> Vec<&str> {
    let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&s[start..]);
    parts.into_iter().filter(|p| !p.trim().is_empty()).collect()
}

/// The edges file → file of the sources, each with the path that made it.
fn edges(sources: &BTreeMap<PathBuf, String>) -> Vec<(PathBuf, PathBuf, String)> {
    let files: BTreeSet<PathBuf> = sources.keys().cloned().collect();
    let mut out = Vec::new();
    for (file, text) in sources {
        let module = module_of(file);
        let dir = module
            .iter()
            .fold(PathBuf::from("src"), |d, seg| d.join(seg));
        let children: BTreeSet<String> = files
            .iter()
            .filter_map(|f| {
                let rel = f.strip_prefix(&dir).ok()?;
                let first = rel.iter().next()?.to_string_lossy().into_owned();
                let name = first.trim_end_matches(".rs").to_owned();
                (rel.iter().count() == 1 && name != "mod"
                    || rel.ends_with("mod.rs") && rel.iter().count() == 2)
                    .then_some(name)
            })
            .collect();
        for path in referenced_paths(&strip(text), &module, &children) {
            let target = resolve(&path, &files);
            if &target != file {
                out.push((file.clone(), target, path.join("::")));
            }
        }
    }
    out
}

/// Every violation of the rule in `sources` (paths relative to the crate root, `src/…`).
fn violations(sources: &BTreeMap<PathBuf, String>, layers: &BTreeMap<String, u32>) -> Vec<String> {
    let top = |f: &Path| module_of(f).first().cloned().unwrap_or_default();
    let mut problems = Vec::new();
    let mut graph: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for (from, to, path) in edges(sources) {
        if to == Path::new("src/lib.rs") {
            problems.push(format!(
                "{}: `crate::{path}` goes through lib.rs: name the module",
                from.display()
            ));
            continue;
        }
        let (a, b) = (top(&from), top(&to));
        if a == b {
            graph.entry(from.clone()).or_default().insert(to.clone());
            continue;
        }
        match (layers.get(&a), layers.get(&b)) {
            (Some(la), Some(lb)) if lb < la => {}
            (Some(la), Some(lb)) => problems.push(format!(
                "{}: `{path}` is {b} (layer {lb}), not below {a} (layer {la})",
                from.display()
            )),
            _ => problems.push(format!(
                "{}: `{path}`: {a} or {b} is not in lib.rs's layer table",
                from.display()
            )),
        }
    }
    // Cycles among the files of one top-level module (depth-first search).
    fn visit(
        node: &PathBuf,
        graph: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        state: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
        problems: &mut Vec<String>,
    ) {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next) {
                Some(1) => {
                    let from = stack.iter().position(|n| n == next).unwrap_or(0);
                    let cycle: Vec<String> = stack[from..]
                        .iter()
                        .chain([next])
                        .map(|p| p.display().to_string())
                        .collect();
                    problems.push(format!("cycle: {}", cycle.join(" -> ")));
                }
                Some(_) => {}
                None => visit(next, graph, state, stack, problems),
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
    }
    let mut state = BTreeMap::new();
    let nodes: Vec<PathBuf> = graph.keys().cloned().collect();
    for node in &nodes {
        if !state.contains_key(node) {
            visit(node, &graph, &mut state, &mut Vec::new(), &mut problems);
        }
    }
    problems
}

fn crate_sources() -> BTreeMap<PathBuf, String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|x| x == "rs") {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    walk(&root().join("src"), &mut files);
    files
        .into_iter()
        .filter_map(|f| {
            let rel = f.strip_prefix(root()).unwrap().to_path_buf();
            let skip = rel.starts_with("src/bin") || rel == Path::new("src/lib.rs");
            (!skip).then(|| (rel, std::fs::read_to_string(&f).unwrap()))
        })
        .collect()
}

#[test]
fn every_module_uses_only_lower_layers_and_no_folder_has_a_cycle() {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let layers = layer_table(&lib);
    let declared = declared_modules(&lib);
    let tabled: BTreeSet<String> = layers.keys().cloned().collect();
    assert_eq!(
        declared, tabled,
        "lib.rs's modules and its layer table differ"
    );
    let sources = crate_sources();
    assert!(sources.len() > 40, "the sources were read");
    let problems = violations(&sources, &layers);
    assert!(
        problems.is_empty(),
        "the layering of lib.rs is broken:\n{}",
        problems.join("\n")
    );
    // The check saw the crate's real edges (not vacuous).
    let edges = edges(&sources);
    assert!(
        edges
            .iter()
            .any(|(f, t, _)| f.ends_with("controller.rs") && t.ends_with("cascade/mod.rs"))
    );
    assert!(edges.len() > 200, "{} edges", edges.len());
}

/// The check flags what it must: an upward import, one at the same layer, a path through
/// lib.rs, and a cycle inside a folder; a `super` inside the unit tests is the file itself.
#[test]
fn the_checker_flags_upward_imports_root_paths_and_cycles() {
    let layers: BTreeMap<String, u32> = [("error", 0), ("window", 1), ("params", 2), ("sim", 9)]
        .map(|(m, l)| (m.to_owned(), l))
        .into();
    let file = |p: &str, t: &str| (PathBuf::from(p), t.to_owned());
    let ok: BTreeMap<PathBuf, String> = [
        file("src/error/mod.rs", "mod state;\npub use state::X;\n"),
        file("src/error/state.rs", "pub struct X;\n"),
        file(
            "src/window.rs",
            "use crate::error::X; // crate::sim::Y in a comment\nlet s = \"crate::sim::Z\";\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
        ),
        file("src/params.rs", "use crate::{error::X, window::W};\n"),
        file("src/sim/mod.rs", "pub mod run;\n"),
        file("src/sim/run.rs", "use crate::params::P;\n"),
    ]
    .into();
    assert_eq!(violations(&ok, &layers), Vec::<String>::new());
    // A restricted visibility names a module without using it.
    let mut visibility = ok.clone();
    visibility.insert(
        "src/error/state.rs".into(),
        "pub(in crate::error) fn f() {}\n".into(),
    );
    assert_eq!(violations(&visibility, &layers), Vec::<String>::new());
    let mut bad = ok.clone();
    bad.insert(
        "src/window.rs".into(),
        "use crate::sim::run::Loop;\nuse crate::params::P;\nfn f() { crate::X; }\n".into(),
    );
    bad.insert("src/error/state.rs".into(), "use super::X;\n".into());
    let problems = violations(&bad, &layers);
    let has = |needle: &str| problems.iter().any(|p| p.contains(needle));
    assert!(has("`sim::run::Loop` is sim (layer 9)"), "{problems:?}");
    assert!(has("`params::P` is params (layer 2)"), "{problems:?}");
    assert!(has("goes through lib.rs"), "{problems:?}");
    assert!(has("cycle: src/error/"), "{problems:?}");
}

#[test]
fn paths_and_groups_are_read_as_written() {
    assert_eq!(
        path_tails("{error::{A, B}, window::W};"),
        [vec!["error", "A"], vec!["error", "B"], vec!["window", "W"]]
            .map(|v| v.into_iter().map(String::from).collect::<Vec<_>>())
    );
    assert_eq!(
        strip("a // crate::x\nb \"crate::y\" c /* crate::z */ d"),
        "a \nb  c  d"
    );
    assert_eq!(
        module_of(Path::new("src/sim/controllers/mod.rs")),
        ["sim", "controllers"]
    );
}
