//! A run that ends in bad input (exit code 2) leaves the output folder as it found it: every
//! check of the study happens before the first file is written, replaced or removed.

use std::path::Path;
use std::process::Command;
use std::time::SystemTime;

const STUDY: &str = include_str!("../studies/penetration_steel_2024.toml");

/// Bytes and modification time of every file in `dir`, sorted by name.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>, SystemTime)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("read the output folder")
        .map(|e| {
            let e = e.expect("folder entry");
            let meta = e.metadata().expect("metadata");
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("read a file"),
                meta.modified().expect("mtime"),
            )
        })
        .collect();
    files.sort_by(|a, b| a.0.cmp(&b.0));
    files
}

/// The shipped penetration study with one `[limit_state]` line replaced.
fn study_with(field: &str, value: &str) -> String {
    let line = STUDY
        .lines()
        .find(|l| l.starts_with(&format!("{field} =")))
        .unwrap_or_else(|| panic!("the shipped study sets limit_state.{field}"));
    STUDY.replace(line, &format!("{field} = {value}"))
}

#[test]
fn bad_limit_states_exit_2_and_leave_an_earlier_run_untouched() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("output folder");
    for (name, text) in [
        ("summary.json", "{\"earlier\": true}\n"),
        ("study.resolved.toml", "name = \"earlier\"\n"),
        ("samples.csv", "index,q_t\n0,0.01\n"),
    ] {
        std::fs::write(out.join(name), text).expect("an earlier run's file");
    }
    let before = snapshot(&out);
    // The f32 range of the kernels, and thresholds (factor * h) beyond it.
    let cases = [
        (
            "spall_factor",
            "3.5e38",
            "limit_state.spall_factor = 3.5e38",
        ),
        ("h", "3.5e38", "limit_state.h = 3.5e38"),
        (
            "perforation_factor",
            "3.5e38",
            "limit_state.perforation_factor = 3.5e38",
        ),
        (
            "spall_factor",
            "1e20",
            "limit_state.spall_factor * limit_state.h = 1e40",
        ),
    ];
    for (field, value, named) in cases {
        let mut text = study_with(field, value);
        if value == "1e20" {
            text = text.replace("h = 0.035", "h = 1e20");
        }
        let study = dir.path().join("bad.toml");
        std::fs::write(&study, text).expect("write the study");
        for target in [&out, &dir.path().join("fresh")] {
            let o = Command::new(env!("CARGO_BIN_EXE_dispersion"))
                .args(["run", study.to_str().expect("utf8"), "--backend", "cpu"])
                .args(["--samples", "1000", "--out", target.to_str().expect("utf8")])
                .output()
                .expect("the binary starts");
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{field} = {value}: bad input; {err}"
            );
            assert!(
                err.contains(named),
                "{field} = {value}: names the field and value: {err}"
            );
            assert!(
                err.contains("f32 normal range"),
                "{field} = {value}: names the range: {err}"
            );
            assert!(
                !err.contains("panicked"),
                "{field} = {value}: no panic: {err}"
            );
        }
        assert_eq!(
            snapshot(&out),
            before,
            "{field} = {value}: earlier outputs untouched"
        );
        assert!(
            !dir.path().join("fresh").exists(),
            "{field} = {value}: no output folder created"
        );
    }
}
