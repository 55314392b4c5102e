//! Volume upload: choose a texture format for each sample type and channel
//! count, convert on the CPU where the device lacks a format, build mips,
//! shrink volumes over the 3D texture limit, and upload.
//!
//! [`PreparedVolume`] is the CPU side: the exact texel bytes the GPU gets.
//! The CPU reference renderer reads them back through
//! [`PreparedVolume::texels_f32`], so both sides see identical values.
//!
//! | samples            | texture (1, 2, 3→4 padded, 4 channels)            |
//! |--------------------|---------------------------------------------------|
//! | u8 unorm           | R8Unorm / Rg8Unorm / Rgba8Unorm                   |
//! | i8 snorm           | R8Snorm / …                                       |
//! | u16 unorm          | R16Unorm with TEXTURE_FORMAT_16BIT_NORM, else float |
//! | i16 snorm          | R16Snorm with the feature, else float             |
//! | integers, not normalized (CT) | float of the value                     |
//! | f16                | R16Float / …                                      |
//! | f32                | R32Float with FLOAT32_FILTERABLE, else R16Float    |
//! | RGBA colour mode   | premultiplied on the CPU, Rgba16Float (Rgba32Float for f32) |
//! | BC1-7 (kept blocks)| the BC format, with TEXTURE_COMPRESSION_BC(_SLICED_3D) |
//!
//! "float" is R32Float where filterable, else R16Float. Padding a third
//! channel to four sets alpha to 1.

use super::texels::TexelEncoder;
use super::RenderError;
use crate::volume::{BcFormat, Dims};

#[path = "upload_encoding.rs"]
mod encoding;
#[path = "upload_levels.rs"]
mod levels;
#[path = "upload_over_limit.rs"]
mod over_limit;
#[path = "upload_prepare.rs"]
mod prepare;
#[path = "volume_texture.rs"]
mod volume_texture;

pub use volume_texture::VolumeTexture;

/// What the upload should provide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UploadOptions {
    /// A mip chain is needed (quadrilinear filtering): the file's, or one
    /// built on the CPU when the file has none.
    pub mips: bool,
    /// Premultiply RGB by A before upload (colour+opacity mode), decoding
    /// sRGB first when the volume is sRGB.
    pub premultiply: bool,
    /// Upload kept BC blocks directly when the device can sample 3D BC.
    pub use_bc: bool,
}

/// The CPU side of a volume texture: format and the bytes of every level.
#[derive(Debug, Clone)]
pub struct PreparedVolume {
    /// Texture format.
    pub format: wgpu::TextureFormat,
    /// Level-0 texture size (smaller than the volume when shrunk to fit).
    pub dims: Dims,
    /// The volume's own level-0 size.
    pub source_dims: Dims,
    /// Channels in the texture (1, 2 or 4).
    pub channels: u8,
    /// Channels in the volume.
    pub source_channels: u8,
    /// Texel bytes of each level, level 0 first.
    pub levels: Vec<Vec<u8>>,
    /// RGB was premultiplied by A before upload.
    pub premultiplied: bool,
    /// Set when the levels are BC blocks.
    pub bc: Option<BcFormat>,
    /// Conversions made and why (shown as warnings).
    pub notes: Vec<String>,
    /// A volume past the 3D limit or the GPU budget at full resolution:
    /// its levels, cut into chunks ([`super::chunks`]) or streamed through
    /// a brick pool ([`super::paging`]); `levels` then holds a copy
    /// downsampled to fit for the passes that read one texture.
    pub full: Option<FullRes>,
    /// How samples become texels (None for BC data).
    pub texels: Option<TexelEncoder>,
    /// Level 0 is the volume's own sample bytes, left there: `levels[0]`
    /// is empty and [`Self::upload_from`] reads the volume (a 1 GiB volume
    /// is then 1 GiB in memory, not 2).
    pub level0_in_source: bool,
}

/// The full-resolution levels of a volume that one texture cannot hold.
#[derive(Debug, Clone)]
pub struct FullRes {
    /// How they reach the GPU.
    pub layout: FullLayout,
    /// Level 0 first, in the texture format, x fastest.
    pub levels: Arc<Vec<Vec<u8>>>,
    /// `levels[0]` is empty: chunks are uploaded from the volume's own
    /// bytes, and the pool encodes level-0 bricks from the volume it
    /// shares ([`VolumeTexture::new_shared`]) when it streams them.
    pub level0_in_source: bool,
}

/// Chunks (all on the GPU) or pages (streamed within a budget).
#[derive(Debug, Clone)]
pub enum FullLayout {
    /// Several textures of the limit's size.
    Chunks(ChunkLayout),
    /// A brick pool and a page table.
    Pages(PageLayout),
}

use super::chunks::{ChunkLayout, ChunkTextures};
use super::paging::{PageLayout, PagedVolume, StreamConfig};
pub use crate::view::world_half_extent;
use std::sync::Arc;

/// Bricks of the level a store's pool pins: the first image waits for
/// all of them, so it is a coarse level (64 bricks of 32³ are 128³) even
/// when the budget could hold level 0 whole, and the view refines from
/// there as finer bricks arrive.
const STREAMED_PIN: usize = 64;

fn bc_wgpu(f: BcFormat) -> wgpu::TextureFormat {
    use wgpu::TextureFormat as F;
    match f {
        BcFormat::Bc1 { .. } => F::Bc1RgbaUnorm,
        BcFormat::Bc2 { .. } => F::Bc2RgbaUnorm,
        BcFormat::Bc3 { .. } => F::Bc3RgbaUnorm,
        BcFormat::Bc4 { signed: false } => F::Bc4RUnorm,
        BcFormat::Bc4 { signed: true } => F::Bc4RSnorm,
        BcFormat::Bc5 { signed: false } => F::Bc5RgUnorm,
        BcFormat::Bc5 { signed: true } => F::Bc5RgSnorm,
        BcFormat::Bc6h { signed: false } => F::Bc6hRgbUfloat,
        BcFormat::Bc6h { signed: true } => F::Bc6hRgbFloat,
        BcFormat::Bc7 { .. } => F::Bc7RgbaUnorm,
    }
}

/// A prepared volume whose level 0 was left in the volume, used without it.
fn level0_missing() -> RenderError {
    RenderError::Invalid(
        "level 0 was left in the volume, and no volume was given to read it from".into(),
    )
}

/// Chunk textures a device can bind beside the volume pass's own three
/// sampled textures (volume, table, pre-integration table), at most 64 so
/// the chunked shader's switch stays small.
pub fn max_chunks(limits: &wgpu::Limits) -> usize {
    (limits.max_sampled_textures_per_shader_stage as usize)
        .saturating_sub(3)
        .min(64)
}

#[cfg(test)]
#[path = "upload_tests.rs"]
mod tests;
