//! Headerless raw voxels. The layout comes from `--dims/--type/--channels/
//! --endian`, or from the widespread name convention
//! `name_WxHxD_type.raw` (`bonsai_256x256x256_uint8.raw`), as used by the
//! open scivis datasets. The file size must match exactly.

use super::{io, options::parse_dims, FormatError, LoadOptions, Loader, RawLayout, Result};
use crate::volume::{Dims, Grid, SampleType, Samples, Volume};
use std::path::Path;

/// Reader for `.raw` files.
pub struct RawLoader;

impl Loader for RawLoader {
    fn name(&self) -> &'static str {
        "raw"
    }
    fn sniff(&self, _head: &[u8]) -> bool {
        false
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("raw") || e.eq_ignore_ascii_case("bin"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let layout = match opts.raw {
            Some(l) => l,
            None => layout_from_name(path).ok_or_else(|| {
                FormatError::invalid(
                    "raw file without a layout: name it name_WxHxD_type.raw or give --dims and --type",
                )
            })?,
        };
        load_raw(path, &layout, opts)
    }
}

/// Read raw voxels with a known layout.
pub fn load_raw(path: &Path, l: &RawLayout, opts: &LoadOptions) -> Result<Volume> {
    if !(1..=4).contains(&l.channels) {
        return Err(FormatError::invalid(format!(
            "{} channels: raw takes 1 to 4",
            l.channels
        )));
    }
    let what = || format!("{} {}x{}", l.dims, l.channels, l.sample_type);
    if l.dims.w == 0 || l.dims.h == 0 || l.dims.d == 0 {
        return Err(FormatError::invalid(format!(
            "dims {} have a zero axis",
            l.dims
        )));
    }
    let need = opts.check_size(what, l.dims.byte_count(l.channels, l.sample_type.size()))?;
    let bytes = io::map_file(path)?;
    let have = bytes.len() as u64;
    if have != need {
        return Err(if have < need {
            FormatError::Truncated {
                what: what(),
                expected: need,
                actual: have,
            }
        } else {
            FormatError::invalid(format!(
                "{} needs {need} bytes but the file has {have}: check --dims, --type and --channels",
                what()
            ))
        });
    }
    let samples = Samples::from_bytes(l.sample_type, &bytes, l.big_endian);
    let mut v = Volume::with_levels(Grid::unit(l.dims), l.channels, vec![samples])?;
    v.normalized = !l.sample_type.is_float();
    v.format = "raw".into();
    Ok(v)
}

/// Parse `name_WxHxD_type.raw`; the type token may be any name
/// [`SampleType::parse`] takes (`uint8`, `uint16`, `int16`, `float32`...).
pub fn layout_from_name(path: &Path) -> Option<RawLayout> {
    let stem = path.file_stem()?.to_str()?;
    let parts: Vec<&str> = stem.split('_').collect();
    let pos = parts.iter().rposition(|p| {
        parse_dims(p).is_some_and(|d| p.matches(['x', 'X']).count() == 2 && d.d > 0)
    })?;
    let dims = parse_dims(parts[pos])?;
    let sample_type = parts.get(pos + 1).and_then(|t| SampleType::parse(t))?;
    Some(RawLayout {
        dims,
        sample_type,
        channels: 1,
        big_endian: false,
    })
}

/// The conventional file name for a volume: `stem_WxHxD_type.raw`.
pub fn convention_name(stem: &str, dims: Dims, ty: SampleType) -> String {
    let t = match ty {
        SampleType::U8 => "uint8",
        SampleType::I8 => "int8",
        SampleType::U16 => "uint16",
        SampleType::I16 => "int16",
        SampleType::F16 => "float16",
        SampleType::F32 => "float32",
    };
    format!("{stem}_{}x{}x{}_{t}.raw", dims.w, dims.h, dims.d)
}

/// Bare voxels, x fastest, little-endian, level 0 only.
pub fn encode(v: &Volume) -> Vec<u8> {
    v.data().as_bytes().to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn name_convention() {
        let l = layout_from_name(Path::new("/x/bonsai_256x256x256_uint8.raw")).unwrap();
        assert_eq!(l.dims, Dims::new(256, 256, 256));
        assert_eq!(l.sample_type, SampleType::U8);
        let l = layout_from_name(Path::new("my_vol_2x3x4_float32.raw")).unwrap();
        assert_eq!(
            (l.dims, l.sample_type),
            (Dims::new(2, 3, 4), SampleType::F32)
        );
        assert!(layout_from_name(Path::new("plain.raw")).is_none());
        assert!(layout_from_name(Path::new("a_2x3x4_complex.raw")).is_none());
        assert_eq!(
            convention_name("b", Dims::new(2, 3, 4), SampleType::I16),
            "b_2x3x4_int16.raw"
        );
    }

    #[test]
    fn size_must_match() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v_2x2x2_uint16.raw");
        std::fs::write(&p, [0u8; 15]).unwrap();
        let e = RawLoader.load(&p, &LoadOptions::default()).unwrap_err();
        assert!(
            matches!(
                e,
                FormatError::Truncated {
                    expected: 16,
                    actual: 15,
                    ..
                }
            ),
            "{e}"
        );
        std::fs::write(&p, [0u8; 17]).unwrap();
        assert!(RawLoader.load(&p, &LoadOptions::default()).is_err());
        std::fs::write(&p, (0..16u8).collect::<Vec<_>>()).unwrap();
        let v = RawLoader.load(&p, &LoadOptions::default()).unwrap();
        assert_eq!(
            v.data(),
            &Samples::U16(
                (0..8)
                    .map(|i| (2 * i) as u16 | ((2 * i + 1) as u16) << 8)
                    .collect()
            )
        );
    }

    #[test]
    fn huge_dims_hit_the_cap_not_the_allocator() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.raw");
        std::fs::write(&p, [0u8; 8]).unwrap();
        let opts = LoadOptions {
            raw: Some(RawLayout {
                dims: Dims::new(65536, 65536, 65536),
                sample_type: SampleType::F32,
                channels: 4,
                big_endian: false,
            }),
            ..Default::default()
        };
        let e = RawLoader.load(&p, &opts).unwrap_err();
        assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    }
}
