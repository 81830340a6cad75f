//! The CPU kernels of the superposition jobs, on all cores through rayon:
//! the correlation sums of two centred sets (AVX2 + FMA chosen at run
//! time, a portable loop otherwise), the four jobs built on them, and the
//! RMSD matrix as one matrix product X·Xᵀ (matrixmultiply's GEMM). The
//! inputs are checked by the caller ([`crate::Rotator`]).
#![allow(unsafe_code)]

use super::centred::{
    centred, centroid, finite_sums, fit_pair, frame_fit, rescue, score_pair, score_with, settle,
    trusted_msd, CentredSet, Stored,
};
use super::input::{all_finite, Element, Weights};
use super::{FrameFit, Progress, RmsdMatrix};
use crate::affine::affine_rows;
use rayon::prelude::*;
use rotcore::{Correlation, Rounding};
use std::sync::OnceLock;

mod gram;
mod qcp;

/// Atoms per `f32` block before its sums are added into `f64`.
const BLOCK: usize = 512;

/// Atoms per `f32` sum of squares of the direct sums before it is added
/// into `f64`: one accumulator holds the squares of all three vectors of
/// a step, so it is flushed four times as often as the others (each term
/// then sees at most 16 + 2 roundings, within [`ROUNDING`]'s 64, and the
/// sum's error stays below that of three accumulators over [`BLOCK`]).
const SQUARES: usize = 128;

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
    use super::{axis, FrameSums, BLOCK, SQUARES};
    use core::arch::x86_64::{
        __m256, _mm256_add_pd, _mm256_add_ps, _mm256_castps256_ps128, _mm256_cvtps_pd,
        _mm256_extractf128_ps, _mm256_fmadd_ps, _mm256_loadu_pd, _mm256_loadu_ps, _mm256_mul_ps,
        _mm256_setzero_ps, _mm256_storeu_pd, _mm256_sub_ps,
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
    /// The direct sums of an f32 frame (`f`: whole steps of eight points,
    /// x, y, z interleaved) against the interleaved reference streams `r`:
    /// three vectors (eight points) a step, the lane at position p of a
    /// step holding axis p mod 3, the frame shifted by `pattern`; per
    /// vector three f32 sums d·r₀, d·r₁, d·r₂ and d, flushed into f64
    /// every [`BLOCK`] points, and one Σ d² of all three (a step's three
    /// squares added, then into the sum), flushed every [`SQUARES`]
    /// points: 13 accumulators, named so that they stay in registers.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn direct(f: &[f32], pattern: &[f32; 24], r: [&[f32]; 3], out: &mut FrameSums) {
        let steps = f.len() / 24;
        assert!(
            r.iter().all(|s| s.len() >= 24 * steps),
            "streams as long as the frame"
        );
        // SAFETY: `pattern` is 24 readable f32s.
        let shift = [0, 8, 16].map(|o| unsafe { _mm256_loadu_ps(pattern[o..].as_ptr()) });
        let (fp, [r0, r1, r2]) = (f.as_ptr(), r.map(<[f32]>::as_ptr));
        // SAFETY (every load below): o + 24 ≤ 24 · steps ≤ the length of
        // `f` and of each stream (asserted above).
        let load = |p: *const f32, o: usize| unsafe { _mm256_loadu_ps(p.add(o)) };
        let mut lanes = [[0.0f64; 8]; 13];
        let mut s = 0;
        while s < steps {
            let end = (s + BLOCK / 8).min(steps);
            let z = _mm256_setzero_ps();
            let [mut a0, mut a1, mut a2, mut a3, mut a4, mut a5, mut a6, mut a7, mut a8] = [z; 9];
            let [mut d0, mut d1, mut d2] = [z; 3];
            let mut k = s;
            while k < end {
                let sub = (k + SQUARES / 8).min(end);
                let mut q = z;
                for k in k..sub {
                    let o = 24 * k;
                    let x = _mm256_sub_ps(load(fp, o), shift[0]);
                    a0 = _mm256_fmadd_ps(x, load(r0, o), a0);
                    a1 = _mm256_fmadd_ps(x, load(r1, o), a1);
                    a2 = _mm256_fmadd_ps(x, load(r2, o), a2);
                    d0 = _mm256_add_ps(x, d0);
                    let t = _mm256_mul_ps(x, x);
                    let x = _mm256_sub_ps(load(fp, o + 8), shift[1]);
                    a3 = _mm256_fmadd_ps(x, load(r0, o + 8), a3);
                    a4 = _mm256_fmadd_ps(x, load(r1, o + 8), a4);
                    a5 = _mm256_fmadd_ps(x, load(r2, o + 8), a5);
                    d1 = _mm256_add_ps(x, d1);
                    let t = _mm256_fmadd_ps(x, x, t);
                    let x = _mm256_sub_ps(load(fp, o + 16), shift[2]);
                    a6 = _mm256_fmadd_ps(x, load(r0, o + 16), a6);
                    a7 = _mm256_fmadd_ps(x, load(r1, o + 16), a7);
                    a8 = _mm256_fmadd_ps(x, load(r2, o + 16), a8);
                    d2 = _mm256_add_ps(x, d2);
                    q = _mm256_add_ps(q, _mm256_fmadd_ps(x, x, t));
                }
                add_lanes(&mut lanes[12], q);
                k = sub;
            }
            let a = [a0, a1, a2, a3, a4, a5, a6, a7, a8, d0, d1, d2];
            for (l, v) in lanes.iter_mut().zip(a) {
                add_lanes(l, v);
            }
            s = end;
        }
        gather(&lanes, out);
    }

    /// The f64 lane sums of [`direct`] added into `out` by the axis each
    /// lane holds.
    fn gather(lanes: &[[f64; 8]; 13], out: &mut FrameSums) {
        for j in 0..3 {
            for (lane, p) in (8 * j..8 * j + 8).enumerate() {
                let a = p % 3;
                for t in 0..3 {
                    out.s[a][(a + t) % 3] += lanes[3 * j + t][lane];
                }
                out.sd[a] += lanes[9 + j][lane];
            }
        }
        out.sq += lanes[12].iter().sum::<f64>();
    }

    /// The eight f32 lanes of `v` added into the f64 `l`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn add_lanes(l: &mut [f64; 8], v: __m256) {
        let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
        let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v));
        // SAFETY: `l` is eight f64s: two unaligned loads and stores of four.
        unsafe {
            let p = l.as_mut_ptr();
            _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), lo));
            _mm256_storeu_pd(p.add(4), _mm256_add_pd(_mm256_loadu_pd(p.add(4)), hi));
        }
    }
}

/// The fit of one frame (centred here) onto the centred reference.
fn fit_frame<T: Element>(frame: &[[T; 3]], reference: &CentredSet, w: &Weights) -> FrameFit {
    let f = CentredSet::centre(frame, w);
    let (m, rounding) = cross(&f, reference);
    fit_pair(&f, reference, &f.correlation(reference, m), rounding)
}

/// The frame-side sums of a fit onto a centred reference, read straight
/// from an f32 frame (no centred copy): the frame shifted by `shift` (a
/// point near its centroid) as d = x − shift, then S = Σ d ỹᵀ, Σ d and
/// Σ |d|²; since Σ ỹ = 0 (up to its rounding, kept), the centred
/// M = S − d̄ (Σ ỹ)ᵀ and G = Σ |d|² − n |d̄|².
struct FrameSums {
    shift: [f64; 3],
    s: [[f64; 3]; 3],
    sd: [f64; 3],
    sq: f64,
}

/// The reference laid out for [`FrameSums`]: the centred reference
/// values interleaved like the frame's points (x, y, z, x, …), three
/// times, stream s holding axis (a + s) mod 3 where the frame holds axis
/// a, so one elementwise product per stream gives three of M's nine sums.
pub(crate) struct DirectReference<'a> {
    reference: &'a CentredSet,
    streams: [Vec<f32>; 3],
    /// Σ ỹ of the stored values.
    sum: [f64; 3],
}

impl<'a> DirectReference<'a> {
    /// The layout of `reference` where the direct sums apply: f32 frames,
    /// unweighted, a CPU with AVX2 and FMA; `None` otherwise.
    pub(crate) fn new<T: Element>(reference: &'a CentredSet, w: &Weights) -> Option<Self> {
        if !T::IS_F32 || w.sqrt.is_some() || !avx2_fma() {
            return None;
        }
        let Stored::F32(v) = reference.stored() else {
            return None;
        };
        let (n, padded) = (reference.len(), reference.padded());
        let len = (3 * n).next_multiple_of(24);
        let streams = [0, 1, 2].map(|s| {
            let [x, y, z] = [0, 1, 2].map(|a| &v[((a + s) % 3) * padded..][..n]);
            let mut r = vec![0.0f32; len];
            for (o, ((x, y), z)) in r.chunks_exact_mut(3).zip(x.iter().zip(y).zip(z)) {
                o.copy_from_slice(&[*x, *y, *z]);
            }
            r
        });
        let sum = reference.sum();
        Some(Self {
            reference,
            streams,
            sum,
        })
    }

    /// The sums of `frame` (f32 points, as many as the reference's).
    fn sums(&self, frame: &[[f32; 3]]) -> FrameSums {
        // The shift: the mean of up to 16 points spread evenly over the
        // frame, near its centroid (|d̄| ≪ the frame's spread; what remains
        // is in the rounding model's Σ|d|²/G). One pass: each pick is a
        // cache line the kernel has not yet read.
        let step = (frame.len() / 16).max(1);
        let (mut sum, mut k) = ([0.0f64; 3], 0.0f64);
        for p in frame.iter().step_by(step) {
            for (s, x) in sum.iter_mut().zip(p) {
                *s += f64::from(*x);
            }
            k += 1.0;
        }
        let mean = sum.map(|s| s / k);
        #[allow(clippy::cast_possible_truncation)]
        let shift32 = mean.map(|c| c as f32);
        let shift = shift32.map(f64::from);
        let chunks = frame.len() / 8;
        let mut out = FrameSums {
            shift,
            s: [[0.0; 3]; 3],
            sd: [0.0; 3],
            sq: 0.0,
        };
        #[cfg(target_arch = "x86_64")]
        {
            let pattern: [f32; 24] = core::array::from_fn(|p| shift32[p % 3]);
            let r = [0, 1, 2].map(|s| self.streams[s].as_slice());
            // SAFETY: `new` checked that the CPU has AVX2 and FMA.
            unsafe { avx2::direct(frame[..8 * chunks].as_flattened(), &pattern, r, &mut out) };
        }
        // The last atoms (fewer than eight) in f64.
        let v = |a: usize, i: usize| f64::from(self.streams[0][3 * i + a]);
        for (i, p) in frame.iter().enumerate().skip(8 * chunks) {
            let d = [0, 1, 2].map(|a| f64::from(p[a] - shift32[a]));
            for (a, da) in d.iter().enumerate() {
                out.sd[a] += da;
                out.sq += da * da;
                for b in 0..3 {
                    out.s[a][b] += da * v(b, i);
                }
            }
        }
        out
    }

    /// The correlation of `frame` onto the reference, the frame's centroid
    /// and the rounding model of its sums: 64 roundings of ε32 a lane (as
    /// [`ROUNDING`]; Σ|d|² sees fewer, [`SQUARES`]) scaled by Σ|d|²/G, the
    /// size of the shifted values against the centred ones.
    /// `None` if the frame holds a NaN or an infinity: Σ|d|² is finite
    /// only if every coordinate is, so the check rides on the sums and the
    /// frame is scanned only when they come out non-finite (an overflow of
    /// a finite frame's f32 sums then goes on as before).
    fn correlation(&self, frame: &[[f32; 3]]) -> Option<(Correlation, [f64; 3], Rounding)> {
        let f = self.sums(frame);
        if !f.sq.is_finite() && !all_finite(frame) {
            return None;
        }
        #[allow(clippy::cast_precision_loss)]
        let n = frame.len() as f64;
        let mean = f.sd.map(|x| x / n);
        let ysum = self.sum;
        let m = [0, 1, 2].map(|a| [0, 1, 2].map(|b| f.s[a][b] - mean[a] * ysum[b]));
        let g = (f.sq - n * (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2])).max(0.0);
        let scale = if g > 0.0 { (f.sq / g).max(1.0) } else { 1.0 };
        let corr = Correlation {
            m,
            inner: g + self.reference.inner(),
            weight_sum: n,
        };
        let centroid = [0, 1, 2].map(|a| f.shift[a] + mean[a]);
        let rounding = Rounding {
            roundings: ROUNDING.roundings * scale,
            ..ROUNDING
        };
        Some((corr, centroid, rounding))
    }

    /// The fit of `frame` onto the reference; a fit the trust rule does not
    /// let stand is rescored from the frame centred by the one centring.
    fn fit(&self, frame: &[[f32; 3]], w: &Weights) -> Option<FrameFit> {
        let (corr, centroid, rounding) = self.correlation(frame)?;
        let s = corr.fit();
        let (s, msd) = match trusted_msd(&s, &corr, rounding) {
            Some(msd) => (s, msd),
            None => rescue(
                finite_sums(&corr).then_some(s),
                &CentredSet::centre(frame, w),
                self.reference,
            ),
        };
        Some(frame_fit(&s, centroid, self.reference.centroid(), msd))
    }

    /// The RMSD of `frame` after the fit (λ₁ alone unless rescored).
    fn rmsd(&self, frame: &[[f32; 3]], w: &Weights) -> Option<f64> {
        let (corr, _, rounding) = self.correlation(frame)?;
        let set = OnceLock::new();
        let msd = score_with(&corr, rounding, || {
            (
                set.get_or_init(|| CentredSet::centre(frame, w)),
                self.reference,
            )
        });
        Some(msd.sqrt())
    }
}

/// Whether the CPU has AVX2 and FMA.
fn avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The reference of a fit: centred by the one centring, and as given, so
/// that a frame equal to it bit for bit (frame 0 of a trajectory
/// fitted onto its own first frame) is known to fit it exactly — the
/// identity, RMSD 0 — without its sums, which no trust rule lets stand
/// at an RMSD of 0 and which would be rescored in f64.
pub(crate) struct Reference<'r, T> {
    /// The centred reference the fits are taken onto.
    pub(crate) centred: CentredSet,
    raw: &'r [[T; 3]],
}

impl<'r, T: Element> Reference<'r, T> {
    /// `raw` (checked) centred with weights `w`.
    pub(crate) fn new(raw: &'r [[T; 3]], w: &Weights) -> Self {
        Self {
            centred: CentredSet::centre(raw, w),
            raw,
        }
    }

    /// Whether `frame` holds the reference's values, bit for bit (a frame
    /// that differs is told by its first differing value).
    fn is(&self, frame: &[[T; 3]]) -> bool {
        super::input::same_values(frame, self.raw)
    }
}

/// The fit of one frame: the direct sums where they apply, else centred;
/// `None` if the frame is not finite (tested as it is read: no pass over
/// the frames before the kernels).
fn fit_one<T: Element>(
    frame: &[[T; 3]],
    reference: &Reference<'_, T>,
    direct: Option<&DirectReference<'_>>,
    w: &Weights,
) -> Option<FrameFit> {
    if reference.is(frame) {
        return Some(FrameFit {
            transform: rotcore::RigidTransform::IDENTITY,
            rmsd: 0.0,
        });
    }
    match (direct, T::as_f32(frame)) {
        (Some(d), Some(f)) => d.fit(f, w),
        _ => all_finite(frame).then(|| fit_frame(frame, &reference.centred, w)),
    }
}

/// `job` on every frame (F × `atoms` points), frames in parallel, with
/// `progress(1)` as each is done; `None` if `job` found a frame not finite.
fn each_frame<T: Element, R: Send>(
    frames: &[[T; 3]],
    atoms: usize,
    progress: Progress<'_>,
    job: impl Fn(&[[T; 3]]) -> Option<R> + Sync,
) -> Option<Vec<R>> {
    frames
        .par_chunks(atoms)
        .map(|f| {
            let r = job(f);
            progress(1);
            r
        })
        .collect()
}

/// Fits every frame (F × `atoms` points) onto `reference`; `None` if a
/// frame is not finite.
pub(crate) fn fit_trajectory<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    reference: &Reference<'_, T>,
    w: &Weights,
    progress: Progress<'_>,
) -> Option<Vec<FrameFit>> {
    let direct = DirectReference::new::<T>(&reference.centred, w);
    each_frame(frames, atoms, progress, |f| {
        fit_one(f, reference, direct.as_ref(), w)
    })
}

/// [`fit_trajectory`], then every frame moved onto the reference in place
/// in its own type: all frames are fitted first (each read once, tested
/// for NaN and infinity as it is summed), so none is moved when one is
/// not finite (`None`); then each is moved (read once more).
pub(crate) fn align_trajectory<T: Element>(
    frames: &mut [[T; 3]],
    atoms: usize,
    reference: &Reference<'_, T>,
    w: &Weights,
    progress: Progress<'_>,
) -> Option<Vec<FrameFit>> {
    let fits = fit_trajectory(frames, atoms, reference, w, &|_| {})?;
    frames
        .par_chunks_mut(atoms)
        .zip(&fits)
        .for_each(|(f, fit)| {
            T::move_in_place(&affine_rows(&fit.transform), f);
            progress(1);
        });
    Some(fits)
}

/// [`align_trajectory`] out of place: each frame of `frames` read to fit
/// and again (from cache) to be moved into its place in `out` (as long),
/// so a moved copy costs no separate copying pass; `None` if a frame is
/// not finite (`out` then partly written).
pub(crate) fn align_trajectory_into<T: Element>(
    frames: &[[T; 3]],
    out: &mut [[T; 3]],
    atoms: usize,
    reference: &Reference<'_, T>,
    w: &Weights,
    progress: Progress<'_>,
) -> Option<Vec<FrameFit>> {
    let direct = DirectReference::new::<T>(&reference.centred, w);
    frames
        .par_chunks(atoms)
        .zip(out.par_chunks_mut(atoms))
        .map(|(f, o)| {
            let fit = fit_one(f, reference, direct.as_ref(), w)?;
            T::move_into(&affine_rows(&fit.transform), f, o);
            progress(1);
            Some(fit)
        })
        .collect()
}

/// The RMSD of every frame onto `reference` after the fit (λ₁ alone; no
/// rotation formed unless a near-perfect fit is rescored); `None` if a
/// frame is not finite.
pub(crate) fn rmsd_to_reference<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    reference: &Reference<'_, T>,
    w: &Weights,
    progress: Progress<'_>,
) -> Option<Vec<f64>> {
    let direct = DirectReference::new::<T>(&reference.centred, w);
    let centred = &reference.centred;
    each_frame(frames, atoms, progress, |f| match (&direct, T::as_f32(f)) {
        _ if reference.is(f) => Some(0.0),
        (Some(d), Some(f32s)) => d.rmsd(f32s, w),
        _ => all_finite(f).then(|| {
            let f = CentredSet::centre(f, w);
            let (m, rounding) = cross(&f, centred);
            score_pair(&f, centred, &f.correlation(centred, m), rounding).sqrt()
        }),
    })
}

/// Atoms per block of the matrix product before its partial products are
/// added into `f64` (each block's sums: `GRAM_BLOCK` f32 FMAs in order).
/// 16 keeps every RMSD of 3,341-atom frames within 3.4e-6 Å of the f64
/// fit (half the error of the pair kernel's 8 lanes × 64); 64 reached
/// 1.1e-5 Å, 32 6.3e-6 Å, for about 10 % more speed.
const GRAM_BLOCK: usize = 16;

/// Frames per band of rows of the matrix product (one task) through
/// matrixmultiply (the panels' kernel has its own, [`Gram::band_frames`]).
const BAND_FRAMES: usize = 16;

/// The rounding model of the matrix product: each element of X·Xᵀ (M
/// and the inner products alike) carries at most [`GRAM_BLOCK`]
/// roundings of ε32 (a block's in-order sums in the GEMM) before the
/// blocks are added in f64 (one ε64 a block, far below one ε32, folded
/// in); f64 frames carry `GRAM_BLOCK` + one a block roundings of ε64.
#[allow(clippy::cast_precision_loss)]
fn gram_rounding<T: Element>(atoms: usize) -> Rounding {
    if T::IS_F32 {
        Rounding::f32_sums(GRAM_BLOCK as f64)
    } else {
        Rounding {
            roundings: (GRAM_BLOCK + atoms.div_ceil(GRAM_BLOCK)) as f64,
            ..Rounding::F64
        }
    }
}

/// Atoms a task when the frames are stacked.
const STACK_ROWS: usize = 64;

/// The F frames (`atoms` points each) centred and stacked as
/// Xᵀ: `atoms` rows of F points (row i: point i of every frame, centred
/// on its frame's weighted centroid by the one centring, √w folded in),
/// so that both operands of X·Xᵀ are read in unit strides; with each
/// frame's G = Σ w|x̃|² in f64 from the stored values. Centroids first
/// (frames in parallel), then blocks of atoms in parallel; `None` if a
/// frame is not finite ([`finite_frame`]).
fn stack<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    w: &Weights,
) -> Option<(Vec<[T; 3]>, Vec<f64>)> {
    let f = frames.len() / atoms;
    let centroids = centroids(frames, atoms, w);
    let finite = frames
        .par_chunks(atoms)
        .zip(&centroids)
        .all(|(fr, c)| finite_frame(fr, c));
    if !finite {
        return None;
    }
    let mut xt = vec![[T::from_f64(0.0); 3]; atoms * f];
    let inner = xt
        .par_chunks_mut(STACK_ROWS * f)
        .enumerate()
        .map(|(b, out)| {
            let (a0, na) = (b * STACK_ROWS, out.len() / f);
            let mut inner = vec![0.0f64; f];
            for (k, (c, g)) in centroids.iter().zip(&mut inner).enumerate() {
                let src = &frames[k * atoms + a0..][..na];
                let mut sum = [0.0f64; 3];
                for (i, p) in src.iter().enumerate() {
                    let s = w.sqrt.as_ref().map_or(1.0, |sq| sq[a0 + i]);
                    let v = centred(p, s, c);
                    for (e, x) in sum.iter_mut().zip(v) {
                        *e += x.to_f64() * x.to_f64();
                    }
                    out[i * f + k] = v;
                }
                *g = (sum[0] + sum[1]) + sum[2];
            }
            inner
        })
        .reduce(
            || vec![0.0; f],
            |a, b| a.iter().zip(&b).map(|(x, y)| x + y).collect(),
        );
    Some((xt, inner))
}

/// Whether `frame` is finite, given its (weighted) centroid `c`: a
/// non-finite coordinate makes the centroid's sums infinite or NaN (the
/// weights are finite, and 0 · ∞ is NaN), and f32 values summed in f64
/// cannot overflow, so an f32 frame is finite exactly when its centroid
/// is; only a frame whose centroid is not finite is read again (f64
/// values can overflow the sums).
fn finite_frame<T: Element>(frame: &[[T; 3]], c: &[f64; 3]) -> bool {
    c.iter().all(|x| x.is_finite()) || all_finite(frame)
}

/// The (weighted) centroid of each of the frames (`atoms` points each),
/// frames in parallel.
fn centroids<T: Element>(frames: &[[T; 3]], atoms: usize, w: &Weights) -> Vec<[f64; 3]> {
    frames.par_chunks(atoms).map(|fr| centroid(fr, w)).collect()
}

/// Xᵀ in the type the GEMM takes: f32 frames stacked in panels for the
/// AVX2 kernel where the CPU has it, else as [`stack`] lays them out for
/// matrixmultiply.
enum Gram<'a> {
    F32(&'a [f32]),
    F64(&'a [f64]),
    Panels(gram::Panels),
}

impl<'a> Gram<'a> {
    fn of<T: Element>(xt: &'a [[T; 3]]) -> Self {
        match (T::as_f32(xt), T::as_f64(xt)) {
            (Some(v), _) => Self::F32(v.as_flattened()),
            (None, Some(v)) => Self::F64(v.as_flattened()),
            (None, None) => unreachable!("an Element is f32 or f64"),
        }
    }
    /// Frames a band (a task) of a matrix of `frames` frames: the panels'
    /// kernel forms only the tiles a band needs, so its bands are as small
    /// as even tasks need ([`gram::band_frames`]).
    fn band_frames(&self, frames: usize) -> usize {
        match self {
            Self::Panels(_) => gram::band_frames(frames),
            Self::F32(_) | Self::F64(_) => BAND_FRAMES,
        }
    }
    /// [`band_products`] in the stored type.
    fn band(&self, atoms: usize, rows: core::ops::Range<usize>) -> Vec<f64> {
        match self {
            Self::F32(v) => band_products(v, atoms, rows),
            Self::F64(v) => band_products(v, atoms, rows),
            Self::Panels(p) => p.band(rows),
        }
    }
}

/// A type matrixmultiply multiplies in: C = A·B (C overwritten).
trait Gemm: Copy + Default + Into<f64> {
    /// C (m × n, row stride `rsc`) = A (m × k) · B (k × n), strides in
    /// elements.
    ///
    /// # Safety
    /// Every element the strides reach must lie in the allocations of
    /// `a`, `b` and `c`.
    #[allow(clippy::too_many_arguments)]
    unsafe fn gemm(
        mkn: [usize; 3],
        a: *const Self,
        sa: [isize; 2],
        b: *const Self,
        sb: [isize; 2],
        c: *mut Self,
        rsc: isize,
    );
}

/// The `Gemm` impl of one element type through matrixmultiply's routine
/// for it (`sgemm` for f32, `dgemm` for f64).
macro_rules! gemm_via {
    ($t:ty, $routine:path) => {
        impl Gemm for $t {
            unsafe fn gemm(
                mkn: [usize; 3],
                a: *const $t,
                sa: [isize; 2],
                b: *const $t,
                sb: [isize; 2],
                c: *mut $t,
                rsc: isize,
            ) {
                let [m, k, n] = mkn;
                // SAFETY: the caller's promise.
                unsafe {
                    $routine(
                        m, k, n, 1.0, a, sa[0], sa[1], b, sb[0], sb[1], 0.0, c, rsc, 1,
                    )
                }
            }
        }
    };
}

gemm_via!(f32, matrixmultiply::sgemm);
gemm_via!(f64, matrixmultiply::dgemm);

/// The products of columns `rows` of Xᵀ (`atoms` rows of `w` values)
/// with columns `rows.start..w`: a (rows.len() × cols) row-major block of
/// X·Xᵀ in f64, summed over the atoms [`GRAM_BLOCK`] at a time by the
/// GEMM in `T`, the blocks added in f64.
fn band_products<T: Gemm>(xt: &[T], atoms: usize, rows: core::ops::Range<usize>) -> Vec<f64> {
    let w = xt.len() / atoms;
    let (h, cols) = (rows.len(), w - rows.start);
    let mut acc = vec![0.0f64; h * cols];
    let mut part = vec![T::default(); h * cols];
    let ws = isize::try_from(w).unwrap_or(isize::MAX);
    let out_rs = isize::try_from(cols).unwrap_or(isize::MAX);
    for k0 in (0..atoms).step_by(GRAM_BLOCK) {
        let kb = GRAM_BLOCK.min(atoms - k0);
        // A (h × kb): A[i][k] = Xᵀ[k0 + k][rows.start + i]; B (kb × cols):
        // B[k][j] = Xᵀ[k0 + k][rows.start + j]; both start here.
        let p = xt[k0 * w + rows.start..].as_ptr();
        // SAFETY: every element read, Xᵀ[k0 + k][rows.start + j] for
        // k < kb ≤ atoms − k0 and j < cols = w − rows.start, lies in `xt`
        // (atoms × w); C is `part`, h × cols row-major.
        unsafe {
            T::gemm(
                [h, kb, cols],
                p,
                [1, ws],
                p,
                [ws, 1],
                part.as_mut_ptr(),
                out_rs,
            )
        };
        add_into(&mut acc, &part);
    }
    acc
}

/// `acc[i] += part[i]` in f64: the AVX2 build where the CPU has it (four
/// f64 lanes a step instead of the baseline's two).
fn add_into<T: Gemm>(acc: &mut [f64], part: &[T]) {
    #[cfg(target_arch = "x86_64")]
    if avx2_fma() {
        // SAFETY: the CPU has AVX2 (detected in `avx2_fma`), the feature
        // `add_into_avx2` is compiled with.
        unsafe { add_into_avx2(acc, part) };
        return;
    }
    add_into_lanes(acc, part);
}

#[inline(always)]
#[allow(clippy::inline_always)]
fn add_into_lanes<T: Gemm>(acc: &mut [f64], part: &[T]) {
    acc.iter_mut()
        .zip(part)
        .for_each(|(s, p)| *s += (*p).into());
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn add_into_avx2<T: Gemm>(acc: &mut [f64], part: &[T]) {
    add_into_lanes(acc, part);
}

/// The correlations of frame i with the frames after it from its three
/// rows of the band's products (`rows[p]`: row 3i + p of X·Xᵀ from the
/// band's first column, whose 3 × 3 blocks are the frames'; the frames
/// after i from block `skip`), `gi` its G and `inner` theirs.
fn row_correlations(
    rows: [&[f64]; 3],
    skip: usize,
    gi: f64,
    inner: &[f64],
    weight_sum: f64,
) -> Vec<Correlation> {
    let [r0, r1, r2] = rows.map(|r| &r.as_chunks::<3>().0[skip..]);
    r0.iter()
        .zip(r1)
        .zip(r2)
        .zip(inner)
        .map(|(((a, b), c), g)| Correlation {
            m: [*a, *b, *c],
            inner: gi + g,
            weight_sum,
        })
        .collect()
}

/// The all-pairs RMSD matrix of the F frames (checked, `atoms` points
/// each): every pair's M is a 3 × 3 block of X·Xᵀ (X the stacked centred
/// frames), formed a band of [`Gram::band_frames`] frames' rows at a time, upper triangle only;
/// then one QCP eigenvalue per pair, rescored (from the two frames
/// centred again by the one centring, on demand) where the trust rule
/// under [`gram_rounding`] does not let it stand. `progress(k)` as each
/// row of k pairs is done. `None` if a frame is not finite (its centroid
/// tells, [`finite_frame`]: the frames are read no more than the job
/// reads them). `values` is the F × F result, reserved by the caller
/// (zeros), so that a matrix too large for the host fails before the work.
///
/// **Accuracy.** Each element of M (and G) is within 16 ε32 Σ|x̃||ỹ| of
/// the exact sums of the stored f32 values (the rounding model), so a
/// trusted RMSD is within 2 % of itself in the worst case; in practice
/// the block sums' errors are random: protein-sized frames (3,341 atoms,
/// 1e3 Å from the origin, 0.3 to 1.5 Å apart) are within 5e-6 Å of
/// rotcore's f64 fit of the same input (3.4e-6 measured; tested), f64
/// frames within 1e-9 Å.
pub(crate) fn rmsd_matrix<T: Element>(
    frames: &[[T; 3]],
    atoms: usize,
    w: &Weights,
    progress: Progress<'_>,
    mut values: Vec<f64>,
) -> Option<RmsdMatrix> {
    debug_assert_eq!(values.len(), (frames.len() / atoms).pow(2));
    let f = frames.len() / atoms;
    let xt;
    let (x, inner) = match T::as_f32(frames).filter(|_| gram::Panels::available()) {
        Some(v) => {
            let (panels, inner) = gram::Panels::stack(v, atoms, w)?;
            (Gram::Panels(panels), inner)
        }
        None => {
            let (stacked, inner) = stack(frames, atoms, w)?;
            xt = stacked;
            (Gram::of(&xt), inner)
        }
    };
    let (rounding, bf) = (gram_rounding::<T>(atoms), x.band_frames(f));
    let sets: Vec<OnceLock<CentredSet>> = (0..f).map(|_| OnceLock::new()).collect();
    let set = |i: usize| {
        sets[i].get_or_init(|| CentredSet::centre(&frames[i * atoms..(i + 1) * atoms], w))
    };
    // One band: its products, then its rows of pairs solved, each written
    // straight into its row of the result (above the diagonal).
    let band = |t: usize, rows: &mut [f64]| {
        let first = t * bf;
        let last = (first + bf).min(f);
        let g = x.band(atoms, 3 * first..3 * last);
        let cols = 3 * (f - first);
        for (i, out) in (first..).zip(rows.chunks_mut(f)) {
            let r = 3 * (i - first);
            let rows = [0, 1, 2].map(|p| &g[(r + p) * cols..(r + p + 1) * cols]);
            let corrs = row_correlations(rows, i + 1 - first, inner[i], &inner[i + 1..], w.sum);
            for (k, ((c, msd), v)) in corrs
                .iter()
                .zip(qcp::msds(&corrs))
                .zip(&mut out[i + 1..])
                .enumerate()
            {
                *v = settle(c, msd, rounding, || (set(i), set(i + 1 + k))).sqrt();
            }
            progress(f - 1 - i);
        }
    };
    // Bands t and T − 1 − t together make about equal work: one task,
    // given its bands' rows of the result (a band's rows are contiguous).
    let mut low: Vec<(usize, &mut [f64])> = values.chunks_mut(bf * f).enumerate().collect();
    let high = low.split_off(low.len().div_ceil(2));
    let pairs = high
        .into_iter()
        .rev()
        .map(Some)
        .chain(std::iter::repeat_with(|| None));
    let tasks: Vec<_> = low.into_iter().zip(pairs).collect();
    tasks.into_par_iter().for_each(|((t, rows), other)| {
        band(t, rows);
        if let Some((u, rows)) = other {
            band(u, rows);
        }
    });
    Some(RmsdMatrix::from_upper(f, values))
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
    fn direct_sums_match_the_centred_ones() {
        // Frames far from the origin, every tail length: the sums read
        // straight from the frame equal those of its centred copy.
        for n in [3, 7, 8, 9, 511, 513, 2000] {
            let w = Weights::new::<f32>(n, None).unwrap();
            let reference = CentredSet::centre(&set(n, 1), &w);
            let Some(direct) = DirectReference::new::<f32>(&reference, &w) else {
                return; // no AVX2 + FMA: the centred path is the only one
            };
            let frame: Vec<[f32; 3]> = set(n, 2)
                .iter()
                .map(|p| [p[0] + 2e3, p[1] - 1e3, p[2]])
                .collect();
            let centred = CentredSet::centre(&frame, &w);
            let (m, _) = cross(&centred, &reference);
            let (corr, centroid, _) = direct.correlation(&frame).expect("a finite frame");
            let scale = centred.inner().max(reference.inner());
            for i in 0..3 {
                assert!(
                    (0..3).all(|j| (corr.m[i][j] - m[i][j]).abs() <= 1e-5 * scale),
                    "n {n}"
                );
                assert!((centroid[i] - centred.centroid()[i]).abs() < 1e-4, "n {n}");
            }
            let inner = centred.inner() + reference.inner();
            assert!((corr.inner - inner).abs() <= 1e-5 * inner, "n {n}");
            let (a, b) = (
                direct.fit(&frame, &w).expect("finite"),
                centred.fit(&reference),
            );
            assert!(
                (a.rmsd - b.rmsd).abs() < 1e-4,
                "n {n}: {} vs {}",
                a.rmsd,
                b.rmsd
            );
        }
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
