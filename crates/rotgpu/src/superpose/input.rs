//! The input checks every device runs before a batch superposition, and
//! the coordinate types it takes ([`Element`]: f32 and f64).

use crate::affine::AffineRows;
use crate::checks::frame_count;
use crate::GpuError;
use rayon::prelude::*;
use rotcore::{Real, SuperposeError};

mod sealed {
    use super::super::centred::Stored;
    pub trait Sealed: Sized {
        /// Centred values of this type, as stored by a `CentredSet`.
        fn stored(v: Vec<Self>) -> Stored;
    }
    impl Sealed for f32 {
        fn stored(v: Vec<f32>) -> Stored {
            Stored::F32(v)
        }
    }
    impl Sealed for f64 {
        fn stored(v: Vec<f64>) -> Stored {
            Stored::F64(v)
        }
    }
}

/// A coordinate type of the batch superposition jobs: `f32` or `f64`.
/// Either is centred in f64 and rounded once back to its own type for the
/// correlation sums (f32: SIMD f32 products in f64 blocks; f64: f64
/// sums); aligned frames are moved in their own type.
pub trait Element: Real + Send + Sync + sealed::Sealed + 'static {
    /// `true` for f32 (the type the GPU jobs take).
    const IS_F32: bool;
    /// Moves `points` by `rows` in place with this type's CPU kernel.
    fn move_in_place(rows: &AffineRows, points: &mut [[Self; 3]]);
    /// `points` moved by `rows` into `out` (as long) with this type's CPU
    /// kernel.
    fn move_into(rows: &AffineRows, points: &[[Self; 3]], out: &mut [[Self; 3]]);
    /// The points as f32 when `Self` is f32.
    fn as_f32(points: &[[Self; 3]]) -> Option<&[[f32; 3]]>;
    /// The points as mutable f32 when `Self` is f32.
    fn as_f32_mut(points: &mut [[Self; 3]]) -> Option<&mut [[f32; 3]]>;
    /// The points as f64 when `Self` is f64.
    fn as_f64(points: &[[Self; 3]]) -> Option<&[[f64; 3]]>;
}

/// f64 points moved at a time in place (a copy of them stays in L1).
const MOVE_BLOCK: usize = 512;

impl Element for f32 {
    const IS_F32: bool = true;
    fn move_in_place(rows: &AffineRows, points: &mut [[f32; 3]]) {
        // The transform's kernel in place (no copy aside).
        crate::cpu::simd_f32::apply_in_place(crate::affine::round_rows(rows), points);
    }
    fn move_into(rows: &AffineRows, points: &[[f32; 3]], out: &mut [[f32; 3]]) {
        let r = crate::affine::round_rows(rows);
        crate::cpu::simd_f32::apply(r, points, out, false);
    }
    fn as_f32(points: &[[f32; 3]]) -> Option<&[[f32; 3]]> {
        Some(points)
    }
    fn as_f32_mut(points: &mut [[f32; 3]]) -> Option<&mut [[f32; 3]]> {
        Some(points)
    }
    fn as_f64(_: &[[f32; 3]]) -> Option<&[[f64; 3]]> {
        None
    }
}

impl Element for f64 {
    const IS_F32: bool = false;
    fn move_in_place(rows: &AffineRows, points: &mut [[f64; 3]]) {
        let mut aside = [[0.0; 3]; MOVE_BLOCK];
        for block in points.chunks_mut(MOVE_BLOCK) {
            let src = &mut aside[..block.len()];
            src.copy_from_slice(block);
            Self::move_into(rows, src, block);
        }
    }
    fn move_into(rows: &AffineRows, points: &[[f64; 3]], out: &mut [[f64; 3]]) {
        crate::cpu::simd_f64::apply(rows, points, out, false);
    }
    fn as_f32(_: &[[f64; 3]]) -> Option<&[[f32; 3]]> {
        None
    }
    fn as_f32_mut(_: &mut [[f64; 3]]) -> Option<&mut [[f32; 3]]> {
        None
    }
    fn as_f64(points: &[[f64; 3]]) -> Option<&[[f64; 3]]> {
        Some(points)
    }
}

/// Validated weights: √w (none when unweighted) and W = Σ w.
#[derive(Clone, Debug)]
pub(crate) struct Weights {
    pub(crate) sqrt: Option<Vec<f64>>,
    pub(crate) sum: f64,
}

impl Weights {
    /// Checks `w` (one per atom, finite, ≥ 0, not all zero); `None` weighs
    /// every atom 1.
    pub(crate) fn new<T: Element>(atoms: usize, w: Option<&[T]>) -> Result<Self, GpuError> {
        let Some(w) = w else {
            #[allow(clippy::cast_precision_loss)]
            return Ok(Self {
                sqrt: None,
                sum: atoms as f64,
            });
        };
        if w.len() != atoms {
            return Err(SuperposeError::LengthMismatch {
                what: "weights",
                expected: atoms,
                found: w.len(),
            }
            .into());
        }
        for (index, v) in w.iter().map(|v| v.to_f64()).enumerate() {
            if v.is_infinite() {
                let what = "weights";
                return Err(SuperposeError::NonFinite { what, index }.into());
            }
            if v.is_nan() || v < 0.0 {
                return Err(SuperposeError::NegativeWeight { index, weight: v }.into());
            }
        }
        // Divided by rotcore's weight unit (a power of two, exact), as
        // every superposition does: weights of any scale fit alike.
        let unit = rotcore::weight_unit(Some(w));
        let sum: f64 = w.iter().map(|v| v.to_f64() / unit).sum();
        if sum <= 0.0 {
            return Err(SuperposeError::ZeroWeight.into());
        }
        Ok(Self {
            sqrt: Some(w.iter().map(|v| (v.to_f64() / unit).sqrt()).collect()),
            sum,
        })
    }
}

/// The number of frames of `atoms` atoms in `frames`, their values not
/// read: [`SuperposeError::Empty`] for no atoms, [`GpuError::LengthMismatch`]
/// for a ragged input ([`check_frames`] but the finiteness, for a CPU
/// kernel that tests each frame as it reads it).
pub(crate) fn check_shape<T>(frames: &[[T; 3]], atoms: usize) -> Result<usize, GpuError> {
    if atoms == 0 {
        return Err(SuperposeError::Empty.into());
    }
    frame_count(frames.len(), atoms)
}

/// The number of frames of `atoms` atoms in `frames`, every coordinate
/// finite: [`SuperposeError::Empty`] for no atoms,
/// [`GpuError::LengthMismatch`] for a ragged input, [`GpuError::NonFinite`]
/// naming the first bad frame and atom.
pub(crate) fn check_frames<T: Element>(
    what: &'static str,
    frames: &[[T; 3]],
    atoms: usize,
) -> Result<usize, GpuError> {
    let f = check_shape(frames, atoms)?;
    // Frames in parallel, each in one branch-free (vectorised) pass; the
    // first bad frame then searched for its atom.
    let Some(k) = frames
        .par_chunks(atoms)
        .position_first(|fr| !all_finite(fr))
    else {
        return Ok(f);
    };
    let frame = &frames[k * atoms..(k + 1) * atoms];
    let atom = frame
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
        .unwrap_or(0);
    Err(GpuError::NonFinite {
        what,
        frame: k,
        atom,
    })
}

/// Whether every coordinate is finite ([`finite_bits`]), with AVX2's
/// 256-bit lanes where the CPU has them (twice SSE2's values a step: this
/// pass reads every frame before the fit reads it again).
pub(crate) fn all_finite<T: Element>(frame: &[[T; 3]]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (detected just above), the one target
        // feature `finite_avx2` is compiled with.
        #[allow(unsafe_code)]
        return unsafe { finite_avx2(frame) };
    }
    finite_bits(frame)
}

/// Whether `a` and `b` hold the same values bit for bit (one memory
/// comparison; −0 and 0 differ, as a NaN from itself need not: the frames
/// compared with a checked reference are not NaN where they match it).
pub(crate) fn same_values<T: Element>(a: &[[T; 3]], b: &[[T; 3]]) -> bool {
    match (T::as_f32(a), T::as_f32(b), T::as_f64(a), T::as_f64(b)) {
        (Some(x), Some(y), _, _) => bytes(x) == bytes(y),
        (_, _, Some(x), Some(y)) => bytes(x) == bytes(y),
        _ => false,
    }
}

/// The bytes of a slice of points.
fn bytes<F: bytemuck::Pod>(v: &[[F; 3]]) -> &[u8] {
    bytemuck::cast_slice(v.as_flattened())
}

/// [`finite_bits`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn finite_avx2<T: Element>(frame: &[[T; 3]]) -> bool {
    finite_bits(frame)
}

/// Whether every coordinate is finite: the exponent bits of each value
/// tested without a branch (vectorised), in the points' own type.
#[inline(always)]
fn finite_bits<T: Element>(frame: &[[T; 3]]) -> bool {
    if let Some(v) = T::as_f32(frame) {
        const E: u32 = 0x7f80_0000;
        let bad = v
            .as_flattened()
            .iter()
            .fold(0u32, |acc, x| acc | u32::from(x.to_bits() & E == E));
        bad == 0
    } else if let Some(v) = T::as_f64(frame) {
        const E: u64 = 0x7ff0_0000_0000_0000;
        let bad = v
            .as_flattened()
            .iter()
            .fold(0u32, |acc, x| acc | u32::from(x.to_bits() & E == E));
        bad == 0
    } else {
        frame.iter().all(|p| p.iter().all(|c| c.is_finite()))
    }
}

/// The checks of a fit onto a reference but the finiteness of the frames:
/// whole frames, a finite reference of `atoms` points, valid weights.
/// Returns the frame count and weights. The CPU kernels test each frame
/// as they read it (`None` for a bad one, then named by
/// [`check_frames`]); the GPU jobs call [`check_frames`] first.
pub(crate) fn check_fit_shape<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    reference: &[[T; 3]],
    weights: Option<&[T]>,
) -> Result<(usize, Weights), GpuError> {
    let f = check_shape(frames, atoms)?;
    crate::checks::check_len("reference", atoms, reference.len())?;
    check_frames("reference", reference, atoms)?;
    Ok((f, Weights::new(atoms, weights)?))
}
