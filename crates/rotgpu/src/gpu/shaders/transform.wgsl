// Bulk rigid transform of packed xyz points (12 bytes a point, not padded).
//
// Two kernels compute the same map p -> R p + t:
//   * `transform_matrix`: R = S·S formed once per dispatch (on the CPU, in
//     f64, rounded to f32) and applied as a 3x4 matrix: 9 multiply-adds.
//   * `transform_ss`: Diamond's S applied twice to (x, y, z, 1), as in
//     docs/SPEC.md §6 (S entries are ±λ, ±μ, ±ν, ±ρ): 32 multiply-adds.
// Each has a `_grouped` twin: point i moves by transforms[groups[i]].
// Points are addressed through a 2-D dispatch so that more than 65535
// workgroups can run: index = gid.x + gid.y * row_threads.

// Transform and StreamParams: prologue.wgsl. The input (binding 2) and
// `in4(k)`, its k-th vec4 of packed floats, come from the file prepended
// before this one: transform_input_texture.wgsl (the streamed chunks) or
// transform_input_buffer.wgsl (resident points).

@group(0) @binding(0) var<uniform> params: StreamParams;
@group(0) @binding(1) var<storage, read> transforms: array<Transform>;
@group(0) @binding(3) var<storage, read_write> output: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> groups: array<u32>;

fn point_index(gid: vec3<u32>) -> u32 {
    return gid.x + gid.y * params.row_threads;
}

// S x for S of q (docs/SPEC.md §6), x homogeneous.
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

// Each invocation moves four points: three vec4 loads hold
// x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3. The plain entry points move
// whole quads only, with no branch but the end of the dispatch: the host
// pads input and output to whole quads (the points past `count` in the last
// one are computed and never read back). Software adapters (llvmpipe) run
// every side of a branch under a lane mask, so the component-by-component
// path of a partial quad, or of grouped points, would cost every
// invocation; it is in the `_grouped` entry points alone.

fn load_point(j: u32) -> vec3<f32> {
    let f = 3u * j;
    return vec3<f32>(in4(f / 4u)[f % 4u], in4((f + 1u) / 4u)[(f + 1u) % 4u], in4((f + 2u) / 4u)[(f + 2u) % 4u]);
}

fn store_point(j: u32, v: vec3<f32>) {
    let f = 3u * j;
    output[f / 4u][f % 4u] = v.x;
    output[(f + 1u) / 4u][(f + 1u) % 4u] = v.y;
    output[(f + 2u) / 4u][(f + 2u) % 4u] = v.z;
}

fn apply_matrix(t: Transform, p: vec3<f32>) -> vec3<f32> {
    let h = vec4<f32>(p, 1.0);
    return vec3<f32>(dot(t.row0, h), dot(t.row1, h), dot(t.row2, h));
}

fn apply_ss(t: Transform, p: vec3<f32>) -> vec3<f32> {
    let y = diamond_s(t.q, diamond_s(t.q, vec4<f32>(p, 1.0)));
    return y.xyz + vec3<f32>(t.row0.w, t.row1.w, t.row2.w);
}

fn apply(t: Transform, p: vec3<f32>, ss: bool) -> vec3<f32> {
    if (ss) {
        return apply_ss(t, p);
    }
    return apply_matrix(t, p);
}

// One transform (the uniform one) for the whole quad.
fn run(gid: vec3<u32>, ss: bool) {
    let quad = point_index(gid);
    if (4u * quad >= params.count) {
        return;
    }
    let t = params.transform;
    let a = in4(3u * quad);
    let b = in4(3u * quad + 1u);
    let c = in4(3u * quad + 2u);
    let p0 = apply(t, a.xyz, ss);
    let p1 = apply(t, vec3<f32>(a.w, b.xy), ss);
    let p2 = apply(t, vec3<f32>(b.zw, c.x), ss);
    let p3 = apply(t, c.yzw, ss);
    output[3u * quad] = vec4<f32>(p0, p1.x);
    output[3u * quad + 1u] = vec4<f32>(p1.yz, p2.xy);
    output[3u * quad + 2u] = vec4<f32>(p2.z, p3);
}

// Point j of the quad moves by transforms[groups[j]], point by point.
fn run_grouped(gid: vec3<u32>, ss: bool) {
    let first = 4u * point_index(gid);
    let last = min(first + 4u, params.count);
    for (var j = first; j < last; j = j + 1u) {
        store_point(j, apply(transforms[groups[j]], load_point(j), ss));
    }
}

@compute @workgroup_size(256)
fn transform_matrix(@builtin(global_invocation_id) gid: vec3<u32>) {
    run(gid, false);
}

@compute @workgroup_size(256)
fn transform_ss(@builtin(global_invocation_id) gid: vec3<u32>) {
    run(gid, true);
}

@compute @workgroup_size(256)
fn transform_matrix_grouped(@builtin(global_invocation_id) gid: vec3<u32>) {
    run_grouped(gid, false);
}

@compute @workgroup_size(256)
fn transform_ss_grouped(@builtin(global_invocation_id) gid: vec3<u32>) {
    run_grouped(gid, true);
}
