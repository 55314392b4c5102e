//! NIfTI-1 and NIfTI-2 headers, brought to one shape.
//!
//! NIfTI-1 (348 bytes) is parsed by the `nifti` crate, after checking the
//! fields its parser trusts (byte order is told by `sizeof_hdr`, and `dim[0]`
//! must be 1 to 7). NIfTI-2 (540 bytes, 64-bit dims and doubles) is not read
//! by that crate, so it is parsed here at the offsets of `nifti2.h`.

use crate::formats::{FormatError, Result};

/// Bytes in a NIfTI-1 header.
pub const N1_LEN: usize = 348;
/// Bytes in a NIfTI-2 header.
pub const N2_LEN: usize = 540;

/// What the loader needs from either header version.
#[derive(Debug, Clone)]
pub struct Header {
    /// 1 or 2.
    pub version: u8,
    /// The file is big-endian.
    pub big_endian: bool,
    /// `dim[1..=dim[0]]`, each at least 1.
    pub dims: Vec<u64>,
    /// NIfTI datatype code.
    pub datatype: i16,
    /// `pixdim[0..8]`.
    pub pixdim: [f64; 8],
    /// Byte offset of the data.
    pub vox_offset: f64,
    /// `scl_slope`.
    pub slope: f64,
    /// `scl_inter`.
    pub inter: f64,
    /// `qform_code`.
    pub qform_code: i32,
    /// `sform_code`.
    pub sform_code: i32,
    /// `quatern_b/c/d`: the qform rotation (a is implied).
    pub quatern: [f64; 3],
    /// `qoffset_x/y/z`.
    pub qoffset: [f64; 3],
    /// `srow_x/y/z`.
    pub srow: [[f64; 4]; 3],
    /// `descrip`, trimmed.
    pub descrip: String,
    /// `xyzt_units`.
    pub xyzt_units: u8,
    /// The header of a `.hdr`/`.img` pair: the data is in the image file,
    /// from `vox_offset` (usually 0).
    pub pair: bool,
    /// An Analyze 7.5 header (a pair without NIfTI's magic): no qform,
    /// sform, scaling or units; placed as nibabel's `AnalyzeImage` places it.
    pub analyze: bool,
}

/// Which kind of file a header is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A single `.nii`: magic `n+1` / `n+2`.
    Single,
    /// The `.hdr` of a pair: magic `ni1` / `ni2`, or none (Analyze 7.5).
    Pair,
}

/// Header version and byte order told by `sizeof_hdr`, if it is NIfTI's.
pub fn detect(head: &[u8]) -> Option<(u8, bool)> {
    let b: [u8; 4] = head.get(..4)?.try_into().ok()?;
    let (le, be) = (i32::from_le_bytes(b), i32::from_be_bytes(b));
    match (le, be) {
        (348, _) => Some((1, false)),
        (_, 348) => Some((1, true)),
        (540, _) => Some((2, false)),
        (_, 540) => Some((2, true)),
        _ => None,
    }
}

/// True when `head` starts with a single-file NIfTI-1 or NIfTI-2 header.
pub fn sniff(head: &[u8]) -> bool {
    match detect(head) {
        Some((1, _)) => head.get(344..348) == Some(b"n+1\0"),
        Some((2, _)) => head.get(4..8) == Some(b"n+2\0"),
        _ => false,
    }
}

/// Little helper reading fields at fixed offsets in one byte order.
struct Fields<'a> {
    b: &'a [u8],
    be: bool,
}

impl Fields<'_> {
    fn arr<const N: usize>(&self, at: usize) -> [u8; N] {
        let mut a = [0u8; N];
        a.copy_from_slice(&self.b[at..at + N]);
        if self.be {
            a.reverse();
        }
        a
    }
    fn i16(&self, at: usize) -> i16 {
        i16::from_le_bytes(self.arr(at))
    }
    fn i32(&self, at: usize) -> i32 {
        i32::from_le_bytes(self.arr(at))
    }
    fn i64(&self, at: usize) -> i64 {
        i64::from_le_bytes(self.arr(at))
    }
    fn f64(&self, at: usize) -> f64 {
        f64::from_le_bytes(self.arr(at))
    }
}

fn check_dims(raw: &[i64; 8]) -> Result<Vec<u64>> {
    let n = raw[0];
    if !(1..=7).contains(&n) {
        return Err(FormatError::invalid(format!(
            "NIfTI dim[0] = {n}: the number of dimensions must be 1 to 7"
        )));
    }
    (1..=n as usize)
        .map(|i| match raw[i] {
            d if d > 0 => Ok(d as u64),
            d if d < 0 => Err(FormatError::invalid(format!(
                "NIfTI dim[{i}] = {d} is negative"
            ))),
            _ => Err(FormatError::invalid(format!(
                "NIfTI dim[{i}] = 0: an axis of size 0"
            ))),
        })
        .collect()
}

fn text(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).trim().to_string()
}

/// Parse a single-file header of `version` in the given byte order.
pub fn parse(head: &[u8], version: u8, big_endian: bool) -> Result<Header> {
    parse_kind(head, version, big_endian, Kind::Single)
}

/// Parse a header of `version` from a single file or a pair's `.hdr`.
pub fn parse_kind(head: &[u8], version: u8, big_endian: bool, kind: Kind) -> Result<Header> {
    let need = if version == 1 { N1_LEN } else { N2_LEN };
    if head.len() < need {
        return Err(FormatError::Truncated {
            what: format!("NIfTI-{version} header"),
            expected: need as u64,
            actual: head.len() as u64,
        });
    }
    if version == 1 {
        parse1(&head[..N1_LEN], big_endian, kind)
    } else {
        parse2(&head[..N2_LEN], big_endian, kind)
    }
}

fn parse1(b: &[u8], be: bool, kind: Kind) -> Result<Header> {
    let f = Fields { b, be };
    // The crate tells byte order from dim[0] alone; check it first so that
    // a bad dim[0] is reported as such, not as a byte-swapped header.
    let dim0 = f.i16(40);
    if !(1..=7).contains(&dim0) {
        return Err(FormatError::invalid(format!(
            "NIfTI dim[0] = {dim0}: the number of dimensions must be 1 to 7"
        )));
    }
    let mut analyze = false;
    let patched;
    let b = match (&b[344..348], kind) {
        (b"n+1\0", Kind::Single) | (b"ni1\0", Kind::Pair) => b,
        (b"ni1\0", Kind::Single) => {
            return Err(FormatError::invalid(
                "this is the header of a NIfTI-1 .hdr/.img pair (magic \"ni1\"), not a single-file .nii: name it .hdr",
            ))
        }
        (_, Kind::Pair) => {
            // Analyze 7.5: dim, datatype, pixdim and vox_offset sit where
            // NIfTI-1 has them; give the crate its magic to read them.
            analyze = true;
            let mut c = b.to_vec();
            c[344..348].copy_from_slice(b"n+1\0");
            patched = c;
            &patched
        }
        (m, Kind::Single) => {
            return Err(FormatError::invalid(format!(
                "NIfTI-1 magic is {m:?}, not \"n+1\\0\""
            )))
        }
    };
    let h = ::nifti::NiftiHeader::from_reader(b)
        .map_err(|e| FormatError::invalid(format!("NIfTI-1 header: {e}")))?;
    let mut raw = [0i64; 8];
    for (r, d) in raw.iter_mut().zip(h.dim) {
        // NIfTI-1 dims are signed 16-bit; the crate holds their bits as u16.
        *r = d as i16 as i64;
    }
    let dims = check_dims(&raw)?;
    let row = |r: [f32; 4]| r.map(f64::from);
    // Analyze keeps other fields (orient, originator, history) where
    // NIfTI has its transforms, scaling and units.
    let nifti = |x: f64| if analyze { 0.0 } else { x };
    Ok(Header {
        version: 1,
        big_endian: h.endianness == ::nifti::Endianness::Big,
        dims,
        datatype: h.datatype,
        pixdim: h.pixdim.map(f64::from),
        vox_offset: h.vox_offset as f64,
        slope: nifti(h.scl_slope as f64),
        inter: nifti(h.scl_inter as f64),
        qform_code: if analyze { 0 } else { h.qform_code as i32 },
        sform_code: if analyze { 0 } else { h.sform_code as i32 },
        quatern: [h.quatern_b, h.quatern_c, h.quatern_d].map(f64::from),
        qoffset: [h.quatern_x, h.quatern_y, h.quatern_z].map(f64::from),
        srow: [row(h.srow_x), row(h.srow_y), row(h.srow_z)],
        descrip: text(&h.descrip),
        xyzt_units: if analyze { 0 } else { h.xyzt_units },
        pair: kind == Kind::Pair,
        analyze,
    })
}

fn parse2(b: &[u8], be: bool, kind: Kind) -> Result<Header> {
    let f = Fields { b, be };
    match (&b[4..8], kind) {
        (b"n+2\0", Kind::Single) | (b"ni2\0", Kind::Pair) => {}
        (b"ni2\0", Kind::Single) => {
            return Err(FormatError::invalid(
                "this is the header of a NIfTI-2 .hdr/.img pair (magic \"ni2\"), not a single-file .nii: name it .hdr",
            ))
        }
        (m, _) => {
            return Err(FormatError::invalid(format!(
                "NIfTI-2 magic is {m:?}, not \"{}\\0\"",
                if kind == Kind::Pair { "ni2" } else { "n+2" }
            )))
        }
    }
    let mut raw = [0i64; 8];
    for (i, r) in raw.iter_mut().enumerate() {
        *r = f.i64(16 + 8 * i);
    }
    let dims = check_dims(&raw)?;
    let mut pixdim = [0.0; 8];
    for (i, p) in pixdim.iter_mut().enumerate() {
        *p = f.f64(104 + 8 * i);
    }
    let vox = f.i64(168);
    let row = |at: usize| [0, 1, 2, 3].map(|i| f.f64(at + 8 * i));
    Ok(Header {
        version: 2,
        big_endian: be,
        dims,
        datatype: f.i16(12),
        pixdim,
        vox_offset: vox as f64,
        slope: f.f64(176),
        inter: f.f64(184),
        qform_code: f.i32(344),
        sform_code: f.i32(348),
        quatern: [f.f64(352), f.f64(360), f.f64(368)],
        qoffset: [f.f64(376), f.f64(384), f.f64(392)],
        srow: [row(400), row(432), row(464)],
        descrip: text(&b[240..320]),
        xyzt_units: f.i32(500) as u8,
        pair: kind == Kind::Pair,
        analyze: false,
    })
}
