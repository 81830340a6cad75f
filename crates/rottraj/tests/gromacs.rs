//! rottraj's XTC and TRR against GROMACS itself (`gmx`, Debian package
//! `gromacs`): GROMACS decodes rottraj's file and re-encodes it (`gmx
//! trjconv`), and rottraj reads GROMACS' file back to the same frames at the
//! same size; GROMACS' double-precision build (`gmx_d`) writes the TRR in
//! double precision.
//! Without `gmx` on the PATH the test says so and passes, except under CI
//! (`CI` set), which installs GROMACS and where a missing `gmx` fails.

mod common;

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use common::{chain, read_until_error, temp_dir, write_all};

#[test]
fn gromacs_reencodes_rottraj_xtc_to_the_same_frames_and_size() {
    if Command::new("gmx").arg("--version").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "gmx (GROMACS) is not installed; .ci/run installs it"
        );
        eprintln!("skipped: gmx (GROMACS) is not installed");
        return;
    }
    let dir = temp_dir("gmx");
    let ours = dir.join("rot.xtc");
    write_all(&ours, &chain(6, 4000, 21));
    let (mine, err) = read_until_error(&ours);
    assert!(err.is_none());
    let theirs = dir.join("gmx.xtc");
    let mut gmx = Command::new("gmx")
        .args(["-quiet", "trjconv", "-f"])
        .arg(&ours)
        .arg("-o")
        .arg(&theirs)
        .current_dir(&dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The output group: 0, every atom.
    gmx.stdin.take().unwrap().write_all(b"0\n").unwrap();
    let out = gmx.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (back, err) = read_until_error(&theirs);
    assert!(err.is_none(), "{err:?}");
    // Same integers at the same precision: the same frames, bit for bit.
    assert_eq!(back, mine);
    let (a, b) = (
        std::fs::metadata(&ours).unwrap().len(),
        std::fs::metadata(&theirs).unwrap().len(),
    );
    eprintln!("XTC bytes: rottraj {a}, GROMACS {b}");
    assert!((a as f64 / b as f64 - 1.0).abs() < 0.01, "{a} vs {b}");
}

/// `gmx trjconv -f from -o to` by `program`, output group 0 (every atom).
fn trjconv(program: &str, from: &Path, to: &Path) {
    let mut gmx = Command::new(program)
        .args(["-quiet", "trjconv", "-f"])
        .arg(from)
        .arg("-o")
        .arg(to)
        .current_dir(from.parent().unwrap())
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    gmx.stdin.take().unwrap().write_all(b"0\n").unwrap();
    let out = gmx.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{program}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn gromacs_rewrites_rottraj_trr_in_single_and_double_precision_to_the_same_frames() {
    let have = |p: &str| Command::new(p).arg("--version").output().is_ok();
    if !(have("gmx") && have("gmx_d")) {
        assert!(
            std::env::var_os("CI").is_none(),
            "gmx and gmx_d (GROMACS) are not installed; .ci/run installs them"
        );
        eprintln!("skipped: gmx or gmx_d (GROMACS) is not installed");
        return;
    }
    let dir = temp_dir("gmx-trr");
    let ours = dir.join("rot.trr");
    write_all(&ours, &chain(5, 700, 23));
    let (mine, err) = read_until_error(&ours);
    assert!(err.is_none() && mine.len() == 5, "{err:?}");
    for (program, name, real) in [("gmx", "gmx.trr", 4), ("gmx_d", "gmx_d.trr", 8)] {
        let theirs = dir.join(name);
        trjconv(program, &ours, &theirs);
        // Header 76 + 2 reals, box 9 reals, x 3 per atom: GROMACS' layout.
        let len = std::fs::metadata(&theirs).unwrap().len();
        assert_eq!(len, 5 * (76 + real * (2 + 9 + 3 * 700)), "{program}");
        let (back, err) = read_until_error(&theirs);
        assert!(err.is_none(), "{program}: {err:?}");
        // The same nm floats (widened to doubles by gmx_d): the same frames.
        assert_eq!(back, mine, "{program}");
    }
}
