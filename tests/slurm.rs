//! `dispersion slurm` on a real Slurm: a single-node cluster started for the test
//! (tests/slurm/cluster.sh) runs a 4-shard study as a job array whose merge job must give the
//! bytes of one run; then again with one array task cancelled mid-run and requeued, which
//! resumes its checkpoint. Skipped with a message where Slurm is not installed, required in CI
//! (`DISPERSION_SLURM_TESTS=require`).

mod common;

use common::summary_without_time;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_dispersion");
const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/slurm/cluster.sh");

#[test]
fn the_job_array_script_has_one_resuming_task_per_shard_and_a_dependent_merge() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("job");
    let o = Command::new(BIN)
        .args([
            "slurm",
            "--shards",
            "8",
            "--out",
            out.to_str().expect("utf8"),
        ])
        .args([
            "--partition",
            "gpu",
            "--time",
            "02:00:00",
            "--gpus-per-task",
            "1",
        ])
        .args(["--cpus-per-task", "4", "--sbatch=--qos=long"])
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let array = std::fs::read_to_string(out.join("array.sh")).expect("array.sh");
    for line in [
        "#SBATCH --array=0-7",
        "#SBATCH --requeue",
        "#SBATCH --partition=gpu",
        "#SBATCH --time=02:00:00",
        "#SBATCH --gpus-per-task=1",
        "#SBATCH --cpus-per-task=4",
        "#SBATCH --qos=long",
        "--shard \"${SLURM_ARRAY_TASK_ID}/8\"",
        "--resume",
        "--threads \"${SLURM_CPUS_PER_TASK}\"",
    ] {
        assert!(array.contains(line), "array.sh has {line}:\n{array}");
    }
    let name = array
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --job-name="))
        .expect("a job name");
    assert!(
        name.starts_with("dispersion-Dual-spin-bearing") && !name.contains(' ') && name.len() <= 40,
        "the study's name as a job name, without spaces: {name}"
    );
    let merge = std::fs::read_to_string(out.join("merge.sh")).expect("merge.sh");
    assert!(
        merge.contains(" merge ") && merge.contains("shard-7") && merge.contains("merged"),
        "merge.sh merges the shards:\n{merge}"
    );
    let submit = std::fs::read_to_string(out.join("submit.sh")).expect("submit.sh");
    assert!(
        submit.contains("--dependency=afterok:"),
        "the merge waits for the array:\n{submit}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("sbatch --parsable"),
        "prints the sbatch line: {stdout}"
    );
    let o = Command::new(BIN)
        .args([
            "slurm",
            "--shards",
            "0",
            "--out",
            out.to_str().expect("utf8"),
        ])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2), "no shards: bad input");
}

/// A running single-node cluster, stopped when dropped.
struct Cluster {
    dir: PathBuf,
    conf: String,
}

impl Cluster {
    fn start(dir: &Path) -> Self {
        let o = Command::new("bash")
            .args([SCRIPT, "start", dir.to_str().expect("utf8")])
            .output()
            .expect("cluster.sh");
        assert!(
            o.status.success(),
            "the cluster starts: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        let conf = stdout
            .lines()
            .find_map(|l| l.strip_prefix("export SLURM_CONF="))
            .expect("SLURM_CONF")
            .trim_matches('\'')
            .to_string();
        Self {
            dir: dir.to_path_buf(),
            conf,
        }
    }

    /// A Slurm client command's standard output (it must succeed).
    fn client(&self, args: &[&str]) -> String {
        let o = Command::new(args[0])
            .args(&args[1..])
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap_or_else(|e| panic!("{}: {e}", args[0]));
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    /// The state of a job (or array task), `""` once Slurm has forgotten it.
    fn state(&self, job: &str) -> String {
        self.client(&["squeue", "-h", "-t", "all", "-j", job, "-o", "%T %r"])
            .trim()
            .to_string()
    }

    /// Wait until no job of `jobs` is queued or running.
    fn wait_idle(&self, jobs: &str, limit: Duration) {
        let t = Instant::now();
        while !self
            .client(&["squeue", "-h", "-j", jobs, "-o", "%i"])
            .trim()
            .is_empty()
        {
            assert!(
                t.elapsed() < limit,
                "jobs {jobs} still queued after {limit:?}: {}",
                self.client(&["squeue", "-h", "-t", "all", "-j", jobs, "-o", "%i %T %r"])
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .args([SCRIPT, "stop", self.dir.to_str().unwrap_or("")])
            .status();
    }
}

/// Write the job array of the study into `job` and submit it; (array job, merge job).
fn submit(cluster: &Cluster, study: &Path, job: &Path) -> (String, String) {
    let o = Command::new(BIN)
        .args(["slurm", study.to_str().expect("utf8"), "--shards", "4"])
        .args(["--out", job.to_str().expect("utf8"), "--cpus-per-task", "1"])
        .args(["--checkpoint-every", "0", "--backend", "cpu", "--submit"])
        .env("SLURM_CONF", &cluster.conf)
        .output()
        .expect("dispersion slurm");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "submitted: {stdout} {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let words: Vec<&str> = stdout.split_whitespace().collect();
    let after = |w: &str| {
        words
            .iter()
            .position(|x| *x == w)
            .and_then(|i| words.get(i + 2))
            .map(|s| s.trim_end_matches(',').to_string())
            .unwrap_or_else(|| panic!("'{w} job N' in: {stdout}"))
    };
    (after("array"), after("merge"))
}

fn assert_merged_is_single(job: &Path, single: &Path, what: &str) {
    let merged = job.join("merged");
    assert_eq!(
        summary_without_time(&merged),
        summary_without_time(single),
        "{what}: summary.json"
    );
    let (a, b) = (
        std::fs::read(merged.join("samples.csv")).expect("merged samples.csv"),
        std::fs::read(single.join("samples.csv")).expect("single samples.csv"),
    );
    assert!(a == b, "{what}: samples.csv differs");
}

#[test]
fn a_job_array_merges_to_one_run_even_with_a_task_cancelled_and_requeued() {
    let have = Command::new("bash")
        .args(["-c", "command -v sbatch slurmctld slurmd munged || ls /usr/sbin/slurmctld /usr/sbin/slurmd /usr/sbin/munged"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var("DISPERSION_SLURM_TESTS").as_deref() != Ok("require"),
            "DISPERSION_SLURM_TESTS=require but Slurm (slurmctld, slurmd, munge) is not installed"
        );
        eprintln!("skipped: Slurm is not installed (Debian: slurmctld slurmd slurm-client munge)");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let work = dir.path().to_path_buf();
    let study = work.join("sim.toml");
    std::fs::write(
        &study,
        common::shipped_study("dualspin_sim").replace("samples = 10000", "samples = 8192")
            + "\n[outputs]\nsamples_csv = true\n",
    )
    .expect("study");
    // The one run the merged jobs must equal (one thread, as the tasks run).
    let single = work.join("single");
    let o = Command::new(BIN)
        .args([
            "run",
            study.to_str().expect("utf8"),
            "--backend",
            "cpu",
            "--threads",
            "1",
        ])
        .args(["--out", single.to_str().expect("utf8")])
        .output()
        .expect("single run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    std::fs::create_dir(work.join("cluster")).expect("the cluster's folder");
    let cluster = Cluster::start(&work.join("cluster"));
    let limit = Duration::from_secs(120);
    let plain = work.join("plain");
    let (array, merge) = submit(&cluster, &study, &plain);
    cluster.wait_idle(&format!("{array},{merge}"), limit);
    assert!(
        cluster.state(&merge).starts_with("COMPLETED"),
        "merge job: {}",
        cluster.state(&merge)
    );
    assert_merged_is_single(&plain, &single, "4 array tasks");

    // Task 1 cancelled after its first checkpoint, then requeued: it resumes.
    let requeued = work.join("requeued");
    let (array, merge) = submit(&cluster, &study, &requeued);
    let task = format!("{array}_1");
    let t = Instant::now();
    while !requeued.join("shard-1/state.bin").exists() {
        assert!(
            t.elapsed() < limit,
            "task 1 never checkpointed: {}",
            cluster.state(&task)
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    cluster.client(&["scancel", &task]);
    let t = Instant::now();
    while cluster.state(&task).starts_with("RUNNING")
        || cluster.state(&task).starts_with("COMPLETING")
    {
        assert!(t.elapsed() < limit, "task 1 still running after scancel");
        std::thread::sleep(Duration::from_millis(200));
    }
    cluster.client(&["scontrol", "requeue", &task]);
    cluster.wait_idle(&array, limit);
    let log = std::fs::read_to_string(requeued.join("logs/shard-1.log")).expect("task 1's log");
    assert!(
        log.contains("resuming"),
        "the requeued task resumed its checkpoint:\n{log}"
    );
    // A cancelled task fails `afterok` for good (DependencyNeverSatisfied) even once requeued
    // and done: the README's recipe releases the merge job.
    let t = Instant::now();
    loop {
        let state = cluster.state(&merge);
        if state.contains("DependencyNeverSatisfied") {
            cluster.client(&[
                "scontrol",
                "update",
                &format!("JobId={merge}"),
                "Dependency=",
            ]);
            break;
        }
        if !state.starts_with("PENDING") {
            break;
        }
        assert!(t.elapsed() < limit, "merge job still waiting: {state}");
        std::thread::sleep(Duration::from_millis(500));
    }
    cluster.wait_idle(&merge, limit);
    assert!(
        cluster.state(&merge).starts_with("COMPLETED"),
        "merge job: {}",
        cluster.state(&merge)
    );
    assert_merged_is_single(&requeued, &single, "a task cancelled and requeued");
}
