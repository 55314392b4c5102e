//! Loader tests on synthetic files written by the tests themselves: values
//! and geometry of small images, and hostile headers, each with the error
//! variant it must give.

use super::testfile::{el, file, image, st, us, EXPLICIT_LE};
use super::*;
use crate::volume::Samples;
use std::sync::atomic::{AtomicUsize, Ordering};

fn i16_bytes(v: &[i16]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A slice of a CT series at z, 2x2, stored value `base + i`.
fn ct_slice(z: f64, base: i16, instance: u32, series: &str, extra: &[Vec<u8>]) -> Vec<u8> {
    let mut e = vec![
        st(0x0010, 0x0010, b"PN", "Doe^Jane"),
        st(0x0020, 0x000E, b"UI", series),
        st(0x0020, 0x0013, b"IS", &instance.to_string()),
        st(0x0020, 0x0032, b"DS", &format!("1\\2\\{z}")),
        st(0x0020, 0x0037, b"DS", "1\\0\\0\\0\\1\\0"),
        st(0x0028, 0x0030, b"DS", "0.5\\0.25"),
        st(0x0028, 0x1052, b"DS", "-1024"),
        st(0x0028, 0x1053, b"DS", "1"),
    ];
    e.extend(extra.iter().cloned());
    image(
        2,
        2,
        1,
        true,
        &i16_bytes(&[base, base + 1, base + 2, base + 3]),
        &e,
    )
}

#[test]
fn one_slice_is_rescaled_to_hu_with_spacing_and_origin() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "a.dcm", &ct_slice(7.5, 1000, 1, "1.2.3.9", &[]));
    let v = load_file(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 2, 1));
    assert_eq!(v.data(), &Samples::I16(vec![-24, -23, -22, -21].into()));
    assert!(!v.normalized);
    assert_eq!(v.format, "dicom");
    // PixelSpacing is rows\columns: x spacing is the second value.
    assert_eq!(v.grid.spacing, [0.25, 0.5, 1.0]);
    assert_eq!(v.grid.origin, [1.0, 2.0, 7.5]);
    let m: std::collections::HashMap<_, _> = v.metadata.iter().cloned().collect();
    assert_eq!(m["modality"], "CT");
    assert_eq!(m["units"], "HU");
    assert!(m["orientation"].starts_with("axial"));
    assert!(!m.values().any(|x| x.contains("Doe")), "{m:?}");
}

#[test]
fn patient_name_only_with_show_phi() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "a.dcm", &ct_slice(0.0, 0, 1, "1.2.3.9", &[]));
    let opts = LoadOptions {
        show_phi: true,
        ..Default::default()
    };
    let v = load_file(&p, &opts).unwrap();
    assert!(v
        .metadata
        .contains(&("patient name".to_string(), "Doe^Jane".to_string())));
}

#[test]
fn huge_dims_hit_the_cap_before_any_allocation() {
    let dir = tempfile::tempdir().unwrap();
    let extra = [st(0x0028, 0x0008, b"IS", "100000")];
    let f = image(65535, 65535, 1, true, &[0; 8], &extra);
    let p = write(dir.path(), "big.dcm", &f);
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
}

#[test]
fn frame_counts_beyond_the_file_are_refused_before_per_frame_data() {
    // 2^32 - 1 frames of one pixel: 8 GiB of samples, which no cap stops
    // here, but the file holds 2 bytes. Building the frame layout first
    // would allocate tens of GiB.
    let dir = tempfile::tempdir().unwrap();
    let f = image(1, 1, u32::MAX, true, &[0; 2], &[]);
    let p = write(dir.path(), "frames.dcm", &f);
    let opts = LoadOptions {
        max_bytes: u64::MAX,
        ..Default::default()
    };
    let e = load_file(&p, &opts).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { actual: 2, .. }), "{e}");
    // Encapsulated: fewer fragments than frames.
    let frag = |b: &[u8]| {
        let mut v = vec![0xFE, 0xFF, 0x00, 0xE0];
        v.extend_from_slice(&(b.len() as u32).to_le_bytes());
        v.extend_from_slice(b);
        v
    };
    let mut px = frag(&[]);
    px.extend(frag(&[0; 64]));
    px.extend_from_slice(&[0xFE, 0xFF, 0xDD, 0xE0, 0, 0, 0, 0]);
    let mut els = vec![
        st(0x0008, 0x0016, b"UI", testfile::CT_IMAGE),
        st(0x0028, 0x0008, b"IS", "3000000000"),
        us(0x0028, 0x0002, 1),
        st(0x0028, 0x0004, b"CS", "MONOCHROME2"),
        us(0x0028, 0x0010, 1),
        us(0x0028, 0x0011, 1),
        us(0x0028, 0x0100, 8),
        us(0x0028, 0x0101, 8),
        us(0x0028, 0x0102, 7),
        us(0x0028, 0x0103, 0),
    ];
    let mut pd = vec![0xE0, 0x7F, 0x10, 0x00];
    pd.extend_from_slice(b"OB\0\0");
    pd.extend_from_slice(&u32::MAX.to_le_bytes());
    pd.extend(px);
    els.push(pd);
    let f = file("1.2.840.10008.1.2.5", &els);
    let p = write(dir.path(), "frags.dcm", &f);
    let e = load_file(&p, &opts).unwrap_err();
    assert!(e.to_string().contains("fragments"), "{e}");
}

#[test]
fn short_pixel_data_is_truncated_with_both_sizes() {
    let dir = tempfile::tempdir().unwrap();
    // 4x4 int16 needs 32 bytes; the element holds 30.
    let p = write(dir.path(), "s.dcm", &image(4, 4, 1, true, &[0; 30], &[]));
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 32,
                actual: 30,
                ..
            }
        ),
        "{e}"
    );
    // A file cut inside the pixel data: the element claims more than is left.
    let mut f = image(4, 4, 1, true, &[0; 32], &[]);
    f.truncate(f.len() - 5);
    let p = write(dir.path(), "cut.dcm", &f);
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 32,
                actual: 27,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn zero_rows_and_bad_frame_counts_are_invalid() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "z.dcm", &image(0, 4, 1, true, &[], &[]));
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    let extra = [st(0x0028, 0x0008, b"IS", "0")];
    let p = write(dir.path(), "f.dcm", &image(2, 2, 1, true, &[0; 8], &extra));
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("NumberOfFrames"), "{e}");
}

#[test]
fn odd_bit_depths_are_unsupported() {
    let dir = tempfile::tempdir().unwrap();
    let extra = [us(0x0028, 0x0100, 12)];
    let p = write(dir.path(), "b.dcm", &image(2, 2, 1, true, &[0; 6], &extra));
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Unsupported(_)), "{e}");
    assert!(e.to_string().contains("BitsAllocated 12"), "{e}");
}

#[test]
fn not_dicom_with_a_dcm_name_names_the_problem_through_the_registry() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "notes.dcm", b"just some text, not an image");
    let e = crate::formats::load(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e.error, FormatError::Invalid(_)), "{e}");
    let s = e.to_string();
    assert!(
        s.contains("notes.dcm") && s.contains("not a DICOM file"),
        "{s}"
    );
}

#[test]
fn registry_sniffs_dicm_without_an_extension() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "IM0001", &ct_slice(0.0, 0, 1, "1.2.3.9", &[]));
    let v = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.format, "dicom");
}

#[test]
fn planar_rgb_is_interleaved() {
    let dir = tempfile::tempdir().unwrap();
    let extra = [
        us(0x0028, 0x0002, 3),
        st(0x0028, 0x0004, b"CS", "RGB"),
        us(0x0028, 0x0006, 1),
        us(0x0028, 0x0100, 8),
        us(0x0028, 0x0101, 8),
        us(0x0028, 0x0102, 7),
        us(0x0028, 0x0103, 0),
    ];
    // 2x1 pixels, planes R R G G B B.
    let p = write(
        dir.path(),
        "rgb.dcm",
        &image(1, 2, 1, false, &[1, 2, 3, 4, 5, 6], &extra),
    );
    let v = load_file(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.channels, 3);
    assert!(v.normalized);
    assert_eq!(v.data(), &Samples::U8(vec![1, 3, 5, 2, 4, 6].into()));
}

#[test]
fn series_sorts_by_position_not_name_or_instance() {
    let dir = tempfile::tempdir().unwrap();
    // Names and instance numbers both run against the anatomy.
    for (i, z) in [0.0, 3.0, 6.0, 9.0].iter().enumerate() {
        let name = format!("{}.dcm", 9 - i);
        let inst = (i * 7 % 4) as u32 + 1;
        write(
            dir.path(),
            &name,
            &ct_slice(*z, 1000 + 10 * i as i16, inst, "1.2.3.9", &[]),
        );
    }
    let v = load_dir(dir.path(), &LoadOptions::default()).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 2, 4));
    assert_eq!(v.grid.spacing[2], 3.0);
    assert_eq!(v.grid.origin, [1.0, 2.0, 0.0]);
    for k in 0..4 {
        assert_eq!(v.value(0, 0, k, 0), (-24 + 10 * k as i32) as f32);
    }
    assert!(v.warnings.is_empty(), "{:?}", v.warnings);
}

#[test]
fn progress_reaches_the_total() {
    let dir = tempfile::tempdir().unwrap();
    for i in 0..5 {
        write(
            dir.path(),
            &format!("{i}.dcm"),
            &ct_slice(i as f64, 0, 1, "1.2.3.9", &[]),
        );
    }
    let calls = AtomicUsize::new(0);
    let last = AtomicUsize::new(0);
    let cb = |done: usize, total: usize| {
        assert!(done <= total);
        assert_eq!(total, 10);
        calls.fetch_add(1, Ordering::Relaxed);
        last.fetch_max(done, Ordering::Relaxed);
    };
    let v = load_series_with_progress(&[dir.path().to_path_buf()], &LoadOptions::default(), &cb)
        .unwrap();
    assert_eq!(v.dims().d, 5);
    assert_eq!(calls.load(Ordering::Relaxed), 10);
    assert_eq!(last.load(Ordering::Relaxed), 10);
}

#[test]
fn duplicate_positions_name_both_files() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.dcm", &ct_slice(0.0, 0, 1, "1.2.3.9", &[]));
    write(dir.path(), "b.dcm", &ct_slice(1.0, 0, 2, "1.2.3.9", &[]));
    write(
        dir.path(),
        "b copy.dcm",
        &ct_slice(1.0, 0, 2, "1.2.3.9", &[]),
    );
    let e = load_dir(dir.path(), &LoadOptions::default()).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, FormatError::Invalid(_)), "{s}");
    assert!(s.contains("b.dcm") && s.contains("b copy.dcm"), "{s}");
}

#[test]
fn repeated_positions_are_4d_and_frame_picks_the_volume() {
    let dir = tempfile::tempdir().unwrap();
    for t in 0..2 {
        for z in 0..3 {
            let extra = [st(0x0020, 0x0100, b"IS", &(t + 1).to_string())];
            let base = 1000 + 100 * t as i16 + z as i16;
            let f = ct_slice(z as f64, base, 1, "1.2.3.9", &extra);
            write(dir.path(), &format!("t{t}z{z}.dcm"), &f);
        }
    }
    let opts = LoadOptions {
        frame: 1,
        ..Default::default()
    };
    let v = load_dir(dir.path(), &opts).unwrap();
    assert_eq!(v.dims().d, 3);
    assert_eq!(v.value(0, 0, 2, 0), (1000 + 100 + 2 - 1024) as f32);
    assert!(
        v.warnings.iter().any(|w| w.contains("4D")),
        "{:?}",
        v.warnings
    );
    let opts = LoadOptions {
        frame: 2,
        ..Default::default()
    };
    assert!(matches!(
        load_dir(dir.path(), &opts),
        Err(FormatError::Invalid(_))
    ));
}

#[test]
fn several_series_must_be_picked() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a1.dcm", &ct_slice(0.0, 0, 1, "1.2.3.100", &[]));
    write(dir.path(), "a2.dcm", &ct_slice(1.0, 0, 2, "1.2.3.100", &[]));
    write(
        dir.path(),
        "b1.dcm",
        &ct_slice(0.0, 500, 1, "1.2.3.200", &[]),
    );
    let e = load_dir(dir.path(), &LoadOptions::default()).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("1.2.3.100") && s.contains("1.2.3.200") && s.contains("--series"),
        "{s}"
    );
    let list = list_series(&[dir.path().to_path_buf()], &LoadOptions::default()).unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!(list[0].files, 2);
    let pick = |s: &str| LoadOptions {
        series: Some(s.into()),
        ..Default::default()
    };
    assert_eq!(
        load_dir(dir.path(), &pick("1.2.3.100")).unwrap().dims().d,
        2
    );
    // A unique prefix will do; a shared one will not.
    let v = load_dir(dir.path(), &pick("1.2.3.2")).unwrap();
    assert_eq!(v.value(0, 0, 0, 0), (500 - 1024) as f32);
    assert!(load_dir(dir.path(), &pick("1.2.3")).is_err());
    assert!(load_dir(dir.path(), &pick("9.9")).is_err());
}

#[test]
fn per_slice_rescale_gives_f32() {
    let dir = tempfile::tempdir().unwrap();
    let slope = |s: &str| vec![st(0x0028, 0x1053, b"DS", s)];
    write(
        dir.path(),
        "a.dcm",
        &ct_slice(0.0, 1024, 1, "1.2.3.9", &slope("1")),
    );
    write(
        dir.path(),
        "b.dcm",
        &ct_slice(1.0, 1024, 2, "1.2.3.9", &slope("0.5")),
    );
    let v = load_dir(dir.path(), &LoadOptions::default()).unwrap();
    assert_eq!(v.sample_type(), crate::volume::SampleType::F32);
    assert_eq!(v.value(0, 0, 0, 0), 0.0);
    assert_eq!(v.value(0, 0, 1, 0), 512.0 - 1024.0);
}

#[test]
fn a_broken_file_in_a_series_is_named() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.dcm", &ct_slice(0.0, 0, 1, "1.2.3.9", &[]));
    write(dir.path(), "junk.dcm", b"not dicom at all");
    let e = load_dir(dir.path(), &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string().starts_with("junk.dcm: not a DICOM file"),
        "{e}"
    );
}

#[test]
fn folders_without_images_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let f = file(EXPLICIT_LE, &[st(0x0008, 0x0060, b"CS", "RTSTRUCT")]);
    write(dir.path(), "rs.dcm", &f);
    let e = load_dir(dir.path(), &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("holds an image"), "{e}");
    assert!(dir_has_dicom(dir.path()));
    let empty = tempfile::tempdir().unwrap();
    assert!(!dir_has_dicom(empty.path()));
}

/// Deterministic xorshift for the corruption sweep.
fn rng(seed: &mut u64) -> u64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    *seed
}

#[test]
fn every_prefix_and_corruption_is_an_error_or_a_volume_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    // A file with a sequence, to exercise nesting in the scan.
    let mut item = Vec::new();
    item.extend_from_slice(&[0xFE, 0xFF, 0x00, 0xE0, 0xFF, 0xFF, 0xFF, 0xFF]);
    item.extend(st(0x0028, 0x1053, b"DS", "1"));
    item.extend_from_slice(&[0xFE, 0xFF, 0x0D, 0xE0, 0, 0, 0, 0]);
    item.extend_from_slice(&[0xFE, 0xFF, 0xDD, 0xE0, 0, 0, 0, 0]);
    let mut sq = vec![
        0x08, 0x00, 0x15, 0x11, b'S', b'Q', 0, 0, 0xFF, 0xFF, 0xFF, 0xFF,
    ];
    sq.extend(item);
    let good = ct_slice(0.0, 5, 1, "1.2.3.9", &[sq]);
    let opts = LoadOptions {
        max_bytes: 1 << 20,
        ..Default::default()
    };
    let p = dir.path().join("x.dcm");
    for n in 0..good.len() {
        std::fs::write(&p, &good[..n]).unwrap();
        let _ = load_file(&p, &opts);
    }
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    for _ in 0..400 {
        let mut f = good.clone();
        for _ in 0..1 + rng(&mut seed) % 4 {
            let i = (rng(&mut seed) as usize) % f.len();
            f[i] = rng(&mut seed) as u8;
        }
        std::fs::write(&p, &f).unwrap();
        if let Ok(v) = load_file(&p, &opts) {
            assert!(v.bytes_in_memory() <= 1 << 20);
        }
    }
    std::fs::write(&p, &good).unwrap();
    assert!(load_file(&p, &opts).is_ok());
}

#[test]
fn element_lengths_past_the_end_never_reach_the_parser() {
    let dir = tempfile::tempdir().unwrap();
    // A valid image followed by an element claiming 3 GiB.
    let mut f = image(2, 2, 1, true, &[0; 8], &[]);
    f.extend_from_slice(&[0xFF, 0x7F, 0x10, 0x00, b'O', b'B', 0, 0]);
    f.extend_from_slice(&(3u32 << 30).to_le_bytes());
    let p = write(dir.path(), "h.dcm", &f);
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
    // The same inside the meta group.
    let mut f = vec![0u8; 128];
    f.extend_from_slice(b"DICM");
    f.extend(el(0x0002, 0x0001, b"OB", &[0, 1]));
    let n = f.len();
    f[n - 6..n - 2].copy_from_slice(&u32::MAX.wrapping_sub(1).to_le_bytes());
    let p = write(dir.path(), "m.dcm", &f);
    let e = load_file(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
}

#[test]
fn one_bit_segmentations_unpack_to_labels() {
    // 2 frames of 4×4 bits, LSB first, packed across the frame boundary.
    let bits: Vec<u8> = (0..32)
        .map(|i| u8::from((i * 7 + i / 3) % 5 == 0))
        .collect();
    let mut px = vec![0u8; 4];
    for (i, &b) in bits.iter().enumerate() {
        px[i / 8] |= b << (i % 8);
    }
    let extra = [
        us(0x0028, 0x0100, 1),
        us(0x0028, 0x0101, 1),
        us(0x0028, 0x0102, 0),
    ];
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "seg.dcm", &image(4, 4, 2, false, &px, &extra));
    let v = load_file(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.dims(), Dims::new(4, 4, 2));
    assert_eq!(v.data(), &Samples::U8(bits.into()));
}

#[test]
fn a_data_set_without_preamble_or_file_meta_is_read() {
    let px: Vec<u8> = (0..16u16).flat_map(|i| (i * 100).to_le_bytes()).collect();
    let full = image(4, 4, 1, false, &px, &[]);
    // Drop the preamble, "DICM" and the meta group (its length is the
    // value of (0002,0000), right after "DICM").
    let meta_len = u32::from_le_bytes(full[140..144].try_into().unwrap()) as usize;
    let bare = full[144 + meta_len..].to_vec();
    let dir = tempfile::tempdir().unwrap();
    // No extension: the content says what it is, as for VTK's mr.001.
    let p = write(dir.path(), "mr.001", &bare);
    let v = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.format, "dicom");
    assert_eq!(v.dims(), Dims::new(4, 4, 1));
    let want = Volume::new(
        Dims::new(4, 4, 1),
        1,
        Samples::U16((0..16u16).map(|i| i * 100).collect()),
    )
    .unwrap();
    assert_eq!(v.data().to_f32(false), want.data().to_f32(false));
}
