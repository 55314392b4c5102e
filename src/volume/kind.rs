//! What kind of data a volume holds, from what its file says: an
//! angiogram, a CT in Hounsfield units, or neither. The viewer's defaults
//! (render mode, transfer function) follow from it.

use super::Volume;

/// Words that name an angiogram in a modality, a series description or a
/// file name: CT and MR angiography, time-of-flight MRA, and arteriovenous
/// malformation studies (read as angiograms).
const ANGIO_WORDS: [&str; 5] = ["cta", "mra", "tof", "avm", "angiogram"];

fn says_angio(text: &str) -> bool {
    let t = text.to_ascii_lowercase();
    t.contains("angio")
        || t.split(|c: char| !c.is_ascii_alphanumeric())
            .any(|w| ANGIO_WORDS.contains(&w))
}

/// True when the metadata (modality, series, description) or the file name
/// says the volume is an angiogram.
pub fn is_angiogram(v: &Volume, file_name: Option<&str>) -> bool {
    let meta = v.metadata.iter().any(|(k, val)| {
        matches!(
            k.as_str(),
            "modality" | "series" | "description" | "content"
        ) && says_angio(val)
    });
    meta || file_name.is_some_and(says_angio)
}

/// True when the values are CT numbers in Hounsfield units: the file says
/// CT or HU.
pub fn is_ct_hu(v: &Volume) -> bool {
    v.metadata.iter().any(|(k, val)| {
        (k == "modality" && val.eq_ignore_ascii_case("CT")) || (k == "units" && val == "HU")
    })
}

/// True when the file says the volume is a level set (a signed distance,
/// zero on the surface): a VDB or NanoVDB grid of class "level set".
pub fn is_level_set(v: &Volume) -> bool {
    v.metadata
        .iter()
        .any(|(k, val)| k == "class" && val == "level set")
}

/// True when the channels are colours to be seen as stored: RGB(A) colour
/// with opacity, or a file that declares sRGB.
pub fn is_colour(v: &Volume) -> bool {
    v.srgb || (v.channels >= 3 && v.semantics == super::ChannelSemantics::ColourOpacity)
}

/// True when the file says the volume is a fog volume (a density, zero
/// outside): a VDB or NanoVDB grid of class "fog volume".
pub fn is_fog(v: &Volume) -> bool {
    v.metadata
        .iter()
        .any(|(k, val)| k == "class" && val == "fog volume")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    fn vol(meta: &[(&str, &str)]) -> Volume {
        let mut v = Volume::new(Dims::new(2, 2, 2), 1, Samples::U8(vec![0; 8].into())).unwrap();
        v.metadata = meta
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        v
    }

    #[test]
    fn angiograms_are_recognised_by_words_not_substrings() {
        assert!(is_angiogram(&vol(&[("series", "CTA Head")]), None));
        assert!(is_angiogram(&vol(&[]), Some("CT_AVM.nii.gz")));
        assert!(is_angiogram(&vol(&[]), Some("mr_angio_tof.nrrd")));
        // "mra" inside another word, or nothing at all, is not one.
        assert!(!is_angiogram(
            &vol(&[("series", "T1 MPRAGE")]),
            Some("head.nrrd")
        ));
        assert!(!is_angiogram(&vol(&[]), None));
    }

    #[test]
    fn ct_is_recognised_from_modality_or_units() {
        assert!(is_ct_hu(&vol(&[("modality", "CT")])));
        assert!(is_ct_hu(&vol(&[("units", "HU")])));
        assert!(!is_ct_hu(&vol(&[("modality", "MR")])));
    }
}
