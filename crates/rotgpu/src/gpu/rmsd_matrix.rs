//! The all-pairs RMSD matrix on the device: F conformers of N atoms, every
//! pair superposed (F²·N/2 atom pairs of work for F² numbers out — the
//! compute-bound job a GPU is for).
//!
//! 1. **Upload** each frame centred on the host in f64 and rounded to f32
//!    once (its inner product Σ|x̃|² kept in f64).
//! 2. **Dispatch** `rmsd.wgsl` over 16 × 16 tiles of frame pairs (upper
//!    triangle), a band of tile rows at a time so that the band's
//!    correlation matrices fit one storage binding.
//! 3. **Download** the band's M_ij (9 floats a pair).
//! 4. **Solve** λ₁ of each pair's key matrix on the host with rotcore's QCP
//!    ([`rotcore::Correlation::msd`]), in parallel; pairs the trust rule of
//!    `crate::superpose` does not let stand (rounding model: 32 + N/32
//!    roundings of ε32) are rescored from their centred sets in f64 with
//!    the CPU path's one rescore.
//!
//! **Error bound.** Each element of M_ij carries at most 32 + N/32
//! roundings (blocks of 32 atoms summed in order, block sums added in
//! order): within `(32 + N/32) ε32 Σₐ |x̃ᵢₐ||x̃ⱼₐ|` of the exact sums of
//! the same f32 inputs, so the mean-square deviation is within about
//! `2 (32 + N/32) ε32 (Gᵢ + Gⱼ)/N` of the f64 fit (tested on 2..257 frames).

use super::buffers::{bind_buffers, binding_bytes, buffer, buffer_init};
use super::GpuContext;
use crate::checks::{checked_bytes, try_alloc};
use crate::superpose::{check_frames, score_pair, CentredSet, RmsdMatrix, Weights};
use crate::GpuError;
use rayon::prelude::*;
use rotcore::Rounding;

/// Frames per tile edge (the shader's `TILE`).
const TILE: usize = 16;

/// The rounding model of the device sums for frames of `atoms` atoms.
#[allow(clippy::cast_precision_loss)]
fn rounding(atoms: usize) -> Rounding {
    Rounding::f32_sums(32.0 + (atoms / 32) as f64)
}

impl GpuContext {
    /// The all-pairs RMSD matrix (after superposition) of the F frames in
    /// `frames` (F × `atoms` points), on the device.
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] for a ragged input;
    /// [`GpuError::NonFinite`] naming the first non-finite frame and atom;
    /// [`GpuError::TooLarge`] when one tile row of results exceeds a
    /// binding; device errors.
    pub fn rmsd_matrix(&self, frames: &[[f32; 3]], atoms: usize) -> Result<RmsdMatrix, GpuError> {
        let f = check_frames("frames", frames, atoms)?;
        let w = Weights::new::<f32>(atoms, None)?;
        let sets: Vec<CentredSet> = frames
            .par_chunks(atoms)
            .map(|fr| CentredSet::centre(fr, &w))
            .collect();
        let mut values = try_alloc("RMSD matrix entries (bytes)", &[f, f], 0.0f64)?;
        if f < 2 {
            return Ok(RmsdMatrix::from_upper(f, values));
        }
        let mut centred = vec![[0.0f32; 3]; f * atoms];
        for (set, out) in sets.iter().zip(centred.chunks_mut(atoms)) {
            set.write_points(out);
        }
        let tiles = f.div_ceil(TILE);
        // Rows of tiles per band: as many as one binding of results holds.
        let row_bytes = checked_bytes("one tile row of pair sums (bytes)", &[TILE, f, 9], 4)?;
        let band = usize::try_from(binding_bytes(&self.limits) / row_bytes)
            .unwrap_or(usize::MAX)
            .min(tiles);
        if band == 0 {
            return Err(GpuError::TooLarge {
                what: "one tile row of pair sums (bytes)",
                requested: row_bytes,
                limit: binding_bytes(&self.limits),
            });
        }
        let limit = self.limits.max_compute_workgroups_per_dimension as usize;
        if tiles > limit {
            return Err(GpuError::TooLarge {
                what: "tiles of frames per dispatch row",
                requested: tiles as u64,
                limit: limit as u64,
            });
        }
        // 1. Upload the centred frames.
        use wgpu::BufferUsages as U;
        let input = buffer_init(
            &self.device,
            "frames",
            bytemuck::cast_slice(&centred),
            U::STORAGE,
        );
        let out_bytes = checked_bytes("pair sums (bytes)", &[band, TILE, f, 9], 4)?;
        let pairs = buffer(
            &self.device,
            "pair sums",
            out_bytes,
            U::STORAGE | U::COPY_SRC,
        );
        let shader = &self.pipelines.rmsd;
        let mut sums = vec![0.0f32; band * TILE * f * 9];
        for row0 in (0..tiles).step_by(band) {
            let rows = band.min(tiles - row0);
            // 2. Dispatch the band's tiles.
            #[allow(clippy::cast_possible_truncation)]
            let params = [f as u32, atoms as u32, row0 as u32, 0];
            let params = buffer_init(
                &self.device,
                "params",
                bytemuck::cast_slice(&params),
                U::UNIFORM,
            );
            let bind = bind_buffers(
                &self.device,
                &shader.layout,
                "rmsd",
                &[&params, &input, &pairs],
            );
            #[allow(clippy::cast_possible_truncation)]
            let enc =
                self.encode_dispatch(&shader.pipelines[0], &bind, (tiles as u32, rows as u32));
            self.queue.submit(Some(enc.finish()));
            // 3. Download the band's sums.
            let first = row0 * TILE;
            let last = ((row0 + rows) * TILE).min(f);
            let band_sums = &mut sums[..(last - first) * f * 9];
            self.download_bytes(&pairs, bytemuck::cast_slice_mut(band_sums))?;
            // 4. Solve each pair i < j of the band on the host.
            values[first * f..last * f]
                .par_chunks_mut(f)
                .zip(band_sums.par_chunks(f * 9))
                .enumerate()
                .for_each(|(r, (out, m))| {
                    let i = first + r;
                    for j in i + 1..f {
                        out[j] = pair_rmsd(&m[9 * j..9 * j + 9], &sets[i], &sets[j]);
                    }
                });
        }
        Ok(RmsdMatrix::from_upper(f, values))
    }
}

/// The RMSD of one pair from its device sums (the subsystem's one score:
/// rescored from the two sets in f64 where the trust rule says so).
fn pair_rmsd(m: &[f32], a: &CentredSet, b: &CentredSet) -> f64 {
    let m = core::array::from_fn(|p| core::array::from_fn(|q| f64::from(m[3 * p + q])));
    score_pair(a, b, &a.correlation(b, m), rounding(a.len())).sqrt()
}
