//! `eval dualspin` and `eval penetration` read their case file as a stream and evaluate it in
//! chunks: rows at a chunk boundary come out as alone, the output appears only when every row
//! is valid (a bad last row of a long file leaves none), standard input and output work, and
//! memory does not grow with the rows.

mod common;

use common::{dispersion, groups_cases, output_file};
use std::path::Path;
use std::process::{Command, Stdio};

/// Rows of one chunk (`commands::eval::CHUNK_ROWS`).
const CHUNK: usize = 65_536;

/// `n` penetration cases (steel on 2024-T3 at speeds from 5 km/s).
fn penetration_cases(n: usize) -> String {
    let mut s = String::from("D,rho_p,rho,Y,E,Et,C0,S,V\n");
    for i in 0..n {
        s += &format!(
            "3.175e-3,7850,2785,345e6,73.1e9,0.8e9,5328,1.338,{}\n",
            5000 + i
        );
    }
    s
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write test input");
    p.display().to_string()
}

/// The output of `eval dualspin` of `input` on `backend`.
fn eval(dir: &Path, input: &str, backend: &str) -> Vec<u8> {
    let out = dir.join(format!("out_{backend}.csv"));
    let o = dispersion(&[
        "eval",
        "dualspin",
        "--input",
        input,
        "--output",
        out.to_str().expect("utf8"),
        "--backend",
        backend,
    ]);
    output_file(&o, &out)
}

#[test]
fn rows_at_a_chunk_boundary_equal_their_one_row_eval() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = groups_cases(CHUNK + 2);
    let input = write(dir.path(), "long.csv", &text);
    let long = eval(dir.path(), &input, "cpu");
    let out_lines: Vec<&[u8]> = long.split(|&b| b == b'\n').collect();
    assert_eq!(out_lines.len(), CHUNK + 4, "header, rows, final newline");
    let header = text.lines().next().expect("header");
    for row in [CHUNK - 1, CHUNK, CHUNK + 1] {
        let case = text.lines().nth(row).expect("row");
        let one = write(dir.path(), "one.csv", &format!("{header}\n{case}\n"));
        let alone = eval(dir.path(), &one, "cpu");
        let alone_row = alone.split(|&b| b == b'\n').nth(1).expect("row");
        assert_eq!(out_lines[row], alone_row, "row {row} of the long file");
    }
    if common::gpu().is_some() {
        assert!(
            eval(dir.path(), &input, "gpu") == long,
            "GPU output of two chunks differs from CPU"
        );
    }
}

#[test]
fn a_bad_last_row_of_a_long_file_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let long = [
        (
            "dualspin",
            groups_cases(CHUNK + 10) + "0.9,0.8,0.6,0,-2,3.75,0\n",
            "sigma = -2",
        ),
        (
            "penetration",
            penetration_cases(2000) + "3.175e-3,7850,-1,345e6,73.1e9,0.8e9,5328,1.338,6500\n",
            "rho = -1",
        ),
    ];
    for (model, text, bad) in long {
        let input = write(dir.path(), &format!("{model}.csv"), &text);
        let last = text.lines().count();
        let out = dir.path().join(format!("{model}.out.csv"));
        std::fs::write(&out, "an earlier output\n").expect("earlier output");
        for output in [Some(&out), None] {
            let mut args = vec!["eval", model, "--input", &input];
            if let Some(p) = output {
                args.extend(["--output", p.to_str().expect("utf8")]);
            }
            // The spool of standard output goes to TMPDIR: checked below as well.
            let o = Command::new(env!("CARGO_BIN_EXE_dispersion"))
                .args(&args)
                .env("TMPDIR", dir.path())
                .output()
                .expect("the binary starts");
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{model}: bad input: {err}");
            assert!(
                err.contains(&format!("line {last} column {bad}")),
                "{model}: the bad cell named: {err}"
            );
            assert!(o.stdout.is_empty(), "{model}: nothing on standard output");
        }
        assert_eq!(
            std::fs::read_to_string(&out).expect("earlier output"),
            "an earlier output\n",
            "{model}: the earlier output is kept"
        );
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .filter(|n| n.to_string_lossy().ends_with(".partial"))
            .collect();
        assert!(left.is_empty(), "{model}: no temporary file left: {left:?}");
    }
}

#[cfg(unix)]
#[test]
fn standard_input_and_output_stream_too() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (model, text) in [
        ("dualspin", groups_cases(CHUNK + 3)),
        ("penetration", penetration_cases(300)),
    ] {
        let input = write(dir.path(), "in.csv", &text);
        let out = dir.path().join("out.csv");
        let to_file = output_file(
            &dispersion(&[
                "eval",
                model,
                "--input",
                &input,
                "--output",
                out.to_str().expect("utf8"),
            ]),
            &out,
        );
        let piped = Command::new(env!("CARGO_BIN_EXE_dispersion"))
            .args(["eval", model, "--input", "/dev/stdin"])
            .stdin(std::fs::File::open(&input).expect("input"))
            .stderr(Stdio::inherit())
            .output()
            .expect("the binary starts");
        assert!(piped.status.success(), "{model} from standard input");
        assert!(piped.stdout == to_file, "{model}: standard output differs");
    }
}

/// A case file of 300 000 rows took 0.7 KB a row (about 220 MB) when it was read whole; as a
/// stream it takes a chunk's worth. Run under a 100 MB data limit (heap and anonymous
/// mappings), a file read whole fails to allocate.
#[cfg(target_os = "linux")]
#[test]
fn memory_does_not_grow_with_the_rows() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = write(dir.path(), "big.csv", &groups_cases(300_000));
    let out = dir.path().join("big.out.csv");
    let o = Command::new("/bin/sh")
        .args(["-c", "ulimit -d 102400 && exec \"$0\" \"$@\""])
        .arg(env!("CARGO_BIN_EXE_dispersion"))
        .args(["eval", "dualspin", "--input", &input, "--output"])
        .arg(&out)
        .output()
        .expect("sh starts");
    let text = output_file(&o, &out);
    assert_eq!(
        text.iter().filter(|&&b| b == b'\n').count(),
        300_001,
        "every row evaluated within the limit"
    );
}
