//! Coordinates kept on the device: upload once (or take a caller's
//! `wgpu::Buffer` without a copy); transform, expand, align and score many
//! times; download only on request. Transforms are composed on the host
//! and applied in one kernel pass when the points are next needed, so a
//! chain of k transforms costs one pass, not k.

use super::buffers::{
    bind_buffers, buffer, buffer_init, check_binding, ShaderTransform, WORKGROUP_SIZE,
};
use super::{GpuContext, POINT_BYTES};
use crate::affine::{affine_rows, compose_rows, AffineRows, IDENTITY};
use crate::checks::{checked_bytes, ensemble_len};
use crate::{BufferProblem, GpuError};
use rotcore::RigidTransform;

/// A set of packed f32 xyz points on the device (12 bytes a point, one
/// storage binding at most), with the transform still to apply.
///
/// ```no_run
/// use rotcore::{Quaternion, RigidTransform, Vec3};
/// let ctx = rotgpu::GpuContext::new()?;
/// let mut coords = ctx.upload(&[[1.0f32, 2.0, 3.0]; 1000])?;
/// let spin = RigidTransform::from_rotation(Quaternion::from_axis_angle_unchecked(Vec3::Z, 0.1));
/// for _ in 0..10 {
///     coords.transform(&spin); // composed on the host: no device work yet
/// }
/// let out = coords.download()?; // one kernel pass for all ten
/// # Ok::<(), rotgpu::GpuError>(())
/// ```
pub struct DeviceCoords<'a> {
    ctx: &'a GpuContext,
    points: wgpu::Buffer,
    len: usize,
    /// Composed on the host, not yet applied to `points`.
    pending: AffineRows,
}

impl std::fmt::Debug for DeviceCoords<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DeviceCoords")
            .field("len", &self.len)
            .field("pending", &self.pending)
            .finish_non_exhaustive()
    }
}

/// Usages of the buffers this module creates.
const COORD_USAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_SRC)
    .union(wgpu::BufferUsages::COPY_DST);

impl GpuContext {
    /// Uploads `points` to the device.
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] beyond one storage binding.
    pub fn upload(&self, points: &[[f32; 3]]) -> Result<DeviceCoords<'_>, GpuError> {
        let bytes = checked_bytes("resident coordinates (bytes)", &[points.len()], POINT_BYTES)?;
        check_binding(&self.limits, "resident coordinates (bytes)", bytes)?;
        // A non-empty buffer even for no points (a binding must have a size).
        let data: &[u8] = if points.is_empty() {
            &[0; 16]
        } else {
            bytemuck::cast_slice(points)
        };
        Ok(DeviceCoords {
            ctx: self,
            points: buffer_init(&self.device, "coordinates", data, COORD_USAGE),
            len: points.len(),
            pending: IDENTITY,
        })
    }

    /// Takes a buffer of this context's device holding `len` packed f32
    /// xyz points (12 bytes each, from byte 0) — a renderer's or a
    /// simulation's atoms — without a copy. It needs `STORAGE` usage, and
    /// `COPY_SRC` to be downloaded.
    ///
    /// # Errors
    /// [`GpuError::InvalidBuffer`] without `STORAGE` usage or when it is
    /// smaller than `len` points; [`GpuError::TooLarge`] beyond one binding.
    pub fn coords_from_buffer(
        &self,
        buffer: wgpu::Buffer,
        len: usize,
    ) -> Result<DeviceCoords<'_>, GpuError> {
        let bytes = checked_bytes("resident coordinates (bytes)", &[len], POINT_BYTES)?;
        if !buffer.usage().contains(wgpu::BufferUsages::STORAGE) {
            return Err(GpuError::InvalidBuffer(BufferProblem::MissingUsage {
                needed: wgpu::BufferUsages::STORAGE,
                has: buffer.usage(),
            }));
        }
        if buffer.size() < bytes.max(4) {
            return Err(GpuError::InvalidBuffer(BufferProblem::TooSmall {
                size: buffer.size(),
                points: len,
            }));
        }
        check_binding(&self.limits, "resident coordinates (bytes)", bytes)?;
        Ok(DeviceCoords {
            ctx: self,
            points: buffer,
            len,
            pending: IDENTITY,
        })
    }

    /// One dispatch of `blocks.wgsl`: `count` output points in blocks of
    /// `block`, block k moved by `ops[k]`; input block k (frames) or the
    /// one input block (expansion) feeds it. Returns the new buffer.
    pub(crate) fn run_blocks(
        &self,
        input: &wgpu::Buffer,
        ops: &[AffineRows],
        block: usize,
        per_block_input: bool,
    ) -> Result<wgpu::Buffer, GpuError> {
        let count = ensemble_len(block, ops.len())?;
        let bytes = checked_bytes("expanded coordinates (bytes)", &[count], POINT_BYTES)?;
        check_binding(&self.limits, "expanded coordinates (bytes)", bytes)?;
        let out = buffer(&self.device, "coordinates", bytes.max(16), COORD_USAGE);
        if count == 0 {
            return Ok(out);
        }
        // Upload the operators and the parameters.
        let packed: Vec<ShaderTransform> =
            ops.iter().map(|r| ShaderTransform::new(r, None)).collect();
        check_binding(
            &self.limits,
            "operators (bytes)",
            size_of_val(packed.as_slice()) as u64,
        )?;
        let (gx, gy) = self.dispatch_size(count, 1)?;
        let u = |x: usize| u32::try_from(x).map_err(|_| too_many(x));
        let params = [
            u(count)?,
            u(block)?,
            u32::from(per_block_input),
            gx * WORKGROUP_SIZE,
        ];
        use wgpu::BufferUsages as U;
        let params = buffer_init(
            &self.device,
            "params",
            bytemuck::cast_slice(&params),
            U::UNIFORM,
        );
        let ops_buf = buffer_init(
            &self.device,
            "operators",
            bytemuck::cast_slice(&packed),
            U::STORAGE,
        );
        // Dispatch and wait.
        let shader = &self.pipelines.blocks;
        let bind = bind_buffers(
            &self.device,
            &shader.layout,
            "blocks",
            &[&params, &ops_buf, input, &out],
        );
        let enc = self.encode_dispatch(&shader.pipelines[0], &bind, (gx, gy));
        let submission = self.queue.submit(Some(enc.finish()));
        self.wait(submission)?;
        Ok(out)
    }
}

fn too_many(x: usize) -> GpuError {
    GpuError::TooLarge {
        what: "points of one dispatch",
        requested: x as u64,
        limit: u64::from(u32::MAX),
    }
}

impl<'a> DeviceCoords<'a> {
    /// Number of points.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.len
    }
    /// `true` when there are no points.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The context the points live on.
    #[must_use]
    pub const fn context(&self) -> &'a GpuContext {
        self.ctx
    }

    /// Applies `t` after what is already pending (composed on the host in
    /// f64; no device work until the points are needed).
    pub fn transform(&mut self, t: &RigidTransform<f64>) {
        self.transform_affine(&affine_rows(t));
    }

    /// As [`DeviceCoords::transform`] for any operator `[R | t]` (a symmetry
    /// operator with an improper R too).
    pub fn transform_affine(&mut self, rows: &AffineRows) {
        self.pending = compose_rows(rows, &self.pending);
    }

    /// The transform composed so far and not yet applied.
    #[must_use]
    pub const fn pending(&self) -> &AffineRows {
        &self.pending
    }

    /// Runs the pending transform in one kernel pass (nothing when it is
    /// the identity), so that [`DeviceCoords::buffer`] holds the result.
    ///
    /// # Errors
    /// Device errors.
    pub fn apply(&mut self) -> Result<(), GpuError> {
        if self.pending != IDENTITY {
            self.points = self
                .ctx
                .run_blocks(&self.points, &[self.pending], self.len, false)?;
            self.pending = IDENTITY;
        }
        Ok(())
    }

    /// The K·N copies: block k is `ops[k]` (after the pending transform)
    /// applied to every point, in one dispatch, kept on the device
    /// (symmetry or assembly expansion).
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] when K·N points exceed one binding; device errors.
    pub fn expand(&self, ops: &[AffineRows]) -> Result<Self, GpuError> {
        let composed: Vec<AffineRows> =
            ops.iter().map(|o| compose_rows(o, &self.pending)).collect();
        let points = self
            .ctx
            .run_blocks(&self.points, &composed, self.len, false)?;
        Ok(Self {
            ctx: self.ctx,
            points,
            len: self.len * ops.len(),
            pending: IDENTITY,
        })
    }

    /// Moves block k of `block` points by `ops[k]` (after the pending
    /// transform), in one pass: all frames of a trajectory at once.
    pub(crate) fn move_blocks(&mut self, ops: &[AffineRows], block: usize) -> Result<(), GpuError> {
        let composed: Vec<AffineRows> =
            ops.iter().map(|o| compose_rows(o, &self.pending)).collect();
        self.points = self.ctx.run_blocks(&self.points, &composed, block, true)?;
        self.pending = IDENTITY;
        Ok(())
    }

    /// Downloads the points with the pending transform applied (in a
    /// temporary buffer; the resident points stay as they are).
    ///
    /// # Errors
    /// Device errors; a caller's buffer without `COPY_SRC` usage.
    pub fn download(&self) -> Result<Vec<[f32; 3]>, GpuError> {
        let mut out = crate::checks::try_alloc_points(self.len)?;
        self.download_into(&mut out)?;
        Ok(out)
    }

    /// [`DeviceCoords::download`] into a slice of [`DeviceCoords::len`] points.
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`]; as [`DeviceCoords::download`].
    pub fn download_into(&self, out: &mut [[f32; 3]]) -> Result<(), GpuError> {
        crate::checks::check_len("output", self.len, out.len())?;
        if self.pending == IDENTITY {
            if !self.points.usage().contains(wgpu::BufferUsages::COPY_SRC) {
                return Err(GpuError::InvalidBuffer(BufferProblem::MissingUsage {
                    needed: wgpu::BufferUsages::COPY_SRC,
                    has: self.points.usage(),
                }));
            }
            return self
                .ctx
                .download_bytes(&self.points, bytemuck::cast_slice_mut(out));
        }
        let moved = self
            .ctx
            .run_blocks(&self.points, &[self.pending], self.len, false)?;
        self.ctx
            .download_bytes(&moved, bytemuck::cast_slice_mut(out))
    }

    /// The device buffer of the points, as they are before the pending
    /// transform (call [`DeviceCoords::apply`] first to hand the result on).
    #[must_use]
    pub const fn buffer(&self) -> &wgpu::Buffer {
        &self.points
    }

    /// Applies the pending transform and hands the buffer over.
    ///
    /// # Errors
    /// Device errors.
    pub fn into_buffer(mut self) -> Result<wgpu::Buffer, GpuError> {
        self.apply()?;
        Ok(self.points)
    }
}
