//! Crystallographic symmetry for Python: `rot.SymOp` (rotcore's exact
//! operator), `rot.space_group` (rotcore's table of the 564 settings that
//! cctbx and gemmi read) and `rot.UnitCell` (PDB-convention
//! orthogonalisation). Every rotcore error is a `ValueError`.

use crate::array::{f64_array, fill, shape_text, to_rows};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rotcore::{Fraction, SpaceGroup, SymmetryError, Vec3};

fn value_error(e: SymmetryError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn floats(v: &[Fraction; 3]) -> [f64; 3] {
    v.map(Fraction::to_f64)
}

/// A new float64 array of `shape` holding `values` (row-major).
fn f64_array_of<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}

/// A crystallographic symmetry operator ``x' = R x + t`` on fractional
/// coordinates: an integer matrix ``R`` (det ±1, finite order) and a
/// translation in multiples of 1/24, exact.
///
/// ``SymOp("-y,x-y,z+1/3")`` reads an xyz triplet (``1/2+X``, ``x+0.5``
/// too), a ``(R|t)`` pair or a 12/16-number Seitz matrix; text that is none
/// is a ``ValueError``. ``a * b`` applies ``b`` first (the Seitz product, no
/// reduction modulo the lattice; see :meth:`reduced`); ``==`` and ``hash``
/// compare ``R`` and ``t`` exactly.
#[pyclass(module = "rot", name = "SymOp", frozen, eq, hash)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SymOp {
    op: rotcore::SymOp,
}

#[pymethods]
impl SymOp {
    #[new]
    fn py_new(text: &str) -> PyResult<Self> {
        rotcore::SymOp::parse(text)
            .map(|op| Self { op })
            .map_err(value_error)
    }

    /// ``R`` as an int64 ``(3, 3)`` array (crystal basis, row-major).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let r: Vec<i64> = self
            .op
            .rotation()
            .iter()
            .flatten()
            .map(|&e| i64::from(e))
            .collect();
        Ok(PyArray1::from_vec(py, r).reshape([3, 3])?.into_any())
    }

    /// ``t`` as a float64 ``(3,)`` array (fractions of the cell edges).
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        f64_array_of(py, self.op.translation_f64().to_vec(), &[3])
    }

    /// The normalised xyz triplet, e.g. ``-y,x-y,z+1/3``.
    fn triplet(&self) -> String {
        self.op.to_string()
    }

    /// The 4×4 Seitz matrix ``[[R, t], [0, 0, 0, 1]]`` (float64), as
    /// ``gemmi.Op.seitz()``.
    fn seitz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.op.to_matrix4::<f64>();
        f64_array_of(py, m.m.iter().flatten().copied().collect(), &[4, 4])
    }

    /// The ITA classification, the fields of ``rot symop --json``:
    /// ``triplet``, ``rotation`` (3×3 ints), ``translation``, ``type`` (1, 2,
    /// 3, 4, 6, -1, -2, -3, -4, -6), ``axis`` (smallest integer vector),
    /// ``sense`` (``"+"``, ``"-"`` or ``None``), ``intrinsic`` (screw/glide
    /// part), ``location`` and ``symbol`` (ITA style), translations as floats.
    fn classify<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let info = self.op.classify();
        let d = PyDict::new(py);
        d.set_item("triplet", self.op.to_string())?;
        d.set_item("rotation", self.op.rotation().map(|r| r.to_vec()).to_vec())?;
        d.set_item("translation", floats(&self.op.translation()).to_vec())?;
        d.set_item("type", info.rotation_type.value())?;
        d.set_item("axis", info.axis.to_vec())?;
        d.set_item("sense", info.sense.map(|s| s.as_str()))?;
        d.set_item("intrinsic", floats(&info.intrinsic).to_vec())?;
        d.set_item("location", floats(&info.location).to_vec())?;
        d.set_item("symbol", info.symbol().to_string())?;
        Ok(d)
    }

    /// The inverse operator.
    fn inv(&self) -> Self {
        Self {
            op: self.op.inverse(),
        }
    }

    /// The operator with its translation reduced to [0, 1).
    fn reduced(&self) -> Self {
        Self {
            op: self.op.reduced(),
        }
    }

    /// Whether the two are equal modulo lattice translations.
    fn equals_mod_lattice(&self, other: &Self) -> bool {
        self.op.eq_mod_lattice(&other.op)
    }

    /// ``self * other``: ``other`` first, then ``self``.
    fn __mul__(&self, other: &Self) -> Self {
        Self {
            op: self.op * other.op,
        }
    }

    /// ``self ** k`` for any integer ``k`` (negative: powers of the inverse).
    fn __pow__(&self, k: &Bound<'_, PyAny>, modulo: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !modulo.is_none() {
            return Err(PyValueError::new_err(
                "pow() with a modulus is not defined for SymOp",
            ));
        }
        let k: i64 = k.extract().map_err(|_| {
            PyValueError::new_err("a SymOp power must be an integer in the i64 range")
        })?;
        // R has order n, so opⁿ is a pure translation T and
        // op^k = T^q · op^r with k = q n + r, 0 ≤ r < n: exact for any k.
        let n = i64::from(self.op.rotation_order());
        let (q, r) = (k.div_euclid(n), k.rem_euclid(n));
        #[allow(clippy::cast_possible_truncation)]
        let (full, part) = (self.op.pow(n as i32), self.op.pow(r as i32));
        let (tf, tp) = (full.translation_24ths(), part.translation_24ths());
        let mut t = [0; 3];
        for i in 0..3 {
            t[i] = i64::from(tf[i])
                .checked_mul(q)
                .and_then(|v| v.checked_add(i64::from(tp[i])))
                .and_then(|v| i32::try_from(v).ok())
                .ok_or_else(|| {
                    PyValueError::new_err(format!("power {k}: the translation overflows"))
                })?;
        }
        Ok(Self {
            op: part.with_translation_24ths(t),
        })
    }

    fn __str__(&self) -> String {
        self.op.to_string()
    }

    /// Pickling: the triplet reads back to the same operator exactly.
    fn __getnewargs__(&self) -> (String,) {
        (self.op.to_string(),)
    }

    fn __repr__(&self) -> String {
        format!("rot.SymOp(\"{}\")", self.op)
    }
}

/// The operators of a space group, from its symbol: a Hermann–Mauguin
/// symbol (full or short, ``P 1 21/c 1``, ``P21/c``, ``F d -3 m:2``,
/// ``R 3:R``), a Hall symbol (``-P 2ybc``; ``Hall: P 2`` forces the Hall
/// reading) or a number 1–230 (the reference setting). A bare symbol means
/// the setting gemmi and cctbx read for it: origin choice 1, hexagonal axes.
///
/// Returns every operator modulo lattice translations, centring ones
/// included, translations in [0, 1), the identity first. An unknown symbol
/// is a ``ValueError``.
#[pyfunction]
pub fn space_group(symbol: &str) -> PyResult<Vec<SymOp>> {
    let sg = SpaceGroup::from_symbol(symbol)
        .map_err(|e| PyValueError::new_err(format!("{symbol:?}: {e}")))?;
    Ok(sg
        .operators()
        .ops()
        .iter()
        .map(|&op| SymOp { op })
        .collect())
}

/// A unit cell: edges ``a, b, c`` (Å) and angles ``alpha, beta, gamma``
/// (degrees), with the PDB convention's orthogonalisation (``a`` along X,
/// ``b`` in the XY plane, ``c*`` along Z — gemmi's and CCP4's too).
#[pyclass(module = "rot", name = "UnitCell", frozen)]
#[derive(Clone, Copy, Debug)]
pub struct UnitCell {
    cell: rotcore::UnitCell<f64>,
}

/// The `(N, 3)` or `(3,)` rows of `points`, and the shape to return.
fn points_in(points: &Bound<'_, PyAny>) -> PyResult<(Vec<[f64; 3]>, Vec<usize>)> {
    let a = f64_array(points)?;
    let shape = a.shape().to_vec();
    match shape.as_slice() {
        [3] | [_, 3] => Ok((to_rows(a.as_slice()?), shape)),
        _ => Err(PyValueError::new_err(format!(
            "Expected points of shape (3,) or (N, 3), got {}",
            shape_text(&shape)
        ))),
    }
}

impl UnitCell {
    /// `f` on every row of `points`, the result in `points`' shape.
    fn map_points<'py>(
        points: &Bound<'py, PyAny>,
        f: impl Fn(Vec3<f64>) -> Vec3<f64> + Sync + Send,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (rows, shape) = points_in(points)?;
        fill::<3>(points.py(), &shape, |i| {
            let [x, y, z] = rows[i];
            f(Vec3::new(x, y, z)).to_array()
        })
    }
}

#[pymethods]
impl UnitCell {
    #[new]
    fn py_new(a: f64, b: f64, c: f64, alpha: f64, beta: f64, gamma: f64) -> PyResult<Self> {
        rotcore::UnitCell::try_new(a, b, c, alpha, beta, gamma)
            .map(|cell| Self { cell })
            .map_err(value_error)
    }

    /// ``(a, b, c, alpha, beta, gamma)``.
    #[getter]
    fn parameters(&self) -> (f64, f64, f64, f64, f64, f64) {
        let ([a, b, c], [al, be, ga]) = (self.cell.lengths(), self.cell.angles());
        (a, b, c, al, be, ga)
    }

    /// The cell volume (Å³).
    #[getter]
    fn volume(&self) -> f64 {
        self.cell.volume()
    }

    /// ``O`` (3×3): fractional → Cartesian, columns **a**, **b**, **c**.
    #[getter]
    fn orthogonalization_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.cell.orthogonalisation();
        f64_array_of(py, m.m.iter().flatten().copied().collect(), &[3, 3])
    }

    /// ``O⁻¹`` (3×3): Cartesian → fractional (the PDB SCALE matrix).
    #[getter]
    fn fractionalization_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.cell.fractionalisation();
        f64_array_of(py, m.m.iter().flatten().copied().collect(), &[3, 3])
    }

    /// Cartesian → fractional coordinates of ``(N, 3)`` or ``(3,)`` points.
    fn fractionalize<'py>(&self, xyz: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let cell = self.cell;
        Self::map_points(xyz, move |p| cell.to_fractional(p))
    }

    /// Fractional → Cartesian coordinates of ``(N, 3)`` or ``(3,)`` points.
    fn orthogonalize<'py>(&self, frac: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let cell = self.cell;
        Self::map_points(frac, move |p| cell.to_cartesian(p))
    }

    /// The operator on Cartesian coordinates, ``x ↦ O R O⁻¹ x + O t``, as a
    /// ``rot.RigidTransform`` (its rotation the nearest to ``O R O⁻¹``,
    /// which only rounding keeps from being one). An improper operator
    /// (det −1: inversion, mirrors, glides) is no rigid transform: a
    /// ``ValueError`` (``cartesian_matrix`` takes every operator); so is an
    /// operator that is not a symmetry of this cell (a 4-fold of an
    /// orthorhombic cell).
    fn cartesian(&self, op: &SymOp) -> PyResult<crate::rigid::RigidTransform> {
        let c = self.cell.cartesian_op(&op.op).map_err(value_error)?;
        let t = c.to_rigid().map_err(|e| {
            PyValueError::new_err(format!(
                "{e}: {} is no rigid transform (`cartesian_matrix` gives its 4×4 matrix)",
                op.op
            ))
        })?;
        Ok(crate::rigid::RigidTransform::one(t))
    }

    /// The operator on Cartesian coordinates, ``(O R O⁻¹, O t)``, as a 4×4
    /// float64 matrix ``[[M, t], [0, 0, 0, 1]]`` (``M`` orthogonal; det −1
    /// for an improper operator). An operator that is not a symmetry of this
    /// cell is a ``ValueError``.
    fn cartesian_matrix<'py>(&self, py: Python<'py>, op: &SymOp) -> PyResult<Bound<'py, PyAny>> {
        let c = self.cell.cartesian_op(&op.op).map_err(value_error)?;
        let mut m = Vec::with_capacity(16);
        for (i, row) in c.matrix.m.iter().enumerate() {
            m.extend_from_slice(row);
            m.push(c.translation[i]);
        }
        m.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]);
        f64_array_of(py, m, &[4, 4])
    }

    fn __repr__(&self) -> String {
        let (a, b, c, al, be, ga) = self.parameters();
        format!("rot.UnitCell({a}, {b}, {c}, {al}, {be}, {ga})")
    }
}
