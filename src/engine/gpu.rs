//! The wgpu backend: one context per run (adapter, device, cached pipelines), chunked
//! dispatch of a kernel over a sample range and readback of its records.
//!
//! Dispatches are kept short (at most [`CHUNK_SAMPLES`] samples each) so no driver watchdog
//! fires and buffers stay within the default binding limits.

use crate::error::GpuError;
use crate::kernels::Kernel;
use std::collections::HashMap;
use std::ops::Range;

/// Samples per dispatch.
pub const CHUNK_SAMPLES: u32 = 1 << 18;
/// Chunks encoded into one submission where nothing comes back between them (the device
/// reduction, the kernel-only bench): 4 Mi samples, a few milliseconds of a large GPU, between
/// host waits.
pub const CHUNKS_PER_SUBMISSION: usize = 16;
/// How long the host waits for one submission before it calls the device lost (a run then goes
/// on on the CPU): far above any submission's time, even on a software driver.
pub const SUBMISSION_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(300);
/// Workgroup size of every kernel (`@workgroup_size(64)` in the shaders).
pub const WORKGROUP: u32 = 64;

/// Which adapters may be chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdapterPolicy {
    /// Real GPUs only (`--backend auto`): a software adapter is never picked silently.
    HardwareOnly,
    /// Any adapter, real GPUs first (`--backend gpu`), so the software driver runs in CI.
    Any,
}

/// Adapter name, type and driver, recorded in every output.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct AdapterDescription {
    pub name: String,
    pub device_type: String,
    pub backend: String,
    pub driver: String,
}

struct Pipeline {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

/// A GPU device with the pipelines built so far.
pub struct GpuContext {
    device: wgpu::Device,
    queue: wgpu::Queue,
    description: AdapterDescription,
    pipelines: HashMap<&'static str, Pipeline>,
    bytes_read_back: u64,
}

fn rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// Every adapter wgpu finds, in its order.
fn enumerate() -> Vec<wgpu::Adapter> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
}

fn describe(info: &wgpu::AdapterInfo) -> AdapterDescription {
    AdapterDescription {
        name: info.name.clone(),
        device_type: format!("{:?}", info.device_type),
        backend: format!("{:?}", info.backend),
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string(),
    }
}

impl GpuContext {
    /// Open the best adapter allowed by `policy`.
    pub fn new(policy: AdapterPolicy) -> Result<Self, GpuError> {
        Self::open(policy, None)
    }

    /// The adapters of this machine, in the order `--adapter INDEX` counts them.
    pub fn adapters() -> Vec<AdapterDescription> {
        enumerate()
            .iter()
            .map(|a| describe(&a.get_info()))
            .collect()
    }

    /// Open the adapter `pick` names (an index in [`GpuContext::adapters`] or a part of a name,
    /// any case), whatever `policy` says: it was asked for; without `pick`, the best adapter
    /// allowed by `policy`.
    pub fn open(policy: AdapterPolicy, pick: Option<&str>) -> Result<Self, GpuError> {
        let mut adapters = enumerate();
        let seen: Vec<String> = adapters
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?}, {:?})", i.name, i.device_type, i.backend)
            })
            .collect();
        let seen = if seen.is_empty() {
            "none".into()
        } else {
            seen.join("; ")
        };
        if let Some(pick) = pick {
            let at = match pick.parse::<usize>() {
                Ok(i) => (i < adapters.len()).then_some(i),
                Err(_) => {
                    let want = pick.to_lowercase();
                    adapters
                        .iter()
                        .position(|a| a.get_info().name.to_lowercase().contains(&want))
                }
            };
            let Some(at) = at else {
                return Err(GpuError::AdapterNotFound {
                    pick: pick.to_string(),
                    seen,
                });
            };
            let adapter = adapters.swap_remove(at);
            return Self::on(adapter);
        }
        adapters.retain(|a| {
            policy == AdapterPolicy::Any || a.get_info().device_type != wgpu::DeviceType::Cpu
        });
        // Prefer Vulkan among equals: it is the backend the twins were proven on.
        adapters.sort_by_key(|a| {
            let i = a.get_info();
            (
                rank(i.device_type),
                u8::from(i.backend != wgpu::Backend::Vulkan),
            )
        });
        let Some(adapter) = adapters.into_iter().next() else {
            return Err(GpuError::NoAdapter {
                seen,
                policy: match policy {
                    AdapterPolicy::HardwareOnly => "hardware GPUs only",
                    AdapterPolicy::Any => "any adapter",
                },
            });
        };
        Self::on(adapter)
    }

    /// A context on `adapter`.
    fn on(adapter: wgpu::Adapter) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let required_limits = wgpu::Limits {
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            ..wgpu::Limits::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("dispersion"),
            required_limits,
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        let description = describe(&info);
        Ok(Self {
            device,
            queue,
            description,
            pipelines: HashMap::new(),
            bytes_read_back: 0,
        })
    }

    /// The device, for runners outside this module (trajectory kernels).
    pub(crate) fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue of [`Self::device`].
    pub(crate) fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The adapter in use.
    pub fn description(&self) -> &AdapterDescription {
        &self.description
    }

    /// Whether the adapter is a software rasterizer (lavapipe, llvmpipe, WARP).
    pub fn is_software(&self) -> bool {
        self.description.device_type == "Cpu"
    }

    fn pipeline(&mut self, kernel: &dyn Kernel) -> Result<&Pipeline, GpuError> {
        let name = kernel.name();
        if !self.pipelines.contains_key(name) {
            let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let module = self
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(name),
                    source: wgpu::ShaderSource::Wgsl(kernel.shader_source().into()),
                });
            // One layout for every closed-form kernel: params, distributions, records, given,
            // design.
            let (layout, pl) = compute_layout(
                &self.device,
                name,
                &[
                    Binding::Uniform,
                    Binding::Storage { read_only: true },
                    Binding::Storage { read_only: false },
                    Binding::Storage { read_only: true },
                    Binding::Storage { read_only: true },
                ],
            );
            let pipeline = self
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(name),
                    layout: Some(&pl),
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
            self.pipelines.insert(name, Pipeline { pipeline, layout });
        }
        Ok(&self.pipelines[name])
    }

    /// Evaluate `count` samples from `start` into `out` (`count * record_words` words).
    pub fn eval(
        &mut self,
        kernel: &dyn Kernel,
        start: u64,
        count: u64,
        out: &mut [u32],
    ) -> Result<(), GpuError> {
        let words = kernel.record_words();
        let max_chunk = u64::from(CHUNK_SAMPLES).min(count.max(1));
        let staging = staging_buffer(
            &self.device,
            "records.staging",
            max_chunk * words as u64 * 4,
        );
        let mut read = 0u64;
        self.run_chunks(
            kernel,
            (start, count),
            1,
            |_, _, _, _, _| {},
            |gpu, enc, records, done| {
                let dst = &mut out[(done.start as usize * words)..(done.end as usize * words)];
                read += (dst.len() * 4) as u64;
                read_back(&gpu.device, &gpu.queue, enc, records, &staging, dst)
            },
        )?;
        self.bytes_read_back += read;
        Ok(())
    }

    /// Evaluate `count` samples from `start` and leave the records on the device (the bench's
    /// kernel-only rate), [`CHUNKS_PER_SUBMISSION`] chunks to a submission.
    pub fn eval_in_place(
        &mut self,
        kernel: &dyn Kernel,
        start: u64,
        count: u64,
    ) -> Result<(), GpuError> {
        self.run_chunks(
            kernel,
            (start, count),
            CHUNKS_PER_SUBMISSION,
            |_, _, _, _, _| {},
            |gpu, enc, _, _| {
                let submission = gpu.queue.submit([enc.finish()]);
                gpu.device
                    .poll(wgpu::PollType::Wait {
                        submission_index: Some(submission),
                        timeout: Some(SUBMISSION_TIMEOUT),
                    })
                    .map(drop)
                    .map_err(|e| GpuError::Device(e.to_string()))
            },
        )
    }

    /// Bytes copied back to the host by this context's closed-form dispatches.
    pub fn bytes_read_back(&self) -> u64 {
        self.bytes_read_back
    }

    /// Counts `bytes` more read back.
    pub(crate) fn add_read_back(&mut self, bytes: u64) {
        self.bytes_read_back += bytes;
    }

    /// Dispatch `kernel` over `count` samples from `start` in chunks of at most
    /// [`CHUNK_SAMPLES`], `per_submission` chunks to a command buffer: after each chunk's
    /// dispatch `encode` gets the encoder, the records buffer, the chunk's slot in the
    /// submission and its offset and size (what it encodes runs before the next chunk
    /// overwrites the records); after each group `submit` gets the encoder to submit and the
    /// group's sample offsets.
    pub(crate) fn run_chunks(
        &mut self,
        kernel: &dyn Kernel,
        (start, count): (u64, u64),
        per_submission: usize,
        mut encode: impl FnMut(&mut wgpu::CommandEncoder, &wgpu::Buffer, usize, u64, u64),
        mut submit: impl FnMut(
            &Self,
            wgpu::CommandEncoder,
            &wgpu::Buffer,
            Range<u64>,
        ) -> Result<(), GpuError>,
    ) -> Result<(), GpuError> {
        let words = kernel.record_words();
        let storage = kernel.storage();
        let (device, queue) = (self.device.clone(), self.queue.clone());
        let p = self.pipeline(kernel)?;
        let (pipeline, layout) = (p.pipeline.clone(), p.layout.clone());
        let max_chunk = u64::from(CHUNK_SAMPLES);
        let buf_bytes = max_chunk.min(count.max(1)) * words as u64 * 4;
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let records = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("records"),
            size: buf_bytes,
            usage,
            mapped_at_creation: false,
        });
        // A storage binding may not be empty: pad with one zero descriptor.
        let mut storage_bytes = storage.to_vec();
        storage_bytes.resize(storage.len().max(48), 0);
        let dists = input_buffer(&device, &queue, "dists", &storage_bytes);
        let mut given_bytes = bytemuck::cast_slice::<f32, u8>(kernel.given()).to_vec();
        given_bytes.resize(given_bytes.len().max(16), 0);
        let given = input_buffer(&device, &queue, "given", &given_bytes);
        let design = input_buffer(
            &device,
            &queue,
            "design",
            bytemuck::cast_slice(kernel.design()),
        );
        // One uniform per chunk of a submission: a queued write lands before the whole
        // submission runs.
        let slots = per_submission.clamp(1, count.div_ceil(max_chunk).max(1) as usize);
        let uniforms: Vec<(wgpu::Buffer, wgpu::BindGroup)> = (0..slots)
            .map(|_| {
                let u = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("params"),
                    size: 64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let bind = bind_group(&device, &layout, &[&u, &dists, &records, &given, &design]);
                (u, bind)
            })
            .collect();
        let mut done = 0u64;
        while done < count {
            let first = done;
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(kernel.name()),
            });
            for (slot, (uniform, bind)) in uniforms.iter().enumerate() {
                if done == count {
                    break;
                }
                let n = (count - done).min(max_chunk);
                let params = kernel.uniform(start + done, n as u32);
                queue.write_buffer(uniform, 0, bytemuck::cast_slice(&params));
                let groups = (n as u32).div_ceil(WORKGROUP);
                dispatch(&mut enc, kernel.name(), &pipeline, bind, groups);
                encode(&mut enc, &records, slot, done, n);
                done += n;
            }
            submit(self, enc, &records, first..done)?;
        }
        Ok(())
    }
}

/// A binding of a compute layout: the uniform, or a storage buffer.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Binding {
    Uniform,
    Storage { read_only: bool },
}

/// The bind group layout of `bindings` (at 0, 1, ...) and the pipeline layout of it alone.
pub(crate) fn compute_layout(
    device: &wgpu::Device,
    label: &str,
    bindings: &[Binding],
) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match *b {
                    Binding::Uniform => wgpu::BufferBindingType::Uniform,
                    Binding::Storage { read_only } => {
                        wgpu::BufferBindingType::Storage { read_only }
                    }
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    (layout, pl)
}

/// A read-only storage buffer holding `bytes`.
pub(crate) fn input_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    bytes: &[u8],
) -> wgpu::Buffer {
    let b = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.len() as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&b, 0, bytes);
    b
}

/// A bind group of `buffers` at bindings 0, 1, ... of `layout`.
pub(crate) fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout,
        entries: &entries,
    })
}

/// Encodes `groups` workgroups of `pipeline` (over a second dimension past 65 535).
pub(crate) fn dispatch(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    groups: u32,
) {
    let gx = groups.clamp(1, 65_535);
    let gy = groups.div_ceil(gx).max(1);
    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind, &[]);
    pass.dispatch_workgroups(gx, gy, 1);
}

/// A buffer of `bytes` that the GPU copies into and the host maps for reading.
pub(crate) fn staging_buffer(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Submits `enc` with a copy of the first `dst.len()` words of `src` into `staging` appended,
/// waits for it and copies the words into `dst`: the readback of every GPU path.
pub(crate) fn read_back(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut enc: wgpu::CommandEncoder,
    src: &wgpu::Buffer,
    staging: &wgpu::Buffer,
    dst: &mut [u32],
) -> Result<(), GpuError> {
    let bytes = (dst.len() * 4) as u64;
    enc.copy_buffer_to_buffer(src, 0, staging, 0, bytes);
    let submission = queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: Some(SUBMISSION_TIMEOUT),
        })
        .map_err(|e| GpuError::Device(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Device(e.to_string()))?
        .map_err(|e| GpuError::Device(e.to_string()))?;
    {
        let view = staging
            .get_mapped_range(0..bytes)
            .map_err(|e| GpuError::Device(e.to_string()))?;
        dst.copy_from_slice(bytemuck::cast_slice(&view));
    }
    staging.unmap();
    Ok(())
}
