//! Bulk transform throughput, points/s, at N = 10^5, 10^6, 10^7, each
//! beside its baselines measured in the same run:
//! * `copy`: a plain memory copy of the same bytes on all cores (the roofline);
//! * `glam_quat_naive`: a single-thread glam `Quat * Vec3` loop;
//! * `cpu_fast`: rotgpu's CPU path (all cores);
//! * `gpu_kernel`: the GPU kernel alone on resident points (both kernels);
//! * `gpu_end_to_end`: upload + kernel + download.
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
    let q = Quaternion::try_normalize(0.3, -0.5, 0.7, 0.4).expect("non-zero");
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

criterion_group!(benches, bench);
criterion_main!(benches);
