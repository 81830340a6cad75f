//! The f32 matrix product X·Xᵀ of the RMSD matrix on AVX2 + FMA: the
//! frames centred straight into 32-byte aligned panels of [`NR`] columns
//! of Xᵀ (eight frames a panel), then tiles of [`MR`] rows × up to three
//! vectors of eight columns in up to twelve vector accumulators, each
//! element summed in f32 over [`GRAM_BLOCK`] atoms in order (one fused
//! rounding an atom) and the block added into the tile's f64 sums in
//! registers' reach — the rounding model of `band_products`
//! (matrixmultiply's GEMM a block, the blocks added in f64, which stays
//! the portable path), without a GEMM call, its packing and an f64 pass
//! over the whole band every block. Only the vectors of columns some row
//! of a tile needs (the frames after its first row's) are formed.

use super::{Weights, GRAM_BLOCK};
use bytemuck::{Pod, Zeroable};
use core::ops::Range;
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::{
    __m256, _mm256_broadcast_ss, _mm256_fmadd_ps, _mm256_loadu_ps, _mm256_setzero_ps,
};

/// Columns of Xᵀ a panel: eight frames, three vectors of eight f32 an
/// atom (one to three of them a tile).
const NR: usize = 24;
/// Vectors of eight columns a panel.
const VECS: usize = NR / 8;
/// Rows of X·Xᵀ a tile (one broadcast each); divides [`NR`], so a tile's
/// rows starting at a multiple of `MR` lie in one panel.
const MR: usize = 3;
/// Atoms a pass over one column panel (its 12 KiB stay in L1 while every
/// row group of the band reads them); a multiple of [`GRAM_BLOCK`], so the
/// blocks start at multiples of it as in `band_products`.
const KC: usize = 8 * GRAM_BLOCK;

/// Frames a band of rows (a task of the matrix, bands t and T − 1 − t
/// paired) for `frames` frames: only the tiles a band needs are formed,
/// so a task's work is its share of the upper triangle, and the largest
/// of 16, 8 and 4 frames that still gives six tasks a thread spreads it
/// evenly over the cores (98 frames on two: 4, 13 tasks within 4 % of
/// each other's FMAs, against 4 tasks 13 % apart at 16), while many
/// frames keep bands of 16, each column panel's pass of [`KC`] atoms
/// read from L1 by 16 row groups (a band streams the panels after it
/// from L3).
pub(super) fn band_frames(frames: usize) -> usize {
    let tasks = 6 * rayon::current_num_threads();
    [16, 8, 4]
        .into_iter()
        .find(|&b| frames.div_ceil(b).div_ceil(2) >= tasks)
        .unwrap_or(4)
}

/// Eight f32 on a 32-byte boundary: an atom's panel row is three of them,
/// so no vector load crosses a cache line.
#[derive(Clone, Copy, Pod, Zeroable)]
#[repr(C, align(32))]
struct Lanes([f32; 8]);

/// One tile of the product: [`MR`] rows of [`VECS`] vectors of eight f64.
type Tile = [[f64; 8]; MR * VECS];

/// Xᵀ (`atoms` rows of w = 3F values) in panels of [`NR`] columns: panel
/// p holds, atom after atom, columns NR·p..NR·p + NR (zeros past w).
pub(super) struct Panels {
    v: Vec<Lanes>,
    atoms: usize,
    w: usize,
}

impl Panels {
    /// Whether the CPU has the panels' kernel (AVX2 and FMA).
    pub(super) fn available() -> bool {
        super::avx2_fma()
    }

    /// The F frames (`atoms` > 0 points each) centred by the one centring
    /// on their (weighted) centroids, √w folded in, straight into the
    /// panels (a panel a task: its eight frames' centroids, then the
    /// panel row by row, so the second read of the frames comes from L2),
    /// with each frame's G = Σ w|x̃|² in f64 from the stored values, as
    /// `stack`; `None` if a frame is not finite, which its centroid tells
    /// (`finite_frame`), so no pass of its own tests them.
    ///
    /// # Panics
    /// Without AVX2 and FMA ([`Panels::available`]).
    pub(super) fn stack(
        frames: &[[f32; 3]],
        atoms: usize,
        w: &Weights,
    ) -> Option<(Self, Vec<f64>)> {
        assert!(Self::available(), "Panels::stack needs AVX2 and FMA");
        assert!(atoms > 0, "Panels::stack needs atoms");
        let f = frames.len() / atoms;
        let wc = 3 * f;
        // Uninitialised: each panel's task writes every value of its
        // panel (a whole panel's eight frames fill its NR columns; the
        // last, partial panel is zeroed first), so no serial pass zeroes
        // the ~40 bytes an atom-frame before the tasks start.
        let len = wc.div_ceil(NR) * atoms * VECS;
        let mut v: Vec<Lanes> = Vec::with_capacity(len);
        let sqrt = w.sqrt.as_deref();
        let g = v.spare_capacity_mut()[..len]
            .par_chunks_mut(atoms * VECS)
            .enumerate()
            .flat_map_iter(|(p, panel)| {
                let frames_here = NR / 3 * p..(NR / 3 * (p + 1)).min(f);
                let panel = panel.as_mut_ptr().cast::<f32>();
                if frames_here.len() < NR / 3 {
                    // SAFETY: the panel is `atoms` rows of NR f32s.
                    unsafe { panel.write_bytes(0, atoms * NR) };
                }
                let here: Vec<&[[f32; 3]]> = frames_here
                    .map(|k| &frames[k * atoms..(k + 1) * atoms])
                    .collect();
                let centres: Vec<[f64; 3]> = here.iter().map(|fr| super::centroid(fr, w)).collect();
                let finite = here
                    .iter()
                    .zip(&centres)
                    .all(|(fr, c)| super::finite_frame(fr, c));
                // SAFETY: AVX2 found above; the panel holds `atoms` rows
                // of NR, up to eight frames of `atoms` points.
                let g = unsafe { centre_panel(&here, sqrt, &centres, panel) };
                g.into_iter()
                    .take(here.len())
                    .map(move |g| finite.then_some(g))
            })
            .collect::<Option<Vec<f64>>>();
        // A frame not finite: `v` is dropped empty (the collection may
        // have stopped before every panel was written).
        let g = g?;
        // SAFETY: every panel's values were written above (a `Some` from
        // the collection means every panel's task ran to its end).
        unsafe { v.set_len(len) };
        Some((Self { v, atoms, w: wc }, g))
    }

    /// The values of column `c` of Xᵀ from atom `k0` on, `NR` apart.
    fn column(&self, c: usize, k0: usize) -> &[f32] {
        let v: &[f32] = bytemuck::cast_slice(&self.v);
        &v[((c / NR) * self.atoms + k0) * NR + c % NR..]
    }

    /// The products of columns `rows` of Xᵀ with columns `rows.start..w`,
    /// row-major f64 as `band_products` (`rows.start` a multiple of
    /// [`MR`]), where a row's frame pairs with a later frame: row r's
    /// columns from 3 (⌊r/3⌋ + 1) on (the others are left zero or
    /// formed).
    pub(super) fn band(&self, rows: Range<usize>) -> Vec<f64> {
        debug_assert_eq!(rows.start % MR, 0);
        let (h, cols) = (rows.len(), self.w - rows.start);
        let (p0, groups) = (rows.start / NR, h.div_ceil(MR));
        let tiles = self.tiles(rows.start, groups, p0);
        // Row-major, a tile row (NR columns) a copy.
        let skip = rows.start - p0 * NR;
        let mut out = vec![0.0; h * cols];
        for (t, tile) in tiles.iter().enumerate() {
            let (g, c0) = (t % groups, (t / groups) * NR);
            let (lo, hi) = (c0.max(skip), (c0 + NR).min(skip + cols));
            let tile = tile.as_flattened();
            for i in 0..MR.min(h - g * MR) {
                let r = g * MR + i;
                out[r * cols + lo - skip..r * cols + hi - skip]
                    .copy_from_slice(&tile[i * NR + lo - c0..i * NR + hi - c0]);
            }
        }
        out
    }

    /// The tiles of `groups` groups of [`MR`] rows from row `r0` with
    /// panels `p0..`, panel-major: a pass of [`KC`] atoms over each panel
    /// in turn, every group that needs some of its vectors reading it, up
    /// to [`merged`] neighbours that need the same vectors of a panel in
    /// one call (the same b for more rows: no tile of fewer than nine
    /// accumulators where the rows allow).
    fn tiles(&self, r0: usize, groups: usize, p0: usize) -> Vec<Tile> {
        let panels = self.w.div_ceil(NR) - p0;
        let vecs = self.w.div_ceil(8);
        let mut tiles = vec![[[0.0f64; 8]; MR * VECS]; groups * panels];
        // The vectors of panel p the frames after group g's first row's
        // take: lo..hi, none if empty.
        let need = |g: usize, p: usize| {
            let v_p = (p0 + p) * VECS;
            let lo = (3 * ((r0 + g * MR) / 3 + 1) / 8).max(v_p);
            (lo, vecs.min(v_p + VECS))
        };
        for k0 in (0..self.atoms).step_by(KC) {
            let len = KC.min(self.atoms - k0);
            for p in 0..panels {
                let mut g = 0;
                while g < groups {
                    let (lo, hi) = need(g, p);
                    let r = r0 + g * MR;
                    let mut run = 1;
                    while g + run < groups
                        && run < merged(hi.saturating_sub(lo))
                        && need(g + run, p) == (lo, hi)
                        && (r % NR) + (run + 1) * MR <= NR
                    {
                        run += 1;
                    }
                    if lo < hi {
                        let c = &mut tiles[p * groups + g..][..run];
                        self.call(c, r, k0, len, lo, hi - lo, lo - (p0 + p) * VECS);
                    }
                    g += run;
                }
            }
        }
        tiles
    }

    /// [`tile`] for the `c.len()` groups of rows from `r` (in one panel)
    /// and the `n` vectors of columns from vector `lo` (`v0` in its
    /// panel), atoms `k0..k0 + len`.
    #[allow(clippy::too_many_arguments)]
    fn call(
        &self,
        c: &mut [Tile],
        r: usize,
        k0: usize,
        len: usize,
        lo: usize,
        n: usize,
        v0: usize,
    ) {
        let a = &self.column(r, k0)[..NR * (len - 1) + MR * c.len()];
        let b = &self.column(8 * lo, k0)[..NR * (len - 1) + 8 * n];
        // SAFETY: `stack` found AVX2 and FMA; `a` and `b` hold the values
        // `tile` reads for `len` atoms, v0 + n ≤ VECS, and `tiles` merges
        // at most `merged(n)` groups.
        unsafe {
            match (n, c.len()) {
                (1, 1) => tile::<3, 1>(a, b, len, c, v0),
                (1, 2) => tile::<6, 1>(a, b, len, c, v0),
                (1, _) => tile::<9, 1>(a, b, len, c, v0),
                (2, 1) => tile::<3, 2>(a, b, len, c, v0),
                (2, _) => tile::<6, 2>(a, b, len, c, v0),
                _ => tile::<3, 3>(a, b, len, c, v0),
            }
        }
    }
}

/// Groups of [`MR`] rows one call of [`tile`] forms with `n` vectors of
/// columns: nine to twelve accumulators (of sixteen registers, with the
/// n vectors of b and a broadcast; twelve rows of one vector spill).
fn merged(n: usize) -> usize {
    match n {
        0 | 1 => 3,
        2 => 2,
        _ => 1,
    }
}

/// The panel of up to eight frames (`frames`, their centroids `c`): row
/// a (atom a, NR columns at `panel + NR a`) holds frame k's point a at
/// columns 3k..3k + 3, centred on `c[k]` by the one centring (√w `sqrt`
/// folded in): (p − c)·√w in f64 lanes, rounded once to f32 as
/// `centred`; with each frame's G = Σ w|x̃|² in f64 from the stored
/// values. A whole panel is written a row at a time (eight frames' point
/// a, then a + 1), so each row is written once, in order; a partial one
/// (the last) a frame at a time. Columns of absent frames are written
/// with zeros only (the last frame's spare fourth lane is (0 − 0)·√w),
/// so the zeroed partial panel keeps zeros past the last frame.
///
/// # Safety
/// The CPU has AVX2; `frames.len() ≤ 8`, each frame as long as
/// `frames[0]`; `panel` points at `NR frames[0].len()` f32s to write
/// (initialised or not).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn centre_panel(
    frames: &[&[[f32; 3]]],
    sqrt: Option<&[f64]>,
    c: &[[f64; 3]],
    panel: *mut f32,
) -> [f64; NR / 3] {
    debug_assert!(frames.len() <= NR / 3 && c.len() == frames.len());
    let mut g = [0.0; NR / 3];
    if let (Ok(frames), Ok(c)) = (frames.try_into(), c.try_into()) {
        // SAFETY: as promised.
        g = unsafe { centre_rows::<{ NR / 3 }>(frames, sqrt, c, panel, 0) };
    } else {
        for (k, (frame, c)) in frames.iter().zip(c).enumerate() {
            // SAFETY: as promised; frame k's columns from 3k.
            g[k] = unsafe { centre_rows::<1>(&[frame], sqrt, &[*c], panel, 3 * k) }[0];
        }
    }
    g
}

/// [`centre_panel`] for `K` frames from column `col`: row after row, each
/// frame's four lanes at once (the fourth a zero into the next frame's
/// column, written after), the panel's last column's frame lane by lane.
///
/// # Safety
/// As [`centre_panel`]; `col + 3 K ≤ NR`.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn centre_rows<const K: usize>(
    frames: &[&[[f32; 3]]; K],
    sqrt: Option<&[f64]>,
    c: &[[f64; 3]; K],
    panel: *mut f32,
    col: usize,
) -> [f64; K] {
    use core::arch::x86_64::{
        _mm256_add_pd, _mm256_cvtpd_ps, _mm256_cvtps_pd, _mm256_mul_pd, _mm256_set1_pd,
        _mm256_setr_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm_maskload_ps,
        _mm_setr_epi32, _mm_storeu_ps,
    };
    debug_assert!(col + 3 * K <= NR);
    let atoms = frames[0].len();
    let mask = _mm_setr_epi32(-1, -1, -1, 0);
    let centres = c.map(|c| _mm256_setr_pd(c[0], c[1], c[2], 0.0));
    let mut sums = [_mm256_setzero_pd(); K];
    for a in 0..atoms {
        // SAFETY: row a of the panel, as promised.
        let row = unsafe { panel.add(a * NR + col) };
        // Atom a's √w, one broadcast for the row's K frames.
        let s = sqrt.map(|sq| _mm256_set1_pd(sq[a]));
        for k in 0..K {
            // SAFETY: the masked load reads the point's three values only.
            let p = _mm256_cvtps_pd(unsafe { _mm_maskload_ps(frames[k][a].as_ptr(), mask) });
            let mut d = _mm256_sub_pd(p, centres[k]);
            if let Some(s) = s {
                d = _mm256_mul_pd(s, d);
            }
            let x = _mm256_cvtpd_ps(d);
            // SAFETY: columns 3k..3k + 3 (+ 1 below the row's last) of the
            // row's NR from `col`.
            unsafe {
                if col + 3 * k + 4 <= NR {
                    _mm_storeu_ps(row.add(3 * k), x);
                } else {
                    let mut t = [0.0f32; 4];
                    _mm_storeu_ps(t.as_mut_ptr(), x);
                    row.add(3 * k).copy_from_nonoverlapping(t.as_ptr(), 3);
                }
            }
            let x = _mm256_cvtps_pd(x);
            sums[k] = _mm256_add_pd(sums[k], _mm256_mul_pd(x, x));
        }
    }
    sums.map(|sum| {
        let mut s = [0.0f64; 4];
        // SAFETY: four f64s.
        unsafe { _mm256_storeu_pd(s.as_mut_ptr(), sum) };
        (s[0] + s[1]) + s[2]
    })
}

/// No vector kernel off x86-64 ([`Panels::available`] is false there).
#[cfg(not(target_arch = "x86_64"))]
unsafe fn centre_panel(
    _: &[&[[f32; 3]]],
    _: Option<&[f64]>,
    _: &[[f64; 3]],
    _: *mut f32,
) -> [f64; NR / 3] {
    unreachable!("Panels::stack needs AVX2 and FMA")
}

/// Vectors `v0..v0 + V` of the tiles `c` (R / MR groups of MR rows of
/// VECS vectors of eight f64) += Σ over `len` atoms of a[..R] b[..8V]ᵀ
/// (atom s: `a[NR s..]`, `b[NR s..]`), each element summed in f32 over
/// [`GRAM_BLOCK`] atoms in order ([`sums`]), then added in f64.
///
/// # Safety
/// The CPU has AVX2 and FMA; `a.len() ≥ NR (len − 1) + R`,
/// `b.len() ≥ NR (len − 1) + 8 V`, `v0 + V ≤ VECS`, `c.len() = R / MR`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn tile<const R: usize, const V: usize>(
    a: &[f32],
    b: &[f32],
    len: usize,
    c: &mut [Tile],
    v0: usize,
) {
    debug_assert!(len > 0 && a.len() >= NR * (len - 1) + R && c.len() * MR == R);
    debug_assert!(b.len() >= NR * (len - 1) + 8 * V && v0 + V <= VECS);
    let mut k = 0;
    while k < len {
        let n = GRAM_BLOCK.min(len - k);
        // SAFETY: atoms k..k + n < len of `a` and `b`, as promised; a
        // whole block with its count known, unrolled.
        let acc = unsafe {
            let (pa, pb) = (a.as_ptr().add(NR * k), b.as_ptr().add(NR * k));
            if n == GRAM_BLOCK {
                sums::<R, V>(pa, pb, GRAM_BLOCK)
            } else {
                sums::<R, V>(pa, pb, n)
            }
        };
        let rows = c.iter_mut().flat_map(|t| t.chunks_exact_mut(VECS));
        for (row, sums) in rows.zip(&acc) {
            for (l, v) in row[v0..v0 + V].iter_mut().zip(sums) {
                super::avx2::add_lanes(l, *v);
            }
        }
        k += n;
    }
}

/// One atom's FMAs into `acc`: a[..R] (at `pa`) times b[..8V] (at `pb`).
///
/// # Safety
/// The CPU has AVX2 and FMA; `pa` and `pb` point at R and 8V values.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn atom<const R: usize, const V: usize>(
    acc: &mut [[__m256; V]; R],
    pa: *const f32,
    pb: *const f32,
) {
    let mut bv = [_mm256_setzero_ps(); V];
    for (j, x) in bv.iter_mut().enumerate() {
        // SAFETY: 8 j + 8 ≤ 8 V values at `pb`.
        *x = unsafe { _mm256_loadu_ps(pb.add(8 * j)) };
    }
    for (i, row) in acc.iter_mut().enumerate() {
        // SAFETY: i < R values at `pa`.
        let x = unsafe { _mm256_broadcast_ss(&*pa.add(i)) };
        for (r, y) in row.iter_mut().zip(&bv) {
            *r = _mm256_fmadd_ps(x, *y, *r);
        }
    }
}

/// The f32 sums Σ over `n` atoms of a[..R] b[..8V]ᵀ in order (atom s:
/// `a[NR s..]`, `b[NR s..]`, one fused rounding an atom), two atoms a
/// step: R × V vector accumulators (nine to twelve), the V vectors of b
/// and a broadcast.
///
/// # Safety
/// The CPU has AVX2 and FMA; `a` and `b` hold `NR (n − 1) + R` and
/// `NR (n − 1) + 8 V` values.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn sums<const R: usize, const V: usize>(
    pa: *const f32,
    pb: *const f32,
    n: usize,
) -> [[__m256; V]; R] {
    let mut acc = [[_mm256_setzero_ps(); V]; R];
    for t in 0..n / 2 {
        // SAFETY: atoms 2t and 2t + 1 < n, as promised.
        unsafe {
            atom(&mut acc, pa.add(2 * NR * t), pb.add(2 * NR * t));
            atom(&mut acc, pa.add(2 * NR * t + NR), pb.add(2 * NR * t + NR));
        }
    }
    if n % 2 == 1 {
        // SAFETY: atom n − 1, as promised.
        unsafe { atom(&mut acc, pa.add(NR * (n - 1)), pb.add(NR * (n - 1))) };
    }
    acc
}

/// No vector kernel off x86-64 ([`Panels::available`] is false there).
#[cfg(not(target_arch = "x86_64"))]
unsafe fn tile<const R: usize, const V: usize>(
    _: &[f32],
    _: &[f32],
    _: usize,
    _: &mut [Tile],
    _: usize,
) {
    unreachable!("Panels::stack needs AVX2 and FMA")
}

#[cfg(test)]
mod tests {
    use super::super::band_products;
    use super::*;

    #[test]
    fn tiles_give_the_blocked_gemms_sums() {
        // 18 or 19 frames (54 or 57 columns of Xᵀ: two full panels and a
        // partial one of one or two vectors; also 16 and 8 frames, whole
        // panels only, and 5, one partial panel) far from the origin, weighted
        // or not, over atom counts around the block and pass sizes: the
        // panels hold the values `stack` centres, and every band, from
        // every frame's first row, gives each product it promises (a row's
        // frame with a later frame: tiles of one, two and three vectors,
        // one to three groups of rows a call) equal to
        // matrixmultiply's blocked GEMM over `stack`'s Xᵀ (the same f32 sums
        // of 16 atoms in order, added in f64) to the last bits, and the f64
        // product of the stored values within the rounding model (16 ε32
        // Σ|x||y| an element).
        let mut rng = testkit::SplitMix64(0x2545_f491_4f6c_dd1d);
        #[allow(clippy::cast_possible_truncation)]
        let mut next = move || rng.next_f64() as f32;
        for (atoms, weighted, f) in [
            (1, false, 19),
            (15, true, 18),
            (16, false, 19),
            (17, false, 18),
            (127, true, 19),
            (128, false, 18),
            (129, false, 19),
            (300, true, 18),
            // Whole panels only (no partial one to zero), and a partial
            // one alone.
            (33, false, 16),
            (40, true, 8),
            (20, true, 5),
        ] {
            let w = 3 * f;
            let frames: Vec<[f32; 3]> = (0..f * atoms)
                .map(|_| [0; 3].map(|_| (next() - 0.5) * 40.0 + 500.0))
                .collect();
            let weights: Vec<f32> = (0..atoms).map(|_| next() + 0.1).collect();
            let wt = Weights::new(atoms, weighted.then_some(&weights[..])).unwrap();
            if !Panels::available() {
                return; // no AVX2 + FMA: matrixmultiply is the only path
            }
            let (panels, g) = Panels::stack(&frames, atoms, &wt).expect("finite");
            // The partial panel's columns past the last frame are zeros
            // (the tiles read them).
            for c in w..w.div_ceil(NR) * NR {
                let col = panels.column(c, 0);
                assert!((0..atoms).all(|k| col[NR * k] == 0.0), "padding column {c}");
            }
            let (xt, want_g) = super::super::stack(&frames, atoms, &wt).expect("finite");
            let xt = xt.as_flattened();
            for (a, b) in g.iter().zip(&want_g) {
                assert!((a - b).abs() <= 1e-12 * b, "atoms {atoms}: G {a} vs {b}");
            }
            for start in (0..w).step_by(MR) {
                for end in [start + 1, (start + 7).min(w), w] {
                    let (got, want) = (
                        panels.band(start..end),
                        band_products(xt, atoms, start..end),
                    );
                    assert_eq!(got.len(), want.len());
                    let cols = w - start;
                    for (e, (g, m)) in got.iter().zip(&want).enumerate() {
                        let (r, c) = (start + e / cols, start + e % cols);
                        if c < 3 * (r / 3 + 1) {
                            continue; // not a pair with a later frame
                        }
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
