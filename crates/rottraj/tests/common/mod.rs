//! Shared helpers of rottraj's integration tests: seeded frames, temp dirs
//! and reading a whole file.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use rottraj::{ByteOrder, Cell, Frame, FrameRange, TrajError};

/// A fresh empty directory under the system temp dir.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rottraj-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `frames` frames of a seeded chain of `atoms` atoms (1.5 Å steps,
/// drifting), 2.5 ps and 1250 steps apart, in a triclinic cell.
pub fn chain(frames: usize, atoms: usize, seed: u64) -> Vec<Frame> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut unit = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut p = [30.0f64; 3];
    let base: Vec<[f64; 3]> = (0..atoms)
        .map(|_| {
            p = [
                p[0] + 1.5 * unit(),
                p[1] + 1.5 * unit(),
                p[2] + 1.5 * unit(),
            ];
            p
        })
        .collect();
    (0..frames)
        .map(|i| Frame {
            positions: base
                .iter()
                .map(|q| q.map(|x| (x + 0.6 * unit()) as f32))
                .collect(),
            cell: Some(Cell::from_lengths_angles(
                [61.5, 62.25, 70.0],
                [80.0, 95.0, 100.0],
            )),
            time: 2.5 * i as f64,
            step: 1250 * i as i64,
        })
        .collect()
}

/// Writes `frames` to `path` (format by extension).
pub fn write_all(path: &Path, frames: &[Frame]) {
    write_in(path, frames, ByteOrder::Little);
}

/// Writes `frames` to `path` (format by extension; DCD in byte `order`).
pub fn write_in(path: &Path, frames: &[Frame], order: ByteOrder) {
    let opts = rottraj::WriteOptions {
        byte_order: order,
        ..Default::default()
    };
    let mut w = rottraj::create_with(path, opts).unwrap();
    for f in frames {
        w.write_frame(f).unwrap();
    }
    w.finish().unwrap();
}

/// Every frame of `range` of `path`, or the first error.
pub fn read_range(path: &Path, range: FrameRange) -> Result<Vec<(usize, Frame)>, TrajError> {
    let mut r = rottraj::open(path)?;
    let mut sel = r.select(range);
    let mut out = Vec::new();
    let mut f = Frame::default();
    while let Some(i) = sel.next_frame(&mut f)? {
        out.push((i, f.clone()));
    }
    Ok(out)
}

/// Every frame of `path`, or the first error, with the frames read before it.
pub fn read_until_error(path: &Path) -> (Vec<Frame>, Option<TrajError>) {
    let mut r = match rottraj::open(path) {
        Ok(r) => r,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut out = Vec::new();
    let mut f = Frame::default();
    loop {
        match r.read_frame(&mut f) {
            Ok(true) => out.push(f.clone()),
            Ok(false) => return (out, None),
            Err(e) => return (out, Some(e)),
        }
    }
}

/// Every frame of `path` read `cap` at a time by `Selection::next_window`
/// (XTC: decoded in parallel), or the first error, with the frames of the
/// windows before it.
pub fn read_windows(path: &Path, cap: usize) -> (Vec<Frame>, Option<TrajError>) {
    let mut r = match rottraj::open(path) {
        Ok(r) => r,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut sel = r.select(FrameRange::default());
    let (mut out, mut index, mut frames) = (Vec::new(), Vec::new(), Vec::new());
    loop {
        if let Err(e) = sel.next_window(cap, &mut index, &mut frames) {
            return (out, Some(e));
        }
        assert_eq!(
            index,
            (out.len()..out.len() + frames.len()).collect::<Vec<_>>()
        );
        out.append(&mut frames);
        if index.len() < cap {
            return (out, None);
        }
    }
}

/// The largest |a − b| over two frames' positions.
pub fn max_diff(a: &Frame, b: &Frame) -> f32 {
    assert_eq!(a.n_atoms(), b.n_atoms());
    a.flat()
        .iter()
        .zip(b.flat())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}
