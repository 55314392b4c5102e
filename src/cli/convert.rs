//! `volscope convert IN OUT`: read any format, write any writer's format.

use super::InputArgs;
use crate::formats::{self, SaveOptions};
use crate::volume::BcFormat;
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
    formats::save(&v, &a.output, &o)?;
    println!(
        "wrote {} ({} {} {}ch)",
        a.output.display(),
        v.dims(),
        v.sample_type(),
        v.channels
    );
    Ok(())
}
