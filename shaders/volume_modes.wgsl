// The compute path's non-composite modes (prepended after
// volume_common.wgsl): projections of the value along the ray, the first
// iso-value crossing, and Blinn-Phong lighting from on-the-fly central
// differences (also used by the shaded composite). Sample points are the
// same view-aligned planes the composite uses, so a mode's sampling error
// shrinks with the slice spacing exactly as the composite's does. MIP and
// MinIP step over bricks that cannot change the ray's running maximum or
// minimum (brick_bounds, group 1 binding 2).

// Keep in sync with RenderMode::code in src/render/mode.rs.
const MODE_COMPOSITE: u32 = 0u;
const MODE_MIP: u32 = 1u;
const MODE_MINIP: u32 = 2u;
const MODE_AVERAGE: u32 = 3u;
const MODE_ISO: u32 = 4u;
const MODE_SHADED: u32 = 5u;

// Bisection steps refining an iso crossing: a slab of at most a few voxels
// halved 14 times is below 1e-3 voxel (0.5-voxel slabs: 3e-5).
const ISO_BISECTIONS: u32 = 14u;

// Pipeline-overridable copy of mode.x (255: read the frame block).
override RENDER_MODE: u32 = 255u;

fn render_mode() -> u32 {
    if (RENDER_MODE != 255u) {
        return RENDER_MODE;
    }
    return frame.mode.x;
}

// Pipeline-overridable copy of whether MIP is depth-cued (mode_params.y >
// 0; 255: read the frame block). Baked in so that plain MIP does not also
// evaluate the cue's exp() per sample where both sides of a uniform branch
// run (lavapipe).
override DEPTH_CUED: u32 = 255u;

fn depth_cued() -> bool {
    if (DEPTH_CUED != 255u) {
        return DEPTH_CUED == 1u;
    }
    return frame.mode_params.y > 0.0;
}

fn scalar_at(p: vec3<f32>, lod: f32) -> f32 {
    return scalar_of(sample_volume(p, lod));
}

// One texel in world units per axis (tiling shrinks texels on screen).
fn texel_world() -> vec3<f32> {
    let dims = vec3<f32>(volume_dims());
    return 2.0 * frame.box_half.xyz / (dims * frame.tex_scale.xyz);
}

// Gradient of the scalar in world units, by central differences one texel
// either side on each axis (six extra fetches, no gradient volume).
fn gradient_at(p: vec3<f32>) -> vec3<f32> {
    let tw = texel_world();
    let ex = vec3<f32>(tw.x, 0.0, 0.0);
    let ey = vec3<f32>(0.0, tw.y, 0.0);
    let ez = vec3<f32>(0.0, 0.0, tw.z);
    let gx = scalar_at(p + ex, 0.0) - scalar_at(p - ex, 0.0);
    let gy = scalar_at(p + ey, 0.0) - scalar_at(p - ey, 0.0);
    let gz = scalar_at(p + ez, 0.0) - scalar_at(p - ez, 0.0);
    let g = vec3<f32>(gx, gy, gz) / (2.0 * tw);
    return select(g, vec3<f32>(0.0), vec3<bool>(is_nan(g.x), is_nan(g.y), is_nan(g.z)));
}

// Blinn-Phong factors for the (unnormalized) gradient g seen along the
// unit ray `dir`: x = ambient + diffuse·(n·l) (multiplies the colour),
// y = specular·(n·h)^shininess (white, added). The normal faces the viewer
// (two-sided), so a surface lit from the eye is lit from either side. A
// zero gradient has no normal and is lit as if it faced the light.
fn lighting(g: vec3<f32>, dir: vec3<f32>) -> vec2<f32> {
    let v = -dir;
    var l = v;
    if (frame.mode.y == 1u) {
        l = frame.light.xyz;
    }
    let len = length(g);
    var n = l;
    if (len > 1e-20) {
        n = g / len;
        if (dot(n, v) < 0.0) {
            n = -n;
        }
    }
    let diff = max(dot(n, l), 0.0);
    let h = normalize(l + v);
    var spec = 0.0;
    if (diff > 0.0) {
        spec = pow(max(dot(n, h), 0.0), frame.light.w);
    }
    return vec2<f32>(frame.material.x + frame.material.y * diff, frame.material.z * spec);
}

// Light a premultiplied slab colour (shaded composite), with Levoy's
// gradient-magnitude opacity when asked: opacity scaled by min(1, |∇u|/g)
// as optical depth, so thin slabs and thick ones agree.
fn light_slab(c: vec4<f32>, p: vec3<f32>, dir: vec3<f32>) -> vec4<f32> {
    if (c.a <= 0.0) {
        return c;
    }
    let g = gradient_at(p);
    // Premultiplied: the highlight is weighted by the slab's opacity.
    let f = lighting(g, dir);
    var out = vec4<f32>(c.rgb * f.x + vec3<f32>(f.y * c.a), c.a);
    if ((frame.mode.z & 2u) != 0u) {
        // |∇u| per reference voxel (world units are reference voxels).
        let gu = length(g) / abs(frame.tf.y - frame.tf.x);
        let w = clamp(gu / frame.mode_params.z, 0.0, 1.0);
        let a = alpha_of_depth(depth_of_alpha(min(c.a, 0.9999999)) * w);
        out = vec4<f32>(out.rgb * (a / c.a), a);
    }
    return out;
}

// The TF colour of a projected value (u on the table's axis), opaque: the
// projection modes show the value through the colour map, as slice views
// do, so window/level works the same way.
fn projected(u: f32) -> vec4<f32> {
    return vec4<f32>(tf_lookup(u).rgb, 1.0);
}

// Per brick (one texel each), the least (x) and greatest (y) value a
// sample inside it can take, for MIP and MinIP (src/render/brick_bounds.rs).
// A texture rather than a buffer: lavapipe loads a buffer at varying
// indices one lane at a time, a texel fetch for all lanes at once. Bound
// for every compute pipeline; read only when flags() bit 4 is set.
@group(1) @binding(2) var brick_bounds: texture_3d<f32>;

// A ray's walk through the brick grid for MIP and MinIP, in brick units
// (brick i spans [i, i + 1) on each axis) as a function of the plane
// index k: the point on plane k is q0 + k·dq. What brick_at
// (slice_compute.wgsl) divides by per brick is done here once per ray: on
// a SIMD CPU (lavapipe) a brick test
// costs its whole code at every loop iteration it is in, whichever lanes
// need it, so it must cost little next to the samples it can save.
struct BrickWalk {
    q0: vec3<f32>,     // the ray's point on plane 0
    dq: vec3<f32>,     // its step from one plane to the next
    inv_dq: vec3<f32>, // 1 / dq, finite
    ahead: vec3<f32>,  // 1 where the ray leaves a brick by its upper face
    word: u32,         // which bound to read: 0 the least, 1 the greatest
};

// The walk of the ray o + t·d whose plane k lies at t = t0 + k·dt.
fn brick_walk(o: vec3<f32>, d: vec3<f32>, t0: f32, dt: f32, word: u32) -> BrickWalk {
    let h = frame.box_half.xyz;
    let per_world = vec3<f32>(volume_dims()) / (f32(frame.bricks.w) * 2.0 * h);
    let dq = d * per_world * dt;
    let inv = safe_inverse(dq);
    let ahead = select(vec3<f32>(0.0), vec3<f32>(1.0), inv > vec3<f32>(0.0));
    return BrickWalk((o + d * t0 + h) * per_world, dq, inv, ahead, word);
}

// The brick the ray is in on plane k: x is the first plane past it (the
// exit rounded up; at least k), y the brick's bound (the least or the
// greatest value a sample in it can take, as w.word says). A point a
// rounding error outside the grid is clamped into it, and a plane a
// rounding error past the exit still reads only the brick's apron, which
// the bound covers.
fn brick_bound_at(w: BrickWalk, k: u32) -> vec2<f32> {
    let q = w.q0 + w.dq * f32(k);
    let last = vec3<f32>(frame.bricks.xyz) - vec3<f32>(1.0);
    let bf = clamp(floor(q), vec3<f32>(0.0), last);
    let exit = (bf + w.ahead - w.q0) * w.inv_dq;
    let k_next = max(ceil(min(min(exit.x, exit.y), exit.z)), f32(k));
    let b = textureLoad(brick_bounds, vec3<u32>(bf), 0);
    return vec2<f32>(k_next, select(b.x, b.y, w.word == 1u));
}

// Tests set this to see that projections skip: the pixel's alpha is then
// the number of samples its ray stepped over instead of 1.
override COUNT_SKIPS: bool = false;

// Headroom on the depth-cued bound below for the rounding of exp(), which
// is not exactly monotonic: ten ulps or more, still far below an 8-bit step.
const CUE_SLACK: f32 = 1.00001;

// Whether no sample of a brick whose bound is `bound` (brick_bound_at),
// the first of them at ray parameter t, can change the running `best` of
// MIP or MinIP. Plain MIP and MinIP compare the raw value, which is what
// they take the maximum or minimum of (the colour map comes after).
// Depth-cued MIP maximises u·exp(−k·d): u over the brick is at most the TF
// coordinate of the bound on the side the domain rises to (tf_u is
// monotonic), and the cue only falls further along the ray.
fn brick_cannot_change(mode: u32, best: f32, bound: f32, t: f32, t_in: f32) -> bool {
    if (mode == MODE_MINIP) {
        return best <= bound;
    }
    if (depth_cued()) {
        let cue = frame.mode_params.y;
        return best >= tf_u(bound) * exp(-cue * (t - t_in) / frame.mode_params.w) * CUE_SLACK;
    }
    return best >= bound;
}

// Planes sampled after each brick test, in a loop of fixed count that the
// compiler unrolls. On a CPU's SIMD lanes (lavapipe) both sides of a
// branch run, so a brick test costs about a sample at every loop iteration
// it sits in, whether a lane needs it or not: a test before every plane
// took about twice the time of none where nothing could be skipped, one
// every eight planes 5-14 % more, and eight did best on turbulence
// (bench/results/README.md, modes-lavapipe-skip). After a skip the march
// takes eight planes before it tests again; a brick is about 16 planes
// deep at half a voxel's spacing, and a plane taken that could have been
// skipped is never wrong.
const PLANES_PER_TEST: u32 = 8u;

// Maximum, minimum or mean of the value over the ray's samples on planes
// k_lo..k_hi; NaN samples are skipped. Depth-cued MIP takes the maximum of
// u·exp(−k·d), d = distance from t_in over the box diagonal. With brick
// skipping on, MIP and MinIP test the brick the ray is in every
// PLANES_PER_TEST planes and step to its exit when it cannot change the
// running value; the test waits for a first sample, since before it the
// pixel's coverage is still open. Every plane where a sample could change
// the result is sampled either way, so the image is the same.
fn march_projection(origin: vec3<f32>, dir: vec3<f32>, cosv: f32, d_origin: f32,
                    k_lo: u32, k_hi: i32, t_in: f32) -> vec4<f32> {
    let mode = render_mode();
    let first = frame.slices.x;
    let delta = frame.slices.y;
    let fwd = frame.forward.xyz;
    let cue = frame.mode_params.y;
    let cued = depth_cued();
    let skip = (flags() & 16u) != 0u && mode != MODE_AVERAGE;
    var best = 3.4e38;
    if (mode == MODE_MIP) {
        best = -3.4e38;
    }
    var sum = 0.0;
    var n = 0u;
    var skipped = 0u;
    // MIP bounds a brick by its greatest value, MinIP by its least, and
    // depth-cued MIP by the one whose TF coordinate is the larger.
    var word = 1u;
    if (mode == MODE_MINIP || (cued && frame.tf.y < frame.tf.x)) {
        word = 0u;
    }
    // Plane k lies at t = t0 + k·dt (to rounding: the samples below divide
    // as they always did; the walk only needs where the bricks are).
    let dt = delta / cosv;
    let t0 = (first - d_origin) / cosv;
    let walk = brick_walk(origin, dir, t0, dt, word);
    var k = k_lo;
    loop {
        if (i32(k) > k_hi) {
            break;
        }
        if (skip && n > 0u) {
            let b = brick_bound_at(walk, k);
            if (brick_cannot_change(mode, best, b.y, t0 + f32(k) * dt, t_in)) {
                let k_next = u32(b.x);
                if (COUNT_SKIPS) {
                    skipped = skipped + min(k_next, u32(k_hi + 1)) - k;
                }
                k = k_next;
            }
        }
        for (var u = 0u; u < PLANES_PER_TEST; u = u + 1u) {
            if (i32(k) > k_hi) {
                break;
            }
            let t = (first + f32(k) * delta - d_origin) / cosv;
            let p = origin + dir * t;
            let s = scalar_at(p, lod_at(dot(p - frame.eye.xyz, fwd)));
            k = k + 1u;
            if (is_nan(s)) {
                continue;
            }
            n = n + 1u;
            if (mode == MODE_MIP) {
                if (cued) {
                    best = max(best, tf_u(s) * exp(-cue * (t - t_in) / frame.mode_params.w));
                } else {
                    best = max(best, s);
                }
            } else if (mode == MODE_MINIP) {
                best = min(best, s);
            } else {
                sum = sum + s;
            }
        }
    }
    var out: vec4<f32>;
    if (n == 0u) {
        out = vec4<f32>(0.0);
    } else if (mode == MODE_AVERAGE) {
        out = projected(tf_u(sum / f32(n)));
    } else if (mode == MODE_MIP && cued) {
        out = projected(clamp(best, 0.0, 1.0));
    } else {
        out = projected(tf_u(best));
    }
    if (COUNT_SKIPS) {
        out.a = f32(skipped);
    }
    return out;
}

// The iso-surface's colour: fixed, or the TF's at the iso-value.
fn iso_base() -> vec3<f32> {
    if ((frame.mode.z & 1u) != 0u) {
        return frame.surface.rgb;
    }
    return tf_lookup(tf_u(frame.mode_params.x)).rgb;
}

// Refine a crossing in [a, b] (the value at a on side `above`) by
// bisection and shade it.
fn iso_hit(origin: vec3<f32>, dir: vec3<f32>, a0: f32, b0: f32, above: bool) -> vec4<f32> {
    let iso = frame.mode_params.x;
    var a = a0;
    var b = b0;
    for (var i = 0u; i < ISO_BISECTIONS; i = i + 1u) {
        let m = 0.5 * (a + b);
        let s = scalar_at(origin + dir * m, 0.0);
        if ((s >= iso) == above) {
            a = m;
        } else {
            b = m;
        }
    }
    let p = origin + dir * (0.5 * (a + b));
    if ((frame.mode.z & 4u) != 0u) {
        return vec4<f32>(dot(p - frame.eye.xyz, frame.forward.xyz), 0.0, 0.0, 1.0);
    }
    let f = lighting(gradient_at(p), dir);
    return vec4<f32>(iso_base() * f.x + vec3<f32>(f.y), 1.0);
}

// The first crossing of the iso-value (either direction) along the ray:
// from the box entry t_in through the planes to the exit t_out. A NaN
// sample breaks the chain (no crossing is claimed across it). The loop
// only finds the bracketing samples; refining and shading run after it,
// once, so the lanes of a SIMD group that hit at different samples do not
// each run the bisection while the others wait.
fn march_iso(origin: vec3<f32>, dir: vec3<f32>, cosv: f32, d_origin: f32,
             k_lo: u32, k_hi: i32, t_in: f32, t_out: f32) -> vec4<f32> {
    let iso = frame.mode_params.x;
    let first = frame.slices.x;
    let delta = frame.slices.y;
    let fwd = frame.forward.xyz;
    var t_prev = t_in;
    var s_prev = scalar_at(origin + dir * t_in, 0.0);
    var hit = false;
    var t_hit = 0.0;
    for (var k = k_lo; i32(k) <= k_hi + 1; k = k + 1u) {
        var t = (first + f32(k) * delta - d_origin) / cosv;
        if (i32(k) > k_hi) {
            t = t_out;
        }
        if (t <= t_prev) {
            continue;
        }
        let p = origin + dir * t;
        let s = scalar_at(p, lod_at(dot(p - frame.eye.xyz, fwd)));
        if (!is_nan(s) && !is_nan(s_prev) && ((s_prev >= iso) != (s >= iso))) {
            hit = true;
            t_hit = t;
            break;
        }
        t_prev = t;
        s_prev = s;
    }
    if (!hit) {
        return vec4<f32>(0.0);
    }
    return iso_hit(origin, dir, t_prev, t_hit, s_prev >= iso);
}
