//! The `rot` Python package's native module (`rot._rot`): rotcore's forms
//! behind a scipy-compatible `Rotation`, and rotgpu's bulk paths on numpy
//! arrays. Built by maturin from `python/pyproject.toml`.

mod array;
mod rotation;

use pyo3::prelude::*;

/// Native part of the `rot` package; import `rot`, not this module.
#[pymodule]
fn _rot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<rotation::Rotation>()?;
    m.add_function(wrap_pyfunction!(rotation::_rotation_from_state, m)?)?;
    Ok(())
}
