//! Rendered images out: PNG (8-bit sRGB, RGB) and EXR (linear f32 RGBA),
//! each carrying a text of settings under one key, [`SETTINGS_KEY`] (a PNG
//! tEXt chunk, an EXR header attribute), so an image says how it was made.
//! `volscope render` and the viewer's export both write through here, and
//! always atomically.

use super::{write_atomic, FormatError, Result};
use std::path::Path;

/// The key of the settings text in both formats.
pub const SETTINGS_KEY: &str = "volscope-render";

pub use crate::volume::recipe::ascii;

fn encoding(what: &str, e: impl std::fmt::Display) -> FormatError {
    FormatError::Invalid(format!("encoding the {what}: {e}"))
}

/// Write 8-bit sRGB RGB pixels (`w`×`h`×3 bytes) as a PNG with `text`.
pub fn write_png(path: &Path, rgb: &[u8], w: u32, h: u32, text: &str) -> Result<()> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        enc.add_text_chunk(SETTINGS_KEY.into(), ascii(text))
            .map_err(|e| encoding("PNG", e))?;
        let mut wr = enc.write_header().map_err(|e| encoding("PNG", e))?;
        wr.write_image_data(rgb).map_err(|e| encoding("PNG", e))?;
        wr.finish().map_err(|e| encoding("PNG", e))?;
    }
    write_atomic(path, &bytes)
}

/// Write linear RGBA f32 pixels (rows top to bottom) as an EXR with `text`.
pub fn write_exr(path: &Path, px: &[[f32; 4]], w: u32, h: u32, text: &str) -> Result<()> {
    use exr::meta::attribute::{AttributeValue, Text};
    use exr::prelude::*;
    let (wu, hu) = (w as usize, h as usize);
    let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
        let v = px.get(p.y() * wu + p.x()).copied().unwrap_or([0.0; 4]);
        (v[0], v[1], v[2], v[3])
    });
    let mut image = Image::from_channels((wu, hu), channels);
    if let Some(t) = Text::new_or_none(ascii(text)) {
        image.attributes.other.insert(
            Text::new_or_none(SETTINGS_KEY).unwrap_or_default(),
            AttributeValue::Text(t),
        );
    }
    let mut buf = std::io::Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut buf)
        .map_err(|e| encoding("EXR", e))?;
    write_atomic(path, buf.get_ref())
}

/// The settings text of a PNG written by [`write_png`], if it has one.
pub fn read_png_settings(path: &Path) -> Option<String> {
    let f = std::fs::File::open(path).ok()?;
    let r = png::Decoder::new(std::io::BufReader::new(f))
        .read_info()
        .ok()?;
    let info = r.info();
    info.uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == SETTINGS_KEY)
        .map(|t| t.text.clone())
}

/// The settings text of an EXR written by [`write_exr`], if it has one.
pub fn read_exr_settings(path: &Path) -> Option<String> {
    use exr::meta::attribute::AttributeValue;
    let meta = exr::meta::MetaData::read_from_file(path, false).ok()?;
    meta.headers.iter().find_map(|h| {
        h.own_attributes
            .other
            .iter()
            .chain(h.shared_attributes.other.iter())
            .find(|(k, _)| *k == SETTINGS_KEY)
            .and_then(|(_, v)| match v {
                AttributeValue::Text(t) => Some(t.to_string()),
                _ => None,
            })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_survive_both_formats() {
        let dir = tempfile::tempdir().unwrap();
        let text = r#"{"a":"é","n":1}"#;
        let png = dir.path().join("a.png");
        write_png(&png, &[10, 20, 30, 40, 50, 60], 2, 1, text).unwrap();
        let back = read_png_settings(&png).unwrap();
        let j: serde_json::Value = serde_json::from_str(&back).unwrap();
        assert_eq!(j["a"], "é");
        let exr = dir.path().join("a.exr");
        write_exr(&exr, &[[2.5, 0.0, 0.0, 1.0], [0.0; 4]], 2, 1, text).unwrap();
        let back = read_exr_settings(&exr).unwrap();
        let j: serde_json::Value = serde_json::from_str(&back).unwrap();
        assert_eq!(j["n"], 1);
        // Only the two images: no temporary file is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
