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

    /// Evaluate `count` samples from `start` into `out` (records, sample-major).
    pub fn eval(&self, kernel: &dyn Kernel, start: u64, count: u64, out: &mut [u32]) {
        let w = kernel.record_words();
        let out = &mut out[..count as usize * w];
        let mut run = move || {
            out.par_chunks_mut(TASK_SAMPLES * w)
                .enumerate()
                .for_each(|(t, chunk)| {
                    with_scratch(chunk.len(), |cols| {
                        kernel.eval_cpu_columns(start + (t * TASK_SAMPLES) as u64, cols);
                        columns_to_records(cols, w, chunk);
                    });
                });
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }
}

thread_local! {
    static SCRATCH: std::cell::Cell<Vec<u32>> = const { std::cell::Cell::new(Vec::new()) };
}

/// Run `f` on a buffer of `len` words that this thread reuses: a fresh allocation per task would
/// page-fault on every sub-block, and zeroing would cost a pass. Its contents are left over from
/// the last use: `f` must write every word before it reads one (the kernels' lane paths write
/// whole records).
pub fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [u32]) -> R) -> R {
    let mut buf = SCRATCH.take();
    if buf.len() < len {
        buf.resize(len, 0);
    }
    let r = f(&mut buf[..len]);
    SCRATCH.set(buf);
    r
}

/// Sample-major records from columns: `cols[w * n + j]` is word `w` of record `j`.
pub fn columns_to_records(cols: &[u32], words: usize, recs: &mut [u32]) {
    let n = recs.len() / words;
    for (j, rec) in recs.chunks_exact_mut(words).enumerate() {
        for (w, o) in rec.iter_mut().enumerate() {
            *o = cols[w * n + j];
        }
    }
}

/// Columns from sample-major records, the inverse of [`columns_to_records`].
pub fn records_to_columns(recs: &[u32], words: usize, cols: &mut [u32]) {
    let n = recs.len() / words;
    for (j, rec) in recs.chunks_exact(words).enumerate() {
        for (w, &v) in rec.iter().enumerate() {
            cols[w * n + j] = v;
        }
    }
}

/// Most input slots of a lane kernel (the dual-spin physical form).
pub const MAX_LANE_INPUTS: usize = 13;

/// The column-major destination of one block of `LANES` samples: word `w` of lane `l` is
/// `cols[w * stride + l]`; with a scratch array for the block's sampled inputs.
pub struct LaneColumns<'a> {
    cols: &'a mut [u32],
    stride: usize,
    inputs: &'a mut [[f32; LANES]; MAX_LANE_INPUTS],
}

impl LaneColumns<'_> {
    /// Scratch for the sampled inputs, shared by the blocks of one call (a fresh zeroed array
    /// per block was a `memset` call every `LANES` samples). A kernel samples its `n` inputs
    /// into slots `..n` of every block; the slots above stay zero for the whole call.
    #[inline(always)]
    pub fn inputs<const N: usize>(&mut self) -> &mut [[f32; LANES]; N] {
        const {
            assert!(
                N <= MAX_LANE_INPUTS,
                "a lane kernel has at most MAX_LANE_INPUTS inputs"
            )
        };
        self.inputs
            .first_chunk_mut::<N>()
            .expect("invariant: N <= MAX_LANE_INPUTS, asserted at compile time")
    }

    /// The `LANES` words `w` of the block.
    #[inline(always)]
    pub fn column(&mut self, w: usize) -> &mut [u32; LANES] {
        let at = w * self.stride;
        (&mut self.cols[at..at + LANES])
            .try_into()
            .expect("invariant: a lane column holds LANES words")
    }

    /// Words `from..from + N` of every lane, from one array per lane: a transpose whose stores
    /// run along the columns.
    #[inline(always)]
    pub fn put_lanes<const N: usize>(&mut self, from: usize, lanes: &[[u32; N]; LANES]) {
        for w in 0..N {
            let col = self.column(from + w);
            for (c, lane) in col.iter_mut().zip(lanes) {
                *c = lane[w];
            }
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
    /// The records of the `LANES` samples from `base`, into columns.
    fn lanes(&self, base: u64, cols: LaneColumns<'_>);
}

/// Records of consecutive samples from `first` by `k`, column-major (`cols[w * n + j]` is word
/// `w` of sample `first + j`), compiled for the widest vector unit this CPU has. The operations
/// are the same IEEE-754 operations at any width (Rust never fuses or reassociates), so every
/// path gives the same bits.
pub fn with_simd<K: LaneBlock>(k: &K, first: u64, cols: &mut [u32]) {
    struct Block<'a, K>(&'a K, u64, &'a mut [u32]);
    impl<K: LaneBlock> SimdTask for Block<'_, K> {
        type Output = ();
        #[inline(always)]
        fn run(self) {
            let Block(k, first, cols) = self;
            let words = k.words();
            let n = cols.len() / words;
            let full = n - n % LANES;
            let mut inputs = [[0.0f32; LANES]; MAX_LANE_INPUTS];
            for at in (0..full).step_by(LANES) {
                let block = LaneColumns {
                    cols: &mut cols[at..],
                    stride: n,
                    inputs: &mut inputs,
                };
                k.lanes(first + at as u64, block);
            }
            scalar(k, first, full, cols);
        }
        fn fallback(self) {
            let Block(k, first, cols) = self;
            scalar(k, first, 0, cols);
        }
    }
    /// Samples `from..` of the columns by the scalar twin.
    fn scalar<K: LaneBlock>(k: &K, first: u64, from: usize, cols: &mut [u32]) {
        let words = k.words();
        let n = cols.len() / words;
        if from < n {
            let mut rec = vec![0u32; words];
            for j in from..n {
                k.one(first + j as u64, &mut rec);
                for (w, &v) in rec.iter().enumerate() {
                    cols[w * n + j] = v;
                }
            }
        }
    }
    simd(Block(k, first, cols));
}

/// Work that is compiled for several vector widths; `run` must be `#[inline(always)]` (and
/// what it calls, down to the loops that should vectorize) so that it is compiled inside the
/// target-feature functions below.
pub trait SimdTask: Sized {
    type Output;
    fn run(self) -> Self::Output;
    /// What an x86-64 CPU without AVX2 runs: `run` compiled for the baseline unless a task
    /// has a cheaper way (the lane kernels run their scalar twin there, which spares the build
    /// a third copy of their code).
    fn fallback(self) -> Self::Output {
        self.run()
    }
}

/// The instruction sets the CPU lane code is compiled for, narrowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Isa {
    /// The target's baseline (the lane kernels run their scalar twin).
    Scalar,
    /// AVX2 + FMA.
    Avx2,
    /// AVX-512 F/VL/DQ.
    Avx512,
}

/// The environment variable that caps the instruction set, so that a narrower path can be
/// run and measured on a wider machine (`scalar`, `avx2`, `avx512`).
pub const ISA_VAR: &str = "DISPERSION_SIMD";

impl Isa {
    /// The name users give and see.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Scalar => "scalar",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// The widest set this CPU has.
    pub fn detected() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Isa::Avx2;
            }
        }
        Isa::Scalar
    }

    /// The detected set capped by [`ISA_VAR`]; a value that names no set is an error that
    /// lists the allowed ones.
    pub fn from_env() -> Result<Isa, String> {
        let detected = Isa::detected();
        match std::env::var(ISA_VAR) {
            Err(_) => Ok(detected),
            Ok(v) => [Isa::Scalar, Isa::Avx2, Isa::Avx512]
                .into_iter()
                .find(|i| i.name() == v)
                .map(|cap| cap.min(detected))
                .ok_or_else(|| format!("'{v}': choose from scalar, avx2, avx512 (a cap: a set the CPU lacks falls back to the widest it has)")),
        }
    }

    /// What [`simd`] runs: [`Isa::from_env`], read once (`main` rejects a bad value first).
    pub fn active() -> Isa {
        static ACTIVE: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *ACTIVE.get_or_init(|| Isa::from_env().unwrap_or_else(|_| Isa::detected()))
    }
}

/// Run `t` compiled for [`Isa::active`].
pub fn simd<T: SimdTask>(t: T) -> T::Output {
    #[cfg(target_arch = "x86_64")]
    {
        match Isa::active() {
            #[allow(
                unsafe_code,
                reason = "calling a target_feature function after detecting the feature"
            )]
            // SAFETY: `active` never exceeds the detected set: AVX-512F/VL/DQ are present.
            Isa::Avx512 => unsafe { simd_avx512(t) },
            #[allow(
                unsafe_code,
                reason = "calling a target_feature function after detecting the feature"
            )]
            // SAFETY: as above, AVX2 and FMA are present.
            Isa::Avx2 => unsafe { simd_avx2(t) },
            Isa::Scalar => t.fallback(),
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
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
