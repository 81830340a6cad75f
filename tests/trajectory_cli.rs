//! `rot superpose --ensemble TRAJ --top TOP` and `rot rmsd-matrix TRAJ
//! --top TOP` end to end: small XTC, DCD and TRR trajectories written with
//! known rotations (recovered from the output), RMSDs against testkit's
//! SVD fit, frame selection as Python's range, the JSON shapes, the `.npy`
//! matrix read back, the bad inputs that are status 2 with no output file,
//! and — on the real adenylate-kinase files of `mdanalysistests`
//! (`ROT_MDA_DATA`, as `.ci/run` fetches them) — MDAnalysis' RMSD and
//! `AlignTraj` (required under CI).

mod common;

use common::{rot, tmpdir, SplitMix64};
use rottraj::{Cell, Frame};
use std::path::{Path, PathBuf};
use testkit::nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use testkit::{kabsch, ref_rmsd};

/// Atoms of the test system: `RESIDUES` residues of CA and CB.
const RESIDUES: usize = 20;
const ATOMS: usize = 2 * RESIDUES;
const FRAMES: usize = 8;

/// A trajectory written with known rotations: frame k is the base turned
/// by `rotations[k]` about its centre and shifted, with noise on the CB
/// atoms of frames k > 0 (the CA atoms stay rigid, so the fit on them
/// recovers the rotation).
struct System {
    dir: PathBuf,
    gro: PathBuf,
    rotations: Vec<Matrix3<f64>>,
}

fn system(name: &str) -> System {
    let dir = tmpdir(name);
    let mut rng = SplitMix64(7);
    let c = [35.0, 30.0, 25.0];
    let base: Vec<[f64; 3]> = (0..ATOMS)
        .map(|_| {
            let p = rng.point(12.0);
            [p[0] + c[0], p[1] + c[1], p[2] + c[2]]
        })
        .collect();
    let gro = dir.join("top.gro");
    std::fs::write(&gro, gro_text(&base, ATOMS)).unwrap();
    let mut rotations = vec![Matrix3::identity()];
    for _ in 1..FRAMES {
        let axis = Unit::new_normalize(Vector3::from(rng.point(1.0)));
        rotations.push(Rotation3::from_axis_angle(&axis, rng.range(3.0)).into_inner());
    }
    let sys = System {
        dir,
        gro,
        rotations,
    };
    for ext in ["xtc", "dcd", "trr"] {
        sys.write(
            &sys.dir.join(format!("md.{ext}")),
            &base,
            &mut SplitMix64(11),
        );
    }
    sys
}

/// A GRO file of the first `n` base atoms (nm, `%8.3f`).
fn gro_text(base: &[[f64; 3]], n: usize) -> String {
    let mut s = format!("test system\n{n}\n");
    for (i, p) in base.iter().take(n).enumerate() {
        let name = if i % 2 == 0 { "CA" } else { "CB" };
        s += &format!(
            "{:>5}{:<5}{:>5}{:>5}{:8.3}{:8.3}{:8.3}\n",
            i / 2 + 1,
            "ALA",
            name,
            i + 1,
            p[0] / 10.0,
            p[1] / 10.0,
            p[2] / 10.0
        );
    }
    s + "   5.00000   5.00000   5.00000\n"
}

impl System {
    /// Writes the frames through rottraj (time 2.5 k ps, step 100 k, a
    /// 50 Å box).
    fn write(&self, path: &Path, base: &[[f64; 3]], rng: &mut SplitMix64) {
        let c = centroid(base);
        let mut w = rottraj::create(path).unwrap();
        for (k, r) in self.rotations.iter().enumerate() {
            let shift = Vector3::new(k as f64, -2.0 * k as f64, 0.5);
            let positions = base
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let x = r * (Vector3::from(*p) - c) + c + shift;
                    let noise = if k > 0 && i % 2 == 1 {
                        rng.point(0.4)
                    } else {
                        [0.0; 3]
                    };
                    [0, 1, 2].map(|j| (x[j] + noise[j]) as f32)
                })
                .collect();
            let mut f = Frame::new(positions);
            f.time = 2.5 * k as f64;
            f.step = 100 * k as i64;
            f.cell = Some(Cell::from_lengths_angles([50.0; 3], [90.0; 3]));
            w.write_frame(&f).unwrap();
        }
        w.finish().unwrap();
    }

    fn top(&self) -> String {
        self.gro.display().to_string()
    }

    fn path(&self, name: &str) -> String {
        self.dir.join(name).display().to_string()
    }
}

fn centroid(p: &[[f64; 3]]) -> Vector3<f64> {
    p.iter().map(|x| Vector3::from(*x)).sum::<Vector3<f64>>() / p.len() as f64
}

/// Every frame of `path` as f64 points.
fn frames(path: &str) -> Vec<Frame> {
    let mut r = rottraj::open(path).unwrap();
    let mut out = Vec::new();
    let mut f = Frame::default();
    while r.read_frame(&mut f).unwrap() {
        out.push(f.clone());
    }
    out
}

fn f64s(f: &Frame, every: usize) -> Vec<[f64; 3]> {
    f.positions
        .iter()
        .step_by(every)
        .map(|p| p.map(f64::from))
        .collect()
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// The words of a command line (the test's paths hold no spaces).
fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// Runs `rot` with the words of `line`, expects status 0 and returns its
/// JSON report.
fn ok_json(line: &str) -> serde_json::Value {
    let (code, stdout, err) = rot(&words(line), "");
    assert_eq!(code, 0, "{line}: {err}");
    json(&stdout)
}

/// The files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn known_rotations_are_recovered_and_every_atom_moves() {
    let sys = system("traj-known");
    for (ext, tol) in [("xtc", 0.02), ("dcd", 1e-3), ("trr", 1e-3)] {
        let (input, out) = (
            sys.path(&format!("md.{ext}")),
            sys.path(&format!("fit.{ext}")),
        );
        let top = sys.top();
        let report = ok_json(&format!(
            "superpose --ensemble {input} --top {top} -o {out} --json"
        ));
        assert_eq!(report["reference"], 0);
        assert_eq!(report["atoms"], RESIDUES);
        // Without -o each frame is decoded only up to its last CA: the
        // same report.
        let fit_only = ok_json(&format!("superpose --ensemble {input} --top {top} --json"));
        assert_eq!(fit_only, report, "{ext}");
        let (given, aligned) = (frames(&input), frames(&out));
        assert_eq!(aligned.len(), FRAMES);
        for (k, (g, a)) in given.iter().zip(&aligned).enumerate() {
            // The CA fit recovers the rotation the frame was written with.
            let (r, t, rmsd) = kabsch(&f64s(g, 2), &f64s(&given[0], 2), None);
            let diff = Rotation3::from_matrix(&(r * sys.rotations[k])).angle();
            assert!(diff < 2e-3, "{ext} frame {k}: rotation off by {diff} rad");
            let row = &report["frames"][k];
            assert_eq!(row["frame"], k);
            assert!((row["time"].as_f64().unwrap() - 2.5 * k as f64).abs() < 1e-4);
            assert!((row["rmsd"].as_f64().unwrap() - rmsd).abs() < 1e-4, "{row}");
            // Every atom (the noisy CB too) moved by that fit; box, time
            // and step kept.
            for (p, q) in g.positions.iter().zip(&a.positions) {
                let want = r * Vector3::from(p.map(f64::from)) + t;
                let d = (want - Vector3::from(q.map(f64::from))).amax();
                assert!(d < tol, "{ext} frame {k}: {d} Å from the SVD fit");
            }
            assert_eq!((a.time, a.step, a.cell), (g.time, g.step, g.cell));
        }
    }
}

#[test]
fn rmsd_all_atoms_matches_the_svd_reference_and_frames_select_as_range() {
    let sys = system("traj-range");
    let (input, out) = (sys.path("md.dcd"), sys.path("some.xtc"));
    let top = sys.top();
    let report = ok_json(&format!(
        "superpose --ensemble {input} --top {top} --select all --start 1 --stop 7 --step 2 \
         --reference 3 -o {out} --json"
    ));
    assert_eq!(report["reference"], 3);
    assert_eq!(report["atoms"], ATOMS);
    let given = frames(&input);
    let picked: Vec<usize> = (1..7).step_by(2).collect();
    let rows = report["frames"].as_array().unwrap();
    assert_eq!(rows.len(), picked.len());
    for (row, &k) in rows.iter().zip(&picked) {
        assert_eq!(row["frame"], k);
        let (x, y) = (f64s(&given[k], 1), f64s(&given[3], 1));
        let (r, t, _) = kabsch(&x, &y, None);
        let want = ref_rmsd(&r, &t, &x, &y, None);
        assert!(
            (row["rmsd"].as_f64().unwrap() - want).abs() < 1e-4,
            "{row} vs {want}"
        );
    }
    assert!(
        rows[1]["rmsd"].as_f64().unwrap() < 1e-4,
        "frame 3 onto itself"
    );
    let times: Vec<f64> = frames(&out).iter().map(|f| f.time).collect();
    assert_eq!(times.len(), 3);
    for (t, want) in times.iter().zip([2.5, 7.5, 12.5]) {
        assert!((t - want).abs() < 1e-5, "{times:?}"); // DCD: AKMA steps
    }
    // --start past the end selects no frames: status 2 naming the file's
    // frame count (an empty table would pass for a result).
    for (start, rows) in [(7, 1), (8, 0), (50, 0)] {
        let line = format!("superpose --ensemble {input} --top {top} --start {start} --json");
        let (code, stdout, err) = rot(&words(&line), "");
        if rows == 0 {
            assert_eq!(code, 2, "{line}: {err}");
            assert!(stdout.is_empty(), "{line}: {stdout}");
            assert!(
                err.contains("no frames selected") && err.contains("8 frames"),
                "{err}"
            );
        } else {
            assert_eq!(code, 0, "{line}: {err}");
            assert_eq!(json(&stdout)["frames"].as_array().unwrap().len(), rows);
        }
    }
    // A negative frame number or a step below 1 is refused in rottraj's
    // words (not clap's "unexpected argument '-1'" or "invalid digit").
    for (opt, want) in [
        ("--start -1", "start = -1 must be 0 or more"),
        ("--start=-3", "start = -3 must be 0 or more"),
        ("--stop -2", "stop = -2 must be 0 or more"),
        ("--step 0", "step = 0 must be 1 or more"),
    ] {
        let line = format!("superpose --ensemble {input} --top {top} {opt}");
        let (code, stdout, err) = rot(&words(&line), "");
        assert_eq!(code, 2, "{line}: {err}");
        assert!(stdout.is_empty(), "{line}: {stdout}");
        let clap = err.contains("unexpected argument") || err.contains("invalid digit");
        assert!(err.contains(want) && !clap, "{line}: {err}");
    }
    // A frame past the end is refused.
    let (code, _, err) = rot(
        &words(&format!(
            "superpose --ensemble {input} --top {top} --reference 8"
        )),
        "",
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("no frame 8") && err.contains("8 frames"),
        "{err}"
    );
}

#[test]
fn a_reference_file_pairs_by_residue_and_name() {
    let sys = system("traj-reffile");
    let input = sys.path("md.xtc");
    let top = sys.top();
    // Frame 2's CA atoms as a PDB file (no chain, as the GRO topology).
    let f2 = &frames(&input)[2];
    let mut pdb = String::new();
    for (i, p) in f2.positions.iter().enumerate().step_by(2) {
        pdb += &format!(
            "ATOM  {:>5}  CA  ALA  {:>4}    {:8.3}{:8.3}{:8.3}  1.00  0.00           C\n",
            i + 1,
            i / 2 + 1,
            p[0],
            p[1],
            p[2]
        );
    }
    let reference = sys.path("ref.pdb");
    std::fs::write(&reference, pdb + "END\n").unwrap();
    let report = ok_json(&format!(
        "superpose --ensemble {input} --top {top} --reference-file {reference} --json"
    ));
    assert_eq!(report["reference"], reference.as_str());
    assert_eq!(report["atoms"], RESIDUES);
    let given = frames(&input);
    for (k, row) in report["frames"].as_array().unwrap().iter().enumerate() {
        let (x, y) = (f64s(&given[k], 2), f64s(f2, 2));
        let (_, _, want) = kabsch(&x, &y, None);
        // The PDB file rounds to 0.001 Å.
        assert!(
            (row["rmsd"].as_f64().unwrap() - want).abs() < 2e-3,
            "{row} vs {want}"
        );
    }
}

/// Reads a float32 C-order 2-D `.npy` file: (shape, values).
fn read_npy(path: &str) -> ((usize, usize), Vec<f32>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "the data is 64-byte aligned");
    let header = std::str::from_utf8(&b[10..10 + len]).unwrap();
    assert!(header.contains("'descr': '<f4'") && header.contains("'fortran_order': False"));
    let shape = header.split("'shape': (").nth(1).unwrap();
    let dims: Vec<usize> = shape
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let values = b[10 + len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    ((dims[0], dims[1]), values)
}

#[test]
fn rmsd_matrix_of_a_trajectory_json_and_npy() {
    let sys = system("traj-matrix");
    let (input, npy) = (sys.path("md.xtc"), sys.path("m.npy"));
    let top = sys.top();
    let report = ok_json(&format!(
        "rmsd-matrix {input} --top {top} --select all --step 3 --json --npy {npy}"
    ));
    assert_eq!(report["frames"], serde_json::json!([0, 3, 6]));
    assert_eq!(report["atoms"], ATOMS);
    let given = frames(&input);
    let ((rows, cols), values) = read_npy(&npy);
    assert_eq!((rows, cols), (3, 3));
    for (i, a) in [0, 3, 6].into_iter().enumerate() {
        for (j, b) in [0, 3, 6].into_iter().enumerate() {
            let (x, y) = (f64s(&given[a], 1), f64s(&given[b], 1));
            let want = kabsch(&x, &y, None).2;
            let got = report["rmsd"][i][j].as_f64().unwrap();
            assert!((got - want).abs() < 1e-4, "({a}, {b}): {got} vs {want}");
            assert!((f64::from(values[3 * i + j]) - want).abs() < 1e-4);
        }
    }
    // numpy maps it, where numpy is installed.
    let check = "import numpy, sys; m = numpy.load(sys.argv[1], mmap_mode='r'); \
                 assert m.shape == (3, 3) and m.dtype == numpy.float32 and m[1, 1] == 0";
    if let Ok(o) = std::process::Command::new("python3")
        .args(["-c", check, &npy])
        .output()
    {
        let numpy = o.status.success() || !String::from_utf8_lossy(&o.stderr).contains("numpy");
        assert!(numpy, "{}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn npy_works_for_multi_model_files_too() {
    let dir = tmpdir("traj-npy-models");
    let mut pdb = String::new();
    for m in 1..=3 {
        pdb += &format!("MODEL     {m:>4}\n");
        for i in 0..4 {
            let [x, y, z] = [
                i as f64 * 1.5,
                (i * i) as f64 * 0.7 + m as f64 * 0.1,
                0.3 * m as f64,
            ];
            pdb += &format!(
                "ATOM  {:>5}  CA  ALA A{:>4}    {x:8.3}{y:8.3}{z:8.3}  1.00  0.00           C\n",
                i + 1,
                i + 1
            );
        }
        pdb += "ENDMDL\n";
    }
    let (p, npy) = (dir.join("m.pdb"), dir.join("m.npy"));
    std::fs::write(&p, pdb).unwrap();
    let (p, npy) = (p.display().to_string(), npy.display().to_string());
    let (code, stdout, err) = rot(&words(&format!("rmsd-matrix {p} --json --npy {npy}")), "");
    assert_eq!(code, 0, "{err}");
    let report = json(&stdout);
    assert_eq!(report["models"], serde_json::json!([1, 2, 3]));
    let (shape, values) = read_npy(&npy);
    assert_eq!(shape, (3, 3));
    for i in 0..3 {
        for j in 0..3 {
            let want = report["rmsd"][i][j].as_f64().unwrap();
            assert!((f64::from(values[3 * i + j]) - want).abs() < 1e-5);
        }
    }
}

/// Runs `args` (the outputs in `sys.dir`) and expects status 2 naming
/// `needles`, with no new file left in the directory.
fn refused(sys: &System, line: &str, needles: &[&str]) {
    let before = listing(&sys.dir);
    let (code, _, err) = rot(&words(line), "");
    assert_eq!(code, 2, "{line}: {err}");
    for n in needles {
        assert!(err.contains(n), "{line}: {n:?} not in {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(listing(&sys.dir), before, "{line} left a file");
}

#[test]
fn bad_trajectories_are_status_2_naming_file_and_frame_with_no_output() {
    let sys = system("traj-bad");
    let top = sys.top();
    // Truncated: the last frame cut short.
    let bytes = std::fs::read(sys.path("md.xtc")).unwrap();
    let cut = sys.path("cut.xtc");
    std::fs::write(&cut, &bytes[..bytes.len() - 40]).unwrap();
    let out = sys.path("out.xtc");
    let last = format!("frame {}", FRAMES - 1);
    let needles = ["cut.xtc", last.as_str()];
    refused(
        &sys,
        &format!("superpose --ensemble {cut} --top {top} -o {out}"),
        &needles,
    );
    // Nor a multi-model mmCIF of the frames before the damage.
    let cif = sys.path("out.cif");
    refused(
        &sys,
        &format!("superpose --ensemble {cut} --top {top} -o {cif}"),
        &needles,
    );
    let npy = sys.path("m.npy");
    refused(
        &sys,
        &format!("rmsd-matrix {cut} --top {top} --npy {npy}"),
        &needles,
    );
    // A NaN in frame 4 of a DCD file (atom 5's x, found by its value).
    let mut dcd = std::fs::read(sys.path("md.dcd")).unwrap();
    let x = frames(&sys.path("md.dcd"))[4].positions[5][0].to_le_bytes();
    let at = dcd.windows(4).position(|w| w == x).unwrap();
    dcd[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let nan = sys.path("nan.dcd");
    std::fs::write(&nan, dcd).unwrap();
    let out = sys.path("out.dcd");
    refused(
        &sys,
        &format!("superpose --ensemble {nan} --top {top} -o {out}"),
        &["nan.dcd", "frame 4"],
    );
    // A topology of another atom count: both counts named.
    let short = sys.path("short.gro");
    let text = std::fs::read_to_string(&sys.gro).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.remove(ATOMS + 1);
    let n = (ATOMS - 1).to_string();
    lines[1] = &n;
    std::fs::write(&short, lines.join("\n") + "\n").unwrap();
    let input = sys.path("md.xtc");
    let (a, b) = (ATOMS.to_string(), (ATOMS - 1).to_string());
    refused(
        &sys,
        &format!("superpose --ensemble {input} --top {short} -o {out}"),
        &["md.xtc", &a, &b],
    );
    // Unknown extensions, of the input and of the output.
    let nc = sys.path("md.nc");
    std::fs::copy(&input, &nc).unwrap();
    refused(
        &sys,
        &format!("superpose --ensemble {nc} --top {top}"),
        &["md.nc"],
    );
    // Standard output: said so (the writers need a file), not "unknown format".
    refused(
        &sys,
        &format!("superpose --ensemble {input} --top {top} -o -"),
        &["standard output", ".xtc"],
    );
    let bad_out = sys.path("out.trj");
    refused(
        &sys,
        &format!("superpose --ensemble {input} --top {top} -o {bad_out}"),
        &["out.trj"],
    );
}

#[test]
fn a_frame_selection_that_picks_no_frame_is_status_2_with_no_output() {
    // Python's range(50, 8) is empty: an aligned file of no frames with
    // status 0 would be a wrong file; both commands refuse it alike.
    let sys = system("traj-empty-range");
    let (top, input) = (sys.top(), sys.path("md.xtc"));
    let count = format!("{FRAMES} frames");
    for (range, out) in [("--start 50", "out.xtc"), ("--start 5 --stop 2", "out.dcd")] {
        let out = sys.path(out);
        let line = format!("superpose --ensemble {input} --top {top} {range} -o {out}");
        refused(&sys, &line, &["md.xtc", "no frames selected", &count]);
        let line = format!("superpose --ensemble {input} --top {top} {range} --json");
        refused(&sys, &line, &["md.xtc", "no frames selected", &count]);
        let npy = sys.path("m.npy");
        let line = format!("rmsd-matrix {input} --top {top} {range} --npy {npy}");
        refused(&sys, &line, &["md.xtc", "no frames selected", &count]);
    }
}

#[test]
fn an_output_that_is_not_a_file_is_refused_before_the_device_line() {
    // A FIFO named as -o: before, the success-sounding "8 frames of md.xtc
    // fitted on cpu" came first and the refusal only after reading.
    let sys = system("traj-fifo-out");
    let fifo = sys.path("pipe.xtc");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let (top, input) = (sys.top(), sys.path("md.xtc"));
    let line = format!("superpose --ensemble {input} --top {top} -o {fifo}");
    let (code, _, err) = rot(&words(&line), "");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("trajectories are written to files"), "{err}");
    assert!(!err.contains("fitted on"), "{err}");
}

// ---- MDAnalysis on the real adenylate-kinase files ----------------------

/// The mdanalysistests data directory with the adk topology, or `None`
/// (a failure under CI).
fn adk() -> Option<PathBuf> {
    let dir = std::env::var_os("ROT_MDA_DATA").map(PathBuf::from);
    let files = [
        "adk_oplsaa.gro",
        "adk_oplsaa.xtc",
        "adk_oplsaa.pdb",
        "adk_open.pdb",
        "adk.psf",
    ];
    let ok = dir
        .as_ref()
        .is_some_and(|d| files.iter().all(|f| d.join(f).is_file()));
    let mda = std::process::Command::new("python3")
        .args(["-c", "import MDAnalysis"])
        .output()
        .is_ok_and(|o| o.status.success());
    let why =
        "MDAnalysis and ROT_MDA_DATA (with the adk topologies, as .ci/run unpacks) are needed";
    assert!(
        (ok && mda) || std::env::var_os("CI").is_none(),
        "{why} (required under CI)"
    );
    if !(ok && mda) {
        eprintln!("skipped: {why}");
    }
    (ok && mda).then(|| dir.unwrap())
}

const MDA_CHECK: &str = r#"
import sys, json, numpy as np, MDAnalysis as mda
from MDAnalysis.analysis import align, rms
gro, xtc, fitted, report = sys.argv[1:5]
ours = json.loads(open(report).read())
u = mda.Universe(gro, xtc)
ref = mda.Universe(gro, xtc)
r = rms.RMSD(u, ref, select="name CA", ref_frame=0).run()
theirs = r.results.rmsd[:, 2]
got = np.array([f["rmsd"] for f in ours["frames"]])
assert len(got) == len(theirs), (len(got), len(theirs))
assert np.abs(got - theirs).max() < 1e-3, (got, theirs)
align.AlignTraj(u, ref, select="name CA", in_memory=True).run()
v = mda.Universe(gro, fitted)
assert len(v.trajectory) == len(u.trajectory)
worst = 0.0
for a, b in zip(u.trajectory, v.trajectory):
    worst = max(worst, float(np.abs(u.atoms.positions - v.atoms.positions).max()))
    if a.dimensions is None or b.dimensions is None:
        assert a.dimensions is None and b.dimensions is None
    else:
        assert np.allclose(a.dimensions, b.dimensions, atol=1e-3)
assert worst < 0.02, worst
print("max |rot - AlignTraj| =", worst)
"#;

/// rot's fit of `traj` (topology `top`) against MDAnalysis' RMSD and
/// `AlignTraj` (topology `mda_top`) of the same file; rot's JSON report.
fn against_mdanalysis(dir: &Path, top: &str, mda_top: &str, traj: &str, ext: &str) -> String {
    let fitted = dir.join(format!("fit.{ext}")).display().to_string();
    let report = ok_json(&format!(
        "superpose --ensemble {traj} --top {top} -o {fitted} --json"
    ));
    let path = dir.join(format!("report-{ext}.json"));
    std::fs::write(&path, report.to_string()).unwrap();
    let o = std::process::Command::new("python3")
        .args(["-c", MDA_CHECK, mda_top, traj, &fitted])
        .arg(&path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    report.to_string()
}

#[test]
fn matches_mdanalysis_rmsd_and_aligntraj_on_adk() {
    let Some(data) = adk() else { return };
    let dir = tmpdir("traj-mda");
    let file = |name: &str| data.join(name).display().to_string();
    let (gro, xtc) = (file("adk_oplsaa.gro"), file("adk_oplsaa.xtc"));
    let report = against_mdanalysis(&dir, &gro, &gro, &xtc, "xtc");
    // CHARMM DCD with a PDB topology (MDAnalysis reads it with the PSF).
    let (pdb, psf, dcd) = (file("adk_open.pdb"), file("adk.psf"), file("adk_dims.dcd"));
    against_mdanalysis(&dir, &pdb, &psf, &dcd, "dcd");
    // The PDB topology of the XTC's system gives the same fits as its GRO.
    let pdb = file("adk_oplsaa.pdb");
    let other = ok_json(&format!("superpose --ensemble {xtc} --top {pdb} --json"));
    assert_eq!(json(&report)["frames"], other["frames"]);
    // Scrambled bytes inside frame 2's compressed coordinates: status 2
    // naming the frame, no output, no panic message.
    let mut bytes = std::fs::read(&xtc).unwrap();
    let mut rng = SplitMix64(3);
    for b in &mut bytes[400_000..400_600] {
        *b = (rng.next_u64() & 0xff) as u8;
    }
    let bad = dir.join("bad.xtc").display().to_string();
    std::fs::write(&bad, bytes).unwrap();
    let out = dir.join("out.xtc");
    let o = out.display().to_string();
    let line = format!("superpose --ensemble {bad} --top {gro} -o {o}");
    let (code, _, err) = rot(&words(&line), "");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.xtc: frame 2") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn the_adk_trr_fits_as_its_xtc_and_aligns_as_mdanalysis_does() {
    let Some(data) = adk() else { return };
    let dir = tmpdir("traj-trr");
    let file = |name: &str| data.join(name).display().to_string();
    let (gro, xtc, trr) = (
        file("adk_oplsaa.gro"),
        file("adk_oplsaa.xtc"),
        file("adk_oplsaa.trr"),
    );
    // The TRR read, fitted, written as TRR and read back by MDAnalysis.
    let report = json(&against_mdanalysis(&dir, &gro, &gro, &trr, "trr"));
    let from_xtc = ok_json(&format!("superpose --ensemble {xtc} --top {gro} --json"));
    // The XTC holds the same frames rounded to 0.001 nm: each atom within
    // √3·0.005 Å, so each RMSD (frame and reference) within twice that.
    let bound = 2.0 * 3f64.sqrt() * 0.00502;
    let (a, b) = (
        report["frames"].as_array().unwrap(),
        from_xtc["frames"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 10);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["frame"], y["frame"]);
        let (tx, ty) = (x["time"].as_f64().unwrap(), y["time"].as_f64().unwrap());
        assert!((tx - ty).abs() < 1e-4, "{tx} vs {ty}");
        let (rx, ry) = (x["rmsd"].as_f64().unwrap(), y["rmsd"].as_f64().unwrap());
        assert!(
            (rx - ry).abs() <= bound,
            "frame {}: {rx} vs {ry}",
            x["frame"]
        );
    }
    assert_eq!(report["atoms"], from_xtc["atoms"]);
    // The matrix reads the TRR too, 0 on its diagonal.
    let m = ok_json(&format!("rmsd-matrix {trr} --top {gro} --json"));
    let rows = m["rmsd"].as_array().unwrap();
    assert_eq!(rows.len(), 10);
    assert!((0..10).all(|i| rows[i][i].as_f64().unwrap().abs() < 1e-4));
    // Cut inside frame 4: status 2 naming the file and frame, no output.
    let bytes = std::fs::read(&trr).unwrap();
    let cut = dir.join("cut.trr");
    let frame_len = bytes.len() / 10;
    std::fs::write(&cut, &bytes[..4 * frame_len + 1000]).unwrap();
    let out = dir.join("out.trr");
    let line = format!(
        "superpose --ensemble {} --top {gro} -o {}",
        cut.display(),
        out.display()
    );
    let (code, _, err) = rot(&words(&line), "");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cut.trr: frame 4"), "{err}");
    assert!(!out.exists());
}

#[test]
fn gro_files_are_read_in_angstrom_and_written_back_in_nm() {
    let sys = system("traj-gro");
    let out = sys.path("turned.gro");
    let top = sys.top();
    let line = format!("transform {top} -o {out} --rotation axis-angle:0,0,1,90 --degrees");
    let (code, _, err) = rot(&words(&line), "");
    assert_eq!(code, 0, "{err}");
    let nm = |text: &str| -> Vec<[f64; 3]> {
        let v = text.lines().skip(2).take(ATOMS);
        v.map(|l| [0, 1, 2].map(|k| l[20 + 8 * k..28 + 8 * k].trim().parse().unwrap()))
            .collect()
    };
    let before = nm(&std::fs::read_to_string(&sys.gro).unwrap());
    let after = nm(&std::fs::read_to_string(&out).unwrap());
    for (p, q) in before.iter().zip(&after) {
        // 90° about z: (x, y, z) → (−y, x, z), within the 0.001 nm field.
        assert!((q[0] + p[1]).abs() < 1.5e-3 && (q[1] - p[0]).abs() < 1.5e-3 && q[2] == p[2]);
    }
    // The identity keeps every byte; a short atom line is status 2 naming it.
    let same = sys.path("same.gro");
    let line = format!("transform {top} -o {same} --rotation axis-angle:0,0,1,0");
    assert_eq!(rot(&words(&line), "").0, 0);
    assert_eq!(
        std::fs::read(&same).unwrap(),
        std::fs::read(&sys.gro).unwrap()
    );
    let text = std::fs::read_to_string(&sys.gro).unwrap();
    let bad = sys.path("bad.gro");
    std::fs::write(&bad, text.replacen("ALA", "ALA\n", 1)).unwrap();
    let (code, _, err) = rot(
        &words(&format!(
            "superpose --ensemble {} --top {bad}",
            sys.path("md.xtc")
        )),
        "",
    );
    assert_eq!(code, 2);
    assert!(err.contains("bad.gro: line 3"), "{err}");
}

#[test]
fn device_gpu_gives_the_cpu_numbers() {
    let sys = system("traj-gpu");
    let (input, top) = (sys.path("md.xtc"), sys.top());
    for (sub, extra) in [("superpose --ensemble", "-o"), ("rmsd-matrix", "--npy")] {
        let mut runs = Vec::new();
        for dev in ["cpu", "gpu"] {
            let out = sys.path(&format!(
                "{dev}.{}",
                if extra == "-o" { "dcd" } else { "npy" }
            ));
            let line = format!(
                "{sub} {input} --top {top} --select all --json {extra} {out} --device {dev}"
            );
            let (code, stdout, err) = common::rot_vulkan(&words(&line));
            if code != 0 {
                // No usable GPU: said so, and only outside CI.
                assert!(dev == "gpu" && err.contains("--device gpu"), "{err}");
                assert!(std::env::var_os("CI").is_none(), "{err}");
                return;
            }
            runs.push((json(&stdout), out));
        }
        let ((cpu, cpu_out), (gpu, gpu_out)) = (&runs[0], &runs[1]);
        let numbers = |v: &serde_json::Value| -> Vec<f64> {
            let rows = if v["rmsd"].is_array() {
                v["rmsd"].clone()
            } else {
                v["frames"].clone()
            };
            let flat = rows.as_array().unwrap().iter();
            flat.flat_map(|r| match r.get("rmsd") {
                Some(x) => vec![x.as_f64().unwrap()],
                None => r
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect(),
            })
            .collect()
        };
        // The device sums in f32 (the batch bound of tests/superpose.rs).
        for (a, b) in numbers(cpu).iter().zip(numbers(gpu)) {
            assert!((a - b).abs() < 1e-2, "{sub}: cpu {a}, gpu {b}");
        }
        if extra == "-o" {
            for (f, g) in frames(cpu_out).iter().zip(frames(gpu_out)) {
                for (p, q) in f.positions.iter().zip(&g.positions) {
                    let d = (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0, f32::max);
                    assert!(d < 1e-2, "{d} Å between the devices' frames");
                }
            }
        }
    }
}

#[test]
fn multi_model_pdb_and_mmcif_output() {
    let sys = system("traj-pdb-out");
    // The GRO topology as PDB (no chain), with a header record.
    let gro = std::fs::read_to_string(&sys.gro).unwrap();
    let mut pdb = String::from("REMARK   1 TEST SYSTEM\n");
    for (i, l) in gro.lines().skip(2).take(ATOMS).enumerate() {
        let nm = |k: usize| l[20 + 8 * k..28 + 8 * k].trim().parse::<f64>().unwrap() * 10.0;
        let name = if i % 2 == 0 { "CA" } else { "CB" };
        pdb += &format!(
            "ATOM  {:>5}  {name:<3} ALA  {:>4}    {:8.3}{:8.3}{:8.3}  1.00  0.00           C\n",
            i + 1,
            i / 2 + 1,
            nm(0),
            nm(1),
            nm(2)
        );
    }
    let top = sys.path("top.pdb");
    std::fs::write(&top, pdb + "END\n").unwrap();
    let (input, dcd, out) = (sys.path("md.dcd"), sys.path("fit.dcd"), sys.path("fit.pdb"));
    for o in [&dcd, &out] {
        ok_json(&format!(
            "superpose --ensemble {input} --top {top} -o {o} --json"
        ));
    }
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("REMARK   1 TEST SYSTEM\nMODEL        1\n"),
        "{text}"
    );
    assert_eq!(text.matches("\nMODEL ").count(), FRAMES);
    assert_eq!(text.matches("\nENDMDL\n").count(), FRAMES);
    assert!(text.ends_with("ENDMDL\nEND\n"));
    let atoms = testkit::pdb_atoms(&text);
    let frames = frames(&dcd);
    assert_eq!(atoms.len(), FRAMES * ATOMS);
    for (k, f) in frames.iter().enumerate() {
        for (i, p) in f.positions.iter().enumerate() {
            let q = atoms[k * ATOMS + i].1;
            let d = (0..3)
                .map(|j| (f64::from(p[j]) - q[j]).abs())
                .fold(0.0, f64::max);
            assert!(
                d < 1e-3,
                "model {} atom {i}: {d} Å from the DCD output",
                k + 1
            );
        }
    }
    // PDB from a GRO topology, or gzipped mmCIF: refused before any work.
    let gro = sys.top();
    let gz = sys.path("fit.cif.gz");
    for (t, o) in [(gro.as_str(), out.as_str()), (top.as_str(), gz.as_str())] {
        let (code, _, err) = rot(
            &words(&format!("superpose --ensemble {input} --top {t} -o {o}")),
            "",
        );
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("multi-model"), "{err}");
    }
    assert!(!Path::new(&gz).exists());
    multi_model_cif_output(&sys, &top, &frames);
}

/// Every model of `path` as gemmi reads it: `[[number, [[chain, residue
/// number, residue name, atom name, x, y, z], ...]], ...]`.
const GEMMI_MODELS: &str = r#"
import sys, json, gemmi
st = gemmi.read_structure(sys.argv[1])
print(json.dumps([[m.num, [[ch.name, r.seqid.num, r.name, a.name, a.pos.x, a.pos.y, a.pos.z]
                           for ch in m for r in ch for a in r]] for m in st]))
"#;

fn gemmi_models(path: &str) -> serde_json::Value {
    let o = std::process::Command::new("python3")
        .args(["-c", GEMMI_MODELS, path])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    json(&String::from_utf8_lossy(&o.stdout))
}

/// Multi-model mmCIF output (`pdbx_PDB_model_num`) from a PDB, a GRO and
/// an mmCIF topology, read back by gemmi: one model a frame, numbered from
/// 1, every atom, the PDB output's atoms and coordinates (from the PDB
/// topology), the fitted DCD frames' positions within the 0.001 Å written.
fn multi_model_cif_output(sys: &System, pdb_top: &str, fitted: &[Frame]) {
    if !common::have_gemmi() {
        return;
    }
    let input = sys.path("md.dcd");
    let pdb = gemmi_models(&sys.path("fit.pdb"));
    let gro = sys.top();
    let from_pdb = sys.path("fit.cif");
    // An mmCIF topology: the first model of the mmCIF written from PDB.
    let tops = [(pdb_top, from_pdb.clone()), (&gro, sys.path("fit-gro.cif"))];
    let tops = tops
        .into_iter()
        .chain([(&*from_pdb, sys.path("fit-cif.cif"))]);
    for (top, out) in tops {
        ok_json(&format!(
            "superpose --ensemble {input} --top {top} -o {out} --json"
        ));
        let models = gemmi_models(&out);
        let models = models.as_array().unwrap();
        assert_eq!(models.len(), FRAMES, "{out}");
        for (k, (m, f)) in models.iter().zip(fitted).enumerate() {
            assert_eq!(m[0], k + 1, "{out}");
            let atoms = m[1].as_array().unwrap();
            assert_eq!(atoms.len(), ATOMS, "{out} model {}", k + 1);
            for (i, (a, p)) in atoms.iter().zip(&f.positions).enumerate() {
                let name = if i % 2 == 0 { "CA" } else { "CB" };
                assert_eq!(
                    (&a[1], &a[2], &a[3]),
                    (&(i / 2 + 1).into(), &"ALA".into(), &name.into())
                );
                let d = (0..3)
                    .map(|j| (f64::from(p[j]) - a[4 + j].as_f64().unwrap()).abs())
                    .fold(0.0, f64::max);
                assert!(
                    d < 1e-3,
                    "{out} model {} atom {i}: {d} Å from the DCD output",
                    k + 1
                );
            }
        }
        if top == pdb_top {
            assert_eq!(
                &models[..],
                pdb.as_array().unwrap(),
                "{out} and the PDB output"
            );
        }
    }
}

/// The f32 RMSD matrix of a real protein within its stated bound on each
/// device: on `adk_dims.dcd` Cα (98 frames × 214 atoms), every pair within
/// 5e-5 Å of an f64 SVD fit of the same f32 coordinates on the CPU (3.7e-5
/// measured; mdtraj's float32 kernel is 1.5e-4 on the same pairs), 1e-4 Å
/// on the GPU, whose shader sums all in f32 (6.8e-5 on lavapipe; the
/// README once gave the CPU's bound for every device).
#[test]
fn the_matrix_of_a_real_protein_keeps_its_bound() {
    let Some(d) = adk() else { return };
    let (dcd, pdb) = (d.join("adk_dims.dcd"), d.join("adk_open.pdb"));
    let (dcd, pdb) = (dcd.to_str().unwrap(), pdb.to_str().unwrap());
    let ca: Vec<usize> = std::fs::read_to_string(pdb)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("ATOM"))
        .enumerate()
        .filter(|(_, l)| l[12..16].trim() == "CA")
        .map(|(i, _)| i)
        .collect();
    let sets: Vec<Vec<[f64; 3]>> = frames(dcd)
        .iter()
        .map(|f| ca.iter().map(|&i| f.positions[i].map(f64::from)).collect())
        .collect();
    for (device, bound) in [("cpu", 5e-5), ("gpu", 1e-4)] {
        let args = [
            "rmsd-matrix",
            dcd,
            "--top",
            pdb,
            "--json",
            "--device",
            device,
        ];
        let (code, out, err) = common::rot_vulkan(&args);
        if code != 0 && device == "gpu" {
            // No usable GPU: said so, and only outside CI.
            assert!(err.contains("--device gpu"), "{err}");
            assert!(std::env::var_os("CI").is_none(), "{err}");
            return;
        }
        assert_eq!(code, 0, "{device}: {err}");
        let m = json(&out);
        assert_eq!((m["atoms"].as_u64(), ca.len()), (Some(214), 214));
        let mut worst = 0.0f64;
        for (i, a) in sets.iter().enumerate() {
            for (j, b) in sets.iter().enumerate().skip(i + 1) {
                let want = kabsch(a, b, None).2;
                let got = m["rmsd"][i][j].as_f64().unwrap();
                worst = worst.max((got - want).abs());
            }
        }
        assert!(worst < bound, "{device}: {worst}");
    }
}
