//! The f64 ground truth of the non-composite modes: projections of the
//! value along each ray (maximum, minimum, mean, depth-cued maximum), the
//! first crossing of an iso-value, and Blinn-Phong lighting from central
//! differences, for the iso-surface and for the shaded composite.
//!
//! Each is evaluated either on given view-aligned planes (the renderers'
//! sample points, so the comparison isolates arithmetic from sampling) or
//! densely along the ray (the converged answer, so the comparison measures
//! the sampling error). Nothing here is shared with `render`: the planes
//! are given as numbers (first depth, spacing), and the lighting formula is
//! written again in f64.

use super::{ray_interval, RefVolume};
use crate::tf::TransferFunction;
use crate::view::{Camera, View};
use glam::DVec3;
use rayon::prelude::*;

/// Where a ray is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// On planes at view depth `first + k·delta` inside the ray's interval.
    Planes {
        /// Depth of plane 0 along the view direction.
        first: f64,
        /// Plane spacing (world units).
        delta: f64,
    },
    /// Every `step` along the ray from its entry, and at its exit.
    Dense {
        /// Spacing along the ray (world units).
        step: f64,
    },
}

/// What a projection keeps of the values along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The mean value (of the samples; of the integral for dense sampling).
    Mean,
    /// The largest u·exp(−k·d): u the transfer-function coordinate, d the
    /// distance from the ray's entry over the box diagonal.
    CuedMax(f64),
}

/// Blinn-Phong lighting, as the renderer's shaders define it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Towards the light in the box's frame; None is a headlight.
    pub light: Option<DVec3>,
    /// Ambient weight.
    pub ambient: f64,
    /// Diffuse weight.
    pub diffuse: f64,
    /// Specular weight.
    pub specular: f64,
    /// Specular exponent.
    pub shininess: f64,
}

impl Lighting {
    /// (ambient + diffuse·n·l, specular·(n·h)^s) for gradient g seen along
    /// the unit ray `dir`, the normal turned towards the viewer; a zero
    /// gradient is lit as facing the light.
    pub fn factors(&self, g: DVec3, dir: DVec3) -> (f64, f64) {
        let v = -dir;
        let l = self.light.unwrap_or(v);
        let len = g.length();
        let mut n = l;
        if len > 1e-20 {
            n = g / len;
            if n.dot(v) < 0.0 {
                n = -n;
            }
        }
        let diff = n.dot(l).max(0.0);
        let h = (l + v).normalize();
        let spec = if diff > 0.0 {
            n.dot(h).max(0.0).powf(self.shininess)
        } else {
            0.0
        };
        (self.ambient + self.diffuse * diff, self.specular * spec)
    }
}

impl RefVolume {
    /// World size of one texel on each axis.
    pub fn texel_world(&self) -> DVec3 {
        DVec3::new(
            2.0 * self.half_extent[0] / self.dims[0] as f64,
            2.0 * self.half_extent[1] / self.dims[1] as f64,
            2.0 * self.half_extent[2] / self.dims[2] as f64,
        )
    }

    /// Gradient in world units by central differences one texel either
    /// side on each axis (the operator the shaders use).
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        let tw = self.texel_world();
        let d = |e: DVec3| self.sample(p + e) - self.sample(p - e);
        let g = DVec3::new(
            d(DVec3::X * tw.x) / (2.0 * tw.x),
            d(DVec3::Y * tw.y) / (2.0 * tw.y),
            d(DVec3::Z * tw.z) / (2.0 * tw.z),
        );
        if g.is_finite() {
            g
        } else {
            DVec3::ZERO
        }
    }
}

/// The ray parameters a sampling visits in [t0, t1].
fn sample_params(
    view: &View,
    origin: DVec3,
    dir: DVec3,
    t0: f64,
    t1: f64,
    s: Sampling,
) -> Vec<f64> {
    match s {
        Sampling::Planes { first, delta } => {
            let cosv = if view.ortho {
                1.0
            } else {
                dir.dot(view.forward).max(1e-4)
            };
            let d0 = view.origin_depth(origin);
            let lo = ((d0 + t0 * cosv - first) / delta).ceil() as i64;
            let hi = ((d0 + t1 * cosv - first) / delta).floor() as i64;
            (lo.max(0)..=hi)
                .map(|k| (first + k as f64 * delta - d0) / cosv)
                .collect()
        }
        Sampling::Dense { step } => {
            let n = ((t1 - t0) / step).ceil().max(1.0) as usize;
            (0..=n)
                .map(|i| t0 + (t1 - t0) * i as f64 / n as f64)
                .collect()
        }
    }
}

fn u_of(tf: &TransferFunction, value: f64) -> f64 {
    let u = tf.normalize(value);
    if u.is_nan() {
        0.0
    } else {
        u.clamp(0.0, 1.0)
    }
}

/// The transfer-function coordinate a projection gives one ray, or None
/// when it has no (non-NaN) sample.
#[allow(clippy::too_many_arguments)]
pub fn project_ray(
    vol: &RefVolume,
    tf: &TransferFunction,
    view: &View,
    (origin, dir): (DVec3, DVec3),
    (t0, t1): (f64, f64),
    proj: Projection,
    sampling: Sampling,
) -> Option<f64> {
    let ts = sample_params(view, origin, dir, t0, t1, sampling);
    let vals: Vec<(f64, f64)> = ts
        .iter()
        .map(|&t| (t, vol.sample(origin + dir * t)))
        .filter(|(_, v)| !v.is_nan())
        .collect();
    if vals.is_empty() {
        return None;
    }
    let diag = 2.0 * DVec3::from(vol.half_extent).length();
    Some(match proj {
        Projection::Max => u_of(tf, vals.iter().map(|v| v.1).fold(f64::MIN, f64::max)),
        Projection::Min => u_of(tf, vals.iter().map(|v| v.1).fold(f64::MAX, f64::min)),
        Projection::CuedMax(k) => vals
            .iter()
            .map(|&(t, v)| u_of(tf, v) * (-k * (t - t0) / diag).exp())
            .fold(0.0, f64::max)
            .clamp(0.0, 1.0),
        Projection::Mean => {
            let mean = match sampling {
                Sampling::Planes { .. } => {
                    vals.iter().map(|v| v.1).sum::<f64>() / vals.len() as f64
                }
                // Trapezoids over the dense samples: the integral mean.
                Sampling::Dense { .. } if vals.len() > 1 => {
                    let mut area = 0.0;
                    for w in vals.windows(2) {
                        area += 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0);
                    }
                    area / (vals[vals.len() - 1].0 - vals[0].0).max(1e-300)
                }
                Sampling::Dense { .. } => vals[0].1,
            };
            u_of(tf, mean)
        }
    })
}

/// The first parameter in [t0, t1] where the value crosses `iso` (either
/// direction), found between dense samples `step` apart and bisected to
/// f64 precision, or None.
pub fn iso_crossing(
    vol: &RefVolume,
    (origin, dir): (DVec3, DVec3),
    (t0, t1): (f64, f64),
    iso: f64,
    step: f64,
) -> Option<f64> {
    let at = |t: f64| vol.sample(origin + dir * t);
    let n = ((t1 - t0) / step).ceil().max(1.0) as usize;
    let mut ta = t0;
    let mut sa = at(t0);
    for i in 1..=n {
        let tb = t0 + (t1 - t0) * i as f64 / n as f64;
        let sb = at(tb);
        if !sa.is_nan() && !sb.is_nan() && (sa >= iso) != (sb >= iso) {
            let above = sa >= iso;
            let (mut a, mut b) = (ta, tb);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if (at(m) >= iso) == above {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Some(0.5 * (a + b));
        }
        ta = tb;
        sa = sb;
    }
    None
}

/// What a lit reference image shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lit {
    /// The first crossing of `iso`, coloured `colour`, found between dense
    /// samples `step` apart.
    Iso {
        /// The iso-value.
        iso: f64,
        /// The surface's base colour.
        colour: [f64; 3],
        /// Search step along the ray.
        step: f64,
    },
    /// The emission-absorption composite with each sample lit, sampled as
    /// given: on planes the renderers' slabs (the piece from the box entry
    /// to the first plane, then one slab per plane clipped at the exit),
    /// dense as a left Riemann sum.
    Shaded(Sampling),
}

fn shaded_ray(
    vol: &RefVolume,
    tf: &TransferFunction,
    view: &View,
    (origin, dir): (DVec3, DVec3),
    (t0, t1): (f64, f64),
    light: &Lighting,
    sampling: Sampling,
) -> [f64; 4] {
    let cosv = if view.ortho {
        1.0
    } else {
        dir.dot(view.forward).max(1e-4)
    };
    // (front parameter, length) of each slab.
    let mut slabs: Vec<(f64, f64)> = Vec::new();
    match sampling {
        Sampling::Planes { delta, .. } => {
            let ts = sample_params(view, origin, dir, t0, t1, sampling);
            let dr = delta / cosv;
            if let Some(&tf0) = ts.first() {
                let front = tf0 - t0;
                if front > 0.0 && front < dr {
                    slabs.push((t0, front));
                }
            }
            slabs.extend(ts.iter().map(|&t| (t, (t1 - t).clamp(0.0, dr))));
        }
        Sampling::Dense { step } => {
            let n = ((t1 - t0) / step).ceil().max(1.0) as usize;
            let h = (t1 - t0) / n as f64;
            slabs.extend((0..n).map(|i| (t0 + i as f64 * h, h)));
        }
    }
    let mut acc = [0.0f64; 4];
    for (t, len) in slabs {
        let p = origin + dir * t;
        let (e, tau) = tf.eval(u_of(tf, vol.sample(p)));
        let a = -(-tau * len).exp_m1();
        if a <= 0.0 {
            continue;
        }
        let (fd, fs) = light.factors(vol.gradient(p), dir);
        let w = 1.0 - acc[3];
        for c in 0..3 {
            acc[c] += w * (e[c] * a * fd + fs * a);
        }
        acc[3] += w * a;
    }
    acc
}

/// A lit reference image, premultiplied linear RGBA, row 0 at the top.
pub fn render_lit(
    vol: &RefVolume,
    tf: &TransferFunction,
    camera: &Camera,
    (width, height): (u32, u32),
    light: &Lighting,
    what: Lit,
) -> Vec<[f64; 4]> {
    let view = camera.view_placed(vol.half_extent, vol.box_axes, width, height);
    let w = width.max(1);
    (0..w * height.max(1))
        .into_par_iter()
        .map(|i| {
            let ray = view.pixel_ray(i % w, i / w);
            let Some(span) = ray_interval(&view, vol.half_extent, ray.0, ray.1) else {
                return [0.0; 4];
            };
            match what {
                Lit::Iso { iso, colour, step } => match iso_crossing(vol, ray, span, iso, step) {
                    Some(t) => {
                        let (fd, fs) = light.factors(vol.gradient(ray.0 + ray.1 * t), ray.1);
                        [
                            colour[0] * fd + fs,
                            colour[1] * fd + fs,
                            colour[2] * fd + fs,
                            1.0,
                        ]
                    }
                    None => [0.0; 4],
                },
                Lit::Shaded(s) => shaded_ray(vol, tf, &view, ray, span, light, s),
            }
        })
        .collect()
}

/// A projection image: the transfer function's colour at each ray's
/// projected value, opaque where the ray has a sample, clear elsewhere.
pub fn render_projection(
    vol: &RefVolume,
    tf: &TransferFunction,
    camera: &Camera,
    (width, height): (u32, u32),
    proj: Projection,
    sampling: Sampling,
) -> Vec<[f64; 4]> {
    let view = camera.view_placed(vol.half_extent, vol.box_axes, width, height);
    let w = width.max(1);
    (0..w * height.max(1))
        .into_par_iter()
        .map(|i| {
            let ray = view.pixel_ray(i % w, i / w);
            ray_interval(&view, vol.half_extent, ray.0, ray.1)
                .and_then(|span| project_ray(vol, tf, &view, ray, span, proj, sampling))
                .map_or([0.0; 4], |u| {
                    let c = tf.colour_at(u);
                    [c[0], c[1], c[2], 1.0]
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(n: usize) -> RefVolume {
        let c = (n as f64 - 1.0) / 2.0;
        let mut v = Vec::with_capacity(n * n * n);
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let d =
                        ((i as f64 - c).powi(2) + (j as f64 - c).powi(2) + (k as f64 - c).powi(2))
                            .sqrt();
                    v.push(d);
                }
            }
        }
        RefVolume::new([n; 3], v, [n as f64 / 2.0; 3]).unwrap()
    }

    #[test]
    fn iso_crossing_of_a_distance_field_is_the_radius() {
        // The crossing is where the trilinear field equals the iso-value,
        // the first one from the entry, and about one radius from the centre.
        let v = sphere(32);
        let o = DVec3::new(-40.0, 0.3, 0.2);
        let t = iso_crossing(&v, (o, DVec3::X), (24.0, 56.0), 10.0, 0.25).unwrap();
        let p = o + DVec3::X * t;
        assert!((v.sample(p) - 10.0).abs() < 1e-9, "value {}", v.sample(p));
        assert!(v.sample(p - DVec3::X * 0.01) > 10.0);
        assert!((p.x + 10.0).abs() < 0.1, "hit at x = {}", p.x);
        assert!(iso_crossing(&v, (o, DVec3::X), (24.0, 56.0), 100.0, 0.25).is_none());
    }

    #[test]
    fn gradient_of_a_distance_field_points_outward() {
        let v = sphere(32);
        let p = DVec3::new(6.0, 3.0, -2.0);
        let g = v.gradient(p).normalize();
        assert!(g.angle_between(p.normalize()) < 0.05, "{g:?}");
    }

    #[test]
    fn headlight_on_a_facing_normal_gives_full_diffuse_and_specular() {
        let l = Lighting {
            light: None,
            ambient: 0.1,
            diffuse: 0.6,
            specular: 0.3,
            shininess: 8.0,
        };
        let (fd, fs) = l.factors(DVec3::new(0.0, 0.0, -5.0), DVec3::new(0.0, 0.0, -1.0));
        assert!((fd - 0.7).abs() < 1e-12 && (fs - 0.3).abs() < 1e-12);
        // Lit from the side at 60 degrees: diffuse cos 60.
        let l2 = Lighting {
            light: Some(DVec3::new(
                0.0,
                (60f64).to_radians().sin(),
                (60f64).to_radians().cos(),
            )),
            ..l
        };
        let (fd, _) = l2.factors(DVec3::Z, -DVec3::Z);
        assert!((fd - (0.1 + 0.6 * 0.5)).abs() < 1e-12);
    }
}
