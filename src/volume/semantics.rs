//! What the channels mean, and block-compressed data kept for the GPU.

use serde::{Deserialize, Serialize};

/// How a volume's channels are to be read. Loaders set a default from the
/// channel count; the user can override it (a DDS cannot say it holds bx2
/// light vectors).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChannelSemantics {
    /// Independent scalar channels (density, distance, attenuation...).
    Scalar,
    /// RGB colour with opacity in A (or luminance-alpha for two channels).
    ColourOpacity,
    /// A unit vector stored biased in RGB, v = 2c − 1 (the chapter's `_bx2`),
    /// with attenuation in A when present.
    Bx2Vector,
    /// A vector stored as snorm in RGB, v = c, attenuation in A if present.
    SnormVector,
}

impl ChannelSemantics {
    /// The loaders' default: scalars for 1-2 channels, colour for 3-4.
    pub fn default_for(channels: u8) -> Self {
        if channels >= 3 {
            Self::ColourOpacity
        } else {
            Self::Scalar
        }
    }

    /// Decode a stored RGB triple (as read by a shader) to a vector.
    pub fn decode_vector(self, rgb: [f32; 3]) -> [f32; 3] {
        match self {
            Self::Bx2Vector => rgb.map(|c| 2.0 * c - 1.0),
            _ => rgb,
        }
    }
}

/// One channel's display as a file names it: microscopy files give each
/// channel a name (the stain or fluorophore), a colour and a window.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChannelDisplay {
    /// "DAPI", "GFP"...
    pub name: Option<String>,
    /// sRGB-encoded colour, each in [0, 1].
    pub colour: Option<[f32; 3]>,
    /// (value shown black, value at full colour), in the file's values.
    pub window: Option<[f64; 2]>,
}

/// A block-compression format (Direct3D BC1-BC7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BcFormat {
    /// DXT1: RGB(A) 4 bpp.
    Bc1 {
        /// sRGB-encoded colour.
        srgb: bool,
    },
    /// DXT2/3: RGB + explicit 4-bit alpha.
    Bc2 {
        /// sRGB-encoded colour.
        srgb: bool,
    },
    /// DXT4/5: RGB + interpolated alpha.
    Bc3 {
        /// sRGB-encoded colour.
        srgb: bool,
    },
    /// One channel (ATI1).
    Bc4 {
        /// snorm rather than unorm.
        signed: bool,
    },
    /// Two channels (ATI2).
    Bc5 {
        /// snorm rather than unorm.
        signed: bool,
    },
    /// HDR RGB half floats.
    Bc6h {
        /// signed half floats rather than unsigned.
        signed: bool,
    },
    /// High-quality RGBA.
    Bc7 {
        /// sRGB-encoded colour.
        srgb: bool,
    },
}

impl BcFormat {
    /// Bytes per 4×4 block.
    pub const fn block_bytes(self) -> usize {
        match self {
            Self::Bc1 { .. } | Self::Bc4 { .. } => 8,
            _ => 16,
        }
    }

    /// Channels after decoding.
    pub const fn channels(self) -> u8 {
        match self {
            Self::Bc4 { .. } => 1,
            Self::Bc5 { .. } => 2,
            Self::Bc6h { .. } => 3,
            _ => 4,
        }
    }

    /// Bytes for one w×h slice of blocks (rounded up to whole blocks).
    pub fn slice_bytes(self, w: u32, h: u32) -> Option<usize> {
        (w.div_ceil(4) as usize)
            .checked_mul(h.div_ceil(4) as usize)?
            .checked_mul(self.block_bytes())
    }

    /// A short name ("BC1", "BC6H_SF16"...).
    pub fn name(self) -> String {
        match self {
            Self::Bc1 { srgb } => format!("BC1{}", if srgb { "_SRGB" } else { "" }),
            Self::Bc2 { srgb } => format!("BC2{}", if srgb { "_SRGB" } else { "" }),
            Self::Bc3 { srgb } => format!("BC3{}", if srgb { "_SRGB" } else { "" }),
            Self::Bc4 { signed } => format!("BC4_{}", if signed { "SNORM" } else { "UNORM" }),
            Self::Bc5 { signed } => format!("BC5_{}", if signed { "SNORM" } else { "UNORM" }),
            Self::Bc6h { signed } => format!("BC6H_{}", if signed { "SF16" } else { "UF16" }),
            Self::Bc7 { srgb } => format!("BC7{}", if srgb { "_SRGB" } else { "" }),
        }
    }
}

/// The original compressed blocks, one buffer per mip level, each holding
/// `depth` slices of blocks back to back (Direct3D's and KTX2's layout).
#[derive(Debug, Clone, PartialEq)]
pub struct Compressed {
    /// Block format.
    pub format: BcFormat,
    /// Level 0 first.
    pub levels: Vec<Vec<u8>>,
}

impl Compressed {
    /// Bytes held.
    pub fn byte_len(&self) -> usize {
        self.levels.iter().map(Vec::len).sum()
    }
}
