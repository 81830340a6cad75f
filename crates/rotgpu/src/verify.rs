//! Checking a batch result against the f64 reference.
//!
//! **The accepted bound**, per component i of every point p:
//!
//! ```text
//! |result_i − ref64_i| ≤ 4 ε32 (|t_i| + Σ_j |R_ij| |p_j|)
//! ```
//!
//! with ε32 = 2⁻²³ and ref64 = R p + t in f64 from the same f32 input. The
//! matrix kernel meets it: rounding R and t to f32 costs ε32/2 relative per
//! element and the three multiply-adds at most 3 ε32/2 · (|t_i| + Σ|R_ij p_j|).
//!
//! The S·S kernel ([`crate::Kernel::DiamondSS`]) forms S(S x) with
//! intermediate terms of size |q|²·|p| that cancel (e.g. ρ² − ν² in a
//! diagonal element), so its error scales with the whole point, not with
//! `Σ|R_ij||p_j|` of one row: it is held to
//! `8 ε32 (|t_i| + ‖p‖₁)` instead ([`Bound::Homogeneous`]).

use crate::affine::reference_point;
use rotcore::RigidTransform;

/// Machine epsilon of f32, as f64.
pub const EPS32: f64 = f32::EPSILON as f64;

/// Which error bound a result is held to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// `4 ε32 (|t_i| + Σ_j |R_ij||p_j|)`: the matrix kernel and the CPU path.
    Matrix,
    /// `8 ε32 (|t_i| + Σ_j |p_j|)`: the S·S kernel.
    Homogeneous,
}

impl Bound {
    /// The bound for component `i` of point `p`.
    #[must_use]
    #[inline]
    pub fn component(self, r: &[[f64; 3]; 3], t: &[f64; 3], p: [f32; 3], i: usize) -> f64 {
        let pa = p.map(|x| f64::from(x).abs());
        match self {
            Self::Matrix => {
                4.0 * EPS32
                    * (t[i].abs()
                        + r[i][0].abs() * pa[0]
                        + r[i][1].abs() * pa[1]
                        + r[i][2].abs() * pa[2])
            }
            Self::Homogeneous => 8.0 * EPS32 * (t[i].abs() + pa[0] + pa[1] + pa[2]),
        }
    }
}

/// Agreement of a result with the f64 reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// Points compared.
    pub points: usize,
    /// Largest absolute component error.
    pub max_abs: f64,
    /// 99th percentile of the per-point largest absolute error.
    pub p99_abs: f64,
    /// Largest difference in f32 ulps from the reference rounded to f32,
    /// over the components where an ulp means something: those not
    /// dominated by cancellation (|reference| at least 1/8 of the bound's
    /// scale `|t_i| + Σ_j |R_ij||p_j|`). Near-zero components — where one
    /// ulp is tiny against the error the bound allows — are judged by
    /// `max_bound_ratio` alone. `None` when no component qualifies.
    pub max_ulp: Option<u64>,
    /// 99th percentile of the per-point largest ulp difference (same
    /// components as `max_ulp`).
    pub p99_ulp: Option<u64>,
    /// How many components the ulp figures cover.
    pub ulp_components: usize,
    /// Largest error divided by its bound (≤ 1 means within the bound).
    pub max_bound_ratio: f64,
    /// The bound used.
    pub bound: Bound,
}

impl Report {
    /// `true` when every component is within its bound.
    #[must_use]
    pub fn within_bound(&self) -> bool {
        self.max_bound_ratio <= 1.0
    }
}

/// Distance in ulps between two finite f32 values (through the ordered
/// integer representation).
///
/// # Examples
///
/// ```
/// use rotgpu::ulp_distance;
/// assert_eq!(ulp_distance(1.0, 1.0 + f32::EPSILON), 1);
/// assert_eq!(ulp_distance(-0.0, 0.0), 0);
/// ```
#[must_use]
pub fn ulp_distance(a: f32, b: f32) -> u64 {
    fn key(x: f32) -> i64 {
        let bits = i64::from(x.to_bits() as i32);
        if bits < 0 {
            i64::from(i32::MIN) - bits
        } else {
            bits
        }
    }
    key(a).abs_diff(key(b))
}

/// Compares `result` (the transform of `input` by `t`) with the f64 reference.
///
/// # Panics
/// If `result` and `input` differ in length.
///
/// # Examples
///
/// ```
/// use rotcore::{Quaternion, RigidTransform, Vec3};
/// use rotgpu::{compare, Bound, DeviceChoice, Rotator};
/// let t = RigidTransform::new(Quaternion::from_axis_angle_unchecked(Vec3::Z, 0.3), Vec3::X);
/// let atoms = vec![[10.0f32, -3.0, 2.0]; 64];
/// let mut out = vec![[0.0f32; 3]; atoms.len()];
/// Rotator::new(DeviceChoice::Cpu)?.transform(&atoms, &t, &mut out)?;
/// assert!(compare(&atoms, &out, &t, Bound::Matrix).within_bound());
/// // One coordinate off by 1e-3 Å is far outside 4 ε32 of the point.
/// out[7][1] += 1e-3;
/// let report = compare(&atoms, &out, &t, Bound::Matrix);
/// assert!(!report.within_bound() && report.max_abs > 9e-4);
/// # Ok::<(), rotgpu::GpuError>(())
/// ```
#[must_use]
pub fn compare(
    input: &[[f32; 3]],
    result: &[[f32; 3]],
    t: &RigidTransform<f64>,
    bound: Bound,
) -> Report {
    assert_eq!(input.len(), result.len(), "result and input lengths differ");
    use rayon::prelude::*;
    let r = t.rotation.to_matrix().m;
    let tr = t.translation.to_array();
    let per_point: Vec<(f64, Option<u64>, f64, usize)> = input
        .par_iter()
        .zip(result.par_iter())
        .map(|(p, g)| {
            let want = reference_point(t, *p);
            let mut abs = 0.0f64;
            let mut ulp: Option<u64> = None;
            let mut counted = 0;
            let mut ratio = 0.0f64;
            for i in 0..3 {
                let e = (f64::from(g[i]) - want[i]).abs();
                // NaN-aware: a NaN result is an infinite error.
                abs = if e.is_nan() {
                    f64::INFINITY
                } else {
                    abs.max(e)
                };
                let scale = Bound::Matrix.component(&r, &tr, *p, i) / (4.0 * EPS32);
                if want[i].abs() >= scale / 8.0 {
                    #[allow(clippy::cast_possible_truncation)]
                    let w32 = want[i] as f32;
                    let d = if g[i].is_finite() {
                        ulp_distance(g[i], w32)
                    } else {
                        u64::MAX
                    };
                    ulp = Some(ulp.map_or(d, |u| u.max(d)));
                    counted += 1;
                }
                let b = bound.component(&r, &tr, *p, i);
                let q = if e == 0.0 {
                    0.0
                } else if b == 0.0 {
                    f64::INFINITY
                } else {
                    e / b
                };
                ratio = ratio.max(if g[i].is_nan() { f64::INFINITY } else { q });
            }
            (abs, ulp, ratio, counted)
        })
        .collect();
    let n = per_point.len();
    if n == 0 {
        return Report {
            points: 0,
            max_abs: 0.0,
            p99_abs: 0.0,
            max_ulp: None,
            p99_ulp: None,
            ulp_components: 0,
            max_bound_ratio: 0.0,
            bound,
        };
    }
    let mut abs: Vec<f64> = per_point.iter().map(|x| x.0).collect();
    let mut ulps: Vec<u64> = per_point.iter().filter_map(|x| x.1).collect();
    let k = (n * 99 / 100).min(n - 1);
    let p99_abs = *abs.select_nth_unstable_by(k, f64::total_cmp).1;
    let p99_ulp = (!ulps.is_empty()).then(|| {
        let k = (ulps.len() * 99 / 100).min(ulps.len() - 1);
        *ulps.select_nth_unstable(k).1
    });
    Report {
        points: n,
        max_abs: per_point.iter().map(|x| x.0).fold(0.0, f64::max),
        p99_abs,
        max_ulp: per_point.iter().filter_map(|x| x.1).max(),
        p99_ulp,
        ulp_components: per_point.iter().map(|x| x.3).sum(),
        max_bound_ratio: per_point.iter().map(|x| x.2).fold(0.0, f64::max),
        bound,
    }
}
