//! MRC/CCP4 maps (`.mrc`, `.map`, `.ccp4`, `.rec`, `.mrcs`, `.st`), plain or
//! gzip: cryo-EM maps and tomograms, crystallographic maps.
//!
//! Modes 0 (int8, or uint8 where IMOD's stamp says so), 1 (int16), 2
//! (float32), 6 (uint16) and 12 (float16) are read as they are, with
//! `normalized = false` (they are densities, not texture codes). The
//! complex modes 3 and 4 are refused.
//!
//! Geometry follows mrcfile and gemmi: columns, rows and sections run along
//! the axes `mapc`, `mapr`, `maps` name, and volscope's voxel axes are X,
//! Y, Z, so the data is transposed to x fastest. The first voxel's grid
//! index is (`nxstart`, `nystart`, `nzstart`) mapped the same way
//! (`index_origin`), the voxel size is the cell over the sampling
//! (`cella / mx…`), and voxel v sits at `origin + (v + start) · size` in Å.
//! Symmetry records and extended headers (FEI, CCP4) are skipped by their
//! size (`nsymbt`).
//!
//! Image stacks (`.mrcs`, `.st`, or `ispg` 0 with `mz` 1) and volume stacks
//! (`ispg` 401–630) are frames (`--frame`), in storage order.

mod header;
#[cfg(test)]
mod tests;

use super::nrrd::elements::{pick_frame, Elem};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{Dims, Grid, SampleType, Samples, Volume};
use header::Header;
use std::path::Path;

/// Reader for MRC/CCP4 maps.
pub struct MrcLoader;

const EXTENSIONS: [&str; 6] = ["mrc", "map", "ccp4", "rec", "mrcs", "st"];

fn lower_name(path: &Path) -> String {
    path.file_name()
        .and_then(|n| n.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}

fn name_is_mrc(path: &Path) -> bool {
    let n = lower_name(path);
    let n = n.strip_suffix(".gz").unwrap_or(&n);
    EXTENSIONS.iter().any(|e| n.ends_with(&format!(".{e}")))
}

impl Loader for MrcLoader {
    fn name(&self) -> &'static str {
        "mrc"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        header::sniff(head)
    }
    fn claims_name(&self, path: &Path) -> bool {
        name_is_mrc(path)
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file(path)?;
        let unzipped;
        let data: &[u8] = if bytes.starts_with(&[0x1f, 0x8b]) {
            unzipped = io::decompress(
                io::Codec::Gzip,
                &bytes,
                opts.max_bytes.saturating_add(1 << 20),
                None,
            )?;
            &unzipped
        } else {
            &bytes
        };
        if !header::sniff(data) && !name_is_mrc(path) {
            return Err(FormatError::Incompatible("MRC"));
        }
        let h = header::parse(data)?;
        let n = lower_name(path);
        let n = n.strip_suffix(".gz").unwrap_or(&n);
        let named_stack = n.ends_with(".mrcs") || n.ends_with(".st");
        load_with(&h, data, named_stack, opts)
    }
}

/// The element type of a mode.
fn mode_elem(h: &Header) -> Result<(Option<Elem>, &'static str)> {
    Ok(match h.mode {
        0 if h.unsigned_bytes => (Some(Elem::U8), "mode 0 (uint8, IMOD)"),
        0 => (Some(Elem::I8), "mode 0 (int8)"),
        1 => (Some(Elem::I16), "mode 1 (int16)"),
        2 => (Some(Elem::F32), "mode 2 (float32)"),
        6 => (Some(Elem::U16), "mode 6 (uint16)"),
        12 => (None, "mode 12 (float16)"),
        3 | 4 => {
            return Err(FormatError::Unsupported(format!(
                "MRC mode {} (complex {}: a Fourier transform, not a density map)",
                h.mode,
                if h.mode == 3 { "int16" } else { "float32" }
            )))
        }
        m => {
            return Err(FormatError::Unsupported(format!(
                "MRC mode {m} (volscope reads modes 0, 1, 2, 6 and 12)"
            )))
        }
    })
}

/// How the sections divide into frames: (sections per volume, frames).
fn stacking(h: &Header, named_stack: bool) -> (i32, i32) {
    let nz = h.n[2];
    if (401..=630).contains(&h.ispg) && h.m[2] > 0 && nz % h.m[2] == 0 {
        (h.m[2], nz / h.m[2])
    } else if named_stack || (h.ispg == 0 && h.m[2] == 1 && nz > 1) {
        (1, nz)
    } else {
        (nz, 1)
    }
}

fn load_with(h: &Header, data: &[u8], named_stack: bool, opts: &LoadOptions) -> Result<Volume> {
    let (elem, mode_name) = mode_elem(h)?;
    let size = elem.map_or(2, Elem::size);
    let (per, frames) = stacking(h, named_stack);
    let mut warnings = Vec::new();
    let frame = pick_frame(
        if frames > 1 { 4 } else { 3 },
        frames as u64,
        opts.frame,
        &mut warnings,
    )?;
    let [nc, nr, _] = h.n.map(|x| x as u64);
    let what = || format!("{}x{}x{} {mode_name}", h.n[0], h.n[1], h.n[2]);
    let frame_bytes = opts.check_size(
        what,
        nc.checked_mul(nr)
            .and_then(|x| x.checked_mul(per as u64 * size as u64)),
    )?;
    let offset = header::LEN as u64 + h.nsymbt as u64;
    let end = frame_bytes
        .checked_mul(frames as u64)
        .and_then(|t| t.checked_add(offset))
        .unwrap_or(u64::MAX);
    if (data.len() as u64) < end {
        return Err(FormatError::Truncated {
            what: format!("a {offset}-byte header and {}", what()),
            expected: end,
            actual: data.len() as u64,
        });
    }
    let start = (offset + frame * frame_bytes) as usize;
    let one = &data[start..start + frame_bytes as usize];
    // Stacks keep storage order: their sections are images, not a Z axis.
    let map = if frames > 1 { [1, 2, 3] } else { h.map };
    if frames > 1 && h.map != [1, 2, 3] {
        warnings.push(format!(
            "a stack with mapc/mapr/maps {}, {}, {}: shown in storage order",
            h.map[0], h.map[1], h.map[2]
        ));
    }
    let n = [h.n[0] as u32, h.n[1] as u32, per as u32];
    let axes = map.map(|a| (a - 1) as usize);
    let xyz = transpose(one, size, n, axes);
    let mut d = [0u32; 3];
    let mut origin_index = [0i64; 3];
    for a in 0..3 {
        d[axes[a]] = n[a];
        origin_index[axes[a]] = h.start[a] as i64;
    }
    let samples = match elem {
        Some(e) => e.decode(&xyz, h.big_endian),
        None => Samples::from_bytes(SampleType::F16, &xyz, h.big_endian),
    };
    let dims = Dims::new(d[0], d[1], d[2]);
    let voxel = voxel_size(h, &mut warnings);
    let world0 = [0, 1, 2].map(|a| h.origin[a] as f64 + origin_index[a] as f64 * voxel[a]);
    let grid = Grid::axis_aligned(dims, voxel, world0);
    let mut v = Volume::with_levels(grid, 1, vec![samples])?;
    v.normalized = false;
    v.format = "mrc".into();
    v.source.index_origin = Some(origin_index);
    v.warnings = warnings;
    metadata(h, mode_name, &mut v.metadata);
    Ok(v)
}

/// Transpose `n` (columns, rows, sections) elements of `size` bytes so that
/// X runs fastest: storage axis a runs along X, Y, Z axis `axes[a]`.
fn transpose(src: &[u8], size: usize, n: [u32; 3], axes: [usize; 3]) -> Vec<u8> {
    if axes == [0, 1, 2] {
        return src.to_vec();
    }
    let mut d = [0usize; 3];
    for a in 0..3 {
        d[axes[a]] = n[a] as usize;
    }
    // Stride in the output of one step along each storage axis.
    let out_stride = [1, d[0], d[0] * d[1]];
    let step = axes.map(|a| out_stride[a] * size);
    let mut out = vec![0u8; src.len()];
    let (nc, nr, ns) = (n[0] as usize, n[1] as usize, n[2] as usize);
    let mut s = 0;
    for k in 0..ns {
        for j in 0..nr {
            let mut o = k * step[2] + j * step[1];
            for _ in 0..nc {
                out[o..o + size].copy_from_slice(&src[s..s + size]);
                s += size;
                o += step[0];
            }
        }
    }
    out
}

/// The voxel size along X, Y, Z: the cell over the sampling. A header
/// without a cell or a sampling gets 1 Å, with a warning.
fn voxel_size(h: &Header, warnings: &mut Vec<String>) -> [f64; 3] {
    let mut unset = false;
    let v = [0, 1, 2].map(|a| {
        let (c, m) = (h.cella[a] as f64, h.m[a]);
        if c.is_finite() && c > 0.0 && m > 0 {
            c / m as f64
        } else {
            unset = true;
            1.0
        }
    });
    if unset {
        warnings.push("the header gives no cell or sampling on some axis: 1 Å voxels there".into());
    }
    v
}

fn metadata(h: &Header, mode_name: &str, meta: &mut Vec<(String, String)>) {
    meta.push(("type".into(), mode_name.into()));
    meta.push(("space units".into(), "Å".into()));
    meta.push((
        "axis order".into(),
        format!(
            "mapc, mapr, maps = {}, {}, {}",
            h.map[0], h.map[1], h.map[2]
        ),
    ));
    meta.push(("space group".into(), h.ispg.to_string()));
    meta.push((
        "cell".into(),
        format!(
            "{} × {} × {} Å, {}° {}° {}°",
            h.cella[0], h.cella[1], h.cella[2], h.cellb[0], h.cellb[1], h.cellb[2]
        ),
    ));
    meta.push((
        "sampling".into(),
        format!("{} × {} × {}", h.m[0], h.m[1], h.m[2]),
    ));
    if h.nsymbt > 0 {
        let kind = if h.exttyp.is_empty() {
            "symmetry records".to_string()
        } else {
            format!("{} extended header", h.exttyp)
        };
        meta.push((
            "extended header".into(),
            format!("{} bytes ({kind})", h.nsymbt),
        ));
    }
    if h.nversion > 0 {
        meta.push(("MRC version".into(), h.nversion.to_string()));
    }
    if h.big_endian {
        meta.push(("byte order".into(), "big-endian".into()));
    }
    for (i, l) in h.labels.iter().enumerate() {
        meta.push((format!("label {i}"), l.clone()));
    }
}
