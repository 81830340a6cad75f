//! `rot convert`: rotations from standard input, one per line, converted.

use crate::forms::{self, Form, Notes, Options};
use std::io::{BufRead, Write};

/// Converts every line of `input`; returns the exit status (0, or 2 at the
/// first bad line, after which nothing more is written).
pub fn run(
    from: Form,
    to: Form,
    opt: Options,
    input: impl BufRead,
    out: &mut impl Write,
    err: &mut impl Write,
) -> std::io::Result<i32> {
    for (i, line) in input.lines().enumerate() {
        let n = i + 1;
        let line = line?;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let toks: Vec<&str> = forms::tokens(trimmed).collect();
        let mut notes = Notes::default();
        let result =
            forms::parse(from, &toks, opt).and_then(|q| forms::format(to, &q, opt, &mut notes));
        match result {
            Ok(text) => {
                writeln!(out, "{text}")?;
                if let Some(g) = notes.gimbal {
                    writeln!(err, "line {n}: {g}")?;
                }
            }
            Err(msg) => {
                out.flush()?;
                writeln!(err, "line {n}: {msg}")?;
                return Ok(2);
            }
        }
    }
    out.flush()?;
    Ok(0)
}
