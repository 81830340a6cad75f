//! Least-squares superposition of paired point sets: the best proper
//! rotation and translation, and the RMSD after the fit. The method and
//! its accuracy are documented on [`superpose`].

use crate::linalg::real::Interleaved;
use crate::{Matrix3, Quaternion, Real, RigidTransform, Rotation3, Vec3};
use core::fmt;

/// A point given as `[x, y, z]` or [`Vec3`], in `f32` or `f64`.
pub trait Point3: Copy {
    /// The scalar type of the coordinates.
    type Scalar: Real;
    /// The coordinates in `f64` (exact for `f32` and `f64`).
    fn xyz(&self) -> [f64; 3];
    /// The points' coordinates x, y, z interleaved where they are stored
    /// so (`[f32; 3]`, `[f64; 3]`), for the vector kernels.
    #[doc(hidden)]
    #[must_use]
    fn interleaved(points: &[Self]) -> Interleaved<'_> {
        let _ = points;
        Interleaved::Other
    }
}

impl<T: Real> Point3 for [T; 3] {
    type Scalar = T;
    #[inline]
    fn xyz(&self) -> [f64; 3] {
        [self[0].to_f64(), self[1].to_f64(), self[2].to_f64()]
    }
    #[inline]
    fn interleaved(points: &[Self]) -> Interleaved<'_> {
        T::interleaved(points.as_flattened())
    }
}

impl<T: Real> Point3 for Vec3<T> {
    type Scalar = T;
    #[inline]
    fn xyz(&self) -> [f64; 3] {
        [self.x.to_f64(), self.y.to_f64(), self.z.to_f64()]
    }
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[inline]
    fn interleaved(points: &[Self]) -> Interleaved<'_> {
        T::interleaved(super::avx::flatten(points))
    }
}

/// What was wrong with the input of a superposition.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum SuperposeError {
    /// Two inputs that pair element by element have different lengths.
    LengthMismatch {
        /// Which input is the odd one out (`"fixed"`, `"weights"`, `"kept"`).
        what: &'static str,
        /// The length of the moving set.
        expected: usize,
        /// The length of `what`.
        found: usize,
    },
    /// No points at all.
    Empty,
    /// A weight is negative (or NaN).
    NegativeWeight {
        /// Its index.
        index: usize,
        /// Its value.
        weight: f64,
    },
    /// Every weight is zero, so there is nothing to fit.
    ZeroWeight,
    /// A coordinate or weight is NaN or infinite.
    NonFinite {
        /// Which input (`"moving"`, `"fixed"`, `"weights"`).
        what: &'static str,
        /// The index of the offending point or weight.
        index: usize,
    },
    /// A trimming cutoff that is not a positive finite number.
    BadCutoff {
        /// The cutoff given.
        cutoff: f64,
    },
    /// A trimming cycle of [`superpose_trimmed`] would keep no pair of
    /// non-zero weight: the cutoff is too tight for these residuals.
    TrimmedAway {
        /// The pairs within the cutoff (every one of weight zero).
        kept: usize,
        /// The cutoff given, as a multiple of the RMSD.
        cutoff: f64,
    },
    /// The points do not determine a rotation (see [`determined`]): fewer
    /// than 3 of them, or all on one line.
    Undetermined {
        /// How many points count (those of non-zero weight).
        count: usize,
        /// Whether there are 3 or more, but on one line.
        collinear: bool,
    },
}

impl fmt::Display for SuperposeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::LengthMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what} has {found} entries but the moving set has {expected} points; \
                 they must pair one to one"
            ),
            Self::Empty => write!(f, "no points to superpose"),
            Self::NegativeWeight { index, weight } => {
                write!(f, "weight {index} is {weight}; weights must be >= 0")
            }
            Self::ZeroWeight => write!(f, "every weight is zero; there is nothing to fit"),
            Self::NonFinite { what, index } => {
                write!(f, "{what} entry {index} contains a NaN or infinite value")
            }
            Self::BadCutoff { cutoff } => write!(
                f,
                "trimming cutoff {cutoff} must be a positive finite multiple of the RMSD"
            ),
            Self::TrimmedAway { kept, cutoff } => write!(
                f,
                "trimming at {cutoff} × the RMSD keeps {kept} pairs, none of non-zero \
                 weight; nothing is left to fit (raise the cutoff)"
            ),
            Self::Undetermined { count, collinear } => {
                if collinear {
                    write!(f, "the {count} points are (nearly) collinear")?;
                } else {
                    let s = if count == 1 { "" } else { "s" };
                    write!(f, "only {count} point{s}")?;
                }
                write!(
                    f,
                    "; a rigid fit needs at least 3 points not on one line, else the \
                     rotation is arbitrary"
                )
            }
        }
    }
}

impl core::error::Error for SuperposeError {}

/// Which eigen-solver produced the fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// Newton on the characteristic polynomial, rotation from the adjugate (QCP).
    Qcp,
    /// The Jacobi eigen-solver (degenerate or ill-conditioned key matrix).
    Jacobi,
    /// Nothing to rotate: every centred point is at its centroid (e.g. one
    /// point); the rotation is the identity.
    Trivial,
}

/// The result of [`superpose`]: `transform` takes the moving set onto the
/// fixed one, `R·moving + t ≈ fixed` (active reading).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Superposition<T> {
    /// The best proper rotation R and the translation t = ȳ − R x̄.
    pub transform: RigidTransform<T>,
    /// The weighted RMSD after the fit, √(Σ wᵢ |R xᵢ + t − yᵢ|² / W).
    pub rmsd: T,
    /// W = Σ wᵢ over the pairs fitted (their number when unweighted).
    pub weight_sum: T,
    /// The number of pairs fitted (all of them, or those kept by trimming).
    pub count: usize,
    /// The sign of det M (−1, 0 or +1): −1 means that a reflection would
    /// have fitted better than any proper rotation (a mirror image).
    pub det_sign: i8,
    /// Which solver found the rotation.
    pub solver: Solver,
}

impl<T: Real> Superposition<T> {
    /// The rotation as a matrix.
    #[must_use]
    pub fn rotation(&self) -> Rotation3<T> {
        self.transform.rotation.to_rotation()
    }
}

/// The centred second moments of a weighted pair of point sets: everything
/// the fit needs. [`superpose`] builds it from points; batch code that
/// precentres its sets and forms the sums itself (SIMD, GPU) solves it
/// with [`Correlation::fit`] or [`Correlation::msd`].
///
/// ```
/// use rotcore::{Correlation, Solver};
/// // Two centred sets, the second the first turned 180° about Z:
/// // M = Σ x yᵀ = diag(-2, -2, 0) for x = ±(1, 0, 0), ±(0, 1, 0).
/// let c = Correlation { m: [[-2.0, 0.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, 0.0]], inner: 8.0, weight_sum: 4.0 };
/// let s = c.fit();
/// assert_eq!(s.solver, Solver::Qcp);
/// assert!(s.msd < 1e-12);
/// assert!((s.rotation.angle() - core::f64::consts::PI).abs() < 1e-7);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Correlation {
    /// M = Σ wᵢ (xᵢ − x̄)(yᵢ − ȳ)ᵀ, `m[a][b]` = Σ wᵢ x̃ᵢₐ ỹᵢ_b (x moving, y fixed).
    pub m: [[f64; 3]; 3],
    /// G = Σ wᵢ |xᵢ − x̄|² + Σ wᵢ |yᵢ − ȳ|².
    pub inner: f64,
    /// W = Σ wᵢ.
    pub weight_sum: f64,
}

/// A solved key matrix: the rotation (moving onto fixed, about the
/// centroids), λ₁ and the mean-square deviation after the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeySolution {
    /// The best proper rotation (canonical, ρ ≥ 0).
    pub rotation: Quaternion<f64>,
    /// The largest eigenvalue of the key matrix, Σ wᵢ ỹᵢ·R x̃ᵢ.
    pub lambda: f64,
    /// (G − 2λ₁)/W, clamped at 0.
    pub msd: f64,
    /// Which solver found it.
    pub solver: Solver,
}

/// Newton steps after which λ₁ is taken to be a (near) double root: simple
/// roots converge quadratically from G/2 in well under this many.
const NEWTON_STEPS: u32 = 24;

impl Correlation {
    /// The sign of det M: 0 when |det M| is at rounding level against
    /// ‖M‖³ (planar or collinear sets, which have no handedness).
    #[must_use]
    pub fn det_sign(&self) -> i8 {
        let d = det3(&self.m);
        let frob: f64 = self.m.iter().flatten().map(|e| e * e).sum();
        if d.abs() <= 1e-12 * frob * frob.sqrt() {
            0
        } else if d > 0.0 {
            1
        } else if d < 0.0 {
            -1
        } else {
            0
        }
    }

    /// The key matrix K(M) in Theobald's order (ρ, λ, μ, ν): scalar first.
    fn key(&self) -> [[f64; 4]; 4] {
        let s = &self.m;
        let (xx, xy, xz) = (s[0][0], s[0][1], s[0][2]);
        let (yx, yy, yz) = (s[1][0], s[1][1], s[1][2]);
        let (zx, zy, zz) = (s[2][0], s[2][1], s[2][2]);
        [
            [xx + yy + zz, yz - zy, zx - xz, xy - yx],
            [yz - zy, xx - yy - zz, xy + yx, zx + xz],
            [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
            [xy - yx, zx + xz, yz + zy, -xx - yy + zz],
        ]
    }

    /// λ₁ by Newton on the characteristic polynomial, or `None` when it does
    /// not settle within [`NEWTON_STEPS`] (a near double root).
    fn newton(&self, key: &[[f64; 4]; 4]) -> Option<f64> {
        let frob: f64 = self.m.iter().flatten().map(|e| e * e).sum();
        let c2 = -2.0 * frob;
        let c1 = -8.0 * det3(&self.m);
        let c0 = det4(key);
        let mut l = 0.5 * self.inner;
        for _ in 0..NEWTON_STEPS {
            let l2 = l * l;
            let p = (l2 + c2) * l2 + c1 * l + c0;
            let dp = (4.0 * l2 + 2.0 * c2) * l + c1;
            let step = p / dp;
            if !step.is_finite() {
                return None;
            }
            l -= step;
            if step.abs() <= 1e-9 * l.abs() {
                // Quadratic convergence: one more step reaches rounding level.
                let l2 = l * l;
                let p = (l2 + c2) * l2 + c1 * l + c0;
                let dp = (4.0 * l2 + 2.0 * c2) * l + c1;
                let last = p / dp;
                return Some(if last.is_finite() { l - last } else { l });
            }
        }
        None
    }

    fn msd_of(&self, lambda: f64) -> f64 {
        ((self.inner - 2.0 * lambda) / self.weight_sum).max(0.0)
    }

    /// Whether every centred point sits on its centroid (nothing to rotate).
    fn is_trivial(&self) -> bool {
        self.inner <= 0.0 || self.m.iter().flatten().all(|e| *e == 0.0)
    }

    /// The best rotation, λ₁ and the mean-square deviation (QCP with the
    /// Jacobi fallback; see [`superpose`]).
    #[must_use]
    pub fn fit(&self) -> KeySolution {
        if self.is_trivial() {
            return KeySolution {
                rotation: Quaternion::IDENTITY,
                lambda: 0.0,
                msd: self.msd_of(0.0),
                solver: Solver::Trivial,
            };
        }
        let key = self.key();
        if let Some(lambda) = self.newton(&key) {
            if let Some(rotation) = adjugate_eigenvector(&key, lambda, 0.5 * self.inner) {
                return KeySolution {
                    rotation,
                    lambda,
                    msd: self.msd_of(lambda),
                    solver: Solver::Qcp,
                };
            }
        }
        self.fit_jacobi()
    }

    /// The fit by the Jacobi eigen-solver alone (the fallback of [`Self::fit`]).
    #[must_use]
    pub fn fit_jacobi(&self) -> KeySolution {
        // The rotation maximising tr(Rᵀ A) for A = Mᵀ = Σ w ỹ x̃ᵀ is the
        // proper rotation nearest to A.
        let a = Matrix3::from_rows(self.m).transpose();
        let rotation = match Rotation3::try_nearest(&a) {
            Ok(r) => r.to_quaternion().canonical(),
            Err(_) => Quaternion::IDENTITY,
        };
        let r = rotation.to_matrix();
        let lambda: f64 = (0..3)
            .flat_map(|i| (0..3).map(move |j| r.m[i][j] * a.m[i][j]))
            .sum();
        KeySolution {
            rotation,
            lambda,
            msd: self.msd_of(lambda),
            solver: Solver::Jacobi,
        }
    }

    /// The mean-square deviation after the fit without the rotation (the
    /// RMSD-only path: λ₁ alone), and whether it can be trusted as it
    /// stands — `false` when it lies within reach of the rounding noise of
    /// G − 2λ₁ (see [`superpose`]) and should be recomputed from the points.
    #[must_use]
    pub fn msd(&self) -> (f64, bool) {
        if self.is_trivial() {
            return (self.msd_of(0.0), true);
        }
        let key = self.key();
        let msd = match self.newton(&key) {
            Some(lambda) => self.msd_of(lambda),
            None => self.fit_jacobi().msd,
        };
        (msd, !self.near_noise(msd))
    }

    /// `true` when `msd` (from λ₁) is below 10⁸ times the rounding noise of
    /// G − 2λ₁ in f64 sums, so that it should be recomputed from the points
    /// as Σ wᵢ |R x̃ᵢ − ỹᵢ|² / W (see [`superpose`]): the rule
    /// [`Correlation::trusts`] under [`Rounding::F64`].
    #[must_use]
    pub fn near_noise(&self, msd: f64) -> bool {
        !self.trusts(msd, Rounding::F64)
    }

    /// Whether the sums and the centroids `cx`, `cy` are all finite (a
    /// non-finite coordinate anywhere makes them not).
    fn is_finite(&self, cx: &[f64; 3], cy: &[f64; 3]) -> bool {
        self.m
            .iter()
            .flatten()
            .chain(cx)
            .chain(cy)
            .all(|v| v.is_finite())
            && self.inner.is_finite()
            && self.weight_sum.is_finite()
    }

    /// Whether `msd` (from λ₁ of these sums) can stand, under the rounding
    /// model of the sums: `true` when msd·W ≥ margin · k · u · G (see
    /// [`Rounding`] for the bound this guarantees). The one trust rule of
    /// every superposition path (f64 sums here, f32 SIMD or GPU sums in
    /// rotgpu); a fit it does not trust is rescored from its points.
    ///
    /// ```
    /// use rotcore::{Correlation, Rounding};
    /// // Identical sets: G − 2λ₁ = 0, nothing to trust in the rounding.
    /// let c = Correlation { m: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]], inner: 8.0, weight_sum: 4.0 };
    /// assert!(!c.trusts(c.fit().msd, Rounding::F64));
    /// assert!(c.trusts(1.0, Rounding::F64));
    /// assert!(!c.trusts(1e-4, Rounding::f32_sums(64.0)));
    /// ```
    #[must_use]
    pub fn trusts(&self, msd: f64, rounding: Rounding) -> bool {
        msd * self.weight_sum >= rounding.margin * rounding.noise() * self.inner
    }
}

/// The rounding model of a set of correlation sums, the parameter of the
/// trust rule [`Correlation::trusts`].
///
/// **Bound.** If every element of M and each of the inner products carries
/// at most `roundings` = k roundings of relative size `unit` = u (so
/// |ΔMₐ_b| ≤ k u Σ wᵢ |x̃ᵢₐ||ỹᵢ_b| ≤ k u G/2), then λ₁ — an eigenvalue of
/// the key matrix, whose elements are sums of three Mₐ_b — moves by at
/// most 3 k u G/2 and G by k u G, so the mean square (G − 2λ₁)/W is off by
/// at most δ = 4 k u G/W. A fit is trusted only where msd ≥ margin · k u
/// G/W, so a trusted mean square is within 4/margin of its own value
/// (the RMSD within 2/margin); below, the RMSD is recomputed from the
/// points in f64, exact to the rounding of the points themselves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rounding {
    /// The unit roundoff of the sums (ε of their type).
    pub unit: f64,
    /// The most roundings any one sum carries.
    pub roundings: f64,
    /// How far above the noise δ/4 a mean square must lie to stand.
    pub margin: f64,
}

impl Rounding {
    /// Sums in f64 (rotcore's own fits): 16 roundings of ε64, margin 10⁸
    /// (a trusted RMSD within 2·10⁻⁸ of itself).
    pub const F64: Self = Self {
        unit: f64::EPSILON,
        roundings: 16.0,
        margin: 1e8,
    };

    /// Sums of f32 products carrying at most `roundings` roundings of ε32
    /// each (SIMD lanes, GPU reductions), margin 100 (a trusted RMSD within
    /// 2 % of itself — noise far below the f32 coordinates' own rounding).
    ///
    /// ```
    /// use rotcore::Rounding;
    /// let r = Rounding::f32_sums(16.0);
    /// assert_eq!(r.noise(), 16.0 * f64::from(f32::EPSILON));
    /// ```
    #[must_use]
    pub fn f32_sums(roundings: f64) -> Self {
        Self {
            unit: f64::from(f32::EPSILON),
            roundings,
            margin: 100.0,
        }
    }

    /// k·u: the relative rounding of one sum.
    #[must_use]
    pub fn noise(self) -> f64 {
        self.roundings * self.unit
    }
}

/// The eigenvector of the simple eigenvalue `lambda` of the symmetric
/// `key` (order ρ, λ, μ, ν) as the largest column of adj(key − λI), or
/// `None` when every column is small against `scale³` (a double root).
fn adjugate_eigenvector(key: &[[f64; 4]; 4], lambda: f64, scale: f64) -> Option<Quaternion<f64>> {
    let mut b = *key;
    for (i, row) in b.iter_mut().enumerate() {
        row[i] -= lambda;
    }
    let mut best = [0.0; 4];
    let mut best_norm = 0.0;
    for j in 0..4 {
        // Column j of the adjugate = the cofactors of row j (b is symmetric).
        let col: [f64; 4] = core::array::from_fn(|i| cofactor(&b, j, i));
        let n: f64 = col.iter().map(|c| c * c).sum();
        if n > best_norm {
            best_norm = n;
            best = col;
        }
    }
    let s3 = scale * scale * scale;
    if !(best_norm.is_finite() && best_norm.sqrt() > 1e-7 * s3) {
        return None;
    }
    let k = best_norm.sqrt().recip();
    let q = Quaternion::from_parts_normalized(
        Vec3::new(best[1] * k, best[2] * k, best[3] * k),
        best[0] * k,
    );
    Some(q.canonical())
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The (i, j) cofactor of a 4×4 matrix.
fn cofactor(b: &[[f64; 4]; 4], i: usize, j: usize) -> f64 {
    let rows: [usize; 3] = core::array::from_fn(|k| if k < i { k } else { k + 1 });
    let cols: [usize; 3] = core::array::from_fn(|k| if k < j { k } else { k + 1 });
    let minor: [[f64; 3]; 3] =
        core::array::from_fn(|r| core::array::from_fn(|c| b[rows[r]][cols[c]]));
    let d = det3(&minor);
    if (i + j).is_multiple_of(2) {
        d
    } else {
        -d
    }
}

fn det4(b: &[[f64; 4]; 4]) -> f64 {
    (0..4).map(|j| b[0][j] * cofactor(b, 0, j)).sum()
}

/// Pairs a step of the unweighted pass ([`unweighted_sums`]).
const LANES: usize = 4;

/// Weighted sums about the first pair, then centred (one pass).
struct Accumulator {
    x0: [f64; 3],
    y0: [f64; 3],
    w: f64,
    sx: [f64; 3],
    sy: [f64; 3],
    /// Σ w (|dx|² + |dy|²): G needs only the sum.
    sg: f64,
    sxy: [[f64; 3]; 3],
    count: usize,
}

/// The unweighted sums of a run of pairs about (x0, y0), `LANES` pairs a
/// step into independent partial sums, folded at the end.
#[derive(Default)]
pub(super) struct Sums {
    pub(super) sx: [f64; 3],
    pub(super) sy: [f64; 3],
    pub(super) sg: f64,
    pub(super) sxy: [[f64; 3]; 3],
    /// How many pairs (the first ones) the sums cover.
    pub(super) n: usize,
}

/// The unweighted one-pass sums of the first [`Sums::n`] pairs of
/// `moving` and `fixed` (the rest is left to [`Accumulator::add`]) about
/// (`x0`, `y0`), the first pair: the AVX2 + FMA kernel on interleaved
/// f32 or f64 coordinates where the CPU has it, [`lane_sums`] otherwise.
fn unweighted_sums<P: Point3>(moving: &[P], fixed: &[P], x0: [f64; 3], y0: [f64; 3]) -> Sums {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if let Some(sums) =
        super::avx::unweighted_sums(P::interleaved(moving), P::interleaved(fixed), x0, y0)
    {
        return sums;
    }
    lane_sums(moving, fixed, x0, y0)
}

/// The sums of [`unweighted_sums`]: [`LANES`] pairs a step into
/// independent partial sums (one vector register each), folded at the
/// end. Each step adds one term into each partial sum (Σ|d|² as a tree
/// over the six squares first), so no sum waits on another within a step.
#[allow(clippy::needless_range_loop)]
fn lane_sums<P: Point3>(moving: &[P], fixed: &[P], x0: [f64; 3], y0: [f64; 3]) -> Sums {
    let (xs, _) = moving.as_chunks::<LANES>();
    let (ys, _) = fixed.as_chunks::<LANES>();
    let mut sx = [[0.0f64; LANES]; 3];
    let mut sy = [[0.0f64; LANES]; 3];
    let mut sg = [0.0f64; LANES];
    let mut sxy = [[[0.0f64; LANES]; 3]; 3];
    for (xc, yc) in xs.iter().zip(ys) {
        let px = xc.map(|p| p.xyz());
        let py = yc.map(|p| p.xyz());
        let dx: [[f64; LANES]; 3] =
            core::array::from_fn(|k| core::array::from_fn(|l| px[l][k] - x0[k]));
        let dy: [[f64; LANES]; 3] =
            core::array::from_fn(|k| core::array::from_fn(|l| py[l][k] - y0[k]));
        for l in 0..LANES {
            let gx = dx[0][l] * dx[0][l] + (dx[1][l] * dx[1][l] + dx[2][l] * dx[2][l]);
            let gy = dy[0][l] * dy[0][l] + (dy[1][l] * dy[1][l] + dy[2][l] * dy[2][l]);
            sg[l] += gx + gy;
            for a in 0..3 {
                sx[a][l] += dx[a][l];
                sy[a][l] += dy[a][l];
                for b in 0..3 {
                    sxy[a][b][l] += dx[a][l] * dy[b][l];
                }
            }
        }
    }
    let fold = |v: &[f64; LANES]| (v[0] + v[1]) + (v[2] + v[3]);
    Sums {
        sx: sx.each_ref().map(fold),
        sy: sy.each_ref().map(fold),
        sg: fold(&sg),
        sxy: sxy.each_ref().map(|r| r.each_ref().map(fold)),
        n: xs.len() * LANES,
    }
}

impl Accumulator {
    fn new(x0: [f64; 3], y0: [f64; 3]) -> Self {
        Self {
            x0,
            y0,
            w: 0.0,
            sx: [0.0; 3],
            sy: [0.0; 3],
            sg: 0.0,
            sxy: [[0.0; 3]; 3],
            count: 0,
        }
    }

    #[inline]
    #[allow(clippy::needless_range_loop)]
    fn add(&mut self, x: [f64; 3], y: [f64; 3], w: f64) {
        let dx: [f64; 3] = core::array::from_fn(|k| x[k] - self.x0[k]);
        let dy: [f64; 3] = core::array::from_fn(|k| y[k] - self.y0[k]);
        self.w += w;
        self.count += 1;
        for a in 0..3 {
            self.sx[a] += w * dx[a];
            self.sy[a] += w * dy[a];
            self.sg += w * dx[a] * dx[a] + w * dy[a] * dy[a];
            for b in 0..3 {
                self.sxy[a][b] += w * dx[a] * dy[b];
            }
        }
    }

    /// Every pair with weight 1, in the same single pass as [`Self::add`]:
    /// [`unweighted_sums`] added into `self`, then the tail.
    fn add_all<P: Point3>(&mut self, moving: &[P], fixed: &[P]) {
        let sums = unweighted_sums(moving, fixed, self.x0, self.y0);
        for a in 0..3 {
            self.sx[a] += sums.sx[a];
            self.sy[a] += sums.sy[a];
            for b in 0..3 {
                self.sxy[a][b] += sums.sxy[a][b];
            }
        }
        self.sg += sums.sg;
        #[allow(clippy::cast_precision_loss)]
        let n = sums.n as f64;
        self.w += n;
        self.count += sums.n;
        for (x, y) in moving[sums.n..].iter().zip(&fixed[sums.n..]) {
            self.add(x.xyz(), y.xyz(), 1.0);
        }
    }

    /// The centred moments and the two centroids.
    fn finish(&self) -> (Correlation, [f64; 3], [f64; 3]) {
        let w = self.w;
        let mx: [f64; 3] = core::array::from_fn(|k| self.sx[k] / w);
        let my: [f64; 3] = core::array::from_fn(|k| self.sy[k] / w);
        let m =
            core::array::from_fn(|a| core::array::from_fn(|b| self.sxy[a][b] - self.sx[a] * my[b]));
        let g = self.sg
            - (0..3)
                .map(|k| self.sx[k] * mx[k] + self.sy[k] * my[k])
                .sum::<f64>();
        let cx = core::array::from_fn(|k| self.x0[k] + mx[k]);
        let cy = core::array::from_fn(|k| self.y0[k] + my[k]);
        (
            Correlation {
                m,
                inner: g.max(0.0),
                weight_sum: w,
            },
            cx,
            cy,
        )
    }
}

/// Refuses a fit set that does not determine a rotation: fewer than 3
/// points, or points on one line (their RMS distance from the line through
/// the centroid and the farthest point at most 1e-3 of their RMS distance
/// from the centroid). With `weights`, only points of non-zero weight
/// count (they are unweighted for the test). Any fit of such a set still
/// succeeds, but the rotation about the line (or all of it) is arbitrary.
///
/// # Errors
///
/// [`SuperposeError::Undetermined`], or the weight errors of
/// [`superpose`] (a length mismatch, a negative or non-finite weight).
///
/// # Examples
///
/// ```
/// use rotcore::{determined, SuperposeError};
///
/// let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// assert!(determined(&tri, None).is_ok());
/// let line = [[0.0_f32, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
/// assert_eq!(
///     determined(&line, None),
///     Err(SuperposeError::Undetermined { count: 3, collinear: true })
/// );
/// // The third point has no weight: two points remain.
/// assert_eq!(
///     determined(&tri, Some(&[1.0, 2.0, 0.0][..])),
///     Err(SuperposeError::Undetermined { count: 2, collinear: false })
/// );
/// ```
pub fn determined<P: Point3>(
    points: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<(), SuperposeError> {
    check_weights(points.len(), weights)?;
    let counted = |i: usize| weights.is_none_or(|w| w[i].to_f64() != 0.0);
    let count = (0..points.len()).filter(|&i| counted(i)).count();
    let p = || {
        (0..points.len())
            .filter(move |&i| counted(i))
            .map(|i| points[i].xyz())
    };
    if count >= 3 && !collinear(p, count) {
        return Ok(());
    }
    // Sums that are not finite: a NaN or an infinity is named, not read
    // as a line (the scan runs only on this path).
    if let Some(index) = first_non_finite(points) {
        return Err(SuperposeError::NonFinite {
            what: "points",
            index,
        });
    }
    Err(SuperposeError::Undetermined {
        count,
        collinear: count >= 3,
    })
}

/// The collinearity rule of [`determined`]: points lie on one line when
/// their spread off their best line is at most this fraction of their
/// whole spread (`tr C − λmax ≤ COLLINEAR · tr C`; 1e-3 in RMS distance).
const COLLINEAR: f64 = 1e-6;

/// Whether the `count` (≥ 1) points of `p` lie on one line to 1e-3 of
/// their extent (RMS): [`line_spread`] at most [`COLLINEAR`] of `tr C`.
fn collinear<I: Iterator<Item = [f64; 3]>>(p: impl Fn() -> I, count: usize) -> bool {
    line_spread(p, count).is_none_or(|(tr, off)| off <= COLLINEAR * tr)
}

/// `(tr C, tr C − λmax)` of the `count` (≥ 1) points of `p`, in f64: their
/// whole spread Σ |x − x̄|² and their spread off their best line (the two
/// smaller eigenvalues of the centred scatter matrix C, the least Σ dist²
/// to any line); `None` when `tr C` is zero, infinite or NaN. One pass of sums
/// about the first point, then λmax by Newton's method on C's
/// characteristic cubic from `tr C` (an upper bound; the cubic is convex
/// and increasing there, so the steps fall monotonically onto λmax and
/// the spread off the line is not overstated beyond rounding: to about
/// 1e-7 · tr C where λmax is a double eigenvalue, the cubic's rounding then
/// hiding its last digits, but such a set's spread is at least tr C / 3,
/// far from [`COLLINEAR`]).
#[allow(clippy::cast_precision_loss, clippy::many_single_char_names)]
fn line_spread<I: Iterator<Item = [f64; 3]>>(
    p: impl Fn() -> I,
    count: usize,
) -> Option<(f64, f64)> {
    let mut points = p();
    let o = points.next()?;
    // Σd and the six sums of d dᵀ (xx, yy, zz, xy, xz, yz), d = x − o.
    let (mut s, mut m) = ([0.0_f64; 3], [0.0_f64; 6]);
    for x in points {
        let d = [x[0] - o[0], x[1] - o[1], x[2] - o[2]];
        for k in 0..3 {
            s[k] += d[k];
        }
        m[0] += d[0] * d[0];
        m[1] += d[1] * d[1];
        m[2] += d[2] * d[2];
        m[3] += d[0] * d[1];
        m[4] += d[0] * d[2];
        m[5] += d[1] * d[2];
    }
    let n = count as f64;
    let c = |i: usize, a: usize, b: usize| m[i] - s[a] * s[b] / n;
    let (xx, yy, zz) = (c(0, 0, 0), c(1, 1, 1), c(2, 2, 2));
    let (xy, xz, yz) = (c(3, 0, 1), c(4, 0, 2), c(5, 1, 2));
    let tr = xx + yy + zz;
    if !(tr > 0.0 && tr.is_finite()) {
        return None;
    }
    // The cubic in units of tr C: C/tr is positive semi-definite with trace
    // 1, so its invariants lie in [0, 1] whatever the points' scale (those
    // of C itself, ~tr² and ~tr³, overflow once the points span ~1e51 and
    // underflow below ~1e-51, which made every such set a "line").
    let u = tr.recip();
    let (xx, yy, zz) = (xx * u, yy * u, zz * u);
    let (xy, xz, yz) = (xy * u, xz * u, yz * u);
    let t = xx + yy + zz;
    let i2 = xx * yy - xy * xy + xx * zz - xz * xz + yy * zz - yz * yz;
    let i3 = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
    let mut l = t;
    for _ in 0..100 {
        let f = ((l - t) * l + i2) * l - i3;
        let df = (3.0 * l - 2.0 * t) * l + i2;
        let next = l - f / df;
        if df.is_nan() || df <= 0.0 || next.is_nan() || next >= l {
            break;
        }
        l = next;
    }
    Some((tr, (t - l) * tr))
}

/// The verdict of [`determined`] on the unweighted `points` of a fit whose
/// sums are known, settled without a pass over the whole set where a
/// sample certifies it. `bound` is at least the set's own `tr C` (the
/// fit's G = tr Cₓ + tr C_y). The spread off the best line can only grow
/// as points are added (any line's Σ dist² does), so if a sample of
/// about 16 + √n/8 points spread through the set is already off every line
/// by more than `2 · COLLINEAR · bound`, the whole set is off by more
/// than `COLLINEAR · tr C` and is not collinear. The factor 2 leaves the
/// roundings of both computations (relative to tr C, far below it) no
/// say; where the sample does not certify — fewer than 3 points, a line,
/// a near-line, a set much smaller than its partner — the full rule runs.
fn determined_unweighted_given<P: Point3>(points: &[P], bound: f64) -> Result<(), SuperposeError> {
    if certifying_sample(points, bound).is_some() {
        return Ok(());
    }
    determined(points, None)
}

/// The sample of [`determined_unweighted_given`]: every `n / (16 + √n/8)`-th
/// point; its size when it is off every line by more than
/// `2 · COLLINEAR · bound` (the set is then not collinear), `None` when it
/// is not or there are fewer than 3 points.
fn certifying_sample<P: Point3>(points: &[P], bound: f64) -> Option<usize> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let stride = n / (16 + n.isqrt() / 8).min(n);
    let count = n.div_ceil(stride);
    let sample = || points.iter().step_by(stride).map(Point3::xyz);
    line_spread(sample, count)
        .filter(|&(_, off)| off > 2.0 * COLLINEAR * bound)
        .map(|_| count)
}

/// Checks lengths, finiteness and weights.
fn validate<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<(), SuperposeError> {
    check_lengths(moving, fixed)?;
    check_finite(moving, fixed)?;
    check_weights(moving.len(), weights)
}

/// The sets pair up and are not empty.
fn check_lengths<P: Point3>(moving: &[P], fixed: &[P]) -> Result<(), SuperposeError> {
    if fixed.len() != moving.len() {
        return Err(SuperposeError::LengthMismatch {
            what: "fixed",
            expected: moving.len(),
            found: fixed.len(),
        });
    }
    if moving.is_empty() {
        return Err(SuperposeError::Empty);
    }
    Ok(())
}

/// Every coordinate finite (the first bad one named, moving set first).
fn check_finite<P: Point3>(moving: &[P], fixed: &[P]) -> Result<(), SuperposeError> {
    for (what, set) in [("moving", moving), ("fixed", fixed)] {
        if let Some(index) = first_non_finite(set) {
            return Err(SuperposeError::NonFinite { what, index });
        }
    }
    Ok(())
}

/// The index of the first point with a NaN or infinite coordinate.
fn first_non_finite<P: Point3>(set: &[P]) -> Option<usize> {
    set.iter()
        .position(|p| !p.xyz().iter().all(|c| c.is_finite()))
}

/// One weight a pair, each finite and ≥ 0.
fn check_weights<T: Real>(n: usize, weights: Option<&[T]>) -> Result<(), SuperposeError> {
    if let Some(w) = weights {
        if w.len() != n {
            return Err(SuperposeError::LengthMismatch {
                what: "weights",
                expected: n,
                found: w.len(),
            });
        }
        for (index, v) in w.iter().enumerate() {
            let v = v.to_f64();
            if v.is_infinite() {
                return Err(SuperposeError::NonFinite {
                    what: "weights",
                    index,
                });
            }
            if v.is_nan() || v < 0.0 {
                return Err(SuperposeError::NegativeWeight { index, weight: v });
            }
        }
    }
    Ok(())
}

/// The checks of [`validate`] and the sums of [`correlate`] in one pass
/// over the points: a non-finite coordinate makes the sums non-finite, so
/// the points are scanned for it only then (the same error, the same
/// order of checks, without a second pass over valid input).
fn checked_correlate<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<PairSums, SuperposeError> {
    check_lengths(moving, fixed)?;
    if weights.is_some_and(|w| w.len() != moving.len()) {
        // Nothing to sum: the errors in their order (the last one fails).
        check_finite(moving, fixed)?;
        check_weights(moving.len(), weights)?;
    }
    let sums = correlate(moving, fixed, weights, None);
    if sums
        .as_ref()
        .is_none_or(|s| !s.corr.is_finite(&s.cx, &s.cy))
    {
        check_finite(moving, fixed)?;
    }
    check_weights(moving.len(), weights)?;
    sums.ok_or(SuperposeError::ZeroWeight)
}

#[inline]
fn weight<T: Real>(weights: Option<&[T]>, i: usize) -> f64 {
    weights.map_or(1.0, |w| w[i].to_f64())
}

/// The power of two by which every superposition divides its weights
/// before it sums them: the largest power of two not above the largest
/// weight (1 for no weights). Weights scaled by it lie in (0, 2), so the
/// sums and the key matrix's polynomial neither overflow nor underflow
/// whatever the weights' units — a uniform scaling of the weights changes
/// no fit, and a division by a power of two rounds nothing.
///
/// ```
/// use rotcore::weight_unit;
/// assert_eq!(weight_unit::<f64>(None), 1.0);
/// assert_eq!(weight_unit(Some(&[1.0, 3.0, 2.5][..])), 2.0);
/// let u = weight_unit(Some(&[3e-310_f64][..])); // subnormal
/// assert!(u <= 3e-310 && 2.0 * u > 3e-310 && u.to_bits().count_ones() == 1);
/// ```
#[must_use]
pub fn weight_unit<T: Real>(weights: Option<&[T]>) -> f64 {
    let max = weights.map_or(0.0, |w| w.iter().map(|v| v.to_f64()).fold(0.0, f64::max));
    if !(max > 0.0 && max.is_finite()) {
        return 1.0;
    }
    let bits = max.to_bits();
    if bits >> 52 == 0 {
        // Subnormal: the power of two of its highest set bit.
        f64::from_bits(1u64 << (63 - bits.leading_zeros()))
    } else {
        f64::from_bits(bits & 0x7ff0_0000_0000_0000)
    }
}

/// One pass of sums ([`correlate`]): the correlation, the centroids, the
/// pairs counted, and the [`weight_unit`] the weights were divided by.
struct PairSums {
    corr: Correlation,
    cx: [f64; 3],
    cy: [f64; 3],
    count: usize,
    unit: f64,
}

/// A fit in f64: the solution plus the centroids.
struct Fit {
    corr: Correlation,
    solution: KeySolution,
    cx: [f64; 3],
    cy: [f64; 3],
    count: usize,
    /// The weights' [`weight_unit`]: `corr` sums the weights divided by it.
    unit: f64,
}

impl Fit {
    fn translation(&self) -> Vec3<f64> {
        Vec3::from_array(self.cy) - self.solution.rotation.rotate(Vec3::from_array(self.cx))
    }
    fn into_superposition<T: Real>(self, msd: f64) -> Superposition<T> {
        let t = self.translation();
        Superposition {
            transform: RigidTransform::new(self.solution.rotation.cast(), t.cast()),
            rmsd: T::from_f64(msd.sqrt()),
            weight_sum: T::from_f64(self.corr.weight_sum * self.unit),
            count: self.count,
            det_sign: self.corr.det_sign(),
            solver: self.solution.solver,
        }
    }
}

/// Accumulates over the pairs with `mask[i]` (all when `None`); `None` when
/// the selected weights sum to zero.
fn correlate<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
    mask: Option<&[bool]>,
) -> Option<PairSums> {
    let used = |i: usize| mask.is_none_or(|m| m[i]);
    let first = (0..moving.len()).find(|&i| used(i))?;
    let unit = weight_unit(weights);
    let mut acc = Accumulator::new(moving[first].xyz(), fixed[first].xyz());
    if weights.is_none() && mask.is_none() {
        acc.add_all(moving, fixed);
    } else {
        for (i, (x, y)) in moving.iter().zip(fixed).enumerate() {
            if used(i) {
                acc.add(x.xyz(), y.xyz(), weight(weights, i) / unit);
            }
        }
    }
    if acc.w <= 0.0 {
        return None;
    }
    let (corr, cx, cy) = acc.finish();
    Some(PairSums {
        corr,
        cx,
        cy,
        count: acc.count,
        unit,
    })
}

fn fit_masked<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
    mask: Option<&[bool]>,
) -> Result<(Fit, f64), SuperposeError> {
    let sums = correlate(moving, fixed, weights, mask).ok_or(SuperposeError::ZeroWeight)?;
    Ok(solve(sums, moving, fixed, weights, mask))
}

/// The fit from the sums of [`correlate`], and its mean square (from λ₁,
/// or from the points where λ₁ lies near the rounding noise).
fn solve<P: Point3>(
    PairSums {
        corr,
        cx,
        cy,
        count,
        unit,
    }: PairSums,
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
    mask: Option<&[bool]>,
) -> (Fit, f64) {
    let solution = corr.fit();
    let fit = Fit {
        corr,
        solution,
        cx,
        cy,
        count,
        unit,
    };
    let msd = if corr.near_noise(solution.msd) {
        direct_msd(&fit, moving, fixed, weights, mask)
    } else {
        solution.msd
    };
    (fit, msd)
}

/// Σ wᵢ |R(xᵢ − x̄) − (yᵢ − ȳ)|² / W, evaluated from the points.
fn direct_msd<P: Point3>(
    fit: &Fit,
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
    mask: Option<&[bool]>,
) -> f64 {
    let r = fit.solution.rotation.to_matrix();
    let (cx, cy) = (Vec3::from_array(fit.cx), Vec3::from_array(fit.cy));
    let unit = fit.unit;
    let mut s = 0.0;
    for (i, (x, y)) in moving.iter().zip(fixed).enumerate() {
        if mask.is_none_or(|m| m[i]) {
            let d = r.mul_vec(Vec3::from_array(x.xyz()) - cx) - (Vec3::from_array(y.xyz()) - cy);
            s += weight(weights, i) / unit * d.norm_squared();
        }
    }
    s / fit.corr.weight_sum
}

/// The best proper rigid transform taking `moving` onto `fixed` (pairs
/// matched by index), minimising Σ wᵢ |R xᵢ + t − yᵢ|²; `weights` `None`
/// weighs every pair 1.
///
/// ## Method
/// For pairs (xᵢ moving, yᵢ fixed) with weights wᵢ ≥ 0, both sets are
/// centred on their weighted centroids x̄, ȳ and the correlation matrix
/// M = Σ wᵢ (xᵢ − x̄)(yᵢ − ȳ)ᵀ and the inner products
/// G = Σ wᵢ |xᵢ − x̄|² + Σ wᵢ |yᵢ − ȳ|² are formed, in `f64` whatever the
/// scalar type of the points (one pass; the sums are taken about the first
/// pair, so coordinates far from the origin lose no digits). The rotation
/// that maximises Σ wᵢ (yᵢ − ȳ)·R(xᵢ − x̄) is the eigenvector of the largest
/// eigenvalue λ₁ of the symmetric traceless 4×4 *key matrix* K(M) of
/// Diamond (1988, Acta Cryst. A44, 211) and Horn (1987), read as
/// (λ, μ, ν, ρ) of docs/SPEC.md §6, and the weighted mean-square deviation after
/// the fit is (G − 2λ₁)/W with W = Σ wᵢ.
///
/// λ₁ is found as in QCP (Theobald 2005, Acta Cryst. A61, 478): Newton's
/// method on the characteristic polynomial
/// P(λ) = λ⁴ − 2‖M‖²_F λ² − 8 det(M) λ + det K, started at G/2, an upper
/// bound of λ₁ above which P is convex, so the iteration descends
/// monotonically and quadratically onto λ₁. The eigenvector is the
/// largest column of the adjugate of K − λ₁I (Liu, Agrafiotis & Theobald
/// 2010, J. Comput. Chem. 31, 1561): the eigenvector scaled by the product
/// of the gaps to the other eigenvalues.
///
/// Where that product (nearly) vanishes — λ₁ is a double root, as for
/// collinear sets, where the rotation about the line is not determined —
/// or Newton does not settle within a few steps, the cyclic Jacobi
/// eigen-solver of [`Rotation3::try_nearest`] (unconditionally convergent)
/// takes over and λ₁ is evaluated as tr(Rᵀ Mᵀ). [`Superposition::solver`]
/// says which path was taken.
///
/// ## Accuracy
/// The rotation is accurate to a few ulps of `f64` times the conditioning
/// of the fit (the inverse of the relative eigenvalue gap). The RMSD from
/// λ₁ carries an absolute error of about 16 ε G/W in the *mean square*
/// (ε = 2⁻⁵²), harmless unless the fit is nearly perfect; when the mean
/// square falls below 10⁸ times that noise floor the RMSD is recomputed
/// directly as √(Σ wᵢ |R xᵢ + t − yᵢ|² / W), so that identical sets give an
/// RMSD at rounding level rather than √ε × their size. Against an
/// independent SVD (Kabsch) reference the RMSD agrees to 1e-9 Å or better
/// on protein-sized sets (tests/superpose.rs), for `f32` input too (the
/// sums are in `f64`).
///
/// Mirror images get the best *proper* rotation; the sign of det M is
/// reported ([`Superposition::det_sign`]) so that a caller can tell that a
/// reflection would have fitted better.
///
/// ```
/// use rotcore::{superpose, Quaternion, Vec3};
/// let moving = [[0.0_f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]];
/// // The fixed set is `moving` turned 90° about Z and shifted.
/// let q = Quaternion::from_axis_angle_unchecked(Vec3::Z, core::f64::consts::FRAC_PI_2);
/// let shift = Vec3::new(5.0, 0.0, 0.0);
/// let fixed = moving.map(|p| (q.rotate(Vec3::from_array(p)) + shift).to_array());
/// let fit = superpose(&moving, &fixed, None).unwrap();
/// assert!(fit.rmsd < 1e-12);
/// assert!(fit.transform.rotation.angle_to(&q) < 1e-12);
/// assert!((fit.transform.translation - shift).norm() < 1e-12);
/// assert_eq!(fit.count, 4);
///
/// // A mirror image: the best proper rotation cannot reach it, and det M < 0 says so.
/// let a = [[1.0_f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]];
/// let b = a.map(|p| [p[0], p[1], -p[2]]);
/// let fit = superpose(&a, &b, Some(&[1.0, 1.0, 2.0, 1.0])).unwrap();
/// assert_eq!(fit.det_sign, -1);
/// assert!(fit.rmsd > 0.1);
/// assert_eq!(fit.weight_sum, 5.0);
/// ```
///
/// # Errors
/// [`SuperposeError::LengthMismatch`], [`SuperposeError::Empty`],
/// [`SuperposeError::NonFinite`], [`SuperposeError::NegativeWeight`],
/// [`SuperposeError::ZeroWeight`].
pub fn superpose<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<Superposition<P::Scalar>, SuperposeError> {
    let sums = checked_correlate(moving, fixed, weights)?;
    let (fit, msd) = solve(sums, moving, fixed, weights, None);
    Ok(fit.into_superposition(msd))
}

/// [`superpose`] and the verdict of [`determined`] on each set,
/// `[moving, fixed]` (`Ok(())` or [`SuperposeError::Undetermined`]): for
/// callers that refuse a fit whose rotation is arbitrary. Unweighted, the
/// verdicts come from the fit's own sums and a sample of each set (see
/// [`determined`]; the same verdict on every input), not from two more
/// passes over each set; weighted, [`determined`] runs as it stands.
///
/// ```
/// use rotcore::{superpose_determined, SuperposeError};
/// let tri = [[0.0_f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let line = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
/// let (fit, [moving, fixed]) = superpose_determined(&tri, &line, None).unwrap();
/// assert_eq!(fit.count, 3);
/// assert_eq!(moving, Ok(()));
/// assert_eq!(fixed, Err(SuperposeError::Undetermined { count: 3, collinear: true }));
/// ```
///
/// # Errors
/// As [`superpose`]; the verdicts are only formed for a fit that succeeds.
#[allow(clippy::type_complexity)]
pub fn superpose_determined<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<(Superposition<P::Scalar>, [Result<(), SuperposeError>; 2]), SuperposeError> {
    let sums = checked_correlate(moving, fixed, weights)?;
    let verdicts = [moving, fixed].map(|set| match weights {
        None => determined_unweighted_given(set, sums.corr.inner),
        Some(_) => determined(set, weights),
    });
    let (fit, msd) = solve(sums, moving, fixed, weights, None);
    Ok((fit.into_superposition(msd), verdicts))
}

/// The weighted RMSD after the best superposition, without forming the
/// rotation (λ₁ by Newton only; the rotation is formed only when the fit
/// is so close that the RMSD must be recomputed from the points).
///
/// ```
/// use rotcore::{superpose, superposed_rmsd};
/// let a = [[0.0_f64, 0.0, 0.0], [1.5, 0.0, 0.0], [1.5, 1.5, 0.0], [1.5, 1.5, 1.5]];
/// let b = [[0.1, 0.0, 0.0], [1.4, 0.1, 0.0], [1.6, 1.5, 0.1], [1.5, 1.4, 1.6]];
/// let r = superposed_rmsd(&a, &b, None).unwrap();
/// assert!((r - superpose(&a, &b, None).unwrap().rmsd).abs() < 1e-12);
/// ```
///
/// # Errors
/// As [`superpose`].
pub fn superposed_rmsd<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<P::Scalar, SuperposeError> {
    let sums = checked_correlate(moving, fixed, weights)?;
    let (msd, trusted) = sums.corr.msd();
    if trusted {
        return Ok(P::Scalar::from_f64(msd.sqrt()));
    }
    let (_, msd) = solve(sums, moving, fixed, weights, None);
    Ok(P::Scalar::from_f64(msd.sqrt()))
}

/// The weighted RMSD between `transform` applied to `a` and `b`, with no
/// fitting: score a fit made on one subset (say Cα) on another (all heavy
/// atoms). Accumulated in `f64`.
///
/// ```
/// use rotcore::{rmsd_with, superpose};
/// let ca_moving = [[0.0_f64, 0.0, 0.0], [3.8, 0.0, 0.0], [3.8, 3.8, 0.0]];
/// let ca_fixed = [[1.0, 0.0, 0.0], [4.8, 0.0, 0.0], [4.8, 3.8, 0.0]];
/// let fit = superpose(&ca_moving, &ca_fixed, None).unwrap();
/// let heavy_moving = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]];
/// let heavy_fixed = [[1.0, 0.0, 0.0], [2.0, 1.0, 1.5]];
/// let r = rmsd_with(&fit.transform, &heavy_moving, &heavy_fixed, None).unwrap();
/// assert!((r - (0.25_f64 / 2.0).sqrt()).abs() < 1e-12);
/// ```
///
/// # Errors
/// As [`superpose`].
pub fn rmsd_with<P: Point3>(
    transform: &RigidTransform<P::Scalar>,
    a: &[P],
    b: &[P],
    weights: Option<&[P::Scalar]>,
) -> Result<P::Scalar, SuperposeError> {
    validate(a, b, weights)?;
    let r = transform.rotation.cast::<f64>().to_matrix();
    let t = transform.translation.cast::<f64>();
    let (mut s, mut w, unit) = (0.0, 0.0, weight_unit(weights));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let wi = weight(weights, i) / unit;
        let d = r.mul_vec(Vec3::from_array(x.xyz())) + t - Vec3::from_array(y.xyz());
        s += wi * d.norm_squared();
        w += wi;
    }
    if w <= 0.0 {
        return Err(SuperposeError::ZeroWeight);
    }
    Ok(P::Scalar::from_f64((s / w).sqrt()))
}

/// Iterative outlier rejection (as in gemmi): fit, keep the pairs within
/// `cutoff × RMSD` of their partners, refit on those, up to `cycles` times
/// or until no pair is dropped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trim {
    /// The distance limit as a multiple of the current RMSD (gemmi uses 2).
    pub cutoff: f64,
    /// The number of trimming cycles (0: a plain fit).
    pub cycles: u32,
}

/// [`superpose`] with iterative outlier rejection ([`Trim`]). On return
/// `kept[i]` says whether pair `i` is in the final fit, and
/// [`Superposition::count`] is the number kept. A cycle whose survivors
/// would weigh nothing (no pair within the cutoff, or only pairs of
/// weight zero) is an error, not a fit quietly left untrimmed; a fit at
/// the rounding floor (an exact copy) is not trimmed at all.
///
/// ```
/// use rotcore::{superpose_trimmed, Trim};
/// let fixed: Vec<[f64; 3]> =
///     (0..20).map(|i| [f64::from(i), f64::from(i * i % 7), 0.5]).collect();
/// let mut moving = fixed.clone();
/// moving[3][2] += 10.0; // one outlier
/// let mut kept = vec![false; 20];
/// let trim = Trim { cutoff: 2.0, cycles: 3 };
/// let fit = superpose_trimmed(&moving, &fixed, None, trim, &mut kept).unwrap();
/// assert_eq!(fit.count, 19);
/// assert!(!kept[3]);
/// assert!(fit.rmsd < 1e-9);
/// ```
///
/// # Errors
/// As [`superpose`]; [`SuperposeError::LengthMismatch`] for `kept`,
/// [`SuperposeError::BadCutoff`], [`SuperposeError::TrimmedAway`]
/// (`kept` then holds the pairs of the last fit made).
pub fn superpose_trimmed<P: Point3>(
    moving: &[P],
    fixed: &[P],
    weights: Option<&[P::Scalar]>,
    trim: Trim,
    kept: &mut [bool],
) -> Result<Superposition<P::Scalar>, SuperposeError> {
    validate(moving, fixed, weights)?;
    if kept.len() != moving.len() {
        return Err(SuperposeError::LengthMismatch {
            what: "kept",
            expected: moving.len(),
            found: kept.len(),
        });
    }
    if !(trim.cutoff.is_finite() && trim.cutoff > 0.0) {
        return Err(SuperposeError::BadCutoff {
            cutoff: trim.cutoff,
        });
    }
    kept.fill(true);
    let (mut fit, mut msd) = fit_masked(moving, fixed, weights, None)?;
    for _ in 0..trim.cycles {
        // A fit at the rounding floor of its sums (100 × 16 ε G/W) has
        // nothing to trim: its residuals are rounding noise, and cutting
        // them kept a random subset of an exact copy, or none.
        if msd <= 1600.0 * f64::EPSILON * fit.corr.inner / fit.corr.weight_sum {
            break;
        }
        let limit = trim.cutoff * trim.cutoff * msd;
        let r = fit.solution.rotation.to_matrix();
        let t = fit.translation();
        let within = |i: usize| {
            let d =
                r.mul_vec(Vec3::from_array(moving[i].xyz())) + t - Vec3::from_array(fixed[i].xyz());
            d.norm_squared() <= limit
        };
        let (keep_count, keep_weight) = (0..moving.len())
            .filter(|&i| kept[i] && within(i))
            .fold((0, 0.0), |(n, w), i| (n + 1, w + weight(weights, i)));
        // Stop when nothing is dropped; refuse survivors that weigh nothing.
        if keep_count == fit.count {
            break;
        }
        if keep_weight <= 0.0 {
            return Err(SuperposeError::TrimmedAway {
                kept: keep_count,
                cutoff: trim.cutoff,
            });
        }
        for (i, k) in kept.iter_mut().enumerate() {
            *k = *k && within(i);
        }
        (fit, msd) = fit_masked(moving, fixed, weights, Some(kept))?;
    }
    Ok(fit.into_superposition(msd))
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use std::vec::Vec;
    use testkit::{scatter_eigenvalues, SplitMix64};

    /// `(tr C, λ₁ + λ₂, λ₃ − λ₂)` of the centred scatter matrix (λ₁ ≤ λ₂ ≤ λ₃),
    /// by nalgebra's symmetric eigenvalues.
    fn reference(p: &[[f64; 3]]) -> (f64, f64, f64) {
        let e = scatter_eigenvalues(p);
        (e.iter().sum(), e[0] + e[1], e[2] - e[1])
    }

    /// Pairs a sum path covers, by the rule it documents: the AVX2 + FMA
    /// kernel takes whole steps of four pairs after the first (whose terms
    /// are zero), `lane_sums` whole chunks of [`LANES`].
    fn covered(len: usize, vector: bool) -> usize {
        if vector {
            if len < 5 {
                1
            } else {
                1 + 4 * ((len - 5) / 4 + 1)
            }
        } else {
            len / LANES * LANES
        }
    }

    /// The fast paths run where they should and cover what they say: on an
    /// x86-64 CPU with AVX2 and FMA the vector kernel for f32 and f64 sets,
    /// stored as arrays or as [`Vec3`], elsewhere (and for other point
    /// types) [`lane_sums`]; either way the sums are those of the pairs
    /// they cover, one by one. (The fits' results are the same whichever
    /// path runs, since the caller adds the rest pair by pair, so only this
    /// test sees a fast path switched off or shortened.)
    #[test]
    fn the_sum_paths_cover_what_they_document() {
        #[derive(Clone, Copy)]
        struct Own([f64; 3]);
        impl Point3 for Own {
            type Scalar = f64;
            fn xyz(&self) -> [f64; 3] {
                self.0
            }
        }
        let vector = cfg!(all(feature = "std", target_arch = "x86_64")) && {
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            let has = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
            #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
            let has = false;
            has
        };
        #[allow(clippy::cast_precision_loss)]
        let point = |i: usize, k: f64| {
            let t = i as f64 * 0.731 + k;
            [
                100.0 + 12.0 * t.sin(),
                -50.0 + 9.0 * (1.3 * t).cos(),
                0.5 * t,
            ]
        };
        for len in [5, 6, 8, 9, 12, 13, 16, 17, 100, 3341] {
            let x: Vec<[f64; 3]> = (0..len).map(|i| point(i, 0.0)).collect();
            let y: Vec<[f64; 3]> = (0..len).map(|i| point(i, 0.4)).collect();
            let (x0, y0) = (x[0], y[0]);
            let check = |s: &Sums, want: usize, what: &str| {
                assert_eq!(s.n, want, "{what}, {len} pairs");
                let mut acc = Accumulator::new(x0, y0);
                for (a, b) in x[..want].iter().zip(&y[..want]) {
                    acc.add(*a, *b, 1.0);
                }
                let tol = 1e-9 * 1e4 * f64::from(u32::try_from(len).unwrap());
                assert!((s.sg - acc.sg).abs() <= tol, "{what}: Σ|d|²");
                for a in 0..3 {
                    assert!((s.sx[a] - acc.sx[a]).abs() <= tol, "{what}: Σx");
                    assert!((s.sy[a] - acc.sy[a]).abs() <= tol, "{what}: Σy");
                    for b in 0..3 {
                        assert!((s.sxy[a][b] - acc.sxy[a][b]).abs() <= tol, "{what}: Σxy");
                    }
                }
            };
            let fast = covered(len, vector);
            check(&unweighted_sums(&x, &y, x0, y0), fast, "f64 arrays");
            let xv: Vec<Vec3<f64>> = x.iter().map(|p| Vec3::from_array(*p)).collect();
            let yv: Vec<Vec3<f64>> = y.iter().map(|p| Vec3::from_array(*p)).collect();
            check(&unweighted_sums(&xv, &yv, x0, y0), fast, "f64 Vec3");
            #[allow(clippy::cast_possible_truncation)]
            let narrow = |v: &[[f64; 3]]| -> Vec<[f32; 3]> {
                v.iter().map(|p| p.map(|c| c as f32)).collect()
            };
            let (x32, y32) = (narrow(&x), narrow(&y));
            let s32 = unweighted_sums(&x32, &y32, x32[0].map(f64::from), y32[0].map(f64::from));
            assert_eq!(s32.n, fast, "f32 arrays, {len} pairs");
            let xv32: Vec<Vec3<f32>> = x32.iter().map(|p| Vec3::from_array(*p)).collect();
            let yv32: Vec<Vec3<f32>> = y32.iter().map(|p| Vec3::from_array(*p)).collect();
            let sv32 = unweighted_sums(&xv32, &yv32, x32[0].map(f64::from), y32[0].map(f64::from));
            assert_eq!(sv32.n, fast, "f32 Vec3, {len} pairs");
            let xo: Vec<Own> = x.iter().map(|p| Own(*p)).collect();
            let yo: Vec<Own> = y.iter().map(|p| Own(*p)).collect();
            check(
                &unweighted_sums(&xo, &yo, x0, y0),
                covered(len, false),
                "own points",
            );
            check(&lane_sums(&x, &y, x0, y0), covered(len, false), "lane_sums");
        }
    }

    /// The sampled shortcut certifies what it should, from a sample of
    /// about 16 + √n/8 points (between that and twice it): clouds and planes
    /// of 3 to 20,000 points at scales 1e-3 to 1e3, the bound their G; not
    /// lines, near-lines within the rule, or a set far smaller than the
    /// bound. (A shortcut that never certifies changes no verdict, since
    /// `determined` then runs, so only this test sees it.)
    #[test]
    fn the_sampled_shortcut_certifies_spread_sets() {
        let mut rng = SplitMix64(91);
        for n in [3usize, 4, 17, 100, 1000, 20_000] {
            for scale in [1e-3, 1.0, 1e3] {
                let cloud: Vec<[f64; 3]> = (0..n).map(|_| rng.point(scale)).collect();
                let flat: Vec<[f64; 3]> = (0..n)
                    .map(|_| {
                        let (a, b) = (rng.unit() * scale, rng.unit() * scale);
                        [a + 3.0 * scale, b - a, 0.5 * a]
                    })
                    .collect();
                for set in [&cloud, &flat] {
                    let (tr, _, _) = reference(set);
                    // G of a pair of such sets: tr Cx + tr Cy.
                    let got = certifying_sample(set, 2.0 * tr);
                    #[allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)]
                    let about = (16.0 + (n as f64).sqrt() / 8.0).min(n as f64) as usize;
                    let size =
                        got.unwrap_or_else(|| panic!("{n} points at {scale}: not certified"));
                    assert!(
                        size >= about.min(n) && size <= 2 * about + 1,
                        "{n} points: a sample of {size}, about {about} documented"
                    );
                    assert_eq!(determined_unweighted_given(set, 2.0 * tr), Ok(()));
                    // Against a partner 1e7 times larger the sample cannot
                    // certify (the full rule decides).
                    assert_eq!(certifying_sample(set, 1e7 * tr), None);
                }
                let dir = rng.point(1.0);
                let line: Vec<[f64; 3]> = (0..n)
                    .map(|_| {
                        let a = rng.unit() * scale;
                        let e = rng.point(scale * 1e-5);
                        core::array::from_fn(|k| a * dir[k] + e[k])
                    })
                    .collect();
                let (tr, _, _) = reference(&line);
                assert_eq!(certifying_sample(&line, 2.0 * tr), None, "{n} on a line");
            }
        }
        assert_eq!(
            certifying_sample(&[[0.0, 0.0, 0.0], [1.0, 2.0, 0.0]], 1e-9),
            None
        );
    }

    /// `line_spread` is the spread off the best line to rounding (relative
    /// to tr C; to ~√ε at a double largest eigenvalue) for clouds, planes,
    /// discs and regular polygons, lines with spreads
    /// off them from 1e-2 to 1e-8 of their extent, and a first point far
    /// from the centroid. The verdicts only compare it with thresholds, so
    /// this is where its value is checked.
    #[test]
    fn line_spread_is_the_spread_off_the_best_line() {
        let mut rng = SplitMix64(90);
        let mut sets: Vec<Vec<[f64; 3]>> = Vec::new();
        for _ in 0..5 {
            sets.push((0..40).map(|_| rng.point(10.0)).collect());
        }
        for _ in 0..5 {
            // A tilted plane.
            let (u, v) = (rng.point(1.0), rng.point(1.0));
            sets.push(
                (0..30)
                    .map(|_| {
                        let (a, b) = (rng.unit() * 8.0, rng.unit() * 3.0);
                        core::array::from_fn(|k| 5.0 + a * u[k] + b * v[k])
                    })
                    .collect(),
            );
        }
        for (sa, sb, sc) in [(8.0, 8.5, 2.5), (8.0, 8.0, 0.0), (6.0, 6.0, 6.0)] {
            // Two (or three) near-equal large spreads: a double largest root,
            // where Newton's method converges slowly and its guards decide.
            let (u, v) = (rng.point(1.0), rng.point(1.0));
            let w = rng.point(1.0);
            sets.push(
                (0..36)
                    .map(|_| {
                        let (a, b, c) = (rng.unit() * sa, rng.unit() * sb, rng.unit() * sc);
                        core::array::from_fn(|k| 2.0 + a * u[k] + b * v[k] + c * w[k])
                    })
                    .collect(),
            );
        }
        for radius in [7.0, 1e-3, 1e4] {
            // A regular 12-gon in a tilted plane, ±1 % out of it: tr C has
            // a double largest eigenvalue to rounding.
            let (u, v) = ([0.6, 0.8, 0.0], [-0.48, 0.36, 0.8]);
            let n = [0.64, -0.48, 0.6];
            sets.push(
                (0..12)
                    .map(|i| {
                        let phi = core::f64::consts::PI * f64::from(i) / 6.0;
                        let (s, c) = phi.sin_cos();
                        let z = if i % 2 == 0 { 0.01 } else { -0.01 };
                        core::array::from_fn(|k| radius * (c * u[k] + s * v[k] + z * n[k]))
                    })
                    .collect(),
            );
        }
        for off in [1e-2, 1e-4, 1e-6, 1e-8] {
            let dir = rng.point(1.0);
            sets.push(
                (0..25)
                    .map(|i| {
                        let e = rng.point(off);
                        let a = if i == 0 { 40.0 } else { rng.unit() * 20.0 };
                        core::array::from_fn(|k| -3.0 + a * dir[k] + e[k])
                    })
                    .collect(),
            );
        }
        for p in &sets {
            let (tr, spread) = line_spread(|| p.iter().copied(), p.len()).unwrap();
            let (want_tr, want, gap) = reference(p);
            assert!(
                (tr - want_tr).abs() <= 1e-12 * want_tr,
                "{tr} against {want_tr}"
            );
            // A simple largest root to rounding; a double one (gap ≪ tr)
            // to ~√ε, where the cubic's rounding hides the last digits.
            let tol = if gap > 1e-3 * want_tr { 1e-11 } else { 3e-7 };
            assert!(
                (spread - want).abs() <= tol * want_tr,
                "{spread} against {want} (tr {want_tr}, gap {gap})"
            );
        }
        // tr C zero (one point repeated), infinite or NaN: no spread.
        let same = [[1.0, 2.0, 3.0]; 4];
        assert_eq!(line_spread(|| same.iter().copied(), 4), None);
        let huge = [[0.0, 0.0, 0.0], [1e300, 0.0, 0.0], [0.0, -1e300, 0.0]];
        assert_eq!(line_spread(|| huge.iter().copied(), 3), None);
        let nan = [[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert_eq!(line_spread(|| nan.iter().copied(), 3), None);
    }
}
