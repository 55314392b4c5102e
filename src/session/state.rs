//! View state: everything about how the loaded volume is looked at (slices,
//! crosshair, zoom, channel, mapping, camera), kept apart from the volume
//! itself so a reload or a failed load leaves it alone. Serialisable, so it
//! is what sessions save.

use super::camera::OrbitCamera;
use super::tf_model::TransferFunction;
use crate::volume::Dims;
use serde::{Deserialize, Serialize};

/// The normal of a slice view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// YZ view (slices along x).
    X,
    /// XZ view (slices along y).
    Y,
    /// XY view (slices along z).
    Z,
}

impl Axis {
    /// All three, in the order the slice views are laid out (XY, XZ, YZ).
    pub const VIEWS: [Axis; 3] = [Axis::Z, Axis::Y, Axis::X];

    /// Index of the axis in (x, y, z).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The two in-plane axes (horizontal, vertical) of the view with this normal.
    pub fn plane(self) -> (usize, usize) {
        match self {
            Axis::Z => (0, 1),
            Axis::Y => (0, 2),
            Axis::X => (1, 2),
        }
    }

    /// The view's name ("XY" for the z normal).
    pub fn view_name(self) -> &'static str {
        match self {
            Axis::Z => "XY",
            Axis::Y => "XZ",
            Axis::X => "YZ",
        }
    }
}

/// One of the four views of the 2×2 layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ViewId {
    /// The 3D view.
    Volume,
    /// A slice view with this normal.
    Slice(Axis),
}

impl ViewId {
    /// Title shown in the view header.
    pub fn title(self) -> &'static str {
        match self {
            ViewId::Volume => "3D",
            ViewId::Slice(a) => a.view_name(),
        }
    }
}

/// How the four views share the space between the panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Layout {
    /// 2×2: 3D and XY above, XZ and YZ below.
    #[default]
    Grid,
    /// A large 3D view with the three slice views stacked beside it, as in
    /// 3D Slicer's "3D + 3 slices" layouts.
    OneAndThree,
    /// All four side by side, for wide screens.
    Row,
}

impl Layout {
    /// All, in menu order (the L key steps through them).
    pub const ALL: [Layout; 3] = [Layout::Grid, Layout::OneAndThree, Layout::Row];

    /// Menu label.
    pub fn label(self) -> &'static str {
        match self {
            Layout::Grid => "2×2 grid",
            Layout::OneAndThree => "3D + 3 slices",
            Layout::Row => "Row of four",
        }
    }

    /// The next layout (wrapping).
    pub fn next(self) -> Self {
        let i = Self::ALL.iter().position(|l| *l == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }
}

/// Which channels a slice view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ChannelView {
    /// All channels as colour (one channel as grey).
    Rgba,
    /// Red only, as grey.
    R,
    /// Green only, as grey.
    G,
    /// Blue only, as grey.
    B,
    /// Alpha only, as grey.
    A,
    /// Rec. 709 luminance of RGB.
    Luminance,
}

impl ChannelView {
    /// All, in menu order.
    pub const ALL: [ChannelView; 6] = [
        ChannelView::Rgba,
        ChannelView::R,
        ChannelView::G,
        ChannelView::B,
        ChannelView::A,
        ChannelView::Luminance,
    ];

    /// Short label.
    pub fn label(self) -> &'static str {
        match self {
            ChannelView::Rgba => "RGBA",
            ChannelView::R => "R",
            ChannelView::G => "G",
            ChannelView::B => "B",
            ChannelView::A => "A",
            ChannelView::Luminance => "Luma",
        }
    }

    /// The single channel isolated, if any.
    pub fn single(self) -> Option<u8> {
        match self {
            ChannelView::R => Some(0),
            ChannelView::G => Some(1),
            ChannelView::B => Some(2),
            ChannelView::A => Some(3),
            _ => None,
        }
    }
}

/// How slice values become grey levels or colours.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Mapping {
    /// Linear ramp: `level` is the centre, `window` the width.
    WindowLevel {
        /// Width of the ramp.
        window: f32,
        /// Centre of the ramp.
        level: f32,
    },
    /// Through the transfer function (scalar views only).
    Tf,
    /// The stored values themselves, 0 to 1 as black to full: a colour
    /// texture shown with the colours it has, not a window's contrast.
    Stored,
}

/// Texture address mode along one axis, as a sampler would apply it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AddressMode {
    /// Clamp to the edge texel.
    Clamp,
    /// Repeat (wrap).
    Repeat,
    /// Mirrored repeat.
    Mirror,
}

impl AddressMode {
    /// All, in menu order.
    pub const ALL: [AddressMode; 3] =
        [AddressMode::Clamp, AddressMode::Repeat, AddressMode::Mirror];

    /// Label.
    pub fn label(self) -> &'static str {
        match self {
            AddressMode::Clamp => "clamp",
            AddressMode::Repeat => "repeat",
            AddressMode::Mirror => "mirror",
        }
    }

    /// Map any integer texel coordinate into [0, n).
    pub fn apply(self, i: i64, n: u32) -> u32 {
        let n = n.max(1) as i64;
        let r = match self {
            AddressMode::Clamp => i.clamp(0, n - 1),
            AddressMode::Repeat => i.rem_euclid(n),
            AddressMode::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m < n {
                    m
                } else {
                    2 * n - 1 - m
                }
            }
        };
        r as u32
    }
}

/// Texture filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Filter {
    /// Nearest texel.
    Nearest,
    /// Linear interpolation.
    Linear,
}

/// Zoom and pan of one slice view.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SliceZoom {
    /// Screen points per texel; 0 means "fit to the view".
    pub points_per_texel: f32,
    /// Texel coordinate (in-plane, continuous) at the view centre; None centres the slice.
    pub centre: Option<[f32; 2]>,
}

impl Default for SliceZoom {
    fn default() -> Self {
        Self {
            points_per_texel: 0.0,
            centre: None,
        }
    }
}

/// Which 3D rendering path to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RenderPath {
    /// View-aligned slices composited with blending.
    Slices,
    /// Ray marching in a compute shader.
    Compute,
}

/// 3D rendering settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RenderSettings {
    /// Rendering path.
    pub path: RenderPath,
    /// Slices (or steps) across the volume when still.
    pub slices: u32,
    /// Image size (longest side, pixels) when still.
    pub resolution: u32,
    /// Divide slices and resolution by this while dragging.
    pub drag_divisor: u32,
    /// Use pre-integrated transfer function tables.
    pub preintegrated: bool,
    /// Draw the volume's bounding box.
    pub bounding_box: bool,
    /// Quality as an error target in 8-bit steps, which picks `slices`
    /// (src/render/quality.rs); 0: `slices` as set by hand.
    pub quality_lsb: f32,
    /// What each ray computes (composite, MIP, iso-surface, ...).
    pub mode: crate::render::RenderMode,
    /// Iso-value, depth cue and lighting of the other modes.
    pub mode_params: crate::render::ModeParams,
    /// The drawn part of the box, as fractions per axis (None: all).
    pub clip: Option<[[f64; 3]; 2]>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            // The compute path: with the pipelines specialised it is 2× the
            // slicing path on lavapipe and 100× on an H100, where blending
            // is bound by the ROPs (README, Performance).
            path: RenderPath::Compute,
            slices: 128,
            resolution: 512,
            drag_divisor: 3,
            preintegrated: true,
            bounding_box: true,
            quality_lsb: 0.0,
            mode: crate::render::RenderMode::Composite,
            mode_params: crate::render::ModeParams::default(),
            clip: None,
        }
    }
}

/// All view state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewState {
    /// Crosshair voxel: each slice view shows the slice through it.
    pub crosshair: [u32; 3],
    /// Zoom/pan per slice view, indexed by [`Axis::index`].
    pub zoom: [SliceZoom; 3],
    /// The maximised view, if any.
    pub maximised: Option<ViewId>,
    /// How the views are arranged when none is maximised.
    pub layout: Layout,
    /// Channel isolation.
    pub channel: ChannelView,
    /// Grey/colour mapping.
    pub mapping: Mapping,
    /// Mark NaN, ±Inf and negative values.
    pub bad_value_overlay: bool,
    /// Draw direction arrows for vector volumes.
    pub arrows: bool,
    /// Magnification filter of the slice views (nearest is forced at high zoom).
    pub filter: Filter,
    /// Address mode per axis (x, y, z), used when tiling.
    pub address: [AddressMode; 3],
    /// How many times the slice is repeated along each in-plane axis (1 = once).
    pub tiles: u32,
    /// The 3D camera.
    pub camera: OrbitCamera,
    /// The transfer function.
    pub tf: TransferFunction,
    /// 3D rendering settings.
    pub render: RenderSettings,
    /// Show the histogram on a log scale.
    pub log_histogram: bool,
    /// The distance ruler on a slice view, with its line profile.
    pub ruler: Option<crate::session::ruler::Ruler>,
    /// The scene preview (the volume applied to geometry).
    pub scene: crate::session::scene_state::SceneState,
    /// How slice views of medical volumes put the patient's sides on screen.
    pub convention: crate::session::orientation::Convention,
}

impl Default for ViewState {
    fn default() -> Self {
        Self {
            crosshair: [0; 3],
            zoom: [SliceZoom::default(); 3],
            maximised: None,
            layout: Layout::Grid,
            channel: ChannelView::Rgba,
            mapping: Mapping::WindowLevel {
                window: 1.0,
                level: 0.5,
            },
            bad_value_overlay: true,
            arrows: true,
            filter: Filter::Nearest,
            address: [AddressMode::Clamp; 3],
            tiles: 1,
            camera: OrbitCamera::default(),
            tf: TransferFunction::default(),
            render: RenderSettings::default(),
            log_histogram: true,
            ruler: None,
            scene: Default::default(),
            convention: Default::default(),
        }
    }
}

impl ViewState {
    /// Fit the state to a newly loaded volume of `dims` with value range
    /// `[lo, hi]`: centre the crosshair when it falls outside, and reset the
    /// window when the range changed. A `colour` volume's slices show its
    /// stored colours; a window is one click away.
    pub fn fit_to(&mut self, dims: Dims, range: (f32, f32), same_file: bool, colour: bool) {
        let n = dims.to_array();
        let inside = (0..3).all(|a| self.crosshair[a] < n[a]);
        if !inside || !same_file {
            self.crosshair = n.map(|x| x / 2);
        }
        if !same_file {
            self.zoom = [SliceZoom::default(); 3];
            let (lo, hi) = range;
            let w = (hi - lo).max(f32::EPSILON);
            self.mapping = if colour {
                Mapping::Stored
            } else {
                Mapping::WindowLevel {
                    window: w,
                    level: lo + w / 2.0,
                }
            };
            self.tf.fit_range(lo, hi);
        }
    }

    /// Use the window the file names (DICOM's WindowCenter/Width) as the
    /// first window/level of a newly opened file.
    pub fn use_file_window(&mut self, window: Option<(f32, f32)>, same_file: bool) {
        if let (Some((level, width)), false) = (window, same_file) {
            self.mapping = Mapping::WindowLevel {
                window: width.max(f32::EPSILON),
                level,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn address_modes() {
        assert_eq!(AddressMode::Clamp.apply(-3, 4), 0);
        assert_eq!(AddressMode::Clamp.apply(9, 4), 3);
        assert_eq!(AddressMode::Repeat.apply(-1, 4), 3);
        assert_eq!(AddressMode::Repeat.apply(5, 4), 1);
        let m: Vec<u32> = (-4..8).map(|i| AddressMode::Mirror.apply(i, 4)).collect();
        assert_eq!(m, vec![3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0]);
    }

    #[test]
    fn fitting_centres_the_crosshair_on_a_new_file() {
        let mut s = ViewState {
            crosshair: [100, 2, 2],
            ..Default::default()
        };
        s.fit_to(Dims::new(8, 8, 8), (0.0, 2.0), true, false);
        assert_eq!(s.crosshair, [4, 4, 4]);
        s.crosshair = [1, 2, 3];
        s.fit_to(Dims::new(8, 8, 8), (0.0, 2.0), true, false);
        assert_eq!(s.crosshair, [1, 2, 3], "a reload keeps the crosshair");
        assert_eq!(
            s.mapping,
            Mapping::WindowLevel {
                window: 1.0,
                level: 0.5
            }
        );
        s.fit_to(Dims::new(8, 8, 8), (0.0, 2.0), false, false);
        assert_eq!(
            s.mapping,
            Mapping::WindowLevel {
                window: 2.0,
                level: 1.0
            }
        );
        // A colour volume is shown as stored, whatever its range.
        s.fit_to(Dims::new(8, 8, 8), (0.086, 0.259), false, true);
        assert_eq!(s.mapping, Mapping::Stored);
    }
}
