//! GROMACS XTC through the `molly` crate's codec. This file frames molly's
//! decoder and encoder: it reads and checks every header and block length
//! itself (so a damaged file is an error naming the frame, never a panic or a
//! short read), converts nm ↔ Å, and keeps the frame offsets it has passed
//! for random access.

use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use molly::buffer::UnBuffered;
use molly::selection::AtomSelection;
use molly::Magic;

use crate::error::{Result, TrajError};
use crate::frame::{check_finite, check_read_time, check_to_write, Cell, Frame};
use crate::offsets::{Indexed, Offsets};
use crate::source::{Fill, Source};

/// Bytes of a frame header: magic, natoms, step, time, box (9), natoms.
const HEADER: usize = 56;
/// Bytes before the compressed data: precision, minint, maxint, smallidx.
const PRELUDE: usize = 4 + 28;
/// Frames of at most this many atoms store plain floats.
const PLAIN_MAX: usize = 9;
/// nm → Å.
const NM: f32 = 10.0;
/// The largest |coordinate × precision| GROMACS encodes (its `MAXABS`
/// halved, so that every difference of two fits an `i32`).
const MAX_INT: f64 = (i32::MAX / 2 - 2) as f64;

/// One frame's header, checked.
#[derive(Clone, Copy)]
struct Header {
    magic: Magic,
    natoms: usize,
    step: u32,
    time: f32,
    boxvec: [f32; 9],
}

impl Default for Header {
    fn default() -> Self {
        Self {
            magic: Magic::Xtc1995,
            natoms: 0,
            step: 0,
            time: 0.0,
            boxvec: [0.0; 9],
        }
    }
}

/// Big-endian 32-bit word `i` of `b`.
fn word(b: &[u8], i: usize) -> [u8; 4] {
    [b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]
}

impl Header {
    fn parse(b: &[u8; HEADER]) -> std::result::Result<Self, String> {
        let magic = Magic::try_from(i32::from_be_bytes(word(b, 0)))?;
        let natoms = u32::from_be_bytes(word(b, 1)) as usize;
        let again = u32::from_be_bytes(word(b, 13)) as usize;
        if natoms != again {
            return Err(format!("atom counts {natoms} and {again} differ"));
        }
        let boxvec = std::array::from_fn(|i| f32::from_be_bytes(word(b, 4 + i)));
        Ok(Self {
            magic,
            natoms,
            step: u32::from_be_bytes(word(b, 2)),
            time: f32::from_be_bytes(word(b, 3)),
            boxvec,
        })
    }
}

/// A streaming XTC reader: one frame's bytes in memory at a time.
pub struct XtcReader {
    src: Source,
    n_atoms: usize,
    /// The frames' offsets, the next frame and the count.
    at: Offsets,
    /// The frame being read by [`XtcReader::read_frame`], its buffers reused.
    raw: XtcRaw,
    /// Decode only atoms `0..k` of each frame (see [`XtcReader::set_needed`]).
    needed: Option<usize>,
}

impl XtcReader {
    /// Opens `path` and reads the first header (the atom count).
    ///
    /// ```no_run
    /// let mut r = rottraj::XtcReader::open("md.xtc")?;
    /// let mut frame = rottraj::Frame::default();
    /// while r.read_frame(&mut frame)? {
    ///     println!("{} ps: {} atoms", frame.time, frame.n_atoms());
    /// }
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let src = Source::open(path.as_ref())?;
        if src.len() < HEADER as u64 {
            return Err(bad_header(
                src.path(),
                "the file is shorter than one frame header",
            ));
        }
        let mut this = Self {
            src,
            n_atoms: 0,
            at: Offsets::new(),
            raw: XtcRaw::default(),
            needed: None,
        };
        this.n_atoms = match this.header(0) {
            Ok(h) => h.map_or(0, |h| h.natoms),
            Err(TrajError::Corrupt { detail, .. }) => return Err(bad_header(this.path(), &detail)),
            Err(e) => return Err(e),
        };
        this.src.seek_to(0)?;
        Ok(this)
    }

    /// The number of atoms of every frame.
    pub fn n_atoms(&self) -> usize {
        self.n_atoms
    }

    /// The path read.
    pub fn path(&self) -> &Path {
        self.src.path()
    }

    /// The frame the next [`XtcReader::read_frame`] reads.
    pub fn position(&self) -> usize {
        self.at.next
    }

    /// Frames read from now on hold only atoms `0..k` (`None`: every
    /// atom): XTC stores a frame as one bit stream in atom order, so the
    /// decoder stops after atom `k - 1`. Every header and block length is
    /// still checked, but damage to the bits of atoms past the cut is not
    /// seen (a reader that needs every atom reports it).
    pub fn set_needed(&mut self, k: Option<usize>) {
        self.needed = k;
    }

    /// Reads the next frame into `frame` (its buffers reused); `false` at
    /// the end of the file. A file that ends inside a frame, a damaged frame
    /// or a NaN coordinate is an error naming the frame.
    pub fn read_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let mut raw = std::mem::take(&mut self.raw);
        let got = self.read_raw(&mut raw);
        let done = match got {
            Ok(true) => raw.decode(self.src.path(), frame).map(|()| true),
            other => other,
        };
        self.raw = raw;
        done
    }

    /// Reads the next frame's bytes into `raw` (its buffers reused), its
    /// header and block lengths checked but its coordinates not decoded;
    /// `false` at the end of the file. [`XtcRaw::decode`] finishes the
    /// frame, on any thread, so the frames of a batch decode in parallel
    /// (XTC frames stand alone). `read_raw` then `decode` is
    /// [`XtcReader::read_frame`], errors included.
    pub fn read_raw(&mut self, raw: &mut XtcRaw) -> Result<bool> {
        let idx = self.at.next;
        let Some(h) = self.header(idx)? else {
            return Ok(false);
        };
        raw.bytes.clear();
        if h.natoms <= PLAIN_MAX {
            self.append(idx, &mut raw.bytes, 12 * h.natoms, "coordinates")?;
            raw.precision = 0.0;
        } else {
            let (precision, nbytes) = self.read_prelude(idx, &h, &mut raw.bytes)?;
            self.append(
                idx,
                &mut raw.bytes,
                padded(nbytes),
                "compressed coordinates",
            )?;
            raw.precision = precision;
        }
        raw.index = idx;
        raw.header = h;
        raw.needed = self.needed.map_or(h.natoms, |k| k.min(h.natoms));
        self.passed(idx);
        Ok(true)
    }

    /// Moves to frame `index` (the next one read); `false` when the file
    /// has fewer frames. Frames before it are skipped by their headers, not
    /// decoded, and their offsets kept, so going back is one seek.
    pub fn seek(&mut self, index: usize) -> Result<bool> {
        self.seek_frame(index)
    }

    /// The number of frames (every header visited once, then kept), the
    /// reading position left as it was, also when the count fails (a
    /// damaged frame): reading then goes on from where it was and reports
    /// the damage when it reaches it.
    pub fn n_frames(&mut self) -> Result<usize> {
        self.count_frames()
    }

    /// Skips the next frame; `false` at the end of the file.
    fn skip_one(&mut self) -> Result<bool> {
        let idx = self.at.next;
        let Some(h) = self.header(idx)? else {
            return Ok(false);
        };
        let rest = if h.natoms <= PLAIN_MAX {
            12 * h.natoms as u64
        } else {
            let (_, nbytes) = self.read_prelude(idx, &h, &mut Vec::new())?;
            padded(nbytes) as u64
        };
        let end = self.src.pos() + rest;
        if end > self.src.len() {
            let what = if h.natoms <= PLAIN_MAX {
                "the file ends inside the coordinates"
            } else {
                "the file ends inside the compressed coordinates"
            };
            return Err(self.truncated(idx, what));
        }
        self.src.seek_to(end)?;
        self.passed(idx);
        Ok(true)
    }

    /// Notes that frame `idx` was passed and the next one starts here.
    fn passed(&mut self, idx: usize) {
        let pos = self.src.pos();
        self.at.passed(idx, pos);
    }

    /// Reads frame `idx`'s header; `None` at a clean end of file.
    fn header(&mut self, idx: usize) -> Result<Option<Header>> {
        let mut b = [0u8; HEADER];
        match self.src.fill(&mut b)? {
            Fill::Full => {}
            Fill::Eof => {
                self.at.count = Some(idx);
                return Ok(None);
            }
            Fill::Short(_) => return Err(self.truncated(idx, "the file ends inside the header")),
        }
        let h = Header::parse(&b).map_err(|d| self.corrupt(idx, d))?;
        if idx > 0 && h.natoms != self.n_atoms {
            return Err(TrajError::AtomCount {
                path: self.src.path().to_path_buf(),
                frame: idx,
                expected: self.n_atoms,
                found: h.natoms,
            });
        }
        Ok(Some(h))
    }

    /// Appends the next `n` bytes to `buf`: the frame's `what`, which the
    /// file must hold in full.
    fn append(&mut self, idx: usize, buf: &mut Vec<u8>, n: usize, what: &str) -> Result<()> {
        let ends = || format!("the file ends inside the {what}");
        if self.src.pos() + n as u64 > self.src.len() {
            return Err(self.truncated(idx, &ends()));
        }
        let start = buf.len();
        buf.resize(start + n, 0);
        if self.src.fill(&mut buf[start..])? != Fill::Full {
            return Err(self.truncated(idx, &ends()));
        }
        Ok(())
    }

    /// Reads and checks precision, integer bounds, first run size and the
    /// compressed length into `raw` (cleared); returns (precision,
    /// compressed bytes).
    fn read_prelude(&mut self, idx: usize, h: &Header, raw: &mut Vec<u8>) -> Result<(f32, usize)> {
        let wide = h.magic == Magic::Xtc2023;
        raw.resize(PRELUDE + if wide { 8 } else { 4 }, 0);
        if self.src.fill(raw)? != Fill::Full {
            return Err(self.truncated(idx, "the file ends inside the coordinate block header"));
        }
        let r = &raw[..];
        let int = |i: usize| i64::from(i32::from_be_bytes(word(r, i)));
        let precision = f32::from_be_bytes(word(r, 0));
        let nbytes = if wide {
            u64::from_be_bytes(std::array::from_fn(|i| r[PRELUDE + i]))
        } else {
            u64::from(u32::from_be_bytes(word(r, 8)))
        };
        let smallidx = u32::from_be_bytes(word(r, 7)) as usize;
        let problem = if !(precision.is_finite() && precision > 0.0) {
            Some(format!("precision {precision}"))
        } else if (1..4).any(|i| int(i + 3) < int(i) || int(i + 3) - int(i) >= i64::from(i32::MAX))
        {
            Some("integer bounds out of order or too far apart".to_string())
        } else if !(molly::reader::FIRSTIDX..molly::reader::MAGICINTS.len()).contains(&smallidx) {
            Some(format!("run size index {smallidx}"))
        } else if nbytes > 16 * h.natoms as u64 + 64 {
            Some(format!("{nbytes} compressed bytes for {} atoms", h.natoms))
        } else {
            None
        };
        match problem {
            Some(d) => Err(self.corrupt(idx, d)),
            None => Ok((precision, nbytes as usize)),
        }
    }

    fn truncated(&self, frame: usize, detail: &str) -> TrajError {
        TrajError::Truncated {
            path: self.src.path().to_path_buf(),
            frame,
            detail: detail.to_string(),
        }
    }

    fn corrupt(&self, frame: usize, detail: String) -> TrajError {
        corrupt(self.src.path(), frame, detail)
    }
}

/// One XTC frame's bytes as [`XtcReader::read_raw`] read them: header and
/// block lengths checked, coordinates not yet decoded.
#[derive(Default)]
pub struct XtcRaw {
    index: usize,
    header: Header,
    /// 0 for plain floats (at most 9 atoms), else the block's precision.
    precision: f32,
    /// The atoms decoded: `0..needed` (at most the frame's count).
    needed: usize,
    /// Plain floats, or the block (prelude, compressed bytes).
    bytes: Vec<u8>,
    /// molly's decoding buffer, reused.
    scratch: Vec<u8>,
}

impl XtcRaw {
    /// The frame's number in the file.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Decodes the frame into `frame` (Å; its buffers reused): its first
    /// [`XtcReader::set_needed`] atoms, else all of them. A damaged block
    /// or a NaN coordinate is an error naming `path` and the frame.
    ///
    /// ```no_run
    /// let mut r = rottraj::XtcReader::open("md.xtc")?;
    /// let (mut raw, mut frame) = (rottraj::XtcRaw::default(), rottraj::Frame::default());
    /// while r.read_raw(&mut raw)? {
    ///     raw.decode(r.path(), &mut frame)?;
    /// }
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn decode(&mut self, path: &Path, frame: &mut Frame) -> Result<()> {
        let (idx, h) = (self.index, self.header);
        frame.positions.resize(self.needed, [f32::NAN; 3]);
        if self.precision == 0.0 {
            for (x, b) in frame.flat_mut().iter_mut().zip(self.bytes.chunks_exact(4)) {
                *x = f32::from_be_bytes([b[0], b[1], b[2], b[3]]);
            }
        } else {
            self.decode_compressed(frame)
                .map_err(|detail| corrupt(path, idx, detail))?;
        }
        // nm → Å and the finiteness check in one pass; a NaN left in a
        // compressed frame marks an atom the decoder did not reach.
        let mut finite = true;
        for x in frame.flat_mut() {
            *x *= NM;
            finite &= x.is_finite();
        }
        if !finite {
            if self.precision != 0.0 && frame.flat().iter().any(|x| x.is_nan()) {
                let detail = "the compressed coordinates end before the last atom";
                return Err(corrupt(path, idx, detail.to_string()));
            }
            check_finite(path, idx, &frame.positions)?;
        }
        let v = h.boxvec.map(|x| x * NM);
        frame.cell = Cell::nonzero([[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]]);
        frame.time = f64::from(h.time);
        frame.step = i64::from(h.step);
        check_read_time(path, idx, frame.time)
    }

    /// Decodes the compressed block with molly into `frame` (nm, NaN where
    /// it did not reach); what is wrong with it otherwise.
    fn decode_compressed(&mut self, frame: &mut Frame) -> std::result::Result<(), String> {
        let out = frame.flat_mut();
        // NaN marks what the decoder did not reach.
        out.fill(f32::NAN);
        let (natoms, magic, precision) = (self.header.natoms, self.header.magic, self.precision);
        let (raw, scratch) = (&self.bytes[4..], &mut self.scratch);
        let atoms = if self.needed < natoms {
            AtomSelection::Until(u32::try_from(self.needed).unwrap_or(u32::MAX))
        } else {
            AtomSelection::All
        };
        // molly asserts on some impossible bit streams; such a panic is
        // this frame's corruption, not the program's.
        let run = quietly(|| {
            let mut bytes: &[u8] = raw;
            molly::reader::read_compressed_positions::<UnBuffered<'_>, &[u8]>(
                &mut bytes, natoms, out, precision, scratch, &atoms, magic,
            )
        });
        match run {
            // Atoms not reached stay NaN: `decode` reports them.
            Ok(Ok(_)) => Ok(()),
            Ok(Err(e)) => Err(e.to_string()),
            Err(_) => Err("the compressed coordinates do not decode".to_string()),
        }
    }
}

fn corrupt(path: &Path, frame: usize, detail: String) -> TrajError {
    TrajError::Corrupt {
        path: path.to_path_buf(),
        frame,
        detail,
    }
}

/// `n` rounded up to XDR's 4-byte words.
fn padded(n: usize) -> usize {
    n.div_ceil(4) * 4
}

fn bad_header(path: &Path, detail: &str) -> TrajError {
    TrajError::BadHeader {
        path: path.to_path_buf(),
        format: "XTC",
        detail: detail.to_string(),
    }
}

/// An XTC writer over any byte sink (molly's encoder, GROMACS' format 1995).
pub struct XtcWriter<W: Write> {
    inner: molly::XTCWriter<W>,
    path: PathBuf,
    n_atoms: Option<usize>,
    frames: usize,
    /// molly's frame, reused: positions in nm.
    buf: molly::Frame,
}

impl<W: Write> XtcWriter<W> {
    /// A writer of frames to `sink` with `precision` (1/nm; GROMACS'
    /// default is 1000, i.e. 0.001 nm); `path` names the file in errors.
    ///
    /// ```
    /// let mut w = rottraj::XtcWriter::new(Vec::new(), "mem.xtc", 1000.0);
    /// w.write_frame(&rottraj::Frame::new(vec![[1.0, 2.0, 3.0]; 20]))?;
    /// assert!(!w.into_inner()?.is_empty());
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn new(sink: W, path: impl AsRef<Path>, precision: f32) -> Self {
        Self {
            inner: molly::XTCWriter::new(sink),
            path: path.as_ref().to_path_buf(),
            n_atoms: None,
            frames: 0,
            buf: molly::Frame {
                precision,
                ..molly::Frame::default()
            },
        }
    }

    /// Appends `frame`: its positions (Å), cell, time and step.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<()> {
        let idx = self.frames;
        // Å → nm and the range check (NaN fails it) in one pass.
        let limit = self.limit();
        let b = &mut self.buf;
        b.positions.clear();
        let mut fits = true;
        b.positions.extend(frame.flat().iter().map(|&x| {
            fits &= f64::from(x.abs()) <= limit;
            x / NM
        }));
        self.check(idx, frame, fits)?;
        let b = &mut self.buf;
        let v = frame.cell.map_or([[0.0; 3]; 3], |c| c.vectors);
        b.boxvec = std::array::from_fn(|i| v[i / 3][i % 3] / NM);
        b.time = frame.time as f32;
        b.step = frame.step as u32;
        self.inner
            .write_frame(&self.buf)
            .map_err(|e| TrajError::io(&self.path, e))?;
        self.frames += 1;
        Ok(())
    }

    /// The largest |coordinate| in Å that the precision lets XTC store.
    fn limit(&self) -> f64 {
        MAX_INT / f64::from(self.buf.precision) * f64::from(NM)
    }

    /// Checks that `frame` fits the format and the frames before it;
    /// `fits`: every coordinate is finite and within [`Self::limit`] (the
    /// coordinates are looked at only when not).
    fn check(&mut self, idx: usize, frame: &Frame, fits: bool) -> Result<()> {
        let n = frame.n_atoms();
        check_to_write(&self.path, idx, &mut self.n_atoms, frame, !fits)?;
        let limit = self.limit();
        let unwritable = |detail: String| TrajError::Unwritable {
            path: self.path.clone(),
            frame: idx,
            detail,
        };
        if n > molly::XTC_1995_MAX_NATOMS {
            return Err(unwritable(format!("{n} atoms is more than XTC stores")));
        }
        let far = (!fits).then(|| frame.flat().iter().position(|x| f64::from(x.abs()) > limit));
        if let Some(atom) = far.flatten() {
            return Err(unwritable(format!(
                "atom {} lies {:.3e} Å out, past XTC's range of {limit:.3e} Å at precision {}",
                atom / 3,
                frame.flat()[atom],
                self.buf.precision
            )));
        }
        if u32::try_from(frame.step).is_err() {
            return Err(unwritable(format!(
                "step {} outside XTC's unsigned 32-bit step",
                frame.step
            )));
        }
        Ok(())
    }

    /// The number of frames written.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Flushes and returns the sink.
    pub fn into_inner(mut self) -> Result<W> {
        self.inner
            .file
            .flush()
            .map_err(|e| TrajError::io(&self.path, e))?;
        Ok(self.inner.file)
    }
}

impl XtcWriter<Vec<u8>> {
    /// The bytes of `frame` as frame `index` of an XTC file at `path` (for
    /// errors) with `precision`: XTC frames stand alone, so a writer can
    /// encode a batch of frames in parallel and append them in order.
    ///
    /// ```
    /// let f = rottraj::Frame::new(vec![[1.0, 2.0, 3.0]; 20]);
    /// let one = rottraj::XtcWriter::encode(&f, 0, "mem.xtc", 1000.0)?;
    /// let mut w = rottraj::XtcWriter::new(Vec::new(), "mem.xtc", 1000.0);
    /// w.write_frame(&f)?;
    /// assert_eq!(one, w.into_inner()?);
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn encode(
        frame: &Frame,
        index: usize,
        path: impl AsRef<Path>,
        precision: f32,
    ) -> Result<Vec<u8>> {
        let mut w = Self::new(Vec::new(), path, precision);
        w.frames = index;
        w.write_frame(frame)?;
        w.into_inner()
    }
}

thread_local! {
    /// Set while this thread decodes: a panic then is the frame's damage.
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, catching a panic without printing its message (the caller
/// reports the damaged frame instead). The process's panic hook is wrapped
/// once so that panics elsewhere, and on other threads, print as before.
fn quietly<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(std::cell::Cell::get) {
                previous(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let run = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    run
}

impl Indexed for XtcReader {
    fn offsets(&mut self) -> &mut Offsets {
        &mut self.at
    }
    fn source(&mut self) -> &mut Source {
        &mut self.src
    }
    fn skip_frame(&mut self) -> Result<bool> {
        self.skip_one()
    }
}
