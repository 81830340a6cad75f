//! `rot transform`: rotate the coordinates of a structure file and leave
//! every other byte as it was.
//!
//! Each format module finds its *edits* — byte ranges of the input holding
//! coordinates, anisotropic tensors and crystal-frame numbers — and the
//! new text for each is written in place; nothing else is touched.

pub mod atoms;
pub mod cif;
pub mod io;
pub mod pdb;
pub mod xyz;

pub(crate) use io::read_text;
pub use io::temp_path;

/// Writes `text` to `p` through a temporary file and a rename (see
/// [`io::write_output`]).
///
/// # Errors
/// As [`io::write_output`].
pub(crate) fn write_atomically(p: &Path, text: &str) -> Result<(), Error> {
    io::write_output(p, text, None)
}

use crate::error::Error;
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
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "pdb" | "ent" => Ok(Self::Pdb),
            "cif" | "mmcif" => Ok(Self::Cif),
            "xyz" => Ok(Self::Xyz),
            _ => Err(format!("unknown format {s:?}: expected pdb, cif or xyz")),
        }
    }
}

impl Format {
    /// From the file name: `.pdb`/`.ent`, `.cif`/`.mmcif`, `.xyz`, each
    /// optionally followed by `.gz`.
    pub fn from_path(p: &Path) -> Option<Self> {
        let name = p.file_name()?.to_str()?.to_ascii_lowercase();
        let name = name.strip_suffix(".gz").unwrap_or(&name);
        name.rsplit_once('.').and_then(|(_, ext)| ext.parse().ok())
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

/// What was done.
pub struct Summary {
    /// Atoms moved.
    pub atoms: usize,
    /// The device description.
    pub device: String,
    /// Seconds taken.
    pub seconds: f64,
}

/// Reads the input of a job that writes `output`: refuses to overwrite
/// it, and tells its format (`format`, else the name).
///
/// # Errors
/// Status 2 for the same file or an unknown format; read errors.
pub fn open_input(
    input: &Path,
    output: &Path,
    format: Option<Format>,
) -> Result<(Format, String), Error> {
    if same_file(input, output) {
        return Err(Error::input(format!(
            "refusing to overwrite the input file {}",
            input.display()
        )));
    }
    let format = format.or_else(|| Format::from_path(input)).ok_or_else(|| {
        Error::input(format!(
            "{}: cannot tell the format from the name; use --format",
            if io::is_std(input) {
                "standard input".into()
            } else {
                input.display().to_string()
            }
        ))
    })?;
    Ok((format, io::read_text(input)?))
}

pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    if io::is_std(a) || io::is_std(b) {
        return false;
    }
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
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

/// Runs a transform job.
///
/// # Errors
/// A message for the user: unreadable input, a bad record, refusal to
/// overwrite the input, a value that does not fit its field, I/O errors.
pub fn run(job: &Job) -> Result<Summary, Error> {
    let start = std::time::Instant::now();
    let (format, text) = open_input(&job.input, &job.output, job.format)?;
    // A byte-order mark is kept but not parsed: edits are offset past it.
    let bom = if text.starts_with('\u{feff}') { 3 } else { 0 };
    let in_file = |e: String| Error::input(format!("{}: {e}", job.input.display()));
    let parsed: Box<dyn Parsed> = match format {
        Format::Pdb => Box::new(pdb::parse(&text[bom..]).map_err(in_file)?),
        Format::Cif => Box::new(cif::parse(&text[bom..]).map_err(in_file)?),
        Format::Xyz => Box::new(xyz::parse(&text[bom..]).map_err(in_file)?),
    };
    let positions = parsed.positions();
    let file = job.input.display();
    if positions.is_empty() {
        return Err(Error::input(format!(
            "{file}: no atoms found (no {} coordinates; is --format right?)",
            match format {
                Format::Pdb => "ATOM/HETATM",
                Format::Cif => "_atom_site.Cartn_x/y/z",
                Format::Xyz => "XYZ",
            }
        )));
    }
    let t = job_transform(job, positions);
    if !(t.rotation.to_array().iter().all(|x| x.is_finite())
        && t.translation.to_array().iter().all(|x| x.is_finite()))
    {
        return Err(Error::input(format!(
            "{file}: the transform is not finite (--about or --translate overflows f64)"
        )));
    }
    let bar = progress(positions.len());
    bar.set_message("setting up the device");
    let rotator = rotgpu::Rotator::new(job.device).map_err(|e| Error::io(e.to_string()))?;
    let mut new = try_zeroed(positions.len()).map_err(|e| Error::io(format!("{file}: {e}")))?;
    // Files are f64 data: a GPU without SHADER_F64 would round through
    // f32, so such a device leaves the job to the CPU path (also f64).
    let (runner, device) = if rotator.f64_is_exact() {
        let on = rotator.describe_for(rotgpu::Workload::Transform);
        (rotator, on)
    } else {
        let why = format!(
            "{} lacks SHADER_F64; files are not rotated in f32",
            rotator.describe()
        );
        let cpu = rotgpu::Rotator::new(rotgpu::DeviceChoice::Cpu)
            .map_err(|e| Error::io(e.to_string()))?;
        (cpu, format!("cpu ({why})"))
    };
    bar.set_message(format!(
        "rotating {} atoms on {device} in f64",
        positions.len()
    ));
    runner
        .transform_f64(positions, &t, &mut new)
        .map_err(|e| Error::io(e.to_string()))?;
    let device = if device == "cpu" {
        format!("cpu in f64 ({})", runner.describe())
    } else {
        format!("{device} in f64")
    };
    if let Some(i) = new.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(Error::input(format!(
            "{file}: {}: the rotated coordinates are not finite",
            parsed.atom(i)
        )));
    }
    bar.set_message("writing the new coordinates");
    let mut edits = parsed
        .edits(&new, &t.rotation.to_matrix(), t.translation)
        .map_err(in_file)?;
    for e in &mut edits {
        e.start += bom;
        e.end += bom;
    }
    let out = apply_edits(&text, edits).map_err(Error::io)?;
    bar.finish_and_clear();
    for (what, line) in parsed.untouched() {
        eprintln!(
            "warning: {file}: {what} (from line {line}) left untouched: these operators map \
             the input's frame, not the rotated one (M' = R M Rᵀ, m' = R m + t − M' t)"
        );
    }
    io::write_output(&job.output, &out, Some(&job.input))?;
    Ok(Summary {
        atoms: positions.len(),
        device,
        seconds: start.elapsed().as_secs_f64(),
    })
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

/// A spinner with the current stage for large inputs (hidden for small
/// ones, and by indicatif when standard error is not a terminal).
fn progress(atoms: usize) -> indicatif::ProgressBar {
    if atoms < 200_000 {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(100));
    bar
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

/// `x` with `decimals` places, never `-0.000`.
pub fn decimal(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => s,
    }
}

/// [`decimal`] right-aligned in `width`, or `None` if it does not fit.
pub fn fixed(x: f64, width: usize, decimals: usize) -> Option<String> {
    if !x.is_finite() {
        return None;
    }
    let s = decimal(x, decimals);
    (s.len() <= width).then(|| format!("{s:>width$}"))
}
