//! The one place where voxel index, texture coordinate and world position are
//! converted into each other.
//!
//! Conventions (the chapter's, and OpenGL/Direct3D's):
//! - voxel index (i, j, k): integers, i along x (fastest in memory), k along z.
//! - texture coordinates (s, t, r) in [0, 1]: texel centres sit at
//!   s = (i + 0.5) / w, so s = 0 and s = 1 are the outer faces of the first and
//!   last voxel, not their centres.
//! - world position (millimetres or file units): the centre of voxel i is at
//!   origin + i · spacing, as NRRD, NIfTI and MetaImage define it.

use serde::{Deserialize, Serialize};

/// Width, height and depth in voxels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Dims {
    /// Voxels along x.
    pub w: u32,
    /// Voxels along y.
    pub h: u32,
    /// Voxels along z.
    pub d: u32,
}

impl Dims {
    /// Dimensions from three sizes.
    pub const fn new(w: u32, h: u32, d: u32) -> Self {
        Self { w, h, d }
    }

    /// Number of voxels, or None if it overflows usize.
    pub fn voxel_count(&self) -> Option<usize> {
        (self.w as usize)
            .checked_mul(self.h as usize)?
            .checked_mul(self.d as usize)
    }

    /// Number of samples for `channels` interleaved channels.
    pub fn sample_count(&self, channels: u8) -> Option<usize> {
        self.voxel_count()?.checked_mul(channels as usize)
    }

    /// Bytes for `channels` channels of `bytes_per_sample`, computed in u64 so
    /// that headers claiming absurd sizes are caught, not wrapped.
    pub fn byte_count(&self, channels: u8, bytes_per_sample: usize) -> Option<u64> {
        (self.w as u64)
            .checked_mul(self.h as u64)?
            .checked_mul(self.d as u64)?
            .checked_mul(channels as u64)?
            .checked_mul(bytes_per_sample as u64)
    }

    /// Dimensions of mip level `level`: each axis halves, rounding down, to 1.
    pub fn mip(&self, level: u32) -> Dims {
        let f = |x: u32| (x.checked_shr(level).unwrap_or(0)).max(1);
        Dims::new(f(self.w), f(self.h), f(self.d))
    }

    /// Length of the full mip chain down to 1×1×1.
    pub fn full_mip_count(&self) -> u32 {
        32 - self.w.max(self.h).max(self.d).max(1).leading_zeros()
    }

    /// Linear voxel index of (i, j, k), x fastest.
    #[inline]
    pub fn voxel_index(&self, i: u32, j: u32, k: u32) -> usize {
        (k as usize * self.h as usize + j as usize) * self.w as usize + i as usize
    }

    /// As an array [w, h, d].
    pub fn to_array(&self) -> [u32; 3] {
        [self.w, self.h, self.d]
    }
}

impl std::fmt::Display for Dims {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}x{}", self.w, self.h, self.d)
    }
}

/// A voxel grid placed in world space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Size in voxels.
    pub dims: Dims,
    /// Distance between voxel centres along x, y, z (1 when the file has none).
    pub spacing: [f64; 3],
    /// World position of the centre of voxel (0,0,0) (0 when the file has none).
    pub origin: [f64; 3],
}

impl Grid {
    /// Unit spacing at the origin.
    pub fn unit(dims: Dims) -> Self {
        Self {
            dims,
            spacing: [1.0; 3],
            origin: [0.0; 3],
        }
    }

    /// Texture coordinate of the centre of voxel `index` on an axis of `n`.
    #[inline]
    pub fn texel_centre(index: u32, n: u32) -> f64 {
        (index as f64 + 0.5) / n as f64
    }

    /// Texture coordinates (s,t,r) of the centre of voxel (i,j,k).
    pub fn texture_from_voxel(&self, ijk: [f64; 3]) -> [f64; 3] {
        let n = self.dims.to_array();
        [0, 1, 2].map(|a| (ijk[a] + 0.5) / n[a] as f64)
    }

    /// Continuous voxel index of texture coordinates (s,t,r); the inverse of
    /// [`Grid::texture_from_voxel`].
    pub fn voxel_from_texture(&self, str_: [f64; 3]) -> [f64; 3] {
        let n = self.dims.to_array();
        [0, 1, 2].map(|a| str_[a] * n[a] as f64 - 0.5)
    }

    /// World position of continuous voxel index (i,j,k).
    pub fn world_from_voxel(&self, ijk: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin[a] + ijk[a] * self.spacing[a])
    }

    /// Continuous voxel index of a world position.
    pub fn voxel_from_world(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| (p[a] - self.origin[a]) / self.spacing[a])
    }

    /// Physical extent of the box the texture covers, face to face
    /// (dims · spacing), used to size the proxy geometry.
    pub fn extent(&self) -> [f64; 3] {
        let n = self.dims.to_array();
        [0, 1, 2].map(|a| n[a] as f64 * self.spacing[a])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texel_centres_match_the_chapter() {
        // The chapter samples x = -1 + 1/32 + i/16 at N = 32: that is 2s - 1
        // for s at texel centres.
        let g = Grid::unit(Dims::new(32, 32, 32));
        for i in 0..32 {
            let s = g.texture_from_voxel([i as f64, 0.0, 0.0])[0];
            let x = 2.0 * s - 1.0;
            assert!((x - (-1.0 + 1.0 / 32.0 + i as f64 / 16.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn conversions_round_trip() {
        let g = Grid {
            dims: Dims::new(7, 9, 3),
            spacing: [0.5, 2.0, 3.5],
            origin: [-10.0, 4.0, 1.0],
        };
        let ijk = [2.25, 8.0, 1.5];
        let back = g.voxel_from_texture(g.texture_from_voxel(ijk));
        let back2 = g.voxel_from_world(g.world_from_voxel(ijk));
        for a in 0..3 {
            assert!((back[a] - ijk[a]).abs() < 1e-12);
            assert!((back2[a] - ijk[a]).abs() < 1e-12);
        }
        assert_eq!(g.world_from_voxel([1.0, 0.0, 0.0])[0], -9.5);
    }

    #[test]
    fn mips_halve_to_one() {
        let d = Dims::new(5, 3, 1);
        assert_eq!(d.mip(1), Dims::new(2, 1, 1));
        assert_eq!(d.mip(2), Dims::new(1, 1, 1));
        assert_eq!(d.mip(40), Dims::new(1, 1, 1));
        assert_eq!(d.full_mip_count(), 3);
        assert_eq!(Dims::new(256, 1, 1).full_mip_count(), 9);
    }

    #[test]
    fn byte_counts_are_checked() {
        assert_eq!(
            Dims::new(u32::MAX, u32::MAX, u32::MAX).byte_count(4, 8),
            None
        );
        assert_eq!(Dims::new(2, 3, 4).byte_count(2, 2), Some(96));
    }
}
