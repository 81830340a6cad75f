//! What a batch superposition returns: one [`FrameFit`] a frame, or the
//! all-pairs [`RmsdMatrix`].

use rotcore::RigidTransform;

/// The fit of one frame onto the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameFit {
    /// The transform taking the frame onto the reference (R·frame + t ≈ reference).
    pub transform: RigidTransform<f64>,
    /// The (weighted) RMSD after the fit, Å.
    pub rmsd: f64,
}

/// The symmetric F×F matrix of RMSDs after superposition, zero diagonal.
#[derive(Clone, Debug, PartialEq)]
pub struct RmsdMatrix {
    frames: usize,
    values: Vec<f64>,
}

impl RmsdMatrix {
    /// The matrix of `frames` frames whose upper triangle is `upper(i, j)`
    /// for every i < j (mirrored below, zero diagonal).
    pub(crate) fn from_upper(frames: usize, values: Vec<f64>) -> Self {
        debug_assert_eq!(values.len(), frames * frames);
        let mut values = values;
        for i in 0..frames {
            values[i * frames + i] = 0.0;
            for j in 0..i {
                values[i * frames + j] = values[j * frames + i];
            }
        }
        Self { frames, values }
    }
    /// The number of frames F.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// The RMSD between frames `i` and `j`.
    ///
    /// # Panics
    /// If `i` or `j` is not below [`RmsdMatrix::frames`].
    #[must_use]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(
            i < self.frames && j < self.frames,
            "frame index out of range"
        );
        self.values[i * self.frames + j]
    }
    /// Row `i`.
    #[must_use]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.frames..(i + 1) * self.frames]
    }
    /// All F² values, row-major.
    #[must_use]
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }
    /// All F² values, row-major, taken out (no copy).
    #[must_use]
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }
    /// The largest value (0 for fewer than two frames).
    #[must_use]
    pub fn max(&self) -> f64 {
        self.values.iter().copied().fold(0.0, f64::max)
    }
}
