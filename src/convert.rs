//! `rot convert`: rotations from standard input, one per line, converted.

use crate::error::Result;
use crate::forms::{self, Form, Notes, Options};
use crate::lines::{self, Fail, OnError};
use std::io::{BufRead, Write};

/// The options of `rot convert`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  echo '1 1 1' | rot convert --from gibbs --to quat
      0.5 0.5 0.5 0.5
  echo '0 0 0 ++++' | rot convert --from pqr --to quat
      0.5 0.5 0.5 0.5
  echo '0 0 1 90' | rot convert --from axis-angle --to quat --degrees
      0 0 0.7071067811865475 0.7071067811865476

Exit status: 0 success, 1 I/O failure, 2 bad input or usage (the first bad
line is reported as `line N: …` and nothing after it is written).")]
pub struct Args {
    /// Form of the input lines.
    #[arg(long)]
    from: Form,
    /// Form of the output lines.
    #[arg(long)]
    to: Form,
    /// Angles in degrees (rotvec lengths too); reduced modulo 360.
    #[arg(long)]
    degrees: bool,
    /// Project input matrices that are orthogonal only to the precision of
    /// their digits (up to 1e-2) to the nearest rotation.
    #[arg(long)]
    orthonormalize: bool,
}

impl Args {
    /// Runs `rot convert` on the standard streams.
    ///
    /// # Errors
    /// Status 2 after the first bad line, 1 on an I/O error.
    pub fn run(&self) -> Result {
        let opt = Options {
            degrees: self.degrees,
            orthonormalize: self.orthonormalize,
        };
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        run(
            self.from,
            self.to,
            opt,
            std::io::stdin().lock(),
            &mut out,
            &mut std::io::stderr().lock(),
        )
    }
}

/// Converts every line of `input`, stopping at the first bad line.
///
/// # Errors
/// As [`lines::drive`].
pub fn run(
    from: Form,
    to: Form,
    opt: Options,
    input: impl BufRead,
    out: &mut impl Write,
    err: &mut impl Write,
) -> Result {
    lines::drive(input, out, err, OnError::Stop, |line, out| {
        let toks: Vec<&str> = forms::tokens(line).collect();
        let mut notes = Notes::default();
        let q = forms::parse(from, &toks, opt)?;
        let text = forms::format(to, &q, opt, &mut notes)?;
        writeln!(out, "{text}").map_err(Fail::Io)?;
        Ok(notes.gimbal)
    })
}
