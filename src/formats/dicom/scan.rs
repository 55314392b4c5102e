//! A bounds check of a DICOM file's element structure, run before the bytes
//! are handed to dicom-object.
//!
//! dicom-object allocates each element's value at the length its header
//! claims before it reads the bytes, so a 300-byte file that claims a 4 GiB
//! element would make it zero 4 GiB first. This walk reads only element
//! headers (tag, VR, length), descends into sequences and items, and refuses
//! any length that runs past the end of the file. It also finds the preamble,
//! the transfer syntax and the top-level pixel data element, whose declared
//! length gives the precise "file is short" error.

use super::super::{FormatError, LoadOptions, Result};
use dicom_core::dictionary::{DataDictionary, DataDictionaryEntry};
use dicom_core::{Tag, VR};
use dicom_dictionary_std::StandardDataDictionary;
use std::io::Read;

/// Implicit VR Little Endian.
pub const IMPLICIT_LE: &str = "1.2.840.10008.1.2";
/// Explicit VR Big Endian (retired, still met).
pub const EXPLICIT_BE: &str = "1.2.840.10008.1.2.2";
/// Deflated Explicit VR Little Endian.
pub const DEFLATED_LE: &str = "1.2.840.10008.1.2.1.99";

/// What the walk found.
#[derive(Debug, Clone, PartialEq)]
pub struct Scanned {
    /// Transfer syntax UID from the file meta group, trimmed.
    pub ts_uid: String,
    /// The data set's samples are big-endian.
    pub big_endian: bool,
    /// A top-level PixelData element is present.
    pub has_pixels: bool,
    /// Declared length of the top-level native PixelData; None when the
    /// pixel data is encapsulated (compressed) or absent.
    pub pixel_len: Option<u64>,
    /// The file holds FloatPixelData or DoubleFloatPixelData instead.
    pub float_pixels: bool,
    /// Where the header of the top-level PixelData element starts in the
    /// bytes walked; None when it is absent or the data set is deflated.
    pub pixel_at: Option<usize>,
}

/// The byte offset where the file meta group starts (after "DICM"), or None
/// when the file has no DICM marker at byte 128 (or, without preamble, at 0).
pub fn meta_start(bytes: &[u8]) -> Option<usize> {
    if bytes.get(128..132) == Some(b"DICM") {
        Some(132)
    } else if bytes.get(0..4) == Some(b"DICM") {
        Some(4)
    } else {
        None
    }
}

/// Walk the whole file. Errors: not DICOM, a length past the end
/// ([`FormatError::Truncated`]), a deflated data set over the memory cap.
pub fn scan(bytes: &[u8], opts: &LoadOptions) -> Result<Scanned> {
    let start = meta_start(bytes).ok_or_else(|| {
        FormatError::invalid(format!(
            "not a DICOM file: no \"DICM\" marker at byte 128 (the file starts with {})",
            describe_start(bytes)
        ))
    })?;
    let mut found = Found::default();
    let data_start = match meta_by_length(bytes, start, &mut found)? {
        Some(end) => end,
        None => walk(bytes, start, Mode::META, &mut found)?,
    };
    let ts = found.ts_uid.clone().ok_or_else(|| {
        FormatError::invalid("the file meta group has no transfer syntax (0002,0010)")
    })?;
    let mut found = Found::default();
    let data_start = data_start.min(bytes.len());
    let rest = &bytes[data_start..];
    if ts == DEFLATED_LE {
        let inflated = inflate(rest, opts.max_bytes)?;
        walk(&inflated, 0, Mode::EXPLICIT_LE, &mut found)?;
        // The offsets are in the inflated bytes, not in the file.
        found.pixel_at = None;
    } else {
        walk(rest, 0, data_set_mode(&ts), &mut found)?;
        found.pixel_at = found.pixel_at.map(|p| data_start + p);
    }
    Ok(found.into_scanned(ts))
}

/// Walk the data set from `at` (the start of a top-level element) to the
/// end, as [`scan`] does for the whole file: the bounds check for a read
/// of the pixel data alone, from where the whole-file walk found it. The
/// data set must not be deflated.
pub fn scan_from(bytes: &[u8], at: usize, ts_uid: &str) -> Result<Scanned> {
    let mut found = Found::default();
    walk(
        bytes.get(at..).unwrap_or_default(),
        0,
        data_set_mode(ts_uid),
        &mut found,
    )?;
    found.pixel_at = found.pixel_at.map(|p| at + p);
    Ok(found.into_scanned(ts_uid.to_string()))
}

/// How the (not deflated) data set of a transfer syntax is encoded.
fn data_set_mode(ts: &str) -> Mode {
    match ts {
        IMPLICIT_LE => Mode::IMPLICIT_LE,
        EXPLICIT_BE => Mode::EXPLICIT_BE,
        _ => Mode::EXPLICIT_LE,
    }
}

/// Walk the file meta group the way dicom-object reads it: (0002,0000)
/// gives the group's length, every element within that length belongs to
/// the group whatever its tag, and the data set starts after the element
/// that reaches it. Returns where the data set starts, or None when the
/// group has no length element (dicom-object then refuses the file, and
/// the walk stops at the first element outside group 0002).
fn meta_by_length(d: &[u8], start: usize, found: &mut Found) -> Result<Option<usize>> {
    let le16 = |p: usize| d.get(p..p + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let le32 = |p: usize| {
        d.get(p..p + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    match d.get(start..start + 8) {
        Some([0x02, 0, 0, 0, b'U', b'L', 4, 0]) => {}
        _ => return Ok(None),
    }
    let Some(group_len) = le32(start + 8) else {
        return Ok(None);
    };
    let short = || FormatError::Truncated {
        what: format!("the file meta group of {group_len} bytes"),
        expected: group_len as u64,
        actual: d.len().saturating_sub(start + 12) as u64,
    };
    let mut pos = start + 12;
    let mut total = 0u32;
    while total < group_len {
        let (Some(group), Some(elem)) = (le16(pos), le16(pos + 2)) else {
            return Err(short());
        };
        let tag = Tag(group, elem);
        let vr = [*d.get(pos + 4).unwrap_or(&0), *d.get(pos + 5).unwrap_or(&0)];
        let (len, header) = if group == 0xFFFE {
            (le32(pos + 4), 8)
        } else if short_vr(vr) {
            (le16(pos + 6).map(u32::from), 8)
        } else {
            (le32(pos + 8), 12)
        };
        let len = len.ok_or_else(short)?;
        if len == UNDEFINED {
            return Err(FormatError::invalid(format!(
                "{} in the file meta group has an undefined length",
                name_of(tag)
            )));
        }
        pos += header;
        check_fits(tag, len as u64, d.len() - pos.min(d.len()))?;
        if tag == Tag(0x0002, 0x0010) {
            let s = String::from_utf8_lossy(&d[pos..pos + len as usize]);
            found.ts_uid = Some(s.trim_matches(['\0', ' ']).to_string());
        }
        pos += len as usize;
        total = total.saturating_add(header as u32).saturating_add(len);
    }
    Ok(Some(pos))
}

fn describe_start(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "nothing: it is empty".into();
    }
    let head: String = bytes
        .iter()
        .take(8)
        .map(|&b| {
            if b.is_ascii_graphic() || b == b' ' {
                b as char
            } else {
                '.'
            }
        })
        .collect();
    format!("\"{head}\", {} bytes in all", bytes.len())
}

/// Inflate a deflated data set, refusing more than `cap` bytes.
fn inflate(data: &[u8], cap: u64) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    flate2::read::DeflateDecoder::new(data)
        .take(cap.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(|e| FormatError::invalid(format!("deflated data set is corrupt: {e}")))?;
    if out.len() as u64 > cap {
        return Err(FormatError::TooLarge {
            what: "the deflated data set".into(),
            needed: out.len() as u64,
            cap,
        });
    }
    Ok(out)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Mode {
    implicit: bool,
    big: bool,
    meta: bool,
}

impl Mode {
    const META: Mode = Mode {
        implicit: false,
        big: false,
        meta: true,
    };
    const EXPLICIT_LE: Mode = Mode {
        implicit: false,
        big: false,
        meta: false,
    };
    const EXPLICIT_BE: Mode = Mode {
        implicit: false,
        big: true,
        meta: false,
    };
    const IMPLICIT_LE: Mode = Mode {
        implicit: true,
        big: false,
        meta: false,
    };
}

#[derive(Default)]
struct Found {
    ts_uid: Option<String>,
    /// Some(None): encapsulated; Some(Some(n)): native of n bytes.
    pixels: Option<Option<u64>>,
    /// Offset of the top-level pixel data element's header.
    pixel_at: Option<usize>,
    float_pixels: bool,
}

impl Found {
    fn into_scanned(self, ts_uid: String) -> Scanned {
        Scanned {
            big_endian: ts_uid == EXPLICIT_BE,
            ts_uid,
            has_pixels: self.pixels.is_some(),
            pixel_len: self.pixels.flatten(),
            float_pixels: self.float_pixels,
            pixel_at: self.pixel_at,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Seq,
    Item,
    Fragments,
}

#[derive(Debug, Clone, Copy)]
struct Frame {
    kind: Kind,
    implicit: bool,
    /// End offset for defined-length containers.
    end: Option<usize>,
}

const UNDEFINED: u32 = 0xFFFF_FFFF;

/// VRs with a 2-byte length in explicit VR (PS3.5 7.1.2); all others,
/// unknown ones included, have 2 reserved bytes and a 4-byte length, as
/// dicom-parser reads them.
fn short_vr(vr: [u8; 2]) -> bool {
    const SHORT: [&[u8; 2]; 21] = [
        b"AE", b"AS", b"AT", b"CS", b"DA", b"DS", b"DT", b"FL", b"FD", b"IS", b"LO", b"LT", b"PN",
        b"SH", b"SL", b"SS", b"ST", b"TM", b"UI", b"UL", b"US",
    ];
    SHORT.contains(&&vr)
}

/// Bytes per value of the binary VRs (1 for the others). dicom-parser reads
/// `length / size` values but counts the whole length as read, so a length
/// that is not a multiple leaves it reading the next header from the wrong
/// byte, and allocating whatever length it finds there.
fn value_size(vr: [u8; 2]) -> u32 {
    match &vr {
        b"US" | b"SS" | b"OW" => 2,
        b"UL" | b"SL" | b"FL" | b"OL" | b"OF" | b"AT" => 4,
        b"FD" | b"OD" | b"SV" | b"UV" | b"OV" => 8,
        _ => 1,
    }
}

/// The VR dicom-parser reads an implicit VR element with.
fn implicit_vr(tag: Tag) -> [u8; 2] {
    if tag == Tag(0x7FE0, 0x0010) || (tag.0 >> 8 == 0x60 && tag.1 == 0x3000) {
        return *b"OW";
    }
    StandardDataDictionary
        .by_tag(tag)
        .map_or(*b"UN", |e| e.vr().relaxed().to_bytes())
}

fn dict_says_sequence(tag: Tag) -> bool {
    StandardDataDictionary
        .by_tag(tag)
        .is_some_and(|e| e.vr().relaxed() == VR::SQ)
}

fn name_of(tag: Tag) -> String {
    if tag == Tag(0x7FE0, 0x0010) {
        return "pixel data (7FE0,0010)".into();
    }
    let name = StandardDataDictionary.by_tag(tag).map(|e| e.alias());
    match name {
        Some(n) => format!("element {n} ({:04X},{:04X})", tag.0, tag.1),
        None => format!("element ({:04X},{:04X})", tag.0, tag.1),
    }
}

/// Walk elements from `pos`. In meta mode, stops at the first element
/// outside group 0002 and returns its offset; otherwise returns the end.
fn walk(d: &[u8], pos: usize, base: Mode, found: &mut Found) -> Result<usize> {
    let mut w = Walk {
        d,
        pos,
        base,
        stack: Vec::new(),
        found,
    };
    loop {
        if let Some(end) = w.step()? {
            return Ok(end);
        }
    }
}

/// The state of one walk: where it is and the containers it is inside.
struct Walk<'a> {
    d: &'a [u8],
    pos: usize,
    base: Mode,
    stack: Vec<Frame>,
    found: &'a mut Found,
}

impl Walk<'_> {
    fn u16_at(&self, p: usize) -> Option<u16> {
        let b: [u8; 2] = self.d.get(p..p + 2)?.try_into().ok()?;
        Some(if self.base.big {
            u16::from_be_bytes(b)
        } else {
            u16::from_le_bytes(b)
        })
    }

    fn u32_at(&self, p: usize) -> Option<u32> {
        let b: [u8; 4] = self.d.get(p..p + 4)?.try_into().ok()?;
        Some(if self.base.big {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    fn remaining(&self) -> usize {
        self.d.len() - self.pos
    }

    fn push(&mut self, kind: Kind, implicit: bool, end: Option<usize>) {
        self.stack.push(Frame {
            kind,
            implicit,
            end,
        });
    }

    /// One element or item header and what it holds; Some(offset) where
    /// the walk ends.
    fn step(&mut self) -> Result<Option<usize>> {
        while let Some(f) = self.stack.last() {
            match f.end {
                Some(end) if self.pos >= end => {
                    self.stack.pop();
                }
                _ => break,
            }
        }
        // Fewer than 8 bytes cannot hold a header: trailing padding, which
        // the parser reports itself if it minds.
        if self.d.len().saturating_sub(self.pos) < 8 {
            return Ok(Some(self.d.len()));
        }
        let implicit = self.stack.last().map_or(self.base.implicit, |f| f.implicit);
        let (Some(group), Some(elem)) = (self.u16_at(self.pos), self.u16_at(self.pos + 2)) else {
            return Ok(Some(self.d.len()));
        };
        let tag = Tag(group, elem);
        if self.base.meta && group != 0x0002 {
            return Ok(Some(self.pos));
        }
        // dicom-parser expects item headers only directly inside a sequence
        // or pixel data. At data set level (the top, or inside an item) an
        // item delimiter is skipped, and any other FFFE tag is read as a
        // plain element: its value read at its length, or, when undefined,
        // a sequence.
        let data_set_level = self.stack.last().is_none_or(|f| f.kind == Kind::Item);
        if group == 0xFFFE && elem != 0xE00D && data_set_level {
            self.item_tag_as_element(tag, implicit)?;
        } else if group == 0xFFFE {
            self.item_tag(tag, implicit)?;
        } else {
            let start = self.pos;
            let (vr, len) = self.element_header(tag, implicit)?;
            self.element(tag, start, vr, len, implicit)?;
        }
        Ok(None)
    }

    /// An FFFE tag at data set level, which dicom-parser reads as a plain
    /// element.
    fn item_tag_as_element(&mut self, tag: Tag, implicit: bool) -> Result<()> {
        let len = self.u32_at(self.pos + 4).unwrap_or(0);
        self.pos += 8;
        if len == UNDEFINED {
            self.push(Kind::Seq, implicit, None);
            return Ok(());
        }
        check_fits(tag, len as u64, self.remaining())?;
        // Explicit VR decoders give FFFE tags no VR (read as UN); implicit
        // ones look them up, and group length (FFFE,0000) is UL there.
        let read_as = if implicit { implicit_vr(tag) } else { *b"UN" };
        check_whole_values(tag, read_as, len)?;
        self.pos += len as usize;
        Ok(())
    }

    /// An item, item delimiter or sequence delimiter inside a sequence or
    /// pixel data (a fragment, in pixel data).
    fn item_tag(&mut self, tag: Tag, implicit: bool) -> Result<()> {
        let in_fragments = self.stack.last().is_some_and(|f| f.kind == Kind::Fragments);
        let len = self.u32_at(self.pos + 4).unwrap_or(0);
        self.pos += 8;
        match tag.1 {
            0xE000 if in_fragments || len != UNDEFINED => {
                check_fits(tag, len as u64, self.remaining())?;
                if in_fragments {
                    self.pos += len as usize;
                } else {
                    let end = self.pos + len as usize;
                    self.push(Kind::Item, implicit, Some(end));
                }
            }
            0xE000 => self.push(Kind::Item, implicit, None),
            0xE00D => pop_until(&mut self.stack, |k| k == Kind::Item),
            0xE0DD => pop_until(&mut self.stack, |k| k != Kind::Item),
            _ => {
                check_fits(tag, len as u64, self.remaining())?;
                self.pos += len as usize;
            }
        }
        Ok(())
    }

    /// The VR and length of an element, with the walk moved past its
    /// header. Implicit VR gives only sequence or not, from the dictionary.
    fn element_header(&mut self, tag: Tag, implicit: bool) -> Result<([u8; 2], u32)> {
        let pos = self.pos;
        let (vr, len, header) = if implicit {
            let len = self.u32_at(pos + 4).unwrap_or(0);
            let vr = if dict_says_sequence(tag) {
                *b"SQ"
            } else {
                *b"UN"
            };
            (vr, len, 8)
        } else {
            let vr = [self.d[pos + 4], self.d[pos + 5]];
            if short_vr(vr) {
                (vr, self.u16_at(pos + 6).unwrap_or(0) as u32, 8)
            } else {
                let Some(len) = self.u32_at(pos + 8) else {
                    return Err(FormatError::Truncated {
                        what: format!("the header of {}", name_of(tag)),
                        expected: 12,
                        actual: (self.d.len() - pos) as u64,
                    });
                };
                (vr, len, 12)
            }
        };
        self.pos += header;
        Ok((vr, len))
    }

    /// An element's value: skipped after its bounds check, or entered
    /// where it is a sequence or encapsulated pixel data. Notes the
    /// transfer syntax (meta group) and the top-level pixel data, whose
    /// header starts at `start`.
    fn element(
        &mut self,
        tag: Tag,
        start: usize,
        vr: [u8; 2],
        len: u32,
        implicit: bool,
    ) -> Result<()> {
        let remaining = self.remaining();
        let top_level = self.stack.is_empty();
        let pixel_data = tag == Tag(0x7FE0, 0x0010);
        if tag == Tag(0x0002, 0x0010) && self.base.meta && len != UNDEFINED {
            check_fits(tag, len as u64, remaining)?;
            let v = &self.d[self.pos..self.pos + len as usize];
            let s = String::from_utf8_lossy(v);
            self.found.ts_uid = Some(s.trim_matches(['\0', ' ']).to_string());
        }
        if top_level && tag.0 == 0x7FE0 && (tag.1 == 0x0008 || tag.1 == 0x0009) {
            self.found.float_pixels = true;
        }
        if pixel_data && len == UNDEFINED {
            if top_level {
                self.found.pixels = Some(None);
                self.found.pixel_at = Some(start);
            }
            self.push(Kind::Fragments, implicit, None);
            return Ok(());
        }
        if len == UNDEFINED {
            // A sequence, or any other element of undefined length, which
            // dicom-parser reads as a sequence in the data set's own
            // encoding (it does not switch an explicit UN to implicit VR,
            // as PS3.5 6.2.2 would have it; the walk must read what the
            // parser will).
            self.push(Kind::Seq, implicit, None);
            return Ok(());
        }
        check_fits(tag, len as u64, remaining)?;
        let read_as = if implicit { implicit_vr(tag) } else { vr };
        check_whole_values(tag, read_as, len)?;
        if top_level && pixel_data {
            self.found.pixels = Some(Some(len as u64));
            self.found.pixel_at = Some(start);
        }
        if &vr == b"SQ" {
            let end = self.pos + len as usize;
            self.push(Kind::Seq, implicit, Some(end));
        } else {
            self.pos += len as usize;
        }
        Ok(())
    }
}

/// dicom-parser reads `len / size` whole values of a numeric VR but counts
/// `len` bytes as read, so a remainder puts it out of step with the file
/// (and with this walk); such an element is refused here.
fn check_whole_values(tag: Tag, read_as: [u8; 2], len: u32) -> Result<()> {
    let size = value_size(read_as);
    if !len.is_multiple_of(size) {
        return Err(FormatError::invalid(format!(
            "{} has VR {} and a length of {len} bytes, not a multiple of {size}: the file is damaged",
            name_of(tag),
            String::from_utf8_lossy(&read_as)
        )));
    }
    Ok(())
}

fn pop_until(stack: &mut Vec<Frame>, want: impl Fn(Kind) -> bool) {
    // Only an undefined-length container is closed by a delimiter; defined
    // ones above it were closed by their length already.
    if let Some(i) = stack.iter().rposition(|f| f.end.is_none() && want(f.kind)) {
        stack.truncate(i);
    }
}

fn check_fits(tag: Tag, len: u64, remaining: usize) -> Result<()> {
    if len > remaining as u64 {
        return Err(FormatError::Truncated {
            what: name_of(tag),
            expected: len,
            actual: remaining as u64,
        });
    }
    Ok(())
}

#[cfg(test)]
#[path = "scan_tests.rs"]
mod tests;
