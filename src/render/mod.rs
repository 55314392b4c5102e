//! The GPU renderer (wgpu only): device setup, volume textures, the
//! view-aligned slicer (raster path), the same slices marched per pixel in a
//! compute shader (compute path), orthogonal planes, readback, and an f64 CPU
//! implementation of the same algorithm that the tests hold the GPU to.
//!
//! It must never import `egui` or any window code: the CLI, the tests and
//! the GUI all render offscreen into a `wgpu::TextureView` through one code
//! path. Long-lived state ([`VolumeRenderer`], [`PlaneRenderer`]) owns the
//! pipelines and is built once per device; each frame passes small values
//! ([`RenderSettings`], [`camera::Camera`]).
//!
//! World space here is the volume's box centred on the origin, measured in
//! reference voxels (the smallest voxel spacing): the box spans
//! `dims · spacing / min(spacing)`. Transfer-function extinction is per
//! reference voxel, so optical depth is τ times a world distance.
//!
//! Pixel conventions: row 0 of every image is the top; camera azimuth 0,
//! elevation 0 looks down −z with +y up and +x to the right.

pub mod brick_bounds;
mod brick_ranges;
pub mod brick_source;
pub mod bricks;
pub mod chunks;
/// The camera, shared with the reference (it lives in [`crate::view`]).
pub mod camera {
    pub use crate::view::camera::*;
}
pub mod context;
pub mod cpu_slicer;
pub mod fog_pass;
mod frame_bricks;
pub mod mix;
pub mod mode;
mod page_layout;
pub mod paging;
pub mod pipelines;
pub mod plane;
pub mod probe;
pub mod promote;
pub mod quality;
pub mod readback;
pub mod recover;
pub mod renderer;
pub mod resample;
pub mod residency;
pub mod scene_pass;
pub mod slicer;
pub mod staging;
pub mod table_read;
pub mod tables;
pub mod texels;
pub mod timing;
pub mod uniforms;
pub mod upload;
pub mod wgsl;

pub use camera::Camera;
pub use context::{Caps, ContextOptions, GpuContext};
pub use mix::ChannelMix;
pub use mode::{Light, ModeParams, RenderMode};
pub use plane::{PlaneRenderer, PlaneSettings, PlaneView};
pub use readback::{read_target, Target};
pub use recover::Resilient;
pub use renderer::{Scene, TargetView, VolumeRenderer};
pub use tables::TfTextures;
pub use upload::{PreparedVolume, UploadOptions, VolumeTexture};

use serde::{Deserialize, Serialize};

/// Why the renderer could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter matched.
    #[error("{0}")]
    NoAdapter(String),
    /// The adapter refused to make a device.
    #[error("could not open the GPU device: {0}")]
    NoDevice(String),
    /// wgpu reported a validation, out-of-memory or internal error.
    #[error("GPU error while {what}: {message}")]
    Gpu {
        /// What was being done ("uploading the volume").
        what: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// Reading a frame back from the GPU failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// The request cannot be met on this device or with these settings.
    #[error("{0}")]
    Unsupported(String),
    /// A setting is out of range.
    #[error("{0}")]
    Invalid(String),
    /// The GPU device was lost (driver reset, device removed or destroyed):
    /// everything on it is gone and must be created again on a new device.
    #[error("the GPU device was lost ({0}); its resources must be created again")]
    DeviceLost(String),
}

/// Which implementation draws the volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RenderPath {
    /// View-aligned slice polygons, blended back to front by the ROP.
    #[default]
    Raster,
    /// A compute shader marching each pixel through the same slice planes.
    Compute,
}

/// How a slab between slices is classified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Classify {
    /// Sample, then look the value up in the 1D table.
    #[default]
    Post,
    /// Front and back samples one slab apart, looked up in the 2D
    /// pre-integration table.
    Preint,
}

/// Texture filtering of the volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Filter {
    /// Nearest voxel.
    Nearest,
    /// Trilinear within level 0.
    #[default]
    Trilinear,
    /// Trilinear between two mip levels picked from the pixel footprint.
    Quadrilinear,
}

pub use crate::view::address::Address;

/// The sampler's address mode of `a` (mirror-once clamps; its shaders take
/// |t|).
pub fn address_mode(a: Address) -> wgpu::AddressMode {
    match a {
        Address::Clamp | Address::MirrorOnce => wgpu::AddressMode::ClampToEdge,
        Address::Repeat => wgpu::AddressMode::Repeat,
        Address::Mirror => wgpu::AddressMode::MirrorRepeat,
    }
}

/// Which value of a voxel the transfer function sees, or how the channels
/// are shown when no transfer function applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ChannelMode {
    /// Channel 0.
    #[default]
    R,
    /// Channel 1.
    G,
    /// Channel 2.
    B,
    /// Channel 3.
    A,
    /// Rec. 709 luminance of RGB.
    Luminance,
    /// RGB colour with opacity per voxel in A, premultiplied before
    /// interpolation.
    Rgba,
    /// A unit vector stored biased (v = 2c − 1), coloured by |direction|;
    /// opacity through the transfer function of A (4 channels) or |v|.
    Bx2,
    /// A vector stored as is (snorm), shown like [`ChannelMode::Bx2`].
    Vector,
    /// Each channel in its own colour through its own window, added
    /// ([`mix`]); the transfer function gives each channel's opacity.
    Mix,
}

impl ChannelMode {
    /// The code the shaders switch on (keep in sync with
    /// shaders/volume_common.wgsl).
    pub fn code(self) -> u32 {
        match self {
            Self::R => 0,
            Self::G => 1,
            Self::B => 2,
            Self::A => 3,
            Self::Luminance => 4,
            Self::Rgba => 5,
            Self::Bx2 => 6,
            Self::Vector => 7,
            Self::Mix => 8,
        }
    }

    /// True when a scalar goes through the transfer function (and so
    /// pre-integration applies).
    pub fn is_scalar(self) -> bool {
        self.code() <= 4
    }

    /// The mode a volume's semantics suggest: scalar channels (two to
    /// four) that the file gives colours are shown in them.
    pub fn default_for(v: &crate::volume::Volume) -> Self {
        use crate::volume::ChannelSemantics as S;
        let coloured = v.channel_display.iter().any(|d| d.colour.is_some());
        if v.semantics == S::Scalar && v.channels >= 2 && coloured {
            return Self::Mix;
        }
        match v.semantics {
            S::Scalar => Self::R,
            S::ColourOpacity if v.channels == 4 => Self::Rgba,
            S::ColourOpacity => Self::Luminance,
            S::Bx2Vector => Self::Bx2,
            S::SnormVector => Self::Vector,
        }
    }
}

/// Offscreen target format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TargetFormat {
    /// 8-bit unorm: quantizes every blend step; only on request.
    Rgba8,
    /// Half float (the default; blendable everywhere).
    #[default]
    Rgba16f,
    /// Single float; blending needs FLOAT32_BLENDABLE.
    Rgba32f,
}

impl TargetFormat {
    /// The wgpu format.
    pub fn wgpu(self) -> wgpu::TextureFormat {
        match self {
            Self::Rgba8 => wgpu::TextureFormat::Rgba8Unorm,
            Self::Rgba16f => wgpu::TextureFormat::Rgba16Float,
            Self::Rgba32f => wgpu::TextureFormat::Rgba32Float,
        }
    }

    /// The WGSL storage-texture format name.
    pub fn wgsl(self) -> &'static str {
        match self {
            Self::Rgba8 => "rgba8unorm",
            Self::Rgba16f => "rgba16float",
            Self::Rgba32f => "rgba32float",
        }
    }

    /// All formats, for pipeline creation.
    pub const ALL: [TargetFormat; 3] = [Self::Rgba8, Self::Rgba16f, Self::Rgba32f];
}

/// Everything about one volume frame except the camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RenderSettings {
    /// Raster or compute.
    pub path: RenderPath,
    /// Post-classification or pre-integration.
    pub classify: Classify,
    /// Volume filtering.
    pub filter: Filter,
    /// Address mode per axis (x, y, z).
    pub address: [Address; 3],
    /// Show texture space over [−N, N] on every axis (0: just [0, 1]).
    pub tile: u32,
    /// Which channel or channel interpretation.
    pub channel: ChannelMode,
    /// Slice spacing along the view direction, in reference voxels.
    pub spacing: f64,
    /// When set, spread this many slices over the box's depth instead.
    pub slices: Option<u32>,
    /// Compute path: stop a ray once its opacity reaches this (≥ 1: never).
    /// The colour missed is at most (1 − threshold) × the brightest emission.
    pub termination: f32,
    /// Compute path: skip bricks that the transfer function makes empty,
    /// and in MIP and MinIP those that cannot change a ray's maximum or
    /// minimum. Neither changes the image; off, every sample is taken.
    pub skip_empty: bool,
    /// What each ray computes (composite, a projection, an iso-surface).
    #[serde(default)]
    pub mode: RenderMode,
    /// The iso-value, depth cue and lighting of the other modes.
    #[serde(default)]
    pub params: ModeParams,
    /// Draw only this part of the box: (low, high) corners as fractions of
    /// the box on each axis (a thick slab for MinIP of the airways, a crop
    /// to one vessel for MIP). None: the whole box.
    #[serde(default)]
    pub clip: Option<[[f64; 3]; 2]>,
    /// The channels' colours and windows of [`ChannelMode::Mix`].
    #[serde(default)]
    pub mix: ChannelMix,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            path: RenderPath::Raster,
            classify: Classify::Post,
            filter: Filter::Trilinear,
            address: [Address::Clamp; 3],
            tile: 0,
            channel: ChannelMode::R,
            spacing: 0.5,
            slices: None,
            termination: 1.0,
            skip_empty: true,
            mode: RenderMode::Composite,
            params: ModeParams::default(),
            clip: None,
            mix: ChannelMix::default(),
        }
    }
}

/// The most slices one frame draws; more than enough for 8192³ at Δ = 0.5.
pub const MAX_SLICES: u32 = 1 << 15;
