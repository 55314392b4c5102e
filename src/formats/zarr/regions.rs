//! A Zarr array or OME-NGFF multiscale read region by region, for the
//! streamed brick pool ([`crate::volume::regions::RegionReader`]): every
//! level of the multiscale (any factors between them), each brick one
//! subset read, which zarrs turns into the chunks it touches, or byte
//! ranges of the shards holding them.

use super::image::{join, role_names};
use super::node::{self, Kind};
use super::read;
use super::{http, ngff, open, roles_of};
use crate::formats::axes::{FramePick, Plan, Role};
use crate::formats::{FormatError, LoadOptions, Result};
use crate::volume::regions::RegionReader;
use crate::volume::{Dims, Grid, Samples};
use std::sync::Arc;
use zarrs::array::chunk_cache::{ChunkCache, ChunkCacheDecodedLruSizeLimit};
use zarrs::array::ArraySubset;
use zarrs::storage::ReadableStorage;

/// Decoded chunk bytes kept per level: 128 MiB holds 256 chunks of 64³
/// u16, the chunks under a view's band of bricks.
const CHUNK_CACHE_BYTES: u64 = 128 << 20;

/// The levels of one image of a store, read a region at a time.
pub struct ZarrRegions {
    grid0: Grid,
    name: String,
    /// Each level's decoded chunks, kept for the bricks that share them.
    caches: Vec<ChunkCacheDecodedLruSizeLimit>,
    roles: Vec<Role>,
    levels: Vec<[u32; 3]>,
    frame: usize,
    component: usize,
    max_bytes: u64,
    http: Option<Arc<http::HttpStore>>,
}

impl ZarrRegions {
    /// The image at the root of `store` (an array, an OME-NGFF image or
    /// the first image of a bioformats2raw layout); `http` is the store
    /// when it is one, for the bytes fetched.
    pub fn open(
        store: &ReadableStorage,
        name: &str,
        opts: &LoadOptions,
        http: Option<Arc<http::HttpStore>>,
    ) -> Result<Self> {
        let (paths, names, ms) = image_levels(store)?;
        let mut notes = Vec::new();
        let arrays = paths
            .iter()
            .map(|p| open::array(store, p, &mut notes).map_err(FormatError::from))
            .collect::<Result<Vec<_>>>()?;
        let shape0 = arrays[0].shape().to_vec();
        let roles = roles_of(&shape0, Some(&names[..]).filter(|n| !n.is_empty()))?;
        let mut levels = Vec::new();
        let mut frames = 1;
        for (a, p) in arrays.iter().zip(&paths) {
            if a.shape().len() != roles.len() {
                return Err(FormatError::invalid(format!(
                    "level {p} has {} axes, level 0 {}",
                    a.shape().len(),
                    roles.len()
                )));
            }
            read::elem_of(a)?;
            let plan = Plan::new(a.shape(), &roles)?;
            frames = frames.max(plan.frames);
            levels.push(plan.dims);
        }
        let d0 = Dims::new(levels[0][0], levels[0][1], levels[0][2]);
        let grid0 = match &ms {
            Some(ms) => super::image::grid_of(ms, 0, d0, &names, &mut notes),
            None => Grid::unit(d0),
        };
        let caches = arrays
            .into_iter()
            .map(|a| ChunkCacheDecodedLruSizeLimit::new(Arc::new(a), CHUNK_CACHE_BYTES))
            .collect();
        Ok(Self {
            grid0,
            name: name.to_string(),
            caches,
            roles,
            levels,
            frame: opts.frame.min(frames.saturating_sub(1)),
            component: opts.component,
            max_bytes: opts.max_bytes,
            http,
        })
    }
}

impl ZarrRegions {
    /// Level 0's placement at `dims` voxels: the same box in the world,
    /// each voxel `d0 / dims` of level 0's wide, for the coarse level that
    /// stands for the whole volume while its bricks stream (so that the
    /// camera, the probe and the box are level 0's).
    pub fn grid_for(&self, dims: Dims) -> Grid {
        let g = &self.grid0;
        let (d0, d) = (g.dims.to_array(), dims.to_array());
        let f = [0, 1, 2].map(|a| d0[a] as f64 / d[a].max(1) as f64);
        let mut out = *g;
        out.dims = dims;
        out.spacing = [0, 1, 2].map(|a| g.spacing[a] * f[a]);
        // Voxel centres move so the box's corner stays where it was.
        let centre = [0, 1, 2].map(|a| 0.5 * (f[a] - 1.0));
        out.origin = g.world_from_voxel(centre);
        out
    }

    /// Level 0's placement.
    pub fn level0_grid(&self) -> &Grid {
        &self.grid0
    }

    /// Levels, level 0 first.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }
}

/// The level paths of the image at the root of `store` and its axis
/// names (empty when the axes are placed by position).
fn image_levels(
    store: &ReadableStorage,
) -> Result<(Vec<String>, Vec<String>, Option<ngff::Multiscale>)> {
    let mut path = String::new();
    for _ in 0..2 {
        let Some(n) = node::at(store, &path)? else {
            return Err(FormatError::invalid(format!(
                "no zarr.json, .zarray or .zgroup at {:?} of the store",
                if path.is_empty() { "/" } else { &path }
            )));
        };
        if n.kind == Kind::Array {
            let a = open::array(store, &path, &mut Vec::new())?;
            let names = super::dimension_names(&a);
            return Ok((vec![format!("/{path}")], names, None));
        }
        match ngff::parse_attributes(&n.attrs, n.format)
            .map_err(|e| FormatError::invalid(format!("OME-NGFF metadata: {e}")))?
        {
            ngff::Node::Image(img) => {
                let mut ms =
                    img.multiscales.into_iter().next().ok_or_else(|| {
                        FormatError::invalid("the image's multiscales list is empty")
                    })?;
                let paths: Vec<String> = ms
                    .levels
                    .iter()
                    .map(|l| join(&format!("/{path}"), &l.path))
                    .collect();
                let first = paths
                    .first()
                    .ok_or_else(|| FormatError::invalid("the multiscale lists no datasets"))?;
                let ndim = open::array(store, first, &mut Vec::new())?.shape().len();
                ms.resolve_ndim(ndim)
                    .map_err(|e| FormatError::invalid(e.to_string()))?;
                let names = role_names(&ms)?;
                return Ok((paths, names, Some(ms)));
            }
            ngff::Node::Bioformats2Raw { series, .. } => {
                let s = super::image::series(store, &path, series)?;
                path = s
                    .first()
                    .ok_or_else(|| FormatError::invalid("a bioformats2raw layout with no images"))?
                    .trim_matches('/')
                    .to_string();
            }
            _ => {
                return Err(FormatError::Unsupported(
                    "a Zarr group that is not an OME-NGFF image".into(),
                ))
            }
        }
    }
    Err(FormatError::invalid(
        "a bioformats2raw series that is not an image",
    ))
}

impl RegionReader for ZarrRegions {
    fn levels(&self) -> &[[u32; 3]] {
        &self.levels
    }

    fn read(
        &self,
        level: usize,
        lo: [u32; 3],
        size: [u32; 3],
    ) -> std::result::Result<Samples, String> {
        let cache = self
            .caches
            .get(level)
            .ok_or_else(|| format!("{}: no level {level}", self.name))?;
        let a = ChunkCache::array(cache);
        let shape = a.shape();
        let ranges: Vec<std::ops::Range<u64>> = self
            .roles
            .iter()
            .zip(shape)
            .map(|(r, &n)| match r {
                Role::Space(k) => lo[*k] as u64..(lo[*k] as u64 + size[*k] as u64).min(n),
                Role::Channel => 0..n,
                Role::Time => self.frame as u64..self.frame as u64 + 1,
            })
            .collect();
        let subset = ArraySubset::new_with_ranges(&ranges);
        let what = format!(
            "{} level {level}, voxels {lo:?} + {size:?} ({})",
            self.name,
            a.path()
        );
        let values =
            read::read_cached(cache, &subset, self.max_bytes, &what).map_err(|e| e.to_string())?;
        let plan = Plan::new(subset.shape(), &self.roles).map_err(|e| e.to_string())?;
        let (samples, _) = values.to_samples(&FramePick {
            plan: &plan,
            t: 0,
            one: self.component,
        });
        Ok(samples)
    }

    fn bytes_fetched(&self) -> u64 {
        self.http.as_ref().map_or(0, |h| h.stats().bytes_fetched)
    }

    fn name(&self) -> String {
        self.name.clone()
    }
}

/// The region reader of the store at `name`: a folder, a `file://` URL or
/// an `http(s)://` one (through the same store the loads of that URL
/// use, so what they fetched is in its cache).
pub fn open(name: &str, opts: &LoadOptions) -> Result<ZarrRegions> {
    if super::is_url(name) && !name[..7].eq_ignore_ascii_case("file://") {
        let h = super::http_store(name.trim_end_matches('/'), opts)?;
        let store: ReadableStorage = h.clone();
        return ZarrRegions::open(&store, name, opts, Some(h));
    }
    let path = std::path::PathBuf::from(if super::is_url(name) {
        &name[7..]
    } else {
        name
    });
    let dir = super::store_dir_of(&path)
        .ok_or_else(|| FormatError::invalid(format!("{name} is not a Zarr store")))?;
    let fs = zarrs::filesystem::FilesystemStore::new(dir)
        .map_err(|e| FormatError::Io(std::io::Error::other(e.to_string())))?;
    let store: ReadableStorage = Arc::new(fs);
    ZarrRegions::open(&store, name, opts, None)
}

/// The coarsest level of the multiscale store `name`, loaded whole, with
/// the store's levels attached to stream the rest from
/// ([`crate::volume::Volume::streamed`]); None for a store of one level.
pub fn open_streamed(name: &str, opts: &LoadOptions) -> Result<Option<crate::volume::Volume>> {
    let regions = open(name, opts)?;
    if regions.level_count() < 2 {
        return Ok(None);
    }
    let mut o = opts.clone();
    o.level = usize::MAX;
    let mut coarse = if super::is_url(name) {
        super::load_url(name, &o)?
    } else {
        let path = std::path::Path::new(name);
        let dir = super::store_dir_of(path)
            .ok_or_else(|| FormatError::invalid(format!("{name} is not a Zarr store")))?;
        super::load_dir(dir, &o)?
    };
    coarse.grid = regions.grid_for(coarse.grid.dims);
    let level0 = *regions.level0_grid();
    coarse.metadata.push((
        "streamed".into(),
        format!(
            "level 0 is {}; the 3D view fetches its bricks as it needs them, the rest shows level {} ({})",
            level0.dims,
            regions.level_count() - 1,
            coarse.grid.dims
        ),
    ));
    coarse.streamed = Some(crate::volume::regions::Streamed {
        reader: Arc::new(regions),
        level0,
    });
    Ok(Some(coarse))
}
