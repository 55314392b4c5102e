//! PNG screenshots of the whole window as it is on screen (the export
//! dialog's offscreen images are `export.rs`), written atomically: encoded into a
//! temporary file beside the target and renamed over it, so a crash or a
//! full disk never leaves a half-written PNG under the final name.

use anyhow::{Context as _, Result};
use egui::ColorImage;
use std::path::{Path, PathBuf};

/// Write `img` as a PNG at `path`, atomically.
pub fn save_png_atomic(img: &ColorImage, path: &Path) -> Result<()> {
    let [w, h] = img.size;
    let mut bytes = Vec::with_capacity(w * h * 4);
    for p in &img.pixels {
        bytes.extend_from_slice(&p.to_srgba_unmultiplied());
    }
    let rgba = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .context("screenshot size does not match its pixels")?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new()
        .prefix(".volscope-shot-")
        .suffix(".png")
        .tempfile_in(dir)
        .with_context(|| format!("cannot write in {}", dir.display()))?;
    rgba.write_to(
        &mut std::io::BufWriter::new(tmp.as_file_mut()),
        image::ImageFormat::Png,
    )
    .context("encoding the PNG failed")?;
    tmp.as_file().sync_all().ok();
    tmp.persist(path)
        .with_context(|| format!("cannot rename the screenshot to {}", path.display()))?;
    Ok(())
}

/// A free file name in `dir` for a screenshot of `name`:
/// `volscope-<stem>-<n>.png` with the first unused n.
pub fn next_name(dir: &Path, name: &str) -> PathBuf {
    next_name_ext(dir, name, "png")
}

/// [`next_name`] with another extension.
pub fn next_name_ext(dir: &Path, name: &str, ext: &str) -> PathBuf {
    let stem: String = Path::new(name)
        .file_stem()
        .map_or("volume".into(), |s| s.to_string_lossy().into_owned())
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    (1..10_000)
        .map(|n| dir.join(format!("volscope-{stem}-{n:03}.{ext}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(format!("volscope-{stem}.{ext}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::Color32;

    #[test]
    fn writes_a_readable_png_and_leaves_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let mut img = ColorImage::new([3, 2], vec![Color32::RED; 6]);
        img.pixels[5] = Color32::from_rgb(1, 2, 3);
        let p = next_name(dir.path(), "my vol.nrrd");
        assert!(p.ends_with("volscope-my_vol-001.png"), "{}", p.display());
        save_png_atomic(&img, &p).unwrap();
        let back = image::open(&p).unwrap().to_rgba8();
        assert_eq!(back.dimensions(), (3, 2));
        assert_eq!(back.get_pixel(2, 1).0, [1, 2, 3, 255]);
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
        assert!(next_name(dir.path(), "my vol.nrrd").ends_with("volscope-my_vol-002.png"));
        assert!(save_png_atomic(&img, Path::new("/nonexistent-dir/x.png")).is_err());
    }
}
