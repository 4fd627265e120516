//! The README's Quick start runs as written from the repository root: every line, in a copy of
//! the files it reads, with smaller sample counts for the runs and without `bench`.

mod common;

use std::path::Path;
use std::process::Command;

const README: &str = include_str!("../README.md");

/// The command lines of the Quick start block that use the binary, comments removed.
fn quick_start_lines() -> Vec<String> {
    let section = &README[README
        .find("## Quick start")
        .expect("a Quick start section")..];
    let block = section
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a sh block");
    block
        .lines()
        .filter(|l| l.starts_with("$B "))
        .map(|l| l.split(" #").next().unwrap_or(l).trim().to_owned())
        .collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create folder");
    for e in std::fs::read_dir(from).expect("read folder") {
        let e = e.expect("entry");
        std::fs::copy(e.path(), to.join(e.file_name())).expect("copy a file");
    }
}

/// The value after `flag` in a command line.
fn value_of<'a>(line: &'a str, flag: &str) -> Option<&'a str> {
    let mut words = line.split_whitespace();
    words.find(|w| *w == flag)?;
    words.next()
}

#[test]
fn every_quick_start_line_runs_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("tempdir");
    for sub in ["studies", "examples"] {
        copy_dir(&root.join(sub), &dir.path().join(sub));
    }
    let lines = quick_start_lines();
    assert!(lines.len() >= 10, "the Quick start lines: {lines:?}");
    let gpu = common::gpu().is_some();
    let mut outs = Vec::new();
    for line in &lines {
        if line == "$B bench" || (line.contains("--backend gpu") && !gpu) {
            eprintln!("skipped: {line}");
            continue;
        }
        let mut cmd = line.clone();
        if cmd.starts_with("$B run ") && !cmd.contains("--samples") {
            let n = if cmd.contains("dualspin_sim") {
                64
            } else {
                100_000
            };
            cmd.push_str(&format!(" --samples {n}"));
        }
        let o = Command::new("sh")
            .args(["-c", &cmd])
            .current_dir(dir.path())
            .env("B", env!("CARGO_BIN_EXE_dispersion"))
            .env_remove("DISPERSION_GPU_TESTS")
            .output()
            .expect("sh starts");
        assert!(
            o.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        if let Some(out) = value_of(line, "--out") {
            assert!(
                !outs.contains(&out),
                "{line}: --out {out} is another command's folder"
            );
            outs.push(out);
        }
        if line.starts_with("$B eval ") {
            let input = value_of(line, "--input").expect("eval reads --input");
            let output = value_of(line, "--output").expect("eval writes --output");
            let rows = |p: &str| {
                std::fs::read_to_string(dir.path().join(p))
                    .expect("read a CSV")
                    .lines()
                    .count()
            };
            assert!(rows(input) > 2, "{input}: a handful of cases");
            assert_eq!(rows(output), rows(input), "{line}: one output row a case");
        }
    }
    // No run replaced another's outputs.
    for out in &outs {
        assert!(
            dir.path().join(out).join("summary.json").exists(),
            "{out}/summary.json is still there"
        );
    }
}
