//! `rot.Rotation`: scipy's `Rotation` over rotcore's unit quaternions.
//!
//! A single rotation or a stack of N, held as rotcore [`Quaternion`]s
//! (scalar last, like scipy). Every conversion is rotcore's; this file only
//! moves arrays and applies scipy's shape rules, messages and conventions.

use crate::array::{self, fill, map, matrices, rows, shape_text, try_map};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PySlice, PyTuple};
use rotcore::{
    Axis, EulerAngleSpec, EulerAngles, EulerFrame, LockedCombination, Matrix3, Mrp, Quaternion,
    RotationError, RotationVector, Vec3,
};

/// A rotation, or a stack of rotations, in three dimensions — a stand-in for
/// ``scipy.spatial.transform.Rotation``.
///
/// Conventions (scipy's): **active** rotations (``apply`` turns the vectors,
/// axes fixed); quaternions **scalar last** ``(x, y, z, w)`` unless
/// ``scalar_first=True``; ``p * q`` is the rotation that applies ``q`` first,
/// then ``p``. Build one with a ``from_*`` constructor; never call
/// ``Rotation()`` directly.
#[pyclass(module = "rot", name = "Rotation", sequence)]
#[derive(Clone, Debug)]
pub struct Rotation {
    pub(crate) q: Vec<Quaternion<f64>>,
    pub(crate) single: bool,
}

/// A rotcore error as a Python `ValueError`, naming the offending row.
pub fn value_error(what: &str, (i, e): (usize, RotationError)) -> PyErr {
    PyValueError::new_err(format!("{what} at index {i}: {e}"))
}

/// Degrees → radians factor (or 1).
fn unit(degrees: bool) -> f64 {
    if degrees {
        1f64.to_radians()
    } else {
        1.0
    }
}

fn v3(a: [f64; 3]) -> Vec3<f64> {
    Vec3::new(a[0], a[1], a[2])
}

/// The length of a broadcast of two stacks, scipy's rule (1 stretches).
fn broadcast(n1: usize, n2: usize) -> Option<usize> {
    match (n1, n2) {
        _ if n1 == n2 => Some(n1),
        (1, n) | (n, 1) => Some(n),
        _ => None,
    }
}

/// Element `i` of a broadcast (a length-1 slice stretches).
fn pick<T>(s: &[T], i: usize) -> &T {
    if s.len() == 1 {
        &s[0]
    } else {
        &s[i]
    }
}

/// Parses scipy's Euler sequence: 1 to 3 letters of x/y/z, all lower case
/// (extrinsic) or all upper case (intrinsic), consecutive letters different.
/// Returns the axes in reading order and the frame.
fn parse_seq(seq: &str) -> PyResult<(Vec<Axis>, EulerFrame)> {
    let n = seq.chars().count();
    if n == 0 || n > 3 {
        return Err(PyValueError::new_err(format!(
            "Expected axis specification to be a non-empty string of upto 3 characters, got {seq}"
        )));
    }
    let frame = if seq.chars().all(|c| "xyz".contains(c)) {
        EulerFrame::Extrinsic
    } else if seq.chars().all(|c| "XYZ".contains(c)) {
        EulerFrame::Intrinsic
    } else {
        return Err(PyValueError::new_err(format!(
            "Expected axes from `seq` to be from ['x', 'y', 'z'] or ['X', 'Y', 'Z'], got {seq}"
        )));
    };
    let axes: Vec<Axis> = seq
        .chars()
        .map(|c| match c.to_ascii_lowercase() {
            'x' => Axis::X,
            'y' => Axis::Y,
            _ => Axis::Z,
        })
        .collect();
    if axes.windows(2).any(|w| w[0] == w[1]) {
        return Err(PyValueError::new_err(format!(
            "Expected consecutive axes to be different, got {seq}"
        )));
    }
    Ok((axes, frame))
}

/// A three-letter sequence as rotcore's spec (after [`parse_seq`]'s checks).
fn euler_spec(seq: &str) -> PyResult<EulerAngleSpec> {
    parse_seq(seq)?;
    if seq.chars().count() != 3 {
        return Err(PyValueError::new_err(format!("Expected 3 axes, got {seq}")));
    }
    seq.parse::<EulerAngleSpec>()
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

impl Rotation {
    pub(crate) fn new(q: Vec<Quaternion<f64>>, single: bool) -> Self {
        Self { q, single }
    }

    /// Result shape for per-rotation rows of `tail` dims.
    fn out_shape(&self, tail: &[usize]) -> Vec<usize> {
        let mut s = if self.single {
            Vec::new()
        } else {
            vec![self.q.len()]
        };
        s.extend_from_slice(tail);
        s
    }

    /// One row of `K` per rotation.
    fn per_rotation<'py, const K: usize>(
        &self,
        py: Python<'py>,
        tail: &[usize],
        f: impl Fn(&Quaternion<f64>) -> [f64; K] + Sync + Send,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = &self.q;
        fill(py, &self.out_shape(tail), |i| f(&q[i]))
    }

    /// A per-rotation scalar, as a float (single) or a 1-D array.
    fn per_rotation_scalar<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&Quaternion<f64>) -> f64 + Sync + Send,
    ) -> PyResult<Bound<'py, PyAny>> {
        let a = self.per_rotation(py, &[], |q| [f(q)])?;
        if self.single {
            a.call_method0("item")
        } else {
            Ok(a)
        }
    }

    fn from_quats(
        q: Vec<[f64; 4]>,
        single: bool,
        f: impl Fn(&[f64; 4]) -> Result<Quaternion<f64>, RotationError> + Sync + Send,
        what: &str,
    ) -> PyResult<Self> {
        let q = try_map(&q, f).map_err(|e| value_error(what, e))?;
        Ok(Self::new(q, single))
    }

    /// Self's quaternions broadcast against `n` others.
    fn broadcast_with(&self, other_len: usize, what: &str) -> PyResult<usize> {
        broadcast(self.q.len(), other_len).ok_or_else(|| {
            PyValueError::new_err(format!(
                "Cannot broadcast {} rotations to {other_len} {what}.",
                self.q.len()
            ))
        })
    }

    /// The rotation `i` of a broadcast.
    fn at(&self, i: usize) -> &Quaternion<f64> {
        pick(&self.q, i)
    }
}

#[pymethods]
impl Rotation {
    #[new]
    fn py_new() -> PyResult<Self> {
        Err(PyTypeError::new_err(
            "build a Rotation with a constructor: Rotation.from_quat, from_matrix, \
             from_rotvec, from_euler, identity, ...",
        ))
    }

    /// Initialise from quaternions.
    ///
    /// ``quat`` is ``(4,)`` or ``(N, 4)``, scalar last ``(x, y, z, w)``
    /// unless ``scalar_first=True``. Each quaternion is normalised to unit
    /// length (as scipy does); a zero-norm or non-finite one is a
    /// ``ValueError``. The sign is kept (``as_quat`` returns it).
    #[staticmethod]
    #[pyo3(signature = (quat, *, scalar_first = false))]
    fn from_quat(quat: &Bound<'_, PyAny>, scalar_first: bool) -> PyResult<Self> {
        let (q, single) = rows::<4>(quat, "quat").map_err(|_| {
            let shape = array::f64_array(quat)
                .map(|a| shape_text(a.shape()))
                .unwrap_or_default();
            PyValueError::new_err(format!(
                "Expected `quat` to have shape (4,) or (N, 4), got {shape}."
            ))
        })?;
        Self::from_quats(
            q,
            single,
            |a| {
                let [x, y, z, w] = if scalar_first {
                    [a[1], a[2], a[3], a[0]]
                } else {
                    *a
                };
                Quaternion::try_from_unnormalized(x, y, z, w)
            },
            "Found a zero-norm or non-finite quaternion in `quat`",
        )
    }

    /// Initialise from rotation matrices, ``(3, 3)`` or ``(N, 3, 3)``.
    ///
    /// As scipy: a matrix that is not orthogonal (``M Mᵀ ≠ I`` beyond 1e-12)
    /// is replaced by the nearest rotation in the Frobenius norm (scipy's
    /// ``U Vᵀ``; here Horn's quaternion eigenvector); a matrix with
    /// determinant ≤ 0 is a ``ValueError``. The stored quaternion is canonical (w ≥ 0).
    /// ``assume_valid`` is accepted for compatibility and changes nothing.
    #[staticmethod]
    #[pyo3(signature = (matrix, *, assume_valid = false))]
    fn from_matrix(matrix: &Bound<'_, PyAny>, assume_valid: bool) -> PyResult<Self> {
        let _ = assume_valid;
        let (m, single) = matrices(matrix, "matrix")?;
        let q = try_map(&m, |a| {
            let m =
                Matrix3::from_rows([[a[0], a[1], a[2]], [a[3], a[4], a[5]], [a[6], a[7], a[8]]]);
            if !m.is_finite() {
                return Err("is not finite".to_owned());
            }
            let d = m.determinant();
            if d.is_nan() || d <= 0.0 {
                return Err(format!(
                    "has a non-positive determinant {d} (left-handed or null coordinate frame)"
                ));
            }
            // scipy's test: M Mᵀ = I to 1e-12 off the diagonal, 1e-5 + 1e-12
            // on it; otherwise the nearest rotation (scipy: U Vᵀ of the SVD).
            let g = m.mul_mat(&m.transpose());
            let orthogonal = (0..3).all(|i| {
                (0..3).all(|j| {
                    let e = if i == j { 1.0 } else { 0.0 };
                    (g.m[i][j] - e).abs() <= 1e-12 + 1e-5 * e
                })
            });
            Ok(if orthogonal {
                Quaternion::from_orthonormal_matrix(&m)
            } else {
                rotcore::nearest_rotation_quaternion(&m)
            })
        })
        .map_err(|(i, e)| PyValueError::new_err(format!("Rotation matrix {i} {e}.")))?;
        Ok(Self::new(q, single))
    }

    /// Initialise from rotation vectors θ·axis, ``(3,)`` or ``(N, 3)``
    /// (radians, or degrees with ``degrees=True``).
    #[staticmethod]
    #[pyo3(signature = (rotvec, degrees = false))]
    fn from_rotvec(rotvec: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Self> {
        let (v, single) = rows::<3>(rotvec, "rotvec")?;
        let k = unit(degrees);
        Self::from_quats(
            v.iter()
                .map(|a| [a[0] * k, a[1] * k, a[2] * k, 0.0])
                .collect(),
            single,
            |a| Ok(RotationVector::try_new(Vec3::new(a[0], a[1], a[2]))?.to_quaternion()),
            "Invalid rotation vector",
        )
    }

    /// Initialise from modified Rodrigues parameters ``axis·tan(θ/4)``,
    /// ``(3,)`` or ``(N, 3)``.
    #[staticmethod]
    fn from_mrp(mrp: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, single) = rows::<3>(mrp, "mrp")?;
        let q = try_map(&v, |a| Ok(Mrp::try_new(v3(*a))?.to_quaternion()))
            .map_err(|e| value_error("Invalid MRP", e))?;
        Ok(Self::new(q, single))
    }

    /// Initialise from Euler angles.
    ///
    /// ``seq``: 1 to 3 axis letters. **Lower case** (``"xyz"``) = extrinsic
    /// (fixed axes, angles applied in the order listed); **upper case**
    /// (``"XYZ"``) = intrinsic (axes move with the body); no mixing;
    /// consecutive axes differ. ``"XYZ"`` with ``(a, b, c)`` equals ``"zyx"``
    /// with ``(c, b, a)``: ``R = Rx(a) Ry(b) Rz(c)``.
    ///
    /// ``angles``: ``(len(seq),)`` for one rotation or ``(N, len(seq))`` for
    /// a stack (a float for a one-letter ``seq``); radians unless
    /// ``degrees=True``. Rotations are **active** and right-handed; ``as_quat``
    /// of the result is scalar last. Example: ``Rotation.from_euler("zyz",
    /// [30, 45, 60], degrees=True)``.
    #[staticmethod]
    #[pyo3(signature = (seq, angles, degrees = false))]
    fn from_euler(seq: &str, angles: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Self> {
        let (axes, frame) = parse_seq(seq)?;
        let a = array::f64_array(angles)?;
        let n = axes.len();
        let shape = a.shape().to_vec();
        let single = match shape.as_slice() {
            [] if n == 1 => true,
            [k] if *k == n => true,
            [_, k] if *k == n => false,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "Expected `angles` to have shape ({n},) or (N, {n}) for seq {seq:?}, got {}.",
                    shape_text(&shape)
                )))
            }
        };
        let k = unit(degrees);
        let flat = a.as_slice()?;
        let rows: Vec<&[f64]> = flat.chunks_exact(n).collect();
        let q = try_map(&rows, |r| {
            if r.iter().any(|x| !x.is_finite()) {
                return Err(RotationError::NonFinite {
                    what: "Euler angles",
                });
            }
            // The primitive rotations in the order applied: listed order
            // for extrinsic, reversed for intrinsic.
            let mut q = Quaternion::IDENTITY;
            let mut step = |i: usize| q = axes[i].quaternion(r[i] * k) * q;
            match frame {
                EulerFrame::Extrinsic => (0..n).for_each(&mut step),
                EulerFrame::Intrinsic => (0..n).rev().for_each(&mut step),
            }
            Ok(q)
        })
        .map_err(|e| value_error("Invalid Euler angles", e))?;
        Ok(Self::new(q, single))
    }

    /// The identity rotation (``num=None``) or a stack of ``num`` of them.
    #[staticmethod]
    #[pyo3(signature = (num = None))]
    fn identity(num: Option<usize>) -> Self {
        Self::new(vec![Quaternion::IDENTITY; num.unwrap_or(1)], num.is_none())
    }

    /// Quaternions, ``(4,)`` or ``(N, 4)``, scalar last unless
    /// ``scalar_first=True``. ``canonical=True`` picks the sign with w ≥ 0
    /// (for w = 0, the first non-zero component positive).
    #[pyo3(signature = (canonical = false, *, scalar_first = false))]
    fn as_quat<'py>(
        &self,
        py: Python<'py>,
        canonical: bool,
        scalar_first: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.per_rotation(py, &[4], |q| {
            let q = if canonical { q.canonical() } else { *q };
            let [x, y, z, w] = q.to_array();
            if scalar_first {
                [w, x, y, z]
            } else {
                [x, y, z, w]
            }
        })
    }

    /// Rotation matrices, ``(3, 3)`` or ``(N, 3, 3)``.
    fn as_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_rotation(py, &[3, 3], |q| {
            let m = q.to_matrix().m;
            [
                m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
            ]
        })
    }

    /// Rotation vectors θ·axis with θ in [0, π], ``(3,)`` or ``(N, 3)``.
    #[pyo3(signature = (degrees = false))]
    fn as_rotvec<'py>(&self, py: Python<'py>, degrees: bool) -> PyResult<Bound<'py, PyAny>> {
        let k = 1.0 / unit(degrees);
        self.per_rotation(py, &[3], |q| {
            let v = RotationVector::from_quaternion(q).vector() * k;
            [v.x, v.y, v.z]
        })
    }

    /// Modified Rodrigues parameters (norm ≤ 1), ``(3,)`` or ``(N, 3)``.
    fn as_mrp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_rotation(py, &[3], |q| {
            let v = Mrp::from_quaternion(q).vector();
            [v.x, v.y, v.z]
        })
    }

    /// Euler angles for a three-letter ``seq`` (rules as ``from_euler``).
    ///
    /// Ranges (scipy's): first and third angles in [−π, π]; the second in
    /// [−π/2, π/2] for Tait–Bryan sequences (``"xyz"``), in [0, π] for proper
    /// Euler sequences (``"zyz"``). At gimbal lock (only at rounding level)
    /// the third angle is set to 0 and the first carries the determinate
    /// sum or difference; scipy's ``UserWarning`` is raised unless
    /// ``suppress_warnings=True`` — or, with ``return_lock=True``, nothing is
    /// raised and ``(angles, locked)`` is returned, ``locked`` a bool (single)
    /// or a bool array.
    #[pyo3(signature = (seq, degrees = false, *, suppress_warnings = false, return_lock = false))]
    fn as_euler<'py>(
        &self,
        py: Python<'py>,
        seq: &str,
        degrees: bool,
        suppress_warnings: bool,
        return_lock: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let spec = euler_spec(seq)?;
        let k = 1.0 / unit(degrees);
        let f = map(&self.q, |q| scipy_euler(spec, q));
        let angles = fill(py, &self.out_shape(&[3]), |i| f[i].0.map(|a| a * k))?;
        let locked: Vec<bool> = f.iter().map(|x| x.1).collect();
        if return_lock {
            let lock = if self.single {
                locked[0].into_pyobject(py)?.to_owned().into_any()
            } else {
                numpy::PyArray1::from_vec(py, locked).into_any()
            };
            return Ok(PyTuple::new(py, [angles, lock])?.into_any());
        }
        if !suppress_warnings && locked.iter().any(|x| *x) {
            let warn = py.import("warnings")?;
            warn.call_method1(
                "warn",
                (
                    "Gimbal lock detected. Setting third angle to zero since it is not \
                     possible to uniquely determine all angles.",
                    py.get_type::<pyo3::exceptions::PyUserWarning>(),
                    2,
                ),
            )?;
        }
        Ok(angles)
    }

    /// Applies the rotation(s) to ``vectors`` (``(3,)`` or ``(N, 3)``),
    /// broadcasting one rotation over many vectors or one vector over many
    /// rotations; ``inverse=True`` applies the inverse.
    #[pyo3(signature = (vectors, inverse = false))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        vectors: &Bound<'py, PyAny>,
        inverse: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let a = array::f64_array(vectors)?;
        let shape = a.shape().to_vec();
        let vsingle = match shape.as_slice() {
            [3] => true,
            [_, 3] => false,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "Expected input of shape (..., 3), got {}.",
                    shape_text(&shape)
                )))
            }
        };
        let v = array::to_rows::<3>(a.as_slice()?);
        let n = self.broadcast_with(v.len(), "vectors")?;
        // One matrix per rotation: cheaper than the quaternion sandwich
        // whenever a rotation meets more than one vector.
        let m = map(&self.q, |q| {
            let q = if inverse { q.inverse() } else { *q };
            q.to_matrix()
        });
        let single = self.single && vsingle;
        let shape: Vec<usize> = if single { vec![3] } else { vec![n, 3] };
        fill(py, &shape, |i| {
            let r = if m.len() == 1 { &m[0] } else { &m[i] };
            let p = if v.len() == 1 { v[0] } else { v[i] };
            r.mul_vec(v3(p)).to_array()
        })
    }

    /// The inverse rotation(s).
    fn inv(&self) -> Self {
        Self::new(map(&self.q, Quaternion::inverse), self.single)
    }

    /// ``p * q``: the rotation that applies ``q`` first, then ``p`` (scipy's
    /// order, the matrix product ``P Q``). Stacks broadcast (1 stretches).
    fn __mul__(&self, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let py = other.py();
        let Ok(o) = other.extract::<PyRef<'_, Rotation>>() else {
            return Ok(py.NotImplemented());
        };
        let n = broadcast(self.q.len(), o.q.len()).ok_or_else(|| {
            PyValueError::new_err(format!(
                "Cannot broadcast ({},) rotations in first to ({},) rotations in second object.",
                self.q.len(),
                o.q.len()
            ))
        })?;
        let (a, b) = (self.q.as_slice(), o.q.as_slice());
        let q = py.detach(|| {
            let idx: Vec<usize> = (0..n).collect();
            map(&idx, |&i| pick(a, i).after(pick(b, i)))
        });
        Ok(Self::new(q, self.single && o.single)
            .into_pyobject(py)?
            .into_any()
            .unbind())
    }

    /// ``r ** n``: the rotation through n times the angle about the same axis
    /// (``n`` a float; ``n = -1`` is ``inv``, ``0`` the identity).
    fn __pow__(&self, n: &Bound<'_, PyAny>, modulus: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !modulus.is_none() {
            return Err(PyNotImplementedError::new_err(
                "modular power is not supported",
            ));
        }
        let n: f64 = n
            .extract()
            .map_err(|_| PyTypeError::new_err("Array exponent must be a scalar"))?;
        let q = map(&self.q, |q| power(q, n));
        Ok(Self::new(q, self.single))
    }

    /// The rotation angle(s) in radians, in [0, π].
    fn magnitude<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_rotation_scalar(py, Quaternion::angle)
    }

    /// ``True`` where ``other`` is the same rotation within ``atol``
    /// (radians, or degrees with ``degrees=True``; default 1e-8 rad).
    #[pyo3(signature = (other, atol = None, degrees = false))]
    fn approx_equal<'py>(
        &self,
        py: Python<'py>,
        other: PyRef<'py, Rotation>,
        atol: Option<f64>,
        degrees: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let tol = atol.map_or(1e-8, |t| t * unit(degrees));
        let n = broadcast(self.q.len(), other.q.len()).ok_or_else(|| {
            PyValueError::new_err(format!(
                "Cannot broadcast ({},) rotations in first to ({},) rotations in second object.",
                self.q.len(),
                other.q.len()
            ))
        })?;
        let eq: Vec<bool> = (0..n)
            .map(|i| self.at(i).angle_to(other.at(i)) < tol)
            .collect();
        if self.single && other.single {
            Ok(eq[0].into_pyobject(py)?.to_owned().into_any())
        } else {
            Ok(numpy::PyArray1::from_vec(py, eq).into_any())
        }
    }

    /// Equality to rounding (quaternions within 4 ε of each other, up to
    /// sign), element-wise like numpy: a bool for two single rotations, else a bool array. Use
    /// ``approx_equal`` for a tolerance.
    fn __eq__<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>) -> PyResult<Py<PyAny>> {
        let Ok(o) = other.extract::<PyRef<'_, Rotation>>() else {
            return Ok(py.NotImplemented());
        };
        let Some(n) = broadcast(self.q.len(), o.q.len()) else {
            return Ok(false.into_pyobject(py)?.to_owned().into_any().unbind());
        };
        let eq: Vec<bool> = (0..n)
            .map(|i| {
                let (a, b) = (self.at(i).to_array(), o.at(i).to_array());
                let tol = 4.0 * f64::EPSILON;
                a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
                    || a.iter().zip(&b).all(|(x, y)| (x + y).abs() <= tol)
            })
            .collect();
        if self.single && o.single {
            Ok(eq[0].into_pyobject(py)?.to_owned().into_any().unbind())
        } else {
            Ok(numpy::PyArray1::from_vec(py, eq).into_any().unbind())
        }
    }

    fn __ne__<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>) -> PyResult<Py<PyAny>> {
        let eq = self.__eq__(py, other)?;
        let eq = eq.bind(py);
        if eq.is(py.NotImplemented()) {
            return Ok(eq.clone().unbind());
        }
        let np = py.import("numpy")?;
        Ok(np.call_method1("logical_not", (eq,))?.unbind())
    }

    /// ``True`` for a single rotation, ``False`` for a stack (even of one).
    #[getter]
    fn single(&self) -> bool {
        self.single
    }

    /// ``()`` for a single rotation, ``(N,)`` for a stack.
    #[getter]
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if self.single {
            Ok(PyTuple::empty(py))
        } else {
            PyTuple::new(py, [self.q.len()])
        }
    }

    fn __len__(&self) -> PyResult<usize> {
        if self.single {
            return Err(PyTypeError::new_err("Single rotation has no len()."));
        }
        Ok(self.q.len())
    }

    /// An int gives a single rotation; a slice, an integer array or a
    /// boolean mask gives a stack.
    fn __getitem__(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        if self.single {
            return Err(PyTypeError::new_err(
                "Single rotation is not subscriptable.",
            ));
        }
        let (idx, single) = self.indices(py, index)?;
        Ok(Self::new(idx.iter().map(|&i| self.q[i]).collect(), single))
    }

    /// Replaces the rotations at ``index`` with ``value`` (broadcast).
    fn __setitem__(
        &mut self,
        py: Python<'_>,
        index: &Bound<'_, PyAny>,
        value: PyRef<'_, Rotation>,
    ) -> PyResult<()> {
        if self.single {
            return Err(PyTypeError::new_err(
                "Single rotation is not subscriptable.",
            ));
        }
        let (idx, _) = self.indices(py, index)?;
        if value.q.len() != 1 && value.q.len() != idx.len() {
            return Err(PyValueError::new_err(format!(
                "Cannot set {} rotations from {}.",
                idx.len(),
                value.q.len()
            )));
        }
        for (k, &i) in idx.iter().enumerate() {
            self.q[i] = *value.at(k);
        }
        Ok(())
    }

    /// Joins rotations (single or stacks) into one stack.
    #[staticmethod]
    fn concatenate(rotations: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(r) = rotations.extract::<PyRef<'_, Rotation>>() {
            return Ok(Self::new(r.q.clone(), false));
        }
        let mut q = Vec::new();
        for r in rotations.try_iter()? {
            let r = r?;
            let r = r
                .extract::<PyRef<'_, Rotation>>()
                .map_err(|_| PyTypeError::new_err("input must contain Rotation objects only"))?;
            q.extend_from_slice(&r.q);
        }
        Ok(Self::new(q, false))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let m = self.as_matrix(py)?;
        let np = py.import("numpy")?;
        let text: String = np.call_method1("array_repr", (m,))?.extract()?;
        let head = "Rotation.from_matrix(";
        let pad = " ".repeat(head.len());
        Ok(format!(
            "{head}{})",
            text.replace('\n', &format!("\n{pad}"))
        ))
    }

    /// Pickles as the raw quaternions and the single flag.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py.import("rot._rot")?.getattr("_rotation_from_state")?;
        let q = self.as_quat(py, false, false)?;
        PyTuple::new(
            py,
            [
                f,
                PyTuple::new(
                    py,
                    [q, self.single.into_pyobject(py)?.to_owned().into_any()],
                )?
                .into_any(),
            ],
        )
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    #[pyo3(signature = (memo = None))]
    fn __deepcopy__(&self, memo: Option<&Bound<'_, PyAny>>) -> Self {
        let _ = memo;
        self.clone()
    }
}

impl Rotation {
    /// Indices selected by an int, a slice, an int array or a bool mask.
    fn indices(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, bool)> {
        let n = self.q.len();
        if let Ok(i) = index.extract::<isize>() {
            let j = if i < 0 { i + n as isize } else { i };
            if j < 0 || j >= n as isize {
                return Err(PyIndexError::new_err(format!(
                    "index {i} is out of bounds for axis 0 with size {n}"
                )));
            }
            return Ok((vec![j as usize], true));
        }
        if let Ok(s) = index.cast::<PySlice>() {
            let ind = s.indices(n as isize)?;
            let idx = (0..ind.slicelength)
                .map(|k| (ind.start + k as isize * ind.step) as usize)
                .collect();
            return Ok((idx, false));
        }
        // An array index: numpy decides (ints, negatives, bool masks).
        let np = py.import("numpy")?;
        let all = np.call_method1("arange", (n,))?;
        let sel = all.get_item(index)?;
        let sel: PyReadonlyArrayDyn<'_, i64> = np
            .call_method1("ascontiguousarray", (sel, "int64"))?
            .extract()?;
        let single = sel.ndim() == 0;
        Ok((
            sel.as_slice()?.iter().map(|&i| i as usize).collect(),
            single,
        ))
    }
}

/// `q ** n` through the rotation vector (n θ about the same axis).
pub fn power(q: &Quaternion<f64>, n: f64) -> Quaternion<f64> {
    let v = RotationVector::from_quaternion(q).vector() * n;
    RotationVector::try_new(v).map_or(Quaternion::IDENTITY, |r| r.to_quaternion())
}

/// rotcore's factorisation with scipy's lock convention: at lock the third
/// listed angle is 0 and the first carries the determinate combination.
pub fn scipy_euler(spec: EulerAngleSpec, q: &Quaternion<f64>) -> ([f64; 3], bool) {
    let f = EulerAngles::factorize_quaternion(spec, q);
    let mut a = f.angles.angles;
    if let Some(lock) = f.gimbal_lock {
        // rotcore zeroes the angle applied first; scipy always the third.
        a[0] = match lock.combination {
            LockedCombination::Sum => lock.value,
            LockedCombination::Difference => -lock.value,
        };
        a[2] = 0.0;
    }
    (a, f.gimbal_lock.is_some())
}

/// Rebuilds a pickled rotation.
#[pyfunction]
pub fn _rotation_from_state(quat: &Bound<'_, PyAny>, single: bool) -> PyResult<Rotation> {
    let (q, _) = rows::<4>(quat, "quat")?;
    let q = try_map(&q, |a| {
        Quaternion::try_from_unnormalized(a[0], a[1], a[2], a[3])
    })
    .map_err(|e| value_error("Corrupt pickled rotation", e))?;
    Ok(Rotation::new(q, single))
}

use pyo3::exceptions::PyNotImplementedError;
