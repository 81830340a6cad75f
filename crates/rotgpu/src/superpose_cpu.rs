//! Bulk superposition on the CPU: trajectory alignment (F frames of N
//! atoms onto one reference) and the all-pairs RMSD matrix of F
//! conformers, on all cores through rayon, with an AVX2 kernel for the
//! correlation sums chosen at run time.
//!
//! Every set is centred once in `f64` and stored as three padded `f32`
//! arrays (x, y, z; structure of arrays, √wᵢ folded in when weighted), its
//! inner product Σ wᵢ |x̃ᵢ|² kept in `f64`. A pair then costs the nine sums
//! of M = Σ x̃ ỹᵀ — nine multiply-adds an atom, eight atoms a step in `f32`,
//! each block of 512 atoms added into `f64` — and one QCP solve of
//! [`rotcore::Correlation`] (λ₁ only for the matrix). Near-perfect fits,
//! whose RMSD from λ₁ is within reach of rounding, are rescored from the
//! centred points in `f64`.
//!
//! Accuracy: the `f32` products carry a relative error of about 2⁻²⁴ each,
//! and the blocks keep the rounding of the sums at that level, so the
//! RMSD agrees with the `f64` fit of [`rotcore::superpose`] to about
//! 1e-5 Å for protein-sized sets (tested in tests/superpose.rs).
//!
//! ```
//! use rotgpu::superpose_cpu::{fit_trajectory, rmsd_matrix};
//! let frame = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! // Two frames: the reference itself and the reference shifted by 2 along x.
//! let mut frames = frame.to_vec();
//! frames.extend(frame.iter().map(|p| [p[0] + 2.0, p[1], p[2]]));
//! let fits = fit_trajectory(&frames, 4, &frame, None)?;
//! assert!(fits[1].rmsd < 1e-6);
//! assert!((fits[1].transform.translation.x + 2.0).abs() < 1e-6);
//! let m = rmsd_matrix(&frames, 4, None)?;
//! assert!(m.get(0, 1) < 1e-6);
//! # Ok::<(), rotgpu::superpose_cpu::BatchError>(())
//! ```
#![allow(unsafe_code)]

use rayon::prelude::*;
use rotcore::{Correlation, Quaternion, RigidTransform, SuperposeError, Vec3};
use thiserror::Error;

/// Atoms per `f32` block before its sums are added into `f64`.
const BLOCK: usize = 512;

/// What was wrong with a batch superposition.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum BatchError {
    /// The coordinates do not split into whole frames of `atoms` atoms.
    #[error("{coords} points do not make whole frames of {atoms} atoms")]
    Shape {
        /// The number of points given.
        coords: usize,
        /// Atoms per frame.
        atoms: usize,
    },
    /// The reference or the weights do not have `atoms` entries, or the
    /// weights are bad.
    #[error("{0}")]
    Input(SuperposeError),
    /// A frame has a NaN or infinite coordinate.
    #[error("frame {frame}, atom {atom}: a NaN or infinite coordinate")]
    NonFinite {
        /// The frame (from 0).
        frame: usize,
        /// The atom (from 0).
        atom: usize,
    },
}

impl From<SuperposeError> for BatchError {
    fn from(e: SuperposeError) -> Self {
        Self::Input(e)
    }
}

/// The fit of one frame onto the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameFit {
    /// The transform taking the frame onto the reference (R·frame + t ≈ reference).
    pub transform: RigidTransform<f64>,
    /// The (weighted) RMSD after the fit, Å.
    pub rmsd: f64,
}

/// The symmetric F×F matrix of RMSDs after superposition, zero diagonal.
#[derive(Clone, Debug, PartialEq)]
pub struct RmsdMatrix {
    frames: usize,
    values: Vec<f64>,
}

impl RmsdMatrix {
    /// A matrix from its F² row-major values (symmetric, zero diagonal).
    pub(crate) fn from_values(frames: usize, values: Vec<f64>) -> Self {
        debug_assert_eq!(values.len(), frames * frames);
        Self { frames, values }
    }
    /// The number of frames F.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// The RMSD between frames `i` and `j`.
    ///
    /// # Panics
    /// If `i` or `j` is not below [`RmsdMatrix::frames`].
    #[must_use]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(
            i < self.frames && j < self.frames,
            "frame index out of range"
        );
        self.values[i * self.frames + j]
    }
    /// Row `i`.
    #[must_use]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.frames..(i + 1) * self.frames]
    }
    /// All F² values, row-major.
    #[must_use]
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }
    /// The largest value (0 for fewer than two frames).
    #[must_use]
    pub fn max(&self) -> f64 {
        self.values.iter().copied().fold(0.0, f64::max)
    }
}

/// A point set centred once on its (weighted) centroid, √w folded in,
/// held as padded x, y, z arrays of `f32` with its inner product in `f64`:
/// the form in which pairs are fitted. Build it once per set and fit or
/// score it against many others.
///
/// ```
/// use rotgpu::superpose_cpu::CentredSet;
/// let a = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let b = a.map(|p| [-p[1] + 3.0, p[0], p[2]]); // 90° about Z, shifted
/// let (ca, cb) = (CentredSet::new(&a, None)?, CentredSet::new(&b, None)?);
/// assert!(ca.rmsd(&cb) < 1e-6);
/// let fit = ca.fit(&cb);
/// assert!((fit.transform.rotation.angle() - core::f64::consts::FRAC_PI_2).abs() < 1e-6);
/// # Ok::<(), rotgpu::superpose_cpu::BatchError>(())
/// ```
pub struct CentredSet {
    /// x, y, z, each `padded` long (zeros past the atoms).
    xyz: Vec<f32>,
    atoms: usize,
    padded: usize,
    weight_sum: f64,
    centroid: [f64; 3],
    /// Σ w |x̃|² in f64 (from the stored f32 values).
    inner: f64,
}

impl CentredSet {
    /// Centres `points` (weighted by `weights`, one per point, when given).
    ///
    /// # Errors
    /// [`BatchError::Input`] for no points or bad weights,
    /// [`BatchError::NonFinite`] (frame 0) for a NaN or infinite coordinate.
    pub fn new(points: &[[f32; 3]], weights: Option<&[f32]>) -> Result<Self, BatchError> {
        check_shape(points.len(), points.len())?;
        check_finite(points, points.len())?;
        let w = check_weights(points.len(), weights)?;
        Ok(centre(points, &w))
    }
    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.atoms
    }
    /// Always `false`: a set has at least one point.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.atoms == 0
    }
    /// The (weighted) centroid.
    #[must_use]
    pub fn centroid(&self) -> [f64; 3] {
        self.centroid
    }
    /// The best transform of `self` onto `onto` and the RMSD after it.
    ///
    /// # Panics
    /// If the sets differ in length.
    #[must_use]
    pub fn fit(&self, onto: &Self) -> FrameFit {
        assert_eq!(self.atoms, onto.atoms, "sets of different lengths");
        fit_frame(self, onto, self.weight_sum)
    }
    /// The RMSD after the best superposition (no rotation formed).
    ///
    /// # Panics
    /// If the sets differ in length.
    #[must_use]
    pub fn rmsd(&self, other: &Self) -> f64 {
        assert_eq!(self.atoms, other.atoms, "sets of different lengths");
        let corr = Correlation {
            m: cross(self, other),
            inner: self.inner + other.inner,
            weight_sum: self.weight_sum,
        };
        pair_msd(self, other, &corr, None).sqrt()
    }
    fn axis(&self, k: usize) -> &[f32] {
        &self.xyz[k * self.padded..(k + 1) * self.padded]
    }
}

/// Validated weights: (√w, Σ w).
struct Weights {
    sqrt: Option<Vec<f64>>,
    sum: f64,
}

fn check_weights(atoms: usize, w: Option<&[f32]>) -> Result<Weights, BatchError> {
    let Some(w) = w else {
        #[allow(clippy::cast_precision_loss)]
        return Ok(Weights {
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
    for (index, v) in w.iter().enumerate() {
        if v.is_infinite() {
            return Err(SuperposeError::NonFinite {
                what: "weights",
                index,
            }
            .into());
        }
        if v.is_nan() || *v < 0.0 {
            return Err(SuperposeError::NegativeWeight {
                index,
                weight: f64::from(*v),
            }
            .into());
        }
    }
    let sum: f64 = w.iter().map(|v| f64::from(*v)).sum();
    if sum <= 0.0 {
        return Err(SuperposeError::ZeroWeight.into());
    }
    Ok(Weights {
        sqrt: Some(w.iter().map(|v| f64::from(*v).sqrt()).collect()),
        sum,
    })
}

fn check_shape(coords: usize, atoms: usize) -> Result<usize, BatchError> {
    if atoms == 0 {
        return Err(SuperposeError::Empty.into());
    }
    if !coords.is_multiple_of(atoms) {
        return Err(BatchError::Shape { coords, atoms });
    }
    Ok(coords / atoms)
}

fn check_finite(frames: &[[f32; 3]], atoms: usize) -> Result<(), BatchError> {
    match frames.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        None => Ok(()),
        Some(i) => Err(BatchError::NonFinite {
            frame: i / atoms,
            atom: i % atoms,
        }),
    }
}

/// The (weighted) centroid in f64: eight points a step into independent
/// partial sums when unweighted, so the adds overlap.
fn centroid(points: &[[f32; 3]], w: &Weights) -> [f64; 3] {
    let mut c = [0.0f64; 3];
    match &w.sqrt {
        None => {
            let (chunks, tail) = points.as_chunks::<8>();
            let mut acc = [[0.0f64; 8]; 3];
            for chunk in chunks {
                for (l, p) in chunk.iter().enumerate() {
                    for k in 0..3 {
                        acc[k][l] += f64::from(p[k]);
                    }
                }
            }
            for (k, a) in acc.iter().enumerate() {
                c[k] = a.iter().sum::<f64>();
            }
            for p in tail {
                for k in 0..3 {
                    c[k] += f64::from(p[k]);
                }
            }
        }
        Some(s) => {
            for (p, si) in points.iter().zip(s) {
                for k in 0..3 {
                    c[k] += si * si * f64::from(p[k]);
                }
            }
        }
    }
    c.map(|v| v / w.sum)
}

/// Σ v² in f64, eight lanes of partial sums (vectorisable).
fn sum_squares(v: &[f32]) -> f64 {
    let (chunks, tail) = v.as_chunks::<8>();
    let mut acc = [0.0f64; 8];
    for chunk in chunks {
        for (a, x) in acc.iter_mut().zip(chunk) {
            *a += f64::from(*x) * f64::from(*x);
        }
    }
    acc.iter().sum::<f64>()
        + tail
            .iter()
            .map(|x| f64::from(*x) * f64::from(*x))
            .sum::<f64>()
}

/// Centres one set: the centroid x̄ in f64, then √w (x − x̄) in f32 with x̄
/// rounded to f32. The rounding of x̄ shifts every point of the set by the
/// same δ, which leaves M = Σ x̃ ỹᵀ unchanged (Σ ỹ = 0 for the partner) and
/// adds only W δ² to the inner product.
fn centre(points: &[[f32; 3]], w: &Weights) -> CentredSet {
    let c = centroid(points, w);
    #[allow(clippy::cast_possible_truncation)]
    let c32 = c.map(|v| v as f32);
    let padded = points.len().next_multiple_of(8);
    let mut xyz = vec![0.0f32; 3 * padded];
    {
        let (xs, rest) = xyz.split_at_mut(padded);
        let (ys, zs) = rest.split_at_mut(padded);
        let dst = xs.iter_mut().zip(ys.iter_mut()).zip(zs.iter_mut());
        match &w.sqrt {
            None => {
                for (((x, y), z), p) in dst.zip(points) {
                    *x = p[0] - c32[0];
                    *y = p[1] - c32[1];
                    *z = p[2] - c32[2];
                }
            }
            Some(s) => {
                for ((((x, y), z), p), si) in dst.zip(points).zip(s) {
                    #[allow(clippy::cast_possible_truncation)]
                    let si = *si as f32;
                    *x = si * (p[0] - c32[0]);
                    *y = si * (p[1] - c32[1]);
                    *z = si * (p[2] - c32[2]);
                }
            }
        }
    }
    let inner = (0..3)
        .map(|k| sum_squares(&xyz[k * padded..(k + 1) * padded]))
        .sum();
    CentredSet {
        xyz,
        atoms: points.len(),
        padded,
        weight_sum: w.sum,
        centroid: c,
        inner,
    }
}

/// M = Σ x̃ ỹᵀ over two centred sets of equal length.
fn cross(a: &CentredSet, b: &CentredSet) -> [[f64; 3]; 3] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA (detected just above), the
            // features `avx2::cross` is compiled with.
            return unsafe { avx2::cross(a, b) };
        }
    }
    cross_portable(a, b)
}

/// The portable sums: f32 products, f64 blocks, like the vector kernel.
fn cross_portable(a: &CentredSet, b: &CentredSet) -> [[f64; 3]; 3] {
    let mut m = [[0.0f64; 3]; 3];
    for start in (0..a.padded).step_by(BLOCK) {
        let end = (start + BLOCK).min(a.padded);
        for (p, row) in m.iter_mut().enumerate() {
            for (q, e) in row.iter_mut().enumerate() {
                let (x, y) = (&a.axis(p)[start..end], &b.axis(q)[start..end]);
                *e += f64::from(x.iter().zip(y).map(|(u, v)| u * v).sum::<f32>());
            }
        }
    }
    m
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{CentredSet, BLOCK};
    use core::arch::x86_64::{
        __m256, _mm256_add_pd, _mm256_castps256_ps128, _mm256_cvtps_pd, _mm256_extractf128_ps,
        _mm256_fmadd_ps, _mm256_loadu_ps, _mm256_setzero_ps, _mm256_storeu_pd,
    };

    /// The eight lanes of `v` summed in f64.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn hsum(v: __m256) -> f64 {
        let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
        let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v));
        let mut out = [0.0f64; 4];
        // SAFETY: `out` is four writable f64s, what the unaligned store writes.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), _mm256_add_pd(lo, hi)) };
        (out[0] + out[1]) + (out[2] + out[3])
    }

    /// Nine f32 accumulators over eight atoms a step, flushed into f64 every
    /// [`BLOCK`] atoms. The arrays are padded to a multiple of eight.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn cross(a: &CentredSet, b: &CentredSet) -> [[f64; 3]; 3] {
        let ax = a.axis(0).as_chunks::<8>().0;
        let ay = a.axis(1).as_chunks::<8>().0;
        let az = a.axis(2).as_chunks::<8>().0;
        let bx = b.axis(0).as_chunks::<8>().0;
        let by = b.axis(1).as_chunks::<8>().0;
        let bz = b.axis(2).as_chunks::<8>().0;
        let mut m = [[0.0f64; 3]; 3];
        let steps = ax.len();
        let mut s = 0;
        while s < steps {
            let end = (s + BLOCK / 8).min(steps);
            let mut acc = [_mm256_setzero_ps(); 9];
            for k in s..end {
                // SAFETY: each chunk is eight readable f32s; the unaligned
                // 32-byte loads read exactly them.
                let (x, y, z, u, v, w) = unsafe {
                    (
                        _mm256_loadu_ps(ax[k].as_ptr()),
                        _mm256_loadu_ps(ay[k].as_ptr()),
                        _mm256_loadu_ps(az[k].as_ptr()),
                        _mm256_loadu_ps(bx[k].as_ptr()),
                        _mm256_loadu_ps(by[k].as_ptr()),
                        _mm256_loadu_ps(bz[k].as_ptr()),
                    )
                };
                acc[0] = _mm256_fmadd_ps(x, u, acc[0]);
                acc[1] = _mm256_fmadd_ps(x, v, acc[1]);
                acc[2] = _mm256_fmadd_ps(x, w, acc[2]);
                acc[3] = _mm256_fmadd_ps(y, u, acc[3]);
                acc[4] = _mm256_fmadd_ps(y, v, acc[4]);
                acc[5] = _mm256_fmadd_ps(y, w, acc[5]);
                acc[6] = _mm256_fmadd_ps(z, u, acc[6]);
                acc[7] = _mm256_fmadd_ps(z, v, acc[7]);
                acc[8] = _mm256_fmadd_ps(z, w, acc[8]);
            }
            for (k, v) in acc.iter().enumerate() {
                m[k / 3][k % 3] += hsum(*v);
            }
            s = end;
        }
        m
    }
}

/// The RMSD of a solved pair; near-perfect fits are rescored from the
/// centred points (Σ |R x̃ − ỹ|² in f64).
fn pair_msd(
    a: &CentredSet,
    b: &CentredSet,
    corr: &Correlation,
    rotation: Option<Quaternion<f64>>,
) -> f64 {
    let (msd, trusted, rotation) = match rotation {
        Some(q) => {
            let s = corr.fit();
            (s.msd, !corr.near_noise(s.msd), Some(q))
        }
        None => {
            let (msd, trusted) = corr.msd();
            (msd, trusted, None)
        }
    };
    if trusted {
        return msd;
    }
    let q = rotation.unwrap_or_else(|| corr.fit().rotation);
    let r = q.to_matrix().m;
    let mut s = 0.0;
    for i in 0..a.padded {
        let x = [0, 1, 2].map(|k| f64::from(a.axis(k)[i]));
        for (k, row) in r.iter().enumerate() {
            let d = row[0] * x[0] + row[1] * x[1] + row[2] * x[2] - f64::from(b.axis(k)[i]);
            s += d * d;
        }
    }
    (s / corr.weight_sum).max(0.0)
}

/// Fits one centred frame onto the centred reference.
fn fit_frame(frame: &CentredSet, reference: &CentredSet, weight_sum: f64) -> FrameFit {
    let corr = Correlation {
        m: cross(frame, reference),
        inner: frame.inner + reference.inner,
        weight_sum,
    };
    let s = corr.fit();
    let msd = if corr.near_noise(s.msd) {
        pair_msd(frame, reference, &corr, Some(s.rotation))
    } else {
        s.msd
    };
    let t =
        Vec3::from_array(reference.centroid) - s.rotation.rotate(Vec3::from_array(frame.centroid));
    FrameFit {
        transform: RigidTransform::new(s.rotation, t),
        rmsd: msd.sqrt(),
    }
}

/// Superposes each of the F frames in `frames` (F × `atoms` points, frame
/// after frame) onto `reference`; the frames are left as they are.
/// `weights` (one per atom, ≥ 0) weigh the fit and the RMSD.
///
/// # Errors
/// [`BatchError::Shape`], [`BatchError::NonFinite`], [`BatchError::Input`]
/// for a reference of the wrong length or bad weights.
pub fn fit_trajectory(
    frames: &[[f32; 3]],
    atoms: usize,
    reference: &[[f32; 3]],
    weights: Option<&[f32]>,
) -> Result<Vec<FrameFit>, BatchError> {
    let (reference, w) = prepare(frames, atoms, reference, weights)?;
    Ok(frames
        .par_chunks(atoms)
        .map(|f| fit_frame(&centre(f, &w), &reference, w.sum))
        .collect())
}

/// [`fit_trajectory`], then each frame is moved onto the reference in
/// place (`R p + t` in f32 through the f32 CPU kernel).
///
/// # Errors
/// As [`fit_trajectory`]; on error no frame is moved.
pub fn align_trajectory(
    frames: &mut [[f32; 3]],
    atoms: usize,
    reference: &[[f32; 3]],
    weights: Option<&[f32]>,
) -> Result<Vec<FrameFit>, BatchError> {
    let (reference, w) = prepare(frames, atoms, reference, weights)?;
    Ok(frames
        .par_chunks_mut(atoms)
        .map_init(Vec::new, |scratch: &mut Vec<[f32; 3]>, f| {
            let fit = fit_frame(&centre(f, &w), &reference, w.sum);
            scratch.clear();
            scratch.extend_from_slice(f);
            let rows = crate::affine::round_rows(&fit.transform.to_rows());
            crate::cpu::simd_f32::apply(rows, scratch, f, false);
            fit
        })
        .collect())
}

fn prepare(
    frames: &[[f32; 3]],
    atoms: usize,
    reference: &[[f32; 3]],
    weights: Option<&[f32]>,
) -> Result<(CentredSet, Weights), BatchError> {
    check_shape(frames.len(), atoms)?;
    if reference.len() != atoms {
        return Err(SuperposeError::LengthMismatch {
            what: "reference",
            expected: atoms,
            found: reference.len(),
        }
        .into());
    }
    if let Some(index) = reference
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(SuperposeError::NonFinite {
            what: "reference",
            index,
        }
        .into());
    }
    check_finite(frames, atoms)?;
    let w = check_weights(atoms, weights)?;
    Ok((centre(reference, &w), w))
}

/// The all-pairs RMSD matrix (after superposition) of the F frames in
/// `frames` (F × `atoms` points): each frame centred once, then one
/// correlation and one QCP eigenvalue per pair of the upper triangle, in
/// parallel. `weights` as in [`fit_trajectory`].
///
/// # Errors
/// [`BatchError::Shape`], [`BatchError::NonFinite`], [`BatchError::Input`].
pub fn rmsd_matrix(
    frames: &[[f32; 3]],
    atoms: usize,
    weights: Option<&[f32]>,
) -> Result<RmsdMatrix, BatchError> {
    rmsd_matrix_with_progress(frames, atoms, weights, |_| ())
}

/// [`rmsd_matrix`], calling `progress(pairs)` from the worker threads as
/// each row of `pairs` pairs is done (for a progress bar).
///
/// # Errors
/// As [`rmsd_matrix`].
pub fn rmsd_matrix_with_progress(
    frames: &[[f32; 3]],
    atoms: usize,
    weights: Option<&[f32]>,
    progress: impl Fn(usize) + Sync,
) -> Result<RmsdMatrix, BatchError> {
    let f = check_shape(frames.len(), atoms)?;
    check_finite(frames, atoms)?;
    let w = check_weights(atoms, weights)?;
    let centred: Vec<CentredSet> = frames.par_chunks(atoms).map(|c| centre(c, &w)).collect();
    // Row i holds the pairs (i, j > i); rows i and F − 1 − i together make
    // equal work, so they are handed out as one task.
    let rows: Vec<(usize, Vec<f64>)> = (0..f.div_ceil(2))
        .into_par_iter()
        .flat_map_iter(|i| {
            let row = |i: usize| {
                let a = &centred[i];
                let values: Vec<f64> = centred[i + 1..]
                    .iter()
                    .map(|b| {
                        let corr = Correlation {
                            m: cross(a, b),
                            inner: a.inner + b.inner,
                            weight_sum: w.sum,
                        };
                        pair_msd(a, b, &corr, None).sqrt()
                    })
                    .collect();
                progress(values.len());
                (i, values)
            };
            let other = f - 1 - i;
            if other == i {
                vec![row(i)]
            } else {
                vec![row(i), row(other)]
            }
        })
        .collect();
    let mut values = vec![0.0; f * f];
    for (i, r) in rows {
        for (k, v) in r.into_iter().enumerate() {
            let j = i + 1 + k;
            values[i * f + j] = v;
            values[j * f + i] = v;
        }
    }
    Ok(RmsdMatrix { frames: f, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(n: usize, seed: u32) -> Vec<[f32; 3]> {
        #[allow(clippy::cast_precision_loss)]
        (0..n)
            .map(|i| {
                let t = (i as f32 + seed as f32 * 0.37) * 0.71;
                [
                    10.0 * t.sin(),
                    7.0 * (1.3 * t).cos(),
                    0.05 * i as f32 + t.cos(),
                ]
            })
            .collect()
    }

    #[test]
    fn vector_and_portable_sums_agree() {
        for n in [1, 7, 8, 9, 511, 512, 513, 2000] {
            let w = check_weights(n, None).unwrap();
            let (a, b) = (centre(&set(n, 1), &w), centre(&set(n, 2), &w));
            let (v, p) = (cross(&a, &b), cross_portable(&a, &b));
            let scale = a.inner.max(b.inner);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((v[i][j] - p[i][j]).abs() <= 1e-5 * scale, "n {n}");
                }
            }
        }
    }
}
