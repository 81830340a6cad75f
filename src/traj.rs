//! The trajectory side of `rot superpose --ensemble` and `rot rmsd-matrix`:
//! the options that select frames, the topology (read through the one
//! structure model: PDB, mmCIF or GRO), the trajectory readers and writers
//! of `rottraj`, and the one streaming loop — a bounded window of frames
//! read on one thread, fitted on the caller's, written on a third — so
//! that memory does not grow with the number of frames.

use crate::error::{Error, Result};
use crate::structure::atoms::Selection;
use crate::superpose::{load, Loaded};
use rottraj::{Frame, FrameRange, Reader, TrajError};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

/// The options of a trajectory input.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct FrameArgs {
    /// The topology of a trajectory (PDB, mmCIF or GRO): the same atoms in
    /// the same order as every frame.
    #[arg(long, value_name = "TOP")]
    pub top: Option<std::path::PathBuf>,
    /// The first frame (frames are numbered from 0 in the file).
    #[arg(long, value_name = "B")]
    pub start: Option<i64>,
    /// The frame to stop before (exclusive, as Python's range).
    #[arg(long, value_name = "E")]
    pub stop: Option<i64>,
    /// Every S-th frame from --start.
    #[arg(long, value_name = "S")]
    pub step: Option<i64>,
}

/// The bytes of frames one window holds (a window is read, fitted and
/// written while the next is read): small enough that the peak memory of
/// a long trajectory is that of a few windows.
const WINDOW_BYTES: usize = 4 << 20;

impl FrameArgs {
    /// The frame selection.
    ///
    /// # Errors
    /// Status 2 for a negative frame number or a step below 1, in
    /// rottraj's words (the options are parsed as `i64` so that a `-1`
    /// reaches them).
    pub fn range(&self) -> Result<FrameRange> {
        FrameRange::new(self.start, self.stop, self.step).map_err(|e| Error::input(e.to_string()))
    }

    /// Whether any frame option was given (they need a trajectory).
    pub fn any_range(&self) -> bool {
        self.start.is_some() || self.stop.is_some() || self.step.is_some()
    }
}

/// Whether `path` is read as a trajectory: a `.xtc`, `.trr` or `.dcd` name, or
/// any name that is not a structure file's when `--top` is given (so that
/// an unknown extension is refused as a trajectory format). A multi-model
/// PDB or mmCIF file is read as before, with a warning for a `--top` it
/// does not need.
pub fn is_trajectory(path: &Path, args: &FrameArgs) -> bool {
    let structure = crate::structure::Format::from_path(path).is_some();
    if structure && args.top.is_some() {
        eprintln!(
            "warning: {} is a multi-model structure file; --top is not needed and is ignored",
            path.display()
        );
    }
    rottraj::Format::from_path(path).is_ok() || (args.top.is_some() && !structure)
}

/// A trajectory error as a status: the operating system's refusal 1,
/// anything about the data (truncated, corrupt, NaN, counts, format) 2.
pub fn traj_error(e: &TrajError) -> Error {
    match e {
        TrajError::Io { .. } => Error::io(e.to_string()),
        _ => Error::input(e.to_string()),
    }
}

/// The topology: the first model of `path`, its atoms numbered 0, 1, … in
/// file order (the order of a frame's positions).
///
/// # Errors
/// As [`load`].
pub fn topology(path: &Path) -> Result<Loaded> {
    Ok(load(path, None)?.first_model())
}

/// The frame atoms `sel` picks of `top` (one per key, in order).
///
/// # Errors
/// Status 2 for duplicate atoms or none selected.
pub fn selected(top: &Loaded, sel: Selection) -> Result<Vec<usize>> {
    let model = top.model(None)?;
    let (list, _) = crate::structure::atoms::index_model(&top.atoms, model, sel)
        .map_err(|e| Error::input(format!("{}: {e}", top.path.display())))?;
    if list.is_empty() {
        return Err(Error::input(format!(
            "{}: no {} atoms to fit on",
            top.path.display(),
            sel.name()
        )));
    }
    Ok(list.iter().map(|a| a.index).collect())
}

/// Opens trajectory `path` and checks that its frames have `atoms` atoms.
///
/// # Errors
/// Status 2 for an unknown extension, a bad header or another atom count
/// (both counts named), 1 when it cannot be read.
pub fn open(path: &Path, top: &Loaded) -> Result<Reader> {
    let reader = rottraj::open(path).map_err(|e| traj_error(&e))?;
    let (n, t) = (reader.n_atoms(), top.atoms.len());
    if n != t {
        return Err(Error::input(format!(
            "{}: {n} atoms a frame, but the topology {} has {t}",
            path.display(),
            top.path.display()
        )));
    }
    Ok(reader)
}

/// How many frames of `path` (open in `reader`) `range` selects.
///
/// # Errors
/// Status 2 when it selects none (an empty aligned file or matrix would
/// pass for a result), naming the file's frame count; 1 or 2 as [`open`]
/// when the frames cannot be counted.
pub fn frames_selected(path: &Path, reader: &mut Reader, range: FrameRange) -> Result<usize> {
    let n = reader.n_frames().map_err(|e| traj_error(&e))?;
    match range.indices(n).count() {
        0 => Err(Error::input(format!(
            "{}: no frames selected (the file has {n} frames, numbered from 0)",
            path.display()
        ))),
        k => Ok(k),
    }
}

/// Frame `k` of `path` (a reader of its own).
///
/// # Errors
/// Status 2 when the file has no frame `k`, or as [`open`].
pub fn frame_at(path: &Path, k: usize) -> Result<Frame> {
    let mut r = rottraj::open(path).map_err(|e| traj_error(&e))?;
    let mut f = Frame::default();
    if !r.seek(k).map_err(|e| traj_error(&e))?
        || !r.read_frame(&mut f).map_err(|e| traj_error(&e))?
    {
        let n = r.n_frames().map_err(|e| traj_error(&e))?;
        return Err(Error::input(format!(
            "{}: no frame {k}; the file has {n} frames (numbered from 0)",
            path.display()
        )));
    }
    Ok(f)
}

/// The positions `idx` of `frame`, appended to `out`.
pub fn gather(frame: &Frame, idx: &[usize], out: &mut Vec<[f32; 3]>) {
    out.extend(idx.iter().map(|&i| frame.positions[i]));
}

/// One window of selected frames: their numbers in the file and the frames.
pub struct Window {
    /// Frame numbers (from 0 in the file).
    pub index: Vec<usize>,
    /// The frames.
    pub frames: Vec<Frame>,
    /// The frames as text, for a multi-model PDB or mmCIF output (filled
    /// by the fitting stage, which holds the topology: [`Models::fill`]).
    pub text: Vec<String>,
}

/// A trajectory output: XTC or DCD into the temporary file of an
/// [`crate::output::Outputs`] slot.
pub enum Sink<'a> {
    /// GROMACS XTC: the frames of a window encoded in parallel (XTC frames
    /// stand alone), appended in order.
    Xtc {
        /// The temporary file.
        file: &'a mut BufWriter<File>,
        /// The output's name, for messages.
        path: std::path::PathBuf,
        /// Frames written so far.
        frames: usize,
    },
    /// DCD.
    Dcd(rottraj::DcdWriter<&'a mut BufWriter<File>>),
    /// GROMACS TRR (single precision, positions and box).
    Trr(rottraj::TrrWriter<&'a mut BufWriter<File>>),
    /// Multi-model PDB or mmCIF: the window's text, as the fitting stage
    /// wrote it ([`Models`]).
    Text {
        /// The temporary file.
        file: &'a mut BufWriter<File>,
        /// The output's name, for messages.
        path: std::path::PathBuf,
        /// What ends the file (PDB `END`, the mmCIF loop's `#`).
        end: &'static str,
    },
}

/// What `-o` writes: a trajectory format, or multi-model PDB or mmCIF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutFormat {
    /// XTC, TRR or DCD.
    Traj(rottraj::Format),
    /// One MODEL a frame (the topology must be PDB).
    Pdb,
    /// One `_atom_site` model a frame (`pdbx_PDB_model_num`), from any
    /// topology.
    Cif,
}

/// The format of output `p` for a topology of format `top`, checked
/// before any work.
///
/// # Errors
/// Status 2 for `-`, a `.gz` name, PDB from a non-PDB topology, another
/// structure format or an unknown extension.
pub fn out_format(p: &Path, top: crate::structure::Format) -> Result<OutFormat> {
    use crate::structure::Format as S;
    if crate::output::is_std(p) {
        return Err(Error::input(
            "-o -: an aligned trajectory is written to a file (.xtc, .trr, .dcd, multi-model \
             .cif or, from a PDB topology, multi-model .pdb), not to standard output",
        ));
    }
    let gz = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("gz"));
    match S::from_path(p) {
        Some(S::Pdb) if !gz && top == S::Pdb => Ok(OutFormat::Pdb),
        Some(S::Cif) if !gz => Ok(OutFormat::Cif),
        Some(_) => Err(Error::input(format!(
            "{}: an aligned trajectory is written as .xtc, .trr, .dcd, multi-model .cif or \
             (from a PDB topology) multi-model .pdb; other structure formats, multi-model PDB \
             from a {} topology and .gz are not supported",
            p.display(),
            top.name()
        ))),
        None => rottraj::Format::from_path(p)
            .map(OutFormat::Traj)
            .map_err(|e| traj_error(&e)),
    }
}

impl<'a> Sink<'a> {
    /// The writer of format `f` to `file` (named `p` in errors).
    pub fn new(f: OutFormat, file: &'a mut BufWriter<File>, p: &Path) -> Self {
        let o = rottraj::WriteOptions::default();
        let path = p.to_owned();
        match f {
            OutFormat::Traj(rottraj::Format::Xtc) => Self::Xtc {
                file,
                path,
                frames: 0,
            },
            OutFormat::Traj(rottraj::Format::Dcd) => {
                Self::Dcd(rottraj::DcdWriter::new(file, p, o.byte_order))
            }
            OutFormat::Traj(rottraj::Format::Trr) => Self::Trr(rottraj::TrrWriter::new(file, p)),
            OutFormat::Pdb => Self::Text {
                file,
                path,
                end: "END\n",
            },
            OutFormat::Cif => Self::Text {
                file,
                path,
                end: "#\n",
            },
        }
    }

    /// Writes `text` (multi-model text only: the header, the end).
    ///
    /// # Errors
    /// Status 1 naming the output.
    pub fn put(&mut self, text: &str) -> Result {
        use std::io::Write as _;
        match self {
            Self::Text { file, path, .. } => file
                .write_all(text.as_bytes())
                .map_err(|e| Error::io(format!("{}: {e}", path.display()))),
            _ => Ok(()),
        }
    }

    /// Appends the frames of one window.
    fn write(&mut self, frames: &[Frame], text: &[String]) -> Result {
        use rayon::prelude::*;
        use std::io::Write as _;
        let bad = |e: TrajError| traj_error(&e);
        match self {
            Self::Xtc {
                file,
                path,
                frames: done,
            } => {
                let precision = rottraj::WriteOptions::default().xtc_precision;
                let first = *done;
                let encode = |(k, f): (usize, &Frame)| {
                    rottraj::XtcWriter::encode(f, first + k, &*path, precision)
                };
                let bytes: Vec<_> = frames.par_iter().enumerate().map(encode).collect();
                for b in bytes {
                    let b = b.map_err(bad)?;
                    file.write_all(&b)
                        .map_err(|e| Error::io(format!("{}: {e}", path.display())))?;
                }
                *done += frames.len();
                Ok(())
            }
            Self::Dcd(w) => frames
                .iter()
                .try_for_each(|f| w.write_frame(f).map_err(bad)),
            Self::Trr(w) => frames
                .iter()
                .try_for_each(|f| w.write_frame(f).map_err(bad)),
            Self::Text { .. } => text.iter().try_for_each(|t| self.put(t)),
        }
    }

    /// Completes the file (DCD: the header's frame count; PDB and mmCIF:
    /// their end).
    ///
    /// # Errors
    /// Status 1 when it cannot be written.
    pub fn finish(self) -> Result<()> {
        match self {
            // The Outputs slot flushes these.
            Self::Xtc { .. } | Self::Trr(_) => Ok(()),
            Self::Dcd(w) => w.finish().map(drop).map_err(|e| Error::io(e.to_string())),
            mut text @ Self::Text { end, .. } => text.put(end),
        }
    }
}

/// The text of a multi-model output, one model a frame, made by the
/// fitting stage: PDB through the topology's own edit path
/// ([`Loaded::pdb_model`]), mmCIF as [`AtomSite`] rows.
pub enum Models<'a> {
    /// MODEL records of a PDB topology.
    Pdb(&'a Loaded),
    /// `_atom_site` models of any topology.
    Cif(AtomSite),
}

impl<'a> Models<'a> {
    /// The models of output format `f` (`None` for a trajectory format).
    pub fn new(f: OutFormat, top: &'a Loaded) -> Option<Self> {
        match f {
            OutFormat::Pdb => Some(Self::Pdb(top)),
            OutFormat::Cif => Some(Self::Cif(AtomSite::new(top))),
            OutFormat::Traj(_) => None,
        }
    }

    /// What the file starts with: the PDB topology's header records, or
    /// the mmCIF data block and its `_atom_site` loop header.
    pub fn header(&self) -> String {
        match self {
            Self::Pdb(top) => top.pdb_header(),
            Self::Cif(a) => a.header(),
        }
    }

    /// Each frame of `w` (moved) as one model of the output, into `w.text`
    /// (mmCIF frames formatted in parallel).
    ///
    /// # Errors
    /// Status 2 for a position the format cannot hold.
    pub fn fill(&self, w: &mut Window) -> Result {
        use rayon::prelude::*;
        let frames = w.frames.iter().zip(&w.index);
        w.text = match self {
            Self::Pdb(top) => frames.map(|(f, &k)| top.pdb_model(f, k)).collect(),
            Self::Cif(a) => (w.frames.par_iter().zip(&w.index))
                .map(|(f, &k)| a.model(f, k))
                .collect::<Result<_>>(),
        }?;
        Ok(())
    }
}

/// A multi-model mmCIF of a trajectory: one `_atom_site` loop (the items
/// `rot assemble` writes from PDB), each frame
/// a model (`pdbx_PDB_model_num` k + 1 for frame k) of every topology atom,
/// its identity from the one structure model (PDB, mmCIF or GRO: chain,
/// residue, name, alternate location, element, occupancy, B; label items
/// as the author's, as `rot assemble` builds mmCIF from PDB) and its
/// position at 0.001 Å. Each row's text but the position and the model is
/// made once.
pub struct AtomSite {
    /// The data block's name (the topology's file stem).
    name: String,
    /// Each atom's row before its coordinates, after them up to the
    /// model number, and after that.
    rows: Vec<[String; 3]>,
}

impl AtomSite {
    /// The rows of the atoms of topology `top`, in frame order.
    pub fn new(top: &Loaded) -> Self {
        use crate::assemble::cif_value as v;
        let stem = top.path.file_stem().map(|s| s.to_string_lossy());
        let name = stem
            .unwrap_or_default()
            .replace(|c: char| !c.is_ascii_graphic(), "_");
        let or = |s: &str, none: &'static str| if s.is_empty() { none.into() } else { v(s) };
        let num = |x: Option<f64>| x.map_or("?".into(), |x| crate::structure::decimal(x, 2));
        let rows = top.atoms.iter().enumerate().map(|(j, a)| {
            let group = match (a.record.as_str(), a.polymer) {
                ("", true) => "ATOM",
                ("", false) => "HETATM",
                (r, _) => r,
            };
            let (chain, res) = (or(&a.chain, "."), or(&a.resnum, "."));
            let name = or(&a.name, "?");
            let comp = or(&a.resname, "?");
            let head = format!(
                "{group} {} {} {name} {} {comp} {chain} {res} {} ",
                j + 1,
                or(&a.element, "?"),
                or(&a.altloc, "."),
                or(&a.icode, "?"),
            );
            let (occupancy, b) = (num(a.occupancy), num(a.b_iso));
            let tail = format!(" {occupancy} {b} ? {res} {comp} {chain} {name} ");
            [head, tail, format!(" {comp}\n")]
        });
        Self {
            name: if name.is_empty() {
                "trajectory".into()
            } else {
                name
            },
            rows: rows.collect(),
        }
    }

    /// The data block and the loop's header.
    fn header(&self) -> String {
        let mut s = format!("data_{}\n#\nloop_\n", self.name);
        for t in crate::assemble::FROM_PDB_TAGS {
            s += &format!("_atom_site.{t}\n");
        }
        s
    }

    /// Frame `f` (number `k`) as model k + 1.
    ///
    /// # Errors
    /// Status 2 for a coordinate that is not finite.
    fn model(&self, f: &Frame, k: usize) -> Result<String> {
        let model = (k + 1).to_string();
        let mut b = Vec::with_capacity(self.rows.len() * 100);
        for (j, ([head, tail, end], p)) in self.rows.iter().zip(&f.positions).enumerate() {
            b.extend_from_slice(head.as_bytes());
            for (i, &x) in p.iter().enumerate() {
                if !x.is_finite() {
                    return Err(Error::input(format!("frame {k}: atom {j} is not finite")));
                }
                if i > 0 {
                    b.push(b' ');
                }
                crate::structure::push_decimal(&mut b, f64::from(x), 3);
            }
            b.extend_from_slice(tail.as_bytes());
            b.extend_from_slice(model.as_bytes());
            b.extend_from_slice(end.as_bytes());
        }
        String::from_utf8(b).map_err(|e| Error::io(format!("internal error: {e}")))
    }
}

/// Streams the frames of `range` through `each` a window at a time: read on
/// one thread, `each` (fit, move, score) here, written to `sink` (when
/// given) on a third; at most three windows are alive. Returns the sink
/// for [`Sink::finish`] once every frame is in.
///
/// # Errors
/// The first error of any stage (a damaged frame names the file and frame).
pub fn stream<'a>(
    reader: &mut Reader,
    range: FrameRange,
    each: &mut dyn FnMut(&mut Window) -> Result,
    sink: Option<Sink<'a>>,
) -> Result<Option<Sink<'a>>> {
    let cap = (WINDOW_BYTES / (12 * reader.n_atoms()).max(1)).clamp(1, 512);
    let sink = std::thread::scope(|s| {
        let (to_fit, from_read) = sync_channel(1);
        let r = &mut *reader;
        let reading = s.spawn(move || read_windows(r, range, cap, &to_fit));
        let (to_write, from_fit) = sync_channel::<Window>(1);
        let writing = sink.map(|w| s.spawn(move || write_windows(w, &from_fit)));
        for window in from_read {
            let mut window = window?;
            each(&mut window)?;
            if writing.is_some() && to_write.send(window).is_err() {
                break; // the writer failed: its error is below
            }
        }
        drop(to_write);
        let joined = |e| {
            Error::io(format!(
                "internal error: a trajectory thread panicked: {e:?}"
            ))
        };
        reading.join().map_err(joined)??;
        writing.map(|w| w.join().map_err(joined)?).transpose()
    })?;
    Ok(sink)
}

/// The reading stage: windows of up to `cap` frames of `range` (an XTC
/// window's frames decoded in parallel).
fn read_windows(
    reader: &mut Reader,
    range: FrameRange,
    cap: usize,
    out: &SyncSender<Result<Window>>,
) -> Result {
    let mut sel = reader.select(range);
    loop {
        let mut w = Window {
            index: Vec::with_capacity(cap),
            frames: Vec::with_capacity(cap),
            text: Vec::new(),
        };
        if let Err(e) = sel.next_window(cap, &mut w.index, &mut w.frames) {
            let _ = out.send(Err(traj_error(&e)));
            return Ok(());
        }
        let last = w.frames.len() < cap;
        if (w.frames.is_empty() || out.send(Ok(w)).is_err()) || last {
            return Ok(());
        }
    }
}

/// The writing stage: every frame of every window, in order.
fn write_windows<'a>(mut sink: Sink<'a>, windows: &Receiver<Window>) -> Result<Sink<'a>> {
    for w in windows {
        sink.write(&w.frames, &w.text)?;
    }
    Ok(sink)
}
