//! N-d stacks: numpy's shape rules for `Rotation` and `RigidTransform`.
//!
//! A stack is held flat (row-major) with its shape beside it; `()` is a
//! single element. Inputs are `(..., K)` arrays, and two stacks combine by
//! numpy's broadcasting, resolved here to one source index per output
//! element (no copies of the elements themselves).

use crate::array::{f64_array, shape_text, to_rows};
use numpy::PyReadonlyArrayDyn;
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::{PyIndexError, PyMemoryError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PySlice, PyTuple};

/// The rows of an input array, borrowed in place from numpy (C-contiguous
/// float64; a copy only when the input was not one).
pub struct Rows<'py, const K: usize> {
    arr: PyReadonlyArrayDyn<'py, f64>,
}

impl<const K: usize> core::ops::Deref for Rows<'_, K> {
    type Target = [[f64; K]];
    fn deref(&self) -> &[[f64; K]] {
        // `f64_array` returns C-contiguous arrays: `as_slice` succeeds.
        self.arr.as_slice().unwrap_or(&[]).as_chunks::<K>().0
    }
}

/// The rows of a `(..., K)` input and the stack shape in front of them
/// (`()` for a single `(K,)`).
pub fn stack<'py, const K: usize>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<(Rows<'py, K>, Vec<usize>)> {
    stack_of(f64_array(obj)?, name)
}

/// [`stack`] of an array already converted.
pub fn stack_of<'py, const K: usize>(
    a: PyReadonlyArrayDyn<'py, f64>,
    name: &str,
) -> PyResult<(Rows<'py, K>, Vec<usize>)> {
    let shape = a.shape().to_vec();
    match shape.split_last() {
        Some((&k, head)) if k == K => {
            a.as_slice()?;
            Ok((Rows { arr: a }, head.to_vec()))
        }
        _ => Err(PyValueError::new_err(format!(
            "Expected `{name}` to have shape (..., {K}), got {}.",
            shape_text(&shape)
        ))),
    }
}

/// The 3×3 matrices of a `(..., 3, 3)` input and the stack shape.
pub fn matrix_stack(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<[f64; 9]>, Vec<usize>)> {
    let a = f64_array(obj)?;
    let shape = a.shape().to_vec();
    let n = shape.len();
    if n < 2 || shape[n - 2..] != [3, 3] {
        return Err(PyValueError::new_err(format!(
            "Expected `{name}` to have shape (..., 3, 3), got {}.",
            shape_text(&shape)
        )));
    }
    Ok((to_rows(a.as_slice()?), shape[..n - 2].to_vec()))
}

/// numpy's broadcast of two shapes, or `None` when they do not broadcast.
pub fn broadcast_shapes(a: &[usize], b: &[usize]) -> Option<Vec<usize>> {
    let n = a.len().max(b.len());
    let dim = |s: &[usize], i: usize| {
        let k = n - s.len();
        if i < k {
            1
        } else {
            s[i - k]
        }
    };
    (0..n)
        .map(|i| match (dim(a, i), dim(b, i)) {
            (x, y) if x == y => Some(x),
            (1, y) => Some(y),
            (x, 1) => Some(x),
            _ => None,
        })
        .collect()
}

/// Broadcast of two shapes, or scipy's ValueError naming them.
pub fn broadcast_or_err(a: &[usize], b: &[usize], what: &str) -> PyResult<Vec<usize>> {
    broadcast_shapes(a, b).ok_or_else(|| {
        PyValueError::new_err(format!(
            "Cannot broadcast {} {what} to {}.",
            shape_text(a),
            shape_text(b)
        ))
    })
}

/// The broadcast of `a` and `b` ([`broadcast_or_err`]) with where each
/// output element comes from in each ([`Pick`]): a job that writes
/// `bytes` an output element (its output and any list of indices) is
/// refused with `MemoryError` here, before any buffer is made, when the
/// host cannot hold that and the index maps ([`reserve`]).
pub fn broadcast(
    a: &[usize],
    b: &[usize],
    what: &str,
    bytes: usize,
) -> PyResult<(Vec<usize>, Pick, Pick)> {
    let out = broadcast_or_err(a, b, what)?;
    let maps = [a, b].iter().filter(|s| Pick::maps(s, &out)).count();
    reserve(&out, bytes + maps * core::mem::size_of::<usize>(), what)?;
    let (pa, pb) = (Pick::new(a, &out), Pick::new(b, &out));
    Ok((out, pa, pb))
}

/// `MemoryError` unless `bytes` for each element of `shape` can be
/// reserved: the count and the size are checked, and that much memory is
/// asked of the allocator and given back, so that a job too large for the
/// host is refused as numpy refuses one, instead of the process aborting
/// at its first allocation. (What the operating system lends lazily is not
/// known here; numpy is alike.)
pub fn reserve(shape: &[usize], bytes: usize, what: &str) -> PyResult<usize> {
    let (n, total) = sized(shape, bytes, what)?;
    if total > 1 << 28 {
        // Only large jobs are probed (256 MiB and up).
        Vec::<u8>::new()
            .try_reserve_exact(total)
            .map_err(|_| too_big(shape, bytes, what))?;
    }
    Ok(n)
}

/// The element count of `shape` and its size at `bytes` each, checked.
fn sized(shape: &[usize], bytes: usize, what: &str) -> PyResult<(usize, usize)> {
    let n = shape.iter().try_fold(1usize, |n, &d| n.checked_mul(d));
    n.and_then(|n| Some((n, n.checked_mul(bytes)?)))
        .ok_or_else(|| too_big(shape, bytes, what))
}

/// The `MemoryError` of a job of `shape` at `bytes` an element.
fn too_big(shape: &[usize], bytes: usize, what: &str) -> PyErr {
    PyMemoryError::new_err(format!(
        "cannot allocate {} {what}: {bytes} bytes each",
        shape_text(shape)
    ))
}

/// `n` copies of `fill` for the elements of `shape`, the memory reserved
/// before anything is written: `MemoryError`, not an abort, when the host
/// cannot hold them (the reservation itself is the test; no probe).
pub fn filled<T: Clone>(shape: &[usize], fill: T, what: &str) -> PyResult<Vec<T>> {
    let bytes = core::mem::size_of::<T>();
    let (n, _) = sized(shape, bytes, what)?;
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| too_big(shape, bytes, what))?;
    v.resize(n, fill);
    Ok(v)
}

/// Where element `i` of a broadcast output comes from in one input.
pub enum Pick {
    /// The input has the output's shape.
    Same,
    /// The input has one element.
    One,
    /// Anything else: one source index per output element.
    Map(Vec<usize>),
}

impl Pick {
    /// Whether [`Pick::new`] of these shapes builds a map (one index an
    /// output element).
    fn maps(src: &[usize], out: &[usize]) -> bool {
        src != out && src.iter().product::<usize>() != 1
    }

    /// The source of `src` (a shape that broadcasts to `out`).
    pub fn new(src: &[usize], out: &[usize]) -> Self {
        if !Self::maps(src, out) {
            return if src == out { Self::Same } else { Self::One };
        }
        // Row-major strides of `src` aligned right, 0 where it stretches.
        let k = out.len() - src.len();
        let mut strides = vec![0usize; out.len()];
        let mut step = 1;
        for i in (0..src.len()).rev() {
            if src[i] != 1 {
                strides[k + i] = step;
            }
            step *= src[i];
        }
        let total: usize = out.iter().product();
        let mut map = Vec::with_capacity(total);
        let mut idx = vec![0usize; out.len()];
        for _ in 0..total {
            map.push(idx.iter().zip(&strides).map(|(a, b)| a * b).sum());
            for d in (0..out.len()).rev() {
                idx[d] += 1;
                if idx[d] < out[d] {
                    break;
                }
                idx[d] = 0;
            }
        }
        Self::Map(map)
    }

    /// The source index of output element `i`.
    pub fn at(&self, i: usize) -> usize {
        match self {
            Self::Same => i,
            Self::One => 0,
            Self::Map(m) => m[i],
        }
    }
}

/// A shape argument (`int` or a tuple of ints) as a shape.
pub fn shape_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    if let Ok(n) = obj.extract::<i64>() {
        return dims(&[n]);
    }
    let v: Vec<i64> = obj
        .extract()
        .map_err(|_| PyValueError::new_err("`shape` must be an int or a tuple of ints"))?;
    dims(&v)
}

/// Non-negative dimensions, else a ValueError.
pub fn dims(v: &[i64]) -> PyResult<Vec<usize>> {
    v.iter()
        .map(|&n| {
            usize::try_from(n).map_err(|_| {
                PyValueError::new_err(format!("negative dimensions are not allowed, got {n}"))
            })
        })
        .collect()
}

/// The flat indices numpy's indexing selects, and their shape.
pub fn indices(
    py: Python<'_>,
    shape: &[usize],
    index: &Bound<'_, PyAny>,
) -> PyResult<(Vec<usize>, Vec<usize>)> {
    let n = shape[0];
    let one_d = shape.len() == 1;
    // Fast paths on 1-D stacks: an int (not a bool) and a slice.
    if one_d && !index.is_instance_of::<pyo3::types::PyBool>() {
        if let Ok(i) = index.extract::<isize>() {
            let j = if i < 0 { i + n as isize } else { i };
            if j < 0 || j >= n as isize {
                return Err(PyIndexError::new_err(format!(
                    "index {i} is out of bounds for axis 0 with size {n}"
                )));
            }
            return Ok((vec![j as usize], Vec::new()));
        }
        if let Ok(s) = index.cast::<PySlice>() {
            let ind = s.indices(n as isize)?;
            let idx: Vec<usize> = (0..ind.slicelength)
                .map(|k| (ind.start + k as isize * ind.step) as usize)
                .collect();
            let len = idx.len();
            return Ok((idx, vec![len]));
        }
    }
    // Anything else: numpy decides on an array of the flat indices.
    let np = py.import("numpy")?;
    let all = np
        .call_method1("arange", (shape.iter().product::<usize>(),))?
        .call_method1("reshape", (PyTuple::new(py, shape)?,))?;
    // The selection's shape as numpy gives it: () for a tuple of ints
    // (one element), which `ascontiguousarray` alone would make (1,).
    let sel = np.call_method1("asarray", (all.get_item(index)?, "int64"))?;
    let shape: Vec<usize> = sel.getattr("shape")?.extract()?;
    let flat: PyReadonlyArrayDyn<'_, i64> = np
        .call_method1("ascontiguousarray", (sel.call_method0("ravel")?,))?
        .extract()?;
    Ok((
        flat.as_slice()?.iter().map(|&i| i as usize).collect(),
        shape,
    ))
}

/// Joins stacks (elements, shape) along the first axis, a single element
/// counting as a stack of one; the trailing shapes must agree.
pub fn concat<T: Clone>(
    parts: impl IntoIterator<Item = PyResult<(Vec<T>, Vec<usize>)>>,
    what: &str,
) -> PyResult<(Vec<T>, Vec<usize>)> {
    let mut all = Vec::new();
    let mut shape: Option<Vec<usize>> = None;
    for p in parts {
        let (items, s) = p?;
        let s = if s.is_empty() { vec![1] } else { s };
        match &mut shape {
            None => shape = Some(s),
            Some(t) if t[1..] == s[1..] => t[0] += s[0],
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "Cannot concatenate {what} of shapes {} and {}.",
                    shape_text(t),
                    shape_text(&s)
                )))
            }
        }
        all.extend_from_slice(&items);
    }
    let shape =
        shape.ok_or_else(|| PyValueError::new_err(format!("need at least one of the {what}")))?;
    Ok((all, shape))
}

/// The sub-stacks along the first axis (scipy's iteration).
pub fn first_axis<T: Clone>(items: &[T], shape: &[usize]) -> Vec<(Vec<T>, Vec<usize>)> {
    let inner = shape.get(1..).unwrap_or_default().to_vec();
    let k: usize = inner.iter().product();
    (0..shape.first().copied().unwrap_or(0))
        .map(|i| (items[i * k..(i + 1) * k].to_vec(), inner.clone()))
        .collect()
}

/// Writes `src` (of `src_shape`, broadcast to `shape`) at the flat
/// indices `idx` of `dst` (`shape` is the indexed selection's).
pub fn assign<T: Copy>(
    dst: &mut [T],
    idx: &[usize],
    shape: &[usize],
    src: &[T],
    src_shape: &[usize],
) -> PyResult<()> {
    // numpy's rule: leading dimensions of size 1 of the value drop away
    // (`q[1, 2] = np.ones((1, 4))` sets one element).
    let lead = src_shape.len().saturating_sub(shape.len());
    let src_shape = if src_shape[..lead].iter().all(|&d| d == 1) {
        &src_shape[lead..]
    } else {
        src_shape
    };
    if broadcast_shapes(src_shape, shape).as_deref() != Some(shape) {
        return Err(PyValueError::new_err(format!(
            "Cannot set elements of shape {} from shape {}.",
            shape_text(shape),
            shape_text(src_shape)
        )));
    }
    let pick = Pick::new(src_shape, shape);
    for (k, &i) in idx.iter().enumerate() {
        dst[i] = src[pick.at(k)];
    }
    Ok(())
}
