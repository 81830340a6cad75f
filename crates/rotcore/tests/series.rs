//! The power series of a rotation vector (`series`): where it stops and how
//! it reduces long vectors, recomputed independently in f64.

mod common;
use common::*;
use rotcore::*;

#[test]
fn series_stops_at_the_documented_term() {
    // The rule: stop after the first term with |d_n| ≤ ε|d|. Recomputed here
    // independently in f64 with the reduced angle.
    let d = Vec3::new(0.3, -1.0, 2.0f64);
    for theta in [
        Vec3::new(1e-3, 0.0, 0.0),
        Vec3::new(0.5, -0.2, 0.1),
        Vec3::new(2.0, 1.0, -1.5),
        Vec3::new(0.0, 3.1, 0.0),
        Vec3::new(20.0, 0.0, 0.0),
    ] {
        let res = series::rotate_by_series(theta, d);
        let t = series::reduce_rotation_vector(theta);
        let (mut term, mut n) = (d, 0u32);
        loop {
            n += 1;
            term = t.cross(term) / f64::from(n);
            if term.norm() <= EPS * d.norm() {
                break;
            }
        }
        assert_eq!(res.terms, n, "{theta:?}");
        assert!(res.terms < series::MAX_TERMS);
        let q = RotationVector::try_new(theta).unwrap().to_quaternion();
        assert!(vec_diff(res.value, q.rotate(d)) <= 32.0 * EPS * d.norm());
    }
    // θ = 0: one (zero) term.
    assert_eq!(series::rotate_by_series(Vec3::ZERO, d).terms, 1);
}

/// `series::reduce_rotation_vector` leaves a vector with |θ| ≤ π unchanged,
/// bit for bit, as documented (a mutant sending it through the quaternion
/// changed its last bits and survived), and reduces a longer one.
#[test]
fn reduce_rotation_vector_keeps_short_vectors_exactly() {
    use rotcore::series::reduce_rotation_vector;
    for v in [
        Vec3::new(0.3f64, -1.1, 2.0),
        Vec3::new(1e-9, 2e-9, -3e-9),
        Vec3::new(0.0, 0.0, core::f64::consts::PI),
        Vec3::new(-1.234_567, 0.765_432_1, 1.1),
    ] {
        assert!(v.norm() <= core::f64::consts::PI);
        assert_eq!(reduce_rotation_vector(v), v);
    }
    // 3π/2 about Z is −π/2 about Z.
    let r = reduce_rotation_vector(Vec3::new(0.0, 0.0, 1.5 * core::f64::consts::PI));
    assert!(
        vec_diff(r, Vec3::new(0.0, 0.0, -core::f64::consts::FRAC_PI_2)) <= 8.0 * EPS,
        "{r:?}"
    );
}

/// A vector longer than π about a general axis (every component nonzero)
/// reduces to the rotation vector of the same rotation: the angle taken
/// modulo 2π, and past π the remaining angle about the opposite axis.
#[test]
fn reduce_rotation_vector_reduces_every_component() {
    use core::f64::consts::{PI, TAU};
    use rotcore::series::reduce_rotation_vector;
    let axis = [0.36f64, -0.48, 0.8];
    for angle in [3.5, 5.0, 7.0, 10.0, 20.0, 100.0] {
        let v = Vec3::new(axis[0] * angle, axis[1] * angle, axis[2] * angle);
        let a = angle % TAU;
        let (sign, reduced) = if a > PI { (-1.0, TAU - a) } else { (1.0, a) };
        let want = Vec3::new(
            sign * axis[0] * reduced,
            sign * axis[1] * reduced,
            sign * axis[2] * reduced,
        );
        let got = reduce_rotation_vector(v);
        assert!(
            vec_diff(got, want) <= 64.0 * EPS * angle,
            "{angle}: {got:?} against {want:?}"
        );
        assert!(got.norm() <= PI * (1.0 + 4.0 * EPS));
    }
}
