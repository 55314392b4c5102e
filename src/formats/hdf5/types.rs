//! HDF5 element types and filters by the names numpy and h5py give them
//! ("uint16", ">i2", "gzip"), and which element types volscope reads as
//! numbers. Kept apart from the reader so the naming rules sit in one place.

use ::rust_hdf5::format::messages::datatype::{ByteOrder, DatatypeMessage};
use ::rust_hdf5::format::messages::filter::Filter;

/// The numeric element types [`super::read::Scalar`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl Kind {
    pub(super) fn size(self) -> u64 {
        match self {
            Kind::U8 | Kind::I8 => 1,
            Kind::U16 | Kind::I16 => 2,
            Kind::U32 | Kind::I32 | Kind::F32 => 4,
            Kind::U64 | Kind::I64 | Kind::F64 => 8,
        }
    }

    fn numpy_name(self) -> &'static str {
        match self {
            Kind::U8 => "uint8",
            Kind::I8 => "int8",
            Kind::U16 => "uint16",
            Kind::I16 => "int16",
            Kind::U32 => "uint32",
            Kind::I32 => "int32",
            Kind::U64 => "uint64",
            Kind::I64 => "int64",
            Kind::F32 => "float32",
            Kind::F64 => "float64",
        }
    }

    fn numpy_code(self) -> char {
        match self {
            Kind::U8 | Kind::U16 | Kind::U32 | Kind::U64 => 'u',
            Kind::I8 | Kind::I16 | Kind::I32 | Kind::I64 => 'i',
            Kind::F32 | Kind::F64 => 'f',
        }
    }
}

/// The element type of a datatype, or the reason it is not a plain number.
pub(super) fn kind_of(dt: &DatatypeMessage) -> Result<(Kind, bool), String> {
    match dt {
        DatatypeMessage::FixedPoint {
            size,
            signed,
            byte_order,
            ..
        } => {
            let kind = match (size, signed) {
                (1, false) => Kind::U8,
                (1, true) => Kind::I8,
                (2, false) => Kind::U16,
                (2, true) => Kind::I16,
                (4, false) => Kind::U32,
                (4, true) => Kind::I32,
                (8, false) => Kind::U64,
                (8, true) => Kind::I64,
                _ => return Err(format!("{size}-byte integer")),
            };
            Ok((kind, matches!(byte_order, ByteOrder::BigEndian)))
        }
        DatatypeMessage::FloatingPoint {
            size, byte_order, ..
        } => match size {
            4 => Ok((Kind::F32, matches!(byte_order, ByteOrder::BigEndian))),
            8 => Ok((Kind::F64, matches!(byte_order, ByteOrder::BigEndian))),
            2 => Err("float16".into()),
            _ => Err(format!("{size}-byte float")),
        },
        other => Err(class_name(other).into()),
    }
}

/// A short name for a datatype that is not a plain number.
pub(super) fn class_name(dt: &DatatypeMessage) -> &'static str {
    match dt {
        DatatypeMessage::FixedPoint { .. } => "integer",
        DatatypeMessage::FloatingPoint { .. } => "float",
        DatatypeMessage::BitField { .. } => "bitfield",
        DatatypeMessage::Opaque { .. } => "opaque",
        DatatypeMessage::FixedString { .. } => "string",
        DatatypeMessage::Compound { .. } => "compound",
        DatatypeMessage::Enum { .. } => "enum",
        DatatypeMessage::VarLenString { .. } => "vlen string",
        DatatypeMessage::VarLenSequence { .. } => "vlen",
        DatatypeMessage::Array { .. } => "array",
        DatatypeMessage::Reference { .. } => "reference",
    }
}

/// numpy's dtype text for a datatype.
pub(super) fn dtype_text(dt: &DatatypeMessage) -> String {
    match kind_of(dt) {
        Ok((kind, true)) if kind.size() > 1 => format!(">{}{}", kind.numpy_code(), kind.size()),
        Ok((kind, _)) => kind.numpy_name().to_string(),
        Err(_) => match dt {
            DatatypeMessage::FloatingPoint { size: 2, .. } => "float16".into(),
            DatatypeMessage::VarLenString { .. } => "vlen_string".into(),
            other => class_name(other).into(),
        },
    }
}

/// h5py's name for a filter, or "filter N".
pub(super) fn filter_name(f: &Filter) -> String {
    let known = match f.id {
        1 => "gzip",
        2 => "shuffle",
        3 => "fletcher32",
        4 => "szip",
        5 => "nbit",
        6 => "scaleoffset",
        307 => "bzip2",
        32000 => "lzf",
        32001 => "blosc",
        32004 => "lz4",
        32008 => "bitshuffle",
        32013 => "zfp",
        32015 => "zstd",
        32019 => "jpeg",
        32026 => "blosc2",
        _ => "",
    };
    if known.is_empty() {
        match &f.name {
            Some(n) if !n.is_empty() => format!("filter {} ({n})", f.id),
            _ => format!("filter {}", f.id),
        }
    } else {
        known.to_string()
    }
}

/// Filters that only rearrange, check or quantise bytes; the others compress.
pub(super) fn is_compressor(id: u16) -> bool {
    !matches!(id, 2 | 3 | 5 | 6 | 32022 | 32023)
}
