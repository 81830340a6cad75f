//! Sampling, interpolation, distance and mean benchmarks of rotcore on
//! batches of 1024 random pairs under `black_box`, each beside glam and
//! nalgebra where they have the operation (same batch, same run):
//! `cargo bench --bench sampling`.
#![allow(missing_docs)] // criterion_group! generates an undocumented fn

use criterion::measurement::WallTime;
use criterion::{
    black_box, criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput,
};
use nalgebra::{Quaternion as NQuaternion, UnitQuaternion};
use rotcore::{
    chordal_mean, geodesic_mean, HopfGrid, Quaternion, RotationMetric, RotationSpline, Slerp,
    UniformSource, Vec3,
};
use std::time::Duration;

const BATCH: usize = 1024;

/// The workspace's SplitMix64 test generator as the uniform source.
struct SplitMix(testkit::SplitMix64);
impl SplitMix {
    fn new(seed: u64) -> Self {
        Self(testkit::SplitMix64(seed))
    }
}
impl UniformSource<f64> for SplitMix {
    fn next_uniform(&mut self) -> f64 {
        self.0.next_f64()
    }
}
impl UniformSource<f32> for SplitMix {
    #[allow(clippy::cast_possible_truncation)]
    fn next_uniform(&mut self) -> f32 {
        let u: f64 = UniformSource::<f64>::next_uniform(self);
        (u as f32).min(1.0 - f32::EPSILON)
    }
}

fn pairs() -> Vec<(Quaternion<f64>, Quaternion<f64>)> {
    let mut s = SplitMix::new(7);
    (0..BATCH)
        .map(|_| (Quaternion::random(&mut s), Quaternion::random(&mut s)))
        .collect()
}

fn to_glam32(q: &Quaternion<f64>) -> glam::Quat {
    let a = q.to_array().map(|x| x as f32);
    glam::Quat::from_xyzw(a[0], a[1], a[2], a[3])
}

fn to_glam64(q: &Quaternion<f64>) -> glam::DQuat {
    let a = q.to_array();
    glam::DQuat::from_xyzw(a[0], a[1], a[2], a[3])
}

fn to_na(q: &Quaternion<f64>) -> UnitQuaternion<f64> {
    let a = q.to_array();
    UnitQuaternion::new_unchecked(NQuaternion::new(a[3], a[0], a[1], a[2]))
}

fn run<I, O>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, input: &[I], f: impl Fn(&I) -> O) {
    g.bench_function(name, |b| {
        b.iter(|| {
            for x in input {
                black_box(f(black_box(x)));
            }
        });
    });
}

fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(BATCH as u64));
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20);
    g
}

fn all(c: &mut Criterion) {
    let p = pairs();
    let p32: Vec<(Quaternion<f32>, Quaternion<f32>)> =
        p.iter().map(|(a, b)| (a.cast(), b.cast())).collect();
    let g32: Vec<(glam::Quat, glam::Quat)> = p
        .iter()
        .map(|(a, b)| (to_glam32(a), to_glam32(b)))
        .collect();
    let g64: Vec<(glam::DQuat, glam::DQuat)> = p
        .iter()
        .map(|(a, b)| (to_glam64(a), to_glam64(b)))
        .collect();
    let na: Vec<(UnitQuaternion<f64>, UnitQuaternion<f64>)> =
        p.iter().map(|(a, b)| (to_na(a), to_na(b))).collect();

    let mut g = group(c, "slerp");
    run(&mut g, "rotcore_f32", &p32, |(a, b)| a.slerp(b, 0.3));
    run(&mut g, "glam_f32", &g32, |(a, b)| a.slerp(*b, 0.3));
    run(&mut g, "rotcore_f64", &p, |(a, b)| a.slerp(b, 0.3));
    run(&mut g, "glam_f64", &g64, |(a, b)| a.slerp(*b, 0.3));
    run(&mut g, "nalgebra_f64", &na, |(a, b)| a.slerp(b, 0.3));
    g.finish();

    let mut g = group(c, "angle_between");
    run(&mut g, "rotcore_f32", &p32, |(a, b)| a.angle_between(b));
    run(&mut g, "glam_f32", &g32, |(a, b)| a.angle_between(*b));
    run(&mut g, "rotcore_f64", &p, |(a, b)| a.angle_between(b));
    run(&mut g, "glam_f64", &g64, |(a, b)| a.angle_between(*b));
    run(&mut g, "nalgebra_f64", &na, |(a, b)| a.angle_to(b));
    g.finish();

    let mut g = group(c, "powf");
    run(&mut g, "rotcore_f64", &p, |(a, _)| a.powf(0.37));
    run(&mut g, "nalgebra_f64", &na, |(a, _)| a.powf(0.37));
    g.finish();

    // Means of the whole batch (one mean per iteration).
    let qs: Vec<Quaternion<f64>> = p.iter().map(|(a, _)| *a).collect();
    let nq: Vec<UnitQuaternion<f64>> = qs.iter().map(to_na).collect();
    let mut g = c.benchmark_group("mean_of_1024");
    g.throughput(Throughput::Elements(BATCH as u64));
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20);
    g.bench_function("rotcore_chordal_f64", |b| {
        b.iter(|| chordal_mean(black_box(&qs), None).ok());
    });
    g.bench_function("nalgebra_mean_of_f64", |b| {
        b.iter(|| UnitQuaternion::mean_of(black_box(nq.iter().copied())));
    });
    let near: Vec<Quaternion<f64>> = qs.iter().map(|q| Quaternion::exp(q.log() * 0.2)).collect();
    g.bench_function("rotcore_geodesic_f64", |b| {
        b.iter(|| geodesic_mean(black_box(&near), None, 1e-12, 100).ok());
    });
    g.finish();

    // Random rotations per second.
    let mut g = group(c, "random");
    g.bench_function("rotcore_f64", |b| {
        let mut s = SplitMix::new(1);
        b.iter(|| {
            for _ in 0..BATCH {
                black_box(Quaternion::<f64>::random(&mut s));
            }
        });
    });
    g.bench_function("rotcore_f32", |b| {
        let mut s = SplitMix::new(1);
        b.iter(|| {
            for _ in 0..BATCH {
                black_box(Quaternion::<f32>::random(&mut s));
            }
        });
    });
    g.finish();

    // Keyframe interpolation and the spline: 1024 evaluations over 16 keyframes.
    let times: Vec<f64> = (0..16).map(f64::from).collect();
    let keys: Vec<Quaternion<f64>> = qs[..16].to_vec();
    let at: Vec<f64> = (0..BATCH).map(|i| 15.0 * i as f64 / BATCH as f64).collect();
    let s = Slerp::try_new(&times, &keys).unwrap();
    let smooth: Vec<Quaternion<f64>> = (0..16)
        .map(|i| Quaternion::exp(Vec3::new(0.3, 0.2, 0.1) * f64::from(i)))
        .collect();
    let spline = RotationSpline::try_new(&times, &smooth).unwrap();
    let mut g = group(c, "keyframes");
    run(&mut g, "slerp_at", &at, |t| s.at(*t).ok());
    run(&mut g, "spline_at", &at, |t| spline.at(*t).ok());
    g.bench_function("spline_build_16", |b| {
        b.iter(|| RotationSpline::try_new(black_box(&times), black_box(&smooth)).ok());
    });
    g.finish();

    let grid = HopfGrid::new(2).unwrap();
    let mut g = c.benchmark_group("grid");
    g.throughput(Throughput::Elements(grid.len() as u64));
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20);
    g.bench_function("hopf_level2_f64", |b| {
        b.iter(|| grid.iter::<f64>().fold(0.0, |s, q| s + q.rho()));
    });
    g.finish();
}

criterion_group!(benches, all);
criterion_main!(benches);
