//! The wgpu backend: one context per run (adapter, device, cached pipelines), chunked
//! dispatch of a kernel over a sample range and readback of its records.
//!
//! Dispatches are kept short (at most [`CHUNK_SAMPLES`] samples each) so no driver watchdog
//! fires and buffers stay within the default binding limits.

use crate::error::GpuError;
use crate::kernels::Kernel;
use std::collections::HashMap;

/// Samples per dispatch.
pub const CHUNK_SAMPLES: u32 = 1 << 18;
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
            let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty,
                count: None,
            };
            let storage = |read_only| wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            };
            let uniform = wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            };
            // One layout for every closed-form kernel: params, distributions, records, given,
            // design.
            let layout = self
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("closed-form kernel"),
                    entries: &[
                        entry(0, uniform),
                        entry(1, storage(true)),
                        entry(2, storage(false)),
                        entry(3, storage(true)),
                        entry(4, storage(true)),
                    ],
                });
            let pl = self
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(name),
                    bind_group_layouts: &[Some(&layout)],
                    immediate_size: 0,
                });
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
        let storage = kernel.storage();
        let (device, queue) = (self.device.clone(), self.queue.clone());
        let p = self.pipeline(kernel)?;
        let max_chunk = u64::from(CHUNK_SAMPLES);
        let buf_bytes = max_chunk.min(count.max(1)) * words as u64 * 4;
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let records = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("records"),
            size: buf_bytes,
            usage,
            mapped_at_creation: false,
        });
        let staging = staging_buffer(&device, "records.staging", buf_bytes);
        // A storage binding may not be empty: pad with one zero descriptor.
        let mut storage_bytes = storage.to_vec();
        storage_bytes.resize(storage.len().max(48), 0);
        let dists = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dists"),
            size: storage_bytes.len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&dists, 0, &storage_bytes);
        let mut given_bytes = bytemuck::cast_slice::<f32, u8>(kernel.given()).to_vec();
        given_bytes.resize(given_bytes.len().max(16), 0);
        let given = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("given"),
            size: given_bytes.len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&given, 0, &given_bytes);
        let design_bytes: &[u8] = bytemuck::cast_slice(kernel.design());
        let design = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("design"),
            size: design_bytes.len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&design, 0, design_bytes);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bind"),
            layout: &p.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: dists.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: records.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: given.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: design.as_entire_binding(),
                },
            ],
        });
        let mut done = 0u64;
        while done < count {
            let n = (count - done).min(max_chunk);
            let params = kernel.uniform(start + done, n as u32);
            queue.write_buffer(&uniform, 0, bytemuck::cast_slice(&params));
            let groups = (n as u32).div_ceil(WORKGROUP);
            let gx = groups.min(65_535);
            let gy = groups.div_ceil(gx);
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(kernel.name()),
            });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(kernel.name()),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&p.pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            let dst = &mut out[(done as usize * words)..((done + n) as usize * words)];
            read_back(&device, &queue, enc, &records, &staging, dst)?;
            done += n;
        }
        Ok(())
    }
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
            timeout: None,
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
