//! A GPU run's device side: the reduction of its blocks where the records lie (set up after a
//! self-test against the host twin, then in submissions of several blocks), the failure that
//! hands the run to the CPU, and what came back to the host.

use super::scan::{self, Source};
use super::{Counts, Plan, RunSpec};
use crate::engine::reduce::{DeviceReducer, SUBMISSION_SAMPLES};
use crate::engine::{Backend, GpuContext, REDUCE_BLOCK};
use crate::error::GpuError;
use crate::kernels::Kernel;
use std::time::{Duration, Instant};

/// What a GPU run copied back to the host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transfers {
    /// Blocks run; of them those reduced on the device, and those evaluated by the host twin
    /// because the run keeps their values or records (the others' records came back for
    /// samples.csv, or the device does not reduce this study).
    pub blocks: u64,
    pub reduced_on_device: u64,
    pub host_twin: u64,
    pub bytes: u64,
}

impl Transfers {
    /// The line a run prints about them, per sample of `samples`.
    pub fn describe(&self, samples: u64) -> String {
        format!(
            "{} of {} blocks reduced on the device, {} evaluated by the host twin for the kept values; {} bytes read back ({:.4} per sample)",
            self.reduced_on_device,
            self.blocks,
            self.host_twin,
            self.bytes,
            self.bytes as f64 / samples.max(1) as f64
        )
    }
}

/// The environment variable that injects a GPU failure at a block (`DISPERSION_GPU_FAULT_AT_BLOCK=7`):
/// how the tests reach the fallback to the CPU.
pub const FAULT_ENV: &str = "DISPERSION_GPU_FAULT_AT_BLOCK";

/// A GPU run's device reduction: the blocks it reduced ahead of the one being added, how many
/// it reduces per submission, and how many it gave the run.
pub(super) struct OnDevice {
    reducer: DeviceReducer,
    ahead: std::collections::VecDeque<Counts>,
    batch: u64,
    pub(super) blocks: u64,
}

impl OnDevice {
    /// A submission taking less doubles the blocks of the next, one taking more halves them
    /// (an interrupt or a checkpoint then waits for little); at most one submission's worth.
    const QUICK: Duration = Duration::from_millis(50);
    const SLOW: Duration = Duration::from_millis(250);

    pub(super) fn new(reducer: DeviceReducer) -> Self {
        Self {
            reducer,
            ahead: std::collections::VecDeque::new(),
            batch: 1,
            blocks: 0,
        }
    }

    /// The counts of block `g` (of a run ending before block `end`), reduced by `kernel` with
    /// the next blocks of its replicate in one submission when none is ahead: every later
    /// block is reduced on the device too (the kept stores only fill up).
    pub(super) fn take(
        &mut self,
        ctx: &mut GpuContext,
        kernel: &dyn Kernel,
        (spec, plan): (&RunSpec, &Plan),
        (g, end): (u64, u64),
    ) -> Result<Counts, GpuError> {
        if self.ahead.is_empty() {
            let replicate_end = g - g % plan.per_replicate() + plan.per_replicate();
            let last = end.min(replicate_end).min(g + self.batch);
            let (start, count) = (
                plan.block(g).start,
                plan.sample_at(last) - plan.sample_at(g),
            );
            let t = Instant::now();
            let sums = self.reducer.eval(ctx, kernel, start, count)?;
            let took = t.elapsed();
            let most = SUBMISSION_SAMPLES / REDUCE_BLOCK;
            if took < Self::QUICK {
                self.batch = (self.batch * 2).min(most);
            } else if took > Self::SLOW {
                self.batch = (self.batch / 2).max(1);
            }
            let p = self.reducer.plan();
            for (b, words) in (g..last).zip(sums.chunks(p.block_words())) {
                let b = plan.block(b);
                self.ahead
                    .push_back(scan::from_device(spec, p, (b.start, b.count), words));
            }
        }
        self.blocks += 1;
        Ok(self.ahead.pop_front().expect("a block reduced ahead"))
    }
}

/// Samples of the device reduction's self-test (two tiles, the second short).
const REDUCE_SELF_TEST: u64 = 3000;

/// The device reduction of `spec`'s blocks, on a GPU, where its records are a kernel's and its
/// statistics columns are record words, once it has reduced a few blocks' worth of records to
/// the host twin's bits; otherwise `None`, with a note when the self-test failed.
pub(super) fn device_reducer(
    backend: &mut Backend,
    spec: &RunSpec,
    stat_cols: &[(Source, String)],
) -> Result<(Option<DeviceReducer>, Option<String>), GpuError> {
    let Backend::Gpu(ctx) = backend else {
        return Ok((None, None));
    };
    let (Some(kernel), Some(plan)) = (
        spec.eval.device_kernel(),
        scan::reduce_plan(spec, stat_cols),
    ) else {
        return Ok((None, None));
    };
    if spec.eval.block_samples() != REDUCE_BLOCK {
        return Ok((None, None));
    }
    let reducer = DeviceReducer::new(ctx, plan)?;
    let n = REDUCE_SELF_TEST.min(kernel.samples());
    let device = scan::from_device(
        spec,
        reducer.plan(),
        (0, n),
        &reducer.eval(ctx, kernel, 0, n)?,
    );
    // The host twin evaluates the records too (the kernels' self-test holds them to the
    // device's bits), so nothing but the sums comes back.
    let mut recs = vec![0u32; n as usize * kernel.record_words()];
    let zeros = Counts::zeros(spec, stat_cols.len());
    let keep = scan::Keep {
        values: false,
        records_from: None,
    };
    let fused = (Some(kernel), false);
    let host = scan::accumulate(spec, 0, &mut recs, fused, stat_cols, (zeros, keep)).0;
    if device == host {
        Ok((Some(reducer), None))
    } else {
        Ok((
            None,
            Some("the statistics are reduced on the host: the device reduction differed from its host twin on the self-test samples".into()),
        ))
    }
}
