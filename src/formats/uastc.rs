//! UASTC (Binomial's universal 4×4 block format, KTX2 colour model 166),
//! decoded to RGBA8. UASTC's 19 block modes are specified only by Binomial's
//! code, so volscope does not reimplement them: basis-universal's transcoder
//! (the `basis-universal` crate, bindings to that C++) turns each slice into
//! ASTC 4×4, which UASTC is designed to reach without loss, and volscope's
//! own ASTC decoder (checked against astcenc) decodes that. The crate's
//! direct RGBA32 path crashes in its C++ on 3D slices, so it is not used.
//! Each z slice of a 3D texture is a 2D grid of blocks.

use super::astc::{self, Footprint};
use super::{FormatError, Result};
use crate::volume::{Dims, Samples};
use basis_universal::transcoding::{
    DecodeFlags, LowLevelUastcTranscoder, SliceParametersUastc, TranscoderBlockFormat,
};

const ASTC_4X4: Footprint = Footprint {
    block: [4, 4, 1],
    srgb: false,
    hdr: false,
};

/// Bytes of one level of `dims`: 16 per 4×4 block per slice.
pub fn level_bytes(dims: Dims) -> Option<u64> {
    (dims.w as u64)
        .div_ceil(4)
        .checked_mul((dims.h as u64).div_ceil(4))?
        .checked_mul(dims.d as u64)?
        .checked_mul(16)
}

/// Decode one level of UASTC blocks to RGBA8, x fastest.
pub fn decode(bytes: &[u8], dims: Dims) -> Result<Samples> {
    let (bx, by) = (dims.w.div_ceil(4), dims.h.div_ceil(4));
    let slice = bx as usize * by as usize * 16;
    let t = LowLevelUastcTranscoder::new();
    let mut out = Vec::with_capacity(dims.voxel_count().unwrap_or(0) * 4);
    for (z, blocks) in bytes.chunks_exact(slice).enumerate() {
        let p = SliceParametersUastc {
            num_blocks_x: bx,
            num_blocks_y: by,
            has_alpha: true,
            original_width: dims.w,
            original_height: dims.h,
        };
        let astc_blocks = t
            .transcode_slice(
                blocks,
                p,
                DecodeFlags::empty(),
                TranscoderBlockFormat::ASTC_4x4,
            )
            .map_err(|e| {
                FormatError::invalid(format!("UASTC slice {z} does not transcode: {e:?}"))
            })?;
        if astc_blocks.len() != slice {
            return Err(FormatError::invalid(format!(
                "UASTC slice {z} transcoded to {} bytes of ASTC, not {slice}",
                astc_blocks.len()
            )));
        }
        let Samples::U8(rgba) = astc::decode(ASTC_4X4, &astc_blocks, Dims::new(dims.w, dims.h, 1))
        else {
            return Err(FormatError::invalid("ASTC 4x4 decodes to RGBA8"));
        };
        out.extend_from_slice(&rgba);
    }
    Ok(Samples::U8(out.into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Khronos conformance suite's UASTC volume (where the shared
    /// corpus is present) decodes to a non-flat RGBA8 volume of the right
    /// size; its pixels are the ASTC decoder's, which tests/data/astc
    /// checks bit for bit against astcenc.
    #[test]
    fn the_conformance_uastc_volume_decodes() {
        let path = std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/data/real/ktx2/khronos-cts/uastc_zlib_3d_8x8x2.ktx2"
        ));
        if !path.exists() {
            eprintln!(
                "skipping: {} is absent (the shared corpus lives outside a user checkout)",
                path.display()
            );
            return;
        }
        let v = crate::formats::load(path, &Default::default()).unwrap();
        assert_eq!((v.dims(), v.channels), (Dims::new(8, 8, 2), 4));
        let Samples::U8(px) = v.data() else {
            panic!("RGBA8 expected")
        };
        assert!(px.iter().any(|&x| x != px[0]), "the volume is not flat");
    }

    /// Random bytes as UASTC: the C++ transcoder must refuse or decode
    /// them, never crash (a hostile file reaches it with any bytes).
    #[test]
    fn random_blocks_never_crash_the_transcoder() {
        for n in 0..300u32 {
            let junk = crate::formats::dds::tests::samples(
                crate::volume::SampleType::U8,
                32 * (1 + n as usize % 3),
                n,
            );
            let junk = junk.as_bytes();
            let d = Dims::new(8, 4 * (1 + n % 3), 1);
            assert_eq!(level_bytes(d), Some(junk.len() as u64));
            let _ = decode(junk, d);
        }
    }
}
