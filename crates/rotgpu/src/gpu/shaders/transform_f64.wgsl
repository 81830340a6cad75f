// Rigid transform of packed xyz points in f64 (24 bytes a point), for
// adapters with SHADER_F64: p -> R p + t with R formed once (S·S) in f64.
// One point per invocation; the bindings, parameters and 2-D dispatch of
// transform.wgsl (one transform for the chunk, or one per point by group).

struct Transform64 {
    // Rows of R with the translation in the fourth lane.
    row0: vec4<f64>,
    row1: vec4<f64>,
    row2: vec4<f64>,
}

// StreamParams: prologue.wgsl.

@group(0) @binding(0) var<uniform> params: StreamParams;
@group(0) @binding(1) var<storage, read> transforms: array<Transform64>;
@group(0) @binding(2) var<storage, read> input: array<f64>;
@group(0) @binding(3) var<storage, read_write> output: array<f64>;
@group(0) @binding(4) var<storage, read> groups: array<u32>;

@compute @workgroup_size(256)
fn transform_f64(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * params.row_threads;
    if (i >= params.count) {
        return;
    }
    var k = params.transform_index;
    if (params.grouped == 1u) {
        k = groups[i];
    }
    let t = transforms[k];
    let b = 3u * i;
    let p = vec4<f64>(input[b], input[b + 1u], input[b + 2u], 1.0lf);
    output[b] = dot(t.row0, p);
    output[b + 1u] = dot(t.row1, p);
    output[b + 2u] = dot(t.row2, p);
}
