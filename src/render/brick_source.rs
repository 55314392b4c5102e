//! Where a streamed pool's bricks come from: one interface
//! ([`BrickSource`]) through which the pool asks for the bricks of a
//! level and region and takes them as they arrive, so that the frame that
//! asks never waits for them.
//!
//! - [`MemoryBricks`]: levels in memory, and level 0 read from the shared
//!   volume (its samples in memory or a mapped file) and encoded as the
//!   brick is asked for. It answers at once.
//! - [`RegionBricks`]: any [`RegionReader`] (a local Zarr store, one over
//!   HTTP), read on worker threads. The queue is always what the latest
//!   frame still misses, most wanted first: a brick the view no longer
//!   wants is never fetched.
//!
//! A brick is the texels the pool's slot holds: B³ of its level plus the
//! one-texel apron on the high side, clamped at the level's edge.

use super::residency::BrickTree;
use super::texels::TexelEncoder;
use crate::volume::regions::RegionReader;
use crate::volume::{Samples, Volume};
use std::collections::{HashSet, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// What a source has done, for the progress a viewer shows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SourceProgress {
    /// Bricks asked for and not yet arrived.
    pub in_flight: usize,
    /// Bricks that arrived.
    pub arrived: u64,
    /// Bricks that could not be read.
    pub failed: u64,
    /// Bytes fetched from the store.
    pub bytes: u64,
}

/// A brick that arrived: its node in the tree and its texels, or why it
/// could not be read.
pub type Arrival = (usize, Result<Vec<u8>, String>);

/// The bricks of a streamed volume, asked for by node of a [`BrickTree`].
pub trait BrickSource: Send + Sync + std::fmt::Debug {
    /// Ask for `nodes`, most wanted first, in place of what was asked
    /// before and has not started: the queue becomes this list.
    fn want(&self, tree: &BrickTree, nodes: &[usize]);

    /// The bricks that arrived since the last call.
    fn take(&self) -> Vec<Arrival>;

    /// Wait until a brick arrives or `timeout` passes; false on timeout
    /// or when nothing is in flight.
    fn wait(&self, timeout: Duration) -> bool;

    /// Progress so far.
    fn progress(&self) -> SourceProgress;

    /// Wait until every brick asked for has arrived or `timeout` passes;
    /// false on timeout. A still waits so, and draws once, instead of
    /// drawing a frame per handful of bricks.
    fn wait_idle(&self, _timeout: Duration) -> bool {
        true
    }

    /// Whether the source answers at once (memory, a mapped file): the
    /// pool then reads each brick through [`Self::read_now`] as it loads
    /// it, and nothing is staged.
    fn immediate(&self) -> bool {
        false
    }

    /// For an [`Self::immediate`] source: the texels of `node` into `out`.
    fn read_now(&self, _tree: &BrickTree, _node: usize, _out: &mut Vec<u8>) -> bool {
        false
    }
}

/// Gather brick `c` of a `d`-sized level from `texel_at(first, run, dst)`,
/// which writes `run` texels starting at voxel `first` of the level into
/// `dst`: B³ owned texels and the clamped apron, (B + 1)³ in all.
fn gather(
    d: [usize; 3],
    start: [usize; 3],
    e: usize,
    tb: usize,
    out: &mut Vec<u8>,
    mut texel_at: impl FnMut(usize, usize, &mut [u8]),
) {
    out.clear();
    out.resize(e * e * e * tb, 0);
    let run = e.min(d[0] - start[0]);
    for z in 0..e {
        let sz = (start[2] + z).min(d[2] - 1);
        for y in 0..e {
            let sy = (start[1] + y).min(d[1] - 1);
            let dst_row = (z * e + y) * e * tb;
            let first = (sz * d[1] + sy) * d[0] + start[0];
            texel_at(first, run, &mut out[dst_row..dst_row + run * tb]);
            // Past the level's edge: the edge texel again (clamp).
            for x in run..e {
                let (a, b) = (dst_row + (run - 1) * tb, dst_row + x * tb);
                out.copy_within(a..a + tb, b);
            }
        }
    }
}

/// Levels in memory: the CPU mip levels, and level 0 either among them or
/// read from the shared volume through its encoder.
#[derive(Debug)]
pub struct MemoryBricks {
    levels: Arc<Vec<Vec<u8>>>,
    level0: Option<(Arc<Volume>, TexelEncoder)>,
    texel_bytes: usize,
    ready: Mutex<Vec<Arrival>>,
    arrived: AtomicU64,
}

impl MemoryBricks {
    /// `levels` are texel bytes, level 0 first, x fastest; with `level0`,
    /// level 0 comes from that volume's samples through its encoder.
    pub fn new(
        levels: Arc<Vec<Vec<u8>>>,
        level0: Option<(Arc<Volume>, TexelEncoder)>,
        texel_bytes: usize,
    ) -> Self {
        Self {
            levels,
            level0,
            texel_bytes,
            ready: Mutex::new(Vec::new()),
            arrived: AtomicU64::new(0),
        }
    }

    /// The texels of `node` into `out`.
    pub fn read(&self, tree: &BrickTree, node: usize, out: &mut Vec<u8>) {
        let (l, c) = tree.locate(node);
        let lv = tree.levels[l];
        let b = tree.brick as usize;
        let tb = self.texel_bytes;
        let d = lv.dims.map(|n| n as usize);
        let start = c.map(|v| v as usize * b);
        match (&self.level0, l) {
            (Some((v, te)), 0) => gather(d, start, b + 1, tb, out, |first, run, dst| {
                te.encode_run(&v.levels[0], first, run, dst);
            }),
            _ => {
                let data = &self.levels[l];
                gather(d, start, b + 1, tb, out, |first, run, dst| {
                    if let Some(src) = data.get(first * tb..(first + run) * tb) {
                        dst.copy_from_slice(src);
                    }
                })
            }
        }
    }
}

impl BrickSource for MemoryBricks {
    fn immediate(&self) -> bool {
        true
    }

    fn read_now(&self, tree: &BrickTree, node: usize, out: &mut Vec<u8>) -> bool {
        self.read(tree, node, out);
        true
    }

    fn want(&self, tree: &BrickTree, nodes: &[usize]) {
        let mut ready = self.ready.lock().unwrap_or_else(|p| p.into_inner());
        for &n in nodes {
            let mut t = Vec::new();
            self.read(tree, n, &mut t);
            ready.push((n, Ok(t)));
        }
        self.arrived
            .fetch_add(nodes.len() as u64, Ordering::Relaxed);
    }

    fn take(&self) -> Vec<Arrival> {
        std::mem::take(&mut *self.ready.lock().unwrap_or_else(|p| p.into_inner()))
    }

    fn wait(&self, _: Duration) -> bool {
        !self
            .ready
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_empty()
    }

    fn progress(&self) -> SourceProgress {
        SourceProgress {
            arrived: self.arrived.load(Ordering::Relaxed),
            ..Default::default()
        }
    }
}

/// What the workers of a [`RegionBricks`] share.
#[derive(Default)]
struct Queue {
    /// Bricks to read, most wanted first: node, level, brick.
    todo: VecDeque<(usize, usize, [u32; 3])>,
    /// Being read now.
    busy: HashSet<usize>,
    /// Read, not yet taken.
    done: Vec<Arrival>,
    arrived: u64,
    failed: u64,
}

struct Shared {
    reader: Arc<dyn RegionReader>,
    encoder: TexelEncoder,
    brick: u32,
    queue: Mutex<Queue>,
    /// Signalled when work is queued (workers) or a brick is done (waiters).
    work: Condvar,
    done: Condvar,
    stop: AtomicBool,
}

/// Bricks read from a [`RegionReader`] on worker threads.
pub struct RegionBricks {
    shared: Arc<Shared>,
    workers: Vec<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for RegionBricks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RegionBricks")
            .field("reader", &self.shared.reader.name())
            .field("workers", &self.workers.len())
            .finish()
    }
}

/// Bricks read at once. Each worker reads one region, a few chunk or
/// shard-range requests; neighbouring bricks, which the queue holds next
/// to each other, share chunks (eight 32³ bricks to a 64³ chunk) and wait
/// for the same fetch, so it takes several times the store's 8 requests
/// in flight to keep them all busy.
const WORKERS: usize = 32;

impl RegionBricks {
    /// Read bricks of `brick`³ (and the apron) from `reader`, encoded by
    /// `encoder` (the one the volume's texture was made with).
    pub fn new(reader: Arc<dyn RegionReader>, encoder: TexelEncoder, brick: u32) -> Self {
        let shared = Arc::new(Shared {
            reader,
            encoder,
            brick,
            queue: Mutex::new(Queue::default()),
            work: Condvar::new(),
            done: Condvar::new(),
            stop: AtomicBool::new(false),
        });
        let workers = (0..WORKERS)
            .filter_map(|i| {
                let s = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("volscope-bricks-{i}"))
                    .spawn(move || work(&s))
                    .ok()
            })
            .collect();
        Self { shared, workers }
    }
}

fn work(s: &Shared) {
    loop {
        let job = {
            let mut q = s.queue.lock().unwrap_or_else(|p| p.into_inner());
            loop {
                if s.stop.load(Ordering::Relaxed) {
                    return;
                }
                if let Some(j) = q.todo.pop_front() {
                    q.busy.insert(j.0);
                    break j;
                }
                q = s.work.wait(q).unwrap_or_else(|p| p.into_inner());
            }
        };
        let (node, level, c) = job;
        let got = read_brick(s, level, c);
        let mut q = s.queue.lock().unwrap_or_else(|p| p.into_inner());
        q.busy.remove(&node);
        match &got {
            Ok(_) => q.arrived += 1,
            Err(_) => q.failed += 1,
        }
        q.done.push((node, got));
        s.done.notify_all();
    }
}

/// Brick `c` of `level`: its region with the apron, read and encoded.
fn read_brick(s: &Shared, level: usize, c: [u32; 3]) -> Result<Vec<u8>, String> {
    let d = *s
        .reader
        .levels()
        .get(level)
        .ok_or_else(|| format!("no level {level}"))?;
    let b = s.brick;
    let lo = [0, 1, 2].map(|a| (c[a] * b).min(d[a].saturating_sub(1)));
    let size = [0, 1, 2].map(|a| (b + 1).min(d[a] - lo[a]));
    let samples: Samples = s.reader.read(level, lo, size)?;
    let n = size.iter().map(|&v| v as usize).product::<usize>();
    if samples.len() != n * s.encoder.src_ch {
        return Err(format!(
            "level {level} region at {lo:?} of {size:?} came back with {} samples, not {}",
            samples.len(),
            n * s.encoder.src_ch
        ));
    }
    let (tb, e) = (s.encoder.texel_bytes(), (b + 1) as usize);
    let mut out = Vec::new();
    let sz = size.map(|v| v as usize);
    gather(sz, [0; 3], e, tb, &mut out, |first, run, dst| {
        s.encoder.encode_run(&samples, first, run, dst);
    });
    Ok(out)
}

/// Bricks the workers start together should need different chunks: the
/// queue holds neighbours side by side (most wanted first), and
/// neighbours share chunks, so the workers would all wait on one fetch.
/// Within each run of 64, bricks of even and odd coordinates are taken in
/// turn (eight classes, each brick two bricks from the next of its class),
/// which keeps the order of the runs, coarse first.
fn spread(todo: &mut [(usize, usize, [u32; 3])]) {
    for run in todo.chunks_mut(64) {
        run.sort_by_key(|&(_, l, c)| (l, c[0] & 1, c[1] & 1, c[2] & 1));
    }
}

impl BrickSource for RegionBricks {
    fn want(&self, tree: &BrickTree, nodes: &[usize]) {
        let mut q = self.shared.queue.lock().unwrap_or_else(|p| p.into_inner());
        let waiting: HashSet<usize> = q.done.iter().map(|a| a.0).collect();
        q.todo.clear();
        for &n in nodes {
            if q.busy.contains(&n) || waiting.contains(&n) {
                continue;
            }
            let (l, c) = tree.locate(n);
            q.todo.push_back((n, l, c));
        }
        spread(q.todo.make_contiguous());
        self.shared.work.notify_all();
    }

    fn take(&self) -> Vec<Arrival> {
        std::mem::take(
            &mut self
                .shared
                .queue
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .done,
        )
    }

    fn wait(&self, timeout: Duration) -> bool {
        let q = self.shared.queue.lock().unwrap_or_else(|p| p.into_inner());
        if !q.done.is_empty() {
            return true;
        }
        if q.busy.is_empty() && q.todo.is_empty() {
            return false;
        }
        let (q, _) = self
            .shared
            .done
            .wait_timeout_while(q, timeout, |q| q.done.is_empty())
            .unwrap_or_else(|p| p.into_inner());
        !q.done.is_empty()
    }

    fn wait_idle(&self, timeout: Duration) -> bool {
        let q = self.shared.queue.lock().unwrap_or_else(|p| p.into_inner());
        let (q, _) = self
            .shared
            .done
            .wait_timeout_while(q, timeout, |q| !(q.busy.is_empty() && q.todo.is_empty()))
            .unwrap_or_else(|p| p.into_inner());
        q.busy.is_empty() && q.todo.is_empty()
    }

    fn progress(&self) -> SourceProgress {
        let q = self.shared.queue.lock().unwrap_or_else(|p| p.into_inner());
        SourceProgress {
            in_flight: q.busy.len() + q.todo.len(),
            arrived: q.arrived,
            failed: q.failed,
            bytes: self.shared.reader.bytes_fetched(),
        }
    }
}

impl Drop for RegionBricks {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        {
            let mut q = self.shared.queue.lock().unwrap_or_else(|p| p.into_inner());
            q.todo.clear();
        }
        self.shared.work.notify_all();
        // Workers mid-read finish their region and exit; they are not
        // joined, so dropping a volume whose server hangs does not hang.
        self.workers.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::texels::Enc;
    use crate::volume::Buf;

    /// Levels held in memory, read a region at a time: the reader a store
    /// would be, with a region that fails on demand.
    struct Levels {
        dims: Vec<[u32; 3]>,
        data: Vec<Vec<u16>>,
        fail_at: Option<(usize, [u32; 3])>,
        delay: Duration,
    }

    impl RegionReader for Levels {
        fn levels(&self) -> &[[u32; 3]] {
            &self.dims
        }
        fn read(&self, level: usize, lo: [u32; 3], size: [u32; 3]) -> Result<Samples, String> {
            std::thread::sleep(self.delay);
            if self.fail_at == Some((level, lo)) {
                return Err(format!("chunk of level {level} at {lo:?}: HTTP 500"));
            }
            let d = self.dims[level];
            let mut out = Vec::new();
            for z in lo[2]..lo[2] + size[2] {
                for y in lo[1]..lo[1] + size[1] {
                    for x in lo[0]..lo[0] + size[0] {
                        out.push(self.data[level][((z * d[1] + y) * d[0] + x) as usize]);
                    }
                }
            }
            Ok(Samples::U16(Buf::from(out)))
        }
        fn name(&self) -> String {
            "levels in memory".into()
        }
    }

    fn levels(fail_at: Option<(usize, [u32; 3])>) -> Levels {
        // An xy-only pyramid with odd sizes.
        let dims = vec![[21, 13, 9], [10, 6, 9], [5, 3, 9]];
        let data = dims
            .iter()
            .enumerate()
            .map(|(l, d)| {
                (0..d[0] * d[1] * d[2])
                    .map(|i| (i * 37 + l as u32 * 1000) as u16)
                    .collect()
            })
            .collect();
        Levels {
            dims,
            data,
            fail_at,
            delay: Duration::ZERO,
        }
    }

    fn encoder() -> TexelEncoder {
        TexelEncoder {
            enc: Enc::Unorm16,
            tex_ch: 1,
            src_ch: 1,
            premultiply: false,
            normalized: true,
            srgb: false,
            identity: true,
        }
    }

    /// Wait for `n` arrivals.
    fn collect(src: &RegionBricks, n: usize) -> Vec<Arrival> {
        let mut got = Vec::new();
        while got.len() < n {
            assert!(src.wait(Duration::from_secs(20)), "no brick in 20 s");
            got.extend(src.take());
        }
        got
    }

    #[test]
    fn bricks_read_region_by_region_are_the_bricks_of_the_levels_in_memory() {
        let lv = levels(None);
        let tree = BrickTree::new(&lv.dims, 4, 0);
        let bytes: Vec<Vec<u8>> = lv
            .data
            .iter()
            .map(|d| d.iter().flat_map(|v| v.to_le_bytes()).collect())
            .collect();
        let memory = MemoryBricks::new(Arc::new(bytes), None, 2);
        let regions = RegionBricks::new(Arc::new(lv), encoder(), 4);
        let all: Vec<usize> = (0..tree.count()).collect();
        regions.want(&tree, &all);
        let got = collect(&regions, all.len());
        assert_eq!(got.len(), tree.count());
        for (node, texels) in got {
            let mut want = Vec::new();
            memory.read(&tree, node, &mut want);
            assert_eq!(
                texels.unwrap(),
                want,
                "brick {node} ({:?})",
                tree.locate(node)
            );
        }
        let p = regions.progress();
        assert_eq!(
            (p.arrived, p.failed, p.in_flight),
            (tree.count() as u64, 0, 0)
        );
        // The apron of a brick at the level's high edge repeats the edge
        // texel: brick (5, 3, 2) of level 0 owns x 20 only.
        let mut t = Vec::new();
        memory.read(&tree, tree.node(0, [5, 3, 2]), &mut t);
        let at = |x: usize| u16::from_le_bytes([t[2 * x], t[2 * x + 1]]);
        assert!((1..5).all(|x| at(x) == at(0)));
    }

    #[test]
    fn a_brick_that_cannot_be_read_arrives_as_its_error_and_the_others_still_come() {
        let tree = BrickTree::new(&levels(None).dims, 4, 0);
        let src = RegionBricks::new(Arc::new(levels(Some((0, [4, 0, 0])))), encoder(), 4);
        let wanted = [
            tree.node(0, [0, 0, 0]),
            tree.node(0, [1, 0, 0]),
            tree.node(1, [0, 0, 0]),
        ];
        src.want(&tree, &wanted);
        let got = collect(&src, 3);
        let bad: Vec<&Arrival> = got.iter().filter(|a| a.1.is_err()).collect();
        assert_eq!(bad.len(), 1);
        assert_eq!(bad[0].0, tree.node(0, [1, 0, 0]));
        assert!(bad[0].1.as_ref().unwrap_err().contains("HTTP 500"));
        assert_eq!(src.progress().failed, 1);
    }

    #[test]
    fn a_new_want_replaces_the_queue_and_nothing_in_flight_means_no_wait() {
        let tree = BrickTree::new(&levels(None).dims, 4, 0);
        // Slow reads, as over a network, so the second want comes while
        // the first is still queued.
        let slow = Levels {
            delay: Duration::from_millis(50),
            ..levels(None)
        };
        let src = RegionBricks::new(Arc::new(slow), encoder(), 4);
        assert!(
            !src.wait(Duration::from_millis(1)),
            "nothing asked, nothing to wait for"
        );
        src.want(&tree, &(0..tree.count()).collect::<Vec<_>>());
        // The view moved: only two bricks are wanted now.
        src.want(&tree, &[0, 1]);
        let mut got = Vec::new();
        while src.wait(Duration::from_secs(20)) {
            got.extend(src.take());
        }
        // Those two, and whatever had already started when the want changed.
        assert!(got.iter().any(|a| a.0 == 0) && got.iter().any(|a| a.0 == 1));
        assert!(got.len() <= 2 + WORKERS, "{} arrived", got.len());
    }
}
