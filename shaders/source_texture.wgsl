// The volume read from one 3D texture (group 0's volume_tex): composed
// after volume_common.wgsl. source_paged.wgsl and source_chunks.wgsl are the
// other sources, for volumes one texture cannot hold.

// The volume at texture coordinate t, for marches that step coordinates
// themselves.
fn sample_coord(t: vec3<f32>, lod: f32) -> vec4<f32> {
    return textureSampleLevel(volume_tex, volume_smp, t, lod);
}

// Level 0's size in texels: brick skipping and gradients work in it.
fn volume_dims() -> vec3<u32> {
    return textureDimensions(volume_tex, 0);
}
