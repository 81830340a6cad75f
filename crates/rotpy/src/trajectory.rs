//! Trajectory files through rottraj: `read_xtc` / `write_xtc` and the DCD
//! twins, numpy arrays of frames (F, N, 3) float32 Å and times in ps, the GIL
//! released while the file is read or written.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rottraj::{Format, Frame, FrameRange, TrajError, WriteOptions};

use crate::array::{f64_array, shape_text};

/// A rottraj error as Python's: `OSError` (its errno subclass) for the
/// operating system's refusals, `ValueError` for bad data; the message names
/// the file and the frame.
fn py_error(e: TrajError) -> PyErr {
    let message = e.to_string();
    match e {
        TrajError::Io { source, .. } => std::io::Error::new(source.kind(), message).into(),
        _ => PyValueError::new_err(message),
    }
}

/// Appends the frames of `selection` to `out` (frame after frame) and
/// their times to `times`.
fn fill(
    selection: &mut rottraj::Selection<'_>,
    out: &mut Vec<f32>,
    times: &mut Vec<f64>,
) -> rottraj::Result<()> {
    let mut frame = Frame::default();
    while selection.next_frame(&mut frame)?.is_some() {
        out.extend_from_slice(frame.flat());
        times.push(frame.time);
    }
    Ok(())
}

type Frames<'py> = (Bound<'py, PyArray3<f32>>, Bound<'py, PyArray1<f64>>);

/// The shared body of `read_xtc` and `read_dcd`. When the frame count is
/// known the frames go straight into a numpy-allocated array (numpy's
/// allocator asks for huge pages; page faults on a fresh Rust buffer cost
/// more than the reading); else (a damaged file, read until the damage if
/// the selection reaches it) into a growing buffer.
fn read(
    py: Python<'_>,
    path: PathBuf,
    format: Format,
    range: (Option<i64>, Option<i64>, Option<i64>),
) -> PyResult<Frames<'_>> {
    let range = FrameRange::new(range.0, range.1, range.2).map_err(py_error)?;
    let (mut reader, count) = py
        .detach(|| {
            let mut r = rottraj::open_as(&path, format)?;
            let count = r.n_frames().ok().map(|n| range.indices(n).count());
            Ok((r, count))
        })
        .map_err(py_error)?;
    let n = reader.n_atoms();
    let mut times = Vec::with_capacity(count.unwrap_or(0));
    // (Frames of no atoms take the growing buffer: no chunks to fill.)
    let Some(count) = count.filter(|_| n > 0) else {
        let mut flat = Vec::new();
        py.detach(|| fill(&mut reader.select(range), &mut flat, &mut times))
            .map_err(py_error)?;
        let frames = PyArray1::from_vec(py, flat).reshape([times.len(), n, 3])?;
        return Ok((frames, PyArray1::from_vec(py, times)));
    };
    let frames = PyArray3::<f32>::zeros(py, [count, n, 3], false);
    let mut view = frames.readwrite();
    let out = view.as_slice_mut()?;
    py.detach(|| {
        let mut selection = reader.select(range);
        let mut frame = Frame::default();
        for chunk in out.chunks_exact_mut(3 * n) {
            if selection.next_frame(&mut frame)?.is_none() {
                break;
            }
            chunk.copy_from_slice(frame.flat());
            times.push(frame.time);
        }
        Ok(())
    })
    .map_err(py_error)?;
    drop(view);
    if times.len() != count {
        return Err(PyValueError::new_err(format!(
            "{}: {} frames read of the {count} counted",
            path.display(),
            times.len()
        )));
    }
    Ok((frames, PyArray1::from_vec(py, times)))
}

/// `frames` as a C-contiguous float32 (F, N, 3) array.
fn frames_array<'py>(frames: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray3<'py, f32>> {
    let a = crate::array::require_real(frames, "float32")?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    match shape.as_slice() {
        [_, _, 3] => a.extract(),
        _ => Err(PyValueError::new_err(format!(
            "Expected `frames` to have shape (F, N, 3), got {}",
            shape_text(&shape)
        ))),
    }
}

/// The shared body of `write_xtc` and `write_dcd`: frame `i` at `times[i]`
/// ps (default `i`), step `i`.
fn write(
    path: PathBuf,
    format: Format,
    frames: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let frames = frames_array(frames)?;
    let (f, n) = (frames.shape()[0], frames.shape()[1]);
    // Files that no reader opens, or that lose what they were given.
    let empty = match (f, n, format) {
        (0, _, Format::Xtc | Format::Trr) => Some(
            "`frames` holds no frames; an XTC or TRR file of none would be 0 bytes, which \
             no reader opens (rot, MDAnalysis, GROMACS)",
        ),
        (0, _, _) => Some(
            "`frames` holds no frames; a DCD file of none would not keep the atom count \
             (MDAnalysis reads it as an empty file)",
        ),
        (_, 0, Format::Xtc | Format::Trr) => {
            Some("the frames have no atoms; MDAnalysis and GROMACS open no XTC or TRR file of none")
        }
        _ => None,
    };
    if let Some(why) = empty {
        return Err(PyValueError::new_err(format!("{}: {why}", path.display())));
    }
    let times: Vec<f64> = match times {
        None => (0..f).map(|i| i as f64).collect(),
        Some(t) => {
            let t = f64_array(t)?;
            if t.shape() != [f] {
                return Err(PyValueError::new_err(format!(
                    "Expected `times` to have shape ({f},), got {}",
                    shape_text(t.shape())
                )));
            }
            t.as_slice()?.to_vec()
        }
    };
    let flat = frames.as_slice()?;
    let py = frames.py();
    py.detach(|| {
        let mut w = rottraj::create_as(&path, format, WriteOptions::default())?;
        let mut frame = Frame::default();
        for (i, &time) in times.iter().enumerate() {
            let xyz = &flat[3 * n * i..3 * n * (i + 1)];
            frame.positions.clear();
            frame
                .positions
                .extend(xyz.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
            (frame.time, frame.step) = (time, i as i64);
            w.write_frame(&frame)?;
        }
        w.finish()
    })
    .map_err(py_error)
}

/// The reader and writer functions of one format.
macro_rules! format_functions {
    ($format:expr, $read:ident, $write:ident, $what:literal, $how:literal) => {
        #[doc = concat!("Frames `range(start, stop, step)` of the ", $what, " file `path`: (frames (F, N, 3) float32 Å, times (F,) ps).")]
        #[pyfunction]
        #[pyo3(signature = (path, start=None, stop=None, step=None))]
        pub fn $read(
            py: Python<'_>,
            path: PathBuf,
            start: Option<i64>,
            stop: Option<i64>,
            step: Option<i64>,
        ) -> PyResult<Frames<'_>> {
            read(py, path, $format, (start, stop, step))
        }

        #[doc = concat!("Writes `frames` (F, N, 3) Å as the ", $what, " file `path` (", $how, ").")]
        #[pyfunction]
        #[pyo3(signature = (path, frames, times=None))]
        pub fn $write(
            path: PathBuf,
            frames: &Bound<'_, PyAny>,
            times: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<()> {
            write(path, $format, frames, times)
        }
    };
}

format_functions!(
    Format::Xtc,
    read_xtc,
    write_xtc,
    "XTC",
    "precision 0.001 nm"
);
format_functions!(
    Format::Dcd,
    read_dcd,
    write_dcd,
    "DCD",
    "evenly spaced times"
);
format_functions!(
    Format::Trr,
    read_trr,
    write_trr,
    "TRR",
    "single precision, positions and box only"
);
