//! The scalar trait that makes every form generic over `f32` and `f64`.
//!
//! All math goes through this trait so that the crate builds with the
//! standard library (`std` feature) or with `libm` (`no_std`).

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, Sub, SubAssign};

/// A floating-point scalar: implemented for `f32` and `f64`.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, Real, Vec3};
/// // One generic function serves f32 and f64.
/// fn quarter_turn<T: Real>() -> Quaternion<T> {
///     Quaternion::from_axis_angle_unchecked(Vec3::Z, T::FRAC_PI_2)
/// }
/// let a = quarter_turn::<f32>().rotate(Vec3::X);
/// let b = quarter_turn::<f64>().rotate(Vec3::X);
/// assert!((a.cast::<f64>() - b).norm() < 1e-7);
/// ```
pub trait Real:
    Copy
    + PartialOrd
    + PartialEq
    + Debug
    + Display
    + Default
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Rem<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 1/2.
    const HALF: Self;
    /// π.
    const PI: Self;
    /// π/2.
    const FRAC_PI_2: Self;
    /// 2π.
    const TAU: Self;
    /// Machine epsilon (the gap between 1 and the next value).
    const EPSILON: Self;
    /// Smallest positive normal value.
    const MIN_POSITIVE: Self;
    /// Default tolerance for unit-norm and orthogonality checks of user data:
    /// `1e-5` for `f32`, `1e-9` for `f64` (values printed with ten significant
    /// digits pass in `f64`).
    const TOLERANCE: Self;
    /// Name of the type (`"f32"` or `"f64"`), for messages.
    const NAME: &'static str;

    /// Converts from `f64` (rounding to nearest).
    #[must_use]
    fn from_f64(v: f64) -> Self;
    /// Converts to `f64` (exact).
    #[must_use]
    fn to_f64(self) -> f64;
    /// Square root.
    #[must_use]
    fn sqrt(self) -> Self;
    /// Sine.
    #[must_use]
    fn sin(self) -> Self;
    /// Cosine.
    #[must_use]
    fn cos(self) -> Self;
    /// Tangent.
    #[must_use]
    fn tan(self) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    #[must_use]
    fn atan2(self, x: Self) -> Self;
    /// Arctangent.
    #[must_use]
    fn atan(self) -> Self;
    /// Absolute value.
    #[must_use]
    fn abs(self) -> Self;
    /// `sqrt(self² + other²)` without undue overflow.
    #[must_use]
    fn hypot(self, other: Self) -> Self;
    /// `true` unless NaN or infinite.
    #[must_use]
    fn is_finite(self) -> bool;
    /// The larger of two values (NaN-ignoring as `f64::max`).
    #[must_use]
    fn max(self, other: Self) -> Self;
    /// The smaller of two values.
    #[must_use]
    fn min(self, other: Self) -> Self;
    /// Round half away from zero.
    #[must_use]
    fn round(self) -> Self;
    /// `true` when the sign bit is set (so `-0.0` counts as negative).
    #[must_use]
    fn is_sign_negative(self) -> bool;
    /// The magnitude of `self` with the sign bit of `sign` (IEEE
    /// `copySign`: `(2.0).copysign(-0.0)` is `-2.0`).
    #[must_use]
    fn copysign(self, sign: Self) -> Self;

    /// Sine and cosine together.
    #[must_use]
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// `1 / self`.
    #[must_use]
    fn recip(self) -> Self {
        Self::ONE / self
    }
    /// Builds a small integer constant.
    #[must_use]
    fn from_u32(v: u32) -> Self {
        Self::from_f64(f64::from(v))
    }
    /// The Hamilton product of quaternions stored `[x, y, z, w]` (scalar
    /// last): `a · b`, written lane by lane so that the compiler can
    /// vectorise it.
    #[doc(hidden)]
    #[must_use]
    #[inline]
    fn quaternion_product(a: [Self; 4], b: [Self; 4]) -> [Self; 4] {
        portable_quaternion_product(a, b)
    }

    /// `values` as the slice of `f32` or `f64` they are (for the vector
    /// kernels of the fits); [`Interleaved::Other`] for any other type.
    #[doc(hidden)]
    #[must_use]
    fn interleaved(values: &[Self]) -> Interleaved<'_> {
        let _ = values;
        Interleaved::Other
    }

    /// `self` reduced to (−π, π]. The remainder by 2π is exact (IEEE
    /// `fmod`), so the reduction is right for angles of any size, 1e300
    /// included (where `a − 2π·round(a/2π)` would lose every digit).
    #[must_use]
    fn wrap_angle(self) -> Self {
        let mut a = self;
        if a > Self::PI || a <= -Self::PI {
            a = a % Self::TAU;
            if a <= -Self::PI {
                a += Self::TAU;
            } else if a > Self::PI {
                a -= Self::TAU;
            }
        }
        a
    }
}

/// Coordinates x, y, z interleaved, in the type they are stored in (see
/// [`Real::interleaved`]).
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub enum Interleaved<'a> {
    /// `f32` values.
    F32(&'a [f32]),
    /// `f64` values.
    F64(&'a [f64]),
    /// Another scalar type.
    Other,
}

/// The Hamilton product `a · b` of `[x, y, z, w]` quaternions, lane by
/// lane: `(aw b + ax b1 s1) + (ay b2 s2 + az b3 s3)` with the lane
/// permutations `b1, b2, b3` of `b` and their Hamilton signs `s1, s2, s3`.
#[inline]
pub(crate) fn portable_quaternion_product<T: Real>(a: [T; 4], b: [T; 4]) -> [T; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    let (p, m) = (T::ONE, -T::ONE);
    let (s1, s2, s3) = ([p, m, p, m], [p, p, m, m], [m, p, p, m]);
    let b1 = [bw, bz, by, bx];
    let b2 = [bz, bw, bx, by];
    let b3 = [by, bx, bw, bz];
    core::array::from_fn(|i| {
        (aw * b[i] + ax * b1[i] * s1[i]) + (ay * b2[i] * s2[i] + az * b3[i] * s3[i])
    })
}

macro_rules! impl_real {
    ($t:ident, $tol:expr, $sqrt:ident, $sin:ident, $cos:ident, $tan:ident, $atan2:ident,
     $atan:ident, $fabs:ident, $hypot:ident, $round:ident $(, $extra:item)*) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const PI: Self = core::$t::consts::PI;
            const FRAC_PI_2: Self = core::$t::consts::FRAC_PI_2;
            const TAU: Self = core::$t::consts::TAU;
            const EPSILON: Self = $t::EPSILON;
            const MIN_POSITIVE: Self = $t::MIN_POSITIVE;
            const TOLERANCE: Self = $tol;
            const NAME: &'static str = stringify!($t);

            #[inline]
            #[allow(clippy::cast_possible_truncation)]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
            #[inline]
            fn sqrt(self) -> Self {
                math::$sqrt(self)
            }
            #[inline]
            fn sin(self) -> Self {
                math::$sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                math::$cos(self)
            }
            #[inline]
            fn tan(self) -> Self {
                math::$tan(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                math::$atan2(self, x)
            }
            #[inline]
            fn atan(self) -> Self {
                math::$atan(self)
            }
            #[inline]
            fn abs(self) -> Self {
                math::$fabs(self)
            }
            #[inline]
            fn hypot(self, other: Self) -> Self {
                math::$hypot(self, other)
            }
            #[inline]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
            #[inline]
            fn max(self, other: Self) -> Self {
                $t::max(self, other)
            }
            #[inline]
            fn min(self, other: Self) -> Self {
                $t::min(self, other)
            }
            #[inline]
            fn round(self) -> Self {
                math::$round(self)
            }
            #[inline]
            fn is_sign_negative(self) -> bool {
                $t::is_sign_negative(self)
            }
            #[inline]
            fn copysign(self, sign: Self) -> Self {
                $t::copysign(self, sign)
            }
            $($extra)*
        }
    };
}

impl_real!(
    f32,
    1e-5,
    sqrtf,
    sinf,
    cosf,
    tanf,
    atan2f,
    atanf,
    fabsf,
    hypotf,
    roundf,
    // In SSE registers on x86-64 (src/sse.rs: bit-identical, 33
    // instructions against the portable loop's 36).
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    #[inline]
    fn quaternion_product(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
        crate::linalg::sse::quaternion_product(a, b)
    },
    #[inline]
    fn interleaved(values: &[f32]) -> Interleaved<'_> {
        Interleaved::F32(values)
    }
);
impl_real!(
    f64,
    1e-9,
    sqrt,
    sin,
    cos,
    tan,
    atan2,
    atan,
    fabs,
    hypot,
    round,
    #[inline]
    fn interleaved(values: &[f64]) -> Interleaved<'_> {
        Interleaved::F64(values)
    }
);

/// The math backend: `std` when enabled, otherwise `libm`.
#[allow(clippy::inline_always)]
mod math {
    #[cfg(feature = "std")]
    macro_rules! std_fns {
        ($($name:ident: $t:ident => $m:ident ($($a:ident),*);)*) => {
            $(#[inline(always)] pub(super) fn $name($($a: $t),*) -> $t { std_fn!($t, $m, $($a),*) })*
        };
    }
    #[cfg(feature = "std")]
    macro_rules! std_fn {
        ($t:ident, $m:ident, $x:ident) => {
            $x.$m()
        };
        ($t:ident, $m:ident, $x:ident, $y:ident) => {
            $x.$m($y)
        };
    }
    #[cfg(feature = "std")]
    std_fns! {
        sqrtf: f32 => sqrt(x); sinf: f32 => sin(x); cosf: f32 => cos(x); tanf: f32 => tan(x);
        atan2f: f32 => atan2(y, x); atanf: f32 => atan(x); fabsf: f32 => abs(x);
        hypotf: f32 => hypot(x, y); roundf: f32 => round(x);
        sqrt: f64 => sqrt(x); sin: f64 => sin(x); cos: f64 => cos(x); tan: f64 => tan(x);
        atan2: f64 => atan2(y, x); atan: f64 => atan(x); fabs: f64 => abs(x);
        hypot: f64 => hypot(x, y); round: f64 => round(x);
    }
    #[cfg(not(feature = "std"))]
    pub(super) use libm::{
        atan, atan2, atan2f, atanf, cos, cosf, fabs, fabsf, hypot, hypotf, round, roundf, sin,
        sinf, sqrt, sqrtf, tan, tanf,
    };
}

/// `x ≤ limit`, false when either is NaN: validations written as
/// `if !at_most(x, limit) { reject }` reject NaN.
#[inline]
pub(crate) fn at_most<T: PartialOrd>(x: T, limit: T) -> bool {
    x <= limit
}

/// The largest `|x|` of `values`, or NaN as soon as one is NaN (`f64::max`
/// drops NaN, which would let a NaN result compare as "no difference").
pub(crate) fn max_abs_nan<T: Real>(values: impl IntoIterator<Item = T>) -> T {
    let mut d = T::ZERO;
    for x in values {
        let a = x.abs();
        if a.partial_cmp(&a).is_none() {
            return a;
        }
        d = d.max(a);
    }
    d
}
