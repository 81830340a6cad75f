//! Superposition of paired point sets (QCP) and Wahba's problem.

pub(crate) mod align_vectors;
#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod avx;
pub(crate) mod superpose;
