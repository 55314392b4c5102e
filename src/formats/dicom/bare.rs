//! Data sets with no preamble and no file meta group: what ACR-NEMA-era
//! scanners and old toolkits wrote (VTK's `mr.001`). The standard reader
//! wants "DICM" and a transfer syntax, so such a file is given both: a
//! preamble and a minimal meta group naming the transfer syntax its first
//! elements show (implicit or explicit VR little endian), followed by the
//! data set unchanged. Nothing is guessed beyond that; the walk in
//! [`super::scan`] then checks every length as it does for any file.

/// Implicit VR Little Endian, the default transfer syntax.
const IMPLICIT_LE: &str = "1.2.840.10008.1.2";
/// Explicit VR Little Endian.
const EXPLICIT_LE: &str = "1.2.840.10008.1.2.1";
/// Elements looked at to recognise a bare data set.
const SNIFF_ELEMENTS: usize = 3;

/// One element header at `at`: (group, element, value length, header bytes),
/// read as explicit VR when `explicit`, else implicit.
fn element(b: &[u8], at: usize, explicit: bool) -> Option<(u16, u16, u32, usize)> {
    let g = u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?);
    let e = u16::from_le_bytes(b.get(at + 2..at + 4)?.try_into().ok()?);
    if !explicit {
        let len = u32::from_le_bytes(b.get(at + 4..at + 8)?.try_into().ok()?);
        return Some((g, e, len, 8));
    }
    let vr = b.get(at + 4..at + 6)?;
    if matches!(
        vr,
        b"OB" | b"OW" | b"OF" | b"OD" | b"OL" | b"SQ" | b"UN" | b"UT" | b"UC" | b"UR"
    ) {
        let len = u32::from_le_bytes(b.get(at + 8..at + 12)?.try_into().ok()?);
        Some((g, e, len, 12))
    } else {
        let len = u16::from_le_bytes(b.get(at + 6..at + 8)?.try_into().ok()?);
        Some((g, e, len as u32, 8))
    }
}

fn is_vr(b: &[u8]) -> bool {
    b.len() == 2 && b[0].is_ascii_uppercase() && b[1].is_ascii_uppercase()
}

/// The transfer syntax of a bare data set at the start of `b`, if it is
/// one: its first elements have defined lengths, fit in the file, start in
/// group 0008 (identifying) or 0010 and rise in tag order.
pub fn bare_syntax(b: &[u8]) -> Option<&'static str> {
    syntax(b, false)
}

/// [`bare_syntax`] on the first bytes of a file only: an element running
/// past them ends the look, not the match.
pub fn sniff(head: &[u8]) -> bool {
    syntax(head, true).is_some()
}

fn syntax(b: &[u8], partial: bool) -> Option<&'static str> {
    if b.get(128..132) == Some(b"DICM") || b.get(..4) == Some(b"DICM") {
        return None;
    }
    let explicit = is_vr(b.get(4..6)?);
    let (g0, _, _, _) = element(b, 0, explicit)?;
    if !matches!(g0, 0x0008 | 0x0010) {
        return None;
    }
    let mut at = 0usize;
    let mut last = 0u32;
    for n in 0..SNIFF_ELEMENTS {
        let Some((g, e, len, head)) = element(b, at, explicit) else {
            // A file of fewer elements than looked for: enough if one was read.
            return (n > 0).then_some(if explicit { EXPLICIT_LE } else { IMPLICIT_LE });
        };
        let tag = (g as u32) << 16 | e as u32;
        if len == u32::MAX || tag < last || g < 0x0008 {
            return None;
        }
        last = tag;
        at = at.checked_add(head)?.checked_add(len as usize)?;
        if at > b.len() {
            return (partial && n > 1).then_some(if explicit { EXPLICIT_LE } else { IMPLICIT_LE });
        }
    }
    Some(if explicit { EXPLICIT_LE } else { IMPLICIT_LE })
}

/// The string value of a top-level element (group 0008) of a bare data set.
fn find_uid(b: &[u8], explicit: bool, want: (u16, u16)) -> Option<String> {
    let mut at = 0usize;
    while let Some((g, e, len, head)) = element(b, at, explicit) {
        if g > want.0 || len == u32::MAX {
            return None;
        }
        let start = at + head;
        let end = start.checked_add(len as usize)?;
        if (g, e) == want {
            let s = String::from_utf8_lossy(b.get(start..end)?);
            return Some(s.trim_end_matches(['\0', ' ']).to_string());
        }
        at = end;
    }
    None
}

fn meta_element(group: u16, elem: u16, vr: &[u8; 2], value: &[u8]) -> Vec<u8> {
    let mut v = value.to_vec();
    if v.len() % 2 == 1 {
        v.push(0);
    }
    let mut out = Vec::with_capacity(12 + v.len());
    out.extend_from_slice(&group.to_le_bytes());
    out.extend_from_slice(&elem.to_le_bytes());
    out.extend_from_slice(vr);
    if vr == b"OB" {
        out.extend_from_slice(&[0, 0]);
        out.extend_from_slice(&(v.len() as u32).to_le_bytes());
    } else {
        out.extend_from_slice(&(v.len() as u16).to_le_bytes());
    }
    out.extend_from_slice(&v);
    out
}

/// The file with a preamble and a meta group put in front, when it is a
/// bare data set; None when it is not one.
pub fn wrap(b: &[u8]) -> Option<Vec<u8>> {
    let ts = bare_syntax(b)?;
    let explicit = ts == EXPLICIT_LE;
    let class = find_uid(b, explicit, (0x0008, 0x0016))
        .unwrap_or_else(|| "1.2.840.10008.5.1.4.1.1.7".into());
    let instance = find_uid(b, explicit, (0x0008, 0x0018))
        .unwrap_or_else(|| "1.2.826.0.1.3680043.2.1143".into());
    let mut meta = Vec::new();
    meta.extend(meta_element(0x0002, 0x0001, b"OB", &[0, 1]));
    meta.extend(meta_element(0x0002, 0x0002, b"UI", class.as_bytes()));
    meta.extend(meta_element(0x0002, 0x0003, b"UI", instance.as_bytes()));
    meta.extend(meta_element(0x0002, 0x0010, b"UI", ts.as_bytes()));
    let mut out = Vec::with_capacity(b.len() + 132 + 12 + meta.len());
    out.resize(128, 0);
    out.extend_from_slice(b"DICM");
    out.extend(meta_element(
        0x0002,
        0x0000,
        b"UL",
        &(meta.len() as u32).to_le_bytes(),
    ));
    out.extend(meta);
    out.extend_from_slice(b);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn implicit(group: u16, elem: u16, value: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&group.to_le_bytes());
        out.extend_from_slice(&elem.to_le_bytes());
        out.extend_from_slice(&(value.len() as u32).to_le_bytes());
        out.extend_from_slice(value);
        out
    }

    #[test]
    fn an_implicit_data_set_is_recognised_and_wrapped() {
        let mut b = implicit(0x0008, 0x0008, b"ORIGINAL\\PRIMARY");
        b.extend(implicit(0x0008, 0x0016, b"1.2.840.10008.5.1.4.1.1.4\0"));
        b.extend(implicit(0x0008, 0x0018, b"1.2.3.4"));
        b.extend(implicit(0x0028, 0x0010, &4u16.to_le_bytes()));
        assert_eq!(bare_syntax(&b), Some(IMPLICIT_LE));
        let w = wrap(&b).unwrap();
        assert_eq!(&w[128..132], b"DICM");
        assert!(w.ends_with(&b));
        let text = String::from_utf8_lossy(&w);
        assert!(
            text.contains("1.2.840.10008.5.1.4.1.1.4"),
            "SOP class copied into the meta group"
        );
    }

    #[test]
    fn other_files_are_not_taken_for_bare_data_sets() {
        assert_eq!(bare_syntax(b"NRRD0004\ntype: uchar\n"), None);
        assert_eq!(bare_syntax(&[0u8; 600]), None);
        let mut dicm = vec![0u8; 128];
        dicm.extend_from_slice(b"DICM");
        assert_eq!(bare_syntax(&dicm), None);
        // Right group, but a length past the end of the file.
        let mut b = implicit(0x0008, 0x0008, b"AB");
        b[4..8].copy_from_slice(&1_000_000u32.to_le_bytes());
        assert_eq!(bare_syntax(&b), None);
        // Tags going backwards.
        let mut b = implicit(0x0008, 0x0020, b"AB");
        b.extend(implicit(0x0008, 0x0010, b"AB"));
        assert_eq!(bare_syntax(&b), None);
    }
}
