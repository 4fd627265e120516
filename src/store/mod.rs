//! The run store: an output folder that holds one run, whole. A lock keeps a second process
//! out; run.json (`manifest.rs`) says which run the folder holds and how far it got; state.bin
//! and values.bin (`checkpoint.rs`) hold everything computed at the last checkpoint; every file appears
//! only whole (`output.rs`). A run of another study is refused unless forced, which clears the
//! old run's files first, so files of two runs never sit side by side. Shards merge in
//! `merge.rs`.

pub mod checkpoint;
pub mod lock;
pub mod manifest;
pub mod merge;
pub mod output;

use crate::error::{InputError, InputProblem};
use crate::report::samples_csv::SampleSink;
use crate::report::summary::StopReason;
use crate::run::{BackendInfo, Checkpoint, RunState};
use checkpoint::{STATE_FILE, Saved, VALUES_FILE, ValuesFile};
use lock::{FolderLock, LockError};
use manifest::{MANIFEST_FILE, Manifest, Phase};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The files of a run, which `--force` clears (with their temporary names), run.json first:
/// every other file is written after it; other files in the folder are left alone.
pub const RUN_FILES: [&str; 9] = [
    MANIFEST_FILE,
    STATE_FILE,
    VALUES_FILE,
    METHOD_STATE_FILE,
    "summary.json",
    "samples.csv",
    "study.resolved.toml",
    "report.html",
    "report.md",
];

/// The checkpoint of a method run (importance sampling): its sums and the next sample.
pub const METHOD_STATE_FILE: &str = "method_state.json";

/// The folder of report.md's figures, beside it; cleared with the run files.
pub const FIGURES_DIR: &str = "report_figures";

/// What to do with a folder that already holds a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Start the run; a folder holding a finished run of the same study is cleared, anything
    /// else is refused.
    Fresh,
    /// Continue the folder's run of the same study from its last checkpoint (or start it).
    Resume,
    /// Clear whatever run the folder holds, then start.
    Force,
}

/// An open run folder, locked.
pub struct RunStore {
    dir: PathBuf,
    manifest: Manifest,
    values: ValuesFile,
    _lock: FolderLock,
    /// Time the run has spent in the store's work so far (what checkpointing costs it).
    busy: std::cell::Cell<Duration>,
}

impl RunStore {
    /// Open `dir` for the run `manifest` describes, in `mode`; `fresh` is the run's new state,
    /// into which a resumed one is read. Returns the store, the saved state to continue from,
    /// and notes for the user. Refusals are bad input (exit code 2) naming the folder.
    pub fn open(
        dir: &Path,
        mut manifest: Manifest,
        mode: Mode,
        fresh: RunState,
    ) -> anyhow::Result<(Self, Option<Saved>, Vec<String>)> {
        let started = Instant::now();
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("creating output folder '{}': {e}", dir.display()))?;
        let refuse = |allowed: String| {
            InputError::one(
                "output folder",
                InputProblem::new("--out", dir.display(), allowed),
            )
        };
        let (lock, stale) = match FolderLock::take(dir) {
            Ok(l) => l,
            Err(LockError::Held(who)) => {
                return Err(refuse(format!(
                    "is in use by another run ({who}); wait for it to end or choose another folder"
                ))
                .into());
            }
            Err(LockError::Io(e)) => {
                anyhow::bail!("locking '{}': {e}", dir.display())
            }
        };
        let mut notes = Vec::new();
        if let Some(who) = stale {
            notes.push(format!(
                "took over the lock of '{}' from {who}, which is no longer running",
                dir.display()
            ));
        }
        let old = std::fs::read_to_string(dir.join(MANIFEST_FILE))
            .ok()
            .map(|t| Manifest::parse(&t));
        let leftovers = run_files_in(dir);
        let mine = &manifest.identity;
        let saved = match (mode, old) {
            (Mode::Force, _) => {
                clear(dir)?;
                None
            }
            (_, None) if leftovers.is_empty() => None,
            (_, None | Some(None)) => {
                return Err(refuse(format!(
                    "holds files of another run ({}) without a readable run.json; --force clears them",
                    leftovers.join(", ")
                ))
                .into());
            }
            (_, Some(Some(m))) if !m.identity.same_results(mine) => {
                return Err(refuse(format!(
                    "holds a run of {} ({}), not of this run's {}; --force clears it, or choose \
                     another folder",
                    m.identity.describe(),
                    m.study,
                    mine.describe()
                ))
                .into());
            }
            (Mode::Resume, Some(Some(m))) if m.identity.samples_csv != mine.samples_csv => {
                return Err(refuse(format!(
                    "holds a run with samples_csv = {}; resume it with the same setting",
                    m.identity.samples_csv
                ))
                .into());
            }
            (Mode::Resume, Some(Some(m))) => {
                let bytes = std::fs::read(dir.join(STATE_FILE));
                let values = std::fs::read(dir.join(VALUES_FILE)).unwrap_or_default();
                let saved = match bytes {
                    Ok(b) => Some(checkpoint::decode(&b, &values, fresh).map_err(|why| {
                        anyhow::anyhow!(
                            "'{}' cannot be resumed: {STATE_FILE} {why}; --force starts over",
                            dir.display()
                        )
                    })?),
                    // A method run's checkpoint, which the method reads itself.
                    Err(e)
                        if e.kind() == std::io::ErrorKind::NotFound
                            && dir.join(METHOD_STATE_FILE).exists() =>
                    {
                        None
                    }
                    // Killed before its first checkpoint: nothing to continue.
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                        notes.push(format!(
                            "'{}' has no checkpoint yet: starting its run from the beginning",
                            dir.display()
                        ));
                        clear(dir)?;
                        None
                    }
                    Err(e) => anyhow::bail!("reading '{}': {e}", dir.join(STATE_FILE).display()),
                };
                if let Some(saved) = &saved {
                    notes.push(format!(
                        "resuming '{}' at sample {} of {} ({} when it stopped)",
                        dir.display(),
                        saved.state.samples_done(),
                        m.identity.range[1] - m.identity.range[0],
                        m.phase.name()
                    ));
                }
                saved
            }
            (Mode::Fresh, Some(Some(m))) if m.phase != Phase::Complete => {
                return Err(refuse(format!(
                    "holds an unfinished run of this study ({} of {} samples, {}); --resume \
                     continues it, --force starts over",
                    m.checkpoint_samples,
                    m.identity.range[1] - m.identity.range[0],
                    m.phase.name()
                ))
                .into());
            }
            (Mode::Fresh, Some(Some(_))) => {
                clear(dir)?;
                None
            }
        };
        // run.json before any other file: a folder's files always have their manifest.
        let done = saved.as_ref().map_or(0, |s| s.state.samples_done());
        manifest.checkpoint_samples = done;
        manifest.set(Phase::Running, done, None);
        output::write_atomic(&dir.join(MANIFEST_FILE), manifest.to_json().as_bytes())?;
        let values = match &saved {
            Some(s) => ValuesFile::resume(dir, s.values_bytes),
            None => ValuesFile::create(dir),
        }
        .map_err(|e| anyhow::anyhow!("opening '{}': {e}", dir.join(VALUES_FILE).display()))?;
        let store = Self {
            dir: dir.to_path_buf(),
            manifest,
            values,
            _lock: lock,
            busy: std::cell::Cell::new(started.elapsed()),
        };
        Ok((store, saved, notes))
    }

    /// The manifest as it stands.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Write `name` in the folder, whole.
    pub fn write(&self, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
        let t = Instant::now();
        let r = output::write_atomic(&self.dir.join(name), bytes);
        self.add_busy(t);
        r
    }

    /// The time spent in the store's work since it opened: the lock, run.json, values.bin,
    /// the checkpoints and the files written through it (not the work of values.bin's writer
    /// thread, which overlaps the blocks).
    pub fn busy(&self) -> Duration {
        self.busy.get()
    }

    fn add_busy(&self, since: Instant) {
        self.busy.set(self.busy.get() + since.elapsed());
    }

    /// Record the run's phase in run.json.
    pub fn mark(&mut self, phase: Phase, state: &RunState) -> anyhow::Result<()> {
        self.mark_at(phase, state.samples_done(), state.stopped)
    }

    /// Record the run's phase in run.json, at `samples_done` samples.
    pub fn mark_at(
        &mut self,
        phase: Phase,
        samples_done: u64,
        stopped: Option<StopReason>,
    ) -> anyhow::Result<()> {
        self.manifest.set(phase, samples_done, stopped);
        let text = self.manifest.to_json();
        self.write(MANIFEST_FILE, text.as_bytes())
    }

    /// Save `state`, which samples.csv's first `csv_bytes` bytes match: state.bin, then
    /// run.json. `durable`: values.bin (and the caller's samples.csv) are put on the disk first,
    /// so that the checkpoint survives a crash of the machine as well as of the process; the
    /// last checkpoint of a run leaves that to the system (an fsync of the run's whole values
    /// would cost more than every earlier checkpoint together).
    pub fn save(
        &mut self,
        state: &RunState,
        backend: &BackendInfo,
        csv_bytes: u64,
        durable: bool,
    ) -> std::io::Result<()> {
        let t = Instant::now();
        let values_bytes = self.values.flush(durable)?;
        let bytes = checkpoint::encode(state, (csv_bytes, values_bytes), backend);
        let io = |e: anyhow::Error| std::io::Error::other(format!("{e:#}"));
        let mut out =
            output::PendingOutput::create(Some(&self.dir.join(STATE_FILE))).map_err(io)?;
        out.append(&bytes).map_err(io)?;
        if durable {
            out.commit_durable()
        } else {
            out.commit()
        }
        .map_err(io)?;
        self.add_busy(t);
        self.manifest.checkpoint_samples = state.samples_done();
        let phase = self.manifest.phase;
        self.mark(phase, state).map_err(io)
    }

    /// Write every value `state` kept (a merged run, which has no blocks of its own to append).
    pub fn write_values(&mut self, state: &RunState) -> std::io::Result<()> {
        let t = Instant::now();
        let r = self.values.append_all(state);
        self.add_busy(t);
        r
    }

    /// The checkpoints of a run into this store, at most `every` apart (zero: after every
    /// block).
    pub fn checkpoints(&mut self, every: Duration) -> Checkpoints<'_> {
        Checkpoints {
            store: self,
            every,
            last: Instant::now(),
        }
    }
}

/// [`Checkpoint`] into a [`RunStore`], on a timer.
pub struct Checkpoints<'a> {
    store: &'a mut RunStore,
    every: Duration,
    last: Instant,
}

impl Checkpoint for Checkpoints<'_> {
    fn block_done(&mut self, state: &RunState) -> std::io::Result<()> {
        let t = Instant::now();
        let r = self.store.values.append_last(state);
        self.store.add_busy(t);
        r
    }

    fn due(&mut self) -> bool {
        self.last.elapsed() >= self.every
    }

    fn save(
        &mut self,
        state: &RunState,
        backend: &BackendInfo,
        sink: Option<&mut dyn SampleSink>,
    ) -> std::io::Result<()> {
        let t = Instant::now();
        let csv_bytes = match sink {
            Some(s) => s.sync()?,
            None => 0,
        };
        self.store.add_busy(t);
        self.store.save(state, backend, csv_bytes, true)?;
        self.last = Instant::now();
        Ok(())
    }
}

/// The run files (and their temporary files) in `dir`.
fn run_files_in(dir: &Path) -> Vec<String> {
    RUN_FILES
        .iter()
        .flat_map(|f| {
            let path = dir.join(f);
            [output::PendingOutput::partial_path(&path), path]
        })
        .filter(|p| p.exists())
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect()
}

/// Remove the run files of `dir`, run.json last: a folder with files of a run always names it,
/// so a kill while clearing leaves a run that `--resume` restarts, never unnamed files.
fn clear(dir: &Path) -> anyhow::Result<()> {
    let figures = dir.join(FIGURES_DIR);
    match std::fs::remove_dir_all(&figures) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => anyhow::bail!("removing '{}': {e}", figures.display()),
    }
    for f in RUN_FILES.iter().rev() {
        let path = dir.join(f);
        for p in [output::PendingOutput::partial_path(&path), path] {
            match std::fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => anyhow::bail!("removing '{}': {e}", p.display()),
            }
        }
    }
    Ok(())
}
