//! The one error type of the crate: every variant names the file, and every
//! variant about a frame names the frame (numbered from 0 in the file).

use std::path::{Path, PathBuf};

/// What went wrong reading or writing a trajectory.
#[derive(Debug, thiserror::Error)]
pub enum TrajError {
    /// The extension names no format this crate reads or writes.
    #[error("{}: unknown trajectory format (expected a .xtc, .trr or .dcd file)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The operating system refused (open, read, write, seek, rename).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file's header cannot be read as the format its extension names.
    #[error("{}: not a valid {format} header: {detail}", path.display())]
    BadHeader {
        /// The file.
        path: PathBuf,
        /// `"XTC"`, `"TRR"` or `"DCD"`.
        format: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// The file ends inside a frame.
    #[error("{}: frame {frame} is truncated ({detail})", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The frame that is cut short.
        frame: usize,
        /// What was missing.
        detail: String,
    },
    /// A frame's bytes cannot be decoded.
    #[error("{}: frame {frame} is corrupt: {detail}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The frame.
        frame: usize,
        /// What is wrong.
        detail: String,
    },
    /// A frame stores no positions (a TRR frame of only velocities or
    /// forces).
    #[error("{}: frame {frame} has no positions (only velocities or forces); \
             write the trajectory with positions in every frame (gmx trjconv -o)", path.display())]
    NoPositions {
        /// The file.
        path: PathBuf,
        /// The frame.
        frame: usize,
    },
    /// A coordinate is NaN or infinite (read, or handed to a writer).
    #[error("{}: frame {frame}: atom {atom} has a non-finite coordinate {value:?}", path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The frame.
        frame: usize,
        /// The atom (from 0).
        atom: usize,
        /// Its coordinates.
        value: [f32; 3],
    },
    /// A frame has another number of atoms than the file's first frame.
    #[error("{}: frame {frame} has {found} atoms, the trajectory has {expected}", path.display())]
    AtomCount {
        /// The file.
        path: PathBuf,
        /// The frame.
        frame: usize,
        /// The first frame's count.
        expected: usize,
        /// This frame's count.
        found: usize,
    },
    /// A valid file using a feature this crate does not read (DCD fixed
    /// atoms, fluctuating charges).
    #[error("{}: {detail}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// The feature and why.
        detail: String,
    },
    /// A frame cannot be stored in the format being written.
    #[error("{}: frame {frame} cannot be written: {detail}", path.display())]
    Unwritable {
        /// The file.
        path: PathBuf,
        /// The frame.
        frame: usize,
        /// Why.
        detail: String,
    },
    /// A frame selection that `range(start, stop, step)` would not accept.
    #[error("invalid frame selection: {0}")]
    Range(String),
}

impl TrajError {
    /// `source` on `path`, as [`TrajError::Io`].
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The frame the error is about, where it is about one.
    pub fn frame(&self) -> Option<usize> {
        match self {
            Self::Truncated { frame, .. }
            | Self::Corrupt { frame, .. }
            | Self::NoPositions { frame, .. }
            | Self::NonFinite { frame, .. }
            | Self::AtomCount { frame, .. }
            | Self::Unwritable { frame, .. } => Some(*frame),
            _ => None,
        }
    }
}

/// The crate's `Result`.
pub type Result<T> = std::result::Result<T, TrajError>;
