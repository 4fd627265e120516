//! `[stopping]`: a run stops at the first block where the estimate of its limit state meets the
//! targets, the same block on every backend and thread count, or runs to its ceiling. Every
//! expected stop is found from runs without a rule (the counts of each block boundary as
//! summary.json reports them), never written down: the sample streams may change.

mod common;

use common::dispersion;
use serde_json::Value;
use std::path::Path;

/// Closed-form models' statistics block, and the simulated model's.
const BLOCK: u64 = 65_536;
const SIM_BLOCK: u64 = 1024;

/// Blocks of the runs without a rule; each expected stop lies strictly between 1 and this.
const BLOCKS: u64 = 4;

/// A groups-form dual-spin design with about one sample in five unstable.
const GROUPS: &str = r#"
name = "stopping"
seed = 7
[inputs]
alpha = 0.9
beta1 = 0.8
beta2 = 0.6
rho = { dist = "uniform", min = -0.5, max = 0.2 }
sigma = 3.0
eta = 3.75
r = { dist = "uniform", min = 0.0, max = 1.0 }
"#;

/// The study of each model, without `samples` and `[stopping]`, with its block and the limit
/// state the tests watch.
fn studies() -> Vec<(&'static str, String, u64, &'static str)> {
    let penetration = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/penetration_steel_2024.toml"
    ))
    .expect("the shipped penetration study")
    .replace("samples = 1000000\n", "");
    vec![
        (
            "dualspin",
            format!("model = \"dualspin\"\n{GROUPS}"),
            BLOCK,
            "eq6_unstable",
        ),
        (
            "dualspin-linear",
            format!(
                "model = \"dualspin-linear\"\n{GROUPS}[limit_state]\ncriterion = \"cubic\"\n\
                 t_max = 200.0\n"
            ),
            BLOCK,
            "t_lin_max",
        ),
        (
            "dualspin-sim",
            format!("model = \"dualspin-sim\"\n{GROUPS}[options]\nrhs_budget = 8000\n"),
            SIM_BLOCK,
            "sim_grows",
        ),
        ("penetration", penetration, BLOCK, "perforation"),
    ]
}

/// The summary.json of a run of the study `text` with `args` (samples.csv off), which must
/// succeed, and its printed summary.
fn run(dir: &Path, name: &str, text: &str, args: &[&str]) -> (Value, String) {
    let study = dir.join(format!("{name}.toml"));
    std::fs::write(&study, text).expect("write the study");
    let out = dir.join(name);
    let mut all = vec![
        "run",
        study.to_str().expect("utf8"),
        "--samples-csv",
        "false",
        "--out",
        out.to_str().expect("utf8"),
    ];
    all.extend(args);
    let o = dispersion(&all);
    let json = common::output_file(&o, &out.join("summary.json"));
    (
        serde_json::from_slice(&json).expect("summary.json is JSON"),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

/// The limit state `id` of a summary.
fn limit<'a>(summary: &'a Value, id: &str) -> &'a Value {
    summary["limit_states"]
        .as_array()
        .expect("limit_states")
        .iter()
        .find(|l| l["id"] == id)
        .unwrap_or_else(|| panic!("limit state {id}"))
}

/// A precision as summary.json writes it: null (no failure) is infinite.
fn precision(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::INFINITY)
}

/// Which target each model's test sets, and the value of a limit-state report it bounds.
fn target_of(model: &str) -> (&'static str, fn(&Value) -> f64) {
    match model {
        "dualspin-linear" => ("target_rel_half_width", |l| {
            precision(&l["rel_half_width95"])
        }),
        "penetration" => ("target_half_width", |l| {
            let w = &l["wilson95"];
            0.5 * (w[1].as_f64().expect("hi") - w[0].as_f64().expect("lo"))
        }),
        _ => ("target_cov", |l| precision(&l["cov"])),
    }
}

#[test]
fn each_model_stops_at_the_first_block_where_the_target_holds() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (model, text, block, id) in studies() {
        let (key, of) = target_of(model);
        // The runs without a rule of 1..=BLOCKS blocks: a run's first k blocks are those of a
        // run of k blocks, sample for sample.
        let reference: Vec<Value> = (1..=BLOCKS)
            .map(|k| {
                let samples = (k * block).to_string();
                let args = ["--samples", &samples, "--backend", "cpu"];
                run(dir.path(), &format!("{model}_{k}"), &text, &args).0
            })
            .collect();
        let reached: Vec<f64> = reference.iter().map(|s| of(limit(s, id))).collect();
        // Halfway between the first block's precision and the last one's.
        let target = 0.5 * (reached[0] + reached[BLOCKS as usize - 1]);
        let stop = 1 + reached
            .iter()
            .position(|&x| x <= target)
            .expect("the last block meets it") as u64;
        assert!(
            stop > 1 && stop < BLOCKS,
            "{model}: the target {target} should hold after the first block and before the \
             last ({reached:?})"
        );
        let rule = format!(
            "samples = {}\n{text}\n[stopping]\nlimit_state = \"{id}\"\n{key} = {target}\n",
            BLOCKS * block
        );
        let (s, stdout) = run(
            dir.path(),
            &format!("{model}_stop"),
            &rule,
            &["--backend", "cpu"],
        );
        let want = &reference[stop as usize - 1];
        let st = &s["stopping"];
        assert_eq!(st["reason"], "target reached", "{model}: {st}");
        assert_eq!(st["samples_done"], stop * block, "{model}: {st}");
        assert_eq!(s["samples_done"], stop * block, "{model}");
        assert_eq!(s["samples"], BLOCKS * block, "{model}: the ceiling");
        assert_eq!(st["limit_state"], id, "{model}: {st}");
        assert_eq!(st[key], target, "{model}: {st}");
        let l = limit(want, id);
        for (field, value) in [
            ("cov", precision(&l["cov"])),
            ("rel_half_width95", precision(&l["rel_half_width95"])),
            ("half_width95", target_of("penetration").1(l)),
        ] {
            assert_eq!(
                precision(&st[field]),
                value,
                "{model}: {field} where it stopped"
            );
        }
        for part in ["limit_states", "outputs", "counts", "valid", "invalid"] {
            assert_eq!(
                s[part], want[part],
                "{model}: {part} of the stopped run are those of {stop} blocks"
            );
        }
        assert!(
            stdout.contains(&format!(
                "stopping on {id} after {} samples: target reached",
                stop * block
            )),
            "{model}: {stdout}"
        );
        let resolved = std::fs::read_to_string(
            dir.path()
                .join(format!("{model}_stop"))
                .join("study.resolved.toml"),
        )
        .expect("study.resolved.toml");
        assert!(
            resolved.contains("[stopping]") && resolved.contains(&format!("{key} = ")),
            "{model}: the resolved study keeps the rule: {resolved}"
        );
    }
}

/// summary.json without what says how and where a run was made.
fn results(mut s: Value) -> Value {
    let o = s.as_object_mut().expect("an object");
    for k in [
        "started_utc",
        "wall_time_s",
        "command_line",
        "backend",
        "adapter",
    ] {
        assert!(o.remove(k).is_some(), "{k} in summary.json");
    }
    s
}

#[test]
fn the_stop_is_the_same_on_every_backend_and_thread_count() {
    let dir = tempfile::tempdir().expect("tempdir");
    let gpu = common::gpu().is_some();
    for (model, text, block, id) in studies() {
        // Four blocks at most, and a target that the CoV after two or three blocks (about
        // 1/sqrt(2) and 1/sqrt(3) of the first's) meets.
        let (first, _) = run(
            dir.path(),
            &format!("{model}_first"),
            &text,
            &["--samples", &block.to_string(), "--backend", "cpu"],
        );
        let target = 0.75 * precision(&limit(&first, id)["cov"]);
        let rule = format!(
            "samples = {}\n{text}\n[stopping]\nlimit_state = \"{id}\"\ntarget_cov = {target}\n",
            4 * block
        );
        let mut runs = vec![("cpu", "1"), ("cpu", "2")];
        if gpu {
            runs.push(("gpu", "2"));
        }
        let summaries: Vec<(String, Value)> = runs
            .iter()
            .map(|&(backend, threads)| {
                let name = format!("{model}_{backend}_{threads}");
                let args = ["--backend", backend, "--threads", threads];
                let (s, _) = run(dir.path(), &name, &rule, &args);
                assert_eq!(s["backend"], backend, "{name}");
                (name, results(s))
            })
            .collect();
        let (name0, s0) = &summaries[0];
        assert!(
            s0["stopping"]["samples_done"].as_u64() < Some(4 * block),
            "{model}: stops before the ceiling: {}",
            s0["stopping"]
        );
        for (name, s) in &summaries[1..] {
            assert!(
                s == s0,
                "{name} and {name0} differ:\n{s}\n{s0}",
                s = serde_json::to_string_pretty(s).unwrap_or_default(),
                s0 = serde_json::to_string_pretty(s0).unwrap_or_default(),
            );
        }
    }
}

#[test]
fn an_unreachable_target_runs_to_the_ceiling_and_min_samples_holds_a_stop_back() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (_, penetration, _, _) = studies().pop().expect("the penetration study");
    // No sample goes deeper than the plate: with p_hat = 0 a CoV target is never met.
    let never = format!(
        "samples = {}\n{penetration}\n[stopping]\nlimit_state = \"depth\"\ntarget_cov = 0.5\n",
        2 * BLOCK
    );
    let (s, stdout) = run(dir.path(), "never", &never, &["--backend", "cpu"]);
    assert_eq!(limit(&s, "depth")["failures"], 0, "no failure");
    let st = &s["stopping"];
    assert_eq!(st["reason"], "sample ceiling", "{st}");
    assert_eq!(st["samples_done"], 2 * BLOCK, "{st}");
    assert!(st["cov"].is_null(), "no CoV without a failure: {st}");
    assert!(
        stdout.contains("sample ceiling (target not reached)"),
        "{stdout}"
    );
    // An absolute half-width holds without a failure.
    let abs = never.replace("target_cov = 0.5", "target_half_width = 0.01");
    let (s, _) = run(dir.path(), "abs", &abs, &["--backend", "cpu"]);
    assert_eq!(
        s["stopping"]["reason"], "target reached",
        "{}",
        s["stopping"]
    );
    assert_eq!(s["stopping"]["samples_done"], BLOCK, "{}", s["stopping"]);
    // A target the first block meets, held back to the block that reaches min_samples.
    let held = format!(
        "samples = {}\nmodel = \"dualspin\"\n{GROUPS}\n[stopping]\ntarget_cov = 0.5\n\
         min_samples = {}\n",
        4 * BLOCK,
        2 * BLOCK + 1
    );
    let (s, _) = run(dir.path(), "held", &held, &["--backend", "cpu"]);
    assert_eq!(
        s["stopping"]["reason"], "target reached",
        "{}",
        s["stopping"]
    );
    assert_eq!(
        s["stopping"]["samples_done"],
        3 * BLOCK,
        "{}",
        s["stopping"]
    );
    assert_eq!(
        s["stopping"]["min_samples"],
        2 * BLOCK + 1,
        "{}",
        s["stopping"]
    );
    // Without a rule the summary still says why the run stopped.
    let plain = format!("samples = 1000\nmodel = \"dualspin\"\n{GROUPS}");
    let (s, _) = run(dir.path(), "plain", &plain, &["--backend", "cpu"]);
    assert_eq!(
        s["stopping"],
        serde_json::json!({"reason": "sample ceiling", "samples_done": 1000}),
        "no rule"
    );
}

#[test]
fn bad_stopping_tables_exit_2_naming_the_field() {
    let dir = tempfile::tempdir().expect("tempdir");
    let dualspin = format!("samples = 1000\nmodel = \"dualspin\"\n{GROUPS}");
    let (_, penetration, _, _) = studies().pop().expect("the penetration study");
    let no_limit = penetration
        .replace("h = 0.035", "h = 0")
        .replace("perforation_factor = 0.5556", "perforation_factor = 0")
        .replace("spall_factor = 0.3333", "spall_factor = 0");
    for (i, (study, table, message)) in [
        (
            &dualspin,
            "target_cov = -1",
            "stopping.target_cov = -1: must be in (0, 1)",
        ),
        (
            &dualspin,
            "target_cov = 0.1\nwhen = 3",
            "stopping.when = (key): unknown key",
        ),
        (
            &dualspin,
            "target_half_width = true",
            "stopping.target_half_width = true: must be a number, not a boolean",
        ),
        (
            &dualspin,
            "limit_state = \"t_max\"\ntarget_cov = 0.1",
            "stopping.limit_state = \"t_max\": not a limit state of this study; choose from \
             eq6_unstable",
        ),
        (
            &penetration,
            "target_cov = 0.1",
            "stopping.limit_state = (missing): required when the study has more than one \
             limit state; choose from depth, perforation, spall",
        ),
        (
            &no_limit,
            "target_cov = 0.1",
            "stopping = (table): the study has no limit state to stop on",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let path = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, format!("{study}\n[stopping]\n{table}\n")).expect("write");
        let out = dir.path().join(format!("out{i}"));
        let o = dispersion(&[
            "run",
            path.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{table}: {stderr}");
        assert!(stderr.contains(message), "{table}: '{message}' in {stderr}");
        assert!(!out.exists(), "{table}: nothing written");
    }
}

/// The study names the limit states (for `[stopping]`) that the run's spec builds.
#[test]
fn the_study_knows_the_limit_states_of_its_run() {
    let (_, penetration, _, _) = studies().pop().expect("the penetration study");
    let mut texts: Vec<String> = studies().into_iter().map(|s| s.1).collect();
    for model in ["dualspin", "dualspin-linear", "dualspin-sim"] {
        texts.push(format!("model = \"{model}\"\n{GROUPS}"));
    }
    for (h, perforation, spall) in [("0.035", "0", "0.3"), ("0.035", "0.5", "0")] {
        texts.push(
            penetration
                .replace("h = 0.035", &format!("h = {h}"))
                .replace(
                    "perforation_factor = 0.5556",
                    &format!("perforation_factor = {perforation}"),
                )
                .replace("spall_factor = 0.3333", &format!("spall_factor = {spall}")),
        );
    }
    for text in &texts {
        let study = dispersion::study::parse(text, "test", &Default::default()).expect("valid");
        let spec = dispersion::run::spec_of(&study).expect("a spec");
        let built: Vec<&str> = spec.limit_states.iter().map(|l| l.id).collect();
        assert_eq!(study.limit_state_ids(), built, "{}", study.model().name());
    }
}
