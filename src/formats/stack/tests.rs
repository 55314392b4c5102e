//! Stack, sequence, TIFF and atlas tests: round trips through our writers
//! compared voxel for voxel, tifffile fixtures, and hostile inputs.

use super::tiff_tests::tiff_pages;
use super::*;
use crate::formats::{atlas, AtlasLayout};
use crate::volume::SampleType;
use half::f16;

pub(super) fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A volume whose every sample differs from its neighbours.
pub(super) fn volume(ty: SampleType, w: u32, h: u32, d: u32, ch: u8) -> Volume {
    let n = (w * h * d) as usize * ch as usize;
    let s = match ty {
        SampleType::U8 => Samples::U8((0..n).map(|i| (i * 7 % 256) as u8).collect()),
        SampleType::U16 => Samples::U16((0..n).map(|i| (i * 2741 % 65536) as u16).collect()),
        SampleType::F16 => Samples::F16(
            (0..n)
                .map(|i| f16::from_f32(i as f32 * 0.125 - 3.0))
                .collect(),
        ),
        SampleType::F32 => Samples::F32((0..n).map(|i| (i as f32 * 0.37).sin() * 1e3).collect()),
        SampleType::I8 => Samples::I8((0..n).map(|i| (i % 256) as u8 as i8).collect()),
        SampleType::I16 => Samples::I16((0..n).map(|i| (i * 13) as i16).collect()),
    };
    Volume::new(Dims::new(w, h, d), ch, s).unwrap()
}

pub(super) fn same_bits(a: &Samples, b: &Samples) {
    assert_eq!(a.sample_type(), b.sample_type());
    assert_eq!(a.as_bytes(), b.as_bytes(), "samples differ");
}

pub(super) fn load_path(p: &Path) -> Result<Volume> {
    if p.is_dir() {
        load_dir(p, &LoadOptions::default())
    } else {
        ImageLoader.load(p, &LoadOptions::default())
    }
}

pub(super) fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn png_stacks_round_trip_8_and_16_bit_1_and_4_channels() {
    let tmp = tempfile::tempdir().unwrap();
    for (ty, ch) in [
        (SampleType::U8, 1),
        (SampleType::U8, 4),
        (SampleType::U16, 1),
        (SampleType::U16, 4),
    ] {
        let v = volume(ty, 7, 5, 3, ch);
        let dir = tmp.path().join(format!("{ty}_{ch}"));
        write_stack(&v, &dir, false).unwrap();
        assert_eq!(
            names_in(&dir),
            vec!["slice_0000.png", "slice_0001.png", "slice_0002.png"]
        );
        let back = load_path(&dir).unwrap();
        assert_eq!((back.dims(), back.channels), (v.dims(), ch));
        same_bits(back.data(), v.data());
        assert!(back.normalized);
        assert_eq!(back.srgb, ch == 4, "RGBA PNG is sRGB, grey is data");
        assert_eq!(back.format, "png");
    }
}

#[test]
fn png_stack_beside_a_named_file_loads_from_any_slice() {
    let tmp = tempfile::tempdir().unwrap();
    let v = volume(SampleType::U8, 4, 3, 12, 3);
    let path = tmp.path().join("out/vol.png");
    write_stack(&v, &path, false).unwrap();
    let names = names_in(&tmp.path().join("out"));
    assert_eq!(names.len(), 12, "{names:?}");
    assert_eq!(names[0], "vol_0000.png");
    let back = load_path(&tmp.path().join("out/vol_0007.png")).unwrap();
    same_bits(back.data(), v.data());
    assert!(back.srgb);
    // A shallower stack under the same name replaces the deeper one whole.
    let v2 = volume(SampleType::U8, 4, 3, 2, 3);
    write_stack(&v2, &path, false).unwrap();
    assert_eq!(
        names_in(&tmp.path().join("out")),
        vec!["vol_0000.png", "vol_0001.png"]
    );
    let back = load_path(&tmp.path().join("out/vol_0000.png")).unwrap();
    same_bits(back.data(), v2.data());
}

#[test]
fn exr_stacks_round_trip_f16_rgb_and_f32_grey() {
    let tmp = tempfile::tempdir().unwrap();
    let v = volume(SampleType::F16, 6, 4, 3, 3);
    write_stack(&v, &tmp.path().join("h"), true).unwrap();
    let back = load_path(&tmp.path().join("h")).unwrap();
    assert_eq!((back.dims(), back.channels), (v.dims(), 3));
    same_bits(back.data(), v.data());
    assert!(!back.srgb);
    assert_eq!(back.format, "exr");

    let mut v = volume(SampleType::F32, 5, 4, 4, 1);
    if let Some(Samples::F32(s)) = v.levels.get_mut(0) {
        s[3] = f32::NAN;
        s[4] = f32::INFINITY;
        s[5] = f32::NEG_INFINITY;
    }
    write_stack(&v, &tmp.path().join("f"), true).unwrap();
    let back = load_path(&tmp.path().join("f/slice_0002.exr")).unwrap();
    assert_eq!(back.dims(), v.dims(), "one slice opens the whole folder");
    same_bits(back.data(), v.data());
}

#[test]
fn exr_writes_integers_as_normalized_floats() {
    let tmp = tempfile::tempdir().unwrap();
    let v = volume(SampleType::U16, 3, 2, 2, 2);
    write_stack(&v, &tmp.path().join("s"), true).unwrap();
    let back = load_path(&tmp.path().join("s")).unwrap();
    assert_eq!(back.sample_type(), SampleType::F32);
    assert_eq!(back.channels, 2);
    for i in 0..v.data().len() {
        assert_eq!(back.data().get(i, false), v.data().get(i, true));
    }
}

#[test]
fn png_refuses_float_and_signed_data_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    for ty in [
        SampleType::F32,
        SampleType::F16,
        SampleType::I16,
        SampleType::I8,
    ] {
        let target = tmp.path().join("x");
        let e = write_stack(&volume(ty, 2, 2, 2, 1), &target, false).unwrap_err();
        assert!(matches!(e, FormatError::Unsupported(_)), "{e}");
        assert!(e.to_string().contains("EXR"), "{e}");
        assert!(!target.exists());
    }
    assert!(names_in(tmp.path()).is_empty(), "no temporary folder left");
}

#[test]
fn folder_output_replaces_only_an_earlier_stack() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("stack");
    write_stack(&volume(SampleType::U8, 2, 2, 5, 1), &dir, false).unwrap();
    let v = volume(SampleType::U16, 3, 2, 2, 1);
    write_stack(&v, &dir, false).unwrap();
    assert_eq!(names_in(&dir), vec!["slice_0000.png", "slice_0001.png"]);
    same_bits(load_path(&dir).unwrap().data(), v.data());

    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), b"keep me").unwrap();
    let e = write_stack(&v, &mine, false).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    assert_eq!(names_in(&mine), vec!["notes.txt"]);
    assert_eq!(
        names_in(tmp.path()),
        vec!["mine", "stack"],
        "no temporary folder left"
    );
}

#[test]
fn natural_order_is_numeric_by_content() {
    let tmp = tempfile::tempdir().unwrap();
    for n in [1u8, 2, 10] {
        let shape = Shape {
            w: 2,
            h: 2,
            channels: 1,
            ty: SampleType::U8,
        };
        let png = png::encode(&shape, &[n; 4]).unwrap();
        std::fs::write(tmp.path().join(format!("s{n}.png")), png).unwrap();
    }
    std::fs::write(tmp.path().join("readme.txt"), b"not a slice").unwrap();
    std::fs::write(tmp.path().join(".hidden.png"), b"junk").unwrap();
    for v in [
        load_path(tmp.path()).unwrap(),
        load_path(&tmp.path().join("s2.png")).unwrap(),
    ] {
        assert_eq!(v.dims().d, 3);
        let firsts: Vec<u8> = (0..3).map(|k| v.data().as_bytes()[k * 4]).collect();
        assert_eq!(firsts, vec![1, 2, 10]);
    }
}

#[test]
fn a_lone_image_is_one_slice_deep() {
    let tmp = tempfile::tempdir().unwrap();
    let shape = Shape {
        w: 3,
        h: 2,
        channels: 2,
        ty: SampleType::U16,
    };
    let data: Vec<u16> = (0..12).map(|i| i * 5000).collect();
    let p = tmp.path().join("ct12.png");
    std::fs::write(
        &p,
        png::encode(&shape, bytemuck::cast_slice(&data)).unwrap(),
    )
    .unwrap();
    let v = load_path(&p).unwrap();
    assert_eq!((v.dims(), v.channels), (Dims::new(3, 2, 1), 2));
    assert_eq!(v.data(), &Samples::U16(data.into()));
    assert!(!v.srgb, "grey+alpha is data");
}

#[test]
fn slice_of_another_size_names_the_file_and_both_sizes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    write_stack(&volume(SampleType::U8, 8, 6, 5, 1), &dir, false).unwrap();
    let shape = Shape {
        w: 7,
        h: 6,
        channels: 1,
        ty: SampleType::U8,
    };
    std::fs::write(
        dir.join("slice_0003.png"),
        png::encode(&shape, &[0; 42]).unwrap(),
    )
    .unwrap();
    let e = load_path(&dir).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    let m = e.to_string();
    assert!(m.starts_with("slice_0003.png:"), "{m}");
    assert!(
        m.contains("7x6") && m.contains("8x6") && m.contains("slice_0000.png"),
        "{m}"
    );
    // The same through sequence discovery from one file.
    let e = load_path(&dir.join("slice_0001.png")).unwrap_err();
    assert!(e.to_string().contains("slice_0003.png"), "{e}");
}

#[test]
fn slice_of_another_type_or_channels_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    write_stack(&volume(SampleType::U8, 4, 4, 3, 1), &dir, false).unwrap();
    let other = volume(SampleType::U16, 4, 4, 1, 1);
    std::fs::write(
        dir.join("slice_0002.png"),
        png::encode(
            &Shape {
                w: 4,
                h: 4,
                channels: 1,
                ty: SampleType::U16,
            },
            other.data().as_bytes(),
        )
        .unwrap(),
    )
    .unwrap();
    let e = load_path(&dir).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    assert!(
        e.to_string().contains("u16") && e.to_string().contains("slice_0002.png"),
        "{e}"
    );
}

#[test]
fn empty_and_junk_folders_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let e = load_dir(tmp.path(), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(e, FormatError::Invalid(ref m) if m.contains("empty")),
        "{e}"
    );
    std::fs::write(tmp.path().join("notes.txt"), b"x").unwrap();
    std::fs::write(tmp.path().join(".DS_Store"), b"x").unwrap();
    std::fs::create_dir(tmp.path().join("sub")).unwrap();
    let e = load_dir(tmp.path(), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(e, FormatError::Invalid(ref m) if m.contains("no PNG")),
        "{e}"
    );
    assert!(e.to_string().contains("notes.txt"), "{e}");
    // A file named like an image that is not one.
    std::fs::write(tmp.path().join("fake.png"), b"GIF89a not a png").unwrap();
    let e = load_dir(tmp.path(), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(e, FormatError::Invalid(ref m) if m.contains("fake.png")),
        "{e}"
    );
}

#[test]
fn truncated_png_slice_is_an_error_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    write_stack(&volume(SampleType::U8, 40, 30, 3, 3), &dir, false).unwrap();
    let p = dir.join("slice_0001.png");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let e = load_path(&dir).unwrap_err();
    assert!(
        matches!(e, FormatError::Invalid(ref m) if m.starts_with("slice_0001.png")),
        "{e}"
    );
    // On its own the file is still recognised as PNG and reported broken.
    let lone = tmp.path().join("lone.png");
    std::fs::write(&lone, &bytes[..bytes.len() / 2]).unwrap();
    let e = load_path(&lone).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
}

#[test]
fn stack_over_the_memory_cap_is_refused_before_decoding() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    write_stack(&volume(SampleType::U16, 16, 16, 4, 4), &dir, false).unwrap();
    let opts = LoadOptions {
        max_bytes: 16 * 16 * 4 * 2 * 4 - 1,
        ..LoadOptions::default()
    };
    let e = load_dir(&dir, &opts).unwrap_err();
    assert!(
        matches!(e, FormatError::TooLarge { needed: 8192, .. }),
        "{e}"
    );
    let e = ImageLoader
        .load(
            &fixture("stack_u16_8x6x5.tif"),
            &LoadOptions {
                max_bytes: 100,
                ..LoadOptions::default()
            },
        )
        .unwrap_err();
    assert!(
        matches!(e, FormatError::TooLarge { needed: 480, .. }),
        "{e}"
    );
}

#[test]
fn registry_routes_folders_and_images_here() {
    let tmp = tempfile::tempdir().unwrap();
    let v = volume(SampleType::U8, 3, 3, 2, 1);
    write_stack(&v, &tmp.path().join("s"), false).unwrap();
    let a = crate::formats::load(&tmp.path().join("s"), &LoadOptions::default()).unwrap();
    same_bits(a.data(), v.data());
    let b = crate::formats::load(
        &tmp.path().join("s/slice_0001.png"),
        &LoadOptions::default(),
    )
    .unwrap();
    same_bits(b.data(), v.data());
    let t = crate::formats::load(&fixture("stack_u16_8x6x5.tif"), &LoadOptions::default()).unwrap();
    assert_eq!(t.dims(), Dims::new(8, 6, 5));
}

fn layout(rows: u32, cols: u32, slices: Option<u32>, column_major: bool) -> AtlasLayout {
    AtlasLayout {
        rows,
        cols,
        slices,
        column_major,
    }
}

fn atlas_round_trip(v: &Volume, l: AtlasLayout, exr: bool) {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join(if exr { "atlas.exr" } else { "atlas.png" });
    std::fs::write(&p, atlas::encode(v, &l, exr).unwrap()).unwrap();
    let opts = LoadOptions {
        atlas: Some(l),
        ..LoadOptions::default()
    };
    let back = ImageLoader.load(&p, &opts).unwrap();
    assert_eq!((back.dims(), back.channels), (v.dims(), v.channels));
    same_bits(back.data(), v.data());
    assert_eq!(back.format, if exr { "atlas-exr" } else { "atlas-png" });
    // The atlas records its layout, so it opens as the volume unasked.
    let unasked = ImageLoader.load(&p, &LoadOptions::default()).unwrap();
    assert_eq!((unasked.dims(), unasked.channels), (v.dims(), v.channels));
    same_bits(unasked.data(), v.data());
    // Tiles past the last slice are zero: read the image as a flat picture.
    let flat = super::load_files(std::slice::from_ref(&p), &LoadOptions::default(), false).unwrap();
    let d = v.dims();
    assert_eq!(flat.dims(), Dims::new(d.w * l.cols, d.h * l.rows, 1));
    for k in d.d..l.rows * l.cols {
        let (r, c) = tile_of_test(k, &l);
        for y in 0..d.h {
            for x in 0..d.w {
                for ch in 0..v.channels {
                    assert_eq!(flat.value(c * d.w + x, r * d.h + y, 0, ch), 0.0);
                }
            }
        }
    }
    // Slice k sits in its tile.
    let k = d.d - 1;
    let (r, c) = tile_of_test(k, &l);
    assert_eq!(
        flat.value(c * d.w + 1, r * d.h + 1, 0, 0),
        v.value(1, 1, k, 0)
    );
}

fn tile_of_test(k: u32, l: &AtlasLayout) -> (u32, u32) {
    if l.column_major {
        (k % l.rows, k / l.rows)
    } else {
        (k / l.cols, k % l.cols)
    }
}

#[test]
fn atlas_png_round_trips_row_and_column_major() {
    let v = volume(SampleType::U8, 5, 3, 7, 4);
    atlas_round_trip(&v, layout(3, 3, Some(7), false), false);
    atlas_round_trip(&v, layout(3, 3, Some(7), true), false);
    let v = volume(SampleType::U16, 4, 6, 5, 1);
    atlas_round_trip(&v, layout(2, 4, Some(5), true), false);
}

#[test]
fn atlas_exr_round_trips_row_and_column_major() {
    let v = volume(SampleType::F32, 4, 5, 5, 1);
    atlas_round_trip(&v, layout(2, 3, Some(5), false), true);
    atlas_round_trip(&v, layout(3, 2, Some(5), true), true);
    let v = volume(SampleType::F16, 3, 2, 6, 3);
    atlas_round_trip(&v, atlas::square_layout(6), true);
}

#[test]
fn atlas_that_does_not_divide_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let v = volume(SampleType::U8, 5, 4, 6, 1);
    let p = tmp.path().join("a.png");
    std::fs::write(
        &p,
        atlas::encode(&v, &layout(2, 3, None, false), false).unwrap(),
    )
    .unwrap();
    let opts = LoadOptions {
        atlas: Some(layout(3, 4, None, false)),
        ..LoadOptions::default()
    };
    let e = ImageLoader.load(&p, &opts).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    assert!(e.to_string().contains("15x8"), "{e}");
    let opts = LoadOptions {
        atlas: Some(layout(2, 3, Some(7), false)),
        ..LoadOptions::default()
    };
    assert!(matches!(
        ImageLoader.load(&p, &opts),
        Err(FormatError::Invalid(_))
    ));
    // The writer checks its layout too.
    let e = atlas::encode(&v, &layout(2, 2, None, false), false).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    let e = atlas::encode(
        &volume(SampleType::F32, 2, 2, 2, 1),
        &layout(1, 2, None, false),
        false,
    )
    .unwrap_err();
    assert!(matches!(e, FormatError::Unsupported(_)), "{e}");
}

fn find(hay: &[u8], needle: &[u8]) -> usize {
    hay.windows(needle.len()).position(|w| w == needle).unwrap()
}

#[test]
fn png_header_claiming_a_huge_image_hits_the_cap() {
    let shape = Shape {
        w: 4,
        h: 4,
        channels: 3,
        ty: SampleType::U16,
    };
    let mut b = png::encode(&shape, &[7; 96]).unwrap();
    // IHDR: length, "IHDR", width, height, ..., CRC over type and data.
    let at = find(&b, b"IHDR");
    b[at + 4..at + 8].copy_from_slice(&1_000_000u32.to_be_bytes());
    b[at + 8..at + 12].copy_from_slice(&1_000_000u32.to_be_bytes());
    let mut crc = flate2::Crc::new();
    crc.update(&b[at..at + 17]);
    b[at + 17..at + 21].copy_from_slice(&crc.sum().to_be_bytes());
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("huge.png");
    std::fs::write(&p, &b).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::TooLarge {
                needed: 6_000_000_000_000,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn exr_header_claiming_a_huge_image_hits_the_cap() {
    let shape = Shape {
        w: 4,
        h: 4,
        channels: 1,
        ty: SampleType::F32,
    };
    let mut b = exr::encode(&shape, &Samples::F32(vec![1.0; 16].into()), 0, false, &[]).unwrap();
    // dataWindow box2i: xMin, yMin, xMax, yMax.
    let at = find(&b, b"dataWindow\0box2i\0") + 17 + 4;
    b[at + 8..at + 12].copy_from_slice(&999_999_999i32.to_le_bytes());
    b[at + 12..at + 16].copy_from_slice(&999_999_999i32.to_le_bytes());
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("huge.exr");
    std::fs::write(&p, &b).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    // Garbage after the magic is reported as a broken EXR, not a panic.
    let mut g = b[..4].to_vec();
    g.extend((0..200u32).map(|i| (i * 97 % 256) as u8));
    std::fs::write(&p, &g).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(
        matches!(e, FormatError::Invalid(_) | FormatError::Unsupported(_)),
        "{e}"
    );
}

#[test]
fn float64_tiff_pages_load_as_f32_with_a_warning() {
    use ::tiff::encoder::colortype::{Gray64Float, RGB64Float};
    let pages: Vec<(u32, u32, Vec<f64>)> = (0..3)
        .map(|k| {
            (
                5,
                3,
                (0..15)
                    .map(|i| 0.1 * i as f64 - 1.0 / 3.0 + k as f64 * 1e-9)
                    .collect(),
            )
        })
        .collect();
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("f64.tif");
    std::fs::write(&p, tiff_pages::<Gray64Float>(&pages)).unwrap();
    let v = load_path(&p).unwrap();
    assert_eq!(
        (v.dims(), v.sample_type()),
        (Dims::new(5, 3, 3), SampleType::F32)
    );
    let want: Vec<f32> = pages
        .iter()
        .flat_map(|p| p.2.iter().map(|&x| x as f32))
        .collect();
    assert_eq!(v.data(), &Samples::F32(want.into()));
    assert!(
        v.warnings.iter().any(|w| w.contains("64-bit")),
        "{:?}",
        v.warnings
    );
    // RGB float64, chunky.
    let rgb: Vec<(u32, u32, Vec<f64>)> = vec![(2, 2, (0..12).map(|i| i as f64 * 0.25).collect())];
    let p = tmp.path().join("rgb64.tif");
    std::fs::write(&p, tiff_pages::<RGB64Float>(&rgb)).unwrap();
    let v = load_path(&p).unwrap();
    assert_eq!(v.channels, 3);
    assert_eq!(v.value(1, 1, 0, 2), 11.0 * 0.25);
}
