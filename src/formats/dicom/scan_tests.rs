use super::super::testfile::{el, file, st, EXPLICIT_LE};
use super::*;

#[test]
fn finds_transfer_syntax_and_pixels() {
    let px = vec![0u8; 32];
    let f = file(EXPLICIT_LE, &[el(0x7FE0, 0x0010, b"OW", &px)]);
    let s = scan(&f, &LoadOptions::default()).unwrap();
    assert_eq!(s.ts_uid, EXPLICIT_LE);
    assert!(s.has_pixels);
    assert_eq!(s.pixel_len, Some(32));
    assert!(!s.big_endian);
}

#[test]
fn not_dicom_is_invalid_and_says_what_it_found() {
    let e = scan(b"hello world", &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    assert!(e.to_string().contains("DICM"), "{e}");
    assert!(e.to_string().contains("hello wo"), "{e}");
}

#[test]
fn a_length_past_the_end_is_truncated_not_allocated() {
    // An OB element that claims 4 GiB in a file of a few hundred bytes.
    let mut f = file(EXPLICIT_LE, &[]);
    f.extend_from_slice(&[0x09, 0x00, 0x10, 0x00, b'O', b'B', 0, 0]);
    f.extend_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    f.extend_from_slice(&[1, 2, 3]);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 0xFFFF_FFF0,
                actual: 3,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn lengths_inside_sequences_are_checked() {
    // SQ of undefined length, one item of undefined length holding an
    // element that claims too much.
    let mut f = file(EXPLICIT_LE, &[]);
    f.extend_from_slice(&[0x08, 0x00, 0x15, 0x11, b'S', b'Q', 0, 0]);
    f.extend_from_slice(&UNDEFINED.to_le_bytes());
    f.extend_from_slice(&[0xFE, 0xFF, 0x00, 0xE0]);
    f.extend_from_slice(&UNDEFINED.to_le_bytes());
    f.extend_from_slice(&[0x08, 0x00, 0x50, 0x11, b'U', b'T', 0, 0]);
    f.extend_from_slice(&1_000_000u32.to_le_bytes());
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
}

#[test]
fn encapsulated_fragments_are_skipped_not_parsed() {
    let mut px = Vec::new();
    // Basic offset table (empty), one fragment of 6 bytes that looks
    // like a header claiming a huge length, then the delimiter.
    px.extend_from_slice(&[0xFE, 0xFF, 0x00, 0xE0, 0, 0, 0, 0]);
    px.extend_from_slice(&[0xFE, 0xFF, 0x00, 0xE0, 6, 0, 0, 0]);
    px.extend_from_slice(&[0x10, 0x00, 0xFF, 0xFF, 0xFF, 0xFF]);
    px.extend_from_slice(&[0xFE, 0xFF, 0xDD, 0xE0, 0, 0, 0, 0]);
    let mut f = file("1.2.840.10008.1.2.5", &[]);
    f.extend_from_slice(&[0xE0, 0x7F, 0x10, 0x00, b'O', b'B', 0, 0]);
    f.extend_from_slice(&UNDEFINED.to_le_bytes());
    f.extend_from_slice(&px);
    let s = scan(&f, &LoadOptions::default()).unwrap();
    assert!(s.has_pixels);
    assert_eq!(s.pixel_len, None);
    // A fragment longer than the file is caught.
    let n = f.len();
    f[n - 18] = 200;
    assert!(matches!(
        scan(&f, &LoadOptions::default()),
        Err(FormatError::Truncated { .. })
    ));
}

#[test]
fn binary_values_of_a_broken_length_are_refused() {
    // PixelRepresentation as UL of 2 bytes, then encapsulated pixel
    // data: the parser would read 0 values, go on 2 bytes early and take
    // the pixel data's VR and length bytes for a 4 GiB OB length.
    let mut f = file(EXPLICIT_LE, &[el(0x0028, 0x0103, b"UL", &[0, 0])]);
    f.extend_from_slice(&[0xE0, 0x7F, 0x10, 0x00, b'O', b'B', 0, 0]);
    f.extend_from_slice(&UNDEFINED.to_le_bytes());
    f.extend_from_slice(&[0xFE, 0xFF, 0xDD, 0xE0, 0, 0, 0, 0]);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    assert!(e.to_string().contains("(0028,0103)"), "{e}");
    assert!(e.to_string().contains("multiple of 4"), "{e}");
    // The same in implicit VR, where the dictionary gives US: 3 bytes.
    let mut f = file("1.2.840.10008.1.2", &[]);
    f.extend_from_slice(&[0x28, 0x00, 0x10, 0x00, 3, 0, 0, 0, 1, 0, 0]);
    f.extend_from_slice(&[0x28, 0x00, 0x11, 0x00, 2, 0, 0, 0, 1, 0]);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("multiple of 2"), "{e}");
    // A bare implicit data set (the fuzz find): (FFFE,0000) at the top
    // level is a group length, UL, so its 2 bytes would desync the parser.
    let bare: [u8; 41] = [
        0x08, 0, 0x19, 0, 0, 0, 0, 0, 0xff, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0xfe,
        0xff, 0, 0, 2, 0, 0, 0, 0xfe, 0, 2, 0, 0, 0, 0xfe, 0xff, 0,
    ];
    let mut f = file("1.2.840.10008.1.2", &[]);
    f.extend_from_slice(&bare);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("(FFFE,0000)"), "{e}");
    assert!(e.to_string().contains("multiple of 4"), "{e}");
    // Whole multiples are fine.
    let f = file(EXPLICIT_LE, &[el(0x0028, 0x0103, b"US", &[0, 0])]);
    scan(&f, &LoadOptions::default()).unwrap();
}

/// A meta group from `elements` with a group length that covers them all.
fn meta(elements: &[Vec<u8>]) -> Vec<u8> {
    let body: Vec<u8> = elements.concat();
    let mut out = vec![0u8; 128];
    out.extend_from_slice(b"DICM");
    out.extend(el(
        0x0002,
        0x0000,
        b"UL",
        &(body.len() as u32).to_le_bytes(),
    ));
    out.extend(body);
    out
}

#[test]
fn the_data_set_starts_where_the_group_length_says() {
    use std::io::Write;
    // An element of another group inside the meta group's length:
    // dicom-object reads it as part of the group, so the deflated data
    // set starts after it, not at it.
    let mut f = meta(&[
        el(0x0002, 0x0001, b"OB", &[0, 1]),
        st(0x0002, 0x0010, b"UI", DEFLATED_LE),
        el(0x0033, 0x0012, b"UI", b"1.2.3.4"),
    ]);
    let mut z = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::fast());
    z.write_all(&el(0x7FE0, 0x0010, b"OW", &[0; 32])).unwrap();
    f.extend_from_slice(&z.finish().unwrap());
    let s = scan(&f, &LoadOptions::default()).unwrap();
    assert_eq!(s.ts_uid, DEFLATED_LE);
    assert_eq!(s.pixel_len, Some(32));
    // An element in the data set that claims more than it holds is
    // then found (the fuzz find: the walk used to inflate from the
    // wrong byte and never saw it).
    let bytes =
        include_bytes!("../../../tests/hostile/dicom_meta_group_length_hides_deflate_start.dcm");
    let e = scan(bytes, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(e, FormatError::Truncated { .. } | FormatError::Invalid(_)),
        "{e}"
    );
    // A group length past the end of the file.
    let mut f = meta(&[st(0x0002, 0x0010, b"UI", EXPLICIT_LE)]);
    f[140..144].copy_from_slice(&1000u32.to_le_bytes());
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
}

#[test]
fn item_tags_at_data_set_level_are_read_as_the_parser_reads_them() {
    // A sequence delimiter at the top level with a length: dicom-parser
    // reads it as an element and allocates that length (the fuzz find).
    let mut f = file(EXPLICIT_LE, &[el(0x0008, 0x0060, b"CS", b"OT")]);
    f.extend_from_slice(&[0xFE, 0xFF, 0xDD, 0xE0]);
    f.extend_from_slice(&0xAC06_0200u32.to_le_bytes());
    f.extend_from_slice(&[0; 16]);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 0xAC06_0200,
                ..
            }
        ),
        "{e}"
    );
    // The same for an item tag at the top level.
    let n = f.len();
    f[n - 24..n - 20].copy_from_slice(&[0xFE, 0xFF, 0x00, 0xE0]);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
    // An item delimiter at the top level is skipped, length and all.
    let mut f = file(EXPLICIT_LE, &[]);
    f.extend_from_slice(&[0xFE, 0xFF, 0x0D, 0xE0]);
    f.extend_from_slice(&0xFFFF_0000u32.to_le_bytes());
    f.extend(el(0x7FE0, 0x0010, b"OW", &[0; 8]));
    assert_eq!(
        scan(&f, &LoadOptions::default()).unwrap().pixel_len,
        Some(8)
    );
}

#[test]
fn undefined_length_un_is_walked_in_the_data_set_encoding() {
    // Explicit VR: a UN of undefined length holding an item with an OB
    // that claims 4 GiB. Read as implicit VR, the OB's header would give
    // a length of "OB\0\0" (16975 bytes), which the padding covers.
    let mut f = file(EXPLICIT_LE, &[]);
    f.extend_from_slice(&[0x09, 0x00, 0x10, 0x00, b'U', b'N', 0, 0]);
    f.extend_from_slice(&UNDEFINED.to_le_bytes());
    f.extend_from_slice(&[0xFE, 0xFF, 0x00, 0xE0]);
    f.extend_from_slice(&UNDEFINED.to_le_bytes());
    f.extend_from_slice(&[0x09, 0x00, 0x00, 0x10, b'O', b'B', 0, 0]);
    f.extend_from_slice(&0xF000_0000u32.to_le_bytes());
    f.resize(f.len() + 20_000, 0);
    let e = scan(&f, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 0xF000_0000,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn deflate_bomb_hits_the_cap() {
    use std::io::Write;
    let mut inner = Vec::new();
    inner.extend_from_slice(&[0x09, 0x00, 0x10, 0x00, b'O', b'B', 0, 0]);
    inner.extend_from_slice(&(8u32 << 20).to_le_bytes());
    inner.resize(inner.len() + (8 << 20), 0);
    let mut z = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::fast());
    z.write_all(&inner).unwrap();
    let mut f = file(DEFLATED_LE, &[]);
    f.extend_from_slice(&z.finish().unwrap());
    let opts = LoadOptions {
        max_bytes: 1 << 20,
        ..Default::default()
    };
    let e = scan(&f, &opts).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    let s = scan(&f, &LoadOptions::default()).unwrap();
    assert!(!s.has_pixels);
}
