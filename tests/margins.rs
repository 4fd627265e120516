//! The limit states' margins as outputs: a `g_<limit state>` column of samples.csv per limit
//! state, negative (or zero) exactly on the rows its flag fails, and their statistics in
//! summary.json by default.

mod common;

use common::{dispersion, output_file};

#[test]
fn margins_are_columns_whose_sign_is_the_failure_and_have_statistics() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    let o = dispersion(&[
        "run",
        "--samples",
        "65536",
        "--backend",
        "cpu",
        "--samples-csv",
        "true",
        "--no-report",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    let csv = String::from_utf8(output_file(&o, &out.join("samples.csv"))).expect("utf8");
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name} in {head:?}"))
    };
    let pairs = [
        (col("g_eq6_unstable"), col("fail_unstable")),
        (col("g_t_max"), col("fail_t_max")),
    ];
    let invalid = col("invalid");
    let (mut rows, mut failing) = (0, [0; 2]);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells[invalid] != "0" {
            continue;
        }
        rows += 1;
        for (k, &(g, fail)) in pairs.iter().enumerate() {
            let g: f64 = cells[g].parse().expect("a number");
            let failed = cells[fail] == "1";
            assert_eq!(
                g <= 0.0,
                failed,
                "row {line}: margin {g} against flag {failed}"
            );
            failing[k] += u64::from(failed);
        }
    }
    assert!(
        rows > 60_000 && failing[0] > 1000 && failing[1] > failing[0],
        "{rows} {failing:?}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("parses");
    let outputs = summary["outputs"].as_array().expect("outputs");
    for name in ["g_eq6_unstable", "g_t_max"] {
        let o = outputs
            .iter()
            .find(|o| o["name"] == name)
            .unwrap_or_else(|| panic!("{name} has statistics"));
        assert!(o["mean"].as_f64().is_some_and(f64::is_finite), "{o}");
    }
}
