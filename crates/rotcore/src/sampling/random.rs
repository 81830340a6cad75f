//! Uniform random rotations (Shoemake 1992) from the caller's uniform source.
//!
//! rotcore has no random-number generator of its own: a [`UniformSource`]
//! (any `FnMut() -> T` closure returning numbers in `[0, 1)`, or with the
//! `rand` feature a `RandSource` around any `rand_core::Rng`) supplies
//! three uniforms per rotation.
//!
//! **Shoemake's method.** With `u1, u2, u3` uniform in `[0, 1)`,
//! `r1 = √(1 − u1)`, `r2 = √u1`, `t1 = 2π u2`, `t2 = 2π u3`,
//!
//! ```text
//! (λ, μ, ν, ρ) = (r1 sin t1, r1 cos t1, r2 sin t2, r2 cos t2)
//! ```
//!
//! is uniform on the unit 3-sphere, hence (Haar-)uniform on SO(3): `u1`
//! splits the squared norm between the two planes (uniform for the sphere
//! S³, since the area of each torus `r1 = const` grows linearly in `r1²`),
//! and the two phases are uniform. The rotation angle θ of a uniform rotation
//! has density `(1 − cos θ)/π` on `[0, π]` and its axis is uniform on S²
//! (tested by Kolmogorov–Smirnov at 10⁵ samples in `tests/sampling.rs`).
//!
//! Drawing three **Euler angles** uniformly is *not* uniform on SO(3): it
//! over-weights rotations near the gimbal-lock poles of the middle angle
//! (the Haar density of the middle angle is `sin β / 2`, not constant).
//! glam fixed exactly that bug; this module offers no Euler sampler.
//!
//! ```
//! use rotcore::{Quaternion, UniformSource};
//! // A tiny linear congruential source, for the example only.
//! let mut state = 12345_u64;
//! let mut next = move || {
//!     state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     (state >> 11) as f64 / (1u64 << 53) as f64
//! };
//! let q: Quaternion<f64> = Quaternion::random(&mut next);
//! let n = q.to_array().iter().map(|x| x * x).sum::<f64>();
//! assert!((n - 1.0).abs() < 1e-15);
//! ```

use crate::{Quaternion, Real, Vec3};

/// A source of independent uniform numbers in `[0, 1)`.
///
/// Implemented for every `FnMut() -> T` closure; values outside `[0, 1)`
/// are folded back into it (`x − floor(x)`), so a sloppy source still gives
/// unit quaternions.
pub trait UniformSource<T: Real> {
    /// The next uniform number in `[0, 1)`.
    fn next_uniform(&mut self) -> T;
}

impl<T: Real, F: FnMut() -> T> UniformSource<T> for F {
    fn next_uniform(&mut self) -> T {
        self()
    }
}

/// An adapter from any `rand_core::Rng` to a [`UniformSource`] (`rand`
/// feature): 53 random bits per `f64`, 24 per `f32`.
#[cfg(feature = "rand")]
#[derive(Clone, Debug)]
pub struct RandSource<R>(pub R);

#[cfg(feature = "rand")]
impl<R: rand_core::Rng> UniformSource<f64> for RandSource<R> {
    #[allow(clippy::cast_precision_loss)]
    fn next_uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(feature = "rand")]
impl<R: rand_core::Rng> UniformSource<f32> for RandSource<R> {
    #[allow(clippy::cast_precision_loss)]
    fn next_uniform(&mut self) -> f32 {
        (self.0.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }
}

/// `x` folded into `[0, 1)` (NaN and infinities become 0).
fn unit_interval<T: Real>(x: T) -> T {
    if !x.is_finite() {
        return T::ZERO;
    }
    if x >= T::ZERO && x < T::ONE {
        return x;
    }
    // floor(x) = round(x − ½) for the values that reach here.
    let f = x - (x - T::HALF).round();
    if !(T::ZERO..T::ONE).contains(&f) {
        T::ZERO
    } else {
        f
    }
}

impl<T: Real> Quaternion<T> {
    /// The rotation of Shoemake's formula for three numbers in `[0, 1)`
    /// (folded into it otherwise). Uniform inputs give a uniform rotation;
    /// a regular grid of inputs gives a stratified sample.
    ///
    /// ```
    /// use rotcore::Quaternion;
    /// // u1 = 0 puts the quaternion in the (λ, μ) plane: a half-turn.
    /// let q = Quaternion::<f64>::from_uniforms(0.0, 0.25, 0.5);
    /// assert!((q.angle() - std::f64::consts::PI).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn from_uniforms(u1: T, u2: T, u3: T) -> Self {
        let (u1, u2, u3) = (unit_interval(u1), unit_interval(u2), unit_interval(u3));
        let r1 = (T::ONE - u1).sqrt();
        let r2 = u1.sqrt();
        let (s1, c1) = (T::TAU * u2).sin_cos();
        let (s2, c2) = (T::TAU * u3).sin_cos();
        Self::from_parts_normalized(Vec3::new(r1 * s1, r1 * c1, r2 * s2), r2 * c2)
    }

    /// A uniform random rotation from three draws of `source`.
    #[must_use]
    pub fn random<S: UniformSource<T> + ?Sized>(source: &mut S) -> Self {
        let u1 = source.next_uniform();
        let u2 = source.next_uniform();
        let u3 = source.next_uniform();
        Self::from_uniforms(u1, u2, u3)
    }
}

/// An endless iterator of uniform random rotations drawn from `source`.
///
/// ```
/// use rotcore::{random_rotations, Quaternion};
/// let mut k = 0.0_f32;
/// let src = move || { k = (k + 0.618_034) % 1.0; k };
/// let v: Vec<Quaternion<f32>> = random_rotations(src).take(4).collect();
/// assert_eq!(v.len(), 4);
/// ```
pub fn random_rotations<T: Real, S: UniformSource<T>>(
    mut source: S,
) -> impl Iterator<Item = Quaternion<T>> {
    core::iter::repeat_with(move || Quaternion::random(&mut source))
}
