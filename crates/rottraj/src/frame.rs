//! One trajectory frame (Å, ps) and its periodic cell.

use std::path::Path;

use crate::error::{Result, TrajError};

/// One frame: positions in Å, the periodic cell, time in ps and the
/// integrator step. Readers fill a `Frame` in place, so one buffer serves a
/// whole trajectory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Atom positions in Å, in the file's order.
    pub positions: Vec<[f32; 3]>,
    /// The periodic cell, `None` when the file stores none (or a zero one).
    pub cell: Option<Cell>,
    /// Time in ps.
    pub time: f64,
    /// Integrator step.
    pub step: i64,
}

impl Frame {
    /// A frame of `positions` (Å) at time 0, step 0, without a cell.
    ///
    /// ```
    /// let f = rottraj::Frame::new(vec![[1.0, 2.0, 3.0]]);
    /// assert_eq!(f.n_atoms(), 1);
    /// ```
    pub fn new(positions: Vec<[f32; 3]>) -> Self {
        Self {
            positions,
            ..Self::default()
        }
    }

    /// The number of atoms.
    pub fn n_atoms(&self) -> usize {
        self.positions.len()
    }

    /// The positions as one flat `x0 y0 z0 x1 …` slice.
    pub fn flat(&self) -> &[f32] {
        bytemuck::cast_slice(&self.positions)
    }

    /// The positions as one flat mutable slice.
    pub fn flat_mut(&mut self) -> &mut [f32] {
        bytemuck::cast_slice_mut(&mut self.positions)
    }
}

/// The periodic cell as its three edge vectors **a**, **b**, **c** (rows, Å).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// **a**, **b**, **c** in Å.
    pub vectors: [[f32; 3]; 3],
}

impl Cell {
    /// The cell of edge `lengths` (a, b, c in Å) and `angles` (α, β, γ in
    /// degrees) in the standard orientation: **a** along x, **b** in the xy
    /// plane (as GROMACS and MDAnalysis place it). A right angle gives exact
    /// zeros.
    ///
    /// ```
    /// let c = rottraj::Cell::from_lengths_angles([10.0, 20.0, 30.0], [90.0, 90.0, 90.0]);
    /// assert_eq!(c.vectors, [[10.0, 0.0, 0.0], [0.0, 20.0, 0.0], [0.0, 0.0, 30.0]]);
    /// ```
    pub fn from_lengths_angles(lengths: [f64; 3], angles: [f64; 3]) -> Self {
        let cos = |deg: f64| {
            if deg == 90.0 {
                0.0
            } else {
                deg.to_radians().cos()
            }
        };
        let (ca, cb, cg) = (cos(angles[0]), cos(angles[1]), cos(angles[2]));
        let sg = if angles[2] == 90.0 {
            1.0
        } else {
            angles[2].to_radians().sin()
        };
        let [a, b, c] = lengths;
        let cy = (ca - cb * cg) / sg;
        let cz = (1.0 - cb * cb - cy * cy).max(0.0).sqrt();
        let v = [
            [a, 0.0, 0.0],
            [b * cg, b * sg, 0.0],
            [c * cb, c * cy, c * cz],
        ];
        Self {
            vectors: v.map(|r| r.map(|x| x as f32)),
        }
    }

    /// The edge lengths (Å) and the angles α (b, c), β (a, c), γ (a, b) in
    /// degrees; the inverse of [`Cell::from_lengths_angles`].
    pub fn lengths_angles(&self) -> ([f64; 3], [f64; 3]) {
        let v = self.vectors.map(|r| r.map(f64::from));
        let dot = |p: [f64; 3], q: [f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
        let len = v.map(|r| dot(r, r).sqrt());
        let angle = |i: usize, j: usize| {
            if len[i] == 0.0 || len[j] == 0.0 {
                return 90.0;
            }
            let c = (dot(v[i], v[j]) / (len[i] * len[j])).clamp(-1.0, 1.0);
            if c == 0.0 {
                90.0
            } else {
                c.acos().to_degrees()
            }
        };
        (len, [angle(1, 2), angle(0, 2), angle(0, 1)])
    }

    /// `None` for an all-zero cell (how XTC and DCD say "no box").
    pub(crate) fn nonzero(vectors: [[f32; 3]; 3]) -> Option<Self> {
        let zero = vectors.iter().flatten().all(|&x| x == 0.0);
        (!zero).then_some(Self { vectors })
    }
}

/// The first non-finite position of frame `frame` of `path`, as an error.
pub(crate) fn check_finite(path: &Path, frame: usize, positions: &[[f32; 3]]) -> Result<()> {
    match positions
        .iter()
        .position(|p| !p.iter().all(|x| x.is_finite()))
    {
        None => Ok(()),
        Some(atom) => Err(TrajError::NonFinite {
            path: path.to_path_buf(),
            frame,
            atom,
            value: positions[atom],
        }),
    }
}

/// The checks every writer makes of frame `idx` before it encodes it, in
/// this order: its atom count is the first frame's (`n_atoms`, set by the
/// first frame); its positions are finite (scanned only when `scan`: the
/// XTC writer knows it from its own pass); its time is finite as the
/// formats store it, in single precision (a NaN, an infinity or a time
/// past f32's range would be written as a time no reader can use).
pub(crate) fn check_to_write(
    path: &Path,
    idx: usize,
    n_atoms: &mut Option<usize>,
    frame: &Frame,
    scan: bool,
) -> Result<()> {
    let n = frame.n_atoms();
    let expected = *n_atoms.get_or_insert(n);
    if n != expected {
        return Err(TrajError::AtomCount {
            path: path.to_path_buf(),
            frame: idx,
            expected,
            found: n,
        });
    }
    if scan {
        check_finite(path, idx, &frame.positions)?;
    }
    #[allow(clippy::cast_possible_truncation)]
    let stored = frame.time as f32;
    if stored.is_finite() {
        return Ok(());
    }
    Err(TrajError::Unwritable {
        path: path.to_path_buf(),
        frame: idx,
        detail: format!(
            "its time {} ps is not a finite single-precision number",
            frame.time
        ),
    })
}

/// A time read from frame `frame` of `path`: a NaN or an infinity is a
/// corrupt frame, not a time.
pub(crate) fn check_read_time(path: &Path, frame: usize, time: f64) -> Result<()> {
    if time.is_finite() {
        return Ok(());
    }
    Err(TrajError::Corrupt {
        path: path.to_path_buf(),
        frame,
        detail: format!("its time is {time}"),
    })
}
