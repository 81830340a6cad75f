//! Superposition of paired point sets (QCP) and Wahba's problem.

pub(crate) mod align_vectors;
pub(crate) mod superpose;
