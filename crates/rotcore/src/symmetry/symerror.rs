//! The typed error of symmetry operators, unit cells and groups.

use core::fmt;

/// What was wrong with a symmetry operator, a unit cell or a set of
/// operators.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum SymmetryError {
    /// Operator text that cannot be read.
    Syntax {
        /// Byte offset in the text where reading stopped.
        position: usize,
        /// What was expected there.
        reason: &'static str,
    },
    /// A rotation-part entry that is not an integer.
    NonIntegerRotation {
        /// The value read.
        value: f64,
    },
    /// A translation that is not a multiple of 1/24.
    Translation {
        /// The value read.
        value: f64,
    },
    /// A rotation part whose determinant is not ±1.
    Determinant {
        /// The determinant.
        determinant: i64,
    },
    /// A rotation part of infinite order (R^n ≠ I for n = 1, 2, 3, 4, 6),
    /// e.g. a shear such as `x+y,y,z`.
    InfiniteOrder {
        /// The trace of R.
        trace: i64,
        /// The determinant of R.
        determinant: i64,
    },
    /// A 4×4 Seitz matrix whose last row is not (0, 0, 0, 1).
    BottomRow,
    /// An operator that is not an isometry of the unit cell: `O R O⁻¹` is not
    /// orthogonal.
    NotIsometry {
        /// Largest absolute element of `MᵀM − I` of the Cartesian matrix.
        deviation: f64,
        /// The tolerance that was applied.
        tolerance: f64,
    },
    /// An improper operator (inversion, mirror, glide, rotoinversion) where
    /// a proper rigid motion is needed (e.g. to move a chiral molecule).
    Improper,
    /// Unit-cell parameters that describe no cell.
    Cell {
        /// Why, in words.
        reason: &'static str,
    },
    /// Closing a set under composition exceeded the size bound.
    TooLarge {
        /// The bound.
        limit: usize,
    },
    /// A set of operators that is not closed under composition modulo
    /// lattice translations: `ops[first] · ops[second]` is not in it.
    NotClosed {
        /// Index of the left factor.
        first: usize,
        /// Index of the right factor (applied first).
        second: usize,
    },
    /// An empty set where at least one operator is needed.
    Empty,
    /// Text that is not a Hall symbol.
    Hall {
        /// Byte offset in the text where reading stopped.
        position: usize,
        /// What was expected there.
        reason: &'static str,
    },
    /// A space-group symbol (H-M, Hall or number) that names none of the
    /// tabulated settings.
    UnknownSpaceGroup,
}

impl fmt::Display for SymmetryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Syntax { position, reason } => {
                write!(f, "cannot read the operator at byte {position}: {reason}")
            }
            Self::NonIntegerRotation { value } => write!(
                f,
                "rotation part entry {value} is not an integer (symmetry operators have integer \
                 matrices in the crystal basis)"
            ),
            Self::Translation { value } => {
                write!(f, "translation {value} is not a multiple of 1/24")
            }
            Self::Determinant { determinant } => write!(
                f,
                "rotation part has determinant {determinant}; a symmetry operator needs +1 or -1"
            ),
            Self::InfiniteOrder { trace, determinant } => write!(
                f,
                "rotation part (trace {trace}, determinant {determinant}) has infinite order; \
                 it is not a crystallographic rotation"
            ),
            Self::BottomRow => write!(f, "the last row of a 4x4 Seitz matrix must be 0 0 0 1"),
            Self::NotIsometry {
                deviation,
                tolerance,
            } => write!(
                f,
                "operator is not an isometry of the unit cell: its Cartesian matrix deviates from \
                 orthogonal by {deviation:e} (tolerance {tolerance:e})"
            ),
            Self::Improper => write!(
                f,
                "operator is improper (inversion, mirror, glide or rotoinversion); a proper \
                 motion is needed"
            ),
            Self::Cell { reason } => write!(f, "invalid unit cell: {reason}"),
            Self::TooLarge { limit } => write!(
                f,
                "the operators generate more than {limit} operators modulo lattice translations"
            ),
            Self::NotClosed { first, second } => write!(
                f,
                "not a group: the product of operators {first} and {second} is not in the set"
            ),
            Self::Empty => write!(f, "no operators"),
            Self::Hall { position, reason } => {
                write!(
                    f,
                    "cannot read the Hall symbol at byte {position}: {reason}"
                )
            }
            Self::UnknownSpaceGroup => write!(
                f,
                "unknown space group: not a Hermann-Mauguin symbol (e.g. P 1 21/c 1, P21/c, \
                 R 3:H, F d -3 m:1), a Hall symbol (e.g. -P 2ybc) or a number 1-230 of a \
                 tabulated setting"
            ),
        }
    }
}

impl core::error::Error for SymmetryError {}
