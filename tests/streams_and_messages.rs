//! Output handling and messages of `rot`: `-` for the standard streams,
//! symlinks, permission bits, broken pipes, exit statuses, line numbers,
//! byte-order marks, long tokens, negative option values, whole turns and
//! the Mesa runtime-directory noise.

use std::io::{BufRead, BufReader, Write};
use std::process::Stdio;

mod common;
use common::{rot_bytes as rot_with, rot_command, tmpdir};

fn rot(args: &[&str], stdin: &str) -> (i32, String, String) {
    let (c, o, e) = rot_with(args, stdin.as_bytes(), None);
    (c, String::from_utf8_lossy(&o).into_owned(), e)
}

const PDB: &str = "\
REMARK   1 KEEP ME
ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  
HETATM    2  O   HOH A 101      -1.234  22.222 -13.131  1.00 20.00           O  
END
";
const HALF_TURN: [&str; 3] = ["--rotation", "quat:0,0,1,0", "--device=cpu"];

fn transform_args<'a>(inp: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["transform", inp, "-o", out];
    v.extend_from_slice(&HALF_TURN);
    v.extend_from_slice(extra);
    v
}

#[test]
fn dash_is_standard_output_and_standard_input() {
    let d = tmpdir("dash");
    let inp = d.join("in.pdb");
    std::fs::write(&inp, PDB).unwrap();
    let out = d.join("out.pdb");
    let (code, _, err) = rot(
        &transform_args(inp.to_str().unwrap(), out.to_str().unwrap(), &[]),
        "",
    );
    assert_eq!(code, 0, "{err}");
    let want = std::fs::read_to_string(&out).unwrap();
    let (code, stdout, err) = rot(&transform_args(inp.to_str().unwrap(), "-", &[]), "");
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout, want);
    let (code, stdout, err) = rot(&transform_args("-", "-", &["--format", "pdb"]), PDB);
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout, want);
    // Standard input has no name to tell the format from.
    let (code, _, err) = rot(&transform_args("-", "-", &[]), PDB);
    assert_eq!(code, 2);
    assert!(err.contains("--format"), "{err}");
}

#[test]
fn a_symlinked_output_is_written_through_and_permissions_follow_the_input() {
    use std::os::unix::fs::PermissionsExt;
    let d = tmpdir("link");
    let inp = d.join("in.pdb");
    std::fs::write(&inp, PDB).unwrap();
    std::fs::set_permissions(&inp, std::fs::Permissions::from_mode(0o640)).unwrap();
    let real = d.join("real.pdb");
    std::fs::write(&real, "old\n").unwrap();
    let link = d.join("link.pdb");
    std::os::unix::fs::symlink("real.pdb", &link).unwrap();
    let (code, _, err) = rot(
        &transform_args(inp.to_str().unwrap(), link.to_str().unwrap(), &[]),
        "",
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(&real).unwrap();
    assert!(text.contains(" -11.104  -6.134  -6.504"), "{text}");
    let mode = std::fs::metadata(&real).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let mut child = rot_command()
        .args(["convert", "--from", "quat", "--to", "matrix"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        for _ in 0..200_000 {
            if input.write_all(b"0 0 0 1\n").is_err() {
                break;
            }
        }
    });
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert_eq!(first, "1 0 0 0 1 0 0 0 1\n");
    // The reader goes away (stdout dropped above), as `| head -1` does.
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.is_empty(), "{err}");
    assert!(
        matches!(out.status.code(), Some(0 | 141)),
        "{:?}",
        out.status
    );
}

#[test]
fn one_exit_status_convention() {
    // 1: I/O (a missing input file).
    let (code, _, err) = rot(&transform_args("/nonexistent/in.pdb", "-", &[]), "");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("/nonexistent/in.pdb"), "{err}");
    // 2: bad input, bad usage.
    assert_eq!(
        rot(&["convert", "--from", "quat", "--to", "quat"], "1 2\n").0,
        2
    );
    assert_eq!(rot(&["convert", "--from", "nope", "--to", "quat"], "").0, 2);
    assert_eq!(rot(&["factorize", "--geometry", "nope"], "0 0 0 1\n").0, 2);
    // The convention is in --help.
    let (code, help, _) = rot(&["--help"], "");
    assert_eq!(code, 0);
    assert!(
        help.contains("0 success, 1 I/O or device failure, 2 bad input or usage"),
        "{help}"
    );
}

#[test]
fn line_numbers_for_non_utf8_lines_and_a_byte_order_mark_is_skipped() {
    let (code, out, err) = rot_with(
        &["convert", "--from", "quat", "--to", "quat"],
        b"0 0 0 1\n0 0 \xff 1\n",
        None,
    );
    assert_eq!(code, 2);
    assert_eq!(out, b"0 0 0 1\n");
    assert!(err.contains("line 2: not UTF-8"), "{err}");
    let (code, out, err) = rot(
        &["convert", "--from", "quat", "--to", "quat"],
        "\u{feff}0 0 0 1\n",
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "0 0 0 1\n");
    // The same for structure files: the line of the bad byte; a BOM kept.
    let d = tmpdir("utf8");
    let mut bad = PDB.as_bytes().to_vec();
    let at = PDB.find("HOH").unwrap();
    bad[at] = 0xff;
    let inp = d.join("bad.pdb");
    std::fs::write(&inp, &bad).unwrap();
    let (code, _, err) = rot(&transform_args(inp.to_str().unwrap(), "-", &[]), "");
    assert_eq!(code, 2);
    assert!(err.contains("line 3") && err.contains("UTF-8"), "{err}");
    let bom = format!("\u{feff}{}", &PDB[PDB.find("ATOM").unwrap()..]);
    let inp = d.join("bom.pdb");
    std::fs::write(&inp, &bom).unwrap();
    let (code, out, err) = rot(&transform_args(inp.to_str().unwrap(), "-", &[]), "");
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("\u{feff}ATOM      1  N   ALA A   1     -11.104  -6.134  -6.504"),
        "{out}"
    );
}

#[test]
fn long_tokens_are_shortened_and_large_numbers_use_exponents() {
    let long = "9".repeat(1_000_000) + "x";
    let (code, _, err) = rot(
        &["convert", "--from", "quat", "--to", "quat"],
        &format!("0 0 0 {long}\n"),
    );
    assert_eq!(code, 2);
    assert!(err.len() < 300, "{} bytes of message", err.len());
    assert!(err.contains("1000001 bytes"), "{err}");
    let d = tmpdir("exp");
    let inp = d.join("in.pdb");
    std::fs::write(&inp, PDB).unwrap();
    let (code, _, err) = rot(
        &transform_args(inp.to_str().unwrap(), "-", &["--translate", "1e20,0,0"]),
        "",
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("1e20") && err.contains("line 2") && err.contains("atom N"),
        "{err}"
    );
}

#[test]
fn negative_option_values_need_no_equals_sign() {
    let d = tmpdir("neg");
    let inp = d.join("in.pdb");
    std::fs::write(&inp, PDB).unwrap();
    let (code, out, err) = rot(
        &transform_args(
            inp.to_str().unwrap(),
            "-",
            &["--about", "-1,0,0", "--translate", "-2,0,0"],
        ),
        "",
    );
    assert_eq!(code, 0, "{err}");
    // x' = −(x + 1) − 1 − 2 for the half-turn about z through (−1, 0, 0).
    assert!(out.contains(" -15.104  -6.134  -6.504"), "{out}");
    let (code, out, err) = rot(
        &[
            "factorize",
            "--from",
            "diffractometer",
            "--geometry",
            "kappa",
            "--alpha",
            "-50",
            "--degrees",
        ],
        "0 90 0\n",
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 2, "{out}");
}

#[test]
fn whole_turns_in_degrees_are_exactly_the_identity() {
    for (form, line) in [
        ("axis-angle", "0 0 1 360"),
        ("axis-angle", "1 0 0 -720"),
        ("euler:ZYX", "360 0 -360"),
        ("diffractometer", "360 0 0"),
    ] {
        let (code, out, err) = rot(
            &["convert", "--from", form, "--to", "quat", "--degrees"],
            &format!("{line}\n"),
        );
        assert_eq!(code, 0, "{err}");
        assert_eq!(out, "0 0 0 1\n", "{form} {line}");
    }
}

#[test]
fn no_mesa_runtime_dir_noise() {
    let d = tmpdir("xdg");
    let inp = d.join("in.pdb");
    std::fs::write(&inp, PDB).unwrap();
    let i = inp.to_str().unwrap();
    let (code, _, err) = rot_with(
        &[
            "transform",
            i,
            "-o",
            "-",
            "--rotation",
            "quat:0,0,1,0",
            "--device",
            "auto",
        ],
        b"",
        Some("XDG_RUNTIME_DIR"),
    );
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
}

/// SIGTERM while the output is being written: the handler removes the
/// temporary file beside the target, writes nothing to the target, and the
/// status is 143 (128 + SIGTERM; SIGINT's 130 before). The output is gzip-compressed so that writing takes long
/// enough to be interrupted; the test waits until the temporary file exists.
#[test]
fn sigterm_while_writing_removes_the_temporary_file() {
    use std::fmt::Write as _;
    let d = tmpdir("sigterm");
    let inp = d.join("big.pdb");
    let mut pdb = String::with_capacity(400_000 * 81);
    for i in 0..400_000u32 {
        let x = f64::from(i % 1000) * 0.137 - 60.0;
        let y = f64::from((i / 1000) % 1000) * 0.071 - 30.0;
        let z = f64::from(i % 777) * 0.113 - 40.0;
        writeln!(
            pdb,
            "ATOM  {:>5}  CA  ALA A{:>4}    {x:8.3}{y:8.3}{z:8.3}  1.00  0.00           C  ",
            i % 100_000,
            i % 10_000
        )
        .unwrap();
    }
    std::fs::write(&inp, pdb).unwrap();
    let out = d.join("out.pdb.gz");
    let args = transform_args(inp.to_str().unwrap(), out.to_str().unwrap(), &[]);
    let tmp = |pid: u32| d.join(format!(".out.pdb.gz.rot-tmp-{pid}"));
    let (code, err) = common::interrupt(&args, &tmp, "-TERM");
    assert_eq!(code, Some(143), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(!out.exists(), "an output was written");
    let _ = std::fs::remove_dir_all(&d);
}

/// A file of a format rot does not read is named as such, not answered
/// with "use --format" (which offers no PSF, DCD, ...): a PSF topology
/// for `--top`, a trajectory given to `transform`; a structure of an
/// unknown extension still gets the `--format` hint.
#[test]
fn files_rot_does_not_read_are_named_so() {
    let d = tmpdir("unread-formats");
    let pdb = d.join("m.pdb");
    std::fs::write(
        &pdb,
        "ATOM      1  CA  ALA A   1       0.000   0.000   0.000  1.00  0.00           C\nEND\n",
    )
    .unwrap();
    let psf = d.join("t.psf");
    std::fs::write(&psf, "PSF\n").unwrap();
    let dcd = d.join("t.dcd");
    std::fs::write(&dcd, [0u8; 4]).unwrap();
    let odd = d.join("m.weird");
    std::fs::copy(&pdb, &odd).unwrap();
    let out = d.join("out");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let cases: [(Vec<String>, &str); 3] = [
        (
            vec![
                "superpose".into(),
                "--ensemble".into(),
                s(&dcd),
                "--top".into(),
                s(&psf),
            ],
            "a topology or molecule format rot does not read",
        ),
        (
            vec![
                "transform".into(),
                s(&dcd),
                "-o".into(),
                s(&out),
                "--rotation".into(),
                "quat:0,0,0,1".into(),
            ],
            "a trajectory, not a structure",
        ),
        (
            vec![
                "transform".into(),
                s(&odd),
                "-o".into(),
                "-".into(),
                "--rotation".into(),
                "quat:0,0,0,1".into(),
            ],
            "use --format (pdb, cif, xyz or gro)",
        ),
    ];
    for (args, want) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = rot(&args, "");
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}
