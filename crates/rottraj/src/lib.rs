//! Streaming readers and writers of molecular-dynamics trajectories for
//! `rot`: GROMACS XTC (through the `molly` crate's codec), GROMACS TRR
//! (single or double precision) and CHARMM / NAMD / LAMMPS DCD (either byte
//! order).
//!
//! * Units: positions in Å (`f32`), time in ps, as MDAnalysis reports them;
//!   XTC's and TRR's nm are converted on the way in and out.
//! * Streaming: a reader fills one [`Frame`] in place, so memory does not
//!   grow with the number of frames; [`FrameRange`] selects frames as
//!   Python's `range(start, stop, step)`, skipping the others without
//!   decoding them.
//! * Random access: [`Reader::seek`] (DCD by offset; XTC and TRR by
//!   skipping headers once, then by the offsets kept).
//! * Errors ([`TrajError`]) name the file and, for a frame, the frame: a
//!   truncated or damaged file, a NaN coordinate, a change of atom count.
//!   A trajectory is never read silently shorter, and [`create`] writes
//!   through a temporary file that becomes the output only on
//!   [`Writer::finish`].
//!
//! ```
//! use rottraj::{Cell, Frame};
//! let path = std::env::temp_dir().join("rottraj-doc-lib.xtc");
//! let mut w = rottraj::create(&path)?;
//! for i in 0..3 {
//!     let mut f = Frame::new(vec![[i as f32, 1.0, 2.0]; 12]);
//!     f.time = 10.0 * i as f64;
//!     f.step = 5000 * i;
//!     f.cell = Some(Cell::from_lengths_angles([50.0; 3], [90.0; 3]));
//!     w.write_frame(&f)?;
//! }
//! w.finish()?;
//!
//! let mut r = rottraj::open(&path)?;
//! let mut f = Frame::default();
//! r.seek(2)?;
//! r.read_frame(&mut f)?;
//! assert_eq!((f.time, f.step, f.positions[0]), (20.0, 10000, [2.0, 1.0, 2.0]));
//! # std::fs::remove_file(&path).unwrap();
//! # Ok::<(), rottraj::TrajError>(())
//! ```

mod dcd;
mod error;
mod frame;
mod offsets;
mod open;
mod range;
mod source;
mod trr;
mod xtc;

pub use dcd::{ByteOrder, DcdReader, DcdWriter, AKMA_PS};
pub use error::{Result, TrajError};
pub use frame::{Cell, Frame};
pub use open::{
    create, create_as, create_with, open, open_as, Format, Reader, Selection, WriteOptions, Writer,
};
pub use range::FrameRange;
pub use trr::{TrrReader, TrrWriter};
pub use xtc::{XtcRaw, XtcReader, XtcWriter};
