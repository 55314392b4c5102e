//! The MetaImage (ITK MetaIO) text header: `Key = Value` lines ending with
//! `ElementDataFile`, after which (for `LOCAL`) the data starts. Keys are
//! matched without regard to case; keys volscope does not use are kept as
//! metadata, not refused, since MetaIO writers add their own freely.

use crate::formats::nrrd::elements::{parse_float, Elem};
use crate::formats::{FormatError, Result};

/// Longest header read before giving up.
pub const MAX_HEADER: usize = 1 << 20;

/// Where the data is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DataFile {
    /// Right after the header (`.mha`).
    Local,
    /// In a file beside the header (`.mhd`).
    File(String),
}

/// The fields volscope uses, parsed.
#[derive(Debug, Clone)]
pub struct Header {
    /// Sizes of the axes, x first.
    pub dim_size: Vec<u64>,
    /// Element type.
    pub elem: Elem,
    /// Interleaved channels.
    pub channels: u64,
    /// ElementSpacing (or ElementSize).
    pub spacing: Option<Vec<f64>>,
    /// Offset / Position / Origin.
    pub origin: Option<Vec<f64>>,
    /// Most significant byte first.
    pub big_endian: bool,
    /// Binary (true) or ASCII (false) data.
    pub binary: bool,
    /// `TransformMatrix` (or `Rotation`, `Orientation`), as written.
    pub transform: Option<Vec<f64>>,
    /// `AnatomicalOrientation`, as written.
    pub orientation: Option<String>,
    /// zlib-compressed data.
    pub compressed: bool,
    /// Bytes of compressed data, when given.
    pub compressed_size: Option<u64>,
    /// Bytes to skip in a separate data file (-1: data ends the file).
    pub header_size: i64,
    /// Where the data is.
    pub data_file: DataFile,
    /// Other keys, for display.
    pub extra: Vec<(String, String)>,
    /// Bytes up to the first byte of LOCAL data.
    pub len: usize,
}

/// Parse the header at the start of `bytes`.
pub fn parse(bytes: &[u8]) -> Result<Header> {
    let mut pos = 0usize;
    let mut p = Parts::new();
    let data_file = loop {
        let (line, used) = next_line(bytes, pos)?;
        pos += used;
        if line.is_empty() {
            continue;
        }
        if let Some(df) = data_file_line(line)? {
            break df;
        }
        let (key, value) = split(line)?;
        p.set(key, value)?;
    };
    p.spacing = p.spacing.or(p.element_size.take());
    p.data_file = data_file;
    p.len = pos;
    finish(p)
}

/// The header line that starts at `pos` (trimmed), and the bytes it
/// takes with its newline. Errors where the header ends before the
/// ElementDataFile line or grows past [`MAX_HEADER`].
fn next_line(bytes: &[u8], pos: usize) -> Result<(&str, usize)> {
    let too_long = || {
        FormatError::invalid(format!(
            "MetaImage header is longer than {}",
            crate::formats::human_bytes(MAX_HEADER as u64)
        ))
    };
    if pos >= bytes.len() {
        return Err(FormatError::invalid(
            "MetaImage header has no ElementDataFile line (it must be the last key)",
        ));
    }
    let room = MAX_HEADER.checked_sub(pos).ok_or_else(too_long)?;
    let rest = &bytes[pos..];
    let (raw, used) = match rest.iter().take(room).position(|&b| b == b'\n') {
        Some(p) => (&rest[..p], p + 1),
        None if rest.len() <= room => (rest, rest.len()),
        None => return Err(too_long()),
    };
    Ok((text(raw)?.trim(), used))
}

/// The keys of the header, as read so far.
struct Parts {
    ndims: Option<usize>,
    dim_size: Option<Vec<u64>>,
    elem: Option<Elem>,
    channels: u64,
    spacing: Option<Vec<f64>>,
    /// ElementSize, the spacing where ElementSpacing is absent.
    element_size: Option<Vec<f64>>,
    origin: Option<Vec<f64>>,
    big_endian: bool,
    binary: bool,
    compressed: bool,
    transform: Option<Vec<f64>>,
    orientation: Option<String>,
    compressed_size: Option<u64>,
    header_size: i64,
    data_file: DataFile,
    extra: Vec<(String, String)>,
    len: usize,
}

impl Parts {
    /// The values before any key is read.
    fn new() -> Parts {
        Parts {
            ndims: None,
            dim_size: None,
            elem: None,
            channels: 1,
            spacing: None,
            element_size: None,
            origin: None,
            big_endian: false,
            binary: true,
            compressed: false,
            transform: None,
            orientation: None,
            compressed_size: None,
            header_size: 0,
            data_file: DataFile::Local,
            extra: Vec::new(),
            len: 0,
        }
    }

    /// Take one `key = value` line.
    fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let bad = |what: &str| {
            FormatError::invalid(format!("MetaImage '{key} = {}': {what}", clip(value)))
        };
        let nums = || -> Result<Vec<f64>> {
            value
                .split_whitespace()
                .map(|t| parse_float(t).filter(|x| x.is_finite()))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| bad("expected numbers"))
        };
        let flag = || parse_bool(value).ok_or_else(|| bad("expected True or False"));
        match key.to_ascii_lowercase().as_str() {
            "objecttype" => {
                if !value.eq_ignore_ascii_case("image") {
                    return Err(FormatError::Unsupported(format!(
                        "MetaImage objects of type '{}' (only Image)",
                        clip(value)
                    )));
                }
            }
            "ndims" => self.ndims = Some(value.parse().map_err(|_| bad("not a whole number"))?),
            "dimsize" => {
                self.dim_size = Some(
                    value
                        .split_whitespace()
                        .map(|t| t.parse::<u64>())
                        .collect::<std::result::Result<Vec<_>, _>>()
                        .map_err(|_| bad("sizes must be whole numbers"))?,
                )
            }
            "elementtype" => self.elem = Some(parse_type(value)?),
            "elementnumberofchannels" => {
                self.channels = value.parse().map_err(|_| bad("not a whole number"))?
            }
            "elementspacing" => self.spacing = Some(nums()?),
            "elementsize" => self.element_size = Some(nums()?),
            "offset" | "position" | "origin" => self.origin = Some(nums()?),
            "transformmatrix" | "rotation" | "orientation" => self.transform = Some(nums()?),
            "anatomicalorientation" => {
                self.orientation = Some(value.to_string());
                self.keep(key, value);
            }
            "binarydatabyteordermsb" | "elementbyteordermsb" | "byteordermsb" => {
                self.big_endian = flag()?
            }
            "binarydata" => self.binary = flag()?,
            "compresseddata" => self.compressed = flag()?,
            "compresseddatasize" => {
                self.compressed_size = Some(value.parse().map_err(|_| bad("not a whole number"))?)
            }
            "headersize" => {
                self.header_size = value.parse().map_err(|_| bad("not a whole number"))?;
                if self.header_size < -1 {
                    return Err(bad("HeaderSize is -1 or more"));
                }
            }
            _ => self.keep(key, value),
        }
        Ok(())
    }

    /// Keep a key for display (the first 64).
    fn keep(&mut self, key: &str, value: &str) {
        if self.extra.len() < 64 {
            self.extra.push((key.to_string(), value.to_string()));
        }
    }
}

fn finish(p: Parts) -> Result<Header> {
    let dim_size = p
        .dim_size
        .ok_or_else(|| FormatError::invalid("MetaImage header has no DimSize"))?;
    let ndims = p.ndims.unwrap_or(dim_size.len());
    if dim_size.len() != ndims {
        return Err(FormatError::invalid(format!(
            "MetaImage DimSize has {} entries but NDims is {ndims}",
            dim_size.len()
        )));
    }
    if ndims == 0 {
        return Err(FormatError::invalid("MetaImage NDims is 0"));
    }
    if ndims > 4 {
        return Err(FormatError::Unsupported(format!(
            "MetaImage files of {ndims} dimensions (volscope reads 1 to 4)"
        )));
    }
    let elem = p
        .elem
        .ok_or_else(|| FormatError::invalid("MetaImage header has no ElementType"))?;
    if !(1..=4).contains(&p.channels) {
        return Err(FormatError::Unsupported(format!(
            "MetaImage ElementNumberOfChannels = {} (a volume has 1 to 4 channels)",
            p.channels
        )));
    }
    if p.compressed && !p.binary {
        return Err(FormatError::invalid(
            "MetaImage says CompressedData = True with BinaryData = False",
        ));
    }
    if p.header_size == -1 && p.compressed {
        return Err(FormatError::invalid(
            "MetaImage HeaderSize = -1 needs uncompressed data",
        ));
    }
    Ok(Header {
        dim_size,
        elem,
        channels: p.channels,
        spacing: p.spacing,
        origin: p.origin,
        big_endian: p.big_endian,
        binary: p.binary,
        compressed: p.compressed,
        transform: p.transform,
        orientation: p.orientation,
        compressed_size: p.compressed_size,
        header_size: p.header_size,
        data_file: p.data_file,
        extra: p.extra,
        len: p.len,
    })
}

fn text(b: &[u8]) -> Result<&str> {
    let b = b.strip_suffix(b"\r").unwrap_or(b);
    std::str::from_utf8(b)
        .map_err(|_| FormatError::invalid("MetaImage header holds bytes that are not text"))
}

fn clip(s: &str) -> String {
    s.chars()
        .take(60)
        .collect::<String>()
        .escape_debug()
        .to_string()
}

fn split(line: &str) -> Result<(&str, &str)> {
    let eq = line.find('=').ok_or_else(|| {
        FormatError::invalid(format!(
            "MetaImage header line '{}' is not 'Key = Value' (is the ElementDataFile line missing?)",
            clip(line)
        ))
    })?;
    Ok((line[..eq].trim(), line[eq + 1..].trim()))
}

/// The ElementDataFile value of `line`, if it is that line.
fn data_file_line(line: &str) -> Result<Option<DataFile>> {
    let line = line.trim();
    let Some(eq) = line.find('=') else {
        return Ok(None);
    };
    if !line[..eq].trim().eq_ignore_ascii_case("ElementDataFile") {
        return Ok(None);
    }
    let v = line[eq + 1..].trim();
    if v.eq_ignore_ascii_case("local") {
        return Ok(Some(DataFile::Local));
    }
    if v.split_whitespace()
        .next()
        .is_some_and(|t| t.eq_ignore_ascii_case("list"))
    {
        return Err(FormatError::Unsupported(
            "MetaImage 'ElementDataFile = LIST' (one file per slice)".into(),
        ));
    }
    if v.contains('%') {
        return Err(FormatError::Unsupported(format!(
            "MetaImage data file patterns ('{}'); join the slices into one file",
            clip(v)
        )));
    }
    if v.is_empty() {
        return Err(FormatError::invalid("MetaImage ElementDataFile is empty"));
    }
    Ok(Some(DataFile::File(v.to_string())))
}

fn parse_bool(v: &str) -> Option<bool> {
    match v.to_ascii_lowercase().as_str() {
        "true" | "1" | "yes" => Some(true),
        "false" | "0" | "no" => Some(false),
        _ => None,
    }
}

/// The element type of a MetaIO `ElementType` (the `_ARRAY` forms too).
pub fn parse_type(v: &str) -> Result<Elem> {
    let t = v.to_ascii_uppercase();
    let t = t.strip_suffix("_ARRAY").unwrap_or(&t);
    Ok(match t {
        "MET_CHAR" => Elem::I8,
        "MET_UCHAR" => Elem::U8,
        "MET_SHORT" => Elem::I16,
        "MET_USHORT" => Elem::U16,
        // MetaIO's LONG is 4 bytes, whatever C's long is.
        "MET_INT" | "MET_LONG" => Elem::I32,
        "MET_UINT" | "MET_ULONG" => Elem::U32,
        "MET_LONG_LONG" => Elem::I64,
        "MET_ULONG_LONG" => Elem::U64,
        "MET_FLOAT" => Elem::F32,
        "MET_DOUBLE" => Elem::F64,
        _ => {
            return Err(FormatError::Unsupported(format!(
                "the MetaImage ElementType '{}'",
                clip(v)
            )))
        }
    })
}
