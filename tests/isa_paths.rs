//! Every CPU lane path (the scalar twin, AVX2 and AVX-512, as far as this CPU goes) writes the
//! same samples.csv and summary.json, byte for byte, for every shipped study: each path forced
//! with `DISPERSION_SIMD` in a process of its own.

mod common;

use dispersion::lanes::{ISA_VAR, Isa};
use std::path::Path;

/// samples.csv and summary.json (less its times and the adapter's name, which names the path)
/// of `study` run on the CPU at `isa`.
fn run_at(isa: Isa, study: &str, samples: u64, out: &Path) -> (Vec<u8>, String) {
    let path = format!("{}/studies/{study}.toml", env!("CARGO_MANIFEST_DIR"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .env(ISA_VAR, isa.name())
        .args(["run", &path, "--backend", "cpu", "--samples"])
        .arg(samples.to_string())
        .args(["--samples-csv", "true", "--no-report", "--out"])
        .arg(out)
        .output()
        .expect("the binary starts");
    let csv = common::output_file(&o, &out.join("samples.csv"));
    let mut summary: serde_json::Value =
        serde_json::from_str(&common::summary_without_time(out)).expect("summary.json parses");
    let name = summary["adapter"]
        .as_object_mut()
        .and_then(|a| a.remove("name"))
        .expect("summary.json names its adapter");
    assert!(
        name.as_str().is_some_and(|n| n.ends_with(isa.name())),
        "{study}: the run at {} says it ran on {name}",
        isa.name()
    );
    (
        csv,
        serde_json::to_string_pretty(&summary).expect("serializes"),
    )
}

#[test]
fn every_lane_path_writes_the_same_bytes_for_every_shipped_study() {
    let widest = Isa::active();
    let paths: Vec<Isa> = [Isa::Scalar, Isa::Avx2, Isa::Avx512]
        .into_iter()
        .filter(|&i| i <= widest)
        .collect();
    if paths.len() < 2 {
        eprintln!("only the scalar path on this CPU: nothing to compare it with");
    }
    let dir = tempfile::tempdir().expect("tempdir");
    for (study, samples) in [
        ("dualspin_default", 20_000),
        ("dualspin_linear", 5_000),
        ("penetration_steel_2024", 20_000),
        ("dualspin_sim", 48),
    ] {
        let runs: Vec<(Isa, (Vec<u8>, String))> = paths
            .iter()
            .map(|&isa| {
                let out = dir.path().join(format!("{study}-{}", isa.name()));
                (isa, run_at(isa, study, samples, &out))
            })
            .collect();
        let (first, want) = &runs[0];
        for (isa, got) in &runs[1..] {
            assert!(
                got.0 == want.0,
                "{study}: samples.csv differs between {} and {}",
                first.name(),
                isa.name()
            );
            assert_eq!(
                got.1,
                want.1,
                "{study}: summary.json differs between {} and {}",
                first.name(),
                isa.name()
            );
        }
        eprintln!(
            "{study}: {} samples, {} bytes of samples.csv identical on {}",
            samples,
            want.0.len(),
            paths
                .iter()
                .map(|i| i.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}
