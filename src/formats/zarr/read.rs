//! One Zarr array read whole into values of its own element type, through
//! zarrs (every codec it knows, plus numcodecs' lz4 from [`super::lz4`]).
//! Shapes are checked against the memory cap before a chunk is fetched.

use super::ZarrError;
use crate::formats::scalar::Scalar;
use zarrs::array::chunk_cache::{ChunkCache, ChunkCacheDecodedLruSizeLimit};
use zarrs::array::data_type as dt;
use zarrs::array::{Array, ArraySubset};
use zarrs::storage::ReadableStorageTraits;

/// The element types volscope reads, by the name `info` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elem {
    Bool,
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F16,
    F32,
    F64,
}

impl Elem {
    /// Bytes per element.
    pub fn size(self) -> u64 {
        match self {
            Elem::Bool | Elem::U8 | Elem::I8 => 1,
            Elem::U16 | Elem::I16 | Elem::F16 => 2,
            Elem::U32 | Elem::I32 | Elem::F32 => 4,
            Elem::U64 | Elem::I64 | Elem::F64 => 8,
        }
    }
}

/// The element type of `array`, or why volscope cannot show it.
pub fn elem_of<S: ?Sized + ReadableStorageTraits + 'static>(
    array: &Array<S>,
) -> Result<Elem, ZarrError> {
    let d = array.data_type();
    let e = if d.is::<dt::BoolDataType>() {
        Elem::Bool
    } else if d.is::<dt::UInt8DataType>() {
        Elem::U8
    } else if d.is::<dt::Int8DataType>() {
        Elem::I8
    } else if d.is::<dt::UInt16DataType>() {
        Elem::U16
    } else if d.is::<dt::Int16DataType>() {
        Elem::I16
    } else if d.is::<dt::UInt32DataType>() {
        Elem::U32
    } else if d.is::<dt::Int32DataType>() {
        Elem::I32
    } else if d.is::<dt::UInt64DataType>() {
        Elem::U64
    } else if d.is::<dt::Int64DataType>() {
        Elem::I64
    } else if d.is::<dt::Float16DataType>() {
        Elem::F16
    } else if d.is::<dt::Float32DataType>() {
        Elem::F32
    } else if d.is::<dt::Float64DataType>() {
        Elem::F64
    } else if d.is_variable() {
        return Err(ZarrError::Unsupported(format!(
            "a Zarr array of variable-length {d} values (strings or bytes): volscope shows numbers"
        )));
    } else {
        return Err(ZarrError::Unsupported(format!(
            "a Zarr array of {d} values (volscope reads integers, floats and bool)"
        )));
    };
    Ok(e)
}

/// Elements of `shape`, saturating.
pub fn elements(shape: &[u64]) -> u64 {
    shape.iter().fold(1u64, |a, &n| a.saturating_mul(n))
}

/// The region `start..start+size` of `array` (C order, as stored), or the
/// whole array when `region` is None, within `max_bytes`.
pub fn read<S: ?Sized + ReadableStorageTraits + 'static>(
    array: &Array<S>,
    region: Option<&ArraySubset>,
    max_bytes: u64,
    what: &str,
) -> Result<Scalar, ZarrError> {
    let elem = elem_of(array)?;
    let all = array.subset_all();
    let subset = region.unwrap_or(&all);
    let shape = subset.shape().to_vec();
    let needed = elements(&shape).saturating_mul(elem.size());
    if needed > max_bytes || needed > usize::MAX as u64 / 2 {
        return Err(ZarrError::TooLarge {
            what: format!("{what} of shape {shape:?} ({elem:?})"),
            needed,
            cap: max_bytes,
        });
    }
    let err = |e: zarrs::array::ArrayError| ZarrError::Read(format!("{what}: {e}"));
    fetch_pool().install(|| retrieve(array, subset, elem, err))
}

/// Threads chunks are fetched on (at least).
const FETCH_THREADS: usize = 16;

/// Threads chunks are fetched and decoded on. zarrs runs one chunk per
/// rayon thread, so on the machine's own pool a 2-core machine would have
/// 2 requests in flight; over HTTP the wait is latency, not CPU, and 16
/// keep the store's own limit of requests in flight busy.
fn fetch_pool() -> &'static rayon::ThreadPool {
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        rayon::ThreadPoolBuilder::new()
            .num_threads(cores.max(FETCH_THREADS))
            .thread_name(|i| format!("volscope-zarr-{i}"))
            .build()
            .unwrap_or_else(|_| {
                rayon::ThreadPoolBuilder::new()
                    .build()
                    .expect("a thread pool")
            })
    })
}

/// Where subsets are read from: the array, or a chunk cache over it.
trait Source {
    fn get<T: zarrs::array::ElementOwned>(
        &self,
        subset: &ArraySubset,
    ) -> Result<Vec<T>, zarrs::array::ArrayError>;
}

impl<S: ?Sized + ReadableStorageTraits + 'static> Source for Array<S> {
    fn get<T: zarrs::array::ElementOwned>(
        &self,
        subset: &ArraySubset,
    ) -> Result<Vec<T>, zarrs::array::ArrayError> {
        self.retrieve_array_subset(subset)
    }
}

impl Source for ChunkCacheDecodedLruSizeLimit {
    fn get<T: zarrs::array::ElementOwned>(
        &self,
        subset: &ArraySubset,
    ) -> Result<Vec<T>, zarrs::array::ArrayError> {
        // As many chunks at once as the fetch pool has threads: over HTTP
        // the wait is latency, and zarrs' default is one per core.
        let options = zarrs::array::CodecOptions::default().with_concurrent_target(FETCH_THREADS);
        ChunkCache::retrieve_array_subset(self, subset, &options)
    }
}

/// [`read`] of a region through `cache`, which keeps the decoded chunks
/// of its array: bricks of a streamed view share chunks (a 64³ chunk holds
/// eight 32³ bricks and the aprons of their neighbours), and concurrent
/// reads of one chunk are fetched and decoded once.
pub fn read_cached(
    cache: &ChunkCacheDecodedLruSizeLimit,
    region: &ArraySubset,
    max_bytes: u64,
    what: &str,
) -> Result<Scalar, ZarrError> {
    let elem = elem_of(&*cache.array())?;
    let needed = elements(region.shape()).saturating_mul(elem.size());
    if needed > max_bytes || needed > usize::MAX as u64 / 2 {
        return Err(ZarrError::TooLarge {
            what: format!("{what} of shape {:?} ({elem:?})", region.shape()),
            needed,
            cap: max_bytes,
        });
    }
    let err = |e: zarrs::array::ArrayError| ZarrError::Read(format!("{what}: {e}"));
    fetch_pool().install(|| retrieve(cache, region, elem, err))
}

fn retrieve(
    array: &impl Source,
    subset: &ArraySubset,
    elem: Elem,
    err: impl Fn(zarrs::array::ArrayError) -> ZarrError,
) -> Result<Scalar, ZarrError> {
    Ok(match elem {
        Elem::Bool => Scalar::U8(
            array
                .get::<bool>(subset)
                .map_err(err)?
                .into_iter()
                .map(u8::from)
                .collect(),
        ),
        Elem::U8 => Scalar::U8(array.get(subset).map_err(err)?),
        Elem::I8 => Scalar::I8(array.get(subset).map_err(err)?),
        Elem::U16 => Scalar::U16(array.get(subset).map_err(err)?),
        Elem::I16 => Scalar::I16(array.get(subset).map_err(err)?),
        Elem::U32 => Scalar::U32(array.get(subset).map_err(err)?),
        Elem::I32 => Scalar::I32(array.get(subset).map_err(err)?),
        Elem::U64 => Scalar::U64(array.get(subset).map_err(err)?),
        Elem::I64 => Scalar::I64(array.get(subset).map_err(err)?),
        Elem::F16 => Scalar::F16(array.get(subset).map_err(err)?),
        Elem::F32 => Scalar::F32(array.get(subset).map_err(err)?),
        Elem::F64 => Scalar::F64(array.get(subset).map_err(err)?),
    })
}
