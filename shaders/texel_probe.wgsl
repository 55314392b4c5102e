// Trilinear texel-rate probe: every invocation marches one axis-aligned ray
// through the 3D texture, fetching `steps` trilinear samples with the same
// sampler the renderer uses, and writes their sum so nothing is optimised
// away. Neighbouring invocations read neighbouring texels, so this is the
// best case for the texture cache: an upper bound for any ray marcher.

struct Params {
    width: u32,
    height: u32,
    steps: u32,
    _pad: u32,
};

@group(0) @binding(0) var vol: texture_3d<f32>;
@group(0) @binding(1) var samp: sampler;
@group(0) @binding(2) var<storage, read_write> sums: array<f32>;
@group(0) @binding(3) var<uniform> p: Params;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= p.width || id.y >= p.height) {
        return;
    }
    let uv = (vec2<f32>(id.xy) + vec2<f32>(0.5)) / vec2<f32>(f32(p.width), f32(p.height));
    let dz = 1.0 / f32(p.steps);
    var acc = 0.0;
    for (var i = 0u; i < p.steps; i = i + 1u) {
        let pos = vec3<f32>(uv.x, uv.y, (f32(i) + 0.5) * dz);
        acc = acc + textureSampleLevel(vol, samp, pos, 0.0).r;
    }
    sums[id.y * p.width + id.x] = acc;
}
