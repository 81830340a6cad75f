//! Bulk arrays: `rot.transform` and the trajectory superpositions
//! (`align`, `rmsd`, `rmsd_matrix`) through rotgpu's `Rotator`, one
//! generic path over the element type (float32, float64); `superpose` of
//! one pair through rotcore's f64 fit. Coordinates are read in place from C-contiguous
//! float32/float64 numpy arrays and written in place into the output, with
//! the GIL released.

use crate::rotation::Rotation;
use numpy::ndarray::IxDyn;
use numpy::{
    Element, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;
use rotcore::{superpose_determined, Quaternion, RigidTransform, Vec3};
use rotgpu::{DeviceChoice, Rotator};

/// Calls `$body` with `$t` the element type of the C-contiguous array
/// `$arr` (float32 or float64): the one generic path of the bulk jobs.
macro_rules! by_dtype {
    ($arr:expr, $t:ident => $body:expr) => {{
        if $arr.dtype().is_equiv_to(&numpy::dtype::<f32>($arr.py())) {
            type $t = f32;
            $body
        } else {
            type $t = f64;
            $body
        }
    }};
}

/// One rotator per device choice and process, built on first use and kept
/// (a forked child builds its own: its parent's GPU device is unusable
/// there). `auto` is rotgpu's: a hardware GPU where the job's shape
/// favours it, never a software rasteriser (lavapipe) over the CPU path.
fn rotator(device: &str) -> PyResult<&'static Rotator> {
    use crate::fork::PerProcess;
    static CPU: PerProcess<Rotator> = PerProcess::new();
    static AUTO: PerProcess<Rotator> = PerProcess::new();
    static GPU: PerProcess<Result<Rotator, String>> = PerProcess::new();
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

/// `points` as a C-contiguous, aligned float32 or float64 array of native
/// byte order: used in place when it is one, converted once otherwise
/// (float32 of the other byte order to float32, other dtypes to float64).
fn coords<'py>(points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = points.py();
    let dtype = match points.cast::<PyUntypedArray>() {
        Ok(a) if usable(a) && a.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) => {
            return Ok(a.clone());
        }
        Ok(a) if usable(a) && a.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) => {
            return Ok(a.clone());
        }
        // float32 of either byte order stays float32.
        Ok(a) if a.dtype().kind() == b'f' && a.dtype().itemsize() == 4 => "float32",
        _ => "float64",
    };
    Ok(crate::array::require_real(points, dtype)?.cast_into::<PyUntypedArray>()?)
}

/// Whether `a` can be read in place: C-contiguous and aligned (a buffer
/// unpickled by Dask may not be), the test `numpy.require(a, dtype, "CA")`
/// makes, here without a Python call.
fn usable(a: &Bound<'_, PyUntypedArray>) -> bool {
    a.is_c_contiguous() && a.is_aligned()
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
            if let Some(k) = rows.iter().position(|a| !a.iter().all(|x| x.is_finite())) {
                return Err(PyValueError::new_err(format!(
                    "`translation` row {k} is not finite: {:?}",
                    rows[k]
                )));
            }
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
    .map_err(gpu_error)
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
    by_dtype!(arr, T => transform_as::<T>(py, rot, &arr, &shape, n, &ts, out))
}

/// The element types `rot.transform` moves, each through its `Rotator`
/// entry point.
trait Moved: Element + Copy + Send + Sync {
    fn apply(
        rot: &Rotator,
        input: &[[Self; 3]],
        t: &RigidTransform<f64>,
        output: &mut [[Self; 3]],
    ) -> Result<(), rotgpu::GpuError>;
}

impl Moved for f32 {
    fn apply(
        rot: &Rotator,
        input: &[[f32; 3]],
        t: &RigidTransform<f64>,
        output: &mut [[f32; 3]],
    ) -> Result<(), rotgpu::GpuError> {
        rot.transform(input, t, output)
    }
}

impl Moved for f64 {
    fn apply(
        rot: &Rotator,
        input: &[[f64; 3]],
        t: &RigidTransform<f64>,
        output: &mut [[f64; 3]],
    ) -> Result<(), rotgpu::GpuError> {
        rot.transform_f64(input, t, output)
    }
}

/// `out`, checked to receive `shape` of `T` (C-contiguous), or a new array.
fn output_for<'py, T: Element>(
    py: Python<'py>,
    shape: &[usize],
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let Some(o) = out.filter(|o| !o.is_none()) else {
        return Ok(PyArrayDyn::<T>::zeros(py, IxDyn(shape), false));
    };
    let oa = o
        .cast::<PyUntypedArray>()
        .map_err(|_| PyTypeError::new_err("`out` must be a numpy array"))?;
    let want = numpy::dtype::<T>(py);
    if oa.shape() != shape || !oa.is_c_contiguous() || !oa.dtype().is_equiv_to(&want) {
        return Err(PyValueError::new_err(format!(
            "`out` must be a C-contiguous {want} array of shape {}, got {} {} ({})",
            crate::array::shape_text(shape),
            oa.dtype(),
            crate::array::shape_text(oa.shape()),
            if oa.is_c_contiguous() {
                "contiguous"
            } else {
                "not contiguous"
            }
        )));
    }
    Ok(oa.cast::<PyArrayDyn<T>>()?.clone())
}

/// [`transform`] of `arr` (of element type `T`) into `out` or a new array.
fn transform_as<'py, T: Moved>(
    py: Python<'py>,
    rot: &Rotator,
    arr: &Bound<'py, PyUntypedArray>,
    shape: &[usize],
    n: usize,
    ts: &[RigidTransform<f64>],
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let o = output_for::<T>(py, shape, out)?;
    // In place (out is points, or a view of the same memory): the input
    // is copied once first. A read-only or partly overlapping `out` is a
    // ValueError (numpy's borrow checker would panic on it).
    let aliased = crate::array::check_out(o.as_any(), arr.as_any())?;
    let src: Vec<T>;
    let ro;
    let input: &[T] = if aliased {
        src = o
            .try_readonly()
            .map_err(crate::array::borrow_error)?
            .as_slice()?
            .to_vec();
        &src
    } else {
        ro = arr
            .cast::<PyArrayDyn<T>>()?
            .try_readonly()
            .map_err(crate::array::borrow_error)?;
        ro.as_slice()?
    };
    {
        let mut rw = o.try_readwrite().map_err(crate::array::borrow_error)?;
        run(py, input, rw.as_slice_mut()?, n, ts, |i, o, t| {
            T::apply(rot, i, t, o)
        })?;
    }
    Ok(o.into_any())
}

/// Frames as float64 `(F, N, 3)` (or one `(N, 3)`) rows.
fn frames64<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<(PyReadonlyArrayDyn<'py, f64>, usize, usize, bool)> {
    let a = typed::<f64>(obj)?
        .try_readonly()
        .map_err(crate::array::borrow_error)?;
    let (f, n, single) = coord_shape(a.shape(), name)?;
    Ok((a, f, n, single))
}

/// A rotgpu error as Python's: bad input is a `ValueError`, a device
/// failure a `RuntimeError`.
fn gpu_error(e: rotgpu::GpuError) -> PyErr {
    use rotgpu::GpuError as G;
    match e {
        G::NonFinite { .. } | G::Superpose(_) | G::LengthMismatch { .. } | G::NotRigid { .. } => {
            PyValueError::new_err(e.to_string())
        }
        // The Rust message names `DeviceChoice`; Python's argument is `device`.
        // A result too large for the host: numpy's error for the same.
        G::OutOfHostMemory { .. } | G::TooLarge { .. } => PyMemoryError::new_err(e.to_string()),
        G::GpuUnsupported { job } => PyValueError::new_err(format!(
            "{job} runs on the CPU only: use device=\"cpu\" or \"auto\""
        )),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// `obj` as a C-contiguous array of `T`: itself when it is one (no Python
/// call), converted once when it is not.
fn typed<'py, T: Element>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<T>>() {
        if usable(a.as_untyped()) {
            return Ok(a.clone());
        }
    }
    let dtype = numpy::dtype::<T>(obj.py());
    Ok(crate::array::require_real(obj, dtype)?.cast_into::<PyArrayDyn<T>>()?)
}

/// `(F, N)` of `(F, N, 3)` frames.
fn frames_shape<T: Element>(frames: &Bound<'_, PyArrayDyn<T>>) -> PyResult<(usize, usize)> {
    match frames.shape()[..] {
        [nf, n, 3] => Ok((nf, n)),
        _ => Err(PyValueError::new_err(format!(
            "`frames` must have shape (F, N, 3), got {}",
            crate::array::shape_text(frames.shape())
        ))),
    }
}

/// The reference of a trajectory job in the frames' type: a frame index
/// (default 0, negative from the end) or an `(N, 3)` array.
fn reference_of<T: Element + Copy>(
    frames: &Bound<'_, PyArrayDyn<T>>,
    reference: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<[T; 3]>> {
    let (nf, n) = frames_shape(frames)?;
    if let Some(r) = reference.filter(|r| !r.is_none() && r.extract::<isize>().is_err()) {
        let a = typed::<T>(r)?;
        if a.shape() != [n, 3] {
            return Err(PyValueError::new_err(format!(
                "`reference` must be a frame index or an array of shape ({n}, 3), got {}",
                crate::array::shape_text(a.shape())
            )));
        }
        return Ok(a.readonly().as_slice()?.as_chunks::<3>().0.to_vec());
    }
    let i = match reference.filter(|r| !r.is_none()) {
        Some(r) => r.extract::<isize>()?,
        None => 0,
    };
    let j = if i < 0 {
        i.checked_add_unsigned(nf)
    } else {
        Some(i)
    };
    let j = j
        .and_then(|j| usize::try_from(j).ok())
        .filter(|j| *j < nf)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "reference frame {i} is out of range for {nf} frames"
            ))
        })?;
    let all = frames.readonly();
    let (pts, _) = all.as_slice()?.as_chunks::<3>();
    Ok(pts[j * n..(j + 1) * n].to_vec())
}

/// Per-atom weights `(N,)` in the frames' type, if given.
fn weights_of<T: Element + Copy>(
    weights: Option<&Bound<'_, PyAny>>,
    n: usize,
) -> PyResult<Option<Vec<T>>> {
    let Some(w) = weights.filter(|w| !w.is_none()) else {
        return Ok(None);
    };
    let a = typed::<T>(w)?;
    if a.shape() != [n] {
        return Err(PyValueError::new_err(format!(
            "`weights` must have shape ({n},), got {}",
            crate::array::shape_text(a.shape())
        )));
    }
    Ok(Some(a.readonly().as_slice()?.to_vec()))
}

/// The one determinacy rule (rotcore's `determined`, the CLI's): a set
/// `what` that does not determine a rotation (fewer than 3 points of
/// non-zero weight, or all on one line) is a `ValueError` unless `allow`;
/// a NaN or an infinity in it always is.
fn check_determined<T: Element + rotcore::Real>(
    what: &str,
    points: &[[T; 3]],
    w: Option<&[T]>,
    allow: bool,
) -> PyResult<()> {
    verdict(what, rotcore::determined(points, w), allow)
}

/// A verdict of the determinacy rule on set `what` as [`check_determined`]
/// reports it.
fn verdict(what: &str, v: Result<(), rotcore::SuperposeError>, allow: bool) -> PyResult<()> {
    match v {
        Err(e @ rotcore::SuperposeError::Undetermined { .. }) if !allow => {
            Err(PyValueError::new_err(format!(
                "cannot fit `{what}`: {e} (allow_degenerate=True fits anyway)"
            )))
        }
        Err(rotcore::SuperposeError::Undetermined { .. }) | Ok(()) => Ok(()),
        Err(e) => Err(PyValueError::new_err(format!("cannot fit `{what}`: {e}"))),
    }
}

fn fit_error(e: rotcore::SuperposeError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Least-squares rigid fit of ``(N, 3)`` ``moving`` onto ``fixed``:
/// ``(rotation, translation, rmsd)`` with ``R·moving + t ≈ fixed``
/// (rotcore's QCP superposition in f64; the best proper rotation). One
/// pair is one pass on the CPU on every ``device`` (checked all the same).
/// A set that does not determine a rotation (fewer than 3 points of
/// non-zero weight, or all on one line: rotcore's ``determined``, the
/// CLI's rule) is a ``ValueError`` unless ``allow_degenerate``.
#[pyfunction]
#[pyo3(signature = (moving, fixed, weights = None, *, device = "auto", allow_degenerate = false))]
pub fn superpose<'py>(
    py: Python<'py>,
    moving: &Bound<'py, PyAny>,
    fixed: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    device: &str,
    allow_degenerate: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    // One pair runs on the CPU whatever the device: "gpu" is still
    // checked (an error where there is none); "auto" needs no probe.
    if !matches!(device, "auto" | "cpu") {
        rotator(device)?;
    }
    let (m, _, n, s1) = frames64(moving, "moving")?;
    let (f, _, n2, s2) = frames64(fixed, "fixed")?;
    if !s1 || !s2 || n != n2 {
        return Err(PyValueError::new_err(format!(
            "`moving` and `fixed` must both have shape (N, 3) with the same N, got {} and {}",
            crate::array::shape_text(m.shape()),
            crate::array::shape_text(f.shape())
        )));
    }
    let w = weights_of::<f64>(weights, n)?;
    let (a, _) = m.as_slice()?.as_chunks::<3>();
    let (b, _) = f.as_slice()?.as_chunks::<3>();
    // One pair is one serial pass: no pool hand-off (it costs more than
    // the fit at protein sizes). The verdicts on both sets come with the
    // fit, from its own sums; a fit that fails reports as the checks
    // before it would (the set named).
    let sets = [("moving", a), ("fixed", b)];
    let (s, verdicts) = match py.detach(|| superpose_determined(a, b, w.as_deref())) {
        Ok(fit) => fit,
        Err(e) => {
            for (what, p) in sets {
                check_determined(what, p, w.as_deref(), allow_degenerate)?;
            }
            return Err(fit_error(e));
        }
    };
    for ((what, _), v) in sets.into_iter().zip(verdicts) {
        verdict(what, v, allow_degenerate)?;
    }
    let r = Bound::new(py, Rotation::new(vec![s.transform.rotation], true))?.into_any();
    let t = numpy::PyArray1::from_vec(py, s.transform.translation.to_array().to_vec()).into_any();
    let rmsd = s.rmsd.into_pyobject(py)?.into_any();
    PyTuple::new(py, [r, t, rmsd])
}

/// Superposes every frame of ``(F, N, 3)`` ``frames`` on ``reference`` (a
/// frame index, default 0, or an ``(N, 3)`` array): ``(aligned_frames,
/// rmsds)``, aligned in the input's dtype (float32 or float64; others
/// are converted to float64), frames in parallel, the GIL released.
/// ``device``: as for :func:`transform` (``"auto"``: a hardware GPU for
/// unweighted float32 trajectories, the CPU otherwise).
#[pyfunction]
#[pyo3(signature = (frames, reference = None, weights = None, *, device = "auto", allow_degenerate = false), text_signature = "(frames, reference=0, weights=None, *, device='auto', allow_degenerate=False)")]
pub fn align<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    reference: Option<&Bound<'py, PyAny>>,
    weights: Option<&Bound<'py, PyAny>>,
    device: &str,
    allow_degenerate: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let rot = rotator(device)?;
    let arr = coords(frames)?;
    by_dtype!(arr, T => {
        let input = arr.cast::<PyArrayDyn<T>>()?;
        let (_, n) = frames_shape(input)?;
        let (reference, w) = (reference_of(input, reference)?, weights_of::<T>(weights, n)?);
        check_determined("reference", &reference, w.as_deref(), allow_degenerate)?;
        // Out of place into a new (uninitialised) array: each frame is
        // read to fit and again, from cache, to move; no copying pass.
        let out = py
            .import("numpy")?
            .getattr("empty_like")?
            .call1((input,))?
            .cast_into::<PyArrayDyn<T>>()?;
        let fits = {
            let ro = input.readonly();
            let (pts, _) = ro.as_slice()?.as_chunks::<3>();
            let mut rw = out.readwrite();
            let (moved, _) = rw.as_slice_mut()?.as_chunks_mut::<3>();
            let options = rotgpu::FitOptions::new().with_weights(w.as_deref());
            crate::fork::detach(py, || {
                rot.align_trajectory_into_with(pts, n, &reference, &options, moved)
            })
            .map_err(gpu_error)?
        };
        let rmsds: Vec<f64> = fits.iter().map(|f| f.rmsd).collect();
        PyTuple::new(py, [out.into_any(), numpy::PyArray1::from_vec(py, rmsds).into_any()])
    })
}

/// The RMSD of every frame of ``(F, N, 3)`` ``frames`` to ``reference``
/// (a frame index, default 0, or an ``(N, 3)`` array) after the best
/// superposition, no coordinates moved (what ``mdtraj.rmsd`` computes):
/// ``(F,)`` float64 (on the CPU exactly 0 for a frame equal to the
/// reference bit for bit, as frame ``reference`` is). ``weights``: ``(N,)``, ≥ 0.
/// ``device`` as for :func:`align`.
#[pyfunction]
#[pyo3(signature = (frames, reference = None, weights = None, *, device = "auto", allow_degenerate = false), text_signature = "(frames, reference=0, weights=None, *, device='auto', allow_degenerate=False)")]
pub fn rmsd<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    reference: Option<&Bound<'py, PyAny>>,
    weights: Option<&Bound<'py, PyAny>>,
    device: &str,
    allow_degenerate: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let rot = rotator(device)?;
    rmsd_on(py, rot, frames, reference, weights, allow_degenerate)
}

/// [`rmsd`] on `rot`: the generic path shared with the Dask blocks.
fn rmsd_on<'py>(
    py: Python<'py>,
    rot: &Rotator,
    frames: &Bound<'py, PyAny>,
    reference: Option<&Bound<'py, PyAny>>,
    weights: Option<&Bound<'py, PyAny>>,
    allow_degenerate: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let arr = coords(frames)?;
    by_dtype!(arr, T => {
        let input = arr.cast::<PyArrayDyn<T>>()?;
        let (_, n) = frames_shape(input)?;
        let (reference, w) = (reference_of(input, reference)?, weights_of::<T>(weights, n)?);
        check_determined("reference", &reference, w.as_deref(), allow_degenerate)?;
        let ro = input.readonly();
        let (pts, _) = ro.as_slice()?.as_chunks::<3>();
        let options = rotgpu::FitOptions::new().with_weights(w.as_deref());
        let r = crate::fork::detach(py, || rot.rmsd_to_reference_with(pts, n, &reference, &options))
            .map_err(gpu_error)?;
        Ok(numpy::PyArray1::from_vec(py, r).into_any())
    })
}

/// The ``(F, F)`` symmetric matrix of RMSDs after optimal superposition of
/// every pair of frames of ``(F, N, 3)`` ``frames`` (float32 or float64,
/// each in its own type; ``weights`` ``(N,)``), pairs in parallel, the GIL
/// released. ``device`` as for :func:`align`.
#[pyfunction]
#[pyo3(signature = (frames, weights = None, *, device = "auto"))]
pub fn rmsd_matrix<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    device: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let rot = rotator(device)?;
    let arr = coords(frames)?;
    by_dtype!(arr, T => {
        let input = arr.cast::<PyArrayDyn<T>>()?;
        let (_, n) = frames_shape(input)?;
        let w = weights_of::<T>(weights, n)?;
        let ro = input.readonly();
        let (pts, _) = ro.as_slice()?.as_chunks::<3>();
        let options = rotgpu::FitOptions::new().with_weights(w.as_deref());
        let m = crate::fork::detach(py, || rot.rmsd_matrix_with(pts, n, &options))
            .map_err(gpu_error)?;
        let f = m.frames();
        // The values handed to numpy as they are (no copy of the F² entries).
        Ok(numpy::PyArray1::from_vec(py, m.into_values()).reshape([f, f])?.into_any())
    })
}

/// RMSD of each frame to `reference` after superposition — the Dask
/// rmsds' block function (the CPU path of [`rmsd`]).
#[pyfunction]
#[pyo3(signature = (frames, reference, weights = None))]
pub fn _rmsd_to<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    rmsd_on(py, rotator("cpu")?, frames, Some(reference), weights, false)
}

/// The `(Fa, Fb)` superposed RMSDs between the frames of `a` and of `b`
/// — the Dask rmsd_matrix's block function: each frame centred once
/// ([`rotgpu::CentredSet`]), each pair scored by the subsystem's one path.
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
    let centre = |p: &[[f64; 3]]| -> Result<Vec<rotgpu::CentredSet>, rotgpu::GpuError> {
        p.par_chunks(n)
            .map(|f| rotgpu::CentredSet::new(f, None))
            .collect()
    };
    let out: Vec<f64> = crate::fork::detach(py, || {
        let (sa, sb) = (centre(pa)?, centre(pb)?);
        Ok::<_, rotgpu::GpuError>(
            (0..fa * fb)
                .into_par_iter()
                .map(|k| sa[k / fb].rmsd(&sb[k % fb]))
                .collect(),
        )
    })
    .map_err(gpu_error)?;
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

/// The benchmark's baseline for the trajectory jobs: the best of `reps`
/// wall times (seconds) of `Rotator::cpu()`'s `job` — `"align"` (in
/// place, the frames moved onto frame 0 again each time), `"align_into"`
/// (into a Rust-owned output) or `"rmsd"` — on `frames` (float32
/// `(F, N, 3)`, copied once into Rust memory), each call handed to the
/// pool as a Rust caller's would be: the Rust path with no Python in it.
#[pyfunction]
pub fn _rust_superpose_seconds(
    py: Python<'_>,
    frames: &Bound<'_, PyAny>,
    job: &str,
    reps: usize,
) -> PyResult<f64> {
    let input = typed::<f32>(frames)?;
    let (_, n) = frames_shape(&input)?;
    let mut pts: Vec<[f32; 3]> = input.readonly().as_slice()?.as_chunks::<3>().0.to_vec();
    let reference = reference_of(&input, None)?;
    let cpu = rotator("cpu")?;
    let mut out = vec![[0f32; 3]; pts.len()];
    let mut run = || -> Result<(), rotgpu::GpuError> {
        match job {
            "align" => cpu.align_trajectory(&mut pts, n, &reference).map(drop),
            "align_into" => cpu
                .align_trajectory_into(&pts, n, &reference, &mut out)
                .map(drop),
            _ => cpu.rmsd_to_reference(&pts, n, &reference).map(drop),
        }
    };
    if !matches!(job, "align" | "align_into" | "rmsd") {
        return Err(PyValueError::new_err(format!("unknown job {job:?}")));
    }
    py.detach(|| {
        let mut best = f64::INFINITY;
        for _ in 0..reps.max(1) {
            let start = std::time::Instant::now();
            crate::fork::install(&mut run).map_err(gpu_error)?;
            best = best.min(start.elapsed().as_secs_f64());
        }
        Ok(best)
    })
}
