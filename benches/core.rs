//! Per-form benchmarks of rotcore, f32 and f64, on batches of 1024 random
//! rotations under `black_box`, each beside its glam equivalent where glam
//! has one (same batch, same run): `cargo bench --bench core`.
#![allow(missing_docs)] // criterion_group! generates an undocumented fn

use criterion::measurement::WallTime;
use criterion::{
    black_box, criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput,
};
use rotcore::{
    t_chain, AxisAngle, DiamondS, DiamondT, Diffractometer, EulerAngleSpec, EulerAngles,
    EulerFrame, EulerSequence, GibbsVector, Mrp, Pqr, Quaternion, Real, Rotation3, RotationVector,
    Vec3,
};
use std::time::Duration;

const BATCH: usize = 1024;

fn seeds() -> Vec<[f64; 4]> {
    let mut r = rotgpu::synthetic::Xorshift::new(0x9E37_79B9_7F4A_7C15);
    (0..BATCH)
        .map(|_| [r.symmetric(), r.symmetric(), r.symmetric(), r.symmetric()])
        .collect()
}

fn quats<T: Real>() -> Vec<Quaternion<T>> {
    seeds()
        .iter()
        .map(|a| {
            Quaternion::try_from_unnormalized(
                T::from_f64(a[0]),
                T::from_f64(a[1]),
                T::from_f64(a[2]),
                T::from_f64(a[3]),
            )
            .unwrap()
        })
        .collect()
}

/// Benchmarks `f` over the batch, each result stored into an output
/// array as a caller's loop would (a result passed to `black_box` by value
/// is also loaded back, one scalar per field, which costs a four-field
/// struct (rotcore) more than one SIMD register (glam) and is no part of
/// either conversion).
fn run<I, O>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, input: &[I], f: impl Fn(&I) -> O) {
    let mut out: Vec<O> = Vec::with_capacity(input.len());
    g.bench_function(name, |b| {
        b.iter(|| {
            out.clear();
            out.extend(input.iter().map(|x| f(black_box(x))));
            black_box(&mut out);
        });
    });
}

fn forms<T: Real>(c: &mut Criterion) {
    let mut g = c.benchmark_group(format!("rotcore_{}", T::NAME));
    g.throughput(Throughput::Elements(BATCH as u64));
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20);
    let q = quats::<T>();
    let m: Vec<Rotation3<T>> = q.iter().map(Quaternion::to_rotation).collect();
    let aa: Vec<AxisAngle<T>> = q.iter().map(AxisAngle::from_quaternion).collect();
    let gibbs: Vec<GibbsVector<T>> = q
        .iter()
        .map(|q| GibbsVector::try_from_quaternion(q).unwrap())
        .collect();
    let spec = EulerAngleSpec::new(EulerSequence::ZYX, EulerFrame::Intrinsic);
    let eul: Vec<EulerAngles<T>> = q
        .iter()
        .map(|q| EulerAngles::factorize_quaternion(spec, q).angles)
        .collect();
    let pqr: Vec<Pqr<T>> = q.iter().map(Pqr::from_quaternion).collect();
    let rv: Vec<RotationVector<T>> = q.iter().map(RotationVector::from_quaternion).collect();
    let mrp: Vec<Mrp<T>> = q.iter().map(Mrp::from_quaternion).collect();
    let pairs: Vec<(Quaternion<T>, Quaternion<T>)> = q
        .iter()
        .zip(q.iter().rev())
        .map(|(a, b)| (*a, *b))
        .collect();
    let v = Vec3::new(T::from_f64(1.5), T::from_f64(-2.0), T::from_f64(0.25));

    run(&mut g, "quat_to_matrix", &q, Quaternion::to_matrix);
    run(&mut g, "matrix_to_quat", &m, Rotation3::to_quaternion);
    run(&mut g, "axis_angle_to_quat", &aa, AxisAngle::to_quaternion);
    run(&mut g, "quat_to_axis_angle", &q, AxisAngle::from_quaternion);
    run(&mut g, "axis_angle_to_matrix", &aa, AxisAngle::to_rotation);
    run(&mut g, "gibbs_to_matrix", &gibbs, GibbsVector::to_rotation);
    run(&mut g, "quat_to_gibbs", &q, |q| {
        GibbsVector::try_from_quaternion(q)
    });
    run(&mut g, "euler_to_quat", &eul, EulerAngles::to_quaternion);
    run(&mut g, "quat_to_euler", &q, |q| {
        EulerAngles::factorize_quaternion(spec, q)
    });
    run(&mut g, "pqr_to_matrix", &pqr, Pqr::to_rotation);
    run(&mut g, "quat_to_pqr", &q, Pqr::from_quaternion);
    run(&mut g, "rotvec_to_quat", &rv, RotationVector::to_quaternion);
    run(
        &mut g,
        "quat_to_rotvec",
        &q,
        RotationVector::from_quaternion,
    );
    run(&mut g, "mrp_to_quat", &mrp, Mrp::to_quaternion);
    run(&mut g, "quat_to_mrp", &q, Mrp::from_quaternion);
    run(&mut g, "gibbs_to_quat", &gibbs, GibbsVector::to_quaternion);
    run(&mut g, "pqr_to_quat", &pqr, Pqr::to_quaternion);
    run(&mut g, "matrix_to_axis_angle", &m, Rotation3::to_axis_angle);
    run(&mut g, "matrix_to_euler", &m, |m| {
        EulerAngles::factorize(spec, m)
    });
    run(&mut g, "euler_to_matrix", &eul, EulerAngles::to_rotation);
    let dif: Vec<Diffractometer<T>> = m
        .iter()
        .map(|m| Diffractometer::factorize(m).angles)
        .collect();
    run(
        &mut g,
        "diffractometer_to_matrix",
        &dif,
        Diffractometer::to_rotation,
    );
    run(
        &mut g,
        "matrix_to_diffractometer",
        &m,
        Diffractometer::factorize,
    );
    run(&mut g, "quat_to_s_matrix", &q, |q| {
        DiamondS::from_quaternion(*q).matrix()
    });
    run(&mut g, "quat_to_t_matrix", &q, |q| {
        DiamondT::from_quaternion(*q).matrix()
    });
    run(&mut g, "compose_quat", &pairs, |(a, b)| *a * *b);
    run(&mut g, "compose_matrix", &pairs, |(a, b)| {
        a.to_rotation() * b.to_rotation()
    });
    let gp: Vec<_> = gibbs.iter().zip(gibbs.iter().rev()).collect();
    run(&mut g, "compose_gibbs2", &gp, |(a, b)| a.then(b));
    run(&mut g, "compose_gibbs3", &gp, |(a, b)| a.then_pair(b, a));
    run(&mut g, "compose_t_chain3", &pairs, |(a, b)| {
        t_chain(&[*a, *b, *a])
    });
    run(&mut g, "rotate_quat", &q, |q| q.rotate(v));
    run(&mut g, "rotate_matrix", &m, |m| m.rotate(v));
    run(&mut g, "rotate_gibbs", &gibbs, |g| g.rotate(v));
    run(&mut g, "rotate_axis_angle", &aa, |a| a.rotate(v));
    run(&mut g, "rotate_ss", &q, |q| {
        DiamondS::from_quaternion(*q).apply_twice([v.x, v.y, v.z, T::ONE])
    });
    run(&mut g, "rotate_series", &rv, |r| r.rotate(v));
    g.finish();
}

macro_rules! glam_baseline {
    ($name:ident, $t:ty, $quat:ty, $vec:ty, $mat:ty) => {
        fn $name(c: &mut Criterion) {
            let mut g = c.benchmark_group(concat!("glam_", stringify!($t)));
            g.throughput(Throughput::Elements(BATCH as u64));
            g.warm_up_time(Duration::from_millis(300))
                .measurement_time(Duration::from_secs(1))
                .sample_size(20);
            let q: Vec<$quat> = quats::<$t>()
                .iter()
                .map(|q| <$quat>::from_xyzw(q.lambda(), q.mu(), q.nu(), q.rho()))
                .collect();
            let m: Vec<$mat> = q.iter().map(|q| <$mat>::from_quat(*q)).collect();
            let aa: Vec<($vec, $t)> = q.iter().map(|q| q.to_axis_angle()).collect();
            let eul: Vec<($t, $t, $t)> =
                q.iter().map(|q| q.to_euler(glam::EulerRot::ZYX)).collect();
            let pairs: Vec<($quat, $quat)> = q
                .iter()
                .zip(q.iter().rev())
                .map(|(a, b)| (*a, *b))
                .collect();
            let v = <$vec>::new(1.5, -2.0, 0.25);
            run(&mut g, "quat_to_matrix", &q, |q| <$mat>::from_quat(*q));
            run(&mut g, "matrix_to_quat", &m, |m| <$quat>::from_mat3(m));
            run(&mut g, "axis_angle_to_quat", &aa, |(a, t)| {
                <$quat>::from_axis_angle(*a, *t)
            });
            run(&mut g, "quat_to_axis_angle", &q, |q| q.to_axis_angle());
            run(&mut g, "axis_angle_to_matrix", &aa, |(a, t)| {
                <$mat>::from_axis_angle(*a, *t)
            });
            run(&mut g, "euler_to_quat", &eul, |(a, b, c)| {
                <$quat>::from_euler(glam::EulerRot::ZYX, *a, *b, *c)
            });
            run(&mut g, "quat_to_euler", &q, |q| {
                q.to_euler(glam::EulerRot::ZYX)
            });
            run(&mut g, "matrix_to_axis_angle", &m, |m| {
                <$quat>::from_mat3(m).to_axis_angle()
            });
            run(&mut g, "matrix_to_euler", &m, |m| {
                <$quat>::from_mat3(m).to_euler(glam::EulerRot::ZYX)
            });
            run(&mut g, "euler_to_matrix", &eul, |(a, b, c)| {
                <$mat>::from_euler(glam::EulerRot::ZYX, *a, *b, *c)
            });
            run(&mut g, "rotvec_to_quat", &q, |q| {
                <$quat>::from_scaled_axis(q.xyz())
            });
            run(&mut g, "quat_to_rotvec", &q, |q| q.to_scaled_axis());
            run(&mut g, "compose_quat", &pairs, |(a, b)| *a * *b);
            run(&mut g, "compose_matrix", &pairs, |(a, b)| {
                <$mat>::from_quat(*a) * <$mat>::from_quat(*b)
            });
            run(&mut g, "rotate_quat", &q, |q| *q * v);
            run(&mut g, "rotate_matrix", &m, |m| *m * v);
            g.finish();
        }
    };
}

glam_baseline!(glam_f32, f32, glam::Quat, glam::Vec3, glam::Mat3);
glam_baseline!(glam_f64, f64, glam::DQuat, glam::DVec3, glam::DMat3);

fn all(c: &mut Criterion) {
    forms::<f32>(c);
    glam_f32(c);
    forms::<f64>(c);
    glam_f64(c);
}

criterion_group!(benches, all);
criterion_main!(benches);
