//! The instruction-set switch: work compiled for several vector widths, run at the widest
//! this CPU has (or the cap of [`ISA_VAR`]).

use std::sync::atomic::{AtomicU8, Ordering};

/// Work that is compiled for several vector widths; `run` must be `#[inline(always)]` (and
/// what it calls, down to the loops that should vectorize) so that it is compiled inside the
/// target-feature functions below.
///
/// `run` gets the lane counts chosen for the instruction set it is compiled for: `BLOCK`
/// samples per closed-form lane block, `SET` trajectories per lane set (a task uses the one
/// it needs). They size the arrays that the compiler keeps in vector registers, so they follow
/// the register file: 32 of 512 bits hold more than 16 of 256 (see [`Isa::shape`]). The
/// operations per lane are the same at any count, so the results are too.
pub trait SimdTask: Sized {
    type Output;
    fn run<const BLOCK: usize, const SET: usize>(self) -> Self::Output;
    /// What an x86-64 CPU without AVX2 runs: `run` compiled for the baseline unless a task
    /// has a cheaper way (the lane kernels run their scalar twin there, which spares the build
    /// a third copy of their code).
    fn fallback(self) -> Self::Output {
        self.run::<{ SCALAR.0 }, { SCALAR.1 }>()
    }
}

/// The lane counts `(BLOCK, SET)` of [`SimdTask::run`] per instruction set, measured. A block
/// of 64 is the fastest closed-form block on both vector sets (on AVX2, 64 against 32, 16 and
/// 8: 1.0, 0.79, 0.72 and 0.57 of its dualspin pipeline rate): the per-block work (the draws'
/// set-up, the checks whether any lane takes a branch) outweighs the spills of 8-register
/// values. A lane set of 32 trajectories is two AVX-512 registers (16 ran about 30% slower);
/// on AVX2 a set of 16 is two registers too, and twice the rate of 32, whose state spills.
const AVX512: (usize, usize) = (64, 32);
const AVX2: (usize, usize) = (64, 16);
/// Without AVX2 the closed-form kernels run their scalar twin (no blocks); the trajectories
/// step two SSE registers at a time.
const SCALAR: (usize, usize) = (64, 8);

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

    /// The lane counts `(BLOCK, SET)` that [`simd`] compiles [`SimdTask::run`] with here.
    pub fn shape(self) -> (usize, usize) {
        match self {
            Isa::Scalar => SCALAR,
            Isa::Avx2 => AVX2,
            Isa::Avx512 => AVX512,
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

    /// What [`simd`] runs: [`Isa::from_env`], read once (`main` rejects a bad value first),
    /// capped further while [`with_cap`] runs.
    pub fn active() -> Isa {
        static ENV: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        let env = *ENV.get_or_init(|| Isa::from_env().unwrap_or_else(|_| Isa::detected()));
        match CAP.load(Ordering::Relaxed) {
            0 => env.min(Isa::Scalar),
            1 => env.min(Isa::Avx2),
            _ => env,
        }
    }
}

/// The cap [`with_cap`] sets: an [`Isa`] as `u8`, or `u8::MAX` for none.
static CAP: AtomicU8 = AtomicU8::new(u8::MAX);

/// Run `f` with the lane code capped at `isa`, in every thread: the bench's narrower rows in
/// the same process as the wider ones, and the tests of every path. The cap is process-wide,
/// so calls take turns (a second waits for the first to end).
pub fn with_cap<T>(isa: Isa, f: impl FnOnce() -> T) -> T {
    static TURN: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = TURN
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    CAP.store(isa as u8, Ordering::Relaxed);
    let out = f();
    CAP.store(u8::MAX, Ordering::Relaxed);
    out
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
    t.run::<{ AVX2.0 }, { AVX2.1 }>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma,sse4.1")]
fn simd_avx512<T: SimdTask>(t: T) -> T::Output {
    t.run::<{ AVX512.0 }, { AVX512.1 }>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,sse4.1")]
fn simd_avx2<T: SimdTask>(t: T) -> T::Output {
    t.run::<{ AVX2.0 }, { AVX2.1 }>()
}
