//! `dispersion run`: load a study, run it with a progress display, write the outputs.

use crate::cli::{ResumeArgs, RunArgs, parse_count};
use crate::error::{InputError, InputProblem};
use crate::report::samples_csv::{CsvSink, SampleSink, SyncWrite};
use crate::run::method::{MethodRequest, MethodState};
use crate::run::{Plan, RunRequest, RunSpec, new_state, run, spec_of};
use crate::store::manifest::{Identity, MANIFEST_FILE, Manifest, Phase};
use crate::store::output::PendingOutput;
use crate::store::{METHOD_STATE_FILE, Mode, RunStore};
use crate::study::{DEFAULT_STUDY, Method, Overrides, Study, parse};
use anyhow::Context;
use std::io::{IsTerminal, Write};
use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Run a study into its run folder; returns the process exit code (0, or 128 + the signal
/// number after an interrupt: 130 SIGINT, 143 SIGTERM, 129 SIGHUP).
pub fn run_command(args: &RunArgs) -> anyhow::Result<i32> {
    let (study, spec) = checked_study(args)?;
    if study.method().method != Method::Mc {
        return run_method(args, &study, &spec);
    }
    let done = execute_checked(args, study, spec)?;
    let mut stdout = std::io::stdout().lock();
    write!(stdout, "{}", done.summary.human())?;
    writeln!(stdout, "  outputs in {}", args.out.display())?;
    Ok(done.exit_code)
}

/// A finished `dispersion run`.
pub struct Executed {
    pub summary: crate::report::summary::Summary,
    /// 0, or 128 + the signal number that interrupted it.
    pub exit_code: i32,
    /// Seconds the run spent in the run store's work ([`RunStore::busy`]).
    pub store_seconds: f64,
}

/// Everything `dispersion run` does but print the summary.
pub fn execute(args: &RunArgs) -> anyhow::Result<Executed> {
    let (study, spec) = checked_study(args)?;
    execute_checked(args, study, spec)
}

/// [`execute`] of a checked study.
fn execute_checked(args: &RunArgs, study: Study, spec: RunSpec) -> anyhow::Result<Executed> {
    let clock = crate::report::summary::RunClock::start();
    // Every check first (`checked_study`): a bad study leaves the output folder (and an
    // earlier run's outputs in it) as it was.
    let plan = Plan::of(&study, &spec);
    let (blocks, shard) = run_blocks(args, &plan)?;
    let every = checkpoint_interval(args.checkpoint_every)?;
    let mode = mode_of(args);
    let manifest = Manifest::new(&study, Identity::of(&study, &plan, &blocks), shard);
    let fresh = new_state(&study, &spec, blocks.clone());
    let (mut store, saved, notes) = RunStore::open(&args.out, manifest, mode, fresh)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    let (resume, csv_done) = match saved {
        Some(s) => (Some(s.state), Some(s.csv_bytes)),
        None => (None, None),
    };
    store.write("study.resolved.toml", study.resolved_toml().as_bytes())?;

    let interrupt = super::signals::Interrupt::listen(format!(
        "interrupt: stopping after the current block of up to {} samples; the outputs will \
         cover every block finished, and `--resume` continues",
        plan.block.min(study.samples())
    ))
    .context("installing the signal handlers")?;

    let csv_path = store.dir().join("samples.csv");
    let csv_bytes = Arc::new(AtomicU64::new(0));
    let mut csv = if study.samples_csv() {
        let inner = match csv_done {
            Some(len) => PendingOutput::resume(&csv_path, len)?,
            None => PendingOutput::create(Some(&csv_path))?.kept(),
        };
        let counted = Counted {
            inner,
            bytes: csv_bytes.clone(),
        };
        Some(match csv_done {
            Some(len) => CsvSink::continuing(counted, &spec.columns, len),
            None => CsvSink::new(counted, &spec.columns)?,
        })
    } else {
        None
    };
    let range = plan.samples_of(&blocks);
    let bar = progress_bar(range.end - range.start);
    let say = |text: &str| match &bar {
        Some(b) => b.suspend(|| eprintln!("{text}")),
        None => eprintln!("{text}"),
    };
    let mut size_unchecked = study.samples_csv() && csv_done.is_none();
    let mut log = LogProgress::new();
    let mut progress = |done: u64, total: u64| {
        if std::mem::take(&mut size_unchecked)
            && let Some(note) =
                big_csv_note(csv_bytes.load(Ordering::Relaxed), done, study.samples())
        {
            say(&note);
        }
        match &bar {
            Some(b) => b.set_position(done),
            None => {
                if let Some(line) = log.update(done, total, Instant::now()) {
                    say(&line);
                }
            }
        }
    };
    let request = |checkpoint| RunRequest {
        choice: study.backend(),
        threads: args.threads,
        adapter: args.adapter.clone(),
        blocks: blocks.clone(),
        resume,
        sink: csv.as_mut().map(|c| c as &mut dyn SampleSink),
        checkpoint: Some(checkpoint),
        stop: interrupt.flag(),
        progress: Some(&mut progress),
    };
    let outcome = run(&study, &spec, request(&mut store.checkpoints(every)));
    let mut outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            // The last checkpoint stays, for `--resume`; best effort: the error is what matters.
            let done = store.manifest().checkpoint_samples;
            let _ = store.mark_at(Phase::Failed, done, None);
            return Err(e.into());
        }
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    // The last checkpoint, then the outputs it matches: a kill between any two steps resumes
    // to the same files.
    let csv_len = match csv.as_mut() {
        Some(c) => c.flush()?,
        None => 0,
    };
    store.save(&outcome.state, &outcome.backend, csv_len, false)?;
    if let Some(c) = csv {
        let counted = c
            .into_inner()
            .with_context(|| format!("writing '{}'", csv_path.display()))?;
        counted.inner.commit()?;
    }
    if let Some(note) = &outcome.backend_note {
        eprintln!("note: {note}");
    }
    if let Some(t) = &outcome.transfers {
        eprintln!("gpu: {}", t.describe(outcome.summary.samples_done));
    }
    outcome.summary.run = Some(clock.record());
    store.write("summary.json", outcome.summary.to_json().as_bytes())?;
    let phase = if outcome.interrupted {
        Phase::Interrupted
    } else {
        Phase::Complete
    };
    if !args.no_report {
        super::report::write_report(
            &store.dir().join("report.html"),
            &super::report::Content {
                summary: &outcome.summary,
                study: &study,
                study_toml: &study.resolved_toml(),
                dir: store.dir(),
                spec: &spec,
                state: &outcome.state,
                phase: phase.name(),
            },
        )?;
    }
    store.mark(phase, &outcome.state)?;
    Ok(Executed {
        store_seconds: store.busy().as_secs_f64(),
        exit_code: if outcome.interrupted {
            interrupt.exit_code()
        } else {
            0
        },
        summary: outcome.summary,
    })
}

/// `dispersion resume DIR`: `run --resume` of the folder's own study and range.
pub fn resume_command(args: &ResumeArgs) -> anyhow::Result<i32> {
    let text = std::fs::read_to_string(args.dir.join(MANIFEST_FILE)).ok();
    let Some(m) = text.as_deref().and_then(Manifest::parse) else {
        return Err(InputError::one(
            "command line",
            InputProblem::new(
                "DIR",
                args.dir.display(),
                format!("must be a run folder (with a readable {MANIFEST_FILE})"),
            ),
        )
        .into());
    };
    let id = &m.identity;
    let whole = id.blocks == [0, id.plan().blocks()];
    let mut run = RunArgs::defaults();
    run.study = Some(args.dir.join("study.resolved.toml"));
    run.out = args.dir.clone();
    run.backend = args.backend;
    run.threads = args.threads;
    run.checkpoint_every = args.checkpoint_every;
    run.adapter = args.adapter.clone();
    run.resume = true;
    run.shard = m.shard.clone();
    run.range = (!whole && m.shard.is_none()).then(|| format!("{}..{}", id.range[0], id.range[1]));
    run_command(&run)
}

/// The blocks `--shard` or `--range` asks for (the whole study without either), and the shard
/// as `K/N`.
fn run_blocks(args: &RunArgs, plan: &Plan) -> Result<(Range<u64>, Option<String>), InputError> {
    let bad = |field: &str, value: &str, allowed: String| {
        InputError::one("command line", InputProblem::new(field, value, allowed))
    };
    let blocks = plan.blocks();
    if let Some(text) = &args.shard {
        let parsed = text.split_once('/').and_then(|(k, n)| {
            Some((k.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?))
        });
        return match parsed {
            Some((k, n)) if n >= 1 && k < n && n <= blocks => {
                Ok((plan.shard(k, n), Some(format!("{k}/{n}"))))
            }
            _ => Err(bad(
                "--shard",
                text,
                format!(
                    "must be K/N with 1 <= N <= {blocks} (the study's blocks of {} samples) \
                     and 0 <= K < N",
                    plan.block
                ),
            )),
        };
    }
    if let Some(text) = &args.range {
        let total = plan.sample_at(blocks);
        let parsed = text.split_once("..").and_then(|(a, b)| {
            let (a, b) = (parse_count(a.trim()).ok()?, parse_count(b.trim()).ok()?);
            Some((plan.block_starting_at(a)?, plan.block_starting_at(b)?))
        });
        return match parsed {
            Some((a, b)) if a < b => Ok((a..b, None)),
            _ => Err(bad(
                "--range",
                text,
                format!(
                    "must be START..END with 0 <= START < END <= {total}, both on block \
                     boundaries: r * {} + i with i a multiple of {} (or the end of a replicate)",
                    plan.samples, plan.block
                ),
            )),
        };
    }
    Ok((0..blocks, None))
}

/// `--checkpoint-every` as a duration.
pub(super) fn checkpoint_interval(seconds: f64) -> Result<Duration, InputError> {
    if seconds.is_finite() && seconds >= 0.0 && seconds <= 1e9 {
        Ok(Duration::from_secs_f64(seconds))
    } else {
        Err(InputError::one(
            "command line",
            InputProblem::new(
                "--checkpoint-every",
                seconds,
                "must be a number of seconds in 0..=1e9 (0: after every block)",
            ),
        ))
    }
}

/// The study of `args` with the command line's overrides, and its run spec: every input check
/// of a run, and nothing written.
/// A study whose method is not plain Monte Carlo: the same run folder (locked, named by
/// run.json, never mixed with another run's files), the method's summary.json. Importance
/// sampling saves its sums every `--checkpoint-every` seconds and `--resume` continues them;
/// the other methods, shorter, run again from the start on `--resume`, to the same bits.
fn run_method(args: &RunArgs, study: &Study, spec: &RunSpec) -> anyhow::Result<i32> {
    let plan = Plan::of(study, spec);
    let shardable = matches!(study.method().method, Method::Importance { .. });
    if !shardable && let Some(s) = args.shard.clone().or(args.range.clone()) {
        return Err(InputError::one(
            "command line",
            InputProblem::new(
                if args.shard.is_some() {
                    "--shard"
                } else {
                    "--range"
                },
                s,
                format!(
                    "method = \"{}\" runs whole: shards are for method = \"mc\" and \"importance\"",
                    study.method().method.name()
                ),
            ),
        )
        .into());
    }
    let (blocks, shard) = run_blocks(args, &plan)?;
    let mode = mode_of(args);
    let every = checkpoint_interval(args.checkpoint_every)?;
    let manifest = Manifest::new(study, Identity::of(study, &plan, &blocks), shard);
    let state = new_state(study, spec, blocks.clone());
    let (mut store, _, notes) = RunStore::open(
        &args.out,
        manifest,
        mode,
        new_state(study, spec, blocks.clone()),
    )?;
    for n in notes {
        eprintln!("note: {n}");
    }
    // The store kept the checkpoint only for a resumed run of this very study.
    let saved: Option<MethodState> = std::fs::read_to_string(args.out.join(METHOD_STATE_FILE))
        .ok()
        .filter(|_| args.resume)
        .and_then(|t| serde_json::from_str(&t).ok());
    store.write("study.resolved.toml", study.resolved_toml().as_bytes())?;
    if let Some(s) = &saved {
        eprintln!(
            "note: resuming '{}' at sample {} of {}",
            args.out.display(),
            s.next,
            study.samples()
        );
    }
    let mut last = Instant::now();
    let mut checkpoint = |s: &MethodState| -> anyhow::Result<()> {
        if last.elapsed() >= every {
            store.write(METHOD_STATE_FILE, serde_json::to_string(s)?.as_bytes())?;
            last = Instant::now();
        }
        Ok(())
    };
    let mut request = MethodRequest {
        choice: study.backend(),
        threads: args.threads,
        adapter: args.adapter.as_deref(),
        batches: blocks.clone(),
        resume: saved,
        checkpoint: &mut checkpoint,
    };
    let result = crate::run::method::run_method(study, spec, &mut request);
    let (summary, note) = match result {
        Ok(done) => done,
        Err(e) => {
            let _ = store.mark(Phase::Failed, &state);
            return Err(e);
        }
    };
    if let Some(note) = note {
        eprintln!("note: {note}");
    }
    store.write("summary.json", summary.to_json().as_bytes())?;
    if !args.no_report {
        let html = args.out.join("report.html");
        super::report::write_method_report(&html, &summary, &study.resolved_toml())?;
    }
    let range = plan.samples_of(&blocks);
    store.mark_at(Phase::Complete, range.end - range.start, None)?;
    // The summary holds everything the checkpoint did.
    match std::fs::remove_file(args.out.join(METHOD_STATE_FILE)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            anyhow::bail!(
                "removing '{}': {e}",
                args.out.join(METHOD_STATE_FILE).display()
            )
        }
        _ => {}
    }
    let mut stdout = std::io::stdout().lock();
    write!(stdout, "{}", summary.human())?;
    writeln!(stdout, "  outputs in {}", args.out.display())?;
    Ok(0)
}

/// What `--resume` and `--force` ask of the run folder.
fn mode_of(args: &RunArgs) -> Mode {
    match (args.resume, args.force) {
        (true, _) => Mode::Resume,
        (_, true) => Mode::Force,
        _ => Mode::Fresh,
    }
}

fn checked_study(args: &RunArgs) -> anyhow::Result<(Study, RunSpec)> {
    let (text, source) = match &args.study {
        Some(p) => (super::read_input(p)?, p.display().to_string()),
        None => (
            DEFAULT_STUDY.to_string(),
            "embedded default study".to_string(),
        ),
    };
    let ov = Overrides {
        samples: args.samples,
        seed: args.seed,
        backend: args.backend,
        samples_csv: args.samples_csv,
    };
    if args.threads == Some(0) {
        return Err(InputError::one(
            "command line",
            InputProblem::new("--threads", 0, "must be at least 1"),
        )
        .into());
    }
    let study = parse(&text, &source, &ov)?;
    let spec = spec_of(&study)?;
    Ok((study, spec))
}

/// A samples.csv above this size is announced, with how to turn it off, before it is written:
/// a full run of a big study can fill a disk.
const BIG_CSV_BYTES: f64 = 1e9;

/// The note for a samples.csv that will exceed [`BIG_CSV_BYTES`], estimated from the bytes a
/// row of the `done` rows written so far (the first block).
fn big_csv_note(bytes: u64, done: u64, total: u64) -> Option<String> {
    let per_row = bytes as f64 / done as f64;
    let estimate = per_row * total as f64;
    (estimate > BIG_CSV_BYTES).then(|| {
        format!(
            "note: samples.csv will be about {:.1} GB ({total} rows at the {per_row:.0} bytes a \
             row of the first {done}); `--samples-csv false` or `[outputs] samples_csv = false` \
             turns it off",
            estimate / 1e9
        )
    })
}

/// The bytes written to samples.csv so far, for its size estimate.
struct Counted<W> {
    inner: W,
    bytes: Arc<AtomicU64>,
}

impl<W: SyncWrite> SyncWrite for Counted<W> {
    fn sync(&mut self) -> std::io::Result<()> {
        self.inner.sync()
    }
}

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.bytes.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Time between two progress lines in a log (stderr not a terminal): often enough to see a
/// long run move, rarely enough to keep its log short.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

/// Progress lines for a log: one after the first block, then at most one every
/// [`LOG_INTERVAL`], and one at the end.
struct LogProgress {
    start: Instant,
    last: Option<Instant>,
}

impl LogProgress {
    fn new() -> Self {
        Self {
            start: Instant::now(),
            last: None,
        }
    }

    /// The line to print at `now`, when one is due.
    fn update(&mut self, done: u64, total: u64, now: Instant) -> Option<String> {
        let due = done == total || self.last.is_none_or(|t| now - t >= LOG_INTERVAL);
        if !due {
            return None;
        }
        self.last = Some(now);
        Some(progress_line(done, total, now - self.start))
    }
}

/// `progress: 131072 / 20000000 samples (0.7%), 1.3e6 samples/s, eta 15 s` (at the end,
/// `done in` the elapsed time instead of the ETA).
fn progress_line(done: u64, total: u64, elapsed: Duration) -> String {
    let secs = elapsed.as_secs_f64().max(1e-3);
    let rate = done as f64 / secs;
    let when = if done >= total {
        format!("done in {}", duration(secs))
    } else {
        format!("eta {}", duration((total - done) as f64 / rate))
    };
    format!(
        "progress: {done} / {total} samples ({:.1}%), {rate:.1e} samples/s, {when}",
        100.0 * done as f64 / total as f64
    )
}

/// `42 s`, `3 min 07 s`, `2 h 05 min`.
fn duration(secs: f64) -> String {
    let s = secs.round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s / 60 % 60),
    }
}

fn progress_bar(total: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(total);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} samples ({per_sec}, eta {eta}) {msg}",
    ) {
        b.set_style(style);
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_lines_come_after_the_first_block_then_every_interval() {
        let t0 = Instant::now();
        let mut log = LogProgress {
            start: t0,
            last: None,
        };
        let at = |s: u64| t0 + Duration::from_secs(s);
        let line = log.update(65_536, 655_360, at(2)).expect("the first block");
        assert_eq!(
            line, "progress: 65536 / 655360 samples (10.0%), 3.3e4 samples/s, eta 18 s",
            "samples done, percent, rate and ETA"
        );
        assert_eq!(
            log.update(131_072, 655_360, at(11)),
            None,
            "9 s later: not yet"
        );
        assert!(log.update(196_608, 655_360, at(12)).is_some(), "10 s later");
        assert_eq!(
            log.update(655_360, 655_360, at(13)).as_deref(),
            Some("progress: 655360 / 655360 samples (100.0%), 5.0e4 samples/s, done in 13 s"),
            "the last line, however soon"
        );
        assert_eq!(duration(187.4), "3 min 07 s", "minutes");
        assert_eq!(duration(7500.0), "2 h 05 min", "hours");
    }

    #[test]
    fn big_samples_csv_is_announced() {
        // The default study's rows are about 350 bytes.
        let note = big_csv_note(65_536 * 350, 65_536, 10_000_000).expect("3.5 GB");
        assert!(
            note.contains("about 3.5 GB") && note.contains("--samples-csv false"),
            "size and how to turn it off: {note}"
        );
        assert_eq!(
            big_csv_note(65_536 * 350, 65_536, 1_000_000),
            None,
            "350 MB"
        );
    }
}
