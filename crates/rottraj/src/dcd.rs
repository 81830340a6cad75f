//! CHARMM / NAMD / LAMMPS DCD: Fortran unformatted records (a 4-byte length
//! before and after each), in either byte order. No maintained Rust crate
//! reads them, so this file does, following the layout of VMD's dcdplugin and
//! MDAnalysis' reading of the unit cell.
//!
//! Header: record 1 = `CORD` + 20 control integers (0 frame count, 1 first
//! step, 2 steps between frames, 8 fixed atoms, 9 time step, 10 unit cell
//! present, 11 fourth dimension, 19 CHARMM version; an X-PLOR file has
//! version 0 and a double time step in 9–10), record 2 = title lines of 80
//! characters, record 3 = the atom count. Each frame: the unit cell record
//! (6 doubles A, cos γ, B, cos β, cos α, C) when present, then the x, y and z
//! records (f32 Å), and a w record in 4-D files (skipped).

use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::{Result, TrajError};
use crate::frame::{check_finite, check_read_time, check_to_write, Cell, Frame};
use crate::source::{Fill, Source};

/// One AKMA time unit (CHARMM's) in ps.
pub const AKMA_PS: f64 = 4.888821e-2;
/// The CHARMM version a written header carries (as NAMD and MDAnalysis).
const CHARMM_VERSION: i32 = 24;

/// The byte order of a binary file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ByteOrder {
    /// Least significant byte first (x86, ARM).
    #[default]
    Little,
    /// Most significant byte first.
    Big,
}

impl ByteOrder {
    fn i32(self, b: &[u8]) -> i32 {
        let w = [b[0], b[1], b[2], b[3]];
        match self {
            Self::Little => i32::from_le_bytes(w),
            Self::Big => i32::from_be_bytes(w),
        }
    }
    fn f32(self, b: &[u8]) -> f32 {
        f32::from_bits(self.i32(b) as u32)
    }
    fn f64(self, b: &[u8]) -> f64 {
        let w: [u8; 8] = std::array::from_fn(|i| b[i]);
        match self {
            Self::Little => f64::from_le_bytes(w),
            Self::Big => f64::from_be_bytes(w),
        }
    }
    fn put_i32(self, out: &mut Vec<u8>, v: i32) {
        out.extend(match self {
            Self::Little => v.to_le_bytes(),
            Self::Big => v.to_be_bytes(),
        });
    }
    fn put_f64(self, out: &mut Vec<u8>, v: f64) {
        out.extend(match self {
            Self::Little => v.to_le_bytes(),
            Self::Big => v.to_be_bytes(),
        });
    }
}

/// What the header says about every frame.
#[derive(Clone, Debug)]
struct Layout {
    order: ByteOrder,
    n_atoms: usize,
    has_cell: bool,
    has_w: bool,
    /// Frame count stored in the header.
    nset: usize,
    istart: i64,
    nsavc: i64,
    /// Time between two integrator steps, ps.
    delta_ps: f64,
}

impl Layout {
    /// Bytes of one frame.
    fn frame_len(&self) -> u64 {
        let axis = 8 + 4 * self.n_atoms as u64;
        let cell = if self.has_cell { 8 + 48 } else { 0 };
        cell + axis * (3 + u64::from(self.has_w))
    }
}

/// A streaming DCD reader with random access (fixed-size frames).
pub struct DcdReader {
    src: Source,
    layout: Layout,
    header_len: u64,
    /// Whole frames in the file.
    complete: usize,
    next: usize,
    raw: Vec<u8>,
    /// Keep only atoms `0..k` of each frame (see [`DcdReader::set_needed`]).
    needed: Option<usize>,
}

impl DcdReader {
    /// Opens `path` and reads its header.
    ///
    /// ```no_run
    /// let mut r = rottraj::DcdReader::open("md.dcd")?;
    /// r.seek(10)?;
    /// let mut frame = rottraj::Frame::default();
    /// r.read_frame(&mut frame)?;
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let mut src = Source::open(path.as_ref())?;
        let layout = read_header(&mut src)?;
        let header_len = src.pos();
        let complete = ((src.len() - header_len) / layout.frame_len()) as usize;
        Ok(Self {
            src,
            layout,
            header_len,
            complete,
            next: 0,
            raw: Vec::new(),
            needed: None,
        })
    }

    /// The number of atoms of every frame.
    pub fn n_atoms(&self) -> usize {
        self.layout.n_atoms
    }

    /// The path read.
    pub fn path(&self) -> &Path {
        self.src.path()
    }

    /// The frame the next [`DcdReader::read_frame`] reads.
    pub fn position(&self) -> usize {
        self.next
    }

    /// Frames read from now on hold only atoms `0..k` (`None`: every
    /// atom); the record lengths are still checked, the values past the
    /// cut are not (a reader that needs every atom checks them).
    pub fn set_needed(&mut self, k: Option<usize>) {
        self.needed = k;
    }

    /// The byte order of the file.
    pub fn byte_order(&self) -> ByteOrder {
        self.layout.order
    }

    /// The number of frames; a file that ends inside a frame is an error
    /// naming that frame.
    pub fn n_frames(&self) -> Result<usize> {
        let rest = (self.src.len() - self.header_len) % self.layout.frame_len();
        if rest != 0 {
            return Err(self.truncated(self.complete));
        }
        Ok(self.complete)
    }

    /// The frame count the header states. CHARMM writes the count it plans
    /// before the run (and a stopped run leaves it), so the file's whole
    /// frames count, as in VMD and MDAnalysis; a caller may warn on a
    /// difference.
    pub fn header_frames(&self) -> usize {
        self.layout.nset
    }

    /// Moves to frame `index`; `false` when the file has fewer whole frames.
    pub fn seek(&mut self, index: usize) -> Result<bool> {
        if index > self.complete {
            // Past the end: an error when the file was cut, not a clean end.
            return self.n_frames().map(|_| false);
        }
        let offset = self.header_len + index as u64 * self.layout.frame_len();
        self.src.seek_to(offset)?;
        self.next = index;
        Ok(true)
    }

    /// Reads the next frame into `frame`; `false` at the end of the file.
    pub fn read_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let idx = self.next;
        self.raw.resize(self.layout.frame_len() as usize, 0);
        match self.src.fill(&mut self.raw)? {
            Fill::Full => {}
            Fill::Eof => return Ok(false),
            _ => return Err(self.truncated(idx)),
        }
        let l = &self.layout;
        let mut at = 0;
        frame.cell = None;
        if l.has_cell {
            let rec = record(&self.raw, &mut at, 48, l.order).map_err(|d| self.corrupt(idx, d))?;
            frame.cell = unit_cell(std::array::from_fn(|i| l.order.f64(&rec[8 * i..])));
        }
        let n = l.n_atoms;
        frame
            .positions
            .resize(self.needed.map_or(n, |k| k.min(n)), [0.0; 3]);
        let decode = match l.order {
            ByteOrder::Little => f32::from_le_bytes,
            ByteOrder::Big => f32::from_be_bytes,
        };
        for axis in 0..3 {
            let rec =
                record(&self.raw, &mut at, 4 * n, l.order).map_err(|d| self.corrupt(idx, d))?;
            let (words, _) = rec.as_chunks::<4>();
            for (p, &w) in frame.positions.iter_mut().zip(words) {
                p[axis] = decode(w);
            }
        }
        check_finite(self.src.path(), idx, &frame.positions)?;
        frame.step = l.istart + idx as i64 * l.nsavc;
        frame.time = frame.step as f64 * l.delta_ps;
        check_read_time(self.src.path(), idx, frame.time)?;
        self.next = idx + 1;
        Ok(true)
    }

    fn truncated(&self, frame: usize) -> TrajError {
        let rest = (self.src.len() - self.header_len) % self.layout.frame_len();
        TrajError::Truncated {
            path: self.src.path().to_path_buf(),
            frame,
            detail: format!(
                "the file ends {rest} bytes into it; a frame is {} bytes",
                self.layout.frame_len()
            ),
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

/// The payload of the Fortran record of `len` bytes at `*at` in `b`.
fn record<'b>(
    b: &'b [u8],
    at: &mut usize,
    len: usize,
    order: ByteOrder,
) -> std::result::Result<&'b [u8], String> {
    let start = *at;
    let head = order.i32(&b[start..]);
    let tail = order.i32(&b[start + 4 + len..]);
    if head != len as i32 || tail != len as i32 {
        return Err(format!(
            "record at byte {start} of the frame is marked {head}/{tail} bytes, expected {len}"
        ));
    }
    *at = start + 8 + len;
    Ok(&b[start + 4..start + 4 + len])
}

/// The stored cell `[A, γ, B, β, α, C]` read as MDAnalysis does: angles as
/// cosines when all three lie in [−1, 1], box vectors when a value is
/// negative or an angle above 180, degrees otherwise; `None` when zero.
fn unit_cell(raw: [f64; 6]) -> Option<Cell> {
    if raw.iter().all(|&x| x == 0.0) {
        return None;
    }
    let lengths = [raw[0], raw[2], raw[5]];
    let angles = [raw[4], raw[3], raw[1]];
    if angles.iter().all(|a| (-1.0..=1.0).contains(a)) {
        let deg = angles.map(|c| 90.0 - c.asin().to_degrees());
        return Some(Cell::from_lengths_angles(lengths, deg));
    }
    if raw.iter().any(|&x| x < 0.0) || angles.iter().any(|&a| a > 180.0) {
        let v = [
            [raw[0], raw[1], raw[3]],
            [raw[1], raw[2], raw[4]],
            [raw[3], raw[4], raw[5]],
        ];
        return Some(Cell {
            vectors: v.map(|r| r.map(|x| x as f32)),
        });
    }
    Some(Cell::from_lengths_angles(lengths, angles))
}

/// Reads and checks the three header records; leaves `src` at frame 0.
fn read_header(src: &mut Source) -> Result<Layout> {
    let path = src.path().to_path_buf();
    let bad = |detail: String| TrajError::BadHeader {
        path: path.clone(),
        format: "DCD",
        detail,
    };
    let mut first = [0u8; 92];
    if src.fill(&mut first)? != Fill::Full {
        return Err(bad(
            "the file is shorter than the first header record".into()
        ));
    }
    let order = match (
        i32::from_le_bytes([first[0], first[1], first[2], first[3]]),
        &first[4..8],
    ) {
        (84, b"CORD") => ByteOrder::Little,
        (_, b"CORD") if i32::from_be_bytes([first[0], first[1], first[2], first[3]]) == 84 => {
            ByteOrder::Big
        }
        _ => return Err(bad("no 84-byte `CORD` record at the start".into())),
    };
    let ic: [i32; 20] = std::array::from_fn(|i| order.i32(&first[8 + 4 * i..]));
    if order.i32(&first[88..]) != 84 {
        return Err(bad("the first record's closing length is not 84".into()));
    }
    let charmm = ic[19] != 0;
    let delta = if charmm {
        f64::from(order.f32(&first[44..]))
    } else {
        order.f64(&first[44..])
    };
    let title = read_title(src, order).map_err(bad)?;
    let n_atoms = read_natoms(src, order).map_err(bad)?;
    if !(0..=i64::try_from(n_atoms).unwrap_or(i64::MAX)).contains(&i64::from(ic[8])) {
        // Not a count of these atoms: a damaged header, not fixed atoms.
        return Err(bad(format!(
            "the fixed-atom count is {}, not between 0 and the {n_atoms} atoms",
            ic[8]
        )));
    }
    if ic[8] != 0 {
        return Err(TrajError::Unsupported {
            path,
            detail: format!(
                "{} of the {n_atoms} atoms are fixed: such DCD frames store only the free atoms, \
                 which this reader does not expand; write the trajectory without fixed atoms",
                ic[8]
            ),
        });
    }
    // LAMMPS' dump dcd writes its time step in its own time unit (fs for
    // `units real`, as MDAnalysis' LAMMPS reader assumes); CHARMM and NAMD in AKMA.
    let unit = if title.contains("LAMMPS") {
        1e-3
    } else {
        AKMA_PS
    };
    Ok(Layout {
        order,
        n_atoms,
        has_cell: charmm && ic[10] != 0,
        has_w: charmm && ic[11] != 0,
        nset: ic[0].max(0) as usize,
        istart: i64::from(ic[1]),
        nsavc: i64::from(ic[2].max(1)),
        delta_ps: delta * unit,
    })
}

/// Reads the title record; returns its text. As VMD's dcdplugin: the
/// record's length is 4 + 80·k, and NTITLE lines of 80 characters follow
/// (some writers' length and NTITLE disagree, so the closing length is not
/// held against the file; the atom-count record after it is checked).
fn read_title(src: &mut Source, order: ByteOrder) -> std::result::Result<String, String> {
    let short = || "the file ends inside the title record".to_string();
    let mut head = [0u8; 8];
    if src.fill(&mut head).map_err(|e| e.to_string())? != Fill::Full {
        return Err(short());
    }
    let (len, ntitle) = (order.i32(&head), order.i32(&head[4..]));
    if len < 4 || (len - 4) % 80 != 0 || !(0..=1 << 14).contains(&ntitle) {
        return Err(format!("title record of {len} bytes and {ntitle} lines"));
    }
    let mut body = vec![0u8; 80 * ntitle as usize + 4];
    if src.fill(&mut body).map_err(|e| e.to_string())? != Fill::Full {
        return Err(short());
    }
    body.truncate(80 * ntitle as usize);
    Ok(String::from_utf8_lossy(&body).into_owned())
}

/// Reads the atom-count record.
fn read_natoms(src: &mut Source, order: ByteOrder) -> std::result::Result<usize, String> {
    let mut b = [0u8; 12];
    if src.fill(&mut b).map_err(|e| e.to_string())? != Fill::Full {
        return Err("the file ends inside the atom-count record".into());
    }
    let (head, n, tail) = (order.i32(&b), order.i32(&b[4..]), order.i32(&b[8..]));
    if head != 4 || tail != 4 || n < 0 {
        return Err(format!("atom-count record {head}/{n}/{tail}"));
    }
    Ok(n as usize)
}

/// The DCD time axis: every frame's time is (ISTART + i·NSAVC)·DELTA.
#[derive(Clone, Copy, Debug, Default)]
struct TimeAxis {
    first: Option<(f64, i64)>,
    /// (istart, nsavc, delta in ps as stored).
    fixed: Option<(i64, i64, f64)>,
}

impl TimeAxis {
    /// Takes frame `idx` at `time` (ps) and `step`; an error text when the
    /// times are not the even spacing a DCD can store.
    fn add(&mut self, idx: usize, time: f64, step: i64) -> std::result::Result<(), String> {
        let Some((t0, s0)) = self.first else {
            self.first = Some((time, step));
            return Ok(());
        };
        let (istart, nsavc, delta) = match self.fixed {
            Some(f) => f,
            None => {
                let f = Self::fit(t0, s0, time, step)?;
                *self.fixed.get_or_insert(f)
            }
        };
        let want = (istart + idx as i64 * nsavc) as f64 * delta;
        let dt = nsavc as f64 * delta;
        if (time - want).abs() > 1e-3 * dt + 1e-6 * time.abs() {
            return Err(format!(
                "DCD stores evenly spaced times; frame {idx} is at {time} ps, not {want} ps"
            ));
        }
        Ok(())
    }

    /// (istart, nsavc, delta) from the first two frames: steps kept when
    /// they agree with the times, else one step per frame.
    fn fit(t0: f64, s0: i64, t1: f64, s1: i64) -> std::result::Result<(i64, i64, f64), String> {
        let dt = t1 - t0;
        if dt.is_nan() || dt <= 0.0 {
            return Err(format!(
                "DCD stores increasing times; {t1} ps follows {t0} ps"
            ));
        }
        let rounded = |delta_ps: f64| f64::from((delta_ps / AKMA_PS) as f32) * AKMA_PS;
        let ds = s1 - s0;
        if ds > 0 && s0 >= 0 {
            let delta = rounded(dt / ds as f64);
            if (t0 - s0 as f64 * delta).abs() <= 1e-3 * dt + 1e-6 * t0.abs() {
                return Ok((s0, ds, delta));
            }
        }
        let delta = rounded(dt);
        let istart = (t0 / delta).round();
        if (t0 - istart * delta).abs() > 1e-3 * dt || istart.abs() > f64::from(i32::MAX) {
            return Err(format!(
                "the first time {t0} ps is no whole multiple of the spacing {dt} ps"
            ));
        }
        Ok((istart as i64, 1, delta))
    }

    /// The header's (istart, nsavc, delta in ps) once every frame is in.
    fn header(&self) -> (i64, i64, f64) {
        match (self.fixed, self.first) {
            (Some(f), _) => f,
            (None, Some((t0, s0))) if t0 != 0.0 && s0 > 0 => (s0, 1, t0 / s0 as f64),
            (None, Some((t0, _))) if t0 != 0.0 => (1, 1, t0),
            _ => (0, 1, AKMA_PS),
        }
    }
}

/// A DCD writer (CHARMM/NAMD layout with the unit-cell record, as MDAnalysis
/// and VMD write it) over a seekable sink: the header's frame count and time
/// axis are filled in by [`DcdWriter::finish`].
pub struct DcdWriter<W: Write + Seek> {
    sink: W,
    path: PathBuf,
    order: ByteOrder,
    n_atoms: Option<usize>,
    frames: usize,
    times: TimeAxis,
    buf: Vec<u8>,
}

impl<W: Write + Seek> DcdWriter<W> {
    /// A writer to `sink` in byte `order`; `path` names the file in errors.
    ///
    /// ```
    /// use rottraj::{ByteOrder, DcdWriter, Frame};
    /// let mut w = DcdWriter::new(std::io::Cursor::new(Vec::new()), "mem.dcd", ByteOrder::Little);
    /// w.write_frame(&Frame::new(vec![[1.0, 2.0, 3.0]]))?;
    /// let bytes = w.finish()?.into_inner();
    /// assert_eq!(&bytes[4..8], b"CORD");
    /// # Ok::<(), rottraj::TrajError>(())
    /// ```
    pub fn new(sink: W, path: impl AsRef<Path>, order: ByteOrder) -> Self {
        Self {
            sink,
            path: path.as_ref().to_path_buf(),
            order,
            n_atoms: None,
            frames: 0,
            times: TimeAxis::default(),
            buf: Vec::new(),
        }
    }

    /// Appends `frame` (its time must continue the even spacing of the
    /// frames before it; its step is stored as ISTART + i·NSAVC).
    pub fn write_frame(&mut self, frame: &Frame) -> Result<()> {
        let idx = self.frames;
        let n = frame.n_atoms();
        check_to_write(&self.path, idx, &mut self.n_atoms, frame, true)?;
        self.times
            .add(idx, frame.time, frame.step)
            .map_err(|detail| TrajError::Unwritable {
                path: self.path.clone(),
                frame: idx,
                detail,
            })?;
        if idx == 0 {
            let header = self.header_bytes(n, (0, 1, AKMA_PS));
            self.put(&header)?;
        }
        self.buf.clear();
        self.frame_bytes(frame);
        let bytes = std::mem::take(&mut self.buf);
        let put = self.put(&bytes);
        self.buf = bytes;
        put?;
        self.frames += 1;
        Ok(())
    }

    /// Appends the cell and x, y, z records of `frame` to `buf`.
    fn frame_bytes(&mut self, frame: &Frame) {
        let (o, b) = (self.order, &mut self.buf);
        let (len, ang) = frame
            .cell
            .map_or(([0.0; 3], [90.0; 3]), |c| c.lengths_angles());
        let cos = |deg: f64| (90.0 - deg).to_radians().sin();
        o.put_i32(b, 48);
        for v in [
            len[0],
            cos(ang[2]),
            len[1],
            cos(ang[1]),
            cos(ang[0]),
            len[2],
        ] {
            o.put_f64(b, v);
        }
        o.put_i32(b, 48);
        let n4 = 4 * frame.n_atoms() as i32;
        let encode = match o {
            ByteOrder::Little => f32::to_le_bytes,
            ByteOrder::Big => f32::to_be_bytes,
        };
        b.reserve(3 * (8 + 4 * frame.n_atoms()));
        for axis in 0..3 {
            o.put_i32(b, n4);
            b.extend(frame.positions.iter().flat_map(|p| encode(p[axis])));
            o.put_i32(b, n4);
        }
    }

    /// The three header records for `n` atoms and (istart, nsavc, delta).
    fn header_bytes(&self, n: usize, (istart, nsavc, delta_ps): (i64, i64, f64)) -> Vec<u8> {
        let (o, mut b) = (self.order, Vec::with_capacity(276));
        let mut ic = [0i32; 20];
        ic[0] = self.frames as i32;
        ic[1] = istart as i32;
        ic[2] = nsavc as i32;
        ic[3] = (istart + self.frames.saturating_sub(1) as i64 * nsavc) as i32;
        ic[9] = ((delta_ps / AKMA_PS) as f32).to_bits() as i32;
        ic[10] = 1;
        ic[19] = CHARMM_VERSION;
        o.put_i32(&mut b, 84);
        b.extend(b"CORD");
        ic.iter().for_each(|&v| o.put_i32(&mut b, v));
        o.put_i32(&mut b, 84);
        let title = format!(
            "{:<80}{:<80}",
            "REMARKS Created by rottraj", "REMARKS (rot)"
        );
        o.put_i32(&mut b, 164);
        o.put_i32(&mut b, 2);
        b.extend(title.as_bytes());
        o.put_i32(&mut b, 164);
        [4, n as i32, 4].iter().for_each(|&v| o.put_i32(&mut b, v));
        b
    }

    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        self.sink
            .write_all(bytes)
            .map_err(|e| TrajError::io(&self.path, e))
    }

    /// The number of frames written.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Writes the final header (frame count, time axis) and returns the sink.
    pub fn finish(mut self) -> Result<W> {
        let Some(n) = self.n_atoms else {
            let header = self.header_bytes(0, (0, 1, AKMA_PS));
            self.put(&header)?;
            return Ok(self.sink);
        };
        let header = self.header_bytes(n, self.times.header());
        let io = |e| TrajError::io(&self.path, e);
        let end = self.sink.stream_position().map_err(io)?;
        self.sink.seek(SeekFrom::Start(0)).map_err(io)?;
        self.put(&header)?;
        let io = |e| TrajError::io(&self.path, e);
        self.sink.seek(SeekFrom::Start(end)).map_err(io)?;
        self.sink.flush().map_err(io)?;
        Ok(self.sink)
    }
}
