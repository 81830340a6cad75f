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
//! 5. **Check**: a frame whose sums are not finite is downloaded and its
//!    first NaN or infinite coordinate named ([`GpuError::NonFinite`], as
//!    on the CPU); a fit the trust rule of `crate::superpose` does not let
//!    stand is rescored from its points in f64 (one frame downloaded and
//!    centred as a [`CentredSet`]), with the CPU path's one rescore.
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
use crate::checks::{checked_bytes, frame_count};
use crate::superpose::{
    check_frames, frame_fit, rescue, trusted_msd, CentredSet, FrameFit, Weights,
};
use crate::GpuError;
use rayon::prelude::*;
use rotcore::{Correlation, Rounding};

/// Atoms one workgroup of `align.wgsl` sums (8 per invocation).
const ATOMS_PER_GROUP: usize = 8 * WORKGROUP_SIZE as usize;
/// Floats of one workgroup's record: 13 sums and x₀.
const RECORD: usize = 16;

/// The rounding model of the device sums (at most 17 roundings, about x₀;
/// the sums about x₀ are at most 4× the centred ones for x₀ in the set's
/// core, hence 68).
const ROUNDING: Rounding = Rounding {
    unit: f32::EPSILON as f64,
    roundings: 68.0,
    margin: 100.0,
};

/// What one frame's sums gave.
enum Solved {
    /// A fit the trust rule lets stand.
    Fit(FrameFit),
    /// A fit to rescore from the frame's points in f64.
    Rescore(rotcore::KeySolution),
    /// A NaN or infinite sum: the frame has a non-finite coordinate.
    NonFinite,
}

impl GpuContext {
    /// Superposes each of the F frames of `frames` (F × `atoms` points,
    /// frame after frame) onto `reference`, on the device; the frames are
    /// left as they are (a pending transform is applied first).
    ///
    /// # Errors
    /// [`GpuError::LengthMismatch`] for a ragged trajectory or a reference
    /// of the wrong length; [`GpuError::NonFinite`] for a NaN or infinite
    /// coordinate in the reference or any frame (frame and atom named);
    /// [`GpuError::TooLarge`]; device errors.
    pub fn fit_frames(
        &self,
        frames: &mut DeviceCoords<'_>,
        atoms: usize,
        reference: &[[f32; 3]],
    ) -> Result<Vec<FrameFit>, GpuError> {
        let f = frame_count(frames.len(), atoms)?;
        crate::checks::check_len("reference", atoms, reference.len())?;
        check_frames("reference", reference, atoms)?;
        frames.apply()?;
        let w = Weights::new::<f32>(atoms, None)?;
        let reference = CentredSet::centre(reference, &w);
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
        let mut packed = vec![[0.0f32; 3]; atoms];
        reference.write_points(&mut packed);
        let refbuf = buffer_init(
            &self.device,
            "reference",
            bytemuck::cast_slice(&packed),
            U::STORAGE,
        );
        // Checked here, so the float count below cannot overflow.
        let partial_bytes =
            checked_bytes("alignment partial sums (bytes)", &[f, groups, RECORD], 4)?;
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
        let solved: Vec<(Solved, [f64; 3])> = sums
            .par_chunks(groups * RECORD)
            .map(|records| solve_frame(records, atoms, &reference))
            .collect();
        // 5. Check: a non-finite frame is named (frame and atom, as on the
        // CPU); a fit the trust rule does not let stand is rescored from
        // its points in f64 (one frame downloaded, centred as the CPU does).
        let mut fits = Vec::with_capacity(f);
        let mut frame = vec![[0.0f32; 3]; atoms];
        for (k, (solved, centroid)) in solved.into_iter().enumerate() {
            let fit = match solved {
                Solved::Fit(fit) => fit,
                other => {
                    let offset = checked_bytes("frame offset (bytes)", &[k, atoms], 12)?;
                    self.download_range(
                        frames.buffer(),
                        offset,
                        bytemuck::cast_slice_mut(&mut frame),
                    )?;
                    if let Err(GpuError::NonFinite { atom, .. }) =
                        check_frames("frames", &frame, atoms)
                    {
                        return Err(GpuError::NonFinite {
                            what: "frames",
                            frame: k,
                            atom,
                        });
                    }
                    // Non-finite sums of finite points (an overflow of
                    // the device's f32 sums) are fitted again in f64 on
                    // the host, as the CPU path does (`rescue`); they were
                    // once reported as a NaN at atom 0.
                    let sums = match other {
                        Solved::Rescore(s) => Some(s),
                        _ => None,
                    };
                    let set = CentredSet::centre(&frame, &w);
                    let from = if sums.is_some() {
                        centroid
                    } else {
                        set.centroid()
                    };
                    let (s, msd) = rescue(sums, &set, &reference);
                    frame_fit(&s, from, reference.centroid(), msd)
                }
            };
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

/// One frame's solution from its workgroups' records (13 sums, x₀), and
/// its centroid.
fn solve_frame(records: &[f32], atoms: usize, reference: &CentredSet) -> (Solved, [f64; 3]) {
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
    // x̄ = x₀ + d; the frame's centroid.
    let centroid = core::array::from_fn(|k| x0[k] + d[k]);
    if !s.iter().chain(&x0).all(|v| v.is_finite()) {
        return (Solved::NonFinite, centroid);
    }
    let ysum = reference.sum();
    let m: [[f64; 3]; 3] =
        core::array::from_fn(|a| core::array::from_fn(|b| s[3 * a + b] - d[a] * ysum[b]));
    let gx = (s[9] - n * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])).max(0.0);
    let corr = Correlation {
        m,
        inner: gx + reference.inner(),
        weight_sum: n,
    };
    let key = corr.fit();
    let solved = match trusted_msd(&key, &corr, ROUNDING) {
        Some(msd) => Solved::Fit(frame_fit(&key, centroid, reference.centroid(), msd)),
        None => Solved::Rescore(key),
    };
    (solved, centroid)
}
