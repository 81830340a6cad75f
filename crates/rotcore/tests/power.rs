//! The exponential, logarithm and powers of rotations (`compose/power.rs`)
//! against independent references: Rodrigues' matrix written out here in
//! f64, the half-angle definition of the quaternion, and repeated products.

mod common;
use common::{quat, quat_seed, vec3, vec_seed};
use proptest::prelude::*;
use rotcore::{Quaternion, Real, Vec3};

/// Rodrigues' matrix `I + sin θ [n]× + (1 − cos θ)[n]×²` of the rotation
/// vector `v`, in f64 (the identity for `v = 0`).
fn rodrigues(v: [f64; 3]) -> [[f64; 3]; 3] {
    let theta = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if theta == 0.0 {
        return r;
    }
    let n = v.map(|x| x / theta);
    let k = [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]];
    let (s, c) = theta.sin_cos();
    for i in 0..3 {
        for j in 0..3 {
            let k2: f64 = (0..3).map(|l| k[i][l] * k[l][j]).sum();
            r[i][j] += s * k[i][j] + (1.0 - c) * k2;
        }
    }
    r
}

/// Largest element difference between `q`'s matrix and `r`.
fn matrix_error<T: Real>(q: &Quaternion<T>, r: &[[f64; 3]; 3]) -> f64 {
    let m = q.to_matrix();
    let mut e = 0.0f64;
    for (i, row) in r.iter().enumerate() {
        for (j, want) in row.iter().enumerate() {
            e = e.max((m.m[i][j].to_f64() - want).abs());
        }
    }
    e
}

/// Largest component difference of two quaternions, sign included.
fn quat_error<T: Real>(a: &Quaternion<T>, b: &Quaternion<T>) -> f64 {
    let (a, b) = (a.to_array(), b.to_array());
    (0..4)
        .map(|k| (a[k].to_f64() - b[k].to_f64()).abs())
        .fold(0.0, f64::max)
}

/// −q, the same rotation.
fn negated(q: &Quaternion<f64>) -> Quaternion<f64> {
    let a = q.to_array();
    Quaternion::try_new(-a[0], -a[1], -a[2], -a[3]).unwrap()
}

/// The product q·q·…·q (n factors; the identity for n = 0).
fn repeated(q: &Quaternion<f64>, n: u32) -> Quaternion<f64> {
    (0..n).fold(Quaternion::IDENTITY, |acc, _| acc * *q)
}

const ANGLES: [f64; 12] = [
    1e-300, 1e-12, 1e-6, 1e-3, 0.1, 0.7, 1.0, 2.0, 3.0, 3.13, 4.0, 6.0,
];
const AXIS: [f64; 3] = [0.36, -0.48, 0.8];

#[test]
fn exp_is_the_half_angle_quaternion_and_rodrigues_matrix() {
    for theta in ANGLES {
        let v = AXIS.map(|a| a * theta);
        let q = Quaternion::exp(vec3::<f64>(v));
        let (s, c) = (theta / 2.0).sin_cos();
        let want = Quaternion::try_new(AXIS[0] * s, AXIS[1] * s, AXIS[2] * s, c).unwrap();
        // Component by component: relative accuracy of the small vector part
        // at small angles too.
        let got = q.to_array();
        let want = want.to_array();
        for k in 0..4 {
            // The vector part relative to its length sin(θ/2), ρ to 1.
            let scale = if k < 3 { s } else { 1.0 };
            assert!(
                (got[k] - want[k]).abs() <= 16.0 * f64::EPSILON * scale,
                "θ = {theta}: {got:?} against {want:?}"
            );
        }
        assert!(
            matrix_error(&q, &rodrigues(v)) < 1e-15,
            "θ = {theta}: matrix"
        );
        // f32: the same rotation to f32 rounding.
        let q32 = Quaternion::exp(vec3::<f32>(v));
        assert!(matrix_error(&q32, &rodrigues(v)) < 1e-6, "θ = {theta}: f32");
    }
}

#[test]
fn exp_and_log_of_the_zero_rotation_are_exact() {
    let q = Quaternion::exp(Vec3::new(0.0, 0.0, 0.0_f64));
    assert_eq!(q.to_array(), [0.0, 0.0, 0.0, 1.0]);
    let q = Quaternion::exp(Vec3::new(0.0, 0.0, 0.0_f32));
    assert_eq!(q.to_array(), [0.0, 0.0, 0.0, 1.0]);
    for q in [Quaternion::<f64>::IDENTITY, negated(&Quaternion::IDENTITY)] {
        let v = q.log();
        assert_eq!([v[0], v[1], v[2]], [0.0; 3], "log of {q:?}");
    }
}

#[test]
fn log_inverts_exp_on_the_principal_branch() {
    // |θ⃗| ≤ π comes back exactly; beyond π the rotation vector of the same
    // rotation with angle 2π − θ about the opposite axis.
    for theta in ANGLES {
        let v = AXIS.map(|a| a * theta);
        let back = Quaternion::exp(vec3::<f64>(v)).log();
        let want = if theta <= std::f64::consts::PI {
            v
        } else {
            AXIS.map(|a| -a * (std::f64::consts::TAU - theta))
        };
        for k in 0..3 {
            assert!(
                (back[k] - want[k]).abs() <= 8.0 * f64::EPSILON * theta.max(want[k].abs()),
                "θ = {theta}: {back:?} against {want:?}"
            );
        }
    }
}

#[test]
fn log_takes_the_canonical_sign() {
    // q and −q are one rotation: the same logarithm, of angle ≤ π.
    let q = quat::<f64>([0.3, -0.2, 0.5, -0.6]);
    let (a, b) = (q.log(), negated(&q).log());
    assert!((a - b).norm() < 1e-15, "{a:?} {b:?}");
    assert!(a.norm() <= std::f64::consts::PI);
    assert!(matrix_error(&q, &rodrigues([a[0], a[1], a[2]])) < 1e-14);
}

#[test]
fn powf_scales_the_angle_about_the_same_axis() {
    for theta in [1e-9, 1e-4, 0.3, 1.5, 3.0] {
        let v = AXIS.map(|a| a * theta);
        let q = Quaternion::exp(vec3::<f64>(v));
        for t in [-2.5, -1.0, 0.0, 0.5, 1.0, 2.0, 3.7] {
            let got = q.powf(t);
            let want = Quaternion::exp(vec3::<f64>(v.map(|x| x * t)));
            assert!(
                quat_error(&got, &want) <= 8.0 * f64::EPSILON,
                "θ = {theta}, t = {t}: {got:?} against {want:?}"
            );
            // The vector part relative to its size (small angles).
            let (g, w) = (got.vector(), want.vector());
            assert!(
                (g - w).norm() <= 8.0 * f64::EPSILON * w.norm().max(f64::MIN_POSITIVE),
                "θ = {theta}, t = {t}: vector part"
            );
        }
    }
}

#[test]
fn powf_of_the_identity_is_the_identity() {
    for q in [Quaternion::<f64>::IDENTITY, negated(&Quaternion::IDENTITY)] {
        for t in [-3.0, 0.5, 2.5] {
            let p = q.powf(t);
            assert_eq!(p.to_array(), [0.0, 0.0, 0.0, 1.0], "{q:?}^{t}");
        }
    }
}

#[test]
fn powi_is_the_repeated_product_with_the_sign_of_q() {
    // Quaternions with ρ < 0 included: integer powers follow q, not its
    // canonical sign, so they equal the product component by component.
    for seed in [
        [0.3, -0.2, 0.5, -0.6],
        [0.1, 0.7, -0.2, 0.4],
        [0.9, 0.1, 0.1, 0.1],
    ] {
        let q = quat::<f64>(seed);
        for n in 0..=19u32 {
            let want = repeated(&q, n);
            let n = i32::try_from(n).unwrap();
            let got = q.powi(n);
            assert!(
                quat_error(&got, &want) <= 16.0 * f64::EPSILON,
                "{q:?}^{n}: {got:?} against {want:?}"
            );
            let inv = q.powi(-n);
            let want_inv = repeated(&q.inverse(), n.unsigned_abs());
            assert!(
                quat_error(&inv, &want_inv) <= 16.0 * f64::EPSILON,
                "{q:?}^-{n}: {inv:?} against {want_inv:?}"
            );
        }
    }
}

#[test]
fn large_integer_powers_match_the_angle_times_n() {
    // 1000 and 12345 (bits far apart, many squarings): the same rotation as
    // exp(n θ⃗), to the growth of rounding over ~log₂ n products.
    let v = AXIS.map(|a| a * 0.001234);
    let q = Quaternion::exp(vec3::<f64>(v));
    for n in [1000, 12345, -777] {
        let got = q.powi(n);
        let nf = f64::from(n);
        assert!(
            matrix_error(&got, &rodrigues(v.map(|x| x * nf))) < 1e-12,
            "n = {n}"
        );
    }
}

proptest! {
    #[test]
    fn powers_compose_and_exp_log_agree(seed in quat_seed(), a in -3.0f64..3.0, b in -3.0f64..3.0) {
        let q = quat::<f64>(seed);
        // q^a q^b = q^(a+b) as rotations on the shortest-arc branch.
        let lhs = q.powf(a) * q.powf(b);
        let rhs = q.powf(a + b);
        let l = lhs.to_matrix();
        let r = rhs.to_matrix();
        prop_assert!(l.max_abs_diff(&r) < 1e-13);
        // exp(log q) is q's rotation.
        let w = q.log();
        prop_assert!(matrix_error(&Quaternion::exp(w), &rodrigues([w[0], w[1], w[2]])) < 1e-14);
        prop_assert!(Quaternion::exp(w).to_matrix().max_abs_diff(&q.to_matrix()) < 1e-14);
    }

    #[test]
    fn exp_matches_rodrigues(v in vec_seed(7.0)) {
        prop_assert!(matrix_error(&Quaternion::exp(vec3::<f64>(v)), &rodrigues(v)) < 1e-14);
    }
}
