//! Bulk transform throughput, points/s, at N = 10^5, 10^6, 10^7, each
//! beside its baselines measured in the same run:
//! * `copy`: a plain memory copy of the same bytes on all cores (the roofline);
//! * `glam_quat_naive`: a single-thread glam `Quat * Vec3` loop;
//! * `cpu_fast`: rotgpu's CPU path (all cores);
//! * `gpu_kernel`: the GPU kernel alone on resident points (both kernels);
//! * `gpu_end_to_end`: upload + kernel + download.
//!
//!
//! f64 points (24 bytes in, 24 out: 48 B a point moved), group
//! `bulk_transform_f64`, every entry on one 2-thread rayon pool:
//! * `copy_f64`: a copy of the same bytes (the roofline);
//! * `glam_dmat3`: glam `DMat3 * DVec3 + DVec3` over rayon;
//! * `cpu_f64`: rotgpu's f64 CPU path (`cpu::transform_f64`).
//!
//! `cargo bench --bench gpu` (set `ROT_BENCH_MAX=1000000` to skip 10^7).

#![allow(missing_docs)] // criterion_group! generates an undocumented fn

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use rotcore::{Quaternion, RigidTransform, Vec3};
use rotgpu::{cpu, GpuContext, Kernel};
use std::time::Duration;

fn points(n: usize) -> Vec<[f32; 3]> {
    rotgpu::synthetic::cube(n, 1000.0, 0x1234_5678)
}

fn transform() -> RigidTransform<f64> {
    let q = Quaternion::try_from_unnormalized(0.3, -0.5, 0.7, 0.4).expect("non-zero");
    RigidTransform::new(q, Vec3::new(1.5, -2.0, 3.0))
}

fn sizes() -> Vec<usize> {
    let max: usize = std::env::var("ROT_BENCH_MAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000_000);
    [100_000, 1_000_000, 10_000_000]
        .into_iter()
        .filter(|n| *n <= max)
        .collect()
}

fn bench(c: &mut Criterion) {
    let t = transform();
    let gpu = match GpuContext::new() {
        Ok(g) => {
            eprintln!(
                "GPU adapter: {} ({:?})",
                g.adapter_name(),
                g.adapter_info().backend
            );
            Some(g)
        }
        Err(e) => {
            eprintln!("no GPU benchmarks: {e}");
            None
        }
    };
    let mut group = c.benchmark_group("bulk_transform");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for n in sizes() {
        let input = points(n);
        let mut out = vec![[0.0f32; 3]; n];
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("copy", n), &n, |b, _| {
            b.iter(|| {
                out.par_chunks_mut(1 << 14)
                    .zip(input.par_chunks(1 << 14))
                    .for_each(|(o, i)| o.copy_from_slice(i));
                black_box(&out);
            });
        });
        let gq = glam::Quat::from_xyzw(
            t.rotation.lambda() as f32,
            t.rotation.mu() as f32,
            t.rotation.nu() as f32,
            t.rotation.rho() as f32,
        );
        let gt = glam::Vec3::new(
            t.translation.x as f32,
            t.translation.y as f32,
            t.translation.z as f32,
        );
        group.bench_with_input(BenchmarkId::new("glam_quat_naive", n), &n, |b, _| {
            b.iter(|| {
                for (o, p) in out.iter_mut().zip(&input) {
                    *o = (black_box(gq) * glam::Vec3::from_array(*p) + gt).to_array();
                }
                black_box(&out);
            });
        });
        group.bench_with_input(BenchmarkId::new("cpu_fast", n), &n, |b, _| {
            b.iter(|| {
                cpu::transform(black_box(&input), &mut out, &t).expect("lengths match");
                black_box(&out);
            });
        });
        if let Some(g) = &gpu {
            if n <= g.chunk_points() {
                let res = g.upload_resident(&input, &t).expect("fits one chunk");
                for kernel in [Kernel::Matrix, Kernel::DiamondSS] {
                    group.bench_with_input(
                        BenchmarkId::new(format!("gpu_kernel_{kernel:?}"), n),
                        &n,
                        |b, _| b.iter(|| g.dispatch_resident(&res, kernel).expect("dispatch")),
                    );
                }
            }
            group.bench_with_input(BenchmarkId::new("gpu_end_to_end", n), &n, |b, _| {
                b.iter(|| {
                    g.transform(black_box(&input), &mut out, &t, Kernel::Matrix)
                        .expect("gpu");
                    black_box(&out);
                });
            });
        }
    }
    group.finish();
}

/// f64 coordinates beside a 2-thread copy of the same bytes and glam's
/// `DMat3` over rayon, all on one 2-thread pool.
fn bench_f64(c: &mut Criterion) {
    let t = transform();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a 2-thread pool");
    let mut group = c.benchmark_group("bulk_transform_f64");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let r = t.rotation.to_matrix().m;
    let gm = glam::DMat3::from_cols_array_2d(&[
        [r[0][0], r[1][0], r[2][0]],
        [r[0][1], r[1][1], r[2][1]],
        [r[0][2], r[1][2], r[2][2]],
    ]);
    let gt = glam::DVec3::from_array(t.translation.to_array());
    for n in sizes().into_iter().filter(|n| *n >= 1_000_000) {
        let input: Vec<[f64; 3]> = points(n).iter().map(|p| p.map(f64::from)).collect();
        let mut out = vec![[0.0f64; 3]; n];
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("copy_f64", n), &n, |b, _| {
            b.iter(|| {
                pool.install(|| {
                    out.par_chunks_mut(1 << 14)
                        .zip(input.par_chunks(1 << 14))
                        .for_each(|(o, i)| o.copy_from_slice(i));
                });
                black_box(&out);
            });
        });
        group.bench_with_input(BenchmarkId::new("glam_dmat3", n), &n, |b, _| {
            b.iter(|| {
                pool.install(|| {
                    let (m, tr) = (black_box(gm), black_box(gt));
                    out.par_chunks_mut(1 << 14)
                        .zip(input.par_chunks(1 << 14))
                        .for_each(|(o, i)| {
                            for (o, p) in o.iter_mut().zip(i) {
                                *o = (m * glam::DVec3::from_array(*p) + tr).to_array();
                            }
                        });
                });
                black_box(&out);
            });
        });
        group.bench_with_input(BenchmarkId::new("cpu_f64", n), &n, |b, _| {
            b.iter(|| {
                pool.install(|| cpu::transform_f64(black_box(&input), &mut out, &t))
                    .expect("lengths match");
                black_box(&out);
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench, bench_f64);
criterion_main!(benches);
