//! What a batch scheduler or a closed terminal does to a run: SIGTERM and SIGHUP stop it after
//! the current block, as Ctrl-C does, with everything computed kept and exit code 128 + the
//! signal number.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A run of the default study long enough to be interrupted (one thread, samples.csv on).
fn long_run(out: &Path, wrapper: Option<&str>) -> Child {
    let bin = env!("CARGO_BIN_EXE_dispersion");
    let mut c = match wrapper {
        Some(w) => {
            let mut c = Command::new(w);
            c.arg(bin);
            c
        }
        None => Command::new(bin),
    };
    c.args(["run", "--samples", "2e7", "--samples-csv", "true"])
        .args(["--backend", "cpu", "--threads", "1"])
        .args(["--out", out.to_str().expect("utf8")])
        .env_remove("DISPERSION_GPU_TESTS")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start a long run")
}

fn kill(child: &Child, signal: &str) {
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(sent.success(), "SIG{signal} sent");
}

/// Sends each of `signals` once the run has printed its first progress line; returns the exit
/// code and the whole of stderr. A run that outlives the test's patience is killed.
fn interrupt(mut child: Child, signals: &[&str]) -> (Option<i32>, String) {
    let stderr = child.stderr.take().expect("piped stderr");
    let mut lines = BufReader::new(stderr).lines();
    let mut text = String::new();
    for line in lines.by_ref() {
        let line = line.expect("stderr is text");
        text.push_str(&line);
        text.push('\n');
        if line.starts_with("progress") {
            break;
        }
    }
    assert!(text.contains("progress"), "a progress line: {text}");
    for s in signals {
        kill(&child, s);
    }
    let t0 = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("the run did not stop within 60 s of SIG{signals:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    for line in lines {
        text.push_str(&line.expect("stderr is text"));
        text.push('\n');
    }
    (status.code(), text)
}

/// summary.json says interrupted and covers whole blocks, samples.csv exactly those samples.
fn assert_kept_whole_blocks(out: &Path) {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json written");
    let summary: serde_json::Value = serde_json::from_str(&text).expect("summary.json is JSON");
    assert_eq!(summary["interrupted"], true, "marked interrupted");
    let done = summary["samples_done"].as_u64().expect("samples_done");
    assert!(
        done > 0 && done.is_multiple_of(65_536) && done < 20_000_000,
        "whole blocks, fewer than asked: {done}"
    );
    let csv = std::fs::read_to_string(out.join("samples.csv")).expect("samples.csv");
    assert_eq!(
        csv.lines().count() as u64,
        done + 1,
        "samples.csv holds a header and exactly the samples the summary covers"
    );
    assert!(csv.ends_with('\n'), "the last row is whole");
}

#[test]
fn sigterm_and_sighup_stop_after_the_block_and_keep_it() {
    for (signal, code) in [("TERM", 143), ("HUP", 129)] {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = dir.path().join("out");
        let (status, err) = interrupt(long_run(&out, None), &[signal]);
        assert_eq!(status, Some(code), "SIG{signal}: exit 128 + signal; {err}");
        assert!(
            err.contains("interrupt: stopping after the current block"),
            "SIG{signal}: the run says so: {err}"
        );
        assert!(
            err.contains("note: samples.csv will be about 7."),
            "SIG{signal}: 2e7 rows of about 350 bytes announced: {err}"
        );
        assert_kept_whole_blocks(&out);
    }
}

#[test]
fn a_run_under_nohup_outlives_sighup() {
    // SIGHUP is ignored by nohup and must stay so; the SIGTERM after it is what stops the run.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    let (status, err) = interrupt(long_run(&out, Some("nohup")), &["HUP", "TERM"]);
    assert_eq!(status, Some(143), "stopped by SIGTERM, not SIGHUP; {err}");
    assert_kept_whole_blocks(&out);
}
