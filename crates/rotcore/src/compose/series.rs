//! Rotation without matrices: the power series of docs/SPEC.md §7.
//!
//! `d = Σ d_n`, `d_n = (θ⃗ × d_(n−1)) / n`, `d_0 = d`.
//!
//! **Stopping rule**: the sum stops after the first term whose length is at
//! most ε·|d| (ε the machine epsilon of the scalar type), or after
//! [`MAX_TERMS`] terms.
//!
//! **Large angles**: θ⃗ is first reduced to the equivalent vector with
//! |θ| ≤ π (θ − 2πk along the same axis, exact in the rotation). The terms
//! are then bounded by |d| πⁿ/n!, whose largest value is 5.17 |d| (n = 3),
//! so the accumulated rounding error is at most about N·e^|θ|·ε|d| ≤
//! 23·N·ε|d| for N terms (N ≤ 30 in f64, ≤ 17 in f32), and the truncation
//! error is below ε|d|. The property test
//! `power_series_is_accurate_at_large_angles` (`tests/edges.rs`) holds
//! random inputs to that bound in f32 and f64. The reduction goes through
//! the unit quaternion (sin and cos of θ/2, whose argument reduction uses π
//! to full precision) and back, so it adds an error of a few ε however
//! large |θ| is (1e300 included, `tests/defects.rs`), where θ − 2πk with
//! the rounded 2π would be off by k times the rounding of 2π.

use crate::{Real, Vec3};

/// Upper bound on the number of terms (never reached after the reduction:
/// πⁿ/n! < 2⁻⁵³ for n ≥ 33).
pub const MAX_TERMS: u32 = 40;

/// The result of a power-series rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeriesResult<T> {
    /// The rotated vector.
    pub value: Vec3<T>,
    /// Number of terms summed after d_0.
    pub terms: u32,
}

/// Reduces θ⃗ to the equivalent rotation vector with |θ| ≤ π (unchanged
/// when it already is; otherwise through the quaternion, see the module
/// documentation).
#[must_use]
pub fn reduce_rotation_vector<T: Real>(theta: Vec3<T>) -> Vec3<T> {
    let angle = theta.norm();
    if crate::linalg::real::at_most(angle, T::PI) || !angle.is_finite() {
        return theta;
    }
    let (s, c) = (angle * T::HALF).sin_cos();
    let q = crate::Quaternion::try_from_unnormalized(
        theta.x / angle * s,
        theta.y / angle * s,
        theta.z / angle * s,
        c,
    )
    .unwrap_or(crate::Quaternion::IDENTITY);
    crate::RotationVector::from_quaternion(&q).vector()
}

/// Rotates `d` by the rotation vector `theta` (axis × angle in radians)
/// through the power series, after reducing |θ| to ≤ π.
#[must_use]
pub fn rotate_by_series<T: Real>(theta: Vec3<T>, d: Vec3<T>) -> SeriesResult<T> {
    let theta = reduce_rotation_vector(theta);
    let stop = T::EPSILON * d.norm();
    let mut term = d;
    let mut sum = d;
    let mut terms = MAX_TERMS;
    // A counted loop: the bound holds whatever the stopping test does.
    for n in 1..=MAX_TERMS {
        term = theta.cross(term) / T::from_u32(n);
        sum += term;
        if term.norm() <= stop {
            terms = n;
            break;
        }
    }
    SeriesResult { value: sum, terms }
}
