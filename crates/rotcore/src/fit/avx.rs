//! The one-pass sums of an unweighted superposition in AVX2 + FMA, chosen
//! at run time (std builds on x86-64), on the coordinates as they are
//! stored: x, y, z interleaved, f32 or f64.
//!
//! A step takes four points (twelve values) of each set. For the nine
//! cross sums they are turned into one register an axis, (x₀ x₁ x₂ x₃),
//! (y₀ …), (z₀ …) — two 128-bit halves a register, one shuffle an axis
//! ([`soa`]) — centred, and multiplied pairwise by fused multiply-adds:
//! Σ dxₐ dy_b four lanes wide, nothing to fold by axis. Σ dx, Σ dy and
//! Σ |d|² are taken on the values as stored, four consecutive values a
//! register, so the lane at stream position p holds axis p mod 3 of its
//! point; the three registers of a step keep their own partial sums, folded
//! by axis at the end.
//!
//! The nine cross sums and the six partial sums with their Σ |d|² do not fit
//! the sixteen vector registers together, so each block of [`BLOCK`] steps
//! is read by two loops, the second from L1: one pass over memory, no
//! spilled accumulator, no dependency between the sums of a step.
//!
//! The sums are taken about the first pair (x0, y0), whose own terms are
//! zero, so the vector loop starts at the second point and stops before
//! the last whole step would pass the end; the caller adds the remaining
//! pairs one by one.
//!
//! The one module of the fits with `unsafe`: the calls into functions
//! compiled with `target_feature(enable = "avx2,fma")` once the CPU is
//! known to have both, their unaligned loads, and the view of a slice of
//! [`Vec3`] as its interleaved coordinates.
#![allow(unsafe_code)]

use super::superpose::Sums;
use crate::linalg::real::Interleaved;
use crate::{Real, Vec3};
use core::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_blend_pd, _mm256_cvtps_pd, _mm256_fmadd_pd, _mm256_loadu2_m128d,
    _mm256_loadu_pd, _mm256_permute2f128_pd, _mm256_setzero_pd, _mm256_shuffle_pd,
    _mm256_storeu_pd, _mm256_sub_pd, _mm_loadu_ps,
};

/// The coordinates of `points`, x, y, z interleaved.
pub(super) fn flatten<T: Real>(points: &[Vec3<T>]) -> &[T] {
    // SAFETY: `Vec3<T>` is `repr(C)` with three fields of type `T` and no
    // padding (size 3 · size_of::<T>(), alignment T's), so `points` is
    // 3 · len initialised `T`s in a row, borrowed for the same lifetime.
    unsafe { core::slice::from_raw_parts(points.as_ptr().cast::<T>(), 3 * points.len()) }
}

/// The sums of the leading pairs of two interleaved sets of one type, or
/// `None` when the CPU lacks AVX2 or FMA or the sets are not stored as
/// f32 or f64.
pub(super) fn unweighted_sums(
    moving: Interleaved<'_>,
    fixed: Interleaved<'_>,
    x0: [f64; 3],
    y0: [f64; 3],
) -> Option<Sums> {
    if !(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")) {
        return None;
    }
    // SAFETY (both calls): the CPU has AVX2 and FMA (detected just above),
    // the features the kernels are compiled with.
    match (moving, fixed) {
        (Interleaved::F64(x), Interleaved::F64(y)) => Some(unsafe { sums_f64(x, y, x0, y0) }),
        (Interleaved::F32(x), Interleaved::F32(y)) => Some(unsafe { sums_f32(x, y, x0, y0) }),
        _ => None,
    }
}

/// The partial sums: Σ dxₐ dy_b a lane (four points a step); Σ dx and
/// Σ dy of the three register positions of the values as stored (lane
/// axes [0 1 2 0], [1 2 0 1], [2 0 1 2]); Σ |d|² in any lanes, six
/// registers so that no sum waits on another within a step.
struct Partial {
    m: [[__m256d; 3]; 3],
    sx: [__m256d; 3],
    sy: [__m256d; 3],
    g: [__m256d; 6],
}

/// Steps a block: the second loop over a block reads it from L1 (12 · 64
/// values a set, 6 KiB of f64).
const BLOCK: usize = 64;

/// Whole steps of twelve values from position 3 on: step s reads
/// positions 3 + 12 s to 14 + 12 s, so 15 + 12 s ≤ `len`.
fn steps(len: usize) -> usize {
    if len < 15 {
        0
    } else {
        (len - 15) / 12 + 1
    }
}

/// The shift of each lane of register position `j` of a step:
/// `c[(4 j + lane) mod 3]`, the lane's axis.
fn pattern(c: [f64; 3], j: usize) -> [f64; 4] {
    core::array::from_fn(|lane| c[(j + lane) % 3])
}

/// The kernel for one element type; `$load(p)` reads the four values at
/// `p` as f64, `$halves(p)` the halves of [`soa`] of the twelve from `p`.
/// Each block of steps is read twice, the second time from L1, so that
/// the accumulators of each loop fit the sixteen vector registers: once
/// for the nine cross sums, once for Σ dx, Σ dy and Σ |d|².
macro_rules! kernel {
    ($name:ident, $t:ty, $load:expr, $halves:ident) => {
        #[target_feature(enable = "avx2,fma")]
        fn $name(x: &[$t], y: &[$t], x0: [f64; 3], y0: [f64; 3]) -> Sums {
            let n = steps(x.len().min(y.len()));
            let (xp, yp) = (x.as_ptr(), y.as_ptr());
            // Values i..i + 4 of `v` for 3 ≤ i ≤ 11 + 12 (n − 1): within
            // both sets, since 15 + 12 (n − 1) ≤ their lengths (`steps`).
            let load = |v: *const $t, i: usize| -> __m256d {
                // SAFETY: `i` is such a position (the second loop reads
                // p + 4 j ..= p + 4 j + 3, j < 3, for p = 3 + 12 s, s < n),
                // so the four values lie in the set `v` points into.
                unsafe { $load(v.add(i)) }
            };
            // The halves of the four points from value p on.
            let halves = |v: *const $t, p: usize| -> [__m256d; 3] {
                // SAFETY: the twelve values p ..= p + 11 lie in the set, as
                // for `load`; the CPU has AVX2 and FMA (the caller's check).
                unsafe { $halves(v.add(p)) }
            };
            let cx: [[f64; 4]; 3] = core::array::from_fn(|j| pattern(x0, j));
            let cy: [[f64; 4]; 3] = core::array::from_fn(|j| pattern(y0, j));
            let (bx, by) = (x0.map(|v| [v; 4]), y0.map(|v| [v; 4]));
            let c = |a: &[f64; 4]| -> __m256d {
                // SAFETY: `a` is four readable f64s.
                unsafe { _mm256_loadu_pd(a.as_ptr()) }
            };
            let zero = _mm256_setzero_pd();
            let mut acc = Partial {
                m: [[zero; 3]; 3],
                sx: [zero; 3],
                sy: [zero; 3],
                g: [zero; 6],
            };
            let mut start = 0;
            while start < n {
                let end = n.min(start + BLOCK);
                // The cross sums, four points a step turned into one
                // register an axis (`soa`) and centred.
                let mut m = acc.m;
                for s in start..end {
                    let p = 3 + 12 * s;
                    let dx = soa(halves(xp, p));
                    let dx = core::array::from_fn::<_, 3, _>(|a| _mm256_sub_pd(dx[a], c(&bx[a])));
                    let dy = soa(halves(yp, p));
                    for b in 0..3 {
                        let e = _mm256_sub_pd(dy[b], c(&by[b]));
                        for a in 0..3 {
                            m[a][b] = _mm256_fmadd_pd(dx[a], e, m[a][b]);
                        }
                    }
                }
                acc.m = m;
                // Σ dx, Σ dy and Σ |d|² on the block again, now in L1.
                let (mut sx, mut sy, mut g) = (acc.sx, acc.sy, acc.g);
                for s in start..end {
                    let p = 3 + 12 * s;
                    for j in 0..3 {
                        let dx = _mm256_sub_pd(load(xp, p + 4 * j), c(&cx[j]));
                        let dy = _mm256_sub_pd(load(yp, p + 4 * j), c(&cy[j]));
                        sx[j] = _mm256_add_pd(sx[j], dx);
                        sy[j] = _mm256_add_pd(sy[j], dy);
                        g[2 * j] = _mm256_fmadd_pd(dx, dx, g[2 * j]);
                        g[2 * j + 1] = _mm256_fmadd_pd(dy, dy, g[2 * j + 1]);
                    }
                }
                (acc.sx, acc.sy, acc.g) = (sx, sy, g);
                start = end;
            }
            fold(&acc, 1 + 4 * n)
        }
    };
}

kernel!(
    sums_f64,
    f64,
    |p: *const f64| _mm256_loadu_pd(p),
    halves_f64
);
kernel!(
    sums_f32,
    f32,
    |p: *const f32| _mm256_cvtps_pd(_mm_loadu_ps(p)),
    halves_f32
);

/// The halves (x₀ y₀ | x₂ y₂), (z₀ x₁ | z₂ x₃), (y₁ z₁ | y₃ z₃) of the
/// twelve values x₀ y₀ z₀ x₁ y₁ z₁ x₂ y₂ z₂ x₃ y₃ z₃ from `p` on.
///
/// # Safety
/// The CPU has AVX2 and FMA; `p .. p + 12` is readable.
#[target_feature(enable = "avx2,fma")]
unsafe fn halves_f64(p: *const f64) -> [__m256d; 3] {
    // SAFETY: the twelve values are readable (the caller's promise).
    unsafe {
        [
            _mm256_loadu2_m128d(p.add(6), p),
            _mm256_loadu2_m128d(p.add(8), p.add(2)),
            _mm256_loadu2_m128d(p.add(10), p.add(4)),
        ]
    }
}

/// [`halves_f64`] of f32 values: three registers of four, widened, then
/// recombined.
///
/// # Safety
/// As for [`halves_f64`].
#[target_feature(enable = "avx2,fma")]
unsafe fn halves_f32(p: *const f32) -> [__m256d; 3] {
    // SAFETY: the twelve values are readable (the caller's promise).
    let (r0, r1, r2) = unsafe {
        (
            _mm256_cvtps_pd(_mm_loadu_ps(p)),
            _mm256_cvtps_pd(_mm_loadu_ps(p.add(4))),
            _mm256_cvtps_pd(_mm_loadu_ps(p.add(8))),
        )
    };
    [
        _mm256_blend_pd::<0b1100>(r0, r1),
        _mm256_permute2f128_pd::<0x21>(r0, r2),
        _mm256_blend_pd::<0b1100>(r1, r2),
    ]
}

/// Four points' coordinates from the halves `a` = (x₀ y₀ | x₂ y₂),
/// `b` = (z₀ x₁ | z₂ x₃), `c` = (y₁ z₁ | y₃ z₃) of their twelve values:
/// one register an axis, (x₀ x₁ x₂ x₃), (y₀ …), (z₀ …).
#[target_feature(enable = "avx2,fma")]
fn soa([a, b, c]: [__m256d; 3]) -> [__m256d; 3] {
    [
        _mm256_shuffle_pd::<0b1010>(a, b),
        _mm256_shuffle_pd::<0b0101>(a, c),
        _mm256_shuffle_pd::<0b1010>(b, c),
    ]
}

/// The partial sums folded by axis: the sums of the first `n` pairs
/// (compiled for AVX2 like the kernels, so that its stores inline).
#[target_feature(enable = "avx2,fma")]
fn fold(acc: &Partial, n: usize) -> Sums {
    let lanes = |v: __m256d| -> [f64; 4] {
        let mut out = [0.0f64; 4];
        // SAFETY: `out` is four writable f64s, what the store writes.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
        out
    };
    let g = acc.g.map(lanes);
    let mut sums = Sums {
        n,
        sg: g.iter().map(|g| (g[0] + g[1]) + (g[2] + g[3])).sum(),
        ..Sums::default()
    };
    for a in 0..3 {
        for b in 0..3 {
            let m = lanes(acc.m[a][b]);
            sums.sxy[a][b] = (m[0] + m[1]) + (m[2] + m[3]);
        }
    }
    for j in 0..3 {
        let (sx, sy) = (lanes(acc.sx[j]), lanes(acc.sy[j]));
        for lane in 0..4 {
            let c = (4 * j + lane) % 3;
            sums.sx[c] += sx[lane];
            sums.sy[c] += sy[lane];
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    /// Σ over the first `n` pairs about the first pair, one by one in f64.
    #[allow(clippy::needless_range_loop)]
    fn reference(x: &[[f64; 3]], y: &[[f64; 3]], n: usize) -> Sums {
        let (x0, y0) = (x[0], y[0]);
        let mut s = Sums {
            n,
            ..Sums::default()
        };
        for (p, q) in x[..n].iter().zip(&y[..n]) {
            let dx: [f64; 3] = core::array::from_fn(|k| p[k] - x0[k]);
            let dy: [f64; 3] = core::array::from_fn(|k| q[k] - y0[k]);
            for a in 0..3 {
                s.sx[a] += dx[a];
                s.sy[a] += dy[a];
                s.sg += dx[a] * dx[a] + dy[a] * dy[a];
                for b in 0..3 {
                    s.sxy[a][b] += dx[a] * dy[b];
                }
            }
        }
        s
    }

    fn close(a: &Sums, b: &Sums, scale: f64) -> bool {
        let tol = 1e-12 * scale;
        a.n == b.n
            && (a.sg - b.sg).abs() <= tol
            && (0..3).all(|i| {
                (a.sx[i] - b.sx[i]).abs() <= tol
                    && (a.sy[i] - b.sy[i]).abs() <= tol
                    && (0..3).all(|j| (a.sxy[i][j] - b.sxy[i][j]).abs() <= tol)
            })
    }

    #[test]
    fn vector_sums_match_the_pairs_one_by_one() {
        // Sets 1e3 Å from the origin, every length through the first steps
        // (the loop's start and end), and a protein-sized one; f64 and f32.
        #[allow(clippy::cast_precision_loss)]
        let point = |i: usize, k: usize, s: f64| {
            let t = i as f64 * 0.731 + k as f64 * 1.7 + s;
            [1e3 + 12.0 * t.sin(), -1e3 + 9.0 * (1.3 * t).cos(), 0.02 * t]
        };
        for len in (1..=45).chain([3341]) {
            let x: Vec<[f64; 3]> = (0..len).map(|i| point(i, 0, 0.0)).collect();
            let y: Vec<[f64; 3]> = (0..len).map(|i| point(i, 1, 0.4)).collect();
            #[allow(clippy::cast_possible_truncation)]
            let x32: Vec<[f32; 3]> = x.iter().map(|p| p.map(|c| c as f32)).collect();
            #[allow(clippy::cast_possible_truncation)]
            let y32: Vec<[f32; 3]> = y.iter().map(|p| p.map(|c| c as f32)).collect();
            let widen =
                |v: &[[f32; 3]]| -> Vec<[f64; 3]> { v.iter().map(|p| p.map(f64::from)).collect() };
            #[allow(clippy::cast_precision_loss)]
            let scale = 1e3 * len as f64;
            let cases = [
                (
                    Interleaved::F64(x.as_flattened()),
                    Interleaved::F64(y.as_flattened()),
                    x.clone(),
                    y.clone(),
                ),
                (
                    Interleaved::F32(x32.as_flattened()),
                    Interleaved::F32(y32.as_flattened()),
                    widen(&x32),
                    widen(&y32),
                ),
            ];
            for (a, b, xr, yr) in cases {
                let Some(s) = unweighted_sums(a, b, xr[0], yr[0]) else {
                    return; // no AVX2 + FMA: the portable sums are the only ones
                };
                assert!(s.n <= len && len - s.n < 6, "len {len}: covers {}", s.n);
                assert!(close(&s, &reference(&xr, &yr, s.n), scale), "len {len}");
            }
        }
    }
}
