//! A study run: evaluate the kernel block by block, accumulate the statistics in block order,
//! stream the rows to a sample sink (samples.csv: `report::samples_csv`), and build the summary. An interrupt stops after the current block and
//! keeps everything computed so far (the summary says how many samples it covers); a
//! `[stopping]` rule stops after the first block where its targets hold.
//!
//! The loop is model-independent: each model describes its records by a [`RunSpec`]
//! (`dualspin.rs`, `penetration.rs`).

mod dualspin;
mod linear;
mod penetration;
pub mod sim;

pub use dualspin::kernel as dualspin_kernel;

use crate::engine::{Backend, BackendChoice};
use crate::error::{GpuError, InputError};
use crate::kernels::{Kernel, TrajectoryKernel};
use crate::report::samples_csv::{SampleColumns, SampleSink};
use crate::report::summary::{
    DesignReport, OutputStats, ProportionReport, ReplicateEstimate, StopReason, StopRule,
    StoppingReport, Summary,
};
use crate::sampling::design::Design;
use crate::sampling::philox::RNG_CONTRACT;
use crate::stats::replicates::t_interval;
use crate::stats::{Moments, summarize as summarize_counts};
use crate::study::{ModelKind, Stopping, Study};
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
        }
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
    match study.model() {
        ModelKind::DualSpin => Ok(dualspin::spec(study)),
        ModelKind::DualSpinSim => Ok(sim::spec(study)),
        ModelKind::DualSpinLinear => Ok(linear::spec(study)),
        ModelKind::Penetration => penetration::spec(study),
    }
}

/// Per-run accumulators, merged block by block in index order.
struct Accum {
    n: u64,
    valid: u64,
    limit: Vec<u64>,
    /// Counts of the limit states' parts, in limit-state then part order.
    parts: Vec<u64>,
    counters: Vec<u64>,
    invalid: Vec<u64>,
    flagged: Vec<u64>,
    flagged_any: u64,
    moments: Vec<Moments>,
    values: Vec<crate::stats::QuantileStore>,
}

/// How a run went.
pub struct RunOutcome {
    pub summary: Summary,
    /// The run stopped early (interrupt); the summary covers `summary.samples_done`.
    pub interrupted: bool,
    /// A note about the backend choice (fallback), if any.
    pub backend_note: Option<String>,
}

/// Progress callback: (samples done, total).
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);

/// Run `study` on `choice`, streaming rows to `sink`; `stop` is polled between blocks. A study
/// with replicates runs them one after another (each from its own spec, `spec` being the
/// first's); the statistics pool them, samples.csv holds the first, and the summary adds the
/// t intervals over the replicates.
pub fn run(
    study: &Study,
    spec: &RunSpec,
    choice: BackendChoice,
    threads: Option<usize>,
    mut sink: Option<&mut dyn SampleSink>,
    stop: &AtomicBool,
    progress: Progress<'_>,
) -> Result<RunOutcome, RunError> {
    let (mut backend, note) = Backend::open(
        choice,
        threads,
        &spec.eval.kernels(),
        &spec.eval.trajectories(),
    )?;
    let stat_cols = stat_columns(study, spec);
    let mut acc = Accum {
        n: 0,
        valid: 0,
        limit: vec![0; spec.limit_states.len()],
        parts: vec![0; spec.limit_states.iter().map(|l| l.parts.len()).sum()],
        counters: vec![0; spec.counters.len()],
        invalid: vec![0; spec.invalid_rules.len()],
        flagged: vec![0; spec.flagged_rules.len()],
        flagged_any: 0,
        moments: vec![Moments::new(); stat_cols.len()],
        values: (0..stat_cols.len())
            .map(|_| crate::stats::QuantileStore::default())
            .collect(),
    };
    let total = study.samples() * u64::from(study.replicates());
    let mut tallies = Vec::new();
    let mut reason = StopReason::SampleCeiling;
    for r in 0..study.replicates() {
        let other;
        let spec_r = if r == 0 {
            spec
        } else {
            other = spec_of(&study.replicate(r))
                .expect("invariant: a replicate's spec builds as the first one's did");
            &other
        };
        let before = u64::from(r) * study.samples();
        let mut tally = Tally::new(spec, stat_cols.len());
        let rows = if r == 0 { sink.take() } else { None };
        let mut replicate_progress = |done: u64, _: u64| progress(before + done, total);
        reason = run_replicate(
            study,
            spec_r,
            &mut backend,
            rows,
            stop,
            &mut replicate_progress,
            (&mut acc, &mut tally),
            &stat_cols,
        )?;
        tallies.push(tally);
        if reason == StopReason::Interrupted {
            break;
        }
    }
    let summary = in_pool(&backend, || {
        summarize(study, spec, &backend, &acc, &tallies, &stat_cols, reason)
    });
    Ok(RunOutcome {
        summary,
        interrupted: reason == StopReason::Interrupted,
        backend_note: note,
    })
}

/// The counts and moments of one replicate, for the intervals over replicates.
struct Tally {
    n: u64,
    valid: u64,
    limit: Vec<u64>,
    moments: Vec<Moments>,
}

impl Tally {
    fn new(spec: &RunSpec, columns: usize) -> Self {
        Self {
            n: 0,
            valid: 0,
            limit: vec![0; spec.limit_states.len()],
            moments: vec![Moments::new(); columns],
        }
    }
}

/// One replicate's samples, block by block, into the pooled `acc` and its own tally; the
/// reason it stopped.
#[allow(
    clippy::too_many_arguments,
    reason = "the run's state, passed down unchanged"
)]
fn run_replicate(
    study: &Study,
    spec: &RunSpec,
    backend: &mut Backend,
    mut sink: Option<&mut dyn SampleSink>,
    stop: &AtomicBool,
    progress: Progress<'_>,
    (acc, tally): (&mut Accum, &mut Tally),
    stat_cols: &[(usize, String)],
) -> Result<StopReason, RunError> {
    let words = spec.eval.record_words();
    let block = spec.eval.block_samples();
    let mut records = vec![0u32; block as usize * words];
    let mut start = 0u64;
    let watched = stop_watch(study, spec);
    while start < study.samples() {
        if stop.load(Ordering::Relaxed) {
            return Ok(StopReason::Interrupted);
        }
        let count = (study.samples() - start).min(block);
        let recs = &mut records[..count as usize * words];
        let fused = match backend {
            Backend::Cpu(_) => spec.eval.closed_form(),
            Backend::Gpu(_) => None,
        };
        if fused.is_none() {
            spec.eval.eval(backend, start, count, recs)?;
        }
        // Host statistics run on the backend's threads too (`--threads` bounds the whole run).
        let records = sink.is_some();
        in_pool(backend, || {
            accumulate(
                (&mut *acc, &mut *tally),
                spec,
                start,
                recs,
                fused,
                records,
                stat_cols,
            )
        });
        let recs = &*recs;
        if let Some(s) = sink.as_deref_mut() {
            in_pool(backend, || s.block(start, recs, words)).map_err(RunError::Write)?;
        }
        start += count;
        progress(start, study.samples());
        // After each whole block, before the interrupt is polled: where a run stops depends
        // on the block size of the model and the counts only.
        if let Some((rule, i)) = watched
            && rule.holds(&summarize_counts(acc.limit[i], acc.valid), acc.n)
        {
            return Ok(StopReason::TargetReached);
        }
    }
    Ok(StopReason::SampleCeiling)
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
fn stat_columns(study: &Study, spec: &RunSpec) -> Vec<(usize, String)> {
    study
        .statistics()
        .iter()
        .filter_map(|s| {
            spec.columns
                .floats
                .iter()
                .find(|c| c.1 == s)
                .map(|c| (c.0, s.clone()))
        })
        .collect()
}

fn rule_mask(n: usize) -> u32 {
    if n >= 32 { u32::MAX } else { (1u32 << n) - 1 }
}

/// Samples per statistics sub-block: sub-blocks are scanned in parallel and merged in index
/// order, so the results depend on this fixed split only, never on the threads.
const SUB_BLOCK: usize = 2048;

/// The counts, moments and kept values of one sub-block.
struct Part {
    n: u64,
    valid: u64,
    limit: Vec<u64>,
    parts: Vec<u64>,
    counters: Vec<u64>,
    invalid: Vec<u64>,
    flagged: Vec<u64>,
    flagged_any: u64,
    moments: Vec<Moments>,
    /// The valid samples' values per column, only while the quantile store has room.
    xs: Vec<Vec<f32>>,
}

/// [`scan`] as a task compiled for the CPU's vector width (the counting and moments loops
/// vectorize).
struct Scan<'a> {
    spec: &'a RunSpec,
    start: u64,
    cols: &'a [u32],
    words: usize,
    stat_cols: &'a [(usize, String)],
    keep: bool,
}

impl crate::lanes::SimdTask for Scan<'_> {
    type Output = Part;
    #[inline(always)]
    fn run(self) -> Part {
        scan(
            self.spec,
            self.start,
            self.cols,
            self.words,
            self.stat_cols,
            self.keep,
        )
    }
}

/// Counts and moments of one sub-block, from its records in columns (`cols[w * n + j]` is word
/// `w` of sample `start + j`); `keep` also returns its values for the quantiles. Each count is
/// its own pass over the flag words.
#[inline(always)]
fn scan(
    spec: &RunSpec,
    start: u64,
    cols: &[u32],
    words: usize,
    stat_cols: &[(usize, String)],
    keep: bool,
) -> Part {
    let n = cols.len() / words;
    let flags = &cols[(words - 1) * n..];
    let (inv_shift, inv_mask) = (spec.invalid_shift, rule_mask(spec.invalid_rules.len()));
    let (flag_shift, flag_mask) = (spec.flagged_shift, rule_mask(spec.flagged_rules.len()));
    let valid = |f: u32| (f >> inv_shift) & inv_mask == 0;
    let n_valid = count_where(flags, valid) as usize;
    let per_rule = |shift: u32, mask: u32, rules: usize| -> Vec<u64> {
        (0..rules)
            .map(|r| count_where(flags, |f| (((f >> shift) & mask) >> r) & 1 != 0))
            .collect()
    };
    let flagged_any = count_where(flags, |f| (f >> flag_shift) & flag_mask != 0);
    let limit_count = |bit: u32| count_where(flags, |f| valid(f) && f & bit != 0);
    let mut p = Part {
        n: n as u64,
        valid: n_valid as u64,
        limit: spec
            .limit_states
            .iter()
            .map(|l| limit_count(l.bit))
            .collect(),
        parts: spec
            .limit_states
            .iter()
            .flat_map(|l| {
                (0..l.parts.len()).map(move |i| {
                    let (all, none) = l.part_masks(i);
                    count_where(flags, |f| valid(f) && f & all == all && f & none == 0)
                })
            })
            .collect(),
        counters: spec.counters.iter().map(|c| limit_count(c.1)).collect(),
        invalid: if n_valid < n {
            per_rule(inv_shift, inv_mask, spec.invalid_rules.len())
        } else {
            vec![0; spec.invalid_rules.len()]
        },
        flagged: if flagged_any > 0 {
            per_rule(flag_shift, flag_mask, spec.flagged_rules.len())
        } else {
            vec![0; spec.flagged_rules.len()]
        },
        flagged_any,
        moments: Vec::with_capacity(stat_cols.len()),
        xs: Vec::new(),
    };
    // Positions of the valid samples, when some are not: every column's values are gathered
    // from them.
    let all_valid = n_valid == n;
    let at: Vec<usize> = if all_valid {
        Vec::new()
    } else {
        (0..n).filter(|&j| valid(flags[j])).collect()
    };
    let index_of = |j: usize| start + (if all_valid { j } else { at[j] }) as u64;
    let mut gathered: Vec<f32> = Vec::with_capacity(if all_valid { 0 } else { n_valid });
    for (w, _) in stat_cols {
        let column: &[f32] = bytemuck::cast_slice(&cols[w * n..(w + 1) * n]);
        let x = if all_valid {
            column
        } else {
            gathered.clear();
            gathered.extend(at.iter().map(|&j| column[j]));
            &gathered[..]
        };
        p.moments.push(Moments::from_block(x, index_of));
        if keep {
            p.xs.push(x.to_vec());
        }
    }
    p
}

/// How many flag words satisfy `pred` (a loop that vectorizes).
#[inline(always)]
fn count_where(flags: &[u32], pred: impl Fn(u32) -> bool) -> u64 {
    flags.iter().filter(|&&f| pred(f)).count() as u64
}

fn add(into: &mut [u64], from: &[u64]) {
    for (a, b) in into.iter_mut().zip(from) {
        *a += b;
    }
}

/// Fold the records of the block from `start` into `acc` and the replicate's `tally`. With `fused`, each sub-block is first
/// computed by that kernel in the same task, in columns, and written to `recs` only when
/// `records` (a sink needs them); otherwise `recs` holds the records.
fn accumulate(
    (acc, tally): (&mut Accum, &mut Tally),
    spec: &RunSpec,
    start: u64,
    recs: &mut [u32],
    fused: Option<&dyn Kernel>,
    records: bool,
    stat_cols: &[(usize, String)],
) {
    use crate::lanes::{Scratch, columns_to_records, records_to_columns, simd};
    use rayon::prelude::*;
    let words = spec.eval.record_words();
    // Every column keeps the same number of values; a sub-block's values are needed only if
    // the store may still have room when its turn comes.
    let room = QUANTILE_CAP.saturating_sub(acc.values.first().map_or(0, |v| v.len()));
    let parts: Vec<Part> = recs
        .par_chunks_mut(SUB_BLOCK * words)
        .enumerate()
        .map(|(c, r)| {
            let first = start + (c * SUB_BLOCK) as u64;
            let mut cols = Scratch::take(r.len());
            match fused {
                Some(k) => {
                    k.eval_cpu_columns(first, &mut cols);
                    spec.eval.finish_columns(&mut cols);
                    if records {
                        columns_to_records(&cols, words, r);
                    }
                }
                None => records_to_columns(r, words, &mut cols),
            }
            simd(Scan {
                spec,
                start: first,
                cols: &cols,
                words,
                stat_cols,
                keep: c * SUB_BLOCK < room,
            })
        })
        .collect();
    for p in parts {
        tally.n += p.n;
        tally.valid += p.valid;
        add(&mut tally.limit, &p.limit);
        for (m, pm) in tally.moments.iter_mut().zip(&p.moments) {
            m.merge(pm);
        }
        acc.n += p.n;
        acc.valid += p.valid;
        add(&mut acc.limit, &p.limit);
        add(&mut acc.parts, &p.parts);
        add(&mut acc.counters, &p.counters);
        add(&mut acc.invalid, &p.invalid);
        add(&mut acc.flagged, &p.flagged);
        acc.flagged_any += p.flagged_any;
        for (m, pm) in acc.moments.iter_mut().zip(&p.moments) {
            m.merge(pm);
        }
        for (vals, x) in acc.values.iter_mut().zip(p.xs) {
            vals.push(x, QUANTILE_CAP);
        }
    }
}

fn summarize(
    study: &Study,
    spec: &RunSpec,
    backend: &Backend,
    acc: &Accum,
    tallies: &[Tally],
    cols: &[(usize, String)],
    reason: StopReason,
) -> Summary {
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
        .zip(&acc.values)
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
        design: design_report(study, spec, tallies, cols, binomial),
        model: study.model().name().to_string(),
        form: (study.model() != ModelKind::Penetration).then_some(study.form()),
        seed: study.seed(),
        samples: study.samples(),
        samples_done: acc.n,
        interrupted: reason == StopReason::Interrupted,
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
        backend: backend.kind().to_string(),
        adapter: backend.description(),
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

/// The note of an estimate whose replicates all agree.
const SAME_IN_EVERY_REPLICATE: &str =
    "the same value in every replicate: the t interval has zero width and bounds nothing";

/// The design and, with two or more replicates run to their end, the t interval of each limit
/// state's probability and of each output's mean over them (an output whose mean need not
/// exist says why: its interval holds only where the study's inputs keep it finite).
fn design_report(
    study: &Study,
    spec: &RunSpec,
    tallies: &[Tally],
    cols: &[(usize, String)],
    binomial: bool,
) -> DesignReport {
    let done: Vec<&Tally> = tallies.iter().filter(|t| t.n == study.samples()).collect();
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
}
