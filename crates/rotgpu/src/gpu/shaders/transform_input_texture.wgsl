// The input of transform.wgsl as an rgba32float texture holding the packed
// floats row by row, INPUT_WIDTH texels a row (the streamed chunks: copied
// there from the upload buffer). A texel fetch is a vector gather on
// software adapters, where a storage-buffer load is one scalar load a lane
// and component (Mesa's llvmpipe), so this is several times faster there.

const INPUT_WIDTH: u32 = 4096u;

@group(0) @binding(2) var input: texture_2d<f32>;

fn in4(k: u32) -> vec4<f32> {
    return textureLoad(input, vec2<u32>(k % INPUT_WIDTH, k / INPUT_WIDTH), 0);
}

