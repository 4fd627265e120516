//! `dispersion sample DIR --index I` recomputes sample I of a run folder: its header and row are
//! byte for byte samples.csv's, for every study model, and a bad index is bad input.

mod common;

use common::{dispersion, run_shipped};

#[test]
fn a_recomputed_sample_is_its_samples_csv_row_for_each_model() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (study, samples, indexes) in [
        ("dualspin_default", 70_000u64, [0u64, 65_537, 69_999]),
        ("dualspin_linear", 20_000, [1, 777, 19_999]),
        ("penetration_steel_2024", 20_000, [0, 4_242, 19_998]),
        ("dualspin_sim", 300, [0, 150, 299]),
    ] {
        let out = dir.path().join(study);
        let n = samples.to_string();
        run_shipped(
            study,
            &out,
            &["--samples", &n, "--samples-csv", "true", "--no-report"],
        );
        let csv = std::fs::read_to_string(out.join("samples.csv")).expect("samples.csv");
        let lines: Vec<&str> = csv.lines().collect();
        for i in indexes {
            let o = dispersion(&[
                "sample",
                out.to_str().expect("utf8"),
                "--index",
                &i.to_string(),
            ]);
            assert!(
                o.status.success(),
                "{study} {i}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let text = String::from_utf8(o.stdout).expect("utf8");
            let mut printed = text.lines();
            assert_eq!(printed.next(), Some(lines[0]), "{study}: the header");
            assert_eq!(
                printed.next(),
                Some(lines[1 + i as usize]),
                "{study}: sample {i} is its row of samples.csv"
            );
            let simulate = printed.next();
            if study == "penetration_steel_2024" {
                assert_eq!(
                    simulate, None,
                    "no trajectory line for a penetration sample"
                );
            } else {
                let line = simulate.expect("a trajectory line");
                assert!(
                    line.starts_with("# trajectory: dispersion simulate dualspin --alpha "),
                    "{study}: {line}"
                );
            }
        }
    }
}

#[test]
fn an_index_past_the_study_is_bad_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let o = dispersion(&[
        "run",
        "--samples",
        "1000",
        "--backend",
        "cpu",
        "--no-report",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = dispersion(&["sample", out.to_str().expect("utf8"), "--index", "1000"]);
    assert_eq!(o.status.code(), Some(2), "exit code 2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--index") && err.contains("1000") && err.contains("0..1000"),
        "{err}"
    );
}
