//! Window/level presets for CT slice views, in Hounsfield units, as
//! radiology reads them (level / window): brain 40/80, subdural 75/215,
//! stroke 40/40, bone 600/2800, lung −600/1500, abdomen 40/400, liver
//! 60/160, mediastinum 50/350. Keys 1–8 over a slice view apply them.

use crate::session::state::Mapping;

/// One preset: its name, level and window (HU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// Name in the menu.
    pub name: &'static str,
    /// Centre of the grey ramp, HU.
    pub level: f32,
    /// Width of the grey ramp, HU.
    pub window: f32,
}

/// The presets in key order (1 to 8).
pub const PRESETS: [Preset; 8] = [
    Preset {
        name: "Brain",
        level: 40.0,
        window: 80.0,
    },
    Preset {
        name: "Subdural",
        level: 75.0,
        window: 215.0,
    },
    Preset {
        name: "Stroke",
        level: 40.0,
        window: 40.0,
    },
    Preset {
        name: "Bone",
        level: 600.0,
        window: 2800.0,
    },
    Preset {
        name: "Lung",
        level: -600.0,
        window: 1500.0,
    },
    Preset {
        name: "Abdomen",
        level: 40.0,
        window: 400.0,
    },
    Preset {
        name: "Liver",
        level: 60.0,
        window: 160.0,
    },
    Preset {
        name: "Mediastinum",
        level: 50.0,
        window: 350.0,
    },
];

impl Preset {
    /// The slice mapping this preset sets.
    pub fn mapping(&self) -> Mapping {
        Mapping::WindowLevel {
            window: self.window,
            level: self.level,
        }
    }

    /// The preset whose window and level these are, if any.
    pub fn matching(m: &Mapping) -> Option<&'static Preset> {
        match *m {
            Mapping::WindowLevel { window, level } => PRESETS
                .iter()
                .find(|p| (p.window - window).abs() < 1e-3 && (p.level - level).abs() < 1e-3),
            Mapping::Tf | Mapping::Stored => None,
        }
    }
}

/// "W 80 L 40" for a window/level mapping, as slice views print it.
pub fn label(m: &Mapping) -> Option<String> {
    let Mapping::WindowLevel { window, level } = *m else {
        return None;
    };
    let num = |x: f32| {
        if x.abs() >= 10.0 || x == x.round() {
            format!("{x:.0}")
        } else {
            format!("{x:.3}")
        }
    };
    let name = Preset::matching(m).map_or(String::new(), |p| format!("  ({})", p.name));
    Some(format!("W {}  L {}{name}", num(window), num(level)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_the_radiology_windows_and_are_recognised() {
        let lung = PRESETS[4];
        assert_eq!((lung.level, lung.window), (-600.0, 1500.0));
        // Lung shows −1350 … +150 HU: air grey, bone white.
        assert_eq!(lung.level - lung.window / 2.0, -1350.0);
        assert_eq!(
            Preset::matching(&PRESETS[3].mapping()).map(|p| p.name),
            Some("Bone")
        );
        assert_eq!(label(&PRESETS[0].mapping()).unwrap(), "W 80  L 40  (Brain)");
        assert_eq!(
            label(&Mapping::WindowLevel {
                window: 0.5,
                level: 0.25
            })
            .unwrap(),
            "W 0.500  L 0.250"
        );
        assert_eq!(label(&Mapping::Tf), None);
    }
}
