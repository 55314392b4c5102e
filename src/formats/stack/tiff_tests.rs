//! TIFF stack tests: tifffile's pages against the formulas that made them,
//! the tiff encoder's round trip, hand-made pages, and pages that lie about
//! their size.

use super::tests::{fixture, load_path};
use super::*;
use crate::volume::SampleType;

#[test]
fn tifffile_u16_pages_match_the_formula() {
    let v = load_path(&fixture("stack_u16_8x6x5.tif")).unwrap();
    assert_eq!((v.dims(), v.channels), (Dims::new(8, 6, 5), 1));
    assert_eq!(v.sample_type(), SampleType::U16);
    assert!(!v.normalized, "grey TIFF integers are measured values");
    assert_eq!(v.format, "tiff");
    for k in 0..5 {
        for j in 0..6 {
            for i in 0..8 {
                assert_eq!(v.value(i, j, k, 0), (i + 10 * j + 100 * k) as f32);
            }
        }
    }
}

#[test]
fn tifffile_imagej_f32_pages_and_spacing() {
    let v = load_path(&fixture("stack_f32_8x6x5_imagej.tif")).unwrap();
    assert_eq!(
        (v.dims(), v.sample_type()),
        (Dims::new(8, 6, 5), SampleType::F32)
    );
    for k in 0..5 {
        for j in 0..6 {
            for i in 0..8 {
                let want = (i + 10 * j + 100 * k) as f32 * 0.5 - 7.25;
                assert_eq!(v.value(i, j, k, 0), want);
            }
        }
    }
    assert_eq!(v.grid.spacing, [0.25, 0.5, 2.0]);
    assert!(v.metadata.contains(&("unit".into(), "um".into())));
}

#[test]
fn tifffile_deflate_rgb_pages() {
    let v = load_path(&fixture("stack_rgb8_4x3x2_deflate.tif")).unwrap();
    assert_eq!((v.dims(), v.channels), (Dims::new(4, 3, 2), 3));
    assert!(v.normalized && v.srgb);
    for k in 0..2 {
        for j in 0..3 {
            for i in 0..4 {
                for c in 0..3u8 {
                    let want = (i + 4 * j + 12 * k) * 3 + c as u32;
                    assert_eq!(v.data().as_bytes()[v.index(i, j, k, c)] as u32, want);
                }
            }
        }
    }
}

pub(super) fn tiff_pages<C: ::tiff::encoder::colortype::ColorType>(
    pages: &[(u32, u32, Vec<C::Inner>)],
) -> Vec<u8>
where
    [C::Inner]: ::tiff::encoder::TiffValue,
{
    let mut out = std::io::Cursor::new(Vec::new());
    let mut enc = ::tiff::encoder::TiffEncoder::new(&mut out).unwrap();
    for (w, h, data) in pages {
        enc.write_image::<C>(*w, *h, data).unwrap();
    }
    out.into_inner()
}

#[test]
fn signed_tiff_pages_round_trip_through_the_tiff_encoder() {
    use ::tiff::encoder::colortype::GrayI16;
    let pages: Vec<(u32, u32, Vec<i16>)> = (0..4)
        .map(|k| (5, 3, (0..15).map(|i| i * 100 - 1000 + k * 7).collect()))
        .collect();
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("ct.tif");
    std::fs::write(&p, tiff_pages::<GrayI16>(&pages)).unwrap();
    let v = load_path(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(5, 3, 4));
    let want: Vec<i16> = pages.iter().flat_map(|p| p.2.clone()).collect();
    assert_eq!(v.data(), &Samples::I16(want.into()));
    assert!(!v.normalized);
    assert_eq!(v.value(0, 0, 0, 0), -1000.0);
}

#[test]
fn tiff_page_of_another_size_is_an_error() {
    use ::tiff::encoder::colortype::Gray8;
    let pages = vec![
        (4, 4, vec![1u8; 16]),
        (4, 4, vec![2; 16]),
        (4, 3, vec![3; 12]),
    ];
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.tif");
    std::fs::write(&p, tiff_pages::<Gray8>(&pages)).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    let m = e.to_string();
    assert!(
        m.contains("page 3") && m.contains("4x3") && m.contains("4x4"),
        "{m}"
    );
}

/// A little-endian TIFF with one u8 grey page whose header claims `w`×`h`
/// pixels in one strip of `strip_bytes` bytes at offset 8, uncompressed
/// unless `deflate`.
fn bogus_tiff(w: u32, h: u32, strip_bytes: u32) -> Vec<u8> {
    tiff_with(w, h, strip_bytes, 1)
}

fn tiff_with(w: u32, h: u32, strip_bytes: u32, compression: u32) -> Vec<u8> {
    let entries: [(u16, u16, u32); 9] = [
        (256, 4, w),
        (257, 4, h),
        (258, 3, 8),
        (259, 3, compression),
        (262, 3, 1),
        (273, 4, 8),
        (277, 3, 1),
        (278, 4, h),
        (279, 4, strip_bytes),
    ];
    let mut b = b"II*\0".to_vec();
    let ifd = 8 + 16u32;
    b.extend(ifd.to_le_bytes());
    b.extend([0u8; 16]); // the strip
    b.extend((entries.len() as u16).to_le_bytes());
    for (tag, ty, v) in entries {
        b.extend(tag.to_le_bytes());
        b.extend(ty.to_le_bytes());
        b.extend(1u32.to_le_bytes());
        if ty == 3 {
            b.extend((v as u16).to_le_bytes());
            b.extend([0, 0]);
        } else {
            b.extend(v.to_le_bytes());
        }
    }
    b.extend(0u32.to_le_bytes());
    b
}

#[test]
fn tiff_hand_made_page_loads() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("ok.tif");
    std::fs::write(&p, bogus_tiff(4, 4, 16)).unwrap();
    let v = load_path(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(4, 4, 1));
}

#[test]
fn tiff_with_a_huge_page_hits_the_cap() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("huge.tif");
    // Deflate: 16 bytes could in principle inflate to anything, so only
    // the memory cap stands in the way.
    std::fs::write(&p, tiff_with(4_000_000, 4_000_000, 16, 8)).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::TooLarge {
                needed: 16_000_000_000_000,
                ..
            }
        ),
        "{e}"
    );
    // Uncompressed, the file plainly lacks the data.
    std::fs::write(&p, bogus_tiff(4_000_000, 4_000_000, 16)).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(
        matches!(e, FormatError::Truncated { actual: 16, .. }),
        "{e}"
    );
    // Within the cap, a deflate strip that inflates to too little is corrupt.
    std::fs::write(&p, tiff_with(64, 64, 16, 8)).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
}

#[test]
fn tiff_page_bigger_than_its_strips_is_truncated() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("short.tif");
    std::fs::write(&p, bogus_tiff(300, 200, 16)).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 60000,
                actual: 16,
                ..
            }
        ),
        "{e}"
    );
    std::fs::write(&p, bogus_tiff(300, 200, 60000)).unwrap();
    let e = load_path(&p).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 60008,
                ..
            }
        ),
        "{e}"
    );
}
