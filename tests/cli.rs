//! The binary end to end: outputs of a run, byte-identical backends, and every class of bad
//! input giving exit code 2 with the field and value named.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dispersion"));
    c.env_remove("DISPERSION_GPU_TESTS");
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The summary.json of a run's output folder.
fn summary_of(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json written");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write test input");
    p.display().to_string()
}

const SMALL: &str = r#"
name = "small"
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
[limit_state]
t_max = 100.0
"#;

#[test]
fn run_writes_summary_samples_and_resolved_study() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = write(dir.path(), "s.toml", SMALL);
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        &study,
        "--out",
        out.to_str().expect("utf8"),
        "--backend",
        "cpu",
    ]);
    assert!(o.status.success(), "run failed: {}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("P(unstable (Eq. 6 not satisfied))"),
        "human summary: {stdout}"
    );
    let summary: serde_json::Value = summary_of(&out);
    assert_eq!(summary["rng"], "philox4x32-10/v3", "rng contract recorded");
    assert_eq!(summary["samples_done"], 3000, "all samples");
    let ls = &summary["limit_states"][0];
    let (k, n) = (
        ls["failures"].as_u64().expect("k"),
        ls["n"].as_u64().expect("n"),
    );
    assert!(k > 0 && k < n, "non-trivial failure count {k} of {n}");
    let csv = std::fs::read_to_string(out.join("samples.csv")).expect("samples.csv");
    assert_eq!(csv.lines().count(), 3001, "header + one row per sample");
    assert!(
        csv.starts_with("index,alpha,beta1,beta2,rho,sigma,eta,r,omega,gamma,lambda"),
        "header"
    );
    let fails = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth_back(3) == Some("1"))
        .count() as u64;
    assert_eq!(
        fails, k,
        "failure flags in samples.csv agree with the summary"
    );
    assert!(
        out.join("study.resolved.toml").exists(),
        "resolved study written"
    );
}

#[test]
fn default_study_runs_with_overrides() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("o");
    let o = run(&[
        "run",
        "--samples",
        "2000",
        "--seed",
        "3",
        "--backend",
        "cpu",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "default study: {}", stderr(&o));
    let s = std::fs::read_to_string(out.join("summary.json")).expect("summary");
    assert!(s.contains("\"seed\": 3"), "seed override recorded");
}

#[test]
fn gpu_and_cpu_samples_are_byte_identical() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let mut files = Vec::new();
    for backend in ["cpu", "gpu"] {
        let out = dir.path().join(backend);
        let o = bin()
            .args([
                "run",
                "--samples",
                "100000",
                "--samples-csv",
                "true",
                "--backend",
                backend,
                "--out",
                out.to_str().expect("utf8"),
            ])
            .output()
            .expect("run");
        assert!(o.status.success(), "{backend}: {}", stderr(&o));
        files.push(std::fs::read(out.join("samples.csv")).expect("samples.csv"));
    }
    assert!(files[0].len() > 1_000_000, "a real samples.csv");
    assert!(files[0] == files[1], "CPU and GPU samples.csv differ");
}

#[test]
fn eval_dualspin_rows_and_bad_rows() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = write(
        dir.path(),
        "c.csv",
        "alpha,beta1,beta2,rho,sigma,eta,r\n0.9,0.8,0.6,0,0.3,0.375,0\n1.2,1.1,0.8,0,1.5,1.36,0\n",
    );
    let out = dir.path().join("o.csv");
    let o = run(&[
        "eval",
        "dualspin",
        "--input",
        &input,
        "--output",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "eval: {}", stderr(&o));
    let text = std::fs::read_to_string(&out).expect("output");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "alpha,beta1,beta2,rho,sigma,eta,r,lambda,Lambda,T,T_abs_min,P,stable,unrealizable",
        "header"
    );
    let t: f64 = lines[1]
        .split(',')
        .nth(9)
        .expect("T")
        .parse()
        .expect("number");
    assert!(
        (t - 7.32421875).abs() < 1e-5,
        "Table 1 row 1 T = 7.3242: {t}"
    );

    let bad = write(
        dir.path(),
        "b.csv",
        "alpha,beta1,beta2,rho,sigma,eta,r\n0.9,0.8,0.6,0,0.3,0.375,0\n0.9,0.8,x,0,0.3,0.375,0\n",
    );
    let out2 = dir.path().join("o2.csv");
    let o = run(&[
        "eval",
        "dualspin",
        "--input",
        &bad,
        "--output",
        out2.to_str().expect("utf8"),
    ]);
    assert_eq!(o.status.code(), Some(2), "malformed row is bad input");
    assert!(
        stderr(&o).contains("line 3 column beta2 = x"),
        "line and column named: {}",
        stderr(&o)
    );
    assert!(!out2.exists(), "nothing written half-way");
}

fn assert_bad(args: &[&str], needle: &str) {
    let o = run(args);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{args:?} must exit 2; stderr: {}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains(needle),
        "{args:?}: stderr lacks '{needle}': {}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"), "no panic");
}

#[test]
fn bad_inputs_exit_2_and_name_the_field() {
    let dir = tempfile::tempdir().expect("tempdir");
    let cases = [
        ("unknown = 1\n", "unknown = (key): unknown key"),
        ("samples = \"x\"\n", "samples = \"x\": must be an integer"),
    ];
    for (i, (extra, needle)) in cases.iter().enumerate() {
        let s = write(
            dir.path(),
            &format!("s{i}.toml"),
            &format!("{extra}{}", SMALL.replace("samples = 3000\n", "")),
        );
        assert_bad(
            &[
                "run",
                &s,
                "--backend",
                "cpu",
                "--out",
                dir.path().join("x").to_str().expect("utf8"),
            ],
            needle,
        );
    }
    let edits = [
        (
            "beta2 = 0.6",
            "beta2 = -0.6",
            "inputs.beta2 = -0.6: must be in (0, 1)",
        ),
        (
            "eta = 3.75",
            "eta = { dist = \"normal\", mean = 3.0, sd = -1.0 }",
            "inputs.eta.sd = -1: must be >= 0",
        ),
        (
            "eta = 3.75",
            "eta = { dist = \"truncated_normal\", mean = 3.0, sd = 1.0, min = 4.0, max = 2.0 }",
            "inputs.eta.min = 4: must be less than max = 2",
        ),
        (
            "samples = 3000",
            "samples = 0",
            "samples = 0: must be an integer in 1..=",
        ),
    ];
    for (i, (from, to, needle)) in edits.iter().enumerate() {
        let s = write(dir.path(), &format!("e{i}.toml"), &SMALL.replace(from, to));
        assert_bad(
            &[
                "run",
                &s,
                "--backend",
                "cpu",
                "--out",
                dir.path().join("x").to_str().expect("utf8"),
            ],
            needle,
        );
    }
    let phys = "[inputs]\nI = 620.0\nJ = 300.0\nB1 = 560.0\nB2 = 340.0\nmA = 350.0\nmB = 450.0\na = 0.35\nb = 0.15\nk = 1e5\nc = 2e4\ns = 0\nOmega = 6.28\nr = 0.3\n";
    let s = write(dir.path(), "p.toml", phys);
    assert_bad(
        &["run", &s, "--backend", "cpu"],
        "J - B2 - M (a+b)^2) = -89.21875: must be > 0",
    );
    let s = write(
        dir.path(),
        "n.toml",
        &phys
            .replace("J = 300.0", "J = 650.0")
            .replace("B2 = 340.0", "B2 = -1.0"),
    );
    assert_bad(
        &["run", &s, "--backend", "cpu"],
        "inputs.B2 = -1: must be > 0",
    );
    assert_bad(
        &["run", "/nonexistent/study.toml"],
        "(file) = /nonexistent/study.toml: cannot be read",
    );
    assert_bad(
        &["run", "--samples", "0", "--backend", "cpu"],
        "--samples = 0",
    );
    assert_bad(
        &["chart", "--beta1", "2.5", "--svg", "/tmp/never.svg"],
        "beta1",
    );
    assert_bad(
        &[
            "chart",
            "--beta1",
            "1",
            "--rho-range",
            "a..b",
            "--csv",
            "/tmp/never.csv",
        ],
        "--rho-range = a..b",
    );
}

/// Bad `[correlation]` tables: each exits 2 and names its field (the parser's unit tests go
/// through every rule).
#[test]
fn bad_correlation_tables_exit_2_and_name_the_field() {
    let dir = tempfile::tempdir().expect("tempdir");
    let x = dir.path().join("x");
    let cases = [
        (
            "pairs = [[\"alpha\", \"rho\", 0.5], [\"rho\", \"alpha\", 0.4]]",
            "correlation.pairs[1] = [\"rho\", \"alpha\", 0.4]: asymmetric",
        ),
        (
            "pairs = [[\"alpha\", \"rho\", -1.0]]",
            "correlation.pairs[0][2] = -1: must be in (-1, 1)",
        ),
        (
            "pairs = [[\"alpha\", \"Q\", 0.5]]",
            "correlation.pairs[0][1] = Q: not an input of this study",
        ),
        (
            "pairs = [[\"eta\", \"rho\", 0.5]]",
            "correlation.pairs[0][0] = eta: is fixed (3.75)",
        ),
        (
            "method = \"spearman\"\npairs = [[\"alpha\", \"rho\", 0.9], [\"rho\", \"sigma\", 0.9], [\"alpha\", \"sigma\", -0.9]]",
            "correlation.pairs = (matrix): must be positive definite: the smallest eigenvalue",
        ),
    ];
    for (i, (table, needle)) in cases.iter().enumerate() {
        let s = write(
            dir.path(),
            &format!("c{i}.toml"),
            &format!("{SMALL}[correlation]\n{table}\n"),
        );
        assert_bad(
            &[
                "run",
                &s,
                "--backend",
                "cpu",
                "--out",
                x.to_str().expect("utf8"),
            ],
            needle,
        );
    }
    assert!(!x.exists(), "nothing written");
}

/// The defects a user review found: each input is refused with its rule, and nothing is
/// silently ignored or reported twice.
#[test]
fn reviewed_bad_inputs_exit_2_with_their_rule() {
    let dir = tempfile::tempdir().expect("tempdir");
    let x = dir.path().join("x");
    let x = x.to_str().expect("utf8");
    let run_study = |name: &str, text: &str, needle: &str| {
        let s = write(dir.path(), name, text);
        assert_bad(&["run", &s, "--backend", "cpu", "--out", x], needle);
    };
    assert_bad(
        &["run", "--seed", "18446744073709551615", "--backend", "cpu"],
        "--seed",
    );
    assert_bad(
        &["run", "--samples", "1.5", "--backend", "cpu"],
        "whole number",
    );
    run_study(
        "f32.toml",
        &SMALL.replace("eta = 3.75", "eta = 1e39"),
        "inputs.eta = 1000000000000000000000000000000000000000: must be 0 or within the f32 normal range",
    );
    run_study(
        "f32d.toml",
        &SMALL.replace(
            "eta = 3.75",
            "eta = { dist = \"normal\", mean = 3e39, sd = 1.0 }",
        ),
        "inputs.eta.mean",
    );
    run_study(
        "tn.toml",
        &SMALL.replace(
            "eta = 3.75",
            "eta = { dist = \"truncated_normal\", mean = 3.0, sd = 1.0 }",
        ),
        "needs min and/or max",
    );
    run_study(
        "be.toml",
        &format!("backend = \"foo\"\n{SMALL}"),
        "backend = foo: must be one of auto, cpu, gpu",
    );
    let pen = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/penetration_steel_2024.toml"
    ))
    .expect("penetration study");
    let eps = pen.replace(
        "locking = \"impedance\"",
        "locking = \"given\"\neps_l = 1.5",
    );
    let s = write(dir.path(), "eps.toml", &eps);
    let o = run(&["run", &s, "--backend", "cpu", "--out", x]);
    assert_eq!(o.status.code(), Some(2), "eps_l = 1.5: {}", stderr(&o));
    assert!(
        stderr(&o).contains("options.eps_l = 1.5: must be a number in [0, 1)")
            && !stderr(&o).contains("(missing)"),
        "one problem for eps_l: {}",
        stderr(&o)
    );
    assert_bad(
        &[
            "chart",
            "--beta1",
            "0.75",
            "--alpha-range",
            "0.5..2",
            "--csv",
            "/tmp/never.csv",
        ],
        "--alpha-range = 0.5..2: must start at beta1 = 0.75 or above",
    );
    let csvs = [
        (
            "alpha,beta1,beta2,rho,sigma,eta,r,alpha\n0.9,0.8,0.6,0,0.3,0.375,0,1.5\n",
            "column 'alpha' = alpha: duplicate column",
        ),
        (
            "alpha,beta1,beta2,rho,sigma,eta,r\n0.9,0.8,0.6,0,0.3,1e39,0\n",
            "line 2 column eta = 1e39: must be 0 or within the f32 normal range",
        ),
        (
            "alpha,beta1,beta2,rho,sigma,eta,r\n0.9,0.8,0.6,0,0.3,0.375,1.5\n",
            "pass --allow-r-outside-unit",
        ),
    ];
    for (i, (text, needle)) in csvs.iter().enumerate() {
        let c = write(dir.path(), &format!("bad{i}.csv"), text);
        assert_bad(&["eval", "dualspin", "--input", &c], needle);
    }
    // A failed write leaves no temporary file: `sub/` names a folder, so the temporary
    // `sub.partial` is written and the rename onto `sub/` fails.
    let ok = write(
        dir.path(),
        "ok.csv",
        "alpha,beta1,beta2,rho,sigma,eta,r\n0.9,0.8,0.6,0,0.3,0.375,0\n",
    );
    let o = run(&[
        "eval",
        "dualspin",
        "--input",
        &ok,
        "--output",
        &format!("{}/sub/", dir.path().display()),
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "unwritable output: {}",
        stderr(&o)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// What a second run into the same folder, counts in scientific notation, negative chart
/// ranges and a set omega do.
#[test]
fn reruns_counts_ranges_and_units() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("o");
    let o_str = out.to_str().expect("utf8");
    let study = write(dir.path(), "s.toml", SMALL);
    let o = run(&[
        "run",
        &study,
        "--backend",
        "cpu",
        "--out",
        o_str,
        "--samples",
        "2e3",
        "--samples-csv",
        "true",
    ]);
    assert!(o.status.success(), "--samples 2e3: {}", stderr(&o));
    assert_eq!(summary_of(&out)["samples"], 2000, "2e3 samples");
    assert!(out.join("samples.csv").exists(), "samples.csv written");
    let second = [
        "run",
        &study,
        "--backend",
        "cpu",
        "--out",
        o_str,
        "--samples",
        "1000",
        "--samples-csv",
        "false",
    ];
    let o = run(&second);
    assert_eq!(
        o.status.code(),
        Some(2),
        "another run's folder: {}",
        stderr(&o)
    );
    assert!(
        out.join("samples.csv").exists(),
        "the refused run leaves the folder"
    );
    let o = run(&[&second[..], &["--force"]].concat());
    assert!(o.status.success(), "second run, forced: {}", stderr(&o));
    assert!(
        !out.join("samples.csv").exists(),
        "the first run's samples.csv does not stay beside the second summary"
    );
    assert!(
        stdout(&o).contains("T < 100 1/Omega"),
        "omega at its default: {}",
        stdout(&o)
    );
    let with_omega = write(
        dir.path(),
        "w.toml",
        &SMALL.replace("eta = 3.75", "eta = 3.75\nomega = 6.28"),
    );
    let o = run(&[
        "run",
        &with_omega,
        "--backend",
        "cpu",
        "--out",
        o_str,
        "--force",
    ]);
    assert!(o.status.success(), "omega set: {}", stderr(&o));
    assert!(
        stdout(&o).contains("T < 100 s"),
        "T = T_tau/omega is in seconds: {}",
        stdout(&o)
    );
    let csv = dir.path().join("c.csv");
    let o = run(&[
        "chart",
        "--beta1",
        "0.75",
        "--rho-range",
        "-4..4",
        "--grid",
        "4",
        "--csv",
        csv.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "--rho-range -4..4: {}", stderr(&o));
}

#[test]
fn chart_writes_svg_and_csv() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (svg, csv) = (dir.path().join("c.svg"), dir.path().join("c.csv"));
    let o = run(&[
        "chart",
        "--beta1",
        "0.75",
        "--grid",
        "41",
        "--svg",
        svg.to_str().expect("utf8"),
        "--csv",
        csv.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "chart: {}", stderr(&o));
    let text = std::fs::read_to_string(&csv).expect("csv");
    assert_eq!(text.lines().count(), 41 * 41 + 1, "grid size honoured");
    assert!(
        std::fs::read_to_string(&svg).expect("svg").contains(">IV<"),
        "type IV labelled for beta1 = 0.75"
    );
}

#[test]
fn penetration_study_eval_and_curves() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/penetration_steel_2024.toml"
    );
    let out = dir.path().join("pen");
    let o = run(&[
        "run",
        study,
        "--samples",
        "20000",
        "--backend",
        "cpu",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "penetration study: {}", stderr(&o));
    let summary: serde_json::Value = summary_of(&out);
    assert_eq!(summary["model"], "penetration", "model recorded");
    let perf = &summary["limit_states"][1];
    let k = perf["failures"].as_u64().expect("k");
    assert!(
        k > 0 && k < 20_000,
        "non-trivial perforation-proxy probability: {k}"
    );
    assert!(
        summary["counts"].to_string().contains("shallow_stop"),
        "shallow-stop fraction reported"
    );

    // G1-like row of the cases file: steel sphere on 2024-T3 at 6.5 km/s.
    let input = write(
        dir.path(),
        "p.csv",
        "D,rho_p,rho,Y,E,Et,C0,S,V\n3.175e-3,7850,2785,345e6,73.1e9,0.8e9,5328,1.338,6500\n",
    );
    let o = run(&["eval", "penetration", "--input", &input]);
    assert!(o.status.success(), "eval penetration: {}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        text.lines()
            .next()
            .expect("header")
            .ends_with("q_t,q_t_over_D,shallow_stop"),
        "header"
    );
    let bad = write(
        dir.path(),
        "b.csv",
        "D,rho_p,rho,Y,E,Et,C0,S,V\n3.175e-3,7850,2785,-345e6,73.1e9,0.8e9,5328,1.338,6500\n",
    );
    assert_bad(
        &["eval", "penetration", "--input", &bad],
        "line 2 column Y = -345000000: must be > 0",
    );
    assert_bad(
        &[
            "eval",
            "penetration",
            "--input",
            &input,
            "--locking",
            "given",
        ],
        "--eps-l = (missing)",
    );

    let csv = dir.path().join("c.csv");
    let o = run(&[
        "curves",
        "penetration",
        "--csv",
        csv.to_str().expect("utf8"),
        "--points",
        "11",
    ]);
    assert!(o.status.success(), "curves: {}", stderr(&o));
    let lines = std::fs::read_to_string(&csv)
        .expect("curves csv")
        .lines()
        .count();
    assert_eq!(lines, 1 + 2 * 11, "header + 11 speeds for each alloy");
}

#[test]
fn an_interrupted_run_keeps_what_it_computed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("int");
    let mut child = bin()
        .args([
            "run",
            "--samples",
            "1000000000",
            "--samples-csv",
            "true",
            "--backend",
            "cpu",
        ])
        .args(["--out", out.to_str().expect("utf8")])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("start a long run");
    // Wait for the first blocks to land, then interrupt.
    let csv = out.join("samples.csv");
    let t0 = std::time::Instant::now();
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) < 1_000_000 && t0.elapsed().as_secs() < 60
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success(), "SIGINT sent");
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130), "interrupted runs exit 130");
    let summary: serde_json::Value = summary_of(&out);
    assert_eq!(summary["interrupted"], true, "marked interrupted");
    assert_eq!(
        summary["stopping"]["reason"], "interrupted",
        "and says why it stopped"
    );
    let done = summary["samples_done"].as_u64().expect("samples_done");
    assert!(
        done > 0 && done.is_multiple_of(65_536),
        "whole blocks done: {done}"
    );
    let rows = std::fs::read_to_string(&csv).expect("csv").lines().count() as u64;
    assert_eq!(
        rows,
        done + 1,
        "samples.csv holds exactly the samples the summary covers"
    );
}

#[test]
fn simulated_study_cpu_and_gpu_records_are_byte_identical() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/dualspin_sim.toml");
    let mut files = Vec::new();
    let backends: &[&str] = if common::gpu().is_some() {
        &["cpu", "gpu"]
    } else {
        &["cpu"]
    };
    for backend in backends {
        let out = dir.path().join(backend);
        let o = run(&[
            "run",
            study,
            "--samples",
            "1000",
            "--backend",
            backend,
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(o.status.success(), "{backend}: {}", stderr(&o));
        let text = std::fs::read_to_string(out.join("samples.csv")).expect("samples.csv");
        let header: Vec<&str> = text.lines().next().expect("header").split(',').collect();
        let rhs = header.iter().position(|h| *h == "rhs").expect("rhs column");
        for line in text.lines().skip(1) {
            let cell = line.split(',').nth(rhs).expect("rhs cell");
            assert!(
                cell == "NaN" || cell.parse::<u64>().is_ok(),
                "rhs is written as an integer: {cell}"
            );
        }
        files.push(text.into_bytes());
        let summary: serde_json::Value = summary_of(&out);
        let counts = summary["counts"].as_array().expect("counts");
        let count = |name: &str| {
            counts
                .iter()
                .find(|c| c[0] == name)
                .and_then(|c| c[1].as_u64())
                .expect(name)
        };
        // The cubic and the simulation measure the same small-coning dynamics.
        assert!(
            count("disagree: cubic vs simulation") <= 2,
            "cubic vs simulation: {counts:?}"
        );
        let grows = summary["limit_states"][0]["failures"]
            .as_u64()
            .expect("failures");
        assert!(grows > 0, "the default design has unstable samples");
    }
    if files.len() == 2 {
        assert!(
            files[0] == files[1],
            "CPU and GPU samples.csv of the simulated study differ"
        );
    }
}

/// The default simulated study with Lawson's integrator and with RK4: the same failures of
/// each limit state and the same classifier disagreements on 2048 samples; on every sample both
/// ran to the end, T*_fit within 1e-5 and P* within 1e-5 (relative) where the coning decays,
/// within 2e-3 where it grows (docs/dualspin.md §7b); at least 5x fewer right-hand sides.
#[test]
fn simulated_study_classifies_alike_with_either_integrator() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/dualspin_sim.toml"
    ))
    .expect("study");
    let mut results = Vec::new();
    for integrator in ["lawson", "rk4"] {
        let path = dir.path().join(format!("{integrator}.toml"));
        std::fs::write(
            &path,
            text.replace(
                "integrator = \"lawson\"",
                &format!("integrator = \"{integrator}\""),
            ),
        )
        .expect("write study");
        let out = dir.path().join(integrator);
        let o = run(&[
            "run",
            path.to_str().expect("utf8"),
            "--samples",
            "2048",
            "--backend",
            "cpu",
            "--samples-csv",
            "true",
            "--no-report",
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(o.status.success(), "{integrator}: {}", stderr(&o));
        let summary = summary_of(&out);
        let csv = std::fs::read_to_string(out.join("samples.csv")).expect("samples.csv");
        results.push((summary, csv));
    }
    let (l, r) = (&results[0], &results[1]);
    let failures = |v: &serde_json::Value| -> Vec<u64> {
        let ls = v["limit_states"].as_array().expect("limit states");
        ls.iter()
            .map(|x| x["failures"].as_u64().expect("failures"))
            .collect()
    };
    let disagree = |v: &serde_json::Value| -> Vec<String> {
        let c = v["counts"].as_array().expect("counts");
        c.iter()
            .filter(|c| c[0].as_str().is_some_and(|n| n.starts_with("disagree")))
            .map(|c| c.to_string())
            .collect()
    };
    assert_eq!(
        failures(&l.0),
        failures(&r.0),
        "failures of each limit state"
    );
    assert_eq!(disagree(&l.0), disagree(&r.0), "classifier disagreements");
    assert_eq!(disagree(&l.0).len(), 3, "three pairs of classifiers");
    let col = |csv: &str, name: &str| -> Vec<f64> {
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let i = header.iter().position(|h| *h == name).expect(name);
        lines
            .map(|line| {
                line.split(',')
                    .nth(i)
                    .expect("cell")
                    .parse()
                    .unwrap_or(f64::NAN)
            })
            .collect()
    };
    let (sl, sr) = (col(&l.1, "status"), col(&r.1, "status"));
    let t_rk4 = col(&r.1, "T_fit");
    // Largest relative differences of T*_fit and P*, decaying then growing samples.
    let mut worst = [[0.0f64; 2]; 2];
    for (k, name) in ["T_fit", "P_star"].into_iter().enumerate() {
        let (a, b) = (col(&l.1, name), col(&r.1, name));
        for i in 0..a.len() {
            // Both ran to the end of the protocol (RK4 is capped on a few stiff samples).
            if sl[i] == 0.0 && sr[i] == 0.0 {
                let g = usize::from(t_rk4[i] < 0.0);
                worst[g][k] = worst[g][k].max(((a[i] - b[i]) / b[i]).abs());
            }
        }
    }
    assert!(
        worst[0][0] < 1e-5 && worst[0][1] < 1e-5,
        "decaying samples: T*_fit {:e}, P* {:e}",
        worst[0][0],
        worst[0][1]
    );
    assert!(
        worst[1][0] < 2e-3 && worst[1][1] < 2e-3,
        "growing samples: T*_fit {:e}, P* {:e}",
        worst[1][0],
        worst[1][1]
    );
    let total = |csv: &str| {
        col(csv, "rhs")
            .iter()
            .filter(|v| v.is_finite())
            .sum::<f64>()
    };
    let ratio = total(&r.1) / total(&l.1);
    eprintln!(
        "differences (decaying, growing) x (T*_fit, P*) {worst:?}; RK4 / Lawson right-hand sides {ratio:.1}"
    );
    assert!(ratio >= 5.0, "at least 5x fewer right-hand sides: {ratio}");
}

#[test]
fn linear_study_runs_and_is_byte_identical_across_backends() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/dualspin_linear.toml");
    let backends: &[&str] = if common::gpu().is_some() {
        &["cpu", "gpu"]
    } else {
        &["cpu"]
    };
    let mut files = Vec::new();
    for backend in backends {
        let out = dir.path().join(backend);
        let o = run(&[
            "run",
            study,
            "--samples",
            "100000",
            "--samples-csv",
            "true",
            "--backend",
            backend,
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(o.status.success(), "{backend}: {}", stderr(&o));
        let summary: serde_json::Value = summary_of(&out);
        let lin = summary["limit_states"][0]["p_hat"].as_f64().expect("p_hat");
        let eq6 = summary["limit_states"][2]["p_hat"].as_f64().expect("p_hat");
        // The cubic finds the bending-mode instabilities Eq. 6 cannot see (dualspin.md section 8).
        assert!(
            lin > eq6 && lin < 0.2,
            "P(unstable): cubic {lin} vs Eq. 6 {eq6}"
        );
        files.push(std::fs::read(out.join("samples.csv")).expect("samples.csv"));
    }
    if files.len() == 2 {
        assert!(
            files[0] == files[1],
            "CPU and GPU samples.csv of the linear study differ"
        );
    }
}

#[test]
fn summary_statistics_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut stats = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(threads);
        let o = run(&[
            "run",
            "--samples",
            "200000",
            "--threads",
            threads,
            "--backend",
            "cpu",
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(o.status.success(), "threads {threads}: {}", stderr(&o));
        let s: serde_json::Value = summary_of(&out);
        stats.push((
            s["limit_states"].to_string(),
            s["outputs"].to_string(),
            s["counts"].to_string(),
        ));
    }
    assert_eq!(
        stats[0], stats[1],
        "the summary differs between 1 and 2 threads"
    );
}

/// `bench --study` times only the studies named, each on every thread count, and prints their
/// scaling from one thread to all.
#[test]
fn bench_times_only_the_chosen_study() {
    let o = run(&[
        "bench",
        "--samples",
        "2000",
        "--repeat",
        "1",
        "--trajectories",
        "0",
        "--study",
        "penetration",
    ]);
    assert!(o.status.success(), "bench: {}", stderr(&o));
    let table = stdout(&o);
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| study |"))
        .collect();
    assert!(
        !rows.is_empty() && rows.iter().all(|r| r.starts_with("| penetration |")),
        "only penetration rows: {table}"
    );
    assert!(
        table.contains("CPU scaling and instruction sets (")
            && table.contains("| penetration | pipeline | "),
        "the scaling table: {table}"
    );
    let o = run(&["bench", "--study", "nonesuch"]);
    assert_eq!(o.status.code(), Some(2), "unknown study: {}", stderr(&o));
}

/// The statistics of a run in which a fifth of the samples are invalid (alpha <= beta1: the
/// scan gathers the valid ones) are those computed here from its samples.csv: counts, the
/// extremes and the sample index of their first occurrence, the mean, and the quantiles (to
/// the last bit but one: serde_json's default parser may round the last digit differently).
#[test]
fn summary_statistics_are_those_of_the_valid_rows_of_samples_csv() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = SMALL.replace(
        r#"alpha = { dist = "uniform", min = 0.85, max = 1.9 }"#,
        r#"alpha = { dist = "uniform", min = 0.5, max = 1.9 }"#,
    );
    let study = write(dir.path(), "invalid.toml", &text);
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        &study,
        "--samples",
        "20000",
        "--backend",
        "cpu",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary_of(&out);
    let mut rows = csv::Reader::from_path(out.join("samples.csv")).expect("samples.csv");
    let header = rows.headers().expect("header").clone();
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let invalid = col("invalid");
    let valid_rows: Vec<csv::StringRecord> = rows
        .records()
        .map(|r| r.expect("row"))
        .filter(|r| &r[invalid] == "0")
        .collect();
    let n_valid = valid_rows.len() as u64;
    assert_eq!(s["valid"], n_valid, "valid count");
    assert!(
        (2000..6000).contains(&(20000 - n_valid)),
        "about a fifth invalid: {n_valid} valid"
    );
    for name in ["lambda", "T"] {
        let c = col(name);
        let values: Vec<(u64, f64)> = valid_rows
            .iter()
            .map(|r| {
                let x: f32 = r[c].parse().expect("a float");
                (r[0].parse().expect("an index"), f64::from(x))
            })
            .collect();
        let stats = s["outputs"]
            .as_array()
            .expect("outputs")
            .iter()
            .find(|o| o["name"] == name)
            .expect("the output has statistics");
        let finite: Vec<(u64, f64)> = values.iter().copied().filter(|v| v.1.is_finite()).collect();
        assert_eq!(stats["n"], finite.len() as u64, "{name}: finite count");
        // Strict comparisons keep the first occurrence of each extreme.
        let first = |better: fn(f64, f64) -> bool| {
            finite[1..]
                .iter()
                .fold(finite[0], |e, &v| if better(v.1, e.1) { v } else { e })
        };
        let same = |got: &serde_json::Value, want: f64| {
            let got = got.as_f64().expect("a number");
            (got - want).abs() <= 2.0 * f64::EPSILON * want.abs()
        };
        for (what, e) in [("min", first(|a, b| a < b)), ("max", first(|a, b| a > b))] {
            let got = &stats[what];
            assert!(
                same(&got[0], e.1) && got[1] == e.0,
                "{name}: {what} {got} against {e:?}"
            );
        }
        // Statistics v2 sums deviations in f32 trees: the mean to a few 1e-6 of the spread.
        let nf = finite.len() as f64;
        let mean = finite.iter().map(|v| v.1).sum::<f64>() / nf;
        let sd = (finite.iter().map(|v| (v.1 - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt();
        let got = stats["mean"].as_f64().expect("mean");
        assert!(
            (got - mean).abs() <= 1e-5 * sd,
            "{name}: mean {got} against {mean} (sd {sd})"
        );
        let got_sd = stats["sd"].as_f64().expect("sd");
        assert!(
            (got_sd / sd - 1.0).abs() <= 1e-5,
            "{name}: sd {got_sd} against {sd}"
        );
        let mut sorted: Vec<f64> = values.iter().map(|v| v.1).filter(|x| !x.is_nan()).collect();
        sorted.sort_by(f64::total_cmp);
        for q in stats["quantiles"].as_array().expect("quantiles") {
            let p = q[0].as_f64().expect("p");
            let h = (sorted.len() - 1) as f64 * p;
            let j = h.floor() as usize;
            let want = sorted[j] + (h - h.floor()) * (sorted[j + 1] - sorted[j]);
            assert!(
                same(&q[1], want),
                "{name}: quantile {p}: {} against {want}",
                q[1]
            );
        }
    }
}
