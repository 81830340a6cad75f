//! The rotation forms of the command line: parsing numbers into a rotation
//! and writing a rotation back in any form.

use rotcore::{
    AxisAngle, Diffractometer, EulerAngleSpec, EulerAngles, GibbsVector, LockedCombination,
    Matrix3, Mrp, Pqr, Quaternion, Rotation3, RotationError, RotationVector, Sign, Vec3,
};

/// Tolerance of the tool's checks: unit norms and orthogonality to 1e-6.
pub const TOLERANCE: f64 = 1e-6;

/// A rotation form named on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// 9 numbers, row-major.
    Matrix,
    /// λ μ ν ρ.
    Quat,
    /// l m n θ.
    AxisAngle,
    /// θ · axis.
    RotVec,
    /// tan(θ/2) · axis.
    Gibbs,
    /// tan(θ/4) · axis.
    Mrp,
    /// Three angles of a sequence.
    Euler(EulerAngleSpec),
    /// ω χ φ.
    Diffractometer,
    /// p q r and the signs of P Q R S.
    Pqr,
}

impl std::str::FromStr for Form {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "matrix" => Self::Matrix,
            "quat" => Self::Quat,
            "axis-angle" => Self::AxisAngle,
            "rotvec" => Self::RotVec,
            "gibbs" => Self::Gibbs,
            "mrp" => Self::Mrp,
            "diffractometer" => Self::Diffractometer,
            "pqr" => Self::Pqr,
            _ => {
                if let Some(seq) = s.strip_prefix("euler:") {
                    Self::Euler(
                        seq.parse()
                            .map_err(|e: RotationError| format!("{s}: {e}"))?,
                    )
                } else {
                    return Err(format!(
                        "unknown form {s:?}: expected matrix, quat, axis-angle, rotvec, gibbs, mrp, \
                         euler:SEQ, diffractometer or pqr"
                    ));
                }
            }
        })
    }
}

impl std::fmt::Display for Form {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Matrix => write!(f, "matrix"),
            Self::Quat => write!(f, "quat"),
            Self::AxisAngle => write!(f, "axis-angle"),
            Self::RotVec => write!(f, "rotvec"),
            Self::Gibbs => write!(f, "gibbs"),
            Self::Mrp => write!(f, "mrp"),
            Self::Euler(spec) => write!(f, "euler:{spec}"),
            Self::Diffractometer => write!(f, "diffractometer"),
            Self::Pqr => write!(f, "pqr"),
        }
    }
}

impl Form {
    /// How many numbers the form reads (pqr also reads a sign word).
    pub const fn arity(self) -> usize {
        match self {
            Self::Matrix => 9,
            Self::Quat | Self::AxisAngle => 4,
            _ => 3,
        }
    }

    /// How many tokens one rotation of this form takes on a line: its
    /// numbers, and for pqr the sign word.
    pub const fn tokens_per_rotation(self) -> usize {
        self.arity() + if matches!(self, Self::Pqr) { 1 } else { 0 }
    }
}

/// What parsing a rotation may report besides the rotation.
#[derive(Debug, Default)]
pub struct Notes {
    /// A gimbal-lock message for the output, if any.
    pub gimbal: Option<String>,
}

/// Options that change how numbers are read and written.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// Angles in degrees.
    pub degrees: bool,
    /// Project non-orthogonal matrices to the nearest rotation.
    pub orthonormalize: bool,
}

impl Options {
    fn angle_in(self, x: f64) -> f64 {
        if self.degrees {
            // Reduced first, so that 360 is exactly the identity.
            (x % 360.0).to_radians()
        } else {
            x
        }
    }
    fn angle_out(self, x: f64) -> f64 {
        if self.degrees {
            x.to_degrees()
        } else {
            x
        }
    }
}

/// Splits a line into tokens (spaces, tabs or commas).
pub fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
}

/// A token for a message: quoted, and shortened when long (a 1 MB token
/// is not echoed whole).
pub fn show(t: &str) -> String {
    const MAX: usize = 40;
    if t.len() <= MAX {
        return format!("{t:?}");
    }
    let mut end = MAX;
    while !t.is_char_boundary(end) {
        end -= 1;
    }
    format!("{:?}… ({} bytes)", &t[..end], t.len())
}

/// One number token: finite, or a message naming it.
pub fn number(t: &str) -> Result<f64, String> {
    let v: f64 = t
        .parse()
        .map_err(|_| format!("{} is not a number", show(t)))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{} is not finite", show(t)))
    }
}

fn numbers(toks: &[&str]) -> Result<Vec<f64>, String> {
    toks.iter().map(|t| number(t)).collect()
}

/// Three finite numbers `x,y,z` (commas or spaces) of the option `what`.
///
/// # Errors
/// A message naming the option and what was wrong.
pub fn parse_vec3(s: &str, what: &str) -> Result<Vec3<f64>, String> {
    let v = numbers(&tokens(s).collect::<Vec<_>>()).map_err(|e| format!("{what}: {e}"))?;
    match v[..] {
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("{what} {}: expected three numbers x,y,z", show(s))),
    }
}

/// Reads a rotation written `FORM:v1,v2,...` (the `--rotation` syntax):
/// FORM is any form `rot convert` reads, `euler:SEQ` included (the values
/// follow the last colon).
///
/// # Errors
/// A message for a missing colon, an unknown form or bad values.
///
/// # Examples
/// `parse_spec("euler:zyx:30,40,50", opt)` with `opt.degrees` set.
pub fn parse_spec(spec: &str, opt: Options) -> Result<Quaternion<f64>, String> {
    let (form, values) = spec
        .rsplit_once(':')
        .ok_or_else(|| format!("{}: expected FORM:v1,v2,...", show(spec)))?;
    let form: Form = form.parse()?;
    let toks: Vec<&str> = tokens(values).collect();
    parse(form, &toks, opt)
}

/// Reads a rotation of `form` from its tokens.
///
/// # Errors
/// A message saying what was wrong (count, number syntax, rotcore's checks).
pub fn parse(form: Form, toks: &[&str], opt: Options) -> Result<Quaternion<f64>, String> {
    let q = parse_unchecked(form, toks, opt)?;
    // Never a silent NaN: a conversion that overflowed is an error.
    let a = q.to_array();
    let n: f64 = a.iter().map(|x| x * x).sum();
    if a.iter().all(|x| x.is_finite()) && (n - 1.0).abs() <= 1e-9 {
        Ok(q)
    } else {
        Err(format!(
            "the {form} values overflow f64 in the conversion (got {})",
            a.map(fmt_msg).join(" ")
        ))
    }
}

fn parse_unchecked(form: Form, toks: &[&str], opt: Options) -> Result<Quaternion<f64>, String> {
    let want = form.tokens_per_rotation();
    if toks.len() != want {
        return Err(format!(
            "expected {want} values for {form}, found {}",
            toks.len()
        ));
    }
    let (num_toks, sign_tok) = if form == Form::Pqr {
        (&toks[..3], Some(toks[3]))
    } else {
        (toks, None)
    };
    let v = numbers(num_toks)?;
    let e = reason;
    let v3 = |i: usize| Vec3::new(v[i], v[i + 1], v[i + 2]);
    Ok(match form {
        Form::Matrix => matrix_rotation(&v, opt)?.to_quaternion(),
        Form::Quat => {
            Quaternion::try_new_with_tolerance(v[0], v[1], v[2], v[3], TOLERANCE).map_err(e)?
        }
        Form::AxisAngle => AxisAngle::try_new_with_tolerance(v3(0), opt.angle_in(v[3]), TOLERANCE)
            .map_err(e)?
            .to_quaternion(),
        Form::RotVec => rotation_vector(v3(0), opt).map_err(e)?.to_quaternion(),
        Form::Gibbs => GibbsVector::try_new(v3(0)).map_err(e)?.to_quaternion(),
        Form::Mrp => Mrp::try_new(v3(0)).map_err(e)?.to_quaternion(),
        Form::Euler(spec) => {
            EulerAngles::try_new(spec, [v[0], v[1], v[2]].map(|a| opt.angle_in(a)))
                .map_err(e)?
                .to_quaternion()
        }
        Form::Diffractometer => {
            Diffractometer::try_new(opt.angle_in(v[0]), opt.angle_in(v[1]), opt.angle_in(v[2]))
                .map_err(e)?
                .to_quaternion()
        }
        Form::Pqr => {
            let signs = parse_signs(sign_tok.unwrap_or_default())?;
            Pqr::try_new(v[0], v[1], v[2], signs)
                .map_err(e)?
                .to_quaternion()
        }
    })
}

/// A rotcore error in the tool's words: its advice names the tool's
/// options, not the library's constructors, and a norm far from 1 is
/// written in exponent form (not 309 digits).
fn reason(e: RotationError) -> String {
    match e {
        RotationError::NotUnit {
            what,
            norm,
            tolerance,
        } => {
            let shown = if (1e-4..1e6).contains(&norm) {
                format!("{norm}")
            } else {
                format!("{norm:e}")
            };
            format!(
                "{what} must be unit but its norm is {shown} (|norm - 1| exceeds {tolerance:e}); \
                 give it normalised"
            )
        }
        RotationError::NotOrthogonal {
            deviation,
            tolerance,
        } => format!(
            "matrix is not orthogonal: max |M^T M - I| = {deviation:e} exceeds {tolerance:e} \
             (rot convert and rot transform project it to the nearest rotation with \
             --orthonormalize)"
        ),
        other => other.to_string(),
    }
}

/// Nine numbers, row-major, as a rotation: checked, or projected with
/// `--orthonormalize`.
fn matrix_rotation(v: &[f64], opt: Options) -> Result<Rotation3<f64>, String> {
    let mut rows = [0.0; 9];
    rows.copy_from_slice(v);
    let m = Matrix3::from_row_major(rows);
    if opt.orthonormalize {
        nearest(&m)
    } else {
        Rotation3::try_from_matrix_with_tolerance(m, TOLERANCE).map_err(reason)
    }
}

/// A rotation vector θ·axis; in degrees, whole turns are removed first,
/// as for the other angles.
fn rotation_vector(r: Vec3<f64>, opt: Options) -> Result<RotationVector<f64>, RotationError> {
    let scale = if opt.degrees {
        let len = r.norm();
        let reduced = if len >= 360.0 {
            (len % 360.0) / len
        } else {
            1.0
        };
        reduced * 1f64.to_radians()
    } else {
        1.0
    };
    RotationVector::try_new(r * scale)
}

/// How far from orthogonal (max |MᵀM − I|) `--orthonormalize` accepts: the
/// rounding of matrices written with two or more decimals, not a
/// matrix that is something else.
pub const ORTHONORMALIZE_LIMIT: f64 = 1e-2;

/// The rotation nearest to `m`, for a matrix that is a proper rotation up to
/// the rounding of its digits; an improper, singular or clearly
/// non-orthogonal matrix is refused with the measured numbers.
///
/// # Errors
/// A message with the determinant or the deviation.
pub fn nearest(m: &Matrix3<f64>) -> Result<Rotation3<f64>, String> {
    let det = m.determinant();
    let dev = m.orthogonality_deviation();
    if !det.is_finite() || !dev.is_finite() {
        return Err("matrix elements must be finite".into());
    }
    if det <= 0.0 {
        return Err(format!(
            "--orthonormalize refuses a matrix with determinant {} (improper or singular: \
             no rotation is near it)",
            fmt_msg(det)
        ));
    }
    if dev > ORTHONORMALIZE_LIMIT {
        return Err(format!(
            "--orthonormalize refuses a matrix this far from orthogonal: max |MᵀM − I| = {} \
             (limit {ORTHONORMALIZE_LIMIT}; it fixes the rounding of written digits, not a \
             different matrix)",
            fmt_msg(dev)
        ));
    }
    Rotation3::try_nearest(m).map_err(|e| e.to_string())
}

/// Parses the sign word of the pqr form: four of `+`/`-` for P, Q, R, S.
fn parse_signs(s: &str) -> Result<[Sign; 4], String> {
    let chars: Vec<char> = s.chars().collect();
    let bad = || format!("{s:?}: the pqr sign word is four of + or - (signs of P, Q, R, S)");
    if chars.len() != 4 {
        return Err(bad());
    }
    let mut out = [Sign::Plus; 4];
    for (o, c) in out.iter_mut().zip(chars) {
        *o = Sign::from_char(c).ok_or_else(bad)?;
    }
    Ok(out)
}

/// Writes a rotation in `form`: numbers separated by single spaces, each
/// the shortest text that reads back as the same f64.
///
/// # Errors
/// When the form cannot hold the rotation (a half-turn as a Gibbs vector).
pub fn format(
    form: Form,
    q: &Quaternion<f64>,
    opt: Options,
    notes: &mut Notes,
) -> Result<String, String> {
    let e = |e: RotationError| e.to_string();
    let q = q.canonical();
    let mut out: Vec<f64> = Vec::new();
    let mut suffix = None;
    match form {
        Form::Matrix => out.extend(q.to_matrix().to_row_major()),
        Form::Quat => out.extend(q.to_array()),
        Form::AxisAngle => {
            let a = AxisAngle::from_quaternion(&q);
            out.extend(a.axis().to_array());
            out.push(opt.angle_out(a.angle()));
        }
        Form::RotVec => {
            let r = RotationVector::from_quaternion(&q).vector();
            let scale = if opt.degrees { 1f64.to_degrees() } else { 1.0 };
            out.extend((r * scale).to_array());
        }
        Form::Gibbs => out.extend(
            GibbsVector::try_from_quaternion(&q)
                .map_err(e)?
                .vector()
                .to_array(),
        ),
        Form::Mrp => out.extend(Mrp::from_quaternion(&q).vector().to_array()),
        Form::Euler(spec) => out.extend(euler_angles(spec, &q, opt, notes)),
        Form::Diffractometer => out.extend(diffractometer_angles(&q, opt, notes)),
        Form::Pqr => {
            let p = Pqr::from_quaternion(&q);
            out.extend(p.diagonal().to_array());
            suffix = Some(p.signs().iter().map(|s| s.to_char()).collect::<String>());
        }
    }
    let mut s: Vec<String> = out.into_iter().map(fmt_num).collect();
    s.extend(suffix);
    Ok(s.join(" "))
}

/// The angles of `spec` reaching `q` (a gimbal lock noted in `notes`).
fn euler_angles(
    spec: EulerAngleSpec,
    q: &Quaternion<f64>,
    opt: Options,
    notes: &mut Notes,
) -> [f64; 3] {
    let f = EulerAngles::factorize_quaternion(spec, q);
    if let Some(lock) = f.gimbal_lock {
        let name = match lock.combination {
            LockedCombination::Sum => "first + third",
            LockedCombination::Difference => "third - first",
        };
        let zero = match spec.frame {
            rotcore::EulerFrame::Extrinsic => "first",
            rotcore::EulerFrame::Intrinsic => "third",
        };
        notes.gimbal = Some(format!(
            "gimbal lock in {spec}: only {name} = {} is determinate; the {zero} angle \
             (applied first) is set to 0",
            fmt_num(opt.angle_out(lock.value))
        ));
    }
    f.angles.angles.map(|a| opt.angle_out(a))
}

/// ω, χ, φ reaching `q` (a gimbal lock noted in `notes`).
fn diffractometer_angles(q: &Quaternion<f64>, opt: Options, notes: &mut Notes) -> [f64; 3] {
    let f = Diffractometer::factorize(&q.to_rotation());
    if f.gimbal_lock.is_some() {
        let which = if f.angles.chi.abs() < 1.0 {
            "omega + phi"
        } else {
            "phi - omega"
        };
        notes.gimbal = Some(format!(
            "gimbal lock (chi = {}): the omega and phi axes coincide; only {which} is \
             determinate and phi is set to 0",
            fmt_num(opt.angle_out(f.angles.chi))
        ));
    }
    [f.angles.omega, f.angles.chi, f.angles.phi].map(|a| opt.angle_out(a))
}

/// The shortest text that reads back as the same f64 (no `-0`).
pub fn fmt_num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x}")
}

/// A number for a message: plain when moderate, with an exponent when very
/// large or small (`1.5e300`, not three hundred digits).
pub fn fmt_msg(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&a) {
        fmt_num(x)
    } else {
        format!("{x:e}")
    }
}
