//! The layer rule of ARCHITECTURE.md ("Layers"): a top-level module of `src/` uses only modules
//! of lower layers (and itself), and within one module the files do not use each other in a
//! circle (below the evaluator). Checked on the text: every `crate::…` path and every `super::…` path outside comments
//! and outside `#[cfg(test)]` modules (a unit test may build its fixtures from higher layers).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first. A module may use the modules of its own row only if it is one of
/// them itself (the row is a set of independent modules).
const LAYERS: &[&[&str]] = &[
    &["diag", "geom"],
    &["memory"],
    &["shape", "syntax"],
    &["rules", "render", "io", "fmt"],
    &["toolpath"],
    &["stone"],
    &["place"],
    &["making"],
    &["restore"],
    &["eval"],
    &["output", "assist"],
    &["explore"],
    &["host"],
    &["repl", "lsp"],
    &["cli"],
    &["watch"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|row| row.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without comments and without its `#[cfg(test)]` module, line by line.
fn code_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        if t.starts_with("//") {
            continue;
        }
        let code = match line.find("//") {
            // A `//` inside a string (a URL) is rare in this code; the paths come before it.
            Some(i) => &line[..i],
            None => line,
        };
        out.push((n + 1, code.to_string()));
    }
    out
}

/// The names following `prefix` in `line` (`crate::making::carve` → `making`, then `carve`).
fn paths_after<'a>(line: &'a str, prefix: &str) -> Vec<Vec<&'a str>> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        let tail = &rest[i + prefix.len()..];
        rest = tail;
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let segs: Vec<&str> = tail
            .split("::")
            .map(|s| {
                s.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .next()
                    .unwrap_or("")
            })
            .take_while(|s| !s.is_empty())
            .collect();
        out.push(segs);
    }
    out
}

struct Source {
    /// Top-level module: `stone` for `src/stone/sim.rs` and `src/stone.rs`.
    top: String,
    /// File within it: `sim` for `src/stone/sim.rs`, `mod` for its `mod.rs`.
    file: String,
    rel: String,
    text: String,
}

fn sources() -> Vec<Source> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files
        .into_iter()
        .filter_map(|p| {
            let rel = p
                .strip_prefix(&src)
                .ok()?
                .to_string_lossy()
                .replace('\\', "/");
            let parts: Vec<&str> = rel.trim_end_matches(".rs").split('/').collect();
            let (top, file) = match parts.as_slice() {
                [one] => (one.to_string(), "mod".to_string()),
                [top, file] => (top.to_string(), file.to_string()),
                [top, sub, ..] => (top.to_string(), sub.to_string()),
                [] => return None,
            };
            let text = std::fs::read_to_string(&p).ok()?;
            Some(Source {
                top,
                file,
                rel,
                text,
            })
        })
        .collect()
}

#[test]
fn every_module_has_a_layer() {
    for s in sources() {
        if ["lib", "main"].contains(&s.top.as_str()) {
            continue;
        }
        assert!(
            layer(&s.top).is_some(),
            "src/{} is in module `{}`, which has no layer in tests/layers.rs (and ARCHITECTURE.md)",
            s.rel,
            s.top
        );
    }
}

#[test]
fn modules_use_only_lower_layers() {
    let mut wrong = Vec::new();
    for s in sources() {
        let Some(own) = layer(&s.top) else { continue };
        for (n, line) in code_lines(&s.text) {
            for segs in paths_after(&line, "crate::") {
                let Some(used) = segs.first() else { continue };
                if *used == s.top {
                    continue;
                }
                match layer(used) {
                    Some(l) if l < own => {}
                    _ => wrong.push(format!(
                        "src/{}:{n}: `{}` (layer {own}) uses `crate::{used}`",
                        s.rel, s.top
                    )),
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn files_of_a_module_do_not_use_each_other_in_a_circle() {
    // Edges file → file within each top-level module, from `super::x` and `crate::top::x`.
    let mut edges: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for s in sources() {
        if s.file == "mod" {
            continue;
        }
        let mut used = BTreeSet::new();
        for (_, line) in code_lines(&s.text) {
            for segs in paths_after(&line, "super::") {
                used.extend(segs.first().map(|x| x.to_string()));
            }
            for segs in paths_after(&line, "crate::") {
                if segs.first() == Some(&s.top.as_str()) {
                    used.extend(segs.get(1).map(|x| x.to_string()));
                }
            }
        }
        used.remove(&s.file);
        edges
            .entry(s.top.clone())
            .or_default()
            .insert(s.file.clone(), used);
    }
    // The evaluator and its builtins call each other by nature (a builtin applies a function
    // value); below it every module's files form layers of their own.
    let eval = layer("eval").unwrap_or(usize::MAX);
    for (top, graph) in edges
        .iter()
        .filter(|(t, _)| layer(t).is_some_and(|l| l < eval))
    {
        // Depth-first search for a back edge among the module's files.
        fn visit(
            f: &str,
            graph: &BTreeMap<String, BTreeSet<String>>,
            path: &mut Vec<String>,
            done: &mut BTreeSet<String>,
        ) -> Option<Vec<String>> {
            if let Some(i) = path.iter().position(|p| p == f) {
                let mut cycle = path[i..].to_vec();
                cycle.push(f.to_string());
                return Some(cycle);
            }
            if !done.insert(f.to_string()) {
                return None;
            }
            path.push(f.to_string());
            for g in graph.get(f).into_iter().flatten() {
                if graph.contains_key(g) {
                    if let Some(c) = visit(g, graph, path, done) {
                        return Some(c);
                    }
                }
            }
            path.pop();
            None
        }
        let mut done = BTreeSet::new();
        for f in graph.keys() {
            let mut path = Vec::new();
            if let Some(c) = visit(f, graph, &mut path, &mut done) {
                panic!(
                    "files of `{top}` use each other in a circle: {}",
                    c.join(" → ")
                );
            }
        }
    }
}

#[test]
fn the_checker_sees_paths() {
    let line = "use crate::making::carve::{self, Cut}; let x = crate::stone::Stone::new();";
    let firsts: Vec<&str> = paths_after(line, "crate::")
        .iter()
        .filter_map(|s| s.first().copied())
        .collect();
    assert_eq!(firsts, ["making", "stone"]);
    assert!(paths_after("my_crate::x", "crate::").is_empty());
    let lines = code_lines(
        "use crate::a;\n// crate::b\nfn f() {} // crate::c\n#[cfg(test)]\nuse crate::d;",
    );
    let all: Vec<String> = lines
        .iter()
        .flat_map(|(_, l)| paths_after(l, "crate::"))
        .map(|s| s.join("::"))
        .collect();
    assert_eq!(all, ["a"]);
}
