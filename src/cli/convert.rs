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
    /// Output: written exactly (a PNG/EXR is one slice atlas unless
    /// --stack), or a folder for `.ome.zarr` stores.
    output: PathBuf,
    /// Writer: raw, nrrd, mha, dds, ktx2, png, exr, atlas-png, atlas-exr, ome-zarr (default: by extension; `.zarr` is ome-zarr).
    #[arg(long)]
    format: Option<String>,
    /// Compress where the format can: NRRD gzip, KTX2 zstd, MetaImage zlib.
    #[arg(long)]
    compress: bool,
    /// DDS: block-compress with bc1, bc2, bc3, bc4 or bc5.
    #[arg(long)]
    bc: Option<String>,
    /// PNG/EXR: write numbered slices (`OUT_0000.png`, …) instead of one
    /// atlas image at OUT. A `%04d` in OUT does the same.
    #[arg(long)]
    stack: bool,
    /// Write OUT as asked even where its name says another layout (a raw
    /// name with another size or type).
    #[arg(long)]
    force: bool,
    /// Atlas output: ROWSxCOLS (default: near-square).
    #[arg(long = "out-atlas")]
    out_atlas: Option<String>,
    /// OME-Zarr: chunk edge in voxels.
    #[arg(long, default_value_t = 64)]
    chunk: u32,
    /// OME-Zarr: pyramid levels (default: until the coarsest fits one chunk).
    #[arg(long)]
    levels: Option<u32>,
    /// OME-Zarr: shard edge in chunks (default: no sharding).
    #[arg(long)]
    shard: Option<u32>,
    /// OME-Zarr: zstd, blosc or gzip.
    #[arg(long, default_value = "zstd")]
    codec: String,
}

/// Whether the output is an OME-Zarr store.
fn is_zarr(a: &ConvertArgs) -> bool {
    a.format
        .as_deref()
        .is_some_and(|f| f.eq_ignore_ascii_case("ome-zarr"))
        || a.output.to_str().is_some_and(|s| {
            s.trim_end_matches('/')
                .to_ascii_lowercase()
                .ends_with(".zarr")
        })
}

/// `convert IN OUT.ome.zarr`: refused before the load when OUT is
/// something other than a store it may replace.
fn run_zarr(a: ConvertArgs) -> Result<()> {
    use crate::formats::zarr::write;
    let codec = write::Codec::parse(&a.codec)
        .ok_or_else(|| anyhow!("--codec {}: expected zstd, blosc or gzip", a.codec))?;
    if a.chunk == 0 || a.shard == Some(0) || a.levels == Some(0) {
        return Err(anyhow!("--chunk, --shard and --levels must be at least 1"));
    }
    let out = &a.output;
    if out.exists() && crate::formats::zarr::store_dir_of(out).is_none() {
        return Err(anyhow!(
            "{} exists and is not a Zarr store: refusing to replace it",
            out.display()
        ));
    }
    let v = a.input.load()?;
    let o = write::WriteOptions {
        chunk: a.chunk,
        levels: a.levels,
        shard: a.shard,
        codec,
    };
    let warnings = write::write(&v, out, &o).map_err(|e| anyhow!("{}: {e}", out.display()))?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "wrote {} ({} {} {}ch, OME-NGFF 0.5)",
        out.display(),
        v.dims(),
        v.sample_type(),
        v.channels
    );
    match written_error(&v, &super::output::Planned::exactly(out)) {
        Ok(line) => println!("{line}"),
        Err(e) => eprintln!("note: {} was not read back: {e:#}", out.display()),
    }
    Ok(())
}

/// Run `convert`.
pub fn run(a: ConvertArgs) -> Result<()> {
    if is_zarr(&a) {
        return run_zarr(a);
    }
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
        stack: a.stack,
    };
    let d = v.dims();
    let planned = super::output::plan(&a.output, &o, (d, v.sample_type(), v.channels), a.force)?;
    for w in formats::save_with_warnings(&v, &a.output, &o)? {
        eprintln!("warning: {w}");
    }
    println!(
        "wrote {} ({} {} {}ch)",
        planned.describe(),
        v.dims(),
        v.sample_type(),
        v.channels
    );
    if let Some(note) = super::output::raw_note(&planned) {
        eprintln!("{note}");
    }
    match written_error(&v, &planned) {
        Ok(line) => println!("{line}"),
        Err(e) => eprintln!(
            "note: {} was not read back to measure its error: {e:#}",
            planned.describe()
        ),
    }
    Ok(())
}

/// The written file read back and compared with the source, as a shader
/// reads both: the max and RMS error per channel, so that a bake to a
/// texture format (8-bit, block-compressed, clamped to [0, 1]) says what it
/// cost.
fn written_error(v: &Volume, planned: &super::output::Planned) -> Result<String> {
    let mut back = formats::load(planned.readable(), &planned.load_options())?;
    if back.format == "ome-zarr" {
        // A store holds values, not a texture's normalization: read them
        // back the way the source reads them.
        back.normalized = v.normalized;
    }
    let d = crate::analysis::diff(v, &back)?;
    let names = ["R", "G", "B", "A"];
    let per: Vec<String> = d
        .channels
        .iter()
        .enumerate()
        .map(|(c, ch)| format!("{} max {:.4e} rms {:.4e}", names[c], ch.max, ch.rms))
        .collect();
    let (lo, hi) = v
        .stats()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.min), hi.max(s.max))
        });
    use crate::volume::SampleType as T;
    let signed = matches!(back.sample_type(), T::I8 | T::I16);
    let clipped = !back.sample_type().is_float()
        && back.normalized
        && (hi > 1.0 || lo < if signed { -1.0 } else { 0.0 });
    Ok(format!(
        "error against the source: {}{}",
        per.join(", "),
        if clipped {
            format!(" (the source spans [{lo:.6}, {hi:.6}]; the written texture holds [0, 1] or [-1, 1], so values outside are clamped)")
        } else {
            String::new()
        }
    ))
}
