//! Surviving a mapped file that shrinks while it is read.
//!
//! When another program truncates a file that [`super::map_file`] has
//! mapped, reading the pages past the new end raises SIGBUS, which kills the
//! process. A handler installed with the first map catches a SIGBUS whose
//! address lies in one of our maps, replaces the rest of that map with
//! zero-filled anonymous pages (so the read goes on and returns zeros), and
//! counts the event. [`super::super::load`] compares [`faults`] before and
//! after a load and fails the load when it moved. A SIGBUS anywhere else is
//! handed to the handler that was there before (the default kills, as ever).
//!
//! Maps are kept in a fixed table that the handler reads with atomics only;
//! when it is full, files are read instead of mapped.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering::SeqCst};
use std::sync::OnceLock;

/// Maps watched at once.
const SLOTS: usize = 64;
/// Marks a slot being filled or emptied (no real map starts at 1).
const BUSY: usize = 1;

static STARTS: [AtomicUsize; SLOTS] = [const { AtomicUsize::new(0) }; SLOTS];
static ENDS: [AtomicUsize; SLOTS] = [const { AtomicUsize::new(0) }; SLOTS];
static FAULTS: AtomicU64 = AtomicU64::new(0);
static PAGE: AtomicUsize = AtomicUsize::new(4096);
/// The SIGBUS action before ours; `None` when ours could not be installed.
static PREVIOUS: OnceLock<Option<libc::sigaction>> = OnceLock::new();

/// Shrunken maps caught so far, in this process.
pub fn faults() -> u64 {
    FAULTS.load(SeqCst)
}

/// A watched map; dropping it stops the watch (drop it before unmapping).
#[derive(Debug)]
pub struct Watch(usize);

impl Drop for Watch {
    fn drop(&mut self) {
        STARTS[self.0].store(BUSY, SeqCst);
        ENDS[self.0].store(0, SeqCst);
        STARTS[self.0].store(0, SeqCst);
    }
}

/// Watch the map of `len` bytes at `start`. `None` when no handler could be
/// installed or every slot is taken: the caller should not map then.
pub fn watch(start: *const u8, len: usize) -> Option<Watch> {
    if PREVIOUS.get_or_init(install).is_none() {
        return None;
    }
    let start = start as usize;
    let page = PAGE.load(SeqCst);
    let end = start.checked_add(len)?.checked_next_multiple_of(page)?;
    if start <= BUSY {
        return None;
    }
    for i in 0..SLOTS {
        if STARTS[i].compare_exchange(0, BUSY, SeqCst, SeqCst).is_ok() {
            ENDS[i].store(end, SeqCst);
            STARTS[i].store(start, SeqCst);
            return Some(Watch(i));
        }
    }
    None
}

fn install() -> Option<libc::sigaction> {
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    if page > 0 {
        PAGE.store(page as usize, SeqCst);
    }
    // SAFETY: both structs are plain data; zeroed is a valid empty action,
    // and sigaction only reads `new` and writes `old`.
    unsafe {
        let mut new: libc::sigaction = std::mem::zeroed();
        new.sa_sigaction = on_sigbus as *const () as usize;
        new.sa_flags = libc::SA_SIGINFO | libc::SA_ONSTACK;
        libc::sigemptyset(&mut new.sa_mask);
        let mut old: libc::sigaction = std::mem::zeroed();
        (libc::sigaction(libc::SIGBUS, &new, &mut old) == 0).then_some(old)
    }
}

extern "C" fn on_sigbus(sig: libc::c_int, info: *mut libc::siginfo_t, ctx: *mut libc::c_void) {
    // SAFETY: the kernel passes a valid siginfo for an SA_SIGINFO handler.
    let addr = unsafe { (*info).si_addr() } as usize;
    let page = PAGE.load(SeqCst);
    for i in 0..SLOTS {
        let (start, end) = (STARTS[i].load(SeqCst), ENDS[i].load(SeqCst));
        if start > BUSY && (start..end).contains(&addr) {
            let from = addr & !(page - 1);
            // SAFETY: [from, end) lies inside a read-only map that this
            // process owns and that is still mapped (its watch is alive);
            // replacing it with zero pages changes only what those reads see.
            let r = unsafe {
                libc::mmap(
                    from as *mut libc::c_void,
                    end - from,
                    libc::PROT_READ,
                    libc::MAP_PRIVATE | libc::MAP_ANONYMOUS | libc::MAP_FIXED,
                    -1,
                    0,
                )
            };
            if r != libc::MAP_FAILED {
                FAULTS.fetch_add(1, SeqCst);
                return;
            }
        }
    }
    // Not one of ours: do what the previous action would have done.
    let Some(Some(prev)) = PREVIOUS.get() else {
        return;
    };
    let h = prev.sa_sigaction;
    // SAFETY: a handler that was installed for SIGBUS, called as it expects
    // to be; SIG_DFL/SIG_IGN are put back so the repeated access meets them.
    unsafe {
        if h == libc::SIG_DFL || h == libc::SIG_IGN {
            libc::signal(libc::SIGBUS, libc::SIG_DFL);
        } else if prev.sa_flags & libc::SA_SIGINFO != 0 {
            let f: extern "C" fn(libc::c_int, *mut libc::siginfo_t, *mut libc::c_void) =
                std::mem::transmute(h);
            f(sig, info, ctx);
        } else {
            let f: extern "C" fn(libc::c_int) = std::mem::transmute(h);
            f(sig);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn a_file_cut_under_its_map_reads_zeros_and_is_counted() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.bin");
        let len = 4 << 20;
        std::fs::File::create(&p)
            .unwrap()
            .write_all(&vec![7u8; len])
            .unwrap();
        let bytes = super::super::map_file(&p).unwrap();
        assert!(matches!(bytes, super::super::FileBytes::Mapped(..)));
        let before = faults();
        std::fs::OpenOptions::new()
            .write(true)
            .open(&p)
            .unwrap()
            .set_len(10)
            .unwrap();
        // Without the handler this read would kill the test process.
        let sum: u64 = bytes.iter().map(|&b| b as u64).sum();
        assert_eq!(sum, 7 * 10);
        assert!(faults() > before);
    }

    #[test]
    fn slots_are_reused() {
        let buf = [0u8; 100];
        for _ in 0..(SLOTS * 2) {
            let w = watch(buf.as_ptr(), buf.len()).expect("a free slot");
            drop(w);
        }
    }
}
