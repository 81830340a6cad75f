//! Bulk work, CPU path and device path side by side, each beside its
//! baselines measured in the same run.
//!
//! * `bulk_transform` (f32 points, 12 bytes in, 12 out) at N = 10^5, 10^6,
//!   10^7: `copy` (a memory copy of the same bytes on all cores, the
//!   roofline), `glam_quat_naive` (one thread), `cpu_fast`,
//!   `gpu_device_copy` (a device-side copy of the same bytes, the device's
//!   roofline), `gpu_kernel` (one pass on resident points, repeated),
//!   `gpu_end_to_end` (upload + kernel + download). `gpu_kernel` does a
//!   subset of `gpu_end_to_end`'s work: when it is not the faster of the
//!   two, the resident path has regressed (a slower kernel, or buffers
//!   allocated per pass), as it had on lavapipe until resident passes read
//!   through a texture too (3-4x). Both far below `gpu_device_copy` is
//!   what lavapipe's storage-buffer loads (one lane and component at a
//!   time: the texture input) and a masked partial-quad path that every
//!   invocation ran (the whole-quad kernel) had done to them.
//! * `bulk_transform_f64` (24 bytes in, 24 out: 48 B a point), every entry
//!   on one 2-thread rayon pool: `copy_f64`, `glam_dmat3` (`DMat3 * DVec3 +
//!   DVec3` over rayon), `cpu_f64`; and `gpu_f64` (SHADER_F64, end to end).
//! * `expand` (K operators × N atoms → K·N copies): `copy` of the output
//!   bytes, `cpu`, `gpu_resident` (kept on the device), `gpu_end_to_end`.
//! * `align` (F frames × N atoms onto a reference): `copy` of the frames,
//!   `cpu`, `gpu_resident` (frames on the device), `gpu_end_to_end`.
//! * `rmsd_matrix` (F frames × N atoms, all pairs): `cpu`, `gpu`.
//!
//! `cargo bench --bench gpu`. `ROT_BENCH_MAX=1000000` skips 10^7;
//! `ROT_BENCH_QUICK=1` runs the jobs at small sizes (a smoke test);
//! `ROT_BENCH_GPU_ONLY=1` skips the CPU entries of the jobs.

#![allow(missing_docs)] // criterion_group! generates an undocumented fn

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use rotcore::{Quaternion, RigidTransform, Vec3};
use rotgpu::{affine_rows, AffineRows, DeviceChoice, GpuContext, Rotator};
use std::time::Duration;

fn points(n: usize) -> Vec<[f32; 3]> {
    rotgpu::synthetic::cube(n, 1000.0, 0x1234_5678)
}

fn transform() -> RigidTransform<f64> {
    let q = Quaternion::try_from_unnormalized(0.3, -0.5, 0.7, 0.4).expect("non-zero");
    RigidTransform::new(q, Vec3::new(1.5, -2.0, 3.0))
}

fn env_flag(name: &str) -> bool {
    std::env::var_os(name).is_some_and(|v| v != "0")
}

/// Sample count and times of every group (`ROT_BENCH_QUICK`: a smoke run).
fn timing<M: criterion::measurement::Measurement>(
    group: &mut criterion::BenchmarkGroup<'_, M>,
    warm_ms: u64,
    measure_ms: u64,
) {
    let (warm_ms, measure_ms) = if env_flag("ROT_BENCH_QUICK") {
        (100, 300)
    } else {
        (warm_ms, measure_ms)
    };
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(warm_ms))
        .measurement_time(Duration::from_millis(measure_ms));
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

fn gpu_context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(g) => {
            eprintln!(
                "GPU adapter: {} ({:?}, {:?})",
                g.adapter_name(),
                g.adapter_info().device_type,
                g.adapter_info().backend
            );
            Some(g)
        }
        Err(e) => {
            eprintln!("no GPU benchmarks: {e}");
            None
        }
    }
}

fn cpu() -> Rotator {
    Rotator::new(DeviceChoice::Cpu).expect("the CPU path")
}

fn copy_par<T: Copy + Send + Sync>(input: &[T], out: &mut [T]) {
    out.par_chunks_mut(1 << 14)
        .zip(input.par_chunks(1 << 14))
        .for_each(|(o, i)| o.copy_from_slice(i));
}

/// Copies `src` into `dst` on the device and waits.
fn device_copy(ctx: &GpuContext, src: &wgpu::Buffer, dst: &wgpu::Buffer) {
    let mut enc = ctx
        .device()
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    enc.copy_buffer_to_buffer(src, 0, dst, 0, src.size());
    let submission = ctx.queue().submit(Some(enc.finish()));
    ctx.device()
        .poll(wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: None,
        })
        .expect("device copy");
}

fn bench(c: &mut Criterion) {
    let t = transform();
    let cpu = cpu();
    let gpu = gpu_context().map(Rotator::from_context);
    let mut group = c.benchmark_group("bulk_transform");
    timing(&mut group, 500, 3000);
    for n in sizes() {
        let input = points(n);
        let mut out = vec![[0.0f32; 3]; n];
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("copy", n), &n, |b, _| {
            b.iter(|| {
                copy_par(&input, &mut out);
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
                cpu.transform(black_box(&input), &t, &mut out)
                    .expect("lengths match");
                black_box(&out);
            });
        });
        if let Some(g) = &gpu {
            let ctx = g.gpu().expect("a GPU rotator");
            if let Ok(mut res) = ctx.upload(&input) {
                let dst = ctx.device().create_buffer(&wgpu::BufferDescriptor {
                    label: Some("copy target"),
                    size: res.buffer().size(),
                    usage: wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                group.bench_with_input(BenchmarkId::new("gpu_device_copy", n), &n, |b, _| {
                    b.iter(|| device_copy(ctx, res.buffer(), &dst));
                });
                group.bench_with_input(BenchmarkId::new("gpu_kernel", n), &n, |b, _| {
                    b.iter(|| {
                        res.transform(&t);
                        res.apply().expect("dispatch");
                    });
                });
            }
            group.bench_with_input(BenchmarkId::new("gpu_end_to_end", n), &n, |b, _| {
                b.iter(|| {
                    g.transform(black_box(&input), &t, &mut out).expect("gpu");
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
    let cpu = cpu();
    let gpu = gpu_context()
        .filter(GpuContext::has_f64)
        .map(Rotator::from_context);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a 2-thread pool");
    let mut group = c.benchmark_group("bulk_transform_f64");
    timing(&mut group, 500, 3000);
    let r = t.rotation.to_matrix().m;
    let gm = glam::DMat3::from_cols_array_2d(&[
        [r[0][0], r[1][0], r[2][0]],
        [r[0][1], r[1][1], r[2][1]],
        [r[0][2], r[1][2], r[2][2]],
    ]);
    let gt = glam::DVec3::from_array(t.translation.to_array());
    let quick = env_flag("ROT_BENCH_QUICK");
    for n in sizes().into_iter().filter(|n| quick || *n >= 1_000_000) {
        let input: Vec<[f64; 3]> = points(n).iter().map(|p| p.map(f64::from)).collect();
        let mut out = vec![[0.0f64; 3]; n];
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("copy_f64", n), &n, |b, _| {
            b.iter(|| {
                pool.install(|| copy_par(&input, &mut out));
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
                pool.install(|| cpu.transform_f64(black_box(&input), &t, &mut out))
                    .expect("lengths match");
                black_box(&out);
            });
        });
        if let Some(g) = &gpu {
            group.bench_with_input(BenchmarkId::new("gpu_f64", n), &n, |b, _| {
                b.iter(|| {
                    g.transform_f64(black_box(&input), &t, &mut out)
                        .expect("gpu");
                    black_box(&out);
                });
            });
        }
    }
    group.finish();
}

/// The 60 rotations of the icosahedral group (about the origin), with a
/// translation each, as an assembly's operators.
fn icosahedral_operators() -> Vec<AffineRows> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    // Generators: 5-fold about (0, 1, φ), 3-fold about (1, 1, 1).
    let five = Quaternion::from_axis_angle_unchecked(
        Vec3::new(0.0, 1.0, phi) * (1.0 / (1.0 + phi * phi).sqrt()),
        2.0 * std::f64::consts::PI / 5.0,
    );
    let three = Quaternion::from_axis_angle_unchecked(
        Vec3::new(1.0, 1.0, 1.0) * (1.0 / 3f64.sqrt()),
        2.0 * std::f64::consts::PI / 3.0,
    );
    let mut group = vec![Quaternion::IDENTITY];
    while group.len() < 60 {
        let before = group.len();
        for g in group.clone() {
            for h in [five, three] {
                let q = (h * g).canonical();
                if group.iter().all(|p| p.angle_to(&q) > 1e-6) {
                    group.push(q);
                }
            }
        }
        assert!(group.len() > before, "the generators close");
    }
    group
        .iter()
        .enumerate()
        .map(|(k, q)| affine_rows(&RigidTransform::new(*q, Vec3::new(k as f64, 0.0, 0.0))))
        .collect()
}

/// A protein-like chain of `n` atoms (a bounded random walk of 3.8 Å steps).
fn chain(n: usize, seed: u64) -> Vec<[f32; 3]> {
    let mut r = rotgpu::synthetic::Xorshift::new(seed);
    let mut p = [0.0f64; 3];
    (0..n)
        .map(|_| {
            let d = [r.symmetric(), r.symmetric(), r.symmetric()];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-3);
            for k in 0..3 {
                p[k] += 3.8 * d[k] / l - 0.02 * p[k];
            }
            p.map(|x| x as f32)
        })
        .collect()
}

/// `frames` copies of `base`, each moved rigidly with noise.
fn trajectory(base: &[[f32; 3]], frames: usize) -> Vec<[f32; 3]> {
    let mut r = rotgpu::synthetic::Xorshift::new(99);
    (0..frames)
        .flat_map(|_| {
            let q =
                Quaternion::try_from_unnormalized(r.symmetric(), r.symmetric(), r.symmetric(), 0.5)
                    .expect("non-zero");
            let t = RigidTransform::new(q, Vec3::new(10.0 * r.symmetric(), 5.0, -3.0));
            base.iter()
                .map(|p| {
                    let v = t.transform_point(Vec3::new(
                        f64::from(p[0]),
                        f64::from(p[1]),
                        f64::from(p[2]),
                    ));
                    [v.x, v.y, v.z].map(|x| (x + 0.3 * r.symmetric()) as f32)
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

fn bench_jobs(c: &mut Criterion) {
    let quick = env_flag("ROT_BENCH_QUICK");
    let gpu_only = env_flag("ROT_BENCH_GPU_ONLY");
    let cpu = cpu();
    let ctx = gpu_context();
    let gpu = gpu_context().map(Rotator::from_context);

    // Expansion: 60 icosahedral operators × 10^5 atoms.
    let (k_atoms, ops) = (
        if quick { 10_000 } else { 100_000 },
        icosahedral_operators(),
    );
    let input = chain(k_atoms, 1);
    let mut out = vec![[0.0f32; 3]; k_atoms * ops.len()];
    let mut group = c.benchmark_group("expand");
    timing(&mut group, 300, 2000);
    group.throughput(Throughput::Elements(out.len() as u64));
    let id = format!("{}x{}", ops.len(), k_atoms);
    let copy_src = out.clone();
    group.bench_function(BenchmarkId::new("copy", &id), |b| {
        b.iter(|| copy_par(&copy_src, &mut out));
    });
    if !gpu_only {
        group.bench_function(BenchmarkId::new("cpu", &id), |b| {
            b.iter(|| cpu.expand(&input, &ops, &mut out).expect("expand"));
        });
    }
    if let (Some(ctx), Some(g)) = (&ctx, &gpu) {
        let res = ctx.upload(&input).expect("upload");
        group.bench_function(BenchmarkId::new("gpu_resident", &id), |b| {
            b.iter(|| black_box(res.expand(&ops).expect("expand")));
        });
        group.bench_function(BenchmarkId::new("gpu_end_to_end", &id), |b| {
            b.iter(|| g.expand(&input, &ops, &mut out).expect("expand"));
        });
    }
    group.finish();

    // Alignment: 1,000 frames × 3,341 atoms.
    let (frames, atoms) = if quick { (50, 3341) } else { (1000, 3341) };
    let reference = chain(atoms, 2);
    let traj = trajectory(&reference, frames);
    let mut group = c.benchmark_group("align");
    timing(&mut group, 300, 2000);
    group.throughput(Throughput::Elements(traj.len() as u64));
    let id = format!("{frames}x{atoms}");
    let mut moved = traj.clone();
    group.bench_function(BenchmarkId::new("copy", &id), |b| {
        b.iter(|| copy_par(&traj, &mut moved));
    });
    if !gpu_only {
        group.bench_function(BenchmarkId::new("cpu", &id), |b| {
            b.iter(|| {
                moved.copy_from_slice(&traj);
                cpu.align_trajectory(&mut moved, atoms, &reference)
                    .expect("align")
            });
        });
        group.bench_function(BenchmarkId::new("cpu_rmsd", &id), |b| {
            b.iter(|| {
                cpu.rmsd_to_reference(&traj, atoms, &reference)
                    .expect("rmsd")
            });
        });
    }
    if let (Some(ctx), Some(g)) = (&ctx, &gpu) {
        let mut res = ctx.upload(&traj).expect("upload");
        group.bench_function(BenchmarkId::new("gpu_resident", &id), |b| {
            b.iter(|| {
                ctx.align_frames(&mut res, atoms, &reference)
                    .expect("align")
            });
        });
        group.bench_function(BenchmarkId::new("gpu_end_to_end", &id), |b| {
            b.iter(|| {
                moved.copy_from_slice(&traj);
                g.align_trajectory(&mut moved, atoms, &reference)
                    .expect("align")
            });
        });
        group.bench_function(BenchmarkId::new("gpu_rmsd", &id), |b| {
            b.iter(|| g.rmsd_to_reference(&traj, atoms, &reference).expect("rmsd"));
        });
    }
    group.finish();

    // RMSD matrix: 1,000 frames × 214 Cα atoms (throughput: atom pairs).
    let (frames, atoms) = if quick { (100, 214) } else { (1000, 214) };
    let traj = trajectory(&chain(atoms, 3), frames);
    let mut group = c.benchmark_group("rmsd_matrix");
    timing(&mut group, 300, 5000);
    group.throughput(Throughput::Elements(
        (frames * (frames - 1) / 2 * atoms) as u64,
    ));
    let id = format!("{frames}x{atoms}");
    if !gpu_only {
        group.bench_function(BenchmarkId::new("cpu", &id), |b| {
            b.iter(|| cpu.rmsd_matrix(&traj, atoms).expect("matrix"));
        });
    }
    if let Some(g) = &gpu {
        group.bench_function(BenchmarkId::new("gpu", &id), |b| {
            b.iter(|| g.rmsd_matrix(&traj, atoms).expect("matrix"));
        });
    }
    group.finish();
}

criterion_group!(benches, bench, bench_f64, bench_jobs);
criterion_main!(benches);
