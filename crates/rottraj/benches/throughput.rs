//! Read and write throughput of rottraj's XTC and DCD paths beside a plain
//! copy of the same positions (the memory-bandwidth floor): 20 frames of an
//! adenylate-kinase-sized system (47,681 atoms). Elements are atoms, so
//! criterion's rate is atoms/s; frames/s is that over 47,681.
//! `ROT_MDA_DATA` set: also mdanalysistests' real `adk_oplsaa.xtc` (10 frames).
//!
//! `cargo bench -p rottraj --bench throughput`
#![allow(missing_docs)]

use std::hint::black_box;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rottraj::{ByteOrder, Cell, DcdWriter, Frame, XtcWriter};

const FRAMES: usize = 20;
const ATOMS: usize = 47_681;

/// A seeded chain of 1.5 Å steps, drifting from frame to frame.
fn frames() -> Vec<Frame> {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut unit = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    };
    let mut p = [40.0f32; 3];
    let base: Vec<[f32; 3]> = (0..ATOMS)
        .map(|_| {
            p = p.map(|x| x + 1.5 * unit());
            p
        })
        .collect();
    (0..FRAMES)
        .map(|i| Frame {
            positions: base.iter().map(|q| q.map(|x| x + 0.6 * unit())).collect(),
            cell: Some(Cell::from_lengths_angles([80.0; 3], [60.0, 60.0, 90.0])),
            time: 10.0 * i as f64,
            step: 5000 * i as i64,
        })
        .collect()
}

/// Reads every frame of `path` into one buffer.
fn read_all(path: &Path) -> usize {
    let mut r = rottraj::open(path).unwrap();
    let mut f = Frame::default();
    let mut n = 0;
    while r.read_frame(&mut f).unwrap() {
        n += f.n_atoms();
    }
    n
}

fn write_file(path: &Path, frames: &[Frame]) {
    let mut w = rottraj::create(path).unwrap();
    frames.iter().for_each(|f| w.write_frame(f).unwrap());
    w.finish().unwrap();
}

fn throughput(c: &mut Criterion) {
    let frames = frames();
    let dir = std::env::temp_dir().join(format!("rottraj-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (xtc, dcd) = (dir.join("b.xtc"), dir.join("b.dcd"));
    write_file(&xtc, &frames);
    write_file(&dcd, &frames);

    let mut g = c.benchmark_group("trajectory_20x47681");
    g.sample_size(10);
    g.throughput(Throughput::Elements((FRAMES * ATOMS) as u64));
    let mut out = vec![[0.0f32; 3]; ATOMS];
    g.bench_function("memcpy_baseline", |b| {
        b.iter(|| {
            for f in &frames {
                out.copy_from_slice(black_box(&f.positions));
            }
            black_box(&out);
        })
    });
    g.bench_function("xtc_read", |b| b.iter(|| black_box(read_all(&xtc))));
    g.bench_function("dcd_read", |b| b.iter(|| black_box(read_all(&dcd))));
    g.bench_function("xtc_write_encode", |b| {
        b.iter(|| {
            let mut w = XtcWriter::new(Vec::with_capacity(8 << 20), "bench.xtc", 1000.0);
            frames.iter().for_each(|f| w.write_frame(f).unwrap());
            black_box(w.into_inner().unwrap().len())
        })
    });
    g.bench_function("dcd_write_encode", |b| {
        b.iter(|| {
            let sink = Cursor::new(Vec::with_capacity(12 * FRAMES * ATOMS + 4096));
            let mut w = DcdWriter::new(sink, "bench.dcd", ByteOrder::Little);
            frames.iter().for_each(|f| w.write_frame(f).unwrap());
            black_box(w.finish().unwrap().into_inner().len())
        })
    });
    g.bench_function("xtc_write_file", |b| {
        b.iter(|| write_file(&dir.join("w.xtc"), &frames))
    });
    g.finish();

    if let Some(real) =
        std::env::var_os("ROT_MDA_DATA").map(|d| PathBuf::from(d).join("adk_oplsaa.xtc"))
    {
        let mut g = c.benchmark_group("adk_oplsaa_xtc_10x47681");
        g.sample_size(10);
        g.throughput(Throughput::Elements(10 * ATOMS as u64));
        g.bench_function("xtc_read", |b| b.iter(|| black_box(read_all(&real))));
        g.finish();
    }
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, throughput);
criterion_main!(benches);
