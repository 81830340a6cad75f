//! Weighted means of rotations.
//!
//! * **Chordal L2 mean** (Markley, Cheng, Crassidis & Oshman 2007): the
//!   rotation minimising `Σ wᵢ ‖R − Rᵢ‖²_F`. It is the eigenvector of the
//!   largest eigenvalue of `M = Σ wᵢ qᵢ qᵢᵀ` (a 4×4 symmetric matrix, blind
//!   to the sign of each `qᵢ`), found by the same cyclic Jacobi solver as
//!   the nearest rotation ([`crate::Rotation3::try_nearest`]). When the two
//!   largest eigenvalues coincide the mean is not unique (the identity and
//!   a half-turn, equally weighted, have a whole circle of means): the
//!   eigenvalue gap is reported and a gap below `√ε` of the total weight is
//!   an error, [`MeanError::Ambiguous`], never a silent choice.
//! * **Geodesic (Karcher) mean**: the minimiser of `Σ wᵢ θ(R, Rᵢ)²`, found
//!   by Gauss–Newton steps `m ← m exp(Σ wᵢ log(m⁻¹ qᵢ) / Σ wᵢ)` from the
//!   chordal mean, to a step below a tolerance.
//!
//! [`ChordalMean`] accumulates one rotation at a time (no allocation), so a
//! stream of any length can be averaged.
//!
//! ```
//! use rotcore::{chordal_mean, Quaternion, RotationMetric, Vec3};
//! let q = [Quaternion::exp(Vec3::new(0.0, 0.0, 0.1_f64)),
//!          Quaternion::exp(Vec3::new(0.0, 0.0, 0.3))];
//! let m = chordal_mean(&q, None).unwrap();
//! assert!((m.rotation.magnitude() - 0.2).abs() < 1e-15);
//! ```

use crate::linalg::nearest::jacobi_eigen4;
use crate::{Quaternion, Real, Vec3};
use core::fmt;

/// Why a mean could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum MeanError {
    /// No rotations (or all weights zero).
    Empty,
    /// `weights` and `rotations` differ in length.
    LengthMismatch {
        /// Number of rotations.
        rotations: usize,
        /// Number of weights.
        weights: usize,
    },
    /// A weight is negative or not finite.
    BadWeight {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The mean is not unique: the two largest eigenvalues of `Σ wᵢ qᵢ qᵢᵀ`
    /// are equal to within `√ε` of the total weight.
    Ambiguous {
        /// The gap between them, divided by the total weight.
        gap: f64,
    },
    /// The Karcher iteration did not reach the tolerance.
    NoConvergence {
        /// Steps taken.
        iterations: u32,
        /// Length (radians) of the last step.
        step: f64,
    },
}

impl fmt::Display for MeanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Empty => write!(f, "no rotations (or zero total weight) to average"),
            Self::LengthMismatch { rotations, weights } => {
                write!(f, "{rotations} rotations but {weights} weights")
            }
            Self::BadWeight { index, value } => write!(
                f,
                "weight {index} is {value}; weights must be finite and non-negative"
            ),
            Self::Ambiguous { gap } => write!(
                f,
                "the mean is not unique (the rotations are spread so that several means are \
                 equally good; eigenvalue gap {gap:e})"
            ),
            Self::NoConvergence { iterations, step } => write!(
                f,
                "the geodesic mean did not converge after {iterations} steps (last step {step:e} rad)"
            ),
        }
    }
}

impl core::error::Error for MeanError {}

/// A mean rotation and how well determined it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mean<T> {
    /// The mean (canonical, ρ ≥ 0).
    pub rotation: Quaternion<T>,
    /// Gap between the two largest eigenvalues of `Σ wᵢ qᵢ qᵢᵀ`, divided by
    /// the total weight, in `[0, 1]`: 1 when all rotations are equal, near 0
    /// when the mean is barely determined.
    pub gap: T,
    /// Gauss–Newton steps taken (0 for the chordal mean).
    pub iterations: u32,
}

/// Streaming accumulator of the chordal L2 mean: add rotations one at a
/// time, then [`ChordalMean::finish`].
///
/// ```
/// use rotcore::{ChordalMean, Quaternion, RotationMetric, Vec3};
/// let mut acc = ChordalMean::new();
/// acc.add(&Quaternion::exp(Vec3::new(0.4, 0.0, 0.0_f64)), 3.0).unwrap();
/// acc.add(&Quaternion::exp(Vec3::new(0.0, 0.0, 0.0)), 1.0).unwrap();
/// let m = acc.finish().unwrap();
/// assert!(m.rotation.magnitude() > 0.29 && m.rotation.magnitude() < 0.31);
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct ChordalMean<T> {
    m: [[T; 4]; 4],
    total: T,
    count: usize,
}

impl<T: Real> ChordalMean<T> {
    /// An empty accumulator.
    #[must_use]
    pub fn new() -> Self {
        Self {
            m: [[T::ZERO; 4]; 4],
            total: T::ZERO,
            count: 0,
        }
    }

    /// Adds `q` with weight `w` (finite, ≥ 0).
    ///
    /// # Errors
    /// [`MeanError::BadWeight`] (the index is the number added before).
    #[allow(clippy::needless_range_loop)]
    pub fn add(&mut self, q: &Quaternion<T>, w: T) -> Result<(), MeanError> {
        if !w.is_finite() || w < T::ZERO {
            return Err(MeanError::BadWeight {
                index: self.count,
                value: w.to_f64(),
            });
        }
        let a = q.to_array();
        for i in 0..4 {
            let wa = w * a[i];
            for j in i..4 {
                self.m[i][j] += wa * a[j];
            }
        }
        self.total += w;
        self.count += 1;
        Ok(())
    }

    /// The mean of what was added.
    ///
    /// # Errors
    /// [`MeanError::Empty`] or [`MeanError::Ambiguous`].
    #[allow(clippy::needless_range_loop)]
    pub fn finish(&self) -> Result<Mean<T>, MeanError> {
        if self.count == 0 || self.total <= T::ZERO {
            return Err(MeanError::Empty);
        }
        let mut a = self.m;
        for i in 0..4 {
            for j in 0..i {
                a[i][j] = a[j][i];
            }
        }
        let mut v = [[T::ZERO; 4]; 4];
        for (i, row) in v.iter_mut().enumerate() {
            row[i] = T::ONE;
        }
        jacobi_eigen4(&mut a, &mut v);
        let mut order = [0usize, 1, 2, 3];
        order.sort_unstable_by(|&i, &j| {
            a[j][j]
                .partial_cmp(&a[i][i])
                .unwrap_or(core::cmp::Ordering::Equal)
        });
        let (best, second) = (order[0], order[1]);
        let gap = ((a[best][best] - a[second][second]) / self.total).max(T::ZERO);
        if gap <= T::EPSILON.sqrt() {
            return Err(MeanError::Ambiguous { gap: gap.to_f64() });
        }
        let e = [v[0][best], v[1][best], v[2][best], v[3][best]];
        let rotation =
            Quaternion::from_parts_normalized(Vec3::new(e[0], e[1], e[2]), e[3]).canonical();
        Ok(Mean {
            rotation,
            gap,
            iterations: 0,
        })
    }
}

/// Checks the weights against the rotations.
fn weight_at<T: Real>(weights: Option<&[T]>, i: usize) -> T {
    weights.map_or(T::ONE, |w| w[i])
}

fn check_lengths<T: Real>(
    rotations: &[Quaternion<T>],
    weights: Option<&[T]>,
) -> Result<(), MeanError> {
    match weights {
        Some(w) if w.len() != rotations.len() => Err(MeanError::LengthMismatch {
            rotations: rotations.len(),
            weights: w.len(),
        }),
        _ => Ok(()),
    }
}

/// The chordal L2 mean of `rotations` with optional `weights` (all 1 when
/// `None`).
///
/// # Errors
/// [`MeanError::Empty`], [`MeanError::LengthMismatch`],
/// [`MeanError::BadWeight`] or [`MeanError::Ambiguous`].
pub fn chordal_mean<T: Real>(
    rotations: &[Quaternion<T>],
    weights: Option<&[T]>,
) -> Result<Mean<T>, MeanError> {
    check_lengths(rotations, weights)?;
    let mut acc = ChordalMean::new();
    for (i, q) in rotations.iter().enumerate() {
        acc.add(q, weight_at(weights, i))?;
    }
    acc.finish()
}

/// The geodesic (Karcher) mean: Gauss–Newton steps from the chordal mean
/// until a step is at most `tolerance` radians, at most `max_iterations`
/// steps. The reported `gap` is the chordal mean's.
///
/// ```
/// use rotcore::{geodesic_mean, Quaternion, RotationMetric, Vec3};
/// // Three rotations about Z: the geodesic mean is the mean angle.
/// let q = [0.1_f64, 0.2, 0.9].map(|a| Quaternion::exp(Vec3::new(0.0, 0.0, a)));
/// let m = geodesic_mean(&q, None, 1e-14, 50).unwrap();
/// assert!((m.rotation.magnitude() - 0.4).abs() < 1e-14);
/// ```
///
/// # Errors
/// As [`chordal_mean`], and [`MeanError::NoConvergence`].
pub fn geodesic_mean<T: Real>(
    rotations: &[Quaternion<T>],
    weights: Option<&[T]>,
    tolerance: T,
    max_iterations: u32,
) -> Result<Mean<T>, MeanError> {
    let start = chordal_mean(rotations, weights)?;
    let total = (0..rotations.len()).fold(T::ZERO, |s, i| s + weight_at(weights, i));
    let mut m = start.rotation;
    let mut step = T::ZERO;
    for it in 1..=max_iterations {
        let inv = m.inverse();
        let mut delta = Vec3::ZERO;
        for (i, q) in rotations.iter().enumerate() {
            delta += (inv * *q).log() * weight_at(weights, i);
        }
        delta = delta / total;
        m = (m * Quaternion::exp(delta)).canonical();
        step = delta.norm();
        if step <= tolerance {
            return Ok(Mean {
                rotation: m,
                gap: start.gap,
                iterations: it,
            });
        }
    }
    Err(MeanError::NoConvergence {
        iterations: max_iterations,
        step: step.to_f64(),
    })
}
