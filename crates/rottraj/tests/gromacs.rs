//! rottraj's XTC against GROMACS itself (`gmx`, Debian package `gromacs`):
//! GROMACS decodes rottraj's file and re-encodes it (`gmx trjconv`), and
//! rottraj reads GROMACS' file back to the same frames at the same size.
//! Without `gmx` on the PATH the test says so and passes, except under CI
//! (`CI` set), which installs GROMACS and where a missing `gmx` fails.

mod common;

use std::io::Write;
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
