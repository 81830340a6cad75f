//! GROMACS TRR: uncompressed XDR (big-endian) frames, in single or double
//! precision. No maintained Rust crate reads them, so this file does,
//! following GROMACS' `trrio` and the `xdrfile` library MDAnalysis uses.
//!
//! Each frame is a header — magic 1993, the version string
//! `GMX_trn_file` (as an XDR string after its C length), the byte sizes of
//! the ir, e, box, virial, pressure, top, sym, x, v and f blocks, natoms,
//! step, nre, then t and λ as reals — followed by the box, virial,
//! pressure, x, v and f blocks that have a nonzero size. The real size (4
//! or 8 bytes) is the one the block sizes imply. Frames differ in size (a
//! frame may carry x, v or f or any of them), so the reader keeps the
//! offsets of the frames it has passed, as the XTC reader does.
//!
//! A frame without positions (only velocities or forces, as `gmx mdrun
//! -nstvout` writes between position frames) is refused when read, with an
//! error naming it: MDAnalysis yields such frames but has no positions for
//! them, and skipping them would renumber the file's frames. Counting and
//! seeking pass over them.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Result, TrajError};
use crate::frame::{check_finite, check_read_time, check_to_write, Cell, Frame};
use crate::offsets::{Indexed, Offsets};
use crate::source::{Fill, Source};

/// The magic number that opens every frame.
const MAGIC: i32 = 1993;
/// The version string after it.
const VERSION: &[u8; 12] = b"GMX_trn_file";
/// Bytes of a header before t and λ: magic, string length (13), XDR
/// string length (12), the string, 13 integers.
const FIXED: usize = 24 + 52;
/// nm → Å.
const NM: f32 = 10.0;

/// One frame's header, checked.
#[derive(Clone, Copy, Debug)]
struct Header {
    /// Bytes of a real: 4 or 8.
    real: usize,
    /// Block sizes in file order: box, virial, pressure, x, v, f.
    blocks: [usize; 6],
    natoms: usize,
    step: i32,
    time: f64,
}

impl Header {
    /// Checks the fixed part of a header; returns it with t left 0 and
    /// the real size deduced from the block sizes.
    fn parse(b: &[u8; FIXED]) -> std::result::Result<Self, String> {
        let int = |i: usize| i32::from_be_bytes(std::array::from_fn(|k| b[4 * i + k]));
        if int(0) != MAGIC {
            return Err(format!("magic number {}, expected {MAGIC}", int(0)));
        }
        if int(1) != 13 || int(2) != 12 || &b[12..24] != VERSION {
            return Err("no `GMX_trn_file` version string after the magic number".into());
        }
        let s: [i32; 13] = std::array::from_fn(|i| int(6 + i));
        if let Some(i) = s.iter().position(|&v| v < 0) {
            return Err(format!("negative header field {i} ({})", s[i]));
        }
        let [ir, e, bx, vir, pres, top, sym, x, v, f, natoms, step, _nre] = s.map(|v| v as usize);
        if ir + e + top + sym != 0 {
            return Err("ir, e, top or sym blocks, which GROMACS has not written since 3.x".into());
        }
        let n3 = 3 * natoms;
        let real = [(bx, 9), (vir, 9), (pres, 9), (x, n3), (v, n3), (f, n3)]
            .into_iter()
            .find(|&(size, count)| size != 0 && count != 0)
            .map_or(4, |(size, count)| size / count);
        let fits = |size: usize, count: usize| size == 0 || size == real * count;
        let ok = (real == 4 || real == 8)
            && fits(bx, 9)
            && fits(vir, 9)
            && fits(pres, 9)
            && [x, v, f].iter().all(|&size| fits(size, n3));
        if !ok {
            return Err(format!(
                "block sizes box {bx}, virial {vir}, pressure {pres}, x {x}, v {v}, f {f} \
                 do not fit {natoms} atoms in single or double precision"
            ));
        }
        Ok(Self {
            real,
            blocks: [bx, vir, pres, x, v, f],
            natoms,
            step: step as i32,
            time: 0.0,
        })
    }

    /// Bytes of the blocks after the header.
    fn body_len(&self) -> u64 {
        self.blocks.iter().map(|&b| b as u64).sum()
    }

    /// The `i`-th real of `b`.
    fn real_at(&self, b: &[u8], i: usize) -> f32 {
        let at = i * self.real;
        if self.real == 8 {
            f64::from_be_bytes(std::array::from_fn(|k| b[at + k])) as f32
        } else {
            f32::from_be_bytes(std::array::from_fn(|k| b[at + k]))
        }
    }
}

/// A streaming TRR reader with random access by the offsets it has passed.
pub struct TrrReader {
    src: Source,
    n_atoms: usize,
    /// The frames' offsets, the next frame and the count.
    at: Offsets,
    raw: Vec<u8>,
    /// Keep only atoms `0..k` of each frame (see [`TrrReader::set_needed`]).
    needed: Option<usize>,
}

impl TrrReader {
    /// Opens `path` and reads its first header.
    ///
    /// ```no_run
    /// let mut r = rottraj::TrrReader::open("md.trr")?;
    /// let mut frame = rottraj::Frame::default();
    /// while r.read_frame(&mut frame)? {
    ///     println!("{} ps: {} atoms", frame.time, frame.n_atoms());
    /// }
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let src = Source::open(path.as_ref())?;
        let mut this = Self {
            src,
            n_atoms: 0,
            at: Offsets::new(),
            raw: Vec::new(),
            needed: None,
        };
        let bad = |detail: String| TrajError::BadHeader {
            path: path.as_ref().to_path_buf(),
            format: "TRR",
            detail,
        };
        this.n_atoms = match this.header(0) {
            Ok(Some(h)) => h.natoms,
            Ok(None) => return Err(bad("the file is empty".into())),
            Err(TrajError::Corrupt { detail, .. }) => return Err(bad(detail)),
            Err(e) => return Err(e),
        };
        this.src.seek_to(0)?;
        this.at.count = None;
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

    /// The frame the next [`TrrReader::read_frame`] reads.
    pub fn position(&self) -> usize {
        self.at.next
    }

    /// Frames read from now on hold only atoms `0..k` (`None`: every
    /// atom); the block sizes are still checked, the values past the cut
    /// are not.
    pub fn set_needed(&mut self, k: Option<usize>) {
        self.needed = k;
    }

    /// Reads the next frame into `frame`; `false` at the end of the file.
    /// A frame without positions, a file that ends inside a frame, a
    /// damaged header or a NaN coordinate is an error naming the frame.
    pub fn read_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let idx = self.at.next;
        let Some(h) = self.header(idx)? else {
            return Ok(false);
        };
        if h.blocks[3] == 0 {
            return Err(TrajError::NoPositions {
                path: self.src.path().to_path_buf(),
                frame: idx,
            });
        }
        let mut raw = std::mem::take(&mut self.raw);
        raw.resize(h.body_len() as usize, 0);
        let filled = self.src.fill(&mut raw);
        let filled = filled.map(|f| f == Fill::Full);
        if !filled? {
            self.raw = raw;
            return Err(self.truncated(idx, "the file ends inside the frame's blocks"));
        }
        decode(&h, &raw, self.needed, frame);
        self.raw = raw;
        check_finite(self.src.path(), idx, &frame.positions)?;
        check_read_time(self.src.path(), idx, frame.time)?;
        self.passed(idx);
        Ok(true)
    }

    /// Moves to frame `index` (the next one read); `false` when the file
    /// has fewer frames. Frames before it are skipped by their headers and
    /// their offsets kept, so going back is one seek.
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
        self.src.seek_to(self.src.pos() + h.body_len())?;
        self.passed(idx);
        Ok(true)
    }

    /// Notes that frame `idx` was passed and the next one starts here.
    fn passed(&mut self, idx: usize) {
        let pos = self.src.pos();
        self.at.passed(idx, pos);
    }

    /// Reads frame `idx`'s header (t included); `None` at a clean end of
    /// file. The frame's blocks must lie inside the file.
    fn header(&mut self, idx: usize) -> Result<Option<Header>> {
        let mut b = [0u8; FIXED];
        match self.src.fill(&mut b)? {
            Fill::Full => {}
            Fill::Eof => {
                self.at.count = Some(idx);
                return Ok(None);
            }
            Fill::Short(_) => return Err(self.truncated(idx, "the file ends inside the header")),
        }
        let mut h = Header::parse(&b).map_err(|d| self.corrupt(idx, d))?;
        let mut t = [0u8; 16];
        let reals = &mut t[..2 * h.real];
        if self.src.fill(reals)? != Fill::Full {
            return Err(self.truncated(idx, "the file ends inside the header"));
        }
        h.time = match h.real {
            8 => f64::from_be_bytes(std::array::from_fn(|k| t[k])),
            _ => f64::from(f32::from_be_bytes(std::array::from_fn(|k| t[k]))),
        };
        if idx > 0 && h.natoms != self.n_atoms {
            return Err(TrajError::AtomCount {
                path: self.src.path().to_path_buf(),
                frame: idx,
                expected: self.n_atoms,
                found: h.natoms,
            });
        }
        let left = self.src.len() - self.src.pos();
        if h.body_len() > left {
            let detail = format!(
                "its blocks need {} bytes, the file has {left} more",
                h.body_len()
            );
            return Err(self.truncated(idx, &detail));
        }
        Ok(Some(h))
    }

    fn truncated(&self, frame: usize, detail: &str) -> TrajError {
        TrajError::Truncated {
            path: self.src.path().to_path_buf(),
            frame,
            detail: detail.to_string(),
        }
    }

    fn corrupt(&self, frame: usize, detail: String) -> TrajError {
        TrajError::Corrupt {
            path: self.src.path().to_path_buf(),
            frame,
            detail,
        }
    }
}

/// Fills `frame` from the blocks `raw` of a frame with header `h`:
/// positions (atoms `0..needed`) and box in Å, as MDAnalysis converts them
/// (to `f32` in nm first, then × 10), time and step.
fn decode(h: &Header, raw: &[u8], needed: Option<usize>, frame: &mut Frame) {
    frame.cell = None;
    if h.blocks[0] != 0 {
        let v: [[f32; 3]; 3] =
            std::array::from_fn(|r| std::array::from_fn(|c| h.real_at(raw, 3 * r + c) * NM));
        frame.cell = Cell::nonzero(v);
    }
    let x = &raw[h.blocks[..3].iter().sum::<usize>()..];
    let n = needed.map_or(h.natoms, |k| k.min(h.natoms));
    frame.positions.resize(n, [0.0; 3]);
    for (i, p) in frame.positions.iter_mut().enumerate() {
        *p = std::array::from_fn(|c| h.real_at(x, 3 * i + c) * NM);
    }
    frame.time = h.time;
    frame.step = i64::from(h.step);
}

/// A single-precision TRR writer: each frame's box and positions (nm), its
/// step and time, λ 0, as `gmx trjconv -o X.trr` writes a position-only
/// trajectory.
pub struct TrrWriter<W: Write> {
    sink: W,
    path: PathBuf,
    n_atoms: Option<usize>,
    frames: usize,
    buf: Vec<u8>,
}

impl<W: Write> TrrWriter<W> {
    /// A writer to `sink`; `path` names the file in errors.
    ///
    /// ```
    /// use rottraj::{Frame, TrrWriter};
    /// let mut w = TrrWriter::new(Vec::new(), "mem.trr");
    /// w.write_frame(&Frame::new(vec![[1.0, 2.0, 3.0]]))?;
    /// let bytes = w.into_inner()?;
    /// assert_eq!(&bytes[12..24], b"GMX_trn_file");
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn new(sink: W, path: impl AsRef<Path>) -> Self {
        Self {
            sink,
            path: path.as_ref().to_path_buf(),
            n_atoms: None,
            frames: 0,
            buf: Vec::new(),
        }
    }

    /// Appends `frame` (its step must fit the header's 32-bit integer).
    pub fn write_frame(&mut self, frame: &Frame) -> Result<()> {
        let (idx, n) = (self.frames, frame.n_atoms());
        check_to_write(&self.path, idx, &mut self.n_atoms, frame, true)?;
        let unwritable = |detail: String| TrajError::Unwritable {
            path: self.path.clone(),
            frame: idx,
            detail,
        };
        let step = i32::try_from(frame.step)
            .map_err(|_| unwritable(format!("step {} does not fit TRR's 32 bits", frame.step)))?;
        let xs = i32::try_from(12 * n)
            .map_err(|_| unwritable(format!("{n} atoms are more than TRR can store")))?;
        let b = &mut self.buf;
        b.clear();
        let ints = [MAGIC, 13, 12];
        b.extend(ints.iter().flat_map(|v| v.to_be_bytes()));
        b.extend(VERSION);
        let sizes = [0, 0, 36, 0, 0, 0, 0, xs, 0, 0, n as i32, step, 0];
        b.extend(sizes.iter().flat_map(|v| v.to_be_bytes()));
        b.extend((frame.time as f32).to_be_bytes());
        b.extend(0f32.to_be_bytes());
        let cell = frame.cell.map_or([[0.0; 3]; 3], |c| c.vectors);
        b.extend(cell.iter().flatten().flat_map(|x| (x / NM).to_be_bytes()));
        b.extend(frame.flat().iter().flat_map(|x| (x / NM).to_be_bytes()));
        self.sink
            .write_all(&self.buf)
            .map_err(|e| TrajError::io(&self.path, e))?;
        self.frames += 1;
        Ok(())
    }

    /// The number of frames written.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Flushes and returns the sink.
    pub fn into_inner(mut self) -> Result<W> {
        self.sink
            .flush()
            .map_err(|e| TrajError::io(&self.path, e))?;
        Ok(self.sink)
    }
}

impl Indexed for TrrReader {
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
