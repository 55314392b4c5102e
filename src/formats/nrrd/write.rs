//! The NRRD writer: one attached `.nrrd` per volume, raw or gzip.

use super::*;

/// Write `v` (level 0) as an attached-header NRRD, raw or gzip.
///
/// Channels become a first axis (`kinds: RGB-color` / `RGBA-color` for
/// normalized integer colour, `vector` otherwise); the affine's columns are
/// the `space directions`, its translation the `space origin`, in the
/// volume's frame (`space: left-posterior-superior`...), or in a plain 3D
/// space (`space dimension: 3`) for a volume with no frame. f16
/// samples are written as float, which holds them exactly; the data is
/// little-endian.
pub fn encode(v: &Volume, gzip: bool) -> Result<Vec<u8>> {
    let (ty, data): (&str, std::borrow::Cow<[u8]>) = match v.data() {
        Samples::U8(_) => ("uint8", v.data().as_bytes().into()),
        Samples::I8(_) => ("int8", v.data().as_bytes().into()),
        Samples::U16(_) => ("uint16", v.data().as_bytes().into()),
        Samples::I16(_) => ("int16", v.data().as_bytes().into()),
        Samples::F32(_) => ("float", v.data().as_bytes().into()),
        Samples::F16(_) => (
            "float",
            v.data()
                .convert(SampleType::F32, false)
                .as_bytes()
                .to_vec()
                .into(),
        ),
    };
    let g = &v.grid;
    let cols = [g.column(0), g.column(1), g.column(2)];
    if !cols
        .iter()
        .flatten()
        .chain(&g.origin)
        .all(|x| x.is_finite())
    {
        return Err(FormatError::invalid(
            "spacing, directions and origin must be finite to write NRRD",
        ));
    }
    let d = v.dims();
    let c = v.channels;
    let [ox, oy, oz] = g.origin;
    let vec3 = |c: [f64; 3]| format!("({},{},{})", c[0], c[1], c[2]);
    let mut h = String::from("NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n");
    h += &format!("type: {ty}\n");
    let (dim, sizes, dirs, kinds) = if c > 1 {
        let kind = match c {
            3 if v.normalized && !v.sample_type().is_float() => "RGB-color",
            4 if v.normalized && !v.sample_type().is_float() => "RGBA-color",
            _ => "vector",
        };
        (4, format!("{c} "), "none ", format!("{kind} "))
    } else {
        (3, String::new(), "", String::new())
    };
    h += &format!("dimension: {dim}\n");
    // The frame by its NRRD name, so that readers place the volume in it;
    // a volume with no frame says only that its space has three axes.
    h += &match nrrd_space(g.frame) {
        Some(s) => format!("space: {s}\n"),
        None => "space dimension: 3\n".into(),
    };
    h += &format!("sizes: {sizes}{} {} {}\n", d.w, d.h, d.d);
    h += &format!(
        "space directions: {dirs}{} {} {}\n",
        vec3(cols[0]),
        vec3(cols[1]),
        vec3(cols[2])
    );
    h += &format!("kinds: {kinds}domain domain domain\n");
    h += "endian: little\n";
    h += if gzip {
        "encoding: gzip\n"
    } else {
        "encoding: raw\n"
    };
    h += &format!("space origin: ({ox},{oy},{oz})\n");
    // NRRD has no notion of normalized integers or of bx2 vectors: keep
    // both as key/value pairs, which other readers ignore.
    if !v.sample_type().is_float() {
        h += &format!("{NORMALIZED_KEY}:={}\n", v.normalized);
    }
    if v.semantics != ChannelSemantics::default_for(c) {
        if let Ok(serde_json::Value::String(name)) = serde_json::to_value(v.semantics) {
            h += &format!("{SEMANTICS_KEY}:={name}\n");
        }
    }
    // What a bake recorded (kind and parameters), so the file says what it
    // is after a round trip.
    if let Some(r) = &v.recipe {
        h += &format!("{}:={}\n", recipe::KEY, r.to_json());
    }
    h += "\n";
    let mut out = h.into_bytes();
    if gzip {
        let mut e = flate2::write::GzEncoder::new(out, flate2::Compression::default());
        e.write_all(&data)?;
        out = e.finish()?;
    } else {
        out.extend_from_slice(&data);
    }
    Ok(out)
}
