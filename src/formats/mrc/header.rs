//! The 1024-byte MRC/CCP4 header (MRC2014, with IMOD's and CCP4's
//! additions), read at the fixed word offsets of the EMDB/CCP-EM
//! specification. No crate reads the header's geometry the way volscope
//! needs it (axis mapping, start indices, sampling against the cell, the
//! IMOD sign rule for mode 0), and the header is 56 words, so it is read
//! here.

use crate::formats::{FormatError, Result};

/// Bytes in the main header.
pub const LEN: usize = 1024;
/// IMOD's stamp in word 39 ("IMOD" as a little-endian integer).
const IMOD_STAMP: i32 = 1_146_047_817;

/// What the loader needs from the header.
#[derive(Debug, Clone)]
pub struct Header {
    /// The file is big-endian (machine stamp 0x11 0x11).
    pub big_endian: bool,
    /// Columns, rows, sections in storage order.
    pub n: [i32; 3],
    /// The data mode.
    pub mode: i32,
    /// `nxstart`, `nystart`, `nzstart`: the index of the first column,
    /// row and section (in storage order, as stored).
    pub start: [i32; 3],
    /// `mx`, `my`, `mz`: grid sampling along X, Y, Z of the cell.
    pub m: [i32; 3],
    /// Cell lengths along X, Y, Z in Å.
    pub cella: [f32; 3],
    /// Cell angles in degrees.
    pub cellb: [f32; 3],
    /// Which axis (1 = X, 2 = Y, 3 = Z) columns, rows and sections run along.
    pub map: [i32; 3],
    /// Space group; 0 is an image stack, 401–630 a volume stack.
    pub ispg: i32,
    /// Bytes of extended header after the main one.
    pub nsymbt: i32,
    /// Extended header type ("FEI1", "CCP4"...), may be empty.
    pub exttyp: String,
    /// MRC2014 version (20140), or 0.
    pub nversion: i32,
    /// Mode 0 holds unsigned bytes (IMOD stamp without its signed flag).
    pub unsigned_bytes: bool,
    /// Origin along X, Y, Z in Å.
    pub origin: [f32; 3],
    /// The text labels in use.
    pub labels: Vec<String>,
}

/// True when `head` carries "MAP " at word 53 (every MRC2014 and CCP4 file).
pub fn sniff(head: &[u8]) -> bool {
    head.get(208..212) == Some(b"MAP ")
}

struct Words<'a> {
    b: &'a [u8],
    be: bool,
}

impl Words<'_> {
    fn i(&self, word: usize) -> i32 {
        let a: [u8; 4] = self.b[word * 4..word * 4 + 4].try_into().unwrap_or([0; 4]);
        if self.be {
            i32::from_be_bytes(a)
        } else {
            i32::from_le_bytes(a)
        }
    }
    fn f(&self, word: usize) -> f32 {
        f32::from_bits(self.i(word) as u32)
    }
    fn i3(&self, word: usize) -> [i32; 3] {
        [self.i(word), self.i(word + 1), self.i(word + 2)]
    }
    fn f3(&self, word: usize) -> [f32; 3] {
        [self.f(word), self.f(word + 1), self.f(word + 2)]
    }
}

/// Byte order from the machine stamp, else from which order gives a
/// plausible mode and column count (old files left the stamp empty).
fn byte_order(b: &[u8]) -> bool {
    match (b[212], b[213]) {
        (0x44, _) | (0x4c, _) => false,
        (0x11, 0x11) | (0x11, _) => true,
        _ => {
            let le = Words { b, be: false };
            let plausible =
                |w: &Words| (0..=16).contains(&w.i(3)) && (1..1 << 24).contains(&w.i(0));
            !plausible(&le) && plausible(&Words { b, be: true })
        }
    }
}

/// Parse the main header of `b` (at least [`LEN`] bytes).
pub fn parse(b: &[u8]) -> Result<Header> {
    if b.len() < LEN {
        return Err(FormatError::Truncated {
            what: "an MRC header".into(),
            expected: LEN as u64,
            actual: b.len() as u64,
        });
    }
    let be = byte_order(b);
    let w = Words { b, be };
    let n = w.i3(0);
    if n.iter().any(|&x| x < 1) {
        return Err(FormatError::invalid(format!(
            "MRC nx, ny, nz = {}, {}, {}: each must be at least 1",
            n[0], n[1], n[2]
        )));
    }
    let map = w.i3(16);
    let mut seen = [false; 3];
    let ok = map
        .iter()
        .all(|&a| (1..=3).contains(&a) && !std::mem::replace(&mut seen[(a - 1) as usize], true));
    // Files that leave mapc/mapr/maps at 0 mean the default order.
    let map = if map == [0, 0, 0] {
        [1, 2, 3]
    } else if ok {
        map
    } else {
        return Err(FormatError::invalid(format!(
            "MRC mapc, mapr, maps = {}, {}, {}: not a permutation of 1, 2, 3",
            map[0], map[1], map[2]
        )));
    };
    let nsymbt = w.i(23);
    if nsymbt < 0 {
        return Err(FormatError::invalid(format!(
            "MRC nsymbt = {nsymbt}: the extended header size is negative"
        )));
    }
    let exttyp = String::from_utf8_lossy(&b[104..108])
        .trim_matches(|c: char| c == '\0' || c.is_whitespace())
        .to_string();
    let nlabl = w.i(55).clamp(0, 10) as usize;
    let labels = (0..nlabl)
        .map(|l| {
            String::from_utf8_lossy(&b[224 + l * 80..224 + (l + 1) * 80])
                .trim_matches(|c: char| c == '\0' || c.is_whitespace())
                .to_string()
        })
        .filter(|s| !s.is_empty())
        .collect();
    Ok(Header {
        big_endian: be,
        n,
        mode: w.i(3),
        start: w.i3(4),
        m: w.i3(7),
        cella: w.f3(10),
        cellb: w.f3(13),
        map,
        ispg: w.i(22),
        nsymbt,
        exttyp,
        nversion: w.i(27),
        unsigned_bytes: w.i(38) == IMOD_STAMP && w.i(39) & 1 == 0,
        origin: w.f3(49),
        labels,
    })
}
