// The volume at texture coordinate t for a source read level by level
// (source_paged.wgsl, source_chunks.wgsl: each gives `level_count` and
// `sample_level`): a level of detail between two levels blends them, as a
// mip chain's trilinear filter does. Composed after that source.

fn sample_coord(t: vec3<f32>, lod: f32) -> vec4<f32> {
    let levels = level_count();
    let l = clamp(lod, 0.0, f32(levels - 1u));
    let l0 = u32(floor(l));
    let f = l - f32(l0);
    let a = sample_level(t, l0);
    if (f <= 0.0 || l0 + 1u >= levels) {
        return a;
    }
    return mix(a, sample_level(t, l0 + 1u), f);
}
