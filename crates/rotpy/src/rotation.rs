//! `rot.Rotation`: scipy's `Rotation` over rotcore's unit quaternions.
//!
//! A single rotation or a stack of N, held as rotcore [`Quaternion`]s
//! (scalar last, like scipy). Every conversion is rotcore's; this file only
//! moves arrays and applies scipy's shape rules, messages and conventions.

use crate::array::{self, fill, map, rows, shape_text, try_map};
use crate::shape::{broadcast, dims, matrix_stack, shape_arg, stack, Pick};
use core::f64::consts::{PI, TAU};
use numpy::ndarray::IxDyn;
use numpy::{PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rand::SeedableRng;
use rotcore::{
    chordal_mean, Axis, AxisAngle, DiamondS, DiamondT, Diffractometer, EulerFrame, GibbsVector,
    Matrix3, Mrp, Pqr, Quaternion, RotationError, RotationVector, UniformSource, Vec3,
};

/// A rotation, or a stack of rotations, in three dimensions — a stand-in for
/// ``scipy.spatial.transform.Rotation``.
///
/// Conventions (scipy's): **active** rotations (``apply`` turns the vectors,
/// axes fixed); quaternions **scalar last** ``(x, y, z, w)`` unless
/// ``scalar_first=True``; ``p * q`` is the rotation that applies ``q`` first,
/// then ``p``. Build one with a ``from_*`` constructor, ``identity`` or
/// ``random`` (``Rotation(quat)`` is ``from_quat(quat)``, as in scipy).
#[pyclass(module = "rot", name = "Rotation", sequence)]
#[derive(Clone, Debug)]
pub struct Rotation {
    pub(crate) q: Vec<Quaternion<f64>>,
    /// The stack's shape, row-major over `q`; `()` for a single rotation.
    pub(crate) shape: Vec<usize>,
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

/// A three-letter sequence (after [`parse_seq`]'s checks) as the
/// Davenport factorisation about its coordinate axes.
fn euler_plan(seq: &str) -> PyResult<Davenport> {
    let (axes, frame) = parse_seq(seq)?;
    let [a, b, c] = axes[..] else {
        return Err(PyValueError::new_err(format!("Expected 3 axes, got {seq}")));
    };
    let unit = |a: Axis| {
        let mut e = [0.0; 3];
        e[a.index()] = 1.0;
        Vec3::from_array(e)
    };
    Ok(Davenport::new(
        &[unit(a), unit(b), unit(c)],
        frame == EulerFrame::Extrinsic,
    ))
}

impl Rotation {
    /// From an `(4,)`/`(N, 4)` array of scalar-last quaternions (normalised).
    pub(crate) fn from_quat_rows(quat: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_quat(quat, false)
    }

    /// A single rotation (`single`) or a 1-D stack.
    pub(crate) fn new(q: Vec<Quaternion<f64>>, single: bool) -> Self {
        let shape = if single { Vec::new() } else { vec![q.len()] };
        Self { q, shape }
    }

    /// A stack of `shape` (row-major over `q`).
    pub(crate) fn with_shape(q: Vec<Quaternion<f64>>, shape: Vec<usize>) -> Self {
        debug_assert_eq!(q.len(), shape.iter().product::<usize>());
        Self { q, shape }
    }

    /// `true` for a single rotation (shape `()`).
    pub(crate) fn is_single(&self) -> bool {
        self.shape.is_empty()
    }

    /// Result shape for per-rotation rows of `tail` dims.
    fn out_shape(&self, tail: &[usize]) -> Vec<usize> {
        let mut s = self.shape.clone();
        s.extend_from_slice(tail);
        s
    }

    /// A rot or scipy `Rotation` (anything with scipy's `as_quat`) as a
    /// rot `Rotation`.
    pub(crate) fn coerce(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(r) = obj.extract::<PyRef<'_, Rotation>>() {
            return Ok(r.clone());
        }
        if obj.hasattr("as_quat").unwrap_or(false) && obj.hasattr("single").unwrap_or(false) {
            // As `from_scipy`: its quaternions are unit, kept bit for bit.
            return Self::from_scipy(obj);
        }
        Err(PyTypeError::new_err(format!(
            "expected a Rotation (rot's or scipy's), got {}",
            obj.get_type().name()?
        )))
    }

    /// ``self * other``, or ``other * self`` when `other_left`, or
    /// ``NotImplemented`` for an operand that is no rotation: the one
    /// product behind `*` from either side.
    fn composed(&self, other: &Bound<'_, PyAny>, other_left: bool) -> PyResult<Py<PyAny>> {
        let py = other.py();
        let Ok(o) = Self::coerce(other) else {
            return Ok(py.NotImplemented());
        };
        let (left, right) = if other_left { (&o, self) } else { (self, &o) };
        let r = py.detach(|| left.zip_with(right, |a, b| a.after(b)))?;
        Ok(r.into_pyobject(py)?.into_any().unbind())
    }

    /// `f(a, b)` over the broadcast of two stacks (scipy's, i.e. numpy's,
    /// rules), shaped as the broadcast.
    fn zip_with(
        &self,
        o: &Self,
        f: impl Fn(&Quaternion<f64>, &Quaternion<f64>) -> Quaternion<f64> + Sync + Send,
    ) -> PyResult<Self> {
        // The indices and a quaternion an element.
        let (shape, pa, pb) = broadcast(&self.shape, &o.shape, "rotations", 8 + 32)?;
        let n: usize = shape.iter().product();
        let idx: Vec<usize> = (0..n).collect();
        let q = map(&idx, |&i| f(&self.q[pa.at(i)], &o.q[pb.at(i)]));
        Ok(Self::with_shape(q, shape))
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
        if self.is_single() {
            // numpy's scalar (np.float64), as scipy returns: `a[()]`.
            a.get_item(pyo3::types::PyTuple::empty(py))
        } else {
            Ok(a)
        }
    }

    fn from_quats(
        q: &[[f64; 4]],
        shape: Vec<usize>,
        f: impl Fn(&[f64; 4]) -> Result<Quaternion<f64>, RotationError> + Sync + Send,
        what: &str,
    ) -> PyResult<Self> {
        let q = try_map(q, f).map_err(|e| value_error(what, e))?;
        Ok(Self::with_shape(q, shape))
    }
}

#[pymethods]
impl Rotation {
    /// ``Rotation(quat)`` as scipy's constructor: ``from_quat(quat,
    /// scalar_first=...)`` (``normalize`` and ``copy`` are accepted; the
    /// quaternions are always normalised and copied).
    #[new]
    #[pyo3(signature = (quat, normalize = true, copy = true, *, scalar_first = false))]
    fn py_new(
        quat: &Bound<'_, PyAny>,
        normalize: bool,
        copy: bool,
        scalar_first: bool,
    ) -> PyResult<Self> {
        let _ = (normalize, copy);
        Self::from_quat(quat, scalar_first)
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
        let (q, shape) = stack::<4>(quat, "quat")?;
        let q = &*q;
        Self::from_quats(
            q,
            shape,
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
    pub(crate) fn from_matrix(matrix: &Bound<'_, PyAny>, assume_valid: bool) -> PyResult<Self> {
        let _ = assume_valid;
        let (m, shape) = matrix_stack(matrix, "matrix")?;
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
                // Orthogonal only to scipy's 1e-5: the quaternion is
                // rescaled to unit.
                Quaternion::from_orthonormal_matrix(&m).renormalized()
            } else {
                rotcore::nearest_rotation_quaternion(&m)
            })
        })
        .map_err(|(i, e)| PyValueError::new_err(format!("Rotation matrix {i} {e}.")))?;
        Ok(Self::with_shape(q, shape))
    }

    /// Initialise from rotation vectors θ·axis, ``(3,)`` or ``(N, 3)``
    /// (radians, or degrees with ``degrees=True``).
    #[staticmethod]
    #[pyo3(signature = (rotvec, degrees = false))]
    fn from_rotvec(rotvec: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Self> {
        let (v, shape) = stack::<3>(rotvec, "rotvec")?;
        let v = &*v;
        let k = unit(degrees);
        let q = try_map(v, |a| {
            Ok(RotationVector::try_new(Vec3::new(a[0] * k, a[1] * k, a[2] * k))?.to_quaternion())
        })
        .map_err(|e| value_error("Invalid rotation vector", e))?;
        Ok(Self::with_shape(q, shape))
    }

    /// Initialise from modified Rodrigues parameters ``axis·tan(θ/4)``,
    /// ``(3,)`` or ``(N, 3)``.
    #[staticmethod]
    fn from_mrp(mrp: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, shape) = stack::<3>(mrp, "mrp")?;
        let v = &*v;
        let q = try_map(v, |a| Ok(Mrp::try_new(v3(*a))?.to_quaternion()))
            .map_err(|e| value_error("Invalid MRP", e))?;
        Ok(Self::with_shape(q, shape))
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
        let out: Vec<usize> = match shape.split_last() {
            None if n == 1 => Vec::new(),
            Some((&k, head)) if k == n => head.to_vec(),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "Expected `angles` to have shape (..., {n}) for seq {seq:?}, got {}.",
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
        Ok(Self::with_shape(q, out))
    }

    // ---- Davenport angles (scipy) ------------------------------------------

    /// Initialise from Davenport angles about arbitrary ``axes``.
    ///
    /// ``axes``: ``(3,)`` or ``(k, 3)`` with k = 1..3 (normalised here); the
    /// second axis must be orthogonal to the first and third. ``order``:
    /// ``"extrinsic"``/``"e"`` (fixed axes, ``axes[0]`` applied first) or
    /// ``"intrinsic"``/``"i"`` (moving axes). ``angles``: ``(k,)`` or
    /// ``(N, k)`` (a float for one axis).
    #[staticmethod]
    #[pyo3(signature = (axes, order, angles, degrees = false))]
    fn from_davenport(
        axes: &Bound<'_, PyAny>,
        order: &str,
        angles: &Bound<'_, PyAny>,
        degrees: bool,
    ) -> PyResult<Self> {
        let extrinsic = parse_order(order)?;
        let (sets, k, ashape) = davenport_axes(axes, false)?;
        let a = array::f64_array(angles)?;
        let shape = a.shape().to_vec();
        let head: Vec<usize> = match shape.split_last() {
            None if k == 1 => Vec::new(),
            Some((&n, head)) if n == k => head.to_vec(),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "Expected `angles` to have shape (..., {k}) for {k} axes, got {}.",
                    shape_text(&shape)
                )))
            }
        };
        // One axis set per rotation (numpy's broadcasting) or one for all.
        let (out, pa, pr) = broadcast(&ashape, &head, "axis sets", 8 + 32)?;
        let u = unit(degrees);
        let rows: Vec<&[f64]> = a.as_slice()?.chunks_exact(k).collect();
        let idx: Vec<usize> = (0..out.iter().product()).collect();
        let q = try_map(&idx, |&i| {
            let (r, axes) = (rows[pr.at(i)], &sets[pa.at(i)]);
            if r.iter().any(|x| !x.is_finite()) {
                return Err(RotationError::NonFinite { what: "angles" });
            }
            let mut q = Quaternion::IDENTITY;
            let mut step =
                |i: usize| q = Quaternion::from_axis_angle_unchecked(axes[i], r[i] * u) * q;
            if extrinsic {
                (0..k).for_each(&mut step);
            } else {
                (0..k).rev().for_each(&mut step);
            }
            Ok(q)
        })
        .map_err(|e| value_error("Invalid Davenport angles", e))?;
        Ok(Self::with_shape(q, out))
    }

    /// Davenport angles about three ``axes`` (rules as ``from_davenport``),
    /// with scipy's choice of solution: the middle angle in
    /// ``[-λ, π - λ]`` (λ the angle from the first to the third axis about
    /// the second; mirrored for λ < 0) and scipy's gimbal-lock convention.
    #[pyo3(signature = (axes, order, degrees = false, *, suppress_warnings = false, return_lock = false))]
    fn as_davenport<'py>(
        &self,
        py: Python<'py>,
        axes: &Bound<'py, PyAny>,
        order: &str,
        degrees: bool,
        suppress_warnings: bool,
        return_lock: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let extrinsic = parse_order(order)?;
        let (sets, _, shape) = davenport_axes(axes, true)?;
        let plans: Vec<Davenport> = sets
            .iter()
            .map(|a| Davenport::new(&[a[0], a[1], a[2]], extrinsic))
            .collect();
        self.davenport_angles(py, &plans, &shape, degrees, suppress_warnings, return_lock)
    }

    // ---- sampling, means, alignment (rotcore) -------------------------------

    /// Uniformly distributed random rotation(s): ``num=None`` gives one,
    /// an int a stack. ``rng`` is a ``numpy.random.Generator``, a seed, or
    /// ``None`` (fresh entropy); ``random_state`` is scipy's old name for it.
    /// One 64-bit seed is drawn from ``rng``; the rotations come from
    /// xoshiro256++ streams seeded by it (one per block of 16384, so the
    /// stack does not depend on the number of cores), by Marsaglia's
    /// method (points in two discs, no trigonometry). A seed reproduces a
    /// stack here, but not scipy's stack for the same seed (scipy draws
    /// four normals from ``rng`` itself).
    #[staticmethod]
    #[pyo3(signature = (num = None, rng = None, *, shape = None, random_state = None))]
    fn random(
        py: Python<'_>,
        num: Option<i64>,
        rng: Option<&Bound<'_, PyAny>>,
        shape: Option<&Bound<'_, PyAny>>,
        random_state: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let np = py.import("numpy")?;
        if rng.is_some_and(|g| !g.is_none()) && random_state.is_some_and(|g| !g.is_none()) {
            // scipy's refusal: one seed, not two that may disagree.
            return Err(PyTypeError::new_err(
                "random() got both `rng` and `random_state` (scipy's old name for it); \
                 specify one",
            ));
        }
        let src = rng.or(random_state).filter(|g| !g.is_none());
        let gen = match src {
            Some(g) if g.hasattr("random")? && !g.is_instance_of::<pyo3::types::PyInt>() => {
                g.clone()
            }
            Some(seed) => np.getattr("random")?.call_method1("default_rng", (seed,))?,
            None => np.getattr("random")?.call_method0("default_rng")?,
        };
        let shape = num_or_shape(num, shape)?;
        // Two uniforms (53 random bits each, `random` of a Generator or a
        // RandomState) make the seed.
        let u: [f64; 2] = gen.call_method1("random", (2,))?.extract()?;
        let bits = |x: f64| (x * (1u64 << 53) as f64) as u64;
        let seed = (bits(u[0]) << 11) ^ bits(u[1]);
        let mut q = crate::shape::filled(&shape, Quaternion::IDENTITY, "rotations")?;
        array::for_blocks(py, &mut q, RANDOM_BLOCK, |k, block| {
            let stream = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed ^ k as u64);
            let mut src = rotcore::RandSource(stream);
            for r in block {
                *r = marsaglia(&mut src);
            }
        });
        Ok(Self::with_shape(q, shape))
    }

    /// The chordal L2 mean (scipy's: the rotation minimising
    /// ``Σ wᵢ ‖R - Rᵢ‖_F²``), weights optional and non-negative. A mean that
    /// is not unique (e.g. the identity and a half-turn) is a ``ValueError``.
    #[pyo3(signature = (weights = None, axis = None))]
    fn mean(
        &self,
        py: Python<'_>,
        weights: Option<&Bound<'_, PyAny>>,
        axis: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let w = match weights.filter(|w| !w.is_none()) {
            Some(w) => {
                let a = array::f64_array(w)?;
                if a.shape() != self.shape.as_slice() && !(self.is_single() && a.shape() == [1]) {
                    return Err(PyValueError::new_err(format!(
                        "Expected `weights` to have shape {}, got {}.",
                        shape_text(&self.shape),
                        shape_text(a.shape())
                    )));
                }
                Some(a.as_slice()?.to_vec())
            }
            None => None,
        };
        let mean_error = |e: rotcore::MeanError| PyValueError::new_err(e.to_string());
        if axis.is_none_or(|a| a.is_none()) || self.is_single() {
            // All rotations: straight from the stack, nothing gathered.
            let m = chordal_mean(&self.q, w.as_deref()).map_err(mean_error)?;
            return Ok(Self::new(vec![m.rotation], true));
        }
        // Groups of rotations to average (numpy's reduction over `axis`).
        let (groups, shape) = reduction_groups(py, &self.shape, axis)?;
        let means = try_map(&groups, |g| {
            let q: Vec<Quaternion<f64>> = g.iter().map(|&i| self.q[i]).collect();
            let wg: Option<Vec<f64>> = w.as_ref().map(|w| g.iter().map(|&i| w[i]).collect());
            chordal_mean(&q, wg.as_deref()).map(|m| m.rotation)
        })
        .map_err(|(_, e)| mean_error(e))?;
        Ok(Self::with_shape(means, shape))
    }

    /// The rotation ``C`` best taking ``b`` onto ``a`` (``a ≈ C b``, Wahba's
    /// problem, minimising ``½ Σ wᵢ ‖aᵢ − C bᵢ‖²`` with the vectors as given,
    /// as scipy), and the root sum of squared distances ``rssd``.
    /// One weight may be ``inf`` (a primary vector, aligned exactly). With
    /// ``return_sensitivity=True`` also scipy's 3×3 sensitivity matrix.
    #[staticmethod]
    #[pyo3(signature = (a, b, weights = None, return_sensitivity = false))]
    fn align_vectors<'py>(
        py: Python<'py>,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        weights: Option<&Bound<'py, PyAny>>,
        return_sensitivity: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (a, _) = rows::<3>(a, "a")?;
        let (b, _) = rows::<3>(b, "b")?;
        if a.len() != b.len() {
            return Err(PyValueError::new_err(format!(
                "Expected inputs `a` and `b` to have same shapes, got ({}, 3) and ({}, 3).",
                a.len(),
                b.len()
            )));
        }
        let w: Vec<f64> = match weights {
            Some(w) => {
                let w = array::f64_array(w)?;
                if w.shape().len() != 1 {
                    return Err(PyValueError::new_err(format!(
                        "Expected `weights` to be 1 dimensional, got shape {}.",
                        shape_text(w.shape())
                    )));
                }
                w.as_slice()?.to_vec()
            }
            None => vec![1.0; a.len()],
        };
        if w.len() != a.len() {
            return Err(PyValueError::new_err(format!(
                "Expected `weights` to have shape ({},), got ({},).",
                a.len(),
                w.len()
            )));
        }
        // scipy fits the vectors as given (lengths count): rotcore fits
        // directions, so each pair's weight carries |a||b|, which gives the
        // same maximiser of Σ wᵢ aᵢ·C bᵢ. Zero vectors drop out of the fit.
        let mut va = Vec::with_capacity(a.len());
        let mut vb = Vec::with_capacity(a.len());
        let mut wd = Vec::with_capacity(a.len());
        for ((p, q), wi) in a.iter().zip(&b).zip(&w) {
            let (p, q) = (v3(*p), v3(*q));
            let scale = p.norm() * q.norm();
            if scale > 0.0 || !scale.is_finite() {
                va.push(p);
                vb.push(q);
                wd.push(if wi.is_infinite() { *wi } else { wi * scale });
            }
        }
        // One pair leaves a turn about it free: scipy takes the shortest
        // arc, rotcore's primary-vector path.
        if wd.len() == 1 {
            wd[0] = f64::INFINITY;
        }
        let fit = rotcore::align_vectors(&va, &vb, Some(&wd))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        // scipy's rssd: √(Σ wᵢ ‖aᵢ − C bᵢ‖²) over the finite weights.
        let m = fit.rotation.to_matrix();
        let rss: f64 = a
            .iter()
            .zip(&b)
            .zip(&w)
            .filter(|(_, wi)| wi.is_finite())
            .map(|((p, q), wi)| wi * (v3(*p) - m.mul_vec(v3(*q))).norm_squared())
            .sum();
        let rssd = rss.max(0.0).sqrt();
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let sens_scale = mean(&w) / mean(&wd);
        let r = Bound::new(py, Self::new(vec![fit.rotation], true))?.into_any();
        let rssd = rssd.into_pyobject(py)?.into_any();
        if !return_sensitivity {
            return PyTuple::new(py, [r, rssd]);
        }
        let Some(s) = fit.sensitivity else {
            return Err(PyValueError::new_err(
                "the sensitivity matrix is undefined: the vectors are all parallel, or a \
                 primary (infinite-weight) vector was given",
            ));
        };
        let m = s.scale(sens_scale).m;
        let sens = fill(py, &[3, 3], |_| {
            [
                m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
            ]
        })?;
        PyTuple::new(py, [r, rssd, sens])
    }

    // ---- forms scipy lacks (rotcore) ----------------------------------------

    /// Initialise from rotation (Gibbs) vectors ``r = axis·tan(θ/2)``,
    /// ``(3,)`` or ``(N, 3)`` (ITC B §3.3.1.2; half-turns are not
    /// representable).
    #[staticmethod]
    fn from_gibbs(gibbs: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, shape) = stack::<3>(gibbs, "gibbs")?;
        let v = &*v;
        let q = try_map(v, |a| Ok(GibbsVector::try_new(v3(*a))?.to_quaternion()))
            .map_err(|e| value_error("Invalid Gibbs vector", e))?;
        Ok(Self::with_shape(q, shape))
    }

    /// Rotation (Gibbs) vectors ``axis·tan(θ/2)``; a half-turn (θ = π) has
    /// none and is a ``ValueError`` naming its index and axis.
    fn as_gibbs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = try_map(&self.q, |q| {
            GibbsVector::try_from_quaternion(q).map(|g| g.vector().to_array())
        })
        .map_err(|e| value_error("No Gibbs vector", e))?;
        fill(py, &self.out_shape(&[3]), |i| g[i])
    }

    /// Initialise from an axis (``(3,)`` or ``(N, 3)``, normalised here) and
    /// an angle (float or ``(N,)``), right-hand rule.
    #[staticmethod]
    #[pyo3(signature = (axis, angle, degrees = false))]
    fn from_axis_angle(
        axis: &Bound<'_, PyAny>,
        angle: &Bound<'_, PyAny>,
        degrees: bool,
    ) -> PyResult<Self> {
        let (ax, sa) = stack::<3>(axis, "axis")?;
        let ax = &*ax;
        let ang = array::f64_array(angle)?;
        let sb = ang.shape().to_vec();
        let ang = ang.as_slice()?.to_vec();
        let (shape, pa, pb) = broadcast(&sa, &sb, "axes", 8 + 32)?;
        let u = unit(degrees);
        let idx: Vec<usize> = (0..shape.iter().product()).collect();
        let q = try_map(&idx, |&i| {
            Ok(
                AxisAngle::try_from_unnormalized(v3(ax[pa.at(i)]), ang[pb.at(i)] * u)?
                    .to_quaternion(),
            )
        })
        .map_err(|e| value_error("Invalid axis-angle", e))?;
        Ok(Self::with_shape(q, shape))
    }

    /// ``(axis, angle)``: unit axes ``(3,)``/``(N, 3)`` and angles in
    /// [0, π] (float or ``(N,)``). The identity has axis ``(0, 0, 1)``.
    #[pyo3(signature = (degrees = false))]
    fn as_axis_angle<'py>(&self, py: Python<'py>, degrees: bool) -> PyResult<Bound<'py, PyTuple>> {
        let k = 1.0 / unit(degrees);
        let aa = map(&self.q, |q| AxisAngle::from_quaternion(&q.canonical()));
        let axis = fill(py, &self.out_shape(&[3]), |i| aa[i].axis().to_array())?;
        let angle = self.per_rotation_scalar(py, |q| {
            AxisAngle::from_quaternion(&q.canonical()).angle() * k
        })?;
        PyTuple::new(py, [axis, angle])
    }

    /// Initialise from four-circle diffractometer angles ``(ω, χ, φ)``,
    /// ``(3,)`` or ``(N, 3)``: ``R = Rz(-ω) Ry(χ) Rz(-φ)`` (φ nearest the
    /// crystal, applied first; ITC B §3.3.1.2).
    #[staticmethod]
    #[pyo3(signature = (angles, degrees = false))]
    fn from_diffractometer(angles: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Self> {
        let (a, shape) = stack::<3>(angles, "angles")?;
        let a = &*a;
        let u = unit(degrees);
        let q = try_map(a, |a| {
            Ok(Diffractometer::try_new(a[0] * u, a[1] * u, a[2] * u)?.to_quaternion())
        })
        .map_err(|e| value_error("Invalid diffractometer angles", e))?;
        Ok(Self::with_shape(q, shape))
    }

    /// Diffractometer angles ``(ω, χ, φ)`` with χ in [0, π]; at χ = 0 or π
    /// φ is set to 0 (only ω ± φ is determinate; ``return_lock=True``
    /// returns ``(angles, locked)`` as ``as_euler`` does).
    #[pyo3(signature = (degrees = false, *, return_lock = false))]
    fn as_diffractometer<'py>(
        &self,
        py: Python<'py>,
        degrees: bool,
        return_lock: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = 1.0 / unit(degrees);
        let f = map(&self.q, |q| Diffractometer::factorize(&q.to_rotation()));
        let angles = fill(py, &self.out_shape(&[3]), |i| {
            let d = f[i].angles;
            [d.omega * k, d.chi * k, d.phi * k]
        })?;
        let locked: Vec<bool> = f.iter().map(|x| x.gimbal_lock.is_some()).collect();
        self.finish_angles(py, angles, locked, &self.shape, true, return_lock)
    }

    /// The diagonal form ``(p, q, r)``: the diagonal of the matrix, with the
    /// signs of ``(P, Q, R, S)`` (S ≥ 0) that fix the rotation, as
    /// ``(pqr, signs)``: ``(3,)``/``(N, 3)`` and ``(4,)``/``(N, 4)`` of ±1.
    fn as_pqr<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = map(&self.q, Pqr::from_quaternion);
        let d = fill(py, &self.out_shape(&[3]), |i| f[i].diagonal().to_array())?;
        let s = fill(py, &self.out_shape(&[4]), |i| {
            f[i].signs().map(|s| s.value::<f64>())
        })?;
        PyTuple::new(py, [d, s])
    }

    /// Diamond's S matrices (4×4, orthogonal, det -1, ``S @ S`` =
    /// ``diag(R, 1)``), ``(4, 4)`` or ``(N, 4, 4)``.
    fn as_diamond_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_rotation(py, &[4, 4], |q| {
            flat4(&DiamondS::from_quaternion(*q).matrix().m)
        })
    }

    /// Diamond's T matrices (4×4, orthogonal, det +1, ``T(q) p = q·p``),
    /// ``(4, 4)`` or ``(N, 4, 4)``.
    fn as_diamond_t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_rotation(py, &[4, 4], |q| {
            flat4(&DiamondT::from_quaternion(*q).matrix().m)
        })
    }

    /// The identity rotation (``num=None``), a stack of ``num`` of them, or
    /// of ``shape``.
    #[staticmethod]
    #[pyo3(signature = (num = None, *, shape = None))]
    pub(crate) fn identity(num: Option<i64>, shape: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let shape = num_or_shape(num, shape)?;
        let q = crate::shape::filled(&shape, Quaternion::IDENTITY, "rotations")?;
        Ok(Self::with_shape(q, shape))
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
        if !canonical && !scalar_first {
            // rotcore's layout is scipy's (x, y, z, w): one copy.
            let flat: &[f64] = bytemuck::cast_slice(&self.q);
            return array::copy_out(py, &self.out_shape(&[4]), flat);
        }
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
        let plan = euler_plan(seq)?;
        self.davenport_angles(py, &[plan], &[], degrees, suppress_warnings, return_lock)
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
        // scipy's message for a wrong shape; a conversion error as it is.
        let a = array::f64_array(vectors)?;
        let given = shape_text(a.shape());
        let (v, vshape) = crate::shape::stack_of::<3>(a, "vectors").map_err(|_| {
            PyValueError::new_err(format!("Expected input of shape (..., 3), got {given}."))
        })?;
        let v = &*v;
        // A vector out an element.
        let (shape, pr, pv) = broadcast(&self.shape, &vshape, "rotations", 24)?;
        let n: usize = shape.iter().product();
        let mut out = shape;
        out.push(3);
        let turn = |q: &Quaternion<f64>| if inverse { q.inverse() } else { *q };
        if 2 * self.q.len() > n {
            // About one vector per rotation: the quaternion sandwich, in
            // the same pass (no matrices kept).
            let q = &self.q;
            return fill(py, &out, |i| {
                turn(&q[pr.at(i)]).rotate(v3(v[pv.at(i)])).to_array()
            });
        }
        // One matrix per rotation: cheaper than the quaternion sandwich
        // when a rotation meets several vectors.
        if let ([q], Pick::Same) = (&self.q[..], &pv) {
            // One rotation, the vectors in order: a loop over the rows.
            let m = turn(q).to_matrix();
            return array::fill_map(py, &out, v, |x| m.mul_vec(v3(*x)).to_array());
        }
        let m = map(&self.q, |q| turn(q).to_matrix());
        fill(py, &out, |i| {
            m[pr.at(i)].mul_vec(v3(v[pv.at(i)])).to_array()
        })
    }

    /// A ``scipy.spatial.transform.Rotation`` (or anything with its
    /// ``as_quat``) as a rot ``Rotation``, quaternions bit for bit.
    #[staticmethod]
    fn from_scipy(rotation: &Bound<'_, PyAny>) -> PyResult<Self> {
        let q = rotation.call_method0("as_quat")?;
        let single = rotation.getattr("single")?.extract::<bool>()?;
        _rotation_from_state(&q, single)
    }

    /// The same rotation(s) as a ``scipy.spatial.transform.Rotation``,
    /// quaternions bit for bit (scipy is imported only here).
    fn to_scipy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let cls = py.import("scipy.spatial.transform")?.getattr("Rotation")?;
        let kw = pyo3::types::PyDict::new(py);
        kw.set_item("normalize", false)?;
        cls.call((self.as_quat(py, false, false)?,), Some(&kw))
    }

    /// scipy's rotation group ``group``: ``"I"``, ``"O"``, ``"T"``,
    /// ``"Cn"`` or ``"Dn"`` (n ≥ 1; the n-fold axis is ``axis``).
    #[staticmethod]
    #[pyo3(signature = (group, axis = "Z"))]
    fn create_group(group: &str, axis: &str) -> PyResult<Self> {
        Ok(Self::new(crate::groups::group(group, axis)?, false))
    }

    /// Reduces each rotation ``p`` by the groups ``left`` and ``right``
    /// (stacks, either may be None): the smallest-angle ``l * p * r``;
    /// with ``return_indices`` also the indices of ``l`` and ``r`` (None
    /// for a missing side).
    #[pyo3(signature = (left = None, right = None, return_indices = false))]
    fn reduce<'py>(
        &self,
        py: Python<'py>,
        left: Option<&Bound<'py, PyAny>>,
        right: Option<&Bound<'py, PyAny>>,
        return_indices: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let side = |s: Option<&Bound<'py, PyAny>>| -> PyResult<Option<Vec<Quaternion<f64>>>> {
            match s.filter(|s| !s.is_none()) {
                Some(s) => {
                    let r = Self::coerce(s)?;
                    if r.q.is_empty() {
                        return Err(PyValueError::new_err("cannot reduce by an empty group"));
                    }
                    Ok(Some(r.q))
                }
                None => Ok(None),
            }
        };
        let (l, r) = (side(left)?, side(right)?);
        let one = [Quaternion::IDENTITY];
        let (ls, rs) = (l.as_deref().unwrap_or(&one), r.as_deref().unwrap_or(&one));
        let red = map(&self.q, |p| crate::groups::reduce(p, ls, rs));
        let rot = Bound::new(
            py,
            Self::with_shape(red.iter().map(|x| x.0).collect(), self.shape.clone()),
        )?
        .into_any();
        if !return_indices {
            return Ok(rot);
        }
        let idx = |present: bool,
                   k: fn(&(Quaternion<f64>, usize, usize)) -> usize|
         -> PyResult<Bound<'py, PyAny>> {
            if !present {
                return Ok(py.None().into_bound(py));
            }
            // Shape (1,) for a single rotation too, as scipy returns.
            let v: Vec<i64> = red.iter().map(|x| k(x) as i64).collect();
            Ok(numpy::PyArray1::from_vec(py, v).into_any())
        };
        let li = idx(l.is_some(), |x| x.1)?;
        let ri = idx(r.is_some(), |x| x.2)?;
        Ok(PyTuple::new(py, [rot, li, ri])?.into_any())
    }

    /// The inverse rotation(s).
    fn inv(&self) -> Self {
        Self::with_shape(map(&self.q, Quaternion::inverse), self.shape.clone())
    }

    /// ``p * q``: the rotation that applies ``q`` first, then ``p`` (scipy's
    /// order, the matrix product ``P Q``). Stacks broadcast (1 stretches).
    fn __mul__(&self, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.composed(other, false)
    }

    /// ``other * self`` with a scipy Rotation on the left (scipy's
    /// ``__mul__`` declines rot's): ``self`` first, then ``other``, as a
    /// rot Rotation, as ``self * other`` is.
    fn __rmul__(&self, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.composed(other, true)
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
        if !n.is_finite() {
            return Err(PyValueError::new_err(format!(
                "the exponent {n} is not finite"
            )));
        }
        let q = map(&self.q, |q| q.powf(n));
        Ok(Self::with_shape(q, self.shape.clone()))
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
        other: &Bound<'py, PyAny>,
        atol: Option<f64>,
        degrees: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let other = Self::coerce(other)?;
        let tol = atol.map_or(1e-8, |t| t * unit(degrees));
        // A bool out an element.
        let (shape, pa, pb) = broadcast(&self.shape, &other.shape, "rotations", 1)?;
        let n: usize = shape.iter().product();
        let eq: Vec<bool> = (0..n)
            .map(|i| self.q[pa.at(i)].angle_to(&other.q[pb.at(i)]) < tol)
            .collect();
        bools(py, eq, &shape)
    }

    /// Always ``True`` (scipy's: a rotation, or a stack, even empty, is a value).
    fn __bool__(&self) -> bool {
        true
    }

    /// ``True`` for a single rotation, ``False`` for a stack (even of one).
    #[getter]
    fn single(&self) -> bool {
        self.is_single()
    }

    /// ``()`` for a single rotation, the stack's shape otherwise.
    #[getter]
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.shape)
    }

    /// The rotations along the first axis (scipy's iteration).
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if self.is_single() {
            return Err(PyTypeError::new_err("Single rotation is not iterable."));
        }
        let items = crate::shape::first_axis(&self.q, &self.shape)
            .into_iter()
            .map(|(q, s)| Bound::new(py, Self::with_shape(q, s)))
            .collect::<PyResult<Vec<_>>>()?;
        pyo3::types::PyList::new(py, items)?
            .try_iter()
            .map(Bound::into_any)
    }

    fn __len__(&self) -> PyResult<usize> {
        self.shape
            .first()
            .copied()
            .ok_or_else(|| PyTypeError::new_err("Single rotation has no len()."))
    }

    /// numpy's indexing on the stack: an int, a slice, an int array, a
    /// bool mask, a tuple, ``...`` or ``None``.
    fn __getitem__(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        if self.is_single() {
            return Err(PyTypeError::new_err(
                "Single rotation is not subscriptable.",
            ));
        }
        let (idx, shape) = self.indices(py, index)?;
        Ok(Self::with_shape(
            idx.iter().map(|&i| self.q[i]).collect(),
            shape,
        ))
    }

    /// Replaces the rotations at ``index`` with ``value`` (broadcast);
    /// ``value`` may be this very object (``r[:] = r``).
    fn __setitem__(
        slf: &Bound<'_, Self>,
        index: &Bound<'_, PyAny>,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let value = Self::coerce(value)?;
        let py = slf.py();
        let (idx, shape) = {
            let me = slf.borrow();
            if me.is_single() {
                return Err(PyTypeError::new_err(
                    "Single rotation is not subscriptable.",
                ));
            }
            me.indices(py, index)?
        };
        let mut me = slf.borrow_mut();
        crate::shape::assign(&mut me.q, &idx, &shape, &value.q, &value.shape)
    }

    /// Joins rotations along the first axis (singles count as one); a
    /// lone ``Rotation`` is copied.
    #[staticmethod]
    fn concatenate(rotations: &Bound<'_, PyAny>) -> PyResult<Self> {
        if rotations.is_instance_of::<Rotation>() {
            return Self::coerce(rotations);
        }
        let parts = rotations.try_iter()?.map(|r| {
            let r = Self::coerce(&r?)
                .map_err(|_| PyTypeError::new_err("input must contain Rotation objects only"))?;
            Ok((r.q, r.shape))
        });
        let (q, shape) = crate::shape::concat(parts, "rotations")?;
        Ok(Self::with_shape(q, shape))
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
                    [q, self.is_single().into_pyobject(py)?.to_owned().into_any()],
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
    /// `as_euler` and `as_davenport`: the angles of every rotation by
    /// `plans` (a stack of `shape`, broadcast against the rotations'), in
    /// one pass with the lock flags.
    fn davenport_angles<'py>(
        &self,
        py: Python<'py>,
        plans: &[Davenport],
        shape: &[usize],
        degrees: bool,
        suppress_warnings: bool,
        return_lock: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = 1.0 / unit(degrees);
        // Three angles and a lock flag out an element.
        let (out, pq, pp) = broadcast(&self.shape, shape, "rotations", 24 + 1)?;
        let q = &self.q;
        let mut rows = out.clone();
        rows.push(3);
        let (angles, locked) = array::fill_with(py, &rows, |i| {
            let (a, lock) = plans[pp.at(i)].angles(&q[pq.at(i)]);
            (a.map(|a| a * k), lock)
        })?;
        self.finish_angles(py, angles, locked, &out, suppress_warnings, return_lock)
    }

    /// Angles out: with `return_lock`, `(angles, locked)`; otherwise scipy's
    /// gimbal-lock warning unless suppressed.
    fn finish_angles<'py>(
        &self,
        py: Python<'py>,
        angles: Bound<'py, PyAny>,
        locked: Vec<bool>,
        shape: &[usize],
        suppress_warnings: bool,
        return_lock: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        if return_lock {
            let lock = bools(py, locked, shape)?;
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
                    3,
                ),
            )?;
        }
        Ok(angles)
    }

    /// The flat indices numpy's indexing selects, and their shape.
    fn indices(
        &self,
        py: Python<'_>,
        index: &Bound<'_, PyAny>,
    ) -> PyResult<(Vec<usize>, Vec<usize>)> {
        crate::shape::indices(py, &self.shape, index)
    }
}

/// A uniform random rotation by Marsaglia's method (1972) for the unit
/// 3-sphere, without trigonometry (Shoemake's, rotcore's
/// `Quaternion::random`, spends most of its time in two `sin_cos`): a
/// point `(a, b)` uniform in the unit disc (s = a² + b² < 1) and another
/// `(c, d)` (t < 1), by rejection; then `(a, b, c k, d k)` with
/// `k = √((1 − s)/t)` is uniform on S³ (|q|² = s + (1 − s) = 1).
fn marsaglia(src: &mut impl UniformSource<f64>) -> Quaternion<f64> {
    let mut disc = || loop {
        let a = 2.0 * src.next_uniform() - 1.0;
        let b = 2.0 * src.next_uniform() - 1.0;
        let s = a * a + b * b;
        // s = 0 is excluded too: t divides below.
        if s < 1.0 && s > 0.0 {
            return (a, b, s);
        }
    };
    let (a, b, s) = disc();
    let (c, d, t) = disc();
    let k = ((1.0 - s) / t).sqrt();
    // Unit to rounding: rotcore's checked constructor keeps it as it is
    // (or rescales it; it cannot fail, every component is finite).
    Quaternion::try_new(a, b, c * k, d * k).unwrap_or(Quaternion::IDENTITY)
}

/// Rotations per random stream of [`Rotation::random`] (fixed: the stack
/// for a seed is the same on any number of cores).
const RANDOM_BLOCK: usize = 1 << 14;

/// `shape` from scipy's `num` (an int: a 1-D stack) or `shape` (an int or
/// a tuple); neither: a single element.
fn num_or_shape(num: Option<i64>, shape: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
    let shape = match (num, shape.filter(|s| !s.is_none())) {
        (Some(_), Some(_)) => Err(PyValueError::new_err(
            "Only one of `num` or `shape` can be specified.",
        )),
        (Some(n), None) => dims(&[n]),
        (None, Some(s)) => shape_arg(s),
        (None, None) => Ok(Vec::new()),
    }?;
    // 32 bytes a rotation must be addressable.
    shape
        .iter()
        .try_fold(32usize, |a, &b| a.checked_mul(b))
        .filter(|&b| isize::try_from(b).is_ok())
        .ok_or_else(|| PyValueError::new_err(format!("shape {shape:?} is too large")))?;
    Ok(shape)
}

/// Booleans shaped as `shape`: a Python bool for `()`, else an array.
fn bools<'py>(py: Python<'py>, v: Vec<bool>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    if shape.is_empty() {
        return Ok(v[0].into_pyobject(py)?.to_owned().into_any());
    }
    Ok(numpy::PyArray1::from_vec(py, v)
        .reshape(IxDyn(shape))?
        .into_any())
}

/// The flat-index groups a reduction over `axis` (None: all axes; an int
/// or a tuple, negatives counted from the end) averages, and the shape of
/// the result (numpy's).
fn reduction_groups(
    py: Python<'_>,
    shape: &[usize],
    axis: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Vec<Vec<usize>>, Vec<usize>)> {
    let n: usize = shape.iter().product();
    let axis = axis.filter(|a| !a.is_none());
    let Some(axis) = axis.filter(|_| !shape.is_empty()) else {
        return Ok((vec![(0..n).collect()], Vec::new()));
    };
    let nd = shape.len() as i64;
    let axes: Vec<i64> = match axis.extract::<i64>() {
        Ok(a) => vec![a],
        Err(_) => axis.extract()?,
    };
    let mut red = Vec::new();
    for a in axes {
        let b = if a < 0 { a + nd } else { a };
        if !(0..nd).contains(&b) || red.contains(&(b as usize)) {
            return Err(PyValueError::new_err(format!(
                "axis {a} is out of bounds or repeated for a stack of {nd} dimensions"
            )));
        }
        red.push(b as usize);
    }
    let keep: Vec<usize> = (0..shape.len()).filter(|d| !red.contains(d)).collect();
    let np = py.import("numpy")?;
    let idx = np
        .call_method1("arange", (n,))?
        .call_method1("reshape", (PyTuple::new(py, shape)?,))?
        .call_method1(
            "transpose",
            (PyTuple::new(py, [keep.clone(), red.clone()].concat())?,),
        )?;
    let out: Vec<usize> = keep.iter().map(|&d| shape[d]).collect();
    let m: usize = red.iter().map(|&d| shape[d]).product();
    let flat: PyReadonlyArrayDyn<'_, i64> = np
        .call_method1("ascontiguousarray", (idx, "int64"))?
        .extract()?;
    let flat: Vec<usize> = flat.as_slice()?.iter().map(|&i| i as usize).collect();
    let groups = if m == 0 {
        vec![Vec::new(); out.iter().product()]
    } else {
        flat.chunks(m).map(<[usize]>::to_vec).collect()
    };
    Ok((groups, out))
}

/// Row-major 16 values of a 4×4 matrix.
fn flat4(m: &[[f64; 4]; 4]) -> [f64; 16] {
    let mut out = [0.0; 16];
    for (o, v) in out.iter_mut().zip(m.iter().flatten()) {
        *o = *v;
    }
    out
}

/// scipy's `order` argument: `true` for extrinsic.
fn parse_order(order: &str) -> PyResult<bool> {
    match order {
        "e" | "extrinsic" => Ok(true),
        "i" | "intrinsic" => Ok(false),
        _ => Err(PyValueError::new_err(format!(
            "order should be 'e'/'extrinsic' for extrinsic sequences or 'i'/'intrinsic' for \
             intrinsic sequences, got {order}"
        ))),
    }
}

/// Davenport axis sets, k axes each, and the sets' stack shape.
type AxisSets = (Vec<Vec<Vec3<f64>>>, usize, Vec<usize>);

/// Davenport axes: `(3,)` (one axis), `(k, 3)`, or `(..., k, 3)` (a set
/// per rotation of a stack, broadcast as numpy does), k ≤ 3 (exactly 3
/// with `three`), normalised; consecutive axes orthogonal (scipy's rule,
/// to 1e-7). Returns the sets, k and the sets' stack shape.
fn davenport_axes(axes: &Bound<'_, PyAny>, three: bool) -> PyResult<AxisSets> {
    let a = array::f64_array(axes)?;
    let shape = a.shape().to_vec();
    let (k, head) = match shape.as_slice() {
        [3] => (1, &[][..]),
        [rest @ .., k, 3] => (*k, rest),
        _ => (0, &[][..]),
    };
    if k == 0 || k > 3 || (three && k != 3) {
        return Err(PyValueError::new_err(format!(
            "Expected `axes` to have shape {}, got {}.",
            if three {
                "(..., 3, 3)"
            } else {
                "(3,) or (..., k, 3) with k = 1, 2 or 3"
            },
            shape_text(&shape)
        )));
    }
    let (rows, _) = a.as_slice()?.as_chunks::<3>();
    let sets = rows
        .chunks(k)
        .map(|set| {
            let v: Vec<Vec3<f64>> = set
                .iter()
                .map(|x| v3(*x).try_normalize())
                .collect::<Option<_>>()
                .ok_or_else(|| {
                    PyValueError::new_err("Davenport axes must be finite and non-zero")
                })?;
            if v.windows(2).any(|w| w[0].dot(w[1]).abs() > 1e-7) {
                return Err(PyValueError::new_err(
                    "Consecutive axes must be orthogonal.",
                ));
            }
            Ok(v)
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok((sets, k, head.to_vec()))
}

/// scipy's Davenport factorisation about three axes (Bernardes & Viollet
/// 2022, scipy's algorithm), prepared once for a whole stack: straight
/// from the quaternion, so exact at and near gimbal lock. `as_euler` is
/// the case of coordinate axes.
struct Davenport {
    n1: Vec3<f64>,
    n2: Vec3<f64>,
    nc: Vec3<f64>,
    lamb: f64,
    flip: bool,
    /// The turn by λ about the (possibly flipped) middle axis.
    turn: Quaternion<f64>,
    extrinsic: bool,
}

impl Davenport {
    /// The factorisation about `axes` (listed order, the middle one
    /// orthogonal to the others).
    fn new(axes: &[Vec3<f64>; 3], extrinsic: bool) -> Self {
        let (n1, mut n2, n3) = if extrinsic {
            (axes[0], axes[1], axes[2])
        } else {
            (axes[2], axes[1], axes[0])
        };
        let mut nc = n1.cross(n2);
        let mut lamb = n3.dot(nc).atan2(n3.dot(n1));
        // The alternative set for λ < 0 (scipy's, compatible with as_euler).
        let flip = lamb < 0.0;
        if flip {
            n2 = n2 * -1.0;
            nc = nc * -1.0;
            lamb = -lamb;
        }
        let turn = Quaternion::from_axis_angle_unchecked(n2, lamb);
        Self {
            n1,
            n2,
            nc,
            lamb,
            flip,
            turn,
            extrinsic,
        }
    }

    /// The angles (listed order) of `q`, and whether it is locked. The
    /// lock is reported at rounding level only (the middle angle's
    /// half-sine or half-cosine below 16 ε; scipy: 1e-7 rad); there the
    /// third listed angle is 0, as scipy sets it.
    fn angles(&self, q: &Quaternion<f64>) -> ([f64; 3], bool) {
        let [x, y, z, w] = self.turn.after(q).to_array();
        let v = Vec3::new(x, y, z);
        let (a, b, c, d) = (w, v.dot(self.n1), v.dot(self.n2), v.dot(self.nc));
        let (half_sum, half_diff) = (b.atan2(a), d.atan2(c));
        // |components| ≤ 1: no overflow, and an underflow below 1e-154
        // only moves the middle angle by as much.
        let (cd, ab) = ((c * c + d * d).sqrt(), (a * a + b * b).sqrt());
        let tol = 16.0 * f64::EPSILON;
        let (near0, near_pi) = (cd <= tol, ab <= tol);
        let mut ang = [0.0; 3];
        ang[1] = 2.0 * cd.atan2(ab) - self.lamb;
        if near0 {
            ang[0] = 2.0 * half_sum;
        } else if near_pi {
            ang[0] = 2.0 * half_diff * if self.extrinsic { -1.0 } else { 1.0 };
        } else {
            let (first, third) = if self.extrinsic { (0, 2) } else { (2, 0) };
            ang[first] = half_sum - half_diff;
            ang[third] = half_sum + half_diff;
        }
        // Each angle lies in (-2π, 2π): one turn brings it into [-π, π].
        let mut ang = ang.map(|t| {
            if t < -PI {
                t + TAU
            } else if t > PI {
                t - TAU
            } else {
                t
            }
        });
        if self.flip {
            ang[1] = -ang[1];
        }
        (ang, near0 || near_pi)
    }
}

/// Rebuilds a pickled rotation.
#[pyfunction]
pub fn _rotation_from_state(quat: &Bound<'_, PyAny>, single: bool) -> PyResult<Rotation> {
    let (q, mut shape) = stack::<4>(quat, "quat")?;
    let q = &*q;
    // Unit to rounding already: `try_new` keeps them bit for bit.
    let q = try_map(q, |a| Quaternion::try_new(a[0], a[1], a[2], a[3]))
        .map_err(|e| value_error("Corrupt pickled rotation", e))?;
    if single && q.len() == 1 {
        shape.clear();
    }
    Ok(Rotation::with_shape(q, shape))
}

use pyo3::exceptions::PyNotImplementedError;
