//! The texel formats a bake can be stored in.

use crate::volume::SampleType;

/// A texel format a bake can be stored in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TexelFormat {
    /// One channel, 8-bit unorm.
    R8,
    /// One channel, 16-bit unorm.
    R16,
    /// One channel, half float.
    R16f,
    /// One channel, single float.
    R32f,
    /// Four channels, 8-bit unorm.
    Rgba8,
    /// Four channels, half float.
    Rgba16f,
}

impl TexelFormat {
    /// Every format.
    pub const ALL: [TexelFormat; 6] = [
        TexelFormat::R8,
        TexelFormat::R16,
        TexelFormat::R16f,
        TexelFormat::R32f,
        TexelFormat::Rgba8,
        TexelFormat::Rgba16f,
    ];

    /// The command-line name (`rgba16f`).
    pub const fn name(self) -> &'static str {
        match self {
            TexelFormat::R8 => "r8",
            TexelFormat::R16 => "r16",
            TexelFormat::R16f => "r16f",
            TexelFormat::R32f => "r32f",
            TexelFormat::Rgba8 => "rgba8",
            TexelFormat::Rgba16f => "rgba16f",
        }
    }

    /// Parse a command-line name (case-insensitive).
    pub fn parse(s: &str) -> Option<TexelFormat> {
        let s = s.to_ascii_lowercase();
        TexelFormat::ALL.into_iter().find(|f| f.name() == s)
    }

    /// The stored sample type.
    pub const fn sample_type(self) -> SampleType {
        match self {
            TexelFormat::R8 | TexelFormat::Rgba8 => SampleType::U8,
            TexelFormat::R16 => SampleType::U16,
            TexelFormat::R16f | TexelFormat::Rgba16f => SampleType::F16,
            TexelFormat::R32f => SampleType::F32,
        }
    }

    /// Channels per texel.
    pub const fn channels(self) -> u8 {
        match self {
            TexelFormat::Rgba8 | TexelFormat::Rgba16f => 4,
            _ => 1,
        }
    }
}

impl std::fmt::Display for TexelFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
