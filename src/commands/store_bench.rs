//! The bench's run-store table: what the run store (lock, run.json, values.bin, checkpoints,
//! the last state and the outputs) adds to a run of the default study, as the ratio of
//! `dispersion run` to the bare pipeline of the same samples on the same backend, and as the
//! time the run itself spent in the store's work (measured inside the run, so free of the
//! run-to-run noise of a short run); and the time `dispersion report` takes to build that
//! run's report.

use crate::cli::RunArgs;
use crate::engine::BackendChoice;
use crate::run::{RunRequest, run, spec_of};
use crate::study::{DEFAULT_STUDY, Overrides, parse};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The table for `samples` samples on `choice` (`threads`), best of `repeat`.
pub fn store_table(
    samples: u64,
    choice: BackendChoice,
    threads: Option<usize>,
    repeat: u32,
) -> anyhow::Result<String> {
    let ov = Overrides {
        samples: Some(samples),
        seed: None,
        backend: Some(choice),
        samples_csv: Some(false),
    };
    let study = parse(DEFAULT_STUDY, "bench study", &ov)?;
    let spec = spec_of(&study)?;
    let stop = AtomicBool::new(false);
    let bare = || -> anyhow::Result<f64> {
        let t = Instant::now();
        run(
            &study,
            &spec,
            RunRequest {
                threads,
                ..RunRequest::whole(&study, &spec, choice, &stop)
            },
        )?;
        Ok(t.elapsed().as_secs_f64())
    };
    let dir = tempfile_dir()?;
    // (seconds of the run, of which in the run store)
    let stored = |every: f64| -> anyhow::Result<(f64, f64)> {
        let mut args = RunArgs::defaults();
        args.out = dir.clone();
        args.samples = Some(samples);
        args.backend = Some(choice);
        args.threads = threads;
        args.samples_csv = Some(false);
        args.force = true;
        args.checkpoint_every = every;
        args.no_report = true; // timed apart
        // The last run's files are cleared untimed: a run into a new folder has none.
        let _ = std::fs::remove_dir_all(&dir);
        let t = Instant::now();
        let done = super::run::execute(&args)?;
        Ok((t.elapsed().as_secs_f64(), done.store_seconds))
    };
    let report = || -> anyhow::Result<f64> {
        let t = Instant::now();
        super::report::rebuild(&dir, &dir.join("report.html"))?;
        Ok(t.elapsed().as_secs_f64())
    };
    bare()?; // warm-up: pipelines, page faults
    let (mut b, mut r) = (f64::INFINITY, f64::INFINITY);
    let (mut s, mut e) = ((f64::INFINITY, 0.0), (f64::INFINITY, 0.0));
    let best = |a: (f64, f64), b: (f64, f64)| if b.0 < a.0 { b } else { a };
    for _ in 0..repeat.max(1) {
        b = b.min(bare()?);
        s = best(s, stored(30.0)?);
        e = best(e, stored(0.0)?);
        r = r.min(report()?);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let row = |what: &str, (secs, store): (f64, f64)| {
        format!(
            "| {what} | {secs:.3} | {:.3} | {:+.1}% | {store:.4} | {:.2}% |",
            secs / b,
            100.0 * (secs / b - 1.0),
            100.0 * store / secs
        )
    };
    Ok([
        format!(
            "run store, default study, {samples} samples, backend {choice:?}, best of {repeat}:"
        ),
        "| run | seconds | of the bare pipeline | cost | seconds in the run store | of the run |"
            .into(),
        "|---|---|---|---|---|---|".into(),
        format!("| bare pipeline (no run store) | {b:.3} | 1.000 | - | - | - |"),
        row("`dispersion run`, checkpoint every 30 s (default)", s),
        row("`dispersion run`, checkpoint after every block", e),
        format!(
            "| `dispersion report` of that run (from its {} kept values a column) | {r:.3} | - | - | - | - |",
            crate::run::QUANTILE_CAP.min(samples as usize)
        ),
    ]
    .join("\n"))
}

/// A new empty folder under the system's temporary folder.
fn tempfile_dir() -> anyhow::Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("dispersion-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}
