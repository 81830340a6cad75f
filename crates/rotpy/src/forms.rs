//! Module functions for what scipy lacks: Gibbs composition and goniometer
//! factorisation about designated axes (rotcore's closed forms).

use crate::array::{fill, rows, try_map};
use crate::rotation::{value_error, Rotation};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use rotcore::{AxisSolution, GibbsVector, Kappa, ThreeAxes, Vec3};

/// Composes rotation (Gibbs) vectors, ``r1`` first then ``r2``:
/// ``r = (r1 + r2 + r2 × r1) / (1 - r2·r1)``. Each is ``(3,)`` or ``(N, 3)``
/// (broadcast). A half-turn result has no Gibbs vector: ``ValueError``.
#[pyfunction]
pub fn compose_gibbs<'py>(
    py: Python<'py>,
    r1: &Bound<'py, PyAny>,
    r2: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (a, s1) = rows::<3>(r1, "r1")?;
    let (b, s2) = rows::<3>(r2, "r2")?;
    let n = match (a.len(), b.len()) {
        (x, y) if x == y => x,
        (1, y) => y,
        (x, 1) => x,
        (x, y) => {
            return Err(PyValueError::new_err(format!(
                "Cannot broadcast {x} Gibbs vectors to {y}."
            )))
        }
    };
    let idx: Vec<usize> = (0..n).collect();
    let g = try_map(&idx, |&i| {
        let p = GibbsVector::try_new(Vec3::from_array(a[i.min(a.len() - 1)]))?;
        let q = GibbsVector::try_new(Vec3::from_array(b[i.min(b.len() - 1)]))?;
        p.then(&q).finite().map(|g| g.vector().to_array())
    })
    .map_err(|e| value_error("Gibbs composition", e))?;
    let shape: Vec<usize> = if s1 && s2 { vec![3] } else { vec![n, 3] };
    fill(py, &shape, |i| g[i])
}

/// Every angle triple of ``rotation`` about three designated axes; see the
/// stub (`rot.goniometer.factorize`).
#[pyfunction]
#[pyo3(signature = (rotation, axes, degrees = false, *, return_lock = false))]
pub fn factorize<'py>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    axes: &Bound<'py, PyAny>,
    degrees: bool,
    return_lock: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let rotation = Rotation::coerce(rotation)?;
    let (ax, _) = rows::<3>(axes, "axes")?;
    if ax.len() != 3 {
        return Err(PyValueError::new_err(format!(
            "Expected `axes` to have shape (3, 3) (one axis a row, the first applied first), got ({}, 3).",
            ax.len()
        )));
    }
    let three = ThreeAxes::try_new(
        Vec3::from_array(ax[0]),
        Vec3::from_array(ax[1]),
        Vec3::from_array(ax[2]),
    )
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let k = if degrees { 1f64.to_degrees() } else { 1.0 };
    // (`Some` gives the solutions the default `try_map` needs.)
    let sols: Vec<AxisSolution<f64>> =
        try_map(&rotation.q, |q| three.solve(&q.to_rotation()).map(Some))
            .map_err(|e| value_error("No setting reaches the rotation", e))?
            .into_iter()
            .flatten()
            .collect();
    let one = |s: &AxisSolution<f64>| -> PyResult<Bound<'py, PyAny>> {
        let (t, n) = s.triples();
        let arr = fill(py, &[n, 3], |i| t[i].map(|a| a * k))?;
        if return_lock {
            let locked = matches!(s, AxisSolution::Family { .. });
            Ok(
                PyTuple::new(py, [arr, locked.into_pyobject(py)?.to_owned().into_any()])?
                    .into_any(),
            )
        } else {
            Ok(arr)
        }
    };
    if rotation.is_single() {
        one(&sols[0])
    } else {
        let list = PyList::empty(py);
        for s in &sols {
            list.append(one(s)?)?;
        }
        Ok(list.into_any())
    }
}

/// The axes ``(φ, κ, ω)`` (rows, in the order applied) of a kappa
/// goniometer with tilt ``alpha`` (rotcore's `Kappa`: ω about −Z, κ tilted
/// by α from the ω axis towards +Y, φ about −Z at κ = 0).
#[pyfunction]
#[pyo3(signature = (alpha, degrees = true))]
pub fn kappa_axes<'py>(py: Python<'py>, alpha: f64, degrees: bool) -> PyResult<Bound<'py, PyAny>> {
    let a = if degrees { alpha.to_radians() } else { alpha };
    let k = Kappa::try_new(a).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let axes = k.axes().axes();
    fill(py, &[3, 3], |i| axes[i].to_array())
}
