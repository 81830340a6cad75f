//! numpy arrays in and out: shape checks with scipy's messages, rows as fixed
//! arrays, and output arrays filled in place on all cores with the GIL
//! released.

use numpy::ndarray::IxDyn;
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;
use std::sync::{Mutex, PoisonError};

/// Below this many rows a loop on one core beats spreading the work.
const PAR_MIN: usize = 1 << 13;

/// `obj` as a C-contiguous float64 array (a copy only when it is not one).
pub fn f64_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    require_real(obj, "float64")?.extract()
}

/// `obj` as a C-contiguous, aligned array of `dtype` (buffers unpickled by
/// Dask may not be; `numpy.require` keeps scalars 0-d, unlike
/// `ascontiguousarray`): the one conversion of the package's numeric
/// input. Complex values are a `ValueError`, as in scipy (numpy's cast
/// would drop their imaginary parts with only a warning).
pub fn require_real<'py>(
    obj: &Bound<'py, PyAny>,
    dtype: impl IntoPyObject<'py>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    // An array is read as it is (no Python call to inspect it).
    let a = match obj.cast::<numpy::PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => np
            .getattr("asarray")?
            .call1((obj,))?
            .cast_into::<numpy::PyUntypedArray>()?,
    };
    if a.dtype().kind() == b'c' {
        return Err(PyValueError::new_err(format!(
            "expected real numbers, got complex values ({})",
            a.dtype()
        )));
    }
    np.getattr("require")?.call1((a, dtype, "CA"))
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

/// Values at and above which an output comes from `numpy.empty`.
const EMPTY_MIN: usize = 1 << 15;

/// A new C-contiguous float64 array of `shape` for the caller to fill
/// completely. Large ones come from `numpy.empty`: memory that numpy's
/// allocator hands back from an earlier array is not cleared first (a
/// whole extra pass over it, as `zeros` must do); small ones are zeros
/// (cheaper than a call into Python).
fn fresh<'py>(py: Python<'py>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if shape.iter().product::<usize>() < EMPTY_MIN {
        return Ok(PyArrayDyn::<f64>::zeros(py, IxDyn(shape), false));
    }
    let np = py.import("numpy")?;
    let a = np.getattr("empty")?.call1((PyTuple::new(py, shape)?,))?;
    Ok(a.cast_into::<PyArrayDyn<f64>>()?)
}

/// A new float64 array of `shape` whose rows of `K` are `f(i)`, filled on
/// all cores with the GIL released.
pub fn fill<'py, const K: usize>(
    py: Python<'py>,
    shape: &[usize],
    f: impl Fn(usize) -> [f64; K] + Sync + Send,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(fill_with(py, shape, |i| (f(i), ()))?.0)
}

/// As [`fill`], `f` giving a side value beside each row (returned in row
/// order; `()` costs nothing): one pass for two results.
pub fn fill_with<'py, const K: usize, X: Send + Clone + Default>(
    py: Python<'py>,
    shape: &[usize],
    f: impl Fn(usize) -> ([f64; K], X) + Sync + Send,
) -> PyResult<(Bound<'py, PyAny>, Vec<X>)> {
    let out = fresh(py, shape)?;
    let side = {
        let mut rw = out.readwrite();
        let s = rw.as_slice_mut()?;
        let (rows, rest) = s.as_chunks_mut::<K>();
        if !rest.is_empty() {
            // Every value must be written (`fresh` memory is not cleared).
            return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
                "internal: shape {shape:?} is not made of rows of {K}"
            )));
        }
        let mut side = vec![X::default(); rows.len()];
        let one = |(i, (r, x)): (usize, (&mut [f64; K], &mut X))| (*r, *x) = f(i);
        if rows.len() >= PAR_MIN {
            crate::fork::detach(py, || {
                rows.par_iter_mut()
                    .zip(side.par_iter_mut())
                    .enumerate()
                    .for_each(one);
            });
        } else {
            // On this thread: waking the pool for a few rows costs tens
            // of microseconds (more on a busy machine).
            rows.iter_mut()
                .zip(side.iter_mut())
                .enumerate()
                .for_each(one);
        }
        side
    };
    Ok((out.into_any(), side))
}

/// A new float64 array of `shape` whose rows of `K` are `f` of the rows
/// of `input` (one output row per input row), filled on all cores with
/// the GIL released. Blocks of rows are plain loops over two slices, `f`
/// inlined into them: for cheap `f` (a matrix times a vector) the per-row
/// index and call of [`fill`] cost as much as the work.
pub fn fill_map<'py, const J: usize, const K: usize>(
    py: Python<'py>,
    shape: &[usize],
    input: &[[f64; J]],
    f: impl Fn(&[f64; J]) -> [f64; K] + Sync + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let out = fresh(py, shape)?;
    {
        let mut rw = out.readwrite();
        let (rows, rest) = rw.as_slice_mut()?.as_chunks_mut::<K>();
        if !rest.is_empty() || rows.len() != input.len() {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
                "internal: shape {shape:?} is not {} rows of {K}",
                input.len()
            )));
        }
        let block = |(o, x): (&mut [[f64; K]], &[[f64; J]])| {
            for (o, x) in o.iter_mut().zip(x) {
                *o = f(x);
            }
        };
        if rows.len() >= PAR_MIN {
            crate::fork::detach(py, || {
                rows.par_chunks_mut(PAR_MIN / 2)
                    .zip(input.par_chunks(PAR_MIN / 2))
                    .for_each(block);
            });
        } else {
            block((rows, input));
        }
    }
    Ok(out.into_any())
}

/// `f` over `input` on all cores (one core for short inputs).
pub fn map<I: Sync, O: Send>(input: &[I], f: impl Fn(&I) -> O + Sync + Send) -> Vec<O> {
    if input.len() >= PAR_MIN {
        // Allocated on this thread (see `try_map`).
        let mut out = Vec::with_capacity(input.len());
        crate::fork::install(|| out.par_extend(input.par_iter().map(f)));
        out
    } else {
        input.iter().map(f).collect()
    }
}

/// A fallible `f` over `input`, written straight into the output vector
/// (on all cores for long inputs); the first failure (lowest index) is
/// reported with its index. No per-row `Result` is kept: a failed row
/// holds `O::default()` until the whole input is seen, then the error
/// is returned instead of the vector.
pub fn try_map<I: Sync, O: Send + Default, E: Send>(
    input: &[I],
    f: impl Fn(&I) -> Result<O, E> + Sync + Send,
) -> Result<Vec<O>, (usize, E)> {
    let first: Mutex<Option<(usize, E)>> = Mutex::new(None);
    let one = |(i, x): (usize, &I)| {
        f(x).unwrap_or_else(|e| {
            let mut slot = first.lock().unwrap_or_else(PoisonError::into_inner);
            if slot.as_ref().is_none_or(|(j, _)| i < *j) {
                *slot = Some((i, e));
            }
            O::default()
        })
    };
    let out: Vec<O> = if input.len() >= PAR_MIN {
        // Allocated here, not on a worker: a large block that the worker's
        // malloc arena takes and this thread frees is fresh pages (one page
        // fault per 4 KiB) on every call; from this thread's arena it is
        // memory reused.
        let mut out = Vec::with_capacity(input.len());
        crate::fork::install(|| out.par_extend(input.par_iter().enumerate().map(one)));
        out
    } else {
        input.iter().enumerate().map(one).collect()
    };
    match first.into_inner().unwrap_or_else(PoisonError::into_inner) {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// A new float64 array of `shape` holding `data` (row-major): one copy on
/// the calling thread with the GIL released. A copy is bound by memory,
/// not by the core: spreading it over the pool gains little on an idle
/// machine and loses the wake-up of every worker on a busy one.
pub fn copy_out<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    let out = fresh(py, shape)?;
    {
        let mut rw = out.readwrite();
        let s = rw.as_slice_mut()?;
        py.detach(|| s.copy_from_slice(data));
    }
    Ok(out.into_any())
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

/// `f(k, block)` over the blocks of `block` items of `data` (the last may
/// be shorter), on all cores with the GIL released when there are several
/// blocks (on this thread otherwise).
pub fn for_blocks<T: Send>(
    py: Python<'_>,
    data: &mut [T],
    block: usize,
    f: impl Fn(usize, &mut [T]) + Sync + Send,
) {
    if data.len() <= block {
        f(0, data);
        return;
    }
    crate::fork::detach(py, || {
        data.par_chunks_mut(block)
            .enumerate()
            .for_each(|(k, b)| f(k, b));
    });
}
