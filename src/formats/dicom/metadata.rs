//! What `volscope info` shows of a DICOM volume: modality, series,
//! orientation, units, window. Patient-identifying fields are left out
//! unless the user asked for them (`--show-phi`); a note says they exist.

use super::header::Header;
use dicom_encoding::transfer_syntax::TransferSyntaxIndex;
use dicom_transfer_syntax_registry::TransferSyntaxRegistry;

/// The physical unit of the rescaled values, where the file says one.
pub fn units(h: &Header) -> Option<String> {
    let modality = h.modality.as_deref().unwrap_or("");
    if modality == "RTDOSE" || h.dose_scaling.is_some() {
        return h.dose_units.as_deref().map(|u| match u {
            "GY" => "Gy".to_string(),
            "RELATIVE" => "relative dose".to_string(),
            other => other.to_string(),
        });
    }
    if modality == "CT" || h.rescale_type.as_deref() == Some("HU") {
        return Some("HU".into());
    }
    if let Some(u) = &h.units {
        return Some(match u.as_str() {
            "BQML" => "Bq/mL".to_string(),
            "CNTS" => "counts".to_string(),
            other => other.to_string(),
        });
    }
    h.rescale_type.clone().filter(|t| t != "US")
}

/// Metadata pairs for a volume whose first slice has header `h`, with
/// the orientation and window actually used (enhanced files keep them in
/// functional groups), as described by [`super::geometry::describe`] and
/// [`super::window_text`].
pub fn build(
    h: &Header,
    orientation: Option<String>,
    window: Option<String>,
    show_phi: bool,
) -> Vec<(String, String)> {
    let mut m: Vec<(String, String)> = Vec::new();
    let mut put = |k: &str, v: String| m.push((k.to_string(), v));
    if let Some(v) = &h.modality {
        put("modality", v.clone());
    }
    if let Some(v) = &h.series_description {
        put("series", v.clone());
    }
    if let Some(v) = &h.series_uid {
        put("series uid", v.clone());
    }
    if let Some(o) = orientation {
        put("orientation", o);
    }
    if let Some(u) = units(h) {
        put("units", u);
    }
    if let Some(w) = window {
        put("window", w);
    }
    if h.photometric != "MONOCHROME2" {
        let note = match h.photometric.as_str() {
            "MONOCHROME1" => "MONOCHROME1 (low values display white)".to_string(),
            p => p.to_string(),
        };
        put("photometric", note);
    }
    let ts = TransferSyntaxRegistry
        .get(&h.ts_uid)
        .map_or_else(|| h.ts_uid.clone(), |t| t.name().to_string());
    put("transfer", ts);
    if show_phi {
        for (k, v) in &h.phi {
            put(k, v.clone());
        }
    } else if !h.phi.is_empty() {
        put("patient", "fields hidden (--show-phi shows them)".into());
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            modality: Some("CT".into()),
            series_description: Some("chest".into()),
            photometric: "MONOCHROME2".into(),
            ts_uid: "1.2.840.10008.1.2.1".into(),
            window: Some((40.0, 400.0)),
            phi: vec![("patient name".into(), "Doe^Jane".into())],
            ..Default::default()
        }
    }

    #[test]
    fn phi_only_when_asked() {
        let h = header();
        let m = build(&h, None, h.window.map(super::super::window_text), false);
        assert!(m.iter().all(|(_, v)| !v.contains("Doe")), "{m:?}");
        assert!(m.iter().any(|(k, _)| k == "patient"));
        let m = build(&h, None, h.window.map(super::super::window_text), true);
        assert!(m.contains(&("patient name".into(), "Doe^Jane".into())));
    }

    #[test]
    fn units_and_window() {
        let h = header();
        let m = build(&h, None, h.window.map(super::super::window_text), false);
        assert!(m.contains(&("units".into(), "HU".into())));
        assert!(m.contains(&("window".into(), "center 40 width 400".into())));
        assert!(m.contains(&("transfer".into(), "Explicit VR Little Endian".into())));
        let d = Header {
            modality: Some("RTDOSE".into()),
            dose_units: Some("GY".into()),
            ..Default::default()
        };
        assert_eq!(units(&d).as_deref(), Some("Gy"));
        let mr = Header {
            modality: Some("MR".into()),
            ..Default::default()
        };
        assert_eq!(units(&mr), None);
    }
}
