// Raster path: view-aligned slice polygons, drawn back to front with
// premultiplied "over" blending (src = One, dst = OneMinusSrcAlpha).
// Prepended with volume_common.wgsl.
//
// The polygons are cut from the box grown by about a pixel, and fragments
// outside the true box (or its clipped part) are discarded here. So whether a pixel gets a slab
// is decided by the same test as in the compute path (is the sample point
// inside the box?) rather than by the rasterizer's sub-pixel vertex
// snapping, and the two paths agree at the box's faces and silhouette.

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
    if (any(in.world < frame.clip_lo.xyz) || any(in.world > frame.clip_hi.xyz)) {
        discard;
    }
    var dir = frame.forward.xyz;
    if (is_perspective()) {
        dir = normalize(in.world - frame.eye.xyz);
    }
    return shade(in.world, dir);
}
