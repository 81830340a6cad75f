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
use rottraj::{ByteOrder, DcdWriter, Frame, XtcWriter};

#[path = "../tests/common/mod.rs"]
mod common;

const FRAMES: usize = 20;
const ATOMS: usize = 47_681;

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

fn throughput(c: &mut Criterion) {
    let frames = common::chain(FRAMES, ATOMS, 14);
    let dir = std::env::temp_dir().join(format!("rottraj-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (xtc, dcd) = (dir.join("b.xtc"), dir.join("b.dcd"));
    common::write_all(&xtc, &frames);
    common::write_all(&dcd, &frames);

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
        b.iter(|| common::write_all(&dir.join("w.xtc"), &frames))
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
