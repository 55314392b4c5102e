//! The NRRD text header: magic, `field: value` lines, `key:=value` pairs and
//! comments, up to the blank line that ends an attached header (or the end
//! of a detached `.nhdr`). Parsing is strict: an unknown field, a repeated
//! field or a malformed value is an error, since a reader that guesses may
//! show the wrong data.

use super::elements::{parse_float, Elem};
use crate::formats::{FormatError, Result};
use values::{parse_type, parse_vector, space_dimension, vector_tokens};

#[path = "header_values.rs"]
mod values;

/// Longest header read before giving up.
pub const MAX_HEADER: usize = 1 << 20;
/// Longest field line.
pub const MAX_LINE: usize = 64 << 10;

/// How the data bytes are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// Bare bytes.
    Raw,
    /// gzip stream.
    Gzip,
    /// bzip2 stream.
    Bzip2,
    /// Decimal text.
    Ascii,
    /// Hex digit pairs.
    Hex,
}

/// The fields volscope uses, parsed.
#[derive(Debug, Clone)]
pub struct Header {
    /// Element type.
    pub elem: Elem,
    /// Number of axes.
    pub dimension: usize,
    /// Samples along each axis, fastest first.
    pub sizes: Vec<u64>,
    /// Data encoding.
    pub encoding: Encoding,
    /// Byte order, when given.
    pub big_endian: Option<bool>,
    /// Per-axis `spacings` (NaN where not given).
    pub spacings: Option<Vec<f64>>,
    /// Per-axis `space directions` (None for `none`).
    pub directions: Option<Vec<Option<Vec<f64>>>>,
    /// `space origin`.
    pub origin: Option<Vec<f64>>,
    /// `space` name.
    pub space: Option<String>,
    /// Per-axis `kinds`, as written.
    pub kinds: Option<Vec<String>>,
    /// `data file` of a detached header.
    pub data_file: Option<String>,
    /// The files of `data file: LIST` or of a `%d` pattern, in order; each
    /// holds an equal share of the data along the slowest axes.
    pub data_files: Vec<String>,
    /// `line skip`.
    pub line_skip: u64,
    /// `byte skip` (-1: data ends the file).
    pub byte_skip: i64,
    /// `content`.
    pub content: Option<String>,
    /// `key:=value` pairs.
    pub pairs: Vec<(String, String)>,
    /// Bytes up to the first data byte of an attached header.
    pub len: usize,
}

/// Parse the header at the start of `bytes`.
pub fn parse(bytes: &[u8]) -> Result<Header> {
    let mut lines = Lines { b: bytes, pos: 0 };
    let magic = lines
        .next_line()?
        .ok_or_else(|| FormatError::invalid("empty NRRD file"))?;
    match magic.strip_prefix("NRRD000") {
        Some(v) if v.len() == 1 && (b'1'..=b'5').contains(&v.as_bytes()[0]) => {}
        _ => {
            return Err(FormatError::Unsupported(format!(
                "the NRRD version '{}' (volscope reads NRRD0001 to NRRD0005)",
                clip(magic)
            )))
        }
    };
    let mut f = Fields::default();
    while let Some(line) = lines.next_line()? {
        if line.is_empty() {
            break;
        }
        if line.starts_with('#') {
            continue;
        }
        let Some(colon) = line.find(':') else {
            return Err(FormatError::invalid(format!(
                "NRRD header line '{}' is neither 'field: value' nor 'key:=value'",
                clip(line)
            )));
        };
        let (key, rest) = line.split_at(colon);
        if let Some(v) = rest.strip_prefix(":=") {
            if f.pairs.len() < 256 {
                f.pairs.push((key.to_string(), v.to_string()));
            }
            continue;
        }
        if line.len() > MAX_LINE {
            return Err(FormatError::invalid(format!(
                "NRRD field '{}' is longer than {MAX_LINE} bytes",
                clip(key)
            )));
        }
        let value = rest
            .strip_prefix(": ")
            .or_else(|| rest.strip_prefix(':'))
            .unwrap_or(rest)
            .trim();
        f.set(key.trim(), value)?;
        if f.list {
            // `data file: LIST` ends the header; each line after it names one file.
            while let Some(name) = lines.next_line()? {
                let name = name.trim();
                if name.is_empty() {
                    continue;
                }
                if name.chars().any(char::is_control) {
                    return Err(FormatError::invalid(format!(
                        "NRRD 'data file: LIST' entry {} is not a file name",
                        f.data_files.len() + 1
                    )));
                }
                if f.data_files.len() >= MAX_DATA_FILES {
                    return Err(FormatError::invalid(format!(
                        "NRRD 'data file: LIST' names more than {MAX_DATA_FILES} files"
                    )));
                }
                f.data_files.push(name.to_string());
            }
            if f.data_files.is_empty() {
                return Err(FormatError::invalid("NRRD 'data file: LIST' names no file"));
            }
            break;
        }
    }
    f.finish(lines.pos)
}

/// Splits header lines, refusing headers over [`MAX_HEADER`].
struct Lines<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Lines<'a> {
    fn next_line(&mut self) -> Result<Option<&'a str>> {
        if self.pos >= self.b.len() {
            return Ok(None);
        }
        let rest = &self.b[self.pos..];
        let window = &rest[..rest.len().min(MAX_HEADER.saturating_sub(self.pos) + 1)];
        let (line, used) = match window.iter().position(|&c| c == b'\n') {
            Some(p) => (&rest[..p], p + 1),
            None if window.len() == rest.len() => (rest, rest.len()),
            None => {
                return Err(FormatError::invalid(format!(
                    "NRRD header is longer than {} (no blank line ends it)",
                    crate::formats::human_bytes(MAX_HEADER as u64)
                )))
            }
        };
        if self.pos + used > MAX_HEADER {
            return Err(FormatError::invalid(format!(
                "NRRD header is longer than {}",
                crate::formats::human_bytes(MAX_HEADER as u64)
            )));
        }
        self.pos += used;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        std::str::from_utf8(line)
            .map(Some)
            .map_err(|_| FormatError::invalid("NRRD header holds bytes that are not text"))
    }
}

/// Most files a detached header may name (one per slice of a large stack).
const MAX_DATA_FILES: usize = 1 << 16;

/// The names of `data file: FORMAT MIN MAX STEP [SUBDIM]`, FORMAT holding
/// one printf integer (`%d`, `%03d`, `%5d`).
fn expand_pattern(v: &str) -> std::result::Result<Vec<String>, String> {
    let parts: Vec<&str> = v.split_whitespace().collect();
    let [fmt, min, max, step, ..] = parts.as_slice() else {
        return Err("a pattern needs 'FORMAT MIN MAX STEP'".into());
    };
    let num = |s: &str| {
        s.parse::<i64>()
            .map_err(|_| format!("'{s}' is not a whole number"))
    };
    let (min, max, step) = (num(min)?, num(max)?, num(step)?);
    if step == 0 || (max - min).signum() * step.signum() < 0 {
        return Err(format!("MIN {min} MAX {max} STEP {step} never ends"));
    }
    let count = (max - min) / step + 1;
    if count as usize > MAX_DATA_FILES {
        return Err(format!(
            "a pattern of {count} files (at most {MAX_DATA_FILES})"
        ));
    }
    let at = fmt.find('%').ok_or("no %d in the pattern")?;
    let spec_end = fmt[at + 1..]
        .find(|c: char| !c.is_ascii_digit())
        .map(|e| at + 1 + e)
        .ok_or("the pattern's % has no conversion")?;
    if !matches!(&fmt[spec_end..spec_end + 1], "d" | "i" | "u") || fmt[spec_end + 1..].contains('%')
    {
        return Err("the pattern must hold exactly one %d".into());
    }
    let width = &fmt[at + 1..spec_end];
    let zero = width.starts_with('0');
    let w: usize = width.parse().unwrap_or(0).min(32);
    Ok((0..count)
        .map(|n| {
            let i = min + n * step;
            let digits = if zero {
                format!("{i:0w$}")
            } else {
                format!("{i:w$}")
            };
            format!("{}{digits}{}", &fmt[..at], &fmt[spec_end + 1..])
        })
        .collect())
}

pub(super) fn clip(s: &str) -> String {
    s.chars().take(60).collect()
}

#[derive(Default)]
struct Fields {
    seen: Vec<&'static str>,
    elem: Option<Elem>,
    dimension: Option<usize>,
    sizes: Option<Vec<u64>>,
    encoding: Option<Encoding>,
    big_endian: Option<bool>,
    spacings: Option<Vec<f64>>,
    directions: Option<Vec<Option<Vec<f64>>>>,
    origin: Option<Vec<f64>>,
    space_dim: Option<usize>,
    space: Option<String>,
    kinds: Option<Vec<String>>,
    data_file: Option<String>,
    data_files: Vec<String>,
    /// `data file: LIST` was read: the rest of the header names the files.
    list: bool,
    line_skip: u64,
    byte_skip: i64,
    content: Option<String>,
    pairs: Vec<(String, String)>,
}

/// Fields that are read but do not change how the data is shown.
const INFORMATIONAL: &[&str] = &[
    "min",
    "max",
    "old min",
    "oldmin",
    "old max",
    "oldmax",
    "thicknesses",
    "axis mins",
    "axismins",
    "axis maxs",
    "axismaxs",
    "centers",
    "centerings",
    "labels",
    "units",
    "space units",
    "measurement frame",
    "sample units",
    "sampleunits",
    "number",
];

/// A field whose value is wrong, in words that quote it.
fn bad_value(key: &str, v: &str, what: &str) -> FormatError {
    FormatError::invalid(format!("NRRD field '{key}: {}': {what}", clip(v)))
}

impl Fields {
    fn once(&mut self, name: &'static str) -> Result<()> {
        if self.seen.contains(&name) {
            return Err(FormatError::invalid(format!(
                "NRRD field '{name}' appears twice"
            )));
        }
        self.seen.push(name);
        Ok(())
    }

    fn set(&mut self, key: &str, v: &str) -> Result<()> {
        let k = key.to_ascii_lowercase();
        let bad = |what: &str| bad_value(key, v, what);
        match k.as_str() {
            "type" => {
                self.once("type")?;
                self.elem = Some(parse_type(v)?);
            }
            "dimension" => {
                self.once("dimension")?;
                let d: usize = v.parse().map_err(|_| bad("not a whole number"))?;
                if !(1..=16).contains(&d) {
                    return Err(bad("NRRD allows 1 to 16 axes"));
                }
                self.dimension = Some(d);
            }
            "sizes" => {
                self.once("sizes")?;
                let s = v
                    .split_whitespace()
                    .map(|t| t.parse::<u64>())
                    .collect::<std::result::Result<Vec<_>, _>>()
                    .map_err(|_| bad("sizes must be whole numbers"))?;
                self.sizes = Some(s);
            }
            "encoding" | "endian" | "data file" | "datafile" | "line skip" | "lineskip"
            | "byte skip" | "byteskip" => self.set_storage(&k, key, v)?,
            "spacings" | "space directions" | "space origin" | "space" | "space dimension" => {
                self.set_geometry(&k, key, v)?
            }
            "kinds" => {
                self.once("kinds")?;
                self.kinds = Some(v.split_whitespace().map(str::to_string).collect());
            }
            "content" => {
                self.once("content")?;
                self.content = Some(v.to_string());
            }
            "block size" | "blocksize" => {
                return Err(FormatError::Unsupported("the NRRD 'block' type".into()))
            }
            k if INFORMATIONAL.contains(&k) => {}
            _ => {
                return Err(FormatError::invalid(format!(
                    "unknown NRRD field '{}'",
                    clip(key)
                )))
            }
        }
        Ok(())
    }

    /// The fields that say how and where the data is stored: encoding,
    /// endian, data file, line and byte skip (`k` the lower-case name).
    fn set_storage(&mut self, k: &str, key: &str, v: &str) -> Result<()> {
        let bad = |what: &str| bad_value(key, v, what);
        match k {
            "encoding" => {
                self.once("encoding")?;
                self.encoding = Some(match v.to_ascii_lowercase().as_str() {
                    "raw" => Encoding::Raw,
                    "gz" | "gzip" => Encoding::Gzip,
                    "txt" | "text" | "ascii" => Encoding::Ascii,
                    "hex" => Encoding::Hex,
                    "bz2" | "bzip2" => Encoding::Bzip2,
                    "zrl" => return Err(FormatError::Unsupported("NRRD zrl encoding".into())),
                    _ => return Err(bad("unknown encoding")),
                });
            }
            "endian" => {
                self.once("endian")?;
                self.big_endian = Some(match v.to_ascii_lowercase().as_str() {
                    "little" => false,
                    "big" => true,
                    _ => return Err(bad("endian is 'little' or 'big'")),
                });
            }
            "line skip" | "lineskip" => {
                self.once("line skip")?;
                self.line_skip = v.parse().map_err(|_| bad("not a whole number ≥ 0"))?;
            }
            "byte skip" | "byteskip" => {
                self.once("byte skip")?;
                self.byte_skip = v.parse().map_err(|_| bad("not a whole number"))?;
                if self.byte_skip < -1 {
                    return Err(bad("byte skip is -1 or more"));
                }
            }
            _ => {
                self.once("data file")?;
                let first = v.split_whitespace().next().unwrap_or("");
                if first.eq_ignore_ascii_case("list") {
                    self.list = true;
                    self.data_file = Some("LIST".into());
                    return Ok(());
                }
                if v.contains('%') {
                    self.data_files = expand_pattern(v).map_err(|e| bad(&e))?;
                    self.data_file = Some(v.to_string());
                    return Ok(());
                }
                if v.is_empty() {
                    return Err(bad("no file name"));
                }
                self.data_file = Some(v.to_string());
            }
        }
        Ok(())
    }

    /// The fields that place the samples in space: spacings, space
    /// directions and origin, space and space dimension.
    fn set_geometry(&mut self, k: &str, key: &str, v: &str) -> Result<()> {
        let bad = |what: &str| bad_value(key, v, what);
        match k {
            "spacings" => {
                self.once("spacings")?;
                let s = v
                    .split_whitespace()
                    .map(parse_float)
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| bad("spacings must be numbers or nan"))?;
                self.spacings = Some(s);
            }
            "space directions" => {
                self.once("space directions")?;
                let mut dirs = Vec::new();
                for t in vector_tokens(v).map_err(|e| bad(&e))? {
                    if t.eq_ignore_ascii_case("none") {
                        dirs.push(None);
                    } else {
                        dirs.push(Some(parse_vector(t).map_err(|e| bad(&e))?));
                    }
                }
                self.directions = Some(dirs);
            }
            "space origin" => {
                self.once("space origin")?;
                let t = vector_tokens(v).map_err(|e| bad(&e))?;
                match t[..] {
                    [one] => self.origin = Some(parse_vector(one).map_err(|e| bad(&e))?),
                    _ => return Err(bad("expected one vector like (0,0,0)")),
                }
            }
            "space" => {
                self.once("space")?;
                let d = space_dimension(v).ok_or_else(|| bad("unknown space"))?;
                self.set_space_dim(d, key, v)?;
                self.space = Some(v.to_string());
            }
            _ => {
                self.once("space dimension")?;
                let d: usize = v.parse().map_err(|_| bad("not a whole number"))?;
                if !(1..=16).contains(&d) {
                    return Err(bad("space dimension must be 1 to 16"));
                }
                self.set_space_dim(d, key, v)?;
            }
        }
        Ok(())
    }

    fn set_space_dim(&mut self, d: usize, key: &str, v: &str) -> Result<()> {
        match self.space_dim {
            Some(old) if old != d => Err(FormatError::invalid(format!(
                "NRRD field '{key}: {}' disagrees with a space dimension of {old}",
                clip(v)
            ))),
            _ => {
                self.space_dim = Some(d);
                Ok(())
            }
        }
    }

    fn finish(self, len: usize) -> Result<Header> {
        let need = |what: &str| FormatError::invalid(format!("NRRD header has no '{what}' field"));
        let elem = self.elem.ok_or_else(|| need("type"))?;
        let dimension = self.dimension.ok_or_else(|| need("dimension"))?;
        let sizes = self.sizes.ok_or_else(|| need("sizes"))?;
        let encoding = self.encoding.ok_or_else(|| need("encoding"))?;
        let count = |name: &str, n: usize| {
            if n == dimension {
                Ok(())
            } else {
                Err(FormatError::invalid(format!(
                    "NRRD '{name}' has {n} entries but the dimension is {dimension}"
                )))
            }
        };
        count("sizes", sizes.len())?;
        if let Some(s) = &self.spacings {
            count("spacings", s.len())?;
        }
        if let Some(k) = &self.kinds {
            count("kinds", k.len())?;
        }
        if let Some(d) = &self.directions {
            count("space directions", d.len())?;
            let sd = self.space_dim.ok_or_else(|| {
                FormatError::invalid("NRRD 'space directions' needs 'space' or 'space dimension'")
            })?;
            if let Some(bad) = d.iter().flatten().find(|v| v.len() != sd) {
                return Err(FormatError::invalid(format!(
                    "NRRD space direction with {} components in a {sd}D space",
                    bad.len()
                )));
            }
        }
        if let Some(o) = &self.origin {
            let sd = self.space_dim.ok_or_else(|| {
                FormatError::invalid("NRRD 'space origin' needs 'space' or 'space dimension'")
            })?;
            if o.len() != sd {
                return Err(FormatError::invalid(format!(
                    "NRRD space origin with {} components in a {sd}D space",
                    o.len()
                )));
            }
        }
        if elem.size() > 1
            && self.big_endian.is_none()
            && matches!(
                encoding,
                Encoding::Raw | Encoding::Gzip | Encoding::Bzip2 | Encoding::Hex
            )
        {
            return Err(FormatError::invalid(format!(
                "NRRD header has no 'endian' field, which {} data needs",
                elem.name()
            )));
        }
        if self.byte_skip == -1
            && !matches!(encoding, Encoding::Raw | Encoding::Gzip | Encoding::Bzip2)
        {
            return Err(FormatError::invalid(
                "NRRD 'byte skip: -1' is only meaningful for raw, gzip or bzip2 data",
            ));
        }
        Ok(Header {
            elem,
            dimension,
            sizes,
            encoding,
            big_endian: self.big_endian,
            spacings: self.spacings,
            directions: self.directions,
            origin: self.origin,
            space: self.space,
            kinds: self.kinds,
            data_file: self.data_file,
            data_files: self.data_files,
            line_skip: self.line_skip,
            byte_skip: self.byte_skip,
            content: self.content,
            pairs: self.pairs,
            len,
        })
    }
}
