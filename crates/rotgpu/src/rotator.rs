//! [`Rotator`]: the crate's one entry point for bulk work, on the device
//! the caller chose — or, with [`DeviceChoice::Auto`], on the faster one
//! for each job's shape, saying which and why.
//!
//! Every method takes its inputs first and its output last.

use crate::affine::{affine_rows, AffineRows};
use crate::superpose::{self, cpu as kernels, Element, FitOptions, FrameFit, RmsdMatrix};
use crate::verify::{compare, Report};
use crate::{cpu, GpuContext, GpuError, Kernel};
use rotcore::RigidTransform;

/// Where bulk work runs (named apart from `wgpu::Device`).
///
/// # Examples
///
/// ```
/// use rotgpu::{DeviceChoice, Rotator, Workload};
/// // `Cpu` always works; `Gpu` is an error without an adapter; `Auto` picks
/// // per job and says which (a software adapter never wins over the CPU).
/// let rot = Rotator::new(DeviceChoice::Cpu)?;
/// assert!(rot.device_for(Workload::Ensemble).is_none());
/// assert!(rot.describe().starts_with("cpu"));
/// let auto = Rotator::new(DeviceChoice::Auto)?;
/// println!("{}", auto.describe_for(Workload::Ensemble));
/// # Ok::<(), rotgpu::GpuError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DeviceChoice {
    /// The faster path for each job: a hardware GPU for the jobs whose
    /// shape favours it ([`Workload::favours_gpu`]), the CPU otherwise. A
    /// software adapter (lavapipe/llvmpipe, SwiftShader, WARP: it runs on
    /// the same cores) is never chosen over the CPU path, unless
    /// `WGPU_ADAPTER_NAME` names it.
    #[default]
    Auto,
    /// The CPU path only.
    Cpu,
    /// The GPU for every job, whatever the adapter: no adapter is an error.
    Gpu,
}

/// A device name that is not `auto`, `cpu` or `gpu`.
///
/// ```
/// use rotgpu::{DeviceChoice, DeviceChoiceError};
/// assert_eq!("gpu".parse::<DeviceChoice>(), Ok(DeviceChoice::Gpu));
/// let e: DeviceChoiceError = "tpu".parse::<DeviceChoice>().unwrap_err();
/// assert_eq!(e.given, "tpu");
/// assert_eq!(e.to_string(), "unknown device \"tpu\": expected auto, gpu or cpu");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown device {given:?}: expected auto, gpu or cpu")]
pub struct DeviceChoiceError {
    /// The name given.
    pub given: String,
}

impl core::str::FromStr for DeviceChoice {
    type Err = DeviceChoiceError;
    fn from_str(s: &str) -> Result<Self, DeviceChoiceError> {
        match s {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "gpu" => Ok(Self::Gpu),
            _ => Err(DeviceChoiceError {
                given: s.to_owned(),
            }),
        }
    }
}

/// The shape of a job, for [`DeviceChoice::Auto`]'s choice.
///
/// # Examples
///
/// ```
/// use rotgpu::Workload;
/// // One pass over host points is bound by the host↔device link ...
/// assert!(!Workload::Transform.favours_gpu());
/// // ... while M transforms × N points do M× the work per byte moved.
/// assert!(Workload::Ensemble.favours_gpu());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Workload {
    /// One transform of host points (single, in place, f32 or f64).
    Transform,
    /// Per-point transforms of host points (rigid groups).
    Grouped,
    /// M transforms × N points (rotation searches).
    Ensemble,
    /// K operators × N atoms (symmetry or assembly expansion).
    Expand,
    /// F frames × N atoms onto a reference.
    Align,
    /// All F² pairs of F frames.
    RmsdMatrix,
}

impl Workload {
    /// `true` where a GPU pays: work or output large against the bytes
    /// moved across the host↔device link. One pass over host points is
    /// bound by that link (PCIe 4/5 ×16: 25–50 GB/s each way, 24 bytes a
    /// point: 1–2 G points/s), below what the host's cores stream.
    #[must_use]
    pub const fn favours_gpu(self) -> bool {
        !matches!(self, Self::Transform | Self::Grouped)
    }
}

/// Bulk work on the chosen device: single, in-place, grouped, ensemble
/// and f64 transforms, expansion, trajectory alignment, RMSD matrices.
///
/// ```
/// use rotcore::{Quaternion, RigidTransform, Vec3};
/// use rotgpu::{DeviceChoice, Rotator};
/// let rot = Rotator::new(DeviceChoice::Cpu)?;
/// let quarter = Quaternion::from_axis_angle_unchecked(Vec3::Z, std::f64::consts::FRAC_PI_2);
/// let t = RigidTransform::new(quarter, Vec3::new(0.0, 0.0, 1.0));
/// let atoms = [[1.0f32, 0.0, 0.0]; 8];
/// let mut out = [[0.0f32; 3]; 8];
/// rot.transform(&atoms, &t, &mut out)?; // inputs first, output last
/// assert!((out[0][1] - 1.0).abs() < 1e-6 && (out[0][2] - 1.0).abs() < 1e-6);
/// # Ok::<(), rotgpu::GpuError>(())
/// ```
#[derive(Debug)]
pub struct Rotator {
    gpu: Option<GpuContext>,
    choice: DeviceChoice,
    /// The adapter was named by `WGPU_ADAPTER_NAME`: use it for every job.
    named: bool,
    /// Why the device is what it is.
    reason: String,
    kernel: Kernel,
}

impl Rotator {
    /// Sets up the chosen device.
    ///
    /// # Errors
    /// With [`DeviceChoice::Gpu`], whatever [`GpuContext::new`] returns.
    pub fn new(choice: DeviceChoice) -> Result<Self, GpuError> {
        let named = std::env::var_os("WGPU_ADAPTER_NAME").is_some();
        let (gpu, reason) = match choice {
            DeviceChoice::Cpu => (None, "the CPU was chosen".to_owned()),
            DeviceChoice::Gpu => {
                let g = GpuContext::new()?;
                let why = format!("the GPU was chosen ({})", kind(&g));
                (Some(g), why)
            }
            DeviceChoice::Auto => match GpuContext::new() {
                Err(e) => (None, format!("no usable GPU: {e}")),
                Ok(g) if g.is_software() && !named => {
                    let why = format!(
                        "the only adapter, {}, is a software rasteriser on these same cores, \
                         slower than the CPU path (choose gpu, or set WGPU_ADAPTER_NAME, to use it)",
                        g.adapter_name()
                    );
                    (None, why)
                }
                Ok(g) if named => {
                    let why = format!("WGPU_ADAPTER_NAME chose {}", kind(&g));
                    (Some(g), why)
                }
                Ok(g) => {
                    let why = format!(
                        "{} for ensembles, expansion, alignment and RMSD matrices; the CPU for \
                         single and grouped transforms of host memory (bound by the host-device link)",
                        kind(&g)
                    );
                    (Some(g), why)
                }
            },
        };
        Ok(Self {
            gpu,
            choice,
            named,
            reason,
            kernel: Kernel::default(),
        })
    }

    /// The CPU path for every job (needs no device, cannot fail).
    ///
    /// ```
    /// let rot = rotgpu::Rotator::cpu();
    /// assert!(rot.gpu().is_none());
    /// ```
    #[must_use]
    pub fn cpu() -> Self {
        Self {
            gpu: None,
            choice: DeviceChoice::Cpu,
            named: false,
            reason: "the CPU was chosen".to_owned(),
            kernel: Kernel::default(),
        }
    }

    /// A rotator that runs every job on an existing context (a caller's
    /// device, [`GpuContext::from_device`]).
    #[must_use]
    pub fn from_context(ctx: GpuContext) -> Self {
        let reason = format!("a caller's device ({})", kind(&ctx));
        Self {
            gpu: Some(ctx),
            choice: DeviceChoice::Gpu,
            named: false,
            reason,
            kernel: Kernel::default(),
        }
    }

    /// Selects the GPU kernel of the f32 transforms.
    #[must_use]
    pub const fn with_kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }

    /// The GPU context, when one is held (jobs may still run on the CPU
    /// under [`DeviceChoice::Auto`]: see [`Rotator::device_for`]).
    #[must_use]
    pub const fn gpu(&self) -> Option<&GpuContext> {
        self.gpu.as_ref()
    }

    /// The device a job of this shape runs on: `Some(gpu)` or `None` (CPU).
    #[must_use]
    pub fn device_for(&self, w: Workload) -> Option<&GpuContext> {
        let g = self.gpu.as_ref()?;
        match self.choice {
            DeviceChoice::Cpu => None,
            DeviceChoice::Gpu => Some(g),
            DeviceChoice::Auto => (self.named || w.favours_gpu()).then_some(g),
        }
    }

    /// What was chosen and why, e.g. `cpu (auto: the only adapter,
    /// llvmpipe (...), is a software rasteriser ...)`.
    #[must_use]
    pub fn describe(&self) -> String {
        let choice = match self.choice {
            DeviceChoice::Auto => "auto",
            DeviceChoice::Cpu => "cpu",
            DeviceChoice::Gpu => "gpu",
        };
        let device = self.gpu.as_ref().map_or_else(
            || "cpu".to_owned(),
            |g| format!("gpu: {}", g.adapter_name()),
        );
        format!("{device} ({choice}: {})", self.reason)
    }

    /// Where a job of this shape runs, in words: `cpu` or `gpu: <adapter>`,
    /// with the f64 precision where it matters.
    #[must_use]
    pub fn describe_for(&self, w: Workload) -> String {
        match self.device_for(w) {
            None => "cpu".to_owned(),
            Some(g) if g.has_f64() => format!("gpu: {}", g.adapter_name()),
            Some(g) => format!("gpu: {} (f64 through f32 offsets)", g.adapter_name()),
        }
    }

    /// `output[i] = R input[i] + t` (active reading; pass `t.inverse()` for
    /// the passive one), f32.
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`], [`GpuError::NotRigid`] (a non-unit
    /// quaternion or a non-finite component); device errors.
    pub fn transform(
        &self,
        input: &[[f32; 3]],
        t: &RigidTransform<f64>,
        output: &mut [[f32; 3]],
    ) -> Result<(), GpuError> {
        crate::checks::check_rigid(core::slice::from_ref(t))?;
        match self.device_for(Workload::Transform) {
            Some(g) => g.stream_one(input, t, output, self.kernel),
            None => cpu::transform(input, &affine_rows(t), output),
        }
    }

    /// `points[i] = R points[i] + t` in place.
    ///
    /// # Errors
    /// [`GpuError::NotRigid`]; device errors.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, RigidTransform, Vec3};
    /// use rotgpu::{DeviceChoice, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Cpu)?;
    /// // A shift only: every point moves by (1, 2, 3).
    /// let t = RigidTransform::new(Quaternion::IDENTITY, Vec3::new(1.0, 2.0, 3.0));
    /// let mut points = vec![[0.5f32, 0.0, -1.0]; 100];
    /// rot.transform_in_place(&mut points, &t)?;
    /// assert_eq!(points[99], [1.5, 2.0, 2.0]);
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn transform_in_place(
        &self,
        points: &mut [[f32; 3]],
        t: &RigidTransform<f64>,
    ) -> Result<(), GpuError> {
        crate::checks::check_rigid(core::slice::from_ref(t))?;
        match self.device_for(Workload::Transform) {
            Some(g) => {
                // Chunk by chunk through a copy of one chunk.
                let mut aside = Vec::new();
                for chunk in points.chunks_mut(g.chunk_points()) {
                    aside.clear();
                    aside.extend_from_slice(chunk);
                    g.stream_one(&aside, t, chunk, self.kernel)?;
                }
                Ok(())
            }
            None => {
                cpu::transform_in_place(points, &affine_rows(t));
                Ok(())
            }
        }
    }

    /// Grouped: point i moves by `transforms[groups[i]]` (N points in K
    /// rigid groups, e.g. chains).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`], [`GpuError::GroupOutOfRange`],
    /// [`GpuError::TooLarge`], [`GpuError::NotRigid`]; device errors.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, RigidTransform, Vec3};
    /// use rotgpu::{DeviceChoice, GpuError, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Cpu)?;
    /// // Two chains: chain 0 stays, chain 1 is lifted by 10 Å along Z.
    /// let transforms = [
    ///     RigidTransform::IDENTITY,
    ///     RigidTransform::new(Quaternion::IDENTITY, Vec3::new(0.0, 0.0, 10.0)),
    /// ];
    /// let atoms = [[1.0f32, 1.0, 1.0]; 4];
    /// let groups = [0u32, 0, 1, 1];
    /// let mut out = [[0.0f32; 3]; 4];
    /// rot.transform_grouped(&atoms, &groups, &transforms, &mut out)?;
    /// assert_eq!(out[1], [1.0, 1.0, 1.0]);
    /// assert_eq!(out[2], [1.0, 1.0, 11.0]);
    /// // A group index with no transform is an error, not a wild read.
    /// let bad = [0u32, 0, 1, 2];
    /// assert!(matches!(
    ///     rot.transform_grouped(&atoms, &bad, &transforms, &mut out),
    ///     Err(GpuError::GroupOutOfRange { .. })
    /// ));
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn transform_grouped(
        &self,
        input: &[[f32; 3]],
        groups: &[u32],
        transforms: &[RigidTransform<f64>],
        output: &mut [[f32; 3]],
    ) -> Result<(), GpuError> {
        crate::checks::check_rigid(transforms)?;
        match self.device_for(Workload::Grouped) {
            Some(g) => g.stream_grouped(input, groups, transforms, output, self.kernel),
            None => cpu::transform_grouped(input, groups, transforms, output),
        }
    }

    /// Ensemble: every transform applied to every point; `output` holds
    /// `transforms.len()` blocks of `input.len()` points, block m for
    /// transform m (rotation searches).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`], [`GpuError::TooLarge`] (sizes are
    /// checked before any allocation), [`GpuError::NotRigid`]; device
    /// errors.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, RigidTransform, Vec3};
    /// use rotgpu::{DeviceChoice, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Cpu)?;
    /// // Three trial rotations about Z of a two-atom probe: 3 blocks of 2 points.
    /// let trials: Vec<RigidTransform<f64>> = (0..3)
    ///     .map(|k| RigidTransform::from_rotation(Quaternion::from_axis_angle_unchecked(Vec3::Z, 0.5 * k as f64)))
    ///     .collect();
    /// let probe = [[1.0f32, 0.0, 0.0], [0.0, 2.0, 0.0]];
    /// let mut out = vec![[0.0f32; 3]; trials.len() * probe.len()];
    /// rot.transform_ensemble(&probe, &trials, &mut out)?;
    /// assert_eq!(&out[..2], &probe); // block 0: the identity
    /// assert!((out[4][0] - 1.0f32.cos()).abs() < 1e-6); // block 2, atom 0: turned by 1 rad
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn transform_ensemble(
        &self,
        input: &[[f32; 3]],
        transforms: &[RigidTransform<f64>],
        output: &mut [[f32; 3]],
    ) -> Result<(), GpuError> {
        crate::checks::check_rigid(transforms)?;
        let rows: Vec<AffineRows> = transforms.iter().map(affine_rows).collect();
        match self.device_for(Workload::Ensemble) {
            Some(g) => {
                let quats: Vec<[f64; 4]> =
                    transforms.iter().map(|t| t.rotation.to_array()).collect();
                g.stream_ensemble(input, &rows, Some(&quats), output, self.kernel)
            }
            None => cpu::transform_ensemble(input, &rows, output),
        }
    }

    /// Expansion: block k of `output` (K blocks of `input.len()` points) is
    /// operator k applied to the input — symmetry mates or the copies of
    /// a biological assembly. Operators are `[R | t]` rows of any affine
    /// map (improper R too; [`crate::affine_rows`] packs a rigid
    /// transform). On the device, use [`crate::DeviceCoords::expand`] to
    /// keep the copies there.
    ///
    /// # Errors
    /// As [`Rotator::transform_ensemble`].
    ///
    /// # Examples
    ///
    /// ```
    /// use rotgpu::{DeviceChoice, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Cpu)?;
    /// // A 2-fold axis along Z through the origin, as [R | t] rows, and the identity.
    /// let identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]];
    /// let two_fold = [[-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]];
    /// let asu = [[1.0f32, 2.0, 3.0]];
    /// let mut cell = [[0.0f32; 3]; 2];
    /// rot.expand(&asu, &[identity, two_fold], &mut cell)?;
    /// assert_eq!(cell, [[1.0, 2.0, 3.0], [-1.0, -2.0, 3.0]]);
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn expand(
        &self,
        input: &[[f32; 3]],
        operators: &[AffineRows],
        output: &mut [[f32; 3]],
    ) -> Result<(), GpuError> {
        match self.device_for(Workload::Expand) {
            Some(g) => g.stream_ensemble(input, operators, None, output, Kernel::Matrix),
            None => cpu::transform_ensemble(input, operators, output),
        }
    }

    /// f64 coordinates. On the CPU, in f64 at memory speed (the identity
    /// is exact and every product correctly rounded); on a GPU with
    /// `SHADER_F64`, in f64 on the device (error ≈ 4 ε64 of the
    /// coordinates); on a GPU without it, through f32 offsets from the
    /// centroid (error ≈ 5 ε32 of the structure's extent, not of its
    /// distance from the origin) — [`Rotator::f64_is_exact`] tells.
    ///
    /// # Errors
    /// As [`Rotator::transform`].
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, RigidTransform, Vec3};
    /// use rotgpu::{DeviceChoice, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Cpu)?;
    /// // Far from the origin f32 would lose the last digits; the CPU path is f64.
    /// let t = RigidTransform::new(Quaternion::IDENTITY, Vec3::new(0.001, 0.0, 0.0));
    /// let mut out = [[0.0f64; 3]; 1];
    /// rot.transform_f64(&[[123_456.789, 0.0, 0.0]], &t, &mut out)?;
    /// assert_eq!(out[0][0], 123_456.789 + 0.001);
    /// assert!(rot.f64_is_exact());
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn transform_f64(
        &self,
        input: &[[f64; 3]],
        t: &RigidTransform<f64>,
        output: &mut [[f64; 3]],
    ) -> Result<(), GpuError> {
        crate::checks::check_rigid(core::slice::from_ref(t))?;
        match self.device_for(Workload::Transform) {
            None => cpu::transform_f64(input, &affine_rows(t), output),
            Some(g) if g.has_f64() => g.stream_f64(input, &affine_rows(t), output),
            // The offsets move by R alone; R c + t is added back in f64.
            Some(g) => cpu::transform_f64_centred(input, t, output, |i, o| {
                g.stream_one(
                    i,
                    &RigidTransform::from_rotation(t.rotation),
                    o,
                    self.kernel,
                )
            }),
        }
    }

    /// `false` when [`Rotator::transform_f64`] rounds through f32 (a GPU
    /// without `SHADER_F64`): such results carry f32's error on the
    /// structure's extent and should not be written to files that promise
    /// f64 precision.
    #[must_use]
    pub fn f64_is_exact(&self) -> bool {
        self.device_for(Workload::Transform)
            .is_none_or(GpuContext::has_f64)
    }

    /// Where a superposition job runs, decided once for every entry point:
    /// the GPU takes unweighted f32 jobs of a shape it is chosen for;
    /// weighted or f64 jobs run on the CPU under `Auto` and are an error
    /// ([`GpuError::GpuUnsupported`]) under an explicit `Gpu`.
    fn superpose_device<T: Element>(
        &self,
        w: Workload,
        options: &FitOptions<'_, T>,
    ) -> Result<Option<&GpuContext>, GpuError> {
        let Some(g) = self.device_for(w) else {
            return Ok(None);
        };
        let job = match (T::IS_F32, options.weights().is_some()) {
            (true, false) => return Ok(Some(g)),
            (_, true) => "weighted superposition",
            (false, false) => "f64 superposition",
        };
        if self.choice == DeviceChoice::Gpu {
            Err(GpuError::GpuUnsupported { job })
        } else {
            Ok(None)
        }
    }

    /// The data path of a job scoring every frame against the reference
    /// (fits or RMSDs): the checks, the device decided once, then the
    /// device's fits (turned into `R` by `from_fits`) or the CPU kernel.
    fn per_frame<T: Element, R>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
        options: &FitOptions<'_, T>,
        from_fits: impl FnOnce(Vec<FrameFit>) -> R,
        cpu: impl FnOnce(
            &[[T; 3]],
            usize,
            &kernels::Reference<'_, T>,
            &superpose::Weights,
            superpose::Progress<'_>,
        ) -> Option<R>,
    ) -> Result<R, GpuError> {
        let (f, w) = superpose::check_fit_shape(frames, atoms, reference, options.weights())?;
        match self.superpose_device(Workload::Align, options)? {
            Some(g) => {
                superpose::check_frames("frames", frames, atoms)?;
                let (frames, reference) = f32_pair(frames, reference)?;
                let fits = g.fit_frames(&mut g.upload(frames)?, atoms, reference)?;
                (options.progress())(f);
                Ok(from_fits(fits))
            }
            None => {
                // The kernel tests each frame as it reads it.
                let reference = kernels::Reference::new(reference, &w);
                cpu(frames, atoms, &reference, &w, options.progress())
                    .ok_or_else(|| non_finite(frames, atoms))
            }
        }
    }

    /// Superposes each of the F frames of `frames` (F × `atoms` points,
    /// frame after frame, f32 or f64) onto `reference`; the frames are left
    /// as they are. Unweighted ([`Rotator::fit_trajectory_with`] takes
    /// weights and a progress callback).
    ///
    /// # Errors
    /// As [`Rotator::fit_trajectory_with`].
    pub fn fit_trajectory<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        self.fit_trajectory_with(frames, atoms, reference, &FitOptions::new())
    }

    /// [`Rotator::fit_trajectory`] with `options` (weights, progress). The
    /// same checks on every device, before any work. On the CPU a frame
    /// equal to the reference bit for bit (a trajectory fitted onto one
    /// of its own frames) fits it exactly: the identity, RMSD 0.
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] (ragged frames, a reference of the
    /// wrong length), [`GpuError::NonFinite`] (frame and atom named),
    /// [`GpuError::Superpose`] (no atoms, bad weights),
    /// [`GpuError::GpuUnsupported`]; device errors.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotgpu::{DeviceChoice, FitOptions, GpuError, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Auto)?;
    /// let reference = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let mut frames = reference.to_vec();
    /// frames.extend(reference.map(|p| [p[0] + 2.0, p[1], p[2]]));
    /// let fits = rot.fit_trajectory_with(&frames, 4, &reference, &FitOptions::new())?;
    /// assert!((fits[1].transform.translation.x + 2.0).abs() < 1e-6);
    /// // A NaN in any frame is named, on every device.
    /// frames[6][1] = f32::NAN;
    /// assert!(matches!(
    ///     rot.fit_trajectory(&frames, 4, &reference),
    ///     Err(GpuError::NonFinite { frame: 1, atom: 2, .. })
    /// ));
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn fit_trajectory_with<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
        options: &FitOptions<'_, T>,
    ) -> Result<Vec<FrameFit>, GpuError> {
        self.per_frame(
            frames,
            atoms,
            reference,
            options,
            |x| x,
            kernels::fit_trajectory,
        )
    }

    /// [`Rotator::fit_trajectory`], then every frame moved onto the
    /// reference in place (in its own type).
    ///
    /// # Errors
    /// As [`Rotator::fit_trajectory_with`]; on error no frame is moved.
    pub fn align_trajectory<T: Element>(
        &self,
        frames: &mut [[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        self.align_trajectory_with(frames, atoms, reference, &FitOptions::new())
    }

    /// [`Rotator::align_trajectory`] with `options` (weights, progress).
    ///
    /// # Errors
    /// As [`Rotator::fit_trajectory_with`]; on error no frame is moved.
    pub fn align_trajectory_with<T: Element>(
        &self,
        frames: &mut [[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
        options: &FitOptions<'_, T>,
    ) -> Result<Vec<FrameFit>, GpuError> {
        let (f, w) = superpose::check_fit_shape(frames, atoms, reference, options.weights())?;
        match self.superpose_device(Workload::Align, options)? {
            Some(g) => {
                superpose::check_frames("frames", frames, atoms)?;
                let (points, reference) = f32_pair(frames, reference)?;
                let mut coords = g.upload(points)?;
                let fits = g.align_frames(&mut coords, atoms, reference)?;
                coords.download_into(f32_out(frames)?)?;
                (options.progress())(f);
                Ok(fits)
            }
            None => {
                // The kernel fits (and so tests) every frame before it
                // moves any: on error no frame is moved.
                let reference = kernels::Reference::new(reference, &w);
                let progress = options.progress();
                kernels::align_trajectory(frames, atoms, &reference, &w, progress)
                    .ok_or_else(|| non_finite(frames, atoms))
            }
        }
    }

    /// [`Rotator::align_trajectory`] out of place: `frames` are left as
    /// they are and the moved frames written to `out` (as long as
    /// `frames`), each frame read to fit and again, from cache, to move —
    /// no copying pass first (what a caller keeping its input needs).
    ///
    /// # Errors
    /// As [`Rotator::align_trajectory_into_with`].
    pub fn align_trajectory_into<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
        out: &mut [[T; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        self.align_trajectory_into_with(frames, atoms, reference, &FitOptions::new(), out)
    }

    /// [`Rotator::align_trajectory_into`] with `options` (weights,
    /// progress).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] for an `out` of another length; as
    /// [`Rotator::fit_trajectory_with`] otherwise. Each frame is tested for
    /// NaN and infinity as it is fitted, not in a pass before: on that
    /// error `out` is partly written (on any other, not at all).
    ///
    /// # Examples
    ///
    /// ```
    /// use rotgpu::{FitOptions, Rotator};
    /// let reference = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let frames: Vec<[f32; 3]> = reference.iter().map(|p| [p[1], -p[0], p[2] + 5.0]).collect();
    /// let mut out = vec![[0.0f32; 3]; 4];
    /// let options = FitOptions::new();
    /// let fits = Rotator::cpu().align_trajectory_into_with(&frames, 4, &reference, &options, &mut out)?;
    /// assert!(fits[0].rmsd < 1e-6 && (out[1][0] - 1.0).abs() < 1e-6);
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn align_trajectory_into_with<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
        options: &FitOptions<'_, T>,
        out: &mut [[T; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        let (f, w) = superpose::check_fit_shape(frames, atoms, reference, options.weights())?;
        crate::checks::check_len("output", frames.len(), out.len())?;
        match self.superpose_device(Workload::Align, options)? {
            Some(g) => {
                superpose::check_frames("frames", frames, atoms)?;
                let (points, reference) = f32_pair(frames, reference)?;
                let mut coords = g.upload(points)?;
                let fits = g.align_frames(&mut coords, atoms, reference)?;
                coords.download_into(f32_out(out)?)?;
                (options.progress())(f);
                Ok(fits)
            }
            None => {
                // The kernel tests each frame as it reads it.
                let reference = kernels::Reference::new(reference, &w);
                let progress = options.progress();
                kernels::align_trajectory_into(frames, out, atoms, &reference, &w, progress)
                    .ok_or_else(|| non_finite(frames, atoms))
            }
        }
    }

    /// The RMSD of each frame onto `reference` after the fit, no
    /// coordinates moved and no rotation formed where λ₁ suffices (what
    /// `mdtraj.rmsd` computes).
    ///
    /// # Errors
    /// As [`Rotator::fit_trajectory_with`].
    pub fn rmsd_to_reference<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
    ) -> Result<Vec<f64>, GpuError> {
        self.rmsd_to_reference_with(frames, atoms, reference, &FitOptions::new())
    }

    /// [`Rotator::rmsd_to_reference`] with `options` (weights, progress).
    ///
    /// # Errors
    /// As [`Rotator::fit_trajectory_with`].
    pub fn rmsd_to_reference_with<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        reference: &[[T; 3]],
        options: &FitOptions<'_, T>,
    ) -> Result<Vec<f64>, GpuError> {
        let rmsds = |fits: Vec<FrameFit>| fits.iter().map(|x| x.rmsd).collect();
        self.per_frame(
            frames,
            atoms,
            reference,
            options,
            rmsds,
            kernels::rmsd_to_reference,
        )
    }

    /// The all-pairs RMSD matrix (after superposition) of the F frames in
    /// `frames` (F × `atoms` points, f32 or f64), unweighted.
    ///
    /// # Errors
    /// As [`Rotator::rmsd_matrix_with`].
    pub fn rmsd_matrix<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
    ) -> Result<RmsdMatrix, GpuError> {
        self.rmsd_matrix_with(frames, atoms, &FitOptions::new())
    }

    /// [`Rotator::rmsd_matrix`] with `options` (weights; progress in pairs).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`], [`GpuError::NonFinite`],
    /// [`GpuError::Superpose`], [`GpuError::GpuUnsupported`],
    /// [`GpuError::TooLarge`]; device errors.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotgpu::{DeviceChoice, FitOptions, Rotator};
    /// let a = [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let mut frames = a.to_vec();
    /// frames.extend(a.map(|p| [p[1], -p[0], p[2] + 5.0])); // turned and shifted
    /// frames.extend(a.map(|p| [p[0] * 1.1, p[1], p[2]]));  // stretched
    /// let m = Rotator::cpu().rmsd_matrix_with(&frames, 4, &FitOptions::new())?;
    /// assert!(m.get(0, 1) < 1e-6 && m.get(0, 2) > 0.01);
    /// assert_eq!(m.get(2, 0), m.get(0, 2));
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn rmsd_matrix_with<T: Element>(
        &self,
        frames: &[[T; 3]],
        atoms: usize,
        options: &FitOptions<'_, T>,
    ) -> Result<RmsdMatrix, GpuError> {
        let f = superpose::check_shape(frames, atoms)?;
        let w = superpose::Weights::new(atoms, options.weights())?;
        if f == 0 {
            // The empty matrix, on every device (no job to run).
            return Ok(RmsdMatrix::from_upper(0, Vec::new()));
        }
        match self.superpose_device(Workload::RmsdMatrix, options)? {
            Some(g) => {
                superpose::check_frames("frames", frames, atoms)?;
                let points = T::as_f32(frames).ok_or(GpuError::GpuUnsupported {
                    job: "f64 superposition",
                })?;
                let m = g.rmsd_matrix(points, atoms)?;
                (options.progress())(f * f.saturating_sub(1) / 2);
                Ok(m)
            }
            // The F × F result reserved before any work (a matrix too
            // large for the host is refused at once); the kernel tests
            // each frame as it reads it.
            None => {
                let values = crate::checks::try_alloc("RMSD matrix entries (bytes)", &[f, f], 0.0)?;
                kernels::rmsd_matrix(frames, atoms, &w, options.progress(), values)
                    .ok_or_else(|| non_finite(frames, atoms))
            }
        }
    }

    /// Runs [`Rotator::transform`] on `input` and compares the result with
    /// the f64 reference under the bound of the path that ran.
    ///
    /// # Errors
    /// As [`Rotator::transform`].
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{Quaternion, RigidTransform, Vec3};
    /// use rotgpu::{DeviceChoice, Rotator};
    /// let rot = Rotator::new(DeviceChoice::Cpu)?;
    /// let t = RigidTransform::new(Quaternion::from_axis_angle_unchecked(Vec3::X, 1.0), Vec3::Y);
    /// let atoms: Vec<[f32; 3]> = (0..1000).map(|i| [i as f32, 0.5, -2.0]).collect();
    /// let report = rot.verify(&atoms, &t)?;
    /// assert!(report.within_bound(), "{report:?}");
    /// # Ok::<(), rotgpu::GpuError>(())
    /// ```
    pub fn verify(&self, input: &[[f32; 3]], t: &RigidTransform<f64>) -> Result<Report, GpuError> {
        let mut out = crate::try_alloc_points(input.len())?;
        self.transform(input, t, &mut out)?;
        let bound = match self.device_for(Workload::Transform) {
            Some(_) => self.kernel.bound(),
            None => crate::Bound::Matrix,
        };
        Ok(compare(input, &out, t, bound))
    }
}

/// `adapter (DeviceType)`.
fn kind(g: &GpuContext) -> String {
    format!("{} ({:?})", g.adapter_name(), g.adapter_info().device_type)
}

/// Packed f32 points.
type Points32<'a> = &'a [[f32; 3]];

/// The frames and reference of a job routed to the GPU, as f32 (only f32
/// jobs are routed there: [`Rotator::superpose_device`]).
fn f32_pair<'a, T: Element>(
    frames: &'a [[T; 3]],
    reference: &'a [[T; 3]],
) -> Result<(Points32<'a>, Points32<'a>), GpuError> {
    let unsupported = GpuError::GpuUnsupported {
        job: "f64 superposition",
    };
    match (T::as_f32(frames), T::as_f32(reference)) {
        (Some(f), Some(r)) => Ok((f, r)),
        _ => Err(unsupported),
    }
}

/// The output of a job routed to the GPU as f32 (see [`f32_pair`]).
fn f32_out<T: Element>(out: &mut [[T; 3]]) -> Result<&mut [[f32; 3]], GpuError> {
    T::as_f32_mut(out).ok_or(GpuError::GpuUnsupported {
        job: "f64 superposition",
    })
}

/// The error for frames a CPU kernel found not finite as it read them:
/// the one check's, naming the first bad frame and atom.
fn non_finite<T: Element>(frames: &[[T; 3]], atoms: usize) -> GpuError {
    match superpose::check_frames("frames", frames, atoms) {
        Err(e) => e,
        Ok(_) => GpuError::NonFinite {
            what: "frames",
            frame: 0,
            atom: 0,
        },
    }
}
