//! The house's layering, checked from the code's own paths: no two files of `src/` reach each
//! other in a loop, and the top-level modules depend one way, in the order of
//! [`LAYERS`] (a module uses only modules before it). A new import that runs back up fails
//! here with the files and the path that tie them.
//!
//! Read: every `crate::…`, `super::…`, `self::…` and (in the command line) `spanwind::…` path
//! of a file, comments left out, `use` groups expanded; each resolves to the deepest module file
//! it names. A `mod.rs` declaring and re-exporting its own children is no dependency of it on
//! them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules from the ground up: each may use only those before it.
const LAYERS: [&str; 16] = [
    "request",
    "numeric",
    "stats",
    "wind",
    "aero",
    "structure",
    "viv",
    "case",
    "freq",
    "time",
    "rig",
    "ident",
    "report",
    "campaign",
    "lib",
    "cli",
];

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file: src/a/b.rs → [a, b]; src/a/mod.rs → [a]; src/lib.rs → [].
fn module_of(src: &Path, p: &Path) -> Vec<String> {
    let rel = p.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts
        .last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        parts.pop();
    }
    parts
}

/// The code of a file without its comments and its unit tests (a `#[cfg(test)]` module at the
/// end of a file may use what stands above it: the tests are no part of the layering).
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(k) => &text[..k],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(k) => &l[..k],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `a::{b, c::{d, e}}` → [a::b, a::c::d, a::c::e].
fn expand(tree: &str) -> Vec<String> {
    let t = tree.trim();
    let Some(open) = t.find('{') else {
        return vec![t.split(" as ").next().unwrap_or(t).trim().to_string()];
    };
    let prefix = &t[..open];
    let inner = &t[open + 1..t.rfind('}').unwrap_or(t.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(|p| expand(p))
        .map(|p| format!("{prefix}{p}"))
        .collect()
}

/// Every path of the file that starts at the crate, a parent, itself or the library.
fn paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    // `use` items, groups expanded.
    let mut rest = code;
    while let Some(k) = rest.find("use ") {
        let before = rest[..k].chars().last();
        rest = &rest[k + 4..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(end) = rest.find(';') {
            out.extend(expand(&rest[..end]));
            rest = &rest[end..];
        }
    }
    // Paths written in place.
    let bytes = code.as_bytes();
    for root in ["crate::", "super::", "spanwind::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(root) {
            let at = from + k;
            from = at + root.len();
            if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
                continue;
            }
            let end = code[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map(|e| at + e)
                .unwrap_or(code.len());
            out.push(code[at..end].trim_end_matches(':').to_string());
        }
    }
    out
}

/// The module a path names, as the deepest module of `modules` it reaches.
fn resolve(path: &str, from: &[String], modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let segs: Vec<&str> = path.split("::").map(str::trim).collect();
    let mut base: Vec<String> = match segs.first().copied() {
        Some("crate") | Some("spanwind") => Vec::new(),
        Some("self") => from.to_vec(),
        Some("super") => {
            // A file's module is itself (src/a/b.rs and src/a/b/mod.rs are both a::b): super
            // is its parent either way.
            let mut b = from.to_vec();
            b.pop();
            let mut i = 1;
            while segs.get(i) == Some(&"super") {
                b.pop();
                i += 1;
            }
            let mut full = b;
            full.extend(segs[i..].iter().map(|s| s.to_string()));
            return deepest(full, modules);
        }
        _ => return None,
    };
    base.extend(segs[1..].iter().map(|s| s.to_string()));
    deepest(base, modules)
}

fn deepest(mut p: Vec<String>, modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    while !p.is_empty() {
        if modules.contains(&p) {
            return Some(p);
        }
        p.pop();
    }
    None
}

fn top(m: &[String]) -> &str {
    m.first().map(|s| s.as_str()).unwrap_or("lib")
}

#[test]
fn modules_depend_one_way_and_no_files_form_a_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let modules: BTreeSet<Vec<String>> = all.iter().map(|p| module_of(&src, p)).collect();
    // Edges between module files, with the path that makes each.
    let mut edges: BTreeMap<Vec<String>, BTreeMap<Vec<String>, String>> = BTreeMap::new();
    for p in &all {
        let from = module_of(&src, p);
        let is_mod = p
            .file_name()
            .is_some_and(|n| n == "mod.rs" || n == "lib.rs");
        let in_cli = top(&from) == "cli" || p.file_name().is_some_and(|n| n == "main.rs");
        let text = code(&std::fs::read_to_string(p).unwrap());
        for path in paths(&text) {
            // In the command line, `crate::` is the binary and `spanwind::` the library.
            let path = if in_cli && path.starts_with("crate::") && !path.starts_with("crate::cli") {
                continue;
            } else {
                path
            };
            let Some(to) = resolve(&path, &from, &modules) else {
                continue;
            };
            if to == from || (is_mod && to.starts_with(&from)) {
                continue;
            }
            edges
                .entry(from.clone())
                .or_default()
                .entry(to)
                .or_insert(path);
        }
    }
    let name = |m: &[String]| {
        if m.is_empty() {
            "lib".to_string()
        } else {
            m.join("::")
        }
    };
    // 1. Top-level modules in the order of LAYERS.
    let rank = |m: &[String]| {
        LAYERS
            .iter()
            .position(|l| *l == top(m))
            .unwrap_or_else(|| panic!("module {} is not in LAYERS", name(m)))
    };
    let mut upward = Vec::new();
    for (from, tos) in &edges {
        for (to, path) in tos {
            if top(from) != top(to) && rank(to) > rank(from) && top(from) != "lib" {
                upward.push(format!("{} uses {} ({path})", name(from), name(to)));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports that run back up the layers {LAYERS:?}:\n{}",
        upward.join("\n")
    );
    // 2. No circle of files (depth-first search for a back edge).
    fn visit(
        m: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeMap<Vec<String>, String>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(m.clone(), 1);
        stack.push(m.clone());
        for to in edges
            .get(m)
            .map(|t| t.keys().cloned().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            match state.get(&to).copied().unwrap_or(0) {
                1 => {
                    let k = stack.iter().position(|s| *s == to).unwrap();
                    let mut c = stack[k..].to_vec();
                    c.push(to);
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(&to, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(m.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in &modules {
        if state.get(m).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(m, &edges, &mut state, &mut Vec::new()) {
                let ties: Vec<String> = c
                    .windows(2)
                    .map(|w| {
                        format!(
                            "{} -> {} ({})",
                            name(&w[0]),
                            name(&w[1]),
                            edges[&w[0]][&w[1]]
                        )
                    })
                    .collect();
                panic!("a circle of files:\n{}", ties.join("\n"));
            }
        }
    }
    // The check reads something: the frequency domain takes the structure's loaded nodes.
    assert!(edges
        .get(&vec!["freq".to_string(), "loads".to_string()])
        .is_some_and(|t| t.contains_key(&vec!["structure".to_string(), "lumping".to_string()])));
}
