//! VTK XML ImageData (`.vti`): the element tree, then each DataArray's
//! values from ASCII text, inline base64, or the appended block (raw or
//! base64), each optionally zlib-compressed in VTK's block layout.
//!
//! The XML is scanned with quick-xml only up to `<AppendedData>`: what
//! follows the `_` marker there is arbitrary bytes, not XML, so it is
//! addressed by the arrays' offsets instead of parsed; `super::payload`
//! decodes each binary payload. Only single-piece ImageData is read.

use super::elements::{
    array_bytes, decode, finite_floats, grid_counts, invalid, parse_numbers, too_big, truncated,
    Budget, Elem, IDENTITY,
};
use super::parse::{Array, Association, ImageData, Result, Scalar, VtkError};
use super::payload::{read_payload, Layout, Source};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Binary,
    Appended,
}

/// One `<DataArray>` as declared, with its inline text.
struct Spec {
    name: String,
    association: Association,
    kind: String,
    type_name: String,
    comps: u32,
    format: Format,
    offset: u64,
    tuples: Option<u64>,
    text: Vec<u8>,
}

/// What the scan of the XML collects.
#[derive(Default)]
struct Scan {
    version: String,
    big_endian: bool,
    header64: bool,
    compressor: Option<String>,
    seen_root: bool,
    image: Option<ImageAttrs>,
    pieces: Vec<Option<[i64; 6]>>,
    section: Option<(Association, Vec<(String, String)>)>,
    field_depth: usize,
    current: Option<(Spec, usize)>,
    specs: Vec<Spec>,
    skipped: Vec<String>,
    /// Start of the appended bytes (after `_`) and whether they are raw.
    appended: Option<(usize, bool)>,
}

struct ImageAttrs {
    whole: [i64; 6],
    origin: [f64; 3],
    spacing: [f64; 3],
    direction: [[f64; 3]; 3],
}

pub(super) fn read(bytes: &[u8], budget: &mut Budget) -> Result<ImageData> {
    let scan = scan(bytes)?;
    let image = scan
        .image
        .as_ref()
        .ok_or_else(|| invalid("no <ImageData> element"))?;
    let extent = match scan.pieces.as_slice() {
        [] => return Err(invalid("ImageData has no <Piece>")),
        [one] => one.unwrap_or(image.whole),
        many => {
            return Err(VtkError::Unsupported(format!(
                "ImageData with {} pieces in one file",
                many.len()
            )))
        }
    };
    let (point_dims, points, cells) = grid_counts(&extent)?;
    let mut arrays = Vec::new();
    let mut skipped = scan.skipped.clone();
    let mut formats: Vec<&str> = Vec::new();
    for spec in &scan.specs {
        let Some((elem, vtk_type)) = elem_of(&spec.type_name) else {
            skipped.push(format!(
                "{} array '{}' ({})",
                assoc_word(spec.association),
                spec.name,
                spec.type_name
            ));
            continue;
        };
        let tuples = match spec.association {
            Association::Point => points,
            Association::Cell => cells,
        };
        if let Some(t) = spec.tuples.filter(|&t| t != tuples) {
            return Err(invalid(format!(
                "array '{}' declares {t} tuples, the extent has {tuples}",
                spec.name
            )));
        }
        let what = format!("array '{}'", spec.name);
        let nbytes = array_bytes(tuples, spec.comps, elem.size(), &what)?;
        budget.take(&what, nbytes)?;
        let data = array_data(bytes, &scan, spec, elem, nbytes, &what)?;
        let word = match spec.format {
            Format::Ascii => "ascii",
            Format::Binary => "inline base64",
            Format::Appended if scan.appended.is_some_and(|a| a.1) => "appended raw",
            Format::Appended => "appended base64",
        };
        if !formats.contains(&word) {
            formats.push(word);
        }
        arrays.push(Array {
            name: spec.name.clone(),
            association: spec.association,
            components: spec.comps,
            kind: spec.kind.clone(),
            vtk_type: vtk_type.to_string(),
            data,
            lookup_table: None,
        });
    }
    let storage = storage_words(&scan, &formats);
    Ok(ImageData {
        extent,
        point_dims,
        origin: image.origin,
        spacing: image.spacing,
        direction: image.direction,
        arrays,
        lookup_tables: Vec::new(),
        version: scan.version.clone(),
        header: String::new(),
        storage,
        skipped,
    })
}

/// One array's values: ASCII numbers, or the inline or appended binary
/// payload (`nbytes` once decoded).
fn array_data(
    bytes: &[u8],
    scan: &Scan,
    spec: &Spec,
    elem: Elem,
    nbytes: u64,
    what: &str,
) -> Result<Scalar> {
    Ok(match spec.format {
        Format::Ascii => {
            let count = usize::try_from(nbytes / elem.size()).map_err(|_| too_big(what))?;
            let mut words = spec
                .text
                .split(|b| b.is_ascii_whitespace())
                .filter(|w| !w.is_empty());
            parse_numbers(elem, count, what, || words.next())?
        }
        Format::Binary | Format::Appended => {
            let mut src = source(bytes, scan, spec)?;
            let layout = Layout {
                header64: scan.header64,
                big_endian: scan.big_endian,
                compressor: scan.compressor.as_deref(),
            };
            let payload = read_payload(&mut src, &layout, nbytes, what)?;
            decode(elem, &payload, scan.big_endian)
        }
    })
}

/// How the arrays were stored, for the volume's description.
fn storage_words(scan: &Scan, formats: &[&str]) -> String {
    let mut storage = format!("XML {}", formats.join(" + "));
    if formats.iter().any(|f| *f != "ascii") {
        let zlib = if scan.compressor.is_some() {
            ", zlib"
        } else {
            ""
        };
        let words = if scan.header64 { "UInt64" } else { "UInt32" };
        let order = if scan.big_endian { "big" } else { "little" };
        storage += &format!("{zlib}, {words} headers, {order}-endian");
    }
    storage
}

fn scan(bytes: &[u8]) -> Result<Scan> {
    let mut r = Reader::from_reader(bytes);
    let mut s = Scan::default();
    loop {
        let ev = r.read_event().map_err(|e| invalid(format!("XML: {e}")))?;
        match ev {
            Event::Start(e) => {
                let at_appended = s.start(&e, false)?;
                if at_appended {
                    let pos = usize::try_from(r.buffer_position()).map_err(|_| too_big("file"))?;
                    s.appended_at(bytes, pos, &e)?;
                    break;
                }
            }
            Event::Empty(e) => {
                s.start(&e, true)?;
            }
            Event::End(e) => s.end(e.name().as_ref()),
            Event::Text(t) => s.text(&t),
            Event::CData(t) => s.text(&t),
            Event::Eof => break,
            _ => {}
        }
    }
    if !s.seen_root {
        return Err(invalid("no <VTKFile> root element"));
    }
    Ok(s)
}

impl Scan {
    /// Handle an opening tag. Returns true at `<AppendedData>`, where the
    /// XML ends for our purposes.
    fn start(&mut self, e: &BytesStart, empty: bool) -> Result<bool> {
        if let Some((_, depth)) = self.current.as_mut() {
            if !empty {
                *depth += 1;
            }
            return Ok(false);
        }
        let at = attrs(e)?;
        let get = |k: &str| attr(&at, k);
        match e.name().as_ref() {
            b"VTKFile" => self.root(&at)?,
            _ if !self.seen_root => return Err(invalid("the root element is not <VTKFile>")),
            b"ImageData" => {
                let whole = ints6(
                    get("WholeExtent").ok_or_else(|| invalid("ImageData has no WholeExtent"))?,
                )?;
                let origin = get("Origin").map_or(Ok([0.0; 3]), |v| floats(v, "Origin"))?;
                let spacing = get("Spacing").map_or(Ok([1.0; 3]), |v| floats(v, "Spacing"))?;
                let direction = match get("Direction") {
                    None => IDENTITY,
                    Some(v) => {
                        let d: [f64; 9] = floats(v, "Direction")?;
                        [[d[0], d[1], d[2]], [d[3], d[4], d[5]], [d[6], d[7], d[8]]]
                    }
                };
                self.image = Some(ImageAttrs {
                    whole,
                    origin,
                    spacing,
                    direction,
                });
            }
            b"Piece" => self.pieces.push(get("Extent").map(ints6).transpose()?),
            b"PointData" | b"CellData" if !empty => {
                let assoc = if e.name().as_ref() == b"PointData" {
                    Association::Point
                } else {
                    Association::Cell
                };
                self.section = Some((assoc, at.clone()));
            }
            b"FieldData" if !empty => self.field_depth += 1,
            b"DataArray" => {
                let name = get("Name").unwrap_or("").to_string();
                if self.field_depth > 0 || self.section.is_none() {
                    self.skipped.push(format!("field data array '{name}'"));
                    if !empty {
                        self.field_depth += 1;
                    }
                    return Ok(false);
                }
                let spec = self.spec(name, &at)?;
                if empty {
                    self.specs.push(spec);
                } else {
                    self.current = Some((spec, 0));
                }
            }
            b"AppendedData" if !empty => return Ok(true),
            _ => {}
        }
        Ok(false)
    }

    fn root(&mut self, at: &[(String, String)]) -> Result<()> {
        let get = |k: &str| attr(at, k);
        self.seen_root = true;
        let kind = get("type").unwrap_or("");
        if kind != "ImageData" {
            let hint = if kind == "PImageData" {
                " (a .pvti: its pieces are other files)"
            } else {
                ""
            };
            return Err(VtkError::Unsupported(format!(
                "VTK XML dataset type \"{kind}\"{hint}; only ImageData is read"
            )));
        }
        self.version = get("version").unwrap_or("").to_string();
        self.big_endian = match get("byte_order").unwrap_or("LittleEndian") {
            "LittleEndian" => false,
            "BigEndian" => true,
            o => return Err(invalid(format!("byte_order \"{o}\""))),
        };
        self.header64 = match get("header_type").unwrap_or("UInt32") {
            "UInt32" => false,
            "UInt64" => true,
            o => return Err(invalid(format!("header_type \"{o}\""))),
        };
        self.compressor = get("compressor")
            .filter(|c| !c.is_empty())
            .map(str::to_string);
        Ok(())
    }

    fn spec(&self, name: String, at: &[(String, String)]) -> Result<Spec> {
        let get = |k: &str| attr(at, k);
        let (association, roles) = self
            .section
            .clone()
            .unwrap_or((Association::Point, Vec::new()));
        let kind = roles
            .iter()
            .find(|(_, v)| *v == name)
            .and_then(|(k, _)| role(k))
            .unwrap_or("field")
            .to_string();
        let comps = match get("NumberOfComponents") {
            None => 1,
            Some(v) => v
                .trim()
                .parse::<u32>()
                .ok()
                .filter(|&c| c > 0)
                .ok_or_else(|| invalid(format!("array '{name}': NumberOfComponents \"{v}\"")))?,
        };
        let format = match get("format").unwrap_or("ascii") {
            "ascii" => Format::Ascii,
            "binary" => Format::Binary,
            "appended" => Format::Appended,
            o => return Err(invalid(format!("array '{name}': format \"{o}\""))),
        };
        let num = |k: &str| -> Result<Option<u64>> {
            get(k)
                .map(|v| {
                    v.trim()
                        .parse::<u64>()
                        .map_err(|_| invalid(format!("array '{name}': {k} \"{v}\"")))
                })
                .transpose()
        };
        let offset = num("offset")?;
        if format == Format::Appended && offset.is_none() {
            return Err(invalid(format!("appended array '{name}' has no offset")));
        }
        Ok(Spec {
            type_name: get("type").unwrap_or("").to_string(),
            tuples: num("NumberOfTuples")?,
            offset: offset.unwrap_or(0),
            name,
            association,
            kind,
            comps,
            format,
            text: Vec::new(),
        })
    }

    fn end(&mut self, name: &[u8]) {
        if let Some((_, depth)) = self.current.as_mut() {
            if *depth > 0 {
                *depth -= 1;
            } else if let Some((spec, _)) = self.current.take() {
                self.specs.push(spec);
            }
            return;
        }
        match name {
            b"PointData" | b"CellData" => self.section = None,
            b"FieldData" | b"DataArray" if self.field_depth > 0 => self.field_depth -= 1,
            _ => {}
        }
    }

    fn text(&mut self, t: &[u8]) {
        if let Some((spec, 0)) = self.current.as_mut() {
            spec.text.extend_from_slice(t);
        }
    }

    /// Find the `_` that starts the appended bytes, after the tag at `pos`.
    fn appended_at(&mut self, bytes: &[u8], pos: usize, e: &BytesStart) -> Result<()> {
        let at = attrs(e)?;
        let enc = attr(&at, "encoding").unwrap_or("base64");
        let raw = match enc {
            "raw" => true,
            "base64" => false,
            o => return Err(invalid(format!("AppendedData encoding \"{o}\""))),
        };
        let rest = bytes.get(pos..).unwrap_or(&[]);
        let skip = rest.iter().position(|b| !b.is_ascii_whitespace());
        match skip {
            Some(i) if rest[i] == b'_' => self.appended = Some((pos + i + 1, raw)),
            _ => return Err(invalid("AppendedData does not start with '_'")),
        }
        Ok(())
    }
}

/// Where a binary array's bytes come from.
fn source<'a>(bytes: &'a [u8], scan: &Scan, spec: &'a Spec) -> Result<Source<'a>> {
    if spec.format == Format::Binary {
        return Ok(Source::base64(&spec.text, 0));
    }
    let (start, raw) = scan.appended.ok_or_else(|| {
        invalid(format!(
            "array '{}' is appended but the file has no AppendedData",
            spec.name
        ))
    })?;
    let region = &bytes[start.min(bytes.len())..];
    let offset = usize::try_from(spec.offset)
        .ok()
        .filter(|&o| o <= region.len())
        .ok_or_else(|| {
            truncated(format!(
                "array '{}' offset {} is past the appended data",
                spec.name, spec.offset
            ))
        })?;
    if raw {
        Ok(Source::raw(region, offset))
    } else {
        let end = region
            .iter()
            .position(|&b| b == b'<')
            .unwrap_or(region.len());
        if offset > end {
            return Err(truncated(format!(
                "array '{}' offset is past the base64 text",
                spec.name
            )));
        }
        Ok(Source::base64(&region[..end], offset))
    }
}

/// XML type name → element and the name VTK gives the array's type.
fn elem_of(t: &str) -> Option<(Elem, &'static str)> {
    Some(match t {
        "Int8" => (Elem::I8, "signed char"),
        "UInt8" => (Elem::U8, "unsigned char"),
        "Int16" => (Elem::I16, "short"),
        "UInt16" => (Elem::U16, "unsigned short"),
        "Int32" => (Elem::I32, "int"),
        "UInt32" => (Elem::U32, "unsigned int"),
        "Int64" => (Elem::I64, "long long"),
        "UInt64" => (Elem::U64, "unsigned long long"),
        "Float32" => (Elem::F32, "float"),
        "Float64" => (Elem::F64, "double"),
        _ => return None,
    })
}

/// PointData/CellData attribute naming the active array → our kind word.
fn role(attr: &str) -> Option<&'static str> {
    Some(match attr {
        "Scalars" => "scalars",
        "Vectors" => "vectors",
        "Normals" => "normals",
        "Tensors" => "tensors",
        "TCoords" => "texture_coordinates",
        "GlobalIds" => "global_ids",
        "PedigreeIds" => "pedigree_ids",
        _ => return None,
    })
}

fn attr<'a>(at: &'a [(String, String)], key: &str) -> Option<&'a str> {
    at.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn attrs(e: &BytesStart) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| invalid(format!("XML attribute: {err}")))?;
        out.push((
            String::from_utf8_lossy(a.key.as_ref()).into_owned(),
            unescape(&a.value),
        ));
    }
    Ok(out)
}

/// The five predefined entities and numeric references.
fn unescape(v: &[u8]) -> String {
    let s = String::from_utf8_lossy(v);
    if !s.contains('&') {
        return s.into_owned();
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = &*s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let end = rest.find(';').filter(|&e| e <= 12);
        let decoded = end.and_then(|e| {
            let ent = &rest[1..e];
            let ch = match ent {
                "amp" => '&',
                "lt" => '<',
                "gt" => '>',
                "quot" => '"',
                "apos" => '\'',
                _ => {
                    let n = ent.strip_prefix("#x").map(|h| u32::from_str_radix(h, 16));
                    let n = n.unwrap_or_else(|| ent.strip_prefix('#').unwrap_or("x").parse());
                    char::from_u32(n.ok()?)?
                }
            };
            Some((ch, e))
        });
        match decoded {
            Some((ch, e)) => {
                out.push(ch);
                rest = &rest[e + 1..];
            }
            None => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

fn ints6(v: &str) -> Result<[i64; 6]> {
    let parts: Vec<i64> = v
        .split_ascii_whitespace()
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| invalid(format!("extent \"{v}\"")))?;
    parts
        .try_into()
        .map_err(|_| invalid(format!("extent \"{v}\" needs 6 integers")))
}

fn floats<const N: usize>(v: &str, what: &str) -> Result<[f64; N]> {
    let toks: Vec<&[u8]> = v.split_ascii_whitespace().map(str::as_bytes).collect();
    finite_floats(&toks, what)
}

fn assoc_word(a: Association) -> &'static str {
    match a {
        Association::Point => "point",
        Association::Cell => "cell",
    }
}
