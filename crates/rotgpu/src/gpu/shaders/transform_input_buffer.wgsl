// The input of transform.wgsl as a storage buffer of packed floats
// (resident points: the buffer a previous pass wrote).

@group(0) @binding(2) var<storage, read> input: array<vec4<f32>>;

fn in4(k: u32) -> vec4<f32> {
    return input[k];
}

