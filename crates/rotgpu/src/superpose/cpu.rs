//! The CPU kernels of the superposition jobs, on all cores through rayon:
//! the correlation sums of two centred sets (AVX2 + FMA chosen at run
//! time, a portable loop otherwise) and the four jobs built on them. The
//! inputs are checked by the caller ([`crate::Rotator`]).
#![allow(unsafe_code)]

use super::centred::{fit_pair, score_pair, CentredSet, Stored};
use super::input::{Element, Weights};
use super::{FrameFit, Progress, RmsdMatrix};
use crate::affine::affine_rows;
use rayon::prelude::*;
use rotcore::Rounding;

/// Atoms per `f32` block before its sums are added into `f64`.
const BLOCK: usize = 512;

/// The rounding model of [`cross`]: each of the eight lanes adds
/// `BLOCK / 8` products in f32 (one rounding each, fused) before the block
/// is added in f64.
#[allow(clippy::cast_precision_loss)]
pub(crate) const ROUNDING: Rounding = Rounding {
    unit: f32::EPSILON as f64,
    roundings: (BLOCK / 8) as f64,
    margin: 100.0,
};

/// The rounding model of [`cross_f64`]: each of four lanes adds a
/// quarter of the (padded) atoms in f64.
#[allow(clippy::cast_precision_loss)]
fn rounding_f64(padded: usize) -> Rounding {
    Rounding {
        roundings: (padded / 4 + 2) as f64,
        ..Rounding::F64
    }
}

/// M = Σ x̃ ỹᵀ over two centred sets of equal length, and the rounding
/// model of the sums (f32 sets: [`ROUNDING`]; f64 sets: f64 lanes).
pub(crate) fn cross(a: &CentredSet, b: &CentredSet) -> ([[f64; 3]; 3], Rounding) {
    match (a.stored(), b.stored()) {
        (Stored::F32(x), Stored::F32(y)) => (cross_f32(x, y, a.padded()), ROUNDING),
        (Stored::F64(x), Stored::F64(y)) => (cross_f64(x, y, a.padded()), rounding_f64(a.padded())),
        _ => {
            // Sets of different types: both in f64.
            let (x, y) = (a.values_f64(), b.values_f64());
            (cross_f64(&x, &y, a.padded()), rounding_f64(a.padded()))
        }
    }
}

/// The f32 sums: the AVX2 kernel where the CPU has it.
fn cross_f32(x: &[f32], y: &[f32], padded: usize) -> [[f64; 3]; 3] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA (detected just above), the
            // features `avx2::cross` is compiled with.
            return unsafe { avx2::cross(x, y, padded) };
        }
    }
    cross_portable(x, y, padded)
}

/// Axis `k` of a padded x, y, z array.
fn axis<T>(v: &[T], padded: usize, k: usize) -> &[T] {
    &v[k * padded..(k + 1) * padded]
}

/// The portable sums: f32 products, f64 blocks, like the vector kernel.
fn cross_portable(x: &[f32], y: &[f32], padded: usize) -> [[f64; 3]; 3] {
    let mut m = [[0.0f64; 3]; 3];
    for start in (0..padded).step_by(BLOCK) {
        let end = (start + BLOCK).min(padded);
        for (p, row) in m.iter_mut().enumerate() {
            for (q, e) in row.iter_mut().enumerate() {
                let (u, v) = (
                    &axis(x, padded, p)[start..end],
                    &axis(y, padded, q)[start..end],
                );
                *e += f64::from(u.iter().zip(v).map(|(a, b)| a * b).sum::<f32>());
            }
        }
    }
    m
}

/// The f64 sums: four independent lanes a sum (vectorised by the compiler).
fn cross_f64(x: &[f64], y: &[f64], padded: usize) -> [[f64; 3]; 3] {
    let mut m = [[0.0f64; 3]; 3];
    for (p, row) in m.iter_mut().enumerate() {
        for (q, e) in row.iter_mut().enumerate() {
            let (u, v) = (axis(x, padded, p), axis(y, padded, q));
            let mut acc = [0.0f64; 4];
            for (a, b) in u.as_chunks::<4>().0.iter().zip(v.as_chunks::<4>().0) {
                for l in 0..4 {
                    acc[l] += a[l] * b[l];
                }
            }
            *e = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
    }
    m
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{axis, BLOCK};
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
    pub(super) fn cross(a: &[f32], b: &[f32], padded: usize) -> [[f64; 3]; 3] {
        let [ax, ay, az] = [0, 1, 2].map(|k| axis(a, padded, k).as_chunks::<8>().0);
        let [bx, by, bz] = [0, 1, 2].map(|k| axis(b, padded, k).as_chunks::<8>().0);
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

/// The fit of one frame (centred here) onto the centred reference.
fn fit_frame<T: Element>(frame: &[[T; 3]], reference: &CentredSet, w: &Weights) -> FrameFit {
    let f = CentredSet::centre(frame, w);
    let (m, rounding) = cross(&f, reference);
    fit_pair(&f, reference, &f.correlation(reference, m), rounding)
}

/// `job` on every frame (F × `atoms` points), frames in parallel, with
/// `progress(1)` as each is done.
fn each_frame<T: Element, R: Send>(
    frames: &[[T; 3]],
    atoms: usize,
    progress: Progress<'_>,
    job: impl Fn(&[[T; 3]]) -> R + Sync,
) -> Vec<R> {
    frames
        .par_chunks(atoms)
        .map(|f| {
            let r = job(f);
            progress(1);
            r
        })
        .collect()
}

/// Fits every frame (F × `atoms` points) onto `reference`.
pub(crate) fn fit_trajectory<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    reference: &CentredSet,
    w: &Weights,
    progress: Progress<'_>,
) -> Vec<FrameFit> {
    each_frame(frames, atoms, progress, |f| fit_frame(f, reference, w))
}

/// [`fit_trajectory`], each frame then moved onto the reference in place
/// in its own type.
pub(crate) fn align_trajectory<T: Element>(
    frames: &mut [[T; 3]],
    atoms: usize,
    reference: &CentredSet,
    w: &Weights,
    progress: Progress<'_>,
) -> Vec<FrameFit> {
    frames
        .par_chunks_mut(atoms)
        .map(|f| {
            let fit = fit_frame(f, reference, w);
            T::move_in_place(&affine_rows(&fit.transform), f);
            progress(1);
            fit
        })
        .collect()
}

/// The RMSD of every frame onto `reference` after the fit (λ₁ alone; no
/// rotation formed unless a near-perfect fit is rescored).
pub(crate) fn rmsd_to_reference<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    reference: &CentredSet,
    w: &Weights,
    progress: Progress<'_>,
) -> Vec<f64> {
    each_frame(frames, atoms, progress, |f| {
        let f = CentredSet::centre(f, w);
        let (m, rounding) = cross(&f, reference);
        score_pair(&f, reference, &f.correlation(reference, m), rounding).sqrt()
    })
}

/// The all-pairs RMSD matrix of `sets` (one QCP eigenvalue per pair of
/// the upper triangle); `progress(k)` as each row of k pairs is done.
pub(crate) fn rmsd_matrix(sets: &[CentredSet], progress: Progress<'_>) -> RmsdMatrix {
    let f = sets.len();
    let row = |i: usize| {
        let a = &sets[i];
        let values: Vec<f64> = sets[i + 1..]
            .iter()
            .map(|b| {
                let (m, rounding) = cross(a, b);
                score_pair(a, b, &a.correlation(b, m), rounding).sqrt()
            })
            .collect();
        progress(values.len());
        (i, values)
    };
    // Rows i and F − 1 − i together make equal work: one task.
    let rows: Vec<(usize, Vec<f64>)> = (0..f.div_ceil(2))
        .into_par_iter()
        .flat_map_iter(|i| {
            let other = f - 1 - i;
            let first = row(i);
            let second = (other != i).then(|| row(other));
            core::iter::once(first).chain(second)
        })
        .collect();
    let mut values = vec![0.0; f * f];
    for (i, r) in rows {
        values[i * f + i + 1..(i + 1) * f].copy_from_slice(&r);
    }
    RmsdMatrix::from_upper(f, values)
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
            let w = Weights::new::<f32>(n, None).unwrap();
            let a = CentredSet::centre(&set(n, 1), &w);
            let b = CentredSet::centre(&set(n, 2), &w);
            let (Stored::F32(x), Stored::F32(y)) = (a.stored(), b.stored()) else {
                panic!("f32 sets")
            };
            let (v, p) = (cross(&a, &b).0, cross_portable(x, y, a.padded()));
            let scale = a.inner().max(b.inner());
            for i in 0..3 {
                for j in 0..3 {
                    assert!((v[i][j] - p[i][j]).abs() <= 1e-5 * scale, "n {n}");
                }
            }
        }
    }
}
