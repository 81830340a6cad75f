//! The line driver shared by `rot convert` and `rot factorize`: reads
//! standard input line by line, skips blank lines and `#` comments, hands
//! each other line to the subcommand and reports its failure as
//! `line N: …` on standard error.

use crate::error::{Error, Result};
use std::io::{BufRead, Write};

/// What to do after a line fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnError {
    /// Stop: nothing after the bad line is written (`convert`, whose output
    /// lines match its input lines one to one).
    Stop,
    /// Report it and go on with the next line (`factorize`).
    Continue,
}

/// Why one line failed.
#[derive(Debug)]
pub enum Fail {
    /// A message about the line (bad input: status 2).
    Line(String),
    /// Writing the output failed.
    Io(std::io::Error),
}

impl From<std::io::Error> for Fail {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<String> for Fail {
    fn from(s: String) -> Self {
        Self::Line(s)
    }
}

/// Runs `f` on locked standard input, buffered standard output and
/// standard error: the streams every line-reading subcommand works on.
///
/// # Errors
/// Whatever `f` returns.
pub fn on_std_streams(
    f: impl FnOnce(
        std::io::StdinLock<'static>,
        &mut std::io::BufWriter<std::io::StdoutLock<'static>>,
        &mut std::io::StderrLock<'static>,
    ) -> Result,
) -> Result {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    f(
        std::io::stdin().lock(),
        &mut out,
        &mut std::io::stderr().lock(),
    )
}

/// The non-blank, non-comment lines of `input`, trimmed, read the way
/// [`drive`] reads them (a byte-order mark skipped).
///
/// # Errors
/// Status 2 naming the line of bytes that are not UTF-8; I/O errors.
pub fn read_lines(input: impl BufRead) -> Result<Vec<String>> {
    let mut lines = Vec::new();
    let mut sink = std::io::sink();
    let mut err = Vec::new();
    let r = drive(input, &mut sink, &mut err, OnError::Stop, |t, _| {
        lines.push(t.to_owned());
        Ok(None)
    });
    match r {
        Err(_) if !err.is_empty() => Err(Error::input(
            String::from_utf8_lossy(&err).trim_end().to_owned(),
        )),
        r => r.map(|()| lines),
    }
}

/// Runs `each(text, out)` on every non-blank, non-comment line of `input`
/// (trimmed; a UTF-8 byte-order mark at the start is skipped). `each`
/// writes its output and returns an optional note for standard error.
///
/// # Errors
/// [`Error::reported`] with status 2 when a line failed (each one was
/// reported as `line N: …`), or an I/O error (a closed pipe is quiet).
pub fn drive<W: Write, E: Write>(
    mut input: impl BufRead,
    out: &mut W,
    err: &mut E,
    on_error: OnError,
    mut each: impl FnMut(&str, &mut W) -> std::result::Result<Option<String>, Fail>,
) -> Result {
    let mut buf = Vec::new();
    let mut failed = false;
    let mut n = 0usize;
    loop {
        buf.clear();
        if input.read_until(b'\n', &mut buf)? == 0 {
            break;
        }
        n += 1;
        let bytes = if n == 1 {
            buf.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&buf)
        } else {
            &buf[..]
        };
        let result = match std::str::from_utf8(bytes) {
            Err(e) => Err(Fail::Line(format!(
                "not UTF-8 text (invalid byte at column {})",
                e.valid_up_to() + 1
            ))),
            Ok(line) => {
                let t = line.trim();
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
                each(t, out)
            }
        };
        match result {
            Ok(None) => {}
            Ok(Some(note)) => writeln!(err, "line {n}: {note}")?,
            Err(Fail::Io(e)) => return Err(e.into()),
            Err(Fail::Line(msg)) => {
                failed = true;
                out.flush()?;
                writeln!(err, "line {n}: {msg}")?;
                if on_error == OnError::Stop {
                    return Err(Error::reported(2));
                }
            }
        }
    }
    out.flush()?;
    if failed {
        Err(Error::reported(2))
    } else {
        Ok(())
    }
}
