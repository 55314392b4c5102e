//! View-aligned slicing (the chapter's proxy geometry), on the CPU.
//!
//! Planes perpendicular to the view direction are spaced Δ apart in depth,
//! anchored half a slab in front of the box's far corner so that a face-on
//! box of depth L gets exactly L/Δ slabs. Each plane is cut with the box:
//! the 3 to 6 edge crossings are ordered by angle around their centroid and
//! fanned into triangles, so only the inside of the box is ever drawn.
//! Planes in front of the near clip depth are dropped, which is what keeps
//! an eye inside the volume working.
//!
//! The compute path and the CPU reference use [`SlicePlan`] too, so all three
//! sample the same planes.

use super::camera::View;
use super::{RenderError, MAX_SLICES};
use glam::DVec3;

/// The slice planes of one frame, front to back: depth `first + k·delta`
/// along the view direction, k = 0..count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlicePlan {
    /// Depth of the nearest plane.
    pub first: f64,
    /// Spacing between planes (world units = reference voxels).
    pub delta: f64,
    /// Number of planes.
    pub count: u32,
}

impl SlicePlan {
    /// Planes for a view: `delta` apart, or `slices` spread over the visible
    /// depth of the box when given.
    pub fn new(view: &View, delta: f64, slices: Option<u32>) -> Result<Self, RenderError> {
        let (dmin, dmax) = view.box_depth;
        let start = dmin.max(view.near);
        let range = dmax - start;
        if !(range > 0.0) {
            return Ok(Self {
                first: dmax,
                delta: delta.max(1e-6),
                count: 0,
            });
        }
        if let Some(n) = slices {
            if n == 0 || n > MAX_SLICES {
                return Err(RenderError::Invalid(format!(
                    "{n} slices: give 1 to {MAX_SLICES}"
                )));
            }
            let delta = range / n as f64;
            return Ok(Self {
                first: start + 0.5 * delta,
                delta,
                count: n,
            });
        }
        if !(delta.is_finite() && delta > 0.0) {
            return Err(RenderError::Invalid(format!(
                "slice spacing {delta}: give a positive number of voxels"
            )));
        }
        let count = ((range / delta).floor() as u64).max(1);
        if count > MAX_SLICES as u64 {
            return Err(RenderError::Invalid(format!(
                "spacing {delta} gives {count} slices over this box; the most is {MAX_SLICES}"
            )));
        }
        let count = count as u32;
        Ok(Self {
            first: dmax - 0.5 * delta - (count - 1) as f64 * delta,
            delta,
            count,
        })
    }

    /// Depth of plane k.
    #[inline]
    pub fn depth(&self, k: u32) -> f64 {
        self.first + k as f64 * self.delta
    }
}

/// The 12 edges of a box as pairs of corner indices (bit 0 = x, 1 = y, 2 = z).
const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// The polygon where the plane at `depth` cuts the box of half extent
/// `half`, ordered counter-clockwise as seen from the eye. Empty when the
/// plane misses the box.
pub fn slice_polygon(view: &View, half: [f64; 3], depth: f64) -> Vec<DVec3> {
    let h = DVec3::from(half);
    let corner = |i: usize| {
        DVec3::new(
            if i & 1 == 0 { -h.x } else { h.x },
            if i & 2 == 0 { -h.y } else { h.y },
            if i & 4 == 0 { -h.z } else { h.z },
        )
    };
    let d: Vec<f64> = (0..8)
        .map(|i| (corner(i) - view.eye).dot(view.forward) - depth)
        .collect();
    let mut pts: Vec<DVec3> = Vec::with_capacity(6);
    let tol = 1e-9 * h.length().max(1.0);
    for &(a, b) in &EDGES {
        let (da, db) = (d[a], d[b]);
        if (da <= 0.0 && db >= 0.0) || (da >= 0.0 && db <= 0.0) {
            if da == db {
                continue; // the edge lies in the plane; its ends come from other edges
            }
            let t = da / (da - db);
            let p = corner(a).lerp(corner(b), t);
            if !pts.iter().any(|q| (*q - p).length() < tol) {
                pts.push(p);
            }
        }
    }
    if pts.len() < 3 {
        return Vec::new();
    }
    let c = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let angle = |p: &DVec3| {
        let r = *p - c;
        r.dot(view.up).atan2(r.dot(view.right))
    };
    pts.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
    pts
}

/// Triangle-list vertices (world positions, f32) of every slice, back to
/// front, ready for the raster pipeline.
pub fn slice_triangles(view: &View, half: [f64; 3], plan: &SlicePlan) -> Vec<[f32; 3]> {
    let mut out = Vec::with_capacity(plan.count as usize * 12);
    for k in (0..plan.count).rev() {
        let poly = slice_polygon(view, half, plan.depth(k));
        for i in 1..poly.len().saturating_sub(1) {
            for p in [poly[0], poly[i], poly[i + 1]] {
                out.push([p.x as f32, p.y as f32, p.z as f32]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Camera;

    #[test]
    fn face_on_box_gets_whole_slabs() {
        let cam = Camera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ortho: true,
            ..Camera::default()
        };
        let v = cam.view([16.0; 3], 32, 32);
        let plan = SlicePlan::new(&v, 0.5, None).unwrap();
        assert_eq!(plan.count, 64);
        assert!((plan.depth(0) - (v.box_depth.0 + 0.25)).abs() < 1e-9);
        let poly = slice_polygon(&v, [16.0; 3], plan.depth(10));
        assert_eq!(poly.len(), 4);
    }

    #[test]
    fn oblique_planes_give_3_to_6_ordered_vertices() {
        let cam = Camera {
            azimuth_deg: 37.0,
            elevation_deg: 41.0,
            ..Camera::default()
        };
        let half = [10.0, 7.0, 5.0];
        let v = cam.view(half, 64, 64);
        let plan = SlicePlan::new(&v, 0.5, None).unwrap();
        let mut seen_six = false;
        for k in 0..plan.count {
            let p = slice_polygon(&v, half, plan.depth(k));
            assert!(p.is_empty() || (3..=6).contains(&p.len()));
            seen_six |= p.len() == 6;
            // Every vertex is on the plane and inside the box.
            for q in &p {
                assert!(((*q - v.eye).dot(v.forward) - plan.depth(k)).abs() < 1e-9);
                for a in 0..3 {
                    assert!(q[a].abs() <= half[a] + 1e-9);
                }
            }
            // Convex and counter-clockwise: all cross products point the same way.
            for i in 0..p.len() {
                let (a, b, c) = (p[i], p[(i + 1) % p.len()], p[(i + 2) % p.len()]);
                assert!((b - a).cross(c - b).dot(-v.forward) > -1e-9);
            }
        }
        assert!(seen_six);
    }

    #[test]
    fn eye_inside_the_box_keeps_slices_in_front() {
        let cam = Camera {
            distance: 0.2,
            ..Camera::default()
        };
        let v = cam.view([16.0; 3], 32, 32);
        assert!(v.box_depth.0 < 0.0);
        let plan = SlicePlan::new(&v, 0.5, None).unwrap();
        assert!(plan.count > 10);
        assert!(plan.depth(0) >= v.near);
        let tris = slice_triangles(&v, [16.0; 3], &plan);
        assert!(!tris.is_empty());
    }

    #[test]
    fn slice_count_request() {
        let v = Camera::default().view([16.0; 3], 32, 32);
        let p = SlicePlan::new(&v, 0.5, Some(100)).unwrap();
        assert_eq!(p.count, 100);
        assert!(SlicePlan::new(&v, 0.5, Some(0)).is_err());
        assert!(SlicePlan::new(&v, -1.0, None).is_err());
    }
}
