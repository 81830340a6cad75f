//! Buffers and pipelines: the small set of wgpu helpers every job uses —
//! creating and binding buffers, the shaders' transform record, the pool
//! of chunk buffers, building pipelines, dispatch sizes. No job logic here.

use crate::affine::{round_rows, AffineRows};
use crate::GpuError;
use bytemuck::{Pod, Zeroable};
use std::sync::mpsc;

/// Invocations per workgroup (every shader's `@workgroup_size`).
pub(crate) const WORKGROUP_SIZE: u32 = 256;

/// One transform as `transform.wgsl` reads it (64 bytes, `std430`): the
/// quaternion (λ, μ, ν, ρ) for the S·S kernel and the rows of R with t in
/// the fourth lane for the matrix kernel.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct ShaderTransform {
    /// (λ, μ, ν, ρ); zero for an operator given only as rows.
    pub q: [f32; 4],
    /// Rows of R, translation component in `[3]`.
    pub rows: [[f32; 4]; 3],
}

impl ShaderTransform {
    /// Rows rounded to f32 once per element, with the quaternion when the
    /// operator is a rigid transform (the S·S kernel needs it).
    #[allow(clippy::cast_possible_truncation)]
    pub(crate) fn new(rows: &AffineRows, q: Option<[f64; 4]>) -> Self {
        Self {
            q: q.map_or([0.0; 4], |q| q.map(|x| x as f32)),
            rows: round_rows(rows),
        }
    }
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

/// A buffer holding `contents`.
pub(crate) fn buffer_init(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage,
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

/// A compiled shader: its bind-group layout and one pipeline per entry point.
pub(crate) struct Shader<const N: usize> {
    pub layout: wgpu::BindGroupLayout,
    pub pipelines: [wgpu::ComputePipeline; N],
}

/// Builds a bind-group layout whose binding `i` is a buffer of type
/// `bindings[i]`, and one compute pipeline per entry point of `source`.
pub(crate) fn build_shader<const N: usize>(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    bindings: &[wgpu::BufferBindingType],
    entries: [&str; N],
) -> Shader<N> {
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
    Shader { layout, pipelines }
}

/// Binding types of `n` buffers: a uniform first, then storage buffers
/// (`true` = read-write).
pub(crate) fn uniform_then_storage(writable: &[bool]) -> Vec<wgpu::BufferBindingType> {
    std::iter::once(wgpu::BufferBindingType::Uniform)
        .chain(
            writable
                .iter()
                .map(|w| wgpu::BufferBindingType::Storage { read_only: !w }),
        )
        .collect()
}

/// Workgroup counts (x, y) of a 2-D dispatch covering `n` items at
/// `per_thread` items an invocation.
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

/// Largest whole-workgroup count of `point_bytes`-byte points that fits one
/// storage binding and one buffer.
pub(crate) fn chunk_limit(limits: &wgpu::Limits, point_bytes: u64) -> usize {
    let points = binding_bytes(limits) / point_bytes;
    let wg = u64::from(WORKGROUP_SIZE);
    usize::try_from((points / wg).max(1) * wg).unwrap_or(usize::MAX)
}

/// The bytes one storage binding (and one buffer) may hold.
pub(crate) fn binding_bytes(limits: &wgpu::Limits) -> u64 {
    limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
}

/// `Err(TooLarge)` when `bytes` exceed one storage binding.
pub(crate) fn check_binding(
    limits: &wgpu::Limits,
    what: &'static str,
    bytes: u64,
) -> Result<(), GpuError> {
    let limit = binding_bytes(limits);
    if bytes > limit {
        return Err(GpuError::TooLarge {
            what,
            requested: bytes,
            limit,
        });
    }
    Ok(())
}

/// Starts mapping the first `bytes` of `buffer` for reading.
pub(crate) fn map_read(
    buffer: &wgpu::Buffer,
    bytes: u64,
) -> mpsc::Receiver<Result<(), wgpu::BufferAsyncError>> {
    let (tx, done) = mpsc::channel();
    buffer
        .slice(..bytes)
        .map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
    done
}

/// The buffers of one chunk in flight: parameters, input, output, staging
/// (for devices whose storage buffers cannot be mapped) and group indices.
pub(crate) struct ChunkBuffers {
    /// Points the buffers hold.
    pub cap: usize,
    /// Input and output are mapped directly (no staging copy).
    pub mapped: bool,
    pub params: wgpu::Buffer,
    pub input: wgpu::Buffer,
    pub output: wgpu::Buffer,
    pub staging: wgpu::Buffer,
    pub groups: wgpu::Buffer,
}

impl ChunkBuffers {
    fn new(device: &wgpu::Device, cap: usize, point_bytes: u64, mapped: bool) -> Self {
        let bytes = cap as u64 * point_bytes;
        use wgpu::BufferUsages as U;
        let (input_use, output_use, staging_bytes) = if mapped {
            (U::STORAGE | U::MAP_WRITE, U::STORAGE | U::MAP_READ, 4)
        } else {
            (U::STORAGE | U::COPY_DST, U::STORAGE | U::COPY_SRC, bytes)
        };
        Self {
            cap,
            mapped,
            params: buffer(device, "params", 16, U::UNIFORM | U::COPY_DST),
            input: buffer(device, "input", bytes, input_use),
            output: buffer(device, "output", bytes, output_use),
            staging: buffer(device, "staging", staging_bytes, U::MAP_READ | U::COPY_DST),
            groups: buffer(device, "groups", cap as u64 * 4, U::STORAGE | U::COPY_DST),
        }
    }

    /// The buffer the result is read from.
    pub fn readback(&self) -> &wgpu::Buffer {
        if self.mapped {
            &self.output
        } else {
            &self.staging
        }
    }
}

/// The two alternating chunk-buffer sets of one point size (f32 or f64
/// points), kept in the context and reused by later calls (grown only when
/// a larger chunk comes), and the transforms of the current call.
pub(crate) struct ChunkPool {
    point_bytes: u64,
    pairs: [Option<ChunkBuffers>; 2],
    transforms: Option<wgpu::Buffer>,
}

impl ChunkPool {
    pub(crate) const fn new(point_bytes: u64) -> Self {
        Self {
            point_bytes,
            pairs: [None, None],
            transforms: None,
        }
    }

    /// A storage buffer holding `data`, reusing the previous one when it is
    /// large enough (every earlier call has finished with it: a job drains
    /// its chunks before returning, and the queue orders the write).
    pub(crate) fn transforms(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &[u8],
    ) -> wgpu::Buffer {
        let need = (data.len() as u64).max(64);
        if self.transforms.as_ref().is_none_or(|b| b.size() < need) {
            self.transforms = Some(buffer(
                device,
                "transforms",
                need.next_power_of_two(),
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            ));
        }
        let b = self
            .transforms
            .clone()
            .expect("transforms buffer was just ensured");
        queue.write_buffer(&b, 0, data);
        b
    }

    /// Chunk buffers set `s` (0 or 1) holding at least `cap` points.
    pub(crate) fn ensure(
        &mut self,
        device: &wgpu::Device,
        s: usize,
        cap: usize,
        mapped: bool,
    ) -> &ChunkBuffers {
        let fits = self.pairs[s]
            .as_ref()
            .is_some_and(|b| b.cap >= cap && b.mapped == mapped);
        if !fits {
            self.pairs[s] = Some(ChunkBuffers::new(device, cap, self.point_bytes, mapped));
        }
        self.pairs[s]
            .as_ref()
            .expect("chunk buffers were just created")
    }

    /// Chunk buffers set `s`, when created.
    pub(crate) fn get(&self, s: usize) -> Option<&ChunkBuffers> {
        self.pairs[s].as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_goes_two_dimensional_past_the_row_limit() {
        let per_group = 4 * WORKGROUP_SIZE as usize;
        assert_eq!(dispatch_size(1, 4, 65535, 65535).unwrap(), (1, 1));
        assert_eq!(dispatch_size(per_group, 4, 65535, 65535).unwrap(), (1, 1));
        assert_eq!(
            dispatch_size(per_group + 1, 4, 65535, 65535).unwrap(),
            (2, 1)
        );
        assert_eq!(dispatch_size(5 * per_group, 4, 2, 65535).unwrap(), (2, 3));
        let n = 65536 * per_group;
        assert_eq!(dispatch_size(n, 4, 65535, 65535).unwrap(), (65535, 2));
        assert!(dispatch_size(n, 4, 1, 65535).is_err());
    }
}
