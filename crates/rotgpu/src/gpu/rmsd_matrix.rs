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
//!    ([`rotcore::Correlation::msd`]), in parallel; pairs so close that
//!    G − 2λ₁ is within reach of the f32 sums' rounding are rescored from
//!    their points in f64 under the fitted rotation.
//!
//! **Error bound.** Each element of M_ij carries at most 32 + N/32
//! roundings (blocks of 32 atoms summed in order, block sums added in
//! order): within `(32 + N/32) ε32 Σₐ |x̃ᵢₐ||x̃ⱼₐ|` of the exact sums of
//! the same f32 inputs, so the mean-square deviation is within about
//! `2 (32 + N/32) ε32 (Gᵢ + Gⱼ)/N` of the f64 fit (tested on 2..257 frames).

use super::buffers::{bind_buffers, binding_bytes, buffer, buffer_init};
use super::GpuContext;
use crate::checks::frame_count;
use crate::superpose_cpu::RmsdMatrix;
use crate::GpuError;
use rayon::prelude::*;
use rotcore::Correlation;

/// Frames per tile edge (the shader's `TILE`).
const TILE: usize = 16;

/// Frames centred in f64, rounded once, with their inner products.
fn centre_frames(frames: &[[f32; 3]], atoms: usize) -> Result<(Vec<[f32; 3]>, Vec<f64>), GpuError> {
    if let Some(i) = frames.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(GpuError::Superpose(format!(
            "frame {} atom {} is not finite",
            i / atoms,
            i % atoms
        )));
    }
    #[allow(clippy::cast_precision_loss)]
    let n = atoms as f64;
    let per_frame: Vec<(Vec<[f32; 3]>, f64)> = frames
        .par_chunks(atoms)
        .map(|fr| {
            let mut c = [0.0f64; 3];
            for p in fr {
                for k in 0..3 {
                    c[k] += f64::from(p[k]);
                }
            }
            let c = c.map(|s| s / n);
            #[allow(clippy::cast_possible_truncation)]
            let centred: Vec<[f32; 3]> = fr
                .iter()
                .map(|p| core::array::from_fn(|k| (f64::from(p[k]) - c[k]) as f32))
                .collect();
            let g = centred
                .iter()
                .flatten()
                .map(|v| f64::from(*v) * f64::from(*v))
                .sum();
            (centred, g)
        })
        .collect();
    let inner = per_frame.iter().map(|x| x.1).collect();
    let centred = per_frame.into_iter().flat_map(|x| x.0).collect();
    Ok((centred, inner))
}

impl GpuContext {
    /// The all-pairs RMSD matrix (after superposition) of the F frames in
    /// `frames` (F × `atoms` points), on the device.
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] for a ragged input;
    /// [`GpuError::Superpose`] for non-finite coordinates;
    /// [`GpuError::TooLarge`] when one tile row of results exceeds a
    /// binding; device errors.
    pub fn rmsd_matrix(&self, frames: &[[f32; 3]], atoms: usize) -> Result<RmsdMatrix, GpuError> {
        let f = frame_count(frames.len(), atoms)?;
        let (centred, inner) = centre_frames(frames, atoms)?;
        let mut values = vec![0.0f64; f * f];
        if f < 2 {
            return Ok(RmsdMatrix::from_values(f, values));
        }
        let tiles = f.div_ceil(TILE);
        // Rows of tiles per band: as many as one binding of results holds.
        let row_bytes = (TILE * f * 9 * 4) as u64;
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
        let out_bytes = (band * TILE * f * 9 * 4) as u64;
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
                        out[j] = pair_rmsd(&m[9 * j..9 * j + 9], inner[i] + inner[j], atoms)
                            .unwrap_or_else(|rotation| rescore(&centred, atoms, i, j, &rotation));
                    }
                });
        }
        // The lower triangle mirrors the upper.
        for i in 0..f {
            for j in 0..i {
                values[i * f + j] = values[j * f + i];
            }
        }
        Ok(RmsdMatrix::from_values(f, values))
    }
}

/// RMSD of one pair from its correlation sums, or — for a fit so close
/// that G − 2λ₁ is within reach of the sums' rounding — the fitted
/// rotation, so that the pair is rescored from its points.
fn pair_rmsd(m: &[f32], inner: f64, atoms: usize) -> Result<f64, rotcore::Quaternion<f64>> {
    #[allow(clippy::cast_precision_loss)]
    let c = Correlation {
        m: core::array::from_fn(|a| core::array::from_fn(|b| f64::from(m[3 * a + b]))),
        inner,
        weight_sum: atoms as f64,
    };
    // The f32 sums carry ~2⁻²⁴ relative error (rotcore's test is for f64
    // sums): trust λ₁ only well above that noise.
    let (msd, _) = c.msd();
    #[allow(clippy::cast_precision_loss)]
    let noise = 1e3 * f64::from(f32::EPSILON) * inner / atoms as f64;
    if msd > noise {
        Ok(msd.sqrt())
    } else {
        Err(c.fit().rotation)
    }
}

/// The RMSD of frames i and j (centred) under `rotation` of i onto j,
/// summed from the points in f64.
fn rescore(
    centred: &[[f32; 3]],
    atoms: usize,
    i: usize,
    j: usize,
    rotation: &rotcore::Quaternion<f64>,
) -> f64 {
    let r = rotation.to_matrix().m;
    let x = &centred[i * atoms..(i + 1) * atoms];
    let y = &centred[j * atoms..(j + 1) * atoms];
    let s: f64 = x
        .iter()
        .zip(y)
        .map(|(p, q)| {
            (0..3)
                .map(|a| {
                    let v: f64 =
                        (0..3).map(|b| r[a][b] * f64::from(p[b])).sum::<f64>() - f64::from(q[a]);
                    v * v
                })
                .sum::<f64>()
        })
        .sum();
    #[allow(clippy::cast_precision_loss)]
    let n = atoms as f64;
    (s / n).sqrt()
}
