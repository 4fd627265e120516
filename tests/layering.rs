//! The rooms of `src/` and the direction of their imports: a room may name (`crate::ROOM`) only
//! rooms below it in [`ORDER`], the order the README's Layout section states. Tests may reach
//! anywhere; this one reads the sources as text.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level rooms of `src/`, lowest first.
const ORDER: [&str; 16] = [
    "error", "exact", "sampling", "stats", "methods", "model", "shaders", "lanes", "kernels",
    "engine", "study", "report", "run", "store", "cli", "commands",
];

/// Upward references still to be moved (from, to): each must still occur, so the list only
/// shrinks.
const KNOWN_UPWARD: &[(&str, &str)] = &[];

fn rank(room: &str) -> Option<usize> {
    ORDER.iter().position(|r| *r == room)
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The room of a source file: its first component below `src/`, without `.rs`.
fn room_of(src: &Path, file: &Path) -> String {
    let first = file
        .strip_prefix(src)
        .expect("below src/")
        .components()
        .next()
        .expect("a component");
    let name = first.as_os_str().to_str().expect("utf8 path");
    name.strip_suffix(".rs").unwrap_or(name).to_string()
}

/// The rooms a line of code names: `crate::ROOM` and each first segment of `crate::{A, B::..}`.
fn rooms_named(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        if i > 0 && code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue; // `dispersion_crate::` and the like
        }
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 0;
            let mut item_start = true;
            let mut word = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if c.is_alphanumeric() || c == '_' => {
                        if item_start {
                            word.push(c);
                        }
                    }
                    _ => {
                        if !word.is_empty() {
                            found.push(std::mem::take(&mut word));
                            item_start = false;
                        }
                    }
                }
            }
            if !word.is_empty() {
                found.push(word);
            }
        } else {
            let word: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            found.push(word);
        }
    }
    found
}

#[test]
fn every_import_runs_down() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut upward: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    for file in &files {
        let from = room_of(&src, file);
        if from == "lib" || from == "main" {
            continue; // the crate root and the binary sit above every room
        }
        let from_rank = rank(&from).unwrap_or_else(|| panic!("room '{from}' is not in ORDER"));
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "tests.rs" || name.ends_with("_tests.rs") {
            continue; // tests may reach anywhere
        }
        let text = std::fs::read_to_string(file).expect("a readable source");
        let code_lines = text.lines().take_while(|l| l.trim() != "#[cfg(test)]");
        for (n, line) in code_lines.enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for to in rooms_named(code) {
                if to == from || to == "self" || to == "super" {
                    continue;
                }
                let Some(to_rank) = rank(&to) else { continue };
                edges.entry(from.clone()).or_default().insert(to.clone());
                if to_rank > from_rank {
                    upward
                        .entry((from.clone(), to.clone()))
                        .or_default()
                        .push(format!("{}:{}", file.display(), n + 1));
                }
            }
        }
    }
    let unexpected: Vec<String> = upward
        .iter()
        .filter(|(k, _)| !KNOWN_UPWARD.contains(&(k.0.as_str(), k.1.as_str())))
        .map(|((a, b), at)| format!("{a} -> {b}: {}", at.join(", ")))
        .collect();
    assert!(
        unexpected.is_empty(),
        "imports that point up:\n{}",
        unexpected.join("\n")
    );
    let gone: Vec<_> = KNOWN_UPWARD
        .iter()
        .filter(|(a, b)| !upward.contains_key(&(a.to_string(), b.to_string())))
        .collect();
    assert!(
        gone.is_empty(),
        "moved already, remove from KNOWN_UPWARD: {gone:?}"
    );
    let known = |a: &str, b: &str| KNOWN_UPWARD.contains(&(a, b)) || KNOWN_UPWARD.contains(&(b, a));
    let cycles: Vec<String> = edges
        .iter()
        .flat_map(|(a, tos)| tos.iter().map(move |b| (a, b)))
        .filter(|(a, b)| a < b && edges.get(*b).is_some_and(|t| t.contains(*a)))
        .filter(|(a, b)| !known(a, b))
        .map(|(a, b)| format!("{a} <-> {b}"))
        .collect();
    assert!(cycles.is_empty(), "two-room cycles: {cycles:?}");
}

#[test]
fn the_readme_states_the_order() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md");
    let stated = format!("`{} < main`", ORDER.join(" < "));
    assert!(
        readme.contains(&stated),
        "README's Layout section states the layer order {stated}"
    );
}

#[test]
fn grouped_imports_are_seen() {
    assert_eq!(
        rooms_named("use crate::{engine::cpu::X, kernels::{a, b}, run};"),
        ["engine", "kernels", "run"]
    );
    assert_eq!(rooms_named("let x = crate::stats::f(1);"), ["stats"]);
    assert!(rooms_named("use dispersion_crate::x;").is_empty());
}

/// One place for unit tests: `mod tests` at the foot of the file they test, or, for a folder
/// module, `tests.rs` in its folder, declared by its `mod.rs` without a `#[path]`.
#[test]
fn unit_tests_sit_in_one_of_two_places() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut misplaced = Vec::new();
    for file in &files {
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let code = std::fs::read_to_string(file).expect("a readable source");
        let declares_file = code.contains("mod tests;");
        let in_folder_module = name == "mod.rs";
        if (name != "tests.rs" && name.contains("tests"))
            || (declares_file && !in_folder_module)
            || (declares_file && !file.with_file_name("tests.rs").exists())
            || code.contains("_tests.rs\"]")
        {
            misplaced.push(
                file.strip_prefix(&src)
                    .unwrap_or(file)
                    .display()
                    .to_string(),
            );
        }
    }
    assert!(misplaced.is_empty(), "unit tests elsewhere: {misplaced:?}");
}
