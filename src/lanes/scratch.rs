//! The per-thread column buffer of the CPU lane paths.

use std::ops::{Deref, DerefMut};

thread_local! {
    static SCRATCH: std::cell::Cell<Vec<u32>> = const { std::cell::Cell::new(Vec::new()) };
}

/// A buffer of words that this thread reuses, handed back when dropped: a fresh allocation per
/// task would page-fault on every sub-block, and zeroing would cost a pass. Its contents are
/// left over from the last use: write every word before reading one (the kernels' lane paths
/// write whole records).
pub struct Scratch {
    buf: Vec<u32>,
    len: usize,
}

impl Scratch {
    /// This thread's buffer, `len` words long.
    pub fn take(len: usize) -> Self {
        let mut buf = SCRATCH.take();
        if buf.len() < len {
            buf.resize(len, 0);
        }
        Self { buf, len }
    }
}

impl Deref for Scratch {
    type Target = [u32];
    fn deref(&self) -> &[u32] {
        &self.buf[..self.len]
    }
}

impl DerefMut for Scratch {
    fn deref_mut(&mut self) -> &mut [u32] {
        &mut self.buf[..self.len]
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        SCRATCH.set(std::mem::take(&mut self.buf));
    }
}
