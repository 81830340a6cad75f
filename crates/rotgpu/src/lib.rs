//! rotgpu.
