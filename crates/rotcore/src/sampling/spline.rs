//! A C² rotation spline through keyframes (scipy's `RotationSpline`):
//! cubic in the rotation vector on each interval, with angular rate and
//! angular acceleration continuous at every keyframe.
//!
//! **Form.** On `[tᵢ, tᵢ₊₁]`, with `τ = t − tᵢ`,
//! `R(t) = Rᵢ exp(Θᵢ(τ))`, `Θᵢ(τ) = aᵢ τ³ + bᵢ τ² + ωᵢ τ`, and
//! `Θᵢ(Δᵢ) = θᵢ = log(Rᵢ⁻¹ Rᵢ₊₁)`, so the spline passes through every
//! keyframe. The body angular rate is `J_r(Θ) Θ̇` (right Jacobian,
//! [`crate::sampling::jacobian`]), so `ωᵢ` is the body rate at keyframe `i`.
//!
//! **Conditions.** Rate continuity at `tᵢ₊₁` gives
//! `Θ̇ᵢ(Δᵢ) = J_r(θᵢ)⁻¹ ωᵢ₊₁`, which with the end values fixes `aᵢ`, `bᵢ`
//! (cubic Hermite). Acceleration continuity at each interior keyframe `k`
//! and zero angular acceleration at both ends (the natural spline) read
//!
//! ```text
//! (2/Δₖ₋₁) J_r(θₖ₋₁) ωₖ₋₁ + (4/Δₖ₋₁ + 4/Δₖ) ωₖ + (2/Δₖ) J_r(θₖ)⁻¹ ωₖ₊₁
//!     = 6 θₖ₋₁/Δₖ₋₁² + 6 θₖ/Δₖ² − Nₖ₋₁
//! ```
//!
//! (terms with a missing interval dropped at the ends; with
//! [`RotationSpline::try_new_scipy`] the end rates are instead fixed to
//! the chord rates `θ/Δ` of the first and last intervals, as scipy's), where
//! `N = (d/dt J_r(Θ)) Θ̇` at the end of the previous interval is the only
//! non-linear term. As scipy does, the block-tridiagonal system is solved
//! (block Thomas algorithm, 3×3 blocks) with `N` from the previous
//! solution (damped: the step halves when the change grows and regrows
//! while it shrinks), until the rates change by less than 16 ε relative.
//! (`try_new_scipy` makes scipy's plain passes instead, at most 10 from
//! the chord rates, so that its values are scipy's.)
//! The iteration contracts linearly: a few passes for gentle motion, up to a
//! hundred or so for turns of several radians between close keyframes;
//! when it has not settled to 10⁻¹⁰ after 400 passes (violent motion,
//! turns near π between keyframes) building fails with
//! [`InterpolationError::NoConvergence`] rather than return a spline that
//! is not C².
//!
//! Needs the `alloc` feature (on with `std`).

use crate::sampling::interpolate::{check_keyframes, locate, InterpolationError};
use crate::sampling::jacobian::{right_jacobian, right_jacobian_inverse};
use crate::{Matrix3, Quaternion, Real, Vec3};
use alloc::vec::Vec;

/// Passes of the non-linear solve at most.
const MAX_PASSES: u32 = 400;

/// One interval: `R(τ) = start · exp(a τ³ + b τ² + w τ)`.
#[derive(Clone, Copy, Debug)]
struct Segment<T> {
    start: Quaternion<T>,
    a: Vec3<T>,
    b: Vec3<T>,
    w: Vec3<T>,
}

/// The value, angular rate and angular acceleration of a spline at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplineSample<T> {
    /// The rotation.
    pub rotation: Quaternion<T>,
    /// Angular velocity in the fixed (space) frame: `Ṙ = [ω]× R`.
    pub angular_rate: Vec3<T>,
    /// Angular acceleration `dω/dt` in the fixed frame.
    pub angular_acceleration: Vec3<T>,
}

/// The identity at rest.
impl<T: Real> Default for SplineSample<T> {
    fn default() -> Self {
        Self {
            rotation: Quaternion::IDENTITY,
            angular_rate: Vec3::ZERO,
            angular_acceleration: Vec3::ZERO,
        }
    }
}

/// A C² spline through rotations at increasing times (see the module
/// documentation).
///
/// ```
/// use rotcore::{Quaternion, RotationMetric, RotationSpline, Vec3};
/// let times = [0.0, 1.0, 2.5, 4.0_f64];
/// let keys = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0),
///             Vec3::new(1.0, 0.5, 1.0), Vec3::new(0.0, 2.0, 0.0)]
///     .map(Quaternion::exp);
/// let s = RotationSpline::try_new(&times, &keys).unwrap();
/// assert!(s.at(2.5).unwrap().rotation.angle_between(&keys[2]) < 1e-14);
/// let mid = s.at(1.7).unwrap();
/// assert!(mid.angular_rate.norm() > 0.0);
/// assert!(s.at(4.5).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct RotationSpline<T> {
    times: Vec<T>,
    segments: Vec<Segment<T>>,
    end: Quaternion<T>,
    passes: u32,
}

/// `(B₁, C₁) = (B′/θ, C′/θ)` for `B = (1 − cos θ)/θ²`, `C = (θ − sin θ)/θ³`
/// (the derivatives of the Jacobian coefficients), by their series below 1.
fn coefficient_slopes<T: Real>(theta: T) -> (T, T) {
    if theta < T::ONE {
        // B₁ = Σₖ≥₁ (−1)ᵏ 2k θ^(2k−2)/(2k+2)!,  C₁ = Σₖ≥₁ (−1)ᵏ 2k θ^(2k−2)/(2k+3)!
        let t2 = theta.to_f64() * theta.to_f64();
        let (mut b1, mut c1) = (0.0, 0.0);
        let mut pow = 1.0;
        let mut fact = 24.0; // (2k+2)! for k = 1
        for k in 1..12u32 {
            let kf = f64::from(k);
            let sign = if k % 2 == 1 { -1.0 } else { 1.0 };
            let fact3 = fact * (2.0 * kf + 3.0);
            b1 += sign * 2.0 * kf * pow / fact;
            c1 += sign * 2.0 * kf * pow / fact3;
            pow *= t2;
            fact = fact3 * (2.0 * kf + 4.0);
        }
        (T::from_f64(b1), T::from_f64(c1))
    } else {
        let (s, c) = theta.sin_cos();
        let t2 = theta * theta;
        let t3 = t2 * theta;
        let three = T::from_u32(3);
        let b1 = (s / t2 - T::TWO * (T::ONE - c) / t3) / theta;
        let c1 = ((T::ONE - c) / t3 - three * (theta - s) / (t3 * theta)) / theta;
        (b1, c1)
    }
}

/// `N = (d/dt J_r(Θ)) Θ̇` for `J_r = I − B[Θ]× + C[Θ]×²`:
/// `−Ḃ Θ × v + Ċ Θ × (Θ × v) + C v × (Θ × v)` with `v = Θ̇`.
fn jacobian_rate_term<T: Real>(big: Vec3<T>, v: Vec3<T>) -> Vec3<T> {
    let theta = big.norm();
    let (b1, c1) = coefficient_slopes(theta);
    let (_, c) = crate::compose::power::v_coefficients(theta);
    let d = big.dot(v);
    let tv = big.cross(v);
    -(tv * (b1 * d)) + big.cross(tv) * (c1 * d) + v.cross(tv) * c
}

/// General 3×3 inverse (the caller guarantees it is regular).
fn inverse3<T: Real>(m: &Matrix3<T>) -> Matrix3<T> {
    let a = &m.m;
    let mut r = [[T::ZERO; 3]; 3];
    let det = m.determinant();
    for (i, row) in r.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let (r0, r1) = ((j + 1) % 3, (j + 2) % 3);
            let (c0, c1) = ((i + 1) % 3, (i + 2) % 3);
            *e = (a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]) / det;
        }
    }
    Matrix3::from_rows(r)
}

fn add(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let mut r = *a;
    for i in 0..3 {
        for j in 0..3 {
            r.m[i][j] += b.m[i][j];
        }
    }
    r
}

/// How the rates at the first and last keyframes are fixed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ends {
    /// Zero angular acceleration at both ends, solved to rounding.
    Natural,
    /// scipy's: the chord rates `θ/Δ` of the first and last intervals.
    Scipy,
}

/// The keyframe data of the rate equations (all in f64).
struct System {
    dt: Vec<f64>,
    theta: Vec<Vec3<f64>>,
    jr: Vec<Matrix3<f64>>,
    jr_inv: Vec<Matrix3<f64>>,
}

impl System {
    fn new(q: &[Quaternion<f64>], dt: Vec<f64>) -> Self {
        let theta: Vec<Vec3<f64>> = q
            .windows(2)
            .map(|w| (w[0].inverse() * w[1]).log())
            .collect();
        let jr = theta.iter().map(|t| right_jacobian(*t)).collect();
        let jr_inv = theta.iter().map(|t| right_jacobian_inverse(*t)).collect();
        Self {
            dt,
            theta,
            jr,
            jr_inv,
        }
    }

    /// The non-linear term `N` at the end of each interval for the rates `w`.
    fn nonlinear(&self, w: &[Vec3<f64>]) -> Vec<Vec3<f64>> {
        (0..self.theta.len())
            .map(|i| jacobian_rate_term(self.theta[i], self.jr_inv[i].mul_vec(w[i + 1])))
            .collect()
    }

    /// The rates solving the block-tridiagonal rate equations with `N`
    /// held at `nonlinear` (block Thomas algorithm). With [`Ends::Scipy`]
    /// the first and last rows are `ω = w` (the fixed end rates of `w`).
    fn solve(&self, ends: Ends, nonlinear: &[Vec3<f64>], w: &[Vec3<f64>]) -> Vec<Vec3<f64>> {
        let (dt, theta, n) = (&self.dt, &self.theta, w.len());
        let fixed = |k: usize| ends == Ends::Scipy && (k == 0 || k + 1 == n);
        // Block rows: L ω_{k−1} + D ω_k + U ω_{k+1} = rhs.
        let lower = |k: usize| self.jr[k - 1].scale(2.0 / dt[k - 1]);
        let upper = |k: usize| self.jr_inv[k].scale(2.0 / dt[k]);
        let mut rhs = alloc::vec![Vec3::<f64>::ZERO; n];
        let mut c_prime: Vec<Matrix3<f64>> = Vec::with_capacity(n);
        for k in 0..n {
            let (mut dm, mut r, u) = if fixed(k) {
                (Matrix3::IDENTITY, w[k], Matrix3::default())
            } else {
                let mut d = 0.0;
                let mut r = Vec3::ZERO;
                if k >= 1 {
                    d += 4.0 / dt[k - 1];
                    r += theta[k - 1] * (6.0 / (dt[k - 1] * dt[k - 1])) - nonlinear[k - 1];
                }
                if k + 1 < n {
                    d += 4.0 / dt[k];
                    r += theta[k] * (6.0 / (dt[k] * dt[k]));
                }
                let u = if k + 1 < n {
                    upper(k)
                } else {
                    Matrix3::default()
                };
                (Matrix3::IDENTITY.scale(d), r, u)
            };
            if k >= 1 && !fixed(k) {
                let l = lower(k);
                dm = add(&dm, &l.mul_mat(&c_prime[k - 1]).scale(-1.0));
                r -= l.mul_vec(rhs[k - 1]);
            }
            let inv = inverse3(&dm);
            rhs[k] = inv.mul_vec(r);
            c_prime.push(inv.mul_mat(&u));
        }
        // Back substitution.
        let mut new_w = rhs;
        for k in (0..n - 1).rev() {
            new_w[k] = new_w[k] - c_prime[k].mul_vec(new_w[k + 1]);
        }
        new_w
    }

    /// The natural spline's rates: damped passes until they change by
    /// 16 ε relative; the passes made and the last relative change.
    fn natural(&self, n: usize) -> (Vec<Vec3<f64>>, u32, f64) {
        let mut w = alloc::vec![Vec3::<f64>::ZERO; n];
        let mut nonlinear = alloc::vec![Vec3::<f64>::ZERO; n - 1];
        let (mut passes, mut last_change, mut relax) = (0, f64::INFINITY, 1.0);
        while passes < MAX_PASSES {
            passes += 1;
            let new_w = self.solve(Ends::Natural, &nonlinear, &w);
            let change = new_w
                .iter()
                .zip(&w)
                .map(|(a, b)| (*a - *b).max_abs())
                .fold(0.0, f64::max);
            let scale = new_w.iter().map(|v| v.max_abs()).fold(0.0, f64::max);
            // Damped update: the step is halved whenever the change grows
            // (the plain fixed point can oscillate for fast turns) and
            // regrows while it shrinks.
            if passes > 1 && change * relax > last_change * scale {
                relax = (relax * 0.5).max(1.0 / 64.0);
            } else {
                relax = (relax * 1.25).min(1.0);
            }
            for (old, new) in w.iter_mut().zip(&new_w) {
                *old += (*new - *old) * relax;
            }
            nonlinear = self.nonlinear(&w);
            last_change = change * relax / scale.max(f64::MIN_POSITIVE);
            if last_change <= 16.0 * f64::EPSILON {
                break;
            }
        }
        (w, passes, last_change)
    }

    /// scipy's rates: the chord rates to start (and at the ends), then
    /// plain passes, at most `SCIPY_PASSES`, until no rate changes by
    /// more than 1e-9 (1 + |rate|); the passes made.
    fn scipy(&self, n: usize) -> (Vec<Vec3<f64>>, u32) {
        let chord = |i: usize| self.theta[i] / self.dt[i];
        let mut w: Vec<Vec3<f64>> = (0..n).map(|k| chord(k.saturating_sub(1))).collect();
        w[0] = chord(0);
        let mut passes = 0;
        while n > 2 && passes < SCIPY_PASSES {
            passes += 1;
            let new_w = self.solve(Ends::Scipy, &self.nonlinear(&w), &w);
            let settled = new_w
                .iter()
                .zip(&w)
                .all(|(a, b)| (0..3).all(|j| (a[j] - b[j]).abs() < 1e-9 * (1.0 + a[j].abs())));
            w = new_w;
            if settled {
                break;
            }
        }
        (w, passes)
    }
}

/// scipy's `RotationSpline.MAX_ITER`.
const SCIPY_PASSES: u32 = 10;

impl<T: Real> RotationSpline<T> {
    /// Builds the spline through `rotations` at strictly increasing `times`
    /// (at least two keyframes), with zero angular acceleration at both
    /// ends (the natural spline).
    ///
    /// # Errors
    /// As [`crate::Slerp::try_new`], and
    /// [`InterpolationError::NoConvergence`].
    pub fn try_new(times: &[T], rotations: &[Quaternion<T>]) -> Result<Self, InterpolationError> {
        Self::build(times, rotations, Ends::Natural)
    }

    /// As [`RotationSpline::try_new`] with scipy's end conditions and
    /// solve, so that the values match `scipy.spatial.transform.
    /// RotationSpline`'s to rounding: the rates at the first and last
    /// keyframes are the chord rates `θ/Δ` of the first and last intervals
    /// (not the natural spline's), and the non-linear term is iterated as
    /// scipy does — at most 10 passes from the chord rates, stopping when
    /// no rate changes by 1e-9 (1 + |rate|). Fast turns between keyframes
    /// can leave the rates short of that after 10 passes (the acceleration
    /// then jumps slightly at the keyframes), exactly as in scipy.
    ///
    /// ```
    /// use rotcore::{Quaternion, RotationSpline, Vec3};
    /// let times = [0.0, 1.0, 3.0_f64];
    /// let keys = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 1.5)]
    ///     .map(Quaternion::exp);
    /// let s = RotationSpline::try_new_scipy(&times, &keys).unwrap();
    /// // The first interval's chord rate, 1 rad per unit time about z.
    /// assert!((s.at(0.0).unwrap().angular_rate.z - 1.0).abs() < 1e-15);
    /// ```
    ///
    /// # Errors
    /// As [`crate::Slerp::try_new`].
    pub fn try_new_scipy(
        times: &[T],
        rotations: &[Quaternion<T>],
    ) -> Result<Self, InterpolationError> {
        Self::build(times, rotations, Ends::Scipy)
    }

    /// The rates by `ends`, then one cubic per interval.
    fn build(
        times: &[T],
        rotations: &[Quaternion<T>],
        ends: Ends,
    ) -> Result<Self, InterpolationError> {
        check_keyframes(times, rotations.len(), 2)?;
        let n = times.len();
        // Everything is solved in f64 and stored in T.
        let q: Vec<Quaternion<f64>> = rotations.iter().map(Quaternion::cast).collect();
        let dt: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).to_f64()).collect();
        let sys = System::new(&q, dt);
        let (w, passes) = match ends {
            Ends::Natural => {
                let (w, passes, change) = sys.natural(n);
                if change > 1e-10 {
                    return Err(InterpolationError::NoConvergence { passes, change });
                }
                (w, passes)
            }
            Ends::Scipy => sys.scipy(n),
        };
        let segments = (0..n - 1)
            .map(|i| {
                let (d, theta) = (sys.dt[i], sys.theta[i]);
                let e = sys.jr_inv[i].mul_vec(w[i + 1]);
                let b = (theta * (3.0 / d) - w[i] * 2.0 - e) / d;
                let a = (e + w[i] - theta * (2.0 / d)) / (d * d);
                Segment {
                    start: rotations[i],
                    a: a.cast(),
                    b: b.cast(),
                    w: w[i].cast(),
                }
            })
            .collect();
        Ok(Self {
            times: times.to_vec(),
            segments,
            end: rotations[n - 1],
            passes,
        })
    }

    /// The keyframe times.
    #[must_use]
    pub fn times(&self) -> &[T] {
        &self.times
    }

    /// Passes of the non-linear solve that building took.
    #[must_use]
    pub const fn passes(&self) -> u32 {
        self.passes
    }

    /// Rotation, angular rate and angular acceleration at time `t`.
    ///
    /// # Errors
    /// [`InterpolationError::OutOfRange`] outside the keyframe times.
    pub fn at(&self, t: T) -> Result<SplineSample<T>, InterpolationError> {
        let (i, _) = locate(&self.times, t)?;
        let s = &self.segments[i];
        let tau = t - self.times[i];
        let three = T::from_u32(3);
        let big = ((s.a * tau + s.b) * tau + s.w) * tau;
        let rate = (s.a * (three * tau) + s.b * T::TWO) * tau + s.w;
        let accel = s.a * (three * T::TWO * tau) + s.b * T::TWO;
        let rotation = if t == self.times[self.times.len() - 1] {
            self.end
        } else {
            s.start * Quaternion::exp(big)
        };
        let body_rate = right_jacobian(big).mul_vec(rate);
        let body_accel = right_jacobian(big).mul_vec(accel) + jacobian_rate_term(big, rate);
        Ok(SplineSample {
            rotation,
            angular_rate: rotation.rotate(body_rate),
            angular_acceleration: rotation.rotate(body_accel),
        })
    }
}
