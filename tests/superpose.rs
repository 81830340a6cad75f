//! Superposition against an independent f64 reference: Kabsch through the
//! singular value decomposition of nalgebra (centroids, H = Σ w x̃ ỹᵀ,
//! R = V diag(1, 1, sign det(V Uᵀ)) Uᵀ, RMSD evaluated point by point).

mod common;

use nalgebra::{Matrix3 as NMatrix3, Vector3};
use rotcore::{
    rmsd_with, superpose, superpose_trimmed, superposed_rmsd, Correlation, Quaternion,
    RigidTransform, Solver, SuperposeError, Trim, Vec3,
};

/// splitmix64: a small reproducible generator for the test data.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    #[allow(clippy::cast_precision_loss)]
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn point(&mut self, scale: f64) -> [f64; 3] {
        [
            scale * self.uniform(),
            scale * self.uniform(),
            scale * self.uniform(),
        ]
    }
    fn rotation(&mut self) -> Quaternion<f64> {
        Quaternion::try_from_unnormalized(
            self.uniform(),
            self.uniform(),
            self.uniform(),
            self.uniform(),
        )
        .expect("non-zero")
    }
}

/// The reference fit: (rotation matrix, translation, RMSD).
fn kabsch(
    moving: &[[f64; 3]],
    fixed: &[[f64; 3]],
    weights: Option<&[f64]>,
) -> (NMatrix3<f64>, Vector3<f64>, f64) {
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let total: f64 = (0..moving.len()).map(w).sum();
    let v = |p: &[f64; 3]| Vector3::new(p[0], p[1], p[2]);
    let cx = moving
        .iter()
        .enumerate()
        .fold(Vector3::zeros(), |a, (i, p)| a + v(p) * w(i))
        / total;
    let cy = fixed
        .iter()
        .enumerate()
        .fold(Vector3::zeros(), |a, (i, p)| a + v(p) * w(i))
        / total;
    let mut h = NMatrix3::zeros();
    for i in 0..moving.len() {
        h += (v(&moving[i]) - cx) * (v(&fixed[i]) - cy).transpose() * w(i);
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (vt.transpose() * u.transpose()).determinant().signum();
    let r = vt.transpose() * NMatrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let t = cy - r * cx;
    (r, t, ref_rmsd(&r, &t, moving, fixed, weights))
}

fn ref_rmsd(
    r: &NMatrix3<f64>,
    t: &Vector3<f64>,
    moving: &[[f64; 3]],
    fixed: &[[f64; 3]],
    weights: Option<&[f64]>,
) -> f64 {
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let v = |p: &[f64; 3]| Vector3::new(p[0], p[1], p[2]);
    let (mut s, mut total) = (0.0, 0.0);
    for i in 0..moving.len() {
        s += w(i) * (r * v(&moving[i]) + t - v(&fixed[i])).norm_squared();
        total += w(i);
    }
    (s / total).sqrt()
}

fn to_nalgebra(q: &Quaternion<f64>) -> NMatrix3<f64> {
    let m = q.to_matrix().m;
    NMatrix3::from_fn(|i, j| m[i][j])
}

/// `fixed = R moving + t + noise`.
fn make_pair(
    rng: &mut Rng,
    n: usize,
    q: &Quaternion<f64>,
    t: Vec3<f64>,
    noise: f64,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let moving: Vec<[f64; 3]> = (0..n).map(|_| rng.point(15.0)).collect();
    let fixed = moving
        .iter()
        .map(|p| {
            let e = rng.point(noise);
            let y = q.rotate(Vec3::from_array(*p)) + t;
            [y.x + e[0], y.y + e[1], y.z + e[2]]
        })
        .collect();
    (moving, fixed)
}

#[test]
fn exact_sets_are_recovered_to_rounding() {
    let mut rng = Rng(1);
    for n in [3, 4, 10, 100, 1000] {
        for _ in 0..20 {
            let q = rng.rotation();
            let t = Vec3::from_array(rng.point(30.0));
            let (moving, fixed) = make_pair(&mut rng, n, &q, t, 0.0);
            let fit = superpose(&moving, &fixed, None).unwrap();
            assert!(fit.transform.rotation.angle_to(&q) < 1e-12, "n {n}");
            assert!((fit.transform.translation - t).norm() < 1e-11, "n {n}");
            assert!(fit.rmsd < 1e-12, "n {n}: {}", fit.rmsd);
            assert_eq!(fit.count, n);
            assert_eq!(fit.det_sign, if n == 3 { 0 } else { 1 });
        }
    }
}

#[test]
fn noisy_sets_match_the_svd_reference() {
    let mut rng = Rng(2);
    let mut worst: f64 = 0.0;
    for n in [4, 25, 300, 3341] {
        for noise in [0.01, 0.5, 3.0] {
            let q = rng.rotation();
            let t = Vec3::from_array(rng.point(30.0));
            let (moving, fixed) = make_pair(&mut rng, n, &q, t, noise);
            let (r, tr, rmsd) = kabsch(&moving, &fixed, None);
            let fit = superpose(&moving, &fixed, None).unwrap();
            assert_eq!(fit.solver, Solver::Qcp);
            let d = (fit.rmsd - rmsd).abs();
            worst = worst.max(d);
            assert!(d < 1e-9, "n {n} noise {noise}: {} vs {rmsd}", fit.rmsd);
            assert!((to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-9);
            let tt = fit.transform.translation;
            assert!((Vector3::new(tt.x, tt.y, tt.z) - tr).norm() < 1e-8);
            // The RMSD-only path and the RMSD recomputed from the transform agree.
            let fast = superposed_rmsd(&moving, &fixed, None).unwrap();
            assert!((fast - rmsd).abs() < 1e-9);
            let again = rmsd_with(&fit.transform, &moving, &fixed, None).unwrap();
            assert!((again - rmsd).abs() < 1e-9);
        }
    }
    println!("largest |RMSD - reference| (f64): {worst:e} Å");
}

#[test]
fn f32_input_is_summed_in_f64() {
    let mut rng = Rng(3);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let q = rng.rotation();
        let t = Vec3::from_array(rng.point(30.0));
        let (moving, fixed) = make_pair(&mut rng, 500, &q, t, 0.3);
        #[allow(clippy::cast_possible_truncation)]
        let f =
            |v: &[[f64; 3]]| -> Vec<[f32; 3]> { v.iter().map(|p| p.map(|c| c as f32)).collect() };
        let (m32, f32s) = (f(&moving), f(&fixed));
        let back =
            |v: &[[f32; 3]]| -> Vec<[f64; 3]> { v.iter().map(|p| p.map(f64::from)).collect() };
        let (_, _, rmsd) = kabsch(&back(&m32), &back(&f32s), None);
        let fit = superpose(&m32, &f32s, None).unwrap();
        let d = (f64::from(fit.rmsd) - rmsd).abs();
        worst = worst.max(d);
        assert!(d < 1e-4, "{} vs {rmsd}", fit.rmsd);
        let vecs: Vec<Vec3<f32>> = m32.iter().map(|p| Vec3::from_array(*p)).collect();
        let vecs_fixed: Vec<Vec3<f32>> = f32s.iter().map(|p| Vec3::from_array(*p)).collect();
        assert_eq!(superpose(&vecs, &vecs_fixed, None).unwrap(), fit);
    }
    println!("largest |RMSD - reference| (f32 input): {worst:e} Å");
}

#[test]
fn weights_match_the_weighted_reference() {
    let mut rng = Rng(4);
    for _ in 0..20 {
        let q = rng.rotation();
        let (moving, fixed) = make_pair(&mut rng, 200, &q, Vec3::new(3.0, -2.0, 1.0), 1.0);
        let w: Vec<f64> = (0..200)
            .map(|i| {
                if i % 10 == 0 {
                    0.0
                } else {
                    1.5 + rng.uniform()
                }
            })
            .collect();
        let (r, _, rmsd) = kabsch(&moving, &fixed, Some(&w));
        let fit = superpose(&moving, &fixed, Some(&w)).unwrap();
        assert!((fit.rmsd - rmsd).abs() < 1e-9);
        assert!((to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-9);
        assert!((fit.weight_sum - w.iter().sum::<f64>()).abs() < 1e-9);
        // Zero weights drop the pair: the same as leaving it out.
        let keep: Vec<usize> = (0..200).filter(|i| i % 10 != 0).collect();
        let sub = |v: &[[f64; 3]]| -> Vec<[f64; 3]> { keep.iter().map(|&i| v[i]).collect() };
        let ws: Vec<f64> = keep.iter().map(|&i| w[i]).collect();
        let sub_fit = superpose(&sub(&moving), &sub(&fixed), Some(&ws)).unwrap();
        assert!((sub_fit.rmsd - fit.rmsd).abs() < 1e-9);
    }
}

#[test]
fn fit_on_a_subset_scored_on_all() {
    let mut rng = Rng(5);
    let q = rng.rotation();
    let (moving, fixed) = make_pair(&mut rng, 400, &q, Vec3::new(1.0, 2.0, 3.0), 0.8);
    let ca: Vec<usize> = (0..400).step_by(8).collect();
    let sub = |v: &[[f64; 3]]| -> Vec<[f64; 3]> { ca.iter().map(|&i| v[i]).collect() };
    let fit = superpose(&sub(&moving), &sub(&fixed), None).unwrap();
    let (r, t, _) = kabsch(&sub(&moving), &sub(&fixed), None);
    let reference = ref_rmsd(&r, &t, &moving, &fixed, None);
    let score = rmsd_with(&fit.transform, &moving, &fixed, None).unwrap();
    assert!((score - reference).abs() < 1e-9, "{score} vs {reference}");
    // Scoring on the subset itself gives the fit's RMSD.
    let own = rmsd_with(&fit.transform, &sub(&moving), &sub(&fixed), None).unwrap();
    assert!((own - fit.rmsd).abs() < 1e-9);
}

#[test]
fn trimming_drops_the_outliers_and_fits_the_rest() {
    let mut rng = Rng(6);
    for _ in 0..10 {
        let q = rng.rotation();
        let (moving, mut fixed) = make_pair(&mut rng, 300, &q, Vec3::new(1.0, 0.0, -4.0), 0.2);
        let outliers: Vec<usize> = (0..300).filter(|i| i % 23 == 5).collect();
        for &i in &outliers {
            let e = rng.point(1.0);
            fixed[i] = [
                fixed[i][0] + 8.0 + e[0],
                fixed[i][1] - 6.0,
                fixed[i][2] + 5.0,
            ];
        }
        let mut kept = vec![false; 300];
        let fit = superpose_trimmed(
            &moving,
            &fixed,
            None,
            Trim {
                cutoff: 2.5,
                cycles: 5,
            },
            &mut kept,
        )
        .unwrap();
        for (i, k) in kept.iter().enumerate() {
            if outliers.contains(&i) {
                assert!(!k, "outlier {i} kept");
            }
        }
        assert_eq!(fit.count, kept.iter().filter(|k| **k).count());
        assert!(fit.count >= 300 - outliers.len() - 5, "kept {}", fit.count);
        // The final fit is the reference fit of the kept pairs.
        let sel = |v: &[[f64; 3]]| -> Vec<[f64; 3]> {
            v.iter()
                .zip(&kept)
                .filter(|(_, k)| **k)
                .map(|(p, _)| *p)
                .collect()
        };
        let (_, _, rmsd) = kabsch(&sel(&moving), &sel(&fixed), None);
        assert!((fit.rmsd - rmsd).abs() < 1e-9);
        // Zero cycles is the plain fit.
        let plain = superpose(&moving, &fixed, None).unwrap();
        let zero = superpose_trimmed(
            &moving,
            &fixed,
            None,
            Trim {
                cutoff: 2.5,
                cycles: 0,
            },
            &mut kept,
        )
        .unwrap();
        assert_eq!(plain, zero);
        assert!(kept.iter().all(|k| *k));
    }
}

#[test]
fn planar_sets_match_the_reference() {
    let mut rng = Rng(7);
    for _ in 0..20 {
        let moving: Vec<[f64; 3]> = (0..50)
            .map(|_| {
                let p = rng.point(10.0);
                [p[0], p[1], 0.0]
            })
            .collect();
        let q = rng.rotation();
        let fixed: Vec<[f64; 3]> = moving
            .iter()
            .map(|p| {
                let e = rng.point(0.1);
                let y = q.rotate(Vec3::from_array(*p));
                [y.x + e[0], y.y + e[1], y.z + e[2]]
            })
            .collect();
        let (_, _, rmsd) = kabsch(&moving, &fixed, None);
        let fit = superpose(&moving, &fixed, None).unwrap();
        assert!((fit.rmsd - rmsd).abs() < 1e-9, "{} vs {rmsd}", fit.rmsd);
        // Exactly planar and exact: the rotation is still determined.
        let exact: Vec<[f64; 3]> = moving
            .iter()
            .map(|p| q.rotate(Vec3::from_array(*p)).to_array())
            .collect();
        let fit = superpose(&moving, &exact, None).unwrap();
        assert!(fit.transform.rotation.angle_to(&q) < 1e-10);
        assert!(fit.rmsd < 1e-12);
        assert_eq!(fit.det_sign, 0);
    }
}

#[test]
fn collinear_sets_fall_back_and_still_fit() {
    let mut rng = Rng(8);
    for _ in 0..20 {
        let dir = Vec3::from_array(rng.point(1.0)).try_normalize().unwrap();
        let moving: Vec<[f64; 3]> = (0..30)
            .map(|i| (dir * (f64::from(i) * 1.5 - 10.0)).to_array())
            .collect();
        let q = rng.rotation();
        let t = Vec3::from_array(rng.point(20.0));
        let fixed: Vec<[f64; 3]> = moving
            .iter()
            .map(|p| (q.rotate(Vec3::from_array(*p)) + t).to_array())
            .collect();
        let fit = superpose(&moving, &fixed, None).unwrap();
        assert_eq!(fit.solver, Solver::Jacobi);
        assert!(fit.rmsd < 1e-9, "{}", fit.rmsd);
        // The rotation about the line is free, but the line maps onto the line.
        let again = rmsd_with(&fit.transform, &moving, &fixed, None).unwrap();
        assert!(again < 1e-9);
        let (_, _, rmsd) = kabsch(&moving, &fixed, None);
        assert!((fit.rmsd - rmsd).abs() < 1e-9);
    }
}

#[test]
fn identical_and_single_point_sets() {
    let mut rng = Rng(9);
    let a: Vec<[f64; 3]> = (0..100).map(|_| rng.point(20.0)).collect();
    let fit = superpose(&a, &a, None).unwrap();
    assert!(fit.rmsd < 1e-13, "{}", fit.rmsd);
    assert!(fit.transform.rotation.angle() < 1e-13);
    assert!(fit.transform.translation.norm() < 1e-12);
    assert!(superposed_rmsd(&a, &a, None).unwrap() < 1e-13);

    let fit = superpose(&[[1.0, 2.0, 3.0]], &[[4.0, 4.0, 4.0]], None).unwrap();
    assert_eq!(fit.solver, Solver::Trivial);
    assert_eq!(fit.rmsd, 0.0);
    assert_eq!(fit.transform.rotation, Quaternion::IDENTITY);
    assert!((fit.transform.translation - Vec3::new(3.0, 2.0, 1.0)).norm() < 1e-15);
}

#[test]
fn mirror_images_get_the_best_proper_rotation() {
    let mut rng = Rng(10);
    for _ in 0..20 {
        let moving: Vec<[f64; 3]> = (0..60).map(|_| rng.point(10.0)).collect();
        let q = rng.rotation();
        let fixed: Vec<[f64; 3]> = moving
            .iter()
            .map(|p| q.rotate(Vec3::new(p[0], p[1], -p[2])).to_array())
            .collect();
        let (r, _, rmsd) = kabsch(&moving, &fixed, None);
        let fit = superpose(&moving, &fixed, None).unwrap();
        assert_eq!(fit.det_sign, -1);
        assert!(fit.rmsd > 1.0);
        assert!((fit.rmsd - rmsd).abs() < 1e-9);
        assert!((to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-8);
        assert!((fit.rotation().matrix().determinant() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn half_turns_are_recovered() {
    let mut rng = Rng(11);
    let axes = [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, -2.0, 3.0),
    ];
    for axis in axes {
        let q = Quaternion::from_axis_angle_unchecked(
            axis.try_normalize().unwrap(),
            core::f64::consts::PI,
        );
        let (moving, fixed) = make_pair(&mut rng, 80, &q, Vec3::new(0.5, 0.5, 0.5), 0.0);
        let fit = superpose(&moving, &fixed, None).unwrap();
        assert!(fit.transform.rotation.angle_to(&q) < 1e-12, "axis {axis:?}");
        assert!(fit.rmsd < 1e-12);
        let (_, _, rmsd) = kabsch(&moving, &fixed, None);
        assert!((fit.rmsd - rmsd).abs() < 1e-9);
    }
}

#[test]
fn huge_offsets_lose_no_digits() {
    let mut rng = Rng(12);
    for _ in 0..10 {
        let q = rng.rotation();
        let offset = Vec3::new(1e4, -1e4, 1e4);
        let (mut moving, fixed) = make_pair(&mut rng, 500, &q, offset, 0.05);
        for p in &mut moving {
            *p = [p[0] - 1e4, p[1] + 1e4, p[2] + 1e4];
        }
        let (_, _, rmsd) = kabsch(&moving, &fixed, None);
        let fit = superpose(&moving, &fixed, None).unwrap();
        assert!((fit.rmsd - rmsd).abs() < 1e-9, "{} vs {rmsd}", fit.rmsd);
        assert!(fit.transform.rotation.angle_to(&q) < 1e-3);
    }
}

#[test]
fn qcp_and_jacobi_agree_on_the_key_matrix() {
    let mut rng = Rng(13);
    for _ in 0..200 {
        let m: [[f64; 3]; 3] = [rng.point(50.0), rng.point(50.0), rng.point(50.0)];
        let frob: f64 = m.iter().flatten().map(|e| e * e).sum();
        let c = Correlation {
            m,
            inner: 2.0 * 3f64.sqrt() * frob.sqrt() + 10.0,
            weight_sum: 10.0,
        };
        let (q, j) = (c.fit(), c.fit_jacobi());
        assert_eq!(q.solver, Solver::Qcp);
        assert!((q.lambda - j.lambda).abs() < 1e-10 * j.lambda.abs().max(1.0));
        assert!(q.rotation.angle_to(&j.rotation) < 1e-7);
        let (msd, _) = c.msd();
        assert!((msd - q.msd).abs() < 1e-10 * c.inner);
    }
}

#[test]
fn bad_input_gets_typed_errors() {
    let a = [[0.0_f64, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let b = [[0.0_f64, 0.0, 0.0]];
    assert_eq!(
        superpose(&a, &b, None),
        Err(SuperposeError::LengthMismatch {
            what: "fixed",
            expected: 2,
            found: 1
        })
    );
    let empty: [[f64; 3]; 0] = [];
    assert_eq!(superpose(&empty, &empty, None), Err(SuperposeError::Empty));
    assert_eq!(
        superpose(&a, &a, Some(&[1.0, -1.0])),
        Err(SuperposeError::NegativeWeight {
            index: 1,
            weight: -1.0
        })
    );
    assert_eq!(
        superpose(&a, &a, Some(&[0.0, 0.0])),
        Err(SuperposeError::ZeroWeight)
    );
    assert_eq!(
        superpose(&a, &a, Some(&[1.0])),
        Err(SuperposeError::LengthMismatch {
            what: "weights",
            expected: 2,
            found: 1
        })
    );
    let nan = [[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]];
    assert_eq!(
        superpose(&a, &nan, None),
        Err(SuperposeError::NonFinite {
            what: "fixed",
            index: 1
        })
    );
    assert_eq!(
        superposed_rmsd(&nan, &a, None),
        Err(SuperposeError::NonFinite {
            what: "moving",
            index: 1
        })
    );
    assert_eq!(
        rmsd_with(
            &RigidTransform::IDENTITY,
            &a,
            &a,
            Some(&[f64::INFINITY, 1.0])
        ),
        Err(SuperposeError::NonFinite {
            what: "weights",
            index: 0
        })
    );
    let mut kept = [true; 2];
    assert_eq!(
        superpose_trimmed(
            &a,
            &a,
            None,
            Trim {
                cutoff: -1.0,
                cycles: 1
            },
            &mut kept
        ),
        Err(SuperposeError::BadCutoff { cutoff: -1.0 })
    );
    let mut short = [true; 1];
    assert!(matches!(
        superpose_trimmed(
            &a,
            &a,
            None,
            Trim {
                cutoff: 2.0,
                cycles: 1
            },
            &mut short
        ),
        Err(SuperposeError::LengthMismatch { what: "kept", .. })
    ));
    // Messages name the problem.
    let e = superpose(&a, &b, None).unwrap_err().to_string();
    assert!(
        e.contains("fixed has 1 entries") && e.contains("2 points"),
        "{e}"
    );
}

// ---- Batch paths (rotgpu::superpose_cpu) against pairwise rotcore fits ----

/// F frames of N atoms: one structure, each frame turned, shifted and jiggled.
fn trajectory(rng: &mut Rng, frames: usize, atoms: usize, noise: f64) -> Vec<[f32; 3]> {
    let base: Vec<[f64; 3]> = (0..atoms).map(|_| rng.point(20.0)).collect();
    let mut out = Vec::with_capacity(frames * atoms);
    for _ in 0..frames {
        let q = rng.rotation();
        let t = Vec3::from_array(rng.point(40.0));
        let amp = noise * (0.2 + rng.uniform().abs());
        for p in &base {
            let e = rng.point(amp);
            let y = q.rotate(Vec3::from_array(*p)) + t;
            #[allow(clippy::cast_possible_truncation)]
            out.push([
                (y.x + e[0]) as f32,
                (y.y + e[1]) as f32,
                (y.z + e[2]) as f32,
            ]);
        }
    }
    out
}

#[test]
fn trajectory_fits_match_pairwise_fits() {
    use rotgpu::superpose_cpu::{align_trajectory, fit_trajectory};
    let mut rng = Rng(20);
    let (f, n) = (12, 1337);
    let frames = trajectory(&mut rng, f, n, 1.0);
    let reference = frames[3 * n..4 * n].to_vec();
    let w: Vec<f32> = (0..n)
        .map(|i| {
            if i % 5 == 0 {
                0.0
            } else {
                1.0 + (i % 3) as f32
            }
        })
        .collect();
    let mut worst: f64 = 0.0;
    for weights in [None, Some(&w[..])] {
        let fits = fit_trajectory(&frames, n, &reference, weights).unwrap();
        let mut moved = frames.clone();
        let aligned = align_trajectory(&mut moved, n, &reference, weights).unwrap();
        assert_eq!(fits, aligned);
        for (k, fit) in fits.iter().enumerate() {
            let frame = &frames[k * n..(k + 1) * n];
            let pair = superpose(frame, &reference, weights).unwrap();
            let d = (fit.rmsd - f64::from(pair.rmsd)).abs();
            worst = worst.max(d);
            assert!(d < 1e-4, "frame {k}: {} vs {}", fit.rmsd, pair.rmsd);
            assert!(
                fit.transform
                    .rotation
                    .angle_to(&pair.transform.rotation.cast())
                    < 1e-4
            );
            // The moved frame sits on the reference with the fitted RMSD.
            let after = rmsd_with(
                &RigidTransform::IDENTITY,
                &moved[k * n..(k + 1) * n],
                &reference,
                weights,
            )
            .unwrap();
            assert!((f64::from(after) - fit.rmsd).abs() < 1e-4, "frame {k}");
        }
        assert!(
            fits[3].rmsd < 1e-5,
            "the reference onto itself: {}",
            fits[3].rmsd
        );
    }
    println!("largest |trajectory RMSD - pairwise f64 fit|: {worst:e} Å");
}

#[test]
fn rmsd_matrix_matches_pairwise_fits() {
    use rotgpu::superpose_cpu::rmsd_matrix;
    let mut rng = Rng(21);
    let (f, n) = (9, 3341);
    let mut frames = trajectory(&mut rng, f, n, 2.0);
    // Frame 8 repeats frame 2 exactly: their RMSD is zero to rounding.
    let copy = frames[2 * n..3 * n].to_vec();
    frames[8 * n..].copy_from_slice(&copy);
    let w: Vec<f32> = (0..n).map(|i| 1.0 + (i % 7) as f32).collect();
    let mut worst: f64 = 0.0;
    for weights in [None, Some(&w[..])] {
        let m = rmsd_matrix(&frames, n, weights).unwrap();
        assert_eq!(m.frames(), f);
        for i in 0..f {
            assert_eq!(m.get(i, i), 0.0);
            for j in 0..f {
                assert_eq!(m.get(i, j), m.get(j, i));
                if i < j {
                    let (a, b) = (&frames[i * n..(i + 1) * n], &frames[j * n..(j + 1) * n]);
                    let r = f64::from(superposed_rmsd(a, b, weights).unwrap());
                    let d = (m.get(i, j) - r).abs();
                    worst = worst.max(d);
                    assert!(d < 1e-4, "({i}, {j}): {} vs {r}", m.get(i, j));
                }
            }
        }
        assert!(m.get(2, 8) < 1e-5, "{}", m.get(2, 8));
    }
    println!("largest |matrix RMSD - pairwise f64 fit|: {worst:e} Å");
}

#[test]
fn batch_errors_name_the_problem() {
    use rotgpu::superpose_cpu::{fit_trajectory, rmsd_matrix};
    use rotgpu::GpuError;
    let frames = vec![[0.0f32; 3]; 10];
    assert!(matches!(
        rmsd_matrix(&frames, 3, None),
        Err(GpuError::LengthMismatch { got: 10, .. })
    ));
    assert!(matches!(
        fit_trajectory(&frames, 5, &frames[..4], None),
        Err(GpuError::LengthMismatch {
            what: "reference",
            expected: 5,
            got: 4
        })
    ));
    let mut bad = frames.clone();
    bad[7][1] = f32::NAN;
    assert!(matches!(
        rmsd_matrix(&bad, 5, None),
        Err(GpuError::NonFinite {
            frame: 1,
            atom: 2,
            ..
        })
    ));
    assert!(matches!(
        rmsd_matrix(&frames, 5, Some(&[0.0; 5])),
        Err(GpuError::Superpose(SuperposeError::ZeroWeight))
    ));
    assert!(matches!(
        rmsd_matrix(&frames, 0, None),
        Err(GpuError::Superpose(SuperposeError::Empty))
    ));
}

// ---- The `rot` commands end to end on multi-model, multi-chain files ----

mod cli {
    use super::{kabsch, Rng};
    use rotcore::{Quaternion, Vec3};
    use std::path::{Path, PathBuf};

    fn rot(args: &[&str]) -> (i32, String, String) {
        super::common::rot(args, "")
    }

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rot-superpose-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    const NAMES: [(&str, &str); 6] = [
        ("N", "N"),
        ("CA", "C"),
        ("C", "C"),
        ("O", "O"),
        ("CB", "C"),
        ("H", "H"),
    ];

    /// One atom: (chain, resnum, name, element, xyz).
    type Rec = (char, i32, &'static str, &'static str, [f64; 3]);

    /// A two-chain "protein": chain A 12 residues, chain B 8.
    fn protein(rng: &mut Rng) -> Vec<Rec> {
        let mut out = Vec::new();
        for (chain, len) in [('A', 12), ('B', 8)] {
            for r in 1..=len {
                for (name, el) in NAMES {
                    let base = [
                        f64::from(r) * 3.8,
                        if chain == 'A' { 0.0 } else { 10.0 },
                        0.0,
                    ];
                    let e = rng.point(1.5);
                    out.push((
                        chain,
                        r,
                        name,
                        el,
                        [base[0] + e[0], base[1] + e[1], base[2] + e[2]],
                    ));
                }
            }
        }
        out
    }

    /// `q x + t` plus noise for every atom.
    fn moved(
        atoms: &[Rec],
        rng: &mut Rng,
        q: &Quaternion<f64>,
        t: Vec3<f64>,
        noise: f64,
    ) -> Vec<Rec> {
        atoms
            .iter()
            .map(|&(c, r, n, e, p)| {
                let y = q.rotate(Vec3::from_array(p)) + t;
                let d = rng.point(noise);
                (c, r, n, e, [y.x + d[0], y.y + d[1], y.z + d[2]])
            })
            .collect()
    }

    fn pdb_line(serial: usize, rec: &Rec) -> String {
        let (c, r, n, e, p) = rec;
        let name = if n.len() < 4 {
            format!(" {n:<3}")
        } else {
            (*n).to_owned()
        };
        format!(
            "ATOM  {serial:>5} {name} ALA {c}{r:>4}    {:>8.3}{:>8.3}{:>8.3}  1.00 10.00          {e:>2}  \n",
            p[0], p[1], p[2]
        )
    }

    fn pdb(models: &[Vec<Rec>]) -> String {
        let mut s = String::from("HEADER    SUPERPOSE TEST\nREMARK   1 KEPT AS IT IS\n");
        for (k, m) in models.iter().enumerate() {
            if models.len() > 1 {
                s.push_str(&format!("MODEL     {:>4}\n", k + 1));
            }
            for (i, a) in m.iter().enumerate() {
                s.push_str(&pdb_line(i + 1, a));
            }
            s.push_str("TER\n");
            if models.len() > 1 {
                s.push_str("ENDMDL\n");
            }
        }
        s.push_str("END\n");
        s
    }

    fn cif(models: &[Vec<Rec>]) -> String {
        let mut s = String::from(
            "data_test\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n\
             _atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n\
             _atom_site.label_asym_id\n_atom_site.label_seq_id\n_atom_site.pdbx_PDB_ins_code\n\
             _atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n\
             _atom_site.auth_seq_id\n_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n",
        );
        let mut id = 1;
        for (k, m) in models.iter().enumerate() {
            for (c, r, n, e, p) in m {
                s.push_str(&format!(
                    "ATOM {id} {e} {n} . ALA {c} {r} ? {:.3} {:.3} {:.3} {r} {c} {}\n",
                    p[0],
                    p[1],
                    p[2],
                    k + 1
                ));
                id += 1;
            }
        }
        s
    }

    /// The atoms named `name` (all when None), as f64 at the written precision.
    fn select(atoms: &[Rec], names: Option<&[&str]>) -> Vec<[f64; 3]> {
        atoms
            .iter()
            .filter(|a| names.is_none_or(|n| n.contains(&a.2)))
            .map(|a| a.4.map(|x| (x * 1000.0).round() / 1000.0))
            .collect()
    }

    fn json_number(s: &str, key: &str) -> f64 {
        let i = s
            .find(&format!("\"{key}\": "))
            .unwrap_or_else(|| panic!("{key} in {s}"));
        let rest = &s[i + key.len() + 4..];
        let end = rest.find([',', '}', ']']).unwrap();
        rest[..end].trim().parse().unwrap()
    }

    fn write(d: &Path, name: &str, text: &str) -> String {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    }

    #[test]
    fn pair_fit_matches_the_reference_and_writes_the_moved_file() {
        let d = tmpdir("pair");
        let mut rng = Rng(40);
        let a = protein(&mut rng);
        let q = rng.rotation();
        let b = moved(&a, &mut rng, &q, Vec3::new(5.0, -3.0, 12.0), 0.4);
        // MOVING has two models (the second one displaced); FIXED one.
        let a2 = moved(
            &a,
            &mut rng,
            &Quaternion::IDENTITY,
            Vec3::new(1.0, 0.0, 0.0),
            0.0,
        );
        let mp = write(&d, "moving.pdb", &pdb(&[a.clone(), a2]));
        let fp = write(&d, "fixed.cif", &cif(std::slice::from_ref(&b)));
        let (ma, fb) = (select(&a, Some(&["CA"])), select(&b, Some(&["CA"])));
        let (_, _, want) = kabsch(&ma, &fb, None);
        let out = d.join("moved.pdb").display().to_string();
        let (code, stdout, stderr) = rot(&["superpose", &mp, &fp, "--json", "-o", &out]);
        assert_eq!(code, 0, "{stderr}");
        let rmsd = json_number(&stdout, "rmsd");
        assert!((rmsd - want).abs() < 1e-9, "{rmsd} vs {want}");
        assert_eq!(json_number(&stdout, "atoms"), 20.0);
        assert_eq!(json_number(&stdout, "kept"), 20.0);
        assert!(stdout.contains("\"rotation\": {\"quat\": [") && stdout.contains("\"matrix\": [["));
        assert!(stdout.contains("\"translation\": ["));
        // The moved file: CA of model 1 lands on FIXED with that RMSD; every
        // line but the coordinates is kept.
        let text = std::fs::read_to_string(&out).unwrap();
        let orig = std::fs::read_to_string(&mp).unwrap();
        assert_eq!(text.lines().count(), orig.lines().count());
        let mut moved_ca = Vec::new();
        let mut in_model_1 = true;
        for (l, o) in text.lines().zip(orig.lines()) {
            if l.starts_with("ATOM") {
                assert_eq!(&l[..30], &o[..30]);
                assert_eq!(&l[54..], &o[54..]);
                if in_model_1 && &l[12..16] == " CA " {
                    let f = |a: usize| l[a..a + 8].trim().parse::<f64>().unwrap();
                    moved_ca.push([f(30), f(38), f(46)]);
                }
            } else {
                assert_eq!(l, o);
                if l.starts_with("ENDMDL") {
                    in_model_1 = false;
                }
            }
        }
        let s: f64 = moved_ca
            .iter()
            .zip(&fb)
            .map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).powi(2)).sum::<f64>())
            .sum();
        assert!(((s / 20.0).sqrt() - want).abs() < 2e-3);

        // Text output names the RMSD, the atoms and the transform.
        let (code, stdout, _) = rot(&["superpose", &mp, &fp]);
        assert_eq!(code, 0);
        assert!(
            stdout.contains(&format!("RMSD {want:.4} Å over 20 atoms")),
            "{stdout}"
        );
        assert!(stdout.contains("quaternion (λ μ ν ρ)"));

        // Fit on CA, score on heavy atoms: the reference transform applied to heavy atoms.
        let (code, stdout, stderr) = rot(&[
            "superpose",
            &mp,
            &fp,
            "--fit-on",
            "ca",
            "--score-on",
            "heavy",
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let (r, t, _) = kabsch(&ma, &fb, None);
        let heavy = ["N", "CA", "C", "O", "CB"];
        let (ha, hb) = (select(&a, Some(&heavy)), select(&b, Some(&heavy)));
        let want_heavy = super::ref_rmsd(&r, &t, &ha, &hb, None);
        assert!((json_number(&stdout, "rmsd") - want_heavy).abs() < 1e-9);
        assert_eq!(json_number(&stdout, "atoms"), 100.0);

        // Mass weights over the backbone.
        let (code, stdout, _) = rot(&[
            "superpose",
            &mp,
            &fp,
            "--select",
            "backbone",
            "--weights",
            "mass",
            "--json",
        ]);
        assert_eq!(code, 0);
        let bb = ["N", "CA", "C", "O"];
        let mass = |n: &str| match n {
            "N" => 14.007,
            "O" => 15.999,
            _ => 12.011,
        };
        let w: Vec<f64> = a
            .iter()
            .filter(|x| bb.contains(&x.2))
            .map(|x| mass(x.2))
            .collect();
        let (_, _, want_bb) = kabsch(&select(&a, Some(&bb)), &select(&b, Some(&bb)), Some(&w));
        assert!((json_number(&stdout, "rmsd") - want_bb).abs() < 1e-9);

        // The second model of MOVING is the first shifted: same RMSD.
        let (code, stdout, _) = rot(&["superpose", &mp, &fp, "--model-moving", "2", "--json"]);
        assert_eq!(code, 0);
        assert!((json_number(&stdout, "rmsd") - want).abs() < 1e-9);
        let (code, _, stderr) = rot(&["superpose", &mp, &fp, "--model-moving", "7"]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("no model 7") && stderr.contains("models 1, 2"),
            "{stderr}"
        );
    }

    #[test]
    fn trimming_reports_the_kept_atoms() {
        let d = tmpdir("trim");
        let mut rng = Rng(41);
        let a = protein(&mut rng);
        let q = rng.rotation();
        let mut b = moved(&a, &mut rng, &q, Vec3::new(0.0, 2.0, 0.0), 0.2);
        for atom in b.iter_mut().filter(|x| x.2 == "CA" && x.1 % 5 == 0) {
            atom.4[0] += 9.0;
        }
        let mp = write(&d, "a.pdb", &pdb(std::slice::from_ref(&a)));
        let fp = write(&d, "b.pdb", &pdb(&[b.clone()]));
        let (code, stdout, stderr) = rot(&[
            "superpose",
            &mp,
            &fp,
            "--trim",
            "2",
            "--cycles",
            "5",
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let kept = json_number(&stdout, "kept");
        assert_eq!(kept, json_number(&stdout, "atoms"));
        assert_eq!(kept, 17.0, "{stdout}"); // A/5, A/10 and B/5 are gone
        let (ma, fb) = (select(&a, Some(&["CA"])), select(&b, Some(&["CA"])));
        let (_, _, plain) = kabsch(&ma, &fb, None);
        assert!(json_number(&stdout, "rmsd") < plain / 3.0);
        let (code, _, stderr) = rot(&["superpose", &mp, &fp, "--cycles", "3"]);
        assert_eq!(code, 2, "--cycles needs --trim: {stderr}");
    }

    #[test]
    fn ensemble_and_matrix_match_pairwise_fits() {
        let d = tmpdir("ensemble");
        let mut rng = Rng(42);
        let a = protein(&mut rng);
        let models: Vec<Vec<_>> = (0..5)
            .map(|k| {
                let q = rng.rotation();
                moved(
                    &a,
                    &mut rng,
                    &q,
                    Vec3::new(f64::from(k) * 3.0, 1.0, -2.0),
                    0.3 + 0.2 * f64::from(k),
                )
            })
            .collect();
        for (name, text) in [("ens.pdb", pdb(&models)), ("ens.cif", cif(&models))] {
            let p = write(&d, name, &text);
            let (code, stdout, stderr) =
                rot(&["superpose", "--ensemble", &p, "--reference", "2", "--json"]);
            assert_eq!(code, 0, "{stderr}");
            assert!(
                stdout.starts_with("{\"reference\": 2, \"models\": [{\"model\": 1, \"rmsd\": "),
                "{stdout}"
            );
            let reference = select(&models[1], Some(&["CA"]));
            for (k, m) in models.iter().enumerate() {
                let (_, _, want) = kabsch(&select(m, Some(&["CA"])), &reference, None);
                let key = format!("{{\"model\": {}, \"rmsd\": ", k + 1);
                let at = stdout.find(&key).unwrap() + key.len();
                let got: f64 = stdout[at..].split(',').next().unwrap().parse().unwrap();
                assert!(
                    (got - want).abs() < 1e-4,
                    "model {}: {got} vs {want}",
                    k + 1
                );
            }
            assert!(stdout.contains("\"atoms\": 20}"));
            let (code, gpu, stderr) = rot(&[
                "superpose",
                "--ensemble",
                &p,
                "--reference",
                "2",
                "--json",
                "--device",
                "gpu",
            ]);
            if code == 0 {
                // The device path sums in f32 on the device (no f64 rescoring of
                // near-perfect fits), so it is held to 1e-2 Å here.
                for k in 1..=5 {
                    let key = format!("{{\"model\": {k}, \"rmsd\": ");
                    let get = |s: &str| -> f64 {
                        let at = s.find(&key).unwrap() + key.len();
                        s[at..].split(',').next().unwrap().parse().unwrap()
                    };
                    assert!(
                        (get(&gpu) - get(&stdout)).abs() < 1e-2,
                        "model {k}: {gpu} vs {stdout}"
                    );
                }
            } else {
                assert!(
                    stderr.contains("--device gpu") && std::env::var("CI").is_err(),
                    "{stderr}"
                );
            }
            // -o: every model moved onto model 2.
            let out = d.join(format!("aligned-{name}")).display().to_string();
            let (code, _, stderr) = rot(&[
                "superpose",
                "--ensemble",
                &p,
                "--reference",
                "2",
                "-o",
                &out,
            ]);
            assert_eq!(code, 0, "{stderr}");
            let (code, stdout, _) = rot(&["rmsd-matrix", &out, "--json"]);
            assert_eq!(code, 0);
            assert!(stdout.starts_with("{\"models\": [1, 2, 3, 4, 5], \"atoms\": 20, \"rmsd\": [["));
            // The all-pairs matrix against pairwise reference fits.
            let (code, stdout, stderr) = rot(&["rmsd-matrix", &p, "--json", "--select", "heavy"]);
            assert_eq!(code, 0, "{stderr}");
            let rows = &stdout[stdout.find("\"rmsd\": [").unwrap() + 9..];
            let heavy = ["N", "CA", "C", "O", "CB"];
            for (i, row) in rows.split("], [").enumerate().take(5) {
                let vals: Vec<f64> = row
                    .trim_matches(|c| c == '[' || c == ']' || c == '}' || c == '\n')
                    .split(", ")
                    .map(|v| v.parse().unwrap())
                    .collect();
                assert_eq!(vals.len(), 5);
                for (j, v) in vals.iter().enumerate() {
                    let (_, _, want) = kabsch(
                        &select(&models[i], Some(&heavy)),
                        &select(&models[j], Some(&heavy)),
                        None,
                    );
                    assert!((v - want).abs() < 1e-4, "({i}, {j}) {v} vs {want}");
                }
            }
        }
        // CSV and PNG.
        let p = write(&d, "ens2.pdb", &pdb(&models));
        let (csv, png) = (d.join("m.csv"), d.join("m.png"));
        let (code, stdout, stderr) = rot(&[
            "rmsd-matrix",
            &p,
            "--csv",
            &csv.display().to_string(),
            "--png",
            &png.display().to_string(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("5 models"));
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(text.lines().next(), Some("model,1,2,3,4,5"));
        assert_eq!(text.lines().count(), 6);
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // Every device gives the same matrix (to the f32 sums); without a
        // GPU, --device gpu is an error that says so (and fails under CI).
        let (code, cpu, _) = rot(&["rmsd-matrix", &p, "--device", "cpu", "--json"]);
        assert_eq!(code, 0);
        let numbers = |s: &str| -> Vec<f64> {
            s[s.find("\"rmsd\"").unwrap()..]
                .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                .filter_map(|t| t.parse().ok())
                .collect()
        };
        for dev in ["auto", "gpu"] {
            let (code, out, stderr) = rot(&["rmsd-matrix", &p, "--device", dev, "--json"]);
            if code == 0 {
                let (a, b) = (numbers(&cpu), numbers(&out));
                assert_eq!(a.len(), 25);
                assert_eq!(a.len(), b.len());
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() < 1e-4, "{dev}: {x} vs {y}");
                }
            } else {
                assert_eq!(code, 1, "{stderr}");
                assert!(stderr.contains("--device gpu"), "{stderr}");
                assert!(std::env::var("CI").is_err(), "no GPU under CI: {stderr}");
            }
        }
        let (code, _, stderr) = rot(&["rmsd-matrix", &p, "--device", "gpu", "--weights", "mass"]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("weighted fits run on the CPU only"),
            "{stderr}"
        );
    }

    #[test]
    fn mismatched_atom_sets_are_errors_naming_what_is_missing() {
        let d = tmpdir("mismatch");
        let mut rng = Rng(43);
        let a = protein(&mut rng);
        let other: Vec<_> = a
            .iter()
            .map(|&(c, r, n, e, p)| (if c == 'A' { 'Y' } else { 'Z' }, r, n, e, p))
            .collect();
        let mp = write(&d, "a.pdb", &pdb(std::slice::from_ref(&a)));
        let fp = write(&d, "z.pdb", &pdb(&[other]));
        let (code, _, stderr) = rot(&["superpose", &mp, &fp]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("no fit atoms (ca) pair up")
                && stderr.contains("A/1 CA")
                && stderr.contains("Y/1 CA"),
            "{stderr}"
        );
        // A duplicate atom (same altloc) is ambiguous.
        let mut dup = a.clone();
        dup.push(a[1]);
        let dp = write(&d, "dup.pdb", &pdb(&[dup]));
        let (code, _, stderr) = rot(&["superpose", &dp, &mp]);
        assert_eq!(code, 2);
        assert!(stderr.contains("A/1 CA appears twice"), "{stderr}");
        // Partly paired: a warning names the unpaired, the fit goes on.
        let fewer: Vec<_> = a.iter().filter(|x| x.0 == 'A').copied().collect();
        let fewer_path = write(&d, "fewer.pdb", &pdb(&[fewer]));
        let (code, stdout, stderr) = rot(&["superpose", &mp, &fewer_path, "--json"]);
        assert_eq!(code, 0);
        assert!(
            stderr.contains("8 of") && stderr.contains("B/1 CA"),
            "{stderr}"
        );
        assert_eq!(json_number(&stdout, "atoms"), 12.0);
        let (code, _, stderr) = rot(&["superpose", &mp]);
        assert_eq!(code, 2, "{stderr}");
        let (code, _, stderr) = rot(&[
            "superpose",
            "--ensemble",
            &mp,
            "--device",
            "gpu",
            "--weights",
            "mass",
        ]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("weighted fits run on the CPU only"),
            "{stderr}"
        );
    }
}
