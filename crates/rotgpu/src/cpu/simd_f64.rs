//! The f64 CPU kernel: `out = R p + t` over packed f64 xyz (24 bytes a
//! point), in vector registers without unpacking, with streaming stores for
//! outputs larger than the cache — the design of [`super::simd_f32`] at
//! twice the width.
//!
//! * AVX2 (detected at run time): four points = three 32-byte vectors
//!   `x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3`; each coordinate broadcast is
//!   one or two lane permutes and at most one blend.
//! * SSE2 (the x86-64 baseline): two points = three 16-byte vectors
//!   `x0 y0 | z0 x1 | y1 z1`; each broadcast is one unpack or shuffle.
//!
//! Every path evaluates `((R_i0 x + R_i1 y) + R_i2 z) + t_i` with separate
//! multiplies and adds (no fused multiply-add), so the vector paths round
//! exactly as the portable loop: each product and sum is the correctly
//! rounded f64 operation, on every machine, and results do not depend on
//! which instruction set was detected.
//!
//! Like `simd_f32`, a module with `unsafe` only for the unaligned loads and
//! the (streaming) stores, each with its safety argument.
#![allow(unsafe_code)]

use crate::affine::AffineRows as Rows64;

#[inline(always)]
pub(super) fn one(r: &Rows64, p: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = p;
    [
        ((r[0][0] * x + r[0][1] * y) + r[0][2] * z) + r[0][3],
        ((r[1][0] * x + r[1][1] * y) + r[1][2] * z) + r[1][3],
        ((r[2][0] * x + r[2][1] * y) + r[2][2] * z) + r[2][3],
    ]
}

/// Portable loop with ordinary stores (the rounding every path reproduces).
#[cfg(any(test, not(target_arch = "x86_64")))]
pub(crate) fn apply_portable(r: &Rows64, input: &[[f64; 3]], out: &mut [[f64; 3]]) {
    for (o, p) in out.iter_mut().zip(input) {
        *o = one(r, *p);
    }
}

/// `out = R p + t`, with streaming stores when `stream` (x86-64).
pub(crate) fn apply(r: &Rows64, input: &[[f64; 3]], out: &mut [[f64; 3]], stream: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (detected just above), the feature
            // `avx2::apply` is compiled with.
            unsafe { avx2::apply(r, input, out, stream) };
        } else {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            unsafe { sse2::apply(r, input, out, stream) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = stream;
        apply_portable(r, input, out);
    }
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::{one, Rows64};
    use crate::cpu::drive;
    use core::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_setr_pd, _mm_sfence, _mm_shuffle_pd,
        _mm_storeu_pd, _mm_stream_pd, _mm_unpackhi_pd, _mm_unpacklo_pd,
    };

    /// Coefficients `[v][j]` (j = 3: translation): output vector v computes
    /// rows (0, 1), (2, 0), (1, 2) of points (0, 0), (0, 1), (1, 1).
    struct Coeffs {
        c: [[__m128d; 4]; 3],
    }

    impl Coeffs {
        #[target_feature(enable = "sse2")]
        fn new(r: &Rows64) -> Self {
            const ROWS: [[usize; 2]; 3] = [[0, 1], [2, 0], [1, 2]];
            Self {
                c: core::array::from_fn(|v| {
                    core::array::from_fn(|j| _mm_setr_pd(r[ROWS[v][0]][j], r[ROWS[v][1]][j]))
                }),
            }
        }

        /// Moves two points held in `a`, `b`, `c`.
        #[inline]
        #[target_feature(enable = "sse2")]
        fn pair(&self, a: __m128d, b: __m128d, c: __m128d) -> [__m128d; 3] {
            let k = &self.c;
            // `_mm_shuffle_pd::<M>(u, w)`: lane 0 = u[M & 1], lane 1 = w[M >> 1].
            let (x0, y0, z0) = (
                _mm_unpacklo_pd(a, a),
                _mm_unpackhi_pd(a, a),
                _mm_unpacklo_pd(b, b),
            );
            let (x1, y1, z1) = (
                _mm_shuffle_pd::<0b10>(a, b),
                _mm_shuffle_pd::<0b01>(a, c),
                _mm_shuffle_pd::<0b10>(b, c),
            );
            let (x2, y2, z2) = (
                _mm_unpackhi_pd(b, b),
                _mm_unpacklo_pd(c, c),
                _mm_unpackhi_pd(c, c),
            );
            let row = |k: &[__m128d; 4], x, y, z| {
                let xy = _mm_add_pd(_mm_mul_pd(k[0], x), _mm_mul_pd(k[1], y));
                _mm_add_pd(_mm_add_pd(xy, _mm_mul_pd(k[2], z)), k[3])
            };
            [
                row(&k[0], x0, y0, z0),
                row(&k[1], x1, y1, z1),
                row(&k[2], x2, y2, z2),
            ]
        }
    }

    #[target_feature(enable = "sse2")]
    pub(super) fn apply(r: &Rows64, input: &[[f64; 3]], out: &mut [[f64; 3]], stream: bool) {
        let k = Coeffs::new(r);
        drive::<f64, 2>(
            |p| one(r, p),
            input,
            out,
            stream,
            16,
            |p, o| {
                let s = bytemuck::cast_ref::<[[f64; 3]; 2], [f64; 6]>(p).as_ptr();
                let d = bytemuck::cast_mut::<[[f64; 3]; 2], [f64; 6]>(o).as_mut_ptr();
                // SAFETY: `p` is two points = 6 readable f64s at `s`; the
                // unaligned 16-byte loads at offsets 0, 2, 4 stay inside it.
                let (a, b, c) = unsafe {
                    (
                        _mm_loadu_pd(s),
                        _mm_loadu_pd(s.add(2)),
                        _mm_loadu_pd(s.add(4)),
                    )
                };
                let [oa, ob, oc] = k.pair(a, b, c);
                if stream {
                    // SAFETY: `o` is 6 writable f64s at `d`; `drive` aligned the
                    // output to 16 bytes and each block advances 48 bytes, so
                    // `d`, `d + 2`, `d + 4` are aligned and the stores cover `o`.
                    unsafe {
                        _mm_stream_pd(d, oa);
                        _mm_stream_pd(d.add(2), ob);
                        _mm_stream_pd(d.add(4), oc);
                    }
                } else {
                    // SAFETY: as above, without the alignment requirement.
                    unsafe {
                        _mm_storeu_pd(d, oa);
                        _mm_storeu_pd(d.add(2), ob);
                        _mm_storeu_pd(d.add(4), oc);
                    }
                }
            },
        );
        if stream {
            // Orders the streaming stores before later stores (and the join).
            _mm_sfence();
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{one, Rows64};
    use crate::cpu::drive;
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_blend_pd, _mm256_loadu_pd, _mm256_mul_pd,
        _mm256_permute4x64_pd, _mm256_setr_pd, _mm256_storeu_pd, _mm256_stream_pd, _mm_sfence,
    };

    /// `_MM_SHUFFLE`-style immediate for `_mm256_permute4x64_pd`: lane L of
    /// the result is lane `lL` of the source.
    const fn sh(l0: i32, l1: i32, l2: i32, l3: i32) -> i32 {
        l0 | (l1 << 2) | (l2 << 4) | (l3 << 6)
    }

    /// Coefficients `[v][j]` (j = 3: translation): output vector v, lane L
    /// holds double `4v + L`, i.e. row `(4v + L) % 3` of point `(4v + L) / 3`.
    struct Coeffs {
        c: [[__m256d; 4]; 3],
    }

    impl Coeffs {
        #[target_feature(enable = "avx2")]
        fn new(r: &Rows64) -> Self {
            let lane = |v: usize, j: usize| {
                let e: [f64; 4] = core::array::from_fn(|l| r[(4 * v + l) % 3][j]);
                _mm256_setr_pd(e[0], e[1], e[2], e[3])
            };
            Self {
                c: core::array::from_fn(|v| core::array::from_fn(|j| lane(v, j))),
            }
        }

        /// Moves four points held in `a`, `b`, `c`.
        #[inline]
        #[target_feature(enable = "avx2")]
        fn quad(&self, a: __m256d, b: __m256d, c: __m256d) -> [__m256d; 3] {
            // `_mm256_blend_pd::<M>(u, w)`: lane L from w where bit L of M is set.
            let x0 = _mm256_permute4x64_pd::<{ sh(0, 0, 0, 3) }>(a);
            let y0 = _mm256_blend_pd::<0b1000>(
                _mm256_permute4x64_pd::<{ sh(1, 1, 1, 1) }>(a),
                _mm256_permute4x64_pd::<{ sh(0, 0, 0, 0) }>(b),
            );
            let z0 = _mm256_blend_pd::<0b1000>(
                _mm256_permute4x64_pd::<{ sh(2, 2, 2, 2) }>(a),
                _mm256_permute4x64_pd::<{ sh(1, 1, 1, 1) }>(b),
            );
            let x1 = _mm256_blend_pd::<0b1100>(
                _mm256_permute4x64_pd::<{ sh(3, 3, 3, 3) }>(a),
                _mm256_permute4x64_pd::<{ sh(2, 2, 2, 2) }>(b),
            );
            let y1 = _mm256_permute4x64_pd::<{ sh(0, 0, 3, 3) }>(b);
            let z1 = _mm256_blend_pd::<0b1100>(
                _mm256_permute4x64_pd::<{ sh(1, 1, 1, 1) }>(b),
                _mm256_permute4x64_pd::<{ sh(0, 0, 0, 0) }>(c),
            );
            let x2 = _mm256_blend_pd::<0b1110>(
                _mm256_permute4x64_pd::<{ sh(2, 2, 2, 2) }>(b),
                _mm256_permute4x64_pd::<{ sh(1, 1, 1, 1) }>(c),
            );
            let y2 = _mm256_blend_pd::<0b1110>(
                _mm256_permute4x64_pd::<{ sh(3, 3, 3, 3) }>(b),
                _mm256_permute4x64_pd::<{ sh(2, 2, 2, 2) }>(c),
            );
            let z2 = _mm256_permute4x64_pd::<{ sh(0, 3, 3, 3) }>(c);
            // ((r0 x + r1 y) + r2 z) + t: the portable loop's order.
            let row = |k: &[__m256d; 4], x, y, z| {
                let xy = _mm256_add_pd(_mm256_mul_pd(k[0], x), _mm256_mul_pd(k[1], y));
                _mm256_add_pd(_mm256_add_pd(xy, _mm256_mul_pd(k[2], z)), k[3])
            };
            [
                row(&self.c[0], x0, y0, z0),
                row(&self.c[1], x1, y1, z1),
                row(&self.c[2], x2, y2, z2),
            ]
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn apply(r: &Rows64, input: &[[f64; 3]], out: &mut [[f64; 3]], stream: bool) {
        let k = Coeffs::new(r);
        drive::<f64, 4>(
            |p| one(r, p),
            input,
            out,
            stream,
            32,
            |p, o| {
                let s = bytemuck::cast_ref::<[[f64; 3]; 4], [f64; 12]>(p).as_ptr();
                let d = bytemuck::cast_mut::<[[f64; 3]; 4], [f64; 12]>(o).as_mut_ptr();
                // SAFETY: `p` is four points = 12 readable f64s at `s`; the
                // unaligned 32-byte loads at offsets 0, 4, 8 stay inside it.
                let (a, b, c) = unsafe {
                    (
                        _mm256_loadu_pd(s),
                        _mm256_loadu_pd(s.add(4)),
                        _mm256_loadu_pd(s.add(8)),
                    )
                };
                let [oa, ob, oc] = k.quad(a, b, c);
                if stream {
                    // SAFETY: `o` is 12 writable f64s at `d`; `drive` aligned the
                    // output to 32 bytes and each block advances 96 bytes, so
                    // `d`, `d + 4`, `d + 8` are aligned and the stores cover `o`.
                    unsafe {
                        _mm256_stream_pd(d, oa);
                        _mm256_stream_pd(d.add(4), ob);
                        _mm256_stream_pd(d.add(8), oc);
                    }
                } else {
                    // SAFETY: as above, without the alignment requirement.
                    unsafe {
                        _mm256_storeu_pd(d, oa);
                        _mm256_storeu_pd(d.add(4), ob);
                        _mm256_storeu_pd(d.add(8), oc);
                    }
                }
            },
        );
        if stream {
            // Orders the streaming stores before later stores (and the join).
            _mm_sfence();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_paths_round_exactly_as_the_portable_loop_at_every_alignment() {
        let r: Rows64 = [
            [0.3, -0.9, 0.1, 1.5],
            [0.9, 0.3, 0.2, -2.0],
            [-0.1, 0.2, 0.97, 3.0],
        ];
        #[allow(clippy::cast_precision_loss)]
        let input: Vec<[f64; 3]> = (0..103)
            .map(|i| {
                let f = i as f64;
                [f * 1.000_001, -f * 0.5 + 1e-7, 7.0 - f / 3.0]
            })
            .collect();
        for start in 0..4 {
            for len in [0usize, 1, 2, 3, 4, 5, 7, 8, 9, 16, 17, 23, 99] {
                let src = &input[start..start + len];
                let mut want = vec![[0.0f64; 3]; len];
                apply_portable(&r, src, &mut want);
                for stream in [false, true] {
                    let mut got = vec![[f64::NAN; 3]; len + 4];
                    apply(&r, src, &mut got[start..start + len], stream);
                    assert_eq!(
                        &got[start..start + len],
                        &want[..],
                        "{start} {len} {stream}"
                    );
                    #[cfg(target_arch = "x86_64")]
                    {
                        let mut sse = vec![[f64::NAN; 3]; len + 4];
                        // SAFETY: SSE2 is part of the x86-64 baseline.
                        unsafe { sse2::apply(&r, src, &mut sse[start..start + len], stream) };
                        assert_eq!(&sse[start..start + len], &want[..], "SSE2 {start} {len}");
                    }
                }
            }
        }
    }
}
