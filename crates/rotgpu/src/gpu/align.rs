//! Trajectory alignment on the device: F frames × N atoms onto one
//! reference.
//!
//! 1. **Upload** the reference, centred on the host in f64 (the frames are
//!    already resident, [`DeviceCoords`]).
//! 2. **Dispatch** `align.wgsl`: per frame, the correlation sums
//!    Σ (x − x₀) yᵀ, Σ |x − x₀|², Σ (x − x₀) by workgroup reductions over
//!    at most 2,048 atoms each (x₀: the frame's first atom).
//! 3. **Download** the partial sums (16 floats per workgroup) and add them
//!    in f64; correct for x₀ (exact algebra: with d = mean(x − x₀),
//!    M = Σ(x − x₀)yᵀ − d (Σy)ᵀ and Σ|x − x̄|² = Σ|x − x₀|² − N|d|²).
//! 4. **Solve** each frame's 4×4 key matrix on the host with rotcore's QCP
//!    ([`rotcore::Correlation::fit`]): F small problems.
//! 5. **Check**: a fit so close that G − 2λ₁ is within reach of the f32
//!    sums' rounding (msd·N ≤ 1600 ε32 G) is rescored from its points in
//!    f64 (one frame downloaded), as the CPU path does.
//! 6. Optionally **move** all frames onto the reference in one pass.
//!
//! **Error bound.** Each device sum adds at most 8 terms in order and then
//! 256 partial sums as a binary tree: at most 16 roundings, whatever N is,
//! so every element of M is within `17 ε32 Σᵢ |x̃ᵢₐ||ỹᵢ_b|` of the sums of
//! the same f32 inputs (x̃ about x₀), and G likewise; the mean-square
//! deviation (G − 2λ₁)/N therefore differs from the f64 fit of the same
//! f32 coordinates by at most about `40 ε32 · G / N` (tested).

use super::buffers::{bind_buffers, buffer, buffer_init, WORKGROUP_SIZE};
use super::{DeviceCoords, GpuContext};
use crate::affine::{affine_rows, AffineRows};
use crate::checks::{check_len, frame_count};
use crate::superpose_cpu::FrameFit;
use crate::GpuError;
use rayon::prelude::*;
use rotcore::{Correlation, RigidTransform, Vec3};

/// Atoms one workgroup of `align.wgsl` sums (8 per invocation).
const ATOMS_PER_GROUP: usize = 8 * WORKGROUP_SIZE as usize;
/// Floats of one workgroup's record: 13 sums and x₀.
const RECORD: usize = 16;

/// The reference centred in f64 and rounded to f32, with what the host
/// needs of it: its centroid, Σ y and Σ |y|² of the rounded values.
struct Reference {
    centred: Vec<[f32; 3]>,
    centroid: [f64; 3],
    sum: [f64; 3],
    inner: f64,
}

impl Reference {
    fn new(reference: &[[f32; 3]]) -> Result<Self, GpuError> {
        if let Some(i) = reference
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(GpuError::Superpose(format!(
                "reference atom {i} is not finite"
            )));
        }
        #[allow(clippy::cast_precision_loss)]
        let n = reference.len().max(1) as f64;
        let mut c = [0.0f64; 3];
        for p in reference {
            for k in 0..3 {
                c[k] += f64::from(p[k]);
            }
        }
        let c = c.map(|s| s / n);
        #[allow(clippy::cast_possible_truncation)]
        let centred: Vec<[f32; 3]> = reference
            .iter()
            .map(|p| core::array::from_fn(|k| (f64::from(p[k]) - c[k]) as f32))
            .collect();
        let mut sum = [0.0f64; 3];
        let mut inner = 0.0;
        for y in &centred {
            for k in 0..3 {
                let v = f64::from(y[k]);
                sum[k] += v;
                inner += v * v;
            }
        }
        Ok(Self {
            centred,
            centroid: c,
            sum,
            inner,
        })
    }
}

impl GpuContext {
    /// Superposes each of the F frames of `frames` (F × `atoms` points,
    /// frame after frame) onto `reference`, on the device; the frames are
    /// left as they are (a pending transform is applied first).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] for a ragged trajectory or a reference
    /// of the wrong length; [`GpuError::Superpose`] for a non-finite
    /// reference; [`GpuError::TooLarge`]; device errors.
    pub fn fit_frames(
        &self,
        frames: &mut DeviceCoords<'_>,
        atoms: usize,
        reference: &[[f32; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        let f = frame_count(frames.len(), atoms)?;
        check_len("reference", atoms, reference.len())?;
        frames.apply()?;
        let reference = Reference::new(reference)?;
        if f == 0 {
            return Ok(Vec::new());
        }
        let groups = atoms.div_ceil(ATOMS_PER_GROUP);
        let limit = self.limits.max_compute_workgroups_per_dimension;
        let too_large = |what, n: usize| GpuError::TooLarge {
            what,
            requested: n as u64,
            limit: u64::from(limit),
        };
        let gx = u32::try_from(groups).map_err(|_| too_large("workgroups per frame", groups))?;
        let gy = u32::try_from(f).map_err(|_| too_large("frames of one dispatch", f))?;
        if gx > limit || gy > limit {
            return Err(too_large("frames or workgroups per frame", f.max(groups)));
        }
        // 1. Upload the centred reference and the parameters.
        use wgpu::BufferUsages as U;
        #[allow(clippy::cast_possible_truncation)]
        let params = [atoms as u32, gx, ATOMS_PER_GROUP as u32, 0];
        let params = buffer_init(
            &self.device,
            "params",
            bytemuck::cast_slice(&params),
            U::UNIFORM,
        );
        let refbuf = buffer_init(
            &self.device,
            "reference",
            bytemuck::cast_slice(&reference.centred),
            U::STORAGE,
        );
        let partial_bytes = (f * groups * RECORD * 4) as u64;
        let partials = buffer(
            &self.device,
            "partials",
            partial_bytes,
            U::STORAGE | U::COPY_SRC,
        );
        // 2. Dispatch: workgroup (g, frame).
        let shader = &self.pipelines.align;
        let bind = bind_buffers(
            &self.device,
            &shader.layout,
            "align",
            &[&params, frames.buffer(), &refbuf, &partials],
        );
        let enc = self.encode_dispatch(&shader.pipelines[0], &bind, (gx, gy));
        self.queue.submit(Some(enc.finish()));
        // 3. Download the partial sums.
        let mut sums = vec![0.0f32; f * groups * RECORD];
        self.download_bytes(&partials, bytemuck::cast_slice_mut(&mut sums))?;
        // 4. Add them in f64 and solve each frame on the host.
        let solved: Vec<(FrameFit, Option<[f64; 3]>)> = sums
            .par_chunks(groups * RECORD)
            .map(|records| solve_frame(records, atoms, &reference))
            .collect();
        // 5. Check: a fit so close that G − 2λ₁ is within reach of the f32
        // sums' rounding is rescored from its points in f64.
        let mut fits = Vec::with_capacity(f);
        let mut frame = vec![[0.0f32; 3]; atoms];
        for (k, (mut fit, centroid)) in solved.into_iter().enumerate() {
            if let Some(c) = centroid {
                let offset = (k * atoms * 12) as u64;
                self.download_range(
                    frames.buffer(),
                    offset,
                    bytemuck::cast_slice_mut(&mut frame),
                )?;
                fit.rmsd = rescore(&frame, c, &fit.transform.rotation, &reference.centred);
            }
            fits.push(fit);
        }
        Ok(fits)
    }

    /// [`GpuContext::fit_frames`], then every frame moved onto the
    /// reference on the device, all frames in one pass.
    ///
    /// # Errors
    /// As [`GpuContext::fit_frames`].
    pub fn align_frames(
        &self,
        frames: &mut DeviceCoords<'_>,
        atoms: usize,
        reference: &[[f32; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        let fits = self.fit_frames(frames, atoms, reference)?;
        let ops: Vec<AffineRows> = fits.iter().map(|fit| affine_rows(&fit.transform)).collect();
        if !ops.is_empty() {
            frames.move_blocks(&ops, atoms)?;
        }
        Ok(fits)
    }
}

/// The RMSD of `frame` about its centroid `c`, turned by `q`, against the
/// centred reference, summed in f64.
fn rescore(
    frame: &[[f32; 3]],
    c: [f64; 3],
    q: &rotcore::Quaternion<f64>,
    reference: &[[f32; 3]],
) -> f64 {
    let r = q.to_matrix().m;
    let s: f64 = frame
        .iter()
        .zip(reference)
        .map(|(x, y)| {
            let d: [f64; 3] = core::array::from_fn(|k| f64::from(x[k]) - c[k]);
            (0..3)
                .map(|a| {
                    let v = r[a][0] * d[0] + r[a][1] * d[1] + r[a][2] * d[2] - f64::from(y[a]);
                    v * v
                })
                .sum::<f64>()
        })
        .sum();
    #[allow(clippy::cast_precision_loss)]
    let n = frame.len().max(1) as f64;
    (s / n).sqrt()
}

/// One frame's fit from its workgroups' records (13 sums, x₀), and its
/// centroid when the fit must be rescored from the points.
fn solve_frame(
    records: &[f32],
    atoms: usize,
    reference: &Reference,
) -> (FrameFit, Option<[f64; 3]>) {
    let mut s = [0.0f64; 13];
    for r in records.chunks(RECORD) {
        for (acc, v) in s.iter_mut().zip(r) {
            *acc += f64::from(*v);
        }
    }
    let x0: [f64; 3] = core::array::from_fn(|k| f64::from(records[13 + k]));
    #[allow(clippy::cast_precision_loss)]
    let n = atoms as f64;
    let d: [f64; 3] = core::array::from_fn(|k| s[10 + k] / n);
    let m: [[f64; 3]; 3] =
        core::array::from_fn(|a| core::array::from_fn(|b| s[3 * a + b] - d[a] * reference.sum[b]));
    let gx = (s[9] - n * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])).max(0.0);
    let inner = gx + reference.inner;
    let key = Correlation {
        m,
        inner,
        weight_sum: n,
    }
    .fit();
    // The f32 sums carry ~16 roundings of 2⁻²⁴: trust λ₁ only well above.
    let near_noise = key.msd * n <= 100.0 * 16.0 * f64::from(f32::EPSILON) * inner;
    // R (x − x̄) + ȳ: t = ȳ − R x̄ with x̄ = x₀ + d.
    let centroid = Vec3::from_array(core::array::from_fn(|k| x0[k] + d[k]));
    let moved = key.rotation.rotate(centroid);
    let t = Vec3::from_array(reference.centroid) - moved;
    let fit = FrameFit {
        transform: RigidTransform::new(key.rotation, t),
        rmsd: key.msd.sqrt(),
    };
    (fit, near_noise.then(|| centroid.to_array()))
}
