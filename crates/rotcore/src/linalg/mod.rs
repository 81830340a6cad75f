//! The small linear algebra the forms need: the `Real` scalar, vectors, 3×3 and 4×4 matrices, the quaternion-eigenvector projection, the SSE product.

pub(crate) mod matrix3;
pub(crate) mod matrix4;
pub(crate) mod nearest;
pub(crate) mod real;
#[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
pub(crate) mod sse;
pub(crate) mod vector;
