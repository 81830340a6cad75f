//! Frame selection with the semantics of Python's `range(start, stop, step)`.

use crate::error::{Result, TrajError};

/// Frames `start, start + step, …` below `stop` (exclusive), numbered from 0
/// in the file, as Python's `range`. A `stop` past the end of the file ends
/// the selection at the last frame (as slicing does); `start` defaults to 0,
/// `stop` to the end, `step` to 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame.
    pub start: usize,
    /// One past the last frame, `None` for the end of the file.
    pub stop: Option<usize>,
    /// Distance between frames (≥ 1).
    pub step: usize,
}

impl Default for FrameRange {
    fn default() -> Self {
        Self::ALL
    }
}

impl FrameRange {
    /// Every frame.
    pub const ALL: Self = Self {
        start: 0,
        stop: None,
        step: 1,
    };

    /// The selection `range(start, stop, step)` with the options left out as
    /// `None`; a zero or negative `step`, or a negative `start` or `stop`, is
    /// an error (frames are counted forwards from 0).
    ///
    /// ```
    /// let r = rottraj::FrameRange::new(Some(2), Some(9), Some(3)).unwrap();
    /// assert_eq!(r.indices(100).collect::<Vec<_>>(), [2, 5, 8]);
    /// assert!(rottraj::FrameRange::new(None, None, Some(0)).is_err());
    /// ```
    pub fn new(start: Option<i64>, stop: Option<i64>, step: Option<i64>) -> Result<Self> {
        let non_negative = |name: &str, v: i64| {
            usize::try_from(v)
                .map_err(|_| TrajError::Range(format!("{name} = {v} must be 0 or more")))
        };
        let step = step.unwrap_or(1);
        if step < 1 {
            return Err(TrajError::Range(format!("step = {step} must be 1 or more")));
        }
        Ok(Self {
            start: non_negative("start", start.unwrap_or(0))?,
            stop: stop.map(|s| non_negative("stop", s)).transpose()?,
            step: non_negative("step", step)?,
        })
    }

    /// The selected frame numbers of a file of `n_frames` frames.
    pub fn indices(&self, n_frames: usize) -> impl Iterator<Item = usize> {
        let stop = self.stop.map_or(n_frames, |s| s.min(n_frames));
        (self.start..stop).step_by(self.step)
    }

    /// The `k`-th selected frame number, `None` once past `stop`.
    pub(crate) fn nth(&self, k: usize) -> Option<usize> {
        let i = self.start.checked_add(k.checked_mul(self.step)?)?;
        self.stop.is_none_or(|s| i < s).then_some(i)
    }
}
