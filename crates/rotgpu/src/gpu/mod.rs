//! The GPU side: one [`GpuContext`] built once (device, queue, every
//! pipeline, the chunk-buffer pools), and one file per job, each reading
//! top to bottom as upload → dispatch → download → check:
//!
//! * `stream.rs` — host points through the device in chunks of one storage
//!   binding, double-buffered (single, ensemble, grouped; f32 and f64);
//! * `resident.rs` — [`DeviceCoords`]: coordinates kept on the device,
//!   transformed (chained transforms composed on the host), expanded by
//!   K operators, downloaded on request;
//! * `align.rs` — trajectory alignment: per-frame correlation sums by
//!   workgroup reductions, the 4×4 eigenproblem per frame on the host
//!   (rotcore's QCP), all frames moved in one pass;
//! * `rmsd_matrix.rs` — the all-pairs correlation matrices by tiles in
//!   workgroup memory, one QCP eigenvalue per pair on the host.
//!
//! `buffers.rs` holds the wgpu helpers they share.

mod align;
mod buffers;
mod resident;
mod rmsd_matrix;
mod stream;

pub use resident::DeviceCoords;

use crate::verify::Bound;
use crate::{DeviceFailure, GpuError};
use buffers::{build_shader, chunk_limit, uniform_then_storage, ChunkPool, Shader, WORKGROUP_SIZE};
use std::sync::{mpsc, Mutex};

/// The WGSL sources, each validated by naga in this module's tests; the
/// structs several of them share (`Transform`, `StreamParams`) are in
/// `shaders/prologue.wgsl`, prepended to each.
mod wgsl {
    /// The source of `shaders/$name`, after the prologue.
    macro_rules! shader {
        ($($name:literal),+) => {
            concat!(
                include_str!("shaders/prologue.wgsl"),
                $(include_str!(concat!("shaders/", $name))),+
            )
        };
    }
    /// `transform_matrix`, `transform_ss` and their `_grouped` twins on
    /// resident packed f32 points (a storage buffer).
    pub const TRANSFORM: &str = shader!("transform_input_buffer.wgsl", "transform.wgsl");
    /// The same kernels on streamed chunks, read through a texture.
    pub const TRANSFORM_STREAM: &str = shader!("transform_input_texture.wgsl", "transform.wgsl");
    /// `transform_f64`: chunks of packed f64 points (`SHADER_F64`).
    pub const TRANSFORM_F64: &str = shader!("transform_f64.wgsl");
    /// `blocks`: block k of the output is operator k of the input (expansion)
    /// or of block k of the input (moving frames).
    pub const BLOCKS: &str = shader!("blocks.wgsl");
    /// `frame_sums`: per-frame correlation sums against a reference.
    pub const ALIGN: &str = shader!("align.wgsl");
    /// `pair_sums`: correlation matrices of all pairs of frames, by tiles.
    pub const RMSD: &str = shader!("rmsd.wgsl");
}

/// Which kernel computes `R p + t`.
///
/// # Examples
///
/// ```
/// use rotgpu::{Bound, Kernel};
/// // Each kernel names the bound its results are held to.
/// assert_eq!(Kernel::Matrix.bound(), Bound::Matrix);
/// assert_eq!(Kernel::DiamondSS.bound(), Bound::Homogeneous);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// R = S·S formed once per dispatch in f64, applied as a 3×4 matrix
    /// (9 multiply-adds a point). The default: it measured faster.
    #[default]
    Matrix,
    /// Diamond's S applied twice to (x, y, z, 1) per point (docs/SPEC.md §6).
    DiamondSS,
}

impl Kernel {
    /// The error bound this kernel's results are held to.
    #[must_use]
    pub const fn bound(self) -> Bound {
        match self {
            Self::Matrix => Bound::Matrix,
            Self::DiamondSS => Bound::Homogeneous,
        }
    }
}

/// Points one invocation of `transform.wgsl` moves (three vec4 loads hold
/// four packed points). Its plain entry points move whole quads: input and
/// output hold a multiple of four points.
const POINTS_PER_THREAD: usize = 4;

/// The entry points of `transform.wgsl`, in pipeline order: index
/// `kernel + 2 · grouped` ([`transform_pipeline`]).
const TRANSFORM_ENTRIES: [&str; 4] = [
    "transform_matrix",
    "transform_ss",
    "transform_matrix_grouped",
    "transform_ss_grouped",
];

/// Index in [`TRANSFORM_ENTRIES`] of `kernel`, grouped or not.
fn transform_pipeline(kernel: Kernel, grouped: bool) -> usize {
    usize::from(kernel == Kernel::DiamondSS) + 2 * usize::from(grouped)
}

/// Bytes of one packed xyz f32 / f64 point.
const POINT_BYTES: u64 = 12;
const POINT64_BYTES: u64 = 24;

/// Every pipeline of the crate, compiled once.
struct Pipelines {
    /// [`TRANSFORM_ENTRIES`] on resident points.
    stream: Shader<4>,
    /// The same on streamed chunks, their input a texture.
    stream_texture: Shader<4>,
    /// `transform_f64`, on devices with `SHADER_F64`.
    stream_f64: Option<Shader<1>>,
    blocks: Shader<1>,
    align: Shader<1>,
    rmsd: Shader<1>,
}

impl Pipelines {
    fn new(device: &wgpu::Device) -> Self {
        // params, transforms, input, output, groups.
        let stream_bindings = uniform_then_storage(&[false, false, true, false]);
        Self {
            stream: build_shader(
                device,
                "transform.wgsl",
                wgsl::TRANSFORM,
                &stream_bindings,
                TRANSFORM_ENTRIES,
            ),
            stream_texture: build_shader(
                device,
                "transform.wgsl (texture input)",
                wgsl::TRANSFORM_STREAM,
                &buffers::texture_input(stream_bindings.clone(), 2),
                TRANSFORM_ENTRIES,
            ),
            stream_f64: device
                .features()
                .contains(wgpu::Features::SHADER_F64)
                .then(|| {
                    build_shader(
                        device,
                        "transform_f64.wgsl",
                        wgsl::TRANSFORM_F64,
                        &stream_bindings,
                        ["transform_f64"],
                    )
                }),
            blocks: build_shader(
                device,
                "blocks.wgsl",
                wgsl::BLOCKS,
                &uniform_then_storage(&[false, false, true]),
                ["blocks"],
            ),
            align: build_shader(
                device,
                "align.wgsl",
                wgsl::ALIGN,
                &uniform_then_storage(&[false, false, true]),
                ["frame_sums"],
            ),
            rmsd: build_shader(
                device,
                "rmsd.wgsl",
                wgsl::RMSD,
                &uniform_then_storage(&[false, true]),
                ["pair_sums"],
            ),
        }
    }
}

/// A wgpu device with every pipeline, ready for jobs.
pub struct GpuContext {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    pipelines: Pipelines,
    chunk_points: usize,
    max_row_groups: u32,
    pool: Mutex<ChunkPool>,
    pool_f64: Mutex<ChunkPool>,
    /// The input texture of resident passes on software adapters (see
    /// `resident.rs`), kept and grown like the chunk buffers.
    resident_texture: Mutex<Option<buffers::InputTexture>>,
    /// Map the storage buffers themselves (host-visible memory: CPU and
    /// integrated adapters with `MAPPABLE_PRIMARY_BUFFERS`) instead of
    /// copying through staging buffers.
    mapped_io: bool,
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
    /// the chunk size), e.g. a renderer's or a simulation's.
    #[must_use]
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        let limits = device.limits();
        let pipelines = Pipelines::new(&device);
        let mapped_io = device
            .features()
            .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS)
            && matches!(
                info.device_type,
                wgpu::DeviceType::Cpu | wgpu::DeviceType::IntegratedGpu
            );
        Self {
            chunk_points: stream_chunk_limit(&limits),
            max_row_groups: limits.max_compute_workgroups_per_dimension,
            device,
            queue,
            info,
            limits,
            pipelines,
            pool: Mutex::new(ChunkPool::new(POINT_BYTES, true)),
            pool_f64: Mutex::new(ChunkPool::new(POINT64_BYTES, false)),
            resident_texture: Mutex::new(None),
            mapped_io,
        }
    }

    /// Caps the points per chunk (rounded down to a whole workgroup, at
    /// least one), e.g. so tests run the multi-chunk path on small arrays.
    /// It can only lower the limit that the device allows.
    #[must_use]
    pub fn with_chunk_points(mut self, points: usize) -> Self {
        let wg = WORKGROUP_SIZE as usize;
        let p = (points / wg).max(1) * wg;
        self.chunk_points = p.min(stream_chunk_limit(&self.limits));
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

    /// Treats the device as lacking `SHADER_F64`, so f64 work takes the
    /// f32-offset path (to test and compare it on any device).
    #[must_use]
    pub fn without_shader_f64(mut self) -> Self {
        self.pipelines.stream_f64 = None;
        self
    }

    /// `true` when chunks map the storage buffers directly.
    #[must_use]
    pub const fn maps_storage_buffers(&self) -> bool {
        self.mapped_io
    }

    /// `true` for a software adapter (`DeviceType::Cpu`: lavapipe/llvmpipe,
    /// SwiftShader, WARP), which runs on the same cores as the CPU path.
    #[must_use]
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// `true` when the device runs the f64 kernel (`SHADER_F64`).
    #[must_use]
    pub const fn has_f64(&self) -> bool {
        self.pipelines.stream_f64.is_some()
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
    /// f32 points per chunk: one storage binding (and one buffer) holds a chunk.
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

    /// Workgroup counts of a 2-D dispatch over `n` items.
    fn dispatch_size(&self, n: usize, per_thread: usize) -> Result<(u32, u32), GpuError> {
        buffers::dispatch_size(
            n,
            per_thread,
            self.max_row_groups,
            self.limits.max_compute_workgroups_per_dimension,
        )
    }

    /// A command encoder holding one dispatch of `pipeline`.
    fn encode_dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        bind: &wgpu::BindGroup,
        groups: (u32, u32),
    ) -> wgpu::CommandEncoder {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        record_dispatch(&mut enc, pipeline, bind, groups);
        enc
    }

    /// Waits until `submission` has run.
    fn wait(&self, submission: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| DeviceFailure::from(e).into())
    }

    /// Waits for `submission` and the mapping of `buffer`, copies `bytes`
    /// into `output` and unmaps.
    fn read_back(
        &self,
        buffer: &wgpu::Buffer,
        bytes: u64,
        submission: wgpu::SubmissionIndex,
        done: &mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
        output: &mut [u8],
    ) -> Result<(), GpuError> {
        self.wait(submission)?;
        done.recv()
            .map_err(|_| DeviceFailure::MappingDropped)?
            .map_err(DeviceFailure::from)?;
        let copied = buffer
            .slice(..bytes)
            .get_mapped_range()
            .map(|view| output.copy_from_slice(&view))
            .map_err(|e| DeviceFailure::from(e).into());
        buffer.unmap();
        copied
    }

    /// Copies `bytes` of `src` (a storage buffer with `COPY_SRC`) into a
    /// fresh staging buffer and reads them back.
    fn download_bytes(&self, src: &wgpu::Buffer, output: &mut [u8]) -> Result<(), GpuError> {
        self.download_range(src, 0, output)
    }

    /// [`GpuContext::download_bytes`] from byte `offset` of `src` (a
    /// multiple of 4, as is `output.len()`).
    fn download_range(
        &self,
        src: &wgpu::Buffer,
        offset: u64,
        output: &mut [u8],
    ) -> Result<(), GpuError> {
        let bytes = output.len() as u64;
        if bytes == 0 {
            return Ok(());
        }
        let staging = buffers::buffer(
            &self.device,
            "staging",
            bytes.next_multiple_of(4),
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(src, offset, &staging, 0, bytes);
        let submission = self.queue.submit(Some(enc.finish()));
        let done = buffers::map_read(&staging, bytes);
        self.read_back(&staging, bytes, submission, &done, output)
    }

    /// Copies `data` into an idle `MAP_WRITE` storage buffer through a
    /// mapping (its previous use has completed: the chunk that used it was
    /// read back before this one was queued).
    fn write_mapped(&self, buffer: &wgpu::Buffer, data: &[u8]) -> Result<(), GpuError> {
        const DEADLINE_S: u64 = 60;
        let bytes = data.len() as u64;
        let (tx, done) = mpsc::channel();
        buffer
            .slice(..bytes)
            .map_async(wgpu::MapMode::Write, move |r| {
                let _ = tx.send(r);
            });
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(DEADLINE_S);
        let mapped = loop {
            self.device
                .poll(wgpu::PollType::Poll)
                .map_err(DeviceFailure::from)?;
            match done.try_recv() {
                Ok(r) => break r.map_err(DeviceFailure::from),
                Err(mpsc::TryRecvError::Empty) if std::time::Instant::now() < deadline => {
                    std::thread::yield_now();
                }
                Err(mpsc::TryRecvError::Empty) => {
                    break Err(DeviceFailure::MappingTimeout {
                        seconds: DEADLINE_S,
                    })
                }
                Err(mpsc::TryRecvError::Disconnected) => break Err(DeviceFailure::MappingDropped),
            }
        };
        mapped?;
        let copied = buffer
            .slice(..bytes)
            .get_mapped_range_mut()
            .map(|mut view| view.copy_from_slice(data))
            .map_err(|e| DeviceFailure::from(e).into());
        buffer.unmap();
        copied
    }
}

const fn pipeline_label() -> Option<&'static str> {
    Some("rotgpu")
}

/// f32 points per streamed chunk: one storage binding and one input
/// texture hold it.
fn stream_chunk_limit(limits: &wgpu::Limits) -> usize {
    let wg = WORKGROUP_SIZE as usize;
    chunk_limit(limits, POINT_BYTES)
        .min(buffers::texture_points(limits))
        .max(wg)
}

/// Records one dispatch of `pipeline` into `enc`.
fn record_dispatch(
    enc: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    groups: (u32, u32),
) {
    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: pipeline_label(),
        timestamp_writes: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind, &[]);
    pass.dispatch_workgroups(groups.0, groups.1, 1);
}

#[cfg(test)]
mod tests {
    use super::{wgsl, TRANSFORM_ENTRIES, WORKGROUP_SIZE};
    use wgpu::naga;

    fn validate(source: &str, caps: naga::valid::Capabilities) -> Result<naga::Module, String> {
        let module = naga::front::wgsl::parse_str(source).map_err(|e| e.to_string())?;
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
            .validate(&module)
            .map_err(|e| format!("{e:?}"))?;
        Ok(module)
    }

    /// Every f32 shader parses and validates with no optional capability
    /// (no GPU needed), with the entry points and workgroup size the host
    /// code dispatches.
    #[test]
    fn shaders_validate_with_naga() {
        let none = naga::valid::Capabilities::empty();
        for (source, entries) in [
            (wgsl::TRANSFORM, &TRANSFORM_ENTRIES[..]),
            (wgsl::TRANSFORM_STREAM, &TRANSFORM_ENTRIES[..]),
            (wgsl::BLOCKS, &["blocks"][..]),
            (wgsl::ALIGN, &["frame_sums"][..]),
            (wgsl::RMSD, &["pair_sums"][..]),
        ] {
            let module = validate(source, none).expect("validates");
            let names: Vec<_> = module
                .entry_points
                .iter()
                .map(|e| e.name.as_str())
                .collect();
            assert_eq!(names, entries);
            for e in &module.entry_points {
                assert_eq!(e.workgroup_size.iter().product::<u32>(), WORKGROUP_SIZE);
            }
        }
    }

    /// The f64 shader needs exactly the FLOAT64 capability.
    #[test]
    fn f64_shader_validates_with_float64_only() {
        validate(wgsl::TRANSFORM_F64, naga::valid::Capabilities::FLOAT64).expect("validates");
        assert!(
            validate(wgsl::TRANSFORM_F64, naga::valid::Capabilities::empty()).is_err(),
            "f64 must need the FLOAT64 capability"
        );
    }
}
