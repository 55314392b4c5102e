//! The legacy reader's array values: the type words, BINARY (big-endian)
//! and ASCII numbers, packed bit arrays, string arrays (consumed, not kept),
//! version 5.x METADATA blocks, and the byte cursor under all of them.

use super::elements::{array_bytes, decode, invalid, parse_numbers, truncated, Budget, Elem};
use super::legacy::Reader;
use super::parse::{Result, Scalar, VtkError};

/// What a type word in the file reads as.
enum Stored {
    Num(Elem, &'static str),
    /// `vtkIdType`: 4-byte ints in the file.
    IdType,
    Bit,
    Text,
}

impl Reader<'_> {
    /// Read `tuples × comps` values of type word `ty`; None for strings
    /// (consumed and dropped). Then skip a METADATA block if one follows.
    pub(super) fn values(
        &mut self,
        ty: &str,
        tuples: u64,
        comps: u32,
        what: &str,
        budget: &mut Budget,
    ) -> Result<Option<(Scalar, &'static str)>> {
        let stored = match ty.to_ascii_lowercase().as_str() {
            "bit" => Stored::Bit,
            "char" | "signed_char" => Stored::Num(Elem::I8, "char"),
            "unsigned_char" => Stored::Num(Elem::U8, "unsigned char"),
            "short" => Stored::Num(Elem::I16, "short"),
            "unsigned_short" => Stored::Num(Elem::U16, "unsigned short"),
            "int" => Stored::Num(Elem::I32, "int"),
            "unsigned_int" => Stored::Num(Elem::U32, "unsigned int"),
            "long" => Stored::Num(Elem::I64, "long"),
            "unsigned_long" => Stored::Num(Elem::U64, "unsigned long"),
            "vtktypeint64" => Stored::Num(Elem::I64, "long long"),
            "vtktypeuint64" => Stored::Num(Elem::U64, "unsigned long long"),
            "vtkidtype" => Stored::IdType,
            "float" => Stored::Num(Elem::F32, "float"),
            "double" => Stored::Num(Elem::F64, "double"),
            "string" | "utf8_string" => Stored::Text,
            "variant" => return Err(VtkError::Unsupported(format!("{what}: variant arrays"))),
            _ => return Err(invalid(format!("{what}: unknown data type `{ty}`"))),
        };
        let out = match stored {
            Stored::Num(elem, name) => {
                Some((self.numbers(elem, tuples, comps, what, budget)?, name))
            }
            Stored::IdType => Some((
                self.numbers(Elem::I32, tuples, comps, what, budget)?,
                "idtype",
            )),
            Stored::Bit => Some((self.bits(tuples, comps, what, budget)?, "bit")),
            Stored::Text => {
                self.strings(tuples, comps, what)?;
                None
            }
        };
        self.skip_metadata();
        Ok(out)
    }

    fn numbers(
        &mut self,
        elem: Elem,
        tuples: u64,
        comps: u32,
        what: &str,
        budget: &mut Budget,
    ) -> Result<Scalar> {
        let nbytes = array_bytes(tuples, comps, elem.size(), what)?;
        budget.take(what, nbytes)?;
        let count = nbytes / elem.size();
        if count == 0 {
            return Ok(decode(elem, &[], true));
        }
        if self.binary {
            self.c.line();
            Ok(decode(elem, self.c.take(nbytes, what)?, true))
        } else {
            let count = usize::try_from(count).map_err(|_| truncated(what))?;
            let c = &mut self.c;
            parse_numbers(elem, count, what, || c.token())
        }
    }

    /// Bit arrays: packed most significant bit first in BINARY files.
    fn bits(&mut self, tuples: u64, comps: u32, what: &str, budget: &mut Budget) -> Result<Scalar> {
        let count = array_bytes(tuples, comps, 1, what)?;
        budget.take(what, count)?;
        if count == 0 {
            return Ok(Scalar::U8(Vec::new()));
        }
        if !self.binary {
            let n = usize::try_from(count).map_err(|_| truncated(what))?;
            let c = &mut self.c;
            let bits = match parse_numbers(Elem::I64, n, what, || c.token())? {
                Scalar::I64(v) => v.iter().map(|&b| u8::from(b != 0)).collect(),
                _ => Vec::new(),
            };
            return Ok(Scalar::U8(bits));
        }
        self.c.line();
        let packed = self.c.take(count.div_ceil(8), what)?;
        let n = usize::try_from(count).map_err(|_| truncated(what))?;
        Ok(Scalar::U8(
            (0..n).map(|i| (packed[i / 8] >> (7 - i % 8)) & 1).collect(),
        ))
    }

    /// Consume a string array: one line per value in ASCII, length-prefixed
    /// values (2-bit tag in the first byte) in BINARY.
    fn strings(&mut self, tuples: u64, comps: u32, what: &str) -> Result<()> {
        let count = array_bytes(tuples, comps, 1, what)?;
        self.c.line();
        for _ in 0..count {
            if !self.binary {
                self.c.line().ok_or_else(|| truncated(what))?;
                continue;
            }
            let tag = *self.c.take(1, what)?.first().unwrap_or(&0);
            let len = match tag >> 6 {
                3 => u64::from(tag & 0x3f),
                2 => u64::from(u16::from_be_bytes([tag, self.c.take(1, what)?[0]]) & 0x3fff),
                1 => {
                    let b = self.c.take(3, what)?;
                    u64::from(u32::from_be_bytes([tag, b[0], b[1], b[2]]) & 0x3fff_ffff)
                }
                _ => {
                    let b = self.c.take(7, what)?;
                    u64::from_be_bytes([tag, b[0], b[1], b[2], b[3], b[4], b[5], b[6]])
                }
            };
            self.c.take(len, what)?;
        }
        Ok(())
    }

    /// A METADATA block after an array runs to the next blank line.
    fn skip_metadata(&mut self) {
        let save = self.c.pos;
        if !self
            .c
            .token()
            .is_some_and(|t| t.eq_ignore_ascii_case(b"metadata"))
        {
            self.c.pos = save;
            return;
        }
        self.c.line();
        while let Some(l) = self.c.line() {
            if l.iter().all(|b| b.is_ascii_whitespace()) {
                break;
            }
        }
    }
}

/// A position in the file, read as whitespace-separated words, lines, or
/// raw bytes.
pub(super) struct Cursor<'a> {
    pub(super) b: &'a [u8],
    pub(super) pos: usize,
}

impl<'a> Cursor<'a> {
    pub(super) fn token(&mut self) -> Option<&'a [u8]> {
        while self.pos < self.b.len() && self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.b.len() && !self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.b[start..self.pos])
    }

    /// The rest of the current line, without its `\r\n`.
    pub(super) fn line(&mut self) -> Option<&'a [u8]> {
        if self.pos >= self.b.len() {
            return None;
        }
        let rest = &self.b[self.pos..];
        let len = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += (len + 1).min(rest.len());
        let l = &rest[..len];
        Some(l.strip_suffix(b"\r").unwrap_or(l))
    }

    pub(super) fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8]> {
        let avail = self.b.len() - self.pos;
        let n = usize::try_from(n)
            .ok()
            .filter(|&n| n <= avail)
            .ok_or_else(|| truncated(format!("{what} needs {n} bytes, {avail} remain")))?;
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
}

/// VTK writes names with `%XX` escapes for spaces and other odd bytes.
pub(super) fn decode_name(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (b[i], hex) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (c, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

pub(super) fn text(b: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(b)
}
