// Compute path: each invocation marches one pixel's ray through the same
// view-aligned planes as the raster path (same sample points, same
// classification), front to back in f32, with early ray termination and
// empty-space skipping over min/max bricks. Composed after
// volume_common.wgsl, a volume source, a target declaration
// (target_rgba8.wgsl ...: out_image) and volume_modes.wgsl
// (src/render/wgsl.rs).

@group(1) @binding(1) var<storage, read> brick_busy: array<u32>;

// The brick holding p: x is the ray parameter where the ray leaves it,
// y is 1 when the brick is busy (something to draw) and 0 when empty.
fn brick_at(p: vec3<f32>, o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let dims = vec3<f32>(volume_dims());
    let t = (p / (2.0 * frame.box_half.xyz) + vec3<f32>(0.5)) * dims;
    let b = frame.bricks.w;
    let nb = frame.bricks.xyz;
    let bi = min(vec3<u32>(max(floor(t / f32(b)), vec3<f32>(0.0))), nb - vec3<u32>(1u));
    let idx = (bi.z * nb.y + bi.y) * nb.x + bi.x;
    let busy = select(0.0, 1.0, brick_busy[idx] != 0u);
    // Brick box in world space.
    let lo_t = vec3<f32>(bi * b) / dims;
    let hi_t = min(vec3<f32>((bi + vec3<u32>(1u)) * b) / dims, vec3<f32>(1.0));
    let lo = (lo_t - vec3<f32>(0.5)) * 2.0 * frame.box_half.xyz;
    let hi = (hi_t - vec3<f32>(0.5)) * 2.0 * frame.box_half.xyz;
    let inv = safe_inverse(d);
    let ta = (lo - o) * inv;
    let tb = (hi - o) * inv;
    let far = max(ta, tb);
    return vec2<f32>(min(min(far.x, far.y), far.z), busy);
}

// The plane a march goes on from when the ray at t, on plane k, is in an
// empty brick: the first past it (always after k). When the brick is busy,
// k itself, and *busy_until becomes where the ray leaves the brick: until
// there no brick is looked up.
fn skip_from(k: u32, t: f32, origin: vec3<f32>, dir: vec3<f32>, cosv: f32, d_origin: f32,
             busy_until: ptr<function, f32>) -> u32 {
    let b = brick_at(origin + dir * t, origin, dir);
    if (b.y == 0.0) {
        let k_next = ceil((d_origin + b.x * cosv - frame.slices.x) / frame.slices.y);
        return max(k + 1u, u32(max(k_next, 0.0)));
    }
    *busy_until = b.x;
    return k;
}

// A ray's planes as steps from its first plane inside the box (k_lo): plane
// k_lo + i is at ray parameter t0 + i·dt and texture coordinate tc0 + i·dtc.
// The first plane's point is computed as the general loop computes it, so
// that the rounding a step adds stays small.
struct Steps {
    t0: f32,
    dt: f32,
    tc0: vec3<f32>,
    dtc: vec3<f32>,
};

fn steps_of(origin: vec3<f32>, dir: vec3<f32>, cosv: f32, d_origin: f32, k_lo: u32) -> Steps {
    let dt = frame.slices.y / cosv;
    let t0 = (frame.slices.x + f32(k_lo) * frame.slices.y - d_origin) / cosv;
    let a = frame.tex_scale.xyz / (2.0 * frame.box_half.xyz);
    let tc0 = (origin + dir * t0) * a + (0.5 * frame.tex_scale.xyz + frame.tex_offset.xyz);
    return Steps(t0, dt, tc0, dir * dt * a);
}

// The post-classified, unlit composite march, with each plane's texture
// coordinate the first plane's plus k steps: tex_coord's scale and offset
// are folded into one affine map per ray, so a sample costs three fused
// multiply-adds instead of the ray parameter's division, the world point
// and the map (about a dozen instructions; bench/results/h100-run18 and
// docs/speed-work.md have what it saved). Same planes, same order as the
// general loop in cs_main, which the lit march takes;
// the coordinates differ from it by rounding only.
fn march_post_stepped(origin: vec3<f32>, dir: vec3<f32>, cosv: f32, d_origin: f32,
                      k_lo: u32, k_hi: i32, t_out: f32, acc_in: vec4<f32>,
                      skip: bool, thr: f32) -> vec4<f32> {
    let first = frame.slices.x;
    let delta = frame.slices.y;
    let st = steps_of(origin, dir, cosv, d_origin, k_lo);
    let delta_ray = st.dt;
    let f = flags();
    var acc = acc_in;
    var k = k_lo;
    var busy_until = -1.0;
    loop {
        if (i32(k) > k_hi) {
            break;
        }
        let kf = f32(k - k_lo);
        let t = st.t0 + kf * delta_ray;
        if (skip && t >= busy_until) {
            let k_next = skip_from(k, t, origin, dir, cosv, d_origin, &busy_until);
            if (k_next != k) {
                k = k_next;
                continue;
            }
        }
        let s = sample_coord(mirrored(st.tc0 + kf * st.dtc, f), lod_at(first + f32(k) * delta));
        var c: vec4<f32>;
        if ((ABLATE & 8u) != 0u) {
            c = vec4<f32>(s.r * 1e-3);
        } else {
            c = classify_post(s, clamp(t_out - t, 0.0, delta_ray));
        }
        if ((ABLATE & 4u) != 0u) {
            // Scaled so that the sum never reaches the termination
            // threshold: the loop runs its full length, as the product's.
            acc = acc + c * 1e-6;
        } else {
            acc = acc + (1.0 - acc.a) * c;
        }
        if (acc.a >= thr) {
            break;
        }
        k = k + 1u;
    }
    return acc;
}

// The pre-integrated composite, stepped as march_post_stepped is. The
// general loop in cs_main reads a slab's front and back samples and carries
// the back one over as the next slab's front, but choosing between the
// carried sample and a fresh one is a branch, and a software rasterizer
// (lavapipe) runs both sides of every branch: two fetches a slab. Here each
// plane is fetched once, when it is reached, and closes the slab open
// behind it; the slab from the last plane ends where the ray leaves the
// box, with one more fetch there. The same slabs in the same order as the
// general loop: a slab starts on every plane outside a skipped brick, and
// the march stops once the opacity reaches the termination threshold.
fn march_preint_stepped(origin: vec3<f32>, dir: vec3<f32>, cosv: f32, d_origin: f32,
                        k_lo: u32, k_hi: i32, t_out: f32, acc_in: vec4<f32>,
                        skip: bool, thr: f32) -> vec4<f32> {
    let first = frame.slices.x;
    let delta = frame.slices.y;
    let st = steps_of(origin, dir, cosv, d_origin, k_lo);
    let delta_ray = st.dt;
    let f = flags();
    var acc = acc_in;
    var k = k_lo;
    var busy_until = -1.0;
    // The sample on the plane where the open slab starts, and that plane.
    var s_open = vec4<f32>(0.0);
    var k_open = k_lo;
    var open = false;
    loop {
        if (i32(k) > k_hi) {
            break;
        }
        let kf = f32(k - k_lo);
        let t = st.t0 + kf * delta_ray;
        let s = sample_coord(mirrored(st.tc0 + kf * st.dtc, f), lod_at(first + f32(k) * delta));
        if (open) {
            acc = acc + (1.0 - acc.a) * classify_preint(s_open, s, delta_ray);
            if (acc.a >= thr) {
                open = false;
                break;
            }
        }
        if (skip && t >= busy_until) {
            let k_next = skip_from(k, t, origin, dir, cosv, d_origin, &busy_until);
            if (k_next != k) {
                k = k_next;
                open = false;
                continue;
            }
        }
        s_open = s;
        k_open = k;
        open = true;
        k = k + 1u;
    }
    if (open) {
        let kf = f32(k_open - k_lo);
        let len = clamp(t_out - (st.t0 + kf * delta_ray), 0.0, delta_ray);
        let depth = first + f32(k_open) * delta + len * cosv;
        let sb = sample_coord(mirrored(st.tc0 + (kf + len / delta_ray) * st.dtc, f), lod_at(depth));
        acc = acc + (1.0 - acc.a) * classify_preint(s_open, sb, len);
    }
    return acc;
}

// Pixels per workgroup, set per device (renderer::measured_workgroup);
// `volscope perf --workgroups` measures others.
override WG_X: u32 = 8u;
override WG_Y: u32 = 8u;

@compute @workgroup_size(WG_X, WG_Y, 1)
fn cs_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = u32(frame.view.x);
    let h = u32(frame.view.y);
    if (gid.x >= w || gid.y >= h) {
        return;
    }
    let ndc = vec2<f32>((f32(gid.x) + 0.5) / frame.view.x * 2.0 - 1.0,
                        1.0 - (f32(gid.y) + 0.5) / frame.view.y * 2.0);
    let pn4 = frame.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let pf4 = frame.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let pn = pn4.xyz / pn4.w;
    let pf = pf4.xyz / pf4.w;
    let fwd = frame.forward.xyz;
    var origin = pn;
    var dir = fwd;
    var cosv = 1.0;
    if (is_perspective()) {
        origin = frame.eye.xyz;
        dir = normalize(pf - pn);
        cosv = max(dot(dir, fwd), 1e-4);
    }
    let d_origin = dot(origin - frame.eye.xyz, fwd);
    var acc = vec4<f32>(0.0);
    let span = box_interval(origin, dir);
    let count = u32(frame.slices.z);
    if (span.y >= span.x && count > 0u) {
        let first = frame.slices.x;
        let delta = frame.slices.y;
        let kf_lo = ceil((d_origin + max(span.x, 0.0) * cosv - first) / delta);
        let kf_hi = floor((d_origin + span.y * cosv - first) / delta);
        let k_lo = u32(clamp(kf_lo, 0.0, f32(count)));
        let k_hi = i32(clamp(kf_hi, -1.0, f32(count) - 1.0));
        let skip = (flags() & 16u) != 0u;
        let thr = frame.view.w;
        // Pre-integration reads a front and a back sample per slab; the
        // back sample of slab k is the front sample of slab k + 1 on the
        // same ray, so it is carried over instead of fetched again (half
        // the texture reads). A skipped brick breaks the chain.
        let preint = classify_mode() == 1u && channel_mode() <= 4u;
        let delta_ray = delta / cosv;
        var carried = false;
        var busy_until = -1.0;
        let t_in = max(span.x, (frame.forward.w - d_origin) / cosv);
        let t_out = span.y;
        let mode = render_mode();
        if (mode == MODE_ISO) {
            acc = march_iso(origin, dir, cosv, d_origin, k_lo, k_hi, t_in, t_out);
            textureStore(out_image, vec2<i32>(i32(gid.x), i32(gid.y)), acc);
            return;
        }
        if (mode != MODE_COMPOSITE && mode != MODE_SHADED) {
            acc = march_projection(origin, dir, cosv, d_origin, k_lo, k_hi, t_in);
            textureStore(out_image, vec2<i32>(i32(gid.x), i32(gid.y)), acc);
            return;
        }
        let lit = mode == MODE_SHADED;
        var s_carry = vec4<f32>(0.0);
        var k = k_lo;
        // The piece of ray between the box entry and the first plane inside
        // it, which no plane starts, goes first.
        if (i32(k_lo) <= k_hi) {
            let front = (first + f32(k_lo) * delta - d_origin) / cosv - t_in;
            if (front > 0.0 && front < delta_ray) {
                acc = segment(origin + dir * t_in, dir, front);
                if (lit) {
                    acc = light_slab(acc, origin + dir * t_in, dir);
                }
            }
        }
        if (!preint && !lit) {
            acc = march_post_stepped(origin, dir, cosv, d_origin, k, k_hi, t_out, acc, skip, thr);
            textureStore(out_image, vec2<i32>(i32(gid.x), i32(gid.y)), acc);
            return;
        }
        if (!lit) {
            acc = march_preint_stepped(origin, dir, cosv, d_origin, k, k_hi, t_out, acc, skip, thr);
            textureStore(out_image, vec2<i32>(i32(gid.x), i32(gid.y)), acc);
            return;
        }
        loop {
            if (i32(k) > k_hi) {
                break;
            }
            let depth = first + f32(k) * delta;
            let t = (depth - d_origin) / cosv;
            let p = origin + dir * t;
            // Bricks are tested once each, where the ray enters them, not
            // at every sample: inside a busy brick nothing is looked up.
            if (skip && t >= busy_until) {
                let k_next = skip_from(k, t, origin, dir, cosv, d_origin, &busy_until);
                if (k_next != k) {
                    k = k_next;
                    carried = false;
                    continue;
                }
            }
            // The slab from this plane, clipped where the ray leaves the
            // box, as shade() does for the raster path, but with the ray's
            // box interval computed once per ray rather than per sample.
            let len = clamp(t_out - t, 0.0, delta_ray);
            let pd = dot(p - frame.eye.xyz, fwd);
            var sf: vec4<f32>;
            if (carried) {
                sf = s_carry;
            } else {
                sf = sample_volume(p, lod_at(pd));
            }
            var c: vec4<f32>;
            if (preint) {
                let pb = p + dir * len;
                let sb = sample_volume(pb, lod_at(pd + len * cosv));
                c = classify_preint(sf, sb, len);
                s_carry = sb;
                carried = len == delta_ray;
            } else {
                c = classify_post(sf, len);
            }
            if (lit) {
                c = light_slab(c, p, dir);
            }
            acc = acc + (1.0 - acc.a) * c;
            if (acc.a >= thr) {
                break;
            }
            k = k + 1u;
        }
    }
    textureStore(out_image, vec2<i32>(i32(gid.x), i32(gid.y)), acc);
}
