//! Opening one DICOM file (after the bounds scan) and reading the attributes
//! volscope uses into a plain [`Header`], so that the series and multi-frame
//! code never touch dicom-object's types.

use super::super::{io, FormatError, LoadOptions, Result};
use super::scan::{self, Scanned};
use dicom_core::dictionary::{DataDictionary, DataDictionaryEntry};
use dicom_core::header::Header as _;
use dicom_core::{DataElement, PrimitiveValue, Tag, VR};
use dicom_dictionary_std::tags;
use dicom_object::StandardDataDictionary;
use dicom_object::{DefaultDicomObject, InMemDicomObject, OpenFileOptions};
use std::path::Path;

/// A DICOM object parsed by dicom-object.
pub type Object = DefaultDicomObject;

/// The attributes of one file that decide how its pixels become voxels.
#[derive(Debug, Clone, Default)]
pub struct Header {
    /// Transfer syntax UID.
    pub ts_uid: String,
    /// Samples are big-endian (explicit VR big endian).
    pub big_endian: bool,
    /// Declared length of native pixel data (None: encapsulated or absent).
    pub pixel_len: Option<u64>,
    /// The file has a PixelData element.
    pub has_pixels: bool,
    /// Where the header of the top-level PixelData element starts in the
    /// file (None: deflated data set, a file without the DICM marker, or
    /// no pixel data), for a later read of the pixel data alone.
    pub pixel_at: Option<usize>,
    /// The file has float pixel data, which is not read.
    pub float_pixels: bool,
    /// SOP Class UID.
    pub sop_class: String,
    /// Rows (y).
    pub rows: u32,
    /// Columns (x).
    pub cols: u32,
    /// NumberOfFrames, 1 when absent.
    pub frames: u32,
    /// SamplesPerPixel.
    pub samples: u16,
    /// BitsAllocated.
    pub bits_allocated: u16,
    /// BitsStored.
    pub bits_stored: u16,
    /// HighBit.
    pub high_bit: u16,
    /// PixelRepresentation 1: two's complement.
    pub signed: bool,
    /// PhotometricInterpretation.
    pub photometric: String,
    /// PlanarConfiguration (1: colour planes one after the other).
    pub planar: u16,
    /// SeriesInstanceUID.
    pub series_uid: Option<String>,
    /// Modality.
    pub modality: Option<String>,
    /// SeriesDescription.
    pub series_description: Option<String>,
    /// ImagePositionPatient.
    pub position: Option<[f64; 3]>,
    /// ImageOrientationPatient (row then column direction cosines).
    pub orientation: Option<[f64; 6]>,
    /// PixelSpacing: [between rows (y), between columns (x)].
    pub pixel_spacing: Option<[f64; 2]>,
    /// SliceThickness.
    pub slice_thickness: Option<f64>,
    /// SpacingBetweenSlices.
    pub spacing_between: Option<f64>,
    /// InstanceNumber.
    pub instance: Option<i64>,
    /// AcquisitionNumber.
    pub acquisition: Option<i64>,
    /// TemporalPositionIdentifier.
    pub temporal: Option<i64>,
    /// RescaleSlope (1 when absent).
    pub slope: f64,
    /// RescaleIntercept (0 when absent).
    pub intercept: f64,
    /// RescaleSlope or RescaleIntercept is present.
    pub has_rescale: bool,
    /// RescaleType.
    pub rescale_type: Option<String>,
    /// DoseGridScaling (RT dose).
    pub dose_scaling: Option<f64>,
    /// DoseUnits (GY or RELATIVE).
    pub dose_units: Option<String>,
    /// Units (PET).
    pub units: Option<String>,
    /// First WindowCenter and WindowWidth.
    pub window: Option<(f64, f64)>,
    /// GridFrameOffsetVector (RT dose).
    pub grid_offsets: Option<Vec<f64>>,
    /// Patient-identifying fields present, as (label, value).
    pub phi: Vec<(String, String)>,
}

/// A file's bytes, bounds-checked and parsed. `until_pixels` stops before
/// the pixel data (for grouping a series without holding every slice); the
/// file is then mapped to be read on demand, so that only the pages the
/// bounds walk and the parse touch are read, not the pixel data.
pub fn open(path: &Path, opts: &LoadOptions, until_pixels: bool) -> Result<(Object, Header)> {
    let bytes = if until_pixels {
        io::map_file_lazy(path, 0)?
    } else {
        io::map_file(path)?
    };
    open_bytes(&bytes, opts, until_pixels)
}

/// As [`open`], from bytes in memory.
pub fn open_bytes(
    bytes: &[u8],
    opts: &LoadOptions,
    until_pixels: bool,
) -> Result<(Object, Header)> {
    let mut wrapped = Vec::new();
    let bytes = if scan::meta_start(bytes).is_none() {
        match super::bare::wrap(bytes) {
            Some(w) => {
                wrapped = w;
                &wrapped[..]
            }
            None => bytes,
        }
    } else {
        bytes
    };
    let mut scanned = scan::scan(bytes, opts)?;
    if !wrapped.is_empty() {
        // The offsets are in the wrapped bytes, not in the file.
        scanned.pixel_at = None;
    }
    let mut o = OpenFileOptions::new();
    if until_pixels {
        o = o.read_until(tags::PIXEL_DATA);
    }
    let mut obj = o
        .from_reader(bytes)
        .map_err(|e| FormatError::invalid(format!("DICOM parse error: {}", chain(&e))))?;
    resolve_unknown(&mut obj, scanned.big_endian);
    let h = Header::read(&obj, &scanned)?;
    Ok((obj, h))
}

/// Give UN elements (as written by converters that drop VRs) the VR the
/// dictionary knows, so that their values read as strings and numbers.
/// Top level only; sequences inside UN stay as bytes.
fn resolve_unknown(obj: &mut InMemDicomObject, big: bool) {
    let fixes: Vec<_> = obj
        .iter()
        .filter(|e| e.vr() == VR::UN && e.tag() != tags::PIXEL_DATA)
        .filter_map(|e| {
            let vr = StandardDataDictionary.by_tag(e.tag())?.vr().relaxed();
            let bytes = e.to_bytes().ok()?;
            let v = reinterpret(vr, &bytes, big)?;
            Some(DataElement::new(e.tag(), vr, v))
        })
        .collect();
    for f in fixes {
        obj.put(f);
    }
}

fn reinterpret(vr: VR, b: &[u8], big: bool) -> Option<PrimitiveValue> {
    use dicom_core::value::C;
    fn nums<T, const N: usize>(
        b: &[u8],
        big: bool,
        le: fn([u8; N]) -> T,
        be: fn([u8; N]) -> T,
    ) -> C<T> {
        b.chunks_exact(N)
            .filter_map(|c| c.try_into().ok())
            .map(|a: [u8; N]| if big { be(a) } else { le(a) })
            .collect()
    }
    let text = || {
        String::from_utf8_lossy(b)
            .trim_end_matches(['\0', ' '])
            .to_string()
    };
    Some(match vr {
        VR::AE
        | VR::AS
        | VR::CS
        | VR::DA
        | VR::DS
        | VR::DT
        | VR::IS
        | VR::LO
        | VR::PN
        | VR::SH
        | VR::TM
        | VR::UC
        | VR::UI => {
            PrimitiveValue::Strs(text().split('\\').map(|s| s.trim().to_string()).collect())
        }
        VR::LT | VR::ST | VR::UT | VR::UR => PrimitiveValue::Str(text()),
        VR::US => PrimitiveValue::U16(nums(b, big, u16::from_le_bytes, u16::from_be_bytes)),
        VR::SS => PrimitiveValue::I16(nums(b, big, i16::from_le_bytes, i16::from_be_bytes)),
        VR::UL => PrimitiveValue::U32(nums(b, big, u32::from_le_bytes, u32::from_be_bytes)),
        VR::SL => PrimitiveValue::I32(nums(b, big, i32::from_le_bytes, i32::from_be_bytes)),
        VR::FL => PrimitiveValue::F32(nums(b, big, f32::from_le_bytes, f32::from_be_bytes)),
        VR::FD => PrimitiveValue::F64(nums(b, big, f64::from_le_bytes, f64::from_be_bytes)),
        _ => return None,
    })
}

/// An error and its sources, joined with ": " (dicom-rs errors put the
/// useful part in the source chain).
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    let mut n = 0;
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        src = c.source();
        n += 1;
        if n > 8 {
            break;
        }
    }
    s
}

/// A trimmed string value; None when absent or empty.
pub fn string(obj: &InMemDicomObject, tag: Tag) -> Option<String> {
    let v = obj.get(tag)?.to_str().ok()?;
    let t = v.trim_matches(|c: char| c == '\0' || c.is_whitespace());
    (!t.is_empty()).then(|| t.to_string())
}

/// All numeric values of an element (DS, IS, FD, US...); None when absent,
/// empty or not numbers.
pub fn floats(obj: &InMemDicomObject, tag: Tag) -> Option<Vec<f64>> {
    let v = obj.get(tag)?.to_multi_float64().ok()?;
    (!v.is_empty() && v.iter().all(|x| x.is_finite())).then_some(v)
}

/// The first numeric value of an element.
pub fn float(obj: &InMemDicomObject, tag: Tag) -> Option<f64> {
    floats(obj, tag)?.first().copied()
}

/// An integer value.
pub fn int(obj: &InMemDicomObject, tag: Tag) -> Option<i64> {
    obj.get(tag)?.to_int::<i64>().ok()
}

fn array<const N: usize>(v: Option<Vec<f64>>) -> Option<[f64; N]> {
    let v = v?;
    v.get(..N)?.try_into().ok()
}

/// Numeric values of `tag`, read from the first item of sequence `seq` in
/// the per-frame group `frame` if there, else from the shared functional
/// groups (enhanced multi-frame objects).
pub fn functional(
    obj: &InMemDicomObject,
    frame: Option<&InMemDicomObject>,
    seq: Tag,
    tag: Tag,
) -> Option<Vec<f64>> {
    let from = |group: &InMemDicomObject| -> Option<Vec<f64>> {
        let item = group.get(seq)?.items()?.first()?;
        floats(item, tag)
    };
    if let Some(v) = frame.and_then(from) {
        return Some(v);
    }
    let shared = obj
        .get(tags::SHARED_FUNCTIONAL_GROUPS_SEQUENCE)?
        .items()?
        .first()?;
    from(shared)
}

/// The per-frame functional group items, when there is one per frame.
pub fn per_frame(obj: &InMemDicomObject) -> Option<&[InMemDicomObject]> {
    obj.get(tags::PER_FRAME_FUNCTIONAL_GROUPS_SEQUENCE)?.items()
}

/// PixelSpacing, else ImagerPixelSpacing, else the first frame's pixel
/// measures (enhanced multi-frame objects).
fn pixel_spacing(o: &InMemDicomObject) -> Option<[f64; 2]> {
    array::<2>(floats(o, tags::PIXEL_SPACING))
        .or_else(|| array::<2>(floats(o, tags::IMAGER_PIXEL_SPACING)))
        .or_else(|| {
            per_frame(o).and_then(|f| {
                array::<2>(functional(
                    o,
                    f.first(),
                    tags::PIXEL_MEASURES_SEQUENCE,
                    tags::PIXEL_SPACING,
                ))
            })
        })
}

const PHI: [(Tag, &str); 10] = [
    (tags::PATIENT_NAME, "patient name"),
    (tags::PATIENT_ID, "patient id"),
    (tags::PATIENT_BIRTH_DATE, "birth date"),
    (tags::PATIENT_SEX, "sex"),
    (tags::PATIENT_AGE, "age"),
    (tags::PATIENT_ADDRESS, "address"),
    (tags::STUDY_DATE, "study date"),
    (tags::ACCESSION_NUMBER, "accession"),
    (tags::INSTITUTION_NAME, "institution"),
    (tags::REFERRING_PHYSICIAN_NAME, "referring physician"),
];

impl Header {
    /// Read the attributes of a parsed object.
    pub fn read(obj: &Object, s: &Scanned) -> Result<Header> {
        let o: &InMemDicomObject = obj;
        let frames = match int(o, tags::NUMBER_OF_FRAMES) {
            None => 1,
            Some(n) if (1..=u32::MAX as i64).contains(&n) => n as u32,
            Some(n) => {
                return Err(FormatError::invalid(format!(
                    "NumberOfFrames is {n}: it must be at least 1"
                )))
            }
        };
        let us = |tag: Tag| int(o, tag).and_then(|v| u16::try_from(v).ok());
        let ps = pixel_spacing(o);
        let slope = float(o, tags::RESCALE_SLOPE);
        let intercept = float(o, tags::RESCALE_INTERCEPT);
        let window = match (float(o, tags::WINDOW_CENTER), float(o, tags::WINDOW_WIDTH)) {
            (Some(c), Some(w)) => Some((c, w)),
            _ => None,
        };
        let phi = PHI
            .iter()
            .filter_map(|(t, label)| string(o, *t).map(|v| (label.to_string(), v)))
            .collect();
        let bits_allocated = us(tags::BITS_ALLOCATED).unwrap_or(0);
        Ok(Header {
            ts_uid: s.ts_uid.clone(),
            big_endian: s.big_endian,
            pixel_len: s.pixel_len,
            has_pixels: s.has_pixels,
            pixel_at: s.pixel_at,
            float_pixels: s.float_pixels,
            sop_class: obj.meta().media_storage_sop_class_uid().to_string(),
            rows: us(tags::ROWS).unwrap_or(0) as u32,
            cols: us(tags::COLUMNS).unwrap_or(0) as u32,
            frames,
            samples: us(tags::SAMPLES_PER_PIXEL).unwrap_or(1),
            bits_allocated,
            bits_stored: us(tags::BITS_STORED).unwrap_or(bits_allocated),
            high_bit: us(tags::HIGH_BIT).unwrap_or_else(|| {
                us(tags::BITS_STORED)
                    .unwrap_or(bits_allocated)
                    .saturating_sub(1)
            }),
            signed: us(tags::PIXEL_REPRESENTATION) == Some(1),
            photometric: string(o, tags::PHOTOMETRIC_INTERPRETATION)
                .unwrap_or_else(|| "MONOCHROME2".into()),
            planar: us(tags::PLANAR_CONFIGURATION).unwrap_or(0),
            series_uid: string(o, tags::SERIES_INSTANCE_UID),
            modality: string(o, tags::MODALITY),
            series_description: string(o, tags::SERIES_DESCRIPTION),
            position: array::<3>(floats(o, tags::IMAGE_POSITION_PATIENT)),
            orientation: array::<6>(floats(o, tags::IMAGE_ORIENTATION_PATIENT)),
            pixel_spacing: ps,
            slice_thickness: float(o, tags::SLICE_THICKNESS),
            spacing_between: float(o, tags::SPACING_BETWEEN_SLICES),
            instance: int(o, tags::INSTANCE_NUMBER),
            acquisition: int(o, tags::ACQUISITION_NUMBER),
            temporal: int(o, tags::TEMPORAL_POSITION_IDENTIFIER),
            slope: slope.unwrap_or(1.0),
            intercept: intercept.unwrap_or(0.0),
            has_rescale: slope.is_some() || intercept.is_some(),
            rescale_type: string(o, tags::RESCALE_TYPE),
            dose_scaling: float(o, tags::DOSE_GRID_SCALING),
            dose_units: string(o, tags::DOSE_UNITS),
            units: string(o, tags::UNITS),
            window,
            grid_offsets: floats(o, tags::GRID_FRAME_OFFSET_VECTOR),
            phi,
        })
    }

    /// Samples per frame (rows · cols · samples per pixel), checked.
    pub fn frame_samples(&self) -> Option<u64> {
        (self.rows as u64)
            .checked_mul(self.cols as u64)?
            .checked_mul(self.samples as u64)
    }

    /// "64x64 int16" and the like, for messages.
    pub fn describe(&self) -> String {
        let ty = format!(
            "{}{}",
            if self.signed { "int" } else { "uint" },
            self.bits_allocated
        );
        let spp = if self.samples > 1 {
            format!(" x{}", self.samples)
        } else {
            String::new()
        };
        if self.frames > 1 {
            format!("{}x{}x{} {ty}{spp}", self.cols, self.rows, self.frames)
        } else {
            format!("{}x{} {ty}{spp}", self.cols, self.rows)
        }
    }
}
