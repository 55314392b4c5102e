//! `volscope diff A B`: per-channel max, RMS and PSNR, a histogram of the
//! differences, and heat-map PNGs of the slices with the largest error.

use super::InputArgs;
use crate::analysis;
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `volscope diff`.
#[derive(Args, Debug)]
pub struct DiffArgs {
    /// The first volume (A); the raw flags apply to both.
    #[command(flatten)]
    a: InputArgs,
    /// The second volume (B).
    b: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write heat maps of the worst slices (diff_z0012.png ...) here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Run `diff`.
pub fn run(args: DiffArgs) -> Result<()> {
    let a = args.a.load()?;
    let mut bi = args.a.clone();
    bi.file = args.b.clone();
    let b = bi.load()?;
    let r = analysis::diff(&a, &b)
        .with_context(|| format!("{} vs {}", args.a.file.display(), args.b.display()))?;
    let mut written = Vec::new();
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let d = a.dims();
        let per = (d.w * d.h) as usize;
        let peak = r.magnitude.iter().cloned().fold(0.0, f64::max).max(1e-300);
        for &k in r.worst_slices.iter().take(4) {
            let slice = &r.magnitude[k as usize * per..(k as usize + 1) * per];
            let rgb: Vec<u8> = slice.iter().flat_map(|&m| heat(m / peak)).collect();
            let p = dir.join(format!("diff_z{k:04}.png"));
            let mut png = Vec::new();
            use image::ImageEncoder;
            image::codecs::png::PngEncoder::new(&mut png)
                .write_image(&rgb, d.w, d.h, image::ExtendedColorType::Rgb8)
                .context("encoding heat map")?;
            crate::formats::writers::write_atomic(&p, &png)?;
            written.push(p);
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "channels": r.channels.iter().map(|c| serde_json::json!({
                    "max": c.max, "rms": c.rms,
                    "psnr": if c.psnr.is_finite() { serde_json::json!(c.psnr) } else { serde_json::Value::Null },
                    "worst_voxel": c.worst_voxel, "histogram": c.histogram,
                    "nonfinite_mismatch": c.nonfinite_mismatch,
                })).collect::<Vec<_>>(),
                "worst_slices": r.worst_slices,
                "heatmaps": written,
            }))?
        );
    } else {
        const N: [&str; 4] = ["R", "G", "B", "A"];
        for (i, c) in r.channels.iter().enumerate() {
            println!(
                "channel {}: max {:.4e} at ({},{},{}), RMS {:.4e}, PSNR {:.1} dB{}",
                N[i],
                c.max,
                c.worst_voxel[0],
                c.worst_voxel[1],
                c.worst_voxel[2],
                c.rms,
                c.psnr,
                if c.nonfinite_mismatch > 0 {
                    format!(", {} NaN/Inf mismatches", c.nonfinite_mismatch)
                } else {
                    String::new()
                }
            );
            println!(
                "  |a−b|: =0 {}, ≤1e-6 {}, ≤1e-5 {}, ≤1e-4 {}, ≤1e-3 {}, ≤1e-2 {}, >1e-2 {}",
                c.histogram[0],
                c.histogram[1],
                c.histogram[2],
                c.histogram[3],
                c.histogram[4],
                c.histogram[5],
                c.histogram[6]
            );
        }
        if !r.worst_slices.is_empty() {
            println!("worst slices (z): {:?}", r.worst_slices);
        }
        for p in &written {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// Black → red → yellow → white.
fn heat(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0) * 3.0;
    let c = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    [c(t), c(t - 1.0), c(t - 2.0)]
}
