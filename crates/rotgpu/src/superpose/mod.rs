//! Batch superposition, the one subsystem behind [`crate::Rotator`]'s
//! `fit_trajectory`, `align_trajectory`, `rmsd_to_reference` and
//! `rmsd_matrix` on every device:
//!
//! * `input.rs` — the checks every device runs first (whole frames, every
//!   coordinate finite — [`crate::GpuError::NonFinite`] names the frame
//!   and atom —, a reference of the right length, weights finite, ≥ 0,
//!   not all zero) and the coordinate types ([`Element`]: f32, f64);
//! * `centred.rs` — [`CentredSet`]: a set centred once on its weighted
//!   centroid in f64, √w folded in, rounded once to f32 (padded x, y, z
//!   arrays; Σ w|x̃|² kept in f64); the one rescore of near-perfect fits;
//! * `cpu.rs` — the CPU kernels: M = Σ x̃ ỹᵀ by nine f32 FMAs an atom in
//!   blocks of 512 added in f64, and the four jobs, on all cores; the RMSD
//!   matrix as one product X·Xᵀ of the stacked centred frames (every
//!   pair's M a 3 × 3 block; matrixmultiply's GEMM over blocks of 16
//!   atoms, the blocks added in f64), the upper triangle a band at a time;
//! * `results.rs` — [`FrameFit`] and [`RmsdMatrix`].
//!
//! The GPU jobs (`gpu/align.rs`, `gpu/rmsd_matrix.rs`) form the same sums
//! on the device from the same [`CentredSet`]s and solve and rescore them
//! here.
//!
//! **The trust rule.** Each path's sums come with a rounding model
//! ([`rotcore::Rounding`]: at most k roundings of ε32 per sum — 64 for the
//! CPU pair blocks, 16 for the CPU matrix product, 68 for the GPU
//! alignment, 32 + N/32 for the GPU matrix);
//! [`rotcore::Correlation::trusts`] lets the RMSD from λ₁ stand only where
//! it lies 100 times above the noise 4 k ε32 G/W it can carry, so a
//! trusted RMSD is within 2 % of the fit of the same f32 values in f64
//! and typically within 1e-6 Å; any other fit is rescored as
//! Σ wᵢ |R x̃ᵢ − ỹᵢ|² / W in f64 from the two sets.
//!
//! **Accuracy.** The centred values are the f64 differences rounded once
//! (relative 2⁻²⁴ of the set's extent, not of its distance from the
//! origin), so the RMSD agrees with rotcore's f64 fit of the same input to
//! about 1e-5 Å on protein-sized sets, for f32 and f64 input alike.

mod centred;
pub(crate) mod cpu;
mod input;
mod results;

pub use centred::CentredSet;
pub(crate) use centred::{frame_fit, rescue, score_pair, trusted_msd};
pub use input::Element;
pub(crate) use input::{check_fit_shape, check_frames, check_shape, Weights};
pub use results::{FrameFit, RmsdMatrix};

/// A progress callback: called with the number of frames (fits) or pairs
/// (matrices) just done, from worker threads.
pub(crate) type Progress<'a> = &'a (dyn Fn(usize) + Sync);

/// The options of a batch superposition: per-atom weights (≥ 0, one per
/// atom, in the coordinates' type; `None` weighs every atom 1) and a
/// progress callback.
///
/// ```
/// use rotgpu::{DeviceChoice, FitOptions, Rotator};
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// let reference = [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let frames: Vec<[f64; 3]> = (0..3).flat_map(|k| reference.map(|p| [p[0] + k as f64, p[1], p[2]])).collect();
/// let done = AtomicUsize::new(0);
/// let count = |n: usize| { done.fetch_add(n, Ordering::Relaxed); };
/// let weights = [1.0, 2.0, 2.0, 1.0];
/// let options = FitOptions::new().with_weights(Some(&weights)).with_progress(&count);
/// let rmsd = Rotator::new(DeviceChoice::Cpu)?.rmsd_to_reference_with(&frames, 4, &reference, &options)?;
/// assert!(rmsd.iter().all(|r| *r < 1e-6));
/// assert_eq!(done.load(Ordering::Relaxed), 3);
/// # Ok::<(), rotgpu::GpuError>(())
/// ```
#[derive(Clone, Copy)]
pub struct FitOptions<'a, T> {
    weights: Option<&'a [T]>,
    progress: Option<Progress<'a>>,
}

impl<T> Default for FitOptions<'_, T> {
    fn default() -> Self {
        Self {
            weights: None,
            progress: None,
        }
    }
}

impl<T> core::fmt::Debug for FitOptions<'_, T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("FitOptions")
            .field("weighted", &self.weights.is_some())
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl<'a, T> FitOptions<'a, T> {
    /// Unweighted, no progress callback.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
    /// Weighs atom i by `weights[i]` (`None`: every atom 1).
    #[must_use]
    pub const fn with_weights(mut self, weights: Option<&'a [T]>) -> Self {
        self.weights = weights;
        self
    }
    /// Calls `progress(k)` as each k frames or pairs are done.
    #[must_use]
    pub const fn with_progress(mut self, progress: &'a (dyn Fn(usize) + Sync)) -> Self {
        self.progress = Some(progress);
        self
    }
    /// The weights, if any.
    #[must_use]
    pub const fn weights(&self) -> Option<&'a [T]> {
        self.weights
    }
    /// The progress callback (a no-op when none was given).
    pub(crate) fn progress(&self) -> Progress<'a> {
        self.progress.unwrap_or(&|_| ())
    }
}
