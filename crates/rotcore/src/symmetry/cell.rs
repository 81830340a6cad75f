//! Unit cells: the orthogonalisation matrix in the PDB convention and
//! symmetry operators as Cartesian rigid motions.
//!
//! PDB convention (the one CRYST1/SCALEn assume): **a** along X, **b** in
//! the XY plane, Z along **c*** = **a** × **b**:
//!
//! ```text
//!     | a   b cos γ   c cos β                    |
//! O = | 0   b sin γ   c (cos α − cos β cos γ)/sin γ |
//!     | 0   0         V / (a b sin γ)            |
//! ```
//!
//! `x_cart = O x_frac`; `O⁻¹` is the SCALE matrix. An operator `(R, t)` on
//! fractional coordinates is `(O R O⁻¹, O t)` on Cartesian ones; it is a
//! rigid motion only if `O R O⁻¹` is orthogonal — R must be an isometry of
//! the cell (a 4-fold of a tetragonal cell is not one of an orthorhombic
//! cell), which [`UnitCell::cartesian_op`] checks.

use crate::{Matrix3, Real, RigidTransform, Rotation3, SymOp, SymmetryError, Vec3};

/// A unit cell: edges a, b, c (Å or any length unit) and angles α, β, γ in
/// degrees, with its orthogonalisation matrix.
///
/// ```
/// use rotcore::{SymOp, UnitCell, Vec3};
/// let cell = UnitCell::try_new(50.0_f64, 50.0, 70.0, 90.0, 90.0, 120.0).unwrap();
/// // The 3-fold of a hexagonal cell is a rotation by 120° about Z.
/// let op: SymOp = "-y,x-y,z+1/3".parse().unwrap();
/// let c = cell.cartesian_op(&op).unwrap();
/// let p = c.transform_point(Vec3::new(10.0, 0.0, 0.0));
/// assert!((p - Vec3::new(-5.0, 75f64.sqrt(), 70.0 / 3.0)).norm() < 1e-12);
/// // A 4-fold is not a symmetry of this cell.
/// assert!(cell.cartesian_op(&"-y,x,z".parse().unwrap()).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitCell<T> {
    lengths: [T; 3],
    angles: [T; 3],
    o: Matrix3<T>,
    o_inv: Matrix3<T>,
    volume: T,
}

/// A symmetry operator on Cartesian coordinates: `p ↦ M p + t` with `M`
/// orthogonal (proper or improper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianOp<T> {
    /// `O R O⁻¹`.
    pub matrix: Matrix3<T>,
    /// `O t`.
    pub translation: Vec3<T>,
}

impl<T: Real> CartesianOp<T> {
    /// From three rows `m_i1 m_i2 m_i3 t_i`, as PDB BIOMT/SMTRY records and
    /// mmCIF `_pdbx_struct_oper_list` write them (the matrix is taken as
    /// written, not checked or projected).
    ///
    /// ```
    /// use rotcore::{CartesianOp, Vec3};
    /// let op = CartesianOp::from_rows([[0.0, -1.0, 0.0, 5.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]);
    /// assert_eq!(op.transform_point(Vec3::new(1.0, 0.0, 0.0)), Vec3::new(5.0, 1.0, 0.0));
    /// ```
    #[must_use]
    pub fn from_rows(rows: [[T; 4]; 3]) -> Self {
        let m = rows.map(|r| [r[0], r[1], r[2]]);
        Self {
            matrix: Matrix3::from_rows(m),
            translation: Vec3::new(rows[0][3], rows[1][3], rows[2][3]),
        }
    }
    /// `self` after `first`: `p ↦ self(first(p))` (`M₁ M₂`, `M₁ t₂ + t₁`).
    ///
    /// ```
    /// use rotcore::{CartesianOp, Vec3};
    /// let shift = CartesianOp::from_rows([[1.0, 0.0, 0.0, 5.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]);
    /// let turn = CartesianOp::from_rows([[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]);
    /// // Shift along x first, then a quarter turn about z.
    /// assert_eq!(turn.after(&shift).transform_point(Vec3::ZERO), Vec3::new(0.0, 5.0, 0.0));
    /// ```
    #[must_use]
    pub fn after(&self, first: &Self) -> Self {
        Self {
            matrix: self.matrix.mul_mat(&first.matrix),
            translation: self.matrix.mul_vec(first.translation) + self.translation,
        }
    }
    /// Applies the operator to a Cartesian point.
    #[must_use]
    pub fn transform_point(&self, p: Vec3<T>) -> Vec3<T> {
        self.matrix.mul_vec(p) + self.translation
    }
    /// The rigid transform of a proper operator (the matrix is projected to
    /// the nearest rotation, removing the rounding of the cell parameters).
    ///
    /// # Errors
    /// [`SymmetryError::NotIsometry`] when the matrix is not orthogonal to
    /// [`UnitCell::isometry_tolerance`] (max |MᵀM − I|, as
    /// [`UnitCell::cartesian_op`] checks): a singular, scaled or sheared
    /// matrix moves no rigid body, and projecting it would hide that;
    /// [`SymmetryError::Improper`] for det = −1.
    ///
    /// ```
    /// use rotcore::{CartesianOp, SymmetryError};
    /// let flat = CartesianOp::from_rows([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]);
    /// assert!(matches!(flat.to_rigid(), Err(SymmetryError::NotIsometry { .. })));
    /// ```
    pub fn to_rigid(&self) -> Result<RigidTransform<T>, SymmetryError> {
        check_isometry(&self.matrix, UnitCell::<T>::isometry_tolerance())?;
        if self.matrix.determinant() < T::ZERO {
            return Err(SymmetryError::Improper);
        }
        let r = Rotation3::try_nearest(&self.matrix).map_err(|_| SymmetryError::Improper)?;
        Ok(RigidTransform::new(r.to_quaternion(), self.translation))
    }
}

/// `Ok` when max |MᵀM − I| ≤ `tolerance`, else
/// [`SymmetryError::NotIsometry`] (NaN fails too).
fn check_isometry<T: Real>(m: &Matrix3<T>, tolerance: T) -> Result<(), SymmetryError> {
    let deviation = m.orthogonality_deviation();
    if deviation
        .partial_cmp(&tolerance)
        .is_none_or(core::cmp::Ordering::is_gt)
    {
        return Err(SymmetryError::NotIsometry {
            deviation: deviation.to_f64(),
            tolerance: tolerance.to_f64(),
        });
    }
    Ok(())
}

/// ⌊x⌋ from `round` (which [`Real`] has on both math back ends).
fn floor<T: Real>(x: T) -> T {
    let r = x.round();
    if r > x {
        r - T::ONE
    } else {
        r
    }
}

impl<T: Real> UnitCell<T> {
    /// The default tolerance of [`UnitCell::cartesian_op`] on
    /// max |MᵀM − I|: 1e-3, loose enough for cell parameters rounded as in
    /// CRYST1 (a to 0.001 Å, angles to 0.01°), tight enough to refuse an
    /// operator of another crystal system.
    #[must_use]
    pub fn isometry_tolerance() -> T {
        T::from_f64(1e-3)
    }

    /// Builds a cell; angles in degrees.
    ///
    /// # Errors
    /// [`SymmetryError::Cell`] for non-finite or non-positive edges, angles
    /// outside (0°, 180°), or angles that close no cell (V² ≤ 0).
    pub fn try_new(a: T, b: T, c: T, alpha: T, beta: T, gamma: T) -> Result<Self, SymmetryError> {
        let all = [a, b, c, alpha, beta, gamma];
        if !all.iter().all(|v| v.is_finite()) {
            return Err(SymmetryError::Cell {
                reason: "a parameter is NaN or infinite",
            });
        }
        if [a, b, c].iter().any(|v| *v <= T::ZERO) {
            return Err(SymmetryError::Cell {
                reason: "edge lengths must be positive",
            });
        }
        let full = T::from_f64(180.0);
        if [alpha, beta, gamma]
            .iter()
            .any(|v| *v <= T::ZERO || *v >= full)
        {
            return Err(SymmetryError::Cell {
                reason: "angles must lie strictly between 0 and 180 degrees",
            });
        }
        let rad = T::PI / full;
        let (ca, cb) = ((alpha * rad).cos(), (beta * rad).cos());
        let (sg, cg) = (gamma * rad).sin_cos();
        let v2 = T::ONE - ca * ca - cb * cb - cg * cg + T::TWO * ca * cb * cg;
        if v2 <= T::from_f64(1e-12) {
            return Err(SymmetryError::Cell {
                reason: "the angles close no cell (volume zero or imaginary)",
            });
        }
        let volume = a * b * c * v2.sqrt();
        let o = Matrix3::from_rows([
            [a, b * cg, c * cb],
            [T::ZERO, b * sg, c * (ca - cb * cg) / sg],
            [T::ZERO, T::ZERO, volume / (a * b * sg)],
        ]);
        // Inverse of the upper-triangular O.
        let m = &o.m;
        let (i00, i11, i22) = (T::ONE / m[0][0], T::ONE / m[1][1], T::ONE / m[2][2]);
        let i01 = -m[0][1] * i00 * i11;
        let i12 = -m[1][2] * i11 * i22;
        let i02 = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * i00 * i11 * i22;
        let o_inv = Matrix3::from_rows([
            [i00, i01, i02],
            [T::ZERO, i11, i12],
            [T::ZERO, T::ZERO, i22],
        ]);
        Ok(Self {
            lengths: [a, b, c],
            angles: [alpha, beta, gamma],
            o,
            o_inv,
            volume,
        })
    }

    /// (a, b, c).
    #[must_use]
    pub const fn lengths(&self) -> [T; 3] {
        self.lengths
    }
    /// (α, β, γ) in degrees.
    #[must_use]
    pub const fn angles(&self) -> [T; 3] {
        self.angles
    }
    /// The volume.
    #[must_use]
    pub const fn volume(&self) -> T {
        self.volume
    }
    /// `O`: fractional → Cartesian (columns are **a**, **b**, **c**).
    #[must_use]
    pub const fn orthogonalisation(&self) -> &Matrix3<T> {
        &self.o
    }
    /// `O⁻¹`: Cartesian → fractional (PDB SCALEn rows, without the shift).
    #[must_use]
    pub const fn fractionalisation(&self) -> &Matrix3<T> {
        &self.o_inv
    }
    /// `O x`.
    #[must_use]
    pub fn to_cartesian(&self, frac: Vec3<T>) -> Vec3<T> {
        self.o.mul_vec(frac)
    }
    /// `O⁻¹ x`.
    #[must_use]
    pub fn to_fractional(&self, cart: Vec3<T>) -> Vec3<T> {
        self.o_inv.mul_vec(cart)
    }

    /// The lattice translation `n` (integer components, fractional units)
    /// that brings the Cartesian point `cart` into the cell:
    /// `O⁻¹ cart + n ∈ [0, 1)³`, i.e. `n = −⌊O⁻¹ cart⌋`. Used to move a copy
    /// whose centroid is `cart` into the unit cell (up to rounding a
    /// component just below 0 may land on exactly 1). `None` for a point
    /// that is not finite.
    ///
    /// ```
    /// use rotcore::{UnitCell, Vec3};
    /// let cell = UnitCell::try_new(10.0_f64, 20.0, 30.0, 90.0, 90.0, 90.0).unwrap();
    /// let n = cell.lattice_translation_into_cell(Vec3::new(-5.0, 45.0, 10.0)).unwrap();
    /// assert_eq!(n, Vec3::new(1.0, -2.0, 0.0));
    /// assert!(cell.lattice_translation_into_cell(Vec3::new(f64::NAN, 0.0, 0.0)).is_none());
    /// ```
    #[must_use]
    pub fn lattice_translation_into_cell(&self, cart: Vec3<T>) -> Option<Vec3<T>> {
        let f = self.to_fractional(cart);
        let n = Vec3::new(-floor(f.x), -floor(f.y), -floor(f.z));
        n.is_finite().then_some(n)
    }

    /// The Cartesian shift `O n` of [`UnitCell::lattice_translation_into_cell`]:
    /// `cart + shift` lies in the unit cell.
    ///
    /// ```
    /// use rotcore::{UnitCell, Vec3};
    /// let cell = UnitCell::try_new(50.0_f64, 50.0, 70.0, 90.0, 90.0, 120.0).unwrap();
    /// let p = Vec3::new(-30.0, 80.0, -1.0);
    /// let moved = p + cell.shift_into_cell(p).unwrap();
    /// let f = cell.to_fractional(moved);
    /// assert!([f.x, f.y, f.z].iter().all(|v| (0.0..1.0).contains(v)));
    /// ```
    #[must_use]
    pub fn shift_into_cell(&self, cart: Vec3<T>) -> Option<Vec3<T>> {
        self.lattice_translation_into_cell(cart)
            .map(|n| self.to_cartesian(n))
    }

    /// The Cartesian shift (a lattice vector) that puts the centroid of a
    /// copy — `op` applied to `points` — in the unit cell: how the copies of
    /// a crystal's contents are packed into one cell. `None` for no points
    /// or a centroid that is not finite.
    ///
    /// ```
    /// use rotcore::{CartesianOp, UnitCell, Vec3};
    /// let cell = UnitCell::try_new(10.0_f64, 20.0, 30.0, 90.0, 90.0, 90.0).unwrap();
    /// let minus_x = CartesianOp::from_rows([[-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]);
    /// let chain = [Vec3::new(1.0, 2.0, 3.0), Vec3::new(3.0, 4.0, 5.0)];
    /// // The copy's centroid (-2, -3, 4) moves by (10, 20, 0) into the cell.
    /// let s = cell.shift_copy_into_cell(&minus_x, chain.iter().copied()).unwrap();
    /// assert!((s - Vec3::new(10.0, 20.0, 0.0)).norm() < 1e-12);
    /// ```
    #[must_use]
    pub fn shift_copy_into_cell(
        &self,
        op: &CartesianOp<T>,
        points: impl IntoIterator<Item = Vec3<T>>,
    ) -> Option<Vec3<T>> {
        let (mut sum, mut n) = (Vec3::ZERO, 0u32);
        for p in points {
            sum += p;
            n = n.checked_add(1)?;
        }
        if n == 0 {
            return None;
        }
        // op is affine: the centroid of the copy is op of the centroid.
        self.shift_into_cell(op.transform_point(sum / T::from_u32(n)))
    }

    /// The operator on Cartesian coordinates, checked to be an isometry
    /// within [`UnitCell::isometry_tolerance`].
    ///
    /// # Errors
    /// [`SymmetryError::NotIsometry`].
    pub fn cartesian_op(&self, op: &SymOp) -> Result<CartesianOp<T>, SymmetryError> {
        self.cartesian_op_with_tolerance(op, Self::isometry_tolerance())
    }

    /// As [`UnitCell::cartesian_op`] with an explicit tolerance.
    ///
    /// # Errors
    /// As [`UnitCell::cartesian_op`].
    pub fn cartesian_op_with_tolerance(
        &self,
        op: &SymOp,
        tolerance: T,
    ) -> Result<CartesianOp<T>, SymmetryError> {
        let r = Matrix3::from_rows(
            op.rotation()
                .map(|row| row.map(|e| T::from_f64(f64::from(e)))),
        );
        let matrix = self.o.mul_mat(&r).mul_mat(&self.o_inv);
        check_isometry(&matrix, tolerance)?;
        let t = op.translation_f64().map(T::from_f64);
        Ok(CartesianOp {
            matrix,
            translation: self.o.mul_vec(Vec3::new(t[0], t[1], t[2])),
        })
    }

    /// The fractional operator of a Cartesian one (e.g. a PDB SMTRY record):
    /// `R = O⁻¹ M O` must be integer within 1e-3 and `O⁻¹ t` a multiple of
    /// 1/24 within 1e-3.
    ///
    /// # Errors
    /// [`SymmetryError::NonIntegerRotation`], [`SymmetryError::Translation`],
    /// or as [`SymOp::try_from_parts`].
    ///
    /// ```
    /// use rotcore::{Matrix3, UnitCell, Vec3};
    /// let cell = UnitCell::try_new(40.0_f64, 50.0, 60.0, 90.0, 90.0, 90.0).unwrap();
    /// let m = Matrix3::from_rows([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]);
    /// let op = cell.fractional_op(&m, Vec3::new(0.0, 25.0, 0.0)).unwrap();
    /// assert_eq!(op.to_string(), "-x,y+1/2,-z");
    /// ```
    pub fn fractional_op(&self, m: &Matrix3<T>, t: Vec3<T>) -> Result<SymOp, SymmetryError> {
        let r = self.o_inv.mul_mat(m).mul_mat(&self.o);
        let mut ri = [[0; 3]; 3];
        for (i, row) in ri.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                let v = r.m[i][j].to_f64();
                let k = crate::Real::round(v);
                if !(v - k).abs().le(&1e-3) || k.abs() > 1000.0 {
                    return Err(SymmetryError::NonIntegerRotation { value: v });
                }
                #[allow(clippy::cast_possible_truncation)]
                {
                    *e = k as i32;
                }
            }
        }
        let tf = self.o_inv.mul_vec(t);
        let mut t24 = [0; 3];
        for i in 0..3 {
            let v = tf[i].to_f64();
            let k = crate::Real::round(v * 24.0);
            if !(v * 24.0 - k).abs().le(&(24.0 * 1e-3)) || k.abs() > 1e9 {
                return Err(SymmetryError::Translation { value: v });
            }
            #[allow(clippy::cast_possible_truncation)]
            {
                t24[i] = k as i32;
            }
        }
        SymOp::try_from_parts(ri, t24)
    }
}
