//! The CPU superposition jobs of `Rotator` against rotcore's f64 fit of
//! the same coordinates (itself tested against an SVD in the workspace
//! tests): f32 and f64 entry points, weights, the progress callback, the
//! input checks, and the trust rule on near-perfect fits.

use rotcore::{superpose, RigidTransform};
use rotgpu::{FitOptions, FrameFit, GpuError, Rotator};
use std::sync::atomic::{AtomicUsize, Ordering};

mod common;
use common::{moved, Inputs, Rng};

/// rotcore's f64 fit of `frame` onto `reference`.
fn f64_fit(
    frame: &[[f32; 3]],
    reference: &[[f32; 3]],
    w: Option<&[f32]>,
) -> (RigidTransform<f64>, f64) {
    let a: Vec<[f64; 3]> = frame.iter().map(|p| p.map(f64::from)).collect();
    let b: Vec<[f64; 3]> = reference.iter().map(|p| p.map(f64::from)).collect();
    let w: Option<Vec<f64>> = w.map(|w| w.iter().map(|x| f64::from(*x)).collect());
    let s = superpose(&a, &b, w.as_deref()).unwrap();
    (s.transform, s.rmsd)
}

fn trajectory(
    rng: &mut Rng,
    atoms: usize,
    frames: usize,
    at: [f64; 3],
) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let reference = rng.chain(atoms, at);
    let frames = (0..frames)
        .flat_map(|k| {
            let t = rng.rigid(30.0);
            moved(
                &reference,
                &t,
                if k == 0 { 0.0 } else { 0.1 * k as f64 },
                rng,
            )
        })
        .collect();
    (frames, reference)
}

#[test]
fn fits_match_the_f64_fit_for_f32_and_f64_input_weighted_or_not() {
    let mut rng = Rng(31);
    let atoms = 1500;
    // Far from the origin: the centring in f64 keeps the digits.
    let (frames, reference) = trajectory(&mut rng, atoms, 8, [3e3, -2e3, 1e3]);
    let weights: Vec<f32> = (0..atoms).map(|i| 1.0 + (i % 7) as f32).collect();
    let frames64: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
    let reference64: Vec<[f64; 3]> = reference.iter().map(|p| p.map(f64::from)).collect();
    let weights64: Vec<f64> = weights.iter().map(|x| f64::from(*x)).collect();
    let cpu = Rotator::cpu();
    for w in [None, Some(&weights[..])] {
        let w64 = w.map(|_| &weights64[..]);
        let fits = cpu
            .fit_trajectory_with(
                &frames,
                atoms,
                &reference,
                &FitOptions::new().with_weights(w),
            )
            .unwrap();
        let fits64 = cpu
            .fit_trajectory_with(
                &frames64,
                atoms,
                &reference64,
                &FitOptions::new().with_weights(w64),
            )
            .unwrap();
        let rmsd = cpu
            .rmsd_to_reference_with(
                &frames,
                atoms,
                &reference,
                &FitOptions::new().with_weights(w),
            )
            .unwrap();
        for (k, frame) in frames.chunks(atoms).enumerate() {
            let (t, want) = f64_fit(frame, &reference, w);
            for fit in [&fits[k], &fits64[k]] {
                assert!(
                    (fit.rmsd - want).abs() < 2e-5,
                    "frame {k}: {} vs {want}",
                    fit.rmsd
                );
                assert!(fit.transform.rotation.angle_to(&t.rotation) < 1e-5);
                assert!((fit.transform.translation - t.translation).norm() < 5e-2);
            }
            assert!(
                (rmsd[k] - want).abs() < 2e-5,
                "frame {k}: {} vs {want}",
                rmsd[k]
            );
        }
        // Aligned in place, each in its own type: every frame lands on the
        // reference with the fit's RMSD.
        let mut a32 = frames.clone();
        let mut a64 = frames64.clone();
        cpu.align_trajectory_with(
            &mut a32,
            atoms,
            &reference,
            &FitOptions::new().with_weights(w),
        )
        .unwrap();
        cpu.align_trajectory_with(
            &mut a64,
            atoms,
            &reference64,
            &FitOptions::new().with_weights(w64),
        )
        .unwrap();
        // Out of place: the same points bit for bit as in place (one fit,
        // one move kernel), the input left as it was.
        let mut o32 = vec![[f32::NAN; 3]; frames.len()];
        let mut o64 = vec![[f64::NAN; 3]; frames.len()];
        let fits_into = cpu
            .align_trajectory_into_with(
                &frames,
                atoms,
                &reference,
                &FitOptions::new().with_weights(w),
                &mut o32,
            )
            .unwrap();
        cpu.align_trajectory_into_with(
            &frames64,
            atoms,
            &reference64,
            &FitOptions::new().with_weights(w64),
            &mut o64,
        )
        .unwrap();
        assert_eq!(o32, a32);
        assert_eq!(o64, a64);
        assert!(fits_into.iter().zip(&fits).all(|(a, b)| a.rmsd == b.rmsd));
        for k in 0..frames.len() / atoms {
            let frame = &a64[k * atoms..(k + 1) * atoms];
            let s: f64 = frame
                .iter()
                .zip(&reference64)
                .enumerate()
                .map(|(i, (p, q))| {
                    let wi = w64.map_or(1.0, |w| w[i]);
                    wi * (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>()
                })
                .sum();
            let wsum = w64.map_or(atoms as f64, |w| w.iter().sum());
            assert!(((s / wsum).sqrt() - fits64[k].rmsd).abs() < 1e-6);
            let d32 = (f64::from(a32[k * atoms][0]) - frame[0][0]).abs();
            assert!(d32 < 2e-3, "f32 and f64 alignments differ by {d32}");
        }
    }
}

#[test]
fn every_atom_count_far_from_the_origin_matches_the_f64_fit() {
    // The unweighted f32 kernels read whole steps of eight atoms and the
    // last few alone: every tail length, frames hundreds of Å from the
    // reference and thousands from the origin. RMSDs (fit, RMSD only,
    // out-of-place alignment) agree with rotcore's f64 fit of the same
    // f32 input, and the aligned points with the f64 fit's move of them.
    let mut rng = Rng(36);
    let cpu = Rotator::cpu();
    for atoms in [
        1, 2, 3, 7, 8, 9, 15, 16, 17, 23, 24, 25, 511, 512, 513, 3341,
    ] {
        let reference = rng.chain(atoms, [2e3, -1.5e3, 8e2]);
        let frames: Vec<[f32; 3]> = (0..5)
            .flat_map(|k| moved(&reference, &rng.rigid(300.0), 0.1 * f64::from(k), &mut rng))
            .collect();
        let fits = cpu.fit_trajectory(&frames, atoms, &reference).unwrap();
        let rmsd = cpu.rmsd_to_reference(&frames, atoms, &reference).unwrap();
        let mut out = vec![[f32::NAN; 3]; frames.len()];
        let moved_fits = cpu
            .align_trajectory_into(&frames, atoms, &reference, &mut out)
            .unwrap();
        // In place: the same fits and points, bit for bit.
        let mut in_place = frames.clone();
        let in_place_fits = cpu
            .align_trajectory(&mut in_place, atoms, &reference)
            .unwrap();
        assert_eq!(in_place, out, "{atoms} atoms");
        assert_eq!(in_place_fits, moved_fits, "{atoms} atoms");
        for (k, frame) in frames.chunks(atoms).enumerate() {
            let (t, want) = f64_fit(frame, &reference, None);
            for got in [fits[k].rmsd, rmsd[k], moved_fits[k].rmsd] {
                assert!(
                    (got - want).abs() < 2e-5,
                    "{atoms} atoms, frame {k}: {got} vs {want}"
                );
            }
            for (p, o) in frame.iter().zip(&out[k * atoms..]) {
                let [x, y, z] = p.map(f64::from);
                let q = t.transform_point(rotcore::Vec3::new(x, y, z));
                let q = [q.x, q.y, q.z];
                let d = (0..3)
                    .map(|c| (f64::from(o[c]) - q[c]).abs())
                    .fold(0.0, f64::max);
                assert!(
                    d < 1e-3,
                    "{atoms} atoms, frame {k}: moved {d} Å from the f64 move"
                );
            }
        }
    }
}

#[test]
fn near_perfect_fits_of_large_sets_are_rescored_under_their_rounding_model() {
    // 200,000 atoms turned, with 0 to 0.06 Å of noise: the f32 block sums'
    // noise in G − 2λ₁ reaches ~1e-3 Å², as large as these mean squares.
    // Trusted under the f64 rule (the one the CPU path applied to its f32
    // sums), such RMSDs were off by 3e-5 Å; under the sums' own
    // rounding model they are rescored and agree with the f64 fit.
    let mut rng = Rng(32);
    let atoms = 200_000;
    #[allow(clippy::cast_possible_truncation)]
    let reference: Vec<[f32; 3]> = (0..atoms)
        .map(|_| [0; 3].map(|_| (40.0 * rng.unit()) as f32))
        .collect();
    let frames: Vec<[f32; 3]> = [0.0, 0.01, 0.03, 0.05, 0.07]
        .iter()
        .flat_map(|noise| moved(&reference, &rng.rigid(10.0), *noise, &mut rng))
        .collect();
    let cpu = Rotator::cpu();
    let fits = cpu.fit_trajectory(&frames, atoms, &reference).unwrap();
    let rmsd = cpu.rmsd_to_reference(&frames, atoms, &reference).unwrap();
    let m = cpu.rmsd_matrix(&frames, atoms).unwrap();
    let mut worst = 0.0f64;
    for (k, frame) in frames.chunks(atoms).enumerate() {
        let (_, want) = f64_fit(frame, &reference, None);
        worst = worst
            .max((fits[k].rmsd - want).abs())
            .max((rmsd[k] - want).abs());
        for j in 0..k {
            let (_, pair) = f64_fit(frame, &frames[j * atoms..(j + 1) * atoms], None);
            worst = worst.max((m.get(k, j) - pair).abs());
        }
    }
    assert!(
        worst < 5e-6,
        "largest error against the f64 fit: {worst:e} Å"
    );
}

#[test]
fn the_matrix_product_keeps_every_pair_within_its_bound_of_the_f64_fit() {
    // Protein-sized frames 1e3 Å from the origin, 0.3 to 1.5 Å apart: the
    // pairs the trust rule lets stand come straight from the f32 blocks of
    // X·Xᵀ (16 atoms a block, blocks summed in f64), and every one must lie
    // within the documented 5e-6 Å of rotcore's f64 fit of the same input;
    // f64 frames (f64 blocks) within 1e-9 Å.
    let mut rng = Rng(35);
    let atoms = 3341;
    let reference = rng.chain(atoms, [1e3, -7e2, 4e2]);
    let frames: Vec<[f32; 3]> = (0..21)
        .flat_map(|k| {
            moved(
                &reference,
                &rng.rigid(30.0),
                0.3 + 0.06 * f64::from(k),
                &mut rng,
            )
        })
        .collect();
    let frames64: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
    let cpu = Rotator::cpu();
    let m = cpu.rmsd_matrix(&frames, atoms).unwrap();
    let m64 = cpu.rmsd_matrix(&frames64, atoms).unwrap();
    let (mut worst, mut worst64) = (0.0f64, 0.0f64);
    for i in 0..21 {
        for j in i + 1..21 {
            let (_, want) = f64_fit(
                &frames[i * atoms..][..atoms],
                &frames[j * atoms..][..atoms],
                None,
            );
            worst = worst.max((m.get(i, j) - want).abs());
            worst64 = worst64.max((m64.get(i, j) - want).abs());
        }
    }
    assert!(worst < 5e-6, "f32: largest error {worst:e} Å");
    assert!(worst64 < 1e-9, "f64: largest error {worst64:e} Å");
}

#[test]
fn progress_counts_every_frame_and_pair() {
    let mut rng = Rng(33);
    let (frames, reference) = trajectory(&mut rng, 100, 9, [0.0; 3]);
    let done = AtomicUsize::new(0);
    let count = |n: usize| {
        done.fetch_add(n, Ordering::Relaxed);
    };
    let options = FitOptions::new().with_progress(&count);
    let cpu = Rotator::cpu();
    cpu.fit_trajectory_with(&frames, 100, &reference, &options)
        .unwrap();
    assert_eq!(done.swap(0, Ordering::Relaxed), 9);
    cpu.rmsd_to_reference_with(&frames, 100, &reference, &options)
        .unwrap();
    assert_eq!(done.swap(0, Ordering::Relaxed), 9);
    let m = cpu.rmsd_matrix_with(&frames, 100, &options).unwrap();
    assert_eq!(done.swap(0, Ordering::Relaxed), 36);
    // The matrix against pairwise f64 fits.
    for i in 0..9 {
        for j in 0..9 {
            let (_, want) = f64_fit(&frames[i * 100..][..100], &frames[j * 100..][..100], None);
            assert!((m.get(i, j) - want).abs() < 2e-5);
        }
    }
}

#[test]
fn every_job_checks_its_input_the_same_way() {
    let cpu = Rotator::cpu();
    let frames = vec![[1.0f64, 2.0, 3.0]; 12];
    let reference = vec![[0.0f64; 3]; 4];
    let bad_w = [1.0, -1.0, 1.0, 1.0];
    let options = FitOptions::new().with_weights(Some(&bad_w));
    assert!(matches!(
        cpu.fit_trajectory_with(&frames, 4, &reference, &options),
        Err(GpuError::Superpose(
            rotcore::SuperposeError::NegativeWeight { index: 1, .. }
        ))
    ));
    assert!(matches!(
        cpu.rmsd_matrix_with(&frames, 4, &options),
        Err(GpuError::Superpose(
            rotcore::SuperposeError::NegativeWeight { index: 1, .. }
        ))
    ));
    assert!(matches!(
        cpu.rmsd_to_reference(&frames, 5, &reference),
        Err(GpuError::LengthMismatch { .. })
    ));
    let mut bad = reference.clone();
    bad[3][0] = f64::NAN;
    assert!(matches!(
        cpu.rmsd_to_reference(&frames, 4, &bad),
        Err(GpuError::NonFinite {
            what: "reference",
            frame: 0,
            atom: 3
        })
    ));
    assert!(matches!(
        cpu.rmsd_matrix(&frames[..0], 0),
        Err(GpuError::Superpose(rotcore::SuperposeError::Empty))
    ));
    // No frames of 4 atoms: the empty matrix (it panicked in the CPU
    // kernel's stacking, chunks of zero frames).
    for frames in [&frames[..0], &[]] {
        let m = cpu.rmsd_matrix(frames, 4).unwrap();
        assert_eq!((m.frames(), m.as_slice().len()), (0, 0));
    }
    // The out-of-place alignment: an output of another length, a NaN
    // frame named; on either error nothing is written.
    let mut out = vec![[7.0f64; 3]; 12];
    assert!(matches!(
        cpu.align_trajectory_into(&frames, 4, &reference, &mut out[..8]),
        Err(GpuError::LengthMismatch {
            what: "output",
            expected: 12,
            got: 8
        })
    ));
    assert!(out.iter().all(|p| *p == [7.0; 3]));
    let mut nan_frames = frames.clone();
    nan_frames[9][2] = f64::INFINITY;
    assert!(matches!(
        cpu.align_trajectory_into(&nan_frames, 4, &reference, &mut out),
        Err(GpuError::NonFinite {
            what: "frames",
            frame: 2,
            atom: 1
        })
    ));
}

/// The CPU kernels test each f32 frame as they read it (the direct sums'
/// Σ|d|² is finite only if every coordinate is): a NaN or an infinity
/// anywhere — in the SIMD body, in the scalar tail, both infinities in one
/// frame — is named by every job (the in-place alignment then moves no
/// frame; the matrix tells it from the frame's centroid), and a finite
/// frame whose f32 sums overflow is fitted, not refused.
#[test]
fn a_bad_coordinate_anywhere_is_named_and_a_huge_finite_one_is_not() {
    let mut rng = Rng(35);
    let atoms = 37; // four SIMD steps of eight and a tail of five
    let (frames, reference) = trajectory(&mut rng, atoms, 5, [10.0, -4.0, 2.0]);
    let cpu = Rotator::cpu();
    let cases: [&[(usize, usize, f32)]; 5] = [
        &[(0, 0, f32::NAN)],
        &[(13, 1, f32::INFINITY)],
        &[(36, 2, f32::NAN)],
        &[(20, 0, f32::INFINITY), (21, 0, f32::NEG_INFINITY)],
        &[(33, 1, f32::NEG_INFINITY)],
    ];
    for bad in cases {
        let mut f = frames.clone();
        for &(atom, axis, v) in bad {
            f[3 * atoms + atom][axis] = v;
        }
        let atom = bad[0].0;
        let named = |e: Result<(), GpuError>| matches!(e, Err(GpuError::NonFinite { what: "frames", frame: 3, atom: a }) if a == atom);
        let mut out = vec![[0.0f32; 3]; f.len()];
        assert!(named(
            cpu.rmsd_to_reference(&f, atoms, &reference).map(drop)
        ));
        assert!(named(cpu.fit_trajectory(&f, atoms, &reference).map(drop)));
        assert!(named(
            cpu.align_trajectory_into(&f, atoms, &reference, &mut out)
                .map(drop)
        ));
        let mut moved = f.clone();
        assert!(named(
            cpu.align_trajectory(&mut moved, atoms, &reference)
                .map(drop)
        ));
        // The matrix names it from the frame's centroid (f32 frames; f64
        // frames and a weight of 0 at the bad atom alike: 0 · ∞ is NaN).
        assert!(named(cpu.rmsd_matrix(&f, atoms).map(drop)));
        let f64s: Vec<[f64; 3]> = f.iter().map(|p| p.map(f64::from)).collect();
        assert!(named(cpu.rmsd_matrix(&f64s, atoms).map(drop)));
        let mut w = vec![1.0f32; atoms];
        w[atom] = 0.0;
        let options = FitOptions::new().with_weights(Some(&w));
        assert!(named(cpu.rmsd_matrix_with(&f, atoms, &options).map(drop)));
        let w64: Vec<f64> = w.iter().map(|x| f64::from(*x)).collect();
        let options = FitOptions::new().with_weights(Some(&w64));
        assert!(named(
            cpu.rmsd_matrix_with(&f64s, atoms, &options).map(drop)
        ));
        // No frame moved, before the bad one or after it.
        let bits =
            |v: &[[f32; 3]]| -> Vec<u32> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&moved), bits(&f), "no frame moved on error");
    }
    let mut huge = frames.clone();
    huge[2 * atoms + 5] = [3e19, -3e19, 1e19];
    let rmsd = cpu.rmsd_to_reference(&huge, atoms, &reference).unwrap();
    let fits = cpu.fit_trajectory(&huge, atoms, &reference).unwrap();
    assert!(rmsd[1] < 1e3 && fits[1].rmsd < 1e3, "{rmsd:?}");
    let m = cpu.rmsd_matrix(&huge, atoms).unwrap();
    assert!(m.as_slice().iter().all(|x| x.is_finite()) && m.get(1, 2) > 1e3);
    // f64 values whose centroid sums overflow are finite: read again, not
    // refused.
    let mut huge64: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
    for p in &mut huge64[2 * atoms..3 * atoms] {
        *p = [1.5e308, -1.5e308, 1e308];
    }
    assert!(cpu.rmsd_matrix(&huge64, atoms).is_ok());
    // A bad frame in a later panel of the matrix (eight frames a panel):
    // the first of two is named.
    let (many, _) = trajectory(&mut rng, atoms, 20, [10.0, -4.0, 2.0]);
    let mut bad = many.clone();
    bad[17 * atoms + 3][0] = f32::NAN;
    bad[9 * atoms + 30][2] = f32::INFINITY;
    assert!(matches!(
        cpu.rmsd_matrix(&bad, atoms),
        Err(GpuError::NonFinite {
            what: "frames",
            frame: 9,
            atom: 30
        })
    ));
}

/// A frame that holds the reference's values (frame k of a trajectory
/// fitted onto frame k) fits it exactly: RMSD 0 and the identity, from
/// every CPU job, f32 and f64, weighted or not; the other frames' RMSDs
/// agree with the f64 fit onto the reference.
#[test]
fn a_frame_equal_to_the_reference_fits_it_exactly() {
    let mut rng = Rng(36);
    let atoms = 500;
    let (frames, _) = trajectory(&mut rng, atoms, 6, [300.0, -200.0, 50.0]);
    let k = 3;
    let reference: Vec<[f32; 3]> = frames[k * atoms..(k + 1) * atoms].to_vec();
    let frames64: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
    let reference64: Vec<[f64; 3]> = reference.iter().map(|p| p.map(f64::from)).collect();
    let w: Vec<f32> = (0..atoms).map(|i| 1.0 + (i % 7) as f32).collect();
    let w64: Vec<f64> = w.iter().map(|x| f64::from(*x)).collect();
    let cpu = Rotator::cpu();
    let exact = |fit: &FrameFit| fit.rmsd == 0.0 && fit.transform == RigidTransform::IDENTITY;
    for weights in [None, Some(&w[..])] {
        let options = FitOptions::new().with_weights(weights);
        let fits = cpu
            .fit_trajectory_with(&frames, atoms, &reference, &options)
            .unwrap();
        let rmsd = cpu
            .rmsd_to_reference_with(&frames, atoms, &reference, &options)
            .unwrap();
        let mut moved = frames.clone();
        let aligned = cpu
            .align_trajectory_with(&mut moved, atoms, &reference, &options)
            .unwrap();
        assert!(
            exact(&fits[k]) && exact(&aligned[k]) && rmsd[k] == 0.0,
            "{:?}",
            fits[k]
        );
        assert_eq!(
            moved[k * atoms..(k + 1) * atoms],
            reference[..],
            "frame k not moved"
        );
        // The others against the f64 fit onto the reference.
        for j in (0..6).filter(|&j| j != k) {
            let (_, want) = f64_fit(&frames[j * atoms..(j + 1) * atoms], &reference, weights);
            assert!((fits[j].rmsd - want).abs() < 1e-5 && (rmsd[j] - want).abs() < 1e-5);
        }
    }
    let options = FitOptions::new().with_weights(Some(&w64[..]));
    let fits = cpu
        .fit_trajectory_with(&frames64, atoms, &reference64, &options)
        .unwrap();
    let rmsd = cpu
        .rmsd_to_reference(&frames64, atoms, &reference64)
        .unwrap();
    assert!(exact(&fits[k]) && rmsd[k] == 0.0);
    // A frame that differs in one value is fitted, not taken as equal.
    let mut near = frames.clone();
    near[k * atoms + atoms - 1][2] += 1e-3;
    let r = cpu.rmsd_to_reference(&near, atoms, &reference).unwrap();
    assert!(r[k] > 0.0 && r[k] < 1e-4, "{}", r[k]);
}
