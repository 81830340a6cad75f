// Correlation matrices M_ij = sum_a x_ia y_ja^T of all pairs i <= j of F
// precentred frames (N atoms each, packed xyz f32), for the all-pairs
// RMSD matrix: 9 multiply-adds per atom pair, the compute-bound job.
//
// Workgroup (J, I) computes the 16 x 16 tile of pairs (16 I + ty, 16 J + tx)
// (tiles below the diagonal return at once). Atoms go through workgroup
// memory in blocks of 32: each of the 256 invocations loads 6 floats of
// the tile's 16 row frames and 6 of its 16 column frames (contiguous
// runs: coalesced), then every invocation sums its pair over the block.
// Each block's sum is added into the running total, so a sum carries at
// most 32 + N / 32 roundings. The host solves the 4x4 eigenproblem (QCP)
// of each pair.

struct Params {
    frames: u32,
    atoms: u32,
    // The first tile row of this dispatch (a band of tile rows; the output
    // holds the band's rows only).
    tile_row0: u32,
    pad: u32,
}

const TILE: u32 = 16u;
const BLOCK: u32 = 32u;
// Floats of one frame's block: BLOCK atoms x 3.
const ROW: u32 = 96u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> frames: array<f32>;
@group(0) @binding(2) var<storage, read_write> pairs: array<f32>;

var<workgroup> xs: array<f32, 1536>;
var<workgroup> ys: array<f32, 1536>;

@compute @workgroup_size(16, 16)
fn pair_sums(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_id) lid3: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let ti = wid.y + params.tile_row0;
    if (wid.x < ti) {
        return;
    }
    let i = ti * TILE + lid3.y;
    let j = wid.x * TILE + lid3.x;
    let n3 = params.atoms * 3u;
    var total = array<f32, 9>();
    for (var a0 = 0u; a0 < params.atoms; a0 = a0 + BLOCK) {
        for (var k = 0u; k < 6u; k = k + 1u) {
            let idx = lid + 256u * k;
            let fr = idx / ROW;
            let rem = idx % ROW;
            let c = 3u * a0 + rem;
            let fi = ti * TILE + fr;
            let fj = wid.x * TILE + fr;
            var xv = 0.0;
            var yv = 0.0;
            if (c < n3 && fi < params.frames) {
                xv = frames[fi * n3 + c];
            }
            if (c < n3 && fj < params.frames) {
                yv = frames[fj * n3 + c];
            }
            xs[idx] = xv;
            ys[idx] = yv;
        }
        workgroupBarrier();
        var s = array<f32, 9>();
        let xb = lid3.y * ROW;
        let yb = lid3.x * ROW;
        for (var a = 0u; a < BLOCK; a = a + 1u) {
            let x = vec3<f32>(xs[xb + 3u * a], xs[xb + 3u * a + 1u], xs[xb + 3u * a + 2u]);
            let y = vec3<f32>(ys[yb + 3u * a], ys[yb + 3u * a + 1u], ys[yb + 3u * a + 2u]);
            s[0] += x.x * y.x;
            s[1] += x.x * y.y;
            s[2] += x.x * y.z;
            s[3] += x.y * y.x;
            s[4] += x.y * y.y;
            s[5] += x.y * y.z;
            s[6] += x.z * y.x;
            s[7] += x.z * y.y;
            s[8] += x.z * y.z;
        }
        for (var e = 0u; e < 9u; e = e + 1u) {
            total[e] += s[e];
        }
        workgroupBarrier();
    }
    if (i < params.frames && j < params.frames && i <= j) {
        let out = ((i - params.tile_row0 * TILE) * params.frames + j) * 9u;
        for (var e = 0u; e < 9u; e = e + 1u) {
            pairs[out + e] = total[e];
        }
    }
}
