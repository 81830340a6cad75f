//! Every derivative of `jacobian.rs` against central finite differences in
//! f64 (step h = 1e-5: truncation error ~h² ≈ 1e-10, rounding ~ε/h ≈ 1e-11;
//! tolerance 1e-8), and the f32 versions against the f64 ones (tolerance
//! 64 ε of f32).

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::jacobian::*;
use rotcore::*;

const H: f64 = 1e-5;
const TOL: f64 = 1e-8;

fn central(f: impl Fn(f64) -> Matrix3<f64>) -> Matrix3<f64> {
    let (p, m) = (f(H), f(-H));
    let mut d = Matrix3::IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            d.m[i][j] = (p.m[i][j] - m.m[i][j]) / (2.0 * H);
        }
    }
    d
}

fn central_vec(f: impl Fn(f64) -> Vec3<f64>) -> Vec3<f64> {
    (f(H) - f(-H)) / (2.0 * H)
}

fn exp_m(v: Vec3<f64>) -> Matrix3<f64> {
    Quaternion::exp(v).to_matrix()
}

proptest! {
    #[test]
    fn derivative_about_an_axis(axis in vec_seed(1.0), angle in -7.0f64..7.0) {
        let Some(n) = Vec3::from_array(axis).try_normalize() else { return Ok(()) };
        let fd = central(|h| *goniometer::rotation_about_axis(n, angle + h).matrix());
        prop_assert!(rotation_derivative_about(n, angle).max_abs_diff(&fd) < TOL);
        let d32 = rotation_derivative_about(n.cast::<f32>(), angle as f32).cast::<f64>();
        prop_assert!(d32.max_abs_diff(&rotation_derivative_about(n, angle)) < eps::<f32>(64.0) * (1.0 + angle.abs()));
    }

    #[test]
    fn left_and_right_jacobians(phi in vec_seed(1.7), k in 0usize..3, scale_pow in 0i32..4) {
        // |φ| < π (where log is the inverse of exp); scales down to 1e-9
        // exercise the series branch.
        let phi = Vec3::from_array(phi) * 10f64.powi(-3 * scale_pow);
        let e = Vec3::<f64>::unit(k);
        // exp(φ + h e) exp(φ)⁻¹ ≈ exp(h J_l e): the derivative at h = 0 is [J_l e]×.
        let r0 = exp_m(phi);
        let fd = central(|h| exp_m(phi + e * h).mul_mat(&r0.transpose()));
        prop_assert!(cross_matrix(left_jacobian(phi).col(k)).max_abs_diff(&fd) < TOL);
        let fd = central(|h| r0.transpose().mul_mat(&exp_m(phi + e * h)));
        prop_assert!(cross_matrix(right_jacobian(phi).col(k)).max_abs_diff(&fd) < TOL);
        // Inverses: against the matrix inverse, and as the derivative of log.
        let id = Matrix3::IDENTITY;
        prop_assert!(left_jacobian(phi).mul_mat(&left_jacobian_inverse(phi)).max_abs_diff(&id) < 1e-13);
        prop_assert!(right_jacobian(phi).mul_mat(&right_jacobian_inverse(phi)).max_abs_diff(&id) < 1e-13);
        let q0 = Quaternion::exp(phi);
        let fd = central_vec(|h| (Quaternion::exp(e * h) * q0).log());
        prop_assert!((left_jacobian_inverse(phi).col(k) - fd).max_abs() < TOL);
        let fd = central_vec(|h| (q0 * Quaternion::exp(e * h)).log());
        prop_assert!((right_jacobian_inverse(phi).col(k) - fd).max_abs() < TOL);
        // f32 against f64, series branch included.
        let j32 = left_jacobian_inverse(phi.cast::<f32>()).cast::<f64>();
        prop_assert!(j32.max_abs_diff(&left_jacobian_inverse(phi)) < eps::<f32>(64.0));
        let j32 = left_jacobian(phi.cast::<f32>()).cast::<f64>();
        prop_assert!(j32.max_abs_diff(&left_jacobian(phi)) < eps::<f32>(64.0));
    }

    #[test]
    fn euler_and_diffractometer_derivatives(a in prop::array::uniform3(-3.0f64..3.0), seq in 0usize..12, intrinsic in any::<bool>()) {
        let sequences = [
            EulerSequence::XYZ, EulerSequence::XZY, EulerSequence::YXZ, EulerSequence::YZX,
            EulerSequence::ZXY, EulerSequence::ZYX, EulerSequence::XYX, EulerSequence::XZX,
            EulerSequence::YXY, EulerSequence::YZY, EulerSequence::ZXZ, EulerSequence::ZYZ,
        ];
        let frame = if intrinsic { EulerFrame::Intrinsic } else { EulerFrame::Extrinsic };
        let spec = EulerAngleSpec::new(sequences[seq], frame);
        let e = EulerAngles::try_new(spec, a).unwrap();
        let d = e.derivatives();
        for k in 0..3 {
            let fd = central(|h| {
                let mut b = a;
                b[k] += h;
                *EulerAngles::try_new(spec, b).unwrap().to_rotation().matrix()
            });
            prop_assert!(d[k].max_abs_diff(&fd) < TOL, "{spec} angle {k}");
        }
        let g = Diffractometer::try_new(a[0], a[1], a[2]).unwrap();
        let d = g.derivatives();
        for k in 0..3 {
            let fd = central(|h| {
                let mut b = a;
                b[k] += h;
                *Diffractometer::try_new(b[0], b[1], b[2]).unwrap().to_rotation().matrix()
            });
            prop_assert!(d[k].max_abs_diff(&fd) < TOL, "diffractometer angle {k}");
        }
    }

    #[test]
    fn goniometer_axis_derivatives(axes in prop::array::uniform3(vec_seed(1.0)), a in prop::array::uniform3(-3.0f64..3.0)) {
        let [a1, a2, a3] = axes.map(Vec3::from_array);
        let Ok(g) = ThreeAxes::try_new(a1, a2, a3) else { return Ok(()) };
        let d = g.derivatives(a);
        for k in 0..3 {
            let fd = central(|h| {
                let mut b = a;
                b[k] += h;
                *g.rotation_at(b).matrix()
            });
            prop_assert!(d[k].max_abs_diff(&fd) < TOL, "axis {k}");
        }
    }

    #[test]
    fn rotation_vector_map_derivatives(r in vec_seed(1.7), dr in vec_seed(1.0)) {
        let r = Vec3::from_array(r);
        let rv = RotationVector::try_new(r).unwrap();
        let d = rv.matrix_derivatives();
        for (k, dk) in d.iter().enumerate() {
            let e = Vec3::<f64>::unit(k);
            let fd = central(|h| exp_m(r + e * h));
            prop_assert!(dk.max_abs_diff(&fd) < TOL, "component {k}");
        }
        // The matrix → rotation vector map along the tangent dR = Σ drₖ ∂R/∂rₖ
        // gives back dr.
        let dr = Vec3::from_array(dr);
        let mut tangent = Matrix3::from_rows([[0.0; 3]; 3]);
        for (k, dk) in d.iter().enumerate() {
            for i in 0..3 {
                for j in 0..3 {
                    tangent.m[i][j] += dr[k] * dk.m[i][j];
                }
            }
        }
        prop_assert!((rv.differential_of_log(&tangent) - dr).max_abs() < 1e-12);
        // And against finite differences of log along a matrix path.
        let fd = central_vec(|h| {
            let q = Rotation3::try_nearest(&{
                let base = exp_m(r);
                let mut m = base;
                for i in 0..3 { for j in 0..3 { m.m[i][j] += h * tangent.m[i][j]; } }
                m
            }).unwrap().to_quaternion();
            q.log()
        });
        prop_assert!((fd - dr).max_abs() < 1e-7, "{fd:?} vs {dr:?}");
    }
}

#[test]
fn axis_chain_of_four_axes() {
    let axes = [Vec3::Z, Vec3::new(0.0, 0.6, 0.8), Vec3::X, Vec3::Y];
    let angles = [0.3, -1.1, 2.0, 0.7];
    let compose = |t: [f64; 4]| {
        (0..4).fold(Matrix3::IDENTITY, |m, k| {
            goniometer::rotation_about_axis(axes[k], t[k])
                .matrix()
                .mul_mat(&m)
        })
    };
    let mut d = [Matrix3::IDENTITY; 4];
    axis_chain_derivatives(&axes, &angles, &mut d);
    for k in 0..4 {
        let fd = central(|h| {
            let mut t = angles;
            t[k] += h;
            compose(t)
        });
        assert!(d[k].max_abs_diff(&fd) < TOL, "axis {k}");
    }
}

/// `Σₙ cₙ Kⁿ` for `K = [φ]×`, summed in f64 to 60 terms (the reference
/// for the closed forms: `J_l = Σ Kⁿ/(n+1)!`, `exp K = Σ Kⁿ/n!`).
fn matrix_series(phi: Vec3<f64>, coefficient: impl Fn(u32) -> f64) -> Matrix3<f64> {
    let k = cross_matrix(phi);
    let mut term = Matrix3::IDENTITY;
    let mut sum = Matrix3::IDENTITY.scale(coefficient(0));
    for n in 1..60 {
        term = term.mul_mat(&k);
        let c = coefficient(n);
        for i in 0..3 {
            for j in 0..3 {
                sum.m[i][j] += c * term.m[i][j];
            }
        }
    }
    sum
}

fn inv_factorial(n: u32) -> f64 {
    (1..=n).fold(1.0, |f, k| f / f64::from(k))
}

proptest! {
    #[test]
    fn cross_matrix_is_the_cross_product(v in vec_seed(3.0), x in vec_seed(3.0)) {
        let (v, x) = (Vec3::from_array(v), Vec3::from_array(x));
        prop_assert!((cross_matrix(v).mul_vec(x) - v.cross(x)).max_abs() < 1e-14);
        // Skew: [v]×ᵀ = −[v]× = [−v]×.
        prop_assert!(cross_matrix(v).transpose().max_abs_diff(&cross_matrix(-v)) == 0.0);
    }

    /// The left Jacobian against its power series `Σ [φ]×ⁿ/(n+1)!` at every
    /// angle up to π (both branches of the coefficients, and across the
    /// switch to the Taylor series at θ = 1/4); the relations between the
    /// four matrices: `J_r(φ) = J_l(−φ) = J_l(φ)ᵀ`, `J φ = φ`, and the
    /// same for the inverses.
    #[test]
    fn jacobians_against_their_series(dir in vec_seed(1.0), theta in prop_oneof![0.0f64..3.1, 0.2f64..0.3, 0.0f64..1e-3]) {
        let Some(n) = Vec3::from_array(dir).try_normalize() else { return Ok(()) };
        let phi = n * theta;
        let jl = left_jacobian(phi);
        let series = matrix_series(phi, |k| inv_factorial(k + 1));
        prop_assert!(jl.max_abs_diff(&series) < 4e-16 * (1.0 + theta * theta), "θ = {theta}");
        let jr = right_jacobian(phi);
        prop_assert!(jr.max_abs_diff(&left_jacobian(-phi)) == 0.0);
        prop_assert!(jr.max_abs_diff(&jl.transpose()) < 1e-16);
        prop_assert!(jr.max_abs_diff(&series.transpose()) < 4e-16 * (1.0 + theta * theta));
        let (jli, jri) = (left_jacobian_inverse(phi), right_jacobian_inverse(phi));
        prop_assert!(jri.max_abs_diff(&left_jacobian_inverse(-phi)) == 0.0);
        prop_assert!(jri.max_abs_diff(&jli.transpose()) < 1e-16);
        let id = Matrix3::IDENTITY;
        prop_assert!(jl.mul_mat(&jli).max_abs_diff(&id) < 1e-14);
        prop_assert!(jli.mul_mat(&jl).max_abs_diff(&id) < 1e-14);
        prop_assert!(jr.mul_mat(&jri).max_abs_diff(&id) < 1e-14);
        // φ is the fixed axis of every one of them.
        for m in [jl, jr, jli, jri] {
            prop_assert!((m.mul_vec(phi) - phi).max_abs() < 1e-14);
        }
        // J_l(φ) = exp([φ]×) J_r(φ), and exp against its own series.
        let r = Quaternion::exp(phi).to_matrix();
        prop_assert!(jl.max_abs_diff(&r.mul_mat(&jr)) < 1e-14);
        prop_assert!(r.max_abs_diff(&matrix_series(phi, inv_factorial)) < 1e-14);
    }
}

/// Small-angle limits: at φ = 0 every Jacobian is exactly I; for tiny φ,
/// `J_l = I + ½[φ]× + O(θ²)` and `J_l⁻¹ = I − ½[φ]× + [φ]×²/12 + O(θ⁴)`.
#[test]
fn jacobians_at_and_near_zero() {
    let id = Matrix3::<f64>::IDENTITY;
    for f in [
        left_jacobian,
        right_jacobian,
        left_jacobian_inverse,
        right_jacobian_inverse,
    ] {
        assert_eq!(f(Vec3::ZERO), id);
    }
    assert_eq!(left_jacobian(Vec3::<f32>::ZERO), Matrix3::IDENTITY);
    for theta in [1e-12, 1e-8, 1e-6] {
        let phi = Vec3::new(0.6, -0.8, 0.0) * theta;
        let k = cross_matrix(phi);
        let k2 = k.mul_mat(&k);
        let mut first = id;
        let mut inverse = id;
        for i in 0..3 {
            for j in 0..3 {
                first.m[i][j] += 0.5 * k.m[i][j] + k2.m[i][j] / 6.0;
                inverse.m[i][j] += -0.5 * k.m[i][j] + k2.m[i][j] / 12.0;
            }
        }
        // To the rounding of the diagonal's 1 + O(θ²).
        assert!(left_jacobian(phi).max_abs_diff(&first) < 2.5e-16, "{theta}");
        assert!(
            left_jacobian_inverse(phi).max_abs_diff(&inverse) < 2.5e-16,
            "{theta}"
        );
        // The f32 series branch gives the same to f32 rounding.
        let j32 = left_jacobian_inverse(phi.cast::<f32>()).cast::<f64>();
        assert!(j32.max_abs_diff(&inverse) < 1e-7);
    }
}

/// The inverse near its singularity (θ → 2π is singular; just below π it
/// is still accurate), and for |φ| between π and 2π (the closed form holds
/// there too, though `log` no longer inverts `exp`).
#[test]
fn jacobian_inverse_beyond_pi() {
    for theta in [3.0, 3.1, 4.0, 5.5] {
        let phi = Vec3::new(2.0, 1.0, -2.0) * (theta / 3.0);
        let p = left_jacobian(phi).mul_mat(&left_jacobian_inverse(phi));
        assert!(p.max_abs_diff(&Matrix3::IDENTITY) < 1e-13, "θ = {theta}");
    }
}
