//! Superposition throughput at the size of a common MD test trajectory
//! (98 frames × 3,341 atoms, synthetic here: one structure turned, shifted
//! and jiggled per frame), each beside baselines measured in the same run:
//! * `plain_pass`: one pass over the same f32 data summing it in f64 (what
//!   merely reading the coordinates costs);
//! * `naive_kabsch_f64`: the textbook fit — centroids, M in f64, nalgebra's
//!   SVD, the RMSD from the moved points — one thread.
//!
//! Groups: `pair_fit` (atoms/s, one pair; `rotcore_superpose` on f32 and
//! `rotcore_superpose_f64` on f64 uncentred sets), `trajectory` (atoms/s, 98
//! frames onto frame 0 through `Rotator::cpu()`: `fit`, `rmsd_to_reference`
//! (λ₁ only), `align` (moves the coordinates), `fit_f64` (f64 input, f64
//! sums)), `rmsd_matrix` (atom-pairs/s: pairs × atoms; the CPU job is one
//! matrix product X·Xᵀ).
//!
//! `cargo bench --bench superpose -- --warm-up-time 0.5 --measurement-time 2`

#![allow(missing_docs)] // criterion_group! generates an undocumented fn

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use rotcore::{superpose, superposed_rmsd, Quaternion, Vec3};
use rotgpu::synthetic::Xorshift;
use rotgpu::{CentredSet, Rotator};
use std::time::Duration;

const FRAMES: usize = 98;
const ATOMS: usize = 3341;

fn trajectory() -> Vec<[f32; 3]> {
    let mut r = Xorshift::new(0x5eed);
    let base: Vec<[f64; 3]> = (0..ATOMS)
        .map(|_| {
            [
                20.0 * r.symmetric(),
                20.0 * r.symmetric(),
                20.0 * r.symmetric(),
            ]
        })
        .collect();
    let mut out = Vec::with_capacity(FRAMES * ATOMS);
    for _ in 0..FRAMES {
        let q = Quaternion::try_from_unnormalized(r.symmetric(), r.symmetric(), r.symmetric(), 1.0)
            .expect("non-zero");
        let t = Vec3::new(
            30.0 * r.symmetric(),
            30.0 * r.symmetric(),
            30.0 * r.symmetric(),
        );
        for p in &base {
            let y = q.rotate(Vec3::from_array(*p)) + t;
            #[allow(clippy::cast_possible_truncation)]
            out.push([
                (y.x + 0.7 * r.symmetric()) as f32,
                (y.y + 0.7 * r.symmetric()) as f32,
                (y.z + 0.7 * r.symmetric()) as f32,
            ]);
        }
    }
    out
}

fn plain_pass(points: &[[f32; 3]]) -> f64 {
    points
        .iter()
        .map(|p| f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2]))
        .sum()
}

/// The textbook Kabsch fit in f64: returns the RMSD.
fn naive_kabsch(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    let v = |p: &[f32; 3]| Vector3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
    #[allow(clippy::cast_precision_loss)]
    let n = a.len() as f64;
    let ca = a.iter().map(v).sum::<Vector3<f64>>() / n;
    let cb = b.iter().map(v).sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (x, y) in a.iter().zip(b) {
        h += (v(x) - ca) * (v(y) - cb).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.expect("u"), svd.v_t.expect("v"));
    let d = (vt.transpose() * u.transpose()).determinant().signum();
    let r = vt.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (r * (v(x) - ca) - (v(y) - cb)).norm_squared())
        .sum();
    (s / n).sqrt()
}

fn bench(c: &mut Criterion) {
    let frames = trajectory();
    let (a, b) = (&frames[..ATOMS], &frames[ATOMS..2 * ATOMS]);
    let reference = a.to_vec();

    let mut g = c.benchmark_group("pair_fit");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .throughput(Throughput::Elements(ATOMS as u64));
    g.bench_function("plain_pass", |t| {
        t.iter(|| plain_pass(black_box(a)) + plain_pass(black_box(b)));
    });
    g.bench_function("naive_kabsch_f64", |t| {
        t.iter(|| naive_kabsch(black_box(a), black_box(b)));
    });
    g.bench_function("rotcore_superpose", |t| {
        t.iter(|| superpose(black_box(a), black_box(b), None).expect("fits"));
    });
    let (a64, b64): (Vec<[f64; 3]>, Vec<[f64; 3]>) = (
        a.iter().map(|p| p.map(f64::from)).collect(),
        b.iter().map(|p| p.map(f64::from)).collect(),
    );
    g.bench_function("rotcore_superpose_f64", |t| {
        t.iter(|| superpose(black_box(&a64), black_box(&b64), None).expect("fits"));
    });
    g.bench_function("rotcore_rmsd_only", |t| {
        t.iter(|| superposed_rmsd(black_box(a), black_box(b), None).expect("fits"));
    });
    let (ca, cb) = (
        CentredSet::new(a, None).expect("set"),
        CentredSet::new(b, None).expect("set"),
    );
    g.bench_function("centred_fit", |t| {
        t.iter(|| black_box(&ca).fit(black_box(&cb)))
    });
    g.bench_function("centred_rmsd", |t| {
        t.iter(|| black_box(&ca).rmsd(black_box(&cb)))
    });
    g.finish();

    let mut g = c.benchmark_group("trajectory");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .throughput(Throughput::Elements((FRAMES * ATOMS) as u64));
    g.bench_function("plain_pass", |t| {
        t.iter(|| {
            black_box(&frames)
                .par_chunks(ATOMS)
                .map(plain_pass)
                .sum::<f64>()
        });
    });
    g.bench_function("naive_kabsch_f64", |t| {
        t.iter(|| {
            black_box(&frames)
                .chunks(ATOMS)
                .map(|f| naive_kabsch(f, &reference))
                .sum::<f64>()
        });
    });
    let cpu = Rotator::cpu();
    g.bench_function("fit", |t| {
        t.iter(|| {
            cpu.fit_trajectory(black_box(&frames), ATOMS, &reference)
                .expect("fits")
        });
    });
    g.bench_function("rmsd_to_reference", |t| {
        t.iter(|| {
            cpu.rmsd_to_reference(black_box(&frames), ATOMS, &reference)
                .expect("rmsds")
        });
    });
    let mut moved = frames.clone();
    g.bench_function("align", |t| {
        t.iter(|| {
            cpu.align_trajectory(black_box(&mut moved), ATOMS, &reference)
                .expect("fits")
        });
    });
    let frames64: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
    let reference64: Vec<[f64; 3]> = reference.iter().map(|p| p.map(f64::from)).collect();
    g.bench_function("fit_f64", |t| {
        t.iter(|| {
            cpu.fit_trajectory(black_box(&frames64), ATOMS, &reference64)
                .expect("fits")
        });
    });
    g.finish();

    let pairs = FRAMES * (FRAMES - 1) / 2;
    let mut g = c.benchmark_group("rmsd_matrix");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements((pairs * ATOMS) as u64));
    g.bench_function("plain_pass", |t| {
        t.iter(|| {
            (0..FRAMES)
                .into_par_iter()
                .map(|i| {
                    let fi = plain_pass(&frames[i * ATOMS..(i + 1) * ATOMS]);
                    (i + 1..FRAMES)
                        .map(|j| fi * plain_pass(&frames[j * ATOMS..(j + 1) * ATOMS]))
                        .sum::<f64>()
                })
                .sum::<f64>()
        });
    });
    g.bench_function("rotcore_pairwise", |t| {
        t.iter(|| {
            (0..FRAMES)
                .into_par_iter()
                .map(|i| {
                    let fi = &frames[i * ATOMS..(i + 1) * ATOMS];
                    (i + 1..FRAMES)
                        .map(|j| {
                            superposed_rmsd(fi, &frames[j * ATOMS..(j + 1) * ATOMS], None)
                                .expect("fits")
                        })
                        .sum::<f32>()
                })
                .sum::<f32>()
        });
    });
    g.bench_function("rmsd_matrix", |t| {
        t.iter(|| cpu.rmsd_matrix(black_box(&frames), ATOMS).expect("matrix"));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
