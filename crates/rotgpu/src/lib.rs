//! # rotgpu — bulk rotation of atom arrays on the GPU and the CPU, checked
//!
//! [`Rotator`] is the one entry point for bulk work: single, in-place,
//! grouped, ensemble and f64 transforms, symmetry/assembly expansion,
//! trajectory alignment and all-pairs RMSD matrices — on the device the
//! caller chose ([`DeviceChoice`]), or with `Auto` on the faster one for
//! each job's shape ([`Workload`]), saying which and why
//! ([`Rotator::describe`]). Every method takes its inputs first and its
//! output last. Transforms are active (`p ↦ R p + t`, docs/SPEC.md).
//!
//! Where each concept lives:
//!
//! * the CPU path (`cpu/`): packed f32 and f64 points in SIMD registers at
//!   memory speed (AVX2 detected at run time, SSE2 baseline), streaming
//!   stores past the cache, all cores through rayon;
//! * the GPU path (`gpu/`): [`GpuContext`] (an adapter found from the
//!   environment, or a caller's device), one file per job — host points
//!   streamed in chunks, [`DeviceCoords`] kept resident (chained
//!   transforms composed on the host, expansion, alignment), the RMSD
//!   matrix by tiles — WGSL shaders validated by naga;
//! * verification ([`compare`], [`Report`], [`Bound`]): every result
//!   against an f64 reference under a stated bound; each [`Kernel`] names
//!   its bound ([`Kernel::bound`]);
//! * `superpose/`: batch superposition — the input checks every device
//!   runs, [`CentredSet`], the one rescore and trust rule, the CPU kernels
//!   and the results ([`FrameFit`], [`RmsdMatrix`]); the GPU jobs import
//!   from it. [`Rotator`] routes it (device, weights, element type) once;
//! * [`AffineRows`]: the `[R | t]` rows both paths apply.
//!
//! ```
//! use rotcore::{Quaternion, RigidTransform, Vec3};
//! use rotgpu::{DeviceChoice, Rotator};
//! let rot = Rotator::new(DeviceChoice::Auto)?;  // lavapipe alone: the CPU
//! println!("{}", rot.describe());               // what was chosen, and why
//! let t = RigidTransform::new(Quaternion::from_axis_angle_unchecked(Vec3::Z, 0.5), Vec3::X);
//! let atoms = vec![[1.0f32, 2.0, 3.0]; 1000];
//! let mut out = vec![[0.0f32; 3]; atoms.len()];
//! rot.transform(&atoms, &t, &mut out)?;
//! assert!(rot.verify(&atoms, &t)?.within_bound());
//! # Ok::<(), rotgpu::GpuError>(())
//! ```

mod affine;
mod checks;
mod cpu;
mod error;
mod gpu;
mod rotator;
mod superpose;
#[cfg(feature = "synthetic")]
pub mod synthetic;
mod verify;

pub use affine::{affine_rows, AffineRows};
pub use checks::try_alloc_points;
pub use error::{BufferProblem, DeviceFailure, GpuError};
pub use gpu::{DeviceCoords, GpuContext, Kernel};
pub use rotator::{DeviceChoice, DeviceChoiceError, Rotator, Workload};
pub use superpose::{CentredSet, Element, FitOptions, FrameFit, RmsdMatrix};
pub use verify::{compare, ulp_distance, Bound, Report, EPS32};
