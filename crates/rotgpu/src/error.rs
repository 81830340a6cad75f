//! The typed error of the GPU and CPU batch paths.

use thiserror::Error;

/// What went wrong in a batch transform.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter could be found.
    #[error(
        "no GPU adapter found (backends: {backends}). On Linux without a GPU, install Mesa's \
         CPU Vulkan driver (lavapipe): `apt-get install mesa-vulkan-drivers`; or use the CPU \
         (`--device cpu` for the rot tool, `device=\"cpu\"` in Python, `DeviceChoice::Cpu` in \
         Rust)"
    )]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
    },
    /// `WGPU_ADAPTER_NAME` named an adapter that is not present.
    #[error("WGPU_ADAPTER_NAME={wanted:?} matches no adapter; available: {available:?}")]
    AdapterNotFound {
        /// The requested name (substring, case-insensitive).
        wanted: String,
        /// Names of the adapters that were found.
        available: Vec<String>,
    },
    /// The adapter refused to create a device.
    #[error("could not create a device on {adapter}: {message}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// The driver's message.
        message: String,
    },
    /// A request larger than the device or the address space allows; checked
    /// before anything is allocated.
    #[error("{what}: {requested} exceeds the limit of {limit}")]
    TooLarge {
        /// What was too large.
        what: &'static str,
        /// The requested amount.
        requested: u64,
        /// The limit.
        limit: u64,
    },
    /// Input and output lengths do not match.
    #[error("{what}: expected {expected} elements, got {got}")]
    LengthMismatch {
        /// Which slice.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A group index names no transform.
    #[error(
        "group index {index} at point {point} is out of range (there are {groups} transforms)"
    )]
    GroupOutOfRange {
        /// The point.
        point: usize,
        /// Its group index.
        index: u32,
        /// How many transforms were given.
        groups: usize,
    },
    /// Host memory for the result could not be reserved.
    #[error("could not reserve {bytes} bytes of host memory for the result")]
    OutOfHostMemory {
        /// Bytes requested.
        bytes: u64,
    },
    /// Mapping or polling the device failed.
    #[error("device error: {0}")]
    Device(#[from] DeviceFailure),
    /// The adapter lacks a feature the job needs.
    #[error("{adapter} lacks {feature} (f64 work runs on the CPU, or through f32 offsets)")]
    GpuUnavailable {
        /// The adapter.
        adapter: String,
        /// The missing feature.
        feature: &'static str,
    },
    /// A caller's device buffer cannot be used as coordinates.
    #[error("unusable device buffer: {0}")]
    InvalidBuffer(BufferProblem),
    /// A superposition input is unusable: no atoms, or bad weights (wrong
    /// length, negative, NaN or infinite, all zero).
    #[error("superposition input: {0}")]
    Superpose(#[from] rotcore::SuperposeError),
    /// A coordinate of a superposition input is NaN or infinite (checked on
    /// every device before any work).
    #[error("{what}: frame {frame}, atom {atom} has a NaN or infinite coordinate")]
    NonFinite {
        /// Which input (`"frames"`, `"reference"`, `"points"`).
        what: &'static str,
        /// The frame (from 0; 0 for a single set).
        frame: usize,
        /// The atom within the frame (from 0).
        atom: usize,
    },
    /// The GPU was chosen for a job it does not run (weighted or f64
    /// superposition); choose the CPU or `Auto`, which routes it there.
    #[error("{job} runs on the CPU only: choose DeviceChoice::Cpu or Auto")]
    GpuUnsupported {
        /// The job.
        job: &'static str,
    },
    /// A transform is not rigid: its quaternion is not unit (it would
    /// scale every point) or a component is not finite.
    #[error(
        "transform {index} is not rigid: quaternion norm {norm}, translation {translation:?} \
         (build the rotation with a checked constructor such as \
         Quaternion::try_from_axis_angle)"
    )]
    NotRigid {
        /// Which transform (0 for a single one).
        index: usize,
        /// The norm of its quaternion.
        norm: f64,
        /// Its translation.
        translation: [f64; 3],
    },
}

/// How waiting for or reading from the device failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DeviceFailure {
    /// Waiting for submitted work failed (device lost, timeout).
    #[error("waiting for the device: {0}")]
    Poll(#[from] wgpu::PollError),
    /// The device refused to map a buffer.
    #[error("mapping a buffer: {0}")]
    Map(#[from] wgpu::BufferAsyncError),
    /// A mapped buffer's range could not be viewed.
    #[error("viewing a mapped buffer: {0}")]
    MapRange(#[from] wgpu::MapRangeError),
    /// The device dropped a mapping's callback without calling it.
    #[error("the device dropped a buffer mapping without completing it")]
    MappingDropped,
    /// A mapping did not complete within the deadline.
    #[error("a buffer mapping did not complete within {seconds} s")]
    MappingTimeout {
        /// The deadline.
        seconds: u64,
    },
    /// Another thread panicked while holding the chunk-buffer pool.
    #[error("the chunk-buffer pool was poisoned by a panic in another thread")]
    PoolPoisoned,
    /// A chunk's buffers were missing from the pool (an internal error).
    #[error("the buffers of chunk set {set} are missing from the pool")]
    MissingChunkBuffers {
        /// The set index.
        set: usize,
    },
}

/// Why a caller's buffer cannot hold coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum BufferProblem {
    /// The buffer lacks a usage the job needs.
    #[error("the buffer lacks {needed:?} usage (it has {has:?})")]
    MissingUsage {
        /// The usage needed.
        needed: wgpu::BufferUsages,
        /// The buffer's usages.
        has: wgpu::BufferUsages,
    },
    /// The buffer is smaller than the points it should hold.
    #[error("{size} bytes cannot hold {points} points of 12 bytes")]
    TooSmall {
        /// The buffer's size in bytes.
        size: u64,
        /// The points asked for.
        points: usize,
    },
}
