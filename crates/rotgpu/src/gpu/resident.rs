//! Coordinates kept on the device: upload once (or take a caller's
//! `wgpu::Buffer` without a copy); transform, expand, align and score many
//! times; download only on request. Transforms are composed on the host
//! and applied in one kernel pass when the points are next needed, so a
//! chain of k transforms costs one pass, not k.

use super::buffers::{
    bind_resources, buffer, buffer_init, check_binding, texture_points, InputTexture,
    ShaderTransform, StreamParams, WORKGROUP_SIZE,
};
use super::{GpuContext, POINTS_PER_THREAD, POINT_BYTES};
use crate::affine::{affine_rows, compose_rows, AffineRows, IDENTITY};
use crate::checks::{checked_bytes, ensemble_len};
use crate::{BufferProblem, DeviceFailure, GpuError};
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
    /// The buffer of the previous pass, this module's own, reused as the
    /// next pass's output (ping-pong): a repeated transform allocates and
    /// clears no new device memory.
    spare: Option<wgpu::Buffer>,
    /// `points` was created here (not a caller's buffer, never reused).
    own_points: bool,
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
        // Padded to whole quads of points for `transform.wgsl`.
        let points_buf = self.coords_buffer(bytes, None);
        if !points.is_empty() {
            self.queue
                .write_buffer(&points_buf, 0, bytemuck::cast_slice(points));
        }
        Ok(DeviceCoords {
            ctx: self,
            points: points_buf,
            len: points.len(),
            pending: IDENTITY,
            spare: None,
            own_points: true,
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
            spare: None,
            own_points: false,
        })
    }

    /// One dispatch of `blocks.wgsl`: `count` output points in blocks of
    /// `block`, block k moved by `ops[k]`; input block k (frames) or the
    /// one input block (expansion) feeds it. Returns the output buffer:
    /// `reuse` when given and of the right size, else a new one.
    pub(crate) fn run_blocks(
        &self,
        input: &wgpu::Buffer,
        ops: &[AffineRows],
        block: usize,
        per_block_input: bool,
        reuse: Option<wgpu::Buffer>,
    ) -> Result<wgpu::Buffer, GpuError> {
        let count = ensemble_len(block, ops.len())?;
        let bytes = checked_bytes("expanded coordinates (bytes)", &[count], POINT_BYTES)?;
        check_binding(&self.limits, "expanded coordinates (bytes)", bytes)?;
        // The same size and usage as a new one: the binding's array length,
        // and so the kernel's bounds, stay those of a fresh buffer.
        let out = self.coords_buffer(bytes, reuse);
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
        let shader = &self.pipelines.blocks;
        self.dispatch_and_wait(
            (&shader.layout, &shader.pipelines[0]),
            (bytemuck::cast_slice(&params), &packed),
            vec![input.as_entire_binding(), out.as_entire_binding()],
            (gx, gy),
            None,
        )?;
        Ok(out)
    }
}

impl GpuContext {
    /// An output buffer for `bytes` of points, padded to whole quads of
    /// points (what `transform.wgsl` moves): `reuse` when it has that size
    /// and usage.
    fn coords_buffer(&self, bytes: u64, reuse: Option<wgpu::Buffer>) -> wgpu::Buffer {
        let size = padded(bytes);
        reuse
            .filter(|b| b.size() == size && b.usage() == COORD_USAGE)
            .unwrap_or_else(|| buffer(&self.device, "coordinates", size, COORD_USAGE))
    }

    /// One operator on `len` resident points through the stream kernel
    /// (`transform.wgsl`, matrix entry, four points an invocation), the
    /// same kernel and rounding as host points. `None` when `input` is not
    /// padded to whole quads (a caller's buffer): use
    /// [`GpuContext::run_blocks`] then. On a software adapter the points
    /// are first copied on the device into an input texture, as streamed
    /// chunks are ([`GpuContext::resident_input`]).
    fn run_one(
        &self,
        input: &wgpu::Buffer,
        op: &AffineRows,
        len: usize,
        reuse: Option<wgpu::Buffer>,
    ) -> Result<Option<wgpu::Buffer>, GpuError> {
        let bytes = checked_bytes("resident coordinates (bytes)", &[len], POINT_BYTES)?;
        if len == 0 || input.size() < padded(bytes) {
            return Ok(None);
        }
        let out = self.coords_buffer(bytes, reuse);
        let (gx, gy) = self.dispatch_size(len, POINTS_PER_THREAD)?;
        let count = u32::try_from(len).map_err(|_| too_many(len))?;
        let packed = [ShaderTransform::new(op, None)];
        // count, transform index, not grouped, threads in a row.
        let params = StreamParams {
            counts: [count, 0, 0, gx * WORKGROUP_SIZE],
            transform: packed[0],
        };
        let mut cached = self
            .resident_texture
            .lock()
            .map_err(|_| DeviceFailure::PoolPoisoned)?;
        let texture = self.resident_input(&mut cached, input, len, bytes);
        let (shader, points) = match texture {
            Some(t) => (
                &self.pipelines.stream_texture,
                wgpu::BindingResource::TextureView(&t.view),
            ),
            None => (&self.pipelines.stream, input.as_entire_binding()),
        };
        // The group indices are unused: `input` fills their binding.
        self.dispatch_and_wait(
            (&shader.layout, &shader.pipelines[0]),
            (bytemuck::bytes_of(&params), &packed),
            vec![points, out.as_entire_binding(), input.as_entire_binding()],
            (gx, gy),
            texture.map(|t| (t, input, bytes)),
        )?;
        Ok(Some(out))
    }

    /// The input texture a resident pass over `input` reads, filled from it
    /// on the device: on software adapters only, where a storage-buffer
    /// load is one scalar load a lane and component and the copy costs far
    /// less than those loads (on a GPU it would be a second pass over the
    /// points). `None` elsewhere, or when `input` cannot be copied from or
    /// is larger than a texture.
    fn resident_input<'t>(
        &self,
        cached: &'t mut Option<InputTexture>,
        input: &wgpu::Buffer,
        len: usize,
        bytes: u64,
    ) -> Option<&'t InputTexture> {
        let usable = self.is_software()
            && input.usage().contains(wgpu::BufferUsages::COPY_SRC)
            && len <= texture_points(&self.limits);
        if !usable {
            return None;
        }
        // Whole quads: the kernel reads the last one whole.
        let need = padded(bytes);
        if cached.as_ref().is_none_or(|t| t.capacity() < need) {
            *cached = Some(InputTexture::new(&self.device, need));
        }
        cached.as_ref()
    }

    /// Binds `params`, `ops` and then `resources` in order, records the
    /// copy of `fill`'s bytes of its buffer into its texture, dispatches
    /// `pipeline` over `groups` and waits for it.
    fn dispatch_and_wait(
        &self,
        (layout, pipeline): (&wgpu::BindGroupLayout, &wgpu::ComputePipeline),
        (params, ops): (&[u8], &[ShaderTransform]),
        resources: Vec<wgpu::BindingResource<'_>>,
        groups: (u32, u32),
        fill: Option<(&InputTexture, &wgpu::Buffer, u64)>,
    ) -> Result<(), GpuError> {
        use wgpu::BufferUsages as U;
        let params = buffer_init(&self.device, "params", params, U::UNIFORM);
        let ops = buffer_init(
            &self.device,
            "operators",
            bytemuck::cast_slice(ops),
            U::STORAGE,
        );
        let mut all = vec![params.as_entire_binding(), ops.as_entire_binding()];
        all.extend(resources);
        let bind = bind_resources(&self.device, layout, "resident", all);
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        if let Some((texture, src, bytes)) = fill {
            texture.record_fill(&mut enc, src, bytes);
        }
        super::record_dispatch(&mut enc, pipeline, &bind, groups);
        let submission = self.queue.submit(Some(enc.finish()));
        self.wait(submission)
    }
}

/// Bytes of four packed points (three vec4s): `transform.wgsl` moves whole
/// quads.
const QUAD_BYTES: u64 = 4 * POINT_BYTES;

/// `bytes` rounded up to whole quads of points (at least one).
const fn padded(bytes: u64) -> u64 {
    let b = bytes.next_multiple_of(QUAD_BYTES);
    if b == 0 {
        QUAD_BYTES
    } else {
        b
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
            let spare = self.spare.take();
            let out = self.moved(spare)?;
            self.replace_points(out);
        }
        Ok(())
    }

    /// The points with the pending transform applied, in `reuse` (when of
    /// the right size) or a new buffer: by the transform kernel where the
    /// buffer allows it, else by `blocks.wgsl`.
    fn moved(&self, reuse: Option<wgpu::Buffer>) -> Result<wgpu::Buffer, GpuError> {
        match self
            .ctx
            .run_one(&self.points, &self.pending, self.len, reuse.clone())?
        {
            Some(out) => Ok(out),
            None => self
                .ctx
                .run_blocks(&self.points, &[self.pending], self.len, false, reuse),
        }
    }

    /// Makes `out` (this module's own buffer) the points, keeping the
    /// previous points as the next pass's output when they are ours too.
    fn replace_points(&mut self, out: wgpu::Buffer) {
        let previous = std::mem::replace(&mut self.points, out);
        self.spare = self.own_points.then_some(previous);
        self.own_points = true;
        self.pending = IDENTITY;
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
            .run_blocks(&self.points, &composed, self.len, false, None)?;
        Ok(Self {
            ctx: self.ctx,
            points,
            len: self.len * ops.len(),
            pending: IDENTITY,
            spare: None,
            own_points: true,
        })
    }

    /// Moves block k of `block` points by `ops[k]` (after the pending
    /// transform), in one pass: all frames of a trajectory at once.
    pub(crate) fn move_blocks(&mut self, ops: &[AffineRows], block: usize) -> Result<(), GpuError> {
        let composed: Vec<AffineRows> =
            ops.iter().map(|o| compose_rows(o, &self.pending)).collect();
        let out = self
            .ctx
            .run_blocks(&self.points, &composed, block, true, self.spare.take())?;
        self.replace_points(out);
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
        let moved = self.moved(None)?;
        self.ctx
            .download_bytes(&moved, bytemuck::cast_slice_mut(out))
    }

    /// The device buffer of the points, as they are before the pending
    /// transform (call [`DeviceCoords::apply`] first to hand the result on).
    /// It holds them until the second pass after this call, which may
    /// reuse it as its output; take [`DeviceCoords::into_buffer`] to keep it.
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
