//! The `rot` Python package's native module (`rot._rot`): rotcore's forms
//! behind a scipy-compatible `Rotation`, and rotgpu's bulk paths on numpy
//! arrays. Built by maturin from `python/pyproject.toml`.

mod array;
mod bulk;
mod fork;
mod forms;
mod groups;
mod interp;
mod rigid;
mod rotation;
mod shape;
mod symmetry;
mod trajectory;

use pyo3::prelude::*;

/// Native part of the `rot` package; import `rot`, not this module.
#[pymodule]
fn _rot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<rotation::Rotation>()?;
    m.add_class::<interp::Slerp>()?;
    m.add_class::<rigid::RigidTransform>()?;
    m.add_class::<interp::RotationSpline>()?;
    m.add_function(wrap_pyfunction!(rotation::_rotation_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::transform, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::superpose, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::align, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::rmsd, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::rmsd_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::_rmsd_to, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::_rmsd_cross, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::_rust_transform_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(bulk::_rust_superpose_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(forms::compose_gibbs, m)?)?;
    m.add_function(wrap_pyfunction!(forms::factorize, m)?)?;
    m.add_function(wrap_pyfunction!(forms::kappa_axes, m)?)?;
    m.add_class::<symmetry::SymOp>()?;
    m.add_class::<symmetry::UnitCell>()?;
    m.add_function(wrap_pyfunction!(symmetry::space_group, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::read_xtc, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::write_xtc, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::read_dcd, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::write_dcd, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::read_trr, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::write_trr, m)?)?;
    Ok(())
}
