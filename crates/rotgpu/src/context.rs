//! Device acquisition, kept apart from the work so callers and tests can
//! inject a device: [`GpuContext::new`] finds an adapter (respecting
//! `WGPU_BACKEND`, `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF`);
//! [`GpuContext::from_device`] wraps a device the caller already has.
//! Pipelines and the bind-group layout are created once here and reused by
//! every batch ([`crate::batch`]).

use crate::GpuError;
use std::sync::Mutex;

/// Which kernel computes `R p + t`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// R = S·S formed once per dispatch in f64, applied as a 3×4 matrix
    /// (9 multiply-adds a point). The default: it measured faster.
    #[default]
    Matrix,
    /// Diamond's S applied twice to (x, y, z, 1) per point (SPEC.md §6).
    DiamondSS,
}

/// The WGSL source of the transform kernels.
pub const TRANSFORM_WGSL: &str = include_str!("shaders/transform.wgsl");

/// Invocations per workgroup (the shaders' `@workgroup_size`).
pub const WORKGROUP_SIZE: u32 = 256;

/// Points one invocation moves (three vec4 loads hold four packed points).
pub const POINTS_PER_THREAD: usize = 4;

/// Bytes of one packed xyz f32 point.
pub const POINT_BYTES: u64 = 12;

/// A wgpu device with the transform pipelines, ready for batches.
pub struct GpuContext {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    pub(crate) layout: wgpu::BindGroupLayout,
    pipeline_matrix: wgpu::ComputePipeline,
    pipeline_ss: wgpu::ComputePipeline,
    pub(crate) chunk_points: usize,
    pub(crate) max_row_groups: u32,
    pub(crate) slots: Mutex<crate::batch::Slots>,
    /// Map the storage buffers themselves (host-visible memory: CPU and
    /// integrated adapters with `MAPPABLE_PRIMARY_BUFFERS`) instead of
    /// copying through staging buffers.
    pub(crate) mapped_io: bool,
    /// The f64 kernel, on devices with `SHADER_F64`.
    pub(crate) f64_pipeline: Option<crate::f64_kernel::F64Pipeline>,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.info.name)
            .field("backend", &self.info.backend)
            .field("chunk_points", &self.chunk_points)
            .finish_non_exhaustive()
    }
}

impl GpuContext {
    /// Finds an adapter and creates a device (blocking).
    ///
    /// `WGPU_BACKEND` restricts the backends (e.g. `vulkan`),
    /// `WGPU_ADAPTER_NAME` picks the first adapter whose name contains the
    /// value (case-insensitive), `WGPU_POWER_PREF` (`low`/`high`) the
    /// preference otherwise.
    ///
    /// # Errors
    /// [`GpuError::NoAdapter`] (with install advice),
    /// [`GpuError::AdapterNotFound`] or [`GpuError::RequestDevice`].
    pub fn new() -> Result<Self, GpuError> {
        pollster::block_on(Self::new_async())
    }

    /// As [`GpuContext::new`], async.
    ///
    /// # Errors
    /// As [`GpuContext::new`].
    pub async fn new_async() -> Result<Self, GpuError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
            let adapters = instance.enumerate_adapters(backends).await;
            let needle = wanted.to_lowercase();
            let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
            adapters
                .into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&needle))
                .ok_or(GpuError::AdapterNotFound {
                    wanted,
                    available: names,
                })?
        } else {
            instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env()
                        .unwrap_or(wgpu::PowerPreference::HighPerformance),
                    ..Default::default()
                })
                .await
                .map_err(|_| GpuError::NoAdapter {
                    backends: format!("{backends:?}"),
                })?
        };
        let info = adapter.get_info();
        // On memory the CPU can see (lavapipe, integrated GPUs) the storage
        // buffers can be mapped directly, saving a copy each way.
        let unified = matches!(
            info.device_type,
            wgpu::DeviceType::Cpu | wgpu::DeviceType::IntegratedGpu
        );
        let mappable = wgpu::Features::MAPPABLE_PRIMARY_BUFFERS;
        let mut required_features = if unified && adapter.features().contains(mappable) {
            mappable
        } else {
            wgpu::Features::empty()
        };
        if adapter.features().contains(wgpu::Features::SHADER_F64) {
            required_features |= wgpu::Features::SHADER_F64;
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("rotgpu"),
                required_features,
                required_limits: adapter.limits(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| GpuError::RequestDevice {
                adapter: info.name.clone(),
                message: e.to_string(),
            })?;
        Ok(Self::from_device(device, queue, info))
    }

    /// Wraps a device and queue the caller already has (its limits decide
    /// the chunk size).
    #[must_use]
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        let limits = device.limits();
        use wgpu::BufferBindingType as B;
        let (layout, [pipeline_matrix, pipeline_ss]) = build_pipelines(
            &device,
            "transform.wgsl",
            TRANSFORM_WGSL,
            &[
                B::Uniform,
                B::Storage { read_only: true },
                B::Storage { read_only: true },
                B::Storage { read_only: false },
                B::Storage { read_only: true },
            ],
            ["transform_matrix", "transform_ss"],
        );
        let chunk_points = max_chunk_points(&limits);
        let max_row_groups = limits.max_compute_workgroups_per_dimension;
        let f64_pipeline = device
            .features()
            .contains(wgpu::Features::SHADER_F64)
            .then(|| crate::f64_kernel::F64Pipeline::new(&device));
        let mapped_io = device
            .features()
            .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS)
            && matches!(
                info.device_type,
                wgpu::DeviceType::Cpu | wgpu::DeviceType::IntegratedGpu
            );
        Self {
            device,
            queue,
            info,
            limits,
            layout,
            pipeline_matrix,
            pipeline_ss,
            chunk_points,
            max_row_groups,
            slots: Mutex::new(crate::batch::Slots::default()),
            mapped_io,
            f64_pipeline,
        }
    }

    /// Caps the points per chunk (rounded down to a whole workgroup, at
    /// least one), e.g. so tests run the multi-chunk path on small arrays.
    /// It can only lower the limit that the device allows.
    #[must_use]
    pub fn with_chunk_points(mut self, points: usize) -> Self {
        let wg = WORKGROUP_SIZE as usize;
        let p = (points / wg).max(1) * wg;
        self.chunk_points = p.min(max_chunk_points(&self.limits));
        self
    }

    /// Caps the workgroups in one row of a dispatch (at least 1), so the
    /// 2-D dispatch path runs on small arrays; the device limit is the default.
    #[must_use]
    pub fn with_max_row_groups(mut self, groups: u32) -> Self {
        self.max_row_groups = groups.clamp(1, self.limits.max_compute_workgroups_per_dimension);
        self
    }

    /// Uses staging buffers even where the storage buffers could be mapped
    /// (to compare the two transfer paths).
    #[must_use]
    pub const fn with_staging_transfers(mut self) -> Self {
        self.mapped_io = false;
        self
    }

    /// `true` when batches map the storage buffers directly.
    #[must_use]
    pub const fn maps_storage_buffers(&self) -> bool {
        self.mapped_io
    }

    /// The adapter's name (e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`).
    #[must_use]
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }
    /// Everything the adapter says about itself.
    #[must_use]
    pub const fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }
    /// The device limits in force.
    #[must_use]
    pub const fn limits(&self) -> &wgpu::Limits {
        &self.limits
    }
    /// Points per chunk: one storage binding (and one buffer) holds a chunk.
    #[must_use]
    pub const fn chunk_points(&self) -> usize {
        self.chunk_points
    }
    /// The wgpu device.
    #[must_use]
    pub const fn device(&self) -> &wgpu::Device {
        &self.device
    }
    /// The wgpu queue.
    #[must_use]
    pub const fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }
    pub(crate) const fn pipeline(&self, kernel: Kernel) -> &wgpu::ComputePipeline {
        match kernel {
            Kernel::Matrix => &self.pipeline_matrix,
            Kernel::DiamondSS => &self.pipeline_ss,
        }
    }
}

/// Largest whole-workgroup chunk whose packed f32 points fit one storage
/// binding and one buffer.
#[must_use]
pub fn max_chunk_points(limits: &wgpu::Limits) -> usize {
    chunk_limit(limits, POINT_BYTES)
}

/// Largest whole-workgroup count of `point_bytes`-byte points that fits one
/// storage binding and one buffer.
pub(crate) fn chunk_limit(limits: &wgpu::Limits, point_bytes: u64) -> usize {
    let bytes = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    let points = bytes / point_bytes;
    let wg = u64::from(WORKGROUP_SIZE);
    usize::try_from((points / wg).max(1) * wg).unwrap_or(usize::MAX)
}

/// An uninitialised buffer of `size` bytes.
pub(crate) fn buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage,
        mapped_at_creation: false,
    })
}

/// A bind group binding `buffers[i]`, whole, at binding `i`.
pub(crate) fn bind_buffers(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = (0u32..)
        .zip(buffers)
        .map(|(binding, b)| wgpu::BindGroupEntry {
            binding,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// A bind-group layout whose binding `i` is a buffer of type `bindings[i]`,
/// and one compute pipeline per entry point of the WGSL `source`.
pub(crate) fn build_pipelines<const N: usize>(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    bindings: &[wgpu::BufferBindingType],
    entries: [&str; N],
) -> (wgpu::BindGroupLayout, [wgpu::ComputePipeline; N]) {
    let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = (0u32..)
        .zip(bindings)
        .map(|(binding, ty)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: *ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &layout_entries,
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipelines = entries.map(|entry| {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        })
    });
    (layout, pipelines)
}

#[cfg(test)]
mod tests {
    use super::TRANSFORM_WGSL;
    use wgpu::naga;

    /// Parses and validates the shader with no optional capabilities: no GPU
    /// needed.
    #[test]
    fn transform_shader_validates_with_naga() {
        let module = naga::front::wgsl::parse_str(TRANSFORM_WGSL).expect("WGSL parses");
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .expect("WGSL validates");
        let entries: Vec<_> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(entries, ["transform_matrix", "transform_ss"]);
        for e in &module.entry_points {
            assert_eq!(e.workgroup_size, [super::WORKGROUP_SIZE, 1, 1]);
        }
        drop(info);
    }
}
