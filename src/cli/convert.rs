//! `volscope convert IN OUT`: read any format, write any writer's format.

use super::InputArgs;
use crate::formats::{self, SaveOptions};
use crate::volume::{BcFormat, Volume};
use anyhow::{anyhow, Result};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `volscope convert`.
#[derive(Args, Debug)]
pub struct ConvertArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Output file (or folder, for PNG/EXR stacks).
    output: PathBuf,
    /// Writer: raw, nrrd, mha, dds, ktx2, png, exr, atlas-png, atlas-exr (default: by extension).
    #[arg(long)]
    format: Option<String>,
    /// Compress where the format can: NRRD gzip, KTX2 zstd, MetaImage zlib.
    #[arg(long)]
    compress: bool,
    /// DDS: block-compress with bc1, bc2, bc3, bc4 or bc5.
    #[arg(long)]
    bc: Option<String>,
    /// Atlas output: ROWSxCOLS (default: near-square).
    #[arg(long = "out-atlas")]
    out_atlas: Option<String>,
}

/// Run `convert`.
pub fn run(a: ConvertArgs) -> Result<()> {
    let v = a.input.load()?;
    let bc = match a.bc.as_deref().map(str::to_ascii_lowercase).as_deref() {
        None => None,
        Some("bc1") => Some(BcFormat::Bc1 { srgb: v.srgb }),
        Some("bc2") => Some(BcFormat::Bc2 { srgb: v.srgb }),
        Some("bc3") => Some(BcFormat::Bc3 { srgb: v.srgb }),
        Some("bc4") => Some(BcFormat::Bc4 { signed: false }),
        Some("bc5") => Some(BcFormat::Bc5 { signed: false }),
        Some(o) => return Err(anyhow!("--bc {o}: expected bc1, bc2, bc3, bc4 or bc5")),
    };
    let atlas = match &a.out_atlas {
        None => None,
        Some(s) => {
            let d = formats::options::parse_dims(s)
                .ok_or_else(|| anyhow!("--out-atlas {s}: expected ROWSxCOLS"))?;
            Some(formats::AtlasLayout {
                rows: d.w,
                cols: d.h,
                slices: Some(v.dims().d),
                column_major: false,
            })
        }
    };
    let o = SaveOptions {
        format: a.format,
        compress: a.compress,
        bc,
        atlas,
    };
    let output = reopenable(&a.output, o.format.as_deref(), &v);
    for w in formats::save_with_warnings(&v, &output, &o)? {
        eprintln!("warning: {w}");
    }
    println!(
        "wrote {} ({} {} {}ch)",
        output.display(),
        v.dims(),
        v.sample_type(),
        v.channels
    );
    Ok(())
}

/// The path a write goes to: for raw output, a name that carries the layout
/// (see [`crate::formats::raw::reopenable_path`]); said when it differs.
pub fn reopenable(path: &std::path::Path, format: Option<&str>, v: &Volume) -> std::path::PathBuf {
    let is_raw = match format {
        Some(f) => f.eq_ignore_ascii_case("raw"),
        None => path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("raw")),
    };
    if !is_raw {
        return path.to_path_buf();
    }
    let p = crate::formats::raw::reopenable_path(path, v);
    if p != path {
        eprintln!(
            "note: raw files keep no header; writing {} so that the name says the layout",
            p.display()
        );
    }
    p
}
