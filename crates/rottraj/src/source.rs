//! The one byte source under both readers: a buffered file that knows its
//! path, its position and its length, and tells a clean end of file (no byte
//! of the next frame) from a short read (the file ends inside a frame).

use std::fs::File;
use std::io::{BufReader, ErrorKind, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use crate::error::{Result, TrajError};

/// How a read of a fixed number of bytes ended.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Fill {
    /// Every byte was read.
    Full,
    /// The file ended before the first byte.
    Eof,
    /// The file ended after this many bytes.
    Short(usize),
}

/// A buffered trajectory file.
pub(crate) struct Source {
    file: BufReader<File>,
    path: PathBuf,
    pos: u64,
    len: u64,
}

impl Source {
    /// Opens `path` for reading.
    pub fn open(path: &Path) -> Result<Self> {
        // A pipe, socket or device is refused before it is opened: opening
        // a FIFO waits for a writer, and the readers seek (to the first
        // header again, to the frames' offsets), which a stream cannot.
        let kind = std::fs::metadata(path).map_err(|e| TrajError::io(path, e))?;
        if !kind.is_file() && !kind.is_dir() {
            return Err(TrajError::Unsupported {
                path: path.to_path_buf(),
                detail: "not a regular file (a pipe, socket or device): trajectories are \
                         read with seeks; copy it to a file first"
                    .into(),
            });
        }
        let file = File::open(path).map_err(|e| TrajError::io(path, e))?;
        let meta = file.metadata().map_err(|e| TrajError::io(path, e))?;
        if meta.is_dir() {
            let e = std::io::Error::new(ErrorKind::IsADirectory, "is a directory");
            return Err(TrajError::io(path, e));
        }
        Ok(Self {
            file: BufReader::with_capacity(1 << 20, file),
            path: path.to_path_buf(),
            pos: 0,
            len: meta.len(),
        })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The byte offset of the next read.
    pub fn pos(&self) -> u64 {
        self.pos
    }

    /// The file's length in bytes when opened.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Fills `buf`, telling a clean end of file from a short read.
    pub fn fill(&mut self, buf: &mut [u8]) -> Result<Fill> {
        let mut got = 0;
        while got < buf.len() {
            match self.file.read(&mut buf[got..]) {
                Ok(0) => break,
                Ok(n) => got += n,
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(TrajError::io(&self.path, e)),
            }
        }
        self.pos += got as u64;
        Ok(match got {
            n if n == buf.len() => Fill::Full,
            0 => Fill::Eof,
            n => Fill::Short(n),
        })
    }

    /// Moves to byte `offset`.
    pub fn seek_to(&mut self, offset: u64) -> Result<()> {
        if offset != self.pos {
            let delta = offset as i64 - self.pos as i64;
            self.file
                .seek_relative(delta)
                .or_else(|_| self.file.seek(SeekFrom::Start(offset)).map(drop))
                .map_err(|e| TrajError::io(&self.path, e))?;
            self.pos = offset;
        }
        Ok(())
    }
}
