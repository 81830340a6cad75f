//! `rot factorize`: goniometer angles that reach a target orientation.

use crate::forms::{self, fmt_num, Form, Options};
use rotcore::goniometer::AxisSolution;
use rotcore::{Diffractometer, Kappa, LockedCombination, Quaternion, ThreeAxes, Vec3};
use std::io::{BufRead, Write};

/// The axes to factorise about.
pub enum Geometry {
    /// Three axes a1 (first, nearest the crystal), a2, a3.
    Axes(ThreeAxes<f64>),
    /// Eulerian cradle ω, χ, φ (SPEC.md §3); solutions printed as ω χ φ.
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
                    .map(|s| {
                        let n: Vec<f64> = forms::tokens(s)
                            .map(|t| {
                                t.parse::<f64>()
                                    .map_err(|_| format!("--axes: {t:?} is not a number"))
                            })
                            .collect::<Result<_, _>>()?;
                        match n[..] {
                            [x, y, z] => Ok(Vec3::new(x, y, z)),
                            _ => Err(format!("--axes: {s:?} is not three numbers")),
                        }
                    })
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
                let f = Diffractometer::from_rotation(&r);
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
                let d = Diffractometer::from_rotation(&r).angles;
                let sol = k.from_euler(&d).map_err(|e| e.to_string())?;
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
    let (t, n) = sol.triples();
    let lines = t[..n].iter().map(|s| line(*s)).collect();
    let note = match sol {
        AxisSolution::Family { combination, value, .. } => Some(format!(
            "a one-parameter family: the first and last axes line up; only {} = {} is determinate (the example sets the first-applied angle to 0)",
            if *combination == LockedCombination::Sum { sum } else { diff },
            fmt_num(ang(*value))
        )),
        AxisSolution::One(_) => Some("the two solutions coincide (the target is at the edge of reach)".to_owned()),
        AxisSolution::Two(_) => None,
    };
    (lines, note)
}

/// Factorises every target line; returns the exit status (1 when a target
/// is unreachable, 2 for a bad line).
pub fn run(
    geometry: &Geometry,
    from: Form,
    opt: Options,
    input: impl BufRead,
    out: &mut impl Write,
    err: &mut impl Write,
) -> std::io::Result<i32> {
    let mut first = true;
    for (i, line) in input.lines().enumerate() {
        let line = line?;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let toks: Vec<&str> = forms::tokens(t).collect();
        let q = match forms::parse(from, &toks, opt) {
            Ok(q) => q,
            Err(e) => {
                out.flush()?;
                writeln!(err, "line {}: {e}", i + 1)?;
                return Ok(2);
            }
        };
        match geometry.solve(&q, opt) {
            Ok((lines, note)) => {
                if !first {
                    writeln!(out)?;
                }
                first = false;
                for l in lines {
                    writeln!(out, "{l}")?;
                }
                if let Some(n) = note {
                    writeln!(err, "line {}: {n}", i + 1)?;
                }
            }
            Err(e) => {
                out.flush()?;
                writeln!(err, "line {}: {e}", i + 1)?;
                return Ok(1);
            }
        }
    }
    out.flush()?;
    Ok(0)
}
