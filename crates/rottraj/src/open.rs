//! The front door: the format from the extension, one reader and one writer
//! type over every format, frame selection, and writing through a temporary
//! file that becomes the output only when every frame is in.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::dcd::{ByteOrder, DcdReader, DcdWriter};
use crate::error::{Result, TrajError};
use crate::frame::Frame;
use crate::range::FrameRange;
use crate::trr::{TrrReader, TrrWriter};
use crate::xtc::{XtcRaw, XtcReader, XtcWriter};
use rayon::prelude::*;

/// A trajectory format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// GROMACS XTC (compressed, nm, ps).
    Xtc,
    /// GROMACS TRR (uncompressed, nm, ps; single or double precision).
    Trr,
    /// CHARMM / NAMD / LAMMPS DCD.
    Dcd,
}

impl Format {
    /// The format named by `path`'s extension (any case); an unknown one is
    /// [`TrajError::UnknownFormat`].
    ///
    /// ```
    /// use rottraj::Format;
    /// assert_eq!(Format::from_path("run.XTC").unwrap(), Format::Xtc);
    /// assert!(Format::from_path("run.nc").is_err());
    /// ```
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("xtc") => Ok(Self::Xtc),
            Some("trr") => Ok(Self::Trr),
            Some("dcd") => Ok(Self::Dcd),
            _ => Err(TrajError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Opens the trajectory at `path`, its format chosen by the extension.
///
/// ```no_run
/// use rottraj::{Frame, FrameRange};
/// let mut traj = rottraj::open("md.xtc")?;
/// let mut frame = Frame::default();
/// let mut sel = traj.select(FrameRange::new(Some(10), None, Some(5))?);
/// while let Some(i) = sel.next_frame(&mut frame)? {
///     println!("frame {i} at {} ps", frame.time);
/// }
/// # Ok::<(), rottraj::TrajError>(())
/// ```
pub fn open(path: impl AsRef<Path>) -> Result<Reader> {
    let path = path.as_ref();
    open_as(path, Format::from_path(path)?)
}

/// Opens the trajectory at `path` as `format`, whatever its extension.
///
/// ```no_run
/// let traj = rottraj::open_as("frames.bin", rottraj::Format::Dcd)?;
/// # Ok::<(), rottraj::TrajError>(())
/// ```
pub fn open_as(path: impl AsRef<Path>, format: Format) -> Result<Reader> {
    let path = path.as_ref();
    Ok(match format {
        Format::Xtc => Reader::Xtc(XtcReader::open(path)?),
        Format::Trr => Reader::Trr(TrrReader::open(path)?),
        Format::Dcd => Reader::Dcd(DcdReader::open(path)?),
    })
}

/// A trajectory being read, whatever its format.
pub enum Reader {
    /// An XTC file.
    Xtc(XtcReader),
    /// A TRR file.
    Trr(TrrReader),
    /// A DCD file.
    Dcd(DcdReader),
}

impl Reader {
    /// The format read.
    pub fn format(&self) -> Format {
        match self {
            Self::Xtc(_) => Format::Xtc,
            Self::Trr(_) => Format::Trr,
            Self::Dcd(_) => Format::Dcd,
        }
    }

    /// The number of atoms of every frame.
    pub fn n_atoms(&self) -> usize {
        match self {
            Self::Xtc(r) => r.n_atoms(),
            Self::Trr(r) => r.n_atoms(),
            Self::Dcd(r) => r.n_atoms(),
        }
    }

    /// The path read.
    pub fn path(&self) -> &Path {
        match self {
            Self::Xtc(r) => r.path(),
            Self::Trr(r) => r.path(),
            Self::Dcd(r) => r.path(),
        }
    }

    /// The frame the next [`Reader::read_frame`] reads.
    pub fn position(&self) -> usize {
        match self {
            Self::Xtc(r) => r.position(),
            Self::Trr(r) => r.position(),
            Self::Dcd(r) => r.position(),
        }
    }

    /// Frames read from now on hold only atoms `0..k`, decoded no further
    /// (`None`, the default: every atom). For jobs that use atoms below `k`
    /// only — the fit set of a Cα selection at the start of a solvated
    /// system's atoms — this skips decoding the rest; headers and block
    /// lengths are still checked, damage to the atoms past the cut is
    /// not seen.
    ///
    /// ```no_run
    /// let mut traj = rottraj::open("md.xtc")?;
    /// traj.set_needed(Some(3341));
    /// let mut frame = rottraj::Frame::default();
    /// traj.read_frame(&mut frame)?;
    /// assert_eq!(frame.n_atoms(), 3341);
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn set_needed(&mut self, k: Option<usize>) {
        match self {
            Self::Xtc(r) => r.set_needed(k),
            Self::Trr(r) => r.set_needed(k),
            Self::Dcd(r) => r.set_needed(k),
        }
    }

    /// Reads the next frame into `frame`, reusing its buffer; `false` at
    /// the end of the file, an error naming the frame for damage or NaN.
    pub fn read_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        match self {
            Self::Xtc(r) => r.read_frame(frame),
            Self::Trr(r) => r.read_frame(frame),
            Self::Dcd(r) => r.read_frame(frame),
        }
    }

    /// Moves to frame `index`; `false` when the file has fewer frames.
    /// DCD seeks directly; XTC and TRR skip headers the first time, then seek.
    pub fn seek(&mut self, index: usize) -> Result<bool> {
        match self {
            Self::Xtc(r) => r.seek(index),
            Self::Trr(r) => r.seek(index),
            Self::Dcd(r) => r.seek(index),
        }
    }

    /// The number of frames (for XTC and TRR a pass over the headers, once).
    pub fn n_frames(&mut self) -> Result<usize> {
        match self {
            Self::Xtc(r) => r.n_frames(),
            Self::Trr(r) => r.n_frames(),
            Self::Dcd(r) => r.n_frames(),
        }
    }

    /// The frames of `range`, read one at a time by
    /// [`Selection::next_frame`].
    pub fn select(&mut self, range: FrameRange) -> Selection<'_> {
        Selection {
            reader: self,
            range,
            k: 0,
        }
    }
}

/// The frames of a [`FrameRange`], streamed into one reused [`Frame`].
pub struct Selection<'r> {
    reader: &'r mut Reader,
    range: FrameRange,
    k: usize,
}

impl Selection<'_> {
    /// Reads the next selected frame into `frame`; its frame number, or
    /// `None` once the selection (or the file) ends.
    pub fn next_frame(&mut self, frame: &mut Frame) -> Result<Option<usize>> {
        let Some(idx) = self.locate()? else {
            return Ok(None);
        };
        if !self.reader.read_frame(frame)? {
            return Ok(None);
        }
        self.k += 1;
        Ok(Some(idx))
    }

    /// Reads up to `cap` next selected frames into `frames` and their
    /// numbers into `index` (both cleared first); fewer than `cap` once the
    /// selection (or the file) ends. XTC frames are read on this thread and
    /// decoded in parallel (rayon); the frames and the error are those of
    /// [`Selection::next_frame`] called `cap` times: that of the first
    /// damaged frame.
    ///
    /// ```no_run
    /// let mut traj = rottraj::open("md.xtc")?;
    /// let mut sel = traj.select(rottraj::FrameRange::default());
    /// let (mut index, mut frames) = (Vec::new(), Vec::new());
    /// sel.next_window(64, &mut index, &mut frames)?;
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn next_window(
        &mut self,
        cap: usize,
        index: &mut Vec<usize>,
        frames: &mut Vec<Frame>,
    ) -> Result<()> {
        index.clear();
        if !matches!(self.reader, Reader::Xtc(_)) {
            frames.clear();
            let mut f = Frame::default();
            while index.len() < cap {
                match self.next_frame(&mut f)? {
                    Some(i) => index.push(i),
                    None => break,
                }
                frames.push(std::mem::take(&mut f));
            }
            return Ok(());
        }
        let mut raws = Vec::with_capacity(cap);
        let failed = self.read_raws(cap, &mut raws).err();
        index.extend(raws.iter().map(XtcRaw::index));
        frames.resize_with(raws.len(), Frame::default);
        let path = self.reader.path();
        let decoded: Vec<Result<()>> = raws
            .par_iter_mut()
            .zip(frames.par_iter_mut())
            .map(|(raw, f)| raw.decode(path, f))
            .collect();
        decoded.into_iter().collect::<Result<()>>()?;
        failed.map_or(Ok(()), Err)
    }

    /// Reads the bytes of up to `cap` next selected XTC frames into `raws`,
    /// those read kept when an error stops it.
    fn read_raws(&mut self, cap: usize, raws: &mut Vec<XtcRaw>) -> Result<()> {
        while raws.len() < cap && self.locate()?.is_some() {
            let Reader::Xtc(r) = &mut *self.reader else {
                unreachable!("only an XTC reader reads raw frames")
            };
            let mut raw = XtcRaw::default();
            if !r.read_raw(&mut raw)? {
                break;
            }
            raws.push(raw);
            self.k += 1;
        }
        Ok(())
    }

    /// Moves the reader to the next selected frame; its number, or `None`
    /// once the selection (or the file) ends.
    fn locate(&mut self) -> Result<Option<usize>> {
        let Some(idx) = self.range.nth(self.k) else {
            return Ok(None);
        };
        if self.reader.position() != idx && !self.reader.seek(idx)? {
            return Ok(None);
        }
        Ok(Some(idx))
    }
}

/// How [`create_with`] writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WriteOptions {
    /// XTC precision in 1/nm (GROMACS' default 1000: 0.001 nm).
    pub xtc_precision: f32,
    /// DCD byte order.
    pub byte_order: ByteOrder,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            xtc_precision: 1000.0,
            byte_order: ByteOrder::Little,
        }
    }
}

/// Creates a trajectory at `path`, its format chosen by the extension, with
/// the default [`WriteOptions`].
///
/// ```
/// let path = std::env::temp_dir().join("rottraj-doc-create.dcd");
/// let mut w = rottraj::create(&path)?;
/// w.write_frame(&rottraj::Frame::new(vec![[1.0, 2.0, 3.0]]))?;
/// w.finish()?;
/// assert_eq!(rottraj::open(&path)?.n_frames()?, 1);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), rottraj::TrajError>(())
/// ```
pub fn create(path: impl AsRef<Path>) -> Result<Writer> {
    create_with(path, WriteOptions::default())
}

/// Creates a trajectory at `path` with `options`. Frames go to a temporary
/// file beside it, renamed to `path` by [`Writer::finish`]; a writer dropped
/// before that (an error on the way) removes it, so a failed job leaves no
/// shorter file behind.
pub fn create_with(path: impl AsRef<Path>, options: WriteOptions) -> Result<Writer> {
    let path = path.as_ref();
    create_as(path, Format::from_path(path)?, options)
}

/// Creates a trajectory at `path` in `format`, whatever its extension, as
/// [`create_with`] does.
///
/// ```
/// use rottraj::{Format, WriteOptions};
/// let path = std::env::temp_dir().join("rottraj-doc-create-as.bin");
/// let w = rottraj::create_as(&path, Format::Xtc, WriteOptions::default())?;
/// w.finish()?;
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), rottraj::TrajError>(())
/// ```
pub fn create_as(path: impl AsRef<Path>, format: Format, options: WriteOptions) -> Result<Writer> {
    let path = target(path.as_ref())?;
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let temp = path.with_file_name(format!(".{name}.{}.partial", std::process::id()));
    let file = File::create(&temp).map_err(|e| TrajError::io(&path, e))?;
    let sink = BufWriter::with_capacity(1 << 20, file);
    let inner = match format {
        Format::Xtc => Sink::Xtc(XtcWriter::new(sink, &path, options.xtc_precision)),
        Format::Trr => Sink::Trr(TrrWriter::new(sink, &path)),
        Format::Dcd => Sink::Dcd(DcdWriter::new(sink, &path, options.byte_order)),
    };
    Ok(Writer {
        inner: Some(inner),
        path,
        temp,
    })
}

/// The file a trajectory named `path` is written to, as the `rot` tool
/// writes its outputs: a symbolic link is written through to its target
/// (a dangling one is an error), and the target must be a regular file or
/// not exist — a directory, a FIFO or a device is refused before anything
/// is created (a trajectory is renamed into place, so it cannot stream).
fn target(path: &Path) -> Result<PathBuf> {
    let refuse = |what: &str| {
        TrajError::io(
            path,
            std::io::Error::other(format!(
                "is {what}; trajectories are written to regular files"
            )),
        )
    };
    let link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    let path = if link {
        std::fs::canonicalize(path).map_err(|e| TrajError::io(path, e))?
    } else {
        path.to_path_buf()
    };
    match std::fs::metadata(&path) {
        Ok(m) if m.is_dir() => Err(refuse("a directory")),
        Ok(m) if !m.is_file() => Err(refuse("not a regular file (a FIFO or a device)")),
        _ => Ok(path),
    }
}

enum Sink {
    Xtc(XtcWriter<BufWriter<File>>),
    Trr(TrrWriter<BufWriter<File>>),
    Dcd(DcdWriter<BufWriter<File>>),
}

/// A trajectory being written, whatever its format.
pub struct Writer {
    inner: Option<Sink>,
    path: PathBuf,
    temp: PathBuf,
}

impl Writer {
    /// Appends `frame`.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<()> {
        match self.inner.as_mut() {
            Some(Sink::Xtc(w)) => w.write_frame(frame),
            Some(Sink::Trr(w)) => w.write_frame(frame),
            Some(Sink::Dcd(w)) => w.write_frame(frame),
            None => unreachable!("a finished writer is consumed"),
        }
    }

    /// The number of frames written.
    pub fn frames(&self) -> usize {
        match self.inner.as_ref() {
            Some(Sink::Xtc(w)) => w.frames(),
            Some(Sink::Trr(w)) => w.frames(),
            Some(Sink::Dcd(w)) => w.frames(),
            None => 0,
        }
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Completes the file and moves it to its path.
    pub fn finish(mut self) -> Result<()> {
        let sink = match self.inner.take() {
            Some(Sink::Xtc(w)) => w.into_inner()?,
            Some(Sink::Trr(w)) => w.into_inner()?,
            Some(Sink::Dcd(w)) => w.finish()?,
            None => unreachable!("a finished writer is consumed"),
        };
        let file = sink
            .into_inner()
            .map_err(|e| TrajError::io(&self.path, e.into_error()))?;
        let done = file
            .sync_all()
            .and_then(|()| std::fs::rename(&self.temp, &self.path));
        if let Err(e) = done {
            // Not renamed into place: the partial file is not an output.
            let _ = std::fs::remove_file(&self.temp);
            return Err(TrajError::io(&self.path, e));
        }
        Ok(())
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        if self.inner.take().is_some() {
            // Unfinished: the partial file is not an output.
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}
