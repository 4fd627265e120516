//! The CPU backend: rayon over fixed sub-blocks of the range. The twin kernels are pure
//! functions of the sample index, so the split cannot change a record.

use crate::kernels::Kernel;
use crate::lanes::{Scratch, columns_to_records};
use rayon::prelude::*;

/// Samples per rayon task.
pub const TASK_SAMPLES: usize = 4096;

/// A rayon pool of a chosen size (or the global pool).
pub struct CpuBackend {
    pool: Option<rayon::ThreadPool>,
}

impl CpuBackend {
    /// `threads = None` uses rayon's global pool (all cores).
    pub fn new(threads: Option<usize>) -> Self {
        let pool = threads.map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("invariant: building a rayon pool of a positive size cannot fail")
        });
        Self { pool }
    }

    /// Run `f` in this backend's pool (rayon work inside it uses the chosen thread count).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }

    /// Threads in use.
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }

    /// Evaluate `count` samples from `start` into `out` (records, sample-major).
    pub fn eval(&self, kernel: &dyn Kernel, start: u64, count: u64, out: &mut [u32]) {
        let w = kernel.record_words();
        let out = &mut out[..count as usize * w];
        let mut run = move || {
            out.par_chunks_mut(TASK_SAMPLES * w)
                .enumerate()
                .for_each(|(t, chunk)| {
                    let mut cols = Scratch::take(chunk.len());
                    kernel.eval_cpu_columns(start + (t * TASK_SAMPLES) as u64, &mut cols);
                    columns_to_records(&cols, w, chunk);
                });
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }
}
