//! The archive header of a `.vdb` file and its grid descriptors (`Archive::readHeader`,
//! `GridDescriptor::read`): format version, file metadata, and where each grid's sections lie.
//!
//! Offsets read here are checked to lie in order inside the file before any is followed.

use super::bytes::Reader;
use super::meta::read_meta;
use super::parse::VdbError;

/// The oldest file format read: per-node metadata bytes and per-grid compression.
const MIN_VERSION: u32 = 222;
/// The newest file format known (OpenVDB 6 onward).
const MAX_VERSION: u32 = 224;

/// The archive header and grid descriptors.
pub(super) struct Header {
    pub version: u32,
    pub library: (u32, u32),
    pub metadata: Vec<(String, String)>,
    pub grids: Vec<Descriptor>,
}

impl Header {
    pub(super) fn version_text(&self) -> String {
        format!("{}.{}/{}", self.library.0, self.library.1, self.version)
    }
}

/// One grid descriptor: names, type and the three section offsets.
pub(super) struct Descriptor {
    pub unique_name: String,
    pub tree_type: String,
    pub half: bool,
    pub instance_parent: String,
    pub grid_pos: u64,
    pub block_pos: u64,
}

pub(super) fn read_header(bytes: &[u8]) -> Result<Header, VdbError> {
    let mut r = Reader::at(bytes, 0, "header")?;
    if r.take(8, "magic number").ok() != Some(&[0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0][..]) {
        return Err(VdbError::Invalid(
            "not an OpenVDB file (bad magic number)".into(),
        ));
    }
    let version = r.u32("file version")?;
    if version < MIN_VERSION {
        return Err(VdbError::Unsupported(format!(
            "file format version {version} predates {MIN_VERSION}, the oldest this reader reads"
        )));
    }
    if version > MAX_VERSION {
        return Err(VdbError::Unsupported(format!(
            "file format version {version} is newer than {MAX_VERSION}"
        )));
    }
    let library = (r.u32("library version")?, r.u32("library version")?);
    let has_offsets = r.u8("grid offset flag")? != 0;
    r.skip(36, "file UUID")?;
    let metadata = read_meta(&mut r)?;
    let count = r.i32("grid count")?;
    if !has_offsets {
        return Err(VdbError::Unsupported(
            "grids written without offsets (a streamed archive)".into(),
        ));
    }
    let count = usize::try_from(count)
        .map_err(|_| VdbError::Invalid(format!("negative grid count {count}")))?;
    let mut grids = Vec::new();
    for _ in 0..count {
        let unique_name = r.string("grid name")?;
        let mut tree_type = r.string("grid type")?;
        let half = tree_type.ends_with("_HalfFloat");
        if half {
            tree_type.truncate(tree_type.len() - "_HalfFloat".len());
        }
        let instance_parent = r.string("instance parent")?;
        let pos = [0; 3].map(|_| r.i64("grid offsets"));
        let [grid_pos, block_pos, end_pos] =
            pos.map(|p| p.ok().and_then(|v| u64::try_from(v).ok()));
        let (Some(grid_pos), Some(block_pos), Some(end_pos)) = (grid_pos, block_pos, end_pos)
        else {
            return Err(VdbError::Invalid(
                "grid descriptor offsets are cut or negative".into(),
            ));
        };
        let here = r.pos() as u64;
        // An instance has no buffers of its own, and OpenVDB writes its block offset as 0.
        let blocks_in_order =
            !instance_parent.is_empty() || (grid_pos <= block_pos && block_pos <= end_pos);
        if !(here <= grid_pos && grid_pos <= end_pos && blocks_in_order)
            || end_pos > bytes.len() as u64
        {
            return Err(VdbError::Invalid(format!(
                "grid {unique_name:?} offsets {grid_pos}/{block_pos}/{end_pos} are out of order \
                 or past the {}-byte file",
                bytes.len()
            )));
        }
        grids.push(Descriptor {
            unique_name,
            tree_type,
            half,
            instance_parent,
            grid_pos,
            block_pos,
        });
        r = Reader::at(bytes, end_pos, "next grid descriptor")?;
    }
    Ok(Header {
        version,
        library,
        metadata,
        grids,
    })
}
