//! The CPU path: the fallback when there is no GPU and the fast reference
//! every GPU result is checked against. All cores through rayon; the matrix
//! is copied into each task by value so the compiler keeps it in registers.
//!
//! * [`simd_f32`]: packed f32 points (12 bytes) in vector registers.
//! * [`simd_f64`]: packed f64 points (24 bytes), computed in f64 throughout.
//!
//! Both stream their stores past the cache for outputs of at least
//! [`STREAM_BYTES`] and share one head/body/tail driver (`drive`).

pub(crate) mod simd_f32;
pub(crate) mod simd_f64;

use crate::affine::{affine_rows, round_rows, AffineRows, Rows32, IDENTITY};
use crate::checks::{check_groups, check_len, ensemble_len};
use crate::GpuError;
use rayon::prelude::*;
use rotcore::RigidTransform;

/// Outputs at least this large (bytes) bypass the cache with streaming
/// stores: they would evict the input and be written back anyway.
pub const STREAM_BYTES: usize = 8 << 20;

/// The loop shared by the vector kernels: a scalar head (only when
/// streaming: until the output is `align`-byte aligned; 12- and 24-byte
/// points reach every residue of the element size within `align / 4`
/// points), whole blocks of `B` points through `step`, then a scalar tail.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn drive<T: Copy, const B: usize>(
    one: impl Fn([T; 3]) -> [T; 3],
    input: &[[T; 3]],
    out: &mut [[T; 3]],
    stream: bool,
    align: usize,
    mut step: impl FnMut(&[[T; 3]; B], &mut [[T; 3]; B]),
) {
    let n = input.len().min(out.len());
    let mut start = 0;
    if stream {
        while start < n && !(out[start..].as_ptr() as usize).is_multiple_of(align) {
            out[start] = one(input[start]);
            start += 1;
        }
    }
    let (src, src_tail) = input[start..n].as_chunks::<B>();
    let (dst, dst_tail) = out[start..n].as_chunks_mut::<B>();
    for (p, o) in src.iter().zip(dst) {
        step(p, o);
    }
    for (o, p) in dst_tail.iter_mut().zip(src_tail) {
        *o = one(*p);
    }
}

/// [`drive`] in place: whole blocks of `B` points through `step` (which
/// reads a block whole before writing it), then a scalar tail.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn drive_in_place<T: Copy, const B: usize>(
    one: impl Fn([T; 3]) -> [T; 3],
    points: &mut [[T; 3]],
    mut step: impl FnMut(&mut [[T; 3]; B]),
) {
    let (blocks, tail) = points.as_chunks_mut::<B>();
    for b in blocks {
        step(b);
    }
    for p in tail {
        *p = one(*p);
    }
}

/// Points per rayon task: large enough to amortise scheduling, small enough
/// to balance two to many cores.
const TASK_POINTS: usize = 1 << 14;

/// `output[i] = R input[i] + t` over a task's slice (the rows are a copy,
/// held in registers).
fn apply_rows(r: Rows32, input: &[[f32; 3]], out: &mut [[f32; 3]], stream: bool) {
    simd_f32::apply(r, input, out, stream);
}

/// `output[i] = R input[i] + t` on all cores (f32, matrix formed once in f64).
pub(crate) fn transform(
    input: &[[f32; 3]],
    rows: &AffineRows,
    output: &mut [[f32; 3]],
) -> Result<(), GpuError> {
    check_len("output", input.len(), output.len())?;
    let m = round_rows(rows);
    let stream = output.len() * 12 >= STREAM_BYTES;
    output
        .par_chunks_mut(TASK_POINTS)
        .zip(input.par_chunks(TASK_POINTS))
        .for_each(move |(o, i)| apply_rows(m, i, o, stream));
    Ok(())
}

/// `points[i] = R points[i] + t` in place (each block of the vector kernel
/// read whole, then written back: no copy aside).
pub(crate) fn transform_in_place(points: &mut [[f32; 3]], rows: &AffineRows) {
    let m = round_rows(rows);
    points
        .par_chunks_mut(TASK_POINTS)
        .for_each(move |task| simd_f32::apply_in_place(m, task));
}

/// Ensemble: block m of `output` is `ops[m]` applied to every input point.
pub(crate) fn transform_ensemble(
    input: &[[f32; 3]],
    ops: &[AffineRows],
    output: &mut [[f32; 3]],
) -> Result<(), GpuError> {
    check_len(
        "ensemble output",
        ensemble_len(input.len(), ops.len())?,
        output.len(),
    )?;
    if input.is_empty() {
        return Ok(());
    }
    for (block, t) in output.chunks_mut(input.len()).zip(ops) {
        transform(input, t, block)?;
    }
    Ok(())
}

/// Grouped: point i moves by `transforms[groups[i]]`.
pub(crate) fn transform_grouped(
    input: &[[f32; 3]],
    groups: &[u32],
    transforms: &[RigidTransform<f64>],
    output: &mut [[f32; 3]],
) -> Result<(), GpuError> {
    check_len("groups", input.len(), groups.len())?;
    check_len("output", input.len(), output.len())?;
    check_groups(groups, transforms.len())?;
    let mats: Vec<Rows32> = transforms
        .iter()
        .map(|t| round_rows(&affine_rows(t)))
        .collect();
    output
        .par_chunks_mut(TASK_POINTS)
        .zip(input.par_chunks(TASK_POINTS))
        .zip(groups.par_chunks(TASK_POINTS))
        .for_each(|((o, i), g)| {
            // Runs of one group (chains are contiguous) go through the
            // vector kernel together.
            let mut s = 0;
            while s < g.len() {
                let k = g[s];
                let e = s + g[s..].iter().position(|x| *x != k).unwrap_or(g.len() - s);
                apply_rows(mats[k as usize], &i[s..e], &mut o[s..e], false);
                s = e;
            }
        });
    Ok(())
}

/// `output[i] = R input[i] + t` in f64 on all cores: the matrix formed once
/// in f64, each component `((R_i0 x + R_i1 y) + R_i2 z) + t_i` with
/// correctly rounded f64 products and sums (the same on every instruction
/// set, `simd_f64`), so the error is at most `3 ε64 (|t_i| + Σ_j |R_ij||p_j|)`
/// beyond the rounding of R itself. The identity transform copies the
/// input, bit for bit (signed zeros and all).
pub(crate) fn transform_f64(
    input: &[[f64; 3]],
    rows: &AffineRows,
    output: &mut [[f64; 3]],
) -> Result<(), GpuError> {
    check_len("output", input.len(), output.len())?;
    let rows = *rows;
    if rows == IDENTITY {
        output
            .par_chunks_mut(TASK_POINTS)
            .zip(input.par_chunks(TASK_POINTS))
            .for_each(|(o, i)| o.copy_from_slice(i));
        return Ok(());
    }
    let stream = output.len() * 24 >= STREAM_BYTES;
    output
        .par_chunks_mut(TASK_POINTS)
        .zip(input.par_chunks(TASK_POINTS))
        .for_each(move |(o, i)| simd_f64::apply(&rows, i, o, stream));
    Ok(())
}

/// f64 coordinates rotated in f32 about an f64 origin: `p = c + o`, the f32
/// offsets `o` are rotated by `rotate32` (R only, no translation) and
/// `R c + t` is added back in f64. The error is that of f32 on the offsets
/// (≈ 4 ε32 Σ|R_ij||o_j| plus the rounding of o to f32, ε32/2 |o|), not on
/// the absolute coordinates.
///
pub(crate) fn transform_f64_centred(
    input: &[[f64; 3]],
    transform: &RigidTransform<f64>,
    output: &mut [[f64; 3]],
    rotate32: impl FnOnce(&[[f32; 3]], &mut [[f32; 3]]) -> Result<(), GpuError>,
) -> Result<(), GpuError> {
    check_len("output", input.len(), output.len())?;
    if input.is_empty() {
        return Ok(());
    }
    let c = centroid(input);
    #[allow(clippy::cast_possible_truncation)]
    let offsets: Vec<[f32; 3]> = input
        .par_iter()
        .map(|p| {
            [
                (p[0] - c[0]) as f32,
                (p[1] - c[1]) as f32,
                (p[2] - c[2]) as f32,
            ]
        })
        .collect();
    let mut rotated = crate::checks::try_alloc_points(input.len())?;
    rotate32(&offsets, &mut rotated)?;
    let origin = transform
        .transform_point(rotcore::Vec3::from_array(c))
        .to_array();
    output
        .par_iter_mut()
        .zip(rotated.par_iter())
        .for_each(|(o, r)| {
            *o = [
                f64::from(r[0]) + origin[0],
                f64::from(r[1]) + origin[1],
                f64::from(r[2]) + origin[2],
            ];
        });
    Ok(())
}

/// Mean of the points (pairwise through rayon's reduction).
fn centroid(input: &[[f64; 3]]) -> [f64; 3] {
    let s = input
        .par_iter()
        .fold(|| [0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]])
        .reduce(|| [0.0; 3], |a, b| [a[0] + b[0], a[1] + b[1], a[2] + b[2]]);
    #[allow(clippy::cast_precision_loss)]
    let n = input.len() as f64;
    [s[0] / n, s[1] / n, s[2] / n]
}
