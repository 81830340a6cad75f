//! The goniometer solvers: three designated axes (closed form and Newton),
//! two axes, and the kappa geometry. The free functions of the same subject
//! live in [`crate::goniometer`].

use crate::forms::euler::LockedCombination;
use crate::goniometer::rotation_about_axis;
use crate::linalg::real::at_most;
use crate::{Diffractometer, Matrix3, Real, Rotation3, RotationError, Vec3};

/// The signed angle about unit `axis` that turns `from` into `to`
/// (projected onto the plane normal to the axis); `None` when either
/// projection vanishes.
fn turn_about<T: Real>(axis: Vec3<T>, from: Vec3<T>, to: Vec3<T>) -> Option<T> {
    let f = from - axis * axis.dot(from);
    let t = to - axis * axis.dot(to);
    let tiny = T::from_u32(64) * T::EPSILON;
    if f.norm() <= tiny || t.norm() <= tiny {
        return None;
    }
    Some(axis.dot(f.cross(t)).atan2(f.dot(t)))
}
/// The solutions of a three-axis factorisation.
///
/// # Examples
///
/// ```
/// use rotcore::{AxisSolution, ThreeAxes, Vec3};
/// // Z, X, Z axes (proper Euler): at θ2 = 0 the first and third axes line up.
/// let axes = ThreeAxes::try_new(Vec3::Z, Vec3::X, Vec3::Z)?;
/// match axes.solve(&axes.rotation_at([0.4_f64, 0.0, 0.5]))? {
///     AxisSolution::Family { theta2, value, .. } => {
///         assert!(theta2.abs() < 1e-15);
///         assert!((value - 0.9).abs() < 1e-14); // only θ1 + θ3 is determinate
///     }
///     other => panic!("expected a family, got {other:?}"),
/// }
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisSolution<T> {
    /// Two distinct angle triples (θ1, θ2, θ3).
    Two([[T; 3]; 2]),
    /// The two solutions coincide (the target is at the edge of reach).
    One([T; 3]),
    /// The first and third axes line up: θ2 is fixed and only the
    /// combination (θ1 + θ3 for [`LockedCombination::Sum`], θ3 − θ1 for
    /// [`LockedCombination::Difference`]) is determinate. `example` sets
    /// θ1 = 0.
    Family {
        /// The determinate θ2.
        theta2: T,
        /// Which combination of θ1 and θ3 is determinate.
        combination: LockedCombination,
        /// Its value.
        value: T,
        /// One member, with θ1 = 0.
        example: [T; 3],
    },
}

impl<T: Real> AxisSolution<T> {
    /// The solutions as a fixed array and a count (families give their example).
    #[must_use]
    pub fn triples(&self) -> ([[T; 3]; 2], usize) {
        match *self {
            Self::Two(s) => (s, 2),
            Self::One(s) => ([s, s], 1),
            Self::Family { example, .. } => ([example, example], 1),
        }
    }
}

/// Three designated axes (a goniometer), `a1` applied first.
///
/// # Examples
///
/// ```
/// use rotcore::{ThreeAxes, Vec3};
/// // a1 turns first: R = R(a3, θ3) R(a2, θ2) R(a1, θ1); axes need not be
/// // orthogonal (they are normalised here).
/// let axes = ThreeAxes::try_new(Vec3::Z, Vec3::new(0.0, 1.0, 1.0), Vec3::X)?;
/// let target = axes.rotation_at([0.3_f64, -0.4, 1.1]);
/// let (triples, n) = axes.solve(&target)?.triples();
/// assert_eq!(n, 2);
/// for t in &triples[..n] {
///     assert!(axes.rotation_at(*t).matrix().max_abs_diff(target.matrix()) < 1e-14);
/// }
/// assert!(triples.iter().any(|t| (t[0] - 0.3).abs() < 1e-12 && (t[1] + 0.4).abs() < 1e-12));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThreeAxes<T> {
    axes: [Vec3<T>; 3],
}

/// Upper bound on the damping increases tried within one Newton iteration.
const MAX_DAMPING_STEPS: u32 = 32;

/// Checks and normalises axes; consecutive axes must not be parallel.
fn unit_axes<T: Real, const N: usize>(axes: [Vec3<T>; N]) -> Result<[Vec3<T>; N], RotationError> {
    let mut out = axes;
    for (o, a) in out.iter_mut().zip(axes) {
        crate::error::check_finite("axis", &a.to_array())?;
        *o = a
            .try_normalize()
            .ok_or(RotationError::Zero { what: "axis" })?;
    }
    for w in out.windows(2) {
        if w[0].cross(w[1]).norm() <= T::from_u32(64) * T::EPSILON {
            return Err(RotationError::Unreachable {
                reason: "consecutive axes are parallel, so their angles are not separable",
            });
        }
    }
    Ok(out)
}

impl<T: Real> ThreeAxes<T> {
    /// Checked constructor: finite, non-zero axes (normalised here),
    /// consecutive axes not parallel.
    ///
    /// # Errors
    /// [`RotationError::NonFinite`], [`RotationError::Zero`], or
    /// [`RotationError::Unreachable`] for parallel consecutive axes.
    pub fn try_new(a1: Vec3<T>, a2: Vec3<T>, a3: Vec3<T>) -> Result<Self, RotationError> {
        Ok(Self {
            axes: unit_axes([a1, a2, a3])?,
        })
    }
    /// The unit axes (a1, a2, a3).
    #[must_use]
    pub const fn axes(&self) -> [Vec3<T>; 3] {
        self.axes
    }
    /// The rotation at the setting `angles` = (θ1, θ2, θ3):
    /// `R(a3, θ3) R(a2, θ2) R(a1, θ1)`.
    #[must_use]
    pub fn rotation_at(&self, angles: [T; 3]) -> Rotation3<T> {
        let [a1, a2, a3] = self.axes;
        rotation_about_axis(a3, angles[2])
            * rotation_about_axis(a2, angles[1])
            * rotation_about_axis(a1, angles[0])
    }

    /// Every angle triple reaching `target`, in closed form.
    ///
    /// # Errors
    /// [`RotationError::Unreachable`] when no triple exists.
    pub fn solve(&self, target: &Rotation3<T>) -> Result<AxisSolution<T>, RotationError> {
        let [a1, a2, a3] = self.axes;
        let ra1 = target.rotate(a1);
        let c12 = a2.dot(a1);
        let c23 = a2.dot(a3);
        let a = a3.dot(a1) - c23 * c12;
        let b = a3.dot(a2.cross(a1));
        let c = c23 * c12;
        let d = a3.dot(ra1);
        let rho = a.hypot(b);
        let rhs = d - c;
        let slack = T::from_u32(64) * T::EPSILON;
        if rhs.abs() > rho + slack {
            return Err(RotationError::Unreachable {
                reason: "the angle between the target's image of a1 and a3 is outside the range \
                         that rotation about a2 can produce",
            });
        }
        let base = b.atan2(a);
        let cosv = (rhs / rho).max(-T::ONE).min(T::ONE);
        // acos through atan2 for accuracy near ±1.
        let spread = (T::ONE - cosv * cosv).max(T::ZERO).sqrt().atan2(cosv);
        let candidates = [(base + spread).wrap_angle(), (base - spread).wrap_angle()];
        let tangent = spread.abs() <= T::EPSILON.sqrt() * T::from_u32(4);
        let mut out = [[T::ZERO; 3]; 2];
        for (k, t2) in candidates.into_iter().enumerate() {
            let v2 = rotation_about_axis(a2, t2).rotate(a1);
            let Some(t3) = turn_about(a3, v2, ra1) else {
                // a1 carried onto ±a3: the family.
                let r2 = rotation_about_axis(a2, t2);
                let residual = target.matrix().mul_mat(&r2.matrix().transpose());
                let t3 = residual.angle_about(a3).wrap_angle();
                let combination = if a3.dot(v2) > T::ZERO {
                    LockedCombination::Sum
                } else {
                    LockedCombination::Difference
                };
                return Ok(AxisSolution::Family {
                    theta2: t2,
                    combination,
                    value: t3,
                    example: [T::ZERO, t2, t3],
                });
            };
            let left = rotation_about_axis(a3, t3) * rotation_about_axis(a2, t2);
            let residual = left.matrix().transpose().mul_mat(target.matrix());
            let t1 = residual.angle_about(a1).wrap_angle();
            out[k] = [t1, t2, t3.wrap_angle()];
        }
        if tangent {
            Ok(AxisSolution::One(out[0]))
        } else {
            Ok(AxisSolution::Two(out))
        }
    }

    /// Linearised iterative (Newton) solution from `start`: the error
    /// rotation `e = log(R P(θ)ᵀ)` is driven to zero with the Jacobian of
    /// laboratory-frame angular velocities `J = [R3 R2 a1, R3 a2, a3]`.
    /// Each step solves `(JᵀJ + λI) Δ = Jᵀe` (Levenberg–Marquardt damping,
    /// so the singular Jacobian at a lined-up start — e.g. the identity for
    /// Z-X-Z axes — is crossed), accepting only steps that lower |e|; λ
    /// shrinks after a success, so the end game is Gauss–Newton.
    ///
    /// A step moves no angle by more than 1 rad (a longer one is scaled
    /// down whole): the linearisation holds only near θ, so a far start is
    /// walked towards the solution its path leads to instead of jumping by
    /// a long extrapolated step. From 2.5 rad away along θ1 alone, two
    /// iterations leave |e| ≈ 0.5.
    ///
    /// # Errors
    /// [`RotationError::NoConvergence`] when |e| does not fall below `64 ε`
    /// within `max_iterations`, or no step lowers it (unreachable target).
    pub fn solve_newton(
        &self,
        target: &Rotation3<T>,
        start: [T; 3],
        max_iterations: u32,
    ) -> Result<[T; 3], RotationError> {
        let [a1, a2, a3] = self.axes;
        let tol = T::from_u32(64) * T::EPSILON;
        let error = |th: &[T; 3]| {
            let p = self.rotation_at(*th);
            let q = (*target * p.inverse()).to_quaternion();
            crate::RotationVector::from_quaternion(&q).vector()
        };
        let mut th = start;
        let mut e = error(&th);
        let mut lambda = T::from_f64(1e-3);
        let lambda_max = T::from_f64(1e8);
        for it in 0..max_iterations {
            let residual = e.norm();
            if residual <= tol {
                return Ok(th.map(Real::wrap_angle));
            }
            let r2 = rotation_about_axis(a2, th[1]);
            let r3 = rotation_about_axis(a3, th[2]);
            let j = Matrix3::from_cols((r3 * r2).rotate(a1), r3.rotate(a2), a3);
            let jt = j.transpose();
            let g = jt.mul_vec(e);
            let jtj = jt.mul_mat(&j);
            // Damping grows tenfold per rejected step from at least 1e-15 to
            // 1e8: 23 tries; the cap also holds when λ is NaN.
            let mut stepped = false;
            for _ in 0..MAX_DAMPING_STEPS {
                let mut a = jtj;
                for k in 0..3 {
                    a.m[k][k] += lambda;
                }
                let det = a.determinant();
                let cols = [a.col(0), a.col(1), a.col(2)];
                let mut delta = [T::ZERO; 3];
                for (k, d) in delta.iter_mut().enumerate() {
                    let mut c = cols;
                    c[k] = g;
                    *d = Matrix3::from_cols(c[0], c[1], c[2]).determinant() / det;
                }
                let biggest = delta.iter().fold(T::ZERO, |m, d| m.max(d.abs()));
                let scale = if biggest > T::ONE {
                    biggest.recip()
                } else {
                    T::ONE
                };
                let trial: [T; 3] = core::array::from_fn(|k| th[k] + delta[k] * scale);
                let e2 = error(&trial);
                if det.is_finite() && e2.norm() < residual {
                    th = trial;
                    e = e2;
                    lambda = (lambda * T::from_f64(0.1)).max(T::from_f64(1e-15));
                    stepped = true;
                    break;
                }
                lambda *= T::from_u32(10);
                if !at_most(lambda, lambda_max) {
                    break;
                }
            }
            if !stepped {
                // No step lowered |e|: unreachable target or a stationary point.
                return Err(RotationError::NoConvergence {
                    iterations: it,
                    residual: residual.to_f64(),
                });
            }
        }
        Err(RotationError::NoConvergence {
            iterations: max_iterations,
            residual: e.norm().to_f64(),
        })
    }
}

/// Two designated axes, `a1` first: `R = R(a2, θ2) R(a1, θ1)`.
///
/// # Examples
///
/// ```
/// use rotcore::{Rotation3, TwoAxes, Vec3};
/// // R = R(a2, θ2) R(a1, θ1), a1 first.
/// let two = TwoAxes::try_new(Vec3::X, Vec3::Z)?;
/// let [a, b] = two.solve(&two.rotation_at([0.2_f64, -0.7]), 1e-12)?;
/// assert!((a - 0.2).abs() < 1e-12 && (b + 0.7).abs() < 1e-12);
/// // Not every rotation is a product about two given axes.
/// assert!(two.solve(&Rotation3::about_y(0.5), 1e-9).is_err());
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoAxes<T> {
    axes: [Vec3<T>; 2],
}

impl<T: Real> TwoAxes<T> {
    /// Checked constructor (as [`ThreeAxes::try_new`]).
    ///
    /// # Errors
    /// As [`ThreeAxes::try_new`].
    pub fn try_new(a1: Vec3<T>, a2: Vec3<T>) -> Result<Self, RotationError> {
        Ok(Self {
            axes: unit_axes([a1, a2])?,
        })
    }
    /// The rotation at the setting `angles` = (θ1, θ2): `R(a2, θ2) R(a1, θ1)`.
    #[must_use]
    pub fn rotation_at(&self, angles: [T; 2]) -> Rotation3<T> {
        rotation_about_axis(self.axes[1], angles[1]) * rotation_about_axis(self.axes[0], angles[0])
    }
    /// The angles reaching `target`, unique when they exist.
    ///
    /// # Errors
    /// [`RotationError::Unreachable`] when the target is not a product of
    /// rotations about these axes (`a2ᵀ R a1 ≠ a2·a1`, or the residual
    /// check fails), with the tolerance `tolerance` on matrix elements.
    pub fn solve(&self, target: &Rotation3<T>, tolerance: T) -> Result<[T; 2], RotationError> {
        let [a1, a2] = self.axes;
        let ra1 = target.rotate(a1);
        let unreachable = RotationError::Unreachable {
            reason:
                "two axes reach only rotations that keep the angle between a2 and the image of a1",
        };
        if (a2.dot(ra1) - a2.dot(a1)).abs() > tolerance {
            return Err(unreachable);
        }
        let t2 = turn_about(a2, a1, ra1).unwrap_or(T::ZERO);
        let residual = rotation_about_axis(a2, t2)
            .matrix()
            .transpose()
            .mul_mat(target.matrix());
        let t1 = residual.angle_about(a1);
        let angles = [t1.wrap_angle(), t2.wrap_angle()];
        if self
            .rotation_at(angles)
            .matrix()
            .max_abs_diff(target.matrix())
            > tolerance
        {
            return Err(unreachable);
        }
        Ok(angles)
    }
}
/// Kappa goniometer: ω (about −Z, as the Eulerian ω of docs/SPEC.md §3), κ about
/// an axis tilted by α from the ω axis towards +Y, and φ (about −Z at
/// κ = 0). `R = R(−Z, ω_κ) R(k, κ) R(−Z, φ_κ)`. The Eulerian χ it reaches
/// satisfies |χ| ≤ 2α.
///
/// # Examples
///
/// ```
/// use rotcore::{Diffractometer, Kappa};
/// // α = 50°: reaches Eulerian χ up to 100°.
/// let kappa = Kappa::try_new(50f64.to_radians())?;
/// let target = Diffractometer::try_from_degrees(0.0, 90.0, 0.0)?;
/// let (triples, n) = kappa.kappa_settings(&target)?.triples();
/// assert_eq!(n, 2);
/// // Triples come in application order (φ_κ, κ, ω_κ); one of them is
/// // (ω_κ, κ, φ_κ) = (−57.045°, 134.756°, −57.045°) (docs/SPEC.md §9).
/// let has = |t: &[f64; 3]| (t[1].to_degrees() - 134.755_924).abs() < 1e-5;
/// assert!(triples.iter().any(has));
/// for [phi, k, omega] in triples {
///     let r = kappa.rotation_at(omega, k, phi);
///     assert!(r.matrix().max_abs_diff(target.to_rotation().matrix()) < 1e-14);
/// }
/// // χ beyond 2α cannot be reached.
/// assert!(kappa.kappa_settings(&Diffractometer::try_from_degrees(0.0, 120.0, 0.0)?).is_err());
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kappa<T> {
    alpha: T,
    axes: ThreeAxes<T>,
}

impl<T: Real> Kappa<T> {
    /// The geometry for kappa-axis tilt `alpha` (radians; 50° on common
    /// instruments).
    ///
    /// # Errors
    /// [`RotationError::Unreachable`] for α = 0 or π (κ axis parallel to ω).
    pub fn try_new(alpha: T) -> Result<Self, RotationError> {
        let (s, c) = alpha.sin_cos();
        let omega = -Vec3::Z;
        let kappa = Vec3::new(T::ZERO, s, -c);
        Ok(Self {
            alpha,
            axes: ThreeAxes::try_new(omega, kappa, omega)?,
        })
    }
    /// The tilt α.
    #[must_use]
    pub const fn alpha(&self) -> T {
        self.alpha
    }
    /// The axes (φ, κ, ω) in application order.
    #[must_use]
    pub const fn axes(&self) -> &ThreeAxes<T> {
        &self.axes
    }
    /// The rotation at the kappa setting (ω_κ, κ, φ_κ).
    #[must_use]
    pub fn rotation_at(&self, omega: T, kappa: T, phi: T) -> Rotation3<T> {
        self.axes.rotation_at([phi, kappa, omega])
    }
    /// Both Eulerian settings (ω, χ, φ) of a kappa setting.
    #[must_use]
    pub fn eulerian_settings(&self, omega: T, kappa: T, phi: T) -> [Diffractometer<T>; 2] {
        let d = Diffractometer::factorize(&self.rotation_at(omega, kappa, phi)).angles;
        [d, d.alternative()]
    }
    /// The kappa settings reaching an Eulerian setting, as triples in
    /// application order (φ_κ, κ, ω_κ) (closed form, both solutions).
    ///
    /// # Errors
    /// [`RotationError::Unreachable`] when |χ| > 2α.
    pub fn kappa_settings(&self, d: &Diffractometer<T>) -> Result<AxisSolution<T>, RotationError> {
        let chi = d.chi.wrap_angle().abs();
        let limit = T::TWO * self.alpha.abs();
        if chi > limit + T::from_u32(64) * T::EPSILON {
            return Err(RotationError::Unreachable {
                reason: "|chi| exceeds twice the kappa tilt alpha",
            });
        }
        self.axes.solve(&d.to_rotation())
    }
}
