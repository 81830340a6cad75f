//! `rot factorize`: goniometer angles that reach a target orientation.

use crate::error::{self, Error};
use crate::forms::{self, fmt_num, Form, Options};
use crate::lines::{self, OnError};
use rotcore::AxisSolution;
use rotcore::{Diffractometer, Kappa, LockedCombination, Quaternion, ThreeAxes, Vec3};
use std::io::{BufRead, Write};

/// The options of `rot factorize`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  echo '0 90 0' | rot factorize --from diffractometer --geometry kappa --alpha 50 --degrees
      -57.045164673286884 134.75592738362357 -57.04516467328689
      -122.95483532671314 -134.75592738362357 -122.95483532671314
  echo '0 0 1 40' | rot factorize --from axis-angle --degrees --axes '0,0,1;1,0,0;0,0,1'
      0 0 40

Each target's solutions form one group; groups are separated by a blank line
and a target without a solution leaves its group empty.
Exit status: 0 success, 1 I/O failure, 2 bad input or usage, or a target
that no setting reaches (each reported as `line N: …`; later lines are
still solved).")]
pub struct Args {
    /// Form of the input lines (as for convert).
    #[arg(long, default_value = "quat")]
    from: Form,
    /// A preset: euler or kappa.
    #[arg(long)]
    geometry: Option<String>,
    /// Kappa tilt α in degrees.
    #[arg(long, default_value_t = 50.0, allow_hyphen_values = true)]
    alpha: f64,
    /// Three axes x,y,z;x,y,z;x,y,z, the first applied first (nearest the crystal).
    #[arg(long, allow_hyphen_values = true)]
    axes: Option<String>,
    /// Angles in degrees, input and output.
    #[arg(long)]
    degrees: bool,
}

impl Args {
    /// Runs `rot factorize` on the standard streams.
    ///
    /// # Errors
    /// Status 2 for bad options, bad or unreachable lines; 1 on I/O errors.
    pub fn run(&self) -> error::Result {
        let opt = Options {
            degrees: self.degrees,
            orthonormalize: false,
        };
        let g = Geometry::from_args(self.geometry.as_deref(), self.axes.as_deref(), self.alpha)
            .map_err(Error::input)?;
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        run(
            &g,
            self.from,
            opt,
            std::io::stdin().lock(),
            &mut out,
            &mut std::io::stderr().lock(),
        )
    }
}

/// The axes to factorise about.
pub enum Geometry {
    /// Three axes a1 (first, nearest the crystal), a2, a3.
    Axes(ThreeAxes<f64>),
    /// Eulerian cradle ω, χ, φ (docs/SPEC.md §3); solutions printed as ω χ φ.
    Euler,
    /// Kappa with tilt α; solutions printed as ω_κ κ φ_κ.
    Kappa(Kappa<f64>),
}

impl Geometry {
    /// From the command-line options.
    ///
    /// # Errors
    /// A message for bad axes or an unknown geometry.
    pub fn from_args(
        geometry: Option<&str>,
        axes: Option<&str>,
        alpha_deg: f64,
    ) -> Result<Self, String> {
        match (geometry, axes) {
            (Some("euler"), None) => Ok(Self::Euler),
            (Some("kappa"), None) => Kappa::try_new(alpha_deg.to_radians())
                .map(Self::Kappa)
                .map_err(|e| e.to_string()),
            (None, Some(a)) => {
                let v: Vec<Vec3<f64>> = a
                    .split(';')
                    .map(|s| forms::parse_vec3(s, "--axes"))
                    .collect::<Result<_, _>>()?;
                match v[..] {
                    [a1, a2, a3] => ThreeAxes::try_new(a1, a2, a3)
                        .map(Self::Axes)
                        .map_err(|e| e.to_string()),
                    _ => Err(
                        "--axes takes three axes: x,y,z;x,y,z;x,y,z (first applied first)".into(),
                    ),
                }
            }
            (Some(g), None) => Err(format!("unknown geometry {g:?}: expected euler or kappa")),
            (None, None) => Err("give --geometry euler|kappa or --axes x,y,z;x,y,z;x,y,z".into()),
            (Some(_), Some(_)) => Err("give either --geometry or --axes, not both".into()),
        }
    }

    /// Solution lines for one target, or the reason there is none.
    fn solve(
        &self,
        q: &Quaternion<f64>,
        opt: Options,
    ) -> Result<(Vec<String>, Option<String>), String> {
        let r = q.to_rotation();
        let ang = |x: f64| if opt.degrees { x.to_degrees() } else { x };
        let line = |v: [f64; 3]| v.map(|x| fmt_num(ang(x))).join(" ");
        match self {
            Self::Euler => {
                let f = Diffractometer::factorize(&r);
                let d = f.angles;
                let a = d.alternative();
                let note = f.gimbal_lock.map(|_| "gimbal lock: the omega and phi axes coincide (chi = 0 or 180); phi is set to 0 and only omega + phi (chi = 0) or phi - omega (chi = 180) is determinate".to_owned());
                let mut out = vec![line([d.omega, d.chi, d.phi])];
                if note.is_none() {
                    out.push(line([a.omega, a.chi, a.phi]));
                }
                Ok((out, note))
            }
            Self::Kappa(k) => {
                let d = Diffractometer::factorize(&r).angles;
                let sol = k.kappa_settings(&d).map_err(|e| e.to_string())?;
                Ok(render(
                    &sol,
                    |t| line([t[2], t[1], t[0]]),
                    ang,
                    "omega_k + phi_k",
                    "phi_k - omega_k",
                ))
            }
            Self::Axes(g) => {
                let sol = g.solve(&r).map_err(|e| e.to_string())?;
                Ok(render(
                    &sol,
                    line,
                    ang,
                    "theta1 + theta3",
                    "theta3 - theta1",
                ))
            }
        }
    }
}

fn render(
    sol: &AxisSolution<f64>,
    line: impl Fn([f64; 3]) -> String,
    ang: impl Fn(f64) -> f64,
    sum: &str,
    diff: &str,
) -> (Vec<String>, Option<String>) {
    let (t, mut n) = sol.triples();
    // At the edge of reach the two solutions meet: one line and a note,
    // never the same setting twice.
    let same_angle = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(std::f64::consts::TAU);
        d.min(std::f64::consts::TAU - d) < 1e-9
    };
    let coincide = n == 2 && (0..3).all(|k| same_angle(t[0][k], t[1][k]));
    if coincide {
        n = 1;
    }
    let lines = t[..n].iter().map(|s| line(*s)).collect();
    let note = match sol {
        AxisSolution::Family { combination, value, .. } => Some(format!(
            "a one-parameter family: the first and last axes line up; only {} = {} is determinate (the example sets the first-applied angle to 0)",
            if *combination == LockedCombination::Sum { sum } else { diff },
            fmt_num(ang(*value))
        )),
        AxisSolution::One(_) => Some("the two solutions coincide (the target is at the edge of reach)".to_owned()),
        AxisSolution::Two(_) if coincide => Some("the two solutions coincide (the target is at the edge of reach)".to_owned()),
        AxisSolution::Two(_) => None,
    };
    (lines, note)
}

/// Factorises every target line, going on after a line without a solution:
/// each target's solutions form one group, groups are separated by a blank
/// line, and a target that fails leaves its group empty (so the k-th group
/// always answers the k-th target).
///
/// # Errors
/// As [`lines::drive`]: status 2 at the end when any line was bad or
/// unreachable (each reported as `line N: …`).
pub fn run(
    geometry: &Geometry,
    from: Form,
    opt: Options,
    input: impl BufRead,
    out: &mut impl Write,
    err: &mut impl Write,
) -> error::Result {
    let mut first = true;
    lines::drive(input, out, err, OnError::Continue, |line, out| {
        if !first {
            writeln!(out)?;
        }
        first = false;
        let toks: Vec<&str> = forms::tokens(line).collect();
        let q = forms::parse(from, &toks, opt)?;
        let (lines, note) = geometry.solve(&q, opt)?;
        for l in lines {
            writeln!(out, "{l}")?;
        }
        Ok(note)
    })
}
