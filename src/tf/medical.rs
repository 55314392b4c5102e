//! Transfer functions for CT and MR, as users of medical viewers know them.
//!
//! CT tables are written in Hounsfield units, so they work on any CT whose
//! values are HU, whatever its range. The HU bands are the textbook ones:
//! air −1000, lung parenchyma −900 to −500, fat −120 to −60, water 0, soft
//! tissue and muscle 20 to 80, contrast-filled vessels in a CT angiogram
//! about 150 to 500, cancellous bone 300 to 400, cortical bone 500 to 1900
//! and beyond. MR has no absolute scale, so its tables are over the data
//! range (0 the minimum, 1 the maximum).
//!
//! Opacity is given per voxel of path length (what a user reads off a
//! slab), converted to extinction where a table needs it.

/// Where a medical table's positions live.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Hounsfield units over [`HU_DOMAIN`].
    Hounsfield,
    /// Fractions of the data range.
    Relative,
}

/// The HU domain the CT tables span (a 12-bit CT's range).
pub const HU_DOMAIN: [f32; 2] = [-1024.0, 3071.0];

/// One medical preset: colour and opacity-per-voxel points at positions on
/// its scale.
#[derive(Debug, Clone, Copy)]
pub struct MedicalPreset {
    /// Name in menus and on the command line.
    pub name: &'static str,
    /// What the positions are.
    pub scale: Scale,
    /// (position, linear RGB).
    pub colour: &'static [(f32, [f32; 3])],
    /// (position, opacity per voxel).
    pub opacity: &'static [(f32, f32)],
    /// One line on what it shows.
    pub about: &'static str,
}

impl MedicalPreset {
    /// Positions on the normalized axis of `domain` ([0, 1] for relative
    /// tables), clamped into it.
    pub fn normalized(&self, x: f32) -> f32 {
        match self.scale {
            Scale::Hounsfield => {
                ((x - HU_DOMAIN[0]) / (HU_DOMAIN[1] - HU_DOMAIN[0])).clamp(0.0, 1.0)
            }
            Scale::Relative => x.clamp(0.0, 1.0),
        }
    }
}

/// Every medical preset.
pub const MEDICAL: [MedicalPreset; 8] = [
    MedicalPreset {
        name: "ct-bone",
        scale: Scale::Hounsfield,
        colour: &[
            (-1024.0, [0.0, 0.0, 0.0]),
            (150.0, [0.55, 0.25, 0.15]),
            (300.0, [0.9, 0.82, 0.6]),
            (1000.0, [1.0, 0.97, 0.9]),
            (3071.0, [1.0, 1.0, 1.0]),
        ],
        opacity: &[
            (-1024.0, 0.0),
            (150.0, 0.0),
            (300.0, 0.15),
            (700.0, 0.6),
            (3071.0, 0.8),
        ],
        about: "bone from 300 HU (cancellous) to cortical, soft tissue clear",
    },
    MedicalPreset {
        name: "ct-soft-tissue",
        scale: Scale::Hounsfield,
        colour: &[
            (-1024.0, [0.0, 0.0, 0.0]),
            (-150.0, [0.85, 0.7, 0.45]),
            (20.0, [0.8, 0.35, 0.3]),
            (80.0, [0.9, 0.5, 0.45]),
            (300.0, [0.95, 0.9, 0.85]),
            (3071.0, [1.0, 1.0, 1.0]),
        ],
        opacity: &[
            (-1024.0, 0.0),
            (-200.0, 0.0),
            (-100.0, 0.01),
            (20.0, 0.04),
            (80.0, 0.06),
            (300.0, 0.1),
            (3071.0, 0.2),
        ],
        about: "fat (-120 to -60 HU) faint yellow, muscle and organs (20 to 80 HU) red, bone pale",
    },
    MedicalPreset {
        name: "ct-lung",
        scale: Scale::Hounsfield,
        colour: &[
            (-1024.0, [0.0, 0.0, 0.0]),
            (-950.0, [0.3, 0.45, 0.75]),
            (-700.0, [0.55, 0.7, 0.95]),
            (-400.0, [0.85, 0.85, 0.95]),
            (0.0, [0.85, 0.5, 0.45]),
            (3071.0, [1.0, 1.0, 1.0]),
        ],
        opacity: &[
            (-1024.0, 0.0),
            (-950.0, 0.0),
            (-850.0, 0.004),
            (-600.0, 0.015),
            (-400.0, 0.03),
            (-200.0, 0.0),
            (3071.0, 0.0),
        ],
        about: "lung parenchyma (-900 to -500 HU) and airway walls; the body and bone clear",
    },
    MedicalPreset {
        name: "ct-angio",
        scale: Scale::Hounsfield,
        colour: &[
            (-1024.0, [0.0, 0.0, 0.0]),
            (100.0, [0.5, 0.05, 0.05]),
            (200.0, [0.9, 0.2, 0.15]),
            (400.0, [1.0, 0.6, 0.45]),
            (700.0, [1.0, 0.95, 0.9]),
            (3071.0, [1.0, 1.0, 1.0]),
        ],
        opacity: &[
            (-1024.0, 0.0),
            (120.0, 0.0),
            (200.0, 0.3),
            (400.0, 0.5),
            (3071.0, 0.6),
        ],
        about: "contrast-filled vessels (150 to 500 HU) red, bone white",
    },
    MedicalPreset {
        name: "ct-skin",
        scale: Scale::Hounsfield,
        colour: &[
            (-1024.0, [0.0, 0.0, 0.0]),
            (-500.0, [0.9, 0.65, 0.5]),
            (0.0, [0.95, 0.75, 0.6]),
            (3071.0, [1.0, 1.0, 1.0]),
        ],
        opacity: &[(-1024.0, 0.0), (-450.0, 0.0), (-250.0, 0.9), (3071.0, 0.9)],
        about: "the skin surface: the air-to-tissue step around -300 HU made opaque",
    },
    MedicalPreset {
        name: "mr-default",
        scale: Scale::Relative,
        colour: &[
            (0.0, [0.0, 0.0, 0.0]),
            (0.3, [0.55, 0.45, 0.4]),
            (0.7, [0.9, 0.85, 0.8]),
            (1.0, [1.0, 1.0, 1.0]),
        ],
        opacity: &[(0.0, 0.0), (0.1, 0.0), (0.4, 0.02), (1.0, 0.1)],
        about: "MR over its own range: background clear, tissue by signal",
    },
    MedicalPreset {
        name: "mr-angio",
        scale: Scale::Relative,
        colour: &[
            (0.0, [0.0, 0.0, 0.0]),
            (0.3, [0.4, 0.05, 0.05]),
            (0.6, [0.95, 0.35, 0.2]),
            (1.0, [1.0, 0.95, 0.85]),
        ],
        opacity: &[(0.0, 0.0), (0.35, 0.0), (0.6, 0.3), (1.0, 0.7)],
        about: "bright inflow (TOF) and contrast MRA: only the brightest third, the vessels",
    },
    // Not medical, but the same kind of table: a fog volume's density (VDB
    // smoke, clouds) over its own range. Zero is empty space, so it stays
    // clear; thin wisps are faint grey and the core a dense warm white,
    // as smoke is shaded in a DCC's viewport.
    MedicalPreset {
        name: "density",
        scale: Scale::Relative,
        colour: &[
            (0.0, [0.35, 0.37, 0.4]),
            (0.3, [0.7, 0.7, 0.72]),
            (1.0, [1.0, 0.97, 0.92]),
        ],
        opacity: &[(0.0, 0.0), (0.02, 0.0), (0.2, 0.04), (1.0, 0.3)],
        about: "a fog volume's density (smoke, clouds): empty space clear, the core dense",
    },
];

/// A medical preset by name.
pub fn medical(name: &str) -> Option<&'static MedicalPreset> {
    MEDICAL.iter().find(|p| p.name.eq_ignore_ascii_case(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_sorted_inside_their_scale_and_valid() {
        for p in &MEDICAL {
            let (lo, hi) = match p.scale {
                Scale::Hounsfield => (HU_DOMAIN[0], HU_DOMAIN[1]),
                Scale::Relative => (0.0, 1.0),
            };
            for pts in [
                p.colour.iter().map(|c| c.0).collect::<Vec<_>>(),
                p.opacity.iter().map(|o| o.0).collect(),
            ] {
                assert!(pts.windows(2).all(|w| w[0] < w[1]), "{}: unsorted", p.name);
                assert!(pts.iter().all(|x| (lo..=hi).contains(x)), "{}", p.name);
            }
            assert!(p.opacity.iter().all(|o| (0.0..1.0).contains(&o.1)));
        }
    }

    #[test]
    fn bone_is_opaque_where_bone_is_and_clear_in_soft_tissue() {
        let p = medical("ct-bone").unwrap();
        let a = |hu: f32| {
            let o = p.opacity;
            let i = o.iter().rposition(|q| q.0 <= hu).unwrap();
            let (x0, a0) = o[i];
            let (x1, a1) = o[(i + 1).min(o.len() - 1)];
            if x1 == x0 {
                a0
            } else {
                a0 + (a1 - a0) * (hu - x0) / (x1 - x0)
            }
        };
        assert_eq!(a(40.0), 0.0, "soft tissue");
        assert!(a(1000.0) > 0.5, "cortical bone");
        assert!(p.normalized(-1024.0) == 0.0 && p.normalized(3071.0) == 1.0);
    }
}
