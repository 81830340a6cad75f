//! Helpers shared by the end-to-end tests of the `rot` binary.
#![allow(dead_code)]

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `rot` with `args` and `stdin`; returns (status, stdout, stderr).
pub fn rot(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rot"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rot runs");
    // Written from a thread so that a large input cannot deadlock against a
    // full stdout pipe. A child that stops reading early (a usage error, a bad
    // line it refuses before the rest) closes the pipe: that broken pipe is the
    // child's choice, not a test failure; any other write error is.
    let mut input = child.stdin.take().expect("piped");
    let data = stdin.as_bytes().to_vec();
    let writer = std::thread::spawn(move || match input.write_all(&data) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e),
        _ => Ok(()),
    });
    let out = child.wait_with_output().expect("rot finishes");
    writer.join().expect("stdin writer").expect("stdin written");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).expect("UTF-8 output"),
        String::from_utf8(out.stderr).expect("UTF-8 errors"),
    )
}
