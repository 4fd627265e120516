//! Checkpoint and resume: a run killed at any moment (SIGKILL, a checkpoint write included),
//! interrupted, or stopped by a write error continues from its last checkpoint to the very
//! bytes of a run that was never stopped.

mod common;

use common::summary_without_time;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_dispersion");

/// The default study, 6 blocks, samples.csv on, a checkpoint after every block.
const ARGS: [&str; 10] = [
    "--samples",
    "393216",
    "--samples-csv",
    "true",
    "--backend",
    "cpu",
    "--checkpoint-every",
    "0",
    "--threads",
    "2",
];

fn run_args(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.arg("run")
        .args(ARGS)
        .args(["--out", out.to_str().expect("utf8")])
        .args(extra)
        .env_remove("DISPERSION_GPU_TESTS")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn finished(o: Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {:?} {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The uninterrupted run into `out`, and how long it took.
fn reference(out: &Path) -> Duration {
    let t = Instant::now();
    finished(run_args(out, &[]).output().expect("run"), "reference");
    t.elapsed()
}

fn assert_same(resumed: &Path, reference: &Path, what: &str) {
    assert_eq!(
        summary_without_time(resumed),
        summary_without_time(reference),
        "{what}: summary.json"
    );
    let (a, b) = (
        std::fs::read(resumed.join("samples.csv")).expect("resumed samples.csv"),
        std::fs::read(reference.join("samples.csv")).expect("reference samples.csv"),
    );
    assert!(
        a == b,
        "{what}: samples.csv differs ({} and {} bytes)",
        a.len(),
        b.len()
    );
    // The kept values and records, which the report reads.
    assert!(
        std::fs::read(resumed.join("values.bin")).ok()
            == std::fs::read(reference.join("values.bin")).ok(),
        "{what}: values.bin differs"
    );
}

/// A small deterministic generator for the kill times (xorshift64*).
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn killed_at_random_moments_a_resumed_run_gives_the_same_bytes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let whole = dir.path().join("whole");
    let took = reference(&whole);
    let out = dir.path().join("killed");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut kills = 0;
    // Kill at a random moment of what a run takes, then resume, until a run ends by itself:
    // the first kill may come before the first checkpoint, later ones during a write.
    for attempt in 0.. {
        let mut child = run_args(&out, &["--resume"]).spawn().expect("start");
        let wait = took.mul_f64(if attempt < 16 {
            0.15 * rng.unit()
        } else {
            100.0
        });
        let deadline = Instant::now() + wait;
        let status = loop {
            if let Some(s) = child.try_wait().expect("wait") {
                break Some(s);
            }
            if Instant::now() >= deadline {
                break None;
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        match status {
            Some(s) => {
                let o = child.wait_with_output().expect("output");
                assert!(
                    s.success(),
                    "run {attempt}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                break;
            }
            None => {
                child.kill().expect("SIGKILL");
                child.wait().expect("reaped");
                kills += 1;
            }
        }
    }
    assert!(
        kills >= 10,
        "killed {kills} times: too few to mean anything"
    );
    assert_same(&out, &whole, &format!("after {kills} kills"));
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).expect("run.json"))
            .expect("json");
    assert_eq!(m["phase"], "complete", "run.json: {m}");
}

#[test]
fn an_interrupted_run_resumes_with_the_resume_command() {
    let dir = tempfile::tempdir().expect("tempdir");
    let whole = dir.path().join("whole");
    reference(&whole);
    let out = dir.path().join("out");
    let mut child = run_args(&out, &[]).spawn().expect("start");
    // After the first checkpoint (its state file appears), an interrupt.
    let t = Instant::now();
    while !out.join("state.bin").exists() && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(sent.success(), "SIGINT sent");
    let status = child.wait().expect("wait");
    if status.code() == Some(130) {
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
                .expect("json");
        assert_eq!(
            s["interrupted"], true,
            "the interrupted run's summary says so"
        );
    } else {
        assert!(
            status.success(),
            "it ended before the signal came: {status:?}"
        );
    }
    let o = Command::new(BIN)
        .args([
            "resume",
            out.to_str().expect("utf8"),
            "--checkpoint-every",
            "0",
        ])
        .output()
        .expect("resume");
    finished(o, "dispersion resume");
    assert_same(&out, &whole, "interrupted, then resumed");
}

#[test]
fn a_write_error_keeps_the_last_checkpoint_usable() {
    let dir = tempfile::tempdir().expect("tempdir");
    let whole = dir.path().join("whole");
    reference(&whole);
    let out = dir.path().join("full");
    // A file-size limit stands in for a full disk: writes past 50 MB fail (EFBIG) with the
    // signal it would raise ignored, in the third block's rows.
    let mut cmd = vec![BIN.to_string(), "run".into()];
    cmd.extend(ARGS.iter().map(|s| s.to_string()));
    cmd.extend(["--out".into(), out.display().to_string()]);
    let quoted: Vec<String> = cmd.iter().map(|a| format!("'{a}'")).collect();
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 50000; exec {}",
            quoted.join(" ")
        ))
        .env_remove("DISPERSION_GPU_TESTS")
        .output()
        .expect("bash");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "a write error exits 1: {err}");
    assert!(
        err.contains("File too large"),
        "the error says what failed: {err}"
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).expect("run.json"))
            .expect("json");
    assert_eq!(m["phase"], "failed", "run.json: {m}");
    assert!(
        m["checkpoint_samples"].as_u64() >= Some(65_536),
        "a checkpoint before the error: {m}"
    );
    assert!(
        !out.join("summary.json").exists(),
        "no summary of a failed run"
    );
    finished(
        run_args(&out, &["--resume"]).output().expect("resume"),
        "resume",
    );
    assert_same(&out, &whole, "after a write error");
}
