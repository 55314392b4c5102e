//! Test-only writer of small explicit VR little-endian DICOM files, for
//! hostile and edge-case fixtures the real test files do not cover.

/// Explicit VR Little Endian.
pub const EXPLICIT_LE: &str = "1.2.840.10008.1.2.1";
/// CT Image Storage.
pub const CT_IMAGE: &str = "1.2.840.10008.5.1.4.1.1.2";

/// One explicit VR little-endian element.
pub fn el(group: u16, elem: u16, vr: &[u8; 2], value: &[u8]) -> Vec<u8> {
    let mut v = value.to_vec();
    if v.len() % 2 == 1 {
        v.push(if matches!(vr, b"UI" | b"OB") { 0 } else { b' ' });
    }
    let mut out = Vec::new();
    out.extend_from_slice(&group.to_le_bytes());
    out.extend_from_slice(&elem.to_le_bytes());
    out.extend_from_slice(vr);
    let short = !matches!(
        vr,
        b"OB" | b"OW" | b"OF" | b"OD" | b"OL" | b"SQ" | b"UN" | b"UT" | b"UC" | b"UR"
    );
    if short {
        out.extend_from_slice(&(v.len() as u16).to_le_bytes());
    } else {
        out.extend_from_slice(&[0, 0]);
        out.extend_from_slice(&(v.len() as u32).to_le_bytes());
    }
    out.extend_from_slice(&v);
    out
}

/// A US element.
pub fn us(group: u16, elem: u16, v: u16) -> Vec<u8> {
    el(group, elem, b"US", &v.to_le_bytes())
}

/// A string element (DS, IS, CS, UI, LO...).
pub fn st(group: u16, elem: u16, vr: &[u8; 2], v: &str) -> Vec<u8> {
    el(group, elem, vr, v.as_bytes())
}

/// A whole file: preamble, DICM, meta group for `ts`, then `elements`
/// (which must be in ascending tag order).
pub fn file(ts: &str, elements: &[Vec<u8>]) -> Vec<u8> {
    let mut meta = Vec::new();
    meta.extend(el(0x0002, 0x0001, b"OB", &[0, 1]));
    meta.extend(st(0x0002, 0x0002, b"UI", CT_IMAGE));
    meta.extend(st(0x0002, 0x0003, b"UI", "1.2.3.4.5.6"));
    meta.extend(st(0x0002, 0x0010, b"UI", ts));
    let mut out = vec![0u8; 128];
    out.extend_from_slice(b"DICM");
    out.extend(el(
        0x0002,
        0x0000,
        b"UL",
        &(meta.len() as u32).to_le_bytes(),
    ));
    out.extend(meta);
    for e in elements {
        out.extend_from_slice(e);
    }
    out
}

/// A CT-like image: `rows`×`cols`×`frames` 16-bit samples, the given pixel
/// bytes, and `extra` elements (sorted in with the image module's own; one with
/// the same tag as a default replaces it).
pub fn image(
    rows: u16,
    cols: u16,
    frames: u32,
    signed: bool,
    px: &[u8],
    extra: &[Vec<u8>],
) -> Vec<u8> {
    let mut els: Vec<Vec<u8>> = vec![
        st(0x0008, 0x0016, b"UI", CT_IMAGE),
        st(0x0008, 0x0018, b"UI", "1.2.3.4.5.6"),
        st(0x0008, 0x0060, b"CS", "CT"),
        st(0x0020, 0x000E, b"UI", "1.2.3.9"),
    ];
    if frames != 1 {
        els.push(st(0x0028, 0x0008, b"IS", &frames.to_string()));
    }
    els.extend([
        us(0x0028, 0x0002, 1),
        st(0x0028, 0x0004, b"CS", "MONOCHROME2"),
        us(0x0028, 0x0010, rows),
        us(0x0028, 0x0011, cols),
        us(0x0028, 0x0100, 16),
        us(0x0028, 0x0101, 16),
        us(0x0028, 0x0102, 15),
        us(0x0028, 0x0103, signed as u16),
    ]);
    // Extras go after the defaults, so that (the sort being stable) an
    // extra with the same tag comes later and replaces the default.
    els.extend(extra.iter().cloned());
    els.sort_by_key(|e| {
        (
            u16::from_le_bytes([e[0], e[1]]),
            u16::from_le_bytes([e[2], e[3]]),
        )
    });
    els.push(el(0x7FE0, 0x0010, b"OW", px));
    file(EXPLICIT_LE, &els)
}
