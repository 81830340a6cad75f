//! The typed error returned by every checked constructor and conversion.

use core::fmt;

/// What was wrong with the input of a checked constructor or conversion.
///
/// Numbers are reported as `f64` whatever the scalar type of the form.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, RotationError};
/// match Quaternion::try_new(1.0_f64, 1.0, 0.0, 0.0) {
///     Err(RotationError::NotUnit { norm, .. }) => assert!((norm - 2f64.sqrt()).abs() < 1e-15),
///     other => panic!("{other:?}"),
/// }
/// // The message says what was wrong.
/// let e = Quaternion::try_new(f64::NAN, 0.0, 0.0, 1.0).unwrap_err();
/// assert!(e.to_string().contains("NaN"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum RotationError {
    /// A value was NaN or infinite.
    NonFinite {
        /// Which input (e.g. `"quaternion"`, `"matrix"`).
        what: &'static str,
    },
    /// A vector or quaternion that must be unit is not, beyond the tolerance.
    NotUnit {
        /// Which input.
        what: &'static str,
        /// Its Euclidean norm.
        norm: f64,
        /// The tolerance on `|norm − 1|` that was applied.
        tolerance: f64,
    },
    /// A zero vector (or quaternion) where a direction is needed.
    Zero {
        /// Which input.
        what: &'static str,
    },
    /// A matrix that is not orthogonal within the tolerance.
    NotOrthogonal {
        /// Largest absolute element of `MᵀM − I`.
        deviation: f64,
        /// The tolerance that was applied.
        tolerance: f64,
    },
    /// A singular matrix (determinant 0), accepted by a tolerance of 1/3 or
    /// more: it has no handedness, so neither an orthogonal matrix nor a
    /// rotation can be made of it.
    Singular {
        /// Largest absolute element of `MᵀM − I`.
        deviation: f64,
    },
    /// An improper matrix (det = −1) where a proper rotation is needed.
    Improper {
        /// Its determinant.
        determinant: f64,
    },
    /// A (p, q, r) diagonal outside the tetrahedron of real (P, Q, R, S).
    OutsideTetrahedron {
        /// The offending diagonal.
        pqr: [f64; 3],
        /// The most negative of `1+p−q−r, 1−p+q−r, 1−p−q+r, 1+p+q+r`.
        worst: f64,
    },
    /// A half-turn (θ = π) where the form has no finite value (Gibbs vector).
    HalfTurn {
        /// The axis of the half-turn (unit).
        axis: [f64; 3],
    },
    /// Text that does not name an Euler sequence.
    InvalidSequence {
        /// What a sequence looks like.
        reason: &'static str,
    },
    /// An angle triple that cannot be solved (e.g. the target is unreachable).
    Unreachable {
        /// Why, in words.
        reason: &'static str,
    },
    /// A 4×4 matrix taken as a rigid transform whose last row is not
    /// (0, 0, 0, 1).
    NotRigid {
        /// Largest absolute deviation of the last row from (0, 0, 0, 1).
        deviation: f64,
    },
    /// An iterative solver did not converge.
    NoConvergence {
        /// Iterations done.
        iterations: u32,
        /// Residual (Frobenius norm of the matrix difference) at the end.
        residual: f64,
    },
}

impl fmt::Display for RotationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { what } => write!(f, "{what} contains a NaN or infinite value"),
            Self::NotUnit { what, norm, tolerance } => write!(
                f,
                "{what} must be unit but its norm is {norm} (|norm - 1| = {:e} exceeds {tolerance:e}); \
                 use the normalising constructor if this is intended",
                (norm - 1.0).abs()
            ),
            Self::Zero { what } => write!(f, "{what} is zero and has no direction"),
            Self::NotOrthogonal { deviation, tolerance } => write!(
                f,
                "matrix is not orthogonal: max |M^T M - I| = {deviation:e} exceeds {tolerance:e}; \
                 a matrix written with few decimals is accepted by Rotation3::try_from_rounded \
                 (tolerance from its digits), and Rotation3::try_nearest projects any matrix \
                 to the nearest rotation"
            ),
            Self::Singular { deviation } => write!(
                f,
                "matrix is singular (determinant 0, max |M^T M - I| = {deviation:e}): it has \
                 no handedness, so it is no orthogonal matrix at any tolerance"
            ),
            Self::Improper { determinant } => write!(
                f,
                "matrix is improper (determinant {determinant}); a proper rotation (det +1) is needed"
            ),
            Self::OutsideTetrahedron { pqr, worst } => write!(
                f,
                "(p, q, r) = ({}, {}, {}) lies outside the tetrahedron of real (P, Q, R, S) \
                 (a radicand is {worst})",
                pqr[0], pqr[1], pqr[2]
            ),
            Self::HalfTurn { axis } => write!(
                f,
                "the rotation is a half-turn about ({}, {}, {}); its rotation (Gibbs) vector is infinite",
                axis[0], axis[1], axis[2]
            ),
            Self::InvalidSequence { reason } => write!(f, "not an Euler sequence: {reason}"),
            Self::Unreachable { reason } => write!(f, "no solution: {reason}"),
            Self::NotRigid { deviation } => write!(
                f,
                "4x4 matrix is not a rigid transform: its last row differs from (0, 0, 0, 1) by {deviation:e}"
            ),
            Self::NoConvergence { iterations, residual } => write!(
                f,
                "iteration did not converge after {iterations} steps (residual {residual:e})"
            ),
        }
    }
}

impl core::error::Error for RotationError {}

/// Checks that every value is finite.
pub(crate) fn check_finite<T: crate::Real>(
    what: &'static str,
    values: &[T],
) -> Result<(), RotationError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(RotationError::NonFinite { what })
    }
}

/// Checks that `norm` is within `tolerance` of 1.
pub(crate) fn check_unit<T: crate::Real>(
    what: &'static str,
    norm: T,
    tolerance: T,
) -> Result<(), RotationError> {
    if (norm - T::ONE).abs() <= tolerance {
        Ok(())
    } else {
        Err(RotationError::NotUnit {
            what,
            norm: norm.to_f64(),
            tolerance: tolerance.to_f64(),
        })
    }
}
