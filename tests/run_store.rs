//! The run store: a folder holds one run (a lock keeps a second process out, another study's
//! run is refused unless forced) and shards of a study merge into the bytes of one run over
//! the whole of it, whatever order they are named in, with a `[stopping]` rule applied as the
//! whole run applies it.

mod common;

use common::{dispersion, summary_without_time};
use dispersion::store::lock::{FolderLock, LOCK_FILE, host_name};
use std::path::{Path, PathBuf};
use std::process::Output;

const BLOCK: u64 = 65_536;

/// The shipped penetration study (small rows, every model path of the store), its samples cut.
fn penetration() -> String {
    common::shipped_study("penetration_steel_2024").replace("samples = 1000000\n", "")
}

fn write_study(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write the study");
    path
}

/// `dispersion run STUDY --out OUT ARGS` on the CPU with samples.csv.
fn run(study: &Path, out: &Path, args: &[&str]) -> Output {
    let mut all = vec![
        "run",
        study.to_str().expect("utf8"),
        "--backend",
        "cpu",
        "--samples-csv",
        "true",
        "--out",
        out.to_str().expect("utf8"),
    ];
    all.extend(args);
    dispersion(&all)
}

fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn refused(o: &Output, what: &str, says: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{what}: exit code 2: {err}");
    for s in says {
        assert!(err.contains(s), "{what}: the message says '{s}': {err}");
    }
    err
}

/// Every file of `dir` and its subfolders (as `sub/name`) with its bytes, sorted by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).expect("read the folder") {
        let e = e.expect("an entry");
        let name = e.file_name().to_string_lossy().into_owned();
        if e.path().is_dir() {
            v.extend(
                files(&e.path())
                    .into_iter()
                    .map(|(n, b)| (format!("{name}/{n}"), b)),
            );
        } else {
            v.push((name, std::fs::read(e.path()).expect("read a file")));
        }
    }
    v.sort();
    v
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_folder_in_use_is_refused_and_a_dead_holders_lock_taken_over() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = write_study(dir.path(), "p", &penetration());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("folder");
    let (lock, _) = FolderLock::take(&out).unwrap_or_else(|_| panic!("lock the folder"));
    let o = run(&study, &out, &["--samples", "1000"]);
    let holder = format!("pid {} on host {}", std::process::id(), host_name());
    refused(&o, "a locked folder", &["in use by another run", &holder]);
    assert_eq!(
        std::fs::read_dir(&out).expect("read").count(),
        1,
        "nothing written beside the lock"
    );
    drop(lock);
    std::fs::write(out.join(LOCK_FILE), "pid 999999 on host gone\n").expect("a stale lock");
    let o = run(&study, &out, &["--samples", "1000"]);
    ok(&o, "a stale lock");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("took over the lock") && err.contains("pid 999999 on host gone"),
        "the takeover is noted: {err}"
    );
    assert_eq!(
        read(&out.join(LOCK_FILE)),
        b"",
        "the lock file is left empty"
    );
}

#[test]
fn another_runs_folder_is_refused_unless_forced_and_never_mixed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = write_study(dir.path(), "p", &penetration());
    let out = dir.path().join("out");
    ok(
        &run(&study, &out, &["--samples", "3000", "--seed", "1"]),
        "first run",
    );
    let before = files(&out);
    let o = run(&study, &out, &["--samples", "3000", "--seed", "2"]);
    refused(&o, "another seed", &["seed 1", "seed 2", "--force"]);
    assert!(files(&out) == before, "the refused run changed nothing");
    // The same study again: its finished run is replaced.
    ok(
        &run(&study, &out, &["--samples", "3000", "--seed", "1"]),
        "the same run again",
    );
    std::fs::write(out.join("notes.txt"), "mine\n").expect("a user's file");
    ok(
        &run(
            &study,
            &out,
            &["--samples", "2000", "--seed", "2", "--force"],
        ),
        "forced",
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&out.join("summary.json"))).expect("json");
    assert_eq!(summary["seed"], 2, "the new run's summary");
    let rows = read(&out.join("samples.csv"))
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    assert_eq!(
        rows, 2001,
        "the new run's samples.csv: header and 2000 rows"
    );
    assert_eq!(
        read(&out.join("notes.txt")),
        b"mine\n",
        "other files are left alone"
    );
    let manifest: serde_json::Value =
        serde_json::from_slice(&read(&out.join("run.json"))).expect("run.json");
    assert_eq!(
        (manifest["seed"].as_u64(), manifest["phase"].as_str()),
        (Some(2), Some("complete")),
        "run.json names the run: {manifest}"
    );

    // Files of a run without a run.json (another tool, an older dispersion).
    let legacy = dir.path().join("legacy");
    std::fs::create_dir(&legacy).expect("folder");
    std::fs::write(legacy.join("summary.json"), "{}\n").expect("an old summary");
    let o = run(&study, &legacy, &["--samples", "1000"]);
    refused(&o, "an unknown run", &["summary.json", "--force"]);
    ok(
        &run(&study, &legacy, &["--samples", "1000", "--force"]),
        "forced",
    );

    // An unfinished run of the same study is continued or restarted, never silently redone.
    let m = String::from_utf8(read(&out.join("run.json"))).expect("utf8");
    std::fs::write(
        out.join("run.json"),
        m.replace("\"complete\"", "\"interrupted\""),
    )
    .expect("w");
    let o = run(&study, &out, &["--samples", "2000", "--seed", "2"]);
    refused(
        &o,
        "an unfinished run",
        &["unfinished", "--resume", "--force"],
    );
}

/// The shards `K/N` of `study` (each into `dir/name-K`), run on the CPU.
fn shards(study: &Path, dir: &Path, name: &str, n: u64, args: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let out = dir.join(format!("{name}-{k}"));
            let shard = format!("{k}/{n}");
            let mut all = vec!["--shard", &shard];
            all.extend(args);
            ok(&run(study, &out, &all), &shard);
            out
        })
        .collect()
}

fn merge(dirs: &[PathBuf], out: &Path) -> Output {
    let mut all = vec!["merge".to_string()];
    all.extend(dirs.iter().map(|d| d.display().to_string()));
    all.extend(["--out".into(), out.display().to_string()]);
    let refs: Vec<&str> = all.iter().map(String::as_str).collect();
    dispersion(&refs)
}

/// The merged folder's outputs are those of the single run: summary.json but for its time
/// fields, samples.csv, study.resolved.toml and the kept values and records (values.bin) byte
/// for byte.
fn assert_same_run(merged: &Path, single: &Path, what: &str) {
    assert_eq!(
        summary_without_time(merged),
        summary_without_time(single),
        "{what}: summary.json"
    );
    for f in ["samples.csv", "study.resolved.toml", "values.bin"] {
        assert!(
            read(&merged.join(f)) == read(&single.join(f)),
            "{what}: {f} differs"
        );
    }
}

#[test]
fn shards_merge_to_the_bytes_of_one_run_in_any_order() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = write_study(dir.path(), "p", &penetration());
    let samples = (5 * BLOCK + 1234).to_string();
    let single = dir.path().join("single");
    ok(
        &run(&study, &single, &["--samples", &samples]),
        "single run",
    );
    let mut parts = shards(&study, dir.path(), "shard", 3, &["--samples", &samples]);
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&parts[1].join("summary.json"))).expect("json");
    assert_eq!(
        summary["range"],
        serde_json::json!({"start": 2 * BLOCK, "end": 4 * BLOCK, "of": 5 * BLOCK + 1234}),
        "a shard's summary says which samples it covers"
    );
    parts.reverse();
    let merged = dir.path().join("merged");
    let o = merge(&parts, &merged);
    ok(&o, "merge");
    assert_same_run(&merged, &single, "3 shards named in reverse");
    // A range and two shards of another split cover the same study.
    let range = dir.path().join("range");
    let r = format!("0..{}", 3 * BLOCK);
    ok(
        &run(&study, &range, &["--samples", &samples, "--range", &r]),
        "--range",
    );
    let rest = dir.path().join("rest");
    let r = format!("{}..{}", 3 * BLOCK, 5 * BLOCK + 1234);
    ok(
        &run(&study, &rest, &["--samples", &samples, "--range", &r]),
        "--range to the end",
    );
    let again = dir.path().join("again");
    ok(&merge(&[rest, range], &again), "merge of ranges");
    assert_same_run(&again, &single, "2 ranges");

    let o = dispersion(&[
        "status",
        parts[0].to_str().expect("utf8"),
        parts[2].to_str().expect("utf8"),
    ]);
    ok(&o, "status");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("complete")
            && text.contains(&format!(
                "in no folder: samples {}..{}",
                2 * BLOCK,
                4 * BLOCK
            )),
        "status gives each shard's progress and what is missing: {text}"
    );
}

#[test]
fn missing_overlapping_and_foreign_shards_exit_2_naming_them() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = write_study(dir.path(), "p", &penetration());
    let samples = (3 * BLOCK).to_string();
    let parts = shards(&study, dir.path(), "s", 3, &["--samples", &samples]);
    let o = merge(
        &[parts[0].clone(), parts[2].clone()],
        &dir.path().join("m1"),
    );
    refused(
        &o,
        "a missing shard",
        &[&format!("samples {}..{} are in no shard", BLOCK, 2 * BLOCK)],
    );
    let wide = dir.path().join("wide");
    let r = format!("0..{}", 2 * BLOCK);
    ok(
        &run(&study, &wide, &["--samples", &samples, "--range", &r]),
        "a wide range",
    );
    let o = merge(
        &[parts[1].clone(), wide.clone(), parts[2].clone()],
        &dir.path().join("m2"),
    );
    refused(&o, "overlapping shards", &["overlap", "s-1"]);
    let other = dir.path().join("other");
    let o = run(
        &study,
        &other,
        &["--samples", &samples, "--seed", "9", "--shard", "2/3"],
    );
    ok(&o, "another seed's shard");
    let o = merge(
        &[parts[0].clone(), parts[1].clone(), other],
        &dir.path().join("m3"),
    );
    refused(&o, "a shard of another seed", &["not a shard of", "seed 9"]);
    let o = run(
        &study,
        &dir.path().join("x"),
        &["--samples", &samples, "--shard", "3/3"],
    );
    refused(&o, "K >= N", &["--shard", "0 <= K < N"]);
    let o = run(
        &study,
        &dir.path().join("y"),
        &["--samples", &samples, "--range", "5..70000"],
    );
    refused(
        &o,
        "a range off the block boundaries",
        &["--range", "block boundaries"],
    );
}

#[test]
fn a_stopping_rule_applies_when_shards_merge_and_replicates_split() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A target that the CoV after two or three blocks meets (as tests/stopping.rs finds it).
    let first = dir.path().join("first");
    let study = write_study(dir.path(), "p", &penetration());
    ok(
        &run(&study, &first, &["--samples", &BLOCK.to_string()]),
        "one block",
    );
    let s: serde_json::Value =
        serde_json::from_slice(&read(&first.join("summary.json"))).expect("json");
    let cov = s["limit_states"]
        .as_array()
        .and_then(|l| l.iter().find(|l| l["id"] == "perforation"))
        .and_then(|l| l["cov"].as_f64())
        .expect("the perforation CoV");
    let rule = format!(
        "samples = {}\n{}\n[stopping]\nlimit_state = \"perforation\"\ntarget_cov = {}\n",
        6 * BLOCK,
        penetration(),
        0.75 * cov
    );
    let stopping = write_study(dir.path(), "stop", &rule);
    let single = dir.path().join("single");
    ok(&run(&stopping, &single, &[]), "single run");
    let s: serde_json::Value =
        serde_json::from_slice(&read(&single.join("summary.json"))).expect("json");
    let done = s["samples_done"].as_u64().expect("samples_done");
    assert!(done < 6 * BLOCK, "the single run stops early: {done}");
    let parts = shards(&stopping, dir.path(), "stop", 3, &[]);
    let merged = dir.path().join("merged");
    ok(&merge(&parts, &merged), "merge");
    assert_same_run(&merged, &single, "a stopping rule");
    // The last shard is not needed when the rule stops before it.
    let early = dir.path().join("early");
    if done <= 4 * BLOCK {
        ok(
            &merge(&parts[..2], &early),
            "merge without the unneeded shard",
        );
        assert_same_run(&early, &single, "stopped before the last shard");
    }

    // A replicated Sobol' design split across its replicates.
    let sobol = format!(
        "samples = {}\ndesign = \"sobol\"\nreplicates = 3\n{}",
        2 * BLOCK,
        penetration()
    );
    let sobol = write_study(dir.path(), "sobol", &sobol);
    let single = dir.path().join("sobol-single");
    ok(&run(&sobol, &single, &[]), "replicates, single run");
    let parts = shards(&sobol, dir.path(), "sobol", 4, &[]);
    let merged = dir.path().join("sobol-merged");
    ok(&merge(&parts, &merged), "merge of replicates");
    assert_same_run(&merged, &single, "3 replicates in 4 shards");
}
