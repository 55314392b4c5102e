//! Headerless raw voxels. The layout comes from `--dims/--type/--channels/
//! --endian`, or from the widespread name convention
//! `name_WxHxD_type.raw` (`bonsai_256x256x256_uint8.raw`), as used by the
//! open scivis datasets. The file size must match exactly.

use super::{options::parse_dims, FormatError, LoadOptions, Loader, RawLayout, Result};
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
    let bytes = l.dims.byte_count(l.channels, l.sample_type.size());
    let map =
        bytes.is_some_and(|b| b >= opts.map_min) && (!l.big_endian || l.sample_type.size() == 1);
    // A mapped level 0 stays in the page cache, not in this process's
    // memory: only what is derived from it counts against the cap.
    let need = if map {
        bytes.ok_or_else(|| FormatError::invalid(format!("{} overflow", what())))?
    } else {
        opts.check_size(what, bytes)?
    };
    let mut file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(FormatError::invalid(format!(
            "{} is not a regular file",
            path.display()
        )));
    }
    let have = meta.len();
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
    let n = usize::try_from(need / l.sample_type.size() as u64).map_err(|_| {
        FormatError::invalid(format!("{} overflow this machine's address space", what()))
    })?;
    let mapped = if map {
        super::io::map_lazy(&file).and_then(|m| Samples::mapped(l.sample_type, m, 0, n))
    } else {
        None
    };
    let samples = match mapped {
        Some(s) => s,
        None => {
            opts.check_size(what, Some(need))?;
            Samples::read_from(l.sample_type, n, &mut file, l.big_endian)?
        }
    };
    let mut v = Volume::with_levels(Grid::unit(l.dims), l.channels, vec![samples])?;
    v.normalized = !l.sample_type.is_float();
    v.format = "raw".into();
    Ok(v)
}

/// Parse `name_WxHxD_type.raw`. The type token may be any name
/// [`SampleType::parse`] takes (`uint8`, `uint16`, `int16`, `float32`...),
/// with channels as `uint8x4` or `4xuint8`, or a texture format name
/// (`r8`, `rg16`, `rgba8`, `rgba16f`, `rgba32f`). A further `_4ch` token
/// also gives the channels.
pub fn layout_from_name(path: &Path) -> Option<RawLayout> {
    let stem = path.file_stem()?.to_str()?;
    let parts: Vec<&str> = stem.split('_').collect();
    let pos = parts.iter().rposition(|p| is_dims_token(p))?;
    let dims = parse_dims(parts[pos])?;
    let (sample_type, mut channels) = parts.get(pos + 1).and_then(|t| type_token(t))?;
    if let Some(c) = parts
        .get(pos + 2)
        .and_then(|t| t.strip_suffix("ch"))
        .and_then(|n| n.parse::<u8>().ok())
        .filter(|c| (1..=4).contains(c))
    {
        channels = c;
    }
    Some(RawLayout {
        dims,
        sample_type,
        channels,
        big_endian: false,
    })
}

/// `WxHxD` with a nonzero depth: the dims token of the name convention.
fn is_dims_token(p: &str) -> bool {
    parse_dims(p).is_some_and(|d| p.matches(['x', 'X']).count() == 2 && d.d > 0)
}

/// A type token of the name convention: the sample type and channels.
fn type_token(t: &str) -> Option<(SampleType, u8)> {
    if let Some(ty) = SampleType::parse(t) {
        return Some((ty, 1));
    }
    let t = t.to_ascii_lowercase();
    let count = |n: &str| n.parse::<u8>().ok().filter(|c| (1..=4).contains(c));
    if let Some((a, b)) = t.split_once('x') {
        if let (Some(c), Some(ty)) = (count(a), SampleType::parse(b)) {
            return Some((ty, c));
        }
        if let (Some(ty), Some(c)) = (SampleType::parse(a), count(b)) {
            return Some((ty, c));
        }
    }
    let letters = t.chars().take_while(|c| "rgba".contains(*c)).count();
    let channels = match &t[..letters] {
        "r" => 1,
        "rg" => 2,
        "rgb" => 3,
        "rgba" => 4,
        _ => return None,
    };
    let ty = match &t[letters..] {
        "8" => SampleType::U8,
        "8s" | "8snorm" => SampleType::I8,
        "16" => SampleType::U16,
        "16s" | "16snorm" => SampleType::I16,
        "16f" => SampleType::F16,
        "32f" => SampleType::F32,
        _ => return None,
    };
    Some((ty, channels))
}

/// The conventional file name for a volume, one that reopens as written:
/// `stem_WxHxD_type.raw`, or `stem_WxHxD_typexC.raw` for C channels.
pub fn convention_name_channels(stem: &str, dims: Dims, ty: SampleType, channels: u8) -> String {
    let one = convention_name(stem, dims, ty);
    if channels <= 1 {
        return one;
    }
    format!("{}x{channels}.raw", one.trim_end_matches(".raw"))
}

/// The layout a raw file's name says, when it says one that is not
/// `want` (dims, sample type, channels), with the conventional name beside
/// it that would say `want` (`tube_32x32x32_uint8.raw` for a 64³ RGBA8
/// volume → `tube_64x64x64_uint8x4.raw`). A raw file keeps no header, so a
/// name that says another layout reopens as another volume.
pub fn name_disagrees(
    path: &Path,
    want: (Dims, SampleType, u8),
) -> Option<(RawLayout, std::path::PathBuf)> {
    let said = layout_from_name(path)?;
    if (said.dims, said.sample_type, said.channels) == want {
        return None;
    }
    Some((
        said,
        path.with_file_name(conventional_file_name(path, want)),
    ))
}

/// `path`'s stem with `want`'s layout in the name, as raw names carry it.
pub fn conventional_file_name(path: &Path, want: (Dims, SampleType, u8)) -> String {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("volume");
    // The stem before a layout it already names, so the layout is not said
    // twice (`tube_32x32x32_uint8` → `tube`).
    let parts: Vec<&str> = stem.split('_').collect();
    let base =
        match layout_from_name(path).and_then(|_| parts.iter().rposition(|p| is_dims_token(p))) {
            Some(pos) if pos > 0 => parts[..pos].join("_"),
            _ => stem.to_string(),
        };
    convention_name_channels(&base, want.0, want.1, want.2)
}

/// The conventional file name for one channel: `stem_WxHxD_type.raw`.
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
    fn names_carry_channels() {
        for (name, ty, c) in [
            ("tube_32x32x32_rgba8.raw", SampleType::U8, 4),
            ("tube_32x32x32_4xuint8.raw", SampleType::U8, 4),
            ("tube_32x32x32_uint8x4.raw", SampleType::U8, 4),
            ("fog_16x8x4_rgba16f.raw", SampleType::F16, 4),
            ("v_16x8x4_rg32f.raw", SampleType::F32, 2),
            ("v_16x8x4_float32_3ch.raw", SampleType::F32, 3),
            ("v_16x8x4_int16.raw", SampleType::I16, 1),
        ] {
            let l = layout_from_name(Path::new(name)).unwrap_or_else(|| panic!("{name}"));
            assert_eq!((l.sample_type, l.channels), (ty, c), "{name}");
        }
        assert!(layout_from_name(Path::new("v_16x8x4_rgba9.raw")).is_none());
        assert!(layout_from_name(Path::new("v_16x8x4_uint8x5.raw")).is_none());
        let n = convention_name_channels("tube", Dims::new(32, 16, 8), SampleType::U8, 4);
        assert_eq!(n, "tube_32x16x8_uint8x4.raw");
        let back = layout_from_name(Path::new(&n)).unwrap();
        assert_eq!((back.dims, back.channels), (Dims::new(32, 16, 8), 4));
    }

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
        // Mapped (the default for data this size), the file is checked
        // first: 8 bytes are not the 2^52 the dims need.
        let e = RawLoader.load(&p, &opts).unwrap_err();
        assert!(matches!(e, FormatError::Truncated { actual: 8, .. }), "{e}");
        let read = LoadOptions {
            map_min: u64::MAX,
            ..opts
        };
        let e = RawLoader.load(&p, &read).unwrap_err();
        assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    }

    /// A mapped level 0 reads what a read one does, is not held in memory
    /// (so the cap does not apply to it), and is read, not mapped, where
    /// its bytes need swapping.
    #[test]
    fn large_files_are_mapped_and_read_alike() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v_8x4x2_uint16.raw");
        let bytes: Vec<u8> = (0..128u32).map(|i| (i * 37 % 251) as u8).collect();
        std::fs::write(&p, &bytes).unwrap();
        let read = RawLoader
            .load(
                &p,
                &LoadOptions {
                    map_min: u64::MAX,
                    ..Default::default()
                },
            )
            .unwrap();
        assert!(!read.data().is_mapped());
        let small_cap = LoadOptions {
            map_min: 0,
            max_bytes: 16,
            ..Default::default()
        };
        let mapped = RawLoader.load(&p, &small_cap).unwrap();
        assert!(mapped.data().is_mapped());
        assert_eq!(mapped.data(), read.data());
        assert_eq!(mapped.data().as_bytes(), &bytes[..]);
        let e = RawLoader
            .load(
                &p,
                &LoadOptions {
                    map_min: u64::MAX,
                    max_bytes: 16,
                    ..Default::default()
                },
            )
            .unwrap_err();
        assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
        let be = LoadOptions {
            raw: Some(RawLayout {
                dims: Dims::new(8, 4, 2),
                sample_type: SampleType::U16,
                channels: 1,
                big_endian: true,
            }),
            map_min: 0,
            ..Default::default()
        };
        let swapped = RawLoader.load(&p, &be).unwrap();
        assert!(
            !swapped.data().is_mapped(),
            "big-endian samples are swapped in memory"
        );
        assert_eq!(
            swapped.data().get(0, false),
            u16::from_be_bytes([bytes[0], bytes[1]]) as f32
        );
    }

    /// Unlike a read volume, a mapped one sees the file after the load: a
    /// file cut short then reads as zeros past the cut (and is counted),
    /// instead of killing the process with SIGBUS.
    #[cfg(unix)]
    #[test]
    fn a_mapped_file_cut_short_after_the_load_reads_zeros() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v_64x64x16_uint8.raw");
        std::fs::write(&p, vec![7u8; 64 * 64 * 16]).unwrap();
        let opts = LoadOptions {
            map_min: 0,
            ..Default::default()
        };
        let v = RawLoader.load(&p, &opts).unwrap();
        assert!(v.data().is_mapped());
        let before = crate::formats::io::shrink_count();
        std::fs::OpenOptions::new()
            .write(true)
            .open(&p)
            .unwrap()
            .set_len(4096)
            .unwrap();
        let b = v.data().as_bytes();
        assert!(b[..4096].iter().all(|&x| x == 7));
        assert!(b[4096..].iter().all(|&x| x == 0));
        assert!(crate::formats::io::shrink_count() > before);
    }
}
