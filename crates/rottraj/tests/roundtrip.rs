//! rottraj against itself and against the formats' byte layouts: round
//! trips, `range` semantics, random access, and every kind of damaged input
//! as an error naming the file and the frame. (MDAnalysis as the reference:
//! tests/mdanalysis.rs.)

mod common;

use std::io::Cursor;
use std::path::Path;

use common::{
    chain, max_diff, read_range, read_until_error, read_windows, temp_dir, write_all, write_in,
};
use rottraj::{ByteOrder, DcdWriter, Frame, FrameRange, TrajError, TrrWriter, XtcWriter};

/// The bytes of each frame written alone by rottraj's XTC writer.
fn xtc_frame_bytes(frames: &[Frame]) -> Vec<Vec<u8>> {
    frames
        .iter()
        .map(|f| {
            let mut w = XtcWriter::new(Vec::new(), "mem.xtc", 1000.0);
            w.write_frame(f).unwrap();
            w.into_inner().unwrap()
        })
        .collect()
}

#[test]
fn xtc_round_trip_keeps_positions_to_half_the_precision_and_the_rest_exactly() {
    let dir = temp_dir("xtc-rt");
    let frames = chain(7, 500, 1);
    let path = dir.join("a.xtc");
    write_all(&path, &frames);
    let (back, err) = read_until_error(&path);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(back.len(), frames.len());
    for (a, b) in frames.iter().zip(&back) {
        // 0.001 nm precision: rounding to 0.005 Å, plus f32 nm ↔ Å.
        assert!(max_diff(a, b) <= 0.005 + 1e-4, "{}", max_diff(a, b));
        assert_eq!((a.time, a.step), (b.time, b.step));
        let (ca, cb) = (a.cell.unwrap().vectors, b.cell.unwrap().vectors);
        for (x, y) in ca.iter().flatten().zip(cb.iter().flatten()) {
            assert!((x - y).abs() <= 1e-5 * x.abs().max(1.0));
        }
    }
}

#[test]
fn xtc_frames_of_at_most_nine_atoms_are_plain_floats() {
    let dir = temp_dir("xtc-small");
    for n in [0, 1, 9] {
        let frames = chain(3, n, 2);
        let path = dir.join(format!("s{n}.xtc"));
        write_all(&path, &frames);
        let (back, err) = read_until_error(&path);
        assert!(err.is_none());
        for (a, b) in frames.iter().zip(&back) {
            // nm ↔ Å in f32 only.
            assert!(max_diff(a, b) <= 1e-5, "{n}: {}", max_diff(a, b));
        }
        assert_eq!(back.len(), 3);
    }
}

#[test]
fn dcd_round_trip_in_both_byte_orders_is_exact_for_positions() {
    let dir = temp_dir("dcd-rt");
    let frames = chain(6, 300, 3);
    for order in [ByteOrder::Little, ByteOrder::Big] {
        let path = dir.join(format!("{order:?}.dcd"));
        write_in(&path, &frames, order);
        let r = rottraj::DcdReader::open(&path).unwrap();
        assert_eq!(r.byte_order(), order);
        let (back, err) = read_until_error(&path);
        assert!(err.is_none(), "{err:?}");
        assert_eq!(back.len(), frames.len());
        for (a, b) in frames.iter().zip(&back) {
            assert_eq!(a.positions, b.positions);
            assert!(
                (a.time - b.time).abs() <= 1e-6 * a.time.max(1.0),
                "{} {}",
                a.time,
                b.time
            );
            assert_eq!(a.step, b.step);
            let ((la, aa), (lb, ab)) = (
                a.cell.unwrap().lengths_angles(),
                b.cell.unwrap().lengths_angles(),
            );
            for k in 0..3 {
                assert!((la[k] - lb[k]).abs() < 1e-4 && (aa[k] - ab[k]).abs() < 1e-3);
            }
        }
    }
}

#[test]
fn selections_follow_python_range_and_random_access_goes_both_ways() {
    let dir = temp_dir("select");
    let frames = chain(17, 40, 4);
    for ext in ["xtc", "dcd", "trr"] {
        let path = dir.join(format!("s.{ext}"));
        write_all(&path, &frames);
        let all = read_range(&path, FrameRange::ALL).unwrap();
        assert_eq!(all.len(), 17);
        for (start, stop, step) in [
            (0, None, 1),
            (3, Some(11), 4),
            (16, None, 1),
            (5, Some(400), 5),
            (20, None, 1),
            (4, Some(4), 1),
        ] {
            let range = FrameRange::new(Some(start), stop, Some(step)).unwrap();
            let want: Vec<usize> = range.indices(17).collect();
            let got = read_range(&path, range).unwrap();
            assert_eq!(
                got.iter().map(|g| g.0).collect::<Vec<_>>(),
                want,
                "{ext} {range:?}"
            );
            for (i, f) in &got {
                assert_eq!(f, &all[*i].1);
            }
        }
        let mut r = rottraj::open(&path).unwrap();
        let mut f = Frame::default();
        for i in [12, 2, 16, 0, 9] {
            assert!(r.seek(i).unwrap());
            assert!(r.read_frame(&mut f).unwrap());
            assert_eq!(f, all[i].1, "{ext} seek {i}");
        }
        assert!(!r.seek(17).unwrap() || !r.read_frame(&mut f).unwrap());
        assert_eq!(r.n_frames().unwrap(), 17);
    }
    assert!(FrameRange::new(None, None, Some(0)).is_err());
    assert!(FrameRange::new(Some(-1), None, None).is_err());
}

/// `bytes` cut to `len` at `path`.
fn cut(path: &Path, bytes: &[u8], len: usize) {
    std::fs::write(path, &bytes[..len]).unwrap();
}

#[test]
fn a_truncated_xtc_is_an_error_naming_the_first_damaged_frame() {
    let dir = temp_dir("xtc-cut");
    let frames = chain(6, 200, 5);
    let parts = xtc_frame_bytes(&frames);
    let whole: Vec<u8> = parts.concat();
    let start_of = |k: usize| parts[..k].iter().map(Vec::len).sum::<usize>();
    let path = dir.join("cut.xtc");
    // Inside frame 4's header, its block header, its compressed data, its last byte.
    for into in [10, 60, 90, parts[4].len() - 1] {
        cut(&path, &whole, start_of(4) + into);
        let (read, err) = read_until_error(&path);
        assert_eq!(read.len(), 4, "cut {into} into frame 4");
        match err {
            Some(TrajError::Truncated {
                frame: 4, ref path, ..
            }) => assert!(path.ends_with("cut.xtc")),
            other => panic!("cut {into}: {other:?}"),
        }
        let msg = err.unwrap().to_string();
        assert!(msg.contains("cut.xtc") && msg.contains("frame 4"), "{msg}");
        // A failed count leaves the reader where it was: reading goes on
        // from frame 0 and meets the same truncation, in the same words.
        let mut r = rottraj::open(&path).unwrap();
        let counted = r.n_frames().unwrap_err();
        assert!(matches!(counted, TrajError::Truncated { frame: 4, .. }));
        let mut f = Frame::default();
        for (k, want) in read.iter().enumerate() {
            assert!(r.read_frame(&mut f).unwrap(), "cut {into}: frame {k}");
            assert_eq!(&f, want, "cut {into}: frame {k}");
        }
        let failed = r.read_frame(&mut f).unwrap_err();
        assert_eq!(failed.to_string(), counted.to_string(), "cut {into}");
        let sel = read_range(&path, FrameRange::new(Some(1), None, Some(3)).unwrap());
        assert!(
            matches!(sel, Err(TrajError::Truncated { frame: 4, .. })),
            "{sel:?}"
        );
    }
    cut(&path, &whole, 20);
    assert!(matches!(
        rottraj::open(&path),
        Err(TrajError::BadHeader { .. })
    ));
}

#[test]
fn a_damaged_xtc_header_or_block_is_an_error_naming_the_frame() {
    let dir = temp_dir("xtc-bad");
    let frames = chain(5, 100, 6);
    let parts = xtc_frame_bytes(&frames);
    let at = parts[..3].iter().map(Vec::len).sum::<usize>();
    let path = dir.join("bad.xtc");
    let cases: [(usize, [u8; 4], &str); 4] = [
        (0, [0, 0, 7, 0xcc], "magic"),
        (4, 101u32.to_be_bytes(), "atom count"),
        (56 + 28, [0, 0, 0, 3], "run size index"),
        (56 + 32, [0x40, 0, 0, 0], "compressed bytes"),
    ];
    for (offset, word, what) in cases {
        let mut bytes = parts.concat();
        bytes[at + offset..at + offset + 4].copy_from_slice(&word);
        std::fs::write(&path, &bytes).unwrap();
        let (read, err) = read_until_error(&path);
        assert_eq!(read.len(), 3, "{what}");
        assert_eq!(
            err.as_ref().and_then(TrajError::frame),
            Some(3),
            "{what}: {err:?}"
        );
    }
    // Both counts changed: a frame of another size.
    let mut bytes = parts.concat();
    bytes[at + 4..at + 8].copy_from_slice(&101u32.to_be_bytes());
    bytes[at + 52..at + 56].copy_from_slice(&101u32.to_be_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let (_, err) = read_until_error(&path);
    assert!(
        matches!(
            err,
            Some(TrajError::AtomCount {
                frame: 3,
                expected: 100,
                found: 101,
                ..
            })
        ),
        "{err:?}"
    );
}

/// `whole` with the bits of one byte flipped, where and which drawn from
/// the xorshift state `s` (advanced).
fn flip_one(whole: &[u8], s: &mut u64) -> Vec<u8> {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    let mut bytes = whole.to_vec();
    let i = (*s % bytes.len() as u64) as usize;
    bytes[i] ^= (*s >> 40) as u8 | 1;
    bytes
}

#[test]
fn random_damage_to_xtc_bytes_never_panics() {
    let dir = temp_dir("xtc-fuzz");
    let parts = xtc_frame_bytes(&chain(3, 300, 7));
    let whole = parts.concat();
    let path = dir.join("fuzz.xtc");
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    for _ in 0..300 {
        let bytes = flip_one(&whole, &mut s);
        std::fs::write(&path, &bytes).unwrap();
        // Ok (a flip the format cannot see) or a typed error; never a panic.
        let _ = read_until_error(&path);
    }
}

/// `path` read in windows of `cap` frames (XTC: decoded in parallel) gives
/// the sequential reader's frames bit for bit up to the window of its first
/// error, and that error.
fn assert_windows_read_as_frames(path: &Path, cap: usize) -> Option<TrajError> {
    let (seq, seq_err) = read_until_error(path);
    let (win, win_err) = read_windows(path, cap);
    let detail = |e: &Option<TrajError>| e.as_ref().map(TrajError::to_string);
    assert_eq!(detail(&win_err), detail(&seq_err));
    let whole = match seq_err {
        Some(_) => seq.len() / cap * cap,
        None => seq.len(),
    };
    assert_eq!(win.len(), whole);
    for (a, b) in win.iter().zip(&seq) {
        let bits = |f: &Frame| f.flat().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a), bits(b));
        assert_eq!((a.cell, a.time, a.step), (b.cell, b.time, b.step));
    }
    seq_err
}

#[test]
fn xtc_windows_decoded_in_parallel_are_the_sequential_frames_and_errors() {
    let dir = temp_dir("xtc-window");
    let path = dir.join("w.xtc");
    let whole = xtc_frame_bytes(&chain(11, 400, 8)).concat();
    std::fs::write(&path, &whole).unwrap();
    for cap in [1, 4, 16] {
        assert!(assert_windows_read_as_frames(&path, cap).is_none());
    }
    // Flipped bytes anywhere: header, bounds and decoding errors alike.
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut decoded = 0;
    for _ in 0..150 {
        let mut bytes = flip_one(&whole, &mut s);
        bytes.truncate(bytes.len() - (s >> 20) as usize % 3 * 97);
        std::fs::write(&path, &bytes).unwrap();
        let err = assert_windows_read_as_frames(&path, 4);
        decoded += usize::from(err.is_some_and(|e| e.to_string().contains("decode")));
    }
    assert!(decoded > 0, "no case failed in the decoder");
    // Frames of at most 9 atoms (plain floats): a NaN in frame 2 of a file
    // cut in frame 5 fails at frame 2, though frame 5 is read first.
    let parts = xtc_frame_bytes(&chain(7, 5, 9));
    let mut bytes = parts.concat();
    let at = parts[0].len() * 2 + 56 + 4;
    bytes[at..at + 4].copy_from_slice(&f32::NAN.to_be_bytes());
    bytes.truncate(parts[0].len() * 5 + 30);
    std::fs::write(&path, &bytes).unwrap();
    let err = assert_windows_read_as_frames(&path, 8);
    assert_eq!(err.as_ref().and_then(TrajError::frame), Some(2), "{err:?}");
}

/// A DCD of `frames` as bytes.
fn dcd_bytes(frames: &[Frame]) -> Vec<u8> {
    let mut w = DcdWriter::new(Cursor::new(Vec::new()), "mem.dcd", ByteOrder::Little);
    frames.iter().for_each(|f| w.write_frame(f).unwrap());
    w.finish().unwrap().into_inner()
}

#[test]
fn a_truncated_dcd_and_a_nan_in_a_dcd_are_errors_naming_the_frame() {
    let dir = temp_dir("dcd-bad");
    let n = 50;
    let bytes = dcd_bytes(&chain(4, n, 8));
    let frame_len = 56 + 3 * (8 + 4 * n);
    let header = bytes.len() - 4 * frame_len;
    let path = dir.join("bad.dcd");
    // Cut inside frame 2.
    cut(&path, &bytes, header + 2 * frame_len + 100);
    let (read, err) = read_until_error(&path);
    assert_eq!(read.len(), 2);
    assert!(
        matches!(err, Some(TrajError::Truncated { frame: 2, .. })),
        "{err:?}"
    );
    let mut r = rottraj::open(&path).unwrap();
    assert!(matches!(
        r.n_frames(),
        Err(TrajError::Truncated { frame: 2, .. })
    ));
    assert!(matches!(
        r.seek(3),
        Err(TrajError::Truncated { frame: 2, .. })
    ));
    // Cut at its start: whole frames, the header's count kept for callers.
    cut(&path, &bytes, header + 2 * frame_len);
    assert_eq!(read_until_error(&path).0.len(), 2);
    assert_eq!(rottraj::DcdReader::open(&path).unwrap().header_frames(), 4);
    // y of atom 7 in frame 2 set to NaN.
    let mut nan = bytes.clone();
    let at = header + 2 * frame_len + 56 + (8 + 4 * n) + 4 + 4 * 7;
    nan[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&path, &nan).unwrap();
    let (read, err) = read_until_error(&path);
    assert_eq!(read.len(), 2);
    assert!(
        matches!(
            err,
            Some(TrajError::NonFinite {
                frame: 2,
                atom: 7,
                ..
            })
        ),
        "{err:?}"
    );
    // A broken record marker in frame 1.
    let mut bad = bytes.clone();
    bad[header + frame_len + 56] = 9;
    std::fs::write(&path, &bad).unwrap();
    let (_, err) = read_until_error(&path);
    assert!(
        matches!(err, Some(TrajError::Corrupt { frame: 1, .. })),
        "{err:?}"
    );
}

#[test]
fn dcd_headers_with_fixed_atoms_or_no_cord_are_refused_with_a_message() {
    let dir = temp_dir("dcd-head");
    let bytes = dcd_bytes(&chain(2, 10, 9));
    let path = dir.join("fixed.dcd");
    let mut fixed = bytes.clone();
    // Control word 8 (fixed atoms) = 3.
    fixed[8 + 4 * 8..8 + 4 * 9].copy_from_slice(&3i32.to_le_bytes());
    std::fs::write(&path, &fixed).unwrap();
    let err = rottraj::open(&path).err().unwrap();
    assert!(matches!(err, TrajError::Unsupported { .. }));
    assert!(
        err.to_string().contains("3 of the 10 atoms are fixed"),
        "{err}"
    );
    // A count that is not one of these atoms (negative, or more than
    // there are) is a damaged header, not fixed atoms ("-1207959552 of
    // the 3341 atoms are fixed" once).
    for count in [-1_207_959_552i32, 11] {
        let mut damaged = bytes.clone();
        damaged[8 + 4 * 8..8 + 4 * 9].copy_from_slice(&count.to_le_bytes());
        std::fs::write(&path, &damaged).unwrap();
        let err = rottraj::open(&path).err().unwrap();
        assert!(
            matches!(err, TrajError::BadHeader { format: "DCD", .. }),
            "{err:?}"
        );
        assert!(
            err.to_string()
                .contains(&format!("the fixed-atom count is {count}")),
            "{err}"
        );
    }
    let mut junk = bytes;
    junk[4..8].copy_from_slice(b"XXXX");
    std::fs::write(&path, &junk).unwrap();
    assert!(matches!(
        rottraj::open(&path),
        Err(TrajError::BadHeader { format: "DCD", .. })
    ));
}

#[test]
fn unknown_extensions_are_refused_for_reading_and_writing() {
    let dir = temp_dir("ext");
    let path = dir.join("traj.nc");
    std::fs::write(&path, b"x").unwrap();
    assert!(matches!(
        rottraj::open(&path),
        Err(TrajError::UnknownFormat { .. })
    ));
    assert!(matches!(
        rottraj::create(dir.join("out.trj")),
        Err(TrajError::UnknownFormat { .. })
    ));
    assert!(rottraj::open(dir.join("missing.xtc"))
        .err()
        .unwrap()
        .to_string()
        .contains("missing.xtc"));
}

#[test]
fn writers_refuse_what_the_format_cannot_hold_and_leave_no_file() {
    let dir = temp_dir("refuse");
    let good = chain(3, 20, 10);
    let mut nan = good[1].clone();
    nan.positions[5][2] = f32::NAN;
    let mut fewer = good[1].clone();
    fewer.positions.pop();
    let mut far = good[1].clone();
    far.positions[3][0] = 2e7;
    let mut late = good[2].clone();
    late.time += 1.0;
    let cases: [(&str, &Frame, &str); 7] = [
        ("xtc", &nan, "non-finite"),
        ("dcd", &fewer, "atoms"),
        ("xtc", &far, "range"),
        ("dcd", &nan, "non-finite"),
        ("dcd", &late, "evenly spaced"),
        ("trr", &nan, "non-finite"),
        ("trr", &fewer, "atoms"),
    ];
    for (ext, bad, what) in cases {
        let path = dir.join(format!("out.{ext}"));
        let mut w = rottraj::create(&path).unwrap();
        w.write_frame(&good[0]).unwrap();
        w.write_frame(&good[1]).unwrap();
        let err = w
            .write_frame(bad)
            .err()
            .unwrap_or_else(|| panic!("{what} accepted"));
        assert!(
            err.to_string().contains(what) && err.frame() == Some(2),
            "{what}: {err}"
        );
        drop(w);
        assert!(
            std::fs::read_dir(&dir).unwrap().next().is_none(),
            "{what}: a file was left"
        );
    }
}

/// The frames of `path` read with only atoms `0..k` needed, one at a time
/// and in windows of 2 (XTC: decoded in parallel); the first error.
fn read_needed(path: &Path, k: usize) -> (Vec<Frame>, Vec<Frame>, Option<TrajError>) {
    let mut r = rottraj::open(path).unwrap();
    r.set_needed(Some(k));
    let (mut one, mut f) = (Vec::new(), Frame::default());
    let err = loop {
        match r.read_frame(&mut f) {
            Ok(true) => one.push(f.clone()),
            Ok(false) => break None,
            Err(e) => break Some(e),
        }
    };
    let mut r = rottraj::open(path).unwrap();
    r.set_needed(Some(k));
    let mut sel = r.select(FrameRange::ALL);
    let (mut index, mut windows, mut w) = (Vec::new(), Vec::new(), Vec::new());
    while sel.next_window(2, &mut index, &mut w).is_ok() && !w.is_empty() {
        windows.append(&mut w);
    }
    (one, windows, err)
}

/// `frame` is `full` cut to its first `k` atoms, bit for bit.
fn assert_first_atoms(frame: &Frame, full: &Frame, k: usize) {
    let bits = |p: &[[f32; 3]]| p.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(frame.n_atoms(), k.min(full.n_atoms()));
    assert_eq!(
        bits(&frame.positions),
        bits(&full.positions[..frame.n_atoms()])
    );
    assert_eq!(
        (frame.cell, frame.time, frame.step),
        (full.cell, full.time, full.step)
    );
}

#[test]
fn reading_only_the_first_atoms_gives_those_of_the_full_frames() {
    let dir = temp_dir("needed");
    let frames = chain(5, 300, 10);
    let xtc = dir.join("n.xtc");
    std::fs::write(&xtc, xtc_frame_bytes(&frames).concat()).unwrap();
    let dcd = dir.join("n.dcd");
    std::fs::write(&dcd, dcd_bytes(&frames)).unwrap();
    let trr = dir.join("n.trr");
    std::fs::write(&trr, trr_bytes(&frames)).unwrap();
    for path in [&xtc, &dcd, &trr] {
        let (full, err) = read_until_error(path);
        assert!(err.is_none() && full.len() == 5, "{err:?}");
        for k in [0, 1, 37, 299, 300, 1000] {
            let (one, windows, err) = read_needed(path, k);
            assert!(err.is_none(), "{k}: {err:?}");
            assert_eq!((one.len(), windows.len()), (5, 5), "{k}");
            for ((a, b), f) in one.iter().zip(&windows).zip(&full) {
                assert_first_atoms(a, f, k);
                assert_first_atoms(b, f, k);
            }
        }
    }
    // Frame 2's compressed block cut to its first quarter (the length word
    // says so): a reader of every atom finds the damage, one of the first
    // 10 atoms does not need those bytes and reads them as written.
    let mut parts = xtc_frame_bytes(&frames);
    let p = &mut parts[2];
    let nbytes = u32::from_be_bytes([p[88], p[89], p[90], p[91]]) as usize;
    let keep = nbytes / 16 * 4;
    p.truncate(92 + keep);
    p[88..92].copy_from_slice(&(keep as u32).to_be_bytes());
    let cut = dir.join("cut.xtc");
    std::fs::write(&cut, parts.concat()).unwrap();
    let (read, err) = read_until_error(&cut);
    assert_eq!(read.len(), 2);
    assert!(
        matches!(err, Some(TrajError::Corrupt { frame: 2, .. })),
        "{err:?}"
    );
    let (one, windows, err) = read_needed(&cut, 10);
    assert!(err.is_none(), "{err:?}");
    let (whole, _) = read_until_error(&xtc);
    assert_eq!((one.len(), windows.len()), (5, 5));
    for ((a, b), f) in one.iter().zip(&windows).zip(&whole) {
        assert_first_atoms(a, f, 10);
        assert_first_atoms(b, f, 10);
    }
}

/// The bytes of `frames` written by rottraj's TRR writer.
fn trr_bytes(frames: &[Frame]) -> Vec<u8> {
    let mut w = TrrWriter::new(Vec::new(), "mem.trr");
    frames.iter().for_each(|f| w.write_frame(f).unwrap());
    w.into_inner().unwrap()
}

#[test]
fn trr_round_trip_keeps_positions_to_one_rounding_and_the_rest_exactly() {
    let dir = temp_dir("trr-rt");
    let frames = chain(6, 120, 21);
    let path = dir.join("a.trr");
    write_all(&path, &frames);
    // Header 84 bytes, box 36, x 12 per atom: nothing else is written.
    let frame_len = 84 + 36 + 12 * 120;
    assert_eq!(std::fs::metadata(&path).unwrap().len(), 6 * frame_len);
    let (back, err) = read_until_error(&path);
    assert!(err.is_none() && back.len() == 6, "{err:?}");
    for (a, b) in back.iter().zip(&frames) {
        // Å → nm → Å in f32: within two roundings of the value.
        let tol = 2.0 * f32::EPSILON * 200.0;
        assert!(max_diff(a, b) <= tol, "{}", max_diff(a, b));
        assert_eq!((a.time, a.step), (b.time, b.step));
        let (la, aa) = a.cell.unwrap().lengths_angles();
        let (lb, ab) = b.cell.unwrap().lengths_angles();
        for k in 0..3 {
            assert!((la[k] - lb[k]).abs() < 1e-4 && (aa[k] - ab[k]).abs() < 1e-3);
        }
    }
    let (win, err) = read_windows(&path, 4);
    assert!(err.is_none());
    assert_eq!(win, back);
}

#[test]
fn a_truncated_or_damaged_trr_is_an_error_naming_the_file_and_frame() {
    let dir = temp_dir("trr-bad");
    let n = 30;
    let bytes = trr_bytes(&chain(4, n, 8));
    let frame_len = 84 + 36 + 12 * n;
    let path = dir.join("bad.trr");
    // Cut inside frame 2's header, its time, its box and its positions.
    for at in [2, 40, 80, 84 + 10, 84 + 36 + 7, frame_len - 1] {
        cut(&path, &bytes, 2 * frame_len + at);
        let (read, err) = read_until_error(&path);
        assert_eq!(read.len(), 2, "cut {at}");
        let err = err.unwrap_or_else(|| panic!("cut {at}: read as a shorter file"));
        assert!(
            matches!(err, TrajError::Truncated { frame: 2, .. }),
            "cut {at}: {err:?}"
        );
        let msg = err.to_string();
        assert!(msg.contains("bad.trr") && msg.contains("frame 2"), "{msg}");
        let mut r = rottraj::open(&path).unwrap();
        assert!(matches!(
            r.n_frames(),
            Err(TrajError::Truncated { frame: 2, .. })
        ));
        // The failed count leaves the reader at frame 0, as XTC's.
        let mut f = Frame::default();
        for (k, want) in read.iter().enumerate() {
            assert!(r.read_frame(&mut f).unwrap(), "cut {at}: frame {k}");
            assert_eq!(&f, want, "cut {at}: frame {k}");
        }
    }
    // Cut inside the first frame: an error at open or at frame 0.
    for at in [0, 3, 50, 100] {
        cut(&path, &bytes, at);
        let (read, err) = read_until_error(&path);
        assert!(read.is_empty() && err.is_some(), "cut {at}");
    }
    // Bad magic in frame 0 (the header) and in frame 2.
    let mut bad = bytes.clone();
    bad[3] = 0;
    std::fs::write(&path, &bad).unwrap();
    assert!(matches!(
        rottraj::open(&path),
        Err(TrajError::BadHeader { format: "TRR", .. })
    ));
    let mut bad = bytes.clone();
    bad[2 * frame_len + 3] = 0;
    std::fs::write(&path, &bad).unwrap();
    let (read, err) = read_until_error(&path);
    assert_eq!(read.len(), 2);
    assert!(
        matches!(err, Some(TrajError::Corrupt { frame: 2, .. })),
        "{err:?}"
    );
    // An x block size that fits no precision (frame 1), and a NaN (frame 3).
    let mut bad = bytes.clone();
    let x_size = frame_len + 24 + 7 * 4;
    bad[x_size + 3] ^= 4;
    std::fs::write(&path, &bad).unwrap();
    let (_, err) = read_until_error(&path);
    assert!(
        matches!(err, Some(TrajError::Corrupt { frame: 1, .. })),
        "{err:?}"
    );
    let mut nan = bytes.clone();
    let at = 3 * frame_len + 84 + 36 + 12 * 5 + 4;
    nan[at..at + 4].copy_from_slice(&f32::NAN.to_be_bytes());
    std::fs::write(&path, &nan).unwrap();
    let (read, err) = read_until_error(&path);
    assert_eq!(read.len(), 3);
    assert!(
        matches!(
            err,
            Some(TrajError::NonFinite {
                frame: 3,
                atom: 5,
                ..
            })
        ),
        "{err:?}"
    );
}

/// A FIFO named like a trajectory is refused at once, naming why: opening
/// one waited for a writer (a hang with none), and with one the readers'
/// seeks failed as "the file is shorter than one frame header".
#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_waiting() {
    let dir = temp_dir("fifo");
    for name in ["t.xtc", "t.trr", "t.dcd"] {
        let path = dir.join(name);
        let made = std::process::Command::new("mkfifo")
            .arg(&path)
            .status()
            .unwrap();
        assert!(made.success());
        let (tx, rx) = std::sync::mpsc::channel();
        let p = path.clone();
        std::thread::spawn(move || tx.send(rottraj::open(&p).err()).unwrap());
        let err = rx
            .recv_timeout(std::time::Duration::from_secs(20))
            .expect("opening a FIFO with no writer returned at once");
        let err = err.expect("a FIFO is refused");
        assert!(matches!(err, TrajError::Unsupported { .. }), "{err:?}");
        assert!(err.to_string().contains("not a regular file"), "{err}");
    }
}
