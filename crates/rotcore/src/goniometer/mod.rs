//! Factorisation of a rotation into rotations about designated axes
//! (docs/SPEC.md §3 and §6, Diamond 1990): goniometer angles.
//!
//! Axes are unit vectors in the laboratory frame at the zero setting; `a1`
//! is applied first (nearest the crystal), so the product is
//! `R = R(a3, θ3) R(a2, θ2) R(a1, θ1)`. Axes need not be orthogonal.
//!
//! **Closed form.** `a1` is fixed by `R(a1, θ1)`, so
//! `a3ᵀ R(a2, θ2) a1 = a3ᵀ R a1`, which reads
//! `A cos θ2 + B sin θ2 = d − C` with `A = a3·a1 − (a2·a3)(a2·a1)`,
//! `B = a3·(a2 × a1)`, `C = (a2·a3)(a2·a1)`, `d = a3ᵀ R a1`. It has two
//! solutions when `|d − C| < √(A² + B²)`, one at equality, none beyond
//! (the target is unreachable). θ3 then turns `R(a2, θ2) a1` into `R a1`
//! about `a3`, and θ1 is the residual rotation about `a1`. When
//! `R(a2, θ2) a1 = ±a3` the first and third axes line up and only
//! `θ3 ± θ1` is determinate: a one-parameter family.
//!
//! Angles are returned in (−π, π].
//!
//! The solver types ([`ThreeAxes`], [`crate::TwoAxes`], [`crate::Kappa`],
//! [`AxisSolution`]) are at the crate root; this module holds the free
//! functions.

pub(crate) mod axes;

use crate::{AxisAngle, AxisSolution, Real, Rotation3, RotationError, ThreeAxes, Vec3};

/// A rotation through `angle` about `axis` (normalised here; a zero or
/// non-finite axis gives the identity).
#[must_use]
pub fn rotation_about_axis<T: Real>(axis: Vec3<T>, angle: T) -> Rotation3<T> {
    AxisAngle::try_from_unnormalized(axis, angle)
        .map(|a| a.to_rotation())
        .unwrap_or(Rotation3::IDENTITY)
}

/// Rotations about `axes` (applied in slice order, first = nearest the
/// crystal) with all angles given but three (`None`): solves for the three.
/// Returns the solution and the indices of the unknown angles.
///
/// The known rotations are folded into the target and the axes:
/// `X R(b, θ) Y = X Y R(Y⁻¹ b, θ)`, which leaves a three-axis problem.
///
/// # Errors
/// [`RotationError::Unreachable`] unless exactly three angles are unknown,
/// or when no solution exists.
pub fn solve_with_known<T: Real>(
    axes: &[Vec3<T>],
    angles: &[Option<T>],
    target: &Rotation3<T>,
) -> Result<(AxisSolution<T>, [usize; 3]), RotationError> {
    let bad = RotationError::Unreachable {
        reason: "give one angle per axis, all but three of them known",
    };
    if axes.len() != angles.len() {
        return Err(bad);
    }
    let mut unknown = [0usize; 3];
    let mut count = 0;
    for (i, a) in angles.iter().enumerate() {
        if a.is_none() {
            if count == 3 {
                return Err(bad);
            }
            unknown[count] = i;
            count += 1;
        }
    }
    if count != 3 {
        return Err(bad);
    }
    let known = |i: usize| rotation_about_axis(axes[i], angles[i].unwrap_or(T::ZERO));
    let product =
        |from: usize, to: usize| (from..to).fold(Rotation3::IDENTITY, |acc, i| known(i) * acc);
    let [i, j, k] = unknown;
    let n = product(0, i); // before the first unknown
    let m1 = product(i + 1, j);
    let m2 = product(j + 1, k);
    let l = product(k + 1, axes.len());
    let m = m2 * m1;
    let b1 = axes[i];
    let b2 = m1.inverse().rotate(axes[j]);
    let b3 = m.inverse().rotate(axes[k]);
    let reduced = m.inverse() * l.inverse() * *target * n.inverse();
    let solver = ThreeAxes::try_new(b1, b2, b3)?;
    Ok((solver.solve(&reduced)?, unknown))
}
