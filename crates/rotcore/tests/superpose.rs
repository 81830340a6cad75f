//! Superposition against an independent f64 reference: Kabsch through the
//! singular value decomposition of nalgebra (`testkit::kabsch`: centroids,
//! H = Σ w x̃ ỹᵀ, R = V diag(1, 1, sign det(V Uᵀ)) Uᵀ, RMSD evaluated point
//! by point).

use rotcore::{
    determined, rmsd_with, superpose, superpose_determined, superpose_trimmed, superposed_rmsd,
    weight_unit, Correlation, Point3, Quaternion, RigidTransform, Solver, SuperposeError, Trim,
    Vec3,
};
use testkit::nalgebra::{Matrix3 as NMatrix3, Vector3};
use testkit::{kabsch, ref_rmsd, scatter_eigenvalues, SplitMix64 as Rng};

/// Random rotations from the shared generator.
trait Rotations {
    fn rotation(&mut self) -> Quaternion<f64>;
}

impl Rotations for Rng {
    fn rotation(&mut self) -> Quaternion<f64> {
        Quaternion::try_from_unnormalized(self.unit(), self.unit(), self.unit(), self.unit())
            .expect("non-zero")
    }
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
            .map(|i| if i % 10 == 0 { 0.0 } else { 1.5 + rng.unit() })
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

/// The weights' scale changes no fit: weights times 2⁻¹⁰⁷⁴…2¹⁰²³ (and
/// non-powers of two) give the unit-weight reference's rotation and RMSD,
/// and the weight sum in the caller's units. Before the weights were
/// divided by their `weight_unit`, 1e-200 gave a half-turn and RMSD 9.8
/// and 1e308 a NaN RMSD.
#[test]
fn weights_of_any_scale_fit_alike() {
    let mut rng = Rng(41);
    let q = rng.rotation();
    let (moving, fixed) = make_pair(&mut rng, 50, &q, Vec3::new(1.0, 2.0, -3.0), 0.1);
    let shape: Vec<f64> = (0..50).map(|_| 0.5 + rng.unit().abs()).collect();
    let top = shape.iter().copied().fold(0.0, f64::max);
    for scale in [
        1e-320,
        1e-300,
        1e-200,
        1e-30,
        1.0,
        7.0,
        1e30,
        1e150,
        1e300,
        f64::MAX / top,
    ] {
        let w: Vec<f64> = shape.iter().map(|v| v * scale).collect();
        // The reference on the weights as stored (subnormal ones carry
        // few digits), brought near 1 for the SVD's sums.
        let big = w.iter().copied().fold(0.0, f64::max);
        let near_one: Vec<f64> = w.iter().map(|v| v / big).collect();
        let (r, _, want) = kabsch(&moving, &fixed, Some(&near_one));
        let fit = superpose(&moving, &fixed, Some(&w)).unwrap();
        assert!(
            (fit.rmsd - want).abs() < 1e-9 * want,
            "{scale}: {} vs {want}",
            fit.rmsd
        );
        assert!(
            (to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-9,
            "{scale}"
        );
        let sum: f64 = w.iter().sum();
        if sum.is_finite() {
            assert!((fit.weight_sum - sum).abs() <= 1e-12 * sum, "{scale}");
        } else {
            assert_eq!(fit.weight_sum, f64::INFINITY); // as Σ w in f64
        }
        let score = superposed_rmsd(&moving, &fixed, Some(&w)).unwrap();
        assert!((score - want).abs() < 1e-9 * want, "{scale}");
        let again = rmsd_with(&fit.transform, &moving, &fixed, Some(&w)).unwrap();
        assert!((again - want).abs() < 1e-9 * want, "{scale}");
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

/// The share of the centred points' spread off their best line (the
/// smaller eigenvalues of the scatter matrix Σ d dᵀ, by nalgebra), as an
/// RMS ratio: the reference for [`determined`]'s collinearity test.
fn off_line(p: &[[f64; 3]]) -> f64 {
    let e = scatter_eigenvalues(p);
    ((e[0] + e[1]) / (e[0] + e[1] + e[2])).sqrt()
}

#[test]
fn determined_refuses_fewer_than_three_points_and_lines_as_the_reference() {
    let mut rng = Rng(31);
    for noise in [0.0, 1e-6, 1e-5, 0.05, 1.0] {
        let dir = Vec3::from_array(rng.point(1.0)).try_normalize().unwrap();
        let base = Vec3::from_array(rng.point(30.0));
        let p: Vec<[f64; 3]> = (0..20)
            .map(|_| {
                let along = dir * (rng.unit() * 40.0 - 20.0);
                (base + along + Vec3::from_array(rng.point(noise))).to_array()
            })
            .collect();
        let line = off_line(&p) <= 1e-3;
        assert_eq!(line, noise <= 1e-5, "noise {noise}: {}", off_line(&p));
        let want = if line {
            Err(SuperposeError::Undetermined {
                count: 20,
                collinear: true,
            })
        } else {
            Ok(())
        };
        assert_eq!(determined(&p, None), want, "noise {noise}");
        let p32: Vec<[f32; 3]> = p.iter().map(|x| x.map(|v| v as f32)).collect();
        assert_eq!(determined(&p32, None), want, "f32, noise {noise}");
        // One point off the line decides it, unless its weight is zero.
        let mut q = p.clone();
        q.push((base + Vec3::from_array(rng.point(1.0)) * 20.0).to_array());
        let mut w = vec![1.0; 21];
        assert_eq!(determined(&q, Some(&w)), Ok(()));
        w[20] = 0.0;
        assert_eq!(determined(&q, Some(&w)), want, "weight 0, noise {noise}");
    }
    for n in 0..3 {
        let p: Vec<[f64; 3]> = (0..n).map(|_| rng.point(10.0)).collect();
        let e = determined(&p, None).unwrap_err();
        assert_eq!(
            e,
            SuperposeError::Undetermined {
                count: n,
                collinear: false
            }
        );
        let noun = if n == 1 { "point" } else { "points" };
        assert!(
            e.to_string().starts_with(&format!("only {n} {noun}; ")),
            "{e}"
        );
    }
    // Weights are checked as for a fit.
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    assert!(matches!(
        determined(&tri, Some(&[1.0, -1.0, 1.0])),
        Err(SuperposeError::NegativeWeight { index: 1, .. })
    ));
    assert!(matches!(
        determined(&tri, Some(&[1.0])),
        Err(SuperposeError::LengthMismatch { .. })
    ));
}

/// A set of `n` points of a random kind for the determinacy property:
/// a cloud, a plane or a line with noise from far below to far above the
/// rule's 1e-3 (RMS), a line at the rule's threshold to a few digits, a
/// line with one point off it, or one point repeated; at any scale, far
/// from the origin or not.
fn determinacy_set(rng: &mut Rng, n: usize) -> Vec<[f64; 3]> {
    let scale = 10f64.powf(6.0 * rng.next_f64() - 3.0);
    let far = 1e4 * scale * rng.next_f64();
    let origin = Vec3::from_array(rng.point(far));
    let dir = Vec3::from_array(rng.point(1.0)).try_normalize().unwrap();
    let across = dir
        .cross(Vec3::from_array(rng.point(1.0)))
        .try_normalize()
        .unwrap();
    let noise = 20.0 * 10f64.powf(5.0 * rng.next_f64() - 5.0);
    let kind = rng.below(6);
    let mut p: Vec<Vec3<f64>> = (0..n)
        .map(|i| {
            let t = rng.unit() * 20.0;
            match kind {
                0 => Vec3::from_array(rng.point(20.0)),
                1 => {
                    dir * t
                        + across * (rng.unit() * 20.0)
                        + dir.cross(across) * (rng.unit() * noise)
                }
                2 | 3 => dir * t + Vec3::from_array(rng.point(noise)),
                // Off the line by ±c, c² = 1e-6 (1 ± δ) of the spread along it.
                4 => dir * t + across * if i % 2 == 0 { 1.0 } else { -1.0 },
                _ => Vec3::from_array(rng.point(noise * 1e-9)),
            }
        })
        .collect();
    if kind == 4 && n > 1 {
        let mean = p.iter().fold(Vec3::ZERO, |s, x| s + *x) * (1.0 / n as f64);
        let along: f64 = p.iter().map(|x| (*x - mean).dot(dir).powi(2)).sum();
        let off: f64 = p.iter().map(|x| (*x - mean).dot(across).powi(2)).sum();
        let delta = 10f64.powf(-1.0 - 7.0 * rng.next_f64()) * rng.unit().signum();
        let c = (1e-6 * (1.0 + delta) * along / off).sqrt();
        for x in &mut p {
            *x = mean + dir * (*x - mean).dot(dir) + across * ((*x - mean).dot(across) * c);
        }
    }
    if kind == 3 && n > 0 {
        let i = rng.below(n);
        p[i] += Vec3::from_array(rng.point(5.0));
    }
    p.iter().map(|x| (origin + *x * scale).to_array()).collect()
}

#[test]
fn superpose_determined_gives_determined_verdicts_and_the_same_fit() {
    let mut rng = Rng(1219);
    let mut certified = 0;
    for case in 0..3000 {
        let n = if case % 3 == 0 {
            rng.below(9)
        } else {
            1 + rng.below(4000)
        };
        let mut moving = determinacy_set(&mut rng, n);
        let fixed = determinacy_set(&mut rng, n);
        if n > 0 && rng.below(40) == 0 {
            moving[rng.below(n)][rng.below(3)] = f64::NAN;
        }
        let w: Option<Vec<f64>> = (rng.below(4) == 0).then(|| {
            (0..n)
                .map(|_| {
                    if rng.below(3) == 0 {
                        0.0
                    } else {
                        rng.next_f64()
                    }
                })
                .collect()
        });
        let want = superpose(&moving, &fixed, w.as_deref());
        match superpose_determined(&moving, &fixed, w.as_deref()) {
            Ok((fit, verdicts)) => {
                assert_eq!(Ok(fit), want, "case {case}");
                let reference = [&moving, &fixed].map(|p| determined(p, w.as_deref()));
                assert_eq!(verdicts, reference, "case {case}, n {n}");
                certified += usize::from(n > 1000 && verdicts == [Ok(()), Ok(())]);
            }
            Err(e) => assert_eq!(Err(e), want, "case {case}"),
        }
        // f32 input: the same rule on the same (rounded) points.
        let m32: Vec<[f32; 3]> = moving.iter().map(|x| x.map(|v| v as f32)).collect();
        let f32s: Vec<[f32; 3]> = fixed.iter().map(|x| x.map(|v| v as f32)).collect();
        if let Ok((_, verdicts)) = superpose_determined(&m32, &f32s, None) {
            assert_eq!(
                verdicts,
                [determined(&m32, None), determined(&f32s, None)],
                "f32 case {case}"
            );
        }
    }
    assert!(certified > 100, "{certified} large determined pairs");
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
fn sets_far_from_the_origin_match_the_reference() {
    // Coordinates 1e3 Å out, f64 and f32 (the reference in f64 from the
    // f32 values): the sums about the first pair keep their digits
    // whatever the length (the vector loop's start, its whole steps and
    // the pairs after them). The f32 results are the f64 ones rounded.
    let mut rng = Rng(13);
    for n in (3..=30).chain([257, 3341]) {
        let q = rng.rotation();
        let offset = Vec3::new(1e3, -1e3, 5e2);
        let (mut moving, mut fixed) = make_pair(&mut rng, n, &q, offset, 0.4);
        for p in moving.iter_mut().chain(&mut fixed) {
            // f32-representable, so both types fit the same sets.
            #[allow(clippy::cast_possible_truncation)]
            let rounded = p.map(|c| f64::from((c - 1e3) as f32));
            *p = rounded;
        }
        let (r, _, rmsd) = kabsch(&moving, &fixed, None);
        let fit = superpose(&moving, &fixed, None).unwrap();
        assert!(
            (fit.rmsd - rmsd).abs() < 1e-9,
            "n {n}: {} vs {rmsd}",
            fit.rmsd
        );
        assert!((to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-9);
        let fast = superposed_rmsd(&moving, &fixed, None).unwrap();
        assert!((fast - rmsd).abs() < 1e-9, "n {n}");
        #[allow(clippy::cast_possible_truncation)]
        let f =
            |v: &[[f64; 3]]| -> Vec<[f32; 3]> { v.iter().map(|p| p.map(|c| c as f32)).collect() };
        let fit32 = superpose(&f(&moving), &f(&fixed), None).unwrap();
        #[allow(clippy::cast_possible_truncation)]
        let rounded = rmsd as f32;
        assert!(
            (fit32.rmsd - rounded).abs() <= f32::EPSILON * rounded,
            "n {n}"
        );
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

// ---- The correlation-matrix interface against sums formed here -----------

/// M, G and W of a weighted pair, formed here from the points: centroids,
/// M = Σ w x̃ ỹᵀ, G = Σ w (|x̃|² + |ỹ|²), W = Σ w.
fn correlation(moving: &[[f64; 3]], fixed: &[[f64; 3]], w: &[f64]) -> Correlation {
    let total: f64 = w.iter().sum();
    let centre = |s: &[[f64; 3]]| {
        [0, 1, 2].map(|a| s.iter().zip(w).map(|(p, w)| w * p[a]).sum::<f64>() / total)
    };
    let (cx, cy) = (centre(moving), centre(fixed));
    let mut m = [[0.0; 3]; 3];
    let mut inner = 0.0;
    for ((x, y), w) in moving.iter().zip(fixed).zip(w) {
        let xt = [0, 1, 2].map(|a| x[a] - cx[a]);
        let yt = [0, 1, 2].map(|a| y[a] - cy[a]);
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] += w * xt[a] * yt[b];
            }
            inner += w * (xt[a] * xt[a] + yt[a] * yt[a]);
        }
    }
    Correlation {
        m,
        inner,
        weight_sum: total,
    }
}

#[test]
fn correlation_solutions_match_the_svd_reference() {
    let mut rng = Rng(30);
    for (n, noise) in [(5, 0.3), (40, 1.0), (200, 0.05), (12, 3.0)] {
        for _ in 0..10 {
            let q = rng.rotation();
            let t = Vec3::from_array(rng.point(10.0));
            let (moving, fixed) = make_pair(&mut rng, n, &q, t, noise);
            let w: Vec<f64> = (0..n).map(|i| 0.5 + (i % 4) as f64).collect();
            let c = correlation(&moving, &fixed, &w);
            let (r, tr, rmsd) = kabsch(&moving, &fixed, Some(&w));
            let want_msd = rmsd * rmsd;
            // λ₁ = Σ w ỹ·R x̃ = (G − W·msd)/2 with the reference rotation.
            let want_lambda = 0.5 * (c.inner - c.weight_sum * want_msd);
            for (s, solver) in [(c.fit(), Solver::Qcp), (c.fit_jacobi(), Solver::Jacobi)] {
                assert_eq!(s.solver, solver);
                assert!(
                    (s.msd - want_msd).abs() <= 1e-9 * (1.0 + want_msd),
                    "{solver:?}: {} vs {want_msd}",
                    s.msd
                );
                assert!((s.lambda - want_lambda).abs() <= 1e-9 * c.inner);
                assert!((to_nalgebra(&s.rotation) - r).abs().max() < 1e-8);
                assert!(s.rotation.rho() >= 0.0, "canonical");
            }
            let (msd, trusted) = c.msd();
            assert!((msd - want_msd).abs() <= 1e-9 * (1.0 + want_msd));
            assert!(trusted, "msd {msd} is far above rounding");
            // The public fit reports the same, and its translation is the
            // reference's.
            let fit = superpose(&moving, &fixed, Some(&w)).unwrap();
            assert!((fit.rmsd - rmsd).abs() < 1e-9);
            let ft = fit.transform.translation;
            assert!((Vector3::new(ft.x, ft.y, ft.z) - tr).norm() < 1e-8);
            assert_eq!(fit.weight_sum, w.iter().sum::<f64>());
            let m = fit.rotation();
            let mr = NMatrix3::from_fn(|i, j| m.matrix().m[i][j]);
            assert!((mr - r).abs().max() < 1e-8);
            // det_sign is the sign of det M.
            let det = NMatrix3::from_fn(|i, j| c.m[i][j]).determinant();
            assert_eq!(c.det_sign(), if det > 0.0 { 1 } else { -1 }, "{det}");
            assert_eq!(fit.det_sign, c.det_sign());
        }
    }
}

#[test]
fn det_sign_tells_mirror_images_and_flat_sets() {
    let mut rng = Rng(31);
    let moving: Vec<[f64; 3]> = (0..20).map(|_| rng.point(5.0)).collect();
    let w = vec![1.0; 20];
    let same = correlation(&moving, &moving, &w);
    assert_eq!(same.det_sign(), 1);
    let mirror: Vec<[f64; 3]> = moving.iter().map(|p| [p[0], p[1], -p[2]]).collect();
    assert_eq!(correlation(&moving, &mirror, &w).det_sign(), -1);
    let flat: Vec<[f64; 3]> = moving.iter().map(|p| [p[0], p[1], 0.0]).collect();
    assert_eq!(correlation(&flat, &flat, &w).det_sign(), 0);
    // Rounding-level det against ‖M‖³: a flat set lifted by 1e-9 is still
    // flat; lifted by 1e-3 it has a handedness.
    let lift = |h: f64| -> Vec<[f64; 3]> {
        flat.iter()
            .enumerate()
            .map(|(i, p)| [p[0], p[1], if i % 2 == 0 { h } else { -h }])
            .collect()
    };
    assert_eq!(correlation(&lift(1e-9), &lift(1e-9), &w).det_sign(), 0);
    assert_eq!(correlation(&lift(1e-3), &lift(1e-3), &w).det_sign(), 1);
    let zero = Correlation {
        m: [[0.0; 3]; 3],
        inner: 0.0,
        weight_sum: 1.0,
    };
    assert_eq!(zero.det_sign(), 0);
}

#[test]
fn trivial_and_noise_level_correlations() {
    // Every point on its centroid: nothing to rotate.
    let p = vec![[1.0, 2.0, 3.0]; 4];
    let c = correlation(&p, &p, &[1.0; 4]);
    let s = c.fit();
    assert_eq!(s.solver, Solver::Trivial);
    assert_eq!((s.msd, s.lambda), (0.0, 0.0));
    assert_eq!(s.rotation, Quaternion::IDENTITY);
    assert_eq!(c.msd(), (0.0, true));
    // A zero M but spread points: the msd is G/W.
    let c = Correlation {
        m: [[0.0; 3]; 3],
        inner: 6.0,
        weight_sum: 2.0,
    };
    let s = c.fit();
    assert_eq!((s.msd, s.lambda), (3.0, 0.0));
    assert_eq!(s.solver, Solver::Trivial);
    assert_eq!(s.rotation, Quaternion::IDENTITY);
    assert_eq!(c.msd(), (3.0, true));
    // near_noise: below 10⁸ · 16 ε · G / W.
    let c = Correlation {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        inner: 10.0,
        weight_sum: 4.0,
    };
    let edge = 1e8 * 16.0 * f64::EPSILON * 10.0 / 4.0;
    assert!(c.near_noise(0.0));
    assert!(c.near_noise(edge * 0.99));
    assert!(!c.near_noise(edge * 1.01));
    // An exact fit has an msd at rounding level: not trusted as it stands.
    let mut rng = Rng(32);
    let q = rng.rotation();
    let (moving, fixed) = make_pair(&mut rng, 30, &q, Vec3::ZERO, 0.0);
    let c = correlation(&moving, &fixed, &[1.0; 30]);
    assert!(!c.msd().1, "{:?}", c.msd());
    // The documented example: a half-turn about Z, solved exactly.
    let c = Correlation {
        m: [[-2.0, 0.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, 0.0]],
        inner: 8.0,
        weight_sum: 4.0,
    };
    let s = c.fit();
    assert_eq!(s.solver, Solver::Qcp);
    assert!(s.msd < 1e-12 && (s.lambda - 4.0).abs() < 1e-12);
}

#[test]
fn collinear_correlations_fall_back_to_jacobi() {
    // M of a set on a line is rank one: λ₁ is a double root, QCP's
    // adjugate vanishes and the Jacobi solver answers.
    let line: Vec<[f64; 3]> = (0..10).map(|i| [f64::from(i), 0.0, 0.0]).collect();
    let turned: Vec<[f64; 3]> = line.iter().map(|p| [0.0, p[0], 0.0]).collect();
    let c = correlation(&line, &turned, &[1.0; 10]);
    let s = c.fit();
    assert_eq!(s.solver, Solver::Jacobi);
    assert!(s.msd < 1e-12, "{}", s.msd);
    // The line's direction lands on the other line.
    let x = s.rotation.rotate(Vec3::new(1.0, 0.0, 0.0));
    assert!((x - Vec3::new(0.0, 1.0, 0.0)).norm() < 1e-9, "{x:?}");
    assert!(c.msd().0 < 1e-12);
}

#[test]
fn superpose_errors_say_what_is_wrong() {
    let text = |e: SuperposeError| e.to_string();
    assert_eq!(
        text(SuperposeError::LengthMismatch {
            what: "fixed",
            expected: 3,
            found: 2
        }),
        "fixed has 2 entries but the moving set has 3 points; they must pair one to one"
    );
    assert_eq!(text(SuperposeError::Empty), "no points to superpose");
    assert_eq!(
        text(SuperposeError::NegativeWeight {
            index: 4,
            weight: -0.5
        }),
        "weight 4 is -0.5; weights must be >= 0"
    );
    assert_eq!(
        text(SuperposeError::ZeroWeight),
        "every weight is zero; there is nothing to fit"
    );
    assert_eq!(
        text(SuperposeError::NonFinite {
            what: "moving",
            index: 7
        }),
        "moving entry 7 contains a NaN or infinite value"
    );
    assert_eq!(
        text(SuperposeError::BadCutoff { cutoff: -1.0 }),
        "trimming cutoff -1 must be a positive finite multiple of the RMSD"
    );
    assert_eq!(
        text(SuperposeError::TrimmedAway {
            kept: 0,
            cutoff: 0.3
        }),
        "trimming at 0.3 × the RMSD keeps 0 pairs, none of non-zero weight; nothing is \
         left to fit (raise the cutoff)"
    );
}

/// The trimming limit is cutoff² · msd in Å², so the same structure in
/// other units (×10, msd ×100) drops the same outliers.
#[test]
fn trimming_scales_with_the_units() {
    let mut rng = Rng(33);
    for scale in [0.1, 10.0] {
        let q = rng.rotation();
        let (moving, mut fixed) = make_pair(&mut rng, 200, &q, Vec3::ZERO, 0.2);
        let outliers: Vec<usize> = (0..200).filter(|i| i % 19 == 3).collect();
        for &i in &outliers {
            fixed[i] = [fixed[i][0] + 8.0, fixed[i][1] - 6.0, fixed[i][2] + 5.0];
        }
        let s =
            |v: &[[f64; 3]]| -> Vec<[f64; 3]> { v.iter().map(|p| p.map(|x| x * scale)).collect() };
        let trim = Trim {
            cutoff: 2.5,
            cycles: 5,
        };
        let mut kept = vec![false; 200];
        superpose_trimmed(&moving, &fixed, None, trim, &mut kept).unwrap();
        let mut scaled = vec![false; 200];
        let fit = superpose_trimmed(&s(&moving), &s(&fixed), None, trim, &mut scaled).unwrap();
        assert_eq!(scaled, kept, "×{scale}");
        for &i in &outliers {
            assert!(!scaled[i], "×{scale}: outlier {i} kept");
        }
        assert!(
            fit.count >= 200 - outliers.len() - 5,
            "×{scale}: kept {}",
            fit.count
        );
    }
}

/// QCP's Newton iteration settles from G/2 at every scale of the
/// coordinates (it does not fall back to the Jacobi solver), and its fit is
/// the SVD reference's, relative to the scale.
#[test]
fn qcp_settles_at_every_scale() {
    let mut rng = Rng(41);
    for scale in [1e-6, 1e-3, 1.0, 1e3, 1e6] {
        for n in [4, 25, 300] {
            let q = rng.rotation();
            let t = Vec3::from_array(rng.point(30.0));
            let (moving, fixed) = make_pair(&mut rng, n, &q, t, 0.5);
            let s = |p: &Vec<[f64; 3]>| -> Vec<[f64; 3]> {
                p.iter().map(|x| x.map(|v| v * scale)).collect()
            };
            let (moving, fixed) = (s(&moving), s(&fixed));
            let (r, _, rmsd) = kabsch(&moving, &fixed, None);
            let fit = superpose(&moving, &fixed, None).unwrap();
            assert_eq!(fit.solver, Solver::Qcp, "scale {scale}, n {n}");
            assert!(
                (fit.rmsd - rmsd).abs() < 1e-9 * scale,
                "scale {scale}, n {n}"
            );
            assert!((to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-9);
        }
    }
}

/// A caller's own point type: `Point3` with only `xyz`, so its coordinates
/// are not known to be stored interleaved and the sums take the portable
/// four-lane loop instead of the vector kernel.
#[derive(Clone, Copy)]
struct Atom {
    _serial: u32,
    pos: [f64; 3],
}

impl Point3 for Atom {
    type Scalar = f64;
    fn xyz(&self) -> [f64; 3] {
        self.pos
    }
}

/// Fits of a caller's point type (the portable sums) are the SVD
/// reference's at every length (tails of the four-lane steps included) and
/// far from the origin, weighted or not.
#[test]
fn own_point_types_fit_as_the_reference() {
    let mut rng = Rng(43);
    let atoms = |p: &[[f64; 3]]| -> Vec<Atom> {
        p.iter()
            .enumerate()
            .map(|(i, &pos)| Atom {
                _serial: i as u32,
                pos,
            })
            .collect()
    };
    for n in (3..=13).chain([64, 3341]) {
        for far in [0.0, 1e4] {
            let q = rng.rotation();
            let t = Vec3::from_array(rng.point(30.0));
            let (mut moving, fixed) = make_pair(&mut rng, n, &q, t, 0.3);
            let shift = rng.point(far);
            for p in &mut moving {
                *p = [p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]];
            }
            let w: Vec<f64> = (0..n).map(|i| 0.5 + (i % 3) as f64).collect();
            for weights in [None, Some(&w[..])] {
                let (r, tr, rmsd) = kabsch(&moving, &fixed, weights);
                let fit = superpose(&atoms(&moving), &atoms(&fixed), weights).unwrap();
                let tol = 1e-9 * (1.0 + far);
                assert!(
                    (fit.rmsd - rmsd).abs() < tol,
                    "n {n} far {far}: {} vs {rmsd}",
                    fit.rmsd
                );
                assert!(
                    (to_nalgebra(&fit.transform.rotation) - r).abs().max() < 1e-9,
                    "n {n} far {far}"
                );
                let tt = fit.transform.translation;
                assert!(
                    (Vector3::new(tt.x, tt.y, tt.z) - tr).norm() < tol,
                    "n {n} far {far}"
                );
                let fast = superposed_rmsd(&atoms(&moving), &atoms(&fixed), weights).unwrap();
                assert!((fast - rmsd).abs() < tol, "n {n} far {far}");
            }
        }
    }
}

/// Determinacy is a property of the shape, not of the units: a tetrahedron
/// is determined and points on a line are not at every scale from 1e-150
/// to 1e150 (the rule's cubic overflowed past ~1e51 and underflowed below
/// ~1e-51, calling every set there collinear), far from the origin or not.
#[test]
fn determinacy_does_not_depend_on_the_scale() {
    let tetra = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let line = [
        [0.0, 0.0, 0.0],
        [1.0, 2.0, 3.0],
        [2.0, 4.0, 6.0],
        [-1.0, -2.0, -3.0],
    ];
    for e in (-150..=150).step_by(10) {
        let s = 10f64.powi(e);
        for origin in [0.0, 3.0] {
            let at = |p: &[[f64; 3]; 4]| -> Vec<[f64; 3]> {
                p.iter().map(|x| x.map(|v| (v + origin) * s)).collect()
            };
            assert_eq!(
                determined(&at(&tetra), None),
                Ok(()),
                "tetrahedron at 1e{e}, origin {origin}"
            );
            assert_eq!(
                determined(&at(&line), None),
                Err(SuperposeError::Undetermined {
                    count: 4,
                    collinear: true
                }),
                "line at 1e{e}, origin {origin}"
            );
            assert!(
                superpose_determined(&at(&tetra), &at(&tetra), None).is_ok(),
                "1e{e}"
            );
        }
    }
}

/// On large sets (20,000 points, where the sample behind the verdict is
/// 16 + √n/8 = 33 points) `superpose_determined` gives `determined`'s
/// verdict: a cloud and a plane are determined, a line with noise far
/// below the rule's threshold is not.
#[test]
fn large_sets_get_the_full_rules_verdict() {
    let mut rng = Rng(47);
    let n = 20_000;
    let dir = Vec3::from_array(rng.point(1.0)).try_normalize().unwrap();
    let cloud: Vec<[f64; 3]> = (0..n).map(|_| rng.point(20.0)).collect();
    let plane: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            let p = rng.point(20.0);
            [p[0], p[1], 0.0]
        })
        .collect();
    let line: Vec<[f64; 3]> = (0..n)
        .map(|_| (dir * (rng.unit() * 40.0 - 20.0) + Vec3::from_array(rng.point(1e-7))).to_array())
        .collect();
    for (set, want) in [(&cloud, true), (&plane, true), (&line, false)] {
        let full = determined(set, None);
        assert_eq!(full.is_ok(), want);
        let (_, verdicts) = superpose_determined(set, set, None).unwrap();
        assert_eq!(verdicts, [full, full]);
    }
}

/// `weight_unit` is the largest power of two not above the largest weight,
/// for normal and subnormal weights of both scalar types, and 1 where there
/// is no positive finite weight.
#[test]
fn weight_unit_is_the_power_of_two_below_the_largest_weight() {
    let is_power_of_two = |u: f64| {
        let b = u.to_bits();
        if b >> 52 == 0 {
            b.count_ones() == 1
        } else {
            b & ((1 << 52) - 1) == 0
        }
    };
    for top in [
        5e-324,
        1e-322,
        3e-310,
        1e-315,
        2.2e-308,
        1e-300,
        0.3,
        0.75,
        1.0,
        1.5,
        3.0,
        1e300,
        f64::MAX,
    ] {
        let w = [top * 0.25, top, top * 0.5];
        let u = weight_unit(Some(&w[..]));
        assert!(is_power_of_two(u), "{top}: {u}");
        assert!(u <= top && top < 2.0 * u, "{top}: {u}");
    }
    for top in [1e-40_f32, 1e-30, 0.3, 1.0, 3.0e38] {
        let u = weight_unit(Some(&[top][..]));
        assert!(is_power_of_two(u), "{top}: {u}");
        let t = f64::from(top);
        assert!(u <= t && t < 2.0 * u, "{top}: {u}");
    }
    assert_eq!(weight_unit::<f64>(None), 1.0);
    assert_eq!(weight_unit(Some(&[0.0_f64, 0.0][..])), 1.0);
    assert_eq!(weight_unit(Some(&[f64::NAN][..])), 1.0);
    assert_eq!(weight_unit(Some(&[f64::INFINITY, 1.0][..])), 1.0);
}

/// A fit near the rounding noise has its mean square recomputed from the
/// points; with weights far from 1 that sum must use the same weight unit
/// as the weight sum it is divided by: the RMSD is the SVD reference's at
/// every scale (a mismatch gave ∞ at 1e300 and 1e-300 times the RMSD at
/// 1e-300).
#[test]
fn near_noise_fits_are_rescored_in_the_weights_units() {
    let mut rng = Rng(77);
    let q = rng.rotation();
    let (moving, fixed) = make_pair(&mut rng, 40, &q, Vec3::new(3.0, -1.0, 2.0), 1e-5);
    let shape: Vec<f64> = (0..40).map(|_| 0.5 + rng.unit().abs()).collect();
    let (_, _, want) = kabsch(&moving, &fixed, Some(&shape));
    assert!(want > 1e-7 && want < 1e-4, "{want}");
    for scale in [1e-300, 1e-30, 1.0, 1e30, 1e300] {
        let w: Vec<f64> = shape.iter().map(|v| v * scale).collect();
        let fit = superpose(&moving, &fixed, Some(&w)).unwrap();
        assert!(
            (fit.rmsd - want).abs() < 1e-6 * want,
            "{scale}: {} against {want}",
            fit.rmsd
        );
    }
}

/// The trimming cutoff must be positive and finite: 0, NaN and ∞ are
/// refused as −1 is.
#[test]
fn trimming_refuses_a_zero_or_non_finite_cutoff() {
    let a = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    for cutoff in [0.0, -0.0, f64::NAN, f64::INFINITY] {
        let mut kept = [true; 4];
        let got = superpose_trimmed(&a, &a, None, Trim { cutoff, cycles: 1 }, &mut kept);
        assert!(
            matches!(got, Err(SuperposeError::BadCutoff { .. })),
            "{cutoff}: {got:?}"
        );
    }
}

/// Trimming refuses a cycle whose survivors weigh nothing: here only three
/// zero-weight pairs near the centre lie within half the RMSD (the weighted
/// cube's eight residuals are equal), and of the cube alone, unweighted,
/// none at all. The fit of all pairs was once returned instead,
/// every pair marked kept, as if the cutoff had trimmed nothing.
#[test]
fn trimming_refuses_survivors_that_weigh_nothing() {
    let mut moving = Vec::new();
    for x in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for z in [-1.0, 1.0] {
                moving.push([x, y, z]);
            }
        }
    }
    moving.extend([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0]]);
    let fixed: Vec<[f64; 3]> = moving.iter().map(|p| p.map(|c| 1.1 * c)).collect();
    let mut w = vec![1.0; 8];
    w.extend([0.0; 3]);
    // Weighted: three pairs of weight zero within the cutoff; unweighted,
    // the cube alone: no pair within half the RMSD.
    for (n, weights, kept_count) in [(11, Some(&w[..]), 3), (8, None, 0)] {
        let mut kept = vec![false; n];
        let got = superpose_trimmed(
            &moving[..n],
            &fixed[..n],
            weights,
            Trim {
                cutoff: 0.5,
                cycles: 3,
            },
            &mut kept,
        );
        assert_eq!(
            got.map(|f| f.count),
            Err(SuperposeError::TrimmedAway {
                kept: kept_count,
                cutoff: 0.5
            }),
            "{n} pairs"
        );
        // The last fit made (of all pairs) is what `kept` describes.
        assert!(kept.iter().all(|k| *k), "{n} pairs: {kept:?}");
    }
    // A cutoff every pair meets is no error: nothing is trimmed, and the
    // fit is the weighted fit of all pairs.
    let mut kept = vec![false; 11];
    let fit = superpose_trimmed(
        &moving,
        &fixed,
        Some(&w),
        Trim {
            cutoff: 2.0,
            cycles: 3,
        },
        &mut kept,
    )
    .unwrap();
    let (_, _, want) = kabsch(&moving, &fixed, Some(&w));
    assert!(
        (fit.rmsd - want).abs() < 1e-12,
        "{} against {want}",
        fit.rmsd
    );
    assert!(kept.iter().all(|k| *k) && fit.count == 11, "{kept:?}");
}

/// An exact copy, turned and shifted far, is not trimmed: its residuals
/// are rounding noise, and cutting at a multiple of them once kept a
/// random subset of the pairs (8 of 64 at cutoff 2), or none (an error).
#[test]
fn trimming_leaves_an_exact_copy_whole() {
    let mut rng = Rng(41);
    let fixed: Vec<[f64; 3]> = (0..64)
        .map(|_| [20.0 * rng.unit(), 20.0 * rng.unit(), 20.0 * rng.unit()])
        .collect();
    let q = rng.rotation();
    let shift = Vec3::new(-33.3, 7.7, 1.1);
    let moving: Vec<[f64; 3]> = fixed
        .iter()
        .map(|p| (q.rotate(Vec3::from_array(*p)) + shift).to_array())
        .collect();
    for cutoff in [0.5, 1.0, 2.0] {
        let mut kept = vec![false; 64];
        let fit = superpose_trimmed(&moving, &fixed, None, Trim { cutoff, cycles: 5 }, &mut kept)
            .unwrap();
        assert_eq!(fit.count, 64, "cutoff {cutoff}");
        assert!(kept.iter().all(|k| *k), "cutoff {cutoff}");
        assert!(fit.rmsd < 1e-12, "cutoff {cutoff}: {}", fit.rmsd);
    }
}

/// `determined`'s collinearity rule at its edge: sets whose RMS spread off
/// their best line is 1e-3 of their extent times 1 ± 0.5 % (the reference's
/// eigenvalues, `off_line`), the off-line part spread in both directions
/// across the line and the line in a general direction (every sum of the
/// scatter matrix in play), far from the origin and at several scales. A
/// spread off by more than the margin, a centring on the wrong point or a
/// λmax not converged gives the other verdict on one side. Three identical
/// points (tr C = 0) are a line.
#[test]
fn the_collinearity_rule_holds_at_its_edge() {
    let mut rng = Rng(58);
    for scale in [1e-3, 1.0, 1e4] {
        for _ in 0..6 {
            let dir = Vec3::from_array(rng.point(1.0)).try_normalize().unwrap();
            let base = Vec3::from_array(rng.point(50.0));
            let across: Vec<(f64, Vec3<f64>)> = (0..30)
                .map(|_| {
                    let e = Vec3::from_array(rng.point(1.0));
                    (rng.unit() * 40.0 - 20.0, e - dir * e.dot(dir))
                })
                .collect();
            let make = |h: f64| -> Vec<[f64; 3]> {
                across
                    .iter()
                    .map(|(a, e)| ((base + dir * *a + *e * h) * scale).to_array())
                    .collect()
            };
            // The off-line RMS grows as h for small h: two secant steps
            // put it at the target to well within the margin.
            let mut h = 1e-3;
            for _ in 0..3 {
                h *= 1e-3 / off_line(&make(h));
            }
            for margin in [0.995, 1.005, 0.98, 1.02] {
                let p = make(h * margin);
                let ratio = off_line(&p) / 1e-3;
                assert!((ratio - margin).abs() < 1e-3, "{ratio} against {margin}");
                let want = if ratio <= 1.0 {
                    Err(SuperposeError::Undetermined {
                        count: 30,
                        collinear: true,
                    })
                } else {
                    Ok(())
                };
                assert_eq!(determined(&p, None), want, "scale {scale}, ratio {ratio}");
                let w = vec![2.5; 30];
                assert_eq!(determined(&p, Some(&w)), want, "weighted, ratio {ratio}");
            }
        }
    }
    let same = [[1.5, -2.0, 3.0]; 3];
    assert_eq!(
        determined(&same, None),
        Err(SuperposeError::Undetermined {
            count: 3,
            collinear: true
        })
    );
}
