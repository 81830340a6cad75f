//! `rot random`: uniform random rotations, one per line.
//!
//! The generator is SplitMix64 (Steele, Lea & Flood, "Fast splittable
//! pseudorandom number generators", OOPSLA 2014), written out here so that
//! a seed gives the same rotations in every release and on every platform
//! (a generator from a crate may change its stream between versions). Each
//! rotation takes three 53-bit uniforms, turned into a rotation by
//! Shoemake's method ([`rotcore::Quaternion::random`]).

use crate::error::Result;
use crate::forms::{self, Form, Notes, Options};
use rotcore::{Quaternion, UniformSource};
use std::io::Write;

/// The options of `rot random`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot random --count 2 --seed 1
      -0.658129183418436 -0.01744714190639436 -0.1363812869230068 0.7402443648887206
      0.2557372263266478 -0.7001708748691142 -0.6644161850629069 0.053947660581578086
  rot random --count 1000 --seed 7 --to euler:ZYZ --degrees

The rotations are uniform on SO(3) (Shoemake 1992); the same seed gives the
same lines in every release. Exit status: 0 success, 1 I/O failure, 2 usage.")]
pub struct Args {
    /// Number of rotations.
    #[arg(long)]
    count: u64,
    /// Seed (the same seed gives the same lines); default: from the clock.
    #[arg(long)]
    seed: Option<u64>,
    /// Output form (as for convert).
    #[arg(long, default_value = "quat")]
    to: Form,
    /// Angles in degrees.
    #[arg(long)]
    degrees: bool,
}

/// SplitMix64: a 64-bit state advanced by the golden-ratio increment and
/// hashed by two xor-shift-multiply rounds.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

impl UniformSource<f64> for SplitMix64 {
    #[allow(clippy::cast_precision_loss)]
    fn next_uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn seed_from_clock() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| {
            d.as_secs()
                .wrapping_mul(1_000_000_007)
                .wrapping_add(u64::from(d.subsec_nanos()))
        })
}

impl Args {
    /// Runs `rot random` on standard output.
    ///
    /// # Errors
    /// Status 1 on an I/O error (a closed pipe is quiet).
    pub fn run(&self) -> Result {
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        run(self, &mut out, &mut std::io::stderr().lock())
    }
}

/// Writes `a.count` rotations to `out` (gimbal-lock notes of Euler output
/// to `err` as `line N: …`, N the output line).
///
/// # Errors
/// I/O errors; a form that cannot hold a rotation (a Gibbs vector of a
/// half-turn, probability zero) is reported as bad input.
pub fn run(a: &Args, out: &mut impl Write, err: &mut impl Write) -> Result {
    let mut rng = SplitMix64::new(a.seed.unwrap_or_else(seed_from_clock));
    let opt = Options {
        degrees: a.degrees,
        orthonormalize: false,
    };
    for i in 1..=a.count {
        let q = Quaternion::random(&mut rng);
        let mut notes = Notes::default();
        let text = forms::format(a.to, &q, opt, &mut notes)
            .map_err(|e| crate::error::Error::input(format!("rotation {i}: {e}")))?;
        writeln!(out, "{text}")?;
        if let Some(g) = notes.gimbal {
            writeln!(err, "line {i}: {g}")?;
        }
    }
    out.flush()?;
    Ok(())
}
