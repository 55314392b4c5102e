//! The storage advisor: which channels are used, the smallest format that
//! keeps the error under a tolerance (found by encoding and measuring, not by
//! guessing), mirror savings, and memory now against memory suggested.

use super::{bptc, symmetry::Symmetry, Field};
use crate::volume::Volume;
use half::f16;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One candidate format, measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StorageOption {
    /// Format name (R8, BC4, RG16F...), with "+scale" when values are
    /// remapped from [min, max] to the format's range.
    pub format: String,
    /// Bytes per voxel.
    pub bytes_per_voxel: f64,
    /// Largest absolute error over the used channels, in value units.
    pub max_error: f64,
    /// RMS error.
    pub rms_error: f64,
    /// Whether the error is within the tolerance.
    pub ok: bool,
}

/// The advisor's result.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct StorageAdvice {
    /// Indices of the channels that are not constant.
    pub used_channels: Vec<u8>,
    /// Tolerance in value units (the requested fraction times the range).
    pub tolerance: f64,
    /// Candidates from smallest to largest.
    pub options: Vec<StorageOption>,
    /// The smallest candidate within tolerance.
    pub best: Option<String>,
    /// Mirror-once saving factor (1, 2, 4 or 8).
    pub mirror_saving: u32,
    /// Bytes held now.
    pub bytes_now: u64,
    /// Bytes with the suggested format and mirror saving, level 0 only.
    pub bytes_suggested: u64,
    /// The same with a full mip chain (×8/7).
    pub bytes_suggested_mips: u64,
    /// One-line advice.
    pub advice: String,
}

/// A channel set as f64 values in [lo, hi] per channel.
struct Channels<'a> {
    w: usize,
    h: usize,
    d: usize,
    /// Read in place; non-finite values count as 0 ([`Channels::at`]).
    data: Vec<Field<'a>>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Channels<'_> {
    /// Channel `c`'s value `i`, 0 where it is not finite.
    #[inline]
    fn at(&self, c: usize, i: usize) -> f64 {
        let x = self.data[c].get(i);
        if x.is_finite() {
            x
        } else {
            0.0
        }
    }
}

/// Largest and summed squared error over a count of values.
#[derive(Debug, Clone, Copy, Default)]
struct ErrorStats {
    max: f64,
    sq: f64,
    n: u64,
}

impl ErrorStats {
    fn add(&mut self, e: f64) {
        self.max = self.max.max(e);
        self.sq += e * e;
        self.n += 1;
    }

    /// Per-slice statistics combined, in slice order.
    fn combine(parts: &[ErrorStats]) -> Self {
        Self {
            max: parts.iter().map(|s| s.max).fold(0.0, f64::max),
            sq: parts.iter().map(|s| s.sq).sum(),
            n: parts.iter().map(|s| s.n).sum(),
        }
    }

    /// (max, RMS).
    fn finish(self) -> (f64, f64) {
        (self.max, (self.sq / self.n.max(1) as f64).sqrt())
    }
}

/// The error `err(v)` of every value of channel `c` (0 where not
/// finite), per slice: slices in parallel, a row at a time.
fn per_slice(ch: &Channels, c: usize, err: impl Fn(f64) -> f64 + Sync) -> Vec<ErrorStats> {
    (0..ch.d)
        .into_par_iter()
        .map(|k| {
            let mut st = ErrorStats::default();
            let mut row = Vec::new();
            for j in 0..ch.h {
                ch.data[c].row_into(j as u32, k as u32, &mut row);
                for &x in &row {
                    st.add(err(if x.is_finite() { x as f64 } else { 0.0 }));
                }
            }
            st
        })
        .collect()
}

/// Quantize every channel to `levels` steps over [lo, hi] (or [0,1] when the
/// data already lies there) and measure.
fn measure_uniform(ch: &Channels, levels: f64, signed: bool) -> (f64, f64) {
    let mut parts = Vec::new();
    for c in 0..ch.data.len() {
        let (lo, hi) = remap_range(ch.lo[c], ch.hi[c], signed);
        let span = (hi - lo).max(1e-300);
        parts.extend(per_slice(ch, c, |v| {
            let q = ((v - lo) / span * levels).round().clamp(0.0, levels) / levels * span + lo;
            (q - v).abs()
        }));
    }
    ErrorStats::combine(&parts).finish()
}

/// The range a normalized format covers: [0,1] or [-1,1] when the data fits
/// in it (no remapping needed in the shader), else the data's own range.
fn remap_range(lo: f64, hi: f64, signed: bool) -> (f64, f64) {
    if !signed && lo >= 0.0 && hi <= 1.0 {
        (0.0, 1.0)
    } else if signed && lo >= -1.0 && hi <= 1.0 {
        (-1.0, 1.0)
    } else {
        (lo, hi)
    }
}

fn needs_scale(ch: &Channels, signed: bool) -> bool {
    ch.lo
        .iter()
        .zip(&ch.hi)
        .any(|(&lo, &hi)| remap_range(lo, hi, signed) == (lo, hi) && !(lo == 0.0 && hi == 1.0))
}

fn measure_half(ch: &Channels) -> (f64, f64) {
    let mut parts = Vec::new();
    for c in 0..ch.data.len() {
        parts.extend(per_slice(ch, c, |v| (f16::from_f64(v).to_f64() - v).abs()));
    }
    ErrorStats::combine(&parts).finish()
}

/// Put slice `k` of the channels into RGBA8 texels, each channel remapped to
/// [0, 255] over `ranges` (A is 255 where no channel goes).
fn slice_rgba8(ch: &Channels, ranges: &[(f64, f64)], k: usize) -> Vec<u8> {
    let per = ch.w * ch.h;
    let mut rgba = vec![255u8; per * 4];
    for (c, &(lo, hi)) in ranges.iter().enumerate() {
        let span = (hi - lo).max(1e-300);
        for p in 0..per {
            let v = ch.at(c, k * per + p);
            rgba[p * 4 + c] = ((v - lo) / span * 255.0).round().clamp(0.0, 255.0) as u8;
        }
    }
    rgba
}

/// Run `roundtrip` (encode then decode one RGBA8 slice) over every slice
/// and measure the decoded values against the originals, in value units.
/// The channels are remapped to [0,1] over their range, as the 8-bit block
/// formats require.
fn measure_rgba8(ch: &Channels, roundtrip: impl Fn(&[u8]) -> Vec<u8> + Sync) -> (f64, f64) {
    let per = ch.w * ch.h;
    let nc = ch.data.len();
    let ranges: Vec<(f64, f64)> = (0..nc)
        .map(|c| remap_range(ch.lo[c], ch.hi[c], false))
        .collect();
    let slices: Vec<ErrorStats> = (0..ch.d)
        .into_par_iter()
        .map(|k| {
            let out = roundtrip(&slice_rgba8(ch, &ranges, k));
            let mut st = ErrorStats::default();
            for (c, &(lo, hi)) in ranges.iter().enumerate() {
                let span = hi - lo;
                for p in 0..per {
                    let v = ch.at(c, k * per + p);
                    let q = out[p * 4 + c] as f64 / 255.0 * span + lo;
                    st.add((q - v).abs());
                }
            }
            st
        })
        .collect();
    ErrorStats::combine(&slices).finish()
}

/// Encode with texpresso (BC1–BC5) slice by slice, decode, and measure.
fn measure_bc(ch: &Channels, fmt: texpresso::Format) -> (f64, f64) {
    let (w, h) = (ch.w, ch.h);
    measure_rgba8(ch, |rgba| {
        // BC1 has no alpha: a 3-channel set puts nothing in A.
        let mut blocks = vec![0u8; fmt.compressed_size(w, h)];
        fmt.compress(
            rgba,
            w,
            h,
            texpresso::Params {
                weights: texpresso::COLOUR_WEIGHTS_UNIFORM,
                ..Default::default()
            },
            &mut blocks,
        );
        let mut out = vec![0u8; w * h * 4];
        fmt.decompress(&blocks, w, h, &mut out);
        out
    })
}

/// Encode as BC7 slice by slice (see [`bptc::bc7_roundtrip`]), decode, and
/// measure. Alpha-aware settings only when four channels are used.
fn measure_bc7(ch: &Channels) -> (f64, f64) {
    let alpha = ch.data.len() == 4;
    measure_rgba8(ch, |rgba| bptc::bc7_roundtrip(rgba, ch.w, ch.h, alpha))
}

/// Encode as BC6H (unsigned half float, values stored as they are: no
/// remapping) slice by slice, decode, and measure. Up to three channels.
fn measure_bc6h(ch: &Channels) -> (f64, f64) {
    let per = ch.w * ch.h;
    let nc = ch.data.len();
    let slices: Vec<ErrorStats> = (0..ch.d)
        .into_par_iter()
        .map(|k| {
            let mut rgb = vec![0f32; per * 3];
            for c in 0..nc {
                for p in 0..per {
                    rgb[p * 3 + c] = ch.at(c, k * per + p) as f32;
                }
            }
            let out = bptc::bc6h_roundtrip(&rgb, ch.w, ch.h);
            let mut st = ErrorStats::default();
            for c in 0..nc {
                for p in 0..per {
                    st.add((out[p * 3 + c] as f64 - ch.at(c, k * per + p)).abs());
                }
            }
            st
        })
        .collect();
    ErrorStats::combine(&slices).finish()
}

/// Largest finite half float: BC6H holds nothing larger.
const HALF_MAX: f64 = 65504.0;

/// Advise on storage. `tolerance` is a fraction of the value range.
pub fn advise(v: &Volume, tolerance: f64, sym: &Symmetry) -> StorageAdvice {
    let stats = v.stats();
    let used: Vec<u8> = (0..v.channels)
        .filter(|&c| stats[c as usize].min != stats[c as usize].max)
        .collect();
    let d = v.dims();
    let voxels = d.voxel_count().unwrap_or(0) as u64;
    let mut a = StorageAdvice {
        used_channels: used.clone(),
        mirror_saving: sym.saving(),
        bytes_now: v.bytes_in_memory(),
        ..Default::default()
    };
    if used.is_empty() {
        a.advice = "every channel is constant: a shader constant replaces this texture".into();
        return a;
    }
    let fields: Vec<Field> = used.iter().map(|&c| Field::channel(v, c)).collect();
    let (lo, hi): (Vec<f64>, Vec<f64>) = fields.iter().map(Field::finite_bounds).unzip();
    let range = lo
        .iter()
        .zip(&hi)
        .map(|(l, h)| h - l)
        .fold(0.0, f64::max)
        .max(1e-300);
    a.tolerance = tolerance * range;
    let ch = Channels {
        w: d.w as usize,
        h: d.h as usize,
        d: d.d as usize,
        data: fields,
        lo,
        hi,
    };
    let mut opts = candidates(v, &ch);
    // Smallest first; of equal size (BC5/BC7, BC3/BC7, R16/R16F) the more
    // accurate first, so the advice picks it.
    opts.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.2 .0.total_cmp(&y.2 .0)));
    a.options = opts
        .into_iter()
        .map(|(format, bpv, (max, rms))| StorageOption {
            ok: max <= a.tolerance,
            format,
            bytes_per_voxel: bpv,
            max_error: max,
            rms_error: rms,
        })
        .collect();
    pick_best(&mut a, &used, voxels);
    a
}

/// Every format that can hold the used channels `ch` of `v`, with its
/// bytes per voxel and its (max, rms) error measured by a round trip.
fn candidates(v: &Volume, ch: &Channels) -> Vec<(String, f64, (f64, f64))> {
    let n = ch.data.len();
    let signed = ch.lo.iter().any(|&l| l < 0.0);
    let prefix = ["R", "RG", "RGBA", "RGBA"][n - 1];
    let padded = if n == 3 { 4.0 } else { n as f64 };
    let scale = |s: bool| if needs_scale(ch, s) { "+scale" } else { "" };
    let mut opts: Vec<(String, f64, (f64, f64))> = Vec::new();
    let bc = match n {
        1 => Some(("BC4", texpresso::Format::Bc4, 0.5)),
        2 => Some(("BC5", texpresso::Format::Bc5, 1.0)),
        3 => Some(("BC1", texpresso::Format::Bc1, 0.5)),
        _ => Some(("BC3", texpresso::Format::Bc3, 1.0)),
    };
    if let Some((name, f, bpv)) = bc {
        opts.push((format!("{name}{}", scale(false)), bpv, measure_bc(ch, f)));
    }
    // BC7 holds up to four 8-bit channels at 1 byte per voxel with far less
    // error than BC3/BC1 on colour; for one channel BC4 is half its size.
    if n >= 2 {
        opts.push((format!("BC7{}", scale(false)), 1.0, measure_bc7(ch)));
    }
    // BC6H: floating-point data of up to three non-negative channels, 1 byte
    // per voxel, no remapping needed.
    let float = matches!(
        v.sample_type(),
        crate::volume::SampleType::F16 | crate::volume::SampleType::F32
    );
    if float && n <= 3 && ch.lo.iter().all(|&l| l >= 0.0) && ch.hi.iter().all(|&h| h <= HALF_MAX) {
        opts.push(("BC6H".into(), 1.0, measure_bc6h(ch)));
    }
    let (s8, s16) = if signed && !needs_scale(ch, true) {
        ("_SNORM", "_SNORM")
    } else {
        ("", "")
    };
    let sgn = signed && !needs_scale(ch, true);
    let l8 = if sgn { 254.0 } else { 255.0 };
    let l16 = if sgn { 65534.0 } else { 65535.0 };
    opts.push((
        format!("{prefix}8{s8}{}", scale(sgn)),
        padded,
        measure_uniform(ch, l8, sgn),
    ));
    opts.push((
        format!("{prefix}16{s16}{}", scale(sgn)),
        padded * 2.0,
        measure_uniform(ch, l16, sgn),
    ));
    opts.push((format!("{prefix}16F"), padded * 2.0, measure_half(ch)));
    opts.push((format!("{prefix}32F"), padded * 4.0, (0.0, 0.0)));
    opts
}

/// The smallest option within the tolerance, and the advice naming it,
/// its channels (`used`) and the bytes of `voxels` stored so.
fn pick_best(a: &mut StorageAdvice, used: &[u8], voxels: u64) {
    let best = a.options.iter().find(|o| o.ok).cloned();
    if let Some(b) = &best {
        a.best = Some(b.format.clone());
        a.bytes_suggested =
            (voxels as f64 * b.bytes_per_voxel / a.mirror_saving as f64).ceil() as u64;
        a.bytes_suggested_mips = (a.bytes_suggested as f64 * 8.0 / 7.0).ceil() as u64;
        let names = ["R", "G", "B", "A"];
        let used_names: Vec<&str> = used.iter().map(|&c| names[c as usize]).collect();
        a.advice = format!(
            "store channel{} {} as {}{}: {} → {} ({} with mips), max error {:.2e}",
            if used.len() > 1 { "s" } else { "" },
            used_names.join(""),
            b.format,
            match a.mirror_saving {
                8 => ", one octant with mirror-once",
                4 => ", one quadrant with mirror-once",
                2 => ", one half with mirror-once",
                _ => "",
            },
            crate::formats::human_bytes(a.bytes_now),
            crate::formats::human_bytes(a.bytes_suggested),
            crate::formats::human_bytes(a.bytes_suggested_mips),
            b.max_error
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn an_rgba8_volume_holding_one_smooth_channel_fits_r8_or_smaller() {
        let n = 16u32;
        let mut d = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    d.extend_from_slice(&[((i + j + k) * 5) as u8, 7, 7, 255]);
                }
            }
        }
        let v = Volume::new(Dims::new(n, n, n), 4, Samples::U8(d.into())).unwrap();
        let a = advise(&v, 1.0 / 255.0, &Symmetry::default());
        assert_eq!(a.used_channels, vec![0]);
        let best = a.best.clone().unwrap();
        assert!(best == "R8" || best == "BC4", "{a:?}");
        assert!(a.bytes_suggested <= a.bytes_now / 4);
        // R8 holds u8 data exactly (up to the f32 the values are read as).
        let r8 = a.options.iter().find(|o| o.format == "R8").unwrap();
        assert!(r8.max_error < 1e-6, "{r8:?}");
    }

    #[test]
    fn float_data_needing_precision_is_not_squeezed_into_8_bits() {
        let n = 16u32;
        let d: Vec<f32> = (0..n * n * n)
            .map(|i| (i as f32 * 0.37).sin() * 100.0)
            .collect();
        let v = Volume::new(Dims::new(n, n, n), 1, Samples::F32(d.into())).unwrap();
        let a = advise(&v, 1e-4, &Symmetry::default());
        let r8 = a
            .options
            .iter()
            .find(|o| o.format.starts_with("R8"))
            .unwrap();
        assert!(!r8.ok);
        assert!(
            a.best
                .as_deref()
                .is_some_and(|b| b.starts_with("R16") || b == "R32F"),
            "{a:?}"
        );
    }
}
