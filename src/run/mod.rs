//! A study run: evaluate the kernel block by block, accumulate the statistics in block order
//! (`scan.rs`) into the run's state (`state.rs`), stream the rows to a sample sink
//! (samples.csv: `report::samples_csv`), and build the summary. An interrupt stops after the
//! current block and keeps everything computed so far (the summary says how many samples it
//! covers); a `[stopping]` rule stops after the first block where its targets hold.
//!
//! The loop is model-independent: each model describes its records by a [`RunSpec`]
//! (`dualspin.rs`, `penetration.rs`).

mod device;
mod dualspin;
mod linear;
pub mod method;
mod penetration;
pub mod records;
mod scan;
pub mod sim;
pub mod state;

pub use crate::model::margin::{Margin, MarginWords};
pub use dualspin::kernel as dualspin_kernel;

use crate::engine::cpu::CpuBackend;
use crate::engine::{AdapterDescription, Backend, BackendChoice};
use crate::error::{GpuError, InputError};
use crate::kernels::{Kernel, TrajectoryKernel};
use crate::report::samples_csv::{SampleColumns, SampleSink};
use crate::report::summary::{
    DesignReport, OutputStats, ProportionReport, ReplicateEstimate, SampleRange, StopReason,
    StopRule, StoppingReport, Summary,
};
use crate::sampling::design::Design;
use crate::sampling::philox::RNG_CONTRACT;
use crate::stats::reduce::STATISTICS_CONTRACT;
use crate::stats::replicates::t_interval;
use crate::stats::summarize as summarize_counts;
use crate::study::{ModelKind, Stopping, Study};
pub use device::Transfers;
use device::{FAULT_ENV, OnDevice, device_reducer};
pub use scan::Source;
pub use state::{Counts, Plan, RunState};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// Samples per statistics block; blocks are merged in index order.
pub const BLOCK_SAMPLES: u64 = 1 << 16;

/// Values kept per output for the quantiles: all of them up to this many, then the quantiles
/// are those of the first `QUANTILE_CAP` valid samples (an unbiased subsample: samples are
/// independent), which the summary says (`quantile_samples`).
pub const QUANTILE_CAP: usize = 1 << 20;

/// What produces a model's records for a range of samples on a backend: a closed-form kernel,
/// or a pipeline of kernels (the simulation).
pub trait Evaluator: Sync {
    /// Words per record; the last word holds the flags.
    fn record_words(&self) -> usize;
    /// The closed-form kernels a GPU must pass the self-test on.
    fn kernels(&self) -> Vec<&dyn Kernel>;
    /// The trajectory kernels a GPU must pass the self-test on.
    fn trajectories(&self) -> Vec<&dyn TrajectoryKernel> {
        Vec::new()
    }
    /// Records of `count` samples from `start` into `out`.
    fn eval(
        &self,
        backend: &mut Backend,
        start: u64,
        count: u64,
        out: &mut [u32],
    ) -> Result<(), GpuError>;
    /// Samples per block (statistics, progress and interrupt granularity).
    fn block_samples(&self) -> u64 {
        BLOCK_SAMPLES
    }
    /// The closed-form kernel whose records this evaluator builds on, if any: on the CPU each
    /// statistics sub-block is then evaluated in columns and scanned by one task, while its
    /// records are still in cache.
    fn closed_form(&self) -> Option<&dyn Kernel> {
        None
    }
    /// The kernel whose records are exactly this evaluator's (no host step after it): a GPU
    /// may then reduce them where they lie.
    fn device_kernel(&self) -> Option<&dyn Kernel> {
        None
    }
    /// What `eval` does to the kernel's records beyond the kernel, on columns (`cols[w * n + j]`
    /// is word `w` of sample `j`); only with a [`Evaluator::closed_form`].
    fn finish_columns(&self, _cols: &mut [u32]) {}
}

/// A closed-form kernel is its own evaluator.
pub struct KernelEval(pub Box<dyn Kernel>);

impl Evaluator for KernelEval {
    fn record_words(&self) -> usize {
        self.0.record_words()
    }
    fn kernels(&self) -> Vec<&dyn Kernel> {
        vec![self.0.as_ref()]
    }
    fn eval(
        &self,
        backend: &mut Backend,
        start: u64,
        count: u64,
        out: &mut [u32],
    ) -> Result<(), GpuError> {
        backend.eval(self.0.as_ref(), start, count, out)
    }
    fn closed_form(&self) -> Option<&dyn Kernel> {
        Some(self.0.as_ref())
    }
    fn device_kernel(&self) -> Option<&dyn Kernel> {
        Some(self.0.as_ref())
    }
}

/// A limit state: the valid samples whose flag word has `bit` set fail it.
#[derive(Debug, Clone)]
pub struct LimitState {
    /// Stable machine id for summary.json (`eq6_unstable`, `t_max`, ...): the prose may change,
    /// the id does not.
    pub id: &'static str,
    /// What counts as a failure, in words.
    pub prose: String,
    pub bit: u32,
    /// The failure modes of a compound limit state (an OR of conditions), in order; empty for a
    /// simple one. A failing sample counts under the first part whose bit it has, and a last
    /// part with bit 0 takes the rest, so the parts' counts add up to the limit state's.
    pub parts: Vec<LimitPart>,
    /// Its margin, where the record holds what it needs.
    pub margin: Option<Margin>,
}

/// One failure mode of a compound [`LimitState`].
#[derive(Debug, Clone)]
pub struct LimitPart {
    pub id: &'static str,
    pub prose: String,
    /// Flag bit of this mode; 0 = every failure no earlier part took.
    pub bit: u32,
}

impl LimitState {
    /// A limit state of one condition.
    pub fn simple(id: &'static str, prose: impl Into<String>, bit: u32) -> Self {
        Self {
            id,
            prose: prose.into(),
            bit,
            parts: Vec::new(),
            margin: None,
        }
    }

    /// The limit state with this margin.
    pub fn with_margin(mut self, margin: Margin) -> Self {
        self.margin = Some(margin);
        self
    }

    /// The limit state with these failure modes (see [`LimitState::parts`]).
    pub fn with_parts(mut self, parts: &[(&'static str, String, u32)]) -> Self {
        self.parts = parts
            .iter()
            .map(|(id, prose, bit)| LimitPart {
                id,
                prose: prose.clone(),
                bit: *bit,
            })
            .collect();
        self
    }

    /// A flag word counts under part `i` when it has all of the first mask (the limit state's
    /// and the part's bits) and none of the second (the earlier parts' bits).
    fn part_masks(&self, i: usize) -> (u32, u32) {
        let earlier = self.parts[..i].iter().fold(0, |m, p| m | p.bit);
        (self.bit | self.parts[i].bit, earlier)
    }
}

/// How a model's records read: columns, flags, limit states and rules.
pub struct RunSpec {
    /// What computes the records.
    pub eval: Box<dyn Evaluator>,
    /// The columns of samples.csv; the statistics are of its float columns.
    pub columns: SampleColumns,
    /// Limit states, counted over the valid samples.
    pub limit_states: Vec<LimitState>,
    /// Other counted properties of valid samples: (name, flag bit).
    pub counters: Vec<(&'static str, u32)>,
    /// Invalid-input rules: bit `invalid_shift + i` is rule `i`; such samples are excluded.
    pub invalid_shift: u32,
    pub invalid_rules: Vec<&'static str>,
    /// Flag-only rules (unrealizable groups): bit `flagged_shift + i` is rule `i`.
    pub flagged_shift: u32,
    pub flagged_rules: Vec<&'static str>,
    /// Unit of the time-like outputs, for the human summary ("" if none).
    pub t_unit: &'static str,
    /// Outputs shown in the human summary.
    pub headline: Vec<&'static str>,
    /// Outputs whose mean need not exist, with the reason: ratios whose denominator crosses 0
    /// inside the model's domain (T ~ 1/lambda near lambda = 0). Their mean and sd swing from
    /// seed to seed however many samples are taken, so the summary reports their quantiles and
    /// marks their moments unreliable. Decided from the formulas rather than by a tail test on
    /// the samples, which cannot show that a mean exists; every other output (decay rates
    /// included) is well behaved.
    pub heavy_tailed: Vec<(&'static str, &'static str)>,
}

/// The spec of a study's model.
pub fn spec_of(study: &Study) -> Result<RunSpec, InputError> {
    let mut spec = match study.model() {
        ModelKind::DualSpin => dualspin::spec(study),
        ModelKind::DualSpinSim => sim::spec(study),
        ModelKind::DualSpinLinear => linear::spec(study),
        ModelKind::Penetration => penetration::spec(study)?,
    };
    let floats = &spec.columns.floats;
    let margins = spec
        .limit_states
        .iter()
        .filter_map(|l| {
            let word_of = |name: &str| floats.iter().find(|c| c.1 == name).map(|c| c.0);
            Some((format!("g_{}", l.id), l.margin?.words(word_of)?))
        })
        .collect();
    spec.columns.margins = margins;
    Ok(spec)
}

/// How a run went.
pub struct RunOutcome {
    pub summary: Summary,
    /// The run stopped early (interrupt); the summary covers `summary.samples_done`.
    pub interrupted: bool,
    /// A note about the backend choice (fallback), if any.
    pub backend_note: Option<String>,
    /// Everything computed, for the checkpoint that ends the run.
    pub state: RunState,
    /// The backend that ran it.
    pub backend: BackendInfo,
    /// On a GPU: what came back to the host.
    pub transfers: Option<Transfers>,
}

/// The backend of a run, as the summary names it.
#[derive(Debug, Clone, PartialEq)]
pub struct BackendInfo {
    pub kind: String,
    pub adapter: AdapterDescription,
}

/// Progress callback: (samples done, total) over the run's range.
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);

/// What a run saves between blocks (the run store's checkpoints).
pub trait Checkpoint {
    /// After each block is added to `state`, before `due`: what it adds to the saved state.
    fn block_done(&mut self, state: &RunState) -> std::io::Result<()>;
    /// Whether a checkpoint is due, after a block.
    fn due(&mut self) -> bool;
    /// Save `state` and the samples.csv written so far (`sink` flushes it).
    fn save(
        &mut self,
        state: &RunState,
        backend: &BackendInfo,
        sink: Option<&mut dyn SampleSink>,
    ) -> std::io::Result<()>;
}

/// How to run a study: where, which blocks, from which state, and where the rows go.
pub struct RunRequest<'a> {
    pub choice: BackendChoice,
    pub threads: Option<usize>,
    /// The GPU adapter to use (`--adapter`: an index or a part of its name).
    pub adapter: Option<String>,
    /// The blocks to run ([`Plan`]); the whole study unless a shard.
    pub blocks: Range<u64>,
    /// A saved state of these blocks to continue from.
    pub resume: Option<RunState>,
    /// Where the rows of replicate 0 go, from the first block not in `resume`.
    pub sink: Option<&'a mut dyn SampleSink>,
    pub checkpoint: Option<&'a mut dyn Checkpoint>,
    /// Polled between blocks: set, the run stops after the current one.
    pub stop: &'a AtomicBool,
    pub progress: Option<Progress<'a>>,
}

impl<'a> RunRequest<'a> {
    /// The whole of `study` on `choice`, from the start, with no rows, checkpoints or progress.
    pub fn whole(
        study: &Study,
        spec: &RunSpec,
        choice: BackendChoice,
        stop: &'a AtomicBool,
    ) -> Self {
        Self {
            choice,
            threads: None,
            adapter: None,
            blocks: 0..Plan::of(study, spec).blocks(),
            resume: None,
            sink: None,
            checkpoint: None,
            stop,
            progress: None,
        }
    }
}

/// A state of nothing done over `blocks`, shaped for `study`'s statistics.
pub fn new_state(study: &Study, spec: &RunSpec, blocks: Range<u64>) -> RunState {
    let zeros = Counts::zeros(spec, stat_columns(study, spec).len());
    let words = spec.eval.record_words();
    RunState::new(Plan::of(study, spec), blocks, zeros, words)
}

/// Run the blocks of `req` in order: replicate 0's rows to the sink, each block's statistics
/// into the state, a checkpoint whenever one is due. A study with replicates runs them one
/// after another (each from its own spec, `spec` being the first's); the statistics pool them
/// and the summary adds the t intervals over the replicates. `[stopping]` applies to a run of
/// the whole study (a shard's is applied when the shards merge).
pub fn run(study: &Study, spec: &RunSpec, req: RunRequest<'_>) -> Result<RunOutcome, RunError> {
    let RunRequest {
        choice,
        threads,
        adapter,
        blocks,
        resume,
        mut sink,
        mut checkpoint,
        stop,
        mut progress,
    } = req;
    let (mut backend, note) = Backend::open_on(
        choice,
        threads,
        adapter.as_deref(),
        &spec.eval.kernels(),
        &spec.eval.trajectories(),
    )?;
    let info = BackendInfo {
        kind: backend.kind().to_string(),
        adapter: backend.description(),
    };
    let stat_cols = stat_columns(study, spec);
    let (reducer, reduce_note) = device_reducer(&mut backend, spec, &stat_cols)?;
    let mut device = reducer.map(OnDevice::new);
    let started_on_gpu = matches!(backend, Backend::Gpu(_));
    let fault_at: Option<u64> = std::env::var(FAULT_ENV).ok().and_then(|v| v.parse().ok());
    // What the GPU had done when it failed, if it did.
    let (mut bytes_read_back, mut device_blocks) = (0, 0);
    let mut note = match (note, reduce_note) {
        (Some(a), Some(b)) => Some(format!("{a}; {b}")),
        (a, b) => a.or(b),
    };
    let plan = Plan::of(study, spec);
    let mut state = resume.unwrap_or_else(|| new_state(study, spec, blocks.clone()));
    let zeros = state.zeros().clone();
    let watched = blocks == (0..plan.blocks());
    let words = spec.eval.record_words();
    let mut records = vec![0u32; plan.block.min(plan.samples) as usize * words];
    let first = plan.sample_at(blocks.start);
    let total = plan.sample_at(blocks.end) - first;
    let mut other: Option<(u32, RunSpec)> = None;
    let mut interrupted = false;
    let (mut blocks_run, mut on_host_twin) = (0u64, 0u64);
    while state.stopped.is_none() {
        let g = state.next_block();
        if g == blocks.end {
            state.stopped = Some(StopReason::SampleCeiling);
            break;
        }
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        let at = plan.block(g);
        let spec_g = if at.replicate == 0 {
            spec
        } else {
            if other.as_ref().map(|o| o.0) != Some(at.replicate) {
                let replicate = spec_of(&study.replicate(at.replicate))
                    .expect("invariant: a replicate's spec builds as the first one's did");
                other = Some((at.replicate, replicate));
            }
            &other.as_ref().expect("just built").1
        };
        let recs = &mut records[..at.count as usize * words];
        let rows = match &mut sink {
            Some(s) if at.replicate == 0 => Some(&mut **s as &mut dyn SampleSink),
            _ => None,
        };
        let with_rows = rows.is_some();
        // Host statistics run on the backend's threads too (`--threads` bounds the whole run).
        let keep = scan::Keep {
            values: state.room() > 0,
            records_from: (state.record_room() > 0).then(|| plan.sample_at(g)),
        };
        // On a GPU that reduces, a block is reduced where it was computed, unless its rows go to
        // samples.csv; a block whose values or records the run keeps is evaluated by the host
        // twin instead (the same bits, without copying its records back).
        let reduces = device.is_some() && !with_rows;
        let host_twin = reduces && (keep.values || keep.records_from.is_some());
        let on_gpu = matches!(backend, Backend::Gpu(_));
        let evaluated = match (&mut backend, &mut device, spec_g.eval.device_kernel()) {
            _ if on_gpu && fault_at == Some(g) => Err(GpuError::Device(format!(
                "a fault injected at block {g} ({FAULT_ENV})"
            ))),
            (Backend::Gpu(ctx), Some(d), Some(k)) if reduces && !host_twin => d
                .take(ctx, k, (spec_g, &plan), (g, blocks.end))
                .map(|c| (c, Vec::new(), None)),
            _ => {
                let fused = match backend {
                    Backend::Cpu(_) => spec_g.eval.closed_form(),
                    Backend::Gpu(_) if host_twin => spec_g.eval.closed_form(),
                    Backend::Gpu(_) => None,
                };
                match fused {
                    Some(_) => Ok(()),
                    None => spec_g.eval.eval(&mut backend, at.start, at.count, recs),
                }
                .map(|()| {
                    on_host_twin += u64::from(host_twin);
                    in_pool(&backend, || {
                        scan::accumulate(
                            spec_g,
                            at.start,
                            recs,
                            (fused, with_rows),
                            &stat_cols,
                            (zeros.clone(), keep),
                        )
                    })
                })
            }
        };
        let (counts, values, kept) = match evaluated {
            Ok(v) => v,
            // A failed GPU (lost, timed out) hands the run to the CPU from this block: the
            // twins give the same bits, so the results do not change.
            Err(e) if matches!(backend, Backend::Gpu(_)) => {
                if let Backend::Gpu(ctx) = &backend {
                    bytes_read_back = ctx.bytes_read_back();
                }
                device_blocks = device.as_ref().map_or(0, |d| d.blocks);
                let why = format!(
                    "the GPU failed at block {g} of {} ({e}): the run went on on the CPU from there",
                    blocks.end
                );
                note = Some(note.map_or(why.clone(), |n| format!("{n}; {why}")));
                backend = Backend::Cpu(CpuBackend::new(threads));
                device = None;
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        if let Some(s) = rows {
            let recs = &*recs;
            in_pool(&backend, || s.block(at.start, recs, words)).map_err(RunError::Write)?;
        }
        state.push(counts, values, kept.as_ref());
        blocks_run += 1;
        if let Some(p) = progress.as_deref_mut() {
            p(plan.sample_at(g + 1) - first, total);
        }
        // After each whole block, before the interrupt is polled: where a run stops depends
        // on the block size of the model and the counts only.
        if watched && target_reached(study, spec, &state) {
            state.stopped = Some(StopReason::TargetReached);
        }
        if let Some(c) = checkpoint.as_deref_mut() {
            c.block_done(&state).map_err(RunError::Checkpoint)?;
            if state.stopped.is_none() && c.due() {
                c.save(
                    &state,
                    &info,
                    sink.as_mut().map(|s| &mut **s as &mut dyn SampleSink),
                )
                .map_err(RunError::Checkpoint)?;
            }
        }
    }
    let summary = in_pool(&backend, || {
        summarize(study, spec, &state, &info, interrupted)
    });
    Ok(RunOutcome {
        summary,
        interrupted,
        backend_note: note,
        state,
        backend: info,
        transfers: (started_on_gpu).then(|| Transfers {
            blocks: blocks_run,
            reduced_on_device: device.as_ref().map_or(device_blocks, |d| d.blocks),
            host_twin: on_host_twin,
            bytes: match &backend {
                Backend::Gpu(ctx) => ctx.bytes_read_back(),
                Backend::Cpu(_) => bytes_read_back,
            },
        }),
    })
}

/// Whether the `[stopping]` targets of `study` hold for `state` (never without `[stopping]`).
pub fn target_reached(study: &Study, spec: &RunSpec, state: &RunState) -> bool {
    stop_watch(study, spec).is_some_and(|(rule, i)| {
        let t = state.total();
        rule.holds(&summarize_counts(t.limit[i], t.valid), t.n)
    })
}

/// The study's `[stopping]` rule and the index of its limit state in the spec's.
fn stop_watch<'a>(study: &'a Study, spec: &RunSpec) -> Option<(&'a Stopping, usize)> {
    let rule = study.stopping()?;
    let i = spec
        .limit_states
        .iter()
        .position(|l| l.id == rule.limit_state())
        .expect("the study checked the id against its model's limit states");
    Some((rule, i))
}

/// Run `f` in the CPU backend's thread pool (the global pool for a GPU backend).
fn in_pool<R: Send>(backend: &Backend, f: impl FnOnce() -> R + Send) -> R {
    match backend {
        Backend::Cpu(c) => c.install(f),
        Backend::Gpu(_) => f(),
    }
}

/// Record word and name of each output with statistics (`outputs.statistics`).
fn stat_columns(study: &Study, spec: &RunSpec) -> Vec<(Source, String)> {
    let c = &spec.columns;
    study
        .statistics()
        .iter()
        .filter_map(|s| {
            let word = c
                .floats
                .iter()
                .find(|f| f.1 == s)
                .map(|f| Source::Word(f.0));
            let margin = || {
                c.margins
                    .iter()
                    .find(|m| m.0 == *s)
                    .map(|m| Source::Margin(m.1))
            };
            Some((word.or_else(margin)?, s.clone()))
        })
        .collect()
}

/// The summary of `state`: its totals, and the intervals over its finished replicates.
/// `interrupted`: it stopped on a signal, with blocks to go.
pub fn summarize(
    study: &Study,
    spec: &RunSpec,
    state: &RunState,
    backend: &BackendInfo,
    interrupted: bool,
) -> Summary {
    let cols = &stat_columns(study, spec);
    let acc = state.total();
    let reason = match state.stopped {
        _ if interrupted => StopReason::Interrupted,
        Some(r) => r,
        None => StopReason::Interrupted,
    };
    let binomial = study.design() == Design::Mc;
    let mut part_counts = acc.parts.iter().copied();
    let limit_states = spec
        .limit_states
        .iter()
        .zip(&acc.limit)
        .map(|(l, k)| {
            let parts: Vec<(&str, &str, u64)> = l
                .parts
                .iter()
                .zip(part_counts.by_ref())
                .map(|(p, c)| (p.id, p.prose.as_str(), c))
                .collect();
            let r = ProportionReport::new(l.id, &l.prose, *k, acc.valid, &parts);
            if binomial { r } else { r.without_binomial() }
        })
        .collect();
    use rayon::prelude::*;
    let outputs = cols
        .par_iter()
        .zip(&acc.moments)
        .zip(state.values())
        .map(|(((_, name), m), v)| {
            let heavy = spec.heavy_tailed.iter().find(|h| h.0 == name).map(|h| h.1);
            OutputStats::new(name, m, v, heavy)
        })
        .collect();
    let rules = |names: &[&str], counts: &[u64]| {
        names
            .iter()
            .zip(counts)
            .filter(|(_, c)| **c > 0)
            .map(|(n, c)| (n.to_string(), *c))
            .collect()
    };
    Summary {
        study: study.name().to_string(),
        study_hash: crate::report::summary::fnv1a_hex(study.results_toml().as_bytes()),
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
        run: None,
        rng: RNG_CONTRACT.to_string(),
        statistics: STATISTICS_CONTRACT.to_string(),
        design: design_report(study, spec, state.replicates(), cols, binomial),
        model: study.model().name().to_string(),
        form: (study.model() != ModelKind::Penetration).then_some(study.form()),
        seed: study.seed(),
        samples: study.samples(),
        samples_done: acc.n,
        interrupted: reason == StopReason::Interrupted,
        range: shard_range(&state.plan, &state.range),
        stopping: StoppingReport {
            reason,
            samples_done: acc.n,
            rule: stop_watch(study, spec).map(|(rule, i)| {
                let s = summarize_counts(acc.limit[i], acc.valid);
                StopRule {
                    limit_state: rule.limit_state().to_string(),
                    target_cov: rule.target_cov(),
                    target_half_width: rule.target_half_width(),
                    target_rel_half_width: rule.target_rel_half_width(),
                    min_samples: rule.min_samples(),
                    cov: s.cov,
                    half_width95: s.wilson95.half_width(),
                    rel_half_width95: s.rel_half_width95,
                }
            }),
        },
        backend: backend.kind.clone(),
        adapter: backend.adapter.clone(),
        slots: study.inputs().iter().map(|i| i.name.to_string()).collect(),
        valid: acc.valid,
        invalid: acc.n - acc.valid,
        invalid_rules: rules(&spec.invalid_rules, &acc.invalid),
        unrealizable: acc.flagged_any,
        unrealizable_rules: rules(&spec.flagged_rules, &acc.flagged),
        counts: spec
            .counters
            .iter()
            .zip(&acc.counters)
            .map(|((n, _), c)| (n.to_string(), *c))
            .collect(),
        limit_states,
        quantile_samples: acc.valid.min(QUANTILE_CAP as u64),
        outputs,
        t_unit: spec.t_unit.to_string(),
        headline: spec.headline.iter().map(|s| s.to_string()).collect(),
    }
}

/// The global sample range of a run over `blocks`, unless it is the whole study.
fn shard_range(plan: &Plan, blocks: &Range<u64>) -> Option<SampleRange> {
    let whole = 0..plan.blocks();
    (*blocks != whole).then(|| {
        let r = plan.samples_of(blocks);
        SampleRange {
            start: r.start,
            end: r.end,
            of: plan.sample_at(plan.blocks()),
        }
    })
}

/// The note of an estimate whose replicates all agree.
const SAME_IN_EVERY_REPLICATE: &str =
    "the same value in every replicate: the t interval has zero width and bounds nothing";

/// The design and, with two or more replicates run to their end, the t interval of each limit
/// state's probability and of each output's mean over them (an output whose mean need not
/// exist says why: its interval holds only where the study's inputs keep it finite).
fn design_report(
    study: &Study,
    spec: &RunSpec,
    replicates: &[(u32, Counts)],
    cols: &[(Source, String)],
    binomial: bool,
) -> DesignReport {
    let done: Vec<&Counts> = replicates
        .iter()
        .map(|(_, c)| c)
        .filter(|c| c.n == study.samples())
        .collect();
    let mut estimates = Vec::new();
    if done.len() >= 2 {
        let mut push = |estimate: String, values: Vec<f64>, note: Option<&str>| {
            let interval = t_interval(&values);
            // No spread (a limit state no replicate reached, or one every sample fails) gives
            // an interval of zero width, which bounds nothing.
            let same = (interval.sd == 0.0).then_some(SAME_IN_EVERY_REPLICATE);
            estimates.push(ReplicateEstimate {
                estimate,
                values,
                interval,
                note: note.or(same).map(str::to_string),
            });
        };
        for (i, l) in spec.limit_states.iter().enumerate() {
            let p = done
                .iter()
                .map(|t| t.limit[i] as f64 / t.valid as f64)
                .collect();
            push(format!("p({})", l.id), p, None);
        }
        for (c, (_, name)) in cols.iter().enumerate() {
            let heavy = spec.heavy_tailed.iter().find(|h| h.0 == name).map(|h| h.1);
            let means = done.iter().map(|t| t.moments[c].mean()).collect();
            push(format!("mean({name})"), means, heavy);
        }
    }
    DesignReport {
        design: study.design().name().to_string(),
        replicates: study.replicates(),
        replicates_done: done.len() as u32,
        samples_per_replicate: study.samples(),
        binomial_intervals: binomial,
        estimates,
    }
}

/// Failures while running (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("writing samples: {0}")]
    Write(std::io::Error),
    #[error("writing the checkpoint: {0}")]
    Checkpoint(std::io::Error),
}
