//! The one-way pipeline of the crate docs holds: every `crate::…` path in `src/` names a
//! module of a lower layer than the file's own (the table in `src/lib.rs` is the
//! declaration), and the files inside a module use each other without cycles.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

const SRC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/src");

/// `| layer | [`module`] | … |` rows of the crate docs' architecture table.
fn declared_layers() -> BTreeMap<String, usize> {
    let lib = fs::read_to_string(Path::new(SRC).join("lib.rs")).unwrap();
    let mut layers = BTreeMap::new();
    for line in lib.lines() {
        let Some(row) = line.strip_prefix("//! | ") else {
            continue;
        };
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        if let (Ok(layer), Some(module)) = (cells[0].parse::<usize>(), cells.get(1)) {
            // `[`module`]` or `[`module`](mod@module)`: the name between the backticks.
            let module = module.split('`').nth(1).unwrap_or(module);
            layers.insert(module.to_string(), layer);
        }
    }
    layers
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without its comments (doc links are not dependencies).
fn code(path: &Path) -> String {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first path segment after each occurrence of `prefix`, braces expanded
/// (`crate::{a, b::c}` gives `a` and `b`).
fn first_segments(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(inner) = rest.strip_prefix('{') {
            let mut depth = 1;
            let end = inner
                .char_indices()
                .find(|&(_, c)| {
                    depth += match c {
                        '{' => 1,
                        '}' => -1,
                        _ => 0,
                    };
                    depth == 0
                })
                .map_or(inner.len(), |(k, _)| k);
            let mut depth = 0;
            let mut start = 0;
            let body = &inner[..end];
            for (k, c) in body.char_indices().chain([(body.len(), ',')]) {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        let item = body[start..k].trim();
                        let name = item.split("::").next().unwrap_or("").trim();
                        if !name.is_empty() {
                            out.insert(name.to_string());
                        }
                        start = k + 1;
                    }
                    _ => {}
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
    }
    out
}

/// The top-level module of a file under `src/` (`None` for `lib.rs`).
fn module_of(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(SRC).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    if rel.components().count() == 1 {
        let stem = first.trim_end_matches(".rs");
        (stem != "lib").then(|| stem.to_string())
    } else {
        Some(first)
    }
}

#[test]
fn every_module_is_declared_in_the_layer_table() {
    let layers = declared_layers();
    let mut files = Vec::new();
    rust_files(Path::new(SRC), &mut files);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| module_of(f)).collect();
    let declared: BTreeSet<String> = layers.keys().cloned().collect();
    assert_eq!(
        modules, declared,
        "src/ modules against the crate docs' table"
    );
}

#[test]
fn no_module_uses_a_module_of_its_own_or_a_higher_layer() {
    let layers = declared_layers();
    let mut files = Vec::new();
    rust_files(Path::new(SRC), &mut files);
    let mut upward = Vec::new();
    for file in &files {
        let Some(module) = module_of(file) else {
            continue;
        };
        let own = layers[&module];
        for target in first_segments(&code(file), "crate::") {
            if target == module {
                continue;
            }
            match layers.get(&target) {
                Some(&layer) if layer < own => {}
                Some(&layer) => upward.push(format!(
                    "{} (layer {own}) uses crate::{target} (layer {layer})",
                    file.strip_prefix(SRC).unwrap().display()
                )),
                None => upward.push(format!(
                    "{} uses crate::{target}, which the table does not declare",
                    file.strip_prefix(SRC).unwrap().display()
                )),
            }
        }
    }
    assert!(upward.is_empty(), "upward uses:\n{}", upward.join("\n"));
}

/// Inside each folder, the files (and subfolders) a file names through `super::x` or
/// `crate::module::x`; `mod.rs` is the folder's root and may use its children.
fn sibling_edges(dir: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let siblings: BTreeSet<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_name()?.to_str()?.to_string();
            if p.is_dir() {
                Some(name)
            } else {
                name.strip_suffix(".rs")
                    .filter(|n| *n != "mod")
                    .map(str::to_string)
            }
        })
        .collect();
    let module_path = format!(
        "crate::{}::",
        dir.strip_prefix(SRC)
            .unwrap()
            .to_str()
            .unwrap()
            .replace('/', "::")
    );
    let mut edges = BTreeMap::new();
    for name in &siblings {
        let path = dir.join(format!("{name}.rs"));
        let file = if path.exists() {
            path
        } else {
            dir.join(name).join("mod.rs")
        };
        if !file.exists() {
            continue;
        }
        let text = code(&file);
        let mut uses = first_segments(&text, "super::");
        uses.extend(first_segments(&text, &module_path));
        let uses: BTreeSet<String> = uses
            .into_iter()
            .filter(|u| siblings.contains(u) && u != name)
            .collect();
        edges.insert(name.clone(), uses);
    }
    edges
}

fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(k) = stack.iter().position(|n| n == node) {
            let mut cycle = stack[k..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        stack.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|n| visit(n, edges, &mut Vec::new(), &mut done))
}

fn dirs(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.push(path.clone());
            dirs(&path, out);
        }
    }
}

#[test]
fn files_inside_a_module_use_each_other_without_cycles() {
    let mut all = Vec::new();
    dirs(Path::new(SRC), &mut all);
    for dir in all {
        if let Some(cycle) = find_cycle(&sibling_edges(&dir)) {
            panic!(
                "{}: the files form a cycle {}",
                dir.strip_prefix(SRC).unwrap().display(),
                cycle.join(" -> ")
            );
        }
    }
}

#[test]
fn the_checks_see_a_planted_cycle_and_an_upward_use() {
    let mut edges = BTreeMap::new();
    edges.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    edges.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert!(find_cycle(&edges).is_some());
    edges.insert("b".to_string(), BTreeSet::new());
    assert!(find_cycle(&edges).is_none());
    let uses = first_segments(
        "use crate::{model::State, sim::X};\nlet x = crate::control::f();",
        "crate::",
    );
    assert_eq!(
        uses,
        BTreeSet::from(["control".into(), "model".into(), "sim".into()])
    );
}
