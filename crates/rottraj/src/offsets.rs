//! Random access by the frame offsets a reader has passed: the one `seek`
//! and `n_frames` of the XTC and TRR readers, whose frames differ in size
//! and are found only by reading each header.

use crate::error::Result;
use crate::source::Source;

/// Where each frame reached so far starts, the frame at the source's
/// position, and the frame count once the end has been seen.
pub(crate) struct Offsets {
    /// `starts[i]`: where frame `i` starts, for every frame reached so far.
    starts: Vec<u64>,
    /// The frame that starts at the source's position.
    pub(crate) next: usize,
    /// The frame count, once the end has been reached.
    pub(crate) count: Option<usize>,
}

impl Offsets {
    pub(crate) fn new() -> Self {
        Self {
            starts: vec![0],
            next: 0,
            count: None,
        }
    }

    /// Frame `idx` was passed; the next one starts at `pos`.
    pub(crate) fn passed(&mut self, idx: usize, pos: u64) {
        self.next = idx + 1;
        if self.starts.len() == idx + 1 {
            self.starts.push(pos);
        }
    }
}

/// A reader whose frames are reached through their [`Offsets`].
pub(crate) trait Indexed {
    fn offsets(&mut self) -> &mut Offsets;
    fn source(&mut self) -> &mut Source;
    /// Skips the next frame by its header; `false` at the end of the file.
    fn skip_frame(&mut self) -> Result<bool>;

    /// Moves to frame `index` (the next one read); `false` when the file
    /// has fewer frames. Frames before it are skipped by their headers, not
    /// decoded, and their offsets kept, so going back is one seek.
    fn seek_frame(&mut self, index: usize) -> Result<bool> {
        let o = self.offsets();
        let from = index.min(o.starts.len() - 1);
        let at = o.starts[from];
        self.source().seek_to(at)?;
        self.offsets().next = from;
        while self.offsets().next < index {
            if !self.skip_frame()? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The number of frames (every header visited once, then kept), the
    /// reading position left as it was, also when the count fails (a
    /// damaged frame): reading then goes on from where it was and reports
    /// the damage when it reaches it.
    fn count_frames(&mut self) -> Result<usize> {
        if let Some(n) = self.offsets().count {
            return Ok(n);
        }
        let here = self.offsets().next;
        let scan = self.seek_frame(usize::MAX);
        self.seek_frame(here)?;
        scan?;
        let o = self.offsets();
        Ok(o.count.unwrap_or(o.next))
    }
}
