//! rottraj against MDAnalysis: the real XTC and DCD trajectories of the
//! `mdanalysistests` package (directory in `ROT_MDA_DATA`, as `.ci/run`
//! fetches it) read frame for frame as MDAnalysis reads them, files written
//! by MDAnalysis read back, and files written by rottraj read by MDAnalysis.
//! The reference values come from `tests/mda_reference.py`. Without
//! MDAnalysis or the data the tests say so and pass, except under CI, where
//! they fail.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{chain, read_range, read_until_error, temp_dir, write_all, write_in};
use rottraj::{ByteOrder, Frame, FrameRange};

/// Å → nm → Å in f32 moves a coordinate below 100 Å by at most two
/// roundings.
const TRR_TOL: f32 = 2.0 * 100.0 * f32::EPSILON;

/// What MDAnalysis read: positions, times, steps, dimensions per frame.
struct Reference {
    positions: Vec<[f32; 3]>,
    n_atoms: usize,
    times: Vec<f64>,
    steps: Vec<i64>,
    dims: Vec<Option<[f64; 6]>>,
}

fn python() -> String {
    std::env::var("ROT_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Whether MDAnalysis is there (a failure under CI when it is not).
fn have_mdanalysis() -> bool {
    let ok = Command::new(python())
        .args(["-c", "import MDAnalysis"])
        .output()
        .is_ok_and(|o| o.status.success());
    skip_unless(ok, "MDAnalysis is not installed")
}

fn skip_unless(ok: bool, why: &str) -> bool {
    assert!(
        ok || std::env::var_os("CI").is_none(),
        "{why} (required under CI)"
    );
    if !ok {
        eprintln!("skipped: {why}");
    }
    ok
}

/// The `mdanalysistests` data directory, if given.
fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("ROT_MDA_DATA").map(PathBuf::from);
    let ok = dir
        .as_ref()
        .is_some_and(|d| d.join("adk_oplsaa.xtc").is_file());
    skip_unless(
        ok,
        "ROT_MDA_DATA does not name mdanalysistests' data directory",
    )
    .then(|| dir.unwrap())
}

/// Runs `tests/mda_reference.py` with `args`; loads the dump at `out`.
fn mda(args: &[&str], out: &Path) -> Reference {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mda_reference.py");
    let run = Command::new(python())
        .arg(script)
        .args(args)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{}.json", out.display())).unwrap())
            .unwrap();
    let raw = std::fs::read(format!("{}.f32", out.display())).unwrap();
    let floats: Vec<f32> = raw
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let list = |k: &str| meta[k].as_array().unwrap().clone();
    Reference {
        positions: floats.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
        n_atoms: meta["n_atoms"].as_u64().unwrap() as usize,
        times: list("times").iter().map(|t| t.as_f64().unwrap()).collect(),
        steps: list("steps").iter().map(|s| s.as_i64().unwrap()).collect(),
        dims: list("dimensions")
            .iter()
            .map(|d| {
                d.as_array()
                    .map(|a| std::array::from_fn(|i| a[i].as_f64().unwrap()))
            })
            .collect(),
    }
}

/// MDAnalysis' reading of `path`.
fn mda_read(path: &Path, lammps: bool) -> Reference {
    let out = path.with_extension("ref");
    let (p, o) = (path.to_str().unwrap(), out.to_str().unwrap());
    mda(
        &[
            &["read", p, o][..],
            if lammps { &["--lammps"] } else { &[] },
        ]
        .concat(),
        &out,
    )
}

/// Asserts `frames` (file frames `indices`) agree with `reference` to
/// `tol` Å in positions; times, steps (when `steps`) and cells too.
fn assert_matches(
    frames: &[Frame],
    indices: &[usize],
    reference: &Reference,
    tol: f32,
    steps: bool,
) {
    let n = reference.n_atoms;
    for (f, &i) in frames.iter().zip(indices) {
        assert_eq!(f.n_atoms(), n);
        let want = &reference.positions[i * n..(i + 1) * n];
        let diff = f
            .flat()
            .iter()
            .zip(want.iter().flatten())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        assert!(diff <= tol, "frame {i}: positions differ by {diff} Å");
        let t = reference.times[i];
        assert!(
            (f.time - t).abs() <= 1e-6 * t.abs().max(1.0),
            "frame {i}: {} ps vs {t} ps",
            f.time
        );
        if steps {
            assert_eq!(f.step, reference.steps[i], "frame {i} step");
        }
        match (f.cell, reference.dims[i]) {
            (None, None) => {}
            (Some(c), Some(d)) => {
                let (l, a) = c.lengths_angles();
                for k in 0..3 {
                    assert!(
                        (l[k] - d[k]).abs() <= 1e-4 * d[k],
                        "frame {i}: length {k}: {} vs {}",
                        l[k],
                        d[k]
                    );
                    assert!(
                        (a[k] - d[k + 3]).abs() <= 2e-3,
                        "frame {i}: angle {k}: {} vs {}",
                        a[k],
                        d[k + 3]
                    );
                }
            }
            (c, d) => panic!("frame {i}: cell {c:?} vs MDAnalysis {d:?}"),
        }
    }
    assert_eq!(frames.len(), indices.len());
}

/// Reads `name` under the data dir whole and checks it against MDAnalysis.
fn check_real(dir: &Path, name: &str, lammps: bool) {
    let path = dir.join(name);
    let copy =
        temp_dir(&format!("real-{}", name.replace('/', "-"))).join(path.file_name().unwrap());
    std::fs::copy(&path, &copy).unwrap();
    let reference = mda_read(&copy, lammps);
    let (frames, err) = read_until_error(&copy);
    assert!(err.is_none(), "{name}: {err:?}");
    let all: Vec<usize> = (0..reference.times.len()).collect();
    let steps = name.ends_with(".xtc") || name.ends_with(".trr");
    assert_matches(&frames, &all, &reference, 0.0, steps);
    eprintln!(
        "{name}: {} frames × {} atoms as MDAnalysis reads them",
        frames.len(),
        reference.n_atoms
    );
}

#[test]
fn real_xtc_files_read_bit_for_bit_as_mdanalysis_reads_them() {
    let Some(dir) = data_dir().filter(|_| have_mdanalysis()) else {
        return;
    };
    for name in [
        "adk_oplsaa.xtc",
        "cobrotoxin.xtc",
        "xyz_random_walk.xtc",
        "coordinates/test.xtc",
        "xtc_test_only_10_frame_10_atoms.xtc",
        "analysis/YiiP_lipids.xtc",
    ] {
        check_real(&dir, name, false);
    }
}

#[test]
fn real_dcd_files_of_charmm_namd_and_lammps_read_as_mdanalysis_reads_them() {
    let Some(dir) = data_dir().filter(|_| have_mdanalysis()) else {
        return;
    };
    for name in [
        "adk_dims.dcd",
        "SiN_tric_namd.dcd",
        "tip125_tric_C36.dcd",
        "adk_gbis_tmd-fast1_NAMD.dcd",
        "watdyn.dcd",
        "coordinates/test.dcd",
    ] {
        check_real(&dir, name, false);
    }
    check_real(&dir, "lammps/ifabp_apo_100mM.dcd", true);
}

#[test]
fn real_trr_files_read_bit_for_bit_as_mdanalysis_reads_them() {
    let Some(dir) = data_dir().filter(|_| have_mdanalysis()) else {
        return;
    };
    for name in [
        "adk_oplsaa.trr",
        "cobrotoxin.trr",
        "surface.trr",
        "coordinates/test.trr",
        "trr_test_only_10_frame_10_atoms.trr",
    ] {
        check_real(&dir, name, false);
    }
}

/// `src` rewritten by `tests/mda_reference.py trr` with `flags`, at `out`.
fn respell_trr(src: &Path, out: &Path, flags: &[&str]) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mda_reference.py");
    let (s, o) = (src.to_str().unwrap(), out.to_str().unwrap());
    let run = Command::new(python())
        .arg(script)
        .args([&["trr", s, o][..], flags].concat())
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn a_double_precision_trr_reads_as_mdanalysis_reads_it() {
    let Some(dir) = data_dir().filter(|_| have_mdanalysis()) else {
        return;
    };
    // mdanalysistests has no double-precision TRR: adk_oplsaa.trr with
    // every real widened to a double (struct, not rottraj).
    let tmp = temp_dir("real-trr-double");
    let path = tmp.join("adk_double.trr");
    respell_trr(&dir.join("adk_oplsaa.trr"), &path, &["--double"]);
    let reference = mda_read(&path, false);
    let (frames, err) = read_until_error(&path);
    assert!(err.is_none(), "{err:?}");
    let all: Vec<usize> = (0..reference.times.len()).collect();
    assert_eq!(all.len(), 10);
    assert_matches(&frames, &all, &reference, 0.0, true);
    // The same numbers as the single-precision file, read apart.
    let (single, _) = read_until_error(&dir.join("adk_oplsaa.trr"));
    assert_eq!(single, frames);
    let mut r = rottraj::open(&path).unwrap();
    assert_eq!(r.n_frames().unwrap(), 10);
    let mut f = Frame::default();
    assert!(r.seek(7).unwrap() && r.read_frame(&mut f).unwrap());
    assert_eq!(f, frames[7]);
}

#[test]
fn a_trr_frame_without_positions_is_refused_naming_it() {
    let Some(dir) = data_dir().filter(|_| have_mdanalysis()) else {
        return;
    };
    let tmp = temp_dir("real-trr-nox");
    let path = tmp.join("nox.trr");
    respell_trr(&dir.join("cobrotoxin.trr"), &path, &["--drop-x", "1"]);
    // MDAnalysis reads the frame but has no positions for it.
    let (read, err) = read_until_error(&path);
    assert_eq!(read.len(), 1);
    let err = err.unwrap();
    assert!(
        matches!(err, rottraj::TrajError::NoPositions { frame: 1, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("nox.trr"), "{err}");
    // Counting and seeking pass over it: frame 2 is the file's frame 2.
    let mut r = rottraj::open(&path).unwrap();
    assert_eq!(r.n_frames().unwrap(), 3);
    let (whole, _) = read_until_error(&dir.join("cobrotoxin.trr"));
    let mut f = Frame::default();
    assert!(r.seek(2).unwrap() && r.read_frame(&mut f).unwrap());
    assert_eq!(f, whole[2]);
}

#[test]
fn a_selection_of_a_real_xtc_matches_mdanalysis_frames() {
    let Some(dir) = data_dir().filter(|_| have_mdanalysis()) else {
        return;
    };
    let copy = temp_dir("real-sel").join("adk.xtc");
    std::fs::copy(dir.join("adk_oplsaa.xtc"), &copy).unwrap();
    let reference = mda_read(&copy, false);
    let got = read_range(&copy, FrameRange::new(Some(2), Some(9), Some(3)).unwrap()).unwrap();
    let (idx, frames): (Vec<usize>, Vec<Frame>) = got.into_iter().unzip();
    assert_eq!(idx, [2, 5, 8]);
    assert_matches(&frames, &idx, &reference, 0.0, true);
}

#[test]
fn files_written_by_mdanalysis_read_as_mdanalysis_reads_them() {
    if !have_mdanalysis() {
        return;
    }
    let dir = temp_dir("mda-written");
    for ext in ["xtc", "dcd", "trr"] {
        let path = dir.join(format!("mda.{ext}"));
        let truth_out = dir.join(format!("truth-{ext}"));
        let p = path.to_str().unwrap();
        let truth = mda(
            &["write", p, "12", "2000", "11", truth_out.to_str().unwrap()],
            &truth_out,
        );
        let reference = mda_read(&path, false);
        let (frames, err) = read_until_error(&path);
        assert!(err.is_none(), "{ext}: {err:?}");
        let all: Vec<usize> = (0..12).collect();
        let steps = ext != "dcd";
        assert_matches(&frames, &all, &reference, 0.0, steps);
        // And against what MDAnalysis was given: 0.001 nm rounding for XTC,
        // Å → nm → Å in f32 for TRR.
        let tol = match ext {
            "xtc" => 0.005 + 1e-4,
            "trr" => TRR_TOL,
            _ => 0.0,
        };
        assert_matches(&frames, &all, &truth, tol, steps);
    }
}

#[test]
fn files_written_by_rottraj_read_in_mdanalysis_as_written() {
    if !have_mdanalysis() {
        return;
    }
    let dir = temp_dir("rot-written");
    let frames = chain(9, 3000, 12);
    let all: Vec<usize> = (0..9).collect();
    let mut le_times = Vec::new();
    for (name, order) in [
        ("rot.xtc", ByteOrder::Little),
        ("rot.dcd", ByteOrder::Little),
        ("big.dcd", ByteOrder::Big),
        ("rot.trr", ByteOrder::Little),
    ] {
        let path = dir.join(name);
        write_in(&path, &frames, order);
        let mut reference = mda_read(&path, false);
        if order == ByteOrder::Big {
            // MDAnalysis 2.11 reads a big-endian CHARMM time step swapped
            // twice (-5e21 for 0.0409 AKMA; positions and cells right), so
            // the times are checked on the little-endian twin, written first.
            reference.times = le_times.clone();
        }
        le_times.clone_from(&reference.times);
        let xtc = name.ends_with(".xtc");
        let steps = !name.ends_with(".dcd");
        // MDAnalysis has the truth to XTC's precision; DCD exactly; TRR to
        // the f32 rounding of Å → nm → Å.
        let truth = Reference {
            positions: frames.iter().flat_map(|f| f.positions.clone()).collect(),
            n_atoms: 3000,
            times: reference.times.clone(),
            steps: frames.iter().map(|f| f.step).collect(),
            dims: reference.dims.clone(),
        };
        let (back, _) = read_until_error(&path);
        assert_matches(&back, &all, &reference, 0.0, steps);
        let tol = if xtc {
            0.005 + 1e-4
        } else if steps {
            TRR_TOL
        } else {
            0.0
        };
        assert_matches(&back, &all, &truth, tol, steps);
        for (f, t) in frames.iter().zip(&reference.times) {
            assert!(
                (f.time - t).abs() <= 1e-5 * t.max(1.0),
                "{name}: {} vs {t}",
                f.time
            );
        }
    }
}

#[test]
fn rottraj_compresses_xtc_as_tightly_as_mdanalysis() {
    if !have_mdanalysis() {
        return;
    }
    let dir = temp_dir("xtc-size");
    let theirs = dir.join("mda.xtc");
    let truth_out = dir.join("truth");
    mda(
        &[
            "write",
            theirs.to_str().unwrap(),
            "10",
            "5000",
            "13",
            truth_out.to_str().unwrap(),
        ],
        &truth_out,
    );
    let (frames, _) = read_until_error(&theirs);
    let ours = dir.join("rot.xtc");
    write_all(&ours, &frames);
    let (a, b) = (
        std::fs::metadata(&theirs).unwrap().len(),
        std::fs::metadata(&ours).unwrap().len(),
    );
    eprintln!(
        "XTC bytes: MDAnalysis {a}, rottraj {b} ({:.4}×)",
        b as f64 / a as f64
    );
    assert!((b as f64 / a as f64 - 1.0).abs() < 0.01, "{a} vs {b}");
    // Re-encoding decoded frames gives back the same integers.
    let (again, _) = read_until_error(&ours);
    assert_eq!(again, frames);
}
