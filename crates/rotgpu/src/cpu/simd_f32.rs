//! The CPU kernel: `out = R p + t` over packed xyz, four points at a time,
//! with non-temporal (streaming) stores for outputs larger than the cache.
//!
//! On x86-64 four packed points (three 16-byte vectors
//! `x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3`) are transformed without
//! unpacking: each output vector is `Σ_j C_j ⊙ broadcast_j + T`, where the
//! coefficient vectors `C_j` hold the matrix entries in the output's lane
//! pattern (built once per call) and `broadcast_j` gathers the matching
//! input coordinates with one or two shuffles. SSE is part of the x86-64
//! baseline, so no run-time detection is needed. With AVX2 (detected at
//! run time) two such quads go side by side, one in each 128-bit half,
//! through the same shuffles. [`apply_in_place`] runs the same kernels in
//! place.
//!
//! With [`super::simd_f64`], the only modules with `unsafe` code: the
//! unaligned loads and the (streaming) stores, each with its safety
//! argument. Other targets use the portable loop.
#![allow(unsafe_code)]

use crate::affine::Rows32 as Rows;

#[inline(always)]
pub(super) fn one(r: &Rows, p: [f32; 3]) -> [f32; 3] {
    let [x, y, z] = p;
    [
        r[0][0] * x + r[0][1] * y + r[0][2] * z + r[0][3],
        r[1][0] * x + r[1][1] * y + r[1][2] * z + r[1][3],
        r[2][0] * x + r[2][1] * y + r[2][2] * z + r[2][3],
    ]
}

/// Portable loop with ordinary stores.
#[cfg(any(test, not(target_arch = "x86_64")))]
pub(crate) fn apply_portable(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]]) {
    for (o, p) in out.iter_mut().zip(input) {
        *o = one(&r, *p);
    }
}

/// `out = R p + t`, with streaming stores when `stream` (x86-64).
pub(crate) fn apply(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]], stream: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA (detected just above), the
            // features `avx2::apply` is compiled with.
            unsafe { avx2::apply(r, input, out, stream) };
        } else {
            // SAFETY: SSE is part of the x86-64 baseline, so the CPU has the
            // one target feature `sse::apply` is compiled with.
            unsafe { sse::apply(r, input, out, stream) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = stream;
        apply_portable(r, input, out);
    }
}

/// `points = R points + t` in place with the kernels of [`apply`]: each
/// block of points is loaded whole before it is stored back, so nothing
/// is copied aside (the results are those of [`apply`], bit for bit).
pub(crate) fn apply_in_place(r: Rows, points: &mut [[f32; 3]]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA (detected just above), the
            // features `avx2::apply_in_place` is compiled with.
            unsafe { avx2::apply_in_place(r, points) };
        } else {
            // SAFETY: SSE is part of the x86-64 baseline.
            unsafe { sse::apply_in_place(r, points) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for p in points.iter_mut() {
        *p = one(&r, *p);
    }
}

/// `_MM_SHUFFLE`-style immediate: lanes 0, 1 from the first operand,
/// 2, 3 from the second.
#[cfg(target_arch = "x86_64")]
const fn sh(l0: i32, l1: i32, l2: i32, l3: i32) -> i32 {
    l0 | (l1 << 2) | (l2 << 4) | (l3 << 6)
}

/// The x, y, z broadcasts of four packed points held in three 4-lane
/// vectors `a`, `b`, `c` (`x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3`), in
/// each output vector's lane pattern (rows 0 1 2 0 | 1 2 0 1 | 2 0 1 2),
/// by `$shuffle` (`_mm_shuffle_ps`, or `_mm256_shuffle_ps` on two such
/// quads side by side, one in each 128-bit half): 13 in-lane shuffles.
#[cfg(target_arch = "x86_64")]
macro_rules! broadcasts {
    ($shuffle:ident, $a:expr, $b:expr, $c:expr) => {{
        let (a, b, c) = ($a, $b, $c);
        let xa = $shuffle::<{ sh(0, 0, 0, 3) }>(a, a);
        let t = $shuffle::<{ sh(1, 1, 0, 0) }>(a, b);
        let ya = $shuffle::<{ sh(0, 0, 0, 2) }>(t, t);
        let t = $shuffle::<{ sh(2, 2, 1, 1) }>(a, b);
        let za = $shuffle::<{ sh(0, 0, 0, 2) }>(t, t);
        let xb = $shuffle::<{ sh(3, 3, 2, 2) }>(a, b);
        let yb = $shuffle::<{ sh(0, 0, 3, 3) }>(b, b);
        let zb = $shuffle::<{ sh(1, 1, 0, 0) }>(b, c);
        let t = $shuffle::<{ sh(2, 2, 1, 1) }>(b, c);
        let xc = $shuffle::<{ sh(0, 2, 2, 2) }>(t, t);
        let t = $shuffle::<{ sh(3, 3, 2, 2) }>(b, c);
        let yc = $shuffle::<{ sh(0, 2, 2, 2) }>(t, t);
        let zc = $shuffle::<{ sh(0, 3, 3, 3) }>(c, c);
        [[xa, ya, za], [xb, yb, zb], [xc, yc, zc]]
    }};
}

/// The lane pattern of the three output vectors of four points: the row
/// each lane computes.
#[cfg(target_arch = "x86_64")]
const QUAD_ROWS: [[usize; 4]; 3] = [[0, 1, 2, 0], [1, 2, 0, 1], [2, 0, 1, 2]];

#[cfg(target_arch = "x86_64")]
mod sse {
    use super::{one, sh, Rows, QUAD_ROWS};
    use crate::cpu::{drive, drive_in_place};
    use core::arch::x86_64::{
        __m128, _mm_add_ps, _mm_loadu_ps, _mm_mul_ps, _mm_set_ps, _mm_sfence, _mm_shuffle_ps,
        _mm_storeu_ps, _mm_stream_ps,
    };

    /// The coefficient vectors of the three output vectors: for output
    /// vector v and coordinate j, lane L holds `R[row][j]` of the row that
    /// lane computes (rows cycle 0 1 2 0 | 1 2 0 1 | 2 0 1 2), plus `t`.
    struct Coeffs {
        c: [[__m128; 4]; 3],
    }

    impl Coeffs {
        #[target_feature(enable = "sse")]
        fn new(r: &Rows) -> Self {
            let lane = |v: usize, j: usize| {
                let [a, b, c, d] = QUAD_ROWS[v].map(|row| r[row][j]);
                _mm_set_ps(d, c, b, a)
            };
            Self {
                c: core::array::from_fn(|v| core::array::from_fn(|j| lane(v, j))),
            }
        }

        /// Moves four points held in `a`, `b`, `c`.
        #[inline]
        #[target_feature(enable = "sse")]
        fn quad(&self, a: __m128, b: __m128, c: __m128) -> [__m128; 3] {
            let k = &self.c;
            let [[xa, ya, za], [xb, yb, zb], [xc, yc, zc]] = broadcasts!(_mm_shuffle_ps, a, b, c);
            // ((r0 x + r1 y) + r2 z) + t: the portable loop's order, so both
            // paths round identically.
            let row = |k: &[__m128; 4], x, y, z| {
                let xy = _mm_add_ps(_mm_mul_ps(k[0], x), _mm_mul_ps(k[1], y));
                _mm_add_ps(_mm_add_ps(xy, _mm_mul_ps(k[2], z)), k[3])
            };
            [
                row(&k[0], xa, ya, za),
                row(&k[1], xb, yb, zb),
                row(&k[2], xc, yc, zc),
            ]
        }
    }

    #[target_feature(enable = "sse")]
    pub(super) fn apply(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]], stream: bool) {
        let k = Coeffs::new(&r);
        drive::<f32, 4>(
            |p| one(&r, p),
            input,
            out,
            stream,
            16,
            |p, o| {
                let s = bytemuck::cast_ref::<[[f32; 3]; 4], [f32; 12]>(p).as_ptr();
                let d = bytemuck::cast_mut::<[[f32; 3]; 4], [f32; 12]>(o).as_mut_ptr();
                // SAFETY: `p` is four points = 12 readable f32s at `s`, so the
                // unaligned 16-byte loads at offsets 0, 4 and 8 stay inside it.
                let (a, b, c) = unsafe {
                    (
                        _mm_loadu_ps(s),
                        _mm_loadu_ps(s.add(4)),
                        _mm_loadu_ps(s.add(8)),
                    )
                };
                let [oa, ob, oc] = k.quad(a, b, c);
                if stream {
                    // SAFETY: `o` is 12 writable f32s at `d`; `drive` aligned the
                    // output to 16 bytes and each block advances 48 bytes, so
                    // `d`, `d + 4`, `d + 8` are aligned and the three stores
                    // cover exactly `o`.
                    unsafe {
                        _mm_stream_ps(d, oa);
                        _mm_stream_ps(d.add(4), ob);
                        _mm_stream_ps(d.add(8), oc);
                    }
                } else {
                    // SAFETY: as above, without the alignment requirement.
                    unsafe {
                        _mm_storeu_ps(d, oa);
                        _mm_storeu_ps(d.add(4), ob);
                        _mm_storeu_ps(d.add(8), oc);
                    }
                }
            },
        );
        if stream {
            // The fence orders this thread's streaming stores before its later
            // stores (and before the rayon join that hands the output over).
            _mm_sfence();
        }
    }

    /// [`apply`] in place: four points loaded, moved, stored back.
    #[target_feature(enable = "sse")]
    pub(super) fn apply_in_place(r: Rows, points: &mut [[f32; 3]]) {
        let k = Coeffs::new(&r);
        drive_in_place::<f32, 4>(
            |p| one(&r, p),
            points,
            |b| {
                let s = bytemuck::cast_mut::<[[f32; 3]; 4], [f32; 12]>(b).as_mut_ptr();
                // SAFETY: `b` is four points = 12 f32s at `s`: the three
                // unaligned 16-byte loads read them all before the three
                // stores write them back.
                unsafe {
                    let [oa, ob, oc] = k.quad(
                        _mm_loadu_ps(s),
                        _mm_loadu_ps(s.add(4)),
                        _mm_loadu_ps(s.add(8)),
                    );
                    _mm_storeu_ps(s, oa);
                    _mm_storeu_ps(s.add(4), ob);
                    _mm_storeu_ps(s.add(8), oc);
                }
            },
        );
    }
}

/// Eight points per step with AVX2 and FMA, chosen at run time: two
/// quads of [`sse`]'s layout side by side, points 0–3 in the low 128-bit
/// halves and 4–7 in the high ones (three 128-bit lane swaps after the
/// three 32-byte loads, three before the stores), so the coordinate
/// broadcasts are [`broadcasts!`]'s 13 in-lane shuffles, then three fused
/// multiply-adds per vector. (Lane permutes of the three whole 32-byte
/// vectors took 15 permutes and 6 blends, slower on these cores, with the
/// same results bit for bit.)
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{one, sh, Rows, QUAD_ROWS};
    use crate::cpu::{drive, drive_in_place};
    use core::arch::x86_64::{
        __m256, _mm256_fmadd_ps, _mm256_loadu_ps, _mm256_permute2f128_ps, _mm256_setr_ps,
        _mm256_shuffle_ps, _mm256_storeu_ps, _mm256_stream_ps, _mm_sfence,
    };

    /// Coefficients `[v][j]` (j = 3: translation) in each vector's row
    /// pattern, the same in both halves.
    struct Coeffs {
        c: [[__m256; 4]; 3],
    }

    impl Coeffs {
        #[target_feature(enable = "avx2,fma")]
        fn new(r: &Rows) -> Self {
            let lane = |v: usize, j: usize| {
                let [a, b, c, d] = QUAD_ROWS[v].map(|row| r[row][j]);
                _mm256_setr_ps(a, b, c, d, a, b, c, d)
            };
            Self {
                c: core::array::from_fn(|v| core::array::from_fn(|j| lane(v, j))),
            }
        }

        /// Moves the eight points at `s` (24 f32s): the three output
        /// vectors in the quads' layout (see [`store`]).
        ///
        /// # Safety
        /// `s` points to 24 readable f32s.
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn oct(&self, s: *const f32) -> [__m256; 3] {
            // SAFETY: the caller's promise: floats 0..24 are readable.
            let [n0, n1, n2] = [0, 8, 16].map(|o| unsafe { _mm256_loadu_ps(s.add(o)) });
            // Quad 0 (floats 0..12) in the low halves, quad 1 (12..24) in
            // the high ones.
            let a = _mm256_permute2f128_ps::<0x30>(n0, n1);
            let b = _mm256_permute2f128_ps::<0x21>(n0, n2);
            let c = _mm256_permute2f128_ps::<0x30>(n1, n2);
            let [[xa, ya, za], [xb, yb, zb], [xc, yc, zc]] =
                broadcasts!(_mm256_shuffle_ps, a, b, c);
            let row = |k: &[__m256; 4], x, y, z| {
                _mm256_fmadd_ps(
                    k[2],
                    z,
                    _mm256_fmadd_ps(k[1], y, _mm256_fmadd_ps(k[0], x, k[3])),
                )
            };
            [
                row(&self.c[0], xa, ya, za),
                row(&self.c[1], xb, yb, zb),
                row(&self.c[2], xc, yc, zc),
            ]
        }
    }

    /// Stores the output vectors of [`Coeffs::oct`] at `d` (24 f32s), back
    /// in the points' order, streaming when `stream`.
    ///
    /// # Safety
    /// `d` points to 24 writable f32s, 32-byte aligned when `stream`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn store(d: *mut f32, [a, b, c]: [__m256; 3], stream: bool) {
        let v = [
            _mm256_permute2f128_ps::<0x20>(a, b),
            _mm256_permute2f128_ps::<0x30>(c, a),
            _mm256_permute2f128_ps::<0x31>(b, c),
        ];
        for (o, v) in [0, 8, 16].into_iter().zip(v) {
            // SAFETY: the caller's promise (offsets of 32 bytes keep the
            // alignment).
            unsafe {
                if stream {
                    _mm256_stream_ps(d.add(o), v);
                } else {
                    _mm256_storeu_ps(d.add(o), v);
                }
            }
        }
    }

    #[target_feature(enable = "avx2,fma")]
    pub(super) fn apply(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]], stream: bool) {
        let k = Coeffs::new(&r);
        drive::<f32, 8>(
            |p| one(&r, p),
            input,
            out,
            stream,
            32,
            |p, o| {
                let s = bytemuck::cast_ref::<[[f32; 3]; 8], [f32; 24]>(p).as_ptr();
                let d = bytemuck::cast_mut::<[[f32; 3]; 8], [f32; 24]>(o).as_mut_ptr();
                // SAFETY: `p` is eight points = 24 readable f32s at `s`, `o`
                // 24 writable ones at `d`, which `drive` aligned to 32 bytes
                // when streaming.
                unsafe { store(d, k.oct(s), stream) };
            },
        );
        if stream {
            // Orders the streaming stores before later stores (and the join).
            _mm_sfence();
        }
    }

    /// [`apply`] in place: eight points loaded, moved, stored back.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn apply_in_place(r: Rows, points: &mut [[f32; 3]]) {
        let k = Coeffs::new(&r);
        drive_in_place::<f32, 8>(
            |p| one(&r, p),
            points,
            |b| {
                let s = bytemuck::cast_mut::<[[f32; 3]; 8], [f32; 24]>(b).as_mut_ptr();
                // SAFETY: `b` is eight points = 24 f32s at `s`: `oct` reads
                // them all before `store` writes them back.
                unsafe { store(s, k.oct(s), false) };
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(unsafe_code)]
    fn vector_and_portable_paths_agree_at_every_alignment() {
        let r: Rows = [
            [0.3, -0.9, 0.1, 1.5],
            [0.9, 0.3, 0.2, -2.0],
            [-0.1, 0.2, 0.97, 3.0],
        ];
        #[allow(clippy::cast_precision_loss)]
        let input: Vec<[f32; 3]> = (0..103)
            .map(|i| [i as f32, -(i as f32) * 0.5, 7.0 - i as f32])
            .collect();
        for start in 0..4 {
            for len in [0usize, 1, 3, 4, 5, 7, 8, 9, 15, 16, 17, 23, 24, 25, 99] {
                let src = &input[start..start + len];
                let mut want = vec![[0.0f32; 3]; len];
                apply_portable(r, src, &mut want);
                for stream in [false, true] {
                    let mut got = vec![[0.0f32; 3]; len + 4];
                    apply(r, src, &mut got[start..start + len], stream);
                    // The SSE path rounds exactly as the portable loop; the
                    // AVX2 path fuses multiply-adds, so it may differ by the
                    // rounding of the three products and the translation.
                    for (g, (w, p)) in got[start..start + len].iter().zip(want.iter().zip(src)) {
                        for i in 0..3 {
                            let scale =
                                r[i][3].abs() + (0..3).map(|j| (r[i][j] * p[j]).abs()).sum::<f32>();
                            assert!(
                                (g[i] - w[i]).abs() <= 2.0 * f32::EPSILON * scale,
                                "start {start}, len {len}, stream {stream}"
                            );
                        }
                    }
                }
                // In place: the same kernel, so the same bits as out of place.
                let mut moved = vec![[0.0f32; 3]; len];
                apply(r, src, &mut moved, false);
                let mut inplace = input[..start + len].to_vec();
                apply_in_place(r, &mut inplace[start..]);
                assert_eq!(&inplace[start..], &moved[..], "start {start}, len {len}");
                assert_eq!(&inplace[..start], &input[..start], "only the slice moves");
                #[cfg(target_arch = "x86_64")]
                {
                    let mut sse_in_place = src.to_vec();
                    // SAFETY: SSE is part of the x86-64 baseline.
                    unsafe { sse::apply_in_place(r, &mut sse_in_place) };
                    assert_eq!(
                        sse_in_place, want,
                        "SSE in place rounds as the portable loop"
                    );
                    for stream in [false, true] {
                        let mut sse_out = vec![[0.0f32; 3]; len + 4];
                        // SAFETY: SSE is part of the x86-64 baseline.
                        unsafe { sse::apply(r, src, &mut sse_out[start..start + len], stream) };
                        assert_eq!(
                            &sse_out[start..start + len],
                            &want[..],
                            "SSE rounds as the portable loop"
                        );
                    }
                }
            }
        }
    }
}
