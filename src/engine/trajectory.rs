//! The runner for trajectory kernels: kernels whose samples integrate an ODE for many steps, so
//! that one GPU dispatch cannot finish them (lavapipe silently leaves loops after ~65k iterations
//! per invocation, real GPUs have watchdogs).
//!
//! A [`TrajectoryKernel`]'s finished record does not depend on how the run was cut, so
//! [`run_cpu`] (rayon over samples, any budget) and [`run_gpu`] (repeated dispatches of at most
//! [`MAX_STEPS_PER_DISPATCH`] steps) give the same bits.
//!
//! GPU bindings of every trajectory kernel: 0 uniform `Params { zero, count, budget, pad }`,
//! 1 read-only inputs (`input_words` u32 per sample), 2 read-write records (`record_words` u32
//! per sample, zero before the first dispatch), 3 one `atomic<u32>` that an invocation sets when
//! its sample is not finished at the end of a dispatch.

use super::gpu::{GpuContext, WORKGROUP, read_back, staging_buffer};
use crate::error::GpuError;
use crate::kernels::TrajectoryKernel;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Most RK4 steps per invocation and dispatch (lavapipe's loop budget, with a wide margin).
pub const MAX_STEPS_PER_DISPATCH: u32 = 100;
/// Most samples per GPU chunk (each chunk has its own buffers and dispatch loop).
pub const CHUNK_SAMPLES: usize = 1 << 16;

fn check_sizes(kernel: &dyn TrajectoryKernel, inputs: &[u32], records: &[u32]) -> usize {
    let (iw, rw) = (kernel.input_words(), kernel.record_words());
    let n = inputs.len() / iw;
    assert!(
        inputs.len() == n * iw && records.len() == n * rw,
        "trajectory runner: {} input words and {} record words do not hold whole samples",
        inputs.len(),
        records.len()
    );
    n
}

/// Runs every sample to completion on the CPU, one [`TrajectoryKernel::run_queue`] on every
/// thread of the current rayon pool (wrap the call in `ThreadPool::install` to choose the thread
/// count), all drawing from one queue. `budget` is the number of steps per call; it cannot
/// change the results, and `u32::MAX` runs each sample in one call. `records` receives the
/// finished records (its old contents are discarded).
pub fn run_cpu(kernel: &dyn TrajectoryKernel, inputs: &[u32], records: &mut [u32], budget: u32) {
    let n = check_sizes(kernel, inputs, records);
    let (iw, rw) = (kernel.input_words(), kernel.record_words());
    // Longest first: the samples that finish last, when lanes and threads fall idle, are short.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(kernel.max_steps(&inputs[i * iw..(i + 1) * iw])));
    let cursor = AtomicUsize::new(0);
    let next = || order.get(cursor.fetch_add(1, Ordering::Relaxed)).copied();
    let parts = rayon::broadcast(|_| {
        let (mut ids, mut words) = (Vec::new(), Vec::new());
        kernel.run_queue(inputs, &next, budget, &mut |id, rec| {
            ids.push(id);
            words.extend_from_slice(rec);
        });
        (ids, words)
    });
    records.fill(0);
    for (ids, words) in parts {
        for (id, rec) in ids.into_iter().zip(words.chunks_exact(rw)) {
            records[id * rw..(id + 1) * rw].copy_from_slice(rec);
        }
    }
}

/// How a GPU run went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GpuRunStats {
    /// Dispatches over all chunks.
    pub dispatches: u64,
    /// Queue submissions over all chunks.
    pub submits: u64,
}

/// Options of [`run_gpu`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GpuRunOptions {
    /// Steps per dispatch, 1 to [`MAX_STEPS_PER_DISPATCH`].
    pub steps_per_dispatch: u32,
    /// Dispatches recorded into one submission, after which the host checks whether any sample
    /// is still running.
    pub dispatches_per_submit: u32,
}

impl Default for GpuRunOptions {
    fn default() -> Self {
        Self {
            steps_per_dispatch: MAX_STEPS_PER_DISPATCH,
            dispatches_per_submit: 16,
        }
    }
}

/// A compiled trajectory kernel on one device, reusable across runs.
pub struct TrajectoryPipeline {
    name: &'static str,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl TrajectoryPipeline {
    /// Compiles `kernel` on the context's device.
    pub fn new(ctx: &GpuContext, kernel: &dyn TrajectoryKernel) -> Result<Self, GpuError> {
        let device = ctx.device();
        let name = kernel.name();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(kernel.shader_source().into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(name),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader {
                kernel: name,
                message: e.to_string(),
            });
        }
        let layout = pipeline.get_bind_group_layout(0);
        Ok(Self {
            name,
            pipeline,
            layout,
        })
    }

    /// Runs every sample to completion; `records` receives the finished records (its old contents
    /// are not read: the records start from zero on the device).
    pub fn run(
        &self,
        ctx: &GpuContext,
        kernel: &dyn TrajectoryKernel,
        inputs: &[u32],
        records: &mut [u32],
        opts: GpuRunOptions,
    ) -> Result<GpuRunStats, GpuError> {
        let n = check_sizes(kernel, inputs, records);
        let (iw, rw) = (kernel.input_words(), kernel.record_words());
        let mut stats = GpuRunStats::default();
        let mut start = 0;
        while start < n {
            let m = (n - start).min(CHUNK_SAMPLES);
            let inp = &inputs[start * iw..(start + m) * iw];
            let out = &mut records[start * rw..(start + m) * rw];
            self.run_chunk(ctx, kernel, inp, out, m, opts, &mut stats)?;
            start += m;
        }
        Ok(stats)
    }

    #[expect(clippy::too_many_arguments, reason = "one chunk of `run`, private")]
    fn run_chunk(
        &self,
        ctx: &GpuContext,
        kernel: &dyn TrajectoryKernel,
        inputs: &[u32],
        out: &mut [u32],
        n: usize,
        opts: GpuRunOptions,
        stats: &mut GpuRunStats,
    ) -> Result<(), GpuError> {
        let (device, queue) = (ctx.device(), ctx.queue());
        let iw = kernel.input_words();
        let budget = opts.steps_per_dispatch.clamp(1, MAX_STEPS_PER_DISPATCH);
        let per_submit = opts.dispatches_per_submit.max(1);
        let max_steps = inputs
            .chunks_exact(iw)
            .map(|i| kernel.max_steps(i))
            .max()
            .unwrap_or(0);
        // Every sample is done after this many dispatches; one more submission shows it.
        let dispatch_bound = max_steps.div_ceil(u64::from(budget)) + 1;
        let submit_bound = dispatch_bound.div_ceil(u64::from(per_submit)) + 1;

        let storage = |label, bytes: u64, extra| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16),
                usage: wgpu::BufferUsages::STORAGE | extra,
                mapped_at_creation: false,
            })
        };
        let in_bytes = (inputs.len() * 4) as u64;
        let rec_bytes = (out.len() * 4) as u64;
        let input_buf = storage("trajectory.inputs", in_bytes, wgpu::BufferUsages::COPY_DST);
        queue.write_buffer(&input_buf, 0, bytemuck::cast_slice(inputs));
        // New buffers are zero-filled: every record starts uninitialized.
        let rec_buf = storage(
            "trajectory.records",
            rec_bytes,
            wgpu::BufferUsages::COPY_SRC,
        );
        let active_buf = storage(
            "trajectory.active",
            4,
            wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        );
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("trajectory.params"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let words: [u32; 4] = [0, n as u32, budget, 0];
        queue.write_buffer(&params, 0, bytemuck::cast_slice(&words));
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("trajectory.bind"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: input_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: rec_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: active_buf.as_entire_binding(),
                },
            ],
        });
        let groups = (n as u32).div_ceil(WORKGROUP);
        let gx = groups.clamp(1, 65_535);
        let gy = groups.div_ceil(gx).max(1);

        let mut submits = 0u64;
        loop {
            if submits >= submit_bound {
                return Err(GpuError::Device(format!(
                    "kernel '{}': samples still running after {} dispatches of {budget} steps \
                     (bound {max_steps} steps)",
                    self.name, stats.dispatches
                )));
            }
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(self.name),
            });
            enc.clear_buffer(&active_buf, 0, None);
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(self.name),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bind, &[]);
                for _ in 0..per_submit {
                    pass.dispatch_workgroups(gx, gy, 1);
                }
            }
            let mut flag = [0u32];
            let staging = staging_buffer(device, "trajectory.staging", 4);
            read_back(device, queue, enc, &active_buf, &staging, &mut flag)?;
            submits += 1;
            stats.submits += 1;
            stats.dispatches += u64::from(per_submit);
            if flag[0] == 0 {
                break;
            }
        }
        let enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("trajectory.readback"),
        });
        let staging = staging_buffer(device, "trajectory.staging", rec_bytes);
        read_back(device, queue, enc, &rec_buf, &staging, out)
    }
}

/// Compiles `kernel` and runs every sample to completion on the GPU (see [`TrajectoryPipeline`]
/// to compile once for several runs).
pub fn run_gpu(
    ctx: &mut GpuContext,
    kernel: &dyn TrajectoryKernel,
    inputs: &[u32],
    records: &mut [u32],
    opts: GpuRunOptions,
) -> Result<GpuRunStats, GpuError> {
    TrajectoryPipeline::new(ctx, kernel)?.run(ctx, kernel, inputs, records, opts)
}
