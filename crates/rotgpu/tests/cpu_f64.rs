//! The f64 CPU path computes in f64: the identity is bit-exact, every
//! component is the correctly rounded evaluation of
//! `((R_i0 x + R_i1 y) + R_i2 z) + t_i`, and it is within a few ε64 of an
//! exact (double-double) reference — at sizes that take the streaming,
//! multi-task path too. No GPU needed.

use rotcore::{Quaternion, RigidTransform, Vec3};
use rotgpu::{DeviceChoice, Rotator};

mod common;
use common::{Inputs, Rng};

/// Inputs built from the shared [`Rng`].
trait FileInputs {
    fn six_decimals(&mut self, n: usize, c: f64, r: f64) -> Vec<[f64; 3]>;
}

impl FileInputs for Rng {
    /// Six-decimal coordinates (as a structure file holds them) around `c`.
    fn six_decimals(&mut self, n: usize, c: f64, r: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|_| {
                [0; 3].map(|_| {
                    let v = c + r * self.unit();
                    format!("{v:.6}").parse().expect("a number")
                })
            })
            .collect()
    }
}

/// `a·b + c·d + e·f + t` exactly enough: products split into double-double
/// (`fma` gives the rounding error of each product), summed in double-double.
fn exact_row(r: [f64; 4], p: [f64; 3]) -> f64 {
    let two_sum = |a: f64, b: f64| {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    };
    let mut hi = r[3];
    let mut lo = 0.0;
    for j in 0..3 {
        let ph = r[j] * p[j];
        let pl = r[j].mul_add(p[j], -ph);
        let (s, e) = two_sum(hi, ph);
        hi = s;
        lo += e + pl;
    }
    hi + lo
}

fn cpu() -> Rotator {
    Rotator::new(DeviceChoice::Cpu).unwrap()
}

fn rows(t: &RigidTransform<f64>) -> [[f64; 4]; 3] {
    let r = t.rotation.to_matrix().m;
    let tr = t.translation.to_array();
    core::array::from_fn(|i| [r[i][0], r[i][1], r[i][2], tr[i]])
}

#[test]
fn identity_is_bit_exact_including_signed_zeros() {
    let mut rng = Rng(1);
    let mut input = rng.six_decimals(10_001, 20.0, 80.0);
    input[3] = [-0.0, 0.0, -0.0];
    input[7] = [1e-300, -1e300, 5e-324];
    let mut out = vec![[f64::NAN; 3]; input.len()];
    Rotator::new(DeviceChoice::Cpu)
        .unwrap()
        .transform_f64(&input, &RigidTransform::IDENTITY, &mut out)
        .unwrap();
    let bits =
        |v: &[[f64; 3]]| -> Vec<[u64; 3]> { v.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert_eq!(bits(&out), bits(&input));
}

#[test]
fn every_component_is_the_correctly_rounded_f64_evaluation() {
    let mut rng = Rng(2);
    // Past STREAM_BYTES (8 MB of output = 349,526 points): streaming stores,
    // many rayon tasks, a ragged last task; and small sizes around the
    // vector widths.
    for n in [0usize, 1, 2, 3, 5, 8, 13, 1000, 400_003] {
        let input = rng.six_decimals(n, -3.0e4, 60.0);
        let t = rng.rigid(50.0);
        let m = rows(&t);
        let mut out = vec![[f64::NAN; 3]; n];
        cpu().transform_f64(&input, &t, &mut out).unwrap();
        for (p, o) in input.iter().zip(&out) {
            for i in 0..3 {
                let r = m[i];
                let want = ((r[0] * p[0] + r[1] * p[1]) + r[2] * p[2]) + r[3];
                assert_eq!(o[i].to_bits(), want.to_bits(), "n {n}, {p:?}");
                // And within 3 ε64 of the exact value of the f64 matrix.
                let scale = r[3].abs() + (0..3).map(|j| (r[j] * p[j]).abs()).sum::<f64>();
                let e = (o[i] - exact_row(r, *p)).abs();
                assert!(e <= 3.0 * f64::EPSILON * scale, "{e:e} at n {n}");
            }
        }
    }
}

#[test]
fn a_quarter_turn_and_back_keeps_every_six_decimal_line() {
    // Before: the CPU path rounded through f32 offsets, changing most lines
    // of a six-decimal file on such a round trip.
    let mut rng = Rng(3);
    let input = rng.six_decimals(20_000, 150.0, 40.0);
    let q = Quaternion::from_axis_angle_unchecked(
        Vec3::new(0.0, 0.0, 1.0),
        std::f64::consts::FRAC_PI_2,
    );
    let there = RigidTransform::from_rotation(q);
    let back = there.inverse();
    let rot = cpu();
    let mut mid = vec![[0.0; 3]; input.len()];
    let mut out = vec![[0.0; 3]; input.len()];
    rot.transform_f64(&input, &there, &mut mid).unwrap();
    rot.transform_f64(&mid, &back, &mut out).unwrap();
    let line = |p: &[f64; 3]| format!("{:.6} {:.6} {:.6}", p[0], p[1], p[2]);
    let changed = input
        .iter()
        .zip(&out)
        .filter(|(a, b)| line(a) != line(b))
        .count();
    assert_eq!(changed, 0, "lines changed by a round trip");
    assert!(rot.f64_is_exact());
}

#[test]
fn lengths_are_checked() {
    let input = vec![[1.0f64; 3]; 4];
    let mut out = vec![[0.0f64; 3]; 3];
    assert!(matches!(
        cpu().transform_f64(&input, &RigidTransform::IDENTITY, &mut out),
        Err(rotgpu::GpuError::LengthMismatch { .. })
    ));
}

/// A quaternion that is not unit (here from a matrix that is not
/// orthogonal, which `from_orthonormal_matrix` trusts; in release builds
/// also `from_axis_angle_unchecked` with a non-unit axis) would scale every
/// point: every entry point refuses it, and a non-finite translation,
/// instead of writing a wrong result.
#[test]
fn non_rigid_transforms_are_refused() {
    use rotcore::Matrix3;
    use rotgpu::GpuError;
    let rot = Rotator::new(DeviceChoice::Cpu).unwrap();
    let twice = Matrix3::from_rows([[2.0_f64, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]);
    let scaled = Quaternion::from_orthonormal_matrix(&twice);
    let norm = scaled.dot(&scaled).sqrt();
    assert!((norm - 1.0).abs() > 0.1, "{norm}");
    let bad = [
        RigidTransform::new(scaled, Vec3::ZERO),
        RigidTransform::new(Quaternion::IDENTITY, Vec3::new(f64::NAN, 0.0, 0.0)),
    ];
    let good = RigidTransform::new(Quaternion::IDENTITY, Vec3::new(1.0, 0.0, 0.0));
    let pts = [[1.0f32, 2.0, 3.0]; 4];
    let pts64 = [[1.0f64, 2.0, 3.0]; 4];
    for t in &bad {
        let mut out = [[0.0f32; 3]; 4];
        let mut out64 = [[0.0f64; 3]; 4];
        let mut inplace = pts;
        let not_rigid = |r: Result<(), GpuError>| matches!(r, Err(GpuError::NotRigid { .. }));
        assert!(not_rigid(rot.transform(&pts, t, &mut out)));
        assert!(not_rigid(rot.transform_in_place(&mut inplace, t)));
        assert!(not_rigid(rot.transform_f64(&pts64, t, &mut out64)));
        let mut out2 = [[0.0f32; 3]; 4];
        let r = rot.transform_grouped(&pts, &[0, 0, 1, 1], &[good, *t], &mut out2);
        match r {
            Err(GpuError::NotRigid { index, .. }) => assert_eq!(index, 1),
            other => panic!("{other:?}"),
        }
        let mut out8 = [[0.0f32; 3]; 8];
        assert!(not_rigid(rot.transform_ensemble(
            &pts,
            &[good, *t],
            &mut out8
        )));
        assert!(matches!(
            rot.verify(&pts, t),
            Err(GpuError::NotRigid { .. })
        ));
        assert_eq!(inplace, pts, "nothing moved");
    }
    let mut out = [[0.0f32; 3]; 4];
    rot.transform(&pts, &good, &mut out).unwrap();
    assert_eq!(out[0], [2.0, 2.0, 3.0]);
}
