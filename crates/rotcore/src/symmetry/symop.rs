//! Crystallographic symmetry operators (Seitz operators): an integer matrix
//! `R` in the crystal basis and a rational translation `t`, acting on
//! fractional coordinates as `x' = R x + t`.
//!
//! Text is read and written in the notations of International Tables
//! (Vol. A §1.2.2): the xyz triplet (`-y,x-y,z+1/3`), the matrix–column pair
//! `(R|t)` and the 4×4 Seitz matrix. Translations are exact multiples of
//! 1/24 (every translation of the space-group tables is a multiple of 1/12
//! or 1/24, e.g. the 1/8 of `F d -3 m`).

use crate::symmetry::fraction::{gcd, Fraction};
use crate::{Matrix4, Real, SymmetryError};
use core::fmt;
use core::ops::Mul;
use core::str::FromStr;

/// Translations are stored as integer multiples of `1 / TRANSLATION_DENOMINATOR`.
pub const TRANSLATION_DENOMINATOR: i32 = 24;
const DEN: i32 = TRANSLATION_DENOMINATOR;
/// How far a decimal translation (`x+0.3333`) may be from a multiple of 1/24.
const DECIMAL_TOLERANCE: f64 = 5e-4;

/// A symmetry operator `x' = R x + t` on fractional coordinates.
///
/// `R` is an integer matrix of determinant ±1 and finite order (one of the
/// ten crystallographic types, checked on construction); `t` is a multiple
/// of 1/24. Composition follows rotcore's order: `b * a` applies `a` first.
///
/// ```
/// use rotcore::SymOp;
/// let op: SymOp = "-y,x-y,z+1/3".parse().unwrap();
/// assert_eq!(op.to_string(), "-y,x-y,z+1/3");
/// // Three applications give a pure lattice translation (0, 0, 1).
/// let cube = op.pow(3);
/// assert!(cube.is_lattice_translation());
/// assert_eq!(cube.to_string(), "x,y,z+1");
/// // Other notations: (R|t) and 1/2+x with capitals and spaces.
/// assert_eq!("(0 -1 0; 1 -1 0; 0 0 1 | 0 0 1/3)".parse::<SymOp>().unwrap(), op);
/// assert_eq!("1/2+X, -Y ,Z".parse::<SymOp>().unwrap().to_string(), "x+1/2,-y,z");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SymOp {
    r: [[i32; 3]; 3],
    /// Translation in units of 1/24.
    t: [i32; 3],
}

impl Default for SymOp {
    fn default() -> Self {
        Self::IDENTITY
    }
}

const I3: [[i32; 3]; 3] = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];

pub(crate) fn mat_mul(a: &[[i32; 3]; 3], b: &[[i32; 3]; 3]) -> [[i32; 3]; 3] {
    let mut m = [[0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

pub(crate) fn mat_vec(a: &[[i32; 3]; 3], v: &[i32; 3]) -> [i32; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

pub(crate) fn det(m: &[[i32; 3]; 3]) -> i64 {
    let m = m.map(|r| r.map(i64::from));
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

pub(crate) fn trace(m: &[[i32; 3]; 3]) -> i64 {
    i64::from(m[0][0]) + i64::from(m[1][1]) + i64::from(m[2][2])
}

/// The order implied by (det, trace) for the ten crystallographic types.
pub(crate) fn order_of_type(determinant: i64, trace: i64) -> Option<u32> {
    match (determinant, trace) {
        (1, 3) => Some(1),
        (1, -1) | (-1, 1) | (-1, -3) => Some(2),
        (1, 0) => Some(3),
        (1, 1) | (-1, -1) => Some(4),
        (1, 2) | (-1, 0) | (-1, -2) => Some(6),
        _ => None,
    }
}

/// Checks det = ±1 and finite order.
fn check_rotation(r: &[[i32; 3]; 3]) -> Result<(), SymmetryError> {
    let d = det(r);
    if d.abs() != 1 {
        return Err(SymmetryError::Determinant { determinant: d });
    }
    let tr = trace(r);
    let bad = SymmetryError::InfiniteOrder {
        trace: tr,
        determinant: d,
    };
    // Entries beyond this cannot come from a crystallographic basis of any
    // practical use, and bound the products below.
    if r.iter().flatten().any(|e| e.abs() > 1000) {
        return Err(bad);
    }
    let n = order_of_type(d, tr).ok_or(bad)?;
    let mut p = *r;
    for _ in 1..n {
        p = mat_mul(&p, r);
    }
    if p == I3 {
        Ok(())
    } else {
        Err(bad)
    }
}

fn translation_24(f: Fraction) -> Result<i32, SymmetryError> {
    let v = f * Fraction::from_integer(i64::from(DEN));
    if v.is_integer() {
        i32::try_from(v.numerator()).map_err(|_| SymmetryError::Translation { value: f.to_f64() })
    } else {
        Err(SymmetryError::Translation { value: f.to_f64() })
    }
}

fn translation_24_from_f64(v: f64) -> Result<i32, SymmetryError> {
    let k = v * f64::from(DEN);
    let r = crate::Real::round(k);
    if v.is_finite() && r.abs() < 1e9 && (k - r).abs() <= DECIMAL_TOLERANCE * f64::from(DEN) {
        #[allow(clippy::cast_possible_truncation)]
        Ok(r as i32)
    } else {
        Err(SymmetryError::Translation { value: v })
    }
}

fn integer_from_f64(v: f64) -> Result<i32, SymmetryError> {
    let r = crate::Real::round(v);
    if v.is_finite() && r.abs() <= 1000.0 && (v - r).abs() <= 1e-6 {
        #[allow(clippy::cast_possible_truncation)]
        Ok(r as i32)
    } else {
        Err(SymmetryError::NonIntegerRotation { value: v })
    }
}

impl SymOp {
    /// The identity `x,y,z`.
    pub const IDENTITY: Self = Self { r: I3, t: [0; 3] };
    /// The inversion `-x,-y,-z`.
    pub const INVERSION: Self = Self {
        r: [[-1, 0, 0], [0, -1, 0], [0, 0, -1]],
        t: [0; 3],
    };

    /// Builds from an integer rotation part and a translation.
    ///
    /// # Errors
    /// [`SymmetryError::Determinant`], [`SymmetryError::InfiniteOrder`] or
    /// [`SymmetryError::Translation`] (not a multiple of 1/24).
    ///
    /// ```
    /// use rotcore::{Fraction, SymOp};
    /// let half = Fraction::new(1, 2);
    /// let op = SymOp::try_new([[-1, 0, 0], [0, 1, 0], [0, 0, -1]], [Fraction::ZERO, half, Fraction::ZERO])
    ///     .unwrap();
    /// assert_eq!(op.to_string(), "-x,y+1/2,-z");
    /// assert!(SymOp::try_new([[1, 1, 0], [0, 1, 0], [0, 0, 1]], [Fraction::ZERO; 3]).is_err());
    /// ```
    pub fn try_new(
        rotation: [[i32; 3]; 3],
        translation: [Fraction; 3],
    ) -> Result<Self, SymmetryError> {
        let t = [
            translation_24(translation[0])?,
            translation_24(translation[1])?,
            translation_24(translation[2])?,
        ];
        Self::try_from_parts(rotation, t)
    }

    /// Builds from a rotation part and a translation in units of 1/24.
    ///
    /// # Errors
    /// [`SymmetryError::Determinant`] or [`SymmetryError::InfiniteOrder`].
    pub fn try_from_parts(
        rotation: [[i32; 3]; 3],
        translation_24ths: [i32; 3],
    ) -> Result<Self, SymmetryError> {
        check_rotation(&rotation)?;
        Ok(Self {
            r: rotation,
            t: translation_24ths,
        })
    }

    /// Builds from a 4×4 Seitz matrix `[[R, t], [0, 1]]` given as numbers:
    /// rotation entries must be integers (within 1e-6), translations
    /// multiples of 1/24 (within 5e-4, so six-decimal text passes).
    ///
    /// # Errors
    /// [`SymmetryError::NonIntegerRotation`], [`SymmetryError::Translation`],
    /// [`SymmetryError::BottomRow`], or as [`SymOp::try_from_parts`].
    ///
    /// ```
    /// use rotcore::SymOp;
    /// let m = [[0.0, -1.0, 0.0, 0.0], [1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.333333], [0.0, 0.0, 0.0, 1.0]];
    /// assert_eq!(SymOp::try_from_seitz(m).unwrap().to_string(), "-y,x-y,z+1/3");
    /// ```
    pub fn try_from_seitz(m: [[f64; 4]; 4]) -> Result<Self, SymmetryError> {
        if m[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(SymmetryError::BottomRow);
        }
        let mut r = [[0; 3]; 3];
        let mut t = [0; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = integer_from_f64(m[i][j])?;
            }
            t[i] = translation_24_from_f64(m[i][3])?;
        }
        Self::try_from_parts(r, t)
    }

    /// Reads any of the notations (see [`FromStr`]).
    ///
    /// # Errors
    /// [`SymmetryError::Syntax`] with the byte offset, or the errors of
    /// [`SymOp::try_from_parts`] and [`SymOp::try_from_seitz`].
    pub fn parse(text: &str) -> Result<Self, SymmetryError> {
        crate::symmetry::symop_parse::parse(text)
    }

    /// The rotation part `R` (row-major, crystal basis).
    #[must_use]
    pub const fn rotation(&self) -> [[i32; 3]; 3] {
        self.r
    }
    /// The translation part `t`.
    #[must_use]
    pub fn translation(&self) -> [Fraction; 3] {
        self.t.map(|v| Fraction::new(i64::from(v), i64::from(DEN)))
    }
    /// The translation part in units of 1/24.
    #[must_use]
    pub const fn translation_24ths(&self) -> [i32; 3] {
        self.t
    }
    /// The translation part as floating point.
    #[must_use]
    pub fn translation_f64(&self) -> [f64; 3] {
        self.t.map(|v| f64::from(v) / f64::from(DEN))
    }
    /// det R: +1 (proper) or −1 (improper).
    #[must_use]
    pub fn determinant(&self) -> i32 {
        if det(&self.r) > 0 {
            1
        } else {
            -1
        }
    }
    /// tr R.
    #[must_use]
    #[allow(clippy::cast_possible_truncation)]
    pub fn trace(&self) -> i32 {
        trace(&self.r) as i32
    }
    /// Whether the operator is proper (det R = +1): a rotation or screw.
    #[must_use]
    pub fn is_proper(&self) -> bool {
        self.determinant() == 1
    }
    /// The order of `R`: the smallest n > 0 with Rⁿ = I (1, 2, 3, 4 or 6).
    #[must_use]
    pub fn rotation_order(&self) -> u32 {
        order_of_type(det(&self.r), trace(&self.r)).unwrap_or(1)
    }
    /// Whether this is exactly `x,y,z`.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }
    /// Whether `R = I` (a pure translation, e.g. a centring vector).
    #[must_use]
    pub fn is_translation(&self) -> bool {
        self.r == I3
    }
    /// Whether `R = I` and `t` is integer: the identity modulo the lattice.
    #[must_use]
    pub fn is_lattice_translation(&self) -> bool {
        self.is_translation() && self.t.iter().all(|v| v % DEN == 0)
    }

    /// `self · o`: `o` first, then `self`;
    /// `(R₁, t₁)(R₂, t₂) = (R₁R₂, R₁t₂ + t₁)`. The same as `self * o`.
    #[must_use]
    pub fn after(&self, o: &Self) -> Self {
        let rt = mat_vec(&self.r, &o.t);
        Self {
            r: mat_mul(&self.r, &o.r),
            t: [0, 1, 2].map(|i| rt[i] + self.t[i]),
        }
    }
    /// `self` first, then `next`: `next · self`.
    ///
    /// ```
    /// use rotcore::SymOp;
    /// let a: SymOp = "-y,x,z".parse().unwrap();
    /// let b: SymOp = "x+1/2,y,z".parse().unwrap();
    /// assert_eq!(a.then(&b).to_string(), "-y+1/2,x,z");
    /// assert_eq!(a.then(&b), b * a);
    /// ```
    #[must_use]
    pub fn then(&self, next: &Self) -> Self {
        next.after(self)
    }
    /// The inverse `(R⁻¹, −R⁻¹t)`.
    ///
    /// ```
    /// use rotcore::SymOp;
    /// let op: SymOp = "-y+1/4,x+3/4,z+1/4".parse().unwrap();
    /// assert!((op * op.inverse()).is_identity());
    /// assert_eq!(op.inverse().to_string(), "y-3/4,-x+1/4,z-1/4");
    /// ```
    #[must_use]
    pub fn inverse(&self) -> Self {
        // det = ±1, so R⁻¹ = adj(R) · det.
        let m = &self.r;
        let d = self.determinant();
        let c = |i: usize, j: usize| {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1]
        };
        let mut inv = [[0; 3]; 3];
        for (i, row) in inv.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = c(j, i) * d;
            }
        }
        let t = mat_vec(&inv, &self.t).map(|v| -v);
        Self { r: inv, t }
    }
    /// `selfᵏ` (k < 0: powers of the inverse; k = 0: the identity).
    #[must_use]
    pub fn pow(&self, k: i32) -> Self {
        let base = if k < 0 { self.inverse() } else { *self };
        (0..k.unsigned_abs()).fold(Self::IDENTITY, |acc, _| base * acc)
    }
    /// The same operator with its translation reduced to [0, 1) (modulo
    /// the integer lattice).
    ///
    /// ```
    /// use rotcore::SymOp;
    /// let op: SymOp = "-x-1/2,y+5/4,-z".parse().unwrap();
    /// assert_eq!(op.reduced().to_string(), "-x+1/2,y+1/4,-z");
    /// ```
    #[must_use]
    pub fn reduced(&self) -> Self {
        Self {
            r: self.r,
            t: self.t.map(|v| v.rem_euclid(DEN)),
        }
    }
    /// The integer lattice vector `t − reduced(t)`.
    #[must_use]
    pub fn lattice_part(&self) -> [i32; 3] {
        self.t.map(|v| v.div_euclid(DEN))
    }
    /// Whether two operators differ by a lattice translation.
    #[must_use]
    pub fn eq_mod_lattice(&self, o: &Self) -> bool {
        self.reduced() == o.reduced()
    }
    /// The same rotation part, translation replaced.
    #[must_use]
    pub fn with_translation_24ths(&self, t: [i32; 3]) -> Self {
        Self { r: self.r, t }
    }

    /// Applies the operator to fractional coordinates.
    #[must_use]
    pub fn apply<T: Real>(&self, p: [T; 3]) -> [T; 3] {
        let t = self.translation_f64();
        [0, 1, 2].map(|i| {
            (0..3).fold(T::from_f64(t[i]), |acc, k| {
                acc + T::from_f64(f64::from(self.r[i][k])) * p[k]
            })
        })
    }
    /// The 4×4 Seitz matrix `[[R, t], [0, 1]]`.
    #[must_use]
    pub fn to_matrix4<T: Real>(&self) -> Matrix4<T> {
        let t = self.translation_f64();
        let mut m = [[T::ZERO; 4]; 4];
        for (i, row) in m.iter_mut().take(3).enumerate() {
            for (e, r) in row.iter_mut().zip(self.r[i]) {
                *e = T::from_f64(f64::from(r));
            }
            row[3] = T::from_f64(t[i]);
        }
        m[3][3] = T::ONE;
        Matrix4::from_rows(m)
    }
    /// A display adaptor for the matrix–column pair `(R|t)`, e.g.
    /// `(0 -1 0; 1 -1 0; 0 0 1 | 0 0 1/3)` (read back by [`SymOp::parse`]).
    #[must_use]
    pub const fn seitz(&self) -> SeitzPair<'_> {
        SeitzPair(self)
    }
}

impl Mul for SymOp {
    type Output = Self;
    /// `b * a` applies `a` first.
    fn mul(self, o: Self) -> Self {
        self.after(&o)
    }
}

impl FromStr for SymOp {
    type Err = SymmetryError;
    /// Reads `x,y,z` triplets (`-y,x-y,z+1/3`, `x+1/2,-y,z`, `1/2+x`,
    /// `2x`, `2*x`, `x+0.5`; any case, any spaces), the pair
    /// `(r11 r12 r13; r21 … r33 | t1 t2 t3)` (brackets `()`, `{}`, `[]`
    /// optional; separators spaces, commas, semicolons; the left side may be
    /// a triplet too, as in `(-y,x-y,z | 0,0,1/3)`), and the Seitz matrix as
    /// 12 numbers (3×4, row-major) or 16 (4×4, last row `0 0 0 1`).
    fn from_str(s: &str) -> Result<Self, SymmetryError> {
        Self::parse(s)
    }
}

/// Writes one component of a triplet: `x-y`, `-z+1/3`, `1/2`, `0`.
fn write_component(f: &mut fmt::Formatter<'_>, row: &[i32; 3], t24: i32) -> fmt::Result {
    let mut first = true;
    for (k, name) in ['x', 'y', 'z'].iter().enumerate() {
        let c = row[k];
        if c == 0 {
            continue;
        }
        if c < 0 {
            f.write_str("-")?;
        } else if !first {
            f.write_str("+")?;
        }
        if c.abs() != 1 {
            write!(f, "{}", c.abs())?;
        }
        write!(f, "{name}")?;
        first = false;
    }
    if t24 != 0 {
        let v = Fraction::new(i64::from(t24), i64::from(DEN));
        if !first && t24 > 0 {
            f.write_str("+")?;
        }
        write!(f, "{v}")?;
    } else if first {
        f.write_str("0")?;
    }
    Ok(())
}

impl fmt::Display for SymOp {
    /// The normalised triplet: lower case, no spaces, `x`, `y`, `z` in that
    /// order, the translation last (`-y,x-y,z+1/3`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in 0..3 {
            if i > 0 {
                f.write_str(",")?;
            }
            write_component(f, &self.r[i], self.t[i])?;
        }
        Ok(())
    }
}

/// Display adaptor of [`SymOp::seitz`].
#[derive(Clone, Copy, Debug)]
pub struct SeitzPair<'a>(&'a SymOp);

impl fmt::Display for SeitzPair<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let op = self.0;
        f.write_str("(")?;
        for (i, row) in op.r.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{} {} {}", row[0], row[1], row[2])?;
        }
        let t = op.translation();
        write!(f, " | {} {} {})", t[0], t[1], t[2])
    }
}

/// The smallest integer vector along `v` with its first nonzero component
/// positive (zero stays zero).
pub(crate) fn primitive_vector(v: [i64; 3]) -> [i32; 3] {
    let g = gcd(gcd(v[0], v[1]), v[2]);
    if g == 0 {
        return [0; 3];
    }
    let s = if v.iter().find(|x| **x != 0).is_some_and(|x| *x < 0) {
        -1
    } else {
        1
    };
    #[allow(clippy::cast_possible_truncation)]
    v.map(|x| (s * x / g) as i32)
}
