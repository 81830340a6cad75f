//! `rot rmsd-matrix`: the all-pairs RMSD matrix (after superposition) of
//! the models of one file or the frames of a trajectory, as text, CSV,
//! JSON, a heat map or a float32 `.npy` file.

use crate::device::{self, progress_bar};
use crate::error::{Error, Result};
use crate::output::Outputs;
use crate::report::text::{self, Cell, Column, Table};
use crate::report::Report;
use crate::structure::atoms::Selection;
use crate::structure::Format;
use crate::superpose::{load, weight_of, Ensemble, WeightKind};
use crate::traj::{self, FrameArgs};
use rotgpu::RmsdMatrix;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The options of `rot rmsd-matrix`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot rmsd-matrix nmr.pdb                       # the matrix as a table
  rot rmsd-matrix traj.cif.gz --select backbone --csv rmsd.csv --png rmsd.png
  rot rmsd-matrix nmr.pdb --json
  rot rmsd-matrix md.xtc --top md.gro --step 10 --npy rmsd.npy

Every pair of models is superposed on the selected atoms common to all models
(paired by chain, residue number, insertion code and name) and the RMSD after
the fit, in Å, is reported. --json prints {\"models\": [k, ...], \"atoms\": n,
\"rmsd\": [[...], ...]}; --csv writes a header row of model numbers and one row
per model; --png draws a heat map with a colour bar; --npy writes the F × F
matrix as float32 .npy (numpy.load(path, mmap_mode=\"r\") maps it). Trajectories
(.xtc, .trr, .dcd, with --top TOP: PDB, mmCIF or GRO, the same atoms in the same
order) are read a window of frames at a time, keeping only the selected atoms
of each; frames are numbered from 0 and --start/--stop/--step select them as
Python's range; --json then prints {\"frames\": [i, ...], \"atoms\": n,
\"rmsd\": [[...], ...]} and CSV labels rows by frame. `-` writes standard
output (then the report goes to standard error); no two outputs may name
the same file, and none is written unless all succeed.
Exit status: 0 success, 1 I/O failure, 2 bad input or usage.")]
pub struct Args {
    /// The multi-model file (PDB or mmCIF, optionally .gz) or trajectory
    /// (.xtc, .trr, .dcd, with --top).
    input: PathBuf,
    /// Trajectory input: the topology and the frames.
    #[command(flatten)]
    frames: FrameArgs,
    /// The atoms to fit and score on.
    #[arg(long, value_enum, default_value = "ca", value_name = "SEL")]
    select: Selection,
    /// Weights of the fits.
    #[arg(long, value_enum, default_value = "none")]
    weights: WeightKind,
    /// Write the matrix as CSV here.
    #[arg(long, value_name = "OUT")]
    csv: Option<PathBuf>,
    /// Print the matrix as one JSON object.
    #[arg(long)]
    json: bool,
    /// Draw a heat map (PNG) here.
    #[arg(long, value_name = "OUT")]
    png: Option<PathBuf>,
    /// Write the matrix as float32 .npy here (for numpy to memory-map).
    #[arg(long, value_name = "OUT")]
    npy: Option<PathBuf>,
    /// auto, cpu or gpu (auto: a hardware GPU where the job favours it,
    /// else the CPU).
    #[arg(long, default_value = "auto")]
    device: rotgpu::DeviceChoice,
    /// pdb or cif (default: from the file name).
    #[arg(long)]
    format: Option<Format>,
}

/// What the rows of a matrix are: model or frame numbers, and the atoms
/// fitted on.
struct Rows {
    /// `"model"` or `"frame"`.
    word: &'static str,
    /// The model or frame numbers.
    numbers: Vec<i64>,
    /// Atoms a set.
    atoms: usize,
}

/// Matrices with more rows than this are large as text: the note says to
/// use --npy.
const TEXT_ROWS: usize = 2000;

impl Args {
    /// Runs `rot rmsd-matrix`.
    ///
    /// # Errors
    /// Status 2 for bad options or input, 1 for I/O failures.
    pub fn run(&self) -> Result {
        if self.weights != WeightKind::Mass {
            device::probe_early(self.device); // overlaps the reading
        }
        // Parse: the outputs (refused before any work when they clash).
        let mut inputs = vec![self.input.as_path()];
        inputs.extend(self.frames.top.as_deref());
        let mut outputs = Outputs::new(&inputs);
        let csv = outputs.open_if(self.csv.as_ref(), None)?;
        let png = outputs.open_if(self.png.as_ref(), None)?;
        let npy = outputs.open_if(self.npy.as_ref(), None)?;
        // Read and compute: the models of one file or a trajectory's frames.
        let (m, rows) = if traj::is_trajectory(&self.input, &self.frames) {
            self.trajectory_matrix()?
        } else {
            self.ensemble_matrix()?
        };
        let text = self.json || self.csv.is_some() || (self.png.is_none() && npy.is_none());
        if text && rows.numbers.len() > TEXT_ROWS {
            eprintln!(
                "note: a {0} × {0} matrix is large as text; --npy OUT writes it as float32 \
                 for numpy to memory-map",
                rows.numbers.len()
            );
        }
        // Write and report.
        if let Some(slot) = csv {
            outputs.write(slot, csv_text(&m, &rows).as_bytes())?;
        }
        if let (Some(slot), Some(p)) = (png, &self.png) {
            let png = crate::heatmap::draw(&m, &rows.numbers)
                .map_err(|x| Error::io(format!("{}: {x}", p.display())))?;
            outputs.write(slot, &png)?;
        }
        if let Some(slot) = npy {
            outputs.write(slot, &npy_bytes(&m))?;
        }
        outputs.report(&self.report(&m, &rows), self.json)?;
        outputs.commit()
    }

    /// The matrix of the models of a multi-model file.
    fn ensemble_matrix(&self) -> Result<(RmsdMatrix, Rows)> {
        if self.frames.any_range() {
            return Err(Error::input(format!(
                "{}: --start, --stop and --step are for trajectories (.xtc, .trr, .dcd, with --top)",
                self.input.display()
            )));
        }
        let e = load(&self.input, self.format)?;
        let first = e.model(None)?;
        let ens = Ensemble::new(&e, first, self.select, self.weights)?;
        if ens.models.len() < 2 {
            eprintln!(
                "warning: {} has one model; the matrix is 1 × 1",
                self.input.display()
            );
        }
        let m = self.matrix(&ens.coords, ens.atoms, ens.weights.as_deref(), "models")?;
        let rows = Rows {
            word: "model",
            numbers: ens.models,
            atoms: ens.atoms,
        };
        Ok((m, rows))
    }

    /// The matrix of the selected frames of a trajectory: read a window at
    /// a time, only the selected atoms of each frame kept.
    fn trajectory_matrix(&self) -> Result<(RmsdMatrix, Rows)> {
        // The topology, the trajectory (atom counts checked), the atoms.
        let top_path = self.frames.top.as_deref().ok_or_else(|| {
            Error::input(format!(
                "{}: a trajectory needs --top TOP (PDB, mmCIF or GRO)",
                self.input.display()
            ))
        })?;
        let top = traj::topology(top_path)?;
        let mut reader = traj::open(&self.input, &top)?;
        let range = self.frames.range()?;
        traj::frames_selected(&self.input, &mut reader, range)?;
        let idx = traj::selected(&top, self.select)?;
        #[allow(clippy::cast_possible_truncation)]
        let weights: Option<Vec<f32>> = match self.weights {
            WeightKind::None => None,
            kind => Some(
                idx.iter()
                    .map(|&i| weight_of(&top.atoms[i], kind, &top.path).map(|w| w as f32))
                    .collect::<Result<_>>()?,
            ),
        };
        // Read: the selected atoms of every selected frame (each frame
        // decoded up to the last of them only).
        reader.set_needed(idx.iter().max().map(|&last| last + 1));
        let (mut coords, mut numbers) = (Vec::new(), Vec::new());
        let mut each = |w: &mut traj::Window| {
            for (f, &i) in w.frames.iter().zip(&w.index) {
                traj::gather(f, &idx, &mut coords);
                numbers.push(i64::try_from(i).unwrap_or(i64::MAX));
            }
            Ok(())
        };
        traj::stream(&mut reader, range, &mut each, None)?;
        // Compute.
        let m = self.matrix(&coords, idx.len(), weights.as_deref(), "frames")?;
        let atoms = idx.len();
        Ok((
            m,
            Rows {
                word: "frame",
                numbers,
                atoms,
            },
        ))
    }

    /// The matrix of F sets of `atoms` points on the chosen device (its
    /// line on stderr), with a progress bar for long CPU runs.
    fn matrix(
        &self,
        coords: &[[f32; 3]],
        atoms: usize,
        weights: Option<&[f32]>,
        what: &str,
    ) -> Result<RmsdMatrix> {
        let f = coords.len() / atoms.max(1);
        let pairs = f * f.saturating_sub(1) / 2;
        let w = rotgpu::Workload::RmsdMatrix;
        let (rotator, on) = device::batch(self.device, self.weights == WeightKind::Mass, w)?;
        eprintln!("{pairs} pairs of {f} {what} on {on}");
        let long = pairs * atoms >= 200_000_000;
        let bar = progress_bar(pairs as u64, long, "pairs");
        let inc = |n: usize| bar.inc(n as u64);
        let options = rotgpu::FitOptions::new()
            .with_weights(weights)
            .with_progress(&inc);
        let m = rotator
            .rmsd_matrix_with(coords, atoms, &options)
            .map_err(|e| device::fit_error(&self.input, &e))?;
        bar.finish_and_clear();
        Ok(m)
    }

    /// The report of the matrix: the table, or a summary naming the files
    /// the matrix went to.
    fn report<'a>(&'a self, m: &'a RmsdMatrix, rows: &'a Rows) -> MatrixReport<'a> {
        let numbers = Some(rows.numbers.as_slice());
        let frames = rows.word == "frame";
        let files = [
            ("wrote", &self.csv),
            ("drew", &self.png),
            ("wrote", &self.npy),
        ];
        let files = files
            .into_iter()
            .filter_map(|(verb, p)| Some((verb, p.as_deref()?)));
        MatrixReport {
            models: numbers.filter(|_| !frames),
            frames: numbers.filter(|_| frames),
            atoms: rows.atoms,
            rmsd: (0..rows.numbers.len()).map(|i| m.row(i)).collect(),
            rows,
            select: self.select,
            largest: m.max(),
            files: files.collect(),
        }
    }
}

/// The report of a matrix: its JSON (fixed keys: `"models"` or `"frames"`,
/// whichever the rows are, `"atoms"`, `"rmsd"`, the rows of the matrix)
/// and, skipped there, what the text adds.
#[derive(Serialize)]
struct MatrixReport<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    models: Option<&'a [i64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frames: Option<&'a [i64]>,
    atoms: usize,
    rmsd: Vec<&'a [f64]>,
    #[serde(skip)]
    rows: &'a Rows,
    #[serde(skip)]
    select: Selection,
    #[serde(skip)]
    largest: f64,
    /// The files written (verb, path); none: the matrix is the text.
    #[serde(skip)]
    files: Vec<(&'static str, &'a Path)>,
}

impl Report for MatrixReport<'_> {
    fn text(&self, s: &mut String) {
        let (f, word, sel) = (self.rows.numbers.len(), self.rows.word, self.select.name());
        if !self.files.is_empty() {
            let _ = write!(
                s,
                "{f} {word}s, {} {sel} atoms, largest RMSD {:.3} Å",
                self.atoms, self.largest
            );
            for (verb, p) in &self.files {
                s.push_str("; ");
                text::output(s, verb, p);
            }
            s.push('\n');
            return;
        }
        let _ = writeln!(
            s,
            "RMSD/Å after superposition on {} {sel} atoms, {f} {word}s",
            self.atoms
        );
        let mut columns = vec![Column::right("", 6, 0)];
        columns.resize(f + 1, Column::right(" ", 7, 3));
        let table = Table::new(columns);
        let mut cells: Vec<Cell<'_>> = vec![Cell::Text(word)];
        cells.extend(self.rows.numbers.iter().map(|&k| Cell::Int(k)));
        table.row(s, &cells);
        for (&k, row) in self.rows.numbers.iter().zip(&self.rmsd) {
            cells.clear();
            cells.push(Cell::Int(k));
            cells.extend(row.iter().map(|&v| Cell::Real(v)));
            table.row(s, &cells);
        }
    }
}

/// The matrix as a float32 `.npy` file (format 1.0: the magic, the header
/// dictionary padded with spaces to a multiple of 64 bytes, then the
/// values row-major, little-endian).
fn npy_bytes(m: &RmsdMatrix) -> Vec<u8> {
    let f = m.frames();
    let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({f}, {f}), }}");
    let pad = 64 - (10 + dict.len() + 1) % 64;
    let header = format!("{dict}{}\n", " ".repeat(pad % 64));
    let mut out = Vec::with_capacity(10 + header.len() + 4 * f * f);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    let len = u16::try_from(header.len()).unwrap_or(u16::MAX);
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    #[allow(clippy::cast_possible_truncation)]
    for v in m.as_slice() {
        out.extend_from_slice(&(*v as f32).to_le_bytes());
    }
    out
}

/// The matrix as CSV: a header row of model (frame) numbers, one row per
/// model (frame).
fn csv_text(m: &RmsdMatrix, rows: &Rows) -> String {
    let mut s = String::from(rows.word);
    for k in &rows.numbers {
        let _ = write!(s, ",{k}");
    }
    s.push('\n');
    for (i, k) in rows.numbers.iter().enumerate() {
        let _ = write!(s, "{k}");
        for v in m.row(i) {
            let _ = write!(s, ",{v:.6}");
        }
        s.push('\n');
    }
    s
}
