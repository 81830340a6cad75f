//! λ₁ of four pairs at once: rotcore's QCP Newton on the characteristic
//! quartic of the key matrix (`Correlation::msd`), the same operations in
//! the same order lane by lane (so the same bits; tested against it),
//! written over four lanes for the compiler to vectorise (AVX2: four f64
//! a vector, one division for four pairs a step). A lane it cannot settle
//! — a trivial pair, a Newton step that is not finite or that does not
//! settle — takes rotcore's scalar path (its Jacobi fallback).

use core::ops::{Add, Mul, Neg, Sub};
use rotcore::Correlation;

/// Pairs a step.
const LANES: usize = 4;
/// Newton steps before a lane is left to the scalar path (rotcore's).
const NEWTON_STEPS: usize = 24;

/// Four f64 lanes.
#[derive(Clone, Copy)]
struct V([f64; LANES]);

/// The arithmetic the quartic needs, on four lanes.
trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn splat(x: f64) -> Self;
}

impl Lane for V {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; LANES])
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for V {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Self(core::array::from_fn(|k| self.0[k] $op o.0[k]))
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);

impl Neg for V {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|x| -x))
    }
}

/// rotcore's `det3`, term for term.
#[inline(always)]
fn det3<T: Lane>(m: &[[T; 3]; 3]) -> T {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// rotcore's key matrix K(M) (ρ, λ, μ, ν) and `det4` by cofactors of
/// the first row, term for term.
#[inline(always)]
fn det_key<T: Lane>(s: &[[T; 3]; 3]) -> T {
    let (xx, xy, xz) = (s[0][0], s[0][1], s[0][2]);
    let (yx, yy, yz) = (s[1][0], s[1][1], s[1][2]);
    let (zx, zy, zz) = (s[2][0], s[2][1], s[2][2]);
    let b = [
        [xx + yy + zz, yz - zy, zx - xz, xy - yx],
        [yz - zy, xx - yy - zz, xy + yx, zx + xz],
        [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
        [xy - yx, zx + xz, yz + zy, -xx - yy + zz],
    ];
    let cofactor = |j: usize| {
        let cols: [usize; 3] = core::array::from_fn(|k| if k < j { k } else { k + 1 });
        let minor: [[T; 3]; 3] =
            core::array::from_fn(|r| core::array::from_fn(|c| b[r + 1][cols[c]]));
        let d = det3(&minor);
        if j.is_multiple_of(2) {
            d
        } else {
            -d
        }
    };
    b[0][0] * cofactor(0) + b[0][1] * cofactor(1) + b[0][2] * cofactor(2) + b[0][3] * cofactor(3)
}

/// The mean squares after the fit (λ₁ alone, as `Correlation::msd().0`)
/// of every correlation, [`LANES`] at a time.
pub(super) fn msds(c: &[Correlation]) -> Vec<f64> {
    let (quads, rest) = c.as_chunks::<LANES>();
    let mut out = Vec::with_capacity(c.len());
    for q in quads {
        out.extend(msd4(q));
    }
    out.extend(rest.iter().map(|c| c.msd().0));
    out
}

/// Four mean squares: the vector Newton's, rotcore's where it left a lane.
fn msd4(c: &[Correlation; LANES]) -> [f64; LANES] {
    let lanes = newton4(c);
    core::array::from_fn(|k| lanes[k].unwrap_or_else(|| c[k].msd().0))
}

/// The vector Newton's mean squares (`None`: a lane left to rotcore):
/// AVX2 where the CPU has it, else every lane to rotcore.
fn newton4(c: &[Correlation; LANES]) -> [Option<f64>; LANES] {
    #[cfg(target_arch = "x86_64")]
    if super::avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA (detected in `avx2_fma`), the
        // features `newton4_avx2` is compiled with.
        return unsafe { newton4_avx2(c) };
    }
    [None; LANES]
}

/// The quartic's coefficients of four pairs and the lanes' Newton: each
/// lane steps until its step is within 1e-9 of λ, takes one more (as
/// rotcore does) and then stands still; a lane whose step is not finite
/// or that has not settled in [`NEWTON_STEPS`] is left to rotcore, as is
/// a trivial pair.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn newton4_avx2(c: &[Correlation; LANES]) -> [Option<f64>; LANES] {
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_pd, _mm256_cmp_pd,
        _mm256_div_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_set1_pd,
        _mm256_setzero_pd, _mm256_sub_pd, _CMP_EQ_OQ, _CMP_LE_OQ, _CMP_LT_OQ,
    };
    // Plain loops, no closures: a closure inside a `target_feature`
    // function is not inlined into it (perf showed a call per element,
    // 10 % of the matrix's time). The same sums in the same order.
    let mut m = [[V([0.0; LANES]); 3]; 3];
    let (mut frob, mut inner) = ([0.0; LANES], [0.0; LANES]);
    for (k, c) in c.iter().enumerate() {
        for (lanes, row) in m.iter_mut().zip(&c.m) {
            for (lane, &e) in lanes.iter_mut().zip(row) {
                lane.0[k] = e;
                frob[k] += e * e;
            }
        }
        inner[k] = c.inner;
    }
    let (frob, inner) = (V(frob), V(inner));
    let lanes = [
        V::splat(-2.0) * frob,
        V::splat(-8.0) * det3(&m),
        det_key(&m),
        inner,
    ];
    // SAFETY: [f64; 4] and __m256d have the same size, any bits valid.
    let [c2, c1, c0, inner] =
        lanes.map(|x| unsafe { core::mem::transmute::<[f64; LANES], __m256d>(x.0) });
    let sign = _mm256_set1_pd(-0.0);
    let (zero, inf) = (_mm256_setzero_pd(), _mm256_set1_pd(f64::INFINITY));
    let mut l = _mm256_mul_pd(_mm256_set1_pd(0.5), inner);
    let (mut stepping, mut last) = (_mm256_cmp_pd::<_CMP_EQ_OQ>(zero, zero), zero);
    let (mut lambda, mut settled) = (zero, zero);
    for it in 0..=NEWTON_STEPS {
        let l2 = _mm256_mul_pd(l, l);
        let p = _mm256_add_pd(
            _mm256_add_pd(
                _mm256_mul_pd(_mm256_add_pd(l2, c2), l2),
                _mm256_mul_pd(c1, l),
            ),
            c0,
        );
        let four_l2 = _mm256_mul_pd(_mm256_set1_pd(4.0), l2);
        let two_c2 = _mm256_mul_pd(_mm256_set1_pd(2.0), c2);
        let dp = _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(four_l2, two_c2), l), c1);
        let s = _mm256_div_pd(p, dp);
        let abs_s = _mm256_andnot_pd(sign, s);
        let finite = _mm256_cmp_pd::<_CMP_LT_OQ>(abs_s, inf);
        // The lanes taking their last step: λ = l − s where s is finite.
        let end = _mm256_blendv_pd(l, _mm256_sub_pd(l, s), finite);
        lambda = _mm256_blendv_pd(lambda, end, last);
        settled = _mm256_or_pd(settled, last);
        // The stepping lanes: a bad step leaves the lane to rotcore.
        stepping = if it == NEWTON_STEPS {
            zero
        } else {
            _mm256_and_pd(stepping, finite)
        };
        l = _mm256_blendv_pd(l, _mm256_sub_pd(l, s), stepping);
        let small = _mm256_cmp_pd::<_CMP_LE_OQ>(
            abs_s,
            _mm256_mul_pd(_mm256_set1_pd(1e-9), _mm256_andnot_pd(sign, l)),
        );
        last = _mm256_and_pd(stepping, small);
        stepping = _mm256_andnot_pd(small, stepping);
        if _mm256_movemask_pd(_mm256_or_pd(stepping, last)) == 0 {
            break;
        }
    }
    // SAFETY: __m256d and [f64; 4] have the same size; every bit pattern
    // is a valid f64.
    let (lambda, settled) = unsafe {
        (
            core::mem::transmute::<__m256d, [f64; LANES]>(lambda),
            _mm256_movemask_pd(settled),
        )
    };
    core::array::from_fn(|k| {
        let trivial = c[k].inner <= 0.0 || c[k].m.iter().flatten().all(|e| *e == 0.0);
        (settled & (1 << k) != 0 && !trivial)
            .then(|| ((c[k].inner - 2.0 * lambda[k]) / c[k].weight_sum).max(0.0))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_give_rotcores_bits() {
        // Correlations of random sets (good, poor and near-perfect fits,
        // a trivial one, a NaN): every lane equals rotcore's scalar msd.
        let mut rng = testkit::SplitMix64(0x9e37_79b9_7f4a_7c15);
        let mut next = || rng.unit();
        let mut corrs = Vec::new();
        for k in 0..203 {
            let scale = [1.0, 1e3, 1e-3][k % 3];
            let m = [0; 3].map(|_| [0; 3].map(|_| scale * next()));
            // G ≥ 2 Σ|M| keeps λ₁ ≤ G/2, as for real sets; near-equality
            // gives near-perfect fits.
            let bound: f64 = 2.0 * m.iter().flatten().map(|e: &f64| e.abs()).sum::<f64>();
            let inner = bound * (1.0 + [0.5, 1e-6, 0.0][k % 3] * next().abs());
            corrs.push(Correlation {
                m,
                inner,
                weight_sum: 50.0,
            });
        }
        corrs[5].m = [[0.0; 3]; 3];
        corrs[9].m[1][2] = f64::NAN;
        let settled = corrs
            .as_chunks::<LANES>()
            .0
            .iter()
            .flat_map(newton4)
            .filter(Option::is_some)
            .count();
        // (No vector Newton without AVX2 and FMA: every lane falls back.)
        if super::super::avx2_fma() {
            assert!(
                settled >= 190,
                "{settled} of 200 lanes settled by the vector Newton"
            );
        }
        let got = msds(&corrs);
        for (c, g) in corrs.iter().zip(&got) {
            let want = c.msd().0;
            assert!(
                g.to_bits() == want.to_bits() || (g.is_nan() && want.is_nan()),
                "{g} vs {want}"
            );
        }
    }
}
