//! Rotation best aligning two sets of directions (Wahba's problem), in the
//! manner of scipy's `Rotation.align_vectors`.
//!
//! Given directions `aᵢ` (in frame A) and `bᵢ` (the same directions seen
//! in frame B) and weights `wᵢ`, find the rotation `C` minimising
//! `½ Σ wᵢ ‖aᵢ − C bᵢ‖²`. Every vector is normalised first (these are
//! directions: no translation, no lengths); see `superpose` for
//! point sets. The solution is the dominant eigenvector of Davenport's
//! 4×4 key matrix, solved by the same QCP/Jacobi solver as the
//! superposition ([`crate::Correlation::fit`]), in f64 whatever `T`.
//!
//! **Primary vector.** One weight may be `+∞` (as in scipy): that pair is
//! aligned exactly (the shortest arc taking `b_p` onto `a_p`), and the
//! remaining freedom, a turn about `a_p`, minimises the rest in closed form.
//!
//! **Sensitivity.** With `S = Σ wᵢ aᵢ (C bᵢ)ᵀ`, the Hessian of the cost in
//! a small rotation vector δ of frame A (`C → exp(δ) C`) is
//! `tr(S) I − sym(S)`; [`Alignment::sensitivity`] is `mean(w)` times its
//! inverse, scipy's sensitivity matrix (multiply it by the harmonic mean of
//! the observation variances to get the covariance of δ). It is `None`
//! when the rotation is not determined (all directions parallel) or a
//! primary vector was given.
//!
//! ```
//! use rotcore::{align_vectors, Quaternion, RotationMetric, Vec3};
//! let c = Quaternion::exp(Vec3::new(0.3, -0.4, 1.1_f64));
//! let b = [Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 1.0)];
//! let a = b.map(|v| c.rotate(v));
//! let fit = align_vectors(&a, &b, None).unwrap();
//! assert!(fit.rotation.angle_between(&c) < 1e-14);
//! assert!(fit.rssd < 1e-14);
//! assert!(fit.sensitivity.is_some());
//! ```

use crate::fit::superpose::Correlation;
use crate::{Matrix3, Quaternion, Real, Vec3};
use core::fmt;

/// Why an alignment could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum AlignError {
    /// No vector pairs.
    Empty,
    /// `a`, `b` and `weights` differ in length.
    LengthMismatch {
        /// Length of `a`.
        a: usize,
        /// Length of `b`.
        b: usize,
        /// Length of `weights`.
        weights: usize,
    },
    /// A vector is zero or not finite.
    BadVector {
        /// Its index.
        index: usize,
    },
    /// A weight is negative or NaN (or all weights are zero).
    BadWeight {
        /// Its index (the length for an all-zero set).
        index: usize,
    },
    /// More than one weight is infinite.
    SeveralPrimary,
}

impl fmt::Display for AlignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Empty => write!(f, "no vector pairs to align"),
            Self::LengthMismatch { a, b, weights } => {
                write!(f, "{a} vectors a, {b} vectors b and {weights} weights")
            }
            Self::BadVector { index } => write!(f, "vector pair {index} has a zero or non-finite vector"),
            Self::BadWeight { index } => write!(
                f,
                "weight {index} is not usable (weights must be non-negative, not all zero; one may be infinite)"
            ),
            Self::SeveralPrimary => write!(f, "at most one weight may be infinite (the primary vector)"),
        }
    }
}

impl core::error::Error for AlignError {}

/// The rotation found by [`align_vectors`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alignment<T> {
    /// `C` with `aᵢ ≈ C bᵢ` (canonical, ρ ≥ 0).
    pub rotation: Quaternion<T>,
    /// `√(Σ wᵢ ‖aᵢ − C bᵢ‖²)` over the finite weights.
    pub rssd: T,
    /// scipy's sensitivity matrix (see the module documentation), `None`
    /// for an undetermined rotation or a primary vector.
    pub sensitivity: Option<Matrix3<T>>,
}

fn unit64<T: Real>(v: Vec3<T>, index: usize) -> Result<Vec3<f64>, AlignError> {
    v.cast::<f64>()
        .try_normalize()
        .ok_or(AlignError::BadVector { index })
}

/// The shortest-arc rotation taking unit `b` onto unit `a` (a half-turn
/// about a perpendicular axis when they are opposite).
fn arc(b: Vec3<f64>, a: Vec3<f64>) -> Quaternion<f64> {
    // θ = atan2(|b × a|, b·a) and the axis (b × a)/|b × a|: unlike the
    // half-vector form (b × a, 1 + b·a), whose scalar loses every digit as
    // the pair turns antiparallel, this keeps `R b = a` to a few ε at every
    // angle (an axis error within the plane ⊥ b moves the image only by
    // that error times sin θ = |b × a|).
    let c = b.dot(a);
    let v = b.cross(a);
    let s = v.norm();
    if s == 0.0 {
        return if c >= 0.0 {
            Quaternion::IDENTITY
        } else {
            Quaternion::from_axis_angle_unchecked(b.any_perpendicular(), core::f64::consts::PI)
        };
    }
    let half = 0.5 * s.atan2(c);
    let k = half.sin() / s;
    Quaternion::try_from_unnormalized(v.x * k, v.y * k, v.z * k, half.cos())
        .unwrap_or(Quaternion::IDENTITY)
}

/// The inverse of a symmetric 3×3 matrix, or `None` when it is singular
/// against its own scale.
fn inverse3(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let a = &m.m;
    let cof = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]
    };
    let det = m.determinant();
    let scale = m.m.iter().flatten().map(|e| e.abs()).fold(0.0, f64::max);
    if det.is_nan() || det.abs() <= 1e-12 * scale * scale * scale {
        return None;
    }
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = cof(j, i) / det;
        }
    }
    Some(Matrix3::from_rows(r))
}

/// Solves Wahba's problem: the rotation `C` minimising
/// `½ Σ wᵢ ‖âᵢ − C b̂ᵢ‖²` over the normalised directions (weights all 1 when
/// `None`; one may be `+∞`, the primary vector, aligned exactly).
///
/// # Errors
/// [`AlignError`] for empty or mismatched input, zero or non-finite
/// vectors, and negative, NaN or several infinite weights.
#[allow(clippy::too_many_lines)]
pub fn align_vectors<T: Real>(
    a: &[Vec3<T>],
    b: &[Vec3<T>],
    weights: Option<&[T]>,
) -> Result<Alignment<T>, AlignError> {
    let n = a.len();
    let nw = weights.map_or(n, <[T]>::len);
    if b.len() != n || nw != n {
        return Err(AlignError::LengthMismatch {
            a: n,
            b: b.len(),
            weights: nw,
        });
    }
    if n == 0 {
        return Err(AlignError::Empty);
    }
    let w = |i: usize| weights.map_or(1.0, |w| w[i].to_f64());
    let mut primary = None;
    let mut total = 0.0;
    for i in 0..n {
        let wi = w(i);
        if wi.is_nan() || wi < 0.0 {
            return Err(AlignError::BadWeight { index: i });
        }
        if wi.is_infinite() {
            if primary.is_some() {
                return Err(AlignError::SeveralPrimary);
            }
            primary = Some(i);
        } else {
            total += wi;
        }
    }
    if primary.is_none() && total <= 0.0 {
        return Err(AlignError::BadWeight { index: n });
    }
    let pair = |i: usize| -> Result<(Vec3<f64>, Vec3<f64>), AlignError> {
        Ok((unit64(a[i], i)?, unit64(b[i], i)?))
    };
    let (c, sensitivity) = if let Some(p) = primary {
        let (ap, bp) = pair(p)?;
        let first = arc(bp, ap);
        // The turn θ about a_p maximising Σ w a·R(a_p, θ) b'.
        let (mut sn, mut cs) = (0.0, 0.0);
        for i in (0..n).filter(|&i| i != p) {
            let (ai, bi) = pair(i)?;
            let bi = first.rotate(bi);
            sn += w(i) * ai.dot(ap.cross(bi));
            cs += w(i) * (ai.dot(bi) - ai.dot(ap) * bi.dot(ap));
        }
        let theta = if sn == 0.0 && cs == 0.0 {
            0.0
        } else {
            sn.atan2(cs)
        };
        (
            Quaternion::from_axis_angle_unchecked(ap, theta) * first,
            None,
        )
    } else {
        let mut m = [[0.0; 3]; 3];
        for i in 0..n {
            let (ai, bi) = pair(i)?;
            let wi = w(i);
            for (r, row) in m.iter_mut().enumerate() {
                for (s, e) in row.iter_mut().enumerate() {
                    *e += wi * bi[r] * ai[s];
                }
            }
        }
        let fit = Correlation {
            m,
            inner: 2.0 * total,
            weight_sum: total,
        }
        .fit();
        let c = fit.rotation;
        // S = Σ w a (C b)ᵀ = Mᵀ Cᵀ; H = tr(S) I − sym(S).
        let s = Matrix3::from_rows(m)
            .transpose()
            .mul_mat(&c.to_matrix().transpose());
        let tr = s.trace();
        let mut h = [[0.0; 3]; 3];
        for (i, row) in h.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = -0.5 * (s.m[i][j] + s.m[j][i]) + if i == j { tr } else { 0.0 };
            }
        }
        #[allow(clippy::cast_precision_loss)]
        let mean_w = total / n as f64;
        let sens = inverse3(&Matrix3::from_rows(h)).map(|inv| inv.scale(mean_w).cast::<T>());
        (c, sens)
    };
    let mut sq = 0.0;
    for i in (0..n).filter(|&i| Some(i) != primary) {
        let (ai, bi) = pair(i)?;
        sq += w(i) * (ai - c.rotate(bi)).norm_squared();
    }
    Ok(Alignment {
        rotation: c.canonical().cast(),
        rssd: T::from_f64(sq.sqrt()),
        sensitivity,
    })
}
