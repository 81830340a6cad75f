//! Text forms: `Display` for every form and `FromStr` for
//! [`EulerSequence`].
//!
//! * Numbers are printed with the scalar type's `Display`, so a precision
//!   applies to each of them: `format!("{:.3}", r)`.
//! * Matrices print one row per line with the columns aligned; rows are
//!   rows of the active matrix (`v' = R v`), column J is the image of axis J.
//! * Angles of the angle forms print in **degrees** (with a `°`), for
//!   reading; every API value stays in radians.
//! * Quaternions print their four numbers in storage order, scalar last,
//!   under the labels `(λ, μ, ν, ρ)`.

use crate::{
    Axis, AxisAngle, DiamondS, DiamondT, Diffractometer, EulerAngleSpec, EulerAngles, EulerFrame,
    EulerSequence, GibbsVector, Matrix3, Matrix4, Mrp, Orthogonal3, Pqr, Quaternion, Real,
    RigidTransform, Rotation3, RotationError, RotationVector, Vec3,
};
use core::fmt::{self, Display, Formatter, Write as _};
use core::str::FromStr;

/// One number, with the formatter's precision if it has one.
fn num<T: Display>(f: &mut Formatter<'_>, x: T) -> fmt::Result {
    match f.precision() {
        Some(p) => write!(f, "{x:.p$}"),
        None => write!(f, "{x}"),
    }
}

/// `(a, b, c, …)` with the formatter's precision.
fn tuple<T: Display + Copy>(f: &mut Formatter<'_>, xs: &[T]) -> fmt::Result {
    f.write_char('(')?;
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        num(f, *x)?;
    }
    f.write_char(')')
}

/// An angle in radians printed in degrees.
fn degrees<T: Real>(f: &mut Formatter<'_>, radians: T) -> fmt::Result {
    num(f, radians * (T::from_u32(180) / T::PI))?;
    f.write_char('°')
}

/// A formatted number kept on the stack (no allocation in `no_std`).
struct Cell {
    buf: [u8; 48],
    len: usize,
    overflow: bool,
}

impl fmt::Write for Cell {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        // Whole pieces only, so the buffer always holds valid UTF-8.
        match self.buf.get_mut(self.len..self.len + s.len()) {
            Some(dst) => {
                dst.copy_from_slice(s.as_bytes());
                self.len += s.len();
            }
            None => self.overflow = true,
        }
        Ok(())
    }
}

impl Cell {
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.buf[..self.len]).unwrap_or("?")
    }
}

/// Rows on separate lines, columns right-aligned: `[ 0  -1  0]`.
fn matrix<T: Display + Copy, const N: usize>(
    f: &mut Formatter<'_>,
    rows: &[[T; N]; N],
) -> fmt::Result {
    let mut cells: [[Cell; N]; N] = core::array::from_fn(|_| {
        core::array::from_fn(|_| Cell {
            buf: [0; 48],
            len: 0,
            overflow: false,
        })
    });
    let mut width = [0usize; N];
    let mut aligned = true;
    for (i, row) in rows.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            let c = &mut cells[i][j];
            match f.precision() {
                Some(p) => write!(c, "{x:.p$}")?,
                None => write!(c, "{x}")?,
            }
            aligned &= !c.overflow;
            width[j] = width[j].max(c.as_str().chars().count());
        }
    }
    for (i, row) in rows.iter().enumerate() {
        if i > 0 {
            f.write_char('\n')?;
        }
        f.write_char('[')?;
        for (j, x) in row.iter().enumerate() {
            if j > 0 {
                f.write_str("  ")?;
            }
            if aligned {
                let s = cells[i][j].as_str();
                for _ in s.chars().count()..width[j] {
                    f.write_char(' ')?;
                }
                f.write_str(s)?;
            } else {
                num(f, *x)?;
            }
        }
        f.write_char(']')?;
    }
    Ok(())
}

/// `(x, y, z)`.
impl<T: Real> Display for Vec3<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        tuple(f, &self.to_array())
    }
}

/// Three rows, aligned.
impl<T: Real> Display for Matrix3<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        matrix(f, &self.m)
    }
}

/// Four rows, aligned.
impl<T: Real> Display for Matrix4<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        matrix(f, &self.m)
    }
}

/// The matrix, three aligned rows.
impl<T: Real> Display for Rotation3<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        matrix(f, &self.matrix().m)
    }
}

/// The matrix, three aligned rows.
impl<T: Real> Display for Orthogonal3<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        matrix(f, &self.matrix().m)
    }
}

/// `(λ, μ, ν, ρ) = (0, 0, 0.70710677, 0.70710677)`: scalar last.
impl<T: Real> Display for Quaternion<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("(λ, μ, ν, ρ) = ")?;
        tuple(f, &self.to_array())
    }
}

/// `90° about (0, 0, 1)`.
impl<T: Real> Display for AxisAngle<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        degrees(f, self.angle())?;
        f.write_str(" about ")?;
        tuple(f, &self.axis().to_array())
    }
}

/// `ZYX (30°, 20°, 10°)`: the spec (upper case intrinsic, lower case
/// extrinsic) and the angles in reading order.
impl<T: Real> Display for EulerAngles<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write!(f, "{} (", self.spec)?;
        for (i, a) in self.angles.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            degrees(f, *a)?;
        }
        f.write_char(')')
    }
}

/// `ω = 30°, χ = 45°, φ = 60°`.
impl<T: Real> Display for Diffractometer<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("ω = ")?;
        degrees(f, self.omega)?;
        f.write_str(", χ = ")?;
        degrees(f, self.chi)?;
        f.write_str(", φ = ")?;
        degrees(f, self.phi)
    }
}

/// `(p, q, r) = (0, 0, 1), signs (P, Q, R, S) = ++++`.
impl<T: Real> Display for Pqr<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("(p, q, r) = ")?;
        tuple(f, &self.diagonal().to_array())?;
        f.write_str(", signs (P, Q, R, S) = ")?;
        for s in self.signs() {
            f.write_char(s.to_char())?;
        }
        Ok(())
    }
}

/// `r = (1, 1, 1)`.
impl<T: Real> Display for GibbsVector<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("r = ")?;
        tuple(f, &self.vector().to_array())
    }
}

/// `θ·axis = (0, 0, 1.5707964) rad`.
impl<T: Real> Display for RotationVector<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("θ·axis = ")?;
        tuple(f, &self.vector().to_array())?;
        f.write_str(" rad")
    }
}

/// `σ = (0, 0, 0.41421357)`.
impl<T: Real> Display for Mrp<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("σ = ")?;
        tuple(f, &self.vector().to_array())
    }
}

/// The 4×4 matrix S, four aligned rows.
impl<T: Real> Display for DiamondS<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        matrix(f, &self.matrix().m)
    }
}

/// The 4×4 matrix T, four aligned rows.
impl<T: Real> Display for DiamondT<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        matrix(f, &self.matrix().m)
    }
}

/// `p ↦ R p + t, R: (λ, μ, ν, ρ) = (…), t = (…)`.
impl<T: Real> Display for RigidTransform<T> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("p ↦ R p + t, R: ")?;
        Display::fmt(&self.rotation, f)?;
        f.write_str(", t = ")?;
        tuple(f, &self.translation.to_array())
    }
}

/// `X`, `Y` or `Z`.
impl Display for Axis {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_char(match self {
            Self::X => 'X',
            Self::Y => 'Y',
            Self::Z => 'Z',
        })
    }
}

/// `extrinsic` or `intrinsic`.
impl Display for EulerFrame {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Extrinsic => "extrinsic",
            Self::Intrinsic => "intrinsic",
        })
    }
}

/// Three letters of x, y, z in either case (`"ZYX"`, `"zyz"`); the case,
/// which picks the reading in [`EulerAngleSpec`]'s `FromStr`, does not
/// matter here, but it must not be mixed.
///
/// ```
/// use rotcore::EulerSequence;
/// assert_eq!("ZYX".parse::<EulerSequence>(), Ok(EulerSequence::ZYX));
/// assert_eq!("zxz".parse::<EulerSequence>(), Ok(EulerSequence::ZXZ));
/// assert!("ZZX".parse::<EulerSequence>().is_err()); // consecutive repeat
/// ```
impl FromStr for EulerSequence {
    type Err = RotationError;
    fn from_str(s: &str) -> Result<Self, RotationError> {
        s.parse::<EulerAngleSpec>().map(|spec| spec.sequence)
    }
}
