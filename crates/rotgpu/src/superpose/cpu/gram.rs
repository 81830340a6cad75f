//! The f32 matrix product X·Xᵀ of the RMSD matrix on AVX2 + FMA: the
//! frames centred straight into panels of [`NR`] columns of Xᵀ, then 4 × 16 tiles of the
//! product in eight vector accumulators, each element summed in f32 over
//! [`GRAM_BLOCK`] atoms in order (one fused rounding an atom) and the
//! block added into the tile's f64 sums in registers' reach — the rounding
//! model of `band_products` (matrixmultiply's GEMM a block, the blocks
//! added in f64, which stays the portable path), without a GEMM call, its
//! packing and an f64 pass over the whole band every block.

use super::{Weights, GRAM_BLOCK};
use core::ops::Range;
use rayon::prelude::*;

/// Columns of X·Xᵀ a tile and a panel (two vectors of eight f32).
const NR: usize = 16;
/// Rows of X·Xᵀ a tile (one broadcast each); divides [`NR`], so a tile's
/// rows starting at a multiple of `MR` lie in one panel.
const MR: usize = 4;
/// Atoms a pass over one column panel (its 8 KiB stay in L1 while every
/// row group of the band reads them); a multiple of [`GRAM_BLOCK`], so the
/// blocks start at multiples of it as in `band_products`.
const KC: usize = 8 * GRAM_BLOCK;

/// Xᵀ (`atoms` rows of w = 3F values) in panels of [`NR`] columns: panel
/// p holds, atom after atom, columns NR·p..NR·p + NR (zeros past w).
pub(super) struct Panels {
    v: Vec<f32>,
    atoms: usize,
    w: usize,
}

impl Panels {
    /// The F frames (checked, `atoms` points each) centred by the one
    /// centring on their (weighted) centroids, √w folded in, straight into
    /// the panels (a panel a task: the frames whose columns it holds), with
    /// each frame's G = Σ w|x̃|² in f64 from the stored values, as `stack`;
    /// `None` without AVX2 and FMA.
    pub(super) fn stack(
        frames: &[[f32; 3]],
        atoms: usize,
        w: &Weights,
    ) -> Option<(Self, Vec<f64>)> {
        if !super::avx2_fma() || atoms == 0 {
            return None;
        }
        let f = frames.len() / atoms;
        let centroids = super::centroids(frames, atoms, w);
        let wc = 3 * f;
        let mut v = vec![0.0f32; wc.div_ceil(NR) * atoms * NR];
        let sqrt = w.sqrt.as_deref();
        let inner: Vec<Vec<(usize, f64)>> = v
            .par_chunks_mut(atoms * NR)
            .enumerate()
            .map(|(p, panel)| {
                let cols = p * NR..(p * NR + NR).min(wc);
                (cols.start / 3..cols.end.div_ceil(3))
                    .map(|k| {
                        let frame = &frames[k * atoms..(k + 1) * atoms];
                        // SAFETY: AVX2 found above; `cols` is panel p's,
                        // holding one to three of frame k's columns.
                        let g = unsafe {
                            centre_frame(frame, sqrt, &centroids[k], 3 * k, &cols, panel)
                        };
                        (k, g)
                    })
                    .filter(|&(k, _)| 3 * k >= cols.start)
                    .collect()
            })
            .collect();
        let mut g = vec![0.0; f];
        for (k, x) in inner.into_iter().flatten() {
            g[k] = x;
        }
        Some((Self { v, atoms, w: wc }, g))
    }

    /// The values of column `c` of Xᵀ from atom `k0` on, `NR` apart.
    fn column(&self, c: usize, k0: usize) -> &[f32] {
        &self.v[((c / NR) * self.atoms + k0) * NR + c % NR..]
    }

    /// The products of columns `rows` of Xᵀ with columns `rows.start..w`,
    /// row-major f64 as `band_products` (`rows.start` a multiple of
    /// [`MR`]).
    pub(super) fn band(&self, rows: Range<usize>) -> Vec<f64> {
        debug_assert_eq!(rows.start % MR, 0);
        let (h, cols) = (rows.len(), self.w - rows.start);
        let p0 = rows.start / NR;
        let panels = self.w.div_ceil(NR) - p0;
        let groups = h.div_ceil(MR);
        let mut tiles = vec![[0.0f64; MR * NR]; groups * panels];
        for k0 in (0..self.atoms).step_by(KC) {
            let len = KC.min(self.atoms - k0);
            for p in 0..panels {
                let b = &self.column((p0 + p) * NR, k0)[..NR * len];
                for g in 0..groups {
                    let a = &self.column(rows.start + g * MR, k0)[..NR * (len - 1) + MR];
                    // SAFETY: `new` found AVX2 and FMA; `a` and `b` hold
                    // the values `tile` reads for `len` atoms.
                    unsafe { tile(a, b, len, &mut tiles[g * panels + p]) };
                }
            }
        }
        // Row-major, a tile row (16 columns) a copy.
        let skip = rows.start - p0 * NR;
        let mut out = vec![0.0; h * cols];
        for (t, tile) in tiles.iter().enumerate() {
            let (g, c0) = (t / panels, (t % panels) * NR);
            let (lo, hi) = (c0.max(skip), (c0 + NR).min(skip + cols));
            for i in 0..MR.min(h - g * MR) {
                let r = g * MR + i;
                out[r * cols + lo - skip..r * cols + hi - skip]
                    .copy_from_slice(&tile[i * NR + lo - c0..i * NR + hi - c0]);
            }
        }
        out
    }
}

/// Frame `frame`'s columns `col..col + 3` of Xᵀ that lie in `cols` (the
/// panel's) centred on `c` by the one centring (√w `sqrt` folded in) into
/// `panel`, and the frame's G = Σ w|x̃|² in f64 from the stored values
/// (axis sums in atom order, as `stack`): a point a step in f64 lanes,
/// (p − c)·√w rounded once to f32 as `centred`. A frame wholly in the panel
/// with a column to spare is stored four lanes at once (the fourth a zero,
/// into the next frame's column, written after, or the padding); a frame
/// split between panels lane by lane.
///
/// # Safety
/// The CPU has AVX2; `cols` is a panel's (`cols.start` ≤ `col` + 2,
/// `col` < `cols.end` ≤ `cols.start` + NR), `panel.len() ≥ NR frame.len()`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn centre_frame(
    frame: &[[f32; 3]],
    sqrt: Option<&[f64]>,
    c: &[f64; 3],
    col: usize,
    cols: &Range<usize>,
    panel: &mut [f32],
) -> f64 {
    use core::arch::x86_64::{
        _mm256_add_pd, _mm256_cvtpd_ps, _mm256_cvtps_pd, _mm256_mul_pd, _mm256_set1_pd,
        _mm256_setr_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm_maskload_ps,
        _mm_setr_epi32, _mm_storeu_ps,
    };
    debug_assert!(col + 3 > cols.start && col < cols.end && cols.end <= cols.start + NR);
    debug_assert!(panel.len() >= NR * frame.len());
    let lanes = cols.start.saturating_sub(col)..(cols.end - col).min(3);
    let wide = col >= cols.start && col + 3 < cols.start + NR;
    let mask = _mm_setr_epi32(-1, -1, -1, 0);
    let centre = _mm256_setr_pd(c[0], c[1], c[2], 0.0);
    let mut sum = _mm256_setzero_pd();
    for (a, q) in frame.iter().enumerate() {
        // SAFETY: the masked load reads the point's three values only.
        let p = _mm256_cvtps_pd(unsafe { _mm_maskload_ps(q.as_ptr(), mask) });
        let mut d = _mm256_sub_pd(p, centre);
        if let Some(sq) = sqrt {
            d = _mm256_mul_pd(_mm256_set1_pd(sq[a]), d);
        }
        let x = _mm256_cvtpd_ps(d);
        let row = &mut panel[a * NR..(a + 1) * NR];
        if wide {
            // SAFETY: col − start + 4 ≤ NR: the four lanes lie in `row`.
            unsafe { _mm_storeu_ps(row.as_mut_ptr().add(col - cols.start), x) };
        } else {
            let mut t = [0.0f32; 4];
            // SAFETY: four f32s.
            unsafe { _mm_storeu_ps(t.as_mut_ptr(), x) };
            for axis in lanes.clone() {
                row[col + axis - cols.start] = t[axis];
            }
        }
        let x = _mm256_cvtps_pd(x);
        sum = _mm256_add_pd(sum, _mm256_mul_pd(x, x));
    }
    let mut s = [0.0f64; 4];
    // SAFETY: four f64s.
    unsafe { _mm256_storeu_pd(s.as_mut_ptr(), sum) };
    (s[0] + s[1]) + s[2]
}

/// No vector kernel off x86-64 ([`Panels::stack`] returns `None` there).
#[cfg(not(target_arch = "x86_64"))]
unsafe fn centre_frame(
    _: &[[f32; 3]],
    _: Option<&[f64]>,
    _: &[f64; 3],
    _: usize,
    _: &Range<usize>,
    _: &mut [f32],
) -> f64 {
    unreachable!("Panels::stack needs AVX2 and FMA")
}

/// `c` (MR × NR, row-major f64) += Σ over `len` atoms of a[..MR] b[..NR]ᵀ
/// (atom s: `a[NR s..]`, `b[NR s..]`), each element summed in f32 over
/// [`GRAM_BLOCK`] atoms in order, then added in f64.
///
/// # Safety
/// The CPU has AVX2 and FMA; `a.len() ≥ NR (len − 1) + MR`,
/// `b.len() ≥ NR len`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn tile(a: &[f32], b: &[f32], len: usize, c: &mut [f64; MR * NR]) {
    use core::arch::x86_64::{
        _mm256_broadcast_ss, _mm256_fmadd_ps, _mm256_loadu_ps, _mm256_setzero_ps,
    };
    debug_assert!(len > 0 && a.len() >= NR * (len - 1) + MR && b.len() >= NR * len);
    let (pa, pb) = (a.as_ptr(), b.as_ptr());
    let mut k = 0;
    while k < len {
        let end = (k + GRAM_BLOCK).min(len);
        let mut acc = [_mm256_setzero_ps(); 2 * MR];
        for s in k..end {
            // SAFETY: s < len, so NR s + 16 ≤ b.len() and NR s + MR ≤ a.len().
            let (b0, b1) = unsafe {
                (
                    _mm256_loadu_ps(pb.add(NR * s)),
                    _mm256_loadu_ps(pb.add(NR * s + 8)),
                )
            };
            for i in 0..MR {
                // SAFETY: as above.
                let x = unsafe { _mm256_broadcast_ss(&*pa.add(NR * s + i)) };
                acc[2 * i] = _mm256_fmadd_ps(x, b0, acc[2 * i]);
                acc[2 * i + 1] = _mm256_fmadd_ps(x, b1, acc[2 * i + 1]);
            }
        }
        for (l, v) in c.as_chunks_mut::<8>().0.iter_mut().zip(&acc) {
            super::avx2::add_lanes(l, *v);
        }
        k = end;
    }
}

/// No vector kernel off x86-64 ([`Panels::stack`] returns `None` there).
#[cfg(not(target_arch = "x86_64"))]
unsafe fn tile(_: &[f32], _: &[f32], _: usize, _: &mut [f64; MR * NR]) {
    unreachable!("Panels::stack needs AVX2 and FMA")
}

#[cfg(test)]
mod tests {
    use super::super::band_products;
    use super::*;

    #[test]
    fn tiles_give_the_blocked_gemms_sums() {
        // 7 frames (21 columns of Xᵀ: a partial last panel) far from the
        // origin, weighted or not, over atom counts around the block and
        // pass sizes: the panels hold the values `stack` centres, and every
        // band, from every row start a multiple of MR, equals
        // matrixmultiply's blocked GEMM over `stack`'s Xᵀ (the same f32 sums
        // of 16 atoms in order, added in f64) to the last bits, and the f64
        // product of the stored values within the rounding model (16 ε32
        // Σ|x||y| an element).
        let mut rng = testkit::SplitMix64(0x2545_f491_4f6c_dd1d);
        #[allow(clippy::cast_possible_truncation)]
        let mut next = move || rng.next_f64() as f32;
        for (atoms, weighted) in [
            (1, false),
            (15, true),
            (16, false),
            (17, false),
            (127, true),
            (128, false),
            (129, false),
            (300, true),
        ] {
            let frames: Vec<[f32; 3]> = (0..7 * atoms)
                .map(|_| [0; 3].map(|_| (next() - 0.5) * 40.0 + 500.0))
                .collect();
            let weights: Vec<f32> = (0..atoms).map(|_| next() + 0.1).collect();
            let w = Weights::new(atoms, weighted.then_some(&weights[..])).unwrap();
            let Some((panels, g)) = Panels::stack(&frames, atoms, &w) else {
                return; // no AVX2 + FMA: matrixmultiply is the only path
            };
            let (xt, want_g) = super::super::stack(&frames, atoms, &w);
            let xt = xt.as_flattened();
            for (a, b) in g.iter().zip(&want_g) {
                assert!((a - b).abs() <= 1e-12 * b, "atoms {atoms}: G {a} vs {b}");
            }
            let w = 21;
            for start in (0..w).step_by(MR) {
                for end in [start + 1, (start + 6).min(w), w] {
                    let (got, want) = (
                        panels.band(start..end),
                        band_products(xt, atoms, start..end),
                    );
                    assert_eq!(got.len(), want.len());
                    let cols = w - start;
                    for (e, (g, m)) in got.iter().zip(&want).enumerate() {
                        let (r, c) = (start + e / cols, start + e % cols);
                        let (exact, size) = (0..atoms).fold((0.0, 0.0), |(s, a), k| {
                            let p = f64::from(xt[k * w + r]) * f64::from(xt[k * w + c]);
                            (s + p, a + p.abs())
                        });
                        let bound = 16.0 * f64::from(f32::EPSILON) * size;
                        assert!(
                            g.to_bits() == m.to_bits(),
                            "atoms {atoms} ({r}, {c}): {g} vs {m}"
                        );
                        assert!((g - exact).abs() <= bound, "atoms {atoms} ({r}, {c})");
                    }
                }
            }
        }
    }
}
