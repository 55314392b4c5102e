// Use 5, volumetric fog through the scene: after scene.wgsl has drawn the
// lit surface and its G-buffer, each pixel's ray is taken into the
// volume's box frame (voxel units), cut to the box, the near plane and the
// surface the pixel sees, and sampled where it crosses the view-aligned
// planes k * spacing; each sample is a slab of opacity 1 - exp(-tau * len)
// (len = spacing / cos, less for the two end slabs),
// composited front to back and then over the surface colour. The f64 twin
// is src/scene/fog.rs (`slabs`); keep the two in step.

struct Fog {
    world_from_clip: mat4x4<f32>,
    box_from_world: mat4x4<f32>,
    eye: vec4<f32>,      // world eye, w = 1 for an orthographic camera
    forward: vec4<f32>,  // world view axis, w = near depth
    plane: vec4<f32>,    // plane normal in the box frame, w = spacing (voxels)
    eye_box: vec4<f32>,  // the eye in the box frame
    half: vec4<f32>,     // box half extent (voxels)
    domain: vec4<f32>,   // transfer-function domain lo, hi
    size: vec4<u32>,     // width, height, table entries, most slabs a ray takes
};

@group(0) @binding(0) var<uniform> u: Fog;
@group(0) @binding(1) var vol: texture_3d<f32>;
@group(0) @binding(2) var smp: sampler;
@group(0) @binding(3) var<storage, read> colour: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> position: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> table: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> out: array<vec4<f32>>;

// The 1D table as src/tf/table.rs reads it: clamp, two entries, a blend.
fn classify(x: f32) -> vec4<f32> {
    let n = u.size.z;
    var v = x;
    if (v != v) { v = 0.0; }
    let f = clamp(v, 0.0, 1.0) * f32(n - 1u);
    let i = min(u32(floor(f)), n - 1u);
    let j = min(i + 1u, n - 1u);
    return mix(table[i], table[j], f - f32(i));
}

fn unproject(ndc: vec2<f32>, z: f32) -> vec3<f32> {
    let p = u.world_from_clip * vec4<f32>(ndc, z, 1.0);
    return p.xyz / p.w;
}

// 1 / d with tiny components kept finite (their sign is lost, as in the
// f64 twin; such a ray is parallel to the slab and either inside or not).
fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let tiny = vec3<f32>(1e-20);
    return vec3<f32>(1.0) / select(d, tiny, abs(d) < tiny);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= u.size.x || g.y >= u.size.y) {
        return;
    }
    let i = g.y * u.size.x + g.x;
    let ndc = vec2<f32>(
        (f32(g.x) + 0.5) / f32(u.size.x) * 2.0 - 1.0,
        1.0 - (f32(g.y) + 0.5) / f32(u.size.y) * 2.0,
    );
    let pn = unproject(ndc, 0.0);
    let pf = unproject(ndc, 1.0);
    var o = u.eye.xyz;
    var d = normalize(pf - pn);
    var start = u.forward.w / max(dot(d, u.forward.xyz), 1e-4);
    if (u.eye.w > 0.5) {
        o = pn;
        d = u.forward.xyz;
        start = 0.0;
    }
    let hit = position[i];
    var end = 3.0e38;
    if (hit.w != 0.0) {
        end = dot(hit.xyz - o, d);
    }
    let ob = (u.box_from_world * vec4<f32>(o, 1.0)).xyz;
    let db0 = (u.box_from_world * vec4<f32>(d, 0.0)).xyz;
    let s = length(db0);
    var acc = vec4<f32>(0.0);
    if (s > 0.0) {
        let db = db0 / s;
        let h = u.half.xyz;
        let inv = safe_inverse(db);
        let a = (-h - ob) * inv;
        let b = (h - ob) * inv;
        let lo = min(a, b);
        let hi = max(a, b);
        let t0 = max(max(max(lo.x, lo.y), lo.z), start * s);
        let t1 = min(min(min(hi.x, hi.y), hi.z), end * s);
        let c = dot(db, u.plane.xyz);
        let sp = u.plane.w;
        if (t1 > t0 && c >= 1e-6 && sp > 0.0) {
            let zo = dot(ob - u.eye_box.xyz, u.plane.xyz);
            let z0 = zo + t0 * c;
            let z1 = zo + t1 * c;
            // Plane k stands for the slab [k - 1/2, k + 1/2] * spacing; the
            // end slabs count only their part of [z0, z1].
            let k0 = ceil(z0 / sp - 0.5);
            let k1 = min(floor(z1 / sp + 0.5), k0 + f32(u.size.w) - 1.0);
            var k = k0;
            loop {
                if (k > k1) {
                    break;
                }
                let len = max(min((k + 0.5) * sp, z1) - max((k - 0.5) * sp, z0), 0.0) / c;
                let t = (k * sp - zo) / c;
                let q = ob + t * db;
                let tc = (q / h + vec3<f32>(1.0)) * 0.5;
                let v = textureSampleLevel(vol, smp, tc, 0.0).r;
                let e = classify((v - u.domain.x) / (u.domain.y - u.domain.x));
                let alpha = 1.0 - exp(-e.a * len);
                let w = (1.0 - acc.a) * alpha;
                acc = vec4<f32>(acc.rgb + w * e.rgb, acc.a + w);
                k = k + 1.0;
            }
        }
    }
    out[i] = acc + (1.0 - acc.a) * colour[i];
}
