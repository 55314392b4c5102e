//! `render` of a Zarr store through the streamed brick pool: the coarsest
//! level is read whole for the first image, and then only the bricks of
//! finer levels the view needs, fetched as the frames ask for them.

use super::args::InputArgs;
use crate::formats::zarr;
use crate::volume::Volume;
use anyhow::{Context, Result};

/// The store's coarsest level with its levels attached
/// ([`Volume::streamed`]), when `input` is a multiscale Zarr store to
/// stream: one over HTTP(S), or any store with `--stream`. None for
/// everything else (loaded whole as before), and for a store whose
/// `--level` was chosen.
pub fn open(input: &InputArgs, force: bool) -> Result<Option<Volume>> {
    let name = input.file.to_string_lossy().to_string();
    let http = zarr::is_url(&name) && !name[..7].eq_ignore_ascii_case("file://");
    let store = http || zarr::store_dir_of(&input.file).is_some() || zarr::is_url(&name);
    if !store || !(http || force) || input.level > 0 {
        return Ok(None);
    }
    let opts = input.load_options()?;
    zarr::regions::open_streamed(&name, &opts).with_context(|| name.clone())
}
