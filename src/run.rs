//! A study run: evaluate the kernel block by block, accumulate the statistics in block order,
//! stream samples.csv, and build the summary. An interrupt stops after the current block and
//! keeps everything computed so far (the summary says how many samples it covers).

use crate::engine::{Backend, BackendChoice, Kernel};
use crate::error::GpuError;
use crate::kernels::common::KernelParams;
use crate::kernels::energy_sink::{
    EnergySinkConsts, EnergySinkKernel, INVALID_RULES, OUTPUT_NAMES, UNREALIZABLE_RULES, flags,
};
use crate::report::summary::{OutputStats, ProportionReport, Summary};
use crate::sampling::philox::{RNG_CONTRACT, key_of_seed};
use crate::stats::Moments;
use crate::study::Study;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Samples per statistics block; blocks are merged in index order.
pub const BLOCK_SAMPLES: u64 = 1 << 16;

/// The kernel of a study.
pub fn kernel_of(study: &Study) -> EnergySinkKernel {
    let dists = study.inputs.iter().enumerate().map(|(i, x)| x.dist.descriptor(i as u32)).collect();
    EnergySinkKernel::new(
        KernelParams { key: key_of_seed(study.seed), stream: 0 },
        EnergySinkConsts {
            form: study.form.code(),
            t0: study.limit_state.t0.unwrap_or(0.0) as f32,
            t_max: study.limit_state.t_max.unwrap_or(0.0) as f32,
            allow_r: u32::from(study.limit_state.allow_r_outside_unit),
        },
        dists,
    )
}

/// Float columns of samples.csv after `index`: (record word, name). The derived groups appear
/// only for physical inputs (for groups they are the inputs), and without a second `r`.
pub fn csv_columns(study: &Study) -> Vec<(usize, &'static str)> {
    let n = study.inputs.len();
    let mut v: Vec<(usize, &'static str)> = study.inputs.iter().enumerate().map(|(i, x)| (i, x.name)).collect();
    let first = if study.form.is_physical() { 0 } else { 8 };
    for (j, name) in OUTPUT_NAMES.iter().enumerate().skip(first) {
        if !(study.form.is_physical() && *name == "r") {
            v.push((n + j, name));
        }
    }
    v
}

/// Flag columns of samples.csv, after the floats.
pub const FLAG_COLUMNS: [&str; 6] = ["stable", "neutral", "fail_unstable", "fail_t_max", "invalid", "unrealizable"];

/// Where a run sends its per-sample rows.
pub trait SampleSink {
    /// Rows of one block, in index order.
    fn block(&mut self, start: u64, records: &[u32], words: usize) -> std::io::Result<()>;
}

/// The samples.csv writer: floats in Rust's shortest round-trip form, so identical bits give
/// identical text.
pub struct CsvSink<W: Write> {
    out: W,
    words: Vec<usize>,
}

impl<W: Write> CsvSink<W> {
    /// Write the header and return the sink.
    pub fn new(mut out: W, study: &Study) -> std::io::Result<Self> {
        let cols = csv_columns(study);
        let names: Vec<&str> = cols.iter().map(|c| c.1).chain(FLAG_COLUMNS).collect();
        writeln!(out, "index,{}", names.join(","))?;
        Ok(Self { out, words: cols.iter().map(|c| c.0).collect() })
    }
}

impl<W: Write> CsvSink<W> {
    /// Flush everything written.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

impl<W: Write> SampleSink for CsvSink<W> {
    fn block(&mut self, start: u64, records: &[u32], words: usize) -> std::io::Result<()> {
        let mut line = String::with_capacity(words * 12);
        for (j, rec) in records.chunks_exact(words).enumerate() {
            line.clear();
            line.push_str(&(start + j as u64).to_string());
            for &w in &self.words {
                line.push(',');
                line.push_str(&f32::from_bits(rec[w]).to_string());
            }
            let fl = rec[words - 1];
            let bits = |b: u32| if fl & b != 0 { ",1" } else { ",0" };
            line.push_str(bits(flags::STABLE));
            line.push_str(bits(flags::NEUTRAL));
            line.push_str(bits(flags::FAIL_UNSTABLE));
            line.push_str(bits(flags::FAIL_T_MAX));
            let inv = (fl >> flags::INVALID_SHIFT) & 0xFFFF;
            let unr = fl >> flags::UNREALIZABLE_SHIFT;
            line.push_str(&format!(",{inv},{unr}\n"));
            self.out.write_all(line.as_bytes())?;
        }
        Ok(())
    }
}

/// Per-run accumulators, merged block by block in index order.
struct Accum {
    n: u64,
    valid: u64,
    fail_unstable: u64,
    fail_t_max: u64,
    stable: u64,
    neutral: u64,
    invalid: Vec<u64>,
    unrealizable: Vec<u64>,
    unrealizable_any: u64,
    moments: Vec<Moments>,
    values: Vec<Vec<f32>>,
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

/// Run `study` on `choice`, streaming rows to `sink`; `stop` is polled between blocks.
pub fn run(
    study: &Study,
    choice: BackendChoice,
    threads: Option<usize>,
    mut sink: Option<&mut dyn SampleSink>,
    stop: &AtomicBool,
    progress: Progress<'_>,
) -> Result<RunOutcome, RunError> {
    let kernel = kernel_of(study);
    let (mut backend, note) = Backend::open(choice, threads, &[&kernel])?;
    let words = kernel.record_words();
    let stat_cols = stat_columns(study);
    let mut acc = Accum {
        n: 0,
        valid: 0,
        fail_unstable: 0,
        fail_t_max: 0,
        stable: 0,
        neutral: 0,
        invalid: vec![0; INVALID_RULES.len()],
        unrealizable: vec![0; UNREALIZABLE_RULES.len()],
        unrealizable_any: 0,
        moments: vec![Moments::new(); stat_cols.len()],
        values: vec![Vec::new(); stat_cols.len()],
    };
    let mut records = vec![0u32; BLOCK_SAMPLES as usize * words];
    let mut start = 0u64;
    let mut interrupted = false;
    while start < study.samples {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        let count = (study.samples - start).min(BLOCK_SAMPLES);
        let recs = &mut records[..count as usize * words];
        backend.eval(&kernel, start, count, recs)?;
        accumulate(&mut acc, start, recs, words, &stat_cols);
        if let Some(s) = sink.as_deref_mut() {
            s.block(start, recs, words).map_err(RunError::Write)?;
        }
        start += count;
        progress(start, study.samples);
    }
    let summary = summarize(study, &backend, &acc, &stat_cols, interrupted);
    Ok(RunOutcome { summary, interrupted, backend_note: note })
}

/// Record word and name of each output with statistics (`outputs.statistics`).
fn stat_columns(study: &Study) -> Vec<(usize, String)> {
    let names = crate::study::column_names(study.form, &study.inputs);
    let n = study.inputs.len();
    let skip = if study.form.is_physical() { 0 } else { 8 };
    study
        .statistics
        .iter()
        .filter_map(|s| names.iter().position(|c| c == s).map(|p| (if p < n { p } else { p + skip }, s.clone())))
        .collect()
}

/// Values kept per output for the quantiles: all of them up to this many, then the quantiles
/// are those of the first `QUANTILE_CAP` valid samples (an unbiased subsample: samples are
/// independent), which the summary says.
pub const QUANTILE_CAP: usize = 1 << 20;

fn accumulate(acc: &mut Accum, start: u64, recs: &[u32], words: usize, cols: &[(usize, String)]) {
    let mut valid_rows = Vec::with_capacity(recs.len() / words);
    for (j, rec) in recs.chunks_exact(words).enumerate() {
        let fl = rec[words - 1];
        acc.n += 1;
        let inv = (fl >> flags::INVALID_SHIFT) & 0xFFFF;
        let unr = fl >> flags::UNREALIZABLE_SHIFT;
        if inv != 0 {
            for (r, c) in acc.invalid.iter_mut().enumerate() {
                *c += u64::from((inv >> r) & 1);
            }
        }
        if unr != 0 {
            for (r, c) in acc.unrealizable.iter_mut().enumerate() {
                *c += u64::from((unr >> r) & 1);
            }
            acc.unrealizable_any += 1;
        }
        if inv != 0 {
            continue;
        }
        acc.valid += 1;
        acc.stable += u64::from(fl & flags::STABLE != 0);
        acc.neutral += u64::from(fl & flags::NEUTRAL != 0);
        acc.fail_unstable += u64::from(fl & flags::FAIL_UNSTABLE != 0);
        acc.fail_t_max += u64::from(fl & flags::FAIL_T_MAX != 0);
        valid_rows.push(j);
    }
    // Columns are independent: one task each; within a column the order is the sample order.
    use rayon::prelude::*;
    acc.moments.par_iter_mut().zip(acc.values.par_iter_mut()).zip(cols.par_iter()).for_each(|((m, vals), (w, _))| {
        let x: Vec<f64> = valid_rows.iter().map(|&j| f64::from(f32::from_bits(recs[j * words + w]))).collect();
        let idx: Vec<u64> = valid_rows.iter().map(|&j| start + j as u64).collect();
        m.merge(&Moments::from_block(&idx, &x));
        let room = QUANTILE_CAP.saturating_sub(vals.len()).min(x.len());
        vals.extend(x[..room].iter().map(|v| *v as f32));
    });
}

fn summarize(study: &Study, backend: &Backend, acc: &Accum, cols: &[(usize, String)], interrupted: bool) -> Summary {
    let mut limit_states = vec![ProportionReport::new(
        "unstable (Eq. 6 not satisfied)",
        acc.fail_unstable,
        acc.valid,
    )];
    if let Some(t) = study.limit_state.t_max {
        let unit = if study.form.is_physical() { "s" } else { "1/Omega" };
        limit_states.push(ProportionReport::new(
            &format!("coning does not decay with T < {t} {unit}"),
            acc.fail_t_max,
            acc.valid,
        ));
    }
    let outputs = cols
        .iter()
        .zip(&acc.moments)
        .zip(&acc.values)
        .map(|(((_, name), m), v)| {
            let mut all: Vec<f64> = v.iter().map(|x| f64::from(*x)).collect();
            OutputStats::new(name, m, &mut all)
        })
        .collect();
    let rules = |names: &[&str], counts: &[u64]| {
        names.iter().zip(counts).filter(|(_, c)| **c > 0).map(|(n, c)| (n.to_string(), *c)).collect()
    };
    Summary {
        study: study.name.clone(),
        study_hash: crate::report::summary::fnv1a_hex(study.resolved_toml().as_bytes()),
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
        rng: RNG_CONTRACT.to_string(),
        model: study.model.name().to_string(),
        form: study.form,
        seed: study.seed,
        samples: study.samples,
        samples_done: acc.n,
        interrupted,
        backend: backend.kind().to_string(),
        adapter: backend.description(),
        slots: study.inputs.iter().map(|i| i.name.to_string()).collect(),
        valid: acc.valid,
        invalid: acc.n - acc.valid,
        invalid_rules: rules(&INVALID_RULES, &acc.invalid),
        unrealizable: acc.unrealizable_any,
        unrealizable_rules: rules(&UNREALIZABLE_RULES, &acc.unrealizable),
        stable: acc.stable,
        neutral: acc.neutral,
        limit_states,
        outputs,
        t_unit: if study.form.is_physical() { "s" } else { "1/Omega" }.to_string(),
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
