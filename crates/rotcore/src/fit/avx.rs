//! The one-pass sums of an unweighted superposition in AVX2 + FMA, chosen
//! at run time (std builds on x86-64), on the coordinates as they are
//! stored: x, y, z interleaved, f32 or f64.
//!
//! Four consecutive values of a set make one register, so the lane at
//! stream position p holds axis c = p mod 3 of its point, and three
//! registers (twelve values) hold four points. The partner set is read
//! three ways at each position: as it is (axis c of the same point), and
//! blended from the loads one and two positions either side so that each
//! lane holds axis c + 1 and c + 2 (mod 3) of the same point; one fused
//! multiply-add each then gives three of the nine cross sums a lane. Every
//! register position (of the three) keeps its own six partial sums (the
//! three cross sums, Σ dx, Σ dy and Σ |dx|² + |dy|²), folded by axis at
//! the end: no transposes, no dependency between the sums of a step.
//!
//! The sums are taken about the first pair (x0, y0), whose own terms are
//! zero, so the vector loop starts at the second point (the loads reach
//! two values back) and stops where the last loads would pass the end
//! (two values ahead); the caller adds the remaining pairs one by one.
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
    __m256d, _mm256_add_pd, _mm256_blend_pd, _mm256_cvtps_pd, _mm256_fmadd_pd, _mm256_loadu_pd,
    _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm_loadu_ps,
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

/// The partial sums of the three register positions: Σ dxₐ dy_b for
/// b = a, a + 1, a + 2 (mod 3), a the lane's axis, Σ dx and Σ dy a
/// position; Σ |dx|² + |dy|² over all three (it needs no axis).
struct Partial {
    m: [[__m256d; 3]; 3],
    sx: [__m256d; 3],
    sy: [__m256d; 3],
    g: __m256d,
}

/// Whole steps of twelve values from position 3 on: step s reads
/// positions 1 + 12 s to 16 + 12 s, so 17 + 12 s ≤ `len`.
fn steps(len: usize) -> usize {
    if len < 17 {
        0
    } else {
        (len - 17) / 12 + 1
    }
}

/// The shift of each lane of register position `j` for the axis `k`
/// places after the lane's own: `c[(4 j + lane + k) mod 3]`, which
/// depends on (j + k) mod 3 alone.
fn pattern(c: [f64; 3], jk: usize) -> [f64; 4] {
    core::array::from_fn(|lane| c[(jk + lane) % 3])
}

/// The kernel for one element type; `$load(p)` reads the four values at
/// `p` as f64.
macro_rules! kernel {
    ($name:ident, $t:ty, $load:expr) => {
        #[target_feature(enable = "avx2,fma")]
        fn $name(x: &[$t], y: &[$t], x0: [f64; 3], y0: [f64; 3]) -> Sums {
            let n = steps(x.len().min(y.len()));
            let (xp, yp) = (x.as_ptr(), y.as_ptr());
            // Values i..i + 4 of `v` for 1 ≤ i ≤ 13 + 12 (n − 1): within
            // both sets, since 17 + 12 (n − 1) ≤ their lengths (`steps`).
            let load = |v: *const $t, i: usize| -> __m256d {
                // SAFETY: `i` is such a position (the callers below read
                // p − 2 ..= p + 10 for p = 3 + 12 s, s < n), so the four
                // values lie in the set `v` points into.
                unsafe { $load(v.add(i)) }
            };
            let vec = |a: [f64; 4]| -> __m256d {
                // SAFETY: `a` is four readable f64s.
                unsafe { _mm256_loadu_pd(a.as_ptr()) }
            };
            let cx: [__m256d; 3] = core::array::from_fn(|jk| vec(pattern(x0, jk)));
            let cy: [__m256d; 3] = core::array::from_fn(|jk| vec(pattern(y0, jk)));
            let zero = _mm256_setzero_pd();
            let mut acc = Partial {
                m: [[zero; 3]; 3],
                sx: [zero; 3],
                sy: [zero; 3],
                g: zero,
            };
            // One register position: `b1` selects the loads two back where
            // the lane's axis is z (axis + 1 wraps), `b2` the loads one back
            // where it is y or z (axis + 2 wraps). Returns Σ |d|² of it.
            macro_rules! position {
                ($p:expr, $j:expr, $b1:expr, $b2:expr) => {{
                    let p = $p;
                    let dx = _mm256_sub_pd(load(xp, p), cx[$j]);
                    let dy = _mm256_sub_pd(load(yp, p), cy[$j]);
                    let y1 = _mm256_blend_pd::<$b1>(load(yp, p + 1), load(yp, p - 2));
                    let y2 = _mm256_blend_pd::<$b2>(load(yp, p + 2), load(yp, p - 1));
                    let (d1, d2) = (
                        _mm256_sub_pd(y1, cy[($j + 1) % 3]),
                        _mm256_sub_pd(y2, cy[($j + 2) % 3]),
                    );
                    let m = &mut acc.m[$j];
                    m[0] = _mm256_fmadd_pd(dx, dy, m[0]);
                    m[1] = _mm256_fmadd_pd(dx, d1, m[1]);
                    m[2] = _mm256_fmadd_pd(dx, d2, m[2]);
                    acc.sx[$j] = _mm256_add_pd(acc.sx[$j], dx);
                    acc.sy[$j] = _mm256_add_pd(acc.sy[$j], dy);
                    _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy))
                }};
            }
            for s in 0..n {
                let p = 3 + 12 * s;
                // Lane axes: [0 1 2 0], [1 2 0 1], [2 0 1 2].
                let g0 = position!(p, 0, 0b0100, 0b0110);
                let g1 = position!(p + 4, 1, 0b0010, 0b1011);
                let g2 = position!(p + 8, 2, 0b1001, 0b1101);
                acc.g = _mm256_add_pd(acc.g, _mm256_add_pd(g0, _mm256_add_pd(g1, g2)));
            }
            fold(&acc, 1 + 4 * n)
        }
    };
}

kernel!(sums_f64, f64, |p: *const f64| _mm256_loadu_pd(p));
kernel!(sums_f32, f32, |p: *const f32| _mm256_cvtps_pd(
    _mm_loadu_ps(p)
));

/// The partial sums folded by axis: the sums of the first `n` pairs.
fn fold(acc: &Partial, n: usize) -> Sums {
    let lanes = |v: __m256d| -> [f64; 4] {
        let mut out = [0.0f64; 4];
        // SAFETY: `out` is four writable f64s, what the store writes.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
        out
    };
    let g = lanes(acc.g);
    let mut sums = Sums {
        n,
        sg: (g[0] + g[1]) + (g[2] + g[3]),
        ..Sums::default()
    };
    for j in 0..3 {
        let (m, sx, sy) = (acc.m[j].map(lanes), lanes(acc.sx[j]), lanes(acc.sy[j]));
        for lane in 0..4 {
            let c = (4 * j + lane) % 3;
            for (k, mk) in m.iter().enumerate() {
                sums.sxy[c][(c + k) % 3] += mk[lane];
            }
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
