//! Sampling designs (`design = "lhs" | "sobol"`, `replicates`): every input of a Latin
//! hypercube or of the first 2^m points of a scrambled Sobol' sequence stratified exactly,
//! CPU and GPU records identical for every study model, the replicate spread of Sobol' on a
//! smooth mean at least ten times below that of Monte Carlo, and the summary's t intervals.

mod common;

use dispersion::kernels::common::{sample_inputs, sample_inputs_lanes};
use dispersion::run::{RunRequest, dualspin_kernel, run, spec_of};
use dispersion::study::{Overrides, Study, parse};
use std::sync::atomic::AtomicBool;

/// Dispersed inputs of four marginal kinds and two fixed ones.
const GROUPS: &str = r#"
name = "designed groups"
samples = 1000
seed = 5
[inputs]
alpha = { dist = "uniform", min = 0.85, max = 1.9 }
beta1 = 0.8
beta2 = { dist = "truncated_normal", mean = 0.6, sd = 0.05, min = 0.5, max = 0.7 }
rho = { dist = "normal", mean = 0.0, sd = 0.5 }
sigma = { dist = "lognormal", mu = 1.0, sigma = 0.4 }
eta = 2.0
r = { dist = "triangular", min = 0.0, mode = 0.3, max = 1.0 }
"#;

/// The dispersed slots of [`GROUPS`].
const DISPERSED: [usize; 5] = [0, 2, 3, 4, 6];

fn study(text: &str, samples: u64) -> Study {
    let ov = Overrides {
        samples: Some(samples),
        ..Overrides::default()
    };
    parse(text, "test study", &ov).expect("a valid study")
}

/// `text` with a top-level `design` (and `replicates`) in front of its tables.
fn designed(text: &str, design: &str, replicates: u32) -> String {
    format!("design = \"{design}\"\nreplicates = {replicates}\n{text}")
}

/// Samples per block of the lane sampler in [`unit_values`].
const LANES: usize = 64;

/// The exact marginal CDF values of the first `n` samples of `s`, input-major.
fn unit_values(s: &Study, n: u64) -> Vec<Vec<f64>> {
    let k = dualspin_kernel(s);
    let mut u = vec![Vec::new(); k.dists.len()];
    for b in 0..n.div_ceil(LANES as u64) {
        let mut x = vec![[0.0f32; LANES]; k.dists.len()];
        sample_inputs_lanes(&k.kp, &k.dists, &k.copula, &[], b * LANES as u64, &mut x);
        for (p, xp) in x.iter().enumerate() {
            let d = &s.inputs()[p].dist;
            u[p].extend(xp.iter().map(|&v| d.cdf(f64::from(v))));
        }
    }
    u.iter_mut().for_each(|c| c.truncate(n as usize));
    u
}

/// Sorted, the `k`-th value lies in stratum `k` of `n`: each stratum holds one point. The
/// slack is the f32 accuracy of the inverse CDFs.
fn one_per_stratum(u: &[f64], n: usize, what: &str) {
    let mut v = u.to_vec();
    v.sort_by(f64::total_cmp);
    let slack = 2e-6;
    for (k, x) in v.iter().enumerate() {
        let (lo, hi) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        assert!(
            *x >= lo - slack && *x <= hi + slack,
            "{what}: the {k}-th smallest value {x} is outside [{lo}, {hi}]"
        );
    }
}

#[test]
fn a_latin_hypercube_visits_every_stratum_once_in_every_input() {
    for n in [1000u64, 4096, 77_777] {
        for replicate in [0, 3] {
            let s = study(&designed(GROUPS, "lhs", 4), n).replicate(replicate);
            let u = unit_values(&s, n);
            for p in DISPERSED {
                one_per_stratum(
                    &u[p],
                    n as usize,
                    &format!("lhs n {n} replicate {replicate} slot {p}"),
                );
            }
        }
    }
}

/// The scalar sampler (the GPU's order of operations, sample by sample) and the lanes give the
/// same bits, padding lanes past the design included, at every block size an instruction set
/// uses.
#[test]
fn scalar_and_lane_draws_agree_for_every_design() {
    for design in ["mc", "lhs", "sobol"] {
        let s = study(&designed(GROUPS, design, 1), 1000);
        lanes_agree::<8>(&s, design);
        lanes_agree::<16>(&s, design);
        lanes_agree::<32>(&s, design);
        lanes_agree::<64>(&s, design);
    }
}

/// The first 1024 samples of `s` drawn in blocks of `L` lanes and one by one.
fn lanes_agree<const L: usize>(s: &Study, design: &str) {
    let k = dualspin_kernel(s);
    for first in (0..1024u64).step_by(L) {
        let mut lanes = vec![[0.0f32; L]; k.dists.len()];
        sample_inputs_lanes(&k.kp, &k.dists, &[], &[], first, &mut lanes);
        #[allow(
            clippy::needless_range_loop,
            reason = "the lane also numbers the sample"
        )]
        for l in 0..L {
            let mut x = vec![0.0f32; k.dists.len()];
            sample_inputs(&k.kp, &k.dists, &[], &[], first + l as u64, &mut x);
            for (p, xp) in x.iter().enumerate() {
                assert_eq!(
                    xp.to_bits(),
                    lanes[p][l].to_bits(),
                    "{design}, {L} lanes: sample {} input {p}",
                    first + l as u64
                );
            }
        }
    }
}

#[test]
fn the_first_power_of_two_sobol_points_are_stratified_in_every_input() {
    for m in [10u32, 14] {
        let n = 1u64 << m;
        let s = study(&designed(GROUPS, "sobol", 2), n);
        let u = unit_values(&s, n);
        for p in DISPERSED {
            one_per_stratum(&u[p], n as usize, &format!("sobol 2^{m} slot {p}"));
        }
        // Dimensions 0 and 1 (alpha, beta2) are a (0, m, 2)-net: the 2^(m/2) by 2^(m/2) grid
        // holds one point a cell, except where rounding puts a point on a cell's edge.
        let side = 1usize << (m / 2);
        let mut grid = vec![0u32; side * side];
        for i in 0..n as usize {
            let cell = |x: f64| ((x * side as f64) as usize).min(side - 1);
            grid[cell(u[0][i]) * side + cell(u[2][i])] += 1;
        }
        let off = grid.iter().filter(|&&c| c != 1).count();
        assert!(
            off <= 4,
            "2^{m}: {off} cells of the 2-d grid not holding one point"
        );
    }
}

/// The summary of a whole run of `s` on the CPU.
fn cpu_summary(s: &Study) -> dispersion::report::summary::Summary {
    let spec = spec_of(s).expect("a spec");
    let stop = AtomicBool::new(false);
    let cpu = dispersion::engine::BackendChoice::Cpu;
    run(s, &spec, RunRequest::whole(s, &spec, cpu, &stop))
        .expect("a run")
        .summary
}

/// The mean of `T_abs_min` of the default study over `replicates` replicates of `n` samples.
fn replicate_means(design: &str, n: u64, replicates: u32) -> Vec<f64> {
    let text = designed(dispersion::study::DEFAULT_STUDY, design, replicates);
    let s = study(&text, n);
    let summary = cpu_summary(&s);
    let e = summary
        .design
        .estimates
        .iter()
        .find(|e| e.estimate == "mean(T_abs_min)")
        .expect("the mean of T_abs_min over the replicates");
    assert_eq!(e.values.len(), replicates as usize, "one value a replicate");
    e.values.clone()
}

/// A limit state that no replicate reaches has an interval of zero width, and says that it
/// bounds nothing.
#[test]
fn an_interval_without_spread_says_it_bounds_nothing() {
    let s = study(
        &designed(&common::shipped_study("penetration_steel_2024"), "sobol", 2),
        4096,
    );
    let summary = cpu_summary(&s);
    let depth = summary
        .design
        .estimates
        .iter()
        .find(|e| e.estimate == "p(depth)")
        .expect("the depth limit state");
    assert_eq!(depth.values, [0.0, 0.0], "no replicate reaches the depth");
    let note = depth.note.as_deref().unwrap_or("");
    assert!(note.contains("bounds nothing"), "note: {note}");
    assert!(
        summary.human().contains("bounds nothing"),
        "{}",
        summary.human()
    );
}

fn sd(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

#[test]
fn sobol_replicates_spread_ten_times_less_than_monte_carlo_on_a_smooth_mean() {
    let (n, r) = (1u64 << 14, 8);
    let mc = sd(&replicate_means("mc", n, r));
    let lhs = sd(&replicate_means("lhs", n, r));
    let sobol = sd(&replicate_means("sobol", n, r));
    eprintln!(
        "replicate sd of mean(T_abs_min), {r} replicates of 2^14: mc {mc:.3e}, lhs {lhs:.3e} \
         ({:.1}x smaller), sobol {sobol:.3e} ({:.1}x smaller)",
        mc / lhs,
        mc / sobol
    );
    assert!(
        mc / sobol >= 10.0,
        "Sobol' only {:.1}x below Monte Carlo",
        mc / sobol
    );
    assert!(
        mc / lhs > 1.0,
        "a Latin hypercube spreads less than Monte Carlo"
    );
}

/// Every closed-form kernel of the shipped studies, designed: GPU and CPU records identical.
#[test]
fn designed_kernels_are_identical_on_cpu_and_gpu() {
    if common::gpu().is_none() {
        return;
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/studies");
    for file in [
        "dualspin_default",
        "dualspin_linear",
        "penetration_steel_2024",
    ] {
        let text = std::fs::read_to_string(format!("{dir}/{file}.toml")).expect("study file");
        for design in ["lhs", "sobol"] {
            let n = 1u64 << 13;
            let s = study(&designed(&text, design, 2), n).replicate(1);
            let spec = spec_of(&s).expect("a spec");
            eprintln!("{file} {design}:");
            common::twin_parity(spec.eval.kernels()[0], 0, n, &[]);
        }
    }
}

/// The simulated model draws through the energy-sink kernel: a designed simulated study's
/// samples.csv (replicate 0 of two) is the same file on both backends.
#[test]
fn a_designed_simulated_study_is_byte_identical_across_backends() {
    if common::gpu().is_none() {
        return;
    }
    let text = designed(&common::shipped_study("dualspin_sim"), "sobol", 2);
    let files = common::samples_csv_on_both_backends(&text, 128);
    assert!(files[0] == files[1], "CPU and GPU samples.csv differ");
}

/// The summary of a designed run: the design, replicate values with their t interval, and no
/// binomial interval; samples.csv holds the first replicate.
#[test]
fn the_summary_reports_t_intervals_over_replicates() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("designed.toml");
    std::fs::write(&path, designed(dispersion::study::DEFAULT_STUDY, "lhs", 5)).expect("write");
    let out = dir.path().join("out");
    let o = common::dispersion(&[
        "run",
        path.to_str().expect("utf8"),
        "--samples",
        "4000",
        "--backend",
        "cpu",
        "--samples-csv",
        "true",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("design lhs, 5 of 5 replicates of 4000 samples"),
        "{stdout}"
    );
    assert!(
        stdout.contains("95% t interval over 5 replicates"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&common::output_file(&o, &out.join("summary.json"))).expect("json");
    let d = &json["design"];
    assert_eq!(d["design"], "lhs", "design");
    assert_eq!(d["replicates_done"], 5, "replicates done");
    assert_eq!(d["binomial_intervals"], false, "binomial intervals");
    assert_eq!(
        json["samples_done"], 20_000,
        "the pooled statistics cover every replicate"
    );
    let p = d["estimates"]
        .as_array()
        .expect("estimates")
        .iter()
        .find(|e| e["estimate"] == "p(eq6_unstable)")
        .expect("the limit state's interval");
    let values: Vec<f64> = p["values"]
        .as_array()
        .expect("values")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let mean = values.iter().sum::<f64>() / 5.0;
    let half = 2.776_445_105_197_793 * sd(&values) / 5f64.sqrt();
    let got = p["half_width95"].as_f64().expect("half width");
    assert!(
        (p["mean"].as_f64().expect("mean") - mean).abs() < 1e-12,
        "mean of the replicates"
    );
    assert!(
        (got - half).abs() < 1e-9 * half.max(1e-300),
        "t_(0.975, 4): {got} vs {half}"
    );
    assert!(
        json["limit_states"][0]["wilson95"][0].is_null(),
        "no binomial interval"
    );
    assert!(
        p.get("note").is_none(),
        "a limit state with spread has no note"
    );
    let rows = common::output_file(&o, &out.join("samples.csv"));
    assert_eq!(
        String::from_utf8_lossy(&rows).lines().count(),
        4001,
        "samples.csv holds the first replicate"
    );
}

/// Bad design fields exit 2, naming the field, the value and what is allowed.
#[test]
fn bad_design_fields_exit_2_naming_the_field() {
    let dir = tempfile::tempdir().expect("tempdir");
    let stop = "[stopping]\nlimit_state = \"eq6_unstable\"\ntarget_cov = 0.1\n";
    let cases = [
        (
            designed(GROUPS, "qmc", 1),
            "design",
            "choose from: mc, lhs, sobol",
        ),
        (designed(GROUPS, "lhs", 0), "replicates", "1..=1024"),
        (
            format!(
                "design = \"sobol\"\nsamples = 4294967296\n{}",
                GROUPS.replace("samples = 1000\n", "")
            ),
            "samples",
            "at most 2147483648",
        ),
        (
            format!("{}{stop}", designed(GROUPS, "lhs", 1)),
            "stopping",
            "design = \"mc\" and replicates = 1",
        ),
        (
            format!("{}{stop}", designed(GROUPS, "mc", 3)),
            "stopping",
            "replicates = 1",
        ),
        (
            format!("design = 3\n{GROUPS}"),
            "design",
            "must be a string",
        ),
    ];
    for (i, (text, field, allowed)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, text).expect("write");
        let o = common::dispersion(&["run", path.to_str().expect("utf8"), "--backend", "cpu"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {i}: {err}");
        assert!(
            err.contains(field) && err.contains(allowed),
            "case {i}: {err}"
        );
        assert!(!err.contains("panicked"), "case {i}: {err}");
    }
}
