//! `rot slerp`: rotations at given times from keyframes (scipy `Slerp`).

use crate::error::{Error, Result};
use crate::forms::{self, Form, Notes, Options};
use crate::lines::{self, Fail, OnError};
use rotcore::Slerp;
use std::io::{BufRead, Write};

/// The options of `rot slerp`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  printf '0 0 0 1 0\\n2 0 0 1 90\\n' | rot slerp --from axis-angle --degrees --at 0.5,1
      0 0 1 22.5
      0 0 1 45.00000000000001
  printf '0 0 0 0 1\\n1 0 0 1 0\\n' | rot slerp --from quat --at 0.5
      0 0 0.7071067811865475 0.7071067811865476

Each keyframe line is `t v1 v2 ...`: the time, then the rotation; times
increase strictly. Between keyframes the rotation turns at constant rate
about a fixed axis along the shorter arc. A time outside the keyframes is
an error. Exit status: 0 success, 1 I/O failure, 2 bad input (the first
bad line is reported as `line N: …`) or a time out of range.")]
pub struct Args {
    /// Form of the keyframe rotations (as for convert).
    #[arg(long)]
    from: Form,
    /// Output form (default: the input form).
    #[arg(long)]
    to: Option<Form>,
    /// Times at which to interpolate, T1,T2,... (within the keyframe times).
    #[arg(long, allow_hyphen_values = true)]
    at: String,
    /// Angles in degrees.
    #[arg(long)]
    degrees: bool,
}

impl Args {
    /// Runs `rot slerp` on the standard streams.
    ///
    /// # Errors
    /// As [`run`].
    pub fn run(&self) -> Result {
        lines::on_std_streams(|input, out, err| run(self, input, out, err))
    }
}

/// Reads the keyframes of `input` and writes the rotation at each `--at`
/// time.
///
/// # Errors
/// Status 2 for a bad `--at`, a bad keyframe line, fewer than two
/// keyframes or a time outside them; 1 on I/O.
pub fn run(a: &Args, input: impl BufRead, out: &mut impl Write, err: &mut impl Write) -> Result {
    let opt = Options {
        degrees: a.degrees,
        orthonormalize: false,
    };
    let at = forms::tokens(&a.at)
        .map(forms::number)
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| Error::input(format!("--at: {e}")))?;
    if at.is_empty() {
        return Err(Error::input("--at needs at least one time"));
    }
    let width = a.from.tokens_per_rotation();
    let (mut times, mut keys) = (Vec::new(), Vec::new());
    lines::drive(input, out, err, OnError::Stop, |line, _| {
        let toks: Vec<&str> = forms::tokens(line).collect();
        if toks.len() != width + 1 {
            return Err(Fail::Line(format!(
                "expected a time and {width} values for {}, found {} values",
                a.from,
                toks.len()
            )));
        }
        let t = forms::number(toks[0]).map_err(|e| format!("time: {e}"))?;
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(Fail::Line(format!(
                    "time {t} does not increase (previous {prev})"
                )));
            }
        }
        keys.push(forms::parse(a.from, &toks[1..], opt)?);
        times.push(t);
        Ok(None)
    })?;
    let s = Slerp::try_new(&times, &keys).map_err(|e| Error::input(e.to_string()))?;
    let to = a.to.unwrap_or(a.from);
    for t in at {
        let bad = |e: String| Error::input(format!("--at {t}: {e}"));
        let q = s.at(t).map_err(|e| bad(e.to_string()))?;
        let mut notes = Notes::default();
        let text = forms::format(to, &q, opt, &mut notes).map_err(bad)?;
        writeln!(out, "{text}")?;
        if let Some(g) = notes.gimbal {
            writeln!(err, "--at {t}: {g}")?;
        }
    }
    out.flush()?;
    Ok(())
}
