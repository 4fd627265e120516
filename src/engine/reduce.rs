//! The statistics of a closed-form kernel's records reduced on the device, where they lie: the
//! kernel's dispatch, then `shaders/reduce.wgsl`'s tile and block passes in the same submission,
//! and only the blocks' counts and column sums come back (a few hundred bytes per 65 536
//! samples instead of the records). The host twin is `stats::reduce` with the run's scan.

use super::gpu::{
    Binding, CHUNK_SAMPLES, CHUNKS_PER_SUBMISSION, GpuContext, bind_group, compute_layout,
    dispatch, input_buffer, read_back, staging_buffer,
};
use crate::error::GpuError;
use crate::kernels::Kernel;
use crate::stats::reduce::{BLOCK_TILES, COLUMN_WORDS, TILE};

/// Most predicates a reduction counts (the shader's workgroup array).
pub const MAX_PREDICATES: usize = 64;
/// Samples per block of the reduction.
pub const REDUCE_BLOCK: u64 = (BLOCK_TILES * TILE) as u64;
/// Most samples one [`DeviceReducer::eval`] submission covers.
pub const SUBMISSION_SAMPLES: u64 = CHUNKS_PER_SUBMISSION as u64 * CHUNK_SAMPLES as u64;

/// What the device counts and sums: a descriptor of each statistics column (kind, record words,
/// constant: a record word is kind 0, a margin `model::margin::MarginWords::descriptor`), the
/// flag predicates `(all, none)` (a flag word `f` counts when `f & all == all` and
/// `f & none == 0`), and the flag bits that exclude a sample from the columns.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducePlan {
    pub columns: Vec<[u32; 8]>,
    pub predicates: Vec<(u32, u32)>,
    pub invalid: u32,
}

impl ReducePlan {
    /// Words per block of the result: the predicate counts, then each column's sums.
    pub fn block_words(&self) -> usize {
        self.predicates.len() + self.columns.len() * COLUMN_WORDS
    }

    fn table(&self) -> Vec<u32> {
        let mut t: Vec<u32> = self.columns.concat();
        t.extend(self.predicates.iter().flat_map(|&(a, n)| [a, n]));
        t.resize(t.len().max(4), 0);
        t
    }
}

/// The reduction's two passes and buffers on one device, for one plan: built once per run.
pub struct DeviceReducer {
    tiles: wgpu::ComputePipeline,
    blocks: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    plan: ReducePlan,
    table: wgpu::Buffer,
    /// One uniform per chunk of a submission.
    params: Vec<wgpu::Buffer>,
    tile_out: wgpu::Buffer,
    block_out: wgpu::Buffer,
    staging: wgpu::Buffer,
}

impl DeviceReducer {
    /// Compiles the passes on `ctx`'s device and sizes the buffers for a chunk of `plan`.
    pub fn new(ctx: &GpuContext, plan: ReducePlan) -> Result<Self, GpuError> {
        assert!(
            plan.predicates.len() <= MAX_PREDICATES,
            "{} predicates",
            plan.predicates.len()
        );
        let (device, queue) = (ctx.device(), ctx.queue());
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("reduce"),
            source: wgpu::ShaderSource::Wgsl(crate::shaders::reduction().into()),
        });
        // Params, records, plan, tile sums, block sums.
        let (read, write) = (
            Binding::Storage { read_only: true },
            Binding::Storage { read_only: false },
        );
        let (layout, pl) = compute_layout(
            device,
            "reduce",
            &[Binding::Uniform, read, read, write, write],
        );
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pl),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let (tiles, blocks) = (pipeline("tiles_main"), pipeline("blocks_main"));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader {
                kernel: "reduce",
                message: e.to_string(),
            });
        }
        let bw = plan.block_words() as u64;
        let chunk = u64::from(CHUNK_SAMPLES);
        let buffer = |label, words: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: words.max(1) * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let max_blocks = SUBMISSION_SAMPLES.div_ceil(REDUCE_BLOCK);
        Ok(Self {
            tiles,
            blocks,
            layout,
            table: input_buffer(device, queue, "plan", bytemuck::cast_slice(&plan.table())),
            params: (0..CHUNKS_PER_SUBMISSION)
                .map(|_| {
                    device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("reduce params"),
                        size: 32,
                        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    })
                })
                .collect(),
            tile_out: buffer("tile sums", chunk.div_ceil(TILE as u64) * bw),
            block_out: buffer("block sums", max_blocks * bw),
            staging: staging_buffer(device, "block sums.staging", max_blocks * bw * 4),
            plan,
        })
    }

    /// The plan it reduces by.
    pub fn plan(&self) -> &ReducePlan {
        &self.plan
    }

    /// Evaluate `count` samples of `kernel` from `start` on `ctx` and reduce them where they
    /// lie: each block of [`REDUCE_BLOCK`] samples (the last may be shorter) gives
    /// [`ReducePlan::block_words`] words, in order.
    pub fn eval(
        &self,
        ctx: &mut GpuContext,
        kernel: &dyn Kernel,
        start: u64,
        count: u64,
    ) -> Result<Vec<u32>, GpuError> {
        let (device, queue) = (ctx.device().clone(), ctx.queue().clone());
        let bw = self.plan.block_words() as u64;
        let mut out = vec![0u32; (count.div_ceil(REDUCE_BLOCK) * bw) as usize];
        let mut binds: Vec<wgpu::BindGroup> = Vec::new();
        let words = kernel.record_words() as u32;
        let per_chunk = u64::from(CHUNK_SAMPLES) / REDUCE_BLOCK;
        ctx.run_chunks(
            kernel,
            (start, count),
            CHUNKS_PER_SUBMISSION,
            |enc, records, slot, _, n| {
                if binds.len() <= slot {
                    let p = &self.params[slot];
                    let all = [p, records, &self.table, &self.tile_out, &self.block_out];
                    binds.push(bind_group(&device, &self.layout, &all));
                }
                let tiles = n.div_ceil(TILE as u64) as u32;
                let blocks = n.div_ceil(REDUCE_BLOCK) as u32;
                let uniform: [u32; 8] = [
                    0,
                    n as u32,
                    words,
                    self.plan.columns.len() as u32,
                    self.plan.predicates.len() as u32,
                    self.plan.invalid,
                    tiles,
                    slot as u32 * per_chunk as u32,
                ];
                queue.write_buffer(&self.params[slot], 0, bytemuck::cast_slice(&uniform));
                dispatch(enc, "reduce tiles", &self.tiles, &binds[slot], tiles);
                dispatch(enc, "reduce blocks", &self.blocks, &binds[slot], blocks);
            },
            |_, enc, _, done| {
                let blocks = (done.start / REDUCE_BLOCK)..done.end.div_ceil(REDUCE_BLOCK);
                let dst = &mut out[(blocks.start * bw) as usize..(blocks.end * bw) as usize];
                read_back(&device, &queue, enc, &self.block_out, &self.staging, dst)
            },
        )?;
        ctx.add_read_back((out.len() * 4) as u64);
        Ok(out)
    }
}
