//! `volscope bake KIND -o FILE`: make one of the chapter's procedural
//! volumes and write it with any writer (`.raw` writes the bare voxels, x
//! fastest, under exactly the given name).

use crate::bake::{self, BakeOptions, Curve, Kind, TexelFormat};
use crate::formats::{self, SaveOptions};
use crate::volume::Dims;
use anyhow::{anyhow, Result};
use clap::Args;
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `volscope bake`.
#[derive(Args, Debug)]
pub struct BakeArgs {
    /// What to bake: sphere, sphere-octant, noise, turbulence, marble,
    /// specular-lut, tube-light, point-light, marschner-lobb.
    #[arg(value_parser = parse_kind)]
    kind: Kind,
    /// Output file; the writer is picked by extension (.raw, .nrrd, .dds, .ktx2...).
    #[arg(short, long)]
    output: PathBuf,
    /// Edge length in voxels (default: 32 sphere, 16 octant, 32 specular-lut,
    /// 41 marschner-lobb, 64 otherwise).
    #[arg(long)]
    size: Option<u32>,
    /// Texel format: r8, r16, r16f, r32f, rgba8, rgba16f (default: r8;
    /// rgba8 for marble and tube-light; r16 for specular-lut).
    #[arg(long, value_parser = parse_format)]
    format: Option<TexelFormat>,
    /// Noise, turbulence, marble: lattice cells across the volume.
    #[arg(long, default_value_t = 4)]
    frequency: u32,
    /// Noise, turbulence, marble: shuffle the permutation with this seed
    /// (default: Perlin's reference permutation).
    #[arg(long)]
    seed: Option<u64>,
    /// Noise, turbulence, marble: do not wrap the lattice (the texture will
    /// not tile).
    #[arg(long)]
    no_periodic: bool,
    /// Turbulence, marble: number of octaves.
    #[arg(long, default_value_t = 5)]
    octaves: u32,
    /// Turbulence, marble: sum |noise| (Perlin's turbulence).
    #[arg(long)]
    abs: bool,
    /// Specular-lut: largest exponent k on the r axis.
    #[arg(long, default_value_t = 64.0)]
    kmax: f64,
    /// Specular-lut: the t axis holds H·H, as the chapter's shader fetches it.
    #[arg(long)]
    hh: bool,
    /// Tube-light: one end of the segment, x,y,z in [-1,1].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_point, default_value = "-0.5,0,0")]
    a: [f64; 3],
    /// Tube-light: the other end of the segment.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_point, default_value = "0.5,0,0")]
    b: [f64; 3],
    /// Tube-light, point-light: radius where the light reaches 0 (default 0.5
    /// tube, 1 point).
    #[arg(long)]
    radius: Option<f64>,
    /// Point-light: quadratic (1 - d²), smoothstep, inverse-square.
    #[arg(long, value_parser = parse_curve, default_value = "quadratic")]
    curve: Curve,
    /// Point-light: k of the inverse-square curve 1/(1 + k d²).
    #[arg(long, default_value_t = 25.0)]
    k: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// PNG/EXR: write numbered slices (`OUT_0000.png`, …) instead of one
    /// atlas image at OUT. A `%04d` in OUT does the same.
    #[arg(long)]
    stack: bool,
    /// Write OUT as asked even where its name says another layout (a raw
    /// name with another size or type).
    #[arg(long)]
    force: bool,
}

fn parse_kind(s: &str) -> Result<Kind, String> {
    Kind::parse(s).ok_or_else(|| {
        let names: Vec<_> = Kind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown kind '{s}': expected {}", names.join(", "))
    })
}

fn parse_format(s: &str) -> Result<TexelFormat, String> {
    TexelFormat::parse(s).ok_or_else(|| {
        let names: Vec<_> = TexelFormat::ALL.iter().map(|f| f.name()).collect();
        format!("unknown texel format '{s}': expected {}", names.join(", "))
    })
}

fn parse_curve(s: &str) -> Result<Curve, String> {
    Curve::parse(s).ok_or_else(|| {
        format!("unknown curve '{s}': expected quadratic, smoothstep, inverse-square")
    })
}

fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}': expected x,y,z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("'{s}': expected three finite numbers x,y,z")),
    }
}

impl BakeArgs {
    fn options(&self) -> BakeOptions {
        BakeOptions {
            size: self.size,
            format: self.format,
            frequency: self.frequency,
            seed: self.seed,
            periodic: !self.no_periodic,
            octaves: self.octaves,
            abs: self.abs,
            kmax: self.kmax,
            t_is_hh: self.hh,
            a: self.a,
            b: self.b,
            radius: self.radius,
            curve: self.curve,
            falloff_k: self.k,
        }
    }
}

/// Volumes at least this many voxels show a progress bar (on a terminal).
const PROGRESS_VOXELS: u64 = 128 * 128 * 128;

/// Run `bake`.
pub fn run(a: BakeArgs) -> Result<()> {
    let opts = a.options();
    let n = opts.size.unwrap_or(a.kind.default_size());
    let format = opts.format.unwrap_or(a.kind.default_format());
    let save = SaveOptions {
        stack: a.stack,
        ..SaveOptions::default()
    };
    let layout = (Dims::new(n, n, n), format.sample_type(), format.channels());
    let planned = super::output::plan(&a.output, &save, layout, a.force)?;
    let n = n as u64;
    let bar = (std::io::stderr().is_terminal() && n * n * n >= PROGRESS_VOXELS).then(|| {
        let pb = indicatif::ProgressBar::new(n);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} slices {elapsed_precise}",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        pb.set_message(format!("baking {}", a.kind));
        pb
    });
    let tick = || {
        if let Some(pb) = &bar {
            pb.inc(1);
        }
    };
    let t0 = Instant::now();
    let v = bake::bake(
        a.kind,
        &opts,
        bar.as_ref().map(|_| &tick as &(dyn Fn() + Sync)),
    )
    .map_err(|e| anyhow!("bake {}: {e}", a.kind))?;
    let bake_secs = t0.elapsed().as_secs_f64();
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    let t1 = Instant::now();
    for w in formats::save_with_warnings(&v, &a.output, &save)? {
        eprintln!("warning: {w}");
    }
    let write_secs = t1.elapsed().as_secs_f64();
    let d = v.dims();
    let voxels = d.voxel_count().unwrap_or(0) as f64;
    let rate = voxels / bake_secs.max(1e-9);
    if let Some(note) = super::output::raw_note(&planned) {
        eprintln!("{note}");
    }
    if a.json {
        let j = json!({
            "kind": a.kind.name(),
            "output": a.output.display().to_string(),
            "written": planned.describe(),
            "dims": [d.w, d.h, d.d],
            "texel_format": format.name(),
            "channels": v.channels,
            "sample_type": v.sample_type().name(),
            "bytes": v.bytes_in_memory(),
            "bake_secs": bake_secs,
            "write_secs": write_secs,
            "voxels_per_sec": rate,
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        println!(
            "baked {} {d} {format} in {:.3} s ({:.1} Mvoxels/s); wrote {} ({}) in {:.3} s",
            a.kind,
            bake_secs,
            rate / 1e6,
            planned.describe(),
            formats::human_bytes(v.bytes_in_memory()),
            write_secs
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct T {
        #[command(flatten)]
        a: BakeArgs,
    }

    #[test]
    fn parses_and_writes_raw() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("light.raw");
        let t = T::try_parse_from([
            "t",
            "tube-light",
            "-o",
            out.to_str().unwrap(),
            "--size",
            "8",
            "--a",
            "-0.9,-0.1,0",
            "--b=0.9,0.1,0",
            "--radius",
            "0.7",
        ])
        .unwrap();
        assert_eq!(t.a.a, [-0.9, -0.1, 0.0]);
        assert_eq!(t.a.b, [0.9, 0.1, 0.0]);
        run(t.a).unwrap();
        // -o writes exactly the path asked, also a raw name without a layout.
        let bytes = std::fs::read(&out).unwrap();
        assert_eq!(bytes.len(), 8 * 8 * 8 * 4);
        let opts = BakeOptions {
            size: Some(8),
            a: [-0.9, -0.1, 0.0],
            b: [0.9, 0.1, 0.0],
            radius: Some(0.7),
            ..Default::default()
        };
        let v = bake::bake(Kind::TubeLight, &opts, None).unwrap();
        assert_eq!(bytes, v.data().as_bytes());
    }

    #[test]
    fn bad_arguments_are_refused() {
        let p = |args: &[&str]| T::try_parse_from(["t"].iter().chain(args)).map(|_| ());
        assert!(p(&["cube", "-o", "x.raw"]).is_err());
        assert!(p(&["sphere", "-o", "x.raw", "--format", "bc1"]).is_err());
        assert!(p(&["tube-light", "-o", "x.raw", "--a", "1,2"]).is_err());
        assert!(p(&["tube-light", "-o", "x.raw", "--a", "1,2,nan"]).is_err());
        assert!(p(&["point-light", "-o", "x.raw", "--curve", "linear"]).is_err());
        assert!(p(&["sphere"]).is_err());
        assert!(p(&["Marble", "-o", "x.raw", "--format", "RGBA16F"]).is_ok());
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("m.raw");
        let t = T::try_parse_from(["t", "marble", "-o", out.to_str().unwrap(), "--format", "r8"])
            .unwrap();
        let e = run(t.a).unwrap_err().to_string();
        assert!(e.contains("rgba8"), "{e}");
        assert!(!out.exists());
    }
}
