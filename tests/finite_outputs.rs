//! A sample whose outputs are not numbers is no result: values the f32 kernels cannot
//! represent are rejected when read, sampled ones make their sample invalid under a named rule,
//! and outputs that are not finite are counted under a rule of their own, on both backends.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .args(args)
        .env_remove("DISPERSION_GPU_TESTS")
        .output()
        .expect("the binary starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn summary_of(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json written");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// A groups-form study with `sigma` and `eta` as given.
fn groups_study(sigma: &str, eta: &str) -> String {
    format!(
        r#"
name = "f32 range"
model = "dualspin"
samples = 4000
seed = 7
[inputs]
alpha = 0.9
beta1 = 0.75
beta2 = 0.4
rho = {{ dist = "uniform", min = -0.1, max = 0.1 }}
sigma = {sigma}
eta = {eta}
r = 0.0
"#
    )
}

/// Run `study` on `backend` into `dir/backend`; the summary and samples.csv.
fn run_study(dir: &Path, study: &str, backend: &str) -> (serde_json::Value, Vec<u8>) {
    let path = dir.join("study.toml");
    std::fs::write(&path, study).expect("write study");
    let out = dir.join(backend);
    let o = run(&[
        "run",
        path.to_str().expect("utf8"),
        "--backend",
        backend,
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{backend}: {}", stderr(&o));
    (
        summary_of(&out),
        std::fs::read(out.join("samples.csv")).expect("samples.csv"),
    )
}

/// The count of the invalid rule whose name starts with `prefix`, 0 if absent.
fn rule_count(summary: &serde_json::Value, prefix: &str) -> u64 {
    summary["invalid_rules"]
        .as_array()
        .expect("invalid_rules")
        .iter()
        .find(|r| r[0].as_str().is_some_and(|n| n.starts_with(prefix)))
        .map_or(0, |r| r[1].as_u64().expect("count"))
}

#[test]
fn values_outside_the_f32_normal_range_are_rejected_when_read() {
    let dir = tempfile::tempdir().expect("tempdir");
    let default = run(&["default-study"]);
    let default = String::from_utf8(default.stdout).expect("utf8");
    let omega_line = default
        .lines()
        .find(|l| l.starts_with("Omega"))
        .expect("the default study sets Omega");
    for (omega, needle) in [
        (
            "1e-40",
            "inputs.Omega = 0.0000000000000000000000000000000000000001: must be 0 or within the f32 normal range",
        ),
        (
            "1e-20",
            "inputs (derived sigma = k / (J Omega^2) of the nominal design) = ",
        ),
    ] {
        let study = default.replace(omega_line, &format!("Omega = {omega}"));
        let path = dir.path().join("omega.toml");
        std::fs::write(&path, study).expect("write");
        let out = dir.path().join("out");
        let o = run(&[
            "run",
            path.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert_eq!(o.status.code(), Some(2), "Omega = {omega}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(needle),
            "Omega = {omega}: {}",
            stderr(&o)
        );
        assert!(
            stderr(&o).contains("1.1754944e-38 <= |x| <= 3.4028235e38"),
            "the range is named"
        );
        assert!(!out.exists(), "nothing is written for a rejected study");
    }
    // The same rule for a batch CSV.
    let csv = dir.path().join("cases.csv");
    std::fs::write(
        &csv,
        "alpha,beta1,beta2,rho,sigma,eta,r\n0.9,0.75,0.4,0.0,1e-39,0.5,0.0\n",
    )
    .expect("write");
    let o = run(&["eval", "dualspin", "--input", csv.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains("line 2 column sigma = 1e-39: must be 0 or within the f32 normal range"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn non_finite_outputs_make_a_sample_invalid_never_a_failure() {
    let dir = tempfile::tempdir().expect("tempdir");
    // eta = 3e38 overflows the Eq. 5 numerator and denominator: T = inf / inf.
    let (s, _) = run_study(dir.path(), &groups_study("1.0", "3e38"), "cpu");
    assert_eq!(s["valid"], 0, "no sample is a result");
    assert_eq!(s["invalid"], 4000);
    assert_eq!(rule_count(&s, "non-finite output"), 4000);
    let ls = &s["limit_states"][0];
    assert_eq!(ls["failures"], 0, "not counted as failures");
    assert_eq!(ls["n"], 0, "nor as successes");
}

#[test]
fn sampled_subnormal_values_are_invalid_on_both_backends() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A uniform sigma on [0, 1e-37]: about 11.75% of draws fall below the f32 normal range.
    let study = groups_study(r#"{ dist = "uniform", min = 0.0, max = 1e-37 }"#, "0.5");
    let (s, cpu_csv) = run_study(dir.path(), &study, "cpu");
    let bad = rule_count(&s, "inputs and groups zero or in the f32 normal range");
    assert!(
        (400..540).contains(&bad),
        "{bad} of 4000 below 1.18e-38 (expected about 470)"
    );
    assert_eq!(s["invalid"], bad, "no other rule fires");
    if common::gpu().is_none() {
        return;
    }
    let (g, gpu_csv) = run_study(dir.path(), &study, "gpu");
    assert_eq!(g["invalid_rules"], s["invalid_rules"]);
    assert!(cpu_csv == gpu_csv, "CPU and GPU samples.csv differ");
}

#[test]
fn the_decay_rate_is_one_over_t_and_finite_where_t_is_not() {
    let dir = tempfile::tempdir().expect("tempdir");
    // rho spans the lambda = 0 crossing of this design: lambda = rho (alpha - 1) + beta1 - r
    // vanishes at rho = 7.5.
    let study = groups_study("1.0", "0.5").replace(
        r#"rho = { dist = "uniform", min = -0.1, max = 0.1 }"#,
        r#"rho = { dist = "uniform", min = 5.0, max = 10.0 }"#,
    );
    let (_, csv) = run_study(dir.path(), &study, "cpu");
    let text = String::from_utf8(csv).expect("utf8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (t, d, lam) = (col("T"), col("decay_rate"), col("lambda"));
    let mut crossings = 0;
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        let (t, d): (f64, f64) = (v[t].parse().expect("T"), v[d].parse().expect("decay_rate"));
        assert!(d.is_finite(), "decay_rate finite: {line}");
        if t.is_finite() {
            assert!((d * t - 1.0).abs() < 1e-5, "decay_rate = 1/T: {line}");
        } else {
            assert_eq!(d, 0.0, "zero where T is infinite: {line}");
        }
        crossings += usize::from(v[lam].parse::<f64>().expect("lambda").abs() < 0.01);
    }
    assert!(crossings > 0, "the study reaches lambda near 0");
}
