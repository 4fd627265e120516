//! Backends that evaluate a kernel over a range of sample indices.
//!
//! A kernel is a pure function of (study constants, sample index) → record of u32 words, so
//! a range can be split anywhere and evaluated anywhere: the CPU backend splits it across
//! rayon threads, the GPU backend across dispatches, and the records are the same bits.

pub mod cpu;
pub mod gpu;
pub mod reduce;
pub mod trajectory;

use crate::error::GpuError;
use crate::kernels::{Kernel, TrajectoryKernel};
use crate::lanes::Isa;
pub use gpu::{AdapterDescription, AdapterPolicy, GpuContext};
pub use reduce::{REDUCE_BLOCK, ReducePlan};

/// Which backend the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// A real GPU if present and passing the self-test, otherwise the CPU.
    Auto,
    /// The CPU (rayon).
    Cpu,
    /// Any GPU adapter, the software driver included; an error if none.
    Gpu,
}

impl std::str::FromStr for BackendChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "gpu" => Ok(Self::Gpu),
            _ => Err(format!(
                "'{s}': unknown backend; choose from auto, cpu, gpu"
            )),
        }
    }
}

/// A backend ready to evaluate kernels.
pub enum Backend {
    /// rayon over fixed sub-blocks.
    Cpu(cpu::CpuBackend),
    /// wgpu.
    Gpu(Box<GpuContext>),
}

/// Samples of each kernel compared by the start-up self-test (all of them for a batch kernel
/// with fewer rows).
pub const SELF_TEST_SAMPLES: u64 = 256;

impl Backend {
    /// Open the backend for `choice`. With `Auto`, a missing or failing GPU falls back to the CPU
    /// and the reason is returned as a note for the user.
    pub fn open(
        choice: BackendChoice,
        threads: Option<usize>,
        kernels: &[&dyn Kernel],
        trajectories: &[&dyn TrajectoryKernel],
    ) -> Result<(Self, Option<String>), GpuError> {
        Self::open_on(choice, threads, None, kernels, trajectories)
    }

    /// [`Backend::open`] on the GPU adapter `adapter` names (`--adapter`), when a GPU is used:
    /// with `auto`, a named adapter is used or its failure reported, never replaced by the CPU.
    pub fn open_on(
        choice: BackendChoice,
        threads: Option<usize>,
        adapter: Option<&str>,
        kernels: &[&dyn Kernel],
        trajectories: &[&dyn TrajectoryKernel],
    ) -> Result<(Self, Option<String>), GpuError> {
        let cpu = || cpu::CpuBackend::new(threads);
        let gpu = |policy| -> Result<Self, GpuError> {
            let mut ctx = GpuContext::open(policy, adapter)?;
            self_test(&mut ctx, kernels, trajectories)?;
            Ok(Backend::Gpu(Box::new(ctx)))
        };
        match choice {
            BackendChoice::Cpu => Ok((Backend::Cpu(cpu()), None)),
            BackendChoice::Gpu => Ok((gpu(AdapterPolicy::Any)?, None)),
            BackendChoice::Auto if adapter.is_some() => Ok((gpu(AdapterPolicy::Any)?, None)),
            BackendChoice::Auto => match gpu(AdapterPolicy::HardwareOnly) {
                Ok(b) => Ok((b, None)),
                Err(e) => Ok((Backend::Cpu(cpu()), Some(format!("using the CPU: {e}")))),
            },
        }
    }

    /// Evaluate `count` samples from `start` into `out`.
    pub fn eval(
        &mut self,
        kernel: &dyn Kernel,
        start: u64,
        count: u64,
        out: &mut [u32],
    ) -> Result<(), GpuError> {
        match self {
            Backend::Cpu(c) => {
                c.eval(kernel, start, count, out);
                Ok(())
            }
            Backend::Gpu(g) => g.eval(kernel, start, count, out),
        }
    }

    /// "cpu" or "gpu".
    pub fn kind(&self) -> &'static str {
        match self {
            Backend::Cpu(_) => "cpu",
            Backend::Gpu(_) => "gpu",
        }
    }

    /// The adapter (GPU) or a description of the CPU pool.
    pub fn description(&self) -> AdapterDescription {
        match self {
            Backend::Cpu(c) => AdapterDescription {
                name: match c.threads() {
                    1 => format!("rayon, 1 thread, {}", Isa::active().name()),
                    n => format!("rayon, {n} threads, {}", Isa::active().name()),
                },
                device_type: "Cpu".into(),
                backend: "cpu".into(),
                driver: format!("dispersion {}", env!("CARGO_PKG_VERSION")),
            },
            Backend::Gpu(g) => g.description().clone(),
        }
    }
}

/// Compare a few records of each kernel with the CPU twin; any differing word fails the test.
/// Trajectory kernels run their own short self-test cases on both sides.
pub fn self_test(
    ctx: &mut GpuContext,
    kernels: &[&dyn Kernel],
    trajectories: &[&dyn TrajectoryKernel],
) -> Result<(), GpuError> {
    for k in trajectories {
        let inputs = k.self_test_inputs();
        let n = inputs.len() / k.input_words();
        let mut gpu = vec![0u32; n * k.record_words()];
        trajectory::run_gpu(
            ctx,
            *k,
            &inputs,
            &mut gpu,
            trajectory::GpuRunOptions::default(),
        )?;
        let mut cpu = vec![0u32; n * k.record_words()];
        trajectory::run_cpu(*k, &inputs, &mut cpu, u32::MAX);
        if let Some(pos) = gpu.iter().zip(&cpu).position(|(a, b)| a != b) {
            let w = k.record_words();
            return Err(GpuError::SelfTest {
                adapter: ctx.description().name.clone(),
                kernel: k.name(),
                sample: (pos / w) as u64,
                word: pos % w,
                gpu: gpu[pos],
                cpu: cpu[pos],
            });
        }
    }
    for k in kernels {
        let w = k.record_words();
        let n = SELF_TEST_SAMPLES.min(k.samples());
        let mut gpu = vec![0u32; n as usize * w];
        ctx.eval(*k, 0, n, &mut gpu)?;
        let mut cpu = vec![0u32; n as usize * w];
        cpu::CpuBackend::new(Some(1)).eval(*k, 0, n, &mut cpu);
        if let Some(pos) = gpu.iter().zip(&cpu).position(|(a, b)| a != b) {
            return Err(GpuError::SelfTest {
                adapter: ctx.description().name.clone(),
                kernel: k.name(),
                sample: (pos / w) as u64,
                word: pos % w,
                gpu: gpu[pos],
                cpu: cpu[pos],
            });
        }
    }
    Ok(())
}
