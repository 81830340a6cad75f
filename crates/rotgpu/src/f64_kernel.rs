//! f64 coordinates on the GPU itself, where the adapter has `SHADER_F64`
//! (lavapipe does): upload → dispatch → download of packed f64 xyz, in
//! chunks of one storage binding. The alternative that needs no f64 on the
//! device is [`crate::cpu::transform_f64_centred`].

use crate::context::{GpuContext, WORKGROUP_SIZE};
use crate::GpuError;
use rotcore::RigidTransform;
use wgpu::util::DeviceExt;

/// The WGSL source of the f64 kernel.
pub const TRANSFORM_F64_WGSL: &str = include_str!("shaders/transform_f64.wgsl");

/// Bytes of one packed xyz f64 point.
const POINT64_BYTES: u64 = 24;

/// The pipeline and layout of the f64 kernel.
pub(crate) struct F64Pipeline {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

impl F64Pipeline {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        use wgpu::BufferBindingType as B;
        let (layout, [pipeline]) = crate::context::build_pipelines(
            device,
            "transform_f64.wgsl",
            TRANSFORM_F64_WGSL,
            &[
                B::Uniform,
                B::Storage { read_only: true },
                B::Storage { read_only: true },
                B::Storage { read_only: false },
            ],
            ["transform_f64"],
        );
        Self { layout, pipeline }
    }
}

impl GpuContext {
    /// `true` when the device runs the f64 kernel (`SHADER_F64`).
    #[must_use]
    pub const fn has_f64(&self) -> bool {
        self.f64_pipeline.is_some()
    }

    /// `output[i] = R input[i] + t` in f64 on the GPU.
    ///
    /// # Errors
    /// [`GpuError::GpuUnavailable`] without `SHADER_F64`;
    /// [`GpuError::LengthMismatch`]; device errors.
    pub fn transform_f64(
        &self,
        input: &[[f64; 3]],
        output: &mut [[f64; 3]],
        transform: &RigidTransform<f64>,
    ) -> Result<(), GpuError> {
        crate::batch::check_len("output", input.len(), output.len())?;
        let Some(f64p) = &self.f64_pipeline else {
            return Err(GpuError::GpuUnavailable(format!(
                "{} lacks SHADER_F64; use the centred f32 path (Rotator::transform_f64)",
                self.adapter_name()
            )));
        };
        if input.is_empty() {
            return Ok(());
        }
        let rows = transform.to_rows();
        let tbuf = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("transform f64"),
                contents: bytemuck::cast_slice(&rows),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let wg = WORKGROUP_SIZE as usize;
        let chunk = crate::context::chunk_limit(self.limits(), POINT64_BYTES)
            .min(self.chunk_points)
            .min(input.len().next_multiple_of(wg));
        let bytes = chunk as u64 * POINT64_BYTES;
        use crate::context::buffer;
        use wgpu::BufferUsages as U;
        let inb = buffer(&self.device, "input f64", bytes, U::STORAGE | U::COPY_DST);
        let outb = buffer(&self.device, "output f64", bytes, U::STORAGE | U::COPY_SRC);
        let staging = buffer(
            &self.device,
            "staging f64",
            bytes,
            U::MAP_READ | U::COPY_DST,
        );
        let params = buffer(&self.device, "params f64", 16, U::UNIFORM | U::COPY_DST);
        let bind = crate::context::bind_buffers(
            &self.device,
            &f64p.layout,
            "transform f64",
            &[&params, &tbuf, &inb, &outb],
        );
        for (src, dst) in input.chunks(chunk).zip(output.chunks_mut(chunk)) {
            let n = src.len();
            let (gx, gy) = crate::batch::dispatch_size(
                n,
                1,
                self.max_row_groups,
                self.limits().max_compute_workgroups_per_dimension,
            )?;
            #[allow(clippy::cast_possible_truncation)]
            let p = [n as u32, gx * WORKGROUP_SIZE, 0, 0];
            self.queue
                .write_buffer(&params, 0, bytemuck::cast_slice(&p));
            self.queue.write_buffer(&inb, 0, bytemuck::cast_slice(src));
            let mut enc = self.encode_dispatch(&f64p.pipeline, &bind, gx, gy);
            let len = n as u64 * POINT64_BYTES;
            enc.copy_buffer_to_buffer(&outb, 0, &staging, 0, len);
            let submission = self.queue.submit(Some(enc.finish()));
            let done = crate::batch::map_read(&staging, len);
            self.read_back_bytes(
                &staging,
                len,
                submission,
                &done,
                bytemuck::cast_slice_mut(dst),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::TRANSFORM_F64_WGSL;
    use wgpu::naga;

    /// Validates the f64 shader with exactly the capability it needs.
    #[test]
    fn f64_shader_validates_with_float64_only() {
        let module = naga::front::wgsl::parse_str(TRANSFORM_F64_WGSL).expect("WGSL parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::FLOAT64,
        )
        .validate(&module)
        .expect("validates with FLOAT64");
        assert!(
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty()
            )
            .validate(&module)
            .is_err(),
            "f64 must need the FLOAT64 capability"
        );
    }
}
