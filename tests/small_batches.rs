//! Every GPU path at sizes below the start-up self-test's 256 samples and around one workgroup
//! (64), byte for byte against the CPU: `eval dualspin`, `simulate dualspin --input` and `run`
//! of each model. (`eval penetration` has no GPU path: it runs the f64 model.)

mod common;

use common::{dispersion, groups_cases, output_file};
use std::path::Path;

/// Batch sizes: one case, a workgroup less one, one, plus one, and the self-test's less one.
const SIZES: [usize; 5] = [1, 63, 64, 65, 255];

/// The output CSV of `args --output FILE --backend cpu|gpu` for a case file of each size, both
/// backends' bytes compared.
fn batch_gpu_matches_cpu(dir: &Path, args: &[&str]) {
    for n in SIZES {
        let input = dir.join(format!("cases_{n}.csv"));
        std::fs::write(&input, groups_cases(n)).expect("write cases");
        let outputs: Vec<Vec<u8>> = ["cpu", "gpu"]
            .iter()
            .map(|backend| {
                let out = dir.join(format!("out_{n}_{backend}.csv"));
                let mut all = args.to_vec();
                all.extend([
                    "--input",
                    input.to_str().expect("utf8"),
                    "--output",
                    out.to_str().expect("utf8"),
                    "--backend",
                    backend,
                ]);
                output_file(&dispersion(&all), &out)
            })
            .collect();
        let rows = outputs[0].iter().filter(|&&b| b == b'\n').count();
        assert_eq!(rows, n + 1, "{args:?}: header and {n} rows");
        assert!(
            outputs[0] == outputs[1],
            "{args:?} with {n} cases: --backend gpu output differs from --backend cpu"
        );
    }
}

#[test]
fn eval_dualspin_gpu_matches_cpu_at_small_batches() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    batch_gpu_matches_cpu(dir.path(), &["eval", "dualspin"]);
}

#[test]
fn simulate_dualspin_input_gpu_matches_cpu_at_small_batches() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    // Short trajectories (capped): the records still cover every word of the kernel.
    batch_gpu_matches_cpu(
        dir.path(),
        &["simulate", "dualspin", "--rhs-budget", "1600"],
    );
}

#[test]
fn run_gpu_matches_cpu_at_small_sample_counts() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let studies = concat!(env!("CARGO_MANIFEST_DIR"), "/studies");
    for study in [
        "dualspin_default.toml",
        "dualspin_linear.toml",
        "dualspin_sim.toml",
        "penetration_steel_2024.toml",
    ] {
        let path = format!("{studies}/{study}");
        for n in SIZES {
            let samples = n.to_string();
            let files: Vec<Vec<u8>> = ["cpu", "gpu"]
                .iter()
                .map(|backend| {
                    let out = dir.path().join(format!("{study}_{n}_{backend}"));
                    let o = dispersion(&[
                        "run",
                        &path,
                        "--samples",
                        &samples,
                        "--samples-csv",
                        "true",
                        "--backend",
                        backend,
                        "--out",
                        out.to_str().expect("utf8"),
                    ]);
                    output_file(&o, &out.join("samples.csv"))
                })
                .collect();
            let rows = files[0].iter().filter(|&&b| b == b'\n').count();
            assert_eq!(rows, n + 1, "{study}: header and {n} samples");
            assert!(
                files[0] == files[1],
                "{study} with {n} samples: GPU and CPU samples.csv differ"
            );
        }
    }
}
