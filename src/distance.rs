//! `rot distance`: the angle between two rotations on each line.

use crate::error::Result;
use crate::forms::{self, Form, Options};
use crate::lines::{self, Fail, OnError};
use rotcore::RotationMetric;
use std::io::{BufRead, Write};

/// The options of `rot distance`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  echo '0 0 1 10 0 0 1 40' | rot distance --from axis-angle --degrees
      29.999999999999996
  echo '0 0 0 1 1 0 0 0' | rot distance --from quat
      3.141592653589793

The angle (in [0, 180] degrees or [0, pi] radians) of the rotation that takes
the first to the second, accurate at 0 and at 180 degrees. Exit status: 0
success, 1 I/O failure, 2 bad input (the first bad line is reported as
`line N: …` and nothing after it is written).")]
pub struct Args {
    /// Form of both rotations on each line (as for convert).
    #[arg(long)]
    from: Form,
    /// Print degrees instead of radians (and read angles in degrees).
    #[arg(long)]
    degrees: bool,
}

impl Args {
    /// Runs `rot distance` on the standard streams.
    ///
    /// # Errors
    /// As [`run`].
    pub fn run(&self) -> Result {
        lines::on_std_streams(|input, out, err| run(self, input, out, err))
    }
}

/// Writes the angle between the two rotations of each line of `input`.
///
/// # Errors
/// Status 2 at the first bad line, 1 on I/O.
pub fn run(a: &Args, input: impl BufRead, out: &mut impl Write, err: &mut impl Write) -> Result {
    let opt = Options {
        degrees: a.degrees,
        orthonormalize: false,
    };
    let width = a.from.tokens_per_rotation();
    lines::drive(input, out, err, OnError::Stop, |line, out| {
        let toks: Vec<&str> = forms::tokens(line).collect();
        if toks.len() != 2 * width {
            return Err(Fail::Line(format!(
                "expected two rotations of {} ({} values), found {}",
                a.from,
                2 * width,
                toks.len()
            )));
        }
        let p = forms::parse(a.from, &toks[..width], opt)
            .map_err(|e| format!("first rotation: {e}"))?;
        let q = forms::parse(a.from, &toks[width..], opt)
            .map_err(|e| format!("second rotation: {e}"))?;
        let d = p.angle_between(&q);
        let d = if a.degrees { d.to_degrees() } else { d };
        writeln!(out, "{}", forms::fmt_num(d))?;
        Ok(None)
    })
}
