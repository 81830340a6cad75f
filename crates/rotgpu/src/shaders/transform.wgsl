// Bulk rigid transform of packed xyz points (12 bytes a point, not padded).
//
// Two entry points compute the same map p -> R p + t:
//   * `transform_matrix`: R = S·S formed once per dispatch (on the CPU, in
//     f64, rounded to f32) and applied as a 3x4 matrix: 9 multiply-adds.
//   * `transform_ss`: Diamond's S applied twice to (x, y, z, 1), as in
//     SPEC.md §6 (S entries are ±λ, ±μ, ±ν, ±ρ): 32 multiply-adds.
// Points are addressed through a 2-D dispatch so that more than 65535
// workgroups can run: index = gid.x + gid.y * row_threads.

struct Transform {
    // (λ, μ, ν, ρ), scalar last.
    q: vec4<f32>,
    // Rows of R with the translation in .w.
    row0: vec4<f32>,
    row1: vec4<f32>,
    row2: vec4<f32>,
}

struct Params {
    // Points in this dispatch.
    count: u32,
    // Transform used by every point when `grouped` is 0.
    transform_index: u32,
    // 1: the transform of point i is transforms[groups[i]].
    grouped: u32,
    // Threads in one row of the 2-D dispatch.
    row_threads: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> transforms: array<Transform>;
@group(0) @binding(2) var<storage, read> input: array<f32>;
@group(0) @binding(3) var<storage, read_write> output: array<f32>;
@group(0) @binding(4) var<storage, read> groups: array<u32>;

fn point_index(gid: vec3<u32>) -> u32 {
    return gid.x + gid.y * params.row_threads;
}

fn transform_of(i: u32) -> Transform {
    if (params.grouped == 1u) {
        return transforms[groups[i]];
    }
    return transforms[params.transform_index];
}

// S x for S of q (SPEC.md §6), x homogeneous.
fn diamond_s(q: vec4<f32>, x: vec4<f32>) -> vec4<f32> {
    let l = q.x;
    let m = q.y;
    let n = q.z;
    let r = q.w;
    return vec4<f32>(
        -r * x.x + n * x.y - m * x.z + l * x.w,
        -n * x.x - r * x.y + l * x.z + m * x.w,
        m * x.x - l * x.y - r * x.z + n * x.w,
        l * x.x + m * x.y + n * x.z + r * x.w,
    );
}

@compute @workgroup_size(256)
fn transform_matrix(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = point_index(gid);
    if (i >= params.count) {
        return;
    }
    let t = transform_of(i);
    let b = 3u * i;
    let p = vec4<f32>(input[b], input[b + 1u], input[b + 2u], 1.0);
    output[b] = dot(t.row0, p);
    output[b + 1u] = dot(t.row1, p);
    output[b + 2u] = dot(t.row2, p);
}

@compute @workgroup_size(256)
fn transform_ss(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = point_index(gid);
    if (i >= params.count) {
        return;
    }
    let t = transform_of(i);
    let b = 3u * i;
    let p = vec4<f32>(input[b], input[b + 1u], input[b + 2u], 1.0);
    let y = diamond_s(t.q, diamond_s(t.q, p));
    output[b] = y.x + t.row0.w;
    output[b + 1u] = y.y + t.row1.w;
    output[b + 2u] = y.z + t.row2.w;
}
