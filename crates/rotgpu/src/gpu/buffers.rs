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

/// The uniform parameters of the stream kernels (`StreamParams` of
/// `shaders/prologue.wgsl`): count, transform index, grouped, threads a
/// row, and the transform every point uses when not grouped.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct StreamParams {
    pub counts: [u32; 4],
    pub transform: ShaderTransform,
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
    let resources: Vec<_> = buffers.iter().map(|b| b.as_entire_binding()).collect();
    bind_resources(device, layout, label, resources)
}

/// A bind group binding `resources[i]` at binding `i`.
pub(crate) fn bind_resources(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    resources: Vec<wgpu::BindingResource<'_>>,
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = (0u32..)
        .zip(resources)
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource })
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

/// Builds a bind-group layout whose binding `i` is of type `bindings[i]`,
/// and one compute pipeline per entry point of `source`.
pub(crate) fn build_shader<const N: usize>(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    bindings: &[wgpu::BindingType],
    entries: [&str; N],
) -> Shader<N> {
    let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = (0u32..)
        .zip(bindings)
        .map(|(binding, ty)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: *ty,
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
pub(crate) fn uniform_then_storage(writable: &[bool]) -> Vec<wgpu::BindingType> {
    std::iter::once(wgpu::BufferBindingType::Uniform)
        .chain(
            writable
                .iter()
                .map(|w| wgpu::BufferBindingType::Storage { read_only: !w }),
        )
        .map(|ty| wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        })
        .collect()
}

/// `bindings` with binding `i` an unfilterable float 2-D texture (the
/// streamed input, [`InputTexture`]).
pub(crate) fn texture_input(
    mut bindings: Vec<wgpu::BindingType>,
    i: usize,
) -> Vec<wgpu::BindingType> {
    bindings[i] = wgpu::BindingType::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable: false },
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    };
    bindings
}

/// Texels a row of [`InputTexture`] (`INPUT_WIDTH` of
/// `transform_input_texture.wgsl`).
pub(crate) const INPUT_WIDTH: u32 = 4096;

/// Bytes of one texel (rgba32float: four packed floats).
const TEXEL_BYTES: u64 = 16;

/// The input of a streamed chunk as `transform_input_texture.wgsl` reads
/// it: the chunk's packed floats, four to a texel, `INPUT_WIDTH` texels a
/// row, copied from the upload buffer on the device.
pub(crate) struct InputTexture {
    texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl InputTexture {
    /// A texture holding `bytes` (a multiple of 16) of packed floats.
    pub(crate) fn new(device: &wgpu::Device, bytes: u64) -> Self {
        let texels = bytes.div_ceil(TEXEL_BYTES).max(1);
        #[allow(clippy::cast_possible_truncation)] // rows ≤ the chunk's texels
        let rows = texels.div_ceil(u64::from(INPUT_WIDTH)) as u32;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("input texture"),
            size: wgpu::Extent3d {
                width: INPUT_WIDTH,
                height: rows,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Self { texture, view }
    }

    /// Bytes of packed floats the texture holds.
    pub(crate) fn capacity(&self) -> u64 {
        let size = self.texture.size();
        u64::from(size.width) * u64::from(size.height) * TEXEL_BYTES
    }

    /// Records the copy of the first `bytes` of `src` into the texture:
    /// the whole rows, then the part of the last one.
    pub(crate) fn record_fill(
        &self,
        enc: &mut wgpu::CommandEncoder,
        src: &wgpu::Buffer,
        bytes: u64,
    ) {
        let texels = bytes.div_ceil(TEXEL_BYTES);
        let width = u64::from(INPUT_WIDTH);
        let row_bytes = width * TEXEL_BYTES;
        let (rows, rest) = (texels / width, texels % width);
        #[allow(clippy::cast_possible_truncation)] // both within the texture
        let mut copy = |row: u64, width: u64, height: u64| {
            enc.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: src,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: row * row_bytes,
                        bytes_per_row: Some(row_bytes as u32),
                        rows_per_image: None,
                    },
                },
                wgpu::TexelCopyTextureInfo {
                    texture: &self.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: row as u32,
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: width as u32,
                    height: height as u32,
                    depth_or_array_layers: 1,
                },
            );
        };
        if rows > 0 {
            copy(0, width, rows);
        }
        if rest > 0 {
            copy(rows, rest, 1);
        }
    }
}

/// f32 points one [`InputTexture`] may hold on a device (a whole number of
/// workgroups; zero when the device's 2-D textures are narrower than a row).
pub(crate) fn texture_points(limits: &wgpu::Limits) -> usize {
    let dim = u64::from(limits.max_texture_dimension_2d);
    if dim < u64::from(INPUT_WIDTH) {
        return 0;
    }
    let points = u64::from(INPUT_WIDTH) * dim * TEXEL_BYTES / 12;
    let wg = u64::from(WORKGROUP_SIZE);
    usize::try_from(points / wg * wg).unwrap_or(usize::MAX)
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
    /// The input as the f32 kernels read it (`None` for f64 points, which
    /// read `input` itself).
    pub texture: Option<InputTexture>,
}

impl ChunkBuffers {
    fn new(
        device: &wgpu::Device,
        cap: usize,
        point_bytes: u64,
        mapped: bool,
        texture: bool,
    ) -> Self {
        let bytes = cap as u64 * point_bytes;
        use wgpu::BufferUsages as U;
        let (input_use, output_use, staging_bytes) = if mapped {
            (U::STORAGE | U::MAP_WRITE, U::STORAGE | U::MAP_READ, 4)
        } else {
            (U::STORAGE | U::COPY_DST, U::STORAGE | U::COPY_SRC, bytes)
        };
        let input_use = if texture {
            input_use | U::COPY_SRC
        } else {
            input_use
        };
        Self {
            cap,
            mapped,
            texture: texture.then(|| InputTexture::new(device, bytes)),
            params: buffer(
                device,
                "params",
                size_of::<StreamParams>() as u64,
                U::UNIFORM | U::COPY_DST,
            ),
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
    /// The kernels read the input through an [`InputTexture`].
    texture: bool,
    pairs: [Option<ChunkBuffers>; 2],
    transforms: Option<wgpu::Buffer>,
}

impl ChunkPool {
    pub(crate) const fn new(point_bytes: u64, texture: bool) -> Self {
        Self {
            point_bytes,
            texture,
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
            self.pairs[s] = Some(ChunkBuffers::new(
                device,
                cap,
                self.point_bytes,
                mapped,
                self.texture,
            ));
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
