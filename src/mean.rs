//! `rot mean`: the chordal L2 mean of rotations read one per line.

use crate::error::{Error, Result};
use crate::forms::{self, Form, Notes, Options};
use crate::lines::{self, Fail, OnError};
use rotcore::ChordalMean;
use std::io::{BufRead, Write};

/// The options of `rot mean`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  printf '0 0 1 10\\n0 0 1 30\\n' | rot mean --from axis-angle --degrees
      0 0 1 19.999999999999993
  printf '0 0 0 1 3\\n1 0 0 0 1\\n' | rot mean --from quat --weights
      0 0 0 1

The mean minimises the sum of w |R - R_i|^2 (Frobenius) over rotations R
(Markley et al. 2007). Rotations spread so that several means are equally
good (the identity and a half-turn) are refused, not decided arbitrarily.
Exit status: 0 success, 1 I/O failure, 2 bad input (the first bad line is
reported as `line N: …`) or no unique mean.")]
pub struct Args {
    /// Form of the input lines (as for convert).
    #[arg(long)]
    from: Form,
    /// Output form (default: the input form).
    #[arg(long)]
    to: Option<Form>,
    /// Each line ends with one more column: the weight (finite, ≥ 0).
    #[arg(long)]
    weights: bool,
    /// Angles in degrees.
    #[arg(long)]
    degrees: bool,
}

impl Args {
    /// Runs `rot mean` on the standard streams.
    ///
    /// # Errors
    /// As [`run`].
    pub fn run(&self) -> Result {
        lines::on_std_streams(|input, out, err| run(self, input, out, err))
    }
}

/// Reads every rotation of `input` and writes their mean on one line.
///
/// # Errors
/// Status 2 at the first bad line or when the mean is not unique; 1 on I/O.
pub fn run(a: &Args, input: impl BufRead, out: &mut impl Write, err: &mut impl Write) -> Result {
    let opt = Options {
        degrees: a.degrees,
        orthonormalize: false,
    };
    let width = a.from.tokens_per_rotation();
    let mut acc = ChordalMean::new();
    lines::drive(input, out, err, OnError::Stop, |line, _| {
        let toks: Vec<&str> = forms::tokens(line).collect();
        let (rot, weight) = if a.weights {
            if toks.len() != width + 1 {
                return Err(Fail::Line(format!(
                    "expected {width} values for {} and a weight, found {}",
                    a.from,
                    toks.len()
                )));
            }
            let w = forms::number(toks[width]).map_err(|e| format!("weight: {e}"))?;
            if w < 0.0 {
                return Err(Fail::Line(format!("weight {w} is negative")));
            }
            (&toks[..width], w)
        } else {
            (&toks[..], 1.0)
        };
        let q = forms::parse(a.from, rot, opt)?;
        acc.add(&q, weight).map_err(|e| e.to_string())?;
        Ok(None)
    })?;
    let m = acc.finish().map_err(|e| Error::input(e.to_string()))?;
    let mut notes = Notes::default();
    let text = forms::format(a.to.unwrap_or(a.from), &m.rotation, opt, &mut notes)
        .map_err(|e| Error::input(format!("the mean: {e}")))?;
    writeln!(out, "{text}")?;
    if let Some(g) = notes.gimbal {
        writeln!(err, "the mean: {g}")?;
    }
    out.flush()?;
    Ok(())
}
