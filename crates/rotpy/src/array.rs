//! numpy arrays in and out: shape checks with scipy's messages, rows as fixed
//! arrays, and output arrays filled in place on all cores with the GIL
//! released.

use numpy::ndarray::IxDyn;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

/// Below this many rows a loop on one core beats spreading the work.
const PAR_MIN: usize = 1 << 13;

/// `obj` as a C-contiguous float64 array (a copy only when it is not one).
pub fn f64_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    // C-contiguous and aligned (buffers unpickled by Dask may not be);
    // `require` keeps scalars 0-d, unlike `ascontiguousarray`.
    let a = np.getattr("require")?.call1((obj, "float64", "CA"))?;
    a.extract()
}

/// The rows of a `(K,)` (single) or `(N, K)` (stack) input, with scipy's
/// shape message naming the argument.
pub fn rows<const K: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<[f64; K]>, bool)> {
    let a = f64_array(obj)?;
    let shape = a.shape().to_vec();
    let single = match shape.as_slice() {
        [k] if *k == K => true,
        [_, k] if *k == K => false,
        _ => {
            return Err(PyValueError::new_err(format!(
                "Expected `{name}` to have shape ({K},) or (N, {K}), got {}",
                shape_text(&shape)
            )))
        }
    };
    Ok((to_rows(a.as_slice()?), single))
}

/// Copies a flat slice into rows of `K`.
pub fn to_rows<const K: usize>(s: &[f64]) -> Vec<[f64; K]> {
    let (r, _) = s.as_chunks::<K>();
    r.to_vec()
}

/// numpy's text for a shape: `(3,)`, `(2, 4)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A new float64 array of `shape` whose rows of `K` are `f(i)`, filled on
/// all cores with the GIL released.
pub fn fill<'py, const K: usize>(
    py: Python<'py>,
    shape: &[usize],
    f: impl Fn(usize) -> [f64; K] + Sync + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let out = PyArrayDyn::<f64>::zeros(py, IxDyn(shape), false);
    {
        let mut rw = out.readwrite();
        let s = rw.as_slice_mut()?;
        let (rows, _) = s.as_chunks_mut::<K>();
        crate::fork::detach(py, || {
            if rows.len() >= PAR_MIN {
                rows.par_iter_mut().enumerate().for_each(|(i, r)| *r = f(i));
            } else {
                rows.iter_mut().enumerate().for_each(|(i, r)| *r = f(i));
            }
        });
    }
    Ok(out.into_any())
}

/// `f` over `input` on all cores (one core for short inputs).
pub fn map<I: Sync, O: Send>(input: &[I], f: impl Fn(&I) -> O + Sync + Send) -> Vec<O> {
    if input.len() >= PAR_MIN {
        crate::fork::install(|| input.par_iter().map(f).collect())
    } else {
        input.iter().map(f).collect()
    }
}

/// A fallible `f` over `input`; the first failure is reported with its index.
pub fn try_map<I: Sync, O: Send, E: Send>(
    input: &[I],
    f: impl Fn(&I) -> Result<O, E> + Sync + Send,
) -> Result<Vec<O>, (usize, E)> {
    let at = |base: usize, c: &[I]| -> Result<Vec<O>, (usize, E)> {
        c.iter()
            .enumerate()
            .map(|(j, x)| f(x).map_err(|e| (base + j, e)))
            .collect()
    };
    if input.len() < PAR_MIN {
        return at(0, input);
    }
    // Blocks of rows in parallel, each straight into its own vector (no
    // per-row `Result` kept), then joined in order.
    let blocks: Vec<Result<Vec<O>, (usize, E)>> = crate::fork::install(|| {
        input
            .par_chunks(PAR_MIN)
            .enumerate()
            .map(|(k, c)| at(k * PAR_MIN, c))
            .collect()
    });
    let mut out = Vec::with_capacity(input.len());
    for b in blocks {
        out.extend(b?);
    }
    Ok(out)
}

/// numpy's borrow checker refusing an array (in use elsewhere, or read-only)
/// as a `ValueError`.
pub fn borrow_error(e: numpy::BorrowError) -> PyErr {
    PyValueError::new_err(format!("cannot use the array: {e}"))
}

/// Checks that `out` can receive the result computed from `input`: it must
/// be writeable, and share no memory with `input` unless it is the very
/// same memory (in place; the caller then copies the input first).
/// Returns whether it is in place.
pub fn check_out(out: &Bound<'_, PyAny>, input: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !out
        .getattr("flags")?
        .getattr("writeable")?
        .extract::<bool>()?
    {
        return Err(PyValueError::new_err("`out` is read-only"));
    }
    if out.is(input) {
        return Ok(true);
    }
    let np = out.py().import("numpy")?;
    if !np
        .call_method1("may_share_memory", (out, input))?
        .extract::<bool>()?
    {
        return Ok(false);
    }
    let layout = |a: &Bound<'_, PyAny>| -> PyResult<(usize, Vec<isize>, Vec<usize>)> {
        let data: usize = a
            .getattr("__array_interface__")?
            .get_item("data")?
            .get_item(0)?
            .extract()?;
        Ok((
            data,
            a.getattr("strides")?.extract()?,
            a.getattr("shape")?.extract()?,
        ))
    };
    if layout(out)? == layout(input)? {
        return Ok(true);
    }
    Err(PyValueError::new_err(
        "`out` overlaps the input without being the same memory: give the input itself \
         (in place) or a separate array",
    ))
}
