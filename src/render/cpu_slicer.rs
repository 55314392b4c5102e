//! The same view-aligned slicing in f64 on the CPU: the accuracy contract the
//! GPU paths are tested against.
//!
//! It reads the exact texels the GPU got ([`PreparedVolume::texels_f32`]),
//! the exact tables ([`TfTextures`]' CPU copies), uses the same camera,
//! planes ([`SlicePlan`]), per-pixel rays, Vulkan's texel addressing and the
//! same classification, and composites front to back in f64. What is left
//! to differ is the GPU's f32 arithmetic, its filtering hardware and the
//! target's quantization, which the tests bound.

use super::camera::{Camera, View};
use super::slicer::SlicePlan;
use super::uniforms::tex_transform;
use super::upload::PreparedVolume;
use super::{Address, ChannelMode, Classify, Filter, RenderError, RenderSettings};
use crate::tf::{lookup_1d, slab_alpha, PreintTable};
use crate::volume::Dims;
use glam::DVec3;
use rayon::prelude::*;

/// A volume as the shader sees it, level 0.
#[derive(Debug, Clone)]
pub struct CpuVolume {
    /// Texture size.
    pub dims: Dims,
    /// Channels per texel (1, 2 or 4).
    pub channels: usize,
    /// The volume's own channels (a padded fourth texel channel is not one).
    pub source_channels: usize,
    /// Shader-visible values.
    pub texels: Vec<f32>,
    /// RGB holds colour × A.
    pub premultiplied: bool,
    /// Box half extent (world).
    pub half_extent: [f64; 3],
    /// World directions of the box axes ([`crate::view::box_axes`]).
    pub box_axes: [[f64; 3]; 3],
}

impl CpuVolume {
    /// From prepared (non-BC) data.
    pub fn new(p: &PreparedVolume, half_extent: [f64; 3]) -> Option<Self> {
        Some(Self {
            dims: p.dims,
            channels: p.channels as usize,
            source_channels: p.source_channels as usize,
            texels: p.texels_f32(0)?,
            premultiplied: p.premultiplied,
            half_extent,
            box_axes: crate::view::IDENTITY_AXES,
        })
    }

    fn texel(&self, i: [i64; 3]) -> [f64; 4] {
        let d = self.dims;
        let v = d.voxel_index(i[0] as u32, i[1] as u32, i[2] as u32) * self.channels;
        let mut out = [0.0, 0.0, 0.0, 1.0];
        for (c, o) in out.iter_mut().enumerate().take(self.channels) {
            *o = self.texels[v + c] as f64;
        }
        out
    }
}

/// The tables the reference classifies with.
#[derive(Debug, Clone, Copy)]
pub struct CpuTables<'a> {
    /// Transfer-function domain.
    pub domain: [f32; 2],
    /// 1D table.
    pub table: &'a [[f32; 4]],
    /// Pre-integration table (needed for `Classify::Preint`).
    pub preint: Option<&'a PreintTable>,
}

fn wrap(i: i64, n: i64, a: Address) -> i64 {
    match a {
        Address::Clamp | Address::MirrorOnce => i.clamp(0, n - 1),
        Address::Repeat => i.rem_euclid(n),
        Address::Mirror => {
            let t = i.rem_euclid(2 * n);
            if t < n {
                t
            } else {
                2 * n - 1 - t
            }
        }
    }
}

struct Ctx<'a> {
    vol: &'a CpuVolume,
    tables: CpuTables<'a>,
    s: &'a RenderSettings,
    view: &'a View,
    plan: &'a SlicePlan,
    tex_scale: f64,
    tex_offset: f64,
}

impl Ctx<'_> {
    fn tex_coord(&self, p: DVec3) -> [f64; 3] {
        let h = self.vol.half_extent;
        let mut t = [0.0; 3];
        for a in 0..3 {
            t[a] = (p[a] / (2.0 * h[a]) + 0.5) * self.tex_scale + self.tex_offset;
            if self.s.address[a] == Address::MirrorOnce {
                t[a] = t[a].abs();
            }
        }
        t
    }

    fn sample(&self, p: DVec3) -> [f64; 4] {
        let t = self.tex_coord(p);
        let n = self.vol.dims.to_array().map(|x| x as i64);
        let addr = self.s.address;
        if self.s.filter == Filter::Nearest {
            let i = [0, 1, 2].map(|a| wrap((t[a] * n[a] as f64).floor() as i64, n[a], addr[a]));
            return self.vol.texel(i);
        }
        let mut i0 = [0i64; 3];
        let mut f = [0.0; 3];
        for a in 0..3 {
            let x = t[a] * n[a] as f64 - 0.5;
            i0[a] = x.floor() as i64;
            f[a] = x - i0[a] as f64;
        }
        let mut out = [0.0; 4];
        for corner in 0..8 {
            let mut w = 1.0;
            let mut i = [0i64; 3];
            for a in 0..3 {
                let hi = (corner >> a) & 1 == 1;
                w *= if hi { f[a] } else { 1.0 - f[a] };
                i[a] = wrap(i0[a] + hi as i64, n[a], addr[a]);
            }
            if w != 0.0 {
                let v = self.vol.texel(i);
                for c in 0..4 {
                    out[c] += w * v[c];
                }
            }
        }
        out
    }

    fn scalar_of(&self, s: [f64; 4]) -> f64 {
        match self.s.channel {
            ChannelMode::R => s[0],
            ChannelMode::G => s[1],
            ChannelMode::B => s[2],
            ChannelMode::A | ChannelMode::Rgba => s[3],
            ChannelMode::Luminance => 0.2126 * s[0] + 0.7152 * s[1] + 0.0722 * s[2],
            ChannelMode::Bx2 | ChannelMode::Vector if self.vol.channels == 4 => s[3],
            ChannelMode::Bx2 | ChannelMode::Vector => {
                let v = self.vector_of(s);
                v.length()
            }
            ChannelMode::Mix => (0..self.mix_channels())
                .map(|c| self.s.mix.weight(c, s[c]))
                .fold(0.0, f64::max),
        }
    }

    fn mix_channels(&self) -> usize {
        self.vol.source_channels.clamp(1, 4)
    }

    /// [`super::mix`]: extinction adds, emission is the extinction-weighted
    /// mean of the channel colours.
    fn post_mix(&self, s: [f64; 4], delta_ray: f64) -> [f64; 4] {
        let (mut tau, mut e) = (0.0, [0.0; 3]);
        for (c, &v) in s.iter().enumerate().take(self.mix_channels()) {
            let t = lookup_1d(self.tables.table, self.s.mix.weight(c, v))[3];
            tau += t;
            for (k, e) in e.iter_mut().enumerate() {
                *e += t * self.s.mix.colours[c][k] as f64;
            }
        }
        let alpha = slab_alpha(tau * delta_ray);
        let k = if tau > 0.0 { alpha / tau } else { 0.0 };
        [e[0] * k, e[1] * k, e[2] * k, alpha]
    }

    fn vector_of(&self, s: [f64; 4]) -> DVec3 {
        let v = DVec3::new(s[0], s[1], s[2]);
        if self.s.channel == ChannelMode::Bx2 {
            v * 2.0 - DVec3::ONE
        } else {
            v
        }
    }

    fn tf_u(&self, value: f64) -> f64 {
        let [lo, hi] = self.tables.domain;
        let u = (value - lo as f64) / (hi as f64 - lo as f64);
        if u.is_nan() {
            0.0
        } else {
            u.clamp(0.0, 1.0)
        }
    }

    fn post(&self, s: [f64; 4], delta_ray: f64) -> [f64; 4] {
        if self.s.channel == ChannelMode::Rgba {
            let a = s[3].clamp(0.0, 0.999_999_9);
            let rgb = if self.vol.premultiplied {
                if a > 0.0 {
                    [s[0] / a, s[1] / a, s[2] / a]
                } else {
                    [0.0; 3]
                }
            } else {
                [s[0], s[1], s[2]]
            };
            let alpha = slab_alpha(-(-a).ln_1p() * delta_ray);
            return [rgb[0] * alpha, rgb[1] * alpha, rgb[2] * alpha, alpha];
        }
        if self.s.channel == ChannelMode::Mix {
            return self.post_mix(s, delta_ray);
        }
        let e = lookup_1d(self.tables.table, self.tf_u(self.scalar_of(s)));
        let alpha = slab_alpha(e[3] * delta_ray);
        if matches!(self.s.channel, ChannelMode::Bx2 | ChannelMode::Vector) {
            let v = self.vector_of(s);
            let len = v.length();
            let d = if len > 0.0 {
                v.abs() / len
            } else {
                DVec3::ZERO
            };
            return [d.x * alpha, d.y * alpha, d.z * alpha, alpha];
        }
        [e[0] * alpha, e[1] * alpha, e[2] * alpha, alpha]
    }

    fn preint(&self, t: &PreintTable, sf: [f64; 4], sb: [f64; 4], delta_ray: f64) -> [f64; 4] {
        let uf = self.tf_u(self.scalar_of(sf));
        let ub = self.tf_u(self.scalar_of(sb));
        if uf == ub {
            let e = lookup_1d(self.tables.table, uf);
            let alpha = slab_alpha(e[3] * delta_ray);
            return [e[0] * alpha, e[1] * alpha, e[2] * alpha, alpha];
        }
        let v = t.lookup(uf, ub);
        let r = delta_ray / t.delta;
        if (r - 1.0).abs() < 1e-12 {
            return v;
        }
        let depth = -(1.0 - v[3]).max(1e-30).ln();
        let alpha = slab_alpha(depth * r);
        let scale = if v[3] > 0.0 { alpha / v[3] } else { 0.0 };
        [v[0] * scale, v[1] * scale, v[2] * scale, alpha]
    }

    /// The segment from `p` over `len` along `dir`, classified (the
    /// shader's `segment`).
    fn segment(&self, p: DVec3, dir: DVec3, len: f64) -> [f64; 4] {
        let sf = self.sample(p);
        if self.s.classify == Classify::Preint && self.s.channel.is_scalar() {
            if let Some(t) = self.tables.preint {
                let sb = self.sample(p + dir * len);
                return self.preint(t, sf, sb, len);
            }
        }
        self.post(sf, len)
    }

    /// The slab at plane point `p` (the shader's `shade`): clipped to the
    /// ray's span `[entry, exit]` (ray parameters relative to `p`), and on
    /// the first plane inside the box, with the piece from the entry to
    /// `p` in front of it.
    fn shade(&self, p: DVec3, dir: DVec3, entry: f64, exit: f64) -> [f64; 4] {
        let cosv = if self.view.ortho {
            1.0
        } else {
            dir.dot(self.view.forward).max(1e-4)
        };
        let delta_ray = self.plan.delta / cosv;
        let mut c = self.segment(p, dir, exit.clamp(0.0, delta_ray));
        let front = -entry;
        if front > 0.0 && front < delta_ray {
            let f = self.segment(p + dir * entry, dir, front);
            c = [0, 1, 2, 3].map(|i| f[i] + (1.0 - f[3]) * c[i]);
        }
        c
    }

    fn pixel(&self, x: u32, y: u32) -> [f64; 4] {
        let (origin, dir) = self.view.pixel_ray(x, y);
        self.march(origin, dir, None).1
    }

    /// Where the ray `origin + t·dir` is inside the box: (entry, exit) with
    /// the entry clamped to the ray's start.
    fn box_interval(&self, origin: DVec3, dir: DVec3) -> Option<(f64, f64)> {
        let h = DVec3::from(self.vol.half_extent);
        let inv = DVec3::new(
            1.0 / if dir.x.abs() < 1e-20 { 1e-20 } else { dir.x },
            1.0 / if dir.y.abs() < 1e-20 { 1e-20 } else { dir.y },
            1.0 / if dir.z.abs() < 1e-20 { 1e-20 } else { dir.z },
        );
        let t0 = (-h - origin) * inv;
        let t1 = (h - origin) * inv;
        let lo = t0.min(t1).max_element();
        let hi = t0.max(t1).min_element();
        (hi >= lo && hi > 0.0).then_some((lo.max(0.0), hi))
    }

    /// Composite the ray front to back through the planes, handing every
    /// sample to `visit` when there is one; returns the box interval and the composited colour.
    fn march(
        &self,
        origin: DVec3,
        dir: DVec3,
        mut visit: Option<&mut dyn FnMut(RaySample)>,
    ) -> (Option<(f64, f64)>, [f64; 4]) {
        let cosv = if self.view.ortho {
            1.0
        } else {
            dir.dot(self.view.forward).max(1e-4)
        };
        let d_origin = self.view.origin_depth(origin);
        let mut acc = [0.0f64; 4];
        let Some((lo, hi)) = self.box_interval(origin, dir) else {
            return (None, acc);
        };
        if self.plan.count == 0 {
            return (Some((lo, hi)), acc);
        }
        // Rays start at the near plane, as the reference's do.
        let start = if self.view.ortho {
            lo.max(0.0)
        } else {
            lo.max(self.view.near / cosv)
        };
        let p = self.plan;
        let k_lo = ((d_origin + lo * cosv - p.first) / p.delta).ceil().max(0.0) as i64;
        let k_hi = ((d_origin + hi * cosv - p.first) / p.delta)
            .floor()
            .min(p.count as f64 - 1.0) as i64;
        for k in k_lo..=k_hi {
            let t = (p.depth(k as u32) - d_origin) / cosv;
            let at = origin + dir * t;
            let c = self.shade(at, dir, start - t, hi - t);
            let tr = 1.0 - acc[3];
            for i in 0..4 {
                acc[i] += tr * c[i];
            }
            if let Some(visit) = visit.as_mut() {
                visit(RaySample {
                    t,
                    value: self.scalar_of(self.sample(at)),
                    alpha: c[3],
                    colour: c,
                    accumulated: acc,
                });
            }
            if acc[3] >= self.s.termination as f64 {
                break;
            }
        }
        (Some((lo, hi)), acc)
    }
}

/// One sample along a traced ray, as the renderer composites it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaySample {
    /// Distance from the ray's origin (world units, reference voxels).
    pub t: f64,
    /// The value the transfer function sees (shader units).
    pub value: f64,
    /// Opacity of this sample's slab.
    pub alpha: f64,
    /// Premultiplied linear colour and opacity of the slab.
    pub colour: [f64; 4],
    /// Premultiplied colour and opacity composited up to and including it.
    pub accumulated: [f64; 4],
}

/// Every sample the renderer takes along one pixel's ray.
#[derive(Debug, Clone, PartialEq)]
pub struct RayTrace {
    /// Ray origin (the eye, or the near plane for orthographic views).
    pub origin: DVec3,
    /// Unit direction.
    pub dir: DVec3,
    /// Where the ray enters and leaves the box (distances along it), or
    /// None when it misses.
    pub box_interval: Option<(f64, f64)>,
    /// Slab length along the view direction.
    pub delta: f64,
    /// The samples, front to back, up to early termination.
    pub samples: Vec<RaySample>,
    /// The composited premultiplied linear colour (over a transparent
    /// background), as the pixel gets it.
    pub colour: [f64; 4],
}

/// Trace pixel (x, y) of a `width`×`height` frame exactly as [`render`]
/// composites it, keeping every sample: what the GUI's ray debugger plots.
#[allow(clippy::too_many_arguments)]
pub fn trace_pixel(
    vol: &CpuVolume,
    tables: CpuTables<'_>,
    camera: &Camera,
    s: &RenderSettings,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
) -> Result<RayTrace, RenderError> {
    let view = camera.view_placed(vol.half_extent, vol.box_axes, width, height);
    let plan = SlicePlan::new(&view, s.spacing, s.slices)?;
    let preint_ok = tables
        .preint
        .is_some_and(|t| (t.delta - plan.delta).abs() <= 1e-9 * plan.delta);
    let mut s = s.clone();
    if s.classify == Classify::Preint && !preint_ok {
        // No table for this slab length: trace what the renderer draws
        // until it has one.
        s.classify = Classify::Post;
    }
    let (tex_scale, tex_offset) = tex_transform(s.tile);
    let c = Ctx {
        vol,
        tables,
        s: &s,
        view: &view,
        plan: &plan,
        tex_scale,
        tex_offset,
    };
    let (origin, dir) = view.pixel_ray(x.min(view.width - 1), y.min(view.height - 1));
    let mut samples = Vec::new();
    let (box_interval, colour) = c.march(origin, dir, Some(&mut |smp| samples.push(smp)));
    Ok(RayTrace {
        origin,
        dir,
        box_interval,
        delta: plan.delta,
        samples,
        colour,
    })
}

/// Render `width`×`height` premultiplied linear RGBA, row 0 at the top.
pub fn render(
    vol: &CpuVolume,
    tables: CpuTables<'_>,
    camera: &Camera,
    s: &RenderSettings,
    width: u32,
    height: u32,
) -> Result<Vec<[f64; 4]>, RenderError> {
    if s.filter == Filter::Quadrilinear {
        return Err(RenderError::Unsupported(
            "the CPU reference has no mip levels: use nearest or trilinear".into(),
        ));
    }
    if s.classify == Classify::Preint && s.channel.is_scalar() && tables.preint.is_none() {
        return Err(RenderError::Invalid(
            "pre-integration needs the table".into(),
        ));
    }
    let view = camera.view_placed(vol.half_extent, vol.box_axes, width, height);
    let plan = SlicePlan::new(&view, s.spacing, s.slices)?;
    if let Some(t) = tables.preint {
        if s.classify == Classify::Preint && (t.delta - plan.delta).abs() > 1e-9 * plan.delta {
            return Err(RenderError::Invalid(format!(
                "the pre-integration table is for Δ = {}, the frame has Δ = {}",
                t.delta, plan.delta
            )));
        }
    }
    let (tex_scale, tex_offset) = tex_transform(s.tile);
    let c = Ctx {
        vol,
        tables,
        s,
        view: &view,
        plan: &plan,
        tex_scale,
        tex_offset,
    };
    Ok((0..height)
        .into_par_iter()
        .flat_map_iter(|y| (0..width).map(move |x| (x, y)).collect::<Vec<_>>())
        .map(|(x, y)| c.pixel(x, y))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tf::{ColourPoint, OpacityPoint, TransferFunction};

    /// A constant field through a constant extinction, seen face on: every
    /// slab of Δ has α = 1 − e^{−τΔ}, and after the whole depth D the ray
    /// has 1 − e^{−τD}.
    #[test]
    fn trace_of_a_uniform_slab_follows_beer_lambert() {
        let tau = 0.05f32;
        let n = 16u32;
        let vol = CpuVolume {
            dims: Dims { w: n, h: n, d: n },
            channels: 1,
            source_channels: 1,
            texels: vec![0.5; (n * n * n) as usize],
            premultiplied: false,
            half_extent: [8.0; 3],
            box_axes: crate::view::IDENTITY_AXES,
        };
        let tf = TransferFunction {
            name: "flat".into(),
            domain: [0.0, 1.0],
            colour: vec![
                ColourPoint {
                    x: 0.0,
                    rgb: [1.0, 0.5, 0.25],
                },
                ColourPoint {
                    x: 1.0,
                    rgb: [1.0, 0.5, 0.25],
                },
            ],
            opacity: vec![OpacityPoint { x: 0.0, tau }, OpacityPoint { x: 1.0, tau }],
        };
        let table = crate::tf::bake_1d(&tf, 257);
        let tables = CpuTables {
            domain: [0.0, 1.0],
            table: &table,
            preint: None,
        };
        let cam = Camera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ortho: true,
            ..Camera::default()
        };
        let s = RenderSettings::default();
        let tr = trace_pixel(&vol, tables, &cam, &s, 32, 32, 16, 16).unwrap();
        let (t0, t1) = tr.box_interval.unwrap();
        assert!((t1 - t0 - 16.0).abs() < 1e-9, "depth {t0}..{t1}");
        assert_eq!(tr.samples.len(), 32, "16 voxels deep at Δ = 0.5");
        // Slabs are clipped to the box: the first plane also carries the
        // piece between the box entry and itself, the last ends at the exit.
        // So the opacity accumulated up to sample k is Beer–Lambert over the
        // depth from the entry to the end of slab k, and interior slabs all
        // have the opacity of one full slab.
        let tau = tau as f64;
        let a = 1.0 - (-tau * 0.5).exp();
        for (k, smp) in tr.samples.iter().enumerate() {
            assert!((smp.value - 0.5).abs() < 1e-12);
            let end = (smp.t + 0.5).min(t1);
            let want = 1.0 - (-tau * (end - t0)).exp();
            assert!(
                (smp.accumulated[3] - want).abs() < 1e-6,
                "sample {k}: accumulated {} want {want}",
                smp.accumulated[3]
            );
            if k > 0 && smp.t + 0.5 <= t1 {
                assert!((smp.alpha - a).abs() < 1e-6, "sample {k}: {}", smp.alpha);
            }
        }
        let want = 1.0 - (-tau * 16.0).exp();
        assert!((tr.colour[3] - want).abs() < 1e-6, "{}", tr.colour[3]);
        assert!((tr.colour[1] - 0.5 * want).abs() < 1e-6);
        // The image has the same pixel.
        let img = render(&vol, tables, &cam, &s, 32, 32).unwrap();
        assert_eq!(img[16 * 32 + 16], tr.colour);
        // A pixel beyond the box misses it.
        let wide = Camera {
            ortho_half_height: 3.0,
            ..cam
        };
        let miss = trace_pixel(&vol, tables, &wide, &s, 32, 32, 0, 0).unwrap();
        assert!(miss.box_interval.is_none() && miss.samples.is_empty());
    }
}
