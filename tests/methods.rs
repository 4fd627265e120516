//! The standard-space methods on studies: FORM, importance sampling and subset simulation on a
//! failure that is one normal input beyond k standard deviations (exact answer `Q(k)`), plain
//! Monte Carlo agreeing there, Sobol' indices of the default study, and every method giving
//! the same summary.json on the CPU and the GPU.

mod common;

use common::{dispersion, gpu};
use serde_json::Value;

/// `Q(k) = P(Z >= k)` (scipy.stats.norm.sf).
const Q5: f64 = 2.866_515_718_791_939e-7;
const Q7: f64 = 1.279_812_543_885_835e-12;

/// The groups-form study whose Eq. 6 fails exactly when `r >= beta1`: rho = 0 makes Eq. 6
/// `beta1 (beta1 - r)`, and r ~ N(0, 0.1) with beta1 = 0.1 k fails beyond k sd.
fn k_sd_study(k: f64, method: &str, options: &str) -> String {
    format!(
        "name = \"r beyond {k} sd\"\nmodel = \"dualspin\"\nsamples = 10000\nseed = 7\nmethod = \"{method}\"\n\
         [inputs]\nalpha = 1.5\nbeta1 = {}\nbeta2 = 0.3\nrho = 0.0\nsigma = 0.1\neta = 0.05\n\
         r = {{ dist = \"normal\", mean = 0.0, sd = 0.1 }}\n\
         [limit_state]\nallow_r_outside_unit = true\n[outputs]\nsamples_csv = false\n{options}",
        0.1 * k
    )
}

/// Run study `text` with `extra` arguments; summary.json parsed.
fn run(text: &str, extra: &[&str]) -> Value {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("study.toml");
    std::fs::write(&path, text).expect("write study");
    let out = dir.path().join("out");
    let mut args = vec![
        "run",
        path.to_str().expect("utf8"),
        "--out",
        out.to_str().expect("utf8"),
        "--no-report",
    ];
    args.extend(extra);
    let o = dispersion(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("parses")
}

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = match p.parse::<usize>() {
            Ok(i) if x.is_array() => &x[i],
            _ => &x[*p],
        };
    }
    x.as_f64().unwrap_or_else(|| panic!("{path:?} in {v}"))
}

#[test]
fn form_finds_beta_k_on_a_one_normal_failure() {
    for k in [5.0, 7.0] {
        let s = run(&k_sd_study(k, "form", ""), &["--backend", "cpu"]);
        assert_eq!(s["form"]["converged"], true, "{s}");
        let beta = num(&s, &["form", "beta"]);
        assert!((beta - k).abs() < 1e-6, "k = {k}: beta {beta}");
        let want = if k == 5.0 { Q5 } else { Q7 };
        let p = num(&s, &["form", "p_form"]);
        assert!(
            (p / want - 1.0).abs() < 1e-5,
            "k = {k}: P_FORM {p} against {want}"
        );
        assert!(
            (num(&s, &["form", "importance", "0"]) - 1.0).abs() < 1e-12,
            "r alone"
        );
    }
}

#[test]
fn importance_sampling_and_subset_simulation_hold_q_k_in_their_intervals() {
    for (k, want) in [(5.0, Q5), (7.0, Q7)] {
        let s = run(&k_sd_study(k, "importance", ""), &["--backend", "cpu"]);
        let ci = &s["importance"]["ci95"];
        let (lo, hi) = (ci[0].as_f64().expect("lo"), ci[1].as_f64().expect("hi"));
        assert!(
            lo <= want && want <= hi,
            "IS k = {k}: {want} outside [{lo}, {hi}]"
        );
        assert!(num(&s, &["evaluations"]) <= 1e6, "{}", s["evaluations"]);
        assert!(
            num(&s, &["importance", "cov"]) < 0.05,
            "near the design point: {}",
            s["importance"]["cov"]
        );

        let s = run(&k_sd_study(k, "subset", ""), &["--backend", "cpu"]);
        let sub = &s["subset"];
        assert_eq!(sub["converged"], true, "{sub}");
        let (lo, hi) = (num(sub, &["ci95", "0"]), num(sub, &["ci95", "1"]));
        assert!(
            lo <= want && want <= hi,
            "subset k = {k}: {want} outside [{lo}, {hi}]"
        );
        assert!(num(&s, &["evaluations"]) <= 1e6, "{}", s["evaluations"]);
    }
}

#[test]
fn plain_monte_carlo_of_2_28_samples_agrees_at_k_5() {
    let s = run(
        &k_sd_study(5.0, "mc", ""),
        &["--backend", "cpu", "--samples", "268435456"],
    );
    let ls = &s["limit_states"][0];
    let (lo, hi) = (num(ls, &["wilson95", "0"]), num(ls, &["wilson95", "1"]));
    assert!(
        lo <= Q5 && Q5 <= hi,
        "MC: Q(5) = {Q5} outside [{lo}, {hi}] ({ls})"
    );
}

#[test]
fn subset_simulation_cov_matches_the_spread_of_20_runs() {
    for (study, ls) in [
        ("dualspin_default", "t_max"),
        ("penetration_steel_2024", "perforation"),
    ] {
        let text = shipped_with(
            study,
            "subset",
            &format!("limit_state = \"{ls}\"\nlevel_samples = 2000\n"),
        );
        let estimates: Vec<(f64, f64)> = (1..=20)
            .map(|seed| {
                let s = run(&text, &["--backend", "cpu", "--seed", &seed.to_string()]);
                (
                    num(&s, &["subset", "probability"]),
                    num(&s, &["subset", "cov"]),
                )
            })
            .collect();
        let n = estimates.len() as f64;
        let mean = estimates.iter().map(|e| e.0).sum::<f64>() / n;
        let sd = (estimates.iter().map(|e| (e.0 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let said = estimates.iter().map(|e| e.1).sum::<f64>() / n;
        assert!(
            (said / (sd / mean) - 1.0).abs() < 0.3,
            "{study} {ls}: Au-Beck CoV {said} against the spread {}",
            sd / mean
        );
    }
}

#[test]
fn sobol_indices_of_an_additive_margin_sum_to_one() {
    // Eq. 6 with rho = 0 is beta1 (beta1 - r): with beta1 and r dispersed it is not additive,
    // but lambda = beta1 - r is, with shares of the variances 0.02^2 and 0.1^2.
    let text = "name = \"additive\"\nmodel = \"dualspin\"\nsamples = 4096\nseed = 3\ndesign = \"sobol\"\n\
        method = \"sobol-indices\"\n[inputs]\nalpha = 1.5\nbeta1 = { dist = \"normal\", mean = 0.5, sd = 0.02 }\n\
        beta2 = 0.3\nrho = 0.0\nsigma = 0.1\neta = 0.05\nr = { dist = \"normal\", mean = 0.1, sd = 0.1 }\n\
        [limit_state]\nallow_r_outside_unit = true\n[method_options]\noutputs = [\"lambda\"]\n";
    let s = run(text, &["--backend", "cpu"]);
    let ix = &s["sobol_indices"]["outputs"][0][1];
    let shares = [0.0004 / 0.0104, 0.01 / 0.0104];
    let mut sum = 0.0;
    for (i, want) in shares.iter().enumerate() {
        for kind in ["first", "total"] {
            let e = &ix[kind][i];
            let (lo, hi) = (num(e, &["ci95", "0"]), num(e, &["ci95", "1"]));
            assert!(
                lo <= *want && *want <= hi,
                "{kind} {i}: {want} outside [{lo}, {hi}]"
            );
        }
        sum += num(&ix["first"][i], &["value"]);
    }
    assert!((sum - 1.0).abs() < 0.02, "first-order indices sum to {sum}");
}

#[test]
fn every_method_gives_the_same_summary_on_cpu_and_gpu() {
    if gpu().is_none() {
        return;
    }
    for (method, options) in [
        ("form", "[method_options]\nsorm = true\n"),
        ("importance", ""),
        ("subset", "[method_options]\nlevel_samples = 1000\n"),
        ("sobol-indices", ""),
    ] {
        let text = k_sd_study(4.0, method, options).replace("samples = 10000", "samples = 1000");
        let strip = |mut v: Value| {
            let o = v.as_object_mut().expect("object");
            o.remove("backend");
            o.remove("adapter");
            v
        };
        let cpu = strip(run(&text, &["--backend", "cpu"]));
        let gpu = strip(run(&text, &["--backend", "gpu"]));
        assert_eq!(cpu, gpu, "{method}");
    }
}

/// The shipped study `name` with `method` and `[method_options]` (appended after its tables).
fn shipped_with(name: &str, method: &str, options: &str) -> String {
    format!(
        "method = \"{method}\"\n{}\n[method_options]\n{options}",
        common::shipped_study(name)
    )
}

#[test]
fn methods_agree_with_a_1e9_sample_monte_carlo_on_the_shipped_studies() {
    // `dispersion run STUDY --samples 1000000000 --backend cpu` (this tool, plain Monte Carlo):
    // failures of 10^9 samples. Their 95% intervals are +-0.04% and +-0.03% of P: exact here.
    let cases = [
        ("dualspin_default", "t_max", 64_388_429e-9),
        ("dualspin_default", "eq6_unstable", 25_669_965e-9),
        ("penetration_steel_2024", "perforation", 23_624_184e-9),
    ];
    for (study, ls, mc) in cases {
        let is = run(
            &shipped_with(study, "importance", &format!("limit_state = \"{ls}\"\n")),
            &["--backend", "cpu", "--samples", "100000"],
        );
        let ci = &is["importance"]["ci95"];
        let (lo, hi) = (ci[0].as_f64().expect("lo"), ci[1].as_f64().expect("hi"));
        assert!(
            lo <= mc && mc <= hi,
            "{study} {ls}: MC {mc} outside the IS interval [{lo}, {hi}]"
        );
        let sub = run(
            &shipped_with(study, "subset", &format!("limit_state = \"{ls}\"\n")),
            &["--backend", "cpu", "--samples", "10000"],
        );
        let (lo, hi) = (
            num(&sub, &["subset", "ci95", "0"]),
            num(&sub, &["subset", "ci95", "1"]),
        );
        assert!(
            lo <= mc && mc <= hi,
            "{study} {ls}: MC {mc} outside the subset interval [{lo}, {hi}]"
        );
        // FORM linearizes: no interval, within 15% of P on these margins.
        let form = run(
            &shipped_with(study, "form", &format!("limit_state = \"{ls}\"\n")),
            &["--backend", "cpu"],
        );
        let p = num(&form, &["form", "p_form"]);
        assert!(
            (p / mc - 1.0).abs() < 0.15,
            "{study} {ls}: P_FORM {p} against {mc}"
        );
    }
}

#[test]
fn sobol_indices_of_the_default_study_agree_with_openturns() {
    // tests/data/sobol_default_openturns.json: OpenTURNS' Saltelli and Jansen algorithms on
    // 50 000 rows of its own design, evaluated by `dispersion eval` (tools/sobol_reference.py).
    let reference: Value =
        serde_json::from_str(include_str!("data/sobol_default_openturns.json")).expect("parses");
    let text = format!(
        "design = \"sobol\"\n{}",
        shipped_with(
            "dualspin_default",
            "sobol-indices",
            "outputs = [\"T_abs_min\", \"g_eq6_unstable\"]\n"
        )
    );
    let s = run(&text, &["--backend", "cpu", "--samples", "8192"]);
    let names: Vec<&str> = s["standard_inputs"]
        .as_array()
        .expect("inputs")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    let ref_names: Vec<&str> = reference["inputs"]
        .as_array()
        .expect("inputs")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    assert_eq!(names, ref_names, "the same inputs in the same order");
    for (k, output) in ["T_abs_min", "g_eq6_unstable"].iter().enumerate() {
        let ours = &s["sobol_indices"]["outputs"][k];
        assert_eq!(ours[0], *output, "output order");
        for kind in ["first", "total"] {
            for i in 0..names.len() {
                let r = &reference["outputs"][output];
                let want = num(&r[kind], &[&i.to_string()]);
                let ref_half = 0.5
                    * (num(&r[format!("{kind}_ci95")][1], &[&i.to_string()])
                        - num(&r[format!("{kind}_ci95")][0], &[&i.to_string()]));
                let e = &ours[1][kind][i];
                let (lo, hi) = (num(e, &["ci95", "0"]), num(e, &["ci95", "1"]));
                assert!(
                    lo - ref_half <= want && want <= hi + ref_half,
                    "{output} {kind} {}: OpenTURNS {want} (+-{ref_half}) outside ours [{lo}, {hi}]",
                    names[i]
                );
            }
        }
    }
}

#[test]
fn a_bad_method_is_named_with_what_is_allowed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("study.toml");
    // The run of study `text`: it must be refused as bad input; its stderr.
    let refused = |text: String| {
        std::fs::write(&path, text).expect("write");
        let out = dir.path().join("o");
        let o = dispersion(&[
            "run",
            path.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
        ]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{err}");
        err
    };
    let text = k_sd_study(5.0, "subset", "[method_options]\np0 = 0.3\nsorm = true\n");
    let err = refused(text.replace("method = \"subset\"", "method = \"subset\"\nreplicates = 2"));
    for said in [
        "method_options.p0 = 0.3: must be in (0, 0.5] with 1/p0 an integer",
        "method_options.sorm = (key): unknown key for method = \"subset\"",
        "replicates = 2: must be 1 with method = \"subset\"",
    ] {
        assert!(err.contains(said), "{said} in {err}");
    }
    let err = refused(k_sd_study(5.0, "bogus", ""));
    assert!(
        err.contains(
            "method = \"bogus\": must be one of mc, form, importance, subset, sobol-indices"
        ),
        "{err}"
    );
}

#[test]
fn killed_importance_sampling_resumes_to_the_same_summary() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("study.toml");
    let text = k_sd_study(5.0, "importance", "").replace("samples = 10000", "samples = 4194304");
    std::fs::write(&path, text).expect("write study");
    let (study, whole, cut) = (
        path.to_str().expect("utf8"),
        dir.path().join("whole"),
        dir.path().join("cut"),
    );
    let args = |out: &std::path::Path| {
        [
            "run",
            study,
            "--backend",
            "cpu",
            "--no-report",
            "--checkpoint-every",
            "0",
            "--out",
        ]
        .map(String::from)
        .into_iter()
        .chain([out.to_str().expect("utf8").to_string()])
        .collect::<Vec<_>>()
    };
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .args(args(&cut))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("starts");
    let state = cut.join("method_state.json");
    let t0 = std::time::Instant::now();
    while !state.exists() && t0.elapsed() < std::time::Duration::from_secs(60) {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    assert!(state.exists(), "a checkpoint was written");
    assert!(!cut.join("summary.json").exists(), "killed before the end");
    let mut resume = args(&cut);
    resume.push("--resume".into());
    let o = dispersion(&resume.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("resuming"), "{err}");
    let o = dispersion(&args(&whole).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |d: &std::path::Path| std::fs::read(d.join("summary.json")).expect("summary.json");
    assert_eq!(
        read(&cut),
        read(&whole),
        "the resumed run's summary.json, byte for byte"
    );
}

#[test]
fn importance_sampling_shards_merge_to_the_whole_run_byte_for_byte() {
    // 200 000 samples are 4 batches of 65 536 points; 3 shards hold 1, 1 and 2 of them.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("study.toml");
    let text = k_sd_study(5.0, "importance", "").replace("samples = 10000", "samples = 200000");
    std::fs::write(&path, text).expect("write study");
    let study = path.to_str().expect("utf8");
    let folder = |name: &str| dir.path().join(name).to_str().expect("utf8").to_string();
    let go = |args: &[&str]| {
        let o = dispersion(args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    go(&[
        "run",
        study,
        "--backend",
        "cpu",
        "--no-report",
        "--out",
        &folder("whole"),
    ]);
    // The middle shard on the GPU where there is one: the backends give the same bits.
    let middle = if gpu().is_some() { "gpu" } else { "cpu" };
    for (k, backend) in [(0, "cpu"), (1, middle), (2, "cpu")] {
        let shard = format!("{k}/3");
        let out = folder(&format!("shard-{k}"));
        go(&[
            "run",
            study,
            "--backend",
            backend,
            "--shard",
            &shard,
            "--out",
            &out,
        ]);
    }
    let (s0, s1, s2) = (folder("shard-0"), folder("shard-1"), folder("shard-2"));
    go(&["merge", &s2, &s0, &s1, "--out", &folder("merged")]);
    let read = |name: &str| {
        std::fs::read(dir.path().join(name).join("summary.json")).expect("summary.json")
    };
    assert_eq!(
        read("merged"),
        read("whole"),
        "merged summary.json, byte for byte"
    );
    assert!(
        dir.path().join("merged/report.html").exists(),
        "the merge writes the report"
    );
    let shard: Value = serde_json::from_slice(&read("shard-2")).expect("parses");
    assert_eq!(
        shard["importance"]["batches"].as_array().map(Vec::len),
        Some(2),
        "{shard}"
    );
    // A missing shard is named, exit code 2.
    let o = dispersion(&["merge", &s0, &s2, "--out", &folder("partial")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("65536..131072") && err.contains("in no folder"),
        "{err}"
    );
    // Subset simulation's levels depend on each other: it runs whole.
    std::fs::write(&path, k_sd_study(5.0, "subset", "")).expect("write study");
    let o = dispersion(&["run", study, "--shard", "0/2", "--out", &folder("subset")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--shard = 0/2") && err.contains("runs whole"),
        "{err}"
    );
}
