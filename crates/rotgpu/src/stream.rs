//! The CPU kernel: `out = R p + t` over packed xyz, four points at a time,
//! with non-temporal (streaming) stores for outputs larger than the cache.
//!
//! This is the only module with `unsafe` code: SSE loads/stores on x86-64,
//! each with its safety argument. Other targets use the portable loop.
#![allow(unsafe_code)]

/// Outputs at least this large (bytes) bypass the cache with streaming
/// stores: they would evict the input and be written back anyway.
pub const STREAM_BYTES: usize = 8 << 20;

/// A 3×4 affine matrix (rows, translation last) in f32.
pub type Rows = [[f32; 4]; 3];

/// Moves four points held as x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
#[inline(always)]
fn quad(r: &Rows, p: &[f32; 12]) -> [f32; 12] {
    let mut o = [0.0f32; 12];
    for k in 0..4 {
        let (x, y, z) = (p[3 * k], p[3 * k + 1], p[3 * k + 2]);
        for i in 0..3 {
            o[3 * k + i] = r[i][0] * x + r[i][1] * y + r[i][2] * z + r[i][3];
        }
    }
    o
}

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
pub fn apply_cached(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]]) {
    let (ic, it) = input.as_chunks::<4>();
    let (oc, ot) = out.as_chunks_mut::<4>();
    for (o, p) in oc.iter_mut().zip(ic) {
        let flat: &[f32; 12] = bytemuck::cast_ref(p);
        *bytemuck::cast_mut::<[[f32; 3]; 4], [f32; 12]>(o) = quad(&r, flat);
    }
    for (o, p) in ot.iter_mut().zip(it) {
        *o = one(&r, *p);
    }
}

/// `out = R p + t`, streaming stores where the platform has them.
pub fn apply(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]], stream: bool) {
    #[cfg(target_arch = "x86_64")]
    if stream {
        apply_streaming(r, input, out);
        return;
    }
    let _ = stream;
    apply_cached(r, input, out);
}

#[cfg(target_arch = "x86_64")]
fn apply_streaming(r: Rows, input: &[[f32; 3]], out: &mut [[f32; 3]]) {
    use core::arch::x86_64::{_mm_loadu_ps, _mm_sfence, _mm_stream_ps};
    let n = input.len().min(out.len());
    // Head: ordinary stores until the output is 16-byte aligned (12-byte
    // points reach every 4-byte residue within four points).
    let mut k = 0;
    while k < n && !(out[k..].as_ptr() as usize).is_multiple_of(16) {
        out[k] = one(&r, input[k]);
        k += 1;
    }
    let body = (n - k) / 4 * 4;
    let (src, dst) = (&input[k..k + body], &mut out[k..k + body]);
    for (p, o) in src.chunks_exact(4).zip(dst.chunks_exact_mut(4)) {
        let flat: &[f32; 12] = bytemuck::cast_slice(p).try_into().expect("four points");
        let res = quad(&r, flat);
        let dst = bytemuck::cast_slice_mut::<[f32; 3], f32>(o).as_mut_ptr();
        // SAFETY: SSE is part of x86-64. `res` is 12 readable f32s, so the
        // three unaligned loads at offsets 0, 4, 8 stay inside it. `dst`
        // points at 12 writable f32s of `o` (four points), 16-byte aligned
        // because the head loop aligned `out[k..]` and every chunk advances
        // by 48 bytes; the three 16-byte stores cover exactly those 48 bytes.
        unsafe {
            let s = res.as_ptr();
            _mm_stream_ps(dst, _mm_loadu_ps(s));
            _mm_stream_ps(dst.add(4), _mm_loadu_ps(s.add(4)));
            _mm_stream_ps(dst.add(8), _mm_loadu_ps(s.add(8)));
        }
    }
    // SAFETY: SSE is part of x86-64; the fence orders the streaming stores
    // before any later load or store of this thread (and before the rayon
    // join that publishes them).
    unsafe { _mm_sfence() };
    for j in k + body..n {
        out[j] = one(&r, input[j]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streaming_and_cached_paths_agree_at_every_alignment() {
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
            for len in [0usize, 1, 3, 4, 5, 17, 99] {
                let src = &input[start..start + len];
                let mut a = vec![[0.0f32; 3]; len + 4];
                let mut b = vec![[0.0f32; 3]; len + 4];
                apply(r, src, &mut a[start..start + len], true);
                apply_cached(r, src, &mut b[start..start + len]);
                assert_eq!(a, b, "start {start}, len {len}");
                for (o, p) in b[start..start + len].iter().zip(src) {
                    assert_eq!(*o, one(&r, *p));
                }
            }
        }
    }
}
