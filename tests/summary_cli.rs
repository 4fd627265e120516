//! What a reliability engineer reads in the summary of a run: limit-state ids and parts, the
//! run record (start, wall time, command line), a study hash that only the results decide, and
//! heavy-tailed outputs reported without moments.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

/// The binary, run with `args`; it must succeed.
fn run_ok(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .env_remove("DISPERSION_GPU_TESTS")
        .args(args)
        .output()
        .expect("the binary starts");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn summary_of(out: &Path) -> Value {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json written");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

fn study(name: &str) -> String {
    format!("{}/studies/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The summary and the printed summary of `samples` samples of a shipped study, on the CPU.
fn run_study(dir: &Path, name: &str, samples: u64) -> (Value, String) {
    let out = dir.join(name);
    let o = run_ok(&[
        "run",
        &study(name),
        "--samples",
        &samples.to_string(),
        "--samples-csv",
        "false",
        "--backend",
        "cpu",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    (
        summary_of(&out),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

fn ids(summary: &Value) -> Vec<String> {
    summary["limit_states"]
        .as_array()
        .expect("limit_states")
        .iter()
        .map(|l| l["id"].as_str().expect("id").to_string())
        .collect()
}

fn failures(v: &Value) -> u64 {
    v["failures"].as_u64().expect("failures")
}

/// The limit state `id` of `summary`.
fn limit<'a>(summary: &'a Value, id: &str) -> &'a Value {
    summary["limit_states"]
        .as_array()
        .expect("limit_states")
        .iter()
        .find(|l| l["id"] == id)
        .unwrap_or_else(|| panic!("limit state {id}"))
}

/// Checks that the compound limit state `id` has the parts `parts`, whose counts add up to its
/// own, the first being the limit state `parts[0]` of the same summary, and that they print.
fn assert_parts(summary: &Value, stdout: &str, id: &str, parts: &[&str]) {
    let l = limit(summary, id);
    let got: Vec<&str> = l["parts"]
        .as_array()
        .expect("parts")
        .iter()
        .map(|p| p["id"].as_str().expect("part id"))
        .collect();
    assert_eq!(got, parts, "parts of {id}");
    let sum: u64 = l["parts"]
        .as_array()
        .expect("parts")
        .iter()
        .map(failures)
        .sum();
    assert_eq!(sum, failures(l), "the parts of {id} add up to it");
    assert_eq!(
        failures(&l["parts"][0]),
        failures(limit(summary, parts[0])),
        "{id}: its first part is the limit state {}",
        parts[0]
    );
    for p in parts {
        assert!(
            stdout.contains(&format!("part {p}: ")),
            "part {p} printed: {stdout}"
        );
    }
}

/// Checks which of the outputs have reliable moments, in JSON and in print.
fn assert_moments(summary: &Value, stdout: &str, heavy: &[&str], light: &[&str]) {
    let outputs = summary["outputs"].as_array().expect("outputs");
    let of = |name: &str| {
        outputs
            .iter()
            .find(|o| o["name"] == name)
            .unwrap_or_else(|| panic!("output {name}"))
    };
    let line = |name: &str| {
        stdout
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .map(str::to_string)
    };
    for name in heavy {
        let o = of(name);
        assert_eq!(o["moments_reliable"], false, "{name}: {o}");
        assert!(o["moments_note"].is_string(), "{name}: a reason");
        if let Some(l) = line(name) {
            assert!(
                l.contains("heavy-tailed: no mean or sd") && !l.contains(", mean "),
                "{l}"
            );
        }
    }
    for name in light {
        let o = of(name);
        assert_eq!(o["moments_reliable"], true, "{name}: {o}");
        assert!(o.get("moments_note").is_none(), "{name}: no note");
        if let Some(l) = line(name) {
            assert!(l.contains(", mean ") && l.contains(", sd "), "{l}");
        }
    }
}

#[test]
fn each_model_names_its_limit_states_and_the_parts_of_the_compound_ones() {
    let dir = tempfile::tempdir().expect("tempdir");

    let (s, stdout) = run_study(dir.path(), "dualspin_default.toml", 20_000);
    assert_eq!(ids(&s), ["eq6_unstable", "t_max"], "dual-spin ids");
    assert_parts(&s, &stdout, "t_max", &["eq6_unstable", "t_ge_t_max"]);
    assert!(limit(&s, "eq6_unstable").get("parts").is_none(), "simple");
    assert!(
        stdout.contains("[t_max]") && stdout.contains("one-sided 95% upper bound"),
        "{stdout}"
    );
    assert_moments(
        &s,
        &stdout,
        &["T", "T_abs_min", "P"],
        &["lambda", "Lambda", "dissipation", "sigma_min", "k_min"],
    );

    let (s, stdout) = run_study(dir.path(), "dualspin_linear.toml", 20_000);
    assert_eq!(
        ids(&s),
        ["cubic_unstable", "t_lin_max", "eq6_unstable"],
        "linear ids"
    );
    assert_parts(
        &s,
        &stdout,
        "t_lin_max",
        &["cubic_unstable", "cubic_degenerate", "t_lin_ge_t_max"],
    );

    let (s, stdout) = run_study(dir.path(), "dualspin_sim.toml", 128);
    assert_eq!(
        ids(&s),
        ["sim_grows", "t_star_max", "eq6_unstable", "cubic_unstable"],
        "simulated ids"
    );
    assert_parts(
        &s,
        &stdout,
        "t_star_max",
        &["sim_grows", "undetermined", "t_star_ge_t_max"],
    );
    assert_moments(&s, &stdout, &["T", "T_fit", "T_lin"], &["lambda"]);

    let (s, stdout) = run_study(dir.path(), "penetration_steel_2024.toml", 5_000);
    assert_eq!(
        ids(&s),
        ["depth", "perforation", "spall"],
        "penetration ids"
    );
    assert_moments(&s, &stdout, &[], &["q_t", "q_t_over_D", "v0"]);
}

#[test]
fn the_summary_records_the_run_and_a_hash_of_what_decides_the_results() {
    let dir = tempfile::tempdir().expect("tempdir");
    let base = r#"
name = "hash"
samples = 3000
seed = 42
[inputs]
alpha = { dist = "uniform", min = 0.85, max = 1.9 }
beta1 = 0.8
beta2 = 0.6
rho = { dist = "normal", mean = 0.0, sd = 0.5 }
sigma = { dist = "lognormal", mu = 1.0, sigma = 0.4 }
eta = 3.75
r = { dist = "uniform", min = 0.0, max = 1.0 }
"#;
    let file = dir.path().join("s.toml");
    std::fs::write(&file, base).expect("write study");
    // The same study under another name.
    let renamed = dir.path().join("renamed.toml");
    std::fs::write(&renamed, base.replace("\"hash\"", "\"other name\"")).expect("write study");
    let run_with = |study: &Path, out: &str, extra: &[&str]| {
        let out = dir.path().join(out);
        let mut args = vec![
            "run",
            study.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
        ];
        args.extend_from_slice(extra);
        run_ok(&args);
        let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
        (summary_of(&out), args)
    };
    let (a, args) = run_with(
        &file,
        "a",
        &[
            "--backend",
            "cpu",
            "--threads",
            "1",
            "--samples-csv",
            "true",
        ],
    );
    let (b, _) = run_with(
        &renamed,
        "b",
        &[
            "--backend",
            "auto",
            "--threads",
            "2",
            "--samples-csv",
            "false",
        ],
    );
    let (c, _) = run_with(&file, "c", &["--backend", "cpu", "--seed", "43"]);
    let hash = |s: &Value| s["study_hash"].as_str().expect("hash").to_string();
    assert_eq!(
        hash(&a),
        hash(&b),
        "backend, threads, output folder, samples_csv and name decide no result"
    );
    assert_ne!(hash(&a), hash(&c), "the seed decides the results");

    let started = a["started_utc"].as_str().expect("started_utc");
    let b = started.as_bytes();
    assert!(
        started.len() == 20
            && b[4] == b'-'
            && b[7] == b'-'
            && b[10] == b'T'
            && b[13] == b':'
            && b[16] == b':'
            && b[19] == b'Z'
            && started.starts_with("20"),
        "RFC 3339 UTC: {started}"
    );
    let wall = a["wall_time_s"].as_f64().expect("wall_time_s");
    assert!(wall > 0.0 && wall < 600.0, "wall time {wall}");
    let argv: Vec<&str> = a["command_line"]
        .as_array()
        .expect("command_line")
        .iter()
        .map(|v| v.as_str().expect("argument"))
        .collect();
    assert_eq!(argv[1..], args, "argv after the program");
}
