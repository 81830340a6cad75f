//! The CPU kernel: `out = R p + t` over packed xyz, four points at a time,
//! with non-temporal (streaming) stores for outputs larger than the cache.
//!
//! On x86-64 four packed points (three 16-byte vectors
//! `x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3`) are transformed without
//! unpacking: each output vector is `Σ_j C_j ⊙ broadcast_j + T`, where the
//! coefficient vectors `C_j` hold the matrix entries in the output's lane
//! pattern (built once per call) and `broadcast_j` gathers the matching
//! input coordinates with one or two shuffles. SSE is part of the x86-64
//! baseline, so no run-time detection is needed.
//!
//! This is the only module with `unsafe` code: the unaligned loads and the
//! (streaming) stores, each with its safety argument. Other targets use the
//! portable loop.
#![allow(unsafe_code)]

/// Outputs at least this large (bytes) bypass the cache with streaming
/// stores: they would evict the input and be written back anyway.
pub const STREAM_BYTES: usize = 8 << 20;

/// A 3×4 affine matrix (rows, translation last) in f32.
pub type Rows = [[f32; 4]; 3];

#[inline(always)]
fn one(r: &Rows, p: [f32; 3]) -> [f32; 3] {
    let [x, y, z] = p;
    [
        r[0][0] * x + r[0][1] * y + r[0][2] * z + r[0][3],
        r[1][0] * x + r[1][1] * y + r[1][2] * z + r[1][3],
        r[2][0] * x + r[2][1] * y + r[2][2] * z + r[2][3],
    ]
}

/// Portable loop with ordinary stores.
pub fn apply_portable(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]]) {
    for (o, p) in out.iter_mut().zip(input) {
        *o = one(&r, *p);
    }
}

/// `out = R p + t`, with streaming stores when `stream` (x86-64).
pub fn apply(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]], stream: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE is part of the x86-64 baseline, so the CPU has the
        // one target feature `sse::apply` is compiled with.
        unsafe { sse::apply(r, input, out, stream) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = stream;
        apply_portable(r, input, out);
    }
}

#[cfg(target_arch = "x86_64")]
mod sse {
    use super::{one, Rows};
    use core::arch::x86_64::{
        __m128, _mm_add_ps, _mm_loadu_ps, _mm_mul_ps, _mm_set_ps, _mm_sfence, _mm_shuffle_ps,
        _mm_storeu_ps, _mm_stream_ps,
    };

    /// `_MM_SHUFFLE`-style immediate: lanes 0, 1 from the first operand,
    /// 2, 3 from the second.
    const fn sh(l0: i32, l1: i32, l2: i32, l3: i32) -> i32 {
        l0 | (l1 << 2) | (l2 << 4) | (l3 << 6)
    }

    /// The coefficient vectors of the three output vectors: for output
    /// vector v and coordinate j, lane L holds `R[row][j]` of the row that
    /// lane computes (rows cycle 0 1 2 0 | 1 2 0 1 | 2 0 1 2), plus `t`.
    struct Coeffs {
        c: [[__m128; 4]; 3],
    }

    impl Coeffs {
        #[target_feature(enable = "sse")]
        fn new(r: &Rows) -> Self {
            const ROWS: [[usize; 4]; 3] = [[0, 1, 2, 0], [1, 2, 0, 1], [2, 0, 1, 2]];
            let lane = |v: usize, j: usize| {
                let [a, b, c, d] = ROWS[v].map(|row| r[row][j]);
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
            // x, y, z broadcasts in each output vector's lane pattern.
            let xa = _mm_shuffle_ps::<{ sh(0, 0, 0, 3) }>(a, a);
            let t = _mm_shuffle_ps::<{ sh(1, 1, 0, 0) }>(a, b);
            let ya = _mm_shuffle_ps::<{ sh(0, 0, 0, 2) }>(t, t);
            let t = _mm_shuffle_ps::<{ sh(2, 2, 1, 1) }>(a, b);
            let za = _mm_shuffle_ps::<{ sh(0, 0, 0, 2) }>(t, t);
            let xb = _mm_shuffle_ps::<{ sh(3, 3, 2, 2) }>(a, b);
            let yb = _mm_shuffle_ps::<{ sh(0, 0, 3, 3) }>(b, b);
            let zb = _mm_shuffle_ps::<{ sh(1, 1, 0, 0) }>(b, c);
            let t = _mm_shuffle_ps::<{ sh(2, 2, 1, 1) }>(b, c);
            let xc = _mm_shuffle_ps::<{ sh(0, 2, 2, 2) }>(t, t);
            let t = _mm_shuffle_ps::<{ sh(3, 3, 2, 2) }>(b, c);
            let yc = _mm_shuffle_ps::<{ sh(0, 2, 2, 2) }>(t, t);
            let zc = _mm_shuffle_ps::<{ sh(0, 3, 3, 3) }>(c, c);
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
        let n = input.len().min(out.len());
        let k = Coeffs::new(&r);
        // Streaming stores need 16-byte alignment: ordinary stores until the
        // output is aligned (12-byte points reach every residue of 4 within
        // four points).
        let mut start = 0;
        if stream {
            while start < n && !(out[start..].as_ptr() as usize).is_multiple_of(16) {
                out[start] = one(&r, input[start]);
                start += 1;
            }
        }
        let body = (n - start) / 4 * 4;
        let src = &input[start..start + body];
        let dst = &mut out[start..start + body];
        for (p, o) in src.chunks_exact(4).zip(dst.chunks_exact_mut(4)) {
            let s = bytemuck::cast_slice::<[f32; 3], f32>(p).as_ptr();
            let d = bytemuck::cast_slice_mut::<[f32; 3], f32>(o).as_mut_ptr();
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
                // SAFETY: `o` is 12 writable f32s at `d`; the head loop
                // aligned `out[start..]` to 16 bytes and each chunk advances
                // 48 bytes, so `d`, `d + 4`, `d + 8` are 16-byte aligned and
                // the three stores cover exactly `o`.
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
        }
        if stream {
            // The fence orders this thread's streaming stores before its later
            // stores (and before the rayon join that hands the output over).
            _mm_sfence();
        }
        for j in start + body..n {
            out[j] = one(&r, input[j]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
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
            for len in [0usize, 1, 3, 4, 5, 8, 17, 99] {
                let src = &input[start..start + len];
                let mut want = vec![[0.0f32; 3]; len];
                apply_portable(r, src, &mut want);
                for stream in [false, true] {
                    let mut got = vec![[0.0f32; 3]; len + 4];
                    apply(r, src, &mut got[start..start + len], stream);
                    // Same operations in the same order: bit-identical.
                    assert_eq!(
                        &got[start..start + len],
                        &want[..],
                        "start {start}, len {len}, stream {stream}"
                    );
                }
            }
        }
    }
}
