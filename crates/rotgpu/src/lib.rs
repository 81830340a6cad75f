//! # rotgpu — bulk rotation of atom arrays on the GPU, checked on the CPU
//!
//! Rotates packed xyz coordinates (`&[[f32; 3]]`, 12 bytes a point) by the
//! homogeneous S·S transform of SPEC.md §6 in WGSL compute shaders on wgpu,
//! and proves results against an f64 CPU reference.
//!
//! * [`context`]: finding an adapter or taking the caller's device; the
//!   pipelines (created once).
//! * [`batch`]: the data path — upload → dispatch → download — in chunks
//!   sized from the device limits, double-buffered.
//! * [`cpu`]: the fast CPU path (fallback and reference), f32 and f64, each
//!   in SIMD registers at memory speed.
//! * [`f64_kernel`]: f64 coordinates on devices with `SHADER_F64`.
//! * [`verify`]: the error bound and the comparison report.
//! * [`superpose_cpu`]: trajectory alignment and the all-pairs RMSD matrix
//!   on the CPU (rayon, AVX2).
//! * [`rotator`]: the explicit device choice (`Auto` / `Cpu` / `Gpu`).
//!
//! ```no_run
//! use rotcore::{Quaternion, RigidTransform, Vec3};
//! use rotgpu::{GpuContext, Kernel};
//! let ctx = GpuContext::new()?;
//! let q = Quaternion::from_axis_angle_unchecked(Vec3::Z, 0.5);
//! let t = RigidTransform::new(q, Vec3::new(1.0, 0.0, 0.0));
//! let points = vec![[1.0f32, 2.0, 3.0]; 1000];
//! let mut out = vec![[0.0f32; 3]; 1000];
//! ctx.transform(&points, &mut out, &t, Kernel::Matrix)?;
//! let report = ctx.verify(&points, &t, Kernel::Matrix)?;
//! assert!(report.within_bound());
//! # Ok::<(), rotgpu::GpuError>(())
//! ```

pub mod batch;
pub mod context;
pub mod cpu;
mod error;
pub mod f64_kernel;
pub mod rotator;
pub mod superpose_cpu;
pub mod synthetic;
pub mod transform;
pub mod verify;

pub use context::{GpuContext, Kernel};
pub use error::GpuError;
pub use rotator::{Device, Rotator};
pub use transform::GpuTransform;
pub use verify::{Bound, Report};

impl GpuContext {
    /// Runs `kernel` on `input` and compares with the f64 reference under
    /// the kernel's bound ([`verify`]).
    ///
    /// # Errors
    /// As [`GpuContext::transform`].
    pub fn verify(
        &self,
        input: &[[f32; 3]],
        t: &rotcore::RigidTransform<f64>,
        kernel: Kernel,
    ) -> Result<Report, GpuError> {
        let mut out = batch::try_alloc_points(input.len())?;
        self.transform(input, &mut out, t, kernel)?;
        let bound = match kernel {
            Kernel::Matrix => Bound::Matrix,
            Kernel::DiamondSS => Bound::Homogeneous,
        };
        Ok(verify::compare(input, &out, t, bound))
    }
}
