//! Derivatives of rotations for refinement: the derivative of a rotation
//! about an axis, the left and right Jacobians of SO(3) and their
//! inverses, and the derivatives of the matrix with respect to Euler,
//! diffractometer and goniometer angles and to the rotation vector.
//!
//! **One rule behind them all.** If `R = L A(θ) M` where `A(θ)` turns
//! about the fixed unit axis `a`, then `dR/dθ = L [a]× A M =
//! [L a]× R`: the derivative is the cross-product matrix of the *current*
//! axis (the axis carried by every rotation applied after it) times `R`.
//! `[v]×` is the matrix of `x ↦ v × x` ([`cross_matrix`]).
//!
//! **Jacobians of SO(3).** For the rotation vector φ (|φ| = θ),
//! `exp(φ + δ) ≈ exp(J_l(φ) δ) exp(φ) ≈ exp(φ) exp(J_r(φ) δ)` with
//!
//! ```text
//! J_l(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²,   J_r(φ) = J_l(−φ)
//! J_l⁻¹(φ) = I − ½[φ]× + (1 − (θ/2) cot(θ/2))/θ² [φ]×²,     J_r⁻¹(φ) = J_l⁻¹(−φ)
//! ```
//!
//! (the coefficients switch to their Taylor series below θ = 1/4, so they
//! are accurate at and near 0; the inverse is singular at θ = 2π). `J_l`
//! is also the `V` of the SE(3) exponential ([`crate::RigidTransform::exp`]).
//!
//! All derivatives are tested against central finite differences in f64
//! (`tests/jacobian.rs`).

use crate::compose::power::{v_coefficients, v_inverse_coefficient};
use crate::{
    Diffractometer, EulerAngles, EulerFrame, Matrix3, Real, RotationVector, ThreeAxes, Vec3,
};

/// The cross-product matrix `[v]×`, with `[v]× x = v × x`.
#[must_use]
pub fn cross_matrix<T: Real>(v: Vec3<T>) -> Matrix3<T> {
    Matrix3::from_rows([
        [T::ZERO, -v.z, v.y],
        [v.z, T::ZERO, -v.x],
        [-v.y, v.x, T::ZERO],
    ])
}

/// `dR/dθ` of `R(axis, θ)`, the rotation through `angle` about the unit
/// `axis` (dxtbx's `rotation_matrix_differential`): `[n]× R(n, θ)`.
///
/// ```
/// use rotcore::{jacobian::rotation_derivative_about, Vec3};
/// // d/dθ Rz(θ) at θ = 0 is [z]×.
/// let d = rotation_derivative_about(Vec3::Z, 0.0_f64);
/// assert_eq!(d.m[1][0], 1.0);
/// assert_eq!(d.m[0][1], -1.0);
/// ```
#[must_use]
pub fn rotation_derivative_about<T: Real>(axis: Vec3<T>, angle: T) -> Matrix3<T> {
    let r = crate::goniometer::rotation_about_axis(axis, angle);
    cross_matrix(axis).mul_mat(r.matrix())
}

fn identity_plus<T: Real>(phi: Vec3<T>, first: T, second: T) -> Matrix3<T> {
    let k = cross_matrix(phi);
    let k2 = k.mul_mat(&k);
    let mut m = Matrix3::IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            m.m[i][j] += first * k.m[i][j] + second * k2.m[i][j];
        }
    }
    m
}

/// The left Jacobian `J_l(φ)` of SO(3): `exp(φ + δ) ≈ exp(J_l δ) exp(φ)`.
#[must_use]
pub fn left_jacobian<T: Real>(phi: Vec3<T>) -> Matrix3<T> {
    let (b, c) = v_coefficients(phi.norm());
    identity_plus(phi, b, c)
}

/// The right Jacobian `J_r(φ) = J_l(−φ)`: `exp(φ + δ) ≈ exp(φ) exp(J_r δ)`.
#[must_use]
pub fn right_jacobian<T: Real>(phi: Vec3<T>) -> Matrix3<T> {
    left_jacobian(-phi)
}

/// `J_l(φ)⁻¹` in closed form (|φ| < 2π): the derivative of the logarithm,
/// `log(exp(δ) exp(φ)) ≈ φ + J_l⁻¹ δ`.
///
/// ```
/// use rotcore::jacobian::{left_jacobian, left_jacobian_inverse};
/// use rotcore::Vec3;
/// let phi = Vec3::new(0.4, -1.2, 2.0_f64);
/// let p = left_jacobian(phi).mul_mat(&left_jacobian_inverse(phi));
/// assert!(p.max_abs_diff(&rotcore::Matrix3::IDENTITY) < 1e-14);
/// ```
#[must_use]
pub fn left_jacobian_inverse<T: Real>(phi: Vec3<T>) -> Matrix3<T> {
    identity_plus(phi, -T::HALF, v_inverse_coefficient(phi.norm()))
}

/// `J_r(φ)⁻¹ = J_l(−φ)⁻¹`: `log(exp(φ) exp(δ)) ≈ φ + J_r⁻¹ δ`.
#[must_use]
pub fn right_jacobian_inverse<T: Real>(phi: Vec3<T>) -> Matrix3<T> {
    left_jacobian_inverse(-phi)
}

/// `[a]× R` for each of a chain of axes: `R = R(aₙ, θₙ) … R(a₁, θ₁)`
/// (`axes[0]` applied first, any number of axes, not necessarily
/// orthogonal; unit axes are the caller's promise). Writes `dR/dθₖ` to
/// `out[k]` for `k < min(axes.len(), angles.len(), out.len())`.
///
/// ```
/// use rotcore::{jacobian::axis_chain_derivatives, Matrix3, Vec3};
/// let axes = [Vec3::Z, Vec3::X, Vec3::Z];
/// let mut d = [Matrix3::IDENTITY; 3];
/// axis_chain_derivatives(&axes, &[0.1, 0.2, 0.3_f64], &mut d);
/// ```
pub fn axis_chain_derivatives<T: Real>(axes: &[Vec3<T>], angles: &[T], out: &mut [Matrix3<T>]) {
    let n = axes.len().min(angles.len()).min(out.len());
    let mut r = Matrix3::IDENTITY;
    for k in 0..n {
        r = crate::goniometer::rotation_about_axis(axes[k], angles[k])
            .matrix()
            .mul_mat(&r);
    }
    // The current axis of k is carried by every rotation after it.
    let mut left = Matrix3::IDENTITY;
    for k in (0..n).rev() {
        out[k] = cross_matrix(left.mul_vec(axes[k])).mul_mat(&r);
        left = left.mul_mat(crate::goniometer::rotation_about_axis(axes[k], angles[k]).matrix());
    }
}

impl<T: Real> ThreeAxes<T> {
    /// `[dR/dθ1, dR/dθ2, dR/dθ3]` of [`ThreeAxes::rotation_at`].
    #[must_use]
    pub fn derivatives(&self, angles: [T; 3]) -> [Matrix3<T>; 3] {
        let mut out = [Matrix3::IDENTITY; 3];
        axis_chain_derivatives(&self.axes(), &angles, &mut out);
        out
    }
}

impl<T: Real> EulerAngles<T> {
    /// `dR/d(angles[k])` for each angle in reading order, for either frame.
    ///
    /// ```
    /// use rotcore::{EulerAngleSpec, EulerAngles, EulerFrame, EulerSequence};
    /// let e = EulerAngles::try_new(
    ///     EulerAngleSpec::new(EulerSequence::ZYZ, EulerFrame::Intrinsic), [0.1, 0.2, 0.3_f64]).unwrap();
    /// let d = e.derivatives();
    /// assert_eq!(d.len(), 3);
    /// ```
    #[must_use]
    pub fn derivatives(&self) -> [Matrix3<T>; 3] {
        let axes = self.spec.sequence.axes().map(|a| a.unit::<T>());
        let mut out = [Matrix3::IDENTITY; 3];
        match self.spec.frame {
            // Extrinsic: the letters are applied in reading order.
            EulerFrame::Extrinsic => axis_chain_derivatives(&axes, &self.angles, &mut out),
            // Intrinsic: R = A₀ A₁ A₂, the last letter applied first.
            EulerFrame::Intrinsic => {
                let rev_axes = [axes[2], axes[1], axes[0]];
                let a = self.angles;
                let mut rev = [Matrix3::IDENTITY; 3];
                axis_chain_derivatives(&rev_axes, &[a[2], a[1], a[0]], &mut rev);
                out = [rev[2], rev[1], rev[0]];
            }
        }
        out
    }
}

impl<T: Real> Diffractometer<T> {
    /// `[dR/dω, dR/dχ, dR/dφ]` of `R = Rz(−ω) Ry(χ) Rz(−φ)`.
    #[must_use]
    pub fn derivatives(&self) -> [Matrix3<T>; 3] {
        let axes = [-Vec3::Z, Vec3::Y, -Vec3::Z];
        let mut d = [Matrix3::IDENTITY; 3];
        axis_chain_derivatives(&axes, &[self.phi, self.chi, self.omega], &mut d);
        [d[2], d[1], d[0]]
    }
}

impl<T: Real> RotationVector<T> {
    /// `∂R/∂rₖ` of `R = exp([r]×)` for k = x, y, z: `[J_l(r) eₖ]× R`.
    #[must_use]
    pub fn matrix_derivatives(&self) -> [Matrix3<T>; 3] {
        let r = self.to_quaternion().to_matrix();
        let j = left_jacobian(self.vector());
        [0, 1, 2].map(|k| cross_matrix(j.col(k)).mul_mat(&r))
    }

    /// The derivative of the matrix → rotation-vector map: the change of
    /// `r = log R` for a change `dR` of `R = exp([r]×)` (a tangent at `R`,
    /// `dR = [δ]× R`), `dr = J_l⁻¹(r) δ` with `δ = vee(dR Rᵀ)`. Valid for
    /// |r| < π, where the logarithm is smooth.
    #[must_use]
    pub fn differential_of_log(&self, dr_matrix: &Matrix3<T>) -> Vec3<T> {
        let r = self.to_quaternion().to_matrix();
        let w = dr_matrix.mul_mat(&r.transpose());
        // vee of the skew part.
        let delta = Vec3::new(
            (w.m[2][1] - w.m[1][2]) * T::HALF,
            (w.m[0][2] - w.m[2][0]) * T::HALF,
            (w.m[1][0] - w.m[0][1]) * T::HALF,
        );
        left_jacobian_inverse(self.vector()).mul_vec(delta)
    }
}
