//! A GPU run with samples.csv off reduces its blocks where the records lie and reads back only
//! the block sums, and its summary.json is byte-identical to the CPU run's (statistics v2 is
//! one definition on both backends). The runs are long enough that blocks past the quantile
//! store's and the kept records' room are reduced on the device.

mod common;

use serde_json::Value;

/// Samples: past the quantile store's 2^20 valid values, so the last blocks go to the device.
const SAMPLES: &str = "1200000";

/// The summary of a run without the fields that name the backend or time the run.
fn results(dir: &std::path::Path) -> Value {
    let mut v: Value = serde_json::from_str(&common::summary_without_time(dir)).expect("json");
    let o = v.as_object_mut().expect("an object");
    for field in ["backend", "adapter"] {
        assert!(o.remove(field).is_some(), "summary.json has {field}");
    }
    v
}

/// Runs `study` for `samples` on `backend` with the environment `env`: its results and stderr.
fn run(
    study: &str,
    (backend, samples): (&str, &str),
    env: &[(&str, &str)],
    dir: &std::path::Path,
) -> (String, String) {
    let path = dir.join("study.toml");
    std::fs::write(&path, study).expect("write study");
    let out = dir.join(backend);
    let _ = std::fs::remove_dir_all(&out);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .args([
            "run",
            path.to_str().expect("utf8"),
            "--samples",
            samples,
            "--backend",
            backend,
            "--no-report",
            "--out",
            out.to_str().expect("utf8"),
        ])
        .envs(env.iter().copied())
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{backend}: {stderr}");
    let r = serde_json::to_string_pretty(&results(&out)).expect("json");
    (r, stderr)
}

/// The GPU run's line about what came back, and the blocks it reduced on the device.
fn transfers(name: &str, stderr: &str) -> (String, u64) {
    let line = stderr
        .lines()
        .find(|l| l.starts_with("gpu: "))
        .unwrap_or_else(|| panic!("{name}: no transfer line: {stderr}"))
        .to_string();
    let on_device = line[5..]
        .split(' ')
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{name}: {line}"));
    (line, on_device)
}

/// The shipped study `name` gives the same summary on the CPU and on the GPU (with `env`), and
/// the GPU run's transfer line.
fn same_on_both(name: &str, samples: &str, env: &[(&str, &str)]) -> (String, u64) {
    let study = common::shipped_study(name);
    let dir = tempfile::tempdir().expect("tempdir");
    let (cpu, _) = run(&study, ("cpu", samples), &[], dir.path());
    let (gpu, stderr) = run(&study, ("gpu", samples), env, dir.path());
    assert!(
        !stderr.contains("reduced on the host"),
        "{name}: the device reduction failed its self-test: {stderr}"
    );
    assert!(
        cpu == gpu,
        "{name}: summaries differ\ncpu: {cpu}\ngpu: {gpu}"
    );
    let (line, on_device) = transfers(name, &stderr);
    eprintln!("{name}: {line}");
    (stderr, on_device)
}

#[test]
fn dualspin_summaries_are_byte_identical_with_blocks_reduced_on_the_device() {
    if common::gpu().is_none() {
        return;
    }
    let (stderr, on_device) = same_on_both("dualspin_default", SAMPLES, &[]);
    assert!(on_device >= 1, "no block reduced on the device: {stderr}");
}

#[test]
fn penetration_summaries_are_byte_identical_with_blocks_reduced_on_the_device() {
    if common::gpu().is_none() {
        return;
    }
    let (stderr, on_device) = same_on_both("penetration_steel_2024", SAMPLES, &[]);
    assert!(on_device >= 1, "no block reduced on the device: {stderr}");
}

#[test]
fn the_models_reduced_on_the_host_give_the_same_summaries_on_a_gpu() {
    if common::gpu().is_none() {
        return;
    }
    // The linearized model finishes its records on the host and the simulated one integrates
    // trajectories: their GPU runs copy the records back and reduce them with the host twin.
    for (name, samples) in [("dualspin_linear", "70000"), ("dualspin_sim", "48")] {
        let (stderr, on_device) = same_on_both(name, samples, &[]);
        assert_eq!(on_device, 0, "{name}: {stderr}");
    }
}

#[test]
fn a_gpu_that_fails_hands_the_run_to_the_cpu_with_the_same_results() {
    if common::gpu().is_none() {
        return;
    }
    // Block 17 is past the kept stores: the device has reduced one block when it fails.
    let env = [("DISPERSION_GPU_FAULT_AT_BLOCK", "17")];
    let (stderr, on_device) = same_on_both("dualspin_default", SAMPLES, &env);
    assert!(
        stderr.contains("the GPU failed at block 17 of 19")
            && stderr.contains("went on on the CPU"),
        "the note says where: {stderr}"
    );
    assert_eq!(on_device, 1, "block 16 only: {stderr}");
}
