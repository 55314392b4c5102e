// The scene preview: a baked volume applied to geometry as the chapter's
// pixel shaders apply it. One fragment stage for the five uses (fog's
// volume is read by fog.wgsl after it); it also
// writes the G-buffer (position, interpolated normal and tangent, UV) that
// the f64 twin (src/scene/shade.rs) shades again on the CPU. Keep the
// formulas in step with that file.

struct Scene {
    clip_from_world: mat4x4<f32>,
    vol_from_world: mat4x4<f32>,
    rotation: mat4x4<f32>,   // the placement's rotation (vectors in the volume)
    eye: vec4<f32>,
    light: vec4<f32>,        // xyz light position, w ambient
    params: vec4<f32>,       // diffuse, kmax, k, bump strength
    albedo: vec4<f32>,
    domain: vec4<f32>,       // solid scalar: lo, hi of the grey ramp
    modes: vec4<u32>,        // use, octant, mirror-once bits (x 1, y 2, z 4), colour volume
};

@group(0) @binding(0) var<uniform> u: Scene;
@group(0) @binding(1) var vol: texture_3d<f32>;
@group(0) @binding(2) var smp: sampler;

const USE_ATTENUATION: u32 = 0u;
const USE_LIGHT_VECTOR: u32 = 1u;
const USE_SOLID: u32 = 2u;
const USE_SPECULAR: u32 = 3u;
const USE_FOG: u32 = 4u;
const TAU: f32 = 6.283185307179586;
// Bumps per unit of UV (BUMP_FREQUENCY in src/scene/shade.rs).
const BUMP_FREQUENCY: f32 = 8.0;

struct VIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
};

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var o: VOut;
    o.clip = u.clip_from_world * vec4<f32>(v.pos, 1.0);
    o.world = v.pos;
    o.normal = v.normal;
    o.tangent = v.tangent;
    o.uv = v.uv;
    return o;
}

struct FOut {
    @location(0) colour: vec4<f32>,
    @location(1) position: vec4<f32>,  // xyz, w = handedness (0: nothing drawn)
    @location(2) normal: vec4<f32>,    // interpolated normal, w = u
    @location(3) tangent: vec4<f32>,   // interpolated tangent, w = v
};

fn bump_normal(uv: vec2<f32>, g: f32) -> vec3<f32> {
    let a = TAU * BUMP_FREQUENCY * uv.x;
    let b = TAU * BUMP_FREQUENCY * uv.y;
    return normalize(vec3<f32>(-g * cos(a) * sin(b), -g * sin(a) * cos(b), 1.0));
}

fn fetch(t: vec3<f32>) -> vec4<f32> {
    var c = t;
    let m = u.modes.z;
    if ((m & 1u) != 0u) { c.x = abs(c.x); }
    if ((m & 2u) != 0u) { c.y = abs(c.y); }
    if ((m & 4u) != 0u) { c.z = abs(c.z); }
    return textureSampleLevel(vol, smp, c, 0.0);
}

fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let l = length(v);
    return select(fallback, v / l, l > 1e-30);
}

@fragment
fn fs_main(i: VOut) -> FOut {
    let n = safe_normalize(i.normal, vec3<f32>(0.0, 0.0, 1.0));
    let t = safe_normalize(i.tangent.xyz - n * dot(n, i.tangent.xyz), vec3<f32>(1.0, 0.0, 0.0));
    let hand = select(1.0, -1.0, i.tangent.w < 0.0);
    let b = cross(n, t) * hand;
    var nts = vec3<f32>(0.0, 0.0, 1.0);
    if (u.params.w > 0.0) {
        nts = bump_normal(i.uv, u.params.w);
    }
    let ns = normalize(t * nts.x + b * nts.y + n * nts.z);
    let p = i.world;
    let v = (u.vol_from_world * vec4<f32>(p, 1.0)).xyz;
    var tc = (v + vec3<f32>(1.0)) * 0.5;
    if (u.modes.y == 1u) {
        tc = v;
    }
    let albedo = u.albedo.rgb;
    let ambient = u.light.w;
    let diffuse = u.params.x;
    let to_light = safe_normalize(u.light.xyz - p, n);
    let to_eye = safe_normalize(u.eye.xyz - p, n);
    var c = vec3<f32>(0.0);
    let use_ = u.modes.x;
    if (use_ == USE_ATTENUATION) {
        let att = fetch(tc).r;
        c = albedo * (ambient + diffuse * att * max(dot(ns, to_light), 0.0));
    } else if (use_ == USE_LIGHT_VECTOR) {
        let s = fetch(tc);
        let l = 2.0 * s.rgb - vec3<f32>(1.0);
        let lw = (u.rotation * vec4<f32>(l, 0.0)).xyz;
        // The chapter's three dot products into tangent space.
        let lts = vec3<f32>(dot(t, lw), dot(b, lw), dot(n, lw));
        c = albedo * (ambient + diffuse * s.a * max(dot(nts, lts), 0.0));
    } else if (use_ == USE_SOLID) {
        let s = fetch(tc);
        var base = s.rgb;
        if (u.modes.w == 0u) {
            base = vec3<f32>(clamp((s.r - u.domain.x) / (u.domain.y - u.domain.x), 0.0, 1.0));
        }
        c = base * (ambient + diffuse * max(dot(ns, to_eye), 0.0));
    } else if (use_ == USE_FOG) {
        // The fog pass (fog.wgsl) reads the volume; the surface under it
        // is lit by a headlight.
        c = albedo * (ambient + diffuse * max(dot(ns, to_eye), 0.0));
    } else {
        let h = (to_light + to_eye) * 0.5;
        let r = (u.params.z - 1.0) / max(u.params.y - 1.0, 1e-12);
        let f = textureSampleLevel(vol, smp, vec3<f32>(max(dot(ns, h), 0.0), length(h), r), 0.0).r;
        c = albedo * (ambient + diffuse * max(dot(ns, to_light), 0.0)) + vec3<f32>(f);
    }
    var o: FOut;
    o.colour = vec4<f32>(c, 1.0);
    o.position = vec4<f32>(p, hand);
    o.normal = vec4<f32>(i.normal, i.uv.x);
    o.tangent = vec4<f32>(i.tangent.xyz, i.uv.y);
    return o;
}
