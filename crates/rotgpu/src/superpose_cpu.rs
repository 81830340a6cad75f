//! The former home of the batch superposition types and the CPU batch
//! functions, kept as thin aliases of [`crate::Rotator`] on the CPU so that
//! existing callers build; new code calls the [`crate::Rotator`] methods
//! (`fit_trajectory_with`, `align_trajectory_with`, `rmsd_matrix_with`,
//! `rmsd_to_reference_with`), which route by device and weights once.
//!
//! ```
//! use rotgpu::superpose_cpu::{fit_trajectory, rmsd_matrix};
//! let frame = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! let mut frames = frame.to_vec();
//! frames.extend(frame.iter().map(|p| [p[0] + 2.0, p[1], p[2]]));
//! let fits = fit_trajectory(&frames, 4, &frame, None)?;
//! assert!(fits[1].rmsd < 1e-6);
//! assert!(rmsd_matrix(&frames, 4, None)?.get(0, 1) < 1e-6);
//! # Ok::<(), rotgpu::GpuError>(())
//! ```

pub use crate::superpose::{CentredSet, FrameFit, RmsdMatrix};
use crate::{FitOptions, GpuError, Rotator};

fn cpu() -> Rotator {
    Rotator::cpu()
}

/// [`Rotator::fit_trajectory_with`] on the CPU.
///
/// # Errors
/// As [`Rotator::fit_trajectory_with`].
pub fn fit_trajectory(
    frames: &[[f32; 3]],
    atoms: usize,
    reference: &[[f32; 3]],
    weights: Option<&[f32]>,
) -> Result<Vec<FrameFit>, GpuError> {
    let options = FitOptions::new().with_weights(weights);
    cpu().fit_trajectory_with(frames, atoms, reference, &options)
}

/// [`Rotator::align_trajectory_with`] on the CPU.
///
/// # Errors
/// As [`Rotator::align_trajectory_with`].
pub fn align_trajectory(
    frames: &mut [[f32; 3]],
    atoms: usize,
    reference: &[[f32; 3]],
    weights: Option<&[f32]>,
) -> Result<Vec<FrameFit>, GpuError> {
    let options = FitOptions::new().with_weights(weights);
    cpu().align_trajectory_with(frames, atoms, reference, &options)
}

/// [`Rotator::rmsd_matrix_with`] on the CPU.
///
/// # Errors
/// As [`Rotator::rmsd_matrix_with`].
pub fn rmsd_matrix(
    frames: &[[f32; 3]],
    atoms: usize,
    weights: Option<&[f32]>,
) -> Result<RmsdMatrix, GpuError> {
    rmsd_matrix_with_progress(frames, atoms, weights, |_| ())
}

/// [`Rotator::rmsd_matrix_with`] on the CPU with a progress callback.
///
/// # Errors
/// As [`Rotator::rmsd_matrix_with`].
pub fn rmsd_matrix_with_progress(
    frames: &[[f32; 3]],
    atoms: usize,
    weights: Option<&[f32]>,
    progress: impl Fn(usize) + Sync,
) -> Result<RmsdMatrix, GpuError> {
    let options = FitOptions::new()
        .with_weights(weights)
        .with_progress(&progress);
    cpu().rmsd_matrix_with(frames, atoms, &options)
}
