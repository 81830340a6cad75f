//! Random and gridded rotations, distances, means, interpolation, splines, Jacobians.

pub(crate) mod distance;
pub(crate) mod grid;
pub(crate) mod interpolate;
pub mod jacobian;
pub(crate) mod mean;
pub(crate) mod random;
#[cfg(feature = "alloc")]
pub(crate) mod spline;
