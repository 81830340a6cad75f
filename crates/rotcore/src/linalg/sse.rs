//! The f32 Hamilton product in SSE registers, on x86-64 (where SSE is part
//! of the baseline every CPU has).
//!
//! The portable [`crate::Real::quaternion_product`] is the same arithmetic
//! lane by lane, but the compiler folds its ±1 sign lanes into add/subtract
//! pairs and blends (36 instructions a product against glam's 33, and about
//! 1.2× glam's time). Written with the intrinsics, it is four broadcasts of
//! `a`, three shuffles of `b`, and multiplies by the sign vectors, as glam
//! does. The rounding is the portable formula's, operation for operation
//! (a multiply by ±1 is exact), so both give bit-identical results; the
//! test below checks that.
//!
//! The one module with `unsafe` outside the `bytemuck` feature: the call
//! into a function compiled with `target_feature(enable = "sse")`, and its
//! unaligned loads and store of four f32s.
#![allow(unsafe_code)]

use core::arch::x86_64::{
    _mm_add_ps, _mm_loadu_ps, _mm_mul_ps, _mm_set_ps, _mm_shuffle_ps, _mm_storeu_ps,
};

/// `a · b` for quaternions stored `[x, y, z, w]` (scalar last).
#[inline]
pub(crate) fn quaternion_product(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
    // SAFETY: SSE is part of the x86-64 baseline (this module is compiled
    // only for x86-64 with `target_feature = "sse"`), so the CPU running
    // this code has the feature `product` is compiled with.
    unsafe { product(a, b) }
}

#[inline]
#[target_feature(enable = "sse")]
fn product(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
    // `_MM_SHUFFLE`-style immediates: lane L of the result is lane
    // `(imm >> 2L) & 3` of the source.
    // SAFETY: `a` and `b` are four f32s each; the loads are unaligned.
    let (av, bv) = unsafe { (_mm_loadu_ps(a.as_ptr()), _mm_loadu_ps(b.as_ptr())) };
    let (ax, ay) = (
        _mm_shuffle_ps::<0x00>(av, av),
        _mm_shuffle_ps::<0x55>(av, av),
    );
    let (az, aw) = (
        _mm_shuffle_ps::<0xAA>(av, av),
        _mm_shuffle_ps::<0xFF>(av, av),
    );
    // b1 = [bw, bz, by, bx], b2 = [bz, bw, bx, by], b3 = [by, bx, bw, bz]
    // with the Hamilton signs s1, s2, s3 (`_mm_set_ps` lists lanes 3..0).
    let b1 = _mm_shuffle_ps::<0x1B>(bv, bv);
    let b2 = _mm_shuffle_ps::<0x4E>(bv, bv);
    let b3 = _mm_shuffle_ps::<0xB1>(bv, bv);
    let s1 = _mm_set_ps(-1.0, 1.0, -1.0, 1.0);
    let s2 = _mm_set_ps(-1.0, -1.0, 1.0, 1.0);
    let s3 = _mm_set_ps(-1.0, 1.0, 1.0, -1.0);
    let r = _mm_add_ps(
        _mm_add_ps(_mm_mul_ps(aw, bv), _mm_mul_ps(_mm_mul_ps(ax, b1), s1)),
        _mm_add_ps(
            _mm_mul_ps(_mm_mul_ps(ay, b2), s2),
            _mm_mul_ps(_mm_mul_ps(az, b3), s3),
        ),
    );
    let mut out = [0.0f32; 4];
    // SAFETY: `out` is four writable f32s; the store is unaligned.
    unsafe { _mm_storeu_ps(out.as_mut_ptr(), r) };
    out
}

#[cfg(test)]
mod tests {
    /// The portable formula of `Real::quaternion_product`, written out
    /// independently, term by term in the same order.
    fn reference(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
        let [ax, ay, az, aw] = a;
        let [bx, by, bz, bw] = b;
        [
            (aw * bx + ax * bw) + (ay * bz - az * by),
            (aw * by - ax * bz) + (ay * bw + az * bx),
            (aw * bz + ax * by) + (-(ay * bx) + az * bw),
            (aw * bw - ax * bx) + (-(ay * by) - az * bz),
        ]
    }

    #[test]
    fn sse_product_is_bit_identical_to_the_portable_formula() {
        let mut s = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            // Mantissas of every size, signs and exponents in ±2^±20.
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            let e = ((s & 0x3F) as i32) - 20;
            ((u * 2.0 - 1.0) * pow2(e)) as f32
        };
        for _ in 0..100_000 {
            let a = [next(), next(), next(), next()];
            let b = [next(), next(), next(), next()];
            let got = super::quaternion_product(a, b);
            let want = reference(a, b);
            for i in 0..4 {
                assert_eq!(
                    got[i].to_bits(),
                    want[i].to_bits(),
                    "lane {i}: {a:?} · {b:?}"
                );
            }
            let portable = crate::linalg::real::portable_quaternion_product(a, b);
            assert_eq!(got.map(f32::to_bits), portable.map(f32::to_bits));
        }
    }

    fn pow2(e: i32) -> f64 {
        f64::from_bits(((1023 + i64::from(e)) as u64) << 52)
    }
}
