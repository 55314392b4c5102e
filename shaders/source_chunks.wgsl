// The volume read from chunks of the 3D texture limit's size
// (src/render/chunks.rs), for a volume past that limit that fits the GPU:
// composed after volume_common.wgsl in place of source_texture.wgsl. The
// chunk textures and `chunk_sample` are declared before it, one binding a
// chunk, as the bind group holds them (chunks::chunk_bindings).

struct Chunks { levels: vec4<u32>, e: array<vec4<u32>, 32> };
@group(2) @binding(0) var<uniform> chunk_table: Chunks;

// Level l at texture coordinate t, read from the chunk that owns it (see
// src/render/chunks.rs): clamp as clamp-to-edge does, find the chunk, and
// sample it at the same texel coordinate relative to its first texel.
fn sample_level(t: vec3<f32>, l: u32) -> vec4<f32> {
    let g = chunk_table.e[2u * l];
    let d = chunk_table.e[2u * l + 1u];
    let n = vec3<f32>(d.xyz);
    let owned = f32(d.w);
    let x = clamp(t * n - vec3<f32>(0.5), vec3<f32>(0.0), n - vec3<f32>(1.0));
    let c = min(vec3<u32>(floor(x / owned)), g.xyz - vec3<u32>(1u));
    let start = vec3<f32>(c) * owned;
    let size = min(vec3<f32>(owned + 1.0), n - start);
    let i = g.w + c.x + g.x * (c.y + g.y * c.z);
    return chunk_sample(i, (x - start + vec3<f32>(0.5)) / size);
}

// Its mip levels, for source_levels.wgsl's sample_coord.
fn level_count() -> u32 {
    return chunk_table.levels.x;
}

// Level 0's size in texels: brick skipping and gradients work in it.
fn volume_dims() -> vec3<u32> {
    return chunk_table.e[1u].xyz;
}
