// Shared by slice_raster.wgsl and slice_compute.wgsl (composed before each,
// then a volume source: source_texture.wgsl, source_paged.wgsl or
// source_chunks.wgsl): the frame block, the volume and table bindings,
// sampling and classification. One classification for both paths, so they
// agree.

// Keep in sync with FrameUniforms in src/render/uniforms.rs (496 bytes).
struct Frame {
    clip_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    eye: vec4<f32>,        // w: 1 perspective, 0 orthographic
    forward: vec4<f32>,    // w: near clip depth
    box_half: vec4<f32>,
    tex_scale: vec4<f32>,
    tex_offset: vec4<f32>,
    slices: vec4<f32>,     // first depth, delta, count, preint delta
    tf: vec4<f32>,         // lo, hi, 1D size, preint size
    view: vec4<f32>,       // width, height, lod scale, termination
    modes: vec4<u32>,      // channel mode, classify, filter, flags
    bricks: vec4<u32>,     // bricks per axis, brick edge
    mode: vec4<u32>,       // render mode, light kind, mode flags, source channels
    mode_params: vec4<f32>, // iso, depth cue k, Levoy gradient, box diagonal
    light: vec4<f32>,      // fixed light direction (box frame), shininess
    material: vec4<f32>,   // ambient, diffuse, specular
    surface: vec4<f32>,    // fixed iso-surface colour
    clip_lo: vec4<f32>,    // drawn part of the box, low corner (world)
    clip_hi: vec4<f32>,    // and high corner
    mix_colour: mat4x4<f32>, // column i: linear RGB of channel i (mode 8)
    mix_lo: vec4<f32>,     // per channel: window low end
    mix_inv: vec4<f32>,    // per channel: 1 / window width
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var volume_tex: texture_3d<f32>;
@group(0) @binding(2) var volume_smp: sampler;
// Entries i and i + 1 as f16 pairs (src/render/tables.rs, pair_view).
@group(0) @binding(3) var tf_table: texture_1d<u32>;
@group(0) @binding(4) var preint_table: texture_2d<f32>;
// The same pairs in a storage buffer. On NVIDIA a buffer load goes through
// the load/store path, not the texture unit, which the volume's own
// trilinear fetch keeps busy (`volscope perf --ablate tf-buffer`).
@group(0) @binding(5) var<storage, read> tf_pairs: array<vec4<u32>>;
// Read the pairs from tf_pairs rather than tf_table: set per device
// (src/render/table_read.rs).
override TABLE_IN_BUFFER: bool = false;

// Pieces of the post-classified march replaced by something almost free,
// which only `volscope perf --ablate` sets (src/cli/perf_ablate.rs): bit 0
// the table lookup (no-tf), bit 1 the opacity correction 1 - e^(-x) (as x),
// bit 2 the "over" compositing (a scaled sum that never terminates), bit 3
// classification altogether (the sample's red). The image is then not the
// product; the time shows what the piece costs.
override ABLATE: u32 = 0u;

// Pipeline-overridable copies of the frame block's channel mode (modes.x),
// classification (modes.y), filter (modes.z), flags (modes.w) and
// projection (eye.w). Both paths build a pipeline per combination so the
// driver drops the branches a frame never takes: software rasterizers
// (lavapipe) run both sides of a uniform branch, per sample. 255 (all ones
// for FLAGS) = read the frame block (the generic pipeline).
override CHANNEL_MODE: u32 = 255u;
override CLASSIFY_MODE: u32 = 255u;
override FILTER_MODE: u32 = 255u;
override FLAGS: u32 = 4294967295u;
override PROJECTION: u32 = 255u;

fn channel_mode() -> u32 {
    if (CHANNEL_MODE != 255u) {
        return CHANNEL_MODE;
    }
    return frame.modes.x;
}

fn classify_mode() -> u32 {
    if (CLASSIFY_MODE != 255u) {
        return CLASSIFY_MODE;
    }
    return frame.modes.y;
}

const LUMA: vec3<f32> = vec3<f32>(0.2126, 0.7152, 0.0722);

fn filter_mode() -> u32 {
    if (FILTER_MODE != 255u) {
        return FILTER_MODE;
    }
    return frame.modes.z;
}

// Bit 0 premultiplied texels, bits 1-3 mirror-once per axis, bit 4 brick
// skipping (empty bricks in the composites, bricks that cannot change the
// ray in MIP and MinIP), bits 8-10 the volume's channel count.
fn flags() -> u32 {
    if (FLAGS != 4294967295u) {
        return FLAGS;
    }
    return frame.modes.w;
}

fn is_perspective() -> bool {
    if (PROJECTION != 255u) {
        return PROJECTION == 1u;
    }
    return frame.eye.w > 0.5;
}

// NaN-safe: shader compilers may fold `x != x`, so test the bits.
fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

// Texture coordinates of a world point, with mirror-once emulated as
// |t| (the sampler clamps afterwards).
fn tex_coord(p: vec3<f32>) -> vec3<f32> {
    let t = (p / (2.0 * frame.box_half.xyz) + vec3<f32>(0.5)) * frame.tex_scale.xyz
        + frame.tex_offset.xyz;
    return mirrored(t, flags());
}

// Texture coordinate tc with mirror-once addressing on the axes whose
// flag bits f (1-3) are set.
fn mirrored(tc_in: vec3<f32>, f: u32) -> vec3<f32> {
    var tc = tc_in;
    if ((f & 2u) != 0u) { tc.x = abs(tc.x); }
    if ((f & 4u) != 0u) { tc.y = abs(tc.y); }
    if ((f & 8u) != 0u) { tc.z = abs(tc.z); }
    return tc;
}

// Mip level from the pixel footprint at `depth` (quadrilinear only).
fn lod_at(depth: f32) -> f32 {
    if (filter_mode() != 2u) {
        return 0.0;
    }
    var px = frame.view.z;
    if (is_perspective()) {
        px = px * max(depth, 0.0);
    }
    return max(log2(max(px, 1e-8)), 0.0);
}

// The volume at world point p; `sample_coord` is the volume source's.
fn sample_volume(p: vec3<f32>, lod: f32) -> vec4<f32> {
    return sample_coord(tex_coord(p), lod);
}

// Opacity of optical depth x: 1 - exp(-x), with a series where the
// subtraction would cancel (WGSL has no expm1). The series' first omitted
// term, x^5/120, is below 2e-10 at the switch point x = 0.03. Both are
// taken and one selected: no branch per sample.
fn alpha_of_depth(x: f32) -> f32 {
    return select(1.0 - exp(-x), x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x / 24.0))), x < 0.03);
}

// Optical depth of opacity a: −ln(1 − a), with a series where 1 − a would
// round away a's digits in f32 (WGSL has no log1p). The first omitted
// term, a^6/6, is below 5e-9 of a at the switch point a = 0.03.
fn depth_of_alpha(a: f32) -> f32 {
    if (a < 0.03) {
        return a * (1.0 + a * (0.5 + a * (1.0 / 3.0 + a * (0.25 + a * 0.2))));
    }
    return -log(max(1.0 - a, 1e-30));
}

// The scalar the transfer function sees.
fn scalar_of(s: vec4<f32>) -> f32 {
    let m = channel_mode();
    if (m == 4u) {
        return dot(s.rgb, LUMA);
    }
    if (m == 8u) {
        return max_mix_weight(s);
    }
    if (m >= 6u) {
        // Vectors: opacity from A when there are four channels, else |v|.
        if (((flags() >> 8u) & 7u) == 4u) {
            return s.a;
        }
        return length(vector_of(s));
    }
    return s[min(m, 3u)];
}

// Channel i's value as its window's fraction in [0, 1]; NaN reads as 0.
fn mix_weight(s: vec4<f32>, i: u32) -> f32 {
    let w = (s[i] - frame.mix_lo[i]) * frame.mix_inv[i];
    if (is_nan(w)) {
        return 0.0;
    }
    return clamp(w, 0.0, 1.0);
}

// The volume's own channels: a padded fourth texture channel is not one.
fn mix_channels() -> u32 {
    return clamp(frame.mode.w, 1u, 4u);
}

fn max_mix_weight(s: vec4<f32>) -> f32 {
    var w = 0.0;
    for (var i = 0u; i < mix_channels(); i = i + 1u) {
        w = max(w, mix_weight(s, i));
    }
    return w;
}

// Every channel a medium of its own (src/render/mix.rs): extinction adds,
// emission is the extinction-weighted mean of the channel colours.
fn classify_mix(s: vec4<f32>, delta_ray: f32) -> vec4<f32> {
    var tau = 0.0;
    var e = vec3<f32>(0.0);
    for (var i = 0u; i < mix_channels(); i = i + 1u) {
        let t = tf_lookup(mix_weight(s, i)).a;
        tau = tau + t;
        e = e + t * frame.mix_colour[i].rgb;
    }
    let alpha = alpha_of_depth(tau * delta_ray);
    return vec4<f32>(select(vec3<f32>(0.0), e / tau, tau > 0.0) * alpha, alpha);
}

fn vector_of(s: vec4<f32>) -> vec3<f32> {
    if (channel_mode() == 6u) {
        return 2.0 * s.rgb - vec3<f32>(1.0);
    }
    return s.rgb;
}

// Normalized transfer-function coordinate; NaN maps to 0.
fn tf_u(value: f32) -> f32 {
    // A reciprocal, not a division per sample.
    let u = (value - frame.tf.x) * (1.0 / (frame.tf.y - frame.tf.x));
    if (is_nan(u)) {
        return 0.0;
    }
    return clamp(u, 0.0, 1.0);
}

// 1D table: RGB emission, A extinction per voxel; blended in f32 here
// rather than by the sampler.
fn tf_lookup(u: f32) -> vec4<f32> {
    let n = u32(frame.tf.z);
    let x = u * (frame.tf.z - 1.0);
    let i0 = min(u32(floor(x)), n - 1u);
    let f = x - f32(i0);
    var p: vec4<u32>;
    if (TABLE_IN_BUFFER) {
        p = tf_pairs[i0];
    } else {
        p = textureLoad(tf_table, i0, 0);
    }
    let a = vec4<f32>(unpack2x16float(p.x), unpack2x16float(p.y));
    let b = vec4<f32>(unpack2x16float(p.z), unpack2x16float(p.w));
    return mix(a, b, f);
}

fn preint_lookup(uf: f32, ub: f32) -> vec4<f32> {
    let n = u32(frame.tf.w);
    let x = uf * (frame.tf.w - 1.0);
    let y = ub * (frame.tf.w - 1.0);
    let x0 = min(u32(floor(x)), n - 1u);
    let y0 = min(u32(floor(y)), n - 1u);
    let x1 = min(x0 + 1u, n - 1u);
    let y1 = min(y0 + 1u, n - 1u);
    let fx = x - f32(x0);
    let fy = y - f32(y0);
    let a = mix(textureLoad(preint_table, vec2<u32>(x0, y0), 0),
                textureLoad(preint_table, vec2<u32>(x1, y0), 0), fx);
    let b = mix(textureLoad(preint_table, vec2<u32>(x0, y1), 0),
                textureLoad(preint_table, vec2<u32>(x1, y1), 0), fx);
    return mix(a, b, fy);
}

// Premultiplied colour and opacity of the slab at a sample, post-classified.
fn classify_post(s: vec4<f32>, delta_ray: f32) -> vec4<f32> {
    let m = channel_mode();
    if (m == 5u) {
        // Colour + opacity per voxel: alpha over Δ voxels is 1 - (1 - a)^Δ.
        let a = clamp(s.a, 0.0, 0.9999999);
        var rgb = s.rgb;
        if ((flags() & 1u) != 0u) {
            rgb = select(vec3<f32>(0.0), s.rgb / a, a > 0.0);
        }
        let alpha = alpha_of_depth(depth_of_alpha(a) * delta_ray);
        return vec4<f32>(rgb * alpha, alpha);
    }
    if (m == 8u) {
        return classify_mix(s, delta_ray);
    }
    var e: vec4<f32>;
    if ((ABLATE & 1u) != 0u) {
        let u = tf_u(scalar_of(s));
        e = vec4<f32>(vec3<f32>(u), 0.05 * u);
    } else {
        e = tf_lookup(tf_u(scalar_of(s)));
    }
    var alpha: f32;
    if ((ABLATE & 2u) != 0u) {
        alpha = min(e.a * delta_ray, 1.0);
    } else {
        alpha = alpha_of_depth(e.a * delta_ray);
    }
    if (m >= 6u) {
        let v = vector_of(s);
        let len = length(v);
        let dir = select(vec3<f32>(0.0), abs(v) / len, len > 0.0);
        return vec4<f32>(dir * alpha, alpha);
    }
    return vec4<f32>(e.rgb * alpha, alpha);
}

// Pre-integrated slab from the front sample to the back sample. The table
// is for slabs of frame.slices.w; a longer oblique slab rescales optical
// depth and keeps the table's mean colour. Equal ends use the 1D table.
fn classify_preint(sf: vec4<f32>, sb: vec4<f32>, delta_ray: f32) -> vec4<f32> {
    let uf = tf_u(scalar_of(sf));
    let ub = tf_u(scalar_of(sb));
    if (uf == ub) {
        let e = tf_lookup(uf);
        let alpha = alpha_of_depth(e.a * delta_ray);
        return vec4<f32>(e.rgb * alpha, alpha);
    }
    let t = preint_lookup(uf, ub);
    let r = delta_ray / frame.slices.w;
    if (r == 1.0) {
        return t;
    }
    let depth = depth_of_alpha(t.a);
    let alpha = alpha_of_depth(depth * r);
    let scale = select(0.0, alpha / t.a, t.a > 0.0);
    return vec4<f32>(t.rgb * scale, alpha);
}

// 1 / d without infinities for axis-parallel rays.
fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let tiny = vec3<f32>(1e-20);
    return 1.0 / select(d, tiny, abs(d) < tiny);
}

// Ray parameter interval inside the drawn part of the box (all of it
// unless clipped), or (1, 0) when it misses.
fn box_interval(o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let inv = safe_inverse(d);
    let t0 = (frame.clip_lo.xyz - o) * inv;
    let t1 = (frame.clip_hi.xyz - o) * inv;
    let lo = min(t0, t1);
    let hi = max(t0, t1);
    return vec2<f32>(max(max(lo.x, lo.y), lo.z), min(min(hi.x, hi.y), hi.z));
}

// Where the ray through p (along unit dir, cosv = dir · forward) is inside
// the box and past the near plane (where the reference starts its rays,
// orthographic or perspective), as ray parameters relative to p: x <= 0 <= y
// when p is inside.
fn ray_span_at(p: vec3<f32>, dir: vec3<f32>, cosv: f32) -> vec2<f32> {
    let s = box_interval(p, dir);
    let t_near = (frame.forward.w - dot(p - frame.eye.xyz, frame.forward.xyz)) / cosv;
    return vec2<f32>(max(s.x, t_near), s.y);
}

// The ray segment from p over `len` along unit `dir`, classified: sampled
// at its front (post) or at both ends (pre-integrated).
fn segment(p: vec3<f32>, dir: vec3<f32>, len: f32) -> vec4<f32> {
    let depth = dot(p - frame.eye.xyz, frame.forward.xyz);
    let sf = sample_volume(p, lod_at(depth));
    if (classify_mode() == 1u && channel_mode() <= 4u) {
        let pb = p + dir * len;
        let sb = sample_volume(pb, lod_at(dot(pb - frame.eye.xyz, frame.forward.xyz)));
        return classify_preint(sf, sb, len);
    }
    return classify_post(sf, len);
}

// The slab that starts at world point p on a slice plane, for a ray along
// unit `dir`. Slabs are clipped to the box: the last one ends where the ray
// leaves it (not up to a whole slab beyond, sampled from clamped texels),
// and the first plane inside the box also carries the piece of ray between
// the box entry and itself, which no plane starts. Without the clipping
// each ray's optical depth is off by up to a slab at either face, an error
// that only halves as the slice count doubles (and so caps what
// pre-integration can gain).
fn shade(p: vec3<f32>, dir: vec3<f32>) -> vec4<f32> {
    var cosv = 1.0;
    if (is_perspective()) {
        cosv = max(dot(dir, frame.forward.xyz), 1e-4);
    }
    let delta_ray = frame.slices.y / cosv;
    let span = ray_span_at(p, dir, cosv);
    var c = segment(p, dir, clamp(span.y, 0.0, delta_ray));
    let front = -span.x;
    if (front > 0.0 && front < delta_ray) {
        let f = segment(p + dir * span.x, dir, front);
        c = f + (1.0 - f.a) * c;
    }
    return c;
}
