//! Bulk arrays: `rot.transform` through rotgpu's `Rotator`, and the
//! superposition paths (`superpose`, `align`, `rmsd_matrix`) through
//! rotcore's `superpose`. Coordinates are read in place from C-contiguous
//! float32/float64 numpy arrays and written in place into the output, with
//! the GIL released.

use crate::rotation::Rotation;
use numpy::ndarray::IxDyn;
use numpy::{
    Element, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;
use rotcore::{superpose as fit, superposed_rmsd, Quaternion, RigidTransform, Vec3};
use rotgpu::{superpose_cpu, DeviceChoice, Rotator};
use std::sync::OnceLock;

/// One rotator per device choice, built on first use and kept. `auto` is
/// rotgpu's: a hardware GPU where the job's shape favours it, never a
/// software rasteriser (lavapipe) over the CPU path.
fn rotator(device: &str) -> PyResult<&'static Rotator> {
    static CPU: OnceLock<Rotator> = OnceLock::new();
    static AUTO: OnceLock<Rotator> = OnceLock::new();
    static GPU: OnceLock<Result<Rotator, String>> = OnceLock::new();
    match device {
        "cpu" => Ok(CPU.get_or_init(|| {
            Rotator::new(DeviceChoice::Cpu).expect("the CPU rotator needs no device")
        })),
        // The probes (the only code that may find a GPU) run quietly.
        "auto" => Ok(AUTO.get_or_init(|| {
            crate::fork::quietly(|| Rotator::new(DeviceChoice::Auto))
                .unwrap_or_else(|_| Rotator::new(DeviceChoice::Cpu).expect("CPU needs no device"))
        })),
        "gpu" => GPU
            .get_or_init(|| {
                crate::fork::quietly(|| Rotator::new(DeviceChoice::Gpu)).map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(|e| PyRuntimeError::new_err(format!("no GPU: {e}"))),
        _ => Err(PyValueError::new_err(format!(
            "unknown device {device:?}: expected 'auto', 'cpu' or 'gpu'"
        ))),
    }
}

/// Coordinates as `(frames, points per frame, single-frame)` from a shape
/// `(N, 3)` or `(F, N, 3)`.
fn coord_shape(shape: &[usize], name: &str) -> PyResult<(usize, usize, bool)> {
    match *shape {
        [n, 3] => Ok((1, n, true)),
        [f, n, 3] => Ok((f, n, false)),
        _ => Err(PyValueError::new_err(format!(
            "`{name}` must have shape (N, 3) or (F, N, 3), got {}",
            crate::array::shape_text(shape)
        ))),
    }
}

/// `points` as a C-contiguous float32 or float64 array: used in place when
/// it is one, converted once otherwise (other dtypes go to float64).
fn coords<'py>(points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    let np = points.py().import("numpy")?;
    let dtype = match points.cast::<PyUntypedArray>() {
        Ok(a) if a.dtype().is_equiv_to(&numpy::dtype::<f32>(points.py())) => "float32",
        _ => "float64",
    };
    Ok(np
        .getattr("require")?
        .call1((points, dtype, "CA"))?
        .cast_into::<PyUntypedArray>()?)
}

/// One rigid transform per frame (a single rotation/translation is shared).
fn transforms(
    rotation: &Bound<'_, PyAny>,
    translation: Option<&Bound<'_, PyAny>>,
    frames: usize,
) -> PyResult<Vec<RigidTransform<f64>>> {
    let q: Vec<Quaternion<f64>> = match rotation.extract::<PyRef<'_, Rotation>>() {
        Ok(r) => r.q.clone(),
        // Anything with scipy's `as_quat` (a scipy Rotation).
        Err(_) => {
            let q = rotation
                .call_method0("as_quat")
                .map_err(|_| PyTypeError::new_err("`rotation` must be a rot.Rotation"))?;
            Rotation::from_quat_rows(&q)?.q
        }
    };
    let t: Vec<Vec3<f64>> = match translation {
        None => vec![Vec3::ZERO],
        Some(t) if t.is_none() => vec![Vec3::ZERO],
        Some(t) => {
            let (rows, _) = crate::array::rows::<3>(t, "translation")?;
            rows.iter().map(|a| Vec3::from_array(*a)).collect()
        }
    };
    for (n, what) in [(q.len(), "rotations"), (t.len(), "translations")] {
        if n != 1 && n != frames {
            return Err(PyValueError::new_err(format!(
                "{n} {what} for {frames} frames: give one, or one per frame"
            )));
        }
    }
    Ok((0..frames)
        .map(|f| RigidTransform::new(q[f.min(q.len() - 1)], t[f.min(t.len() - 1)]))
        .collect())
}

/// Transforms every frame of `input` into `output` (flat xyz of one dtype).
fn run<T: Element + Copy + Send + Sync>(
    py: Python<'_>,
    input: &[T],
    output: &mut [T],
    n: usize,
    ts: &[RigidTransform<f64>],
    apply: impl Fn(&[[T; 3]], &mut [[T; 3]], &RigidTransform<f64>) -> Result<(), rotgpu::GpuError>
        + Sync
        + Send,
) -> PyResult<()> {
    crate::fork::detach(py, || {
        let (inp, _) = input.as_chunks::<3>();
        let (out, _) = output.as_chunks_mut::<3>();
        if n == 0 {
            return Ok(());
        }
        for ((i, o), t) in inp.chunks(n).zip(out.chunks_mut(n)).zip(ts) {
            apply(i, o, t)?;
        }
        Ok(())
    })
    .map_err(|e: rotgpu::GpuError| PyRuntimeError::new_err(e.to_string()))
}

/// ``R·p + t`` for every point of ``(N, 3)`` or ``(F, N, 3)`` float32 /
/// float64 coordinates (one rotation/translation, or one per frame).
///
/// C-contiguous float32/float64 input is read in place, zero-copy; the
/// result goes straight into ``out`` (same shape and dtype, C-contiguous;
/// ``out=points`` works in place) or a new array. Other input
/// (non-contiguous, other dtypes) is converted once (other dtypes to
/// float64). The GIL is released while it runs. ``rotation``: a
/// ``rot.Rotation`` (or anything with scipy's ``as_quat``). ``device``:
/// ``"cpu"`` (rotgpu's SIMD path on all cores), ``"gpu"`` (wgpu, any
/// adapter), or ``"auto"`` (rotgpu's choice: a one-pass transform of host
/// memory is bound by the host-device link, so it stays on the CPU; a
/// software rasteriser such as lavapipe is never preferred).
#[pyfunction]
#[pyo3(signature = (points, rotation, translation = None, *, out = None, device = "auto"))]
pub fn transform<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    rotation: &Bound<'py, PyAny>,
    translation: Option<&Bound<'py, PyAny>>,
    out: Option<&Bound<'py, PyAny>>,
    device: &str,
) -> PyResult<Bound<'py, PyAny>> {
    // A one-pass transform of host memory runs on the CPU under `auto`
    // (rotgpu's `Workload::Transform`) unless an adapter is named: no probe.
    let named = std::env::var_os("WGPU_ADAPTER_NAME").is_some();
    let rot = rotator(if device == "auto" && !named {
        "cpu"
    } else {
        device
    })?;
    let arr = coords(points)?;
    let shape = arr.shape().to_vec();
    let (frames, n, _) = coord_shape(&shape, "points")?;
    let ts = transforms(rotation, translation, frames)?;
    let is_f32 = arr.dtype().is_equiv_to(&numpy::dtype::<f32>(py));
    // The output: the caller's array (checked), or a new one.
    let out = match out {
        Some(o) if !o.is_none() => {
            let oa = o
                .cast::<PyUntypedArray>()
                .map_err(|_| PyTypeError::new_err("`out` must be a numpy array"))?;
            let want = if is_f32 { "float32" } else { "float64" };
            if oa.shape() != shape.as_slice()
                || !oa.is_c_contiguous()
                || !oa.dtype().is_equiv_to(&if is_f32 {
                    numpy::dtype::<f32>(py)
                } else {
                    numpy::dtype::<f64>(py)
                })
            {
                return Err(PyValueError::new_err(format!(
                    "`out` must be a C-contiguous {want} array of shape {}, got {} {} ({})",
                    crate::array::shape_text(&shape),
                    oa.dtype(),
                    crate::array::shape_text(oa.shape()),
                    if oa.is_c_contiguous() {
                        "contiguous"
                    } else {
                        "not contiguous"
                    }
                )));
            }
            oa.clone()
        }
        _ => {
            if is_f32 {
                PyArrayDyn::<f32>::zeros(py, IxDyn(&shape), false)
                    .as_untyped()
                    .clone()
            } else {
                PyArrayDyn::<f64>::zeros(py, IxDyn(&shape), false)
                    .as_untyped()
                    .clone()
            }
        }
    };
    // In place (out is points, or a view of the same memory): the input
    // is copied once first. A read-only or partly overlapping `out` is a
    // ValueError (numpy's borrow checker would panic on it).
    let aliased = crate::array::check_out(&out.clone().into_any(), &arr.clone().into_any())?;
    if is_f32 {
        let o = out.cast::<PyArrayDyn<f32>>()?;
        let src: Vec<f32>;
        let ro;
        let input: &[f32] = if aliased {
            src = o
                .try_readonly()
                .map_err(crate::array::borrow_error)?
                .as_slice()?
                .to_vec();
            &src
        } else {
            ro = arr
                .cast::<PyArrayDyn<f32>>()?
                .try_readonly()
                .map_err(crate::array::borrow_error)?;
            ro.as_slice()?
        };
        let mut rw = o.try_readwrite().map_err(crate::array::borrow_error)?;
        run(py, input, rw.as_slice_mut()?, n, &ts, |i, o, t| {
            rot.transform(i, t, o)
        })?;
    } else {
        let o = out.cast::<PyArrayDyn<f64>>()?;
        let src: Vec<f64>;
        let ro;
        let input: &[f64] = if aliased {
            src = o
                .try_readonly()
                .map_err(crate::array::borrow_error)?
                .as_slice()?
                .to_vec();
            &src
        } else {
            ro = arr
                .cast::<PyArrayDyn<f64>>()?
                .try_readonly()
                .map_err(crate::array::borrow_error)?;
            ro.as_slice()?
        };
        let mut rw = o.try_readwrite().map_err(crate::array::borrow_error)?;
        run(py, input, rw.as_slice_mut()?, n, &ts, |i, o, t| {
            rot.transform_f64(i, t, o)
        })?;
    }
    Ok(out.into_any())
}

/// Frames as float64 `(F, N, 3)` (or one `(N, 3)`) rows.
fn frames64<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<(PyReadonlyArrayDyn<'py, f64>, usize, usize, bool)> {
    let a = crate::array::f64_array(obj)?;
    let (f, n, single) = coord_shape(a.shape(), name)?;
    Ok((a, f, n, single))
}

fn weights_vec(weights: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Option<Vec<f64>>> {
    let Some(w) = weights.filter(|w| !w.is_none()) else {
        return Ok(None);
    };
    let a = crate::array::f64_array(w)?;
    if a.shape() != [n] {
        return Err(PyValueError::new_err(format!(
            "`weights` must have shape ({n},), got {}",
            crate::array::shape_text(a.shape())
        )));
    }
    Ok(Some(a.as_slice()?.to_vec()))
}

fn fit_error(e: rotcore::SuperposeError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Least-squares rigid fit of ``(N, 3)`` ``moving`` onto ``fixed``:
/// ``(rotation, translation, rmsd)`` with ``R·moving + t ≈ fixed``
/// (rotcore's QCP superposition; the best proper rotation).
#[pyfunction]
#[pyo3(signature = (moving, fixed, weights = None))]
pub fn superpose<'py>(
    py: Python<'py>,
    moving: &Bound<'py, PyAny>,
    fixed: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let (m, _, n, s1) = frames64(moving, "moving")?;
    let (f, _, n2, s2) = frames64(fixed, "fixed")?;
    if !s1 || !s2 || n != n2 {
        return Err(PyValueError::new_err(format!(
            "`moving` and `fixed` must both have shape (N, 3) with the same N, got {} and {}",
            crate::array::shape_text(m.shape()),
            crate::array::shape_text(f.shape())
        )));
    }
    let w = weights_vec(weights, n)?;
    let (a, _) = m.as_slice()?.as_chunks::<3>();
    let (b, _) = f.as_slice()?.as_chunks::<3>();
    let s = crate::fork::detach(py, || fit(a, b, w.as_deref())).map_err(fit_error)?;
    let r = Bound::new(py, Rotation::new(vec![s.transform.rotation], true))?.into_any();
    let t = numpy::PyArray1::from_vec(py, s.transform.translation.to_array().to_vec()).into_any();
    let rmsd = s.rmsd.into_pyobject(py)?.into_any();
    PyTuple::new(py, [r, t, rmsd])
}

/// Superposes every frame of ``(F, N, 3)`` ``frames`` on ``reference`` (a
/// frame index, default 0, or an ``(N, 3)`` array): ``(aligned_frames,
/// rmsds)``, aligned in the input's dtype, frames in parallel.
#[pyfunction]
#[pyo3(signature = (frames, reference = None, weights = None), text_signature = "(frames, reference=0, weights=None)")]
pub fn align<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    reference: Option<&Bound<'py, PyAny>>,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let arr = coords(frames)?;
    let shape = arr.shape().to_vec();
    let [nf, n, 3] = shape[..] else {
        return Err(PyValueError::new_err(format!(
            "`frames` must have shape (F, N, 3), got {}",
            crate::array::shape_text(&shape)
        )));
    };
    let w = weights_vec(weights, n)?;
    // The reference: a frame index (default 0) or an (N, 3) array, in f64.
    let reference: Vec<[f64; 3]> = match reference.filter(|r| !r.is_none()) {
        Some(r) if r.extract::<isize>().is_ok() => {
            let i = r.extract::<isize>()?;
            let j = if i < 0 { i + nf as isize } else { i };
            if j < 0 || j >= nf as isize {
                return Err(PyValueError::new_err(format!(
                    "reference frame {i} is out of range for {nf} frames"
                )));
            }
            let f = crate::array::f64_array(&arr.get_item(j as usize)?)?;
            f.as_slice()?.as_chunks::<3>().0.to_vec()
        }
        Some(r) => {
            let (f, _, n2, single) = frames64(r, "reference")?;
            if !single || n2 != n {
                return Err(PyValueError::new_err(format!(
                    "`reference` must be a frame index or an array of shape ({n}, 3), got {}",
                    crate::array::shape_text(f.shape())
                )));
            }
            f.as_slice()?.as_chunks::<3>().0.to_vec()
        }
        None => {
            if nf == 0 {
                return Err(PyValueError::new_err("no frames to align"));
            }
            let f = crate::array::f64_array(&arr.get_item(0)?)?;
            f.as_slice()?.as_chunks::<3>().0.to_vec()
        }
    };
    let rmsds = numpy::PyArray1::<f64>::zeros(py, nf, false);
    let out = if arr.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) {
        // float32 (MD trajectories): rotgpu's batch — frames centred once
        // in f64, f32 correlation sums in f64 blocks, one QCP each, moved
        // in place by the f32 kernel.
        let o = PyArrayDyn::<f32>::zeros(py, IxDyn(&shape), false);
        {
            let a = arr.cast::<PyArrayDyn<f32>>()?.readonly();
            let mut rw = o.readwrite();
            let mut rr = rmsds.readwrite();
            let dst = rw.as_slice_mut()?;
            dst.copy_from_slice(a.as_slice()?);
            #[allow(clippy::cast_possible_truncation)]
            let ref32: Vec<[f32; 3]> = reference.iter().map(|p| p.map(|c| c as f32)).collect();
            #[allow(clippy::cast_possible_truncation)]
            let w32: Option<Vec<f32>> = w.map(|w| w.iter().map(|x| *x as f32).collect());
            let r = rr.as_slice_mut()?;
            let auto = rotator("auto")?;
            crate::fork::detach(py, || {
                let (pts, _) = dst.as_chunks_mut::<3>();
                // Unweighted on the device auto chooses; weighted on the CPU.
                let fits = match &w32 {
                    None => auto
                        .align_trajectory(pts, n, &ref32)
                        .map_err(|e| e.to_string()),
                    Some(w) => superpose_cpu::align_trajectory(pts, n, &ref32, Some(w))
                        .map_err(|e| e.to_string()),
                }?;
                for (r, f) in r.iter_mut().zip(fits) {
                    *r = f.rmsd;
                }
                Ok::<(), String>(())
            })
            .map_err(PyValueError::new_err)?;
        }
        o.into_any()
    } else {
        let cpu = rotator("cpu")?;
        let a = arr.cast::<PyArrayDyn<f64>>()?.readonly();
        let o = PyArrayDyn::<f64>::zeros(py, IxDyn(&shape), false);
        {
            let mut rw = o.readwrite();
            let mut rr = rmsds.readwrite();
            align_frames(
                py,
                a.as_slice()?,
                rw.as_slice_mut()?,
                rr.as_slice_mut()?,
                n,
                &reference,
                w.as_deref(),
                |i, o, t| cpu.transform_f64(i, t, o),
            )?;
        }
        o.into_any()
    };
    PyTuple::new(py, [out, rmsds.into_any()])
}

/// Fits each frame on `reference` (rotcore) and writes the moved frame
/// (rotgpu's CPU path) and its RMSD, frames in parallel.
#[allow(clippy::too_many_arguments)]
fn align_frames<T: rotcore::Real + Element>(
    py: Python<'_>,
    input: &[T],
    output: &mut [T],
    rmsds: &mut [f64],
    n: usize,
    reference: &[[f64; 3]],
    weights: Option<&[f64]>,
    apply: impl Fn(&[[T; 3]], &mut [[T; 3]], &RigidTransform<f64>) -> Result<(), rotgpu::GpuError>
        + Sync
        + Send,
) -> PyResult<()> {
    if n == 0 {
        return Err(PyValueError::new_err("frames have no points"));
    }
    crate::fork::detach(py, || {
        let (inp, _) = input.as_chunks::<3>();
        let (out, _) = output.as_chunks_mut::<3>();
        inp.par_chunks(n)
            .zip(out.par_chunks_mut(n))
            .zip(rmsds.par_iter_mut())
            .enumerate()
            .try_for_each(|(k, ((i, o), r))| {
                let frame: Vec<[f64; 3]> = i.iter().map(|p| p.map(T::to_f64)).collect();
                let s = fit(&frame, reference, weights).map_err(|e| format!("frame {k}: {e}"))?;
                *r = s.rmsd;
                apply(i, o, &s.transform).map_err(|e| e.to_string())
            })
    })
    .map_err(PyValueError::new_err)
}

/// The ``(F, F)`` symmetric matrix of RMSDs after optimal superposition of
/// every pair of frames (rotcore's RMSD-only path), pairs in parallel.
#[pyfunction]
pub fn rmsd_matrix<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let arr = coords(frames)?;
    let shape = arr.shape().to_vec();
    let [nf, n, 3] = shape[..] else {
        return Err(PyValueError::new_err(format!(
            "`frames` must have shape (F, N, 3), got {}",
            crate::array::shape_text(&shape)
        )));
    };
    if n == 0 {
        return Err(PyValueError::new_err("frames have no points"));
    }
    let out = numpy::PyArray2::<f64>::zeros(py, [nf, nf], false);
    {
        let mut rw = out.readwrite();
        let m = rw.as_slice_mut()?;
        if arr.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) {
            // float32: rotgpu's batch (each frame centred once, λ₁ by QCP).
            let a = arr.cast::<PyArrayDyn<f32>>()?.readonly();
            let (pts, _) = a.as_slice()?.as_chunks::<3>();
            let auto = rotator("auto")?;
            let r = crate::fork::detach(py, || auto.rmsd_matrix(pts, n))
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            m.copy_from_slice(r.as_slice());
        } else {
            let a = arr.cast::<PyArrayDyn<f64>>()?.readonly();
            let (pts, _) = a.as_slice()?.as_chunks::<3>();
            crate::fork::detach(py, || pairwise_f64(pts, nf, n, m))
                .map_err(PyValueError::new_err)?;
        }
    }
    Ok(out.into_any())
}

/// The f64 all-pairs matrix through rotcore's RMSD-only superposition.
fn pairwise_f64(pts: &[[f64; 3]], nf: usize, n: usize, m: &mut [f64]) -> Result<(), String> {
    let f: Vec<&[[f64; 3]]> = pts.chunks(n).collect();
    // Row i holds the pairs (i, j > i); the lower half mirrors them.
    let upper: Vec<Vec<f64>> = (0..nf)
        .into_par_iter()
        .map(|i| {
            (i + 1..nf)
                .map(|j| {
                    superposed_rmsd(f[i], f[j], None)
                        .map_err(|e| format!("frames {i} and {j}: {e}"))
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    for (i, row) in upper.iter().enumerate() {
        for (k, r) in row.iter().enumerate() {
            let j = i + 1 + k;
            m[i * nf + j] = *r;
            m[j * nf + i] = *r;
        }
    }
    Ok(())
}

/// RMSD of each frame to `reference` after superposition (rotcore's
/// RMSD-only path: no rotation formed) — the Dask rmsds' block function.
#[pyfunction]
#[pyo3(signature = (frames, reference, weights = None))]
pub fn _rmsd_to<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let arr = coords(frames)?;
    let (_, n, _) = coord_shape(arr.shape(), "frames")?;
    let (r, _, n2, single) = frames64(reference, "reference")?;
    if !single || n2 != n || n == 0 {
        return Err(PyValueError::new_err(format!(
            "`reference` must have shape ({n}, 3) with N > 0, got {}",
            crate::array::shape_text(r.shape())
        )));
    }
    let w = weights_vec(weights, n)?;
    let (rf, _) = r.as_slice()?.as_chunks::<3>();
    let out: Result<Vec<f64>, String> = if arr.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) {
        // float32: the same batch fit as `align`, so the RMSDs agree.
        let a = arr.cast::<PyArrayDyn<f32>>()?.readonly();
        let (pts, _) = a.as_slice()?.as_chunks::<3>();
        #[allow(clippy::cast_possible_truncation)]
        let ref32: Vec<[f32; 3]> = rf.iter().map(|p| p.map(|c| c as f32)).collect();
        #[allow(clippy::cast_possible_truncation)]
        let w32: Option<Vec<f32>> = w.map(|w| w.iter().map(|x| *x as f32).collect());
        let auto = rotator("auto")?;
        crate::fork::detach(py, || {
            let fits = match &w32 {
                None => auto
                    .fit_trajectory(pts, n, &ref32)
                    .map_err(|e| e.to_string()),
                Some(w) => superpose_cpu::fit_trajectory(pts, n, &ref32, Some(w))
                    .map_err(|e| e.to_string()),
            }?;
            Ok(fits.iter().map(|x| x.rmsd).collect())
        })
    } else {
        let a = arr.cast::<PyArrayDyn<f64>>()?.readonly();
        let (pts, _) = a.as_slice()?.as_chunks::<3>();
        crate::fork::detach(py, || {
            pts.par_chunks(n)
                .enumerate()
                .map(|(k, f)| {
                    superposed_rmsd(f, rf, w.as_deref()).map_err(|e| format!("frame {k}: {e}"))
                })
                .collect()
        })
    };
    let out = out.map_err(PyValueError::new_err)?;
    Ok(numpy::PyArray1::from_vec(py, out).into_any())
}

/// The `(Fa, Fb)` superposed RMSDs between the frames of `a` and of `b`
/// — the Dask rmsd_matrix's block function.
#[pyfunction]
pub fn _rmsd_cross<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (a, fa, n, _) = frames64(a, "a")?;
    let (b, fb, n2, _) = frames64(b, "b")?;
    if n != n2 || n == 0 {
        return Err(PyValueError::new_err(format!(
            "frames of {n} and {n2} points cannot be superposed"
        )));
    }
    let (pa, _) = a.as_slice()?.as_chunks::<3>();
    let (pb, _) = b.as_slice()?.as_chunks::<3>();
    let out: Result<Vec<f64>, String> = crate::fork::detach(py, || {
        let fb_: Vec<&[[f64; 3]]> = pb.chunks(n).collect();
        (0..fa * fb)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k / fb, k % fb);
                superposed_rmsd(&pa[i * n..(i + 1) * n], fb_[j], None)
                    .map_err(|e| format!("frames {i} and {j}: {e}"))
            })
            .collect()
    });
    let out = out.map_err(PyValueError::new_err)?;
    Ok(numpy::PyArray1::from_vec(py, out)
        .reshape([fa, fb])?
        .into_any())
}

/// The benchmark's baseline: the best of `reps` wall times (seconds) of
/// rotgpu's CPU transform of `points` (float32, copied once into Rust
/// memory) into a Rust-owned output — the Rust path with no Python in it.
#[pyfunction]
pub fn _rust_transform_seconds(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    rotation: PyRef<'_, Rotation>,
    reps: usize,
) -> PyResult<f64> {
    let arr = coords(points)?;
    let a = arr.cast::<PyArrayDyn<f32>>()?.readonly();
    let input: Vec<[f32; 3]> = a.as_slice()?.as_chunks::<3>().0.to_vec();
    let t = RigidTransform::new(rotation.q[0], Vec3::new(1.0, 2.0, 3.0));
    let cpu = rotator("cpu")?;
    crate::fork::detach(py, || {
        let mut out = vec![[0f32; 3]; input.len()];
        let mut best = f64::INFINITY;
        for _ in 0..reps.max(1) {
            let start = std::time::Instant::now();
            cpu.transform(&input, &t, &mut out)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            best = best.min(start.elapsed().as_secs_f64());
        }
        std::hint::black_box(&out);
        Ok(best)
    })
}
