//! `rot.Rotation`: scipy's `Rotation` over rotcore's unit quaternions.
//!
//! A single rotation or a stack of N, held as rotcore [`Quaternion`]s
//! (scalar last, like scipy). Every conversion is rotcore's; this file only
//! moves arrays and applies scipy's shape rules, messages and conventions.

use crate::array::{self, fill, map, matrices, rows, shape_text, try_map};
use core::f64::consts::{FRAC_PI_2, PI, TAU};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PySlice, PyTuple};
use rotcore::{
    chordal_mean, Axis, AxisAngle, AxisSolution, DiamondS, DiamondT, Diffractometer,
    EulerAngleSpec, EulerAngles, EulerFrame, GibbsVector, LockedCombination, Matrix3, Mrp, Pqr,
    Quaternion, RotationError, RotationVector, ThreeAxes, Vec3,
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
    /// From an `(4,)`/`(N, 4)` array of scalar-last quaternions (normalised).
    pub(crate) fn from_quat_rows(quat: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_quat(quat, false)
    }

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
                // Orthogonal only to scipy's 1e-5: the quaternion is
                // rescaled to unit.
                Quaternion::from_orthonormal_matrix(&m).renormalized()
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
        let axes = davenport_axes(axes, false)?;
        let k = axes.len();
        let a = array::f64_array(angles)?;
        let shape = a.shape().to_vec();
        let single = match shape.as_slice() {
            [] if k == 1 => true,
            [n] if *n == k => true,
            [_, n] if *n == k => false,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "Expected `angles` to have shape ({k},) or (N, {k}) for {k} axes, got {}.",
                    shape_text(&shape)
                )))
            }
        };
        let u = unit(degrees);
        let rows: Vec<&[f64]> = a.as_slice()?.chunks_exact(k).collect();
        let q = try_map(&rows, |r| {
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
        Ok(Self::new(q, single))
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
        let axes = davenport_axes(axes, true)?;
        let applied = if extrinsic {
            [axes[0], axes[1], axes[2]]
        } else {
            [axes[2], axes[1], axes[0]]
        };
        let three = ThreeAxes::try_new(applied[0], applied[1], applied[2])
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        // scipy's λ and the centre of its middle-angle interval.
        let (n1, n2, n3) = (applied[0], applied[1], applied[2]);
        let lambda = n3.dot(n1.cross(n2)).atan2(n3.dot(n1));
        let centre = if lambda >= 0.0 {
            FRAC_PI_2 - lambda
        } else {
            -FRAC_PI_2 - lambda
        };
        let k = 1.0 / unit(degrees);
        let sol = try_map(&self.q, |q| {
            three
                .solve(&q.to_rotation())
                .map(|s| scipy_davenport(&s, centre, extrinsic))
        })
        .map_err(|e| value_error("Cannot factorise", e))?;
        let angles = fill(py, &self.out_shape(&[3]), |i| sol[i].0.map(|a| a * k))?;
        let locked: Vec<bool> = sol.iter().map(|x| x.1).collect();
        self.finish_angles(py, angles, locked, suppress_warnings, return_lock)
    }

    // ---- sampling, means, alignment (rotcore) -------------------------------

    /// Uniformly distributed random rotation(s): ``num=None`` gives one,
    /// an int a stack. ``rng`` is a ``numpy.random.Generator``, a seed, or
    /// ``None`` (fresh entropy); ``random_state`` is scipy's old name for it.
    /// Three uniforms per rotation are drawn from ``rng`` and mapped by
    /// Shoemake's method (rotcore), so a seed reproduces a stack here, but
    /// not scipy's stack for the same seed (scipy draws four normals).
    #[staticmethod]
    #[pyo3(signature = (num = None, rng = None, *, random_state = None))]
    fn random(
        py: Python<'_>,
        num: Option<usize>,
        rng: Option<&Bound<'_, PyAny>>,
        random_state: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let np = py.import("numpy")?;
        let src = rng.or(random_state);
        let gen = match src {
            Some(g) if g.hasattr("random")? && !g.is_instance_of::<pyo3::types::PyInt>() => {
                g.clone()
            }
            Some(seed) => np.getattr("random")?.call_method1("default_rng", (seed,))?,
            None => np.getattr("random")?.call_method0("default_rng")?,
        };
        let n = num.unwrap_or(1);
        let u = gen.call_method1("random", ((n, 3),))?;
        let (u, _) = rows::<3>(&u, "uniforms")?;
        let q = map(&u, |u| Quaternion::from_uniforms(u[0], u[1], u[2]));
        Ok(Self::new(q, num.is_none()))
    }

    /// The chordal L2 mean (scipy's: the rotation minimising
    /// ``Σ wᵢ ‖R - Rᵢ‖_F²``), weights optional and non-negative. A mean that
    /// is not unique (e.g. the identity and a half-turn) is a ``ValueError``.
    #[pyo3(signature = (weights = None))]
    fn mean(&self, weights: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let w = match weights {
            Some(w) => {
                let a = array::f64_array(w)?;
                if a.ndim() != 1 || a.len() != self.q.len() {
                    return Err(PyValueError::new_err(format!(
                        "Expected `weights` to have shape ({},), got {}.",
                        self.q.len(),
                        shape_text(a.shape())
                    )));
                }
                Some(a.as_slice()?.to_vec())
            }
            None => None,
        };
        let m = chordal_mean(&self.q, w.as_deref())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self::new(vec![m.rotation], true))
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
            Some(w) => array::f64_array(w)?.as_slice()?.to_vec(),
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
        let (v, single) = rows::<3>(gibbs, "gibbs")?;
        let q = try_map(&v, |a| Ok(GibbsVector::try_new(v3(*a))?.to_quaternion()))
            .map_err(|e| value_error("Invalid Gibbs vector", e))?;
        Ok(Self::new(q, single))
    }

    /// Rotation (Gibbs) vectors ``axis·tan(θ/2)``; a half-turn (θ = π) has
    /// none and is a ``ValueError`` naming its index and axis.
    fn as_gibbs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = try_map(&self.q, GibbsVector::try_from_quaternion)
            .map_err(|e| value_error("No Gibbs vector", e))?;
        fill(py, &self.out_shape(&[3]), |i| g[i].vector().to_array())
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
        let (ax, s1) = rows::<3>(axis, "axis")?;
        let ang = array::f64_array(angle)?;
        let s2 = ang.ndim() == 0;
        if ang.ndim() > 1 {
            return Err(PyValueError::new_err(format!(
                "Expected `angle` to be a float or of shape (N,), got {}.",
                shape_text(ang.shape())
            )));
        }
        let ang = ang.as_slice()?.to_vec();
        let n = broadcast(ax.len(), ang.len()).ok_or_else(|| {
            PyValueError::new_err(format!(
                "Cannot broadcast {} axes to {} angles.",
                ax.len(),
                ang.len()
            ))
        })?;
        let u = unit(degrees);
        let idx: Vec<usize> = (0..n).collect();
        let q = try_map(&idx, |&i| {
            Ok(
                AxisAngle::try_from_unnormalized(v3(*pick(&ax, i)), pick(&ang, i) * u)?
                    .to_quaternion(),
            )
        })
        .map_err(|e| value_error("Invalid axis-angle", e))?;
        Ok(Self::new(q, s1 && s2))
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
        let (a, single) = rows::<3>(angles, "angles")?;
        let u = unit(degrees);
        let q = try_map(&a, |a| {
            Ok(Diffractometer::try_new(a[0] * u, a[1] * u, a[2] * u)?.to_quaternion())
        })
        .map_err(|e| value_error("Invalid diffractometer angles", e))?;
        Ok(Self::new(q, single))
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
        self.finish_angles(py, angles, locked, true, return_lock)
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
        self.finish_angles(py, angles, locked, suppress_warnings, return_lock)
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
        let q = map(&self.q, |q| q.powf(n));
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
    /// Angles out: with `return_lock`, `(angles, locked)`; otherwise scipy's
    /// gimbal-lock warning unless suppressed.
    fn finish_angles<'py>(
        &self,
        py: Python<'py>,
        angles: Bound<'py, PyAny>,
        locked: Vec<bool>,
        suppress_warnings: bool,
        return_lock: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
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
                    3,
                ),
            )?;
        }
        Ok(angles)
    }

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

/// Davenport axes: `(3,)` or `(k, 3)`, k ≤ 3 (exactly 3 with `three`),
/// normalised; consecutive axes orthogonal (scipy's rule, to 1e-7).
fn davenport_axes(axes: &Bound<'_, PyAny>, three: bool) -> PyResult<Vec<Vec3<f64>>> {
    let (a, _) = rows::<3>(axes, "axes")?;
    if a.is_empty() || a.len() > 3 || (three && a.len() != 3) {
        return Err(PyValueError::new_err(format!(
            "Expected `axes` to have shape {}, got ({}, 3).",
            if three {
                "(3, 3)"
            } else {
                "(3,) or (k, 3) with k = 1, 2 or 3"
            },
            a.len()
        )));
    }
    let v: Vec<Vec3<f64>> = a
        .iter()
        .map(|x| v3(*x).try_normalize())
        .collect::<Option<_>>()
        .ok_or_else(|| PyValueError::new_err("Davenport axes must be finite and non-zero"))?;
    if v.windows(2).any(|w| w[0].dot(w[1]).abs() > 1e-7) {
        return Err(PyValueError::new_err(
            "Consecutive axes must be orthogonal.",
        ));
    }
    Ok(v)
}

/// rotcore's three-axis solutions (θ in application order) as scipy's
/// Davenport angles (listed order): the solution whose middle angle lies in
/// scipy's interval (centred on `centre`), wrapped to [−π, π); at lock the
/// third listed angle is 0.
fn scipy_davenport(s: &AxisSolution<f64>, centre: f64, extrinsic: bool) -> ([f64; 3], bool) {
    let listed = |t: [f64; 3]| if extrinsic { t } else { [t[2], t[1], t[0]] };
    let wrap = |a: f64| (a + PI).rem_euclid(TAU) - PI;
    let (t, locked) = match *s {
        AxisSolution::Two([a, b]) => {
            let off = |t: [f64; 3]| (t[1] - centre + PI).rem_euclid(TAU) - PI;
            (if off(a).abs() <= off(b).abs() { a } else { b }, false)
        }
        AxisSolution::One(a) => (a, false),
        AxisSolution::Family {
            theta2,
            combination,
            value,
            ..
        } => {
            // Applied order (θ1, θ2, θ3); the listed third is θ3
            // (extrinsic) or θ1 (intrinsic), set to 0.
            let t = match (extrinsic, combination) {
                (true, LockedCombination::Sum) => [value, theta2, 0.0],
                (true, LockedCombination::Difference) => [-value, theta2, 0.0],
                (false, _) => [0.0, theta2, value],
            };
            (t, true)
        }
    };
    (listed(t).map(wrap), locked)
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
