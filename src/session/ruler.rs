//! A distance ruler on a slice view and the line profile under it: the
//! first thing a user does to check a falloff or measure a structure.
//! Pure model code (no egui): the ends live in the slice's texel plane,
//! the length goes through the volume's world_from_voxel (so it is right
//! for anisotropic, flipped and oblique grids), and the profile samples the
//! slice bilinearly, as the slice view's linear filter shows it.

use crate::session::state::Axis;
use crate::volume::Volume;
use serde::{Deserialize, Serialize};

/// A measured segment on one slice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ruler {
    /// The slice view's normal.
    pub axis: Axis,
    /// The slice index along the normal.
    pub slice: u32,
    /// First end in the view's texel plane (texel i spans [i, i + 1]).
    pub a: [f32; 2],
    /// Second end.
    pub b: [f32; 2],
}

/// The length of a ruler and its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Length {
    /// The length.
    pub value: f64,
    /// "mm" for anatomical frames, "voxels" for texture data, "units"
    /// (the file's) for other physical grids.
    pub unit: &'static str,
}

impl Ruler {
    /// Continuous voxel coordinates (voxel i's centre at i) of a point in
    /// the plane, at parameter s ∈ [0, 1] from a to b.
    pub fn voxel_at(&self, s: f64) -> [f64; 3] {
        let (pa, pb) = self.axis.plane();
        let mut p = [0.0; 3];
        p[self.axis.index()] = self.slice as f64;
        p[pa] = self.a[0] as f64 + (self.b[0] - self.a[0]) as f64 * s - 0.5;
        p[pb] = self.a[1] as f64 + (self.b[1] - self.a[1]) as f64 * s - 0.5;
        p
    }

    /// The segment's length in the volume's world (or in voxels).
    pub fn length(&self, v: &Volume) -> Length {
        let (p, q) = (self.voxel_at(0.0), self.voxel_at(1.0));
        let texture = v.grid.frame == crate::volume::Frame::None
            && v.grid.spacing.iter().all(|s| (*s - 1.0).abs() < 1e-12);
        if texture {
            let d: f64 = (0..3).map(|i| (q[i] - p[i]).powi(2)).sum();
            return Length {
                value: d.sqrt(),
                unit: "voxels",
            };
        }
        let (wp, wq) = (v.grid.world_from_voxel(p), v.grid.world_from_voxel(q));
        let d: f64 = (0..3).map(|i| (wq[i] - wp[i]).powi(2)).sum();
        Length {
            value: d.sqrt(),
            unit: if v.grid.frame.is_anatomical() {
                "mm"
            } else {
                "units"
            },
        }
    }

    /// Values of channel `c` along the segment: (distance from a in the
    /// length's unit, value), two samples per texel crossed and at least 2.
    pub fn profile(&self, v: &Volume, c: u8) -> Vec<(f64, f64)> {
        let len = self.length(v).value;
        let texels = ((self.b[0] - self.a[0]).hypot(self.b[1] - self.a[1])) as f64;
        let n = ((2.0 * texels).ceil() as usize).clamp(2, 4096);
        (0..=n)
            .map(|i| {
                let s = i as f64 / n as f64;
                (s * len, bilinear(v, self.axis, self.voxel_at(s), c))
            })
            .collect()
    }
}

/// The slice's value at continuous voxel coordinates p (p[normal] an
/// integer slice), bilinear in the plane and clamped to the edges.
fn bilinear(v: &Volume, axis: Axis, p: [f64; 3], c: u8) -> f64 {
    let d = v.dims().to_array();
    let (pa, pb) = axis.plane();
    let c = c.min(v.channels - 1);
    let coord = |a: usize| {
        let x = p[a].clamp(0.0, (d[a] - 1) as f64);
        let i = (x.floor() as u32).min(d[a].saturating_sub(2));
        (i, (i + 1).min(d[a] - 1), x - i as f64)
    };
    let (a0, a1, fa) = coord(pa);
    let (b0, b1, fb) = coord(pb);
    let k = (p[axis.index()].round().max(0.0) as u32).min(d[axis.index()] - 1);
    let at = |ia: u32, ib: u32| {
        let mut ijk = [0u32; 3];
        ijk[axis.index()] = k;
        ijk[pa] = ia;
        ijk[pb] = ib;
        v.value(ijk[0], ijk[1], ijk[2], c) as f64
    };
    let top = at(a0, b0) + (at(a1, b0) - at(a0, b0)) * fa;
    let bot = at(a0, b1) + (at(a1, b1) - at(a0, b1)) * fa;
    top + (bot - top) * fb
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Grid, Samples, Volume};

    fn ramp(spacing: [f64; 3]) -> Volume {
        // Value = x index, so a profile along x is a straight line.
        let n = 16u32;
        let mut s = Vec::new();
        for _k in 0..n {
            for _j in 0..n {
                for i in 0..n {
                    s.push(i as f32);
                }
            }
        }
        let mut v = Volume::new(Dims::new(n, n, n), 1, Samples::F32(s.into())).unwrap();
        v.grid = Grid::axis_aligned(Dims::new(n, n, n), spacing, [0.0; 3]);
        v
    }

    #[test]
    fn length_is_in_voxels_for_textures_and_world_units_otherwise() {
        let r = Ruler {
            axis: Axis::Z,
            slice: 3,
            a: [2.5, 4.5],
            b: [5.5, 8.5],
        };
        let tex = ramp([1.0; 3]);
        assert_eq!(r.length(&tex).unit, "voxels");
        assert!((r.length(&tex).value - 5.0).abs() < 1e-12);
        // 0.5 mm across x, 2 mm along y: (1.5, 8) is 8.139... long.
        let aniso = ramp([0.5, 2.0, 1.0]);
        let l = r.length(&aniso);
        assert_eq!(l.unit, "units");
        assert!((l.value - (1.5f64.powi(2) + 8.0f64.powi(2)).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn profile_follows_the_values_under_the_line() {
        let v = ramp([1.0; 3]);
        let r = Ruler {
            axis: Axis::Y,
            slice: 2,
            a: [1.5, 3.5],
            b: [9.5, 3.5],
        };
        let p = r.profile(&v, 0);
        assert_eq!(p.len(), 17);
        // From texel centre 1 to texel centre 9: value = x index.
        assert!((p[0].1 - 1.0).abs() < 1e-6 && (p[16].1 - 9.0).abs() < 1e-6);
        assert!((p[8].1 - 5.0).abs() < 1e-6 && (p[16].0 - 8.0).abs() < 1e-12);
    }
}
