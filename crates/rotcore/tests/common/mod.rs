//! Shared test helpers: random inputs from f64 seeds, cast to the scalar under
//! test, and the written-down tolerances.
#![allow(dead_code)]

use proptest::prelude::*;
use rotcore::{Matrix3, Quaternion, Real, Rotation3, Vec3};

/// The machine epsilon of f64.
pub const EPS: f64 = f64::EPSILON;

/// Whether `q` is finite and unit to 4 ε of `T` (its norm computed in f64).
pub fn is_unit<T: Real>(q: &Quaternion<T>) -> bool {
    let a = q.to_array().map(Real::to_f64);
    a.iter().all(|x| x.is_finite())
        && (a.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() <= 4.0 * T::EPSILON.to_f64()
}

/// `k` machine epsilons of `T`.
pub fn eps<T: Real>(k: f64) -> f64 {
    k * T::EPSILON.to_f64()
}

/// Four numbers whose normalisation is a uniformly spread unit quaternion.
pub fn quat_seed() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("not tiny", |a| a.iter().map(|x| x * x).sum::<f64>() > 0.01)
}

/// A vector with components in `[-r, r]`.
pub fn vec_seed(r: f64) -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-r..r)
}

/// The quaternion of a seed, normalised in f64 then cast to `T`.
pub fn quat<T: Real>(a: [f64; 4]) -> Quaternion<T> {
    let n = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    Quaternion::try_from_unnormalized(
        T::from_f64(a[0] / n),
        T::from_f64(a[1] / n),
        T::from_f64(a[2] / n),
        T::from_f64(a[3] / n),
    )
    .unwrap()
}

/// A vector cast to `T`.
pub fn vec3<T: Real>(a: [f64; 3]) -> Vec3<T> {
    Vec3::new(T::from_f64(a[0]), T::from_f64(a[1]), T::from_f64(a[2]))
}

/// Largest element difference of two matrices, in f64.
pub fn mat_diff<T: Real>(a: &Rotation3<T>, b: &Rotation3<T>) -> f64 {
    a.matrix().max_abs_diff(b.matrix()).to_f64()
}

/// Largest element difference of two general matrices, in f64.
pub fn raw_diff<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> f64 {
    a.max_abs_diff(b).to_f64()
}

/// Largest component difference of two vectors, in f64.
pub fn vec_diff<T: Real>(a: Vec3<T>, b: Vec3<T>) -> f64 {
    (a - b).max_abs().to_f64()
}

/// Angle difference wrapped to (−π, π], in f64.
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (a - b) % std::f64::consts::TAU;
    if d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    }
    if d <= -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    d.abs()
}

/// Runs a generic check for both scalar types.
#[macro_export]
macro_rules! both {
    ($f:ident ( $($a:expr),* )) => {{
        $f::<f32>($($a),*)?;
        $f::<f64>($($a),*)?;
    }};
}

/// exp of the 4×4 twist matrix [[ [ω]×, v ], [0, 0]] as its Taylor series
/// Σ Mᵏ/k! (60 terms): the translation column, independent of the closed
/// form's coefficients.
pub fn twist_exp_series(w: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    let m = [
        [0.0, -w[2], w[1], v[0]],
        [w[2], 0.0, -w[0], v[1]],
        [-w[1], w[0], 0.0, v[2]],
        [0.0, 0.0, 0.0, 0.0],
    ];
    let mut term = [[0.0; 4]; 4];
    for (i, row) in term.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let mut sum = term;
    for k in 1..60 {
        let mut next = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                next[i][j] = (0..4).map(|l| term[i][l] * m[l][j]).sum::<f64>() / f64::from(k);
            }
        }
        term = next;
        for i in 0..4 {
            for j in 0..4 {
                sum[i][j] += term[i][j];
            }
        }
    }
    [sum[0][3], sum[1][3], sum[2][3]]
}
