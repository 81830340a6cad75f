//! The one writer: every output of every subcommand is written the same
//! way (temporary beside the target, renamed at the end; symlinks written
//! through; FIFOs, devices and `-` streamed), two outputs of one run that
//! name the same file are refused, nothing is committed unless everything
//! succeeded, and the report leaves standard output to a structure written
//! there. Special files are ones the tests create.

mod common;

use common::{fresh_dir, interrupt, protein_pdb, rot_in};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::Command;

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

/// A three-model ensemble, the models displaced differently.
fn ensemble(d: &Path) -> PathBuf {
    #[allow(clippy::cast_precision_loss)]
    let text = protein_pdb(3, 8, |m, a| {
        let s = 0.05 * m as f64;
        [s * (a % 3) as f64, -s * (a % 5) as f64, s]
    });
    let p = d.join("nmr.pdb");
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn mkfifo(p: &Path) {
    let ok = Command::new("mkfifo").arg(p).status().unwrap().success();
    assert!(ok, "mkfifo");
}

fn no_temporaries(d: &Path) {
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("rot-tmp") || n.contains("rot-png"))
        .collect();
    assert!(left.is_empty(), "temporaries left: {left:?}");
}

#[test]
fn png_to_a_fifo_is_streamed_and_the_fifo_stays() {
    let d = fresh_dir("out-fifo");
    let inp = ensemble(&d);
    let fifo = d.join("heat.png");
    mkfifo(&fifo);
    let reader = {
        let f = fifo.clone();
        std::thread::spawn(move || std::fs::read(f).unwrap())
    };
    let (code, _, err) = rot_in(&d, &["rmsd-matrix", s(&inp), "--png", s(&fifo)], b"");
    assert_eq!(code, 0, "{err}");
    let bytes = reader.join().unwrap();
    assert!(bytes.starts_with(PNG_MAGIC), "{} bytes", bytes.len());
    let ft = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(ft.is_fifo(), "the FIFO was replaced by a regular file");
    no_temporaries(&d);
}

#[test]
fn png_and_assembly_to_a_symlink_are_written_through() {
    let d = fresh_dir("out-link");
    let inp = ensemble(&d);
    let real = d.join("real.png");
    std::fs::write(&real, b"old").unwrap();
    let link = d.join("link.png");
    std::os::unix::fs::symlink("real.png", &link).unwrap();
    let (code, _, err) = rot_in(&d, &["rmsd-matrix", s(&inp), "--png", s(&link)], b"");
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    assert!(std::fs::read(&real).unwrap().starts_with(PNG_MAGIC));

    // assemble -o through a symlink: the link stays, its target is new.
    let pdb = d.join("one.pdb");
    std::fs::write(&pdb, protein_pdb(1, 4, |_, _| [0.0; 3])).unwrap();
    let ops = d.join("ops.txt");
    std::fs::write(
        &ops,
        "1 0 0 0 0 1 0 0 0 0 1 0\n-1 0 0 10 0 -1 0 0 0 0 1 0\n",
    )
    .unwrap();
    let target = d.join("target.pdb");
    std::fs::write(&target, "old\n").unwrap();
    let out = d.join("asm.pdb");
    std::os::unix::fs::symlink("target.pdb", &out).unwrap();
    let (code, _, err) = rot_in(
        &d,
        &["assemble", s(&pdb), "--ops", s(&ops), "-o", s(&out)],
        b"",
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&out).unwrap().is_symlink());
    let written = std::fs::read_to_string(&target).unwrap();
    assert_eq!(written.matches("ATOM  ").count(), 2 * 20, "{written}");
    no_temporaries(&d);
}

#[test]
fn two_outputs_naming_one_file_are_refused() {
    let d = fresh_dir("out-same");
    let inp = ensemble(&d);
    let f = d.join("m.out");
    let (code, _, err) = rot_in(
        &d,
        &["rmsd-matrix", s(&inp), "--csv", s(&f), "--png", s(&f)],
        b"",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("same file"), "{err}");
    assert!(!f.exists());
    // Through a symlink, and as `-` twice.
    let link = d.join("alias.out");
    std::os::unix::fs::symlink("m.out", &link).unwrap();
    let (code, _, err) = rot_in(
        &d,
        &["rmsd-matrix", s(&inp), "--csv", s(&f), "--png", s(&link)],
        b"",
    );
    assert_eq!(code, 2, "{err}");
    let (code, out, err) = rot_in(
        &d,
        &["rmsd-matrix", s(&inp), "--csv", "-", "--png", "-"],
        b"",
    );
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    no_temporaries(&d);
}

#[test]
fn no_output_is_committed_unless_all_succeed() {
    let d = fresh_dir("out-all");
    let inp = ensemble(&d);
    let ok = d.join("ok.csv");
    let bad = d.join("missing-dir").join("x.png");
    let (code, out, err) = rot_in(
        &d,
        &["rmsd-matrix", s(&inp), "--csv", s(&ok), "--png", s(&bad)],
        b"",
    );
    assert_eq!(code, 1, "{err}");
    assert!(!ok.exists(), "ok.csv was written although x.png failed");
    assert!(out.is_empty(), "{}", String::from_utf8_lossy(&out));
    // The message names the output, not a temporary file.
    assert!(err.contains("x.png"), "{err}");
    assert!(!err.contains("rot-tmp"), "{err}");
    no_temporaries(&d);
}

#[test]
fn an_output_that_is_a_directory_is_status_2_everywhere() {
    let d = fresh_dir("out-dir");
    let inp = ensemble(&d);
    let dir = d.join("sub");
    std::fs::create_dir(&dir).unwrap();
    let runs: [&[&str]; 4] = [
        &["rmsd-matrix", s(&inp), "--csv", s(&dir)],
        &["rmsd-matrix", s(&inp), "--png", s(&dir)],
        &[
            "transform",
            s(&inp),
            "-o",
            s(&dir),
            "--rotation",
            "quat:0,0,0,1",
        ],
        &["superpose", "--ensemble", s(&inp), "-o", s(&dir)],
    ];
    for args in runs {
        let (code, _, err) = rot_in(&d, args, b"");
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("is a directory"), "{args:?}: {err}");
    }
}

#[test]
fn dash_is_standard_output_for_every_output_and_the_report_moves_to_stderr() {
    let d = fresh_dir("out-dash");
    let inp = ensemble(&d);
    let (code, out, err) = rot_in(&d, &["rmsd-matrix", s(&inp), "--png", "-"], b"");
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with(PNG_MAGIC));
    assert!(!d.join("-").exists(), "a file named - was created");
    assert!(err.contains("models"), "the report is on stderr: {err}");

    let (code, out, err) = rot_in(&d, &["rmsd-matrix", s(&inp), "--csv", "-", "--json"], b"");
    assert_eq!(code, 0, "{err}");
    let csv = String::from_utf8(out).unwrap();
    assert!(csv.starts_with("model,1,2,3\n"), "{csv}");
    assert_eq!(csv.lines().count(), 4, "only the CSV on stdout: {csv}");
    assert!(err.contains("\"rmsd\""), "the JSON is on stderr: {err}");
}

#[test]
fn superpose_to_standard_output_writes_only_the_structure() {
    let d = fresh_dir("out-sup");
    let a = d.join("a.pdb");
    let b = d.join("b.pdb");
    std::fs::write(
        &a,
        protein_pdb(1, 8, |_, i| [0.5, -0.25 + 0.001 * i as f64, 1.0]),
    )
    .unwrap();
    let fixed = protein_pdb(1, 8, |_, _| [0.0; 3]);
    std::fs::write(&b, &fixed).unwrap();
    for extra in [&[][..], &["--json"]] {
        let mut args = vec!["superpose", s(&a), s(&b), "-o", "-"];
        args.extend(extra);
        let (code, out, err) = rot_in(&d, &args, b"");
        assert_eq!(code, 0, "{err}");
        let out = String::from_utf8(out).unwrap();
        assert!(out.ends_with("END\n"), "something after END: {out}");
        assert_eq!(out.lines().count(), fixed.lines().count());
        assert!(err.contains("RMSD") || err.contains("\"rmsd\""), "{err}");
    }
    let ens = ensemble(&d);
    let (code, out, err) = rot_in(&d, &["superpose", "--ensemble", s(&ens), "-o", "-"], b"");
    assert_eq!(code, 0, "{err}");
    let out = String::from_utf8(out).unwrap();
    assert!(out.ends_with("END\n"), "{out}");
    assert!(err.contains("model  RMSD"), "{err}");
}

/// A large PDB with a 60-operator assembly so that writing takes a while.
fn big_assembly_input(d: &Path) -> PathBuf {
    use std::fmt::Write as _;
    let mut s =
        String::from("REMARK 350 BIOMOLECULE: 1\nREMARK 350 APPLY THE FOLLOWING TO CHAINS: A\n");
    for k in 1..=60 {
        let a = f64::from(k) * 0.1;
        let (c, si) = (a.cos(), a.sin());
        let rows = [[c, -si, 0.0, 1.0], [si, c, 0.0, 2.0], [0.0, 0.0, 1.0, 3.0]];
        for (i, r) in rows.iter().enumerate() {
            writeln!(
                s,
                "REMARK 350   BIOMT{}{k:4}{:10.6}{:10.6}{:10.6}{:15.5}",
                i + 1,
                r[0],
                r[1],
                r[2],
                r[3]
            )
            .unwrap();
        }
    }
    for i in 0..60_000u32 {
        let x = f64::from(i % 100) * 0.137 - 6.0;
        let y = f64::from((i / 100) % 100) * 0.071 - 3.0;
        let z = f64::from(i % 77) * 0.113 - 4.0;
        writeln!(
            s,
            "ATOM  {:>5}  CA  ALA A{:>4}    {x:8.3}{y:8.3}{z:8.3}  1.00  0.00           C  ",
            i % 100_000,
            i % 10_000
        )
        .unwrap();
    }
    let p = d.join("big.pdb");
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn assemble_interrupted_removes_its_temporary_and_exits_143_or_130() {
    let d = fresh_dir("out-sig");
    let inp = big_assembly_input(&d);
    for (signal, status) in [("-TERM", 143), ("-INT", 130)] {
        let out = d.join("asm.pdb.gz");
        let tmp = |pid: u32| d.join(format!(".asm.pdb.gz.rot-tmp-{pid}"));
        let (code, err) = interrupt(&["assemble", s(&inp), "-o", s(&out)], &tmp, signal);
        assert_eq!(code, Some(status), "{signal}: {err}");
        assert!(err.contains("interrupted"), "{err}");
        assert!(!out.exists(), "an output was written");
    }
}
