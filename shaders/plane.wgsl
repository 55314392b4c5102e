// Orthogonal planes: one axial, coronal or sagittal slice of the volume,
// through the transfer function's colour or a window/level grey ramp.
// Output is premultiplied linear RGBA; outside the slice it is 0.

// Keep in sync with PlaneUniforms in src/render/plane.rs (240 bytes).
struct Plane {
    origin: vec4<f32>,     // texture coordinate at the slice's (0, 0)
    axis_u: vec4<f32>,     // texture step across the slice's width
    axis_v: vec4<f32>,     // texture step up the slice's height
    tex_scale: vec4<f32>,
    tex_offset: vec4<f32>,
    rect: vec4<f32>,       // x0, y0, width, height of the slice in pixels
    tf: vec4<f32>,         // lo, hi, table size, unused
    window: vec4<f32>,     // lo, hi, 1 = window/level, unused
    modes: vec4<u32>,      // channel mode, flags, texture channels, volume channels
    mix_colour: mat4x4<f32>, // column i: linear RGB of channel i (mode 8)
    mix_lo: vec4<f32>,     // per channel: window low end
    mix_inv: vec4<f32>,    // per channel: 1 / window width
};

@group(0) @binding(0) var<uniform> plane: Plane;
@group(0) @binding(1) var volume_tex: texture_3d<f32>;
@group(0) @binding(2) var volume_smp: sampler;
@group(0) @binding(3) var tf_table: texture_1d<f32>;

const LUMA: vec3<f32> = vec3<f32>(0.2126, 0.7152, 0.0722);

fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the viewport.
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

fn unit(x: f32) -> f32 {
    if (is_nan(x)) {
        return 0.0;
    }
    return clamp(x, 0.0, 1.0);
}

fn tf_lookup(u: f32) -> vec4<f32> {
    let n = u32(plane.tf.z);
    let x = u * (plane.tf.z - 1.0);
    let i0 = min(u32(floor(x)), n - 1u);
    let i1 = min(i0 + 1u, n - 1u);
    return mix(textureLoad(tf_table, i0, 0), textureLoad(tf_table, i1, 0), x - f32(i0));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let u = (frag.x - plane.rect.x) / plane.rect.z;
    let v = 1.0 - (frag.y - plane.rect.y) / plane.rect.w;
    if (u < 0.0 || u > 1.0 || v < 0.0 || v > 1.0) {
        return vec4<f32>(0.0);
    }
    var t = (plane.origin.xyz + u * plane.axis_u.xyz + v * plane.axis_v.xyz)
        * plane.tex_scale.xyz + plane.tex_offset.xyz;
    let flags = plane.modes.y;
    if ((flags & 2u) != 0u) { t.x = abs(t.x); }
    if ((flags & 4u) != 0u) { t.y = abs(t.y); }
    if ((flags & 8u) != 0u) { t.z = abs(t.z); }
    let s = textureSampleLevel(volume_tex, volume_smp, t, 0.0);
    let m = plane.modes.x;
    if (m == 5u) {
        var rgb = s.rgb;
        if ((flags & 1u) != 0u) {
            rgb = select(vec3<f32>(0.0), s.rgb / s.a, s.a > 0.0);
        }
        let a = clamp(s.a, 0.0, 1.0);
        return vec4<f32>(rgb * a, a);
    }
    if (m == 8u) {
        // Channels in their colours, added (src/render/mix.rs), as a
        // fluorescence viewer shows a plane.
        var rgb = vec3<f32>(0.0);
        for (var i = 0u; i < clamp(plane.modes.w, 1u, 4u); i = i + 1u) {
            let w = unit((s[i] - plane.mix_lo[i]) * plane.mix_inv[i]);
            rgb = rgb + w * plane.mix_colour[i].rgb;
        }
        return vec4<f32>(min(rgb, vec3<f32>(1.0)), 1.0);
    }
    var scalar = s[min(m, 3u)];
    if (m == 4u) {
        scalar = dot(s.rgb, LUMA);
    }
    if (m >= 6u) {
        var vec = s.rgb;
        if (m == 6u) {
            vec = 2.0 * s.rgb - vec3<f32>(1.0);
        }
        let len = length(vec);
        return vec4<f32>(select(vec3<f32>(0.0), abs(vec) / len, len > 0.0), 1.0);
    }
    if (plane.window.z > 0.5) {
        let g = unit((scalar - plane.window.x) / (plane.window.y - plane.window.x));
        return vec4<f32>(g, g, g, 1.0);
    }
    let e = tf_lookup(unit((scalar - plane.tf.x) / (plane.tf.y - plane.tf.x)));
    return vec4<f32>(e.rgb, 1.0);
}
