//! The data path of a GPU batch, in one place:
//! **upload → dispatch → download** (and [`crate::verify`] for the check).
//!
//! Points are split into chunks of at most [`GpuContext::chunk_points`]
//! (one storage binding; sized from `device.limits()`). Two buffer slots
//! alternate: while the GPU works on chunk k + 1, the CPU copies chunk k out
//! of its staging buffer. Slot buffers are created on first use, kept in the
//! context and reused by later calls (grown only when a larger chunk comes).

use crate::context::{GpuContext, Kernel, POINTS_PER_THREAD, POINT_BYTES, WORKGROUP_SIZE};
use crate::transform::GpuTransform;
use crate::GpuError;
use rotcore::RigidTransform;
use std::sync::mpsc;
use wgpu::util::DeviceExt;

/// One set of chunk buffers.
pub(crate) struct Slot {
    cap: usize,
    /// Input and output are mapped directly (no staging copy).
    mapped: bool,
    params: wgpu::Buffer,
    input: wgpu::Buffer,
    output: wgpu::Buffer,
    staging: wgpu::Buffer,
    groups: wgpu::Buffer,
}

/// The two alternating slots of a context.
#[derive(Default)]
pub(crate) struct Slots {
    slots: [Option<Slot>; 2],
    /// The transforms of the current call (grown, never shrunk).
    transforms: Option<wgpu::Buffer>,
}

impl Slots {
    /// A storage buffer holding `data`, reusing the previous one when it is
    /// large enough (every earlier call has finished with it: `run` drains
    /// its chunks before returning, and the queue orders the write).
    fn transforms(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &[u8],
    ) -> &wgpu::Buffer {
        let need = (data.len() as u64).max(64);
        if self.transforms.as_ref().is_none_or(|b| b.size() < need) {
            self.transforms = Some(crate::context::buffer(
                device,
                "transforms",
                need.next_power_of_two(),
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            ));
        }
        let buffer = self
            .transforms
            .as_ref()
            .expect("transforms buffer was just ensured");
        queue.write_buffer(buffer, 0, data);
        buffer
    }

    fn ensure(&mut self, device: &wgpu::Device, s: usize, cap: usize, mapped: bool) -> &Slot {
        let fits = self.slots[s]
            .as_ref()
            .is_some_and(|slot| slot.cap >= cap && slot.mapped == mapped);
        if !fits {
            self.slots[s] = Some(Slot::new(device, cap, mapped));
        }
        self.slots[s].as_ref().expect("slot was just created")
    }
}

impl Slot {
    fn new(device: &wgpu::Device, cap: usize, mapped: bool) -> Self {
        let bytes = cap as u64 * POINT_BYTES;
        let buf =
            |label: &str, size: u64, usage| crate::context::buffer(device, label, size, usage);
        use wgpu::BufferUsages as U;
        let (input_use, output_use, staging_bytes) = if mapped {
            (U::STORAGE | U::MAP_WRITE, U::STORAGE | U::MAP_READ, 4)
        } else {
            (U::STORAGE | U::COPY_DST, U::STORAGE | U::COPY_SRC, bytes)
        };
        Self {
            cap,
            mapped,
            params: buf("params", 16, U::UNIFORM | U::COPY_DST),
            input: buf("input", bytes, input_use),
            output: buf("output", bytes, output_use),
            staging: buf("staging", staging_bytes, U::MAP_READ | U::COPY_DST),
            groups: buf("groups", cap as u64 * 4, U::STORAGE | U::COPY_DST),
        }
    }
}

/// One chunk of work: input points, optional group indices, where the
/// result goes, and which transform applies (when not grouped).
struct Job<'a> {
    input: &'a [[f32; 3]],
    groups: Option<&'a [u32]>,
    output: &'a mut [[f32; 3]],
    transform_index: u32,
}

/// A chunk in flight: its staging buffer is being mapped.
struct Pending<'a> {
    slot: usize,
    output: &'a mut [[f32; 3]],
    bytes: u64,
    done: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
    submission: wgpu::SubmissionIndex,
}

/// Workgroup counts (x, y) of a 2-D dispatch covering `n` points at
/// `per_thread` points an invocation.
pub(crate) fn dispatch_size(
    n: usize,
    per_thread: usize,
    max_row: u32,
    limit: u32,
) -> Result<(u32, u32), GpuError> {
    let groups = n.div_ceil(per_thread * WORKGROUP_SIZE as usize) as u64;
    let gx = groups.min(u64::from(max_row)).max(1);
    let gy = groups.div_ceil(gx);
    if gy > u64::from(limit) {
        return Err(GpuError::TooLarge {
            what: "workgroup rows of one dispatch",
            requested: gy,
            limit: u64::from(limit),
        });
    }
    #[allow(clippy::cast_possible_truncation)]
    Ok((gx as u32, gy as u32))
}

impl GpuContext {
    /// `output[i] = R input[i] + t` for one rigid transform (active reading;
    /// pass `t.inverse()` for the passive one).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] when the slices differ in length;
    /// device errors.
    pub fn transform(
        &self,
        input: &[[f32; 3]],
        output: &mut [[f32; 3]],
        transform: &RigidTransform<f64>,
        kernel: Kernel,
    ) -> Result<(), GpuError> {
        check_len("output", input.len(), output.len())?;
        let cp = self.chunk_points;
        let jobs = input
            .chunks(cp)
            .zip(output.chunks_mut(cp))
            .map(|(i, o)| Job {
                input: i,
                groups: None,
                output: o,
                transform_index: 0,
            });
        self.run(&[GpuTransform::from_rigid(transform)], jobs, kernel)
    }

    /// Ensemble: every transform applied to every point; `output` holds
    /// `transforms.len()` blocks of `input.len()` points, block m for
    /// transform m (rotation searches).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`], [`GpuError::TooLarge`] (sizes are checked
    /// before any allocation); device errors.
    pub fn transform_ensemble(
        &self,
        input: &[[f32; 3]],
        transforms: &[RigidTransform<f64>],
        output: &mut [[f32; 3]],
        kernel: Kernel,
    ) -> Result<(), GpuError> {
        let total = ensemble_len(input.len(), transforms.len())?;
        check_len("ensemble output", total, output.len())?;
        let packed = self.pack(transforms)?;
        if input.is_empty() {
            return Ok(());
        }
        let cp = self.chunk_points;
        let jobs = output
            .chunks_mut(input.len())
            .enumerate()
            .flat_map(|(m, block)| {
                input
                    .chunks(cp)
                    .zip(block.chunks_mut(cp))
                    .map(move |(i, o)| Job {
                        input: i,
                        groups: None,
                        output: o,
                        #[allow(clippy::cast_possible_truncation)]
                        transform_index: m as u32,
                    })
            });
        self.run(&packed, jobs, kernel)
    }

    /// Grouped: point i moves by `transforms[groups[i]]` (N points in K
    /// rigid groups, e.g. chains).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`], [`GpuError::GroupOutOfRange`],
    /// [`GpuError::TooLarge`]; device errors.
    pub fn transform_grouped(
        &self,
        input: &[[f32; 3]],
        groups: &[u32],
        transforms: &[RigidTransform<f64>],
        output: &mut [[f32; 3]],
        kernel: Kernel,
    ) -> Result<(), GpuError> {
        check_len("groups", input.len(), groups.len())?;
        check_len("output", input.len(), output.len())?;
        check_groups(groups, transforms.len())?;
        let packed = self.pack(transforms)?;
        let cp = self.chunk_points;
        let jobs = input
            .chunks(cp)
            .zip(groups.chunks(cp))
            .zip(output.chunks_mut(cp))
            .map(|((i, g), o)| Job {
                input: i,
                groups: Some(g),
                output: o,
                transform_index: 0,
            });
        self.run(&packed, jobs, kernel)
    }

    /// Packs transforms, checking they fit one storage binding.
    fn pack(&self, transforms: &[RigidTransform<f64>]) -> Result<Vec<GpuTransform>, GpuError> {
        let bytes = transforms.len() as u64 * size_of::<GpuTransform>() as u64;
        let limit = self.limits().max_storage_buffer_binding_size;
        if bytes > limit {
            return Err(GpuError::TooLarge {
                what: "transforms buffer (bytes)",
                requested: bytes,
                limit,
            });
        }
        Ok(transforms.iter().map(GpuTransform::from_rigid).collect())
    }

    /// Runs the jobs through the two slots: upload, dispatch, copy to
    /// staging, map; the previous chunk of the same slot is copied out first.
    fn run<'a>(
        &self,
        transforms: &[GpuTransform],
        jobs: impl Iterator<Item = Job<'a>>,
        kernel: Kernel,
    ) -> Result<(), GpuError> {
        if transforms.is_empty() {
            return Ok(());
        }
        let mut slots = self
            .slots
            .lock()
            .map_err(|_| GpuError::Device("buffer pool lock poisoned".into()))?;
        let tbuf = slots
            .transforms(&self.device, &self.queue, bytemuck::cast_slice(transforms))
            .clone();
        let mut pending: [Option<Pending<'a>>; 2] = [None, None];
        let mut result = Ok(());
        for (k, job) in jobs.enumerate() {
            let s = k % 2;
            if let Some(p) = pending[s].take() {
                result = self.finish(&slots, p);
                if result.is_err() {
                    break;
                }
            }
            match self.submit(&mut slots, s, &tbuf, job, kernel) {
                Ok(p) => pending[s] = p,
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        // Drain what is still in flight; after an earlier error, still unmap.
        for p in pending.into_iter().flatten() {
            let r = self.finish(&slots, p);
            if result.is_ok() {
                result = r;
            }
        }
        result
    }

    fn submit<'a>(
        &self,
        slots: &mut Slots,
        s: usize,
        tbuf: &wgpu::Buffer,
        job: Job<'a>,
        kernel: Kernel,
    ) -> Result<Option<Pending<'a>>, GpuError> {
        let n = job.input.len();
        if n == 0 {
            return Ok(None);
        }
        let (gx, gy) = dispatch_size(
            n,
            POINTS_PER_THREAD,
            self.max_row_groups,
            self.limits().max_compute_workgroups_per_dimension,
        )?;
        // Capacity: this chunk rounded up to a workgroup, never above the chunk limit.
        let wg = WORKGROUP_SIZE as usize;
        let cap = n.div_ceil(wg) * wg;
        let slot = slots.ensure(&self.device, s, cap, self.mapped_io);
        let bytes = n as u64 * POINT_BYTES;
        if slot.mapped {
            self.write_mapped(&slot.input, bytes, bytemuck::cast_slice(job.input))?;
        } else {
            self.queue
                .write_buffer(&slot.input, 0, bytemuck::cast_slice(job.input));
        }
        let grouped = u32::from(job.groups.is_some());
        if let Some(g) = job.groups {
            self.queue
                .write_buffer(&slot.groups, 0, bytemuck::cast_slice(g));
        }
        #[allow(clippy::cast_possible_truncation)]
        let params = [n as u32, job.transform_index, grouped, gx * WORKGROUP_SIZE];
        self.queue
            .write_buffer(&slot.params, 0, bytemuck::cast_slice(&params));
        let bind = crate::context::bind_buffers(
            &self.device,
            &self.layout,
            "transform",
            &[&slot.params, tbuf, &slot.input, &slot.output, &slot.groups],
        );
        let mut enc = self.encode_dispatch(self.pipeline(kernel), &bind, gx, gy);
        let readback = if slot.mapped {
            &slot.output
        } else {
            enc.copy_buffer_to_buffer(&slot.output, 0, &slot.staging, 0, bytes);
            &slot.staging
        };
        let submission = self.queue.submit(Some(enc.finish()));
        let done = map_read(readback, bytes);
        Ok(Some(Pending {
            slot: s,
            output: job.output,
            bytes,
            done,
            submission,
        }))
    }

    /// A command encoder holding one dispatch of `pipeline`.
    pub(crate) fn encode_dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        bind: &wgpu::BindGroup,
        gx: u32,
        gy: u32,
    ) -> wgpu::CommandEncoder {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("transform"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        enc
    }

    /// Waits for a chunk, copies it out and unmaps its staging buffer.
    fn finish(&self, slots: &Slots, p: Pending<'_>) -> Result<(), GpuError> {
        let slot = slots.slots[p.slot]
            .as_ref()
            .ok_or_else(|| GpuError::Device("missing buffer slot".into()))?;
        let readback = if slot.mapped {
            &slot.output
        } else {
            &slot.staging
        };
        self.read_back(readback, p.bytes, p.submission, &p.done, p.output)
    }

    /// Waits for `submission` and the mapping of `staging`, copies `bytes`
    /// into `output` and unmaps.
    fn read_back(
        &self,
        staging: &wgpu::Buffer,
        bytes: u64,
        submission: wgpu::SubmissionIndex,
        done: &mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
        output: &mut [[f32; 3]],
    ) -> Result<(), GpuError> {
        self.read_back_bytes(
            staging,
            bytes,
            submission,
            done,
            bytemuck::cast_slice_mut(output),
        )
    }

    /// [`GpuContext::read_back`] into raw bytes.
    pub(crate) fn read_back_bytes(
        &self,
        staging: &wgpu::Buffer,
        bytes: u64,
        submission: wgpu::SubmissionIndex,
        done: &mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
        output: &mut [u8],
    ) -> Result<(), GpuError> {
        let dev = |e: &dyn std::fmt::Display| GpuError::Device(e.to_string());
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: None,
            })
            .map_err(|e| dev(&e))?;
        done.recv().map_err(|e| dev(&e))?.map_err(|e| dev(&e))?;
        let copied = staging
            .slice(..bytes)
            .get_mapped_range()
            .map(|view| output.copy_from_slice(&view))
            .map_err(|e| dev(&e));
        staging.unmap();
        copied
    }
}

impl GpuContext {
    /// Copies `data` into an idle `MAP_WRITE` storage buffer through a
    /// mapping (its previous use has completed: the chunk that used it was
    /// read back before this one was queued).
    fn write_mapped(&self, buffer: &wgpu::Buffer, bytes: u64, data: &[u8]) -> Result<(), GpuError> {
        let dev = |e: &dyn std::fmt::Display| GpuError::Device(e.to_string());
        let (tx, done) = mpsc::channel();
        buffer
            .slice(..bytes)
            .map_async(wgpu::MapMode::Write, move |r| {
                let _ = tx.send(r);
            });
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        let mapped = loop {
            self.device
                .poll(wgpu::PollType::Poll)
                .map_err(|e| dev(&e))?;
            match done.try_recv() {
                Ok(r) => break r.map_err(|e| dev(&e)),
                Err(mpsc::TryRecvError::Empty) if std::time::Instant::now() < deadline => {
                    std::thread::yield_now();
                }
                Err(e) => break Err(dev(&e)),
            }
        };
        mapped?;
        let copied = buffer
            .slice(..bytes)
            .get_mapped_range_mut()
            .map(|mut view| view.copy_from_slice(data))
            .map_err(|e| dev(&e));
        buffer.unmap();
        copied
    }
}

/// Starts mapping the first `bytes` of `staging` for reading.
pub(crate) fn map_read(
    staging: &wgpu::Buffer,
    bytes: u64,
) -> mpsc::Receiver<Result<(), wgpu::BufferAsyncError>> {
    let (tx, done) = mpsc::channel();
    staging
        .slice(..bytes)
        .map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
    done
}

/// Length of an ensemble output, checked against overflow of the index
/// space before anything is allocated.
///
/// # Errors
/// [`GpuError::TooLarge`].
pub fn ensemble_len(points: usize, transforms: usize) -> Result<usize, GpuError> {
    let limit = isize::MAX as u64 / POINT_BYTES;
    points
        .checked_mul(transforms)
        .filter(|t| (*t as u64) <= limit)
        .ok_or(GpuError::TooLarge {
            what: "ensemble output points",
            requested: (points as u64).saturating_mul(transforms as u64),
            limit,
        })
}

/// Allocates a zeroed result of `len` points, reporting failure instead of
/// aborting.
///
/// # Errors
/// [`GpuError::OutOfHostMemory`].
pub fn try_alloc_points(len: usize) -> Result<Vec<[f32; 3]>, GpuError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| GpuError::OutOfHostMemory {
            bytes: len as u64 * POINT_BYTES,
        })?;
    v.resize(len, [0.0; 3]);
    Ok(v)
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), GpuError> {
    if expected == got {
        Ok(())
    } else {
        Err(GpuError::LengthMismatch {
            what,
            expected,
            got,
        })
    }
}

pub(crate) fn check_groups(groups: &[u32], k: usize) -> Result<(), GpuError> {
    match groups.iter().position(|g| *g as usize >= k) {
        None => Ok(()),
        Some(point) => Err(GpuError::GroupOutOfRange {
            point,
            index: groups[point],
            groups: k,
        }),
    }
}

/// Points kept on the device for repeated dispatches (trajectory frames,
/// kernel-only timing): one chunk at most.
pub struct Resident {
    n: usize,
    gx: u32,
    gy: u32,
    output: wgpu::Buffer,
    staging: wgpu::Buffer,
    bind: wgpu::BindGroup,
    transforms: wgpu::Buffer,
}

impl Resident {
    /// Number of points.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.n
    }
    /// `true` when there are no points.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.n == 0
    }
}

impl GpuContext {
    /// Uploads `input` (at most one chunk) with a transform, for
    /// [`GpuContext::dispatch_resident`].
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] above [`GpuContext::chunk_points`].
    pub fn upload_resident(
        &self,
        input: &[[f32; 3]],
        transform: &RigidTransform<f64>,
    ) -> Result<Resident, GpuError> {
        let n = input.len();
        if n > self.chunk_points {
            return Err(GpuError::TooLarge {
                what: "resident points (one chunk)",
                requested: n as u64,
                limit: self.chunk_points as u64,
            });
        }
        let (gx, gy) = dispatch_size(
            n.max(1),
            POINTS_PER_THREAD,
            self.max_row_groups,
            self.limits().max_compute_workgroups_per_dimension,
        )?;
        use wgpu::BufferUsages as U;
        let init = |label: &str, contents: &[u8], usage| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
        };
        // Whole quads: the shader binds the points as vec4s.
        let padded = n.max(1).next_multiple_of(POINTS_PER_THREAD);
        let bytes = padded as u64 * POINT_BYTES;
        #[allow(clippy::cast_possible_truncation)]
        let params = [n as u32, 0, 0, gx * WORKGROUP_SIZE];
        let params = init("params", bytemuck::cast_slice(&params), U::UNIFORM);
        let transforms = init(
            "transforms",
            bytemuck::bytes_of(&GpuTransform::from_rigid(transform)),
            U::STORAGE | U::COPY_DST,
        );
        let mut src = input.to_vec();
        src.resize(padded, [0.0; 3]);
        let input = init("input", bytemuck::cast_slice(&src), U::STORAGE);
        let groups = init("groups", &[0u8; 4], U::STORAGE);
        let output =
            crate::context::buffer(&self.device, "output", bytes, U::STORAGE | U::COPY_SRC);
        let staging =
            crate::context::buffer(&self.device, "staging", bytes, U::MAP_READ | U::COPY_DST);
        let bind = crate::context::bind_buffers(
            &self.device,
            &self.layout,
            "resident",
            &[&params, &transforms, &input, &output, &groups],
        );
        Ok(Resident {
            n,
            gx,
            gy,
            output,
            staging,
            bind,
            transforms,
        })
    }

    /// Replaces the transform of resident points (no re-upload of points).
    pub fn set_resident_transform(&self, r: &Resident, transform: &RigidTransform<f64>) {
        self.queue.write_buffer(
            &r.transforms,
            0,
            bytemuck::bytes_of(&GpuTransform::from_rigid(transform)),
        );
    }

    /// Runs the kernel on resident points and waits for it to finish.
    ///
    /// # Errors
    /// Device errors.
    pub fn dispatch_resident(&self, r: &Resident, kernel: Kernel) -> Result<(), GpuError> {
        let enc = self.encode_dispatch(self.pipeline(kernel), &r.bind, r.gx, r.gy);
        let idx = self.queue.submit(Some(enc.finish()));
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(idx),
                timeout: None,
            })
            .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(())
    }

    /// Downloads the last result of resident points into `output`.
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`]; device errors.
    pub fn download_resident(&self, r: &Resident, output: &mut [[f32; 3]]) -> Result<(), GpuError> {
        check_len("output", r.n, output.len())?;
        if r.n == 0 {
            return Ok(());
        }
        let bytes = r.n as u64 * POINT_BYTES;
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(&r.output, 0, &r.staging, 0, bytes);
        let submission = self.queue.submit(Some(enc.finish()));
        let done = map_read(&r.staging, bytes);
        self.read_back(&r.staging, bytes, submission, &done, output)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_goes_two_dimensional_past_the_row_limit() {
        let per_group = POINTS_PER_THREAD * WORKGROUP_SIZE as usize;
        assert_eq!(
            dispatch_size(1, POINTS_PER_THREAD, 65535, 65535).unwrap(),
            (1, 1)
        );
        assert_eq!(
            dispatch_size(per_group, POINTS_PER_THREAD, 65535, 65535).unwrap(),
            (1, 1)
        );
        assert_eq!(
            dispatch_size(per_group + 1, POINTS_PER_THREAD, 65535, 65535).unwrap(),
            (2, 1)
        );
        assert_eq!(
            dispatch_size(5 * per_group, POINTS_PER_THREAD, 2, 65535).unwrap(),
            (2, 3)
        );
        let n = 65536 * per_group;
        assert_eq!(
            dispatch_size(n, POINTS_PER_THREAD, 65535, 65535).unwrap(),
            (65535, 2)
        );
        assert!(dispatch_size(n, POINTS_PER_THREAD, 1, 65535).is_err());
    }

    #[test]
    fn ensemble_size_is_checked_before_allocation() {
        assert_eq!(ensemble_len(10, 3).unwrap(), 30);
        assert!(matches!(
            ensemble_len(usize::MAX / 2, 3),
            Err(GpuError::TooLarge { .. })
        ));
        assert!(matches!(
            ensemble_len(1 << 40, 1 << 30),
            Err(GpuError::TooLarge { .. })
        ));
    }
}
