//! `rot transform`: rotate the coordinates of a structure file and leave
//! every other byte as it was.
//!
//! Each format module finds its *edits* — byte ranges of the input holding
//! coordinates, anisotropic tensors and crystal-frame numbers — and the
//! new text for each is written in place; nothing else is touched.

pub mod atoms;
pub mod cif;
pub mod crystal;
pub mod gro;
pub mod hierarchy;
pub mod io;
pub mod pdb;
pub mod xyz;

use crate::error::Error;
use crate::output::Outputs;
use rotcore::{Matrix3, Quaternion, RigidTransform, Vec3};
use std::path::{Path, PathBuf};

/// Structure file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PDB (fixed columns).
    Pdb,
    /// mmCIF / PDBx.
    Cif,
    /// Plain XYZ (count, comment, then `element x y z` lines).
    Xyz,
    /// GROMACS GRO (one frame; nm in the file, Å in memory).
    Gro,
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "pdb" | "ent" => Ok(Self::Pdb),
            "cif" | "mmcif" => Ok(Self::Cif),
            "xyz" => Ok(Self::Xyz),
            "gro" => Ok(Self::Gro),
            _ => Err(format!(
                "unknown format {s:?}: expected pdb, cif, xyz or gro"
            )),
        }
    }
}

impl Format {
    /// From the file name: `.pdb`/`.ent`, `.cif`/`.mmcif`, `.xyz`, `.gro`, each
    /// optionally followed by `.gz`.
    pub fn from_path(p: &Path) -> Option<Self> {
        extension(p)?.parse().ok()
    }

    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pdb => "PDB",
            Self::Cif => "mmCIF",
            Self::Xyz => "XYZ",
            Self::Gro => "GRO",
        }
    }

    /// Refuses an output `out` whose name says another format than this
    /// one, the format written (an edit keeps the input's format; it never
    /// converts, and a PDB file named `.cif` would be misread). `-` and
    /// names of no known format pass.
    ///
    /// # Errors
    /// Status 2 naming both formats.
    pub fn check_output(self, out: &Path) -> Result<(), Error> {
        match Self::from_path(out) {
            Some(named) if named != self => Err(Error::input(format!(
                "{}: the name says {} but the output keeps the input's format, {} \
                 (rot does not convert between formats); name it for {}",
                out.display(),
                named.name(),
                self.name(),
                self.name()
            ))),
            _ => Ok(()),
        }
    }
}

/// One replacement of `input[start..end]` by `text`.
#[derive(Debug, Clone)]
pub struct Edit {
    /// Byte offset where the replaced text starts.
    pub start: usize,
    /// Byte offset after it.
    pub end: usize,
    /// New text.
    pub text: String,
}

/// Where an atom is, for messages: its line and (where the format has one)
/// its name.
#[derive(Clone, Debug)]
pub struct AtomRef {
    /// Line number (from 1).
    pub line: usize,
    /// Atom name or element; may be empty.
    pub name: String,
}

impl AtomRef {
    /// Where atom `a` is: its line and name.
    pub fn of(a: &atoms::Atom) -> Self {
        Self {
            line: a.line,
            name: a.name.clone(),
        }
    }
}

impl std::fmt::Display for AtomRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.name.is_empty() {
            write!(f, "line {}", self.line)
        } else {
            write!(f, "line {} (atom {})", self.line, self.name)
        }
    }
}

/// `Ok(x)` for a finite number.
///
/// # Errors
/// `Err(())` for NaN and ±∞.
pub fn finite(x: f64) -> Result<f64, ()> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(())
    }
}

/// What a format module hands back: atom positions, tensors and the edits
/// that write new values once they are known.
pub trait Parsed {
    /// Atom positions in file order.
    fn positions(&self) -> &[[f64; 3]];
    /// The line (and name) of atom `i`, for messages.
    fn atom(&self, i: usize) -> AtomRef;
    /// The identities of the atoms, in the order of [`Self::positions`]
    /// (none for formats without them: XYZ).
    fn atoms(&self) -> &[atoms::Atom] {
        &[]
    }
    /// The bonds the file lists (PDB CONECT records), resolved to atoms;
    /// none for formats without them.
    fn conect(&self) -> &[atoms::Conect] {
        &[]
    }
    /// Operators the file holds that are left as they were (MTRIX, BIOMT,
    /// `_pdbx_struct_oper_list`), with their first line, for a warning.
    fn untouched(&self) -> Vec<(String, usize)> {
        Vec::new()
    }
    /// Builds the edits for new positions, the rotation matrix R of the
    /// final transform and its translation (x' = R x + t).
    ///
    /// # Errors
    /// When a new value does not fit its field.
    fn edits(&self, new: &[[f64; 3]], r: &Matrix3<f64>, t: Vec3<f64>) -> Result<Vec<Edit>, String>;
}

/// Where the rotation is centred.
#[derive(Clone, Copy, Debug)]
pub enum About {
    /// The origin.
    Origin,
    /// The centroid of the atoms.
    Centroid,
    /// A given point.
    Point(Vec3<f64>),
}

/// A transform request.
pub struct Job {
    /// Input path.
    pub input: PathBuf,
    /// Output path.
    pub output: PathBuf,
    /// Format (None: from the input's extension).
    pub format: Option<Format>,
    /// The rotation.
    pub rotation: Quaternion<f64>,
    /// Centre of rotation.
    pub about: About,
    /// Translation applied after the rotation.
    pub translate: Vec3<f64>,
    /// Apply the inverse (passive reading).
    pub inverse: bool,
    /// Where to run.
    pub device: rotgpu::DeviceChoice,
}

/// What was done: the report of `rot transform` (on standard error).
#[derive(serde::Serialize)]
pub struct Summary {
    /// Atoms moved.
    pub atoms: usize,
    /// The device description.
    pub device: String,
    /// Seconds taken.
    pub seconds: f64,
}

impl crate::report::Report for Summary {
    fn text(&self, out: &mut String) {
        use std::fmt::Write as _;
        let (atoms, device, seconds) = (self.atoms, &self.device, self.seconds);
        let _ = writeln!(
            out,
            "{atoms} atoms transformed on {device} in {seconds:.3} s"
        );
    }
}

/// A structure file read once: its path, format and text.
pub struct Input {
    /// The path (`-`: standard input).
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// The text.
    pub text: String,
}

/// The last extension of `path`'s name, lower case, a final `.gz` passed
/// over (`1ABC.cif.gz` → `cif`).
fn extension(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_str()?.to_ascii_lowercase();
    let name = name.strip_suffix(".gz").unwrap_or(&name);
    name.rsplit_once('.').map(|(_, ext)| ext.to_owned())
}

/// The format of `path`: `format` when given, else from the name.
///
/// # Errors
/// Status 2 when neither tells it.
pub fn format_of(path: &Path, format: Option<Format>) -> Result<Format, Error> {
    format.or_else(|| Format::from_path(path)).ok_or_else(|| {
        // Files rot does not read as structures, said so (no --format
        // helps); trajectories by the trajectory readers' own names.
        let unread = if rottraj::Format::from_path(path).is_ok() {
            Some("a trajectory, not a structure")
        } else {
            match extension(path).as_deref() {
                Some("psf" | "prmtop" | "parm7" | "top" | "itp" | "tpr" | "mol2" | "sdf") => {
                    Some("a topology or molecule format rot does not read")
                }
                _ => None,
            }
        };
        Error::input(match unread {
            Some(what) => format!(
                "{}: {what}; give a PDB, mmCIF, GRO or XYZ file (for --top: one with the \
                 trajectory's atoms in its order)",
                shown(path)
            ),
            None => format!(
                "{}: cannot tell the format from the name; use --format (pdb, cif, xyz or gro)",
                shown(path)
            ),
        })
    })
}

/// `standard input` for `-`, else the path.
pub fn shown(path: &Path) -> String {
    if io::is_std(path) {
        "standard input".into()
    } else {
        path.display().to_string()
    }
}

impl Input {
    /// Reads `path` (`-`: standard input, read once), its format from
    /// `format` or the name.
    ///
    /// # Errors
    /// Status 2 for an unknown format, bad gzip or non-UTF-8 text; 1 when
    /// it cannot be read.
    pub fn load(path: &Path, format: Option<Format>) -> Result<Self, Error> {
        let format = format_of(path, format)?;
        Ok(Self {
            path: path.to_owned(),
            format,
            text: io::read_text(path)?,
        })
    }

    /// The length of a UTF-8 byte-order mark at the start (kept, not parsed).
    fn bom(&self) -> usize {
        if self.text.starts_with('\u{feff}') {
            3
        } else {
            0
        }
    }

    /// A message about this file.
    pub fn error(&self, e: impl std::fmt::Display) -> Error {
        Error::input(format!("{}: {e}", shown(&self.path)))
    }

    /// The format module's reading: positions and the edits to write them.
    ///
    /// # Errors
    /// Status 2 naming the line of a bad record.
    pub fn parse(&self) -> Result<Box<dyn Parsed>, Error> {
        let t = &self.text[self.bom()..];
        Ok(match self.format {
            Format::Pdb => Box::new(pdb::parse(t).map_err(|e| self.error(e))?),
            Format::Cif => Box::new(cif::parse(t).map_err(|e| self.error(e))?),
            Format::Xyz => Box::new(xyz::parse(t).map_err(|e| self.error(e))?),
            Format::Gro => Box::new(gro::parse(t).map_err(|e| self.error(e))?),
        })
    }

    /// The text with the positions `new`, the rotation matrix `r` and
    /// translation `t` of the transform written in place.
    ///
    /// # Errors
    /// Status 2 for a value that does not fit its field.
    pub fn rewrite(
        &self,
        parsed: &dyn Parsed,
        new: &[[f64; 3]],
        r: &Matrix3<f64>,
        t: Vec3<f64>,
    ) -> Result<String, Error> {
        let bom = self.bom();
        let mut edits = parsed.edits(new, r, t).map_err(|e| self.error(e))?;
        for e in &mut edits {
            e.start += bom;
            e.end += bom;
        }
        apply_edits(&self.text, edits).map_err(Error::io)
    }
}

/// The rigid transform of a job: rotation about the centre, then the
/// translation; inverted for the passive reading.
pub fn job_transform(job: &Job, positions: &[[f64; 3]]) -> RigidTransform<f64> {
    let centre = match job.about {
        About::Origin => Vec3::ZERO,
        About::Point(p) => p,
        About::Centroid => {
            let n = positions.len().max(1);
            #[allow(clippy::cast_precision_loss)]
            let s = positions
                .iter()
                .fold(Vec3::ZERO, |a, p| a + Vec3::from_array(*p))
                / n as f64;
            s
        }
    };
    let t = RigidTransform::rotation_about_point(job.rotation, centre);
    let t = RigidTransform::new(t.rotation, t.translation + job.translate);
    if job.inverse {
        t.inverse()
    } else {
        t
    }
}

/// Runs a transform job: opens the output (refusing the input), reads the
/// input once, transforms it, commits.
///
/// # Errors
/// A message for the user: unreadable input, a bad record, refusal to
/// overwrite the input, a value that does not fit its field, I/O errors.
pub fn run(job: &Job) -> Result<Summary, Error> {
    let start = std::time::Instant::now();
    let mut outputs = Outputs::new(&[&job.input]);
    let slot = outputs.open(&job.output, Some(&job.input))?;
    let input = Input::load(&job.input, job.format)?;
    let (text, mut summary) = transform(&input, job)?;
    outputs.write(slot, text.as_bytes())?;
    outputs.commit()?;
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}

/// Transforms a read input as `job` says (its input path is not read
/// again): the new text and what was done.
///
/// # Errors
/// As [`run`].
pub fn transform(input: &Input, job: &Job) -> Result<(String, Summary), Error> {
    input.format.check_output(&job.output)?;
    let parsed = input.parse()?;
    let positions = parsed.positions();
    let file = shown(&input.path);
    if positions.is_empty() {
        return Err(input.error(format!(
            "no atoms found (no {} coordinates; is --format right?)",
            match input.format {
                Format::Pdb => "ATOM/HETATM",
                Format::Cif => "_atom_site.Cartn_x/y/z",
                Format::Xyz => "XYZ",
                Format::Gro => "GRO",
            }
        )));
    }
    let t = job_transform(job, positions);
    if !(t.rotation.to_array().iter().all(|x| x.is_finite())
        && t.translation.to_array().iter().all(|x| x.is_finite()))
    {
        return Err(
            input.error("the transform is not finite (--about or --translate overflows f64)")
        );
    }
    let bar = crate::device::spinner(positions.len());
    bar.set_message("setting up the device");
    let (runner, device) = crate::device::f64_files(job.device)?;
    let mut new = try_zeroed(positions.len()).map_err(|e| Error::io(format!("{file}: {e}")))?;
    bar.set_message(format!("rotating {} atoms on {device}", positions.len()));
    runner
        .transform_f64(positions, &t, &mut new)
        .map_err(|e| Error::io(e.to_string()))?;
    if let Some(i) = new.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(input.error(format!(
            "{}: the rotated coordinates are not finite",
            parsed.atom(i)
        )));
    }
    bar.set_message("writing the new coordinates");
    let out = input.rewrite(
        parsed.as_ref(),
        &new,
        &t.rotation.to_matrix(),
        t.translation,
    )?;
    bar.finish_and_clear();
    for (what, line) in parsed.untouched() {
        eprintln!(
            "warning: {file}: {what} (from line {line}) left untouched: these operators map \
             the input's frame, not the rotated one (M' = R M Rᵀ, m' = R m + t − M' t)"
        );
    }
    let summary = Summary {
        atoms: positions.len(),
        device,
        seconds: 0.0,
    };
    Ok((out, summary))
}

/// A zeroed buffer of `n` points, or a message when memory is short.
fn try_zeroed(n: usize) -> Result<Vec<[f64; 3]>, String> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        format!(
            "not enough memory for {n} atoms ({} bytes)",
            n.saturating_mul(24)
        )
    })?;
    v.resize(n, [0.0; 3]);
    Ok(v)
}

/// Applies non-overlapping edits to `text`.
///
/// # Errors
/// On overlapping edits (a bug in a format module).
pub fn apply_edits(text: &str, mut edits: Vec<Edit>) -> Result<String, String> {
    edits.sort_by_key(|e| e.start);
    let mut out = String::with_capacity(text.len() + text.len() / 16);
    let mut at = 0;
    for e in edits {
        if e.start < at {
            return Err(format!(
                "internal error: overlapping edits at byte {}",
                e.start
            ));
        }
        if text[e.start..e.end].contains(['\n', '\r']) {
            return Err(format!(
                "internal error: an edit at byte {} would cover a line ending",
                e.start
            ));
        }
        out.push_str(&text[at..e.start]);
        out.push_str(&e.text);
        at = e.end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

/// `R U Rᵀ` for a symmetric tensor given as (U11, U22, U33, U12, U13, U23).
pub fn rotate_tensor(r: &Matrix3<f64>, u: [f64; 6]) -> [f64; 6] {
    let m = Matrix3::from_rows([[u[0], u[3], u[4]], [u[3], u[1], u[5]], [u[4], u[5], u[2]]]);
    let p = r.mul_mat(&m).mul_mat(&r.transpose());
    [
        p.m[0][0], p.m[1][1], p.m[2][2], p.m[0][1], p.m[0][2], p.m[1][2],
    ]
}

/// New crystal-frame matrix and vector so that fractional coordinates are
/// kept: `S' = S Rᵀ`, `u' = u − S Rᵀ t` for `x' = R x + t`.
pub fn reframe(
    s: &Matrix3<f64>,
    u: Vec3<f64>,
    r: &Matrix3<f64>,
    t: Vec3<f64>,
) -> (Matrix3<f64>, Vec3<f64>) {
    let s2 = s.mul_mat(&r.transpose());
    (s2, u - s2.mul_vec(t))
}

/// `x` with `decimals` places, never `-0.000`: the f64 correctly rounded,
/// as `format!("{x:.decimals$}")` writes it.
pub fn decimal(x: f64, decimals: usize) -> String {
    let mut b = Vec::with_capacity(24);
    push_decimal(&mut b, x, decimals);
    String::from_utf8(b).unwrap_or_default()
}

/// [`decimal`] appended to `buf`. The digits are written directly when
/// `|x| 10^decimals` is below 10^15 and not within its rounding error of a
/// half (where scaling cannot change the rounding); otherwise, and for
/// ties, through `format!`, which rounds the exact binary value.
pub fn push_decimal(buf: &mut Vec<u8>, x: f64, decimals: usize) {
    const POW: [f64; 10] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
    let s = x.abs() * POW.get(decimals).copied().unwrap_or(f64::INFINITY);
    let frac = s - s.floor();
    if s < 1e15 && (frac - 0.5).abs() > s * 1e-15 + 1e-12 {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let mut v = s.round() as u64;
        let mut tmp = [0u8; 40];
        let mut i = tmp.len();
        for _ in 0..decimals {
            i -= 1;
            tmp[i] = b'0' + (v % 10) as u8;
            v /= 10;
        }
        if decimals > 0 {
            i -= 1;
            tmp[i] = b'.';
        }
        loop {
            i -= 1;
            tmp[i] = b'0' + (v % 10) as u8;
            v /= 10;
            if v == 0 {
                break;
            }
        }
        if x < 0.0 && tmp[i..].iter().any(|c| (b'1'..=b'9').contains(c)) {
            buf.push(b'-');
        }
        buf.extend_from_slice(&tmp[i..]);
        return;
    }
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => {
            buf.extend_from_slice(rest.as_bytes())
        }
        _ => buf.extend_from_slice(s.as_bytes()),
    }
}

/// [`decimal`] right-aligned in `width`, or `None` if it does not fit.
pub fn fixed(x: f64, width: usize, decimals: usize) -> Option<String> {
    if !x.is_finite() {
        return None;
    }
    let s = decimal(x, decimals);
    (s.len() <= width).then(|| {
        let mut t = " ".repeat(width - s.len());
        t.push_str(&s);
        t
    })
}
