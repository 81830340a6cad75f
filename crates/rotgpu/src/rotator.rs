//! Choosing the device: GPU, CPU, or the GPU when there is one — always the
//! caller's explicit choice.

use crate::{cpu, GpuContext, GpuError, Kernel};
use rotcore::RigidTransform;

/// Where a batch runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Device {
    /// The GPU if an adapter is found, otherwise the CPU (the reason is kept).
    #[default]
    Auto,
    /// The CPU path only.
    Cpu,
    /// The GPU only: no adapter is an error.
    Gpu,
}

impl core::str::FromStr for Device {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "gpu" => Ok(Self::Gpu),
            _ => Err(format!("unknown device {s:?}: expected auto, gpu or cpu")),
        }
    }
}

/// A batch transformer on the chosen device.
#[derive(Debug)]
pub struct Rotator {
    gpu: Option<GpuContext>,
    /// Why the GPU is not used, when it is not.
    cpu_reason: Option<String>,
    kernel: Kernel,
}

impl Rotator {
    /// Sets up the chosen device.
    ///
    /// # Errors
    /// With [`Device::Gpu`], whatever [`GpuContext::new`] returns.
    pub fn new(device: Device) -> Result<Self, GpuError> {
        match device {
            Device::Cpu => Ok(Self::cpu("the CPU was chosen")),
            Device::Gpu => Ok(Self::from_context(GpuContext::new()?)),
            Device::Auto => Ok(match GpuContext::new() {
                Ok(ctx) => Self::from_context(ctx),
                Err(e) => Self::cpu(&e.to_string()),
            }),
        }
    }
    /// A GPU rotator over an existing context.
    #[must_use]
    pub fn from_context(ctx: GpuContext) -> Self {
        Self {
            gpu: Some(ctx),
            cpu_reason: None,
            kernel: Kernel::default(),
        }
    }
    fn cpu(reason: &str) -> Self {
        Self {
            gpu: None,
            cpu_reason: Some(reason.to_owned()),
            kernel: Kernel::default(),
        }
    }
    /// Selects the GPU kernel.
    #[must_use]
    pub const fn with_kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }
    /// The GPU context, when the GPU is used.
    #[must_use]
    pub const fn gpu(&self) -> Option<&GpuContext> {
        self.gpu.as_ref()
    }
    /// Why the CPU is used, when it is.
    #[must_use]
    pub fn cpu_reason(&self) -> Option<&str> {
        self.cpu_reason.as_deref()
    }
    /// `"gpu: <adapter>"` or `"cpu"`.
    #[must_use]
    pub fn describe(&self) -> String {
        self.gpu.as_ref().map_or_else(
            || "cpu".to_owned(),
            |g| {
                format!(
                    "gpu: {} ({:?})",
                    g.adapter_name(),
                    g.adapter_info().device_type
                )
            },
        )
    }
    /// `output[i] = R input[i] + t` on the chosen device.
    ///
    /// # Errors
    /// As [`GpuContext::transform`] / [`cpu::transform`].
    pub fn transform(
        &self,
        input: &[[f32; 3]],
        output: &mut [[f32; 3]],
        t: &RigidTransform<f64>,
    ) -> Result<(), GpuError> {
        match &self.gpu {
            Some(g) => g.transform(input, output, t, self.kernel),
            None => cpu::transform(input, output, t),
        }
    }
    /// f64 coordinates. On the CPU, in f64 at memory speed
    /// ([`cpu::transform_f64`]: the identity is exact and every product
    /// correctly rounded); on a GPU with `SHADER_F64`, in f64 on the device
    /// (error ≈ 4 ε64 of the coordinates); on a GPU without it, through f32
    /// offsets from the centroid ([`cpu::transform_f64_centred`]; error ≈
    /// 5 ε32 of the structure's extent, not of its distance from the
    /// origin) — [`Rotator::f64_is_exact`] tells the three apart.
    ///
    /// # Errors
    /// As [`Rotator::transform`].
    pub fn transform_f64(
        &self,
        input: &[[f64; 3]],
        output: &mut [[f64; 3]],
        t: &RigidTransform<f64>,
    ) -> Result<(), GpuError> {
        match &self.gpu {
            None => cpu::transform_f64(input, output, t),
            Some(g) if g.has_f64() => g.transform_f64(input, output, t),
            Some(g) => cpu::transform_f64_centred(input, output, t, |i, o, r| {
                g.transform(i, o, r, self.kernel)
            }),
        }
    }

    /// `false` when [`Rotator::transform_f64`] rounds through f32 (a GPU
    /// without `SHADER_F64`): such results carry f32's error on the
    /// structure's extent and should not be written to files that promise
    /// f64 precision.
    #[must_use]
    pub fn f64_is_exact(&self) -> bool {
        self.gpu.as_ref().is_none_or(GpuContext::has_f64)
    }
}
