//! [`CentredSet`]: a point set centred once in f64 and rounded once to
//! f32, the form every device fits; the one rescore of near-perfect fits;
//! the rounding models of the trust rule.

use super::input::{Element, Weights};
use super::FrameFit;
use crate::GpuError;
use rotcore::{Correlation, KeySolution, Quaternion, RigidTransform, Rounding, Vec3};

/// A point set centred once on its (weighted) centroid, √w folded in,
/// held as padded x, y, z arrays in the input's type (f32 input: f32, the
/// SIMD and GPU sums; f64 input: f64 sums, f64 accuracy) with its inner
/// product in `f64`: the form in which pairs are fitted. Build it once per set and fit or
/// score it against many others.
///
/// ```
/// use rotgpu::CentredSet;
/// let a = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let b = a.map(|p| [-p[1] + 3.0, p[0], p[2]]); // 90° about Z, shifted
/// let (ca, cb) = (CentredSet::new(&a, None)?, CentredSet::new(&b, None)?);
/// assert!(ca.rmsd(&cb) < 1e-6);
/// let fit = ca.fit(&cb);
/// assert!((fit.transform.rotation.angle() - core::f64::consts::FRAC_PI_2).abs() < 1e-6);
/// # Ok::<(), rotgpu::GpuError>(())
/// ```
#[derive(Clone, Debug)]
pub struct CentredSet {
    /// x, y, z, each `padded` long (zeros past the atoms).
    xyz: Stored,
    atoms: usize,
    padded: usize,
    weight_sum: f64,
    centroid: [f64; 3],
    /// Σ w |x̃|² in f64 (from the stored f32 values).
    inner: f64,
}

impl CentredSet {
    /// Centres `points` (weighted by `weights`, one per point, when given).
    ///
    /// # Errors
    /// [`rotcore::SuperposeError`] (as [`GpuError::Superpose`]) for no
    /// points or bad weights, [`GpuError::NonFinite`] for a NaN or
    /// infinite coordinate.
    pub fn new<T: Element>(points: &[[T; 3]], weights: Option<&[T]>) -> Result<Self, GpuError> {
        super::input::check_frames("points", points, points.len())?;
        let w = Weights::new(points.len(), weights)?;
        Ok(Self::centre(points, &w))
    }

    /// Centres one checked set: the centroid x̄ in f64, then √w (x − x̄)
    /// formed in f64 and rounded once to the input's type.
    pub(crate) fn centre<T: Element>(points: &[[T; 3]], w: &Weights) -> Self {
        let c = centroid(points, w);
        let padded = points.len().next_multiple_of(8);
        let mut xyz = vec![T::from_f64(0.0); 3 * padded];
        {
            let (xs, rest) = xyz.split_at_mut(padded);
            let (ys, zs) = rest.split_at_mut(padded);
            let dst = xs.iter_mut().zip(ys.iter_mut()).zip(zs.iter_mut());
            match &w.sqrt {
                None => {
                    for (((x, y), z), p) in dst.zip(points) {
                        [*x, *y, *z] = centred(p, 1.0, &c);
                    }
                }
                Some(sq) => {
                    for ((((x, y), z), p), s) in dst.zip(points).zip(sq) {
                        [*x, *y, *z] = centred(p, *s, &c);
                    }
                }
            }
        }
        let inner = lane_sum(&xyz, |v| v * v);
        Self {
            xyz: T::stored(xyz),
            atoms: points.len(),
            padded,
            weight_sum: w.sum,
            centroid: c,
            inner,
        }
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.atoms
    }
    /// `true` for a set of no points (never built by [`CentredSet::new`]).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.atoms == 0
    }
    /// The (weighted) centroid.
    #[must_use]
    pub fn centroid(&self) -> [f64; 3] {
        self.centroid
    }
    /// Σ wᵢ |x̃ᵢ|² of the stored values.
    #[must_use]
    pub fn inner(&self) -> f64 {
        self.inner
    }
    /// The best transform of `self` onto `onto` and the RMSD after it.
    ///
    /// # Panics
    /// If the sets differ in length.
    #[must_use]
    pub fn fit(&self, onto: &Self) -> FrameFit {
        assert_eq!(self.atoms, onto.atoms, "sets of different lengths");
        let (m, rounding) = super::cpu::cross(self, onto);
        fit_pair(self, onto, &self.correlation(onto, m), rounding)
    }
    /// The RMSD after the best superposition (no rotation formed).
    ///
    /// # Panics
    /// If the sets differ in length.
    #[must_use]
    pub fn rmsd(&self, other: &Self) -> f64 {
        assert_eq!(self.atoms, other.atoms, "sets of different lengths");
        let (m, rounding) = super::cpu::cross(self, other);
        score_pair(self, other, &self.correlation(other, m), rounding).sqrt()
    }

    /// The correlation of `self` (moving) onto `onto` from its sums `m`.
    pub(crate) fn correlation(&self, onto: &Self, m: [[f64; 3]; 3]) -> Correlation {
        Correlation {
            m,
            inner: self.inner + onto.inner,
            weight_sum: self.weight_sum,
        }
    }
    /// The stored values.
    pub(crate) const fn stored(&self) -> &Stored {
        &self.xyz
    }
    /// Value `i` of axis `k` (0 x, 1 y, 2 z), in f64.
    #[inline]
    fn value(&self, k: usize, i: usize) -> f64 {
        match &self.xyz {
            Stored::F32(v) => f64::from(v[k * self.padded + i]),
            Stored::F64(v) => v[k * self.padded + i],
        }
    }
    /// All stored values in f64 (x, then y, then z).
    pub(crate) fn values_f64(&self) -> Vec<f64> {
        match &self.xyz {
            Stored::F32(v) => v.iter().map(|x| f64::from(*x)).collect(),
            Stored::F64(v) => v.clone(),
        }
    }
    /// The atoms padded up to a multiple of eight (zeros past them).
    pub(crate) const fn padded(&self) -> usize {
        self.padded
    }
    /// The stored values as packed f32 points (the GPU jobs' layout).
    pub(crate) fn write_points(&self, out: &mut [[f32; 3]]) {
        for (i, p) in out.iter_mut().enumerate().take(self.atoms) {
            #[allow(clippy::cast_possible_truncation)]
            let v = [0, 1, 2].map(|k| self.value(k, i) as f32);
            *p = v;
        }
    }
    /// Σ x̃ of the stored values (zero up to their rounding).
    pub(crate) fn sum(&self) -> [f64; 3] {
        let p = self.padded;
        match &self.xyz {
            Stored::F32(v) => [0, 1, 2].map(|k| lane_sum(&v[k * p..(k + 1) * p], |x| x)),
            Stored::F64(v) => [0, 1, 2].map(|k| lane_sum(&v[k * p..(k + 1) * p], |x| x)),
        }
    }
}

/// Σ f(vᵢ) in f64 over four independent partial sums (the additions of
/// consecutive values do not wait on each other; the compiler vectorises
/// them).
fn lane_sum<T: Element>(v: &[T], f: impl Fn(f64) -> f64) -> f64 {
    let (chunks, tail) = v.as_chunks::<4>();
    let mut acc = [0.0f64; 4];
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += f(x.to_f64());
        }
    }
    for (a, x) in acc.iter_mut().zip(tail) {
        *a += f(x.to_f64());
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// The centred values, x then y then z, in the input's type.
#[derive(Clone, Debug)]
pub enum Stored {
    /// From f32 input.
    F32(Vec<f32>),
    /// From f64 input.
    F64(Vec<f64>),
}

/// The one centring of a point: √w (p − x̄) formed in f64 and rounded
/// once to the input's type (`s` = √w).
#[inline]
pub(crate) fn centred<T: Element>(p: &[T; 3], s: f64, c: &[f64; 3]) -> [T; 3] {
    [0, 1, 2].map(|k| T::from_f64(s * (p[k].to_f64() - c[k])))
}

/// The (weighted) centroid in f64, four points a step into independent
/// partial sums so the adds overlap.
pub(crate) fn centroid<T: Element>(points: &[[T; 3]], w: &Weights) -> [f64; 3] {
    let mut acc = [[0.0f64; 4]; 3];
    match &w.sqrt {
        None => {
            let (chunks, tail) = points.as_chunks::<4>();
            for chunk in chunks {
                for (l, p) in chunk.iter().enumerate() {
                    for k in 0..3 {
                        acc[k][l] += p[k].to_f64();
                    }
                }
            }
            for p in tail {
                for k in 0..3 {
                    acc[k][0] += p[k].to_f64();
                }
            }
        }
        Some(sq) => {
            for (i, (p, s)) in points.iter().zip(sq).enumerate() {
                for k in 0..3 {
                    acc[k][i % 4] += s * s * p[k].to_f64();
                }
            }
        }
    }
    acc.map(|a| ((a[0] + a[1]) + (a[2] + a[3])) / w.sum)
}

/// The one rescore of a near-perfect fit: Σ |R x̃ − ỹ|² / W from the two
/// centred sets in f64, under the fitted rotation `q` of `a` onto `b`.
pub(crate) fn rescore(a: &CentredSet, b: &CentredSet, q: &Quaternion<f64>) -> f64 {
    let r = q.to_matrix().m;
    let n = a.padded.min(b.padded);
    // The storage is matched once, outside the loop over the atoms.
    let s = match (&a.xyz, &b.xyz) {
        (Stored::F32(x), Stored::F32(y)) => {
            residual(&r, axes(x, a.padded, n), axes(y, b.padded, n))
        }
        (Stored::F32(x), Stored::F64(y)) => {
            residual(&r, axes(x, a.padded, n), axes(y, b.padded, n))
        }
        (Stored::F64(x), Stored::F32(y)) => {
            residual(&r, axes(x, a.padded, n), axes(y, b.padded, n))
        }
        (Stored::F64(x), Stored::F64(y)) => {
            residual(&r, axes(x, a.padded, n), axes(y, b.padded, n))
        }
    };
    (s / a.weight_sum).max(0.0)
}

/// Whether the sums behind `corr` are finite: f32 block sums of huge
/// values overflow, and their rotation is then no rotation to rescore
/// under.
pub(crate) fn finite_sums(corr: &Correlation) -> bool {
    corr.m.iter().flatten().all(|x| x.is_finite()) && corr.inner.is_finite()
}

/// The mean square of centred values (G/W, Å²) below which their f32
/// products lose digits to underflow (at 1e-50 they are zero): no sums of
/// such sets are trusted ([`trusts`]) or rescored under their rotation
/// ([`rescue`]).
const UNDERFLOW_MEAN_SQUARE: f64 = 1e-30;

/// Whether f32 products of the two sets' values lose digits to underflow:
/// the smaller mean square of their centred values below
/// [`UNDERFLOW_MEAN_SQUARE`]. f64 sets never do at this scale.
fn underflows(a: &CentredSet, b: &CentredSet) -> bool {
    let f32_sets = matches!(a.xyz, Stored::F32(_)) || matches!(b.xyz, Stored::F32(_));
    f32_sets && a.inner.min(b.inner) / a.weight_sum < UNDERFLOW_MEAN_SQUARE
}

/// The fit of `a` onto `b` again, in f64 from their stored values (the
/// products of f32 values exact in f64): its solution and mean square,
/// rescored from the points unless the f64 trust rule lets it stand.
fn fit_in_f64(a: &CentredSet, b: &CentredSet) -> (KeySolution, f64) {
    let n = a.atoms.min(b.atoms);
    let mut m = [[0.0f64; 3]; 3];
    for i in 0..n {
        let x = [0, 1, 2].map(|k| a.value(k, i));
        let y = [0, 1, 2].map(|k| b.value(k, i));
        for (row, xa) in m.iter_mut().zip(x) {
            for (e, yb) in row.iter_mut().zip(y) {
                *e += xa * yb;
            }
        }
    }
    let corr = a.correlation(b, m);
    let s = corr.fit();
    let msd = trusted_msd(&s, &corr, Rounding::F64).unwrap_or_else(|| rescore(a, b, &s.rotation));
    (s, msd)
}

/// The one rescore of a fit of `a` onto `b` the trust rule did not let
/// stand: from the rotation `s` of its sums (`None`: they were not
/// finite, [`finite_sums`]) when there is one and the sets' f32 products
/// did not underflow, else the whole fit again in f64. Values at 1e19 Å
/// were once rescored under the overflowed sums' rotation (16 % off), and
/// at 1e-25 Å under the rotation of underflowed ones (28 %). The solution
/// and the mean square.
pub(crate) fn rescue(s: Option<KeySolution>, a: &CentredSet, b: &CentredSet) -> (KeySolution, f64) {
    match s {
        Some(s) if !underflows(a, b) => {
            let msd = rescore(a, b, &s.rotation);
            (s, msd)
        }
        _ => fit_in_f64(a, b),
    }
}

/// The first `n` values of each axis of a stored set.
fn axes<T>(v: &[T], padded: usize, n: usize) -> [&[T]; 3] {
    [0, 1, 2].map(|k| &v[k * padded..k * padded + n])
}

/// Σᵢ |R xᵢ − yᵢ|² in f64, in four interleaved partial sums (so that the
/// additions of consecutive atoms do not wait on each other): atom i into
/// sum i mod 4, whole steps of four atoms written so that the compiler
/// vectorises them.
fn residual<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    r: &[[f64; 3]; 3],
    x: [&[A]; 3],
    y: [&[B]; 3],
) -> f64 {
    const LANES: usize = 4;
    let mut acc = [0.0_f64; LANES];
    let [(x0, x0t), (x1, x1t), (x2, x2t)] = x.map(<[A]>::as_chunks::<LANES>);
    let [(y0, y0t), (y1, y1t), (y2, y2t)] = y.map(<[B]>::as_chunks::<LANES>);
    // |R p − q|² of one atom, the rows' squares added in order.
    let d2 = |p: [f64; 3], q: [f64; 3]| {
        let mut d2 = 0.0;
        for (row, qk) in r.iter().zip(q) {
            let d = row[0] * p[0] + row[1] * p[1] + row[2] * p[2] - qk;
            d2 += d * d;
        }
        d2
    };
    let steps = x0.iter().zip(x1).zip(x2).zip(y0.iter().zip(y1).zip(y2));
    for (((a, b), c), ((u, v), w)) in steps {
        for l in 0..LANES {
            acc[l] += d2(
                [a[l].into(), b[l].into(), c[l].into()],
                [u[l].into(), v[l].into(), w[l].into()],
            );
        }
    }
    let tail = x0t
        .iter()
        .zip(x1t)
        .zip(x2t)
        .zip(y0t.iter().zip(y1t).zip(y2t));
    for (s, (((a, b), c), ((u, v), w))) in acc.iter_mut().zip(tail) {
        *s += d2(
            [(*a).into(), (*b).into(), (*c).into()],
            [(*u).into(), (*v).into(), (*w).into()],
        );
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// The mean square after the fit of `a` onto `b` from their sums (λ₁
/// alone), rescored from the points when the trust rule under `rounding`
/// does not let it stand.
pub(crate) fn score_pair(
    a: &CentredSet,
    b: &CentredSet,
    corr: &Correlation,
    rounding: Rounding,
) -> f64 {
    score_with(corr, rounding, || (a, b))
}

/// [`score_pair`] with the two sets asked for (`sets()`) only when the
/// fit is rescored.
pub(crate) fn score_with<'s>(
    corr: &Correlation,
    rounding: Rounding,
    sets: impl FnOnce() -> (&'s CentredSet, &'s CentredSet),
) -> f64 {
    settle(corr, corr.msd().0, rounding, sets)
}

/// [`score_with`] from the mean square `msd` of `corr`'s λ₁: it stands
/// where the trust rule under `rounding` lets it, else the pair is
/// rescored from its sets.
pub(crate) fn settle<'s>(
    corr: &Correlation,
    msd: f64,
    rounding: Rounding,
    sets: impl FnOnce() -> (&'s CentredSet, &'s CentredSet),
) -> f64 {
    if trusts(corr, msd, rounding) {
        msd
    } else {
        let (a, b) = sets();
        rescue(finite_sums(corr).then(|| corr.fit()), a, b).1
    }
}

/// The fit of `a` onto `b` from their sums: the rotation, the translation
/// between the centroids, and the RMSD (rescored as in [`score_pair`]).
pub(crate) fn fit_pair(
    a: &CentredSet,
    b: &CentredSet,
    corr: &Correlation,
    rounding: Rounding,
) -> FrameFit {
    let s = corr.fit();
    let (s, msd) = match trusted_msd(&s, corr, rounding) {
        Some(msd) => (s, msd),
        None => rescue(finite_sums(corr).then_some(s), a, b),
    };
    frame_fit(&s, a.centroid, b.centroid, msd)
}

/// `Some(msd)` of a solution when the trust rule lets it stand.
pub(crate) fn trusted_msd(s: &KeySolution, corr: &Correlation, rounding: Rounding) -> Option<f64> {
    trusts(corr, s.msd, rounding).then_some(s.msd)
}

/// The trust rule of every fit of the subsystem: rotcore's under the
/// sums' `rounding` model, never for sums that overflowed (an infinite
/// mean square was once "trusted"), and never for sets so small (G/W
/// below [`UNDERFLOW_MEAN_SQUARE`]) that f32 products of their values
/// underflow, where the sums can be zero and their λ₁ "trusted" (values at
/// 1e-25 Å were 28 % off).
fn trusts(corr: &Correlation, msd: f64, rounding: Rounding) -> bool {
    finite_sums(corr)
        && msd.is_finite()
        && corr.inner / corr.weight_sum >= UNDERFLOW_MEAN_SQUARE
        && corr.trusts(msd, rounding)
}

/// The fit of a frame about centroid `from` onto a reference about `onto`.
pub(crate) fn frame_fit(s: &KeySolution, from: [f64; 3], onto: [f64; 3], msd: f64) -> FrameFit {
    let t = Vec3::from_array(onto) - s.rotation.rotate(Vec3::from_array(from));
    FrameFit {
        transform: RigidTransform::new(s.rotation, t),
        rmsd: msd.sqrt(),
    }
}
