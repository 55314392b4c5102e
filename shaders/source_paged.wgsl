// The volume read through the brick pool (src/render/paging.rs), for a
// volume past the GPU budget: composed after volume_common.wgsl in place of
// source_texture.wgsl. Entries are level << 27 | slot z << 18 | y << 9 | x
// (gpu_page_table).

struct Paging { info: vec4<u32>, slots: vec4<u32>, e: array<vec4<u32>, 32> };
@group(2) @binding(0) var<uniform> paging: Paging;
@group(2) @binding(1) var brick_pool: texture_3d<f32>;
@group(2) @binding(2) var<storage, read> page_table: array<u32>;

// Level `want` at texture coordinate t, from the finest resident brick
// (see src/render/paging.rs).
fn sample_level(t: vec3<f32>, want: u32) -> vec4<f32> {
    let b = f32(paging.info.y);
    let levels = paging.info.x;
    var l = want;
    for (var i = 0u; i < 16u; i++) {
        let g = paging.e[2u * l];
        let n = vec3<f32>(paging.e[2u * l + 1u].xyz);
        let x = clamp(t * n - vec3<f32>(0.5), vec3<f32>(0.0), n - vec3<f32>(1.0));
        let c = min(vec3<u32>(floor(x / b)), g.xyz - vec3<u32>(1u));
        let entry = page_table[g.w + c.x + g.x * (c.y + g.y * c.z)];
        let el = entry >> 27u;
        if (el == l) {
            let slot = vec3<u32>(entry & 511u, (entry >> 9u) & 511u, (entry >> 18u) & 511u);
            let sg = paging.slots.xyz;
            let origin = vec3<f32>(slot) * (b + 1.0);
            let local = x - vec3<f32>(c) * b;
            let pool = vec3<f32>(sg) * (b + 1.0);
            return textureSampleLevel(brick_pool, volume_smp, (origin + local + vec3<f32>(0.5)) / pool, 0.0);
        }
        if (el <= l || el >= levels) {
            break;
        }
        l = el;
    }
    // Nothing resident here yet (a store's pinned bricks still on their
    // way): the single texture's copy of the volume, so the first frame
    // is the whole volume, coarse.
    return textureSampleLevel(volume_tex, volume_smp, t, 0.0);
}

// Its mip levels, for source_levels.wgsl's sample_coord.
fn level_count() -> u32 {
    return paging.info.x;
}

// Level 0's size in texels: brick skipping and gradients work in it.
fn volume_dims() -> vec3<u32> {
    return paging.e[1u].xyz;
}
