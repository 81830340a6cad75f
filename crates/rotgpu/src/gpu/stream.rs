//! Host points through the device: **upload → dispatch → download**, in
//! chunks of at most one storage binding (sized from `device.limits()`).
//! Two chunk-buffer sets alternate: while the device works on chunk k + 1,
//! the host copies chunk k out. The buffers are kept in the context and
//! reused by later calls. f32 points (`transform.wgsl`, four points an
//! invocation, reading the chunk through a texture it is copied into on the
//! device) and f64 points (`transform_f64.wgsl`, `SHADER_F64`) share this
//! one path.

use super::buffers::{
    bind_resources, ChunkBuffers, ChunkPool, ShaderTransform, StreamParams, WORKGROUP_SIZE,
};
use super::{
    transform_pipeline, GpuContext, Kernel, POINT64_BYTES, POINTS_PER_THREAD, POINT_BYTES,
};
use crate::affine::{affine_rows, AffineRows};
use crate::checks::{check_groups, check_len, ensemble_len};
use crate::GpuError;
use bytemuck::Pod;
use rotcore::RigidTransform;
use std::sync::{mpsc, Mutex};

/// One chunk of work: input points, optional group indices, where the
/// result goes, and which transform applies (when not grouped).
struct Chunk<'a, P> {
    input: &'a [P],
    groups: Option<&'a [u32]>,
    output: &'a mut [P],
    transform_index: u32,
}

/// A chunk in flight: its result is being mapped for reading.
struct InFlight<'a, P> {
    set: usize,
    output: &'a mut [P],
    bytes: u64,
    done: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
    submission: wgpu::SubmissionIndex,
}

/// What a stream job runs: the pipeline, its pool, the point layout.
struct Path<'a> {
    pipeline: &'a wgpu::ComputePipeline,
    layout: &'a wgpu::BindGroupLayout,
    pool: &'a Mutex<ChunkPool>,
    point_bytes: u64,
    per_thread: usize,
    chunk_points: usize,
}

impl GpuContext {
    fn path32(&self, kernel: Kernel, grouped: bool) -> Path<'_> {
        let s = &self.pipelines.stream_texture;
        Path {
            pipeline: &s.pipelines[transform_pipeline(kernel, grouped)],
            layout: &s.layout,
            pool: &self.pool,
            point_bytes: POINT_BYTES,
            per_thread: POINTS_PER_THREAD,
            chunk_points: self.chunk_points,
        }
    }

    fn path64(&self) -> Result<Path<'_>, GpuError> {
        let s = self
            .pipelines
            .stream_f64
            .as_ref()
            .ok_or_else(|| GpuError::GpuUnavailable {
                adapter: self.adapter_name().to_owned(),
                feature: "SHADER_F64",
            })?;
        // The same bytes per chunk as f32: half the points.
        let wg = WORKGROUP_SIZE as usize;
        let chunk = (self.chunk_points / 2 / wg).max(1) * wg;
        Ok(Path {
            pipeline: &s.pipelines[0],
            layout: &s.layout,
            pool: &self.pool_f64,
            point_bytes: POINT64_BYTES,
            per_thread: 1,
            chunk_points: chunk,
        })
    }

    /// `output[i] = R input[i] + t` for one operator (rows of `[R | t]`).
    pub(crate) fn stream_one(
        &self,
        input: &[[f32; 3]],
        t: &RigidTransform<f64>,
        output: &mut [[f32; 3]],
        kernel: Kernel,
    ) -> Result<(), GpuError> {
        check_len("output", input.len(), output.len())?;
        let packed = [shader_transform(t)];
        let path = self.path32(kernel, false);
        let chunks = chunked(input, output, path.chunk_points, 0);
        self.run(&path, bytemuck::cast_slice(&packed), &packed, chunks)
    }

    /// Ensemble: block m of `output` is `ops[m]` applied to every input
    /// point. The S·S kernel needs rigid transforms (`q`); the matrix
    /// kernel takes any operator rows.
    pub(crate) fn stream_ensemble(
        &self,
        input: &[[f32; 3]],
        ops: &[AffineRows],
        quats: Option<&[[f64; 4]]>,
        output: &mut [[f32; 3]],
        kernel: Kernel,
    ) -> Result<(), GpuError> {
        check_len(
            "ensemble output",
            ensemble_len(input.len(), ops.len())?,
            output.len(),
        )?;
        let packed = self.pack(ops, quats)?;
        if input.is_empty() {
            return Ok(());
        }
        let path = self.path32(kernel, false);
        let cp = path.chunk_points;
        let chunks = output
            .chunks_mut(input.len())
            .enumerate()
            .flat_map(|(m, block)| {
                #[allow(clippy::cast_possible_truncation)]
                chunked(input, block, cp, m as u32)
            });
        self.run(&path, bytemuck::cast_slice(&packed), &packed, chunks)
    }

    /// Grouped: point i moves by `transforms[groups[i]]`.
    pub(crate) fn stream_grouped(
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
        let rows: Vec<AffineRows> = transforms.iter().map(affine_rows).collect();
        let quats: Vec<[f64; 4]> = transforms.iter().map(|t| t.rotation.to_array()).collect();
        let packed = self.pack(&rows, Some(&quats))?;
        let path = self.path32(kernel, true);
        let cp = path.chunk_points;
        let chunks = input
            .chunks(cp)
            .zip(groups.chunks(cp))
            .zip(output.chunks_mut(cp))
            .map(|((i, g), o)| Chunk {
                input: i,
                groups: Some(g),
                output: o,
                transform_index: 0,
            });
        self.run(&path, bytemuck::cast_slice(&packed), &packed, chunks)
    }

    /// `output[i] = R input[i] + t` in f64 on the device (`SHADER_F64`).
    pub(crate) fn stream_f64(
        &self,
        input: &[[f64; 3]],
        rows: &AffineRows,
        output: &mut [[f64; 3]],
    ) -> Result<(), GpuError> {
        check_len("output", input.len(), output.len())?;
        let path = self.path64()?;
        let chunks = chunked(input, output, path.chunk_points, 0);
        self.run(&path, bytemuck::cast_slice(rows), &[], chunks)
    }

    /// Packs operators, checking they fit one storage binding.
    fn pack(
        &self,
        ops: &[AffineRows],
        quats: Option<&[[f64; 4]]>,
    ) -> Result<Vec<ShaderTransform>, GpuError> {
        let bytes = crate::checks::checked_bytes(
            "transforms buffer (bytes)",
            &[ops.len()],
            size_of::<ShaderTransform>() as u64,
        )?;
        let limit = self.limits.max_storage_buffer_binding_size;
        if bytes > limit {
            return Err(GpuError::TooLarge {
                what: "transforms buffer (bytes)",
                requested: bytes,
                limit,
            });
        }
        Ok(ops
            .iter()
            .enumerate()
            .map(|(k, r)| ShaderTransform::new(r, quats.map(|q| q[k])))
            .collect())
    }

    /// Runs the chunks through the two buffer sets: upload, dispatch, copy
    /// to staging, map; the previous chunk of the same set is copied out
    /// first. `transforms` is the transforms buffer's contents; `records`
    /// the f32 records, of which each chunk's goes into its uniform
    /// parameters (empty for f64 points).
    fn run<'a, P: Pod>(
        &self,
        path: &Path<'_>,
        transforms: &[u8],
        records: &[ShaderTransform],
        chunks: impl Iterator<Item = Chunk<'a, P>>,
    ) -> Result<(), GpuError> {
        let mut pool = path
            .pool
            .lock()
            .map_err(|_| crate::DeviceFailure::PoolPoisoned)?;
        let tbuf = pool.transforms(&self.device, &self.queue, transforms);
        let mut in_flight: [Option<InFlight<'a, P>>; 2] = [None, None];
        let mut result = Ok(());
        for (k, chunk) in chunks.enumerate() {
            let s = k % 2;
            if let Some(p) = in_flight[s].take() {
                result = self.finish(&pool, p);
                if result.is_err() {
                    break;
                }
            }
            match self.submit(path, &mut pool, (s, &tbuf, records), chunk) {
                Ok(p) => in_flight[s] = p,
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        // Drain what is still in flight; after an earlier error, still unmap.
        for p in in_flight.into_iter().flatten() {
            let r = self.finish(&pool, p);
            if result.is_ok() {
                result = r;
            }
        }
        result
    }

    /// Upload and dispatch one chunk; start mapping its result.
    fn submit<'a, P: Pod>(
        &self,
        path: &Path<'_>,
        pool: &mut ChunkPool,
        (s, tbuf, records): (usize, &wgpu::Buffer, &[ShaderTransform]),
        chunk: Chunk<'a, P>,
    ) -> Result<Option<InFlight<'a, P>>, GpuError> {
        let n = chunk.input.len();
        if n == 0 {
            return Ok(None);
        }
        let (gx, gy) = self.dispatch_size(n, path.per_thread)?;
        // Capacity: this chunk rounded up to a workgroup (never above the
        // chunk limit), so the loads and stores of a last partial quad (the
        // kernel moves whole quads) stay inside.
        let wg = WORKGROUP_SIZE as usize;
        let bufs = pool.ensure(&self.device, s, n.div_ceil(wg) * wg, self.mapped_io);
        let bytes = crate::checks::checked_bytes("chunk (bytes)", &[n], path.point_bytes)?;
        // Upload.
        if bufs.mapped {
            self.write_mapped(&bufs.input, bytemuck::cast_slice(chunk.input))?;
        } else {
            self.queue
                .write_buffer(&bufs.input, 0, bytemuck::cast_slice(chunk.input));
        }
        let grouped = u32::from(chunk.groups.is_some());
        if let Some(g) = chunk.groups {
            self.queue
                .write_buffer(&bufs.groups, 0, bytemuck::cast_slice(g));
        }
        #[allow(clippy::cast_possible_truncation)]
        let params = StreamParams {
            counts: [
                n as u32,
                chunk.transform_index,
                grouped,
                gx * WORKGROUP_SIZE,
            ],
            transform: records
                .get(chunk.transform_index as usize)
                .copied()
                .unwrap_or_else(bytemuck::Zeroable::zeroed),
        };
        self.queue
            .write_buffer(&bufs.params, 0, bytemuck::bytes_of(&params));
        let enc = self.encode_chunk(path, bufs, tbuf, bytes, (gx, gy));
        let submission = self.queue.submit(Some(enc.finish()));
        let done = super::buffers::map_read(bufs.readback(), bytes);
        Ok(Some(InFlight {
            set: s,
            output: chunk.output,
            bytes,
            done,
            submission,
        }))
    }

    /// The commands of one uploaded chunk: f32 points copied into the input
    /// texture, the dispatch, and the copy of the result where the host can
    /// map it (when the output is not mapped itself).
    fn encode_chunk(
        &self,
        path: &Path<'_>,
        bufs: &ChunkBuffers,
        tbuf: &wgpu::Buffer,
        bytes: u64,
        groups: (u32, u32),
    ) -> wgpu::CommandEncoder {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        let input = match &bufs.texture {
            Some(tex) => {
                tex.record_fill(&mut enc, &bufs.input, bytes);
                wgpu::BindingResource::TextureView(&tex.view)
            }
            None => bufs.input.as_entire_binding(),
        };
        let bind = bind_resources(
            &self.device,
            path.layout,
            "transform",
            vec![
                bufs.params.as_entire_binding(),
                tbuf.as_entire_binding(),
                input,
                bufs.output.as_entire_binding(),
                bufs.groups.as_entire_binding(),
            ],
        );
        super::record_dispatch(&mut enc, path.pipeline, &bind, groups);
        if !bufs.mapped {
            enc.copy_buffer_to_buffer(&bufs.output, 0, &bufs.staging, 0, bytes);
        }
        enc
    }

    /// Download: waits for a chunk, copies it out and unmaps.
    fn finish<P: Pod>(&self, pool: &ChunkPool, p: InFlight<'_, P>) -> Result<(), GpuError> {
        let bufs = pool
            .get(p.set)
            .ok_or(crate::DeviceFailure::MissingChunkBuffers { set: p.set })?;
        self.read_back(
            bufs.readback(),
            p.bytes,
            p.submission,
            &p.done,
            bytemuck::cast_slice_mut(p.output),
        )
    }
}

/// Pairs `input` and `output` chunk by chunk, all with one transform.
fn chunked<'a, P>(
    input: &'a [P],
    output: &'a mut [P],
    chunk_points: usize,
    transform_index: u32,
) -> impl Iterator<Item = Chunk<'a, P>> {
    input
        .chunks(chunk_points)
        .zip(output.chunks_mut(chunk_points))
        .map(move |(i, o)| Chunk {
            input: i,
            groups: None,
            output: o,
            transform_index,
        })
}

/// The shader record of a rigid transform (rows and quaternion).
pub(crate) fn shader_transform(t: &RigidTransform<f64>) -> ShaderTransform {
    ShaderTransform::new(&affine_rows(t), Some(t.rotation.to_array()))
}
