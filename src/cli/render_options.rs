//! The options of `volscope render` that need parsing or a default from
//! the volume: the background, the channel, the transfer function and its
//! range, and the render mode with its iso-value, depth cue and lighting.

use crate::render::{Address, ChannelMode, Light, ModeParams, RenderMode};
use crate::tf::{self, TransferFunction};
use crate::volume::Volume;
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use std::path::Path;

/// `--background R,G,B`.
pub(super) fn parse_background(s: &str) -> Result<[f32; 3]> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| anyhow!("--background {s}: expected R,G,B"))?;
    match v.as_slice() {
        [r, g, b] => Ok([*r, *g, *b]),
        _ => bail!("--background {s}: expected R,G,B"),
    }
}

/// `--clip X0,Y0,Z0,X1,Y1,Z1`.
pub(super) fn parse_clip(s: &str) -> Result<[[f64; 3]; 2]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| anyhow!("--clip {s}: expected six numbers X0,Y0,Z0,X1,Y1,Z1"))?;
    let [x0, y0, z0, x1, y1, z1] = v[..] else {
        bail!("--clip {s}: expected six numbers X0,Y0,Z0,X1,Y1,Z1");
    };
    let c = [[x0, y0, z0], [x1, y1, z1]];
    for (lo, hi) in c[0].iter().zip(&c[1]) {
        if !(0.0..=1.0).contains(lo) || !(0.0..=1.0).contains(hi) || lo >= hi {
            bail!("--clip {s}: each axis needs 0 <= low < high <= 1");
        }
    }
    Ok(c)
}

/// The ray's mode and lighting (shared by `render` and `bench`).
#[derive(Args, Debug, Clone)]
pub struct ModeArgs {
    /// What each ray computes: composite, mip, minip, average, iso or
    /// shaded (the last two lit with Blinn-Phong). Default: mip for an
    /// angiogram, else composite.
    #[arg(long)]
    pub mode: Option<String>,
    /// Iso-value for --mode iso, in the units of --range (default: 0 for
    /// a level set, else the middle of the transfer function's domain).
    #[arg(long, allow_hyphen_values = true)]
    pub iso: Option<f64>,
    /// Depth cueing of --mode mip: the maximum of u·exp(-K·d), d the depth
    /// from the box entry over the box diagonal.
    #[arg(long, default_value_t = 0.0)]
    pub depth_cue: f64,
    /// Light for iso and shaded: headlight, or DX,DY,DZ towards the light
    /// in the volume's world frame.
    #[arg(long, default_value = "headlight", allow_hyphen_values = true)]
    pub light: String,
    /// Iso-surface colour: R,G,B (linear), or tf for the transfer
    /// function's colour at --iso.
    #[arg(long, default_value = "0.9,0.86,0.78")]
    pub surface: String,
    /// Blinn-Phong weights AMBIENT,DIFFUSE,SPECULAR,SHININESS.
    #[arg(long, default_value = "0.2,0.7,0.3,32")]
    pub material: String,
    /// Shaded: scale opacity by min(1, |grad u| / G) (Levoy's surface
    /// enhancement; u is the TF coordinate, per voxel).
    #[arg(long)]
    pub gradient_opacity: Option<f32>,
}

impl ModeArgs {
    /// The mode and its parameters for a volume drawn through `tf`.
    pub fn resolve(
        &self,
        v: &Volume,
        file: &Path,
        tf: &TransferFunction,
    ) -> Result<(RenderMode, ModeParams)> {
        let mode = match &self.mode {
            Some(m) => RenderMode::parse(m).ok_or_else(|| {
                anyhow!("--mode {m}: expected composite, mip, minip, average, iso or shaded")
            })?,
            None => RenderMode::default_for(v, file.file_name().and_then(|n| n.to_str())),
        };
        let light = Light::parse(&self.light)
            .ok_or_else(|| anyhow!("--light {}: expected headlight or DX,DY,DZ", self.light))?;
        let m: Vec<f32> = self
            .material
            .split(',')
            .map(|x| x.trim().parse::<f32>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| anyhow!("--material {}: expected four numbers", self.material))?;
        let [ambient, diffuse, specular, shininess] = m[..] else {
            bail!("--material {}: expected A,D,S,SHININESS", self.material);
        };
        if m.iter().any(|x| !x.is_finite() || *x < 0.0) {
            bail!(
                "--material {}: weights must be finite and >= 0",
                self.material
            );
        }
        let surface = match self.surface.as_str() {
            "tf" | "TF" => None,
            s => {
                let c: Vec<f32> = s
                    .split(',')
                    .map(|x| x.trim().parse::<f32>())
                    .collect::<std::result::Result<_, _>>()
                    .map_err(|_| anyhow!("--surface {s}: expected R,G,B"))?;
                let [r, g, b] = c[..] else {
                    bail!("--surface {s}: expected R,G,B");
                };
                Some([r, g, b])
            }
        };
        if !(self.depth_cue.is_finite() && self.depth_cue >= 0.0) {
            bail!("--depth-cue {}: expected a number >= 0", self.depth_cue);
        }
        if let Some(g) = self.gradient_opacity {
            if !(g.is_finite() && g > 0.0) {
                bail!("--gradient-opacity {g}: expected a positive number");
            }
        }
        let iso = match self.iso {
            Some(x) if x.is_finite() => x,
            Some(x) => bail!("--iso {x}: expected a finite number"),
            // A level set's surface is its zero crossing.
            None if crate::volume::kind::is_level_set(v) => 0.0,
            None => 0.5 * (tf.domain[0] as f64 + tf.domain[1] as f64),
        };
        Ok((
            mode,
            ModeParams {
                iso,
                depth_cue: self.depth_cue,
                light,
                ambient,
                diffuse,
                specular,
                shininess,
                surface,
                gradient_opacity: self.gradient_opacity,
                depth_out: false,
            },
        ))
    }
}

pub(super) fn parse_pair(s: &str, what: &str) -> Result<[f32; 2]> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| anyhow!("{what} {s}: expected two numbers A,B"))?;
    match v.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() => Ok([*a, *b]),
        _ => bail!("{what} {s}: expected two finite numbers A,B"),
    }
}

pub(super) fn parse_address(s: &str) -> Result<[Address; 3]> {
    let one = |m: &str| -> Result<Address> {
        Ok(match m.trim().to_ascii_lowercase().as_str() {
            "clamp" => Address::Clamp,
            "repeat" | "wrap" => Address::Repeat,
            "mirror" => Address::Mirror,
            "mirror-once" | "mirroronce" => Address::MirrorOnce,
            o => bail!("--address {o}: expected clamp, repeat, mirror or mirror-once"),
        })
    };
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [a] => Ok([one(a)?; 3]),
        [a, b, c] => Ok([one(a)?, one(b)?, one(c)?]),
        _ => bail!("--address {s}: give one mode or three (x,y,z)"),
    }
}

pub(super) fn parse_channel(s: &str) -> Result<ChannelMode> {
    Ok(match s.to_ascii_lowercase().as_str() {
        "r" | "red" | "0" => ChannelMode::R,
        "g" | "green" | "1" => ChannelMode::G,
        "b" | "blue" | "2" => ChannelMode::B,
        "a" | "alpha" | "3" => ChannelMode::A,
        "l" | "luminance" | "lum" => ChannelMode::Luminance,
        "rgba" | "colour" | "color" => ChannelMode::Rgba,
        "bx2" => ChannelMode::Bx2,
        "vector" | "snorm" => ChannelMode::Vector,
        "mix" | "channels" => ChannelMode::Mix,
        o => bail!("--channel {o}: expected r, g, b, a, luminance, rgba, bx2, vector or mix"),
    })
}

/// The transfer function `--tf NAME` names (a preset or a JSON file), over
/// `--range` or the range of the value it sees.
pub(super) fn load_tf(
    tf_name: &str,
    range: Option<&str>,
    v: &Volume,
    mode: ChannelMode,
) -> Result<TransferFunction> {
    let name = match tf_name {
        "auto" if crate::volume::kind::is_fog(v) => "density",
        "auto" => "grey",
        n => n,
    };
    let is_file = name.ends_with(".json") || Path::new(name).is_file();
    let mut tf = if is_file {
        TransferFunction::load(Path::new(name)).with_context(|| name.to_string())?
    } else {
        tf::preset(name)?
    };
    if let Some(r) = range {
        let [lo, hi] = parse_pair(r, "--range")?;
        if lo >= hi {
            bail!("--range {r}: LO must be below HI");
        }
        tf.domain = [lo, hi];
    } else if !is_file && !tf::preset_is_hu(&tf.name) {
        tf.domain = default_domain(v, mode);
    }
    Ok(tf)
}

/// The range of the value the transfer function will see.
pub(super) fn default_domain(v: &Volume, mode: ChannelMode) -> [f32; 2] {
    let st = v.stats();
    let ch = |c: usize| st.get(c.min(st.len().saturating_sub(1)));
    let (lo, hi) = match mode {
        ChannelMode::R => ch(0).map_or((0.0, 1.0), |s| (s.min, s.max)),
        ChannelMode::G => ch(1).map_or((0.0, 1.0), |s| (s.min, s.max)),
        ChannelMode::B => ch(2).map_or((0.0, 1.0), |s| (s.min, s.max)),
        ChannelMode::A | ChannelMode::Rgba => ch(3).map_or((0.0, 1.0), |s| (s.min, s.max)),
        ChannelMode::Luminance => {
            let n = st.len().min(3);
            let lo = st[..n].iter().map(|s| s.min).fold(f64::INFINITY, f64::min);
            let hi = st[..n]
                .iter()
                .map(|s| s.max)
                .fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        }
        ChannelMode::Bx2 | ChannelMode::Vector if v.channels == 4 => {
            ch(3).map_or((0.0, 1.0), |s| (s.min, s.max))
        }
        // The transfer function sees each channel's window fraction.
        ChannelMode::Bx2 | ChannelMode::Vector | ChannelMode::Mix => (0.0, 1.0),
    };
    if !(lo.is_finite() && hi.is_finite()) {
        return [0.0, 1.0];
    }
    if hi > lo {
        [lo as f32, hi as f32]
    } else {
        [lo as f32 - 0.5, hi as f32 + 0.5]
    }
}
