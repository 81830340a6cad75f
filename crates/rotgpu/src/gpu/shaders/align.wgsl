// Per-frame correlation sums of a trajectory against a centred reference.
//
// Workgroup (g, f) takes atoms [g A, (g + 1) A) of frame f (A =
// `atoms_per_group`, at most 8 per invocation), each coordinate shifted by
// the frame's first atom x0 so that the f32 terms stay the size of the
// molecule, not of its distance from the origin. Per atom it forms, in
// f32, the 13 terms
//   (x - x0)_a y_b (9),  |x - x0|^2 (1),  (x - x0)_a (3)
// (y: the reference, centred in f64 on the host); each invocation sums its
// <= 8 atoms in order, then the workgroup adds the 256 partial sums as a
// binary tree (8 levels), so every sum carries at most 16 roundings
// whatever N is. The host adds the groups' partials in f64 and corrects
// for x0 (the centring is exact algebra on the sums). Each workgroup's
// record is 16 floats: the 13 sums, then x0.

struct Params {
    // Atoms per frame.
    atoms: u32,
    // Workgroups per frame (dispatch x).
    groups_per_frame: u32,
    // Atoms one workgroup sums.
    atoms_per_group: u32,
    pad: u32,
}

const TERMS: u32 = 13u;
const RECORD: u32 = 16u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> frames: array<f32>;
@group(0) @binding(2) var<storage, read> reference: array<f32>;
@group(0) @binding(3) var<storage, read_write> partials: array<f32>;

var<workgroup> acc: array<array<f32, 13>, 256>;

@compute @workgroup_size(256)
fn frame_sums(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let g = wid.x;
    let f = wid.y;
    let base = f * params.atoms;
    let x0 = vec3<f32>(frames[3u * base], frames[3u * base + 1u], frames[3u * base + 2u]);
    var s = array<f32, 13>();
    let start = g * params.atoms_per_group;
    let end = min(start + params.atoms_per_group, params.atoms);
    for (var a = start + lid; a < end; a = a + 256u) {
        let b = 3u * (base + a);
        let x = vec3<f32>(frames[b], frames[b + 1u], frames[b + 2u]) - x0;
        let y = vec3<f32>(reference[3u * a], reference[3u * a + 1u], reference[3u * a + 2u]);
        s[0] += x.x * y.x;
        s[1] += x.x * y.y;
        s[2] += x.x * y.z;
        s[3] += x.y * y.x;
        s[4] += x.y * y.y;
        s[5] += x.y * y.z;
        s[6] += x.z * y.x;
        s[7] += x.z * y.y;
        s[8] += x.z * y.z;
        s[9] += x.x * x.x + x.y * x.y + x.z * x.z;
        s[10] += x.x;
        s[11] += x.y;
        s[12] += x.z;
    }
    acc[lid] = s;
    workgroupBarrier();
    for (var stride = 128u; stride > 0u; stride = stride >> 1u) {
        if (lid < stride) {
            for (var c = 0u; c < TERMS; c = c + 1u) {
                acc[lid][c] += acc[lid + stride][c];
            }
        }
        workgroupBarrier();
    }
    if (lid == 0u) {
        let out = (f * params.groups_per_frame + g) * RECORD;
        for (var c = 0u; c < TERMS; c = c + 1u) {
            partials[out + c] = acc[0][c];
        }
        partials[out + 13u] = x0.x;
        partials[out + 14u] = x0.y;
        partials[out + 15u] = x0.z;
    }
}
