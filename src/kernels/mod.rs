//! Shader-shaped Rust twins of the GPU kernels: each file (or folder, whose `mod.rs` is the
//! twin) has the name of its `shaders/<name>.wgsl` twin and the same functions, evaluated with
//! the same operations in the same order (`crate::exact`), so the CPU and GPU records are
//! bit-identical. Here too the contract every kernel keeps, [`Kernel`] and [`TrajectoryKernel`],
//! which the engine's backends evaluate.

pub mod common;
pub mod coning;
pub mod cubic;
pub mod energy_sink;
pub mod penetration;

/// Every kernel module of the project, as its kernel assembles it (for the static checks of
/// `tests/shaders.rs`, where each `shaders/<name>.wgsl` must appear).
pub fn all_modules() -> Vec<(&'static str, String)> {
    vec![
        ("energy_sink", energy_sink::module_source()),
        ("penetration", penetration::layout::module_source()),
        ("cubic", cubic::module_source()),
        ("coning", coning::module_source()),
    ]
}

/// A closed-form kernel: its WGSL source, its per-study constants and its CPU twin.
pub trait Kernel: Sync {
    /// Name of the shader (`shaders/<name>.wgsl`) and of its Rust twin (`src/kernels/<name>.rs`
    /// or `src/kernels/<name>/mod.rs`).
    fn name(&self) -> &'static str;
    /// The complete WGSL module: generated constants, prelude, kernel.
    fn shader_source(&self) -> String;
    /// Words per sample record.
    fn record_words(&self) -> usize;
    /// The 16-word uniform for a dispatch of `count` samples from `base`.
    fn uniform(&self, base: u64, count: u32) -> [u32; 16];
    /// The bytes of the read-only storage binding (input distributions).
    fn storage(&self) -> &[u8];
    /// The design's table (binding 4, `sampling::design::table`).
    fn design(&self) -> &[u32];
    /// Given input values (binding 3) for batch evaluation; empty for sampled studies.
    fn given(&self) -> &[f32] {
        &[]
    }
    /// How many samples the kernel can evaluate: a sampled study has no end, a batch only its
    /// given rows (an index past them has no inputs to read).
    fn samples(&self) -> u64 {
        u64::MAX
    }
    /// The CPU twin: the record of sample `index`.
    fn eval_cpu(&self, index: u64, out: &mut [u32]);
    /// Records of consecutive samples from `first`, column-major: `cols[w * n + j]` is word `w`
    /// of sample `first + j`, with `n = cols.len() / record_words()`. The CPU fast path: the
    /// operations of [`Kernel::eval_cpu`] arranged across samples, and columns that the
    /// statistics read without a gather.
    fn eval_cpu_columns(&self, first: u64, cols: &mut [u32]);
}

/// A kernel that integrates one trajectory per sample, resumably: the record holds the whole
/// progress of its sample, and each call advances it by at most a budget of steps, each step a
/// pure function of the record. The finished record therefore does not depend on how the run
/// was cut into calls (`engine::trajectory` runs it on either backend).
pub trait TrajectoryKernel: Sync {
    /// Name of the shader (`shaders/<name>.wgsl`) and of its twin (`src/kernels/<name>/mod.rs`).
    fn name(&self) -> &'static str;
    /// The complete WGSL module.
    fn shader_source(&self) -> String;
    /// u32 words of one sample's input.
    fn input_words(&self) -> usize;
    /// Inputs of a few short cases for the start-up GPU self-test (none by default).
    fn self_test_inputs(&self) -> Vec<u32> {
        Vec::new()
    }
    /// u32 words of one sample's record.
    fn record_words(&self) -> usize;
    /// An upper bound on the steps the sample with this input takes (dispatch planning only).
    fn max_steps(&self, input: &[u32]) -> u64;
    /// The CPU twin, on the calling thread: runs the samples that `next` hands out (indices
    /// into `inputs`) to completion and passes each finished record to `done`. Every sample's
    /// record must be that of its WGSL invocation run in calls of `budget` steps, each call
    /// initializing an all-zero record and then taking at most `budget` steps; how the kernel
    /// schedules samples (one at a time, several in SIMD lanes) is its own affair.
    fn run_queue(
        &self,
        inputs: &[u32],
        next: &dyn Fn() -> Option<usize>,
        budget: u32,
        done: &mut dyn FnMut(usize, &[u32]),
    );
}
