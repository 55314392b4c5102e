//! The DDS header (124 bytes after the magic) and the optional DX10
//! extension (20 bytes), read and written by hand so that every field, even
//! an unknown DXGI number, reaches the error messages.

use crate::formats::{FormatError, Result};

/// File signature.
pub const MAGIC: &[u8; 4] = b"DDS ";
/// Bytes of magic + header.
pub const LEGACY_LEN: usize = 4 + 124;
/// Bytes of magic + header + DX10 header.
pub const DX10_LEN: usize = LEGACY_LEN + 20;

/// `dwFlags` bits.
pub mod flags {
    /// Required.
    pub const CAPS: u32 = 0x1;
    /// Required.
    pub const HEIGHT: u32 = 0x2;
    /// Required.
    pub const WIDTH: u32 = 0x4;
    /// Pitch given (uncompressed).
    pub const PITCH: u32 = 0x8;
    /// Required.
    pub const PIXELFORMAT: u32 = 0x1000;
    /// Mip count given.
    pub const MIPMAPCOUNT: u32 = 0x20000;
    /// Linear size given (compressed).
    pub const LINEARSIZE: u32 = 0x80000;
    /// Depth given (volume).
    pub const DEPTH: u32 = 0x800000;
}

/// `ddspf.dwFlags` bits.
pub mod pf {
    /// Alpha mask valid.
    pub const ALPHAPIXELS: u32 = 0x1;
    /// Alpha-only data.
    pub const ALPHA: u32 = 0x2;
    /// FourCC valid.
    pub const FOURCC: u32 = 0x4;
    /// RGB masks valid.
    pub const RGB: u32 = 0x40;
    /// YUV data.
    pub const YUV: u32 = 0x200;
    /// Luminance in the red mask.
    pub const LUMINANCE: u32 = 0x20000;
    /// Signed bump-map data (V8U8, Q8W8V8U8...).
    pub const BUMPDUDV: u32 = 0x80000;
}

/// `dwCaps` bits.
pub mod caps {
    /// More than one surface (mips, volume, cube).
    pub const COMPLEX: u32 = 0x8;
    /// Required.
    pub const TEXTURE: u32 = 0x1000;
    /// Has mips.
    pub const MIPMAP: u32 = 0x400000;
}

/// `dwCaps2` bits.
pub mod caps2 {
    /// Cube map.
    pub const CUBEMAP: u32 = 0x200;
    /// The six face bits, +X first.
    pub const CUBEMAP_FACES: u32 = 0xFC00;
    /// Volume texture.
    pub const VOLUME: u32 = 0x200000;
}

/// DX10 `resourceDimension` values.
pub mod dim {
    /// 1D texture.
    pub const TEXTURE1D: u32 = 2;
    /// 2D texture (or cube).
    pub const TEXTURE2D: u32 = 3;
    /// 3D texture.
    pub const TEXTURE3D: u32 = 4;
}

/// DX10 `miscFlag` bit for cube maps.
pub const MISC_TEXTURECUBE: u32 = 0x4;

/// The legacy pixel format block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PixelFormat {
    /// `dwFlags` (see [`pf`]).
    pub flags: u32,
    /// FourCC code, as four bytes in file order.
    pub fourcc: [u8; 4],
    /// Bits per pixel for masked formats.
    pub bits: u32,
    /// R, G, B, A masks.
    pub masks: [u32; 4],
}

/// The DX10 extension header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dx10 {
    /// DXGI_FORMAT number.
    pub format: u32,
    /// Resource dimension (see [`dim`]).
    pub dimension: u32,
    /// Misc flags (cube bit).
    pub misc: u32,
    /// Array size (1 for a single texture).
    pub array_size: u32,
    /// Alpha mode in the low 3 bits.
    pub misc2: u32,
}

/// A parsed header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// `dwFlags` (see [`flags`]).
    pub flags: u32,
    /// Height in texels.
    pub height: u32,
    /// Width in texels.
    pub width: u32,
    /// Pitch or linear size, as written (not relied on).
    pub pitch: u32,
    /// Depth of a volume.
    pub depth: u32,
    /// Mip count as written (0 and 1 both mean one level).
    pub mip_count: u32,
    /// Legacy pixel format.
    pub pf: PixelFormat,
    /// `dwCaps`.
    pub caps: u32,
    /// `dwCaps2`.
    pub caps2: u32,
    /// The DX10 extension, when the FourCC is "DX10".
    pub dx10: Option<Dx10>,
}

fn u32_at(b: &[u8], off: usize) -> u32 {
    u32::from_le_bytes([b[off], b[off + 1], b[off + 2], b[off + 3]])
}

impl Header {
    /// Parse the headers at the start of `b`; returns the header and the
    /// offset of the first data byte.
    pub fn parse(b: &[u8]) -> Result<(Header, usize)> {
        if !b.starts_with(MAGIC) {
            return Err(FormatError::Incompatible("DDS"));
        }
        if b.len() < LEGACY_LEN {
            return Err(FormatError::Truncated {
                what: "DDS header".into(),
                expected: LEGACY_LEN as u64,
                actual: b.len() as u64,
            });
        }
        // Some writers leave the size fields 0 (Magnum's zero-fields
        // fixtures, which Magnum and D3DX read); any other value is damage.
        let size = u32_at(b, 4);
        if size != 124 && size != 0 {
            return Err(FormatError::invalid(format!(
                "DDS header size is {size}, not 124: the file is damaged"
            )));
        }
        let pf_size = u32_at(b, 76);
        if pf_size != 32 && pf_size != 0 {
            return Err(FormatError::invalid(format!(
                "DDS pixel format size is {pf_size}, not 32: the file is damaged"
            )));
        }
        let pf = PixelFormat {
            flags: u32_at(b, 80),
            fourcc: [b[84], b[85], b[86], b[87]],
            bits: u32_at(b, 88),
            masks: [u32_at(b, 92), u32_at(b, 96), u32_at(b, 100), u32_at(b, 104)],
        };
        let mut h = Header {
            flags: u32_at(b, 8),
            height: u32_at(b, 12),
            width: u32_at(b, 16),
            pitch: u32_at(b, 20),
            depth: u32_at(b, 24),
            mip_count: u32_at(b, 28),
            pf,
            caps: u32_at(b, 108),
            caps2: u32_at(b, 112),
            dx10: None,
        };
        if pf.flags & pf::FOURCC != 0 && &pf.fourcc == b"DX10" {
            if b.len() < DX10_LEN {
                return Err(FormatError::Truncated {
                    what: "DDS DX10 header".into(),
                    expected: DX10_LEN as u64,
                    actual: b.len() as u64,
                });
            }
            h.dx10 = Some(Dx10 {
                format: u32_at(b, 128),
                dimension: u32_at(b, 132),
                misc: u32_at(b, 136),
                array_size: u32_at(b, 140),
                misc2: u32_at(b, 144),
            });
            return Ok((h, DX10_LEN));
        }
        Ok((h, LEGACY_LEN))
    }

    /// Append magic and headers to `out`.
    pub fn write(&self, out: &mut Vec<u8>) {
        let mut put = |v: u32| out.extend_from_slice(&v.to_le_bytes());
        put(u32::from_le_bytes(*MAGIC));
        put(124);
        put(self.flags);
        put(self.height);
        put(self.width);
        put(self.pitch);
        put(self.depth);
        put(self.mip_count);
        for _ in 0..11 {
            put(0);
        }
        put(32);
        put(self.pf.flags);
        put(u32::from_le_bytes(self.pf.fourcc));
        put(self.pf.bits);
        for m in self.pf.masks {
            put(m);
        }
        put(self.caps);
        put(self.caps2);
        put(0);
        put(0);
        put(0);
        if let Some(d) = self.dx10 {
            put(d.format);
            put(d.dimension);
            put(d.misc);
            put(d.array_size);
            put(d.misc2);
        }
    }
}
