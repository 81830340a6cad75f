//! Helpers shared by the end-to-end tests of the `rot` binary: the
//! workspace's test kit, and `rot` run through its runner.
#![allow(dead_code, unused_imports)]

use std::process::Command;
pub use testkit::{cif_atoms, lossy, pdb_atoms, run, tmpdir, SplitMix64};

/// A command for the `rot` binary under test.
pub fn rot_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rot"))
}

/// Runs `rot` with `args` and `stdin`; returns (status, stdout, stderr),
/// both of which must be UTF-8.
pub fn rot(args: &[&str], stdin: &str) -> (i32, String, String) {
    let (code, out, err) = run(rot_command().args(args), stdin.as_bytes());
    (
        code,
        String::from_utf8(out).expect("UTF-8 output"),
        String::from_utf8(err).expect("UTF-8 errors"),
    )
}

/// Runs `rot` with `args`, bytes on stdin and the variable `env_remove`
/// unset; returns (status, stdout bytes, stderr text).
pub fn rot_bytes(args: &[&str], stdin: &[u8], env_remove: Option<&str>) -> (i32, Vec<u8>, String) {
    let mut cmd = rot_command();
    cmd.args(args);
    if let Some(v) = env_remove {
        cmd.env_remove(v);
    }
    let (code, out, err) = run(&mut cmd, stdin);
    (code, out, lossy(&err))
}

/// Runs `rot` with `args` and `WGPU_BACKEND` defaulting to Vulkan (the
/// backend of Mesa's lavapipe in CI); returns (status, stdout, stderr),
/// invalid UTF-8 replaced.
pub fn rot_vulkan(args: &[&str]) -> (i32, String, String) {
    let backend = std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into());
    let (code, out, err) = run(rot_command().args(args).env("WGPU_BACKEND", backend), b"");
    (code, lossy(&out), lossy(&err))
}
