// Raster path: view-aligned slice polygons, drawn back to front with
// premultiplied "over" blending (src = One, dst = OneMinusSrcAlpha).
// Prepended with volume_common.wgsl.

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_main(@location(0) p: vec3<f32>) -> VsOut {
    var out: VsOut;
    out.clip = frame.clip_from_world * vec4<f32>(p, 1.0);
    out.world = p;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    var dir = frame.forward.xyz;
    if (is_perspective()) {
        dir = normalize(in.world - frame.eye.xyz);
    }
    return shade(in.world, dir);
}
