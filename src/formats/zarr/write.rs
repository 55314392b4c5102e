//! `volscope convert IN OUT.ome.zarr`: OME-NGFF 0.5 on Zarr v3, a
//! multiscale pyramid whose levels halve every axis as volscope's mip chain
//! does (2×2×2 means, floor sizes), each level's scale and translation from
//! the volume's spacing and origin, and `omero` windows from each channel's
//! range.
//!
//! It streams: level 0 is written a slab of `chunk` z-slices at a time from
//! the volume (a mapped raw file stays mapped), and each coarser level is
//! made from slabs of the level above read back from the store, so memory
//! stays at a few slabs whatever the volume's size. The store is written
//! to a sibling temporary folder and renamed into place when complete.

use super::ZarrError;
use crate::volume::{Samples, Volume};
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;
use zarrs::array::{Array, ArrayMetadata, ArraySubset};
use zarrs::filesystem::FilesystemStore;

/// The compressor of each chunk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Codec {
    /// zstd level 3.
    Zstd,
    /// blosc lz4 with byte shuffle.
    Blosc,
    /// gzip level 5.
    Gzip,
}

impl Codec {
    /// From `--codec`.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "zstd" => Codec::Zstd,
            "blosc" => Codec::Blosc,
            "gzip" => Codec::Gzip,
            _ => return None,
        })
    }

    fn json(self, typesize: usize) -> Value {
        match self {
            Codec::Zstd => {
                json!({"name": "zstd", "configuration": {"level": 3, "checksum": false}})
            }
            Codec::Gzip => json!({"name": "gzip", "configuration": {"level": 5}}),
            Codec::Blosc => json!({"name": "blosc", "configuration":
                {"cname": "lz4", "clevel": 5, "shuffle": "shuffle", "typesize": typesize, "blocksize": 0}}),
        }
    }
}

/// How to write.
#[derive(Debug, Clone, Copy)]
pub struct WriteOptions {
    /// Chunk edge in voxels.
    pub chunk: u32,
    /// Levels (None: until the coarsest fits one chunk).
    pub levels: Option<u32>,
    /// Chunks per shard edge (None: no sharding).
    pub shard: Option<u32>,
    /// Compressor.
    pub codec: Codec,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            chunk: 64,
            levels: None,
            shard: None,
            codec: Codec::Zstd,
        }
    }
}

/// The UDUNITS name NGFF wants for a unit symbol volscope keeps.
fn unit_name(symbol: &str) -> Option<&'static str> {
    Some(match symbol {
        "µm" | "um" | "micron" | "micrometer" => "micrometer",
        "nm" | "nanometer" => "nanometer",
        "mm" | "millimeter" => "millimeter",
        "Å" | "angstrom" => "angstrom",
        "m" | "meter" => "meter",
        _ => return None,
    })
}

fn data_type(s: &Samples) -> (&'static str, usize) {
    match s {
        Samples::U8(_) => ("uint8", 1),
        Samples::I8(_) => ("int8", 1),
        Samples::U16(_) => ("uint16", 2),
        Samples::I16(_) => ("int16", 2),
        Samples::F16(_) => ("float16", 2),
        Samples::F32(_) => ("float32", 4),
    }
}

/// Write `v` as an OME-Zarr store at `out`. Returns warnings (what the
/// format cannot keep).
pub fn write(v: &Volume, out: &Path, o: &WriteOptions) -> Result<Vec<String>, ZarrError> {
    let mut warnings = Vec::new();
    if v.compressed.is_some() {
        warnings.push("block-compressed texels are written decoded".into());
    }
    if !v.grid.is_axis_aligned_positive() {
        warnings.push(
            "the grid's rotation or flips are not written: NGFF 0.5 stores scale and translation only"
                .into(),
        );
    }
    let io = |e: std::io::Error| ZarrError::Store(format!("{}: {e}", out.display()));
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "store".into());
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(io)?;
    let result = write_into(v, &tmp, o, &mut warnings);
    if let Err(e) = result {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    // Replace an earlier store only once the new one is complete.
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    let had_old = out.exists();
    if had_old {
        std::fs::rename(out, &old).map_err(io)?;
    }
    if let Err(e) = std::fs::rename(&tmp, out) {
        if had_old {
            let _ = std::fs::rename(&old, out);
        }
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(io(e));
    }
    if had_old {
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(warnings)
}

fn write_into(
    v: &Volume,
    dir: &Path,
    o: &WriteOptions,
    warnings: &mut Vec<String>,
) -> Result<(), ZarrError> {
    let store = Arc::new(
        FilesystemStore::new(dir)
            .map_err(|e| ZarrError::Store(format!("{}: {e}", dir.display())))?,
    );
    let chunk = o.chunk.max(1);
    let dims = v.dims();
    let max_levels = dims.full_mip_count();
    let levels = match o.levels {
        Some(n) => n.clamp(1, max_levels),
        None => (0..max_levels)
            .find(|&n| {
                let d = dims.mip(n);
                d.w.max(d.h).max(d.d) <= chunk
            })
            .map_or(max_levels, |n| n + 1),
    };
    if o.levels.is_some_and(|n| n > max_levels) {
        warnings.push(format!(
            "--levels: {dims} has {max_levels} levels down to one voxel"
        ));
    }
    let (dtype, size) = data_type(v.data());
    let ch = v.channels as u64;
    let err = |e: &dyn std::fmt::Display| ZarrError::Store(e.to_string());
    let mut arrays = Vec::new();
    for n in 0..levels {
        let d = dims.mip(n);
        let mut shape = vec![d.d as u64, d.h as u64, d.w as u64];
        let mut inner: Vec<u64> = shape.iter().map(|&s| s.min(chunk as u64)).collect();
        let mut names = vec!["z", "y", "x"];
        if ch > 1 {
            shape.insert(0, ch);
            inner.insert(0, 1);
            names.insert(0, "c");
        }
        let bytes = json!({"name": "bytes", "configuration": {"endian": "little"}});
        let (grid, codecs) = match o.shard {
            Some(s) if s > 1 => {
                // S chunks per spatial edge, cut to the level and rounded up
                // to whole chunks; one channel per shard, as per chunk.
                let lead = usize::from(ch > 1);
                let outer: Vec<u64> = inner
                    .iter()
                    .zip(&shape)
                    .enumerate()
                    .map(|(a, (&c, &n))| {
                        if a < lead {
                            1
                        } else {
                            (c * s as u64).min(n).div_ceil(c) * c
                        }
                    })
                    .collect();
                (
                    outer,
                    json!([{"name": "sharding_indexed", "configuration": {
                    "chunk_shape": inner, "codecs": [bytes, o.codec.json(size)],
                    "index_codecs": [bytes, {"name": "crc32c"}], "index_location": "end"}}]),
                )
            }
            _ => (inner.clone(), json!([bytes, o.codec.json(size)])),
        };
        let meta = json!({
            "zarr_format": 3, "node_type": "array", "shape": shape, "data_type": dtype,
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": grid}},
            "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}},
            "fill_value": 0, "codecs": codecs, "dimension_names": names,
        });
        let meta: zarrs::array::ArrayMetadataV3 =
            serde_json::from_value(meta).map_err(|e| err(&e))?;
        let a = Array::new_with_metadata(store.clone(), &format!("/{n}"), ArrayMetadata::V3(meta))
            .map_err(|e| err(&e))?;
        a.store_metadata().map_err(|e| err(&e))?;
        arrays.push((a, grid[grid.len() - 3] as u32));
    }
    level0(v, &arrays[0].0, arrays[0].1.max(1))?;
    for n in 1..levels as usize {
        let (prev, next) = (&arrays[n - 1].0, &arrays[n].0);
        downsample(
            prev,
            next,
            dims.mip(n as u32 - 1),
            dims.mip(n as u32),
            ch,
            v.data(),
            arrays[n].1.max(1),
        )?;
    }
    store_group(v, levels, dir)
}

/// Level 0, a slab of `slab` z-slices at a time, channels brought to the
/// slowest axis.
fn level0<S: ?Sized + zarrs::storage::ReadableWritableStorageTraits + 'static>(
    v: &Volume,
    a: &Array<S>,
    slab: u32,
) -> Result<(), ZarrError> {
    let d = v.dims();
    let ch = v.channels as usize;
    let plane = d.w as usize * d.h as usize;
    macro_rules! go {
        ($buf:expr) => {{
            let src: &[_] = $buf;
            let mut z0 = 0u32;
            while z0 < d.d {
                let z1 = (z0 + slab).min(d.d);
                let n = (z1 - z0) as usize * plane;
                let base = z0 as usize * plane;
                let mut out = Vec::with_capacity(n * ch);
                for c in 0..ch {
                    out.extend((0..n).map(|i| src[(base + i) * ch + c]));
                }
                store_slab(a, z0, z1, d, ch, out)?;
                z0 = z1;
            }
        }};
    }
    match v.data() {
        Samples::U8(b) => go!(b),
        Samples::I8(b) => go!(b),
        Samples::U16(b) => go!(b),
        Samples::I16(b) => go!(b),
        Samples::F16(b) => go!(b),
        Samples::F32(b) => go!(b),
    }
    Ok(())
}

fn slab_subset(z0: u32, z1: u32, d: crate::volume::Dims, ch: usize) -> ArraySubset {
    let mut start = vec![z0 as u64, 0, 0];
    let mut size = vec![(z1 - z0) as u64, d.h as u64, d.w as u64];
    if ch > 1 {
        start.insert(0, 0);
        size.insert(0, ch as u64);
    }
    ArraySubset::new_with_start_shape(start, size).expect("start and shape of one rank")
}

fn store_slab<S, T>(
    a: &Array<S>,
    z0: u32,
    z1: u32,
    d: crate::volume::Dims,
    ch: usize,
    out: Vec<T>,
) -> Result<(), ZarrError>
where
    S: ?Sized + zarrs::storage::ReadableWritableStorageTraits + 'static,
    T: zarrs::array::Element + 'static,
    Vec<T>: zarrs::array::IntoArrayBytes<'static>,
{
    a.store_array_subset(&slab_subset(z0, z1, d, ch), out)
        .map_err(|e| ZarrError::Store(format!("level {}: {e}", a.path())))
}

/// One coarser level from the level above: each voxel the mean of its 2×2×2
/// block (clamped at odd edges), `slab` output slices at a time.
#[allow(clippy::too_many_arguments)]
fn downsample<S: ?Sized + zarrs::storage::ReadableWritableStorageTraits + 'static>(
    prev: &Array<S>,
    next: &Array<S>,
    pd: crate::volume::Dims,
    nd: crate::volume::Dims,
    ch: u64,
    like: &Samples,
    slab: u32,
) -> Result<(), ZarrError> {
    let ch = ch as usize;
    let read_err =
        |e: zarrs::array::ArrayError| ZarrError::Read(format!("level {}: {e}", prev.path()));
    macro_rules! go {
        ($t:ty, $to:expr, $from:expr) => {{
            let mut z0 = 0u32;
            while z0 < nd.d {
                let z1 = (z0 + slab).min(nd.d);
                let (p0, p1) = (2 * z0, (2 * z1).min(pd.d));
                let src: Vec<$t> = prev
                    .retrieve_array_subset(&slab_subset(p0, p1, pd, ch))
                    .map_err(read_err)?;
                let (pw, ph, pz) = (pd.w as usize, pd.h as usize, (p1 - p0) as usize);
                let at = |c: usize, z: usize, y: usize, x: usize| -> f64 {
                    let (z, y, x) = (z.min(pz - 1), y.min(ph - 1), x.min(pw - 1));
                    $to(src[((c * pz + z) * ph + y) * pw + x])
                };
                let mut out: Vec<$t> =
                    Vec::with_capacity(ch * (z1 - z0) as usize * nd.h as usize * nd.w as usize);
                for c in 0..ch {
                    for z in 0..(z1 - z0) as usize {
                        for y in 0..nd.h as usize {
                            for x in 0..nd.w as usize {
                                let mut s = 0.0;
                                for (dz, dy, dx) in [
                                    (0, 0, 0),
                                    (0, 0, 1),
                                    (0, 1, 0),
                                    (0, 1, 1),
                                    (1, 0, 0),
                                    (1, 0, 1),
                                    (1, 1, 0),
                                    (1, 1, 1),
                                ] {
                                    s += at(c, 2 * z + dz, 2 * y + dy, 2 * x + dx);
                                }
                                out.push($from(s / 8.0));
                            }
                        }
                    }
                }
                store_slab(next, z0, z1, nd, ch, out)?;
                z0 = z1;
            }
        }};
    }
    match like {
        Samples::U8(_) => go!(u8, f64::from, |x: f64| x.round() as u8),
        Samples::I8(_) => go!(i8, f64::from, |x: f64| x.round() as i8),
        Samples::U16(_) => go!(u16, f64::from, |x: f64| x.round() as u16),
        Samples::I16(_) => go!(i16, f64::from, |x: f64| x.round() as i16),
        Samples::F16(_) => go!(half::f16, f64::from, half::f16::from_f64),
        Samples::F32(_) => go!(f32, f64::from, |x: f64| x as f32),
    }
    Ok(())
}

/// The image group: multiscales with each level's scale and translation
/// (level n's voxel is the mean of 2ⁿ voxels of level 0, so its centre
/// sits (2ⁿ − 1)/2 voxels in), and omero windows from each channel's range.
fn store_group(v: &Volume, levels: u32, dir: &Path) -> Result<(), ZarrError> {
    let g = &v.grid;
    let unit = v
        .metadata
        .iter()
        .find(|(k, _)| k == "space units")
        .and_then(|(_, u)| unit_name(u));
    let mut axes: Vec<Value> = ["z", "y", "x"]
        .iter()
        .map(|a| match unit {
            Some(u) => json!({"name": a, "type": "space", "unit": u}),
            None => json!({"name": a, "type": "space"}),
        })
        .collect();
    let ch = v.channels as usize;
    if ch > 1 {
        axes.insert(0, json!({"name": "c", "type": "channel"}));
    }
    let datasets: Vec<Value> = (0..levels)
        .map(|n| {
            let f = f64::from(1u32 << n);
            let mut scale: Vec<f64> = [2, 1, 0].iter().map(|&a| g.spacing[a] * f).collect();
            let mut tr: Vec<f64> = [2, 1, 0]
                .iter()
                .map(|&a| g.origin[a] + g.spacing[a] * (f - 1.0) / 2.0)
                .collect();
            if ch > 1 {
                scale.insert(0, 1.0);
                tr.insert(0, 0.0);
            }
            json!({"path": n.to_string(), "coordinateTransformations": [
                {"type": "scale", "scale": scale}, {"type": "translation", "translation": tr}]})
        })
        .collect();
    // Statistics are of normalized values for normalized integers; the
    // window is in stored values.
    let scale = match (v.normalized, v.data()) {
        (true, Samples::U8(_)) => 255.0,
        (true, Samples::U16(_)) => 65535.0,
        (true, Samples::I8(_)) => 127.0,
        (true, Samples::I16(_)) => 32767.0,
        _ => 1.0,
    };
    let stats = v.stats();
    let channels: Vec<Value> = (0..ch)
        .map(|c| {
            let (lo, hi) = stats
                .get(c)
                .filter(|s| s.min.is_finite() && s.max.is_finite())
                .map_or((0.0, 1.0), |s| (s.min * scale, s.max * scale));
            let colour = if ch == 1 {
                "FFFFFF"
            } else {
                ["FF0000", "00FF00", "0000FF", "FFFFFF"][c]
            };
            json!({"label": format!("channel {c}"), "color": colour, "active": true,
                   "window": {"start": lo, "end": hi, "min": lo, "max": hi}})
        })
        .collect();
    let attrs = json!({"ome": {"version": "0.5", "multiscales": [{"name": "volscope", "axes": axes, "datasets": datasets}],
        "omero": {"channels": channels}}});
    let meta = json!({"zarr_format": 3, "node_type": "group", "attributes": attrs});
    let text = serde_json::to_vec_pretty(&meta).map_err(|e| ZarrError::Store(e.to_string()))?;
    std::fs::write(dir.join("zarr.json"), text)
        .map_err(|e| ZarrError::Store(format!("{}: {e}", dir.display())))
}
