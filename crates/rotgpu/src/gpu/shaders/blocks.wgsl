// Block k of the output is operator k applied to the input:
//   * expansion (`per_block_input` = 0): the input is one block of
//     `block` points and every operator copies it (K operators x N atoms);
//   * frames (`per_block_input` = 1): the input holds K blocks and block k
//     moves by operator k (all frames of a trajectory in one pass).
// One output point per invocation, packed xyz f32 in and out; 2-D dispatch
// as in transform.wgsl.

// Transform: prologue.wgsl.

struct Params {
    // Output points (K blocks of `block`).
    count: u32,
    // Points per block.
    block: u32,
    // 1: input block k feeds output block k; 0: one input block feeds all.
    per_block_input: u32,
    // Threads in one row of the 2-D dispatch.
    row_threads: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> operators: array<Transform>;
@group(0) @binding(2) var<storage, read> input: array<f32>;
@group(0) @binding(3) var<storage, read_write> output: array<f32>;

@compute @workgroup_size(256)
fn blocks(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * params.row_threads;
    if (i >= params.count) {
        return;
    }
    let k = i / params.block;
    var j = i % params.block;
    if (params.per_block_input == 1u) {
        j = i;
    }
    let t = operators[k];
    let h = vec4<f32>(input[3u * j], input[3u * j + 1u], input[3u * j + 2u], 1.0);
    output[3u * i] = dot(t.row0, h);
    output[3u * i + 1u] = dot(t.row1, h);
    output[3u * i + 2u] = dot(t.row2, h);
}
