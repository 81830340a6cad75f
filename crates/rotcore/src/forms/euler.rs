//! Products of primitive rotations (docs/SPEC.md §3): all twelve Euler and
//! Tait–Bryan sequences, read with fixed (extrinsic) or moving (intrinsic)
//! axes, their closed-form factorisation, and gimbal lock.

use crate::error::check_finite;
use crate::{Quaternion, Real, Rotation3, RotationError, Vec3};
use core::fmt;
use core::str::FromStr;

/// A reference axis.
///
/// # Examples
///
/// ```
/// use rotcore::{Axis, Vec3};
/// // The primitive rotation about a reference axis, right-hand rule.
/// let r = Axis::X.rotation(90f64.to_radians());
/// assert!((r.rotate(Vec3::Y) - Vec3::Z).norm() < 1e-15);
/// assert_eq!(Axis::from_index(2), Some(Axis::Z));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// X.
    X,
    /// Y.
    Y,
    /// Z.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    #[must_use]
    pub const fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }
    /// The axis of index 0, 1 or 2.
    #[must_use]
    pub const fn from_index(i: usize) -> Option<Self> {
        match i {
            0 => Some(Self::X),
            1 => Some(Self::Y),
            2 => Some(Self::Z),
            _ => None,
        }
    }
    /// The unit vector.
    #[must_use]
    pub fn unit<T: Real>(self) -> Vec3<T> {
        Vec3::unit(self.index())
    }
    /// The primitive rotation about this axis.
    #[must_use]
    pub fn rotation<T: Real>(self, angle: T) -> Rotation3<T> {
        Rotation3::about_reference_axis(self.index(), angle)
    }
    /// The primitive rotation's quaternion.
    #[must_use]
    pub fn quaternion<T: Real>(self, angle: T) -> Quaternion<T> {
        Quaternion::from_axis_angle_unchecked(self.unit(), angle)
    }
    const fn letter(self) -> char {
        match self {
            Self::X => 'x',
            Self::Y => 'y',
            Self::Z => 'z',
        }
    }
}

/// Whether the axes of a sequence stay fixed or move with the object.
///
/// # Examples
///
/// ```
/// use rotcore::{EulerAngles, EulerFrame, Rotation3};
/// // Intrinsic "XYZ" (a, b, c) = Rx(a) Ry(b) Rz(c) = extrinsic "zyx" (c, b, a).
/// let (a, b, c) = (0.3_f64, -0.2, 1.1);
/// let int = EulerAngles::try_new("XYZ".parse()?, [a, b, c])?;
/// let ext = EulerAngles::try_new("zyx".parse()?, [c, b, a])?;
/// assert_eq!(int.spec.frame, EulerFrame::Intrinsic);
/// let want = Rotation3::about_x(a) * Rotation3::about_y(b) * Rotation3::about_z(c);
/// assert!(int.to_rotation().matrix().max_abs_diff(want.matrix()) < 1e-15);
/// assert!(ext.to_rotation().matrix().max_abs_diff(want.matrix()) < 1e-15);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EulerFrame {
    /// Fixed (laboratory) axes: angles listed in the order applied;
    /// "xyz" with (a, b, c) is `R = Rz(c) Ry(b) Rx(a)`.
    Extrinsic,
    /// Moving (body) axes: "XYZ" with (a, b, c) is `R = Rx(a) Ry(b) Rz(c)`,
    /// the same as extrinsic "zyx" with (c, b, a).
    Intrinsic,
}

/// One of the twelve axis sequences (letters in the order they are read).
///
/// # Examples
///
/// ```
/// use rotcore::EulerSequence;
/// assert_eq!(EulerSequence::ALL.len(), 12);
/// assert_eq!("zxz".parse::<EulerSequence>()?, EulerSequence::ZXZ); // either case
/// assert_eq!(EulerSequence::ZXZ.to_string(), "ZXZ");
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(clippy::upper_case_acronyms, missing_docs)]
pub enum EulerSequence {
    XYZ,
    XZY,
    YXZ,
    YZX,
    ZXY,
    ZYX,
    XYX,
    XZX,
    YXY,
    YZY,
    ZXZ,
    ZYZ,
}

impl EulerSequence {
    /// All twelve sequences: six Tait–Bryan then six proper Euler.
    pub const ALL: [Self; 12] = [
        Self::XYZ,
        Self::XZY,
        Self::YXZ,
        Self::YZX,
        Self::ZXY,
        Self::ZYX,
        Self::XYX,
        Self::XZX,
        Self::YXY,
        Self::YZY,
        Self::ZXZ,
        Self::ZYZ,
    ];

    /// The three axes in reading order.
    #[must_use]
    pub const fn axes(self) -> [Axis; 3] {
        use Axis::{X, Y, Z};
        match self {
            Self::XYZ => [X, Y, Z],
            Self::XZY => [X, Z, Y],
            Self::YXZ => [Y, X, Z],
            Self::YZX => [Y, Z, X],
            Self::ZXY => [Z, X, Y],
            Self::ZYX => [Z, Y, X],
            Self::XYX => [X, Y, X],
            Self::XZX => [X, Z, X],
            Self::YXY => [Y, X, Y],
            Self::YZY => [Y, Z, Y],
            Self::ZXZ => [Z, X, Z],
            Self::ZYZ => [Z, Y, Z],
        }
    }
    /// The sequence with these axes, if valid (consecutive axes differ).
    #[must_use]
    pub fn from_axes(axes: [Axis; 3]) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.axes() == axes)
    }
    /// The sequence read backwards (intrinsic ↔ extrinsic equivalence).
    #[must_use]
    pub fn reversed(self) -> Self {
        let [a, b, c] = self.axes();
        Self::from_axes([c, b, a]).unwrap_or(self)
    }
    /// `true` for the six proper Euler sequences (first axis = last axis).
    #[must_use]
    pub const fn is_proper_euler(self) -> bool {
        let a = self.axes();
        a[0].index() == a[2].index()
    }
}

impl fmt::Display for EulerSequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for a in self.axes() {
            write!(f, "{}", a.letter().to_ascii_uppercase())?;
        }
        Ok(())
    }
}

/// Parses three letters of x/y/z: lower case for extrinsic, upper case for
/// intrinsic (the scipy convention), e.g. `"zyz"` or `"ZYX"`.
impl FromStr for EulerAngleSpec {
    type Err = RotationError;
    fn from_str(s: &str) -> Result<Self, RotationError> {
        let bad = RotationError::InvalidSequence {
            reason: "an Euler sequence is three letters of x, y, z, all lower case \
                     (extrinsic) or all upper case (intrinsic), consecutive letters different",
        };
        let chars: Vec3Chars = s.chars().collect::<Vec3Chars>();
        let Some(c) = chars.0 else { return Err(bad) };
        let frame = if c.iter().all(char::is_ascii_lowercase) {
            EulerFrame::Extrinsic
        } else if c.iter().all(char::is_ascii_uppercase) {
            EulerFrame::Intrinsic
        } else {
            return Err(bad);
        };
        let mut axes = [Axis::X; 3];
        for (a, ch) in axes.iter_mut().zip(c) {
            *a = match ch.to_ascii_lowercase() {
                'x' => Axis::X,
                'y' => Axis::Y,
                'z' => Axis::Z,
                _ => return Err(bad),
            };
        }
        let sequence = EulerSequence::from_axes(axes).ok_or(bad)?;
        Ok(Self { sequence, frame })
    }
}

/// Collects exactly three characters.
struct Vec3Chars(Option<[char; 3]>);
impl FromIterator<char> for Vec3Chars {
    fn from_iter<I: IntoIterator<Item = char>>(it: I) -> Self {
        let mut it = it.into_iter();
        let (a, b, c) = (it.next(), it.next(), it.next());
        match (a, b, c, it.next()) {
            (Some(a), Some(b), Some(c), None) => Self(Some([a, b, c])),
            _ => Self(None),
        }
    }
}

/// A sequence together with its reading (extrinsic or intrinsic).
///
/// # Examples
///
/// ```
/// use rotcore::{EulerAngleSpec, EulerFrame, EulerSequence};
/// // The case picks the reading, as in scipy: lower extrinsic, upper intrinsic.
/// let s: EulerAngleSpec = "zyx".parse()?;
/// assert_eq!(s, EulerAngleSpec::new(EulerSequence::ZYX, EulerFrame::Extrinsic));
/// assert_eq!("ZYX".parse::<EulerAngleSpec>()?.frame, EulerFrame::Intrinsic);
/// assert_eq!(s.to_string(), "zyx");
/// assert!("zYx".parse::<EulerAngleSpec>().is_err());
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EulerAngleSpec {
    /// The axis sequence.
    pub sequence: EulerSequence,
    /// Fixed or moving axes.
    pub frame: EulerFrame,
}

impl fmt::Display for EulerAngleSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for a in self.sequence.axes() {
            let c = a.letter();
            let c = match self.frame {
                EulerFrame::Extrinsic => c,
                EulerFrame::Intrinsic => c.to_ascii_uppercase(),
            };
            write!(f, "{c}")?;
        }
        Ok(())
    }
}

impl EulerAngleSpec {
    /// Builds a spec.
    #[must_use]
    pub const fn new(sequence: EulerSequence, frame: EulerFrame) -> Self {
        Self { sequence, frame }
    }
    /// The equivalent extrinsic axis order (first applied first).
    fn extrinsic_axes(self) -> [Axis; 3] {
        match self.frame {
            EulerFrame::Extrinsic => self.sequence.axes(),
            EulerFrame::Intrinsic => self.sequence.reversed().axes(),
        }
    }
}

/// Three angles (radians) for a sequence, listed in the order the letters
/// are read.
///
/// Factorisations return, for Tait–Bryan sequences, the first and third
/// angles in (−π, π] and the middle one in [−π/2, π/2]; for proper Euler
/// sequences the middle one in [0, π]. [`EulerAngles::alternative`] gives the
/// other solution.
///
/// # Examples
///
/// ```
/// use rotcore::{EulerAngleSpec, EulerAngles, EulerFrame, EulerSequence, Rotation3};
/// let (a, b, c) = (0.1_f64, 0.2, 0.3);
/// // Extrinsic "xyz" (fixed axes, lower case): angles in the order applied,
/// // R = Rz(c) Ry(b) Rx(a).
/// let want = Rotation3::about_z(c) * Rotation3::about_y(b) * Rotation3::about_x(a);
/// let ext = EulerAngles::try_new("xyz".parse()?, [a, b, c])?;
/// assert!(ext.to_rotation().matrix().max_abs_diff(want.matrix()) < 1e-15);
/// // Intrinsic "ZYX" (moving axes, upper case) with (c, b, a): the same matrix.
/// let spec = EulerAngleSpec::new(EulerSequence::ZYX, EulerFrame::Intrinsic);
/// let int = EulerAngles::try_new(spec, [c, b, a])?;
/// assert!(int.to_rotation().matrix().max_abs_diff(want.matrix()) < 1e-15);
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerAngles<T> {
    /// Sequence and reading.
    pub spec: EulerAngleSpec,
    /// The angles in reading order.
    pub angles: [T; 3],
}

/// Which combination of the first and third angles is determinate at gimbal
/// lock.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LockedCombination {
    /// `angles[0] + angles[2]`.
    Sum,
    /// `angles[2] − angles[0]`.
    Difference,
}

/// Gimbal lock: the first and third axes coincide (up to sign), so only a
/// sum or difference of their angles is determinate.
///
/// Convention: the angle of the rotation **applied first** is set to 0 (the
/// first listed angle for extrinsic, the third for intrinsic), and the whole
/// determinate combination is carried by the other.
///
/// # Examples
///
/// ```
/// use rotcore::{EulerAngles, LockedCombination, Rotation3};
/// // Tait–Bryan "zyx" locks at a middle angle of ±90°.
/// let r = Rotation3::about_x(0.2_f64) * Rotation3::about_y(90f64.to_radians()) * Rotation3::about_z(0.5);
/// let f = EulerAngles::factorize("zyx".parse()?, &r);
/// let lock = f.gimbal_lock.expect("middle angle is 90°");
/// // The member returned still reproduces the rotation.
/// assert!(f.angles.to_rotation().matrix().max_abs_diff(r.matrix()) < 1e-14);
/// assert!(matches!(lock.combination, LockedCombination::Sum | LockedCombination::Difference));
/// # Ok::<(), rotcore::RotationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GimbalLock<T> {
    /// Which combination is determinate.
    pub combination: LockedCombination,
    /// Its value, in (−π, π].
    pub value: T,
}

/// The result of factorising a rotation into a sequence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerFactorization<T> {
    /// One solution (ranges as documented on [`EulerAngles`]).
    pub angles: EulerAngles<T>,
    /// `Some` at gimbal lock.
    pub gimbal_lock: Option<GimbalLock<T>>,
    /// Distance from the singular configuration: |cos| of the middle angle
    /// for Tait–Bryan, |sin| for proper Euler sequences.
    pub distance_to_lock: T,
}

/// A middle-angle |cos| (Tait–Bryan) or |sin| (proper Euler) at or below
/// `16 ε` is gimbal lock: rounding of a locked matrix stays below it.
fn lock_tolerance<T: Real>() -> T {
    T::from_u32(16) * T::EPSILON
}

/// Levi-Civita symbol ε_ijk = (i−j)(j−k)(k−i)/2 for indices in 0..3.
///
/// # Examples
///
/// ```
/// use rotcore::levi_civita;
/// // Indices 0, 1, 2 for X, Y, Z.
/// assert_eq!(levi_civita(0, 1, 2), 1);
/// assert_eq!(levi_civita(1, 0, 2), -1);
/// assert_eq!(levi_civita(0, 0, 2), 0);
/// ```
pub fn levi_civita(i: usize, j: usize, k: usize) -> i32 {
    let (i, j, k) = (i as i32, j as i32, k as i32);
    (i - j) * (j - k) * (k - i) / 2
}

impl<T: Real> EulerAngles<T> {
    /// Checked constructor (finite angles).
    ///
    /// # Errors
    /// [`RotationError::NonFinite`].
    pub fn try_new(spec: EulerAngleSpec, angles: [T; 3]) -> Result<Self, RotationError> {
        check_finite("Euler angles", &angles)?;
        Ok(Self { spec, angles })
    }

    /// The extrinsic (first applied, second, third) axes and angles.
    fn applied(&self) -> [(Axis, T); 3] {
        let axes = self.spec.extrinsic_axes();
        let a = match self.spec.frame {
            EulerFrame::Extrinsic => self.angles,
            EulerFrame::Intrinsic => [self.angles[2], self.angles[1], self.angles[0]],
        };
        [(axes[0], a[0]), (axes[1], a[1]), (axes[2], a[2])]
    }

    /// The product of the three primitive rotations as a matrix (formed
    /// through the quaternion product: fewer operations than two 3×3
    /// products, same accuracy).
    #[must_use]
    pub fn to_rotation(&self) -> Rotation3<T> {
        self.to_quaternion().to_rotation()
    }

    /// The product of the three primitive quaternions.
    #[must_use]
    pub fn to_quaternion(&self) -> Quaternion<T> {
        let [(a1, t1), (a2, t2), (a3, t3)] = self.applied();
        a3.quaternion(t3) * a2.quaternion(t2) * a1.quaternion(t1)
    }

    /// Rotates a vector by the three primitives in turn.
    #[must_use]
    pub fn rotate(&self, v: Vec3<T>) -> Vec3<T> {
        self.applied()
            .iter()
            .fold(v, |v, (a, t)| a.rotation(*t).rotate(v))
    }

    /// The other solution: (a + π, π − b, c + π) for Tait–Bryan sequences,
    /// (a + π, −b, c + π) for proper Euler sequences, wrapped to (−π, π].
    #[must_use]
    pub fn alternative(&self) -> Self {
        let [a, b, c] = self.angles;
        let b2 = if self.spec.sequence.is_proper_euler() {
            -b
        } else {
            T::PI - b
        };
        Self {
            spec: self.spec,
            angles: [
                (a + T::PI).wrap_angle(),
                b2.wrap_angle(),
                (c + T::PI).wrap_angle(),
            ],
        }
    }

    /// Closed-form factorisation of `r` into `spec`. The first (applied)
    /// angle and the middle angle come from matrix elements; the last too
    /// when the middle angle is more than 30° from lock, otherwise from the
    /// residual rotation, so the product reproduces `r` to rounding even
    /// next to gimbal lock. At lock see [`GimbalLock`] for the convention.
    ///
    /// # Examples
    ///
    /// ```
    /// use rotcore::{EulerAngles, LockedCombination, Rotation3};
    /// // Extrinsic "zyz": R = Rz(θ3) Ry(θ2) Rz(θ1), angles listed [θ1, θ2, θ3].
    /// let spec = "zyz".parse()?;
    /// let r = Rotation3::about_z(0.3_f64) * Rotation3::about_y(0.4) * Rotation3::about_z(0.5);
    /// let f: rotcore::EulerFactorization<f64> = EulerAngles::factorize(spec, &r);
    /// let [t1, t2, t3] = f.angles.angles;
    /// assert!((t1 - 0.5).abs() < 1e-14 && (t2 - 0.4).abs() < 1e-14 && (t3 - 0.3).abs() < 1e-14);
    /// assert!(f.gimbal_lock.is_none());
    /// // At θ2 = 0 only θ1 + θ3 is determinate: reported, never NaN.
    /// let lock = EulerAngles::factorize(spec, &Rotation3::about_z(0.7_f64)).gimbal_lock.unwrap();
    /// assert_eq!(lock.combination, LockedCombination::Sum);
    /// assert!((lock.value - 0.7).abs() < 1e-15);
    /// # Ok::<(), rotcore::RotationError>(())
    /// ```
    #[must_use]
    pub fn factorize(spec: EulerAngleSpec, r: &Rotation3<T>) -> EulerFactorization<T> {
        let [ai, aj, ak] = spec.extrinsic_axes();
        let (i, j, k) = (ai.index(), aj.index(), ak.index());
        let m = r.matrix();
        let proper = i == k;
        let (first, middle, distance) = if proper {
            let other = 3 - i - j;
            let e = T::from_f64(f64::from(levi_civita(i, j, other)));
            let s = m.m[i][j].hypot(m.m[i][other]);
            let b = s.atan2(m.m[i][i]);
            let a = if s <= lock_tolerance() {
                T::ZERO
            } else {
                m.m[i][j].atan2(e * m.m[i][other])
            };
            (a, b, s)
        } else {
            let e = T::from_f64(f64::from(levi_civita(i, j, k)));
            let c = m.m[k][j].hypot(m.m[k][k]);
            let b = (-e * m.m[k][i]).atan2(c);
            let a = if c <= lock_tolerance() {
                T::ZERO
            } else {
                (e * m.m[k][j]).atan2(m.m[k][k])
            };
            (a, b, c)
        };
        // Well away from lock the last angle has a direct, well-conditioned
        // formula; nearer, it comes from the residual rotation so that the
        // product stays exact to rounding.
        let last = if distance >= T::HALF {
            if proper {
                let other = 3 - i - j;
                let e = T::from_f64(f64::from(levi_civita(i, j, other)));
                m.m[j][i].atan2(-e * m.m[other][i])
            } else {
                let e = T::from_f64(f64::from(levi_civita(i, j, k)));
                (e * m.m[j][i]).atan2(m.m[i][i])
            }
        } else {
            let partial = aj.rotation(middle) * ai.rotation(first);
            let residual = r.matrix().mul_mat(&partial.matrix().transpose());
            residual.angle_about(ak.unit())
        };
        let angles = match spec.frame {
            EulerFrame::Extrinsic => [first, middle, last],
            EulerFrame::Intrinsic => [last, middle, first],
        };
        let gimbal_lock = (distance <= lock_tolerance()).then(|| {
            // Proper: b = 0 → sum, b = π → difference. Tait–Bryan: the sign
            // of sin b and the handedness of the axes decide.
            let sum = if proper {
                middle < T::FRAC_PI_2
            } else {
                let e = levi_civita(i, j, k);
                (e > 0) == (middle < T::ZERO)
            };
            let (combination, value) = if sum {
                (LockedCombination::Sum, angles[0] + angles[2])
            } else {
                (LockedCombination::Difference, angles[2] - angles[0])
            };
            GimbalLock {
                combination,
                value: value.wrap_angle(),
            }
        });
        EulerFactorization {
            angles: Self { spec, angles },
            gimbal_lock,
            distance_to_lock: distance,
        }
    }

    /// Factorisation of a quaternion (through its matrix), as
    /// [`EulerAngles::factorize`].
    #[must_use]
    pub fn factorize_quaternion(spec: EulerAngleSpec, q: &Quaternion<T>) -> EulerFactorization<T> {
        Self::factorize(spec, &q.to_rotation())
    }
}
