//! The storage behind one mip level's samples: owned, or a view into a
//! mapped file.
//!
//! A mapped level lets a volume larger than memory be opened: its samples
//! are the page cache's, read on demand and given back under pressure,
//! instead of a private copy that must fit beside everything else. Bricks
//! then stream from the file, as large-volume viewers do. Reading a mapped
//! level costs nothing extra; writing one first copies it into memory (copy
//! on write), so every caller that edits samples keeps working.

use std::fmt;
use std::ops::{Deref, DerefMut};
use std::sync::Arc;

/// Bytes that outlive every [`Buf`] viewing them (a mapped file). The
/// volume module names no file format, so the loaders implement it.
pub trait Backing: Send + Sync {
    /// The bytes, fixed for the backing's life.
    fn bytes(&self) -> &[u8];
}

/// A sample buffer: a `Vec<T>`, or `len` samples of a [`Backing`] from
/// byte `offset`. Derefs to `[T]`; mutable access makes it owned.
pub struct Buf<T: bytemuck::Pod>(Repr<T>);

enum Repr<T> {
    Owned(Vec<T>),
    Mapped {
        backing: Arc<dyn Backing>,
        offset: usize,
        len: usize,
    },
}

impl<T: bytemuck::Pod> Buf<T> {
    /// `len` samples of `backing` from byte `offset`, or None where they do
    /// not lie inside it or are not aligned for `T` (the caller reads the
    /// file then).
    pub fn mapped(backing: Arc<dyn Backing>, offset: usize, len: usize) -> Option<Self> {
        let bytes = len.checked_mul(std::mem::size_of::<T>())?;
        let all = backing.bytes();
        let part = all.get(offset..offset.checked_add(bytes)?)?;
        bytemuck::try_cast_slice::<u8, T>(part).ok()?;
        Some(Self(Repr::Mapped {
            backing,
            offset,
            len,
        }))
    }

    /// True when the samples are a view into a mapped file.
    pub fn is_mapped(&self) -> bool {
        matches!(self.0, Repr::Mapped { .. })
    }

    /// The samples as a slice.
    pub fn as_slice(&self) -> &[T] {
        match &self.0 {
            Repr::Owned(v) => v,
            Repr::Mapped {
                backing,
                offset,
                len,
            } => {
                let n = len * std::mem::size_of::<T>();
                // Checked in `mapped`: in range and aligned.
                bytemuck::cast_slice(&backing.bytes()[*offset..*offset + n])
            }
        }
    }

    /// The samples as a mutable slice, copied into memory first when mapped.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        self.make_owned()
    }

    /// The samples as a `Vec` (a copy when mapped).
    pub fn into_vec(self) -> Vec<T> {
        match self.0 {
            Repr::Owned(v) => v,
            Repr::Mapped { .. } => self.as_slice().to_vec(),
        }
    }

    fn make_owned(&mut self) -> &mut Vec<T> {
        if let Repr::Mapped { .. } = self.0 {
            let v = self.as_slice().to_vec();
            self.0 = Repr::Owned(v);
        }
        match &mut self.0 {
            Repr::Owned(v) => v,
            Repr::Mapped { .. } => unreachable!("made owned above"),
        }
    }
}

impl<T: bytemuck::Pod> Deref for Buf<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        self.as_slice()
    }
}

impl<T: bytemuck::Pod> DerefMut for Buf<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        self.make_owned()
    }
}

impl<T: bytemuck::Pod> Clone for Buf<T> {
    /// A mapped buffer's clone shares the mapping (no copy).
    fn clone(&self) -> Self {
        Self(match &self.0 {
            Repr::Owned(v) => Repr::Owned(v.clone()),
            Repr::Mapped {
                backing,
                offset,
                len,
            } => Repr::Mapped {
                backing: Arc::clone(backing),
                offset: *offset,
                len: *len,
            },
        })
    }
}

impl<T: bytemuck::Pod + fmt::Debug> fmt::Debug for Buf<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = if self.is_mapped() { "mapped" } else { "owned" };
        write!(f, "Buf({kind}, {} samples)", self.len())
    }
}

impl<T: bytemuck::Pod + PartialEq> PartialEq for Buf<T> {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl<T: bytemuck::Pod> From<Vec<T>> for Buf<T> {
    fn from(v: Vec<T>) -> Self {
        Self(Repr::Owned(v))
    }
}

impl<T: bytemuck::Pod> FromIterator<T> for Buf<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        Self(Repr::Owned(iter.into_iter().collect()))
    }
}

impl<'a, T: bytemuck::Pod> IntoIterator for &'a Buf<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Bytes(Vec<u8>);
    impl Backing for Bytes {
        fn bytes(&self) -> &[u8] {
            &self.0
        }
    }

    fn backing(n: usize) -> Arc<dyn Backing> {
        // A Vec<u8>'s allocation is only byte-aligned in principle; the
        // tests below take u16 views at even offsets and check what
        // `mapped` says against the real address.
        Arc::new(Bytes((0..n as u32).map(|i| i as u8).collect()))
    }

    #[test]
    fn a_mapped_view_reads_the_backing_and_copies_on_write() {
        let b = backing(64);
        let mut m = Buf::<u8>::mapped(b.clone(), 8, 16).expect("in range");
        assert!(m.is_mapped());
        assert_eq!(m.len(), 16);
        assert_eq!(m[0], 8);
        assert_eq!(m[15], 23);
        let c = m.clone();
        assert!(c.is_mapped(), "a clone shares the map");
        m[0] = 200;
        assert!(!m.is_mapped(), "a write makes the buffer owned");
        assert_eq!(m[0], 200);
        assert_eq!(c[0], 8, "the other view still reads the file");
        assert_eq!(b.bytes()[8], 8, "the backing is never written");
        assert_eq!(&m[1..], &c[1..]);
    }

    #[test]
    fn out_of_range_or_misaligned_views_are_refused() {
        let b = backing(64);
        assert!(Buf::<u8>::mapped(b.clone(), 60, 5).is_none());
        assert!(Buf::<u8>::mapped(b.clone(), usize::MAX, 2).is_none());
        assert!(Buf::<u16>::mapped(b.clone(), 0, usize::MAX).is_none());
        let base = b.bytes().as_ptr() as usize;
        let odd = usize::from(base.is_multiple_of(2));
        assert!(Buf::<u16>::mapped(b.clone(), odd, 4).is_none());
        let even = Buf::<u16>::mapped(b.clone(), 1 - odd, 4).expect("aligned");
        let want = u16::from_le_bytes([(1 - odd) as u8, (2 - odd) as u8]);
        assert_eq!(even[0], want);
    }
}
