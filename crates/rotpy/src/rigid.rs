//! `rot.RigidTransform`: scipy's `RigidTransform` (rotation then
//! translation, `x ↦ R x + t`) over rotcore's `RigidTransform`, N-d stacks
//! as `Rotation`.

use crate::array::{f64_array, fill, map, try_map};
use crate::rotation::Rotation;
use crate::shape::{broadcast, indices, stack};
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};
use rotcore::{Quaternion, RigidTransform as Rigid, Vec3};

/// A rigid transform, or an N-d stack of them — a stand-in for
/// ``scipy.spatial.transform.RigidTransform``: ``apply`` maps ``x`` to
/// ``R x + t`` (rotation first, then translation); ``a * b`` applies ``b``
/// first.
///
/// >>> tf = RigidTransform.from_components([1, 2, 3], Rotation.from_euler("z", 90, degrees=True))
/// >>> tf.apply([1, 0, 0]).round(12)
/// array([1., 3., 3.])
#[pyclass(module = "rot", name = "RigidTransform")]
#[derive(Clone)]
pub struct RigidTransform {
    t: Vec<Rigid<f64>>,
    shape: Vec<usize>,
}

/// `(x, y, z, w)` ⊗ `(x, y, z, w)` (Hamilton product, scalar last).
fn hamilton(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let (av, bv) = (Vec3::new(a[0], a[1], a[2]), Vec3::new(b[0], b[1], b[2]));
    let v = bv * a[3] + av * b[3] + av.cross(bv);
    [v.x, v.y, v.z, a[3] * b[3] - av.dot(bv)]
}

impl RigidTransform {
    /// A single transform.
    pub(crate) fn one(t: Rigid<f64>) -> Self {
        Self::with_shape(vec![t], Vec::new())
    }

    fn with_shape(t: Vec<Rigid<f64>>, shape: Vec<usize>) -> Self {
        Self { t, shape }
    }

    /// [`Self::with_shape`] of transforms built from the caller's numbers:
    /// a NaN or an infinite translation is a `ValueError` naming it, as a
    /// rotation's is (never a transform that moves points to NaN).
    fn checked(t: Vec<Rigid<f64>>, shape: Vec<usize>) -> PyResult<Self> {
        if let Some(k) = t.iter().position(|x| !x.translation.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "translation {k} is not finite: {:?}",
                t[k].translation.to_array()
            )));
        }
        Ok(Self::with_shape(t, shape))
    }

    /// ``self * other`` (``other`` first, then ``self``, broadcast), or
    /// ``other * self`` when `other_left`, or ``NotImplemented`` for an
    /// operand that is no transform: the one product behind `*`.
    fn composed(&self, other: &Bound<'_, PyAny>, other_left: bool) -> PyResult<Py<PyAny>> {
        let py = other.py();
        let Ok(o) = Self::coerce(other) else {
            return Ok(py.NotImplemented());
        };
        let (a, b) = if other_left { (&o, self) } else { (self, &o) };
        // The indices and a transform an element.
        let (shape, pa, pb) = broadcast(&a.shape, &b.shape, "transforms", 8 + 56)?;
        let idx: Vec<usize> = (0..shape.iter().product()).collect();
        let t = map(&idx, |&i| a.t[pa.at(i)].after(&b.t[pb.at(i)]));
        Ok(Self::with_shape(t, shape)
            .into_pyobject(py)?
            .into_any()
            .unbind())
    }

    /// A rot or scipy `RigidTransform` (anything with `as_matrix` and
    /// `single`, read through its 4×4 matrices).
    fn coerce(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(r) = obj.extract::<PyRef<'_, Self>>() {
            return Ok(r.clone());
        }
        if obj.hasattr("as_matrix")? && obj.hasattr("single")? && obj.hasattr("translation")? {
            return Self::from_matrix_impl(&obj.call_method0("as_matrix")?);
        }
        Err(PyTypeError::new_err(format!(
            "expected a RigidTransform, got {}",
            obj.get_type().name()?
        )))
    }

    fn from_matrix_impl(matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        let a = f64_array(matrix)?;
        let shape = a.shape().to_vec();
        let n = shape.len();
        if n < 2 || shape[n - 2..] != [4, 4] {
            return Err(PyValueError::new_err(format!(
                "Expected `matrix` to have shape (..., 4, 4), got {}.",
                crate::array::shape_text(&shape)
            )));
        }
        let rows: Vec<[f64; 16]> = crate::array::to_rows(a.as_slice()?);
        if rows.iter().any(|m| m[12..] != [0.0, 0.0, 0.0, 1.0]) {
            return Err(PyValueError::new_err(
                "Expected the last row of each matrix to be [0, 0, 0, 1].",
            ));
        }
        // The rotation block through Rotation.from_matrix (its checks and
        // nearest-rotation rule).
        let py = matrix.py();
        let blocks: Vec<[f64; 9]> = rows
            .iter()
            .map(|m| [m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]])
            .collect();
        let mut bshape = shape[..n - 2].to_vec();
        bshape.extend([3, 3]);
        let b = fill(py, &bshape, |i| blocks[i])?;
        let r = Rotation::from_matrix(&b, false)?;
        let t = rows
            .iter()
            .zip(&r.q)
            .map(|(m, q)| Rigid::new(*q, Vec3::new(m[3], m[7], m[11])))
            .collect();
        Self::checked(t, shape[..n - 2].to_vec())
    }

    fn translations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut s = self.shape.clone();
        s.push(3);
        fill(py, &s, |i| self.t[i].translation.to_array())
    }

    fn rotation_part(&self) -> Rotation {
        Rotation::with_shape(
            self.t.iter().map(|x| x.rotation).collect(),
            self.shape.clone(),
        )
    }
}

#[pymethods]
impl RigidTransform {
    /// From homogeneous ``(..., 4, 4)`` matrices (last row ``[0, 0, 0, 1]``;
    /// the rotation block as ``Rotation.from_matrix``).
    #[staticmethod]
    fn from_matrix(matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_matrix_impl(matrix)
    }

    /// A pure rotation (rot's or scipy's ``Rotation``).
    #[staticmethod]
    fn from_rotation(rotation: &Bound<'_, PyAny>) -> PyResult<Self> {
        let r = Rotation::coerce(rotation)?;
        Ok(Self::with_shape(
            map(&r.q, |q| Rigid::from_rotation(*q)),
            r.shape,
        ))
    }

    /// A pure translation, ``(..., 3)``.
    #[staticmethod]
    fn from_translation(translation: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, shape) = stack::<3>(translation, "translation")?;
        let v = &*v;
        Self::checked(
            map(v, |t| {
                Rigid::new(Quaternion::IDENTITY, Vec3::from_array(*t))
            }),
            shape,
        )
    }

    /// ``x ↦ R x + t`` from ``translation`` ``(..., 3)`` and ``rotation``
    /// (broadcast).
    #[staticmethod]
    fn from_components(
        translation: &Bound<'_, PyAny>,
        rotation: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (v, vs) = stack::<3>(translation, "translation")?;
        let v = &*v;
        let r = Rotation::coerce(rotation)?;
        let (shape, pv, pr) = broadcast(&vs, &r.shape, "translations", 8 + 56)?;
        let idx: Vec<usize> = (0..shape.iter().product()).collect();
        let t = map(&idx, |&i| {
            Rigid::new(r.q[pr.at(i)], Vec3::from_array(v[pv.at(i)]))
        });
        Self::checked(t, shape)
    }

    /// From exponential coordinates ``(..., 6)``: the rotation vector, then
    /// the translational part of the twist (scipy's order).
    #[staticmethod]
    fn from_exp_coords(exp_coords: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, shape) = stack::<6>(exp_coords, "exp_coords")?;
        let v = &*v;
        if v.iter().flatten().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err("`exp_coords` must be finite"));
        }
        let t = map(v, |e| {
            Rigid::exp(Vec3::new(e[0], e[1], e[2]), Vec3::new(e[3], e[4], e[5]))
        });
        Ok(Self::with_shape(t, shape))
    }

    /// From unit dual quaternions ``(..., 8)``: real part (the rotation)
    /// then dual part, each scalar last unless ``scalar_first``.
    #[staticmethod]
    #[pyo3(signature = (dual_quat, *, scalar_first = false))]
    fn from_dual_quat(dual_quat: &Bound<'_, PyAny>, scalar_first: bool) -> PyResult<Self> {
        let (v, shape) = stack::<8>(dual_quat, "dual_quat")?;
        let v = &*v;
        let last = |a: &[f64]| {
            if scalar_first {
                [a[1], a[2], a[3], a[0]]
            } else {
                [a[0], a[1], a[2], a[3]]
            }
        };
        let t = try_map(v, |d| {
            let (r, e) = (last(&d[..4]), last(&d[4..]));
            let q = Quaternion::try_from_unnormalized(r[0], r[1], r[2], r[3])?;
            let n = r.iter().map(|x| x * x).sum::<f64>().sqrt();
            // t = 2 ε r* (the dual part scaled with the real one).
            let c = [-r[0] / n, -r[1] / n, -r[2] / n, r[3] / n];
            let t = hamilton(e.map(|x| 2.0 * x / n), c);
            Ok(Rigid::new(q, Vec3::new(t[0], t[1], t[2])))
        })
        .map_err(|e: (usize, rotcore::RotationError)| {
            crate::rotation::value_error("Invalid dual quaternion", e)
        })?;
        Ok(Self::with_shape(t, shape))
    }

    /// The identity (``num=None``), or a stack of ``num`` or ``shape``.
    #[staticmethod]
    #[pyo3(signature = (num = None, *, shape = None))]
    fn identity(num: Option<i64>, shape: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let r = Rotation::identity(num, shape)?;
        Ok(Self::with_shape(vec![Rigid::IDENTITY; r.q.len()], r.shape))
    }

    /// Joins transforms along the first axis (singles count as one).
    #[staticmethod]
    fn concatenate(transforms: &Bound<'_, PyAny>) -> PyResult<Self> {
        if transforms.is_instance_of::<Self>() {
            return Self::coerce(transforms);
        }
        let parts = transforms.try_iter()?.map(|x| {
            let x = Self::coerce(&x?)?;
            Ok((x.t, x.shape))
        });
        let (t, shape) = crate::shape::concat(parts, "transforms")?;
        Ok(Self::with_shape(t, shape))
    }

    /// Homogeneous matrices ``(..., 4, 4)``.
    fn as_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut s = self.shape.clone();
        s.extend([4, 4]);
        fill(py, &s, |i| {
            let m = self.t[i].to_matrix4().m;
            let mut o = [0.0; 16];
            for (o, v) in o.iter_mut().zip(m.iter().flatten()) {
                *o = *v;
            }
            o
        })
    }

    /// ``(translation, rotation)``.
    fn as_components<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let r = Bound::new(py, self.rotation_part())?.into_any();
        PyTuple::new(py, [self.translations(py)?, r])
    }

    /// Exponential coordinates ``(..., 6)`` (rotation vector first).
    fn as_exp_coords<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut s = self.shape.clone();
        s.push(6);
        let l = map(&self.t, Rigid::log);
        fill(py, &s, |i| {
            let (w, v) = l[i];
            [w.x, w.y, w.z, v.x, v.y, v.z]
        })
    }

    /// Unit dual quaternions ``(..., 8)``, real part first.
    #[pyo3(signature = (*, scalar_first = false))]
    fn as_dual_quat<'py>(
        &self,
        py: Python<'py>,
        scalar_first: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut s = self.shape.clone();
        s.push(8);
        fill(py, &s, |i| {
            // scipy's sign (its matrix-to-quaternion rule): the largest
            // component positive.
            let mut r = self.t[i].rotation.to_array();
            let big = r
                .iter()
                .fold(0.0f64, |m, x| if x.abs() > m.abs() { *x } else { m });
            if big < 0.0 {
                r = r.map(|x| -x);
            }
            let t = self.t[i].translation;
            let d = hamilton([t.x / 2.0, t.y / 2.0, t.z / 2.0, 0.0], r);
            let f = |a: [f64; 4]| {
                if scalar_first {
                    [a[3], a[0], a[1], a[2]]
                } else {
                    a
                }
            };
            let (a, b) = (f(r), f(d));
            [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
        })
    }

    /// ``R x + t`` for vectors ``(..., 3)`` (broadcast); ``inverse`` applies
    /// the inverse transform.
    #[pyo3(signature = (vector, inverse = false))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        vector: &Bound<'py, PyAny>,
        inverse: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (v, vs) = stack::<3>(vector, "vector")?;
        let v = &*v;
        // A vector out an element.
        let (shape, pt, pv) = broadcast(&self.shape, &vs, "transforms", 24)?;
        let t = if inverse {
            map(&self.t, Rigid::inverse)
        } else {
            self.t.clone()
        };
        let m = map(&t, |x| (x.rotation.to_matrix(), x.translation));
        let mut out = shape;
        out.push(3);
        fill(py, &out, |i| {
            let (r, t) = &m[pt.at(i)];
            (r.mul_vec(Vec3::from_array(v[pv.at(i)])) + *t).to_array()
        })
    }

    /// The inverse transform(s): ``x ↦ Rᵀ (x − t)``.
    fn inv(&self) -> Self {
        Self::with_shape(map(&self.t, Rigid::inverse), self.shape.clone())
    }

    /// ``a * b``: ``b`` first, then ``a`` (broadcast).
    fn __mul__(&self, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.composed(other, false)
    }

    /// ``other * self`` with a scipy RigidTransform on the left (scipy's
    /// ``__mul__`` declines rot's): ``self`` first, then ``other``.
    fn __rmul__(&self, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.composed(other, true)
    }

    /// ``tf ** n``: ``n`` times along the screw motion (``-1`` the inverse).
    fn __pow__(&self, n: f64, modulus: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !modulus.is_none() {
            return Err(PyValueError::new_err("modular power is not supported"));
        }
        if !n.is_finite() {
            return Err(PyValueError::new_err(format!(
                "the exponent {n} is not finite"
            )));
        }
        Ok(Self::with_shape(
            map(&self.t, |x| x.powf(n)),
            self.shape.clone(),
        ))
    }

    /// The rotation part.
    #[getter]
    fn rotation(&self) -> Rotation {
        self.rotation_part()
    }

    /// The translation part ``(..., 3)``.
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.translations(py)
    }

    /// ``True`` for a single transform.
    #[getter]
    fn single(&self) -> bool {
        self.shape.is_empty()
    }

    /// ``()`` for a single transform, else the stack's shape.
    #[getter]
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.shape)
    }

    /// Always ``True`` (scipy's).
    fn __bool__(&self) -> bool {
        true
    }

    fn __len__(&self) -> PyResult<usize> {
        self.shape
            .first()
            .copied()
            .ok_or_else(|| PyTypeError::new_err("Single transform has no len."))
    }

    /// numpy's indexing on the stack.
    fn __getitem__(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        if self.shape.is_empty() {
            return Err(PyTypeError::new_err(
                "Single transform is not subscriptable.",
            ));
        }
        let (idx, shape) = indices(py, &self.shape, index)?;
        Ok(Self::with_shape(
            idx.iter().map(|&i| self.t[i]).collect(),
            shape,
        ))
    }

    /// Replaces the transforms at ``index`` with ``value`` (broadcast).
    fn __setitem__(
        slf: &Bound<'_, Self>,
        index: &Bound<'_, PyAny>,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let value = Self::coerce(value)?;
        let (idx, shape) = {
            let me = slf.borrow();
            if me.shape.is_empty() {
                return Err(PyTypeError::new_err(
                    "Single transform is not subscriptable.",
                ));
            }
            indices(slf.py(), &me.shape, index)?
        };
        let mut me = slf.borrow_mut();
        crate::shape::assign(&mut me.t, &idx, &shape, &value.t, &value.shape)
    }

    /// The transforms along the first axis.
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if self.shape.is_empty() {
            return Err(PyTypeError::new_err("Single transform is not iterable."));
        }
        let items = crate::shape::first_axis(&self.t, &self.shape)
            .into_iter()
            .map(|(t, s)| Bound::new(py, Self::with_shape(t, s)))
            .collect::<PyResult<Vec<_>>>()?;
        pyo3::types::PyList::new(py, items)?
            .try_iter()
            .map(Bound::into_any)
    }

    /// The mean transform: the chordal mean of the rotations and the
    /// (weighted) mean of the translations, over ``axis`` (None: all).
    #[pyo3(signature = (weights = None, axis = None))]
    fn mean(
        &self,
        py: Python<'_>,
        weights: Option<&Bound<'_, PyAny>>,
        axis: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let r = Bound::new(py, self.rotation_part())?;
        let rm = Rotation::coerce(&r.call_method1("mean", (weights, axis))?)?;
        let np = py.import("numpy")?;
        let t = self.translations(py)?;
        let mut ax: Vec<i64> = match axis.filter(|a| !a.is_none()) {
            None => (0..self.shape.len() as i64).collect(),
            Some(a) => a
                .extract::<i64>()
                .map(|a| vec![a])
                .or_else(|_| a.extract())?,
        };
        for a in &mut ax {
            if *a < 0 {
                *a += self.shape.len() as i64;
            }
        }
        let kw = pyo3::types::PyDict::new(py);
        kw.set_item("axis", PyTuple::new(py, &ax)?)?;
        if let Some(w) = weights.filter(|w| !w.is_none()) {
            let w = np.call_method1("asarray", (w, "float64"))?.call_method1(
                "__getitem__",
                ((pyo3::types::PyEllipsis::get(py), py.None()),),
            )?;
            kw.set_item(
                "weights",
                np.call_method1("broadcast_to", (w, t.getattr("shape")?))?,
            )?;
        }
        let tm = np.call_method("average", (t,), Some(&kw))?;
        let (tv, _) = stack::<3>(&tm, "translation")?;
        let tv = &*tv;
        let out =
            rm.q.iter()
                .zip(tv)
                .map(|(q, v)| Rigid::new(*q, Vec3::from_array(*v)))
                .collect();
        Ok(Self::with_shape(out, rm.shape))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let m = self.as_matrix(py)?;
        let text: String = py
            .import("numpy")?
            .call_method1("array_repr", (m,))?
            .extract()?;
        let head = "RigidTransform.from_matrix(";
        Ok(format!(
            "{head}{})",
            text.replace('\n', &format!("\n{}", " ".repeat(head.len())))
        ))
    }

    /// Pickles as the ``(..., 4, 4)`` matrices... exactly: as the rotation
    /// quaternions and translations.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let cls: Bound<'py, PyType> = slf.get_type();
        let r = Bound::new(py, me.rotation_part())?.into_any();
        let f = cls.getattr("from_components")?;
        PyTuple::new(
            py,
            [f, PyTuple::new(py, [me.translations(py)?, r])?.into_any()],
        )
    }
}
