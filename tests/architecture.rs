//! The shape of the code, checked: no import circle among the planning files, a thin binary,
//! files of readable size. These read the sources; they run nothing.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file below `src/`: `planning/engines/full.rs` -> `planning::engines::full`.
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|l| l == "mod") {
        parts.pop();
    }
    parts
}

/// The file that defines a module path, if any.
fn file_of(module: &[String]) -> Option<PathBuf> {
    let base = module.iter().fold(src(), |p, s| p.join(s));
    [base.with_extension("rs"), base.join("mod.rs")]
        .into_iter()
        .find(|p| p.exists())
}

/// The code of a file without its comments (line comments only: the project uses no blocks).
fn code_of(file: &Path) -> String {
    std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Paths like `crate::a::b` and `super::c` in `code`, with the braces of grouped imports
/// expanded one level (`super::{a, b::C}` gives `super::a` and `super::b::C`).
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut i = 0;
    while i < bytes.len() {
        let starts = |w: &str| bytes[i..].iter().take(w.len()).copied().eq(w.chars());
        let boundary = i == 0 || !ident(bytes[i - 1]);
        if boundary && (starts("crate::") || starts("super::")) {
            let mut j = i;
            let mut segs = Vec::new();
            loop {
                let s = j;
                while j < bytes.len() && ident(bytes[j]) {
                    j += 1;
                }
                segs.push(bytes[s..j].iter().collect::<String>());
                if bytes[j..].starts_with(&[':', ':']) {
                    j += 2;
                    if j < bytes.len() && bytes[j] == '{' {
                        let close = (j..bytes.len()).find(|&k| bytes[k] == '}').unwrap();
                        let inner: String = bytes[j + 1..close].iter().collect();
                        for item in inner.split(',') {
                            let mut p = segs.clone();
                            p.extend(
                                item.trim()
                                    .split("::")
                                    .map(|s| s.trim().to_string())
                                    .filter(|s| !s.is_empty() && s != "self"),
                            );
                            out.push(p);
                        }
                        j = close;
                        break;
                    }
                } else {
                    out.push(segs.clone());
                    break;
                }
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

/// The files of `dirs` (below `src/`) each of them depends on (module declarations and
/// re-exports of `mod.rs` files left out: they are the folders' table of contents).
fn imports_among(dirs: &[&str]) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mut files = Vec::new();
    for d in dirs {
        rust_files(&src().join(d), &mut files);
    }
    let inside = |f: &Path| dirs.iter().any(|d| f.starts_with(src().join(d)));
    let mut graph = BTreeMap::new();
    for file in files.iter().filter(|f| !f.ends_with("mod.rs")) {
        let here = module_of(file);
        let mut deps = BTreeSet::new();
        for path in paths_in(&code_of(file)) {
            let mut module: Vec<String> = match path[0].as_str() {
                "crate" => Vec::new(),
                _ => here[..here.len() - 1].to_vec(),
            };
            let mut rest = &path[1..];
            while rest.first().is_some_and(|s| s == "super") {
                module.pop();
                rest = &rest[1..];
            }
            // The longest prefix that is a file.
            let mut found = None;
            for k in (0..=rest.len()).rev() {
                let mut m = module.clone();
                m.extend(rest[..k].iter().cloned());
                if let Some(f) = file_of(&m) {
                    found = Some(f);
                    break;
                }
            }
            if let Some(f) = found {
                if f != *file && inside(&f) && !f.ends_with("mod.rs") {
                    deps.insert(f);
                }
            }
        }
        graph.insert(file.clone(), deps);
    }
    graph
}

#[test]
fn the_import_parser_reads_grouped_and_relative_paths() {
    let paths = paths_in("use super::stages::{exact_stage, validated_plan};\nuse crate::a::B;\n");
    assert_eq!(
        paths,
        vec![
            vec!["super", "stages", "exact_stage"],
            vec!["super", "stages", "validated_plan"],
            vec!["crate", "a", "B"],
        ]
    );
}

#[test]
fn planning_files_import_no_circle() {
    let graph = imports_among(&["planning"]);
    assert!(graph.len() > 20, "planning files: {}", graph.len());
    let engines = src().join("planning/engines/full.rs");
    assert!(
        graph[&engines].contains(&src().join("planning/engines/stages.rs")),
        "the parser sees the stage contract: {:?}",
        graph[&engines]
    );
    assert_no_circle(&graph);
}

#[test]
fn learning_simulation_and_experiment_files_import_no_circle() {
    let graph = imports_among(&["learn", "sim", "terrain", "experiments"]);
    assert!(graph.len() >= 30, "files: {}", graph.len());
    // The simulator is below the learners: it never imports them.
    for (file, deps) in &graph {
        if file.starts_with(src().join("sim")) {
            let up: Vec<_> = deps
                .iter()
                .filter(|d| d.starts_with(src().join("learn")))
                .collect();
            assert!(up.is_empty(), "{} imports {up:?}", file.display());
        }
    }
    assert_no_circle(&graph);
}

fn assert_no_circle(graph: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) {
    // Depth-first search for a back edge.
    fn visit(
        v: &PathBuf,
        graph: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        state: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        state.insert(v.clone(), 1);
        stack.push(v.clone());
        for w in graph.get(v).into_iter().flatten() {
            match state.get(w) {
                Some(1) => {
                    let i = stack.iter().position(|x| x == w).unwrap();
                    let mut cycle = stack[i..].to_vec();
                    cycle.push(w.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(w, graph, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(v.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in graph.keys() {
        if !state.contains_key(v) {
            if let Some(cycle) = visit(v, graph, &mut state, &mut Vec::new()) {
                let names: Vec<String> = cycle
                    .iter()
                    .map(|p| p.strip_prefix(src()).unwrap().display().to_string())
                    .collect();
                panic!("import circle: {}", names.join(" -> "));
            }
        }
    }
}

#[test]
fn the_binary_is_thin() {
    let lines = std::fs::read_to_string(src().join("main.rs"))
        .unwrap()
        .lines()
        .count();
    assert!(lines <= 150, "src/main.rs has {lines} lines");
}

#[test]
fn files_stay_readable() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > 600).then(|| format!("{} ({n} lines)", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "over 600 lines: {long:?}");
}
