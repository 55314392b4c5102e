//! What a volume write's `-o PATH` puts on disk, decided before any work:
//! exactly PATH (one file or store), or numbered slices when they were
//! asked for (`--stack`, or a `%04d` in PATH), or a refusal that names the
//! path that would work. A script reads the path it asked for, and stdout
//! names exactly what was written.

use crate::formats::{self, raw, stack, LoadOptions, RawLayout, SaveOptions};
use crate::volume::{Dims, SampleType};
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};

/// The layout a volume write will have: dims, sample type, channels.
pub type Layout = (Dims, SampleType, u8);

/// What a write will put on disk.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// The path asked for.
    pub path: PathBuf,
    /// Numbered slices: the first and the last file, and how many.
    pub slices: Option<(PathBuf, PathBuf, u32)>,
    /// A raw file whose name says no layout: the layout to reopen it with.
    pub raw_layout: Option<Layout>,
}

impl Planned {
    /// A write of exactly `path` (a store, a single-file format).
    pub fn exactly(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            slices: None,
            raw_layout: None,
        }
    }

    /// What was written, as stdout says it: `m.png`, or
    /// `m_0000.png … m_0015.png (16 slices)`.
    pub fn describe(&self) -> String {
        match &self.slices {
            None => self.path.display().to_string(),
            Some((first, last, n)) => {
                format!("{} … {} ({n} slices)", first.display(), last.display())
            }
        }
    }

    /// A file the write can be read back from (one slice loads its stack).
    pub fn readable(&self) -> &Path {
        self.slices.as_ref().map_or(&self.path, |s| &s.0)
    }

    /// Options that read the written volume back (a raw file's layout).
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            raw: self
                .raw_layout
                .map(|(dims, sample_type, channels)| RawLayout {
                    dims,
                    sample_type,
                    channels,
                    big_endian: false,
                }),
            ..LoadOptions::default()
        }
    }
}

/// Decide what writing a volume of `layout` at `path` will put on disk, or
/// refuse: a raw name that says another size or type would reopen as
/// another volume, so it is refused with the name that says this one,
/// unless `force` writes `path` as asked.
pub fn plan(path: &Path, o: &SaveOptions, layout: Layout, force: bool) -> Result<Planned> {
    // A path no writer takes is refused by the write itself, with its words.
    let w = formats::writer_for(path, o).unwrap_or_default();
    let mut planned = Planned::exactly(path);
    if w == "raw" {
        match raw::name_disagrees(path, layout) {
            Some((said, better)) if !force => bail!(
                "-o {}: the name says {} {}, but the volume is {}; name it {} (or pass --force to write {} as asked)",
                path.display(),
                said.dims,
                type_name(said.sample_type, said.channels),
                describe_layout(layout),
                better.display(),
                path.display()
            ),
            _ if raw::layout_from_name(path).is_none() => planned.raw_layout = Some(layout),
            _ => {}
        }
    }
    // The writer is `png`/`exr` (not `atlas-…`) only for numbered slices.
    if w == "png" || w == "exr" {
        let (d, exr) = (layout.0.d, w == "exr");
        let first = stack::slice_path(path, d, 0, exr)?;
        let last = stack::slice_path(path, d, d.saturating_sub(1), exr)?;
        planned.slices = Some((first, last, d));
    }
    Ok(planned)
}

/// A note for stderr when a raw file's name says no layout: how to open it.
pub fn raw_note(p: &Planned) -> Option<String> {
    let (dims, ty, c) = p.raw_layout?;
    Some(format!(
        "note: {} keeps no header: open it with --dims {dims} --type {} --channels {c}, or name it {} so the name says the layout",
        p.path.display(),
        ty.name(),
        p.path
            .with_file_name(raw::conventional_file_name(&p.path, (dims, ty, c)))
            .display()
    ))
}

fn type_name(ty: SampleType, channels: u8) -> String {
    if channels > 1 {
        format!("{}x{channels}", ty.name())
    } else {
        ty.name().to_string()
    }
}

fn describe_layout((dims, ty, c): Layout) -> String {
    format!("{dims} {}", type_name(ty, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    const RGBA8_64: Layout = (
        Dims {
            w: 64,
            h: 64,
            d: 64,
        },
        SampleType::U8,
        4,
    );

    #[test]
    fn a_raw_name_of_another_layout_is_refused_with_the_name_that_fits() {
        let e = plan(
            Path::new("out/tube_32x32x32_uint8.raw"),
            &SaveOptions::default(),
            RGBA8_64,
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("the name says 32x32x32 u8"), "{e}");
        assert!(e.contains("out/tube_64x64x64_uint8x4.raw"), "{e}");
        assert!(e.contains("--force"), "{e}");
        let forced = plan(
            Path::new("out/tube_32x32x32_uint8.raw"),
            &SaveOptions::default(),
            RGBA8_64,
            true,
        )
        .unwrap();
        assert_eq!(forced.describe(), "out/tube_32x32x32_uint8.raw");
    }

    #[test]
    fn a_raw_name_without_a_layout_is_written_as_asked_with_a_note() {
        let p = plan(Path::new("m.raw"), &SaveOptions::default(), RGBA8_64, false).unwrap();
        assert_eq!(p.path, Path::new("m.raw"));
        let note = raw_note(&p).unwrap();
        assert!(note.contains("--dims 64x64x64"), "{note}");
        assert!(note.contains("m_64x64x64_uint8x4.raw"), "{note}");
    }

    #[test]
    fn images_are_one_atlas_unless_slices_are_asked_for() {
        let one = plan(Path::new("m.png"), &SaveOptions::default(), RGBA8_64, false).unwrap();
        assert_eq!(one.describe(), "m.png");
        let stack = SaveOptions {
            stack: true,
            ..SaveOptions::default()
        };
        let many = plan(Path::new("d/m.exr"), &stack, RGBA8_64, false).unwrap();
        assert_eq!(many.describe(), "d/m_0000.exr … d/m_0063.exr (64 slices)");
        let pattern = plan(
            Path::new("s%05d.png"),
            &SaveOptions::default(),
            RGBA8_64,
            false,
        )
        .unwrap();
        assert_eq!(pattern.describe(), "s00000.png … s00063.png (64 slices)");
    }
}
