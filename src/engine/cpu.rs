//! The CPU backend: rayon over fixed sub-blocks of the range. The twin kernels are pure
//! functions of the sample index, so the split cannot change a record.

use super::Kernel;
use crate::kernels::common::LANES;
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

    /// Evaluate `count` samples from `start` into `out`.
    pub fn eval(&self, kernel: &dyn Kernel, start: u64, count: u64, out: &mut [u32]) {
        let w = kernel.record_words();
        let out = &mut out[..count as usize * w];
        let mut run = move || {
            out.par_chunks_mut(TASK_SAMPLES * w)
                .enumerate()
                .for_each(|(t, chunk)| {
                    kernel.eval_cpu_block(start + (t * TASK_SAMPLES) as u64, chunk);
                });
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }
}

/// A CPU fast path over blocks of `LANES` consecutive samples, compiled for several vector
/// widths. The methods must be `#[inline(always)]` so that they are compiled inside the
/// target-feature functions below.
pub trait LaneBlock {
    /// Words per record.
    fn words(&self) -> usize;
    /// The record of sample `index` (the scalar twin; it serves a partial last block).
    fn one(&self, index: u64, rec: &mut [u32]);
    /// The records of the `LANES` samples from `base` (`recs.len() == LANES * words`).
    fn lanes(&self, base: u64, recs: &mut [u32]);
}

/// Records of consecutive samples from `first` by `k`, compiled for the widest vector unit this
/// CPU has. The operations are the same IEEE-754 operations at any width (Rust never fuses or
/// reassociates), so every path gives the same bits.
pub fn with_simd<K: LaneBlock>(k: &K, first: u64, out: &mut [u32]) {
    struct Block<'a, K>(&'a K, u64, &'a mut [u32]);
    impl<K: LaneBlock> SimdTask for Block<'_, K> {
        type Output = ();
        #[inline(always)]
        fn run(self) {
            let Block(k, first, out) = self;
            let words = k.words();
            for (c, chunk) in out.chunks_mut(words * LANES).enumerate() {
                let base = first + (c * LANES) as u64;
                if chunk.len() == words * LANES {
                    k.lanes(base, chunk);
                } else {
                    for (j, rec) in chunk.chunks_exact_mut(words).enumerate() {
                        k.one(base + j as u64, rec);
                    }
                }
            }
        }
    }
    simd(Block(k, first, out));
}

/// Work that is compiled for several vector widths; `run` must be `#[inline(always)]` (and
/// what it calls, down to the loops that should vectorize) so that it is compiled inside the
/// target-feature functions below.
pub trait SimdTask {
    type Output;
    fn run(self) -> Self::Output;
}

/// Run `t` compiled for the widest vector unit this CPU has.
pub fn simd<T: SimdTask>(t: T) -> T::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx512dq")
        {
            #[allow(
                unsafe_code,
                reason = "calling a target_feature function after detecting the feature"
            )]
            // SAFETY: the CPU supports AVX-512F/VL/DQ, checked just above.
            return unsafe { simd_avx512(t) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            #[allow(
                unsafe_code,
                reason = "calling a target_feature function after detecting the feature"
            )]
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            return unsafe { simd_avx2(t) };
        }
    }
    t.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma,sse4.1")]
fn simd_avx512<T: SimdTask>(t: T) -> T::Output {
    t.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,sse4.1")]
fn simd_avx2<T: SimdTask>(t: T) -> T::Output {
    t.run()
}
