//! `rot.Slerp` and `rot.RotationSpline`: scipy's interpolators over
//! rotcore's `Slerp` and `RotationSpline`.

use crate::array::{f64_array, fill, try_map};
use crate::rotation::Rotation;
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rotcore::{InterpolationError, Quaternion};

/// The keyframes: 1-D finite times and a 1-D stack of as many rotations
/// (rot's or scipy's).
fn keyframes(
    times: &Bound<'_, PyAny>,
    rotations: &Bound<'_, PyAny>,
) -> PyResult<(Vec<f64>, Rotation)> {
    let t = f64_array(times)?;
    if t.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "`times` must be 1-dimensional, got {} dimensions",
            t.ndim()
        )));
    }
    let r = Rotation::coerce(rotations)?;
    if r.shape.len() != 1 {
        return Err(PyValueError::new_err(
            "`rotations` must be a 1-D stack of rotations (not a single one)",
        ));
    }
    Ok((t.as_slice()?.to_vec(), r))
}

fn interp_error(e: InterpolationError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Query times: their values and shape (`()` for a float).
fn queries(times: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let t = f64_array(times)?;
    Ok((t.as_slice()?.to_vec(), t.shape().to_vec()))
}

/// Spherical linear interpolation between keyframe rotations (scipy's
/// ``Slerp``): constant angular velocity along the shortest arc between
/// consecutive keyframes.
///
/// >>> s = Slerp([0, 1], Rotation.from_euler("z", [0, 90], degrees=True))
/// >>> s(0.5).as_euler("xyz", degrees=True)
/// array([ 0.,  0., 45.])
#[pyclass(module = "rot", name = "Slerp", frozen)]
pub struct Slerp {
    times: Vec<f64>,
    rotations: Rotation,
}

#[pymethods]
impl Slerp {
    /// ``times`` (1-D, strictly increasing) and as many ``rotations``.
    #[new]
    fn new(times: &Bound<'_, PyAny>, rotations: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (times, rotations) = keyframes(times, rotations)?;
        rotcore::Slerp::try_new(&times, &rotations.q).map_err(interp_error)?;
        Ok(Self { times, rotations })
    }

    /// The rotations at ``times`` (a float: a single rotation; an array:
    /// a stack of its shape). Times outside the keyframes are a ``ValueError``.
    fn __call__(&self, times: &Bound<'_, PyAny>) -> PyResult<Rotation> {
        let (t, shape) = queries(times)?;
        let s = rotcore::Slerp::try_new(&self.times, &self.rotations.q).map_err(interp_error)?;
        let q = try_map(&t, |&t| s.at(t)).map_err(|(_, e)| interp_error(e))?;
        Ok(Rotation::with_shape(q, shape))
    }

    /// The keyframe times.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.times;
        fill(py, &[t.len()], |i| [t[i]])
    }

    /// The keyframe rotations.
    #[getter]
    fn rotations(&self) -> Rotation {
        self.rotations.clone()
    }
}

/// A C² rotation spline through keyframes (scipy's ``RotationSpline``,
/// its end conditions and solve: rotcore's `try_new_scipy`): continuous
/// angular rate and acceleration, both in the body frame as scipy's.
///
/// >>> s = RotationSpline([0, 1, 2], Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1]]))
/// >>> s(1.0).as_rotvec().round(12)
/// array([0., 0., 1.])
#[pyclass(module = "rot", name = "RotationSpline", frozen)]
pub struct RotationSpline {
    spline: rotcore::RotationSpline<f64>,
    rotations: Rotation,
}

#[pymethods]
impl RotationSpline {
    /// ``times`` (1-D, strictly increasing) and as many ``rotations``.
    #[new]
    fn new(times: &Bound<'_, PyAny>, rotations: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (times, rotations) = keyframes(times, rotations)?;
        let spline =
            rotcore::RotationSpline::try_new_scipy(&times, &rotations.q).map_err(interp_error)?;
        Ok(Self { spline, rotations })
    }

    /// ``order=0``: the rotations at ``times``; ``1``: the angular rates
    /// (rad per unit time, ``(..., 3)``); ``2``: the angular accelerations.
    #[pyo3(signature = (times, order = 0))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        times: &Bound<'py, PyAny>,
        order: i64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (t, shape) = queries(times)?;
        let s = try_map(&t, |&t| self.spline.at(t)).map_err(|(_, e)| interp_error(e))?;
        let mut out = shape.clone();
        out.push(3);
        match order {
            0 => {
                let q: Vec<Quaternion<f64>> = s.iter().map(|x| x.rotation).collect();
                Ok(Bound::new(py, Rotation::with_shape(q, shape))?.into_any())
            }
            // scipy's rates are in the body frame (R⁻¹ times rotcore's).
            1 => fill(py, &out, |i| {
                s[i].rotation.inverse().rotate(s[i].angular_rate).to_array()
            }),
            2 => fill(py, &out, |i| {
                let x = &s[i];
                x.rotation
                    .inverse()
                    .rotate(x.angular_acceleration)
                    .to_array()
            }),
            _ => Err(PyValueError::new_err(format!(
                "`order` must be 0, 1 or 2, got {order}"
            ))),
        }
    }

    /// The keyframe times.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = self.spline.times();
        fill(py, &[t.len()], |i| [t[i]])
    }

    /// The keyframe rotations.
    #[getter]
    fn rotations(&self) -> Rotation {
        self.rotations.clone()
    }
}
