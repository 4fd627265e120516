//! `dispersion simulate dualspin` and `dispersion table1` end to end: the paper's Table 1, a
//! single run's history files, batch runs against the golden values, byte-identical backends,
//! and bad input giving exit code 2 with the field named.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .args(args)
        .output()
        .expect("the binary starts")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write test input");
    p.display().to_string()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// G01, G02 and G07 of `tests/data/dualspin_golden.json`: the groups, then the DOP853 reference
/// T*_fit and its rel_tol.
const GOLDEN: &str = "\
alpha,beta1,beta2,gamma,rho,r,sigma,eta
0.9,0.8,0.6,0.0,0.0,0.0,0.3,0.375
0.9,0.8,0.6,0.0,0.0,0.0,3.0,3.75
1.5,0.75,0.5,0.03,0.0,1.0,1.0,4.0
";
const GOLDEN_T_FIT: [(&str, f64, f64); 3] = [
    ("G01_cfg1_sigma0.3", 9.540347532025196, 0.002),
    ("G02_cfg1_sigma3", 73.33071414192317, 0.002),
    ("G07_rotor_bushing_unstable", -25.283373045246776, 0.002),
];

/// `name = value unit` lines of a single run.
fn printed(out: &str, name: &str) -> f64 {
    out.lines()
        .find_map(|l| {
            let (k, v) = l.split_once(" = ")?;
            (k.trim() == name).then(|| v.split_whitespace().next()?.parse().ok())?
        })
        .unwrap_or_else(|| panic!("no '{name}' in output:\n{out}"))
}

#[test]
fn table1_matches_the_paper_within_0_05() {
    let dir = tempfile::tempdir().expect("tempdir");
    let md = dir.path().join("table1.md");
    let o = run(&["table1", "--markdown", md.to_str().expect("utf8")]);
    assert!(o.status.success(), "table1 failed: {}", stderr(&o));
    let text = stdout(&o);
    assert_eq!(
        std::fs::read_to_string(&md).expect("markdown file"),
        text,
        "--markdown writes what is printed"
    );
    assert!(
        text.contains("alpha = 0.9 is assumed"),
        "alpha note:\n{text}"
    );
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| l.starts_with("| "))
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .filter(|c: &Vec<&str>| c[0].parse::<u8>().is_ok())
        .collect();
    assert_eq!(rows.len(), 8, "8 rows of Table 1:\n{text}");
    let num = |c: &str| -> f64 { c.parse().unwrap_or_else(|_| panic!("number: '{c}'")) };
    for r in &rows {
        assert_eq!(r.len(), 15, "15 columns: {r:?}");
        let (t_ours, t_paper) = (num(r[9]), num(r[10]));
        let (p_ours, p_paper) = (num(r[12]), num(r[13]));
        assert!(
            (t_ours - t_paper).abs() < 0.05,
            "T/T* {t_ours} vs paper {t_paper}: {r:?}"
        );
        assert!(
            (p_ours - p_paper).abs() < 0.05,
            "P/P* {p_ours} vs paper {p_paper}: {r:?}"
        );
    }
}

#[test]
fn single_run_writes_history_csv_and_svg() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("h");
    let o = run(&[
        "simulate",
        "dualspin",
        "--alpha",
        "0.9",
        "--beta1",
        "0.8",
        "--beta2",
        "0.6",
        "--rho",
        "0",
        "--r",
        "0",
        "--sigma",
        "0.3",
        "--eta",
        "0.375",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "simulate failed: {}", stderr(&o));
    let text = stdout(&o);
    let (t_fit, tol) = (GOLDEN_T_FIT[0].1, GOLDEN_T_FIT[0].2);
    assert!(
        rel(printed(&text, "T*_fit"), t_fit) < tol,
        "T*_fit vs G01:\n{text}"
    );
    assert!(
        rel(printed(&text, "T (Eq. 5)"), 7.3242187499999964) < 1e-6,
        "Eq. 5:\n{text}"
    );
    for name in ["T_lin", "T*_37", "P (Eq. 27)", "P*", "rhs"] {
        assert!(printed(&text, name).is_finite(), "{name}:\n{text}");
    }
    assert!(text.contains("status      = ok"), "status:\n{text}");

    let csv = std::fs::read_to_string(out.join("history.csv")).expect("history.csv");
    assert!(
        csv.starts_with("# f64 reference simulation"),
        "header comment"
    );
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("tau,omega2,omega3,omega_t,theta2,theta3"),
        "columns"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    assert!(rows.len() > 1000, "{} samples", rows.len());
    assert!(rows.iter().all(|r| r.len() == 6), "6 values per row");
    assert_eq!(rows[0][3], 0.01, "starts at xi0");
    let last = rows.last().expect("rows");
    assert!(
        last[3] < 0.01 * (-5.0f64).exp(),
        "|omega_t| decays: {}",
        last[3]
    );
    assert!(
        (last[3] - last[1].hypot(last[2])).abs() < 1e-15,
        "omega_t = |(omega2, omega3)|"
    );

    let svg = std::fs::read_to_string(out.join("history.svg")).expect("history.svg");
    assert!(svg.trim_end().ends_with("</svg>"), "a whole SVG");
    for want in [
        "<polyline",
        "T*_fit = 9.54",
        "Eq. 5: ln ξ0 − τ/T",
        "τ = Ω t",
    ] {
        assert!(svg.contains(want), "'{want}' in history.svg");
    }
}

fn batch(dir: &Path, backend: &str) -> String {
    let input = write(dir, "golden.csv", GOLDEN);
    let output = dir.join(format!("out_{backend}.csv"));
    let o = run(&[
        "simulate",
        "dualspin",
        "--input",
        &input,
        "--output",
        output.to_str().expect("utf8"),
        "--backend",
        backend,
    ]);
    assert!(o.status.success(), "batch on {backend}: {}", stderr(&o));
    std::fs::read_to_string(output).expect("output CSV")
}

#[test]
fn batch_matches_the_golden_t_fit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = batch(dir.path(), "cpu");
    let mut lines = out.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(
        header.join(","),
        "alpha,beta1,beta2,gamma,rho,r,sigma,eta,T,T_lin,T_fit,T_37,P,P_star,status,rhs",
        "input columns, then the results"
    );
    let col = |name: &str| header.iter().position(|h| *h == name).expect("column");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "one row per case");
    for (r, (id, t_fit, tol)) in rows.iter().zip(GOLDEN_T_FIT) {
        let got: f64 = r[col("T_fit")].parse().expect("T_fit");
        assert!(rel(got, t_fit) < tol, "{id}: T_fit {got} vs {t_fit}");
        assert_eq!(r[col("status")], "ok", "{id}: status");
        assert!(r[col("rhs")].parse::<u64>().expect("rhs") > 0, "{id}");
    }
}

#[test]
fn batch_gpu_is_byte_identical_to_cpu() {
    if common::gpu().is_none() {
        eprintln!("SKIPPED batch_gpu_is_byte_identical_to_cpu: no GPU adapter");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let cpu = batch(dir.path(), "cpu");
    let gpu = batch(dir.path(), "gpu");
    assert_eq!(gpu, cpu, "--backend gpu output differs from --backend cpu");
}

fn assert_bad_input(o: &Output, wants: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code 2: {err}");
    for w in wants {
        assert!(err.contains(w), "'{w}' in stderr: {err}");
    }
}

const CFG1: [&str; 14] = [
    "--alpha", "0.9", "--beta1", "0.8", "--beta2", "0.6", "--rho", "0", "--r", "0", "--sigma", "3",
    "--eta", "3.75",
];

#[test]
fn bad_flags_exit_2_naming_the_field() {
    let mut args = vec!["simulate", "dualspin"];
    args.extend(CFG1);
    let sigma = args.iter().position(|a| *a == "--sigma").expect("sigma") + 1;
    args[sigma] = "-1";
    assert_bad_input(&run(&args), &["--sigma = -1", "must be >= 0"]);

    let mut args = vec!["simulate", "dualspin"];
    args.extend(CFG1);
    args.extend(["--gamma", "0.3"]);
    assert_bad_input(&run(&args), &["--gamma = 0.3", "beta2 (1 - beta2)"]);

    let mut args = vec!["simulate", "dualspin"];
    args.extend(CFG1);
    let alpha = args.iter().position(|a| *a == "--alpha").expect("alpha") + 1;
    args[alpha] = "0.7";
    assert_bad_input(&run(&args), &["--alpha = 0.7", "must exceed beta1"]);

    // As a study's options.rhs_budget and options.integrator.
    let mut args = vec!["simulate", "dualspin"];
    args.extend(CFG1);
    args.extend(["--rhs-budget", "0"]);
    assert_bad_input(
        &run(&args),
        &["--rhs-budget = 0", "must be an integer in 4..="],
    );
    let mut args = vec!["simulate", "dualspin"];
    args.extend(CFG1);
    args.extend(["--integrator", "euler"]);
    assert_bad_input(
        &run(&args),
        &["--integrator = euler", "must be lawson or rk4"],
    );
}

#[test]
fn bad_rows_exit_2_naming_line_and_column() {
    let dir = tempfile::tempdir().expect("tempdir");
    let output = dir.path().join("out.csv");
    let bad = "\
alpha,beta1,beta2,rho,sigma,eta,r
0.9,0.8,0.6,0,3,3.75,0
0.9,0.8,x,0,3,3.75,0
0.9,0.8,0.6,0,-2,3.75,0
0.9,0.8,0.6,0,3
";
    let input = write(dir.path(), "bad.csv", bad);
    let o = run(&[
        "simulate",
        "dualspin",
        "--input",
        &input,
        "--output",
        output.to_str().expect("utf8"),
    ]);
    assert_bad_input(
        &o,
        &[
            "line 3 column beta2 = x",
            "line 4 column sigma = -2",
            "line 5",
            "malformed CSV row",
        ],
    );
    assert!(!output.exists(), "nothing written on bad input");
}
