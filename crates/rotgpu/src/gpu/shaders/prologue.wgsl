// The structs several shaders share, prepended to each of them when its
// pipeline is built (`gpu::wgsl`).

// One transform record as the host packs it (`gpu::buffers`, 64 bytes,
// std430): transform.wgsl and blocks.wgsl.
struct Transform {
    // (λ, μ, ν, ρ), scalar last (unused by blocks.wgsl: any affine
    // operator, proper or not).
    q: vec4<f32>,
    // Rows of R (or of the operator) with the translation in .w.
    row0: vec4<f32>,
    row1: vec4<f32>,
    row2: vec4<f32>,
}

// The parameters of the streamed transforms: transform.wgsl and
// transform_f64.wgsl.
struct StreamParams {
    // Points in this dispatch.
    count: u32,
    // Transform used by every point when `grouped` is 0.
    transform_index: u32,
    // 1: the transform of point i is transforms[groups[i]].
    grouped: u32,
    // Threads in one row of the 2-D dispatch.
    row_threads: u32,
    // transforms[transform_index] (f32 points), so that every invocation
    // reads it from uniform memory: one load, not one a lane.
    transform: Transform,
}

