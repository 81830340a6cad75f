//! Classification of a symmetry operator as in International Tables Vol. A
//! §1.2.2 and Grosse-Kunstleve (1999), Acta Cryst. A55, 383 (cctbx's
//! `rot_mx_info` / `translation_part_info`):
//!
//! * **type** from det R and tr R (1, 2, 3, 4, 6, −1, −2 = m, −3, −4, −6);
//! * **axis**: the null space of `Rp − I`, `Rp = det(R) R` the proper part,
//!   as the smallest integer vector with its first nonzero component
//!   positive (`[0, 0, 0]` for 1 and −1);
//! * **sense** of rotation about that axis (+ counter-clockwise looking
//!   down the axis towards the origin) from the sign of
//!   `det[u, x, Rp x]` for any `x` not along `u`; only for 3, 4, 6 and
//!   their rotoinversions;
//! * **intrinsic** (screw or glide) part `w = (1/n) Σₖ Rᵏ t`, n the order;
//! * **location** part `t − w`, and the symmetry element: the points fixed
//!   by `(R, t − w)` — a line for rotations, a plane for reflections, a
//!   point for −1 and (with the axis through it) for rotoinversions.
//!
//! ```
//! use rotcore::{RotationType, Sense, SymOp};
//! let op: SymOp = "-y,x-y,z+1/3".parse().unwrap();
//! let info = op.classify();
//! assert_eq!(info.rotation_type, RotationType::Three);
//! assert_eq!(info.axis, [0, 0, 1]);
//! assert_eq!(info.sense, Some(Sense::Positive));
//! assert_eq!(info.symbol().to_string(), "3+(0,0,1/3) 0,0,z");
//! let m: SymOp = "x,-y,z".parse().unwrap();
//! assert_eq!(m.classify().symbol().to_string(), "m x,0,z");
//! ```

use crate::symmetry::fraction::Fraction;
use crate::symmetry::symop::{det, mat_mul, mat_vec, primitive_vector, trace};
use crate::SymOp;
use core::fmt;

/// The ten crystallographic rotation types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RotationType {
    /// 1: identity (or a pure translation).
    One,
    /// 2: two-fold rotation or screw.
    Two,
    /// 3: three-fold rotation or screw.
    Three,
    /// 4: four-fold rotation or screw.
    Four,
    /// 6: six-fold rotation or screw.
    Six,
    /// −1: inversion.
    Inversion,
    /// −2 = m: reflection or glide reflection.
    Mirror,
    /// −3: three-fold rotoinversion.
    MinusThree,
    /// −4: four-fold rotoinversion.
    MinusFour,
    /// −6: six-fold rotoinversion.
    MinusSix,
}

impl RotationType {
    /// From det R and tr R; `None` for a non-crystallographic pair.
    #[must_use]
    pub const fn from_det_trace(determinant: i64, trace: i64) -> Option<Self> {
        Some(match (determinant, trace) {
            (1, 3) => Self::One,
            (1, -1) => Self::Two,
            (1, 0) => Self::Three,
            (1, 1) => Self::Four,
            (1, 2) => Self::Six,
            (-1, -3) => Self::Inversion,
            (-1, 1) => Self::Mirror,
            (-1, 0) => Self::MinusThree,
            (-1, -1) => Self::MinusFour,
            (-1, -2) => Self::MinusSix,
            _ => return None,
        })
    }
    /// The ITA number: 1, 2, 3, 4, 6, −1, −2, −3, −4, −6.
    #[must_use]
    pub const fn value(self) -> i32 {
        match self {
            Self::One => 1,
            Self::Two => 2,
            Self::Three => 3,
            Self::Four => 4,
            Self::Six => 6,
            Self::Inversion => -1,
            Self::Mirror => -2,
            Self::MinusThree => -3,
            Self::MinusFour => -4,
            Self::MinusSix => -6,
        }
    }
    /// The order n of R (Rⁿ = I): 2 for −1 and m, 6 for −3.
    #[must_use]
    pub const fn order(self) -> u32 {
        match self {
            Self::One => 1,
            Self::Two | Self::Inversion | Self::Mirror => 2,
            Self::Three => 3,
            Self::Four | Self::MinusFour => 4,
            Self::Six | Self::MinusThree | Self::MinusSix => 6,
        }
    }
    /// Whether det R = +1.
    #[must_use]
    pub const fn is_proper(self) -> bool {
        self.value() > 0
    }
}

/// The sense of rotation about the axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sense {
    /// `+`: counter-clockwise looking down the axis towards the origin.
    Positive,
    /// `−`: clockwise.
    Negative,
}

impl Sense {
    /// `"+"` or `"-"`.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Positive => "+",
            Self::Negative => "-",
        }
    }
}

/// The geometric element: the points fixed by the operator without its
/// intrinsic part, in fractional coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Element {
    /// Identity or pure translation: no element.
    None,
    /// The inversion centre.
    Point([Fraction; 3]),
    /// A rotation or screw axis: `point + λ direction`, `point` chosen with
    /// zero in the first nonzero component of `direction`.
    Line {
        /// A point on the line.
        point: [Fraction; 3],
        /// The axis (as [`OperatorInfo::axis`]).
        direction: [i32; 3],
    },
    /// A mirror or glide plane `normal · x = offset`; `normal` is a row of
    /// `I − R` reduced to the smallest integers, first nonzero positive (a
    /// reciprocal-lattice vector, not the −2 axis in a non-orthogonal cell).
    Plane {
        /// The plane's reciprocal-lattice normal.
        normal: [i32; 3],
        /// The right-hand side.
        offset: Fraction,
    },
    /// A rotoinversion: the axis and the inversion point on it.
    LineAndPoint {
        /// The inversion point.
        point: [Fraction; 3],
        /// The axis.
        direction: [i32; 3],
    },
}

/// Everything [`SymOp::classify`] finds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OperatorInfo {
    /// Type from det and trace.
    pub rotation_type: RotationType,
    /// The axis, `[0, 0, 0]` for 1 and −1.
    pub axis: [i32; 3],
    /// For 3, 4, 6, −3, −4, −6.
    pub sense: Option<Sense>,
    /// Screw or glide part `w`.
    pub intrinsic: [Fraction; 3],
    /// Location part `t − w`.
    pub location: [Fraction; 3],
    /// The fixed-point set of `(R, t − w)`.
    pub element: Element,
}

fn frac3(v: [i32; 3]) -> [Fraction; 3] {
    v.map(|x| Fraction::from_integer(i64::from(x)))
}

fn cross(a: [i64; 3], b: [i64; 3]) -> [i64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The null space of a rank-2 integer matrix: the cross product of two
/// independent rows.
fn null_vector(m: &[[i32; 3]; 3]) -> [i32; 3] {
    let rows = m.map(|r| r.map(i64::from));
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let c = cross(rows[i], rows[j]);
        if c != [0; 3] {
            return primitive_vector(c);
        }
    }
    [0; 3]
}

/// A particular solution of `A x = b` over the rationals (free variables
/// zero), `None` if inconsistent.
fn solve(a: &[[i32; 3]; 3], b: [Fraction; 3]) -> Option<[Fraction; 3]> {
    let mut m = [[Fraction::ZERO; 4]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = Fraction::from_integer(i64::from(a[i][j]));
        }
        m[i][3] = b[i];
    }
    let mut pivots = [usize::MAX; 3];
    let mut row = 0;
    for col in 0..3 {
        let Some(p) = (row..3).find(|&r| !m[r][col].is_zero()) else {
            continue;
        };
        m.swap(row, p);
        let inv = Fraction::ONE / m[row][col];
        for e in &mut m[row] {
            *e = *e * inv;
        }
        let pivot_row = m[row];
        for (r, other) in m.iter_mut().enumerate() {
            if r != row && !other[col].is_zero() {
                let f = other[col];
                for (e, p) in other.iter_mut().zip(pivot_row) {
                    *e = *e - f * p;
                }
            }
        }
        pivots[row] = col;
        row += 1;
    }
    if (row..3).any(|r| !m[r][3].is_zero()) {
        return None;
    }
    let mut x = [Fraction::ZERO; 3];
    for r in 0..row {
        x[pivots[r]] = m[r][3];
    }
    Some(x)
}

impl SymOp {
    /// Classifies the operator (type, axis, sense, intrinsic and location
    /// parts, element); see the module documentation.
    ///
    /// ```
    /// use rotcore::{RotationType, SymOp};
    /// // A 2₁ screw along b at x = 0, z = 1/4 (P 2₁/c).
    /// let op: SymOp = "-x,y+1/2,-z+1/2".parse().unwrap();
    /// let info = op.classify();
    /// assert_eq!(info.rotation_type, RotationType::Two);
    /// assert_eq!(info.axis, [0, 1, 0]);
    /// assert_eq!(info.symbol().to_string(), "2(0,1/2,0) 0,y,1/4");
    /// assert_eq!("-x,-y,-z".parse::<SymOp>().unwrap().classify().symbol().to_string(), "-1 0,0,0");
    /// ```
    #[must_use]
    pub fn classify(&self) -> OperatorInfo {
        let r = self.rotation();
        let d = det(&r);
        let kind = RotationType::from_det_trace(d, trace(&r)).unwrap_or(RotationType::One);
        #[allow(clippy::cast_possible_truncation)]
        let d32 = d as i32;
        let n = kind.order();
        // Proper part and axis.
        let rp = r.map(|row| row.map(|e| e * d32));
        let axis = if matches!(kind, RotationType::One | RotationType::Inversion) {
            [0; 3]
        } else {
            let mut m = rp;
            for (i, row) in m.iter_mut().enumerate() {
                row[i] -= 1;
            }
            null_vector(&m)
        };
        // Sense: sign of det[u, x, Rp x] with x a basis vector off the axis.
        let sense = if matches!(kind.order(), 3 | 4 | 6) {
            let u = axis.map(i64::from);
            let k = (0..3)
                .find(|&k| cross(u, [0, 1, 2].map(|i| i64::from(i == k))) != [0; 3])
                .unwrap_or(0);
            let mut x = [0; 3];
            x[k] = 1;
            let rx = mat_vec(&rp, &x).map(i64::from);
            let s: i64 = cross(x.map(i64::from), rx)
                .iter()
                .zip(u)
                .map(|(a, b)| a * b)
                .sum();
            Some(if s > 0 {
                Sense::Positive
            } else {
                Sense::Negative
            })
        } else {
            None
        };
        // Intrinsic part w = (1/n) Σ Rᵏ t.
        let t = self.translation_24ths();
        let mut sum = [0i64; 3];
        let mut p = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
        for _ in 0..n {
            let v = mat_vec(&p, &t);
            for i in 0..3 {
                sum[i] += i64::from(v[i]);
            }
            p = mat_mul(&p, &r);
        }
        let den = i64::from(crate::symmetry::symop::TRANSLATION_DENOMINATOR) * i64::from(n);
        let intrinsic = sum.map(|s| Fraction::new(s, den));
        let tt = self.translation();
        let location = [0, 1, 2].map(|i| tt[i] - intrinsic[i]);
        // The element: solve (I − R) x = t − w.
        let mut a = r.map(|row| row.map(|e| -e));
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 1;
        }
        let x0 = solve(&a, location).unwrap_or([Fraction::ZERO; 3]);
        let element = match kind {
            RotationType::One => Element::None,
            RotationType::Inversion => Element::Point(x0),
            RotationType::Mirror => {
                let row = a
                    .iter()
                    .find(|row| **row != [0; 3])
                    .copied()
                    .unwrap_or([0; 3]);
                let normal = primitive_vector(row.map(i64::from));
                let offset = (0..3).fold(Fraction::ZERO, |s, i| {
                    s + Fraction::from_integer(i64::from(normal[i])) * x0[i]
                });
                Element::Plane { normal, offset }
            }
            RotationType::MinusThree | RotationType::MinusFour | RotationType::MinusSix => {
                Element::LineAndPoint {
                    point: x0,
                    direction: axis,
                }
            }
            _ => {
                let pivot = axis.iter().position(|c| *c != 0).unwrap_or(0);
                let u = frac3(axis);
                let lambda = x0[pivot] / u[pivot];
                Element::Line {
                    point: [0, 1, 2].map(|i| x0[i] - lambda * u[i]),
                    direction: axis,
                }
            }
        };
        OperatorInfo {
            rotation_type: kind,
            axis,
            sense,
            intrinsic,
            location,
            element,
        }
    }
}

impl OperatorInfo {
    /// The ITA-style symbol, e.g. `3+ 0,0,z`, `2(0,1/2,0) 0,y,0`,
    /// `m x,0,z`, `c x,1/4,z`, `-1 0,0,0`, `-4+ 0,0,z; 0,0,0`, `1`,
    /// `t(1/2,1/2,0)`.
    #[must_use]
    pub const fn symbol(&self) -> Symbol<'_> {
        Symbol(self)
    }
}

/// Display adaptor of [`OperatorInfo::symbol`].
#[derive(Clone, Copy, Debug)]
pub struct Symbol<'a>(&'a OperatorInfo);

struct Triple<'a>(&'a [Fraction; 3]);
impl fmt::Display for Triple<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{}", self.0[0], self.0[1], self.0[2])
    }
}

/// Writes `c·var + k` as in ITA (`x`, `-x`, `2x`, `x+1/4`, `1/2x`, `0`).
fn term(f: &mut fmt::Formatter<'_>, terms: &[(Fraction, char)], k: Fraction) -> fmt::Result {
    let mut first = true;
    for &(c, name) in terms {
        if c.is_zero() {
            continue;
        }
        if c < Fraction::ZERO {
            f.write_str("-")?;
        } else if !first {
            f.write_str("+")?;
        }
        if c.abs() != Fraction::ONE {
            write!(f, "{}", c.abs())?;
        }
        write!(f, "{name}")?;
        first = false;
    }
    if !k.is_zero() {
        if !first && k > Fraction::ZERO {
            f.write_str("+")?;
        }
        write!(f, "{k}")?;
    } else if first {
        f.write_str("0")?;
    }
    Ok(())
}

const NAMES: [char; 3] = ['x', 'y', 'z'];

fn line(f: &mut fmt::Formatter<'_>, point: &[Fraction; 3], dir: &[i32; 3]) -> fmt::Result {
    let pivot = dir.iter().position(|c| *c != 0).unwrap_or(0);
    for i in 0..3 {
        if i > 0 {
            f.write_str(",")?;
        }
        let c = Fraction::from_integer(i64::from(dir[i]));
        term(f, &[(c, NAMES[pivot])], point[i])?;
    }
    Ok(())
}

fn plane(f: &mut fmt::Formatter<'_>, normal: &[i32; 3], offset: Fraction) -> fmt::Result {
    // Solve for one coordinate: the last with |h| = 1, else the last nonzero.
    let pivot = (0..3)
        .rev()
        .find(|&i| normal[i].abs() == 1)
        .or_else(|| (0..3).rev().find(|&i| normal[i] != 0))
        .unwrap_or(2);
    let hp = Fraction::from_integer(i64::from(normal[pivot]));
    for (i, name) in NAMES.iter().enumerate() {
        if i > 0 {
            f.write_str(",")?;
        }
        if i == pivot {
            let mut terms = [(Fraction::ZERO, 'x'); 3];
            for (k, t) in terms.iter_mut().enumerate() {
                if k != pivot {
                    *t = (-Fraction::from_integer(i64::from(normal[k])) / hp, NAMES[k]);
                }
            }
            term(f, &terms, offset / hp)?;
        } else {
            write!(f, "{name}")?;
        }
    }
    Ok(())
}

impl fmt::Display for Symbol<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let info = self.0;
        let w = &info.intrinsic;
        let has_w = w.iter().any(|c| !c.is_zero());
        let sense = info.sense.map_or("", Sense::as_str);
        match info.element {
            Element::None => {
                if has_w {
                    write!(f, "t({})", Triple(w))
                } else {
                    f.write_str("1")
                }
            }
            Element::Point(p) => write!(f, "-1 {}", Triple(&p)),
            Element::Line { point, direction } => {
                write!(f, "{}{sense}", info.rotation_type.value())?;
                if has_w {
                    write!(f, "({})", Triple(w))?;
                }
                f.write_str(" ")?;
                line(f, &point, &direction)
            }
            Element::LineAndPoint { point, direction } => {
                write!(f, "{}{sense} ", info.rotation_type.value())?;
                let pivot = direction.iter().position(|c| *c != 0).unwrap_or(0);
                let u = frac3(direction);
                let lambda = point[pivot] / u[pivot];
                let on_line = [0, 1, 2].map(|i| point[i] - lambda * u[i]);
                line(f, &on_line, &direction)?;
                write!(f, "; {}", Triple(&point))
            }
            Element::Plane { normal, offset } => {
                let half = Fraction::new(1, 2);
                let nonzero = w.iter().filter(|c| !c.is_zero()).count();
                let all = |v: &[Fraction]| {
                    w.iter()
                        .filter(|c| !c.is_zero())
                        .all(|c| v.contains(&c.abs()))
                };
                if !has_w {
                    f.write_str("m ")?;
                } else if nonzero == 1 && all(&[half]) {
                    let k = w.iter().position(|c| !c.is_zero()).unwrap_or(0);
                    write!(f, "{} ", ['a', 'b', 'c'][k])?;
                } else if all(&[half]) {
                    write!(f, "n({}) ", Triple(w))?;
                } else if all(&[Fraction::new(1, 4), Fraction::new(3, 4)]) {
                    write!(f, "d({}) ", Triple(w))?;
                } else {
                    write!(f, "g({}) ", Triple(w))?;
                }
                plane(f, &normal, offset)
            }
        }
    }
}
