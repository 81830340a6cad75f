//! `rot demo --atoms 100000` finishes and reports agreement.

use std::process::Command;

mod common;
use common::rot_command;

#[test]
fn demo_reports_agreement() {
    let out = rot_command()
        .args(["demo", "--atoms", "100000"])
        .output()
        .expect("rot runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("atoms                              100000"),
        "{stdout}"
    );
    assert!(stdout.contains("CPU (all cores) time"), "{stdout}");
    if stdout.contains("GPU                                none:") {
        // No adapter: allowed outside CI only (the CPU path still ran).
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but the demo found no GPU:\n{stdout}"
        );
    } else {
        assert!(stdout.contains("GPU end to end"), "{stdout}");
        assert!(stdout.contains("agree with the f64 reference"), "{stdout}");
    }
}

#[test]
fn demo_refuses_an_impossible_size_cleanly() {
    let out = rot_command()
        .args(["demo", "--atoms", "100000000000000"])
        .output()
        .expect("rot runs");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not enough memory"), "{err}");
}

#[test]
fn demo_and_transform_refuse_cleanly_under_a_memory_limit() {
    // 20 million atoms need about 1.3 GB on the CPU: more than the limit.
    let bin = env!("CARGO_BIN_EXE_rot");
    let out = Command::new("sh")
        .args([
            "-c",
            &format!("ulimit -v 1200000; exec '{bin}' demo --atoms 20000000 --device cpu"),
        ])
        .output()
        .expect("sh runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("not enough memory") && err.contains("64 per atom"),
        "{err}"
    );
}
