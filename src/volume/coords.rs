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

/// The world frame that a volume's coordinates are in.
///
/// Medical formats name a patient frame (NIfTI is always RAS, DICOM always
/// LPS, NRRD and MetaImage say which); textures have none. The frame decides
/// whether anatomical letters may be shown: a texture's axes are s, t, r and
/// nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
pub enum Frame {
    /// No physical frame (textures, images, files that declare none).
    #[default]
    None,
    /// +x Right, +y Anterior, +z Superior (NIfTI, NRRD `right-anterior-superior`).
    Ras,
    /// +x Left, +y Anterior, +z Superior (NRRD `left-anterior-superior`).
    Las,
    /// +x Left, +y Posterior, +z Superior (DICOM, NRRD `left-posterior-superior`).
    Lps,
    /// NRRD `scanner-xyz`: the scanner's own axes, not the patient's.
    ScannerXyz,
    /// NRRD `3D-right-handed`: a physical frame that is not anatomical.
    RightHanded,
    /// NRRD `3D-left-handed`.
    LeftHanded,
}

impl Frame {
    /// The name `info --json` prints (`RAS`, `LPS`, `none`, or the NRRD space).
    pub fn name(self) -> &'static str {
        match self {
            Frame::None => "none",
            Frame::Ras => "RAS",
            Frame::Las => "LAS",
            Frame::Lps => "LPS",
            Frame::ScannerXyz => "scanner-xyz",
            Frame::RightHanded => "3D-right-handed",
            Frame::LeftHanded => "3D-left-handed",
        }
    }

    /// The frame of an NRRD `space` value (with or without `-time`).
    pub fn from_nrrd_space(space: &str) -> Option<Frame> {
        let s = space.trim().to_ascii_lowercase();
        let s = s.strip_suffix("-time").unwrap_or(&s);
        Some(match s {
            "right-anterior-superior" | "ras" => Frame::Ras,
            "left-anterior-superior" | "las" => Frame::Las,
            "left-posterior-superior" | "lps" => Frame::Lps,
            "scanner-xyz" => Frame::ScannerXyz,
            "3d-right-handed" => Frame::RightHanded,
            "3d-left-handed" => Frame::LeftHanded,
            _ => return None,
        })
    }

    /// The frame of a file with a MetaImage `AnatomicalOrientation` code.
    ///
    /// MetaImage's world is ITK's, which is always LPS; the code (`RAI`:
    /// each letter the side an axis comes *from*) describes the voxel axes
    /// in it, which the `TransformMatrix` already gives. So any valid code
    /// (one of R/L, A/P, S/I per axis) says the frame is LPS.
    pub fn from_metaimage_orientation(code: &str) -> Option<Frame> {
        let c = code.trim().to_ascii_uppercase();
        let pairs = ["RL", "AP", "SI"];
        let valid = c.len() == 3
            && pairs
                .iter()
                .all(|p| c.chars().filter(|ch| p.contains(*ch)).count() == 1);
        valid.then_some(Frame::Lps)
    }

    /// Signs taking this frame's x, y, z to RAS, for anatomical frames.
    pub fn ras_signs(self) -> Option<[f64; 3]> {
        match self {
            Frame::Ras => Some([1.0, 1.0, 1.0]),
            Frame::Las => Some([-1.0, 1.0, 1.0]),
            Frame::Lps => Some([-1.0, -1.0, 1.0]),
            _ => None,
        }
    }

    /// True for a patient frame, where anatomical letters apply.
    pub fn is_anatomical(self) -> bool {
        self.ras_signs().is_some()
    }

    /// Names of the world axes' positive ends, for the probe ("x", or "L").
    pub fn axis_names(self) -> [&'static str; 3] {
        match self {
            Frame::Ras => ["R", "A", "S"],
            Frame::Las => ["L", "A", "S"],
            Frame::Lps => ["L", "P", "S"],
            _ => ["x", "y", "z"],
        }
    }
}

/// The letters of the RAS axes' negative and positive ends.
const LABELS: [[char; 2]; 3] = [['L', 'R'], ['P', 'A'], ['I', 'S']];

fn identity3() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// A voxel grid placed in world space.
///
/// The placement is a full affine `world_from_voxel`: voxel (i, j, k) goes to
/// `origin + i·spacing[0]·directions[0] + j·spacing[1]·directions[1] +
/// k·spacing[2]·directions[2]`. It is kept factored so that the common case
/// (spacing and origin) reads as before, while rotations, flips and shear
/// are never lost: `directions` are the unit columns of the affine, and
/// `spacing` their lengths, as NRRD and ITK define them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Size in voxels.
    pub dims: Dims,
    /// Distance between voxel centres along x, y, z (1 when the file has none):
    /// the lengths of the affine's columns.
    pub spacing: [f64; 3],
    /// World position of the centre of voxel (0,0,0) (0 when the file has none).
    pub origin: [f64; 3],
    /// Unit world direction of each voxel axis: `directions[a]` is column a of
    /// the affine divided by `spacing[a]`. Identity for textures.
    #[serde(default = "identity3")]
    pub directions: [[f64; 3]; 3],
    /// The frame the world coordinates are in.
    #[serde(default)]
    pub frame: Frame,
}

impl Grid {
    /// Unit spacing at the origin.
    pub fn unit(dims: Dims) -> Self {
        Self::axis_aligned(dims, [1.0; 3], [0.0; 3])
    }

    /// An axis-aligned grid with no frame.
    pub fn axis_aligned(dims: Dims, spacing: [f64; 3], origin: [f64; 3]) -> Self {
        Self {
            dims,
            spacing,
            origin,
            directions: identity3(),
            frame: Frame::None,
        }
    }

    /// A grid from the columns of an affine (`columns[a]` = world step of one
    /// voxel along axis a), its origin and frame. A zero or non-finite column
    /// becomes a unit step along its own axis, so that a broken header still
    /// gives a usable grid (the loader warns).
    pub fn from_columns(
        dims: Dims,
        columns: [[f64; 3]; 3],
        origin: [f64; 3],
        frame: Frame,
    ) -> Self {
        let mut spacing = [1.0; 3];
        let mut directions = identity3();
        for a in 0..3 {
            let c = columns[a];
            let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            if n.is_finite() && n > 0.0 {
                spacing[a] = n;
                directions[a] = c.map(|x| x / n);
            }
        }
        let origin = origin.map(|o| if o.is_finite() { o } else { 0.0 });
        Self {
            dims,
            spacing,
            origin,
            directions,
            frame,
        }
    }

    /// Column a of the affine: the world step of one voxel along axis a.
    pub fn column(&self, a: usize) -> [f64; 3] {
        self.directions[a].map(|x| x * self.spacing[a])
    }

    /// The 4×4 affine taking (i, j, k, 1) to world, row-major.
    pub fn world_from_voxel_matrix(&self) -> [[f64; 4]; 4] {
        let c = [self.column(0), self.column(1), self.column(2)];
        let mut m = [[0.0; 4]; 4];
        for r in 0..3 {
            for a in 0..3 {
                m[r][a] = c[a][r];
            }
            m[r][3] = self.origin[r];
        }
        m[3][3] = 1.0;
        m
    }

    /// True when the affine has no rotation, flip or shear.
    pub fn is_axis_aligned_positive(&self) -> bool {
        self.directions == identity3()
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

    /// World position of continuous voxel index (i,j,k), through the full affine.
    pub fn world_from_voxel(&self, ijk: [f64; 3]) -> [f64; 3] {
        let c = [self.column(0), self.column(1), self.column(2)];
        [0, 1, 2].map(|r| self.origin[r] + ijk[0] * c[0][r] + ijk[1] * c[1][r] + ijk[2] * c[2][r])
    }

    /// Continuous voxel index of a world position (the affine's inverse; a
    /// singular affine falls back to the per-axis spacing).
    pub fn voxel_from_world(&self, p: [f64; 3]) -> [f64; 3] {
        let d = [0, 1, 2].map(|r| p[r] - self.origin[r]);
        let m = glam::DMat3::from_cols_array_2d(&[self.column(0), self.column(1), self.column(2)]);
        if m.determinant().abs() > 1e-300 {
            m.inverse().mul_vec3(glam::DVec3::from_array(d)).to_array()
        } else {
            [0, 1, 2].map(|a| d[a] / self.spacing[a])
        }
    }

    /// Physical extent of the box the texture covers, face to face
    /// (dims · spacing), used to size the proxy geometry.
    pub fn extent(&self) -> [f64; 3] {
        let n = self.dims.to_array();
        [0, 1, 2].map(|a| n[a] as f64 * self.spacing[a])
    }

    /// The same placement in another anatomical frame (RAS ↔ LAS ↔ LPS:
    /// world axes change sign); None when either frame has no anatomy.
    pub fn in_frame(&self, to: Frame) -> Option<Grid> {
        let (from, to_ras) = (self.frame.ras_signs()?, to.ras_signs()?);
        // from → RAS → `to`; the signs are ±1, so each is its own inverse.
        let s = [0, 1, 2].map(|a| from[a] * to_ras[a]);
        let flip = |v: [f64; 3]| [v[0] * s[0], v[1] * s[1], v[2] * s[2]];
        let cols = [0, 1, 2].map(|a| flip(self.column(a)));
        Some(Grid::from_columns(self.dims, cols, flip(self.origin), to))
    }

    /// The unit voxel-axis directions expressed in RAS, for anatomical frames.
    fn ras_directions(&self) -> Option<[[f64; 3]; 3]> {
        let s = self.frame.ras_signs()?;
        Some(
            self.directions
                .map(|d| [d[0] * s[0], d[1] * s[1], d[2] * s[2]]),
        )
    }

    /// nibabel-style axis codes: the anatomical direction toward which each
    /// voxel axis increases (`['L','A','S']`), from the nearest orthonormal
    /// matrix as `nibabel.orientations.io_orientation` finds it (axes chosen
    /// in order, a used world axis removed from later choices). None for a
    /// frame with no anatomy.
    pub fn axis_codes(&self) -> Option<[char; 3]> {
        let dirs = self.ras_directions()?;
        let mut r = nearest_rotation(dirs);
        let mut codes = ['?'; 3];
        for (a, code) in codes.iter_mut().enumerate() {
            let col = r[a];
            if col.iter().all(|x| x.abs() < 1e-8) {
                continue;
            }
            let out = (0..3)
                .max_by(|&x, &y| col[x].abs().total_cmp(&col[y].abs()))
                .unwrap_or(0);
            *code = LABELS[out][usize::from(col[out] > 0.0)];
            for c in r.iter_mut() {
                c[out] = 0.0;
            }
        }
        Some(codes)
    }

    /// The largest angle, in degrees, between a voxel axis and the world axis
    /// nearest to it: 0 for any axis-aligned grid, flips and permutations
    /// included.
    pub fn oblique_degrees(&self) -> f64 {
        self.directions
            .iter()
            .map(|d| {
                let m = d.iter().fold(0.0f64, |m, x| m.max(x.abs())).min(1.0);
                m.acos().to_degrees()
            })
            .fold(0.0, f64::max)
    }

    /// The anatomical letter at the positive end of a world direction `v`
    /// (given in this grid's frame), from its largest RAS component; with the
    /// opposite letter for its negative end. None without anatomy.
    pub fn letters_of(&self, v: [f64; 3]) -> Option<(char, char)> {
        let s = self.frame.ras_signs()?;
        let ras = [v[0] * s[0], v[1] * s[1], v[2] * s[2]];
        let out = (0..3).max_by(|&x, &y| ras[x].abs().total_cmp(&ras[y].abs()))?;
        let pos = usize::from(ras[out] > 0.0);
        Some((LABELS[out][pos], LABELS[out][1 - pos]))
    }
}

/// The orthonormal matrix nearest to `cols` (columns), by the polar
/// decomposition `R = M (MᵀM)^(-1/2)`, found with Newton's iteration
/// `R ← (R + R⁻ᵀ)/2`, which converges quadratically for a non-singular M.
/// A singular M is returned as it is (its axis codes are then read from the
/// raw directions, as nibabel's rank-reduced R would give).
pub fn nearest_rotation(cols: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = glam::DMat3::from_cols_array_2d(&cols);
    if r.determinant().abs() < 1e-12 {
        return cols;
    }
    for _ in 0..30 {
        let next = (r + r.inverse().transpose()) * 0.5;
        let done = (next - r).to_cols_array().iter().all(|x| x.abs() < 1e-15);
        r = next;
        if done {
            break;
        }
    }
    r.to_cols_array_2d()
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
        let g = Grid::axis_aligned(Dims::new(7, 9, 3), [0.5, 2.0, 3.5], [-10.0, 4.0, 1.0]);
        let ijk = [2.25, 8.0, 1.5];
        let back = g.voxel_from_texture(g.texture_from_voxel(ijk));
        let back2 = g.voxel_from_world(g.world_from_voxel(ijk));
        for a in 0..3 {
            assert!((back[a] - ijk[a]).abs() < 1e-12);
            assert!((back2[a] - ijk[a]).abs() < 1e-12);
        }
        assert_eq!(g.world_from_voxel([1.0, 0.0, 0.0])[0], -9.5);
    }

    /// The x-flipped layout SPM and FSL write: sform diag(−2, 2, 2) in RAS.
    fn las() -> Grid {
        Grid::from_columns(
            Dims::new(33, 41, 25),
            [[-2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]],
            [32.0, -40.0, -16.0],
            Frame::Ras,
        )
    }

    #[test]
    fn a_flipped_x_axis_is_kept_and_named_left() {
        let g = las();
        assert_eq!(g.spacing, [2.0; 3]);
        // Voxel 32 along i is 64 mm to the patient's right of voxel 0: the
        // flip moves it to −32, not +96.
        assert_eq!(g.world_from_voxel([32.0, 0.0, 0.0]), [-32.0, -40.0, -16.0]);
        assert_eq!(g.axis_codes(), Some(['L', 'A', 'S']));
        assert_eq!(g.oblique_degrees(), 0.0);
        let m = g.world_from_voxel_matrix();
        assert_eq!(m[0], [-2.0, 0.0, 0.0, 32.0]);
        assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
        let back = g.voxel_from_world(g.world_from_voxel([3.5, 7.0, 1.25]));
        for (b, w) in back.iter().zip([3.5, 7.0, 1.25]) {
            assert!((b - w).abs() < 1e-12);
        }
    }

    #[test]
    fn lps_and_ras_name_the_same_anatomy_with_the_same_letters() {
        let d = Dims::new(4, 4, 4);
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let lps = Grid::from_columns(d, id, [0.0; 3], Frame::Lps);
        assert_eq!(lps.axis_codes(), Some(['L', 'P', 'S']));
        // The same voxel axes written in RAS: x and y negated.
        let ras = Grid::from_columns(
            d,
            [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
            [0.0; 3],
            Frame::Ras,
        );
        assert_eq!(ras.axis_codes(), lps.axis_codes());
        assert_eq!(Grid::unit(d).axis_codes(), None);
        assert_eq!(
            Grid::from_columns(d, id, [0.0; 3], Frame::LeftHanded).axis_codes(),
            None
        );
    }

    #[test]
    fn a_coronal_permutation_and_an_oblique_tilt() {
        // Slicer's coronal NRRD: j runs toward inferior, k toward posterior (LPS).
        let g = Grid::from_columns(
            Dims::new(32, 65, 65),
            [[5.2, 0.0, 0.0], [0.0, 0.0, -3.75], [0.0, 3.75, 0.0]],
            [-80.6, -120.0, 120.0],
            Frame::Lps,
        );
        assert_eq!(g.axis_codes(), Some(['L', 'I', 'P']));
        assert_eq!(g.spacing, [5.2, 3.75, 3.75]);
        // A 4° tilt about x: the largest axis angle is 4°, and the nearest
        // letters stay those of the untilted axes.
        let t = 4f64.to_radians();
        let tilted = Grid::from_columns(
            Dims::new(8, 8, 8),
            [
                [1.0, 0.0, 0.0],
                [0.0, t.cos(), t.sin()],
                [0.0, -t.sin(), t.cos()],
            ],
            [0.0; 3],
            Frame::Ras,
        );
        assert!((tilted.oblique_degrees() - 4.0).abs() < 1e-9);
        assert_eq!(tilted.axis_codes(), Some(['R', 'A', 'S']));
        let p = tilted.world_from_voxel([0.0, 0.0, 10.0]);
        assert!((p[1] + 10.0 * t.sin()).abs() < 1e-12 && (p[2] - 10.0 * t.cos()).abs() < 1e-12);
    }

    #[test]
    fn letters_of_a_world_direction() {
        let g = las();
        assert_eq!(g.letters_of([1.0, 0.0, 0.0]), Some(('R', 'L')));
        assert_eq!(g.letters_of([0.0, 0.0, -1.0]), Some(('I', 'S')));
        assert_eq!(
            Grid::unit(Dims::new(2, 2, 2)).letters_of([1.0, 0.0, 0.0]),
            None
        );
    }

    #[test]
    fn a_degenerate_column_becomes_a_unit_step() {
        let g = Grid::from_columns(
            Dims::new(2, 2, 1),
            [[3.0, 0.0, 0.0], [0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]],
            [0.0, f64::INFINITY, 1.0],
            Frame::None,
        );
        assert_eq!(g.spacing, [3.0, 1.0, 1.0]);
        assert_eq!(g.directions[1], [0.0, 1.0, 0.0]);
        assert_eq!(g.origin, [0.0, 0.0, 1.0]);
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
